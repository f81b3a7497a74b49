"""Optimising the controller (issue 28): ``seatfmu optimize --controller
--free controller.NAME=lo:hi`` searches the controller's parameters with the
seat in closed loop, under the usual constraints and the actuator's power;
every trial's metrics are the closed-loop random test's with that trial's
parameters, on 1 and on 2 workers alike."""

import json

import pytest

from seatfmu import presets
from seatfmu.cli import main
from seatfmu.fmu import ssv
from seatfmu.fmu.closed_loop import controller
from seatfmu.lab.random_test import random_test

ARGS = ["optimize", "--set", "damper_model=active", "--controller", "--set", "controller.law=force_skyhook",
        "--free", "controller.c_sky=200:3000,controller.delay=0:0.05", "--constraint", "actuator_mean_power_w <= 4",
        "--trials", "8", "--robust-seeds", "0", "--duration", "5"]


def direct(c_sky, delay):
    spec = controller(None, {"law": "force_skyhook", "c_sky": c_sky, "delay": delay})
    return random_test(presets.parameters("isri", "rigid", {"damper_model": 3}), "class2", duration=5.0,
                       controller=spec).metrics


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    out = {}
    for workers in (1, 2):
        where = tmp_path_factory.mktemp(f"opt{workers}")
        assert main([*ARGS, "--workers", str(workers), "--out", str(where)]) in (0, 1)
        out[workers] = where
    return out


def test_every_trial_is_the_closed_loop_with_its_parameters(runs):
    res = json.loads((runs[1] / "optimum.json").read_text())
    best = res["best"]["parameters"]
    assert set(best) == {"controller.c_sky", "controller.delay"}
    m = direct(best["controller.c_sky"], best["controller.delay"])
    assert res["best"]["metrics"]["seat_value"] == pytest.approx(m["seat_value"], rel=1e-12)
    assert res["best"]["metrics"]["actuator_mean_power_w"] == pytest.approx(m["actuator_mean_power_w"], rel=1e-12)
    # the baseline: the controller as --set gives it (c_sky 1500 N s/m, no delay, its defaults)
    assert res["baseline"]["parameters"] == {"controller.c_sky": 1500.0, "controller.delay": 0.0}
    assert res["baseline"]["objective"] == pytest.approx(direct(1500.0, 0.0)["seat_value"], rel=1e-12)
    # best.ssv: the seat's parameters, a file `--preset` takes back
    seat = ssv.read(runs[1] / "best.ssv")
    assert seat["damper_model"] == 3 and not any(k.startswith("controller.") for k in seat)


def test_the_search_is_the_same_on_two_workers(runs):
    one, two = (json.loads((runs[w] / "optimum.json").read_text()) for w in (1, 2))
    assert one["best"] == two["best"]


@pytest.mark.parametrize("argv, needle", [
    (["--free", "controller.c_skyy=0:1"], "controller.c_skyy"),
    (["--free", "controller.c_sky=-5:10"], "controller.c_sky"),
])
def test_bad_controller_free_parameters_are_one_line(argv, needle, tmp_path, capsys):
    base = ["optimize", "--set", "damper_model=active", "--controller", "--trials", "2"]
    assert main([*base, *argv, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("seatfmu: error: ") and len(err.splitlines()) == 1 and needle in err, err


def test_a_controller_parameter_without_a_controller_is_one_line(tmp_path, capsys):
    assert main(["optimize", "--free", "controller.c_sky=0:1", "--trials", "2", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "needs --controller" in err, err
