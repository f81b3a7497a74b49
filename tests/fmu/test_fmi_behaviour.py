"""FMI 2.0 behaviour of the FMU: validation, state machine, bad input,
FMU state, reset and independence of instances. Calls go through the raw
C API (SeatFMU.dll) so that every status code is seen."""

import ctypes
import struct

import numpy as np
import pytest
from fmpy.fmi2 import FMU2Slave, fmi2Integer, fmi2Real, fmi2ValueReference
from fmpy.validation import validate_fmu

import seatfmu
from seatfmu import presets

OK, WARNING, DISCARD, ERROR = 0, 1, 2, 3


@pytest.fixture
def fmu(fmu_file):
    with seatfmu.SeatFMU(fmu_file, instance_name="behaviour") as f:
        yield f


def vr(fmu, name):
    return fmu.variables[name].valueReference


def set_real(fmu, name, value):
    return fmu.dll.fmi2SetReal(fmu.component, (fmi2ValueReference * 1)(vr(fmu, name)), 1, (fmi2Real * 1)(value))


def set_integer(fmu, name, value):
    return fmu.dll.fmi2SetInteger(fmu.component, (fmi2ValueReference * 1)(vr(fmu, name)), 1,
                                  (fmi2Integer * 1)(value))


def get_real(fmu, name):
    buf = (fmi2Real * 1)()
    status = fmu.dll.fmi2GetReal(fmu.component, (fmi2ValueReference * 1)(vr(fmu, name)), 1, buf)
    return status, buf[0]


def initialize(fmu, params=None):
    if params:
        fmu.set_parameters(params)
    assert fmu.dll.fmi2SetupExperiment(fmu.component, 0, 0.0, 0.0, 0, 0.0) == OK
    assert fmu.dll.fmi2EnterInitializationMode(fmu.component) == OK
    return fmu.dll.fmi2ExitInitializationMode(fmu.component)


def step_sine(fmu, t0, n, dt=1e-3, f=1.5, names=("a_seat", "travel", "a_suspension")):
    out = []
    for k in range(n):
        t = t0 + k * dt
        set_real(fmu, "a_floor", 4.0 * np.sin(2 * np.pi * f * t))
        assert fmu.dll.fmi2DoStep(fmu.component, t, dt, 1) == OK
        out.append([get_real(fmu, name)[1] for name in names])
    return np.array(out)


def discards(fmu):
    return " ".join(m for m in fmu.messages if m.startswith("[discard]"))


def assert_step_failed(fmu, t_start):
    """After a discarded step, FMI 2.0's stepFailed: the status queries
    answer, the time is the failed step's start, the getters work, and a
    further fmi2DoStep is refused until a state is restored."""
    dll, c = fmu.dll, fmu.component
    value, kind = fmi2Real(), ctypes.c_int(-1)
    assert dll.fmi2GetRealStatus(c, 2, ctypes.byref(value)) == OK  # fmi2LastSuccessfulTime
    assert value.value == t_start
    assert dll.fmi2GetStatus(c, 0, ctypes.byref(kind)) == OK and kind.value == DISCARD  # fmi2DoStepStatus
    flag = ctypes.c_int(7)
    assert dll.fmi2GetBooleanStatus(c, 3, ctypes.byref(flag)) == OK and flag.value == 0  # fmi2Terminated
    assert get_real(fmu, "a_seat")[0] == OK
    fmu.messages.clear()
    assert dll.fmi2DoStep(c, t_start, 1e-3, 1) == ERROR
    assert "fmi2DoStep is not allowed in state step failed" in errors(fmu)


def errors(fmu):
    return " | ".join(m for m in fmu.messages if m.startswith("[error]"))


def test_validate_fmu_finds_nothing(fmu_file):
    assert validate_fmu(str(fmu_file)) == []


def test_guid_mismatch_is_refused(fmu):
    from fmpy import extract

    d = extract(str(fmu.path))
    slave = FMU2Slave(guid="{00000000-0000-0000-0000-000000000000}", unzipDirectory=d,
                      modelIdentifier="SeatSuspension", instanceName="wrong")
    with pytest.raises(Exception, match="instantiate"):
        slave.instantiate()
    slave.freeLibrary()


