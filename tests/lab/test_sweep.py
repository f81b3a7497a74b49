"""The sine-sweep harness: extraction on a linear case with a known answer,
the steady-state criterion, break-away refinement, parallel runs."""

import numpy as np
import pytest

from conftest import linear_transmissibility
from seatfmu import presets
from seatfmu.lab.sweep import SweepSettings, run_frequency, sweep

LINEAR = {"FCD": 0.0, "C1B": 710.0, "damper_mount": "fixed_angle", "beta": 10.0}


@pytest.mark.parametrize("driver", ["rigid", "two_dof"])
def test_linear_sweep_equals_analytic_frequency_response(driver):
    p = presets.parameters("sifra", driver, LINEAR)
    freqs = [0.7, 1.3, 2.6, 5.0]
    result = sweep(p, [0.025], freqs, vehicle_frequency_hz=2.6, workers=1, progress=False)
    for row in result.rows:
        f = row["frequency_hz"]
        assert row["settled"]
        # measured within 2e-5: the steady-state criterion and the integrator's rtol
        assert row["transmissibility_seat"] == pytest.approx(linear_transmissibility(p, f, 1), rel=1e-4), f
        assert row["transmissibility_suspension"] == pytest.approx(linear_transmissibility(p, f, 0), rel=1e-4), f
        assert not row["locked"] and not row["stop_contact"]
    s = result.summary["0.025"]
    assert s["breakaway_frequency_hz"] is None  # no friction, never locks
    assert s["peak_seat_frequency_hz"] == 1.3
    assert s["seat_at_vehicle_frequency"] == pytest.approx(linear_transmissibility(p, 2.6, 1), rel=1e-4)


def test_steady_state_criterion_matches_a_long_run(seat):
    """The cycle-to-cycle criterion stops early only when the answer no
    longer moves: a run forced to 60 cycles agrees within 0.3 %."""
    p = presets.parameters("isri")
    for f in (0.9, 1.4, 3.0):
        quick = run_frequency(seat, p, f, 0.025)
        long = run_frequency(seat, p, f, 0.025, SweepSettings(min_cycles=60, steady_tol=0.0, max_time_s=60 / f))
        assert quick["settled"] and not long["settled"] and long["cycles"] >= 60
        for k in ("transmissibility_seat", "transmissibility_suspension"):
            assert quick[k] == pytest.approx(long[k], rel=3e-3), (f, k)


def test_time_cap_is_reported(seat):
    row = run_frequency(seat, presets.parameters("isri"), 1.4, 0.025,
                        SweepSettings(steady_tol=1e-12, max_time_s=10.0))
    assert not row["settled"] and row["simulated_s"] == pytest.approx(14 / 1.4)


def quasi_static_breakaway(p, amplitude_pp):
    """While locked, ms and the seat on its cushion move with the floor; the
    friction must hold H = -(m0 T_c + ms) a0 with T_c the cushion's
    transmissibility. Break-away where the amplitude of H reaches FCS."""
    from scipy.optimize import brentq

    def margin(f):
        w = 2 * np.pi * f
        kc = p["Kc"] + 1j * w * p["Cc"]
        t_cushion = kc / (kc - w * w * p["m0"])
        return abs(p["m0"] * t_cushion + p["ms"]) * w * w * amplitude_pp / 2 - p["stiction_ratio"] * p["FCD"]

    return brentq(margin, 0.1, 5.0)


def test_breakaway_is_refined_between_locked_and_sliding(seat):
    p = presets.parameters("isri")
    result = sweep(p, [0.025], [0.5, 0.6, 0.7, 0.8, 0.9, 1.0], workers=2, progress=False,
                   breakaway_resolution_hz=0.01)
    fb = result.summary["0.025"]["breakaway_frequency_hz"]
    assert result.summary["0.025"]["breakaway_status"] == "found"
    assert fb == pytest.approx(quasi_static_breakaway(p, 0.025), abs=0.01)
    assert run_frequency(seat, p, fb - 0.01, 0.025)["locked"]
    assert not run_frequency(seat, p, fb + 0.01, 0.025)["locked"]
    # locked rows: the suspension moves exactly with the floor
    for row in result.rows:
        if row["locked"]:
            assert row["max_abs_travel_m"] == 0.0
            assert row["transmissibility_suspension"] == pytest.approx(1.0, abs=1e-3)


def test_parallel_and_serial_sweeps_agree_exactly():
    p = presets.parameters("sifra", "one_dof")
    args = dict(amplitudes_pp=[0.0375], frequencies_hz=[1.0, 2.0, 4.0], progress=False)
    serial = sweep(p, workers=1, **args)
    parallel = sweep(p, workers=2, **args)
    assert serial.rows == parallel.rows


def test_package_level_entry_points():
    """DESIGN.md section 2: seatfmu.sweep(...) and seatfmu.random_test(...)."""
    import seatfmu

    r = seatfmu.sweep(presets.parameters("sifra"), [0.025], [2.6], workers=1, progress=False)
    assert 0.5 < r.summary["0.025"]["seat_at_vehicle_frequency"] < 1.0
    rt = seatfmu.random_test(presets.parameters("sifra"), "class2", duration=20.0)
    assert 0.3 < rt.metrics["seat_value"] < 1.2


def test_breakaway_below_the_grid_is_not_reported_as_never_locking():
    p = presets.parameters("isri")
    s = sweep(p, [0.025], [1.5, 2.0], workers=1, progress=False).summary["0.025"]
    assert s["breakaway_frequency_hz"] is None and "not in the grid" in s["breakaway_status"]
    for amplitude in (0.0125, 0.0375):  # the other amplitudes: the same law
        fb = sweep(p, [amplitude], [0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2], workers=1,
                   progress=False).summary[f"{amplitude:g}"]["breakaway_frequency_hz"]
        assert fb == pytest.approx(quasi_static_breakaway(p, amplitude), abs=0.01)


def test_fmi_error_survives_pickling():
    import pickle

    from seatfmu.fmu import FMIError

    err = pickle.loads(pickle.dumps(FMIError("fmi2DoStep", 3, ["[error] logStatusError: m"])))
    assert (err.function, err.status, err.messages) == ("fmi2DoStep", 3, ["[error] logStatusError: m"])
    assert str(err) == "fmi2DoStep returned error: [error] logStatusError: m"


def test_an_fmu_error_in_a_parallel_sweep_reaches_the_caller():
    """m0 = 0 passes the XML's bounds (min 0) but the FMU refuses it: the
    worker's FMIError, with the FMU's reason, not a broken process pool."""
    from seatfmu.fmu import FMIError

    with pytest.raises(FMIError, match="m0 = 0 kg must be positive"):
        sweep(presets.parameters(overrides={"m0": 0.0}), [0.025], [1.0, 2.0], workers=2, progress=False)
