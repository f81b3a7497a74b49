"""The controller in the loop in our harness (issue 28): seatfmu.fmu.closed_loop
steps both FMUs as examples/closed_loop.py's plain fmpy Jacobi master does,
so the two agree bit for bit; the sweep in closed loop meets the exact linear
skyhook response (test_closed_loop's); the random test's actuator power is
the one the FMU's power output gives; and a controller that cannot be
connected, or a parameter it lacks, is one line."""

from __future__ import annotations

import json
import math
import shutil
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

from seatfmu.cli import main
from seatfmu.fmu import controller_path, presets
from seatfmu.fmu import fmu_path as seatfmu_path
from seatfmu.fmu.closed_loop import ClosedLoopFMU, controller
from seatfmu.fmu.parameters import resolve

from test_closed_loop import C_SKY, ISRI, SEAT, closed_loop, skyhook_transmissibility

# a step of 2**-10 s: t[k] = k h and t[k+1] - t[k] = h exactly, as the example's
# master computes them (at 1 ms the two differ in the last bit, which the MR
# damper's hysteresis carries to 1e-9 of the output)
H = 2.0 ** -10


@pytest.mark.parametrize("seat, law", [
    ({"damper_model": 2}, {"law": 2}),                                   # MR, continuous skyhook
    ({"damper_model": 2}, {"law": 1, "sample_time": 0.004}),             # MR, on-off, sampled
    ({"damper_model": 3}, {"law": 5, "c_sky": 1500.0, "delay": 0.04}),   # actuator, 40 ms late
])
@pytest.mark.parametrize("native", [None, False])  # the native loop where it builds, and the Python loop
def test_the_harness_steps_as_the_example_master_bit_for_bit(seat, law, native):
    n = 2500
    t = np.arange(n + 1) * H
    a = 1.5 * np.sin(np.outer(t, 2 * np.pi * np.array([1.3, 2.1, 4.7]))).sum(axis=1)  # from 0: the same start
    slope = np.diff(a) / H
    outputs = ("a_seat", "travel", "actuator_power")
    reference = closed_loop(a[:-1], H, seat, law, outputs=outputs, slope=slope)
    with ClosedLoopFMU(controller_spec=controller(None, law), native=native) as fmu:
        for _ in range(2):  # and again after fmi2Reset of both FMUs
            fmu.start(seat, 0.0, 0.0, outputs)
            out = fmu.advance(t, a[:-1], slope)
            for name in outputs:
                assert np.array_equal(out[name], reference[name]), name
    assert np.ptp(reference["a_seat"]) > 1.0  # a run that moved


def test_a_sweep_in_closed_loop_meets_the_exact_linear_skyhook():
    """The ideal skyhook on the linear seat of test_closed_loop, swept by the
    harness (200 samples a cycle: the step, and so the co-simulation's delay,
    differ with the frequency)."""
    from seatfmu.lab.sweep import run_frequency

    with ClosedLoopFMU(controller_spec=controller(None, {"law": 5, "c_sky": C_SKY})) as fmu:
        for f in (1.0, 3.0, 8.0):
            row = run_frequency(fmu, {**ISRI, **SEAT}, f, 0.01)
            measured = row["transmissibility_seat"] * np.exp(1j * math.radians(row["phase_seat_deg"]))
            exact = skyhook_transmissibility(2 * np.pi * f, h=1.0 / (200 * f))
            assert abs(measured - exact) / abs(exact) < 5e-3, (f, measured, exact)


