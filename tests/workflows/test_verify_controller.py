"""A verification plan's test with a controller in the loop (issue 28): the
test's ``controller`` table runs SeatController.fmu (or another controller
FMU) with the seat, as ``seatfmu random|sweep --controller`` does, so the
plan's metrics are those runs' metrics; a plan can limit the actuator's mean
power and the saturated commands, and, with ``without_controller = true``,
what the controller buys (seat_value_ratio: with it over with it off); a
controller that cannot run is one line."""

import pytest

from seatfmu import presets
from seatfmu.cli import main
from seatfmu.fmu.closed_loop import controller
from seatfmu.lab.random_test import random_test
from seatfmu.lab.sweep import sweep
from seatfmu.workflows import verify

PLAN = """
title = "semi-active and active seats"

[[load]]
name = "MR damper"
parameters = { damper_model = 2 }

[[load]]
name = "actuator"
parameters = { damper_model = 3 }

[[test]]
name = "class II, skyhook"
kind = "random"
spectrum = "class2"
duration_s = 10
loads = ["MR damper"]
controller = { law = "skyhook", delay = 0.04 }
limits = { seat_value = "<= 5", command_saturated_steps = "<= 0" }

[[test]]
name = "what the skyhook buys"
kind = "random"
spectrum = "class2"
duration_s = 10
repeats = 2
loads = ["actuator"]
controller = { law = "force_skyhook" }
without_controller = true
limits = { seat_value_ratio = "<= 0.9", travel_rms_ratio = "<= 2" }

[[test]]
name = "class II, force skyhook"
kind = "random"
spectrum = "class2"
duration_s = 10
loads = ["actuator"]
controller = { law = "force_skyhook", c_sky = 1200 }
limits = { actuator_mean_power_w = "<= 0.5" }

[[test]]
name = "damping, force skyhook"
kind = "resonance"
amplitude_pp_m = 0.02
frequencies_hz = { start = 1.0, stop = 2.0, step = 0.5 }
loads = ["actuator"]
controller = { law = "force_skyhook" }
"""


@pytest.fixture(scope="module")
def result(tmp_path_factory):
    plan = tmp_path_factory.mktemp("plan") / "plan.toml"
    plan.write_text(PLAN)
    return verify.run_plan(plan, workers=1)


def test_a_plans_controller_runs_in_the_loop(result):
    by_name = {t["name"]: t for t in result["tests"]}
    mr, active, damping = (by_name[n] for n in ("class II, skyhook", "class II, force skyhook",
                                                "damping, force skyhook"))
    # the plan's metrics are the closed-loop runs' own
    for test, model, law in ((mr, 2, {"law": "skyhook", "delay": 0.04}),
                             (active, 3, {"law": "force_skyhook", "c_sky": 1200})):
        direct = random_test(presets.parameters("isri", "rigid", {"damper_model": model}), "class2", duration=10.0,
                             controller=controller(None, law))
        for key in ("seat_value", "vdv_seat", "travel_rms_m", "command_saturated_steps"):
            assert test["metrics"][key] == pytest.approx(direct.metrics[key], rel=1e-12), key
    assert active["metrics"]["actuator_mean_power_w"] > 0.5  # so the power limit fails, as judged
    assert [c["passed"] for c in active["checks"]] == [False]
    assert all(c["passed"] for c in mr["checks"])
    swept = sweep(presets.parameters("isri", "rigid", {"damper_model": 3}), [0.02], [1.0, 1.5, 2.0], workers=1,
                  progress=False, controller=controller(None, {"law": "force_skyhook"}))
    summary = next(iter(swept.summary.values()))
    assert damping["metrics"]["peak_seat"] == pytest.approx(summary["peak_seat"], rel=1e-12)
    passive = sweep(presets.parameters("isri"), [0.02], [1.0, 1.5, 2.0], workers=1, progress=False)
    assert abs(damping["metrics"]["peak_seat"] - next(iter(passive.summary.values()))["peak_seat"]) > 0.05


def test_a_plan_judges_what_the_controller_buys(result):
    """seat_value_ratio: the mean over the repeats with the controller over the
    mean with it off (the same actuator seat, its force command at 0), each
    the lab's random test on the same records."""
    test, = [t for t in result["tests"] if t["name"] == "what the skyhook buys"]
    params = presets.parameters("isri", "rigid", {"damper_model": 3})
    spec = controller(None, {"law": "force_skyhook"})
    on = [random_test(params, "class2", duration=10.0, seed=s, controller=spec).metrics for s in (0, 1)]
    off = [random_test(params, "class2", duration=10.0, seed=s).metrics for s in (0, 1)]
    for ratio, key in (("seat_value_ratio", "seat_value"), ("vdv_seat_ratio", "vdv_seat"),
                       ("travel_rms_ratio", "travel_rms_m")):
        expected = sum(m[key] for m in on) / sum(m[key] for m in off)
        assert test["metrics"][ratio] == pytest.approx(expected, rel=1e-12), ratio
    assert test["metrics"]["seat_value_ratio"] < 0.9  # the skyhook buys comfort on class II (docs/model.md's table)
    assert test["input"]["without_controller"]["seat_value"] == pytest.approx(
        sum(m["seat_value"] for m in off) / 2, rel=1e-12)


@pytest.mark.parametrize("edit, expected", [
    (lambda t: t.replace('{ law = "skyhook", delay = 0.04 }', '{ law = "skyhook", c_skyy = 1 }'),
     "controller: controller.c_skyy: unknown parameter of SeatController.fmu"),
    (lambda t: t.replace('{ law = "skyhook", delay = 0.04 }', '{ fmu = "missing.fmu" }'), "file not found"),
    (lambda t: t.replace('controller = { law = "force_skyhook", c_sky = 1200 }\n', ""),
     "actuator_mean_power_w need a 'controller'"),
    (lambda t: t.replace("parameters = { damper_model = 2 }", "parameters = { m0 = 56.2 }"),
     "damper_model = 1 (passive) takes no command"),
    (lambda t: t.replace('controller = { law = "force_skyhook" }\nwithout', "without"),
     "without_controller: needs a 'controller' to switch off"),
    (lambda t: t.replace("without_controller = true\n", ""), "seat_value_ratio: needs 'without_controller = true'"),
])
def test_a_plans_controller_that_cannot_run_is_one_line(edit, expected, tmp_path, capsys):
    plan = tmp_path / "plan.toml"
    plan.write_text(edit(PLAN))
    code = main(["verify", str(plan), "--out", str(tmp_path / "out"), "--workers", "1"])
    err = capsys.readouterr().err.strip()
    assert code == 2 and err.startswith("seatfmu: error: "), (code, err)
    assert len(err.splitlines()) == 1 and expected in err, err
