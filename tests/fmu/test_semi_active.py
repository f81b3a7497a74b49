"""The semi-active and active seat in the FMU (issue 28): damper_model 1
(passive) ignores the commands, the commands saturate and are counted and a
NaN is refused, the floor and seat velocities are the integrals of the
accelerations, the actuator's force acts at once (its declared direct
feedthrough) or through its first-order lag, stops at a stop and its
energy is the integral of its positive power; the MR damper is the modified
Bouc-Wen model with its coil lag."""

from __future__ import annotations

import ctypes
import math

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

import seatfmu

DT = 1e-3


@pytest.fixture(scope="module")
def unzipped(fmu_file):
    md = read_model_description(str(fmu_file))
    return md, extract(str(fmu_file)), {v.name: v.valueReference for v in md.modelVariables}


class Seat:
    """A raw FMI 2.0 instance stepped one communication point at a time."""

    def __init__(self, unzipped, reals=None, ints=None):
        self.md, d, self.vr = unzipped
        from fmpy.fmi2 import defaultCallbacks, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
        from fmpy.logging import addLoggerProxy

        self.messages = []

        def logger(env, instance, status, category, message):
            self.messages.append(message.decode(errors="replace"))

        self._logger = fmi2CallbackLoggerTYPE(logger)  # kept alive with the instance
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = self._logger
        self.callbacks.allocateMemory = defaultCallbacks.allocateMemory
        self.callbacks.freeMemory = defaultCallbacks.freeMemory
        addLoggerProxy(ctypes.byref(self.callbacks))  # fmpy's proxy formats the printf-style message
        self.s = FMU2Slave(guid=self.md.guid, unzipDirectory=d, modelIdentifier="SeatSuspension", instanceName="t")
        self.s.instantiate(loggingOn=False, callbacks=self.callbacks)
        self.s.setupExperiment(startTime=0.0)
        self.s.enterInitializationMode()
        for k, v in (reals or {}).items():
            self.s.setReal([self.vr[k]], [v])
        for k, v in (ints or {}).items():
            self.s.setInteger([self.vr[k]], [v])
        self.s.exitInitializationMode()
        self.t = 0.0

    def set(self, **inputs):
        for k, v in inputs.items():
            self.s.setReal([self.vr[k]], [v])

    def get(self, *names):
        return self.s.getReal([self.vr[n] for n in names])

    def count(self):
        return self.s.getInteger([self.vr["command_saturated"]])[0]

    def step(self, h=DT):
        self.s.doStep(self.t, h)
        self.t += h

    def close(self):
        self.s.terminate()
        self.s.freeInstance()


def real_outputs(md):
    return [v for v in md.modelVariables if v.causality == "output" and v.type == "Real"]


def run_sine(unzipped, reals=None, ints=None, commands=None, n=600, f=2.0, amp=0.012):
    """A floor displacement amp (1 - cos w t) (velocity and its mean 0 at the
    start); every Real output at every point."""
    seat = Seat(unzipped, reals, ints)
    names = [v.name for v in real_outputs(seat.md)]
    w = 2 * math.pi * f
    rows = []
    for k in range(n):
        seat.set(a_floor=amp * w * w * math.cos(w * seat.t), **(commands(seat) if commands else {}))
        seat.step()
        rows.append(seat.get(*names) + [seat.count()])
    seat.close()
    return dict(zip(names + ["command_saturated"], np.array(rows).T))


def test_passive_seat_ignores_the_commands(unzipped):
    """damper_model = 1 (the default): any command, in range or not, leaves
    every output bit for bit as without it, and nothing is counted."""
    plain = run_sine(unzipped)
    commanded = run_sine(unzipped, commands=lambda s: {"damper_command": 7.0, "actuator_force": -3e4})
    for name, values in plain.items():
        assert values.tobytes() == commanded[name].tobytes(), name
    assert commanded["command_saturated"][-1] == 0
    assert not np.any(plain["F_actuator"]) and not np.any(plain["actuator_energy"])


def test_floor_and_seat_velocities_are_the_integrals_of_the_accelerations(unzipped):
    """v_floor is the exact integral of the held floor input (a sine of
    velocity amplitude amp w); v_seat and v_suspension integrate a_seat and
    a_suspension (trapezoid over 1 ms: within 2e-3 of the range)."""
    out = run_sine(unzipped, n=1000)
    f, amp = 2.0, 0.012
    w = 2 * math.pi * f
    t = np.arange(1, 1001) * DT
    # a_floor held over each step: v_floor(t_k) = sum of a(t_i) dt
    held = np.cumsum(amp * w * w * np.cos(w * (t - DT))) * DT
    np.testing.assert_allclose(out["v_floor"], held, rtol=0, atol=1e-12)
    # (a_suspension jumps with the held input while friction locks; a_seat is smooth)
    integral = np.concatenate([[0.0], np.cumsum(0.5 * (out["a_seat"][1:] + out["a_seat"][:-1])) * DT]) + out["v_seat"][0]
    assert np.abs(integral - out["v_seat"]).max() < 1e-3 * np.ptp(out["v_seat"])
    np.testing.assert_array_equal(out["v_suspension"], out["v_floor"] + out["travel_velocity"])