def test_calls_in_wrong_states_are_errors(fmu):
    dll, c = fmu.dll, fmu.component
    assert dll.fmi2DoStep(c, 0.0, 1e-3, 1) == ERROR  # before initialisation
    assert "fmi2DoStep is not allowed in state instantiated" in errors(fmu)
    # in the error state only getters, reset and free work
    assert dll.fmi2EnterInitializationMode(c) == ERROR
    assert dll.fmi2Reset(c) == OK
    assert dll.fmi2ExitInitializationMode(c) == ERROR  # not in initialization mode
    assert dll.fmi2Reset(c) == OK
    assert initialize(fmu) == OK
    assert dll.fmi2Terminate(c) == OK
    assert dll.fmi2DoStep(c, 0.0, 1e-3, 1) == ERROR  # after terminate
    assert get_real(fmu, "a_seat")[0] == OK  # getters still answer in the error state
    assert dll.fmi2Reset(c) == OK
    assert initialize(fmu) == OK
    assert set_real(fmu, "m0", 70.0) == ERROR  # fixed parameters cannot change once running
    assert "fixed after initialization" in errors(fmu)


def test_step_with_wrong_time_or_size_is_refused(fmu):
    assert initialize(fmu) == OK
    assert fmu.dll.fmi2DoStep(fmu.component, 0.5, 1e-3, 1) == ERROR
    assert "differs from the FMU time" in errors(fmu)
    fmu.dll.fmi2Reset(fmu.component)
    assert initialize(fmu) == OK
    assert fmu.dll.fmi2DoStep(fmu.component, 0.0, -1e-3, 1) == ERROR


@pytest.mark.parametrize(
    "name,value,needle",
    [
        ("m0", -1.0, "m0 = -1"),
        ("ms", 0.0, "ms = 0"),
        ("Kc", float("nan"), "Kc = nan"),
        ("K1B_comp", -5.0, "K1B_comp = -5"),
        ("beta", 0.0, "beta = 0"),
        ("stiction_ratio", 0.5, "stiction_ratio = 0.5"),
        ("FCD", -1.0, "FCD = -1"),
        ("theta", 2.0, "theta = 2"),
        ("C1A", float("inf"), "C1A = inf"),
        ("rtol", 0.0, "rtol = 0"),
        ("driver", 7, "driver = 7"),
        ("damper_mount", 0, "damper_mount = 0"),
        ("max_internal_steps", 0, "max_internal_steps = 0"),
    ],
)
def test_bad_parameters_are_refused_by_name(fmu, name, value, needle):
    kind = fmu.variables[name].type
    status = set_real(fmu, name, value) if kind == "Real" else set_integer(fmu, name, value)
    assert status == OK  # stored; checked when initialisation ends
    assert initialize(fmu) == ERROR
    assert needle in errors(fmu)
    assert fmu.dll.fmi2DoStep(fmu.component, 0.0, 1e-3, 1) == ERROR  # and nothing runs


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf")])
def test_non_finite_input_is_refused_at_the_next_step(fmu, bad):
    assert initialize(fmu) == OK
    step_sine(fmu, 0.0, 10)
    assert set_real(fmu, "a_floor", bad) == OK
    assert fmu.dll.fmi2DoStep(fmu.component, 0.01, 1e-3, 1) == ERROR
    assert "a_floor" in errors(fmu) and "not finite" in errors(fmu)


def test_runaway_is_capped_with_a_reason(fmu):
    assert set_integer(fmu, "max_internal_steps", 20) == OK
    assert set_real(fmu, "rtol", 1e-12) == OK
    assert initialize(fmu) == OK
    set_real(fmu, "a_floor", 50.0)
    assert fmu.dll.fmi2DoStep(fmu.component, 0.0, 5.0, 1) == DISCARD
    assert "too many internal steps" in discards(fmu)
    assert_step_failed(fmu, 0.0)


