"""The known answer before any claim (issue 28): the seat in closed loop with
the ideal skyhook (SeatController law 5, force_skyhook, on an ideal
actuator, damper_model = 3) against the exact linear response of the same
configuration, computed here independently from MODEL.md's equations.

The configuration makes the seat linear: friction off (FCD = 0), the stops
out of reach (beta = 1 m), C1A = C1B (one damping rate), a fixed damper
angle, the rigid load; the actuator is unlimited and without lag. The
skyhook acts on the velocity the controller reads (v_seat, the rigid load's
absolute velocity). In absolute coordinates, with s = j w,

    ms s^2 Z1 = -(K1A + s C1A sin^2 theta)(Z1 - Z0) + (Kc + s Cc)(Z2 - Z1) + F
    m0 s^2 Z2 = -(Kc + s Cc)(Z2 - Z1),   F = -c_sky s Z2 D(w)

and the transmissibility is Z2 / Z0. D is the co-simulation's own delay:
a Jacobi master hands the controller's output computed from the
velocity at t_(k-1) to the seat at t_k, held over the step:
D = exp(-j w 1.5 h) sinc(w h / 2). The floor samples reach the seat as
their linear interpolation (the input derivative), whose fundamental is
sinc^2(w h / 2) times theirs. With both modelled the closed loop must match
within 0.5 % (of the complex transmissibility) over 0.5 to 10 Hz (it does
to 2e-5); without the delay it would not (8 % off at 10 Hz with this c_sky),
which the test also checks."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from conftest import ROOT

EXAMPLES = ROOT / "examples"
sys.path.insert(0, str(EXAMPLES))
try:
    from closed_loop import closed_loop  # the plain fmpy master loop users copy
finally:
    sys.path.remove(str(EXAMPLES))

H = 1e-3
FREQUENCIES = np.array([0.5, 1.0, 2.0, 3.0, 5.0, 7.0, 10.0])  # multiples of 0.5 Hz: whole periods in 2 s
C_SKY = 1500.0
SEAT = {"damper_model": 3, "actuator_bandwidth": 0.0, "actuator_force_max": 1e6, "FCD": 0.0, "beta": 1.0,
        "C1A": 710.0, "C1B": 710.0, "damper_mount": 1, "theta": 1.1}
ISRI = {"ms": 15.0, "m0": 56.2, "K1A": 4900.0, "Kc": 70000.0, "Cc": 150.0}


def skyhook_transmissibility(w, delay_modelled=True, h=H):
    """Z2 / Z0 of the linear seat with the skyhook force on ms (communication step ``h``)."""
    p, s = ISRI, 1j * w
    suspension = p["K1A"] + s * SEAT["C1A"] * math.sin(SEAT["theta"]) ** 2
    cushion = p["Kc"] + s * p["Cc"]
    D = np.exp(-1j * w * 1.5 * h) * np.sinc(w * h / 2 / np.pi) if delay_modelled else 1.0
    # rows: ms, m0; unknowns Z1, Z2; right-hand side per unit Z0
    A = np.array([[p["ms"] * s * s + suspension + cushion, -cushion + C_SKY * s * D],
                  [-cushion, p["m0"] * s * s + cushion]])
    b = np.array([suspension, 0.0])
    return np.linalg.solve(A, b)[1]


def closed_loop_transmissibility():
    """The closed loop on a multisine floor (0.5 m/s2 at each frequency, the
    floor velocity starting at 0 with zero mean), the complex ratio of the
    seat's to the floor's acceleration at each frequency over 6-8 s (the
    slowest transient, about 2.6 1/s, has decayed to 2e-7)."""
    duration = 8.0
    t = np.arange(int(round(duration / H)) + 1) * H
    w = 2 * np.pi * FREQUENCIES
    a = 0.5 * np.cos(np.outer(t, w)).sum(axis=1)
    out = closed_loop(a[:-1], H, SEAT, {"law": 5, "c_sky": C_SKY}, outputs=("a_seat",), slope=np.diff(a) / H)
    t_out = t[1:]
    window = t_out >= duration - 2.0 - 1e-9
    tw = t_out[window][:-1]  # exactly 2 s of samples
    basis = np.column_stack([np.ones_like(tw)] + [f(wk * tw) for wk in w for f in (np.cos, np.sin)])
    coef, *_ = np.linalg.lstsq(basis, out["a_seat"][window][:-1], rcond=None)
    seat = coef[1::2] - 1j * coef[2::2]  # a_seat = Re(X exp(j w t)) with X = c - j s
    floor = 0.5 * np.sinc(w * H / 2 / np.pi) ** 2  # the interpolated floor's fundamental
    return seat / floor


@pytest.fixture(scope="module")
def measured():
    return closed_loop_transmissibility()


def test_ideal_skyhook_matches_the_exact_linear_response(measured):
    w = 2 * np.pi * FREQUENCIES
    exact = np.array([skyhook_transmissibility(wk) for wk in w])
    error = np.abs(measured - exact) / np.abs(exact)
    assert error.max() < 5e-3, dict(zip(FREQUENCIES, error))
    # the skyhook is doing something: against the passive seat's 1.7 at 1.4 Hz, no resonant peak
    assert np.abs(exact).max() < 1.05


def test_the_cosimulation_delay_is_what_the_comparison_needs(measured):
    """Without modelling the one-and-a-half-step delay the comparison misses
    by more than the tolerance at 10 Hz: the test can fail."""
    w = 2 * np.pi * FREQUENCIES[-1]
    assert abs(measured[-1] - skyhook_transmissibility(w, False)) / abs(skyhook_transmissibility(w, False)) > 5e-3