def test_the_random_tests_actuator_power_is_the_fmus():
    """actuator_mean_power_w, from the FMU's integrated energy over the kept
    steps, against the mean of the positive part of its power output sampled
    at 1 kHz over the same samples (an independent reading: within 1 %)."""
    from seatfmu.lab.random_test import default_settle_s, floor_input, random_test

    params = resolve({**presets.parameters("isri"), "damper_model": 3})
    spec = controller(None, {"law": 5, "c_sky": C_SKY})
    result = random_test(params, "class2", duration=10.0, controller=spec)
    t, a, slope, _ = floor_input("class2", 10.0)
    with ClosedLoopFMU(controller_spec=spec) as fmu:
        fmu.start(params, float(a[0]), 0.0, ("a_seat", "actuator_power"))
        out = fmu.advance(t, a[:-1], slope)
    kept = t[1:] >= default_settle_s(10.0)
    sampled = float(np.mean(np.maximum(out["actuator_power"][kept], 0.0)))
    assert result.metrics["actuator_mean_power_w"] == pytest.approx(sampled, rel=1e-2)
    assert result.metrics["actuator_mean_power_w"] > 0.1
    assert result.metrics["command_saturated_steps"] == 0
    # the seat the harness ran is the seat the metrics describe
    seat_rms = float(np.sqrt(np.mean(out["a_seat"][kept] ** 2)))
    assert result.metrics["seat_rms"] == pytest.approx(seat_rms, rel=1e-9)
    assert result.controller == {"fmu": "SeatController.fmu", "parameters": {"law": 5, "c_sky": C_SKY}}


