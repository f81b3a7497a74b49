"""fmi2Discard on a step the integrator cannot finish, and masters that
retry it: one written here on the raw FMI calls, and the harness's own
(seatfmu.fmu.slave.SeatFMU.advance).

The stiff case: a 1 g m0 on a 1e9 N/m cushion. The explicit integrator's
stable step is then set by that ~160 kHz mode, so the work per communication
step grows with its length: a 10 ms step takes about 4100 internal attempts
(accepted and rejected, logged by logSolver), a 5 ms step about half. With
max_internal_steps = 3000 the full step is discarded and half steps are not.
"""

from __future__ import annotations

import ctypes

import numpy as np
import pytest
from fmpy.fmi2 import fmi2Real, fmi2ValueReference

import seatfmu
from seatfmu import presets
from seatfmu.fmu.slave import FMIError
from seatfmu.lab import sweep

OK, WARNING, DISCARD, ERROR = 0, 1, 2, 3
LAST_SUCCESSFUL_TIME, DO_STEP_STATUS = 2, 0
H, N_STEPS, A_FLOOR = 0.01, 8, 3.0
STIFF = {"Kc": 1e9, "m0": 1e-3}


def stiff(budget: int | None = 3000) -> dict:
    extra = dict(STIFF, **({"max_internal_steps": budget} if budget else {}))
    return presets.parameters("isri", "two_dof", extra)


@pytest.fixture
def fmu():
    with seatfmu.SeatFMU(native=False) as f:
        yield f


def vr(fmu, name):
    return (fmi2ValueReference * 1)(fmu.variables[name].valueReference)


def a_seat(fmu) -> float:
    out = (fmi2Real * 1)()
    assert fmu.dll.fmi2GetReal(fmu.component, vr(fmu, "a_seat"), 1, out) == OK
    return out[0]


def master_run(fmu, params, h, n, retry: bool):
    """A master loop on the raw calls: save the state before each step; on
    fmi2Discard (when retry) restore it and do the step as two halves, each
    retried the same way. Returns a_seat at t = h, 2h, ..., or the time of
    the first discarded step."""
    dll, c = fmu.dll, fmu.component
    fmu.start(params, A_FLOOR)
    state = ctypes.c_void_p()

    def step(t, dt, depth=0):
        assert dll.fmi2GetFMUstate(c, ctypes.byref(state)) == OK
        assert dll.fmi2SetReal(c, vr(fmu, "a_floor"), 1, (fmi2Real * 1)(A_FLOOR)) == OK
        status = dll.fmi2DoStep(c, t, dt, 0)
        if status == DISCARD and retry and depth < 10:
            assert dll.fmi2SetFMUstate(c, state) == OK
            return step(t, dt / 2, depth + 1) and step(t + dt / 2, dt / 2, depth + 1)
        assert status in (OK, DISCARD), fmu.messages[-1:]
        return status == OK

    out = []
    for k in range(n):
        if not step(k * h, h):
            return k * h
        out.append(a_seat(fmu))
    return np.array(out)


def test_plain_loop_is_discarded_into_step_failed(fmu):
    """The full step is discarded with the reason; the instance is in
    stepFailed at the step's start."""
    assert master_run(fmu, stiff(), H, N_STEPS, retry=False) == 0.0
    dll, c = fmu.dll, fmu.component
    assert any(m.startswith("[discard]") and "too many internal steps" in m for m in fmu.messages), fmu.messages
    t, kind = fmi2Real(), ctypes.c_int(-1)
    assert dll.fmi2GetRealStatus(c, LAST_SUCCESSFUL_TIME, ctypes.byref(t)) == OK and t.value == 0.0
    assert dll.fmi2GetStatus(c, DO_STEP_STATUS, ctypes.byref(kind)) == OK and kind.value == DISCARD
    assert dll.fmi2Terminate(c) == OK
    assert dll.fmi2Reset(c) == OK
    assert master_run(fmu, stiff(), H, N_STEPS, retry=False) == 0.0
    state = ctypes.c_void_p()  # refused (the FMU's choice, tests/fmi2_states.json), which is an error
    assert dll.fmi2GetFMUstate(c, ctypes.byref(state)) == ERROR
    assert "fmi2GetFMUstate is not allowed in state step failed" in fmu.messages[-1]


def test_master_that_halves_on_discard_matches_small_steps(fmu):
    retried = master_run(fmu, stiff(), H, N_STEPS, retry=True)
    fine = master_run(fmu, stiff(None), H / 2, 2 * N_STEPS, retry=False)[1::2]
    assert isinstance(retried, np.ndarray) and len(retried) == N_STEPS
    assert np.max(np.abs(retried - fine)) < 1e-6, np.max(np.abs(retried - fine))


@pytest.mark.parametrize("native", [False, True])
def test_harness_retries_a_discarded_step_in_halves(native):
    t = np.arange(N_STEPS + 1) * H
    a = np.full(N_STEPS + 1, A_FLOOR)
    fine_t = np.arange(2 * N_STEPS + 1) * (H / 2)
    try:
        fmu = seatfmu.SeatFMU(native=native)
    except RuntimeError as e:
        pytest.skip(f"native loop not available: {e}")
    with fmu:
        out = fmu.simulate(t, a, params=stiff())
        assert any(m.startswith("[discard]") for m in fmu.messages)  # it did retry
        fine = fmu.simulate(fine_t, np.full(len(fine_t), A_FLOOR), params=stiff(None))
    for name in out:
        assert np.max(np.abs(out[name] - fine[name][::2])) < 1e-6 * max(1.0, np.max(np.abs(fine[name]))), name


def test_harness_gives_up_after_bounded_halvings():
    with seatfmu.SeatFMU() as fmu:
        t = np.arange(3) * H
        with pytest.raises(FMIError) as info:
            fmu.simulate(t, np.full(3, A_FLOOR), params=stiff(1))
    text = str(info.value)
    assert "fmi2DoStep at t = 0 s" in text and "halved 10 times" in text
    assert "too many internal steps" in text


def test_sweep_completes_on_a_stiff_seat():
    """One sweep frequency on the stiff seat: steps are discarded and retried,
    and the transmissibility equals that of the same seat without a budget."""
    settings = sweep.SweepSettings(samples_per_cycle=50, ramp_cycles=1.0, min_cycles=3, max_time_s=3.0,
                                   steady_cycles=1, measure_cycles=1)
    with seatfmu.SeatFMU() as fmu:
        row = sweep.run_frequency(fmu, stiff(1500), 2.0, 1.0, settings)
        discarded = any(m.startswith("[discard]") and "discarded at" in m for m in fmu.messages)
        plain = sweep.run_frequency(fmu, stiff(None), 2.0, 1.0, settings)
    assert discarded
    # Not compared to 1e-6: the retried steps are halves, the plain run's are
    # whole, and on this stiff seat the integrator's own error (rtol) shows.
    for key, value in plain.items():
        if isinstance(value, float):
            assert abs(row[key] - value) <= 1e-3 * max(1.0, abs(value)), key
