"""Call-sequence fuzzing of the FMI 2.0 Co-Simulation API.

Hypothesis drives random sequences of raw FMI calls (random arguments, valid
and invalid value references, NaN/inf/huge/negative values, right and wrong
times, odd step sizes, FMU states and mutated serialised blobs, ...) against
one live instance per sequence, and checks every returned status against a
model of the FMI 2.0 co-simulation state machine kept in this file:

* a call not allowed in the current state (tests/fmi2_states.json, the one
  FMI state table, shared with tests/c/fmi_driver) returns fmi2Error and
  moves the instance to the error state;
* in the error state only getters, fmi2Reset and fmi2FreeInstance work (plus
  the FMU-state functions, logging control and output derivatives that FMI
  2.0 also allows there);
* a step the integrator cannot finish (extreme but legal settings) may
  return fmi2Discard: the instance is then in stepFailed at the step's start
  (fmi2LastSuccessfulTime), where fmi2DoStep is refused until a saved state
  is restored (or fmi2Reset / fmi2Terminate);
* parameter values are judged by their start, min and max in the model
  description (plus the few rules it cannot state, see BODY_TREE);
* fmi2Reset always returns to the instantiated state with the start values;
* a refused argument gives fmi2Error with a non-empty logged message;
* the process survives every sequence.

After every step two invariants look deeper: the FMU time equals the model's
(fmi2GetRealStatus), and the FMU state, serialised and restored into a second
instance, shows the same values in every getter (the state is complete). A
rule also rewinds to a saved state and checks that the run repeats bit for
bit, and blobs with fields overwritten behind a recomputed checksum are fed
to a third instance, which fmi2Reset must bring back to a working one.

The oracle is FMI 2.0 plus the FMU's documented choices: where it is
stricter than FMI 2.0 the model follows the FMU (the "fmu" entries of
tests/fmi2_states.json, and comments at the rules). The deviations it found are listed in KNOWN_DEVIATIONS: all fixed, each kept as a minimal
reproduction at the end of this file, and failing the fuzzer if they return.

Run time is bounded for CI (FUZZ_EXAMPLES x FUZZ_STEPS, about 20 s of CPU);
set SEATFMU_FUZZ_EXAMPLES / SEATFMU_FUZZ_STEPS to fuzz longer,
SEATFMU_FUZZ_RANDOM=1 to draw new sequences instead of the fixed ones and
SEATFMU_FUZZ_STRICT=0 to tolerate the known deviations while investigating. The
numbers of sequences and calls are printed by the last test of this file
(visible with -s or -rA).
"""

from __future__ import annotations

import copy
import ctypes
import functools
import json
import math
import os
import struct
import time
from collections import Counter
from pathlib import Path

import pytest
from fmpy import read_model_description
from fmpy.fmi2 import fmi2Boolean, fmi2Integer, fmi2Real, fmi2ValueReference
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st
from hypothesis.stateful import (
    RuleBasedStateMachine,
    initialize,
    invariant,
    precondition,
    rule,
    run_state_machine_as_test,
)

import seatfmu
from seatfmu import presets
from seatfmu.fmu import parameters
from conftest import TESTS

OK, WARNING, DISCARD, ERROR, FATAL, PENDING = range(6)
STATUS_NAMES = ["ok", "warning", "discard", "error", "fatal", "pending"]
CO_SIMULATION = 1
LAST_SUCCESSFUL_TIME, TERMINATED_KIND = 2, 3

INST, INIT, STEP, TERM, ERR = "instantiated", "initializationMode", "stepComplete", "terminated", "error"
FAILED = "stepFailed"  # fmi2DoStep returned fmi2Discard (FMI 2.0 stepFailed)
DO_STEP_STATUS = 0

FUZZ_EXAMPLES = int(os.environ.get("SEATFMU_FUZZ_EXAMPLES", "700"))
FUZZ_STEPS = int(os.environ.get("SEATFMU_FUZZ_STEPS", "60"))
FUZZ_RANDOM = os.environ.get("SEATFMU_FUZZ_RANDOM", "") not in ("", "0")
# The deviations in KNOWN_DEVIATIONS were found by this fuzzer and fixed, so
# by default they fail like anything else (SEATFMU_FUZZ_STRICT=1). Set it to
# 0, or to a comma-separated list of the names to fail on, to tolerate the
# others while investigating a regression.
_STRICT = os.environ.get("SEATFMU_FUZZ_STRICT", "1")
FUZZ_STRICT = set() if _STRICT in ("", "0") else {"*"} if _STRICT == "1" else set(_STRICT.split(","))


def strict(reason: str) -> bool:
    return "*" in FUZZ_STRICT or reason in FUZZ_STRICT


# Where each call is allowed: tests/fmi2_states.json, the FMI 2.0
# co-simulation table restricted to the states this FMU can be in ("fmi"),
# and where the FMU accepts fewer, its choice and the reason ("fmu", "why").
# The same file drives tests/c/fmi_driver's states scenario.
STATE_TABLE_FILE = TESTS / "fmi2_states.json"
_TABLE = json.loads(STATE_TABLE_FILE.read_text())
assert _TABLE["states"] == [INST, INIT, STEP, FAILED, TERM, ERR], _TABLE["states"]
_INSTANCE_FUNCTIONS = {name: e for name, e in _TABLE["functions"].items() if e["fmi"] is not None}
FMI_TABLE = {name: frozenset(e["fmi"]) for name, e in _INSTANCE_FUNCTIONS.items()}
ALLOWED = {name: frozenset(e.get("fmu", e["fmi"])) for name, e in _INSTANCE_FUNCTIONS.items()}
FMI_TABLE_DIFFERENCES = {name: e["why"] for name, e in _INSTANCE_FUNCTIONS.items() if "fmu" in e}

# FMU behaviour that contradicted FMI 2.0 or its documented choices, found by this fuzzer and
# since fixed; each keeps its minimal reproduction below as a regression test.
KNOWN_DEVIATIONS = {
    "tiny_first_step": "a first fmi2DoStep after initialisation shorter than ~1e-17 s leaves a step-size "
                       "proposal below the time resolution: every later normal step fails with fmi2Error",
    "unrestorable_state": "fmi2GetFMUstate succeeds on states that fmi2SetFMUstate and "
                          "fmi2DeSerializeFMUstate then refuse: a non-finite a_floor set in stepComplete (or "
                          "terminated/error), or the error state reached with invalid parameters",
    "negative_stop_time": "with stopTimeDefined and stopTime < -1 s, an fmi2DoStep that ends exactly on (or "
                          "within 1e-12 relative before) stopTime is refused as 'past the stop time'",
}

STATS: Counter = Counter()

# ---------------------------------------------------------------------------
# The interface, read from the FMU's modelDescription.xml
# ---------------------------------------------------------------------------

_MD = read_model_description(str(seatfmu.fmu_path()))
VARS = {v.name: v for v in _MD.modelVariables}
GUID = _MD.guid.encode()
REAL_VRS = sorted(v.valueReference for v in _MD.modelVariables if v.type == "Real")
INT_VRS = sorted(v.valueReference for v in _MD.modelVariables if v.type in ("Integer", "Enumeration"))
BOOL_VRS = sorted(v.valueReference for v in _MD.modelVariables if v.type == "Boolean")
INPUT_VR = VARS["a_floor"].valueReference
REAL_PARAMS = {v.valueReference: v.name for v in _MD.modelVariables if v.type == "Real" and v.causality == "parameter"}
INT_PARAMS = {v.valueReference: v.name for v in _MD.modelVariables
              if v.type in ("Integer", "Enumeration") and v.causality == "parameter"}
REAL_OUTPUTS = [v.valueReference for v in _MD.modelVariables if v.type == "Real" and v.causality == "output"]
START_REAL = {vr: float(VARS[n].start) for vr, n in REAL_PARAMS.items()}
START_REAL[INPUT_VR] = float(VARS["a_floor"].start)
START_INT = {vr: int(VARS[n].start) for vr, n in INT_PARAMS.items()}
ALL_VRS = sorted(set(REAL_VRS) | set(INT_VRS) | set(BOOL_VRS))
PRESETS = [presets.parameters(seat, driver) for seat in sorted(presets.SEATS) for driver in sorted(presets.DRIVERS)]
LOG_CATEGORIES = [c.name for c in _MD.logCategories]
ALWAYS_LOGGED = {"logStatusError", "logStatusWarning"}  # documented in modelDescription.xml


def bits(x: float) -> bytes:
    return struct.pack("<d", x)