def test_commands_saturate_are_counted_and_nan_is_refused(unzipped):
    """An MR command of 1.5 acts as 1 to the bit, and each step with it is
    counted; an actuator force beyond actuator_force_max acts as the limit.
    A NaN command fails the step with a message naming the input."""
    full = run_sine(unzipped, ints={"damper_model": 2}, commands=lambda s: {"damper_command": 1.0}, n=200)
    over = run_sine(unzipped, ints={"damper_model": 2}, commands=lambda s: {"damper_command": 1.5}, n=200)
    assert over["a_seat"].tobytes() == full["a_seat"].tobytes()
    assert full["command_saturated"][-1] == 0 and over["command_saturated"][-1] == 200
    limited = run_sine(unzipped, reals={"actuator_force_max": 50.0, "actuator_bandwidth": 0.0},
                       ints={"damper_model": 3}, commands=lambda s: {"actuator_force": 80.0}, n=100)
    assert limited["F_actuator"].max() == 50.0 and limited["command_saturated"][-1] == 100

    for name in ("damper_command", "actuator_force"):
        seat = Seat(unzipped, ints={"damper_model": 3})
        seat.set(**{name: float("nan")})
        with pytest.raises(Exception, match="fmi2DoStep"):
            seat.step()
        assert any(f"input {name} = nan at t = 0 s is not finite" in m for m in seat.messages), seat.messages


def test_actuator_force_acts_at_once_and_through_its_lag(unzipped):
    """Ideal actuator (bandwidth 0): a new force changes a_suspension before
    any step by exactly dF / ms (the direct feedthrough ModelStructure
    declares). With a bandwidth the force follows a step command as
    F (1 - exp(-2 pi f_bw t))."""
    ms = 15.0
    seat = Seat(unzipped, reals={"actuator_bandwidth": 0.0, "FCD": 0.0}, ints={"damper_model": 3})
    seat.set(a_floor=1.0)
    seat.step()
    (a0,) = seat.get("a_suspension")
    seat.set(actuator_force=30.0)
    a1, F = seat.get("a_suspension", "F_actuator")
    assert F == 30.0
    assert a1 - a0 == pytest.approx(30.0 / ms, rel=1e-12)
    seat.close()

    bw = 5.0
    seat = Seat(unzipped, reals={"actuator_bandwidth": bw}, ints={"damper_model": 3})
    seat.set(actuator_force=100.0)
    forces = []
    for _ in range(100):
        seat.step()
        forces.append(seat.get("F_actuator")[0])
    seat.close()
    t = np.arange(1, 101) * DT
    np.testing.assert_allclose(forces, 100.0 * (1 - np.exp(-2 * math.pi * bw * t)), rtol=1e-6, atol=1e-6)


def test_actuator_cannot_push_into_a_stop_and_its_energy_is_its_positive_work(unzipped):
    """A 300 N upward push drives the seat onto the extension stop, where the
    actuator (at the end of its stroke) fades out over actuator_stop_depth
    and the seat stays on the stop, held by what is left;
    actuator_energy is the integral of the positive part of actuator_power
    (trapezoid, 1e-3)."""
    seat = Seat(unzipped, reals={"actuator_bandwidth": 0.0}, ints={"damper_model": 3})
    beta = 0.0375
    rows = []
    for k in range(1500):
        seat.set(actuator_force=300.0 if k < 1000 else -100.0 * math.sin(2 * math.pi * 3 * k * DT))
        seat.step()
        rows.append(seat.get("travel", "F_actuator", "actuator_power", "actuator_energy", "travel_velocity"))
    seat.close()
    travel, F, P, E, v = np.array(rows).T
    depth = 0.002
    on_stop = travel > beta
    assert on_stop.any()
    fade = np.clip(1 - (travel - beta) / depth, 0, 1)
    np.testing.assert_allclose(F[on_stop & (np.arange(1500) < 1000)], (300.0 * fade)[on_stop & (np.arange(1500) < 1000)],
                               rtol=1e-12, atol=1e-9)
    assert np.all(F[(travel <= beta) & (np.arange(1500) < 1000)] == 300.0)
    np.testing.assert_array_equal(P, F * v)
    positive = np.maximum(P, 0.0)
    work = np.concatenate([[0.0], np.cumsum(0.5 * (positive[1:] + positive[:-1])) * DT]) + E[0]
    assert np.abs(work - E).max() < 1e-3 * E[-1]
    assert E[-1] > 0 and np.all(np.diff(E) >= 0)


SPENCER_1997 = {  # Spencer, Dyke, Sain and Carlson 1997, their Table 1, in SI (the FMU's start values)
    "c0a": 2100.0, "c0b": 350.0, "k0": 4690.0, "c1a": 28300.0, "c1b": 295.0, "k1": 500.0,
    "alpha_a": 14000.0, "alpha_b": 69500.0, "gamma": 3.63e6, "beta": 3.63e6, "A": 301.0, "n": 2, "eta": 190.0,
}


