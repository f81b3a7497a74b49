"""The sine-sweep harness: extraction on a linear case with a known answer,
the steady-state criterion, break-away refinement, parallel runs."""

import numpy as np
import pytest

from conftest import linear_transmissibility
from seatfmu import presets
from seatfmu.lab.sweep import CONSISTENCY, SweepSettings, run_frequency, suspension_notes, sweep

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
            assert row["transmissibility_suspension"] == 1.0  # 1 - w^2 X / A with X exactly 0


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


class _Foreign:
    """Our FMU seen as another exporter's (both suspension outputs cross-checked),
    its travel output multiplied by ``travel_sign``."""

    foreign = True

    def __init__(self, fmu, travel_sign=1.0, provides=None):
        self.fmu, self.sign = fmu, travel_sign
        self.provides = fmu.provides if provides is None else frozenset(provides)

    def __getattr__(self, name):
        return getattr(self.fmu, name)

    def advance(self, *args):
        out = dict(self.fmu.advance(*args))
        out["travel"] = self.sign * out["travel"]
        return out


def _complex(row, quantity="suspension"):
    return row[f"transmissibility_{quantity}"] * np.exp(1j * np.radians(row[f"phase_{quantity}_deg"]))


def test_suspension_from_travel_is_the_acceleration_s_where_that_is_smooth(seat):
    """z1'' = z0'' + x1'' with x1 = z1 - z0: without friction a_suspension has
    no jumps, and 1 - w^2 X / A equals its own ratio in the same steady run
    (measured 4e-8 at 1 Hz, 8e-6 at 2.6 Hz, 200 samples a cycle; a run only
    steady to 1e-3 leaves a transient, whose fundamentals the two relate
    differently, 2e-4); travel of the other sign (z0 - z1) would give
    1 + w^2 X / A, 50-100 % away."""
    p = presets.parameters("isri", "rigid", {"FCD": 0.0})
    steady = SweepSettings(steady_tol=1e-8, max_time_s=120.0)
    for f in (1.0, 2.6):
        row = run_frequency(_Foreign(seat), p, f, 0.0125, steady)
        assert row["suspension_acceleration_difference"] < 1e-4, f
        assert suspension_notes([row], "travel") == []
        flipped = run_frequency(_Foreign(seat, -1.0), p, f, 0.0125)
        assert flipped["suspension_acceleration_difference"] > CONSISTENCY
        note = suspension_notes([row, flipped], "travel")
        assert len(note) == 1 and "disagree at 1 of 2 runs" in note[0] and "positive up" in note[0]


def test_suspension_from_travel_is_free_of_the_sampling_of_friction_jumps(seat):
    """With friction a_suspension jumps by 2 FCD / ms at each travel reversal;
    its sampled fundamental moved by 0.4 % from 200 to 800 samples a cycle at
    2.6 Hz, 12.5 mm. The travel's moves by 1.8e-5 (measured), within the
    steadiness criterion."""
    p = presets.parameters("isri")
    coarse = run_frequency(seat, p, 2.6, 0.0125, SweepSettings(samples_per_cycle=200))
    fine = run_frequency(seat, p, 2.6, 0.0125, SweepSettings(samples_per_cycle=800))
    assert not coarse["locked"]
    assert abs(_complex(coarse) / _complex(fine) - 1) < 2e-4
    acc = _Foreign(seat, provides=seat.provides - {"travel"})
    acc.foreign = False
    from_acc = run_frequency(acc, p, 2.6, 0.0125, SweepSettings(samples_per_cycle=200))
    assert abs(_complex(from_acc) / _complex(fine) - 1) > 2e-3  # the artefact the travel removes


def test_an_fmu_without_travel_falls_back_to_its_suspension_acceleration(seat):
    p = presets.parameters("isri", "rigid", {"FCD": 0.0})
    view = _Foreign(seat, provides=seat.provides - {"travel"})
    view.foreign = False
    row = run_frequency(view, p, 1.0, 0.0125)
    travel = run_frequency(seat, p, 1.0, 0.0125)
    assert abs(_complex(row) / _complex(travel) - 1) < 1e-4 and "suspension_acceleration_difference" not in row
    assert "no travel output" in suspension_notes([row], "a_suspension")[0]
    none = run_frequency(_Foreign(seat, provides={"a_seat"}), p, 1.0, 0.0125)
    assert np.isnan(none["transmissibility_suspension"]) and none["settled"]
