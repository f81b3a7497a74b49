"""The plans that come with seatfmu, run by name: resolve_plan and
``seatfmu verify NAME`` (from an installed wheel: tests/system/test_wheel.py)."""

from pathlib import Path

import pytest

from seatfmu.cli import main
from seatfmu.workflows.plan import PlanError, load_plan, resolve_plan, shipped_plans
from conftest import ROOT

PLANS = ROOT / "plans"


def test_shipped_plans_are_the_checkouts_plans_folder():
    shipped = shipped_plans()
    assert sorted(shipped) == sorted(p.stem for p in PLANS.glob("*.toml")) and "eec-78-764-class2" in shipped
    assert all(p.read_bytes() == (PLANS / p.name).read_bytes() for p in shipped.values())


def test_resolve_a_name_with_or_without_toml(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    expected = shipped_plans()["eec-78-764-class2"]
    assert resolve_plan("eec-78-764-class2") == expected == resolve_plan("eec-78-764-class2.toml")
    assert load_plan(resolve_plan("eec-78-764-class2")).title.startswith("EEC 78/764, class II")


def test_an_existing_file_wins_over_a_shipped_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "eec-78-764-class2.toml").write_text('title = "mine"\n')
    assert resolve_plan("eec-78-764-class2.toml") == Path("eec-78-764-class2.toml")
    assert resolve_plan("eec-78-764-class2") == shipped_plans()["eec-78-764-class2"]  # no file of that name


@pytest.mark.parametrize("arg, what", [("no-such-plan", "no such plan file"),
                                       ("sub/eec-78-764-class2.toml", "no such plan file"),  # a path, not a name
                                       (".", "not a plan file")])
def test_anything_else_is_one_line_listing_the_shipped_names(tmp_path, monkeypatch, arg, what):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(PlanError) as err:
        resolve_plan(arg)
    msg = str(err.value)
    assert msg.startswith(f"{arg}: {what}, nor a shipped plan (shipped: ") and "\n" not in msg
    assert all(name in msg for name in shipped_plans())


def test_verify_unknown_name_is_a_usage_error(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["verify", "no-such-plan"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("seatfmu: error: no-such-plan: no such plan file, nor a shipped plan") and err.count("\n") == 1


def test_verify_a_shipped_plan_with_placeholders_by_name(tmp_path, monkeypatch, capsys):
    # the name resolves; the plan is then refused for its placeholder limits
    monkeypatch.chdir(tmp_path)
    assert main(["verify", "iso-7096-em"]) == 2
    err = capsys.readouterr().err
    assert "iso-7096-em.toml" in err and "placeholder" in err and err.count("\n") == 1
