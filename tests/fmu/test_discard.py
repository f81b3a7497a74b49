"""fmi2Discard on a step the integrator cannot finish, and masters that
retry it: one written here on the raw FMI calls, and the harness's own
(seatfmu.fmu.slave.SeatFMU.advance).

The stiff case: a 1 g m0 on a 1e9 N/m cushion (a numerical device, not a
seat: it puts a ~160 kHz mode into the model). The explicit integrator's
stable step is then set by that mode, so the work per communication step is
proportional to its length. Measured with logSolver (accepted + rejected
steps + mode switches, what max_internal_steps counts) over the 8 steps of
this input: every 10 ms step takes 4134..4166, every 5 ms step 2053..2092.
With max_internal_steps = 3000 every full step is discarded and every half
step fits, so a master that halves on Discard does exactly one halving per
step.

What a retry must give: the same result as a run that had made those shorter
steps in the first place, because restoring the state saved before the step
undoes the discarded attempt completely. So the retried run is compared
with a plain run (no budget) over the very communication points the retry
used, t_k and t_k + (t_{k+1} - t_k) / 2, bit for bit: the same FMI calls with
the same arguments. (Not with a grid k h / 2: 0.03 + 0.005 != 7 * 0.005 in
floating point, and on this stiff seat a communication point one ulp off
changes a_seat by ~1e-3 within the integrator's tolerance, which would test
the integrator, not the retry.)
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


def halves(t: np.ndarray) -> np.ndarray:
    """The communication points t with each step's midpoint, as computed by
    the masters here: t_k + (t_{k+1} - t_k) / 2."""
    mid = t[:-1] + (t[1:] - t[:-1]) / 2
    return np.column_stack((t[:-1], mid)).ravel().tolist() + [t[-1]]


def master_run(fmu, params, t, retry: bool):
    """A master loop on the raw calls over the communication points t: save
    the state before each step; on fmi2Discard (when retry) restore it and do
    the step as two halves, each retried the same way. Returns a_seat and
    the points the steps ended at, or the time of the first discarded step."""
    dll, c = fmu.dll, fmu.component
    fmu.start(params, A_FLOOR)
    state = ctypes.c_void_p()
    out, ends = [], []

    def step(t0, t1, depth=0):
        assert dll.fmi2GetFMUstate(c, ctypes.byref(state)) == OK
        assert dll.fmi2SetReal(c, vr(fmu, "a_floor"), 1, (fmi2Real * 1)(A_FLOOR)) == OK
        status = dll.fmi2DoStep(c, t0, t1 - t0, 0)
        if status == DISCARD and retry and depth < 10:
            assert dll.fmi2SetFMUstate(c, state) == OK
            mid = t0 + (t1 - t0) / 2
            return step(t0, mid, depth + 1) and step(mid, t1, depth + 1)
        assert status in (OK, DISCARD), fmu.messages[-1:]
        if status == OK:
            out.append(a_seat(fmu))
            ends.append(t1)
        return status == OK

    for t0, t1 in zip(t[:-1], t[1:]):
        if not step(t0, t1):
            return t0
    return np.array(out), ends


def test_plain_loop_is_discarded_into_step_failed(fmu):
    """The full step is discarded with the reason; the instance is in
    stepFailed at the step's start."""
    grid = np.arange(N_STEPS + 1) * H
    assert master_run(fmu, stiff(), grid, retry=False) == 0.0
    dll, c = fmu.dll, fmu.component
    assert any(m.startswith("[discard]") and "too many internal steps" in m for m in fmu.messages), fmu.messages
    t, kind = fmi2Real(), ctypes.c_int(-1)
    assert dll.fmi2GetRealStatus(c, LAST_SUCCESSFUL_TIME, ctypes.byref(t)) == OK and t.value == 0.0
    assert dll.fmi2GetStatus(c, DO_STEP_STATUS, ctypes.byref(kind)) == OK and kind.value == DISCARD
    assert dll.fmi2Terminate(c) == OK
    assert dll.fmi2Reset(c) == OK


def test_state_saved_in_step_failed_is_the_step_start(fmu):
    """FMI 2.0 allows fmi2GetFMUstate in stepFailed (a master saves, then
    goes back to an earlier state). The instance stays in stepFailed, still
    answers the status queries and terminates; the state saved there is the
    failed step's start as stepComplete, so restoring it and making the step
    as two halves gives what a plain run over those halves gives."""
    grid = np.arange(N_STEPS + 1) * H
    assert master_run(fmu, stiff(), grid, retry=False) == 0.0
    dll, c = fmu.dll, fmu.component
    state = ctypes.c_void_p()
    assert dll.fmi2GetFMUstate(c, ctypes.byref(state)) == OK, fmu.messages[-1:]
    t, kind = fmi2Real(), ctypes.c_int(-1)
    assert dll.fmi2GetRealStatus(c, LAST_SUCCESSFUL_TIME, ctypes.byref(t)) == OK and t.value == 0.0
    assert dll.fmi2GetStatus(c, DO_STEP_STATUS, ctypes.byref(kind)) == OK and kind.value == DISCARD
    assert dll.fmi2DoStep(c, 0.0, H / 2, 0) == ERROR  # still stepFailed: no step until a state is restored
    assert dll.fmi2SetFMUstate(c, state) == OK, fmu.messages[-1:]
    retried = []
    for t0, t1 in ((0.0, H / 2), (H / 2, H)):
        assert dll.fmi2SetReal(c, vr(fmu, "a_floor"), 1, (fmi2Real * 1)(A_FLOOR)) == OK
        assert dll.fmi2DoStep(c, t0, t1 - t0, 0) == OK, fmu.messages[-1:]
        retried.append(a_seat(fmu))
    assert dll.fmi2FreeFMUstate(c, ctypes.byref(state)) == OK
    plain, _ = master_run(fmu, stiff(None), [0.0, H / 2, H], retry=False)
    assert retried == plain.tolist()
    # a state saved in stepFailed, then terminated: both allowed
    assert master_run(fmu, stiff(), grid, retry=False) == 0.0
    assert dll.fmi2GetFMUstate(c, ctypes.byref(state)) == OK
    assert dll.fmi2Terminate(c) == OK


