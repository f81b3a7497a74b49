"""The FMU against seatfmu.reference, the independent scipy implementation
of the same equations (event-located, rtol 1e-10), for every driver model
and both damper mounts, on sines across the laboratory range and on random
input; likewise a 3-mass body tree (driver = 4) with and without the contact
element. Measured agreement at the FMU's default tolerance (rtol 1e-6,
1 ms steps): transmissibility within about 3e-9 and time histories within
about 1e-8 of their peak; the tolerances below leave a wide margin and are
still far inside the 0.5 % the harnesses need."""

import numpy as np
import pytest

from conftest import fundamental_amplitude, sine_input
from seated_bodies import body_parameters
from seatfmu import presets, reference
from seatfmu.lab.excitation import gaussian_noise

OUTPUTS = ("a_seat", "a_suspension", "travel", "F_friction", "stop_impacts", "friction_locked")
CASES = [(d, s) for d in ("rigid", "one_dof", "two_dof") for s in ("isri", "sifra")]  # isri: variable angle
SINES = [(0.5, 0.0375), (1.5, 0.025), (3.0, 0.0125), (8.0, 0.0375)]


def assert_histories_agree(ref, out, rel=1e-6):
    for k in ("a_seat", "a_suspension", "travel"):
        scale = max(np.abs(ref[k]).max(), 1e-9)
        assert np.abs(ref[k] - out[k]).max() <= rel * scale, k
    assert np.array_equal(ref["stop_impacts"], out["stop_impacts"])


@pytest.mark.parametrize("driver,seat_name", CASES)
def test_sines_agree_with_reference(seat, driver, seat_name):
    p = presets.parameters(seat_name, driver)
    assert p["damper_mount"] == (2 if seat_name == "isri" else 1)  # variable_angle, fixed_angle
    for f, pp in SINES:
        t, a, da = sine_input(f, pp, 3.0, 1e-3)
        ref = reference.simulate(p, t, a, da)
        out = seat.simulate(t, a, da, params=p, outputs=OUTPUTS)
        assert_histories_agree(ref, out)
        last = t >= 2.0
        for k in ("a_seat", "a_suspension"):
            want = fundamental_amplitude(t[last], ref[k][last], f)
            assert fundamental_amplitude(t[last], out[k][last], f) == pytest.approx(want, rel=1e-5), (f, pp, k)
        # the lock-up case really locks, the others really slide
        assert (np.abs(out["travel"]).max() == 0.0) == (f == 0.5)


@pytest.mark.parametrize("driver,seat_name", CASES)
def test_random_input_agrees_with_reference(seat, driver, seat_name):
    p = presets.parameters(seat_name, driver)
    t, a = gaussian_noise("class2", 3.0, 1000.0, seed=7)
    t = np.append(t, t[-1] + 1e-3)
    ref = reference.simulate(p, t, a)  # input held over each step, as the FMU does without derivatives
    out = seat.simulate(t, a, params=p, outputs=OUTPUTS)
    assert_histories_agree(ref, out)
    assert np.array_equal(ref["friction_locked"][1:], out["friction_locked"][1:])
    # the run exercises lock-up and sliding
    assert 0 < out["friction_locked"].sum() < len(t)


def test_long_communication_steps_agree_with_reference(seat):
    """50 ms steps with a held input: the FMU's internal steps and switch
    location carry the accuracy, not the importer's step (measured: 1.2e-6
    of the peak seat acceleration, the integrator's rtol)."""
    p = presets.parameters("sifra", "two_dof")
    rng = np.random.default_rng(3)
    t = np.arange(0, 4.0001, 0.05)
    a = rng.normal(0, 6.0, len(t))
    ref = reference.simulate(p, t, a)
    out = seat.simulate(t, a, params=p, outputs=OUTPUTS)
    assert ref["stop_impacts"][-1] > 0
    assert_histories_agree(ref, out, rel=2e-5)


def test_stiction_and_asymmetric_stops_agree_with_reference(seat):
    """The non-preset corners of the model: static friction above sliding
    friction, and stops of different rates in extension and compression."""
    p = presets.parameters("isri", "rigid", {"stiction_ratio": 1.8, "K1B_ext": 60000.0, "K1B_comp": 25000.0})
    t, a, da = sine_input(1.3, 0.0375, 4.0, 1e-3)
    a = 3.0 * a  # hard enough to reach both stops
    da = 3.0 * da
    ref = reference.simulate(p, t, a, da)
    out = seat.simulate(t, a, da, params=p, outputs=OUTPUTS)
    assert ref["stop_impacts"][-1] >= 4
    assert np.any(ref["stop_contact"] > 0) and np.any(ref["stop_contact"] < 0)
    assert_histories_agree(ref, out)
    assert np.array_equal(ref["friction_locked"][1:], out["friction_locked"][1:])


# --------------------------------------------------------------------------
# the body tree (driver = 4): a 3-mass chain, and the same with the contact
# element in series with the cushion (tests/analysis/test_body_tree_analysis.py)
# --------------------------------------------------------------------------
TREE_OUTPUTS = OUTPUTS + ("a_body0", "a_body1", "a_body2", "a_body3", "body3_deflection", "cushion_deflection",
                          "contact_deflection")
TREE_CASES = [("chain", "isri"), ("contact", "sifra")]  # each body, each damper mount


def assert_tree_histories_agree(ref, out, rel=1e-6):
    assert_histories_agree(ref, out, rel)
    for k in ("a_body0", "a_body1", "a_body3", "body3_deflection", "cushion_deflection", "contact_deflection"):
        scale = max(np.abs(ref[k]).max(), 1e-9)
        assert np.abs(ref[k] - out[k]).max() <= rel * scale, k


@pytest.mark.parametrize("body,seat_name", TREE_CASES)
def test_body_tree_sines_agree_with_reference(seat, body, seat_name):
    p = body_parameters(body, seat_name)
    for f, pp in SINES:
        t, a, da = sine_input(f, pp, 3.0, 1e-3)
        ref = reference.simulate(p, t, a, da)
        out = seat.simulate(t, a, da, params=p, outputs=TREE_OUTPUTS)
        assert_tree_histories_agree(ref, out)
        last = t >= 2.0
        for k in ("a_seat", "a_suspension", "a_body0", "a_body3"):
            want = fundamental_amplitude(t[last], ref[k][last], f)
            assert fundamental_amplitude(t[last], out[k][last], f) == pytest.approx(want, rel=1e-5), (f, pp, k)
        assert (np.abs(out["travel"]).max() == 0.0) == (f == 0.5)
    if p["contact_k"] > 0:
        assert np.abs(ref["contact_deflection"]).max() > 0


@pytest.mark.parametrize("body,seat_name", TREE_CASES)
def test_body_tree_random_input_agrees_with_reference(seat, body, seat_name):
    p = body_parameters(body, seat_name)
    t, a = gaussian_noise("class2", 3.0, 1000.0, seed=7)
    t = np.append(t, t[-1] + 1e-3)
    ref = reference.simulate(p, t, a)
    out = seat.simulate(t, a, params=p, outputs=TREE_OUTPUTS)
    assert_tree_histories_agree(ref, out)
    assert np.array_equal(ref["friction_locked"][1:], out["friction_locked"][1:])
    assert 0 < out["friction_locked"].sum() < len(t)