def fnv1a(data: bytes) -> int:
    h = 14695981039346656037  # the FNV offset basis
    for byte in data:
        h = ((h ^ byte) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    return h


def with_checksum(blob: bytes) -> bytes:
    """The FMU state layout ends in the FNV-1a 64 of everything before it."""
    return blob[:-8] + struct.pack("<Q", fnv1a(blob[:-8]))


# ---------------------------------------------------------------------------
# Strategies: values tagged with what the FMU must make of them
#   good -- valid and harmless: the FMU must accept it and keep working
#   unk  -- legal or not depending on the rest (0 damping, 1e300 mass, ...):
#           any outcome is fine, as long as an error comes with a reason
#   bad  -- invalid for FMI or the documented parameter ranges: refused
# ---------------------------------------------------------------------------

NON_FINITE = st.sampled_from([math.nan, math.inf, -math.inf, -math.nan])
EXTREME = st.sampled_from([1e300, 1.7976931348623157e308, 1e-300, 5e-324, 1e30, 1e-30])


# What a parameter value means comes from the model description: its start
# value and its min/max (FMI 2.0: inclusive bounds). Outside them or not
# finite: bad. The start value, and values near it inside the bounds: good.
# On a bound, or far from the start: unk (the FMU may be stricter than the
# XML can say, e.g. a mass must be > 0; those rules live in the C core only).
# Rules the model must know beyond the XML:
BODY_TREE = parameters.codes("driver")["body_tree"]
#  - driver = body_tree: whether the tree is consistent (masses > 0 where
#    used, ...) is the C core's rule, so such a configuration may be refused
#    with a reason, or run; the body_* and contact_* parameters count only then.
#  - an Integer parameter with no max (max_internal_steps): a value below its
#    start may stop a step that the default would finish.


def _bounds(name: str) -> tuple[float | None, float | None]:
    v = VARS[name]
    return (float(v.min) if v.min is not None else None, float(v.max) if v.max is not None else None)


def classify_real(name: str, x: float) -> str:
    lo, hi = _bounds(name)
    start = float(VARS[name].start)
    if not math.isfinite(x) or (lo is not None and x < lo) or (hi is not None and x > hi):
        return "bad"
    if x == start:
        return "good"
    if x in (lo, hi):
        return "unk"
    near = 0.8 * start <= x <= 1.25 * start
    return "good" if near else "unk"


def classify_int(name: str, i: int) -> str:
    lo, hi = _bounds(name)
    if (lo is not None and i < lo) or (hi is not None and i > hi):
        return "bad"
    if name == "driver" and i == BODY_TREE:
        return "unk"
    if hi is None and i < int(VARS[name].start):
        return "unk"
    return "good"


@functools.lru_cache(maxsize=None)  # (a strategy per parameter, built once)
def real_param_value(name: str):
    lo, hi = _bounds(name)
    start = float(VARS[name].start)
    near = st.floats(0.8, 1.25).map(lambda f: start * f)
    values = [st.just(start), near, near, NON_FINITE, st.just(0.0), st.just(-0.0), EXTREME,
              st.floats(2.0, 1e6).map(lambda f: start * f), st.floats(5e-324, 1e308).map(lambda x: -x),
              st.floats(1e-3, 1e6)]
    for bound, sign in ((lo, -1.0), (hi, 1.0)):
        if bound is not None:  # on the bound, and just beyond it
            values += [st.just(bound), st.floats(1e-6, 1e6).map(lambda f, b=bound, s=sign: b + s * f * max(1.0, abs(b)))]
    return st.one_of(values).map(lambda x: (x, classify_real(name, x)))


@functools.lru_cache(maxsize=None)
def int_param_value(name: str):
    lo, hi = _bounds(name)
    start = int(VARS[name].start)
    if hi is not None:
        inside = st.integers(int(lo if lo is not None else -(2**31)), int(hi))
    else:
        inside = st.integers(start, 100 * max(start, 1))
    values = [inside, inside, ANY_I32, st.integers(-3, 8)]
    if lo is not None:
        values.append(st.integers(int(lo), start) if hi is None else st.just(int(lo)))
    return st.one_of(values).map(lambda i: (i, classify_int(name, i)))


INPUT_VALUE = st.one_of(
    st.floats(-20.0, 20.0).map(lambda x: (x, "good")),
    st.floats(-20.0, 20.0).map(lambda x: (x, "good")),
    st.floats(-20.0, 20.0).map(lambda x: (x, "good")),
    st.just((0.0, "good")),
    NON_FINITE.map(lambda x: (x, "bad")),
    EXTREME.map(lambda x: (x, "unk")),
    EXTREME.map(lambda x: (-x, "unk")),
    st.floats(-1e4, 1e4).map(lambda x: (x, "good" if abs(x) <= 50.0 else "unk")),
)

ANY_FLOAT = st.one_of(st.floats(allow_nan=True, allow_infinity=True), NON_FINITE, EXTREME,
                      st.sampled_from([0.0, -0.0, 1.0, -1.0]))
ANY_U32 = st.one_of(st.integers(0, 2**32 - 1), st.sampled_from([2**32 - 1, 2**31, 16, 99, 124, 199, 203, 213, 299,
                                                              301, 400, 1000]))
ANY_I32 = st.one_of(st.integers(-(2**31), 2**31 - 1), st.sampled_from([-(2**31), 2**31 - 1, -1, 0, 1, 2, 3, 4]))


VALUE_REFERENCE = st.one_of(st.sampled_from(ALL_VRS), st.sampled_from(ALL_VRS), ANY_U32)
REAL_SET_VR = st.one_of(st.sampled_from(list(REAL_PARAMS) + [INPUT_VR] * 6), VALUE_REFERENCE)
INT_SET_VR = st.one_of(st.sampled_from(list(INT_PARAMS)), VALUE_REFERENCE)

# ---------------------------------------------------------------------------
# The library, loaded once; instances are created raw per sequence
# ---------------------------------------------------------------------------

_LIB: dict = {}


def library() -> seatfmu.SeatFMU:
    """One SeatFMU supplies the loaded shared library and the logger
    callbacks (its .messages); each sequence instantiates its own component
    on that library and frees it at the end."""
    if "fmu" not in _LIB:
        _LIB["fmu"] = seatfmu.SeatFMU(instance_name="fuzz-library")
    return _LIB["fmu"]


@pytest.fixture(scope="module", autouse=True)
def _library_lifetime():
    yield
    fmu = _LIB.pop("fmu", None)
    if fmu is not None:
        fmu.close()


def fresh_model(logging_on: bool) -> dict:
    """The state of an instance right after fmi2Instantiate or fmi2Reset."""
    return {
        "state": INST,
        "t": 0.0,
        "t_start": 0.0,
        "start_good": True,
        "stop_defined": False,
        "t_stop": 0.0,
        "reals": dict(START_REAL),
        "ints": dict(START_INT),
        "ptag": {vr: "good" for vr in list(REAL_PARAMS) + list(INT_PARAMS)},
        "u_tag": "good",
        "du_set": False,
        "du_tag": "good",
        "fresh_solver": True,
        "poisoned": False,
        "trusted": True,  # every step so far ran under "good" conditions
        "log_on": {c: bool(logging_on) for c in LOG_CATEGORIES},
        "log_known": True,
    }


def saved_model(m: dict) -> dict:
    """What an FMU state saved now restores: in stepFailed, the failed step's
    start as stepComplete (the FMU's choice, tests/fmi2_states.json), from
    which the master retries."""
    snap = copy.deepcopy(m)
    if snap["state"] == FAILED:
        snap["state"] = STEP
    return snap


class FMIModel(RuleBasedStateMachine):
    """Random FMI call sequences on one instance, checked against the model."""

    def __init__(self):
        super().__init__()
        STATS["sequences"] += 1
        self.fmu = library()
        self.dll = self.fmu.dll
        self.c = None
        self.m = None
        self.logging_on = False
        self.handles: list = []  # [ctypes.c_void_p, snapshot of the model]
        self.blobs: list = []  # (bytes, snapshot)
        self.state_size = None
        self.checking = False  # inside an invariant

    # -- plumbing ---------------------------------------------------------

    def call(self, name, *args):
        STATS["calls"] += 1
        STATS["call:" + name] += 1
        if self.checking:
            STATS["calls by invariants"] += 1
        n0 = len(self.fmu.messages)
        started = time.perf_counter()
        status = getattr(self.dll, name)(*args)
        STATS["time:" + name] += time.perf_counter() - started
        self.new_messages = self.fmu.messages[n0:]
        if self.m is not None and self.m["log_known"]:  # debug messages only in enabled categories
            for msg in self.new_messages:
                if msg.startswith("[ok]"):
                    category = msg[len("[ok] "):].split(":", 1)[0]
                    assert category in LOG_CATEGORIES, msg
                    assert self.m["log_on"][category] or category in ALWAYS_LOGGED, f"logged while off: {msg}"
        return status

    def check_reason(self, name, status):
        """fmi2Error (and fmi2Warning) must come with a logged reason."""
        if status in (ERROR, FATAL):
            errors = [m for m in self.new_messages if m.startswith("[error]")]
            assert errors, f"{name} returned fmi2Error without logging a reason"
            assert all(m.split(": ", 1)[1].strip() for m in errors if ": " in m), errors
            assert all(": " in m for m in errors), errors
        if status == WARNING:
            assert any(m.startswith("[warning]") for m in self.new_messages), f"{name}: warning without a message"

    def expect(self, name, status, expected, *, tolerated=None):
        """Compare a status with the model's expectation. `expected` is one
        status or a set of them; `tolerated` maps other statuses to the name
        of the known deviation that explains them."""
        expected = {expected} if isinstance(expected, int) else set(expected)
        STATS[f"status:{STATUS_NAMES[status] if 0 <= status < 6 else status}"] += 1
        assert 0 <= status <= 3, f"{name} returned {status}: never fatal/pending in this FMU"
        self.check_reason(name, status)
        if status not in expected:
            if tolerated and status in tolerated and not strict(tolerated[status]):
                STATS["known deviation: " + tolerated[status]] += 1
                return status
            raise AssertionError(f"{name} in state {self.m['state']} returned {STATUS_NAMES[status]}, "
                                 f"expected {sorted(STATUS_NAMES[s] for s in expected)}")
        return status

    def allowed(self, name) -> bool:
        return self.m["state"] in ALLOWED[name]

    def refuse(self, name, status):
        """A call the model says is not allowed here: fmi2Error, error state,
        and the log says why."""
        self.expect(name, status, ERROR)
        if ALLOWED[name]:  # (functions never allowed say "not provided" instead)
            text = " ".join(self.new_messages)
            assert f"{name} is not allowed in state" in text, self.new_messages
        self.m["state"] = ERR

    def finish(self, name, status):
        """Common tail: an fmi2Error moves the instance to the error state."""
        if status == ERROR:
            self.m["state"] = ERR

    def all_good(self) -> bool:
        m = self.m
        return all(tag == "good" for tag in m["ptag"].values())

    def any_bad(self) -> bool:
        return any(tag == "bad" for tag in self.m["ptag"].values())

    @staticmethod
    def unrestorable(snap) -> bool:
        """Does the known deviation "unrestorable_state" apply to a state?"""
        if snap["state"] in (STEP, TERM, ERR) and snap["u_tag"] == "bad":
            return True
        return snap["state"] == ERR and (snap["u_tag"] != "good" or any(t != "good" for t in snap["ptag"].values()))

    def expect_restore(self, name, status, snap):
        """fmi2SetFMUstate / fmi2DeSerializeFMUstate of a state the FMU gave."""
        tolerated = {ERROR: "unrestorable_state"} if self.unrestorable(snap) else None
        return self.expect(name, status, OK, tolerated=tolerated)

    # -- start and end ------------------------------------------------------

    @initialize(logging_on=st.booleans(), bad_first=st.lists(st.sampled_from(["guid", "name", "type"]), max_size=2))
    def instantiate(self, logging_on, bad_first):
        for kind in bad_first:  # refused instantiations never give an instance
            name, fmu_type, guid = b"fuzz", CO_SIMULATION, GUID
            if kind == "guid":
                guid = b"{00000000-0000-0000-0000-000000000000}"
            elif kind == "name":
                name = b""
            else:
                fmu_type = 0  # Model Exchange
            STATS["calls"] += 1
            c = self.dll.fmi2Instantiate(name, fmu_type, guid, b"", ctypes.byref(self.fmu._callbacks), 0, 0)
            assert not c, f"fmi2Instantiate with a wrong {kind} returned an instance"
        self.fmu.messages.clear()
        STATS["calls"] += 1
        self.c = self.dll.fmi2Instantiate(b"fuzz", CO_SIMULATION, GUID, b"", ctypes.byref(self.fmu._callbacks), 0,
                                          1 if logging_on else 0)
        assert self.c, "fmi2Instantiate failed"
        STATS["calls"] += 1
        self.mirror = self.dll.fmi2Instantiate(b"fuzz-mirror", CO_SIMULATION, GUID, b"",
                                               ctypes.byref(self.fmu._callbacks), 0, 0)
        assert self.mirror
        self.logging_on = logging_on
        self.m = fresh_model(logging_on)
        assert self.dll.fmi2GetVersion() == b"2.0"
        assert self.dll.fmi2GetTypesPlatform() == b"default"

    def teardown(self):
        if self.c:
            for h in self.handles:
                if h[0].value:
                    self.dll.fmi2FreeFMUstate(self.c, ctypes.byref(h[0]))
            STATS["calls"] += 2
            self.dll.fmi2FreeInstance(self.c)
            self.dll.fmi2FreeInstance(self.mirror)
            self.c = self.mirror = None
        self.fmu.messages.clear()

    # -- invariants (only calls that are allowed, so they change nothing) ---

    @invariant()
    def time_is_the_models(self):
        if self.c is None or self.m["state"] not in (STEP, TERM, FAILED):
            return
        value = fmi2Real()
        self.checking = True
        status = self.call("fmi2GetRealStatus", self.c, LAST_SUCCESSFUL_TIME, ctypes.byref(value))
        self.checking = False
        self.expect("fmi2GetRealStatus", status, OK)
        assert bits(value.value) == bits(self.m["t"]), f"FMU time {value.value!r} != model time {self.m['t']!r}"

    @invariant()
    def every_state_is_restorable(self):
        """After every step: the FMU state, serialised and restored into a
        second instance, reproduces every value the getters show."""
        if self.c is None or not self.allowed("fmi2GetFMUstate"):
            return
        self.checking = True
        try:
            self._mirror()
        finally:
            self.checking = False

    def _mirror(self):
        saved, size = ctypes.c_void_p(), ctypes.c_size_t()
        self.expect("fmi2GetFMUstate", self.call("fmi2GetFMUstate", self.c, ctypes.byref(saved)), OK)
        self.expect("fmi2SerializedFMUstateSize",
                    self.call("fmi2SerializedFMUstateSize", self.c, saved, ctypes.byref(size)), OK)
        buf = (ctypes.c_char * size.value)()
        self.expect("fmi2SerializeFMUstate", self.call("fmi2SerializeFMUstate", self.c, saved, buf, size), OK)
        self.expect("fmi2FreeFMUstate", self.call("fmi2FreeFMUstate", self.c, ctypes.byref(saved)), OK)
        mirrored = ctypes.c_void_p()
        status = self.call("fmi2DeSerializeFMUstate", self.mirror, bytes(buf), size.value, ctypes.byref(mirrored))
        if self.expect_restore("fmi2DeSerializeFMUstate", status, saved_model(self.m)) != OK:
            return
        status = self.call("fmi2SetFMUstate", self.mirror, mirrored)
        self.expect("fmi2FreeFMUstate", self.call("fmi2FreeFMUstate", self.mirror, ctypes.byref(mirrored)), OK)
        if self.expect_restore("fmi2SetFMUstate", status, saved_model(self.m)) != OK:
            return
        STATS["states mirrored"] += 1
        if self.m["state"] not in ALLOWED["fmi2GetReal"]:
            return
        for name, ctype, vrs in (("fmi2GetReal", fmi2Real, REAL_VRS), ("fmi2GetInteger", fmi2Integer, INT_VRS),
                                 ("fmi2GetBoolean", fmi2Boolean, BOOL_VRS)):
            seen = []
            for c in (self.c, self.mirror):
                out = (ctype * len(vrs))()
                self.expect(name, self.call(name, c, (fmi2ValueReference * len(vrs))(*vrs), len(vrs), out), OK)
                seen.append(bytes(out))
            assert seen[0] == seen[1], f"{name}: the restored copy differs from the original"
        if self.m["state"] in (STEP, TERM):
            times = [fmi2Real(), fmi2Real()]
            for c, t in zip((self.c, self.mirror), times):
                self.expect("fmi2GetRealStatus", self.call("fmi2GetRealStatus", c, LAST_SUCCESSFUL_TIME,
                                                           ctypes.byref(t)), OK)
            assert bits(times[0].value) == bits(times[1].value)

    @invariant()
    def forget_messages(self):
        self.fmu.messages.clear()

    # -- lifecycle ----------------------------------------------------------

    @rule(tol_defined=st.booleans(),
          tol=st.one_of(st.floats(1e-9, 1e-3).map(lambda x: (x, "good")),
                        st.sampled_from([0.0, 1.0, 2.0, -1e-6, math.nan, math.inf]).map(lambda x: (x, "bad")),
                        st.sampled_from([1e-300, 5e-324, 0.5, 0.999999]).map(lambda x: (x, "unk"))),
          start=st.one_of(st.just((0.0, "good")), st.floats(-10.0, 10.0).map(lambda x: (x, "good")),
                          st.sampled_from([1e6, -1e6, 1e15, 1e300]).map(lambda x: (x, "unk")),
                          NON_FINITE.map(lambda x: (x, "bad"))),
          stop_defined=st.booleans(),
          stop_offset=st.one_of(st.floats(1e-3, 10.0), st.sampled_from([0.0, -1.0, math.inf, math.nan, -math.inf])))
    def setup_experiment(self, tol_defined, tol, start, stop_defined, stop_offset):
        (tol, tol_tag), (start, start_tag) = tol, start
        stop = start + stop_offset
        status = self.call("fmi2SetupExperiment", self.c, tol_defined, tol, start, stop_defined, stop)
        if not self.allowed("fmi2SetupExperiment"):
            return self.refuse("fmi2SetupExperiment", status)
        if start_tag == "bad" or (stop_defined and not stop >= start) or (tol_defined and tol_tag == "bad"):
            self.expect("fmi2SetupExperiment", status, ERROR)
        else:
            self.expect("fmi2SetupExperiment", status, OK)
            m = self.m
            m["t_start"], m["start_good"] = start, start_tag == "good"
            m["stop_defined"], m["t_stop"] = bool(stop_defined), stop
            # documented: the tolerance only tightens the integrator; the rtol
            # parameter keeps the value it was given
        self.finish("fmi2SetupExperiment", status)

    @rule()
    def enter_initialization_mode(self):
        status = self.call("fmi2EnterInitializationMode", self.c)
        if not self.allowed("fmi2EnterInitializationMode"):
            return self.refuse("fmi2EnterInitializationMode", status)
        self.expect("fmi2EnterInitializationMode", status, OK)
        self.m["state"] = INIT

    @rule()
    def exit_initialization_mode(self):
        status = self.call("fmi2ExitInitializationMode", self.c)
        if not self.allowed("fmi2ExitInitializationMode"):
            return self.refuse("fmi2ExitInitializationMode", status)
        m = self.m
        # documented: a body model left on the rigid load's m0 start value is a warning
        driver = m["ints"][VARS["driver"].valueReference]
        rigid_load = driver != 1 and m["reals"][VARS["m0"].valueReference] == float(VARS["m0"].start)
        success = {WARNING} if rigid_load else {OK}
        if driver == BODY_TREE:  # (whether the tree on m0 counts as a body model is the C core's choice)
            success = {OK, WARNING}
        if self.any_bad() or m["u_tag"] == "bad":
            self.expect("fmi2ExitInitializationMode", status, ERROR)
        elif self.all_good():
            self.expect("fmi2ExitInitializationMode", status, success)
        else:
            self.expect("fmi2ExitInitializationMode", status, success | {ERROR})
        if status in (OK, WARNING):
            m.update(state=STEP, t=m["t_start"], fresh_solver=True, poisoned=False,
                     trusted=self.all_good() and m["u_tag"] == "good" and m["start_good"])
        self.finish("fmi2ExitInitializationMode", status)

    @rule()
    def terminate(self):
        status = self.call("fmi2Terminate", self.c)
        if not self.allowed("fmi2Terminate"):
            return self.refuse("fmi2Terminate", status)
        self.expect("fmi2Terminate", status, OK)
        self.m["state"] = TERM

    @rule()
    def reset(self):
        status = self.call("fmi2Reset", self.c)
        self.expect("fmi2Reset", status, OK)  # from every state, always
        self.m = fresh_model(self.logging_on)

    @rule(on=st.booleans(),
          categories=st.one_of(st.just(None),
                               st.lists(st.one_of(st.sampled_from(LOG_CATEGORIES).map(str.encode),
                                                  st.sampled_from([b"", b"logEverything", b"LOGEVENTS", b"logCalls ",
                                                                   None]),
                                                  st.binary(min_size=1, max_size=12).filter(lambda b: b"\0" not in b)),
                                        max_size=4)),
          null_array=st.booleans())
    def set_debug_logging(self, on, categories, null_array):
        m = self.m
        if categories is None or len(categories) == 0:
            status = self.call("fmi2SetDebugLogging", self.c, on, 0, None)
            if not self.allowed("fmi2SetDebugLogging"):
                return self.refuse("fmi2SetDebugLogging", status)
            self.expect("fmi2SetDebugLogging", status, OK)
            m["log_on"] = {c: bool(on) for c in LOG_CATEGORIES}
            m["log_known"] = True
            return
        arr = (ctypes.c_char_p * len(categories))(*categories)
        status = self.call("fmi2SetDebugLogging", self.c, on, len(categories), None if null_array else arr)
        if not self.allowed("fmi2SetDebugLogging"):
            return self.refuse("fmi2SetDebugLogging", status)
        names = [c.decode("latin-1") if c is not None else None for c in categories]
        if null_array or any(n not in LOG_CATEGORIES for n in names):
            self.expect("fmi2SetDebugLogging", status, ERROR)
            m["log_known"] = False  # which categories changed before the bad one is not specified
        else:
            self.expect("fmi2SetDebugLogging", status, OK)
            for n in names:
                m["log_on"][n] = bool(on)
        self.finish("fmi2SetDebugLogging", status)

    # -- set and get ----------------------------------------------------------

    @rule(data=st.data(), n=st.integers(1, 3), null_array=st.integers(0, 15))
    def set_real(self, data, n, null_array):
        entries = []
        for _ in range(n):
            vr = data.draw(REAL_SET_VR, label="vr")
            if vr == INPUT_VR:
                value, tag = data.draw(INPUT_VALUE, label="a_floor")
            elif vr in REAL_PARAMS:
                value, tag = data.draw(real_param_value(REAL_PARAMS[vr]), label=REAL_PARAMS[vr])
            else:
                value, tag = data.draw(ANY_FLOAT, label="value"), "bad"
            entries.append((vr, value, tag))
        self._set_real(entries, null_array == 0)

    def _set_real(self, entries, null_array=False):
        n = len(entries)
        vrs = (fmi2ValueReference * n)(*[e[0] for e in entries])
        values = (fmi2Real * n)(*[e[1] for e in entries])
        if null_array:
            status = self.call("fmi2SetReal", self.c, None, n, None)
        else:
            status = self.call("fmi2SetReal", self.c, vrs, n, values)
        if not self.allowed("fmi2SetReal"):
            return self.refuse("fmi2SetReal", status)
        if null_array:
            self.expect("fmi2SetReal", status, ERROR)
            return self.finish("fmi2SetReal", status)
        m = self.m
        ok = True
        for vr, value, tag in entries:
            if vr == INPUT_VR:
                m["reals"][vr] = value
                m["u_tag"] = tag
            elif vr in REAL_PARAMS and m["state"] != STEP:  # fixed parameters: not after initialisation
                m["reals"][vr] = value
                m["ptag"][vr] = tag
            else:
                ok = False
                break
        self.expect("fmi2SetReal", status, self._set_expectation(ok, entries, REAL_PARAMS))
        self.finish("fmi2SetReal", status)

    @staticmethod
    def _set_expectation(ok, entries, params):
        """A value outside its declared bounds (or not finite) the FMU may
        refuse when it is set, or at fmi2ExitInitializationMode."""
        if not ok:
            return ERROR
        if any(vr in params and tag == "bad" for vr, _, tag in entries):
            return {OK, ERROR}
        return OK

    @rule(data=st.data(), n=st.integers(1, 3))
    def set_integer(self, data, n):
        entries = []
        for _ in range(n):
            vr = data.draw(INT_SET_VR, label="vr")
            if vr in INT_PARAMS:
                value, tag = data.draw(int_param_value(INT_PARAMS[vr]), label=INT_PARAMS[vr])
            else:
                value, tag = data.draw(ANY_I32, label="value"), "bad"
            entries.append((vr, value, tag))
        self._set_integer(entries)

    def _set_integer(self, entries):
        n = len(entries)
        status = self.call("fmi2SetInteger", self.c, (fmi2ValueReference * n)(*[e[0] for e in entries]), n,
                           (fmi2Integer * n)(*[e[1] for e in entries]))
        if not self.allowed("fmi2SetInteger"):
            return self.refuse("fmi2SetInteger", status)
        m = self.m
        ok = True
        for vr, value, tag in entries:
            if vr in INT_PARAMS and m["state"] != STEP:
                m["ints"][vr] = value
                m["ptag"][vr] = tag
            else:
                ok = False
                break
        self.expect("fmi2SetInteger", status, self._set_expectation(ok, entries, INT_PARAMS))
        self.finish("fmi2SetInteger", status)

    @rule(kind=st.sampled_from(["fmi2SetBoolean", "fmi2SetString", "fmi2GetString"]), n=st.integers(0, 2),
          vr=VALUE_REFERENCE)
    def no_such_variables(self, kind, n, vr):
        """The FMU has no settable Boolean and no String variables."""
        vrs = (fmi2ValueReference * max(n, 1))(*([vr] * max(n, 1)))
        if kind == "fmi2SetBoolean":
            values = (fmi2Boolean * max(n, 1))()
        elif kind == "fmi2SetString":
            values = (ctypes.c_char_p * max(n, 1))(*([b"x"] * max(n, 1)))
        else:
            values = (ctypes.c_char_p * max(n, 1))()
        status = self.call(kind, self.c, vrs, n, values)
        if not self.allowed(kind):
            return self.refuse(kind, status)
        self.expect(kind, status, OK if n == 0 else ERROR)
        self.finish(kind, status)

    def _get(self, name, ctype, known, vrs, null_array):
        n = len(vrs)
        buf = (ctype * max(n, 1))()
        if null_array:
            status = self.call(name, self.c, None, n, None)
        else:
            status = self.call(name, self.c, (fmi2ValueReference * max(n, 1))(*(vrs or [0])), n, buf)
        if not self.allowed(name):
            self.refuse(name, status)
            return None, None
        if null_array:
            self.expect(name, status, ERROR if n else OK)
        else:
            self.expect(name, status, OK if all(v in known for v in vrs) else ERROR)
        self.finish(name, status)
        return status, buf

    @rule(vrs=st.lists(st.one_of(st.sampled_from(REAL_VRS), VALUE_REFERENCE), max_size=6),
          null_array=st.integers(0, 20))
    def get_real(self, vrs, null_array):
        state = self.m["state"]
        status, buf = self._get("fmi2GetReal", fmi2Real, set(REAL_VRS), vrs, null_array == 0 and vrs)
        if status != OK or null_array == 0:
            return
        m = self.m
        for i, vr in enumerate(vrs):
            tracked = m["reals"].get(vr)
            if tracked is not None and state != ERR:
                assert bits(buf[i]) == bits(tracked), f"GetReal({vr}) = {buf[i]!r}, set {tracked!r}"
            if (vr in REAL_OUTPUTS and state in (STEP, TERM, FAILED) and m["trusted"] and m["u_tag"] == "good"):
                assert math.isfinite(buf[i]), f"output {vr} = {buf[i]!r} after well-conditioned steps"

    @rule(vrs=st.lists(st.one_of(st.sampled_from(INT_VRS), VALUE_REFERENCE), max_size=6),
          null_array=st.integers(0, 20))
    def get_integer(self, vrs, null_array):
        state = self.m["state"]
        status, buf = self._get("fmi2GetInteger", fmi2Integer, set(INT_VRS), vrs, null_array == 0 and vrs)
        if status != OK or null_array == 0:
            return
        for i, vr in enumerate(vrs):
            tracked = self.m["ints"].get(vr)
            if tracked is not None and state != ERR:
                assert buf[i] == tracked, f"GetInteger({vr}) = {buf[i]}, set {tracked}"

    @rule(vrs=st.lists(st.one_of(st.sampled_from(BOOL_VRS), VALUE_REFERENCE), max_size=4),
          null_array=st.integers(0, 20))
    def get_boolean(self, vrs, null_array):
        status, buf = self._get("fmi2GetBoolean", fmi2Boolean, set(BOOL_VRS), vrs, null_array == 0 and vrs)
        if status == OK and null_array != 0:
            assert all(buf[i] in (0, 1) for i in range(len(vrs)))

    # -- the ordinary paths, so that sequences also get deep into a run ------

    @rule(preset=st.sampled_from(PRESETS), reset_first=st.booleans(), tol_defined=st.booleans(),
          tol=st.floats(1e-8, 1e-4), start=st.one_of(st.just(0.0), st.floats(-5.0, 5.0)), stop_defined=st.booleans(),
          stop_after=st.sampled_from([0.002, 0.05, 0.5, 5.0]), u=st.floats(-10.0, 10.0))
    def start_simulation(self, preset, reset_first, tol_defined, tol, start, stop_defined, stop_after, u):
        """Reset, set up, apply a parameter preset, initialise -- each call
        checked like any other."""
        if reset_first or self.m["state"] != INST:
            self.reset()
        self.setup_experiment(tol_defined, (tol, "good"), (start, "good"), stop_defined, stop_after)
        self.enter_initialization_mode()
        reals = [(VARS[k].valueReference, float(v), "good") for k, v in preset.items() if VARS[k].type == "Real"]
        self._set_real(reals + [(INPUT_VR, u, "good")])
        self._set_integer([(VARS[k].valueReference, int(v), "good") for k, v in preset.items()
                           if VARS[k].type == "Integer"])
        self.exit_initialization_mode()

    @rule(preset=st.sampled_from(PRESETS), budget=st.integers(1, 3), h=st.sampled_from([0.2, 0.5, 1.0]),
          u=st.sampled_from([-8.0, 3.0, 10.0]))
    def run_out_of_budget(self, preset, budget, h, u):
        """A run whose internal-step budget (max_internal_steps) cannot cover
        a long step: fmi2Discard, and the instance in stepFailed -- so that
        the other rules get to call everything there."""
        self.start_simulation(preset, True, False, 1e-6, 0.0, False, 5.0, u)
        vr = VARS["max_internal_steps"].valueReference
        if self.m["state"] != INIT:  # (exit_initialization_mode already ran: redo with the budget)
            self.reset()
        self.enter_initialization_mode()
        reals = [(VARS[k].valueReference, float(v), "good") for k, v in preset.items() if VARS[k].type == "Real"]
        self._set_real(reals + [(INPUT_VR, u, "good")])
        self._set_integer([(VARS[k].valueReference, int(v), "good") for k, v in preset.items()
                           if VARS[k].type == "Integer"] + [(vr, budget, "unk")])
        self.exit_initialization_mode()
        if self.m["state"] != STEP:
            return
        self.do_step("exact", (h, "good"), 1, True, (0.0, "good"))
        # a step of 0.2 s or more from rest with a 3 m/s2 floor takes more than 3 internal steps
        assert self.m["state"] == FAILED, f"a {h} s step with max_internal_steps = {budget} was not discarded"

    @precondition(lambda self: self.m is not None and self.m["state"] == STEP)
    @rule(n=st.integers(1, 60), h=st.sampled_from([1e-3, 1e-3, 2e-3, 5e-3, 0.02, 0.05]),
          amp=st.floats(0.0, 20.0), f=st.floats(0.5, 8.0), slopes=st.booleans())
    def step_normally(self, n, h, amp, f, slopes):
        """A run of ordinary steps with a sine input (and its slope)."""
        for _ in range(n):
            t = self.m["t"]
            w = 2 * math.pi * f
            self._set_real([(INPUT_VR, amp * math.sin(w * t), "good")])
            if slopes:
                self.set_real_input_derivatives([(INPUT_VR, 1, (amp * w * math.cos(w * t), "good"))])
            self.do_step("exact", (h, "good"), 1, True, (0.0, "good"))
            if self.m["state"] != STEP:
                break

    def _record_steps(self, n, h, amp, f):
        """n steps with a sine input; every status and output, as bytes."""
        record = []
        for _ in range(n):
            t = self.m["t"]
            self._set_real([(INPUT_VR, amp * math.sin(2 * math.pi * f * t), "good")])
            status = self.call("fmi2DoStep", self.c, t, h, 0)
            record.append(status)
            # judge the status with the model (do_step's rules), without calling again
            self._judge_step(status, t, t, h, "good", "exact")
            if status != OK:
                break
            reals = (fmi2Real * len(REAL_OUTPUTS))()
            ints = (fmi2Integer * len(INT_VRS))()
            flags = (fmi2Boolean * len(BOOL_VRS))()
            for name, vrs, buf in (("fmi2GetReal", REAL_OUTPUTS, reals), ("fmi2GetInteger", INT_VRS, ints),
                                   ("fmi2GetBoolean", BOOL_VRS, flags)):
                self.expect(name, self.call(name, self.c, (fmi2ValueReference * len(vrs))(*vrs), len(vrs), buf), OK)
                record.append(bytes(buf))
        return record

    @precondition(lambda self: self.m is not None and self.m["state"] == STEP)
    @rule(n=st.integers(1, 40), h=st.sampled_from([1e-3, 5e-3, 0.02]), amp=st.floats(0.0, 20.0),
          f=st.floats(0.5, 8.0), via_blob=st.booleans())
    def rewind_and_compare(self, n, h, amp, f, via_blob):
        """From wherever the sequence got to: save the FMU state (or its
        serialised bytes), run, restore, run again: the same statuses and
        bit-identical outputs."""
        saved = ctypes.c_void_p()
        self.expect("fmi2GetFMUstate", self.call("fmi2GetFMUstate", self.c, ctypes.byref(saved)), OK)
        snap = copy.deepcopy(self.m)
        if via_blob:
            size = ctypes.c_size_t()
            self.expect("fmi2SerializedFMUstateSize",
                        self.call("fmi2SerializedFMUstateSize", self.c, saved, ctypes.byref(size)), OK)
            buf = (ctypes.c_char * size.value)()
            self.expect("fmi2SerializeFMUstate", self.call("fmi2SerializeFMUstate", self.c, saved, buf, size), OK)
            self.expect("fmi2FreeFMUstate", self.call("fmi2FreeFMUstate", self.c, ctypes.byref(saved)), OK)
            blob = bytes(buf)
        first = self._record_steps(n, h, amp, f)
        if via_blob:
            status = self.call("fmi2DeSerializeFMUstate", self.c, blob, len(blob), ctypes.byref(saved))
            if self.expect_restore("fmi2DeSerializeFMUstate", status, snap) != OK:
                self.m["state"] = ERR
                return
        status = self.call("fmi2SetFMUstate", self.c, saved)
        if self.expect_restore("fmi2SetFMUstate", status, snap) != OK:
            self.m["state"] = ERR
            self.expect("fmi2FreeFMUstate", self.call("fmi2FreeFMUstate", self.c, ctypes.byref(saved)), OK)
            return
        log_on, log_known = self.m["log_on"], self.m["log_known"]
        self.m = snap
        self.m["log_on"], self.m["log_known"] = log_on, log_known
        second = self._record_steps(n, h, amp, f)
        self.expect("fmi2FreeFMUstate", self.call("fmi2FreeFMUstate", self.c, ctypes.byref(saved)), OK)
        assert first == second, "restoring an FMU state did not reproduce the run bit for bit"
        STATS["rewinds compared"] += 1

    @precondition(lambda self: self.m is not None and self.m["state"] in (ERR, FAILED))
    @rule(use_state=st.booleans(), slot=st.integers(0, 3))
    def recover(self, use_state, slot):
        """Out of the error state or stepFailed: restore a saved FMU state, or reset."""
        if use_state and any(h[0].value for h in self.handles):
            self.set_fmu_state(slot)
        else:
            self.reset()

    # -- co-simulation ----------------------------------------------------

    @rule(entries=st.lists(st.tuples(st.one_of(st.just(INPUT_VR), st.just(INPUT_VR), VALUE_REFERENCE),
                                     st.one_of(st.just(1), st.just(1), st.integers(-3, 4), ANY_I32),
                                     st.one_of(st.floats(-1e3, 1e3).map(lambda x: (x, "good")),
                                               NON_FINITE.map(lambda x: (x, "bad")),
                                               EXTREME.map(lambda x: (x, "unk")))),
                           min_size=1, max_size=3))
    def set_real_input_derivatives(self, entries):
        n = len(entries)
        status = self.call("fmi2SetRealInputDerivatives", self.c, (fmi2ValueReference * n)(*[e[0] for e in entries]),
                           n, (fmi2Integer * n)(*[e[1] for e in entries]),
                           (fmi2Real * n)(*[e[2][0] for e in entries]))
        if not self.allowed("fmi2SetRealInputDerivatives"):
            return self.refuse("fmi2SetRealInputDerivatives", status)
        # FMI 2.0: every entry is applied; a bad value reference or an order
        # < 1 is an error; an order > 1 this FMU ignores with a warning (its
        # documented choice: the input is interpolated linearly).
        fmi_status, fmi_du = OK, None
        for vr, order, (value, tag) in entries:
            if vr != INPUT_VR or order < 1:
                fmi_status = ERROR
                break
            if order == 1:
                fmi_du = (value, tag)
            else:
                fmi_status = WARNING
        self.expect("fmi2SetRealInputDerivatives", status, fmi_status)
        du = fmi_du
        if status != ERROR and du is not None:
            self.m["du_set"], self.m["du_tag"] = True, du[1]
        self.finish("fmi2SetRealInputDerivatives", status)

    @rule(when=st.sampled_from(["exact", "exact", "exact", "rounding", "late", "early", "far", "nan", "inf"]),
          h=st.one_of(st.floats(1e-6, 0.05).map(lambda x: (x, "good")),
                      st.floats(1e-6, 0.05).map(lambda x: (x, "good")),
                      st.floats(0.05, 1.0).map(lambda x: (x, "good")),
                      st.sampled_from([1e-9, 1e-12, 1e-20, 1e-300, 5e-324]).map(lambda x: (x, "tiny")),
                      st.sampled_from([10.0, 1e3, 1e300, 1.7976931348623157e308]).map(lambda x: (x, "huge")),
                      st.sampled_from([0.0, -0.0, -1e-3, -1.0, -math.inf, math.nan, math.inf]).map(
                          lambda x: (x, "bad")),
                      st.just((None, "to_stop"))),
          repeat=st.integers(1, 20), no_set_prior=st.booleans(), u=INPUT_VALUE)
    def do_step(self, when, h, repeat, no_set_prior, u):
        """One fmi2DoStep at a right or wrong time, then (if it worked and
        the step is normal) some more with a fresh input each."""
        (h, h_tag), m = h, self.m
        if h_tag == "to_stop":  # land on the stop time (or, without one, a normal step)
            h = m["t_stop"] - m["t"] if m["stop_defined"] and m["state"] == STEP else 1e-3
            h_tag = "good" if 1e-6 <= h <= 1.0 else "tiny" if 0 < h < 1e-6 else "huge" if h > 1.0 else "bad"
            if not math.isfinite(h):
                h_tag = "bad"
        for k in range(repeat if h_tag == "good" and when == "exact" else 1):
            if k:
                value, tag = u
                value = value if tag != "good" else math.copysign(abs(value) * (k % 3) / 2, value)
                status = self.call("fmi2SetReal", self.c, (fmi2ValueReference * 1)(INPUT_VR), 1, (fmi2Real * 1)(value))
                self.expect("fmi2SetReal", status, OK)
                m["reals"][INPUT_VR], m["u_tag"] = value, tag
            t = m["t"]
            # Documented: a currentCommunicationPoint off by rounding is accepted,
            # up to min(1e-9 max(1, |t|), 1e-6 h).
            tol = 1e-9 * max(1.0, abs(t))
            drift = 0.01 * min(tol, 1e-6 * h) if math.isfinite(h) and h > 0 else 0.0
            cur = {"exact": t, "rounding": t + drift, "late": t + max(1e-3, 100 * tol),
                   "early": t - max(1e-3, 100 * tol), "far": t + 1e6 + 1e3 * abs(t), "nan": math.nan,
                   "inf": math.inf}[when]
            status = self.call("fmi2DoStep", self.c, cur, h, no_set_prior)
            if not self.allowed("fmi2DoStep"):
                return self.refuse("fmi2DoStep", status)
            self._judge_step(status, t, cur, h, h_tag, when)
            if status != OK:
                return

    def _judge_step(self, status, t, cur, h, h_tag, when):
        """Check an fmi2DoStep status (the call was allowed) and advance the model."""
        m = self.m
        t_end = cur + h
        t_stop = m["t_stop"]
        past_stop = m["stop_defined"] and t_end > t_stop
        surely_past = m["stop_defined"] and t_end > t_stop + 1e-9 * max(1.0, abs(t_stop))
        # (FMI 2.0: computing past a defined stop time is an fmi2Error.)
        fmu_refuses_stop = m["stop_defined"] and t_end > t_stop * (1 + 1e-12) + 1e-12
        if (h_tag == "bad" or when not in ("exact", "rounding") or surely_past or not math.isfinite(t_end)
                or not t_end > t):  # (documented: a step below the time resolution is refused)
            self.expect("fmi2DoStep", status, ERROR)  # a refused argument
        elif m["u_tag"] == "bad" or (m["du_set"] and m["du_tag"] == "bad"):
            self.expect("fmi2DoStep", status, ERROR)  # non-finite input, refused at the step (documented)
        else:
            well = (self.all_good() and m["u_tag"] == "good" and (not m["du_set"] or m["du_tag"] == "good")
                    and h_tag in ("good", "tiny") and abs(t) <= 1e4 and not past_stop and m["start_good"])
            if well and not past_stop and fmu_refuses_stop:
                self.expect("fmi2DoStep", status, OK, tolerated={ERROR: "negative_stop_time"})
            elif well and m["poisoned"]:
                self.expect("fmi2DoStep", status, OK, tolerated={DISCARD: "tiny_first_step"})
            elif well:
                self.expect("fmi2DoStep", status, OK)
            else:  # extreme but legal: success, a discarded step, or an error (non-finite state), with a reason
                self.expect("fmi2DoStep", status, {OK, DISCARD, ERROR})
            if status == DISCARD:
                assert any(msg.startswith("[discard]") and "discarded at t" in msg for msg in self.new_messages), \
                    f"fmi2DoStep returned fmi2Discard without logging a reason: {self.new_messages}"
                STATS["steps discarded"] += 1
                m["state"] = FAILED  # at the step's start: m["t"] stays
            if status == OK:
                if m["fresh_solver"] and h < 1e-13 * max(1.0, abs(t)):
                    m["poisoned"] = True
                elif h >= 1e-9:
                    m["poisoned"] = False
                m.update(t=t_end, du_set=False, fresh_solver=False,
                         trusted=m["trusted"] and well)
        self.finish("fmi2DoStep", status)

    @rule(kind=st.sampled_from(["fmi2GetStatus", "fmi2GetRealStatus", "fmi2GetIntegerStatus",
                                "fmi2GetBooleanStatus", "fmi2GetStringStatus"]),
          status_kind=st.one_of(st.integers(0, 3), st.integers(4, 1000), st.just(-1)))
    def get_status(self, kind, status_kind):
        value = {"fmi2GetStatus": ctypes.c_int, "fmi2GetRealStatus": fmi2Real, "fmi2GetIntegerStatus": fmi2Integer,
                 "fmi2GetBooleanStatus": fmi2Boolean, "fmi2GetStringStatus": ctypes.c_char_p}[kind]()
        status = self.call(kind, self.c, status_kind, ctypes.byref(value))
        if not self.allowed(kind):
            return self.refuse(kind, status)
        if kind == "fmi2GetStatus" and status_kind == DO_STEP_STATUS and self.m["state"] == FAILED:
            self.expect(kind, status, OK)
            assert value.value == DISCARD  # what the failed fmi2DoStep returned
            STATS["stepFailed status read"] += 1
        elif kind == "fmi2GetRealStatus" and status_kind == LAST_SUCCESSFUL_TIME:
            self.expect(kind, status, OK)
            assert bits(value.value) == bits(self.m["t"])
        elif kind == "fmi2GetBooleanStatus" and status_kind == TERMINATED_KIND:
            self.expect(kind, status, OK)
            assert value.value == 0  # the FMU never asks to stop
        else:
            self.expect(kind, status, DISCARD)  # no such (asynchronous) status

    @rule(kind=st.sampled_from(["fmi2CancelStep", "fmi2GetDirectionalDerivative", "fmi2GetRealOutputDerivatives"]),
          n=st.integers(0, 2))
    def unsupported(self, kind, n):
        vrs = (fmi2ValueReference * 2)(1, 3)
        if kind == "fmi2CancelStep":
            status = self.call(kind, self.c)
        elif kind == "fmi2GetDirectionalDerivative":
            status = self.call(kind, self.c, vrs, n, (fmi2ValueReference * 2)(0, 0), n, (fmi2Real * 2)(1.0, 1.0),
                               (fmi2Real * 2)())
        else:
            status = self.call(kind, self.c, vrs, n, (fmi2Integer * 2)(1, 1), (fmi2Real * 2)())
        if not self.allowed(kind):
            return self.refuse(kind, status)
        self.expect(kind, status, OK if n == 0 else ERROR)  # maxOutputDerivativeOrder = 0
        self.finish(kind, status)

    # -- FMU state ----------------------------------------------------------

    @rule(slot=st.integers(0, 3), reuse=st.booleans())
    def get_fmu_state(self, slot, reuse):
        while len(self.handles) <= slot:
            self.handles.append([ctypes.c_void_p(), None])
        h = self.handles[slot]
        if not reuse and h[0].value:  # free it first, then get a new one
            self.expect("fmi2FreeFMUstate", self.call("fmi2FreeFMUstate", self.c, ctypes.byref(h[0])),
                        OK if self.allowed("fmi2FreeFMUstate") else ERROR)
            h[1] = None
        status = self.call("fmi2GetFMUstate", self.c, ctypes.byref(h[0]))
        if not self.allowed("fmi2GetFMUstate"):
            return self.refuse("fmi2GetFMUstate", status)
        self.expect("fmi2GetFMUstate", status, OK)
        assert h[0].value
        h[1] = saved_model(self.m)

    @precondition(lambda self: any(h[0].value for h in self.handles))
    @rule(slot=st.integers(0, 3))
    def set_fmu_state(self, slot):
        h = self._live_handle(slot)
        status = self.call("fmi2SetFMUstate", self.c, h[0])
        if not self.allowed("fmi2SetFMUstate"):
            return self.refuse("fmi2SetFMUstate", status)
        if self.expect_restore("fmi2SetFMUstate", status, h[1]) != OK:
            self.m["state"] = ERR
            return
        log_on, log_known = self.m["log_on"], self.m["log_known"]  # logging is not part of the state
        self.m = copy.deepcopy(h[1])
        self.m["log_on"], self.m["log_known"] = log_on, log_known

    @rule(slot=st.integers(0, 3))
    def free_fmu_state(self, slot):
        if slot >= len(self.handles) or not self.handles[slot][0].value:
            status = self.call("fmi2FreeFMUstate", self.c, ctypes.byref(ctypes.c_void_p()))  # NULL: nothing to do
            if not self.allowed("fmi2FreeFMUstate"):
                return self.refuse("fmi2FreeFMUstate", status)
            self.expect("fmi2FreeFMUstate", status, OK)
            return
        h = self.handles[slot]
        status = self.call("fmi2FreeFMUstate", self.c, ctypes.byref(h[0]))
        if not self.allowed("fmi2FreeFMUstate"):
            return self.refuse("fmi2FreeFMUstate", status)
        self.expect("fmi2FreeFMUstate", status, OK)
        assert not h[0].value, "fmi2FreeFMUstate must set the state pointer to NULL"
        h[1] = None

    def _live_handle(self, slot):
        live = [h for h in self.handles if h[0].value]
        return live[slot % len(live)]

    @precondition(lambda self: any(h[0].value for h in self.handles))
    @rule(slot=st.integers(0, 3), size_delta=st.sampled_from([0, 0, 0, 16, -1, -432]))
    def serialize(self, slot, size_delta):
        h = self._live_handle(slot)
        size = ctypes.c_size_t()
        status = self.call("fmi2SerializedFMUstateSize", self.c, h[0], ctypes.byref(size))
        if not self.allowed("fmi2SerializedFMUstateSize"):
            return self.refuse("fmi2SerializedFMUstateSize", status)
        self.expect("fmi2SerializedFMUstateSize", status, OK)
        assert self.state_size in (None, size.value), "the serialised size must not change"
        self.state_size = size.value
        n = max(size.value + size_delta, 0)
        buf = (ctypes.c_char * max(n, 1))()
        status = self.call("fmi2SerializeFMUstate", self.c, h[0], buf, n)
        self.expect("fmi2SerializeFMUstate", status, OK if n >= size.value else ERROR)
        self.finish("fmi2SerializeFMUstate", status)
        if status == OK:
            blob = bytes(buf)[: size.value]
            # (else every resealed edit below would be refused for its checksum, not its content)
            assert with_checksum(blob) == blob, "the blob does not end in FNV-1a 64 of the rest"
            again = (ctypes.c_char * size.value)()
            self.expect("fmi2SerializeFMUstate", self.call("fmi2SerializeFMUstate", self.c, h[0], again, size.value), OK)
            assert bytes(again) == blob, "serialising one state twice gave different bytes"
            self.blobs.append((blob, copy.deepcopy(h[1])))
            del self.blobs[:-6]

    @precondition(lambda self: self.blobs)
    @rule(index=st.integers(0, 5), slot=st.integers(0, 3), into_existing=st.booleans())
    def deserialize(self, index, slot, into_existing):
        blob, snap = self.blobs[index % len(self.blobs)]
        while len(self.handles) <= slot:
            self.handles.append([ctypes.c_void_p(), None])
        h = self.handles[slot]
        if not into_existing and h[0].value:
            self.expect("fmi2FreeFMUstate", self.call("fmi2FreeFMUstate", self.c, ctypes.byref(h[0])),
                        OK if self.allowed("fmi2FreeFMUstate") else ERROR)
            h[1] = None
        status = self.call("fmi2DeSerializeFMUstate", self.c, blob, len(blob), ctypes.byref(h[0]))
        if not self.allowed("fmi2DeSerializeFMUstate"):
            return self.refuse("fmi2DeSerializeFMUstate", status)
        if self.expect_restore("fmi2DeSerializeFMUstate", status, snap) != OK:
            self.m["state"] = ERR
            h[1] = None if not h[0].value else h[1]
            return
        assert h[0].value
        h[1] = copy.deepcopy(snap)

    @precondition(lambda self: self.blobs)
    @rule(index=st.integers(0, 5), data=st.data())
    def deserialize_mutated(self, index, data):
        """A corrupted, truncated, extended or foreign blob is refused."""
        blob = self.blobs[index % len(self.blobs)][0]
        kind = data.draw(st.sampled_from(["flip", "byte", "truncate", "extend", "zeros", "random", "version",
                                          "checksum"]), label="mutation")
        if kind == "flip":
            pos, bit = data.draw(st.integers(0, len(blob) - 1)), data.draw(st.integers(0, 7))
            bad = blob[:pos] + bytes([blob[pos] ^ (1 << bit)]) + blob[pos + 1:]
        elif kind == "byte":
            pos = data.draw(st.integers(0, len(blob) - 1))
            value = data.draw(st.integers(0, 255).filter(lambda v: v != blob[pos]))
            bad = blob[:pos] + bytes([value]) + blob[pos + 1:]
        elif kind == "truncate":
            bad = blob[: data.draw(st.integers(0, len(blob) - 1))]
        elif kind == "extend":
            bad = blob + data.draw(st.binary(min_size=1, max_size=16))
        elif kind == "zeros":
            bad = bytes(len(blob))
        elif kind == "random":
            bad = data.draw(st.binary(min_size=len(blob), max_size=len(blob)).filter(lambda b: b != blob))
        elif kind == "version":  # a valid checksum over a layout version this FMU does not know
            version = data.draw(st.integers(0, 2**32 - 1).filter(lambda v: v != struct.unpack("<I", blob[8:12])[0]))
            bad = with_checksum(blob[:8] + struct.pack("<I", version) + blob[12:])
        else:
            bad = blob[:-8] + struct.pack("<Q", struct.unpack("<Q", blob[-8:])[0] ^ (1 << data.draw(st.integers(0, 63))))
        state = ctypes.c_void_p()
        status = self.call("fmi2DeSerializeFMUstate", self.c, bad, len(bad), ctypes.byref(state))
        if not self.allowed("fmi2DeSerializeFMUstate"):
            return self.refuse("fmi2DeSerializeFMUstate", status)
        self.expect("fmi2DeSerializeFMUstate", status, ERROR)
        assert not state.value, "a refused blob must not give a state"
        self.finish("fmi2DeSerializeFMUstate", status)

    @precondition(lambda self: self.blobs)
    @rule(index=st.integers(0, 5), data=st.data())
    def probe_blob_in_another_instance(self, index, data):
        """A blob, intact or with fields overwritten behind a recomputed
        checksum, in a second instance: restored values equal the source's;
        whatever the blob holds, the process survives, errors have reasons and
        fmi2Reset brings the instance back to a working fresh one."""
        blob, snap = self.blobs[index % len(self.blobs)]
        mutated = data.draw(st.booleans(), label="mutated")
        if mutated:
            for _ in range(data.draw(st.integers(1, 3))):
                pos = data.draw(st.integers(56 // 4, (len(blob) - 16) // 4), label="word") * 4
                field = data.draw(st.one_of(
                    st.sampled_from([math.nan, math.inf, -math.inf, 0.0, -0.0, 1e308, -1e308, 5e-324, 1.0, -1.0,
                                     1e-3]).map(lambda x: struct.pack("<d", x)),
                    st.sampled_from([0, 1, 2, 3, 4, 8, 16, 32, -1, 2**31 - 1, -(2**31)]).map(
                        lambda i: struct.pack("<i", i)),
                    st.binary(min_size=1, max_size=8)), label="field")
                blob = blob[:pos] + field + blob[pos + len(field):]
            blob = with_checksum(blob)
        dll, fmu = self.dll, self.fmu
        STATS["calls"] += 1
        other = dll.fmi2Instantiate(b"probe", CO_SIMULATION, GUID, b"", ctypes.byref(fmu._callbacks), 0, 0)
        assert other
        try:
            def raw(name, *args):
                STATS["calls"] += 1
                n0 = len(fmu.messages)
                status = getattr(dll, name)(other, *args)
                assert 0 <= status <= 3, (name, status)
                if status == ERROR:
                    assert any(m.startswith("[error]") for m in fmu.messages[n0:]), f"{name}: error without reason"
                return status

            state = ctypes.c_void_p()
            status = raw("fmi2DeSerializeFMUstate", blob, len(blob), ctypes.byref(state))
            if not mutated and not (status == ERROR and self.unrestorable(snap)):
                assert status == OK
            if status == OK:
                assert raw("fmi2SetFMUstate", state) == OK
                assert raw("fmi2FreeFMUstate", ctypes.byref(state)) == OK
                vrs = (fmi2ValueReference * len(REAL_VRS))(*REAL_VRS)
                reals = (fmi2Real * len(REAL_VRS))()
                s_real = raw("fmi2GetReal", vrs, len(REAL_VRS), reals)
                if not mutated and snap["state"] not in (INST, ERR):
                    assert s_real == OK
                    for i, vr in enumerate(REAL_VRS):
                        if vr in snap["reals"]:
                            assert bits(reals[i]) == bits(snap["reals"][vr]), (vr, reals[i], snap["reals"][vr])
                ints = (fmi2Integer * len(INT_VRS))()
                raw("fmi2GetInteger", (fmi2ValueReference * len(INT_VRS))(*INT_VRS), len(INT_VRS), ints)
                raw("fmi2GetBoolean", (fmi2ValueReference * 1)(*BOOL_VRS), 1, (fmi2Boolean * 1)())
                t = fmi2Real()
                if raw("fmi2GetRealStatus", LAST_SUCCESSFUL_TIME, ctypes.byref(t)) == OK:
                    if not mutated and snap["state"] != ERR:
                        assert bits(t.value) == bits(snap["t"])
                    raw("fmi2DoStep", t.value, 1e-3, 0)
                    raw("fmi2GetReal", vrs, len(REAL_VRS), reals)
                elif raw("fmi2ExitInitializationMode") == OK:
                    raw("fmi2DoStep", 0.0, 1e-3, 0)
            # Reset from whatever state that left: a working fresh instance.
            assert raw("fmi2Reset") == OK
            assert raw("fmi2SetupExperiment", 0, 0.0, 0.0, 0, 0.0) == OK
            assert raw("fmi2EnterInitializationMode") == OK
            assert raw("fmi2ExitInitializationMode") == OK
            for k in range(5):
                assert raw("fmi2DoStep", k * 1e-3, 1e-3, 1) == OK
        finally:
            STATS["calls"] += 1
            dll.fmi2FreeInstance(other)
            STATS["blob probes (mutated)" if mutated else "blob probes (intact)"] += 1
        self.fmu.messages.clear()


def _fuzz_settings(max_examples: int, steps: int):
    return settings(max_examples=max_examples, stateful_step_count=steps, deadline=None, database=None,
                    derandomize=not FUZZ_RANDOM, print_blob=True,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much,
                                           HealthCheck.data_too_large])


def test_fmi_call_sequences_follow_the_state_machine():
    t0, cpu0 = time.perf_counter(), time.process_time()
    try:
        run_state_machine_as_test(FMIModel, settings=_fuzz_settings(FUZZ_EXAMPLES, FUZZ_STEPS))
    finally:
        STATS["seconds"] += time.perf_counter() - t0
        STATS["cpu seconds"] += time.process_time() - cpu0


# ---------------------------------------------------------------------------
# Documented choices and known deviations, one call sequence each
# ---------------------------------------------------------------------------


@pytest.fixture
def raw():
    """A fresh raw instance on the shared library: (dll, component, messages)."""
    fmu = library()
    fmu.messages.clear()
    c = fmu.dll.fmi2Instantiate(b"repro", CO_SIMULATION, GUID, b"", ctypes.byref(fmu._callbacks), 0, 0)
    assert c
    yield fmu.dll, c, fmu.messages
    fmu.dll.fmi2FreeInstance(c)
    fmu.messages.clear()


def _init(dll, c, start=0.0):
    assert dll.fmi2SetupExperiment(c, 0, 0.0, start, 0, 0.0) == OK
    assert dll.fmi2EnterInitializationMode(c) == OK
    assert dll.fmi2ExitInitializationMode(c) == OK


def _one(vr, order, value):
    return (fmi2ValueReference * 1)(vr), 1, (fmi2Integer * 1)(order), (fmi2Real * 1)(value)


def test_state_table_file_is_consistent():
    """tests/fmi2_states.json: known states only; where the FMU departs from
    the FMI 2.0 table it accepts fewer calls, never more, and says why."""
    states = set(_TABLE["states"])
    for name, entry in _TABLE["functions"].items():
        assert set(entry) <= {"fmi", "fmu", "why"}, name
        if entry["fmi"] is None:  # called without an instance
            assert "fmu" not in entry, name
            continue
        assert set(entry["fmi"]) <= states and set(entry.get("fmu", [])) <= states, name
        assert ("fmu" in entry) == ("why" in entry), f"{name}: an FMU choice needs its reason, a reason its choice"
        if "fmu" in entry:
            assert set(entry["fmu"]) < set(entry["fmi"]), f"{name}: the FMU may only accept fewer calls than FMI 2.0"
    print("\nFMU choices that differ from the FMI 2.0 co-simulation state table:")
    for name, why in sorted(FMI_TABLE_DIFFERENCES.items()):
        print(f"  {name}: FMU {sorted(ALLOWED[name])} vs FMI {sorted(FMI_TABLE[name])} -- {why}")


def test_error_state_surface(raw):
    """What still works after an fmi2Error: getters, reset, free
    and, as FMI 2.0 allows, logging control and the FMU-state functions --
    restoring a state saved before the error is the way back."""
    dll, c, messages = raw
    _init(dll, c)
    saved = ctypes.c_void_p()
    assert dll.fmi2GetFMUstate(c, ctypes.byref(saved)) == OK
    assert dll.fmi2DoStep(c, 1.0, 1e-3, 1) == ERROR  # wrong time
    assert dll.fmi2GetReal(c, (fmi2ValueReference * 1)(1), 1, (fmi2Real * 1)()) == OK
    assert dll.fmi2SetDebugLogging(c, 0, 0, None) == OK
    in_error = ctypes.c_void_p()
    assert dll.fmi2GetFMUstate(c, ctypes.byref(in_error)) == OK
    assert dll.fmi2SetFMUstate(c, saved) == OK  # recovery (FMI 2.0 section 2.1.3)
    assert dll.fmi2DoStep(c, 0.0, 1e-3, 1) == OK
    assert dll.fmi2SetFMUstate(c, in_error) == OK  # back to the error state ...
    assert dll.fmi2DoStep(c, 1e-3, 1e-3, 1) == ERROR
    assert "not allowed in state error" in messages[-1]
    assert dll.fmi2EnterInitializationMode(c) == ERROR
    assert dll.fmi2Reset(c) == OK  # ... and out of it
    for state in (saved, in_error):
        assert dll.fmi2FreeFMUstate(c, ctypes.byref(state)) == OK


def test_instantiate_without_callbacks_does_not_crash():
    """FMI 2.0 requires callbacks; without them the FMU may refuse or run
    silently, but must not crash."""
    dll = library().dll
    c = dll.fmi2Instantiate(b"nocb", CO_SIMULATION, GUID, b"", None, 0, 1)
    if c:
        _init(dll, c)
        assert dll.fmi2DoStep(c, 5.0, 1e-3, 1) == ERROR  # refused, nowhere to log
        assert dll.fmi2Reset(c) == OK
        dll.fmi2FreeInstance(c)


def test_known_deviation_tiny_first_step(raw):
    dll, c, messages = raw
    _init(dll, c)
    assert dll.fmi2DoStep(c, 0.0, 1e-20, 1) == OK
    # FMI 2.0 with canHandleVariableCommunicationStepSize=true: any h > 0.
    assert dll.fmi2DoStep(c, 1e-20, 1e-3, 1) == OK, messages[-1:]


def test_null_pointers_are_refused(raw):
    """NULL where the FMU must write or read: fmi2Error with a reason."""
    dll, c, messages = raw
    _init(dll, c)
    state, size = ctypes.c_void_p(), ctypes.c_size_t()
    calls = [
        lambda: dll.fmi2GetFMUstate(c, None),
        lambda: dll.fmi2SetFMUstate(c, None),
        lambda: dll.fmi2SerializedFMUstateSize(c, state, ctypes.byref(size)),  # state is NULL
        lambda: dll.fmi2SerializedFMUstateSize(c, saved, None),
        lambda: dll.fmi2SerializeFMUstate(c, saved, None, 4096),
        lambda: dll.fmi2DeSerializeFMUstate(c, None, 0, ctypes.byref(state)),
        lambda: dll.fmi2DeSerializeFMUstate(c, b"\0" * 8, 8, None),
        lambda: dll.fmi2SetDebugLogging(c, 1, 2, None),
        lambda: dll.fmi2SetRealInputDerivatives(c, None, 1, None, None),
    ]
    saved = ctypes.c_void_p()
    for k, call in enumerate(calls):
        assert dll.fmi2Reset(c) == OK
        _init(dll, c)
        if saved.value:
            assert dll.fmi2FreeFMUstate(c, ctypes.byref(saved)) == OK
        assert dll.fmi2GetFMUstate(c, ctypes.byref(saved)) == OK
        messages.clear()
        assert call() == ERROR, k
        assert any(m.startswith("[error]") for m in messages), k
    assert dll.fmi2FreeFMUstate(c, ctypes.byref(saved)) == OK


def test_out_of_memory_is_an_error_not_a_crash():
    """An allocator that gives out: fmi2Instantiate returns NULL, and
    fmi2GetFMUstate / fmi2DeSerializeFMUstate return fmi2Error."""
    from fmpy.fmi2 import (
        fmi2CallbackAllocateMemoryTYPE,
        fmi2CallbackFreeMemoryTYPE,
        fmi2CallbackFunctions,
    )

    fmu = library()
    libc = ctypes.CDLL(None)
    libc.calloc.restype, libc.calloc.argtypes = ctypes.c_void_p, [ctypes.c_size_t, ctypes.c_size_t]
    libc.free.restype, libc.free.argtypes = None, [ctypes.c_void_p]
    budget = [0]

    def allocate(n, size):
        if budget[0] <= 0:
            return None
        budget[0] -= 1
        return libc.calloc(n, size)

    def release(p):
        libc.free(p)

    callbacks = fmi2CallbackFunctions()
    # the library's logger, with the environment that routes to fmu.messages
    callbacks.logger, callbacks.componentEnvironment = fmu._callbacks.logger, fmu._callbacks.componentEnvironment
    callbacks.allocateMemory = keep_a = fmi2CallbackAllocateMemoryTYPE(allocate)
    callbacks.freeMemory = keep_f = fmi2CallbackFreeMemoryTYPE(release)
    dll = fmu.dll
    for allowed in (0, 1):  # the instance, then its name
        budget[0] = allowed
        assert not dll.fmi2Instantiate(b"oom", CO_SIMULATION, GUID, b"", ctypes.byref(callbacks), 0, 0)
    budget[0] = 2
    c = dll.fmi2Instantiate(b"oom", CO_SIMULATION, GUID, b"", ctypes.byref(callbacks), 0, 0)
    assert c
    try:
        _init(dll, c)
        fmu.messages.clear()
        state = ctypes.c_void_p()
        assert dll.fmi2GetFMUstate(c, ctypes.byref(state)) == ERROR and not state.value
        assert any("memory" in m for m in fmu.messages)
        assert dll.fmi2Reset(c) == OK
        _init(dll, c)
        assert dll.fmi2DoStep(c, 0.0, 1e-3, 1) == OK
        budget[0] = 1
        assert dll.fmi2GetFMUstate(c, ctypes.byref(state)) == OK
        size = ctypes.c_size_t()
        assert dll.fmi2SerializedFMUstateSize(c, state, ctypes.byref(size)) == OK
        buf = (ctypes.c_char * size.value)()
        assert dll.fmi2SerializeFMUstate(c, state, buf, size) == OK
        other = ctypes.c_void_p()
        assert dll.fmi2DeSerializeFMUstate(c, bytes(buf), size.value, ctypes.byref(other)) == ERROR
        assert not other.value
        assert dll.fmi2Reset(c) == OK
        assert dll.fmi2FreeFMUstate(c, ctypes.byref(state)) == OK
    finally:
        dll.fmi2FreeInstance(c)
        del keep_a, keep_f
        fmu.messages.clear()


@pytest.mark.parametrize("order", [0, -1])
def test_derivative_order_below_one_is_refused(raw, order):
    """FMI 2.0: the order of an input derivative is at least 1."""
    dll, c, messages = raw
    _init(dll, c)
    assert dll.fmi2SetRealInputDerivatives(c, *_one(INPUT_VR, order, 1.0)) == ERROR
    assert messages


def test_derivative_entries_after_a_higher_order_are_still_checked(raw):
    dll, c, _ = raw
    _init(dll, c)
    vrs, orders, values = (fmi2ValueReference * 2)(INPUT_VR, 12345), (fmi2Integer * 2)(2, 1), (fmi2Real * 2)(1, 1)
    assert dll.fmi2SetRealInputDerivatives(c, vrs, 2, orders, values) == ERROR  # 12345 is no input


@pytest.mark.parametrize("how", ["nan input in stepComplete", "error after a bad parameter"])
def test_known_deviation_unrestorable_state(raw, how):
    dll, c, messages = raw
    if how == "nan input in stepComplete":
        _init(dll, c)
        assert dll.fmi2SetReal(c, (fmi2ValueReference * 1)(INPUT_VR), 1, (fmi2Real * 1)(math.nan)) == OK
    else:
        assert dll.fmi2SetReal(c, (fmi2ValueReference * 1)(VARS["m0"].valueReference), 1, (fmi2Real * 1)(-1.0)) == OK
        assert dll.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) == OK
        assert dll.fmi2EnterInitializationMode(c) == OK
        assert dll.fmi2ExitInitializationMode(c) == ERROR
    state = ctypes.c_void_p()
    assert dll.fmi2GetFMUstate(c, ctypes.byref(state)) == OK
    try:
        assert dll.fmi2SetFMUstate(c, state) == OK, messages[-1:]  # the state it just gave
    finally:
        dll.fmi2FreeFMUstate(c, ctypes.byref(state))


def test_known_deviation_negative_stop_time(raw):
    dll, c, messages = raw
    assert dll.fmi2SetupExperiment(c, 0, 0.0, -10.0, 1, -5.0) == OK
    assert dll.fmi2EnterInitializationMode(c) == OK
    assert dll.fmi2ExitInitializationMode(c) == OK
    assert dll.fmi2DoStep(c, -10.0, 5.0, 1) == OK, messages[-1:]  # ends exactly on stopTime


def test_zz_report_fuzz_counts():
    """Prints what the fuzzer ran (shown with -s, or in -rA's output)."""
    lines = [(f"FMI fuzz: {STATS['sequences']} sequences, {STATS['calls']} FMI calls in {STATS['seconds']:.1f} s "
              f"({STATS['cpu seconds']:.1f} s CPU) "
              f"(max_examples={FUZZ_EXAMPLES}, stateful_step_count={FUZZ_STEPS}, "
              f"{'random' if FUZZ_RANDOM else 'derandomized'}); {STATS['calls by invariants']} of the calls "
              f"by the invariants (state mirror, time check)")]
    lines.append("  statuses: " + ", ".join(f"{k[7:]}={v}" for k, v in sorted(STATS.items()) if k.startswith("status:")))
    calls = sorted(((v, k[5:]) for k, v in STATS.items() if k.startswith("call:")), reverse=True)
    lines.append("  calls: " + ", ".join(f"{name}={v}" for v, name in calls))
    for k, v in sorted(STATS.items()):
        if k.startswith(("known deviation", "blob probes", "rewinds", "states mirrored", "steps discarded",
                         "stepFailed")):
            lines.append(f"  {k}: {v}")
    print("\n" + "\n".join(lines))
    if STATS["sequences"]:  # the fuzz test ran in this session
        assert STATS["calls"] > STATS["sequences"]
