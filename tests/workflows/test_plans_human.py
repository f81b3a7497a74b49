"""The EEC plans with human drivers: a load may name a body model, and the
-human plans run the directive's 55 kg and 98 kg drivers as four_dof bodies
beside today's rigid-load plans, which stay as they were."""

from pathlib import Path

import pytest

from seatfmu.workflows.plan import PlanError, load_plan
from conftest import ROOT

PLANS = ROOT / "plans"


@pytest.mark.parametrize("cls", ["class1", "class2"])
def test_human_plans_carry_the_directives_people(cls):
    """The seated share of each driver, 5/7 x 55 = 39.29 kg and 5/7 x 98 =
    70.0 kg, is the body's total mass on the seat (m0 plus the masses above
    it); the rigid plan beside it uses the same masses as one rigid m0."""
    human, rigid = load_plan(PLANS / f"eec-78-764-{cls}-human.toml"), load_plan(PLANS / f"eec-78-764-{cls}.toml")
    for load, person in zip(human.loads, (55.0, 98.0)):
        p = load.parameters
        assert p["driver"] == 4 and p["body_count"] == 3  # four_dof: a body tree of four masses
        total = p["m0"] + sum(p[f"body_mass_{i}"] for i in range(1, p["body_count"] + 1))
        assert total == pytest.approx(person * 5 / 7, rel=1e-3)
        assert rigid.load(load.name).parameters["m0"] == pytest.approx(total, abs=0.05)
    (test,) = human.tests
    assert test.settings["repeats"] == 2 and test.settings["repeat_tolerance"] == 0.05
    assert [t.limits for t in human.tests] == [t.limits for t in rigid.tests]


def test_load_body_errors(tmp_path):
    base = '[[load]]\nname = "p"\nbody = "{body}"\n[[test]]\nname = "t"\nkind = "random"\nspectrum = "class2"\n'
    for body, expect in (("nobody", "load 'p'.body: unknown driver 'nobody'"),
                         ("isri", "load 'p'.body: 'isri' is not a driver preset"),
                         ("missing.ssv", "load 'p'.body: file not found")):
        path = tmp_path / "plan.toml"
        path.write_text(base.format(body=body))
        with pytest.raises(PlanError) as err:
            load_plan(path)
        assert expect in str(err.value) and "\n" not in str(err.value)