def test_random_and_sweep_take_controller_and_its_parameters(tmp_path, capsys):
    out = tmp_path / "random"
    assert main(["random", "--duration", "8", "--set", "damper_model=mr", "--controller",
                 "--set", "controller.law=skyhook_on_off", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["controller"] == {"fmu": "SeatController.fmu", "parameters": {"law": 1}}
    assert "command_saturated_steps" in summary and "actuator_mean_power_w" not in summary  # no actuator
    sweep = tmp_path / "sweep"
    assert main(["sweep", "--frequencies", "2,3", "--amplitudes-pp", "0.02", "--workers", "2",
                 "--set", "damper_model=active", "--controller", str(controller_path()),
                 "--set", "controller.c_sky=2000", "--set", "controller.law=5", "--out", str(sweep)]) == 0
    summary = json.loads((sweep / "summary.json").read_text())
    assert summary["controller"]["parameters"] == {"c_sky": 2000.0, "law": 5}
    assert "SeatController.fmu force_skyhook" in capsys.readouterr().out


def _renamed_controller(tmp_path: Path, old: str, new: str) -> Path:
    """SeatController.fmu with its variable ``old`` renamed ``new`` (the
    binary reads value references, so it still runs)."""
    path = tmp_path / f"No_{old}.fmu"
    with zipfile.ZipFile(controller_path()) as src, zipfile.ZipFile(path, "w") as dst:
        for item in src.infolist():
            data = src.read(item)
            if item.filename == "modelDescription.xml":
                data = data.replace(f'name="{old}"'.encode(), f'name="{new}"'.encode())
            dst.writestr(item, data)
    return path


@pytest.mark.parametrize("argv, needle", [
    (["--set", "damper_model=mr", "--controller", "{lacks_command}"],
     "--controller: controller FMU No_damper_command.fmu: has no Real output damper_command"),
    (["--set", "damper_model=mr", "--controller", "{lacks_sensor}"],
     "its input seat_speed is no Real output of the seat"),
    (["--set", "damper_model=mr", "--controller", "--set", "controller.c_skyy=1"],
     "--set controller.c_skyy: unknown parameter of SeatController.fmu"),
    (["--set", "damper_model=mr", "--controller", "--set", "controller.law=9"], "controller.law = '9' is outside [1, 5] (SeatController.fmu)"),
    (["--set", "damper_model=mr", "--controller", "--set", "controller.law=sky"], "controller.law must be one of"),
    (["--controller"], "damper_model = 1 (passive) takes no command"),
    (["--set", "controller.law=2"], "--set controller.law: a controller parameter needs --controller"),
    (["--set", "damper_model=mr", "--controller", "{missing}"], "no such file"),
])
def test_a_controller_that_cannot_run_is_one_line(argv, needle, tmp_path, capsys):
    files = {"lacks_command": _renamed_controller(tmp_path, "damper_command", "valve_command"),
             "lacks_sensor": _renamed_controller(tmp_path, "v_seat", "seat_speed"),
             "missing": tmp_path / "nowhere.fmu"}
    argv = [a.format(**{k: str(v) for k, v in files.items()}) for a in argv]
    for command in ("random", "sweep", "ssp"):  # the one check (seatfmu.cli.seat.controller) of every command
        out = tmp_path / ("out.ssp" if command == "ssp" else "out")
        assert main([command, *argv, "--out", str(out)]) == 2
        err = capsys.readouterr().err.strip()
        assert err.startswith("seatfmu: error: ") and len(err.splitlines()) == 1, (command, err)
        assert needle in err, (command, err)
        assert not out.exists()


def test_a_discarded_step_is_retried_in_halves_with_the_command_held():
    """The stiff seat of tests/fmu/test_discard.py (every 10 ms step beyond its
    internal-step budget, every 5 ms one within it) with the actuator and the
    force skyhook, on steps of 5, 5, 5, 10, 5 and 10 ms: the harness retries
    each 10 ms step in two halves (after repeating, the seat alone, the steps
    since the segment's start), the controller's command held over them and
    the controller stepped once, bit for bit a multirate Jacobi master written
    here on the plain FMI calls (the seat's 10 ms steps in halves, the
    controller's whole), on the native loop and on the Python loop."""
    from fmpy.fmi2 import fmi2Integer, fmi2Real, fmi2ValueReference

    from closed_loop import Slave  # the example's, imported with test_closed_loop

    t = np.array([0.0, 0.005, 0.01, 0.015, 0.025, 0.03, 0.04])
    n = len(t) - 1
    seat_params = presets.parameters("isri", "two_dof", {"Kc": 1e9, "m0": 1e-3, "max_internal_steps": 3000,
                                                         "damper_model": 3})
    law = {"law": 5, "c_sky": 800.0}
    a = 3.0 * np.sin(2 * np.pi * 3.0 * t)
    slope = np.diff(a) / np.diff(t)

    seat = Slave(seatfmu_path(), "SeatSuspension", {k: v for k, v in seat_params.items()})
    ctrl = Slave(controller_path(), "SeatController", law)
    sensors, commands = ["v_seat", "travel_velocity", "v_floor"], ["damper_command", "actuator_force"]
    order, der = (fmi2Integer * 1)(1), (fmi2Real * 1)()
    vr_in = (fmi2ValueReference * 1)(seat.vr["a_floor"])
    reference = []
    try:
        for k in range(n):
            measured, command = seat.get(sensors), ctrl.get(commands)
            ctrl.set(sensors, measured)
            seat.set(commands, command)
            t0, t1 = t[k], t[k + 1]
            parts = ((t0, t0 + (t1 - t0) / 2), (t0 + (t1 - t0) / 2, t1)) if t1 - t0 > 0.006 else ((t0, t1),)
            for ts, te in parts:
                seat.set(["a_floor"], [a[k] + slope[k] * (ts - t0)])
                der[0] = slope[k]
                seat.fmu.dll.fmi2SetRealInputDerivatives(seat.fmu.component, vr_in, 1, order, der)
                seat.fmu.doStep(ts, te - ts)
            ctrl.fmu.doStep(t0, t1 - t0)
            reference.append(seat.get(["a_seat", "actuator_power"]))
    finally:
        seat.close()
        ctrl.close()
    reference = np.array(reference)
    for native in (None, False):
        with ClosedLoopFMU(controller_spec=controller(None, law), native=native) as fmu:
            fmu.start(seat_params, float(a[0]), 0.0, ("a_seat", "actuator_power"), resolved=True)
            out = fmu.advance(t, a[:-1], slope)
        assert np.array_equal(out["a_seat"], reference[:, 0]), native
        assert np.array_equal(out["actuator_power"], reference[:, 1]), native
    assert np.abs(reference[:, 1]).max() > 0  # the actuator acted
