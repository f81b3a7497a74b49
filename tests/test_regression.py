"""The three thesis drivers give today what they gave before the one-source
redesign (issue 9): sweep rows, random-test metrics and PSDs, and every
output of a direct run, pinned in tests/data/regression_before_redesign.json
(made by tests/data/make_regression_pins.py at commit b6b5888, on a CPU with
AVX-512). The sweep rows were re-made when the suspension transmissibility
moved to the travel (issue 25; tests/data/repin_sweep_from_travel.py, on an
AMD EPYC): it moved by up to 0.63 % and 0.88 degrees, the sampling artefact
of a_suspension's jumps it removes, and the runs by up to two cycles.

The pins were made on another machine, so they hold within a measured
tolerance, not to the bit: numpy picks its SIMD kernels (np.sin, np.exp,
reductions, FFTs) by CPU, and they differ in the last bits. TOLERANCE is,
for each quantity, ten times the largest deviation from the pins measured
on an AMD EPYC (numpy X86_V3) over numpy's X86_V3 and X86_V2 paths and
glibc's FMA and non-FMA paths (tests/data/pin_deviation.py), rounded up:
relative to the value (for a curve, not below 1e-3 of its peak), absolute in
degrees for the phases, which pass through zero. The measurement includes
the FMU's move from libm to its own elementary functions (portable_math.h),
an ulp-level perturbation of the kind another CPU's libm makes: it moved
the direct run's samples by up to 9.4e-9 (a_suspension, sampled next to a
friction transition), sweeps and random tests by less than numpy's paths
do. The re-made sweep pins' tolerances are ten times their deviation
measured the same way (numpy's X86_V2 and glibc's non-FMA paths together:
suspension 3.0e-11, its phase 9.5e-10 degrees, seat 5.6e-12), rounded up.
Counts, flags and grids hold exactly. A change of the physics moves these
quantities by 1e-6 or more. Bit-identity is tested where it holds, on
one machine (tests/test_determinism.py) and across CPU paths for the FMU
alone (tests/test_platforms.py)."""

import functools
import json
from pathlib import Path

import numpy as np
import pytest

import seatfmu
from seatfmu import presets
from seatfmu.fmu import SeatFMU
from seatfmu.lab.random_test import floor_input

PINS = json.loads((Path(__file__).parent / "data" / "regression_before_redesign.json").read_text())
CASES = sorted(PINS["sweep"])
ABSOLUTE = {"phase_suspension_deg", "phase_seat_deg"}  # degrees; they pass through zero

# Largest deviation measured (see the module docstring), times ten, rounded up to 1, 2 or 5 of a decade.
TOLERANCE = {
    "direct.F_cushion": 5e-9, "direct.F_damper": 2e-9, "direct.F_friction": 1e-9, "direct.F_spring": 2e-8,
    "direct.F_suspension": 2e-9, "direct.a_body1": 5e-9, "direct.a_body2": 1e-9, "direct.a_seat": 5e-9,
    "direct.a_suspension": 1e-7, "direct.body1_deflection": 5e-10, "direct.body2_deflection": 1e-9,
    "direct.cushion_deflection": 5e-9, "direct.damper_angle": 2e-11, "direct.damper_stage": 0.0,
    "direct.friction_locked": 0.0, "direct.stop_contact": 0.0, "direct.stop_impacts": 0.0, "direct.travel": 2e-8,
    "direct.travel_velocity": 2e-9,
    "psd.floor": 1e-13, "psd.frequency_hz": 0.0, "psd.seat": 1e-9, "psd.suspension": 5e-10, "psd.travel": 1e-9,
    "random.beta_m": 0.0, "random.crest_factor_seat": 2e-10, "random.duration_s": 0.0,
    "random.fdp_exposure_hours": 2e-11, "random.fdp_limiting_band_hz": 0.0, "random.floor_rms": 5e-15,
    "random.floor_rms_wk": 2e-12, "random.max_abs_travel_m": 2e-10, "random.mtvv_seat": 5e-11,
    "random.seat_rms": 2e-11, "random.seat_rms_wk": 2e-11, "random.seat_value": 2e-11, "random.stop_impacts": 0.0,
    "random.travel_rms_m": 2e-11, "random.vdv_seat": 2e-11,
    "sweep.amplitude_pp_m": 0.0, "sweep.cycles": 0.0, "sweep.frequency_hz": 0.0, "sweep.max_abs_travel_m": 1e-9,
    "sweep.phase_seat_deg": 2e-9, "sweep.phase_suspension_deg": 1e-8, "sweep.simulated_s": 0.0,
    "sweep.stop_impacts_per_cycle": 0.0, "sweep.transmissibility_seat": 1e-10,
    "sweep.transmissibility_suspension": 5e-10,
}


def deviation(key: str, got, pinned) -> np.ndarray:
    """|got - pinned|, absolute for a phase, else relative to the pinned
    value (for a curve, to at least 1e-3 of its largest value)."""
    got, pinned = np.asarray(got, dtype=float), np.asarray(pinned, dtype=float)
    if key in ABSOLUTE:
        return np.abs(got - pinned)
    scale = np.maximum(np.abs(pinned), np.max(np.abs(pinned)) * 1e-3 if pinned.size else 0.0)
    return np.abs(got - pinned) / np.maximum(scale, 1e-300)


def assert_close(group, key, got, pinned, what):
    assert np.all(np.isfinite(got)), (what, key, got)
    worst = float(np.max(deviation(key, got, pinned)))
    assert worst <= TOLERANCE[f"{group}.{key}"], (what, group, key, worst, got, pinned)


def sweep_rows(case):
    seat, driver = case.split("/")
    return seatfmu.sweep(presets.parameters(seat, driver), [0.025], [0.8, 1.4, 2.6, 5.0],
                         vehicle_frequency_hz=2.6, workers=1, progress=False).rows


def random_results(case):
    seat, driver = case.split("/")
    return seatfmu.random_test(presets.parameters(seat, driver), "class2", duration=30.0, seed=1)


@functools.cache
def direct_runs():
    t, a, slope, _ = floor_input("class2", 8.0, 1000.0, 3, None, "sines", None)
    with SeatFMU() as fmu:
        return {driver: fmu.simulate(t, a, slope, params=presets.parameters("isri", driver), outputs=tuple(pinned))
                for driver, pinned in PINS["direct"].items()}


@pytest.mark.parametrize("case", CASES)
def test_sweep_unchanged(case):
    for row, pinned in zip(sweep_rows(case), PINS["sweep"][case]):
        for key, value in pinned.items():
            assert_close("sweep", key, row[key], value, (case, row["frequency_hz"]))


@pytest.mark.parametrize("case", CASES)
def test_random_unchanged(case):
    result = random_results(case)
    pinned = PINS["random"][case]
    for key, value in pinned["metrics"].items():
        assert_close("random", key, result.metrics[key], value, case)
    for key, values in pinned["psd"].items():
        assert_close("psd", key, np.asarray(result.psd[key])[::50], values, case)


def test_direct_run_unchanged():
    for driver, outputs in direct_runs().items():
        for name, values in PINS["direct"][driver].items():
            assert_close("direct", name, outputs[name][::400], values, driver)
