"""The FMU's physics against analytic limits and its own invariants."""

import numpy as np
import pytest

from conftest import fundamental_amplitude, linear_transmissibility, sine_input
from seatfmu import presets


def linear_params(driver):
    return presets.parameters(
        "isri", driver, {"FCD": 0.0, "C1B": 710.0, "damper_mount": "fixed_angle", "beta": 10.0}
    )


@pytest.mark.parametrize("driver", ["rigid", "one_dof", "two_dof"])
def test_linear_limit_matches_analytic_frequency_response(seat, driver):
    p = linear_params(driver)
    for f in (1.0, 2.0, 4.0):
        t, a, da = sine_input(f, 0.025, 8.0, 1e-3)
        out = seat.simulate(t, a, da, params=p, outputs=("a_seat", "stop_contact", "friction_locked"))
        tail = t > 6.0
        received = (2 * np.pi * f) ** 2 * 0.0125 * np.sinc(f * 1e-3) ** 2  # the interpolated input's fundamental
        measured = fundamental_amplitude(t[tail], out["a_seat"][tail], f) / received
        assert measured == pytest.approx(linear_transmissibility(p, f), rel=1e-5), (driver, f)
        assert not out["stop_contact"].any() and not out["friction_locked"][1:].any()


def test_static_equilibrium_stays_at_rest(seat):
    t = np.arange(0, 10.001, 0.01)
    for driver in ("rigid", "two_dof"):
        out = seat.simulate(t, np.zeros_like(t), params=presets.parameters("sifra", driver),
                            outputs=("a_seat", "travel", "cushion_deflection", "F_spring", "friction_locked"))
        for name in ("a_seat", "travel", "cushion_deflection", "F_spring"):
            assert np.all(out[name] == 0.0), name
        assert np.all(out["friction_locked"] == 1)


def test_locked_suspension_moves_exactly_with_the_floor(seat):
    # 0.5 Hz, 1.25 cm: the holding force stays far below FCD = 20 N.
    t, a, da = sine_input(0.5, 0.0125, 6.0, 1e-3)
    out = seat.simulate(t, a, da, params=presets.parameters("isri"),
                        outputs=("travel", "a_suspension", "friction_locked", "F_friction"))
    assert np.all(out["travel"] == 0.0)
    assert np.all(out["friction_locked"] == 1)
    # a_suspension after each step is the input at the end of that step
    floor_end = a[:-1] + da * np.diff(t)  # with chord slopes: the next sample, up to rounding
    np.testing.assert_allclose(out["a_suspension"][1:], floor_end, rtol=1e-12, atol=1e-12)
    assert np.abs(out["F_friction"]).max() < 20.0


def test_suspension_breaks_away_at_resonance(seat):
    t, a, da = sine_input(1.4, 0.025, 6.0, 1e-3)
    out = seat.simulate(t, a, da, params=presets.parameters("isri"), outputs=("travel", "friction_locked"))
    assert np.abs(out["travel"]).max() > 5e-3
    assert not out["friction_locked"][t > 3.0].all()


def blocky_input(dt, rms=2.0, block=0.05, duration=6.0, seed=1):
    """Random floor acceleration held constant over 50 ms blocks, sampled at dt:
    every communication step below sees exactly the same function of time."""
    rng = np.random.default_rng(seed)
    levels = rng.normal(0.0, rms, int(round(duration / block)))
    per = int(round(block / dt))
    t = np.arange(len(levels) * per + 1) * dt
    return t, np.repeat(levels, per)


@pytest.mark.parametrize("seat_name,driver,rms", [("isri", "rigid", 2.0), ("sifra", "two_dof", 6.0)])
def test_result_does_not_depend_on_communication_step(seat, seat_name, driver, rms):
    p = presets.parameters(seat_name, driver)
    names = ("a_seat", "travel", "stop_impacts", "friction_locked")
    runs = {}
    for dt in (0.5e-3, 5e-3, 50e-3):
        t, a = blocky_input(dt, rms)
        out = seat.simulate(t, a, params=p, outputs=names)
        stride = int(round(0.05 / dt))
        runs[dt] = {k: v[::stride] for k, v in out.items()}
    ref = runs[0.5e-3]
    # the runs cross every kind of switch: lock/slip, and at the larger input the stops
    assert np.count_nonzero(np.diff(ref["friction_locked"])) > 5
    assert ref["stop_impacts"][-1] > 0 or rms < 3
    for dt in (5e-3, 50e-3):
        for k in ("a_seat", "travel"):
            scale = np.abs(ref[k]).max()
            # default rtol 1e-6; measured spread about 5e-7 of the peak
            assert np.abs(runs[dt][k] - ref[k]).max() < 1e-5 * scale, (dt, k)
        assert np.array_equal(runs[dt]["stop_impacts"], ref["stop_impacts"])


def test_input_derivative_is_used(seat):
    """A ramp given as value + slope equals the same ramp resolved finely."""
    p = presets.parameters("isri")
    coarse_t = np.arange(0, 2.001, 0.1)
    slope = np.full(len(coarse_t), 3.0)
    coarse = seat.simulate(coarse_t, 3.0 * coarse_t, slope, params=p, outputs=("a_seat", "travel"))
    fine_t = np.arange(0, 2.0 + 1e-9, 0.1 / 64)
    fine = seat.simulate(fine_t, 3.0 * fine_t, np.full(len(fine_t), 3.0), params=p, outputs=("a_seat", "travel"))
    for k in ("a_seat", "travel"):
        np.testing.assert_allclose(coarse[k], fine[k][::64], atol=1e-5 * np.abs(fine[k]).max())
    held = seat.simulate(coarse_t, 3.0 * coarse_t, params=p, outputs=("a_seat",))
    assert np.abs(held["a_seat"] - coarse["a_seat"]).max() > 1e-2  # holding the value is visibly different


def test_changing_step_sizes_within_one_run(seat):
    """The importer may change the step every time (variable communication
    step size): random steps from 0.1 ms to 50 ms give the fine run's
    answer at the shared points."""
    p = presets.parameters("isri", "one_dof")
    t_fine, a_fine = blocky_input(0.5e-3, rms=4.0)
    fine = seat.simulate(t_fine, a_fine, params=p, outputs=("a_seat", "travel"))
    rng = np.random.default_rng(8)
    edges = [0.0]
    while edges[-1] < t_fine[-1] - 1e-12:
        block_end = (np.floor(edges[-1] / 0.05 + 1e-9) + 1) * 0.05  # never straddle an input block
        edges.append(min(edges[-1] + rng.uniform(1e-4, 5e-2), block_end))
    t = np.array(edges)
    a = a_fine[np.floor(t[:-1] / 0.5e-3 + 1e-9).astype(int)]  # the sample whose interval holds t
    out = seat.simulate(t, a, params=p, outputs=("a_seat", "travel"))
    idx = np.round(t / 0.5e-3).astype(int)
    on_grid = np.abs(idx * 0.5e-3 - t) < 1e-9
    assert on_grid.sum() > 100
    for k in ("a_seat", "travel"):
        ref = fine[k][idx[on_grid]]
        assert np.abs(out[k][on_grid] - ref).max() < 1e-5 * np.abs(fine[k]).max(), k