def test_fmu_state_get_set_continues_bit_identically(fmu):
    dll, c = fmu.dll, fmu.component
    assert initialize(fmu, presets.parameters("isri", "two_dof")) == OK
    step_sine(fmu, 0.0, 700)
    state = ctypes.c_void_p()
    assert dll.fmi2GetFMUstate(c, ctypes.byref(state)) == OK
    first = step_sine(fmu, 0.7, 800)
    assert dll.fmi2SetFMUstate(c, state) == OK
    second = step_sine(fmu, 0.7, 800)
    assert np.array_equal(first, second)
    assert dll.fmi2FreeFMUstate(c, ctypes.byref(state)) == OK and not state.value


def serialize(fmu):
    dll, c = fmu.dll, fmu.component
    state = ctypes.c_void_p()
    assert dll.fmi2GetFMUstate(c, ctypes.byref(state)) == OK
    size = ctypes.c_size_t()
    assert dll.fmi2SerializedFMUstateSize(c, state, ctypes.byref(size)) == OK
    buf = (ctypes.c_char * size.value)()
    assert dll.fmi2SerializeFMUstate(c, state, buf, size) == OK
    dll.fmi2FreeFMUstate(c, ctypes.byref(state))
    return bytes(buf)


def deserialize_into(fmu, blob):
    dll, c = fmu.dll, fmu.component
    state = ctypes.c_void_p()
    status = dll.fmi2DeSerializeFMUstate(c, blob, len(blob), ctypes.byref(state))
    if status != OK:
        return status
    status = dll.fmi2SetFMUstate(c, state)
    dll.fmi2FreeFMUstate(c, ctypes.byref(state))
    return status


def test_serialized_state_continues_bit_identically_in_another_instance(fmu, fmu_file):
    assert initialize(fmu, presets.parameters("sifra", "one_dof")) == OK
    step_sine(fmu, 0.0, 900, f=1.2)
    blob = serialize(fmu)
    first = step_sine(fmu, 0.9, 600, f=1.2)
    with seatfmu.SeatFMU(fmu_file, instance_name="other") as other:
        assert deserialize_into(other, blob) == OK
        second = step_sine(other, 0.9, 600, f=1.2)
    assert np.array_equal(first, second)