def bouc_wen_force(t, x, v, volts, scale):
    """The modified Bouc-Wen damper (Spencer et al. 1997, eqs. 10-15) under a
    prescribed motion x(t), v(t) and a coil input stepping to ``volts`` at
    t = 0, integrated independently of the FMU (scipy's LSODA, tight
    tolerances); the force at the times t."""
    from scipy.integrate import solve_ivp

    p = SPENCER_1997

    def rhs(time, s):
        y, z, u = s
        alpha, c0, c1 = p["alpha_a"] + p["alpha_b"] * u, p["c0a"] + p["c0b"] * u, p["c1a"] + p["c1b"] * u
        ydot = (alpha * z + c0 * v(time) + p["k0"] * (x(time) - y)) / (c0 + c1)
        r = v(time) - ydot
        zdot = -p["gamma"] * abs(r) * z * abs(z) ** (p["n"] - 1) - p["beta"] * r * abs(z) ** p["n"] + p["A"] * r
        return [ydot, zdot, -p["eta"] * (u - volts)]

    sol = solve_ivp(rhs, (0.0, t[-1]), [0.0, 0.0, 0.0], t_eval=t, method="LSODA", rtol=1e-10, atol=1e-13,
                    max_step=2e-4)
    y, z, u = sol.y
    c1 = p["c1a"] + p["c1b"] * u
    ydot = np.array([rhs(ti, si)[0] for ti, si in zip(t, sol.y.T)])
    return scale * (c1 * ydot + p["k1"] * x(t))


@pytest.mark.parametrize("command", [0.0, 1.0])
def test_mr_damper_is_the_modified_bouc_wen_model(unzipped, command):
    """Under a prescribed sine of the damper (Spencer et al.'s test: 2.5 Hz,
    here 1 cm) the FMU's axial MR force equals an independent integration of
    the modified Bouc-Wen equations, at zero and at full command (2.25 V,
    reached through the coil lag from 0). The motion is prescribed by a seat
    frame and load of 1e7 kg, which the damper cannot move (a relative error
    of ~1e-7), on a vertical damper axis."""
    f, X, n = 2.5, 0.01, 800
    w = 2 * math.pi * f
    seat = Seat(unzipped, reals={"ms": 1e7, "m0": 1e7, "FCD": 0.0, "theta": math.pi / 2},
                ints={"damper_model": 2, "damper_mount": 1})
    forces = []
    for k in range(n):
        t0 = k * DT
        a0, a1 = X * w * w * math.cos(w * t0), X * w * w * math.cos(w * (t0 + DT))
        seat.set(a_floor=a0, damper_command=command)
        seat.s.setRealInputDerivatives([seat.vr["a_floor"]], [1], [(a1 - a0) / DT])
        seat.step()
        forces.append(seat.get("F_damper_axial")[0])
    seat.close()
    t = np.arange(1, n + 1) * DT
    # the floor rises X (1 - cos w t) under a seat that stays put: the damper shortens by as much
    ref = bouc_wen_force(t, lambda s: -X * (1 - np.cos(w * s)), lambda s: -X * w * np.sin(w * s),
                         2.25 * command, 0.25)
    forces = np.array(forces)
    assert np.abs(forces - ref).max() < 2e-3 * np.ptp(ref)
    # the scale's claim (mr_force_scale): at 0.16 m/s peak, zero command about the passive damper's
    # 97 N (710 N s/m to 0.032 m/s, 592 beyond), full command about 3.5 times that
    passive = 710 * 0.032 + 592 * (X * w - 0.032)
    peak = np.abs(ref[400:]).max()
    assert 0.9 * passive < peak < 1.3 * passive if command == 0 else 3.0 * passive < peak < 4.0 * passive


@pytest.mark.parametrize("damper_model", [2, 3])
def test_serialised_state_carries_the_damper_states_commands_and_counts(unzipped, damper_model):
    """Saved mid-run (damper states, the commands as set, the floor velocity,
    the saturation count) and restored into a fresh instance, the run goes
    on bit for bit."""
    def drive(seat, k):
        w = 2 * math.pi * 1.7
        seat.set(a_floor=3.0 * math.cos(w * k * DT), damper_command=1.2 * abs(math.sin(5 * k * DT)),
                 actuator_force=600.0 * math.sin(3 * k * DT))
        seat.step()
        return seat.get("a_seat", "v_seat", "v_floor", "F_damper_axial", "actuator_energy") + [seat.count()]

    reals = {"actuator_force_max": 400.0}
    first = Seat(unzipped, reals, {"damper_model": damper_model})
    for k in range(300):
        drive(first, k)
    blob, t_saved = first.s.serializeFMUstate(first.s.getFMUstate()), first.t
    want = [drive(first, k) for k in range(300, 400)]
    first.close()
    second = Seat(unzipped, reals, {"damper_model": damper_model})
    second.s.setFMUstate(second.s.deSerializeFMUstate(blob))
    second.t = t_saved
    got = [drive(second, k) for k in range(300, 400)]
    second.close()
    assert np.array(got).tobytes() == np.array(want).tobytes()
    assert want[-1][-1] > 0  # saturations were counted before and after the save