def test_master_that_halves_on_discard_equals_the_half_steps(fmu):
    """Every full step is discarded and retried as two halves (see the module
    docstring); the result is that of a plain run over those halves."""
    t = np.arange(N_STEPS + 1) * H
    retried, ends = master_run(fmu, stiff(), t, retry=True)
    discarded = [m for m in fmu.messages if m.startswith("[discard]")]
    assert len(discarded) == N_STEPS, discarded  # one per full step, none for a half
    assert ends == halves(t)[1:]
    plain, plain_ends = master_run(fmu, stiff(None), halves(t), retry=False)
    assert plain_ends == ends
    assert np.array_equal(retried, plain), np.max(np.abs(retried - plain))


@pytest.mark.parametrize("native", [False, True])
def test_harness_retries_a_discarded_step_in_halves(native):
    """The harness retries each discarded step in halves (its own midpoints,
    t_k + (t_{k+1} - t_k) / 2): the outputs at t equal those of a plain run
    over t and the midpoints, bit for bit."""
    t = np.arange(N_STEPS + 1) * H
    a = np.full(N_STEPS + 1, A_FLOOR)
    fine_t = np.array(halves(t))
    try:
        fmu = seatfmu.SeatFMU(native=native)
    except RuntimeError as e:
        pytest.skip(f"native loop not available: {e}")
    with fmu:
        out = fmu.simulate(t, a, params=stiff())
        assert any(m.startswith("[discard]") for m in fmu.messages)  # it did retry
        fine = fmu.simulate(fine_t, np.full(len(fine_t), A_FLOOR), params=stiff(None))
    assert fine_t[::2].tolist() == t.tolist()
    for name in out:
        assert np.array_equal(out[name], fine[name][::2]), (name, np.max(np.abs(out[name] - fine[name][::2])))


def test_harness_gives_up_after_bounded_halvings():
    with seatfmu.SeatFMU() as fmu:
        t = np.arange(3) * H
        with pytest.raises(FMIError) as info:
            fmu.simulate(t, np.full(3, A_FLOOR), params=stiff(1))
    text = str(info.value)
    assert "fmi2DoStep at t = 0 s" in text and "halved 10 times" in text
    assert "too many internal steps" in text


def test_sweep_completes_on_a_stiff_seat():
    """One sweep frequency on the stiff seat: steps are discarded and retried
    (10 ms steps, budget 1500: quarters fit), and the result is the plain
    run's (no budget, whole steps) as closely as the integrator itself can
    tell.

    The retried steps are quarters, the plain run's whole steps, so the two
    take different internal step sequences and are equal only within what
    the integrator resolves. That resolution is measured here, not assumed:
    two plain runs at rtol 1e-6 and 1e-9 are both answers the integrator may
    give, and their difference is its scatter on each number. A retry is one
    more such answer: it must differ from the plain run by no more than that
    scatter, within an order of magnitude (measured: at most 2.3 times it,
    on phase_seat_deg; the suspension's numbers agree to ~1e-10 relative,
    the seat's, from a_seat, which samples the ~160 kHz cushion mode, to
    ~1e-5). Where the scatter is zero (the input, integer counts) the
    numbers must be equal."""
    settings = sweep.SweepSettings(samples_per_cycle=50, ramp_cycles=1.0, min_cycles=3, max_time_s=3.0,
                                   steady_cycles=1, measure_cycles=1)
    with seatfmu.SeatFMU() as fmu:
        row = sweep.run_frequency(fmu, stiff(1500), 2.0, 1.0, settings)
        discarded = any(m.startswith("[discard]") and "discarded at" in m for m in fmu.messages)
        plain = sweep.run_frequency(fmu, stiff(None), 2.0, 1.0, settings)
        tight = sweep.run_frequency(fmu, dict(stiff(None), rtol=1e-9), 2.0, 1.0, settings)
    assert discarded
    for key, value in plain.items():
        if isinstance(value, float):
            scatter = abs(tight[key] - value)
            assert abs(row[key] - value) <= 10 * scatter + 1e-12 * max(1.0, abs(value)), (key, row[key], value,
                                                                                          scatter)