def fnv1a(data: bytes) -> int:
    h = 14695981039346656037
    for byte in data:
        h = ((h ^ byte) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    return h


def test_corrupted_truncated_and_foreign_states_are_refused(fmu):
    assert initialize(fmu) == OK
    step_sine(fmu, 0.0, 100)
    blob = serialize(fmu)
    flipped = bytearray(blob)
    flipped[100] ^= 0x04
    assert deserialize_into(fmu, bytes(flipped)) == ERROR
    assert "checksum" in errors(fmu)
    fmu.dll.fmi2Reset(fmu.component)
    assert deserialize_into(fmu, blob[:-9]) == ERROR
    fmu.dll.fmi2Reset(fmu.component)
    # a newer layout version, with a valid checksum, is refused for its version
    newer = bytearray(blob)
    version = struct.unpack("<I", blob[8:12])[0] + 1
    newer[8:12] = struct.pack("<I", version)
    newer[-8:] = struct.pack("<Q", fnv1a(bytes(newer[:-8])))
    assert deserialize_into(fmu, bytes(newer)) == ERROR
    assert f"version {version}" in errors(fmu)
    fmu.dll.fmi2Reset(fmu.component)
    assert deserialize_into(fmu, b"\0" * len(blob)) == ERROR
    # the instance still works after the refusals
    fmu.dll.fmi2Reset(fmu.component)
    assert deserialize_into(fmu, blob) == OK
    step_sine(fmu, 0.1, 10)


def test_reset_gives_a_fresh_instance(fmu, fmu_file):
    t = np.arange(0, 3.0001, 1e-3)
    a = 5.0 * np.sin(2 * np.pi * 1.3 * t)
    p = presets.parameters("isri", "one_dof")
    fmu.simulate(t, 2 * a, params=presets.parameters("sifra"))  # leave some history behind
    after_reset = fmu.simulate(t, a, params=p, outputs=("a_seat", "travel", "stop_impacts"))
    with seatfmu.SeatFMU(fmu_file, instance_name="fresh") as fresh:
        new = fresh.simulate(t, a, params=p, outputs=("a_seat", "travel", "stop_impacts"))
    for k in new:
        assert np.array_equal(after_reset[k], new[k]), k


def test_two_instances_interleaved_equal_each_alone(fmu_file):
    params = [presets.parameters("isri", "rigid"), presets.parameters("sifra", "two_dof")]
    with seatfmu.SeatFMU(fmu_file, instance_name="a") as a, seatfmu.SeatFMU(fmu_file, instance_name="b") as b:
        for f, p in zip((a, b), params):
            assert initialize(f, p) == OK
        inter = {0: [], 1: []}
        for k in range(1500):
            for i, f in enumerate((a, b)):
                inter[i].append(step_sine(f, k * 1e-3, 1, f=1.1 + i)[0])
    for i, p in enumerate(params):
        with seatfmu.SeatFMU(fmu_file, instance_name="alone") as alone:
            assert initialize(alone, p) == OK
            assert np.array_equal(np.array(inter[i]), step_sine(alone, 0.0, 1500, f=1.1 + i))


def test_log_categories_are_honoured(fmu):
    dll, c = fmu.dll, fmu.component
    names = (ctypes.c_char_p * 1)(b"logEvents")
    assert dll.fmi2SetDebugLogging(c, 1, 1, names) == OK
    assert initialize(fmu) == OK
    step_sine(fmu, 0.0, 1500)
    events = [m for m in fmu.messages if "logEvents" in m]
    assert any("friction locked -> sliding" in m for m in events)
    assert not any("logSolver" in m for m in fmu.messages)
    fmu.messages.clear()
    assert dll.fmi2SetDebugLogging(c, 0, 0, None) == OK
    step_sine(fmu, 1.5, 500)
    assert not fmu.messages
    bad = (ctypes.c_char_p * 1)(b"logEverything")
    assert dll.fmi2SetDebugLogging(c, 1, 1, bad) == ERROR
    assert "unknown log category logEverything" in errors(fmu)


def test_higher_order_input_derivative_is_a_warning(fmu):
    assert initialize(fmu) == OK
    status = fmu.dll.fmi2SetRealInputDerivatives(
        fmu.component, (fmi2ValueReference * 1)(vr(fmu, "a_floor")), 1, (fmi2Integer * 1)(2), (fmi2Real * 1)(1.0))
    assert status == WARNING
    step_sine(fmu, 0.0, 5)  # still running


def test_unsupported_calls_answer_cleanly(fmu):
    assert initialize(fmu) == OK
    dll, c = fmu.dll, fmu.component
    value = fmi2Real()
    assert dll.fmi2GetRealStatus(c, 2, ctypes.byref(value)) == OK  # fmi2LastSuccessfulTime
    assert value.value == 0.0
    assert dll.fmi2CancelStep(c) == ERROR


def test_hard_input_with_tiny_tolerance_ends_with_a_reason(fmu):
    """A 1e6 m/s2 step in acceleration at rtol 1e-13: one long doStep ends at
    the default step cap with fmi2Discard and a message (bench/run.py measures
    how long that takes); a tolerance below the time resolution is discarded
    as such, not reported as a non-finite state."""
    assert set_real(fmu, "rtol", 1e-13) == OK and set_real(fmu, "atol", 1e-16) == OK
    assert initialize(fmu) == OK
    set_real(fmu, "a_floor", 1e6)
    assert fmu.dll.fmi2DoStep(fmu.component, 0.0, 1000.0, 1) == DISCARD
    assert "too many internal steps" in discards(fmu)
    assert_step_failed(fmu, 0.0)
    fmu.dll.fmi2Reset(fmu.component)
    assert set_real(fmu, "rtol", 1e-15) == OK and set_real(fmu, "atol", 1e-300) == OK
    assert initialize(fmu) == OK
    set_real(fmu, "a_floor", 1e6)
    assert fmu.dll.fmi2DoStep(fmu.component, 0.0, 1.0, 1) == DISCARD
    assert "below the time resolution" in discards(fmu)
    assert_step_failed(fmu, 0.0)


def test_importer_tolerance_only_tightens_rtol(fmu):
    """fmi2SetupExperiment's tolerance is used when tighter than rtol, never
    to loosen an rtol the user set: seen in how closely a long step follows
    a finely stepped run."""
    def long_step_error(rtol, tolerance):
        fmu.dll.fmi2Reset(fmu.component)
        set_real(fmu, "rtol", rtol)
        assert fmu.dll.fmi2SetupExperiment(fmu.component, tolerance is not None, tolerance or 0.0, 0.0, 0, 0.0) == OK
        assert fmu.dll.fmi2EnterInitializationMode(fmu.component) == OK
        assert fmu.dll.fmi2ExitInitializationMode(fmu.component) == OK
        set_real(fmu, "a_floor", 3.0)
        assert fmu.dll.fmi2DoStep(fmu.component, 0.0, 2.0, 1) == OK
        return get_real(fmu, "a_seat")[1], get_real(fmu, "rtol")[1]

    tight, _ = long_step_error(1e-11, None)
    loose, rtol = long_step_error(1e-3, None)
    assert abs(loose - tight) > 1e-7  # the tolerance matters for this step
    for rtol_set, tolerance in ((1e-11, 1e-3), (1e-3, 1e-11)):
        value, rtol = long_step_error(rtol_set, tolerance)
        assert rtol == rtol_set  # the parameter keeps its value
        assert abs(value - tight) < 1e-9, (rtol_set, tolerance)


def test_time_added_up_step_by_step_reaches_the_stop_time(fmu):
    """A master that adds 1 ms to its time 100000 times arrives at the
    100 s stop time a little late by rounding: the last step is accepted."""
    assert fmu.dll.fmi2SetupExperiment(fmu.component, 0, 0.0, 0.0, 1, 100.0) == OK
    assert fmu.dll.fmi2EnterInitializationMode(fmu.component) == OK
    assert fmu.dll.fmi2ExitInitializationMode(fmu.component) == OK
    t, h = 0.0, 1e-3
    for _ in range(100000):
        assert fmu.dll.fmi2DoStep(fmu.component, t, h, 1) == OK
        t += h
    assert t > 100.0  # the rounding this test is about
    assert fmu.dll.fmi2DoStep(fmu.component, t, 1.0, 1) == ERROR  # a real step past the stop time
    assert "past the stop time" in errors(fmu)


def test_body_model_on_the_rigid_load_is_warned(fmu):
    set_integer(fmu, "driver", 2)
    assert initialize(fmu) == WARNING
    assert any("rigid load" in m for m in fmu.messages if m.startswith("[warning]"))
    fmu.dll.fmi2Reset(fmu.component)
    assert initialize(fmu, presets.parameters("isri", "one_dof")) == OK


# ---- FMU state layout (version 2): header, FMI state, every parameter (Real
# then Integer, in the model description's order), experiment, solver, modes,
# input, checksum. The offsets follow from the model description.

def layout(fmu, blob):
    params = [v for v in fmu.model_description.modelVariables if v.causality == "parameter"]
    p = 60 + 8 * sum(v.type == "Real" for v in params) + 4 * sum(v.type != "Real" for v in params)
    n_states = (len(blob) - p - 120) // 8
    assert p + 120 + 8 * n_states == len(blob)
    y = p + 36
    modes = y + 8 * n_states + 24
    return {"travel": y, "travel_rate": y + 8, "stop": modes, "damper": modes + 4, "friction": modes + 8}


def resealed(blob, offset, fmt, value):
    edit = bytearray(blob)
    struct.pack_into(fmt, edit, offset, value)
    edit[-8:] = struct.pack("<Q", fnv1a(bytes(edit[:-8])))
    return bytes(edit)


@pytest.mark.parametrize("edits, needle", [
    ({"travel_rate": ("<d", 5.0)}, "friction locked while the travel rate is 5 m/s"),
    ({"friction": ("<i", 1), "travel_rate": ("<d", -0.1)}, "friction sliding up while the travel rate is -0.1"),
    ({"stop": ("<i", 1)}, "stop contact 1 does not agree with the travel 0 m"),
    ({"stop": ("<i", -1), "travel": ("<d", 0.01)}, "stop contact -1 does not agree"),
    ({"damper": ("<i", 1)}, "damper stage 1 does not agree"),
])
def test_restored_state_whose_modes_contradict_it_is_refused(fmu, fmu_file, edits, needle):
    """A blob resealed with a valid checksum but modes that contradict its
    state is refused for what is wrong (the integration would continue from
    nonsense); the intact blob restores."""
    assert initialize(fmu, presets.parameters("isri")) == OK
    set_real(fmu, "a_floor", 0.0)
    assert fmu.dll.fmi2DoStep(fmu.component, 0.0, 1e-3, 1) == OK  # at rest: locked, free travel, bleed
    blob = serialize(fmu)
    where = layout(fmu, blob)
    bad = blob
    for field, (fmt, value) in edits.items():
        bad = resealed(bad, where[field], fmt, value)
    with seatfmu.SeatFMU(fmu_file, instance_name="victim") as other:
        assert deserialize_into(other, bad) == ERROR
        assert needle in errors(other)
        other.dll.fmi2Reset(other.component)
        assert deserialize_into(other, blob) == OK


def test_declared_size_is_reported(fmu):
    assert initialize(fmu) == OK
    blob = serialize(fmu)
    bad = resealed(blob, 12, "<I", len(blob) + 8)
    assert deserialize_into(fmu, bad) == ERROR
    assert f"declares {len(blob) + 8} bytes in its header, expected {len(blob)}" in errors(fmu)
    fmu.dll.fmi2Reset(fmu.component)
    assert deserialize_into(fmu, blob + b"\0") == ERROR
    assert f"has {len(blob) + 1} bytes, expected {len(blob)}" in errors(fmu)


def test_max_internal_steps_is_a_bounded_work_budget(fmu):
    """The model description caps max_internal_steps (work, not wall-clock
    time, so results never depend on the machine); above the cap is refused
    by name, and a stiff runaway (Kc = 1e12 on m0 = 1 mg) at the cap ends
    the step with a reason instead of running for minutes."""
    cap = int(fmu.variables["max_internal_steps"].max)
    assert set_integer(fmu, "max_internal_steps", cap + 1) == OK
    assert initialize(fmu) == ERROR
    assert f"max_internal_steps = {cap + 1} is outside its range" in errors(fmu)
    fmu.dll.fmi2Reset(fmu.component)
    fmu.messages.clear()
    assert initialize(fmu, presets.parameters("isri", "two_dof", {"Kc": 1e12, "m0": 1e-6,
                                                                 "max_internal_steps": cap})) == OK
    set_real(fmu, "a_floor", 5.0)
    assert fmu.dll.fmi2DoStep(fmu.component, 0.0, 0.5, 1) == DISCARD
    assert "too many internal steps" in discards(fmu)
    assert_step_failed(fmu, 0.0)


# ---- freed handles (issue 10 item 8) ------------------------------------

FREED_HANDLES = r'''
import ctypes, sys
lib = ctypes.CDLL(sys.argv[1])
guid = sys.argv[2].encode()
LOGGER = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p)
ALLOC = ctypes.CFUNCTYPE(ctypes.c_void_p, ctypes.c_size_t, ctypes.c_size_t)
FREE = ctypes.CFUNCTYPE(None, ctypes.c_void_p)
class Callbacks(ctypes.Structure):
    _fields_ = [("logger", LOGGER), ("allocateMemory", ALLOC), ("freeMemory", FREE),
                ("stepFinished", ctypes.c_void_p), ("componentEnvironment", ctypes.c_void_p)]
libc = ctypes.CDLL(None)
libc.calloc.restype = ctypes.c_void_p
libc.calloc.argtypes = [ctypes.c_size_t, ctypes.c_size_t]
libc.free.argtypes = [ctypes.c_void_p]
cb = Callbacks(LOGGER(lambda *a: None), ALLOC(libc.calloc), FREE(libc.free), None, None)
lib.fmi2Instantiate.restype = ctypes.c_void_p
lib.fmi2Instantiate.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p,
                                ctypes.POINTER(Callbacks), ctypes.c_int, ctypes.c_int]
for f in ("fmi2FreeInstance", "fmi2Reset", "fmi2EnterInitializationMode", "fmi2GetFMUstate", "fmi2SetFMUstate",
          "fmi2FreeFMUstate", "fmi2SerializedFMUstateSize"):
    getattr(lib, f).argtypes = {"fmi2GetFMUstate": [ctypes.c_void_p, ctypes.POINTER(ctypes.c_void_p)],
                                "fmi2FreeFMUstate": [ctypes.c_void_p, ctypes.POINTER(ctypes.c_void_p)],
                                "fmi2SetFMUstate": [ctypes.c_void_p, ctypes.c_void_p],
                                "fmi2SerializedFMUstateSize": [ctypes.c_void_p, ctypes.c_void_p,
                                                               ctypes.POINTER(ctypes.c_size_t)]}.get(f, [ctypes.c_void_p])
def new():
    c = lib.fmi2Instantiate(b"x", 1, guid, b"", ctypes.byref(cb), 0, 0)
    assert c
    return c
results = []
a = new()
lib.fmi2FreeInstance(a)
lib.fmi2FreeInstance(a)                                 # double free of an instance
results.append(lib.fmi2Reset(a))                        # a call on a freed instance
results.append(lib.fmi2EnterInitializationMode(a))
b, keep = new(), new()
s = ctypes.c_void_p()
assert lib.fmi2GetFMUstate(b, ctypes.byref(s)) == 0
stale = ctypes.c_void_p(s.value)
assert lib.fmi2FreeFMUstate(b, ctypes.byref(s)) == 0
results.append(lib.fmi2FreeFMUstate(b, ctypes.byref(stale)))   # a state freed twice
lib.fmi2Reset(b)
s2 = ctypes.c_void_p()
assert lib.fmi2GetFMUstate(b, ctypes.byref(s2)) == 0
orphan = s2.value
lib.fmi2FreeInstance(b)                                  # frees its states too
results.append(lib.fmi2SetFMUstate(keep, orphan))        # a state of a freed instance
size = ctypes.c_size_t()
lib.fmi2Reset(keep)
results.append(lib.fmi2SerializedFMUstateSize(keep, orphan, ctypes.byref(size)))
lib.fmi2FreeInstance(keep)
print(results)
'''


def test_freed_handles_are_refused_without_reading_freed_memory(fmu_file, tmp_path):
    """Double fmi2FreeInstance, calls on a freed instance, a state freed
    twice and a state of a freed instance: every call refused or ignored,
    and AddressSanitizer (the library built with it) sees no read of freed
    memory: the checks look the handle up in the registry of live ones."""
    import subprocess
    import sys
    import zipfile

    from fmpy import read_model_description

    from conftest import require_tool

    gcc = require_tool("gcc", "gcc")
    with zipfile.ZipFile(fmu_file) as zf:
        zf.extractall(tmp_path / "fmu")
    md = read_model_description(str(tmp_path / "fmu"))
    src = tmp_path / "fmu" / "sources"
    sources = [str(src / f) for b in md.buildConfigurations for fs in b.sourceFileSets for f in fs.sourceFiles]
    lib = tmp_path / "asan.so"
    subprocess.run([gcc, "-std=c99", "-g", "-O1", "-fsanitize=address", "-fno-omit-frame-pointer", "-shared",
                    "-fPIC", "-pthread", f"-I{src}", *sources, "-o", str(lib), "-lm"], check=True)
    libasan = subprocess.run([gcc, "-print-file-name=libasan.so"], capture_output=True, text=True).stdout.strip()
    script = tmp_path / "freed.py"
    script.write_text(FREED_HANDLES)
    env = {"LD_PRELOAD": libasan, "ASAN_OPTIONS": "detect_leaks=0:halt_on_error=1:exitcode=86",
           "PATH": "/usr/bin:/bin"}
    run = subprocess.run([sys.executable, str(script), str(lib), md.guid], capture_output=True, text=True, env=env,
                         timeout=120)
    assert run.returncode == 0, run.stderr[-3000:]
    assert "AddressSanitizer" not in run.stderr
    assert run.stdout.strip() == str([ERROR] * 5)
