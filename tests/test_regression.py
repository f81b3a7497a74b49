"""The three thesis drivers give today what they gave before the one-source
redesign (issue 9): sweep rows, random-test metrics and PSDs, and every
output of a direct run, pinned in tests/data/regression_before_redesign.json
(made by tests/data/make_regression_pins.py at commit b6b5888)."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

import seatfmu
from seatfmu import presets
from seatfmu.fmu import SeatFMU
from seatfmu.lab.random_test import floor_input

PINS = json.loads((Path(__file__).parent / "data" / "regression_before_redesign.json").read_text())
RTOL = 1e-12
CASES = sorted(PINS["sweep"])


def _close(a, b) -> bool:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    scale = np.maximum(np.abs(b), np.max(np.abs(b)) * 1e-3 if b.size else 0.0)
    return bool(np.all(np.abs(a - b) <= RTOL * np.maximum(scale, 1e-300)))


@pytest.mark.parametrize("case", CASES)
def test_sweep_unchanged(case):
    seat, driver = case.split("/")
    result = seatfmu.sweep(presets.parameters(seat, driver), [0.025], [0.8, 1.4, 2.6, 5.0],
                           vehicle_frequency_hz=2.6, workers=1, progress=False)
    for row, pinned in zip(result.rows, PINS["sweep"][case]):
        for key, value in pinned.items():
            assert _close(row[key], value), (case, row["frequency_hz"], key, row[key], value)


@pytest.mark.parametrize("case", CASES)
def test_random_unchanged(case):
    seat, driver = case.split("/")
    result = seatfmu.random_test(presets.parameters(seat, driver), "class2", duration=30.0, seed=1)
    pinned = PINS["random"][case]
    for key, value in pinned["metrics"].items():
        got = result.metrics[key]
        assert math.isfinite(got) and _close(got, value), (case, key, got, value)
    for key, values in pinned["psd"].items():
        assert _close(np.asarray(result.psd[key])[::50], values), (case, key)


def test_direct_run_unchanged():
    t, a, slope, _ = floor_input("class2", 8.0, 1000.0, 3, None, "sines", None)
    with SeatFMU() as fmu:
        for driver, pinned in PINS["direct"].items():
            out = fmu.simulate(t, a, slope, params=presets.parameters("isri", driver), outputs=tuple(pinned))
            for name, values in pinned.items():
                assert _close(out[name][::400], values), (driver, name)
