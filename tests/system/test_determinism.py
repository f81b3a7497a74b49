"""Determinism: the same inputs give bit-identical outputs -- on one instance
run again after fmi2Reset, on other instances, and on several instances
stepped at the same time from Python threads (ctypes releases the GIL for
each FMI call, so the C code of the instances really runs concurrently).

Instances are created raw on ONE loaded copy of the shared library: each
seatfmu.SeatFMU extracts the FMU to its own directory and so loads its own
copy of SeatSuspension.so, which would hide any global or static state the
instances share (DESIGN.md section 3: no global state, any thread).

Every output (Real, Integer and Boolean) is compared bitwise at every
communication point.
"""

from __future__ import annotations

import ctypes
import threading
import time

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.fmi2 import fmi2Boolean, fmi2Integer, fmi2Real, fmi2ValueReference

import seatfmu
from seatfmu import presets

OK, ERROR = 0, 3
DT, DURATION = 1e-3, 2.0

_MD = read_model_description(str(seatfmu.fmu_path()))
VARS = {v.name: v for v in _MD.modelVariables}
GUID = _MD.guid.encode()
OUTPUTS = {kind: [v for v in _MD.modelVariables if v.causality == "output" and v.type == kind]
           for kind in ("Real", "Integer", "Boolean")}
ENUMS = {v.name: {item.name: int(item.value) for item in v.declaredType.items}
         for v in _MD.modelVariables if v.type == "Enumeration"}


def floor_input(seed: int, rms: float, duration: float = DURATION, dt: float = DT):
    """Band-limited random floor acceleration (m/s2) with one larger burst,
    its slope (m/s3) and the communication points (s)."""
    rng = np.random.default_rng(seed)
    n = round(duration / dt) + 1
    t = np.arange(n) * dt
    window = np.hanning(41)
    a = np.convolve(rng.normal(size=n + 40), window / window.sum(), mode="valid")[:n]
    a *= rms / a.std()
    a[n // 2: n // 2 + 150] *= 3.0  # a burst that should reach the stops
    return t, a, np.gradient(a, dt)


# Four cases, one parameter set each (different presets, drivers, mounts,
# friction and tolerance), with and without input derivatives.
CASES = [
    {"name": "isri-rigid", "params": presets.parameters("isri", "rigid"),
     "seed": 1, "rms": 3.0, "slopes": False, "tol": None},
    {"name": "sifra-one_dof", "params": presets.parameters("sifra", "one_dof"),
     "seed": 2, "rms": 5.0, "slopes": True, "tol": None},
    {"name": "isri-two_dof-stiction", "params": presets.parameters("isri", "two_dof", {"stiction_ratio": 1.4}),
     "seed": 3, "rms": 6.0, "slopes": False, "tol": None},
    {"name": "sifra-two_dof-tight", "params": presets.parameters("sifra", "two_dof", {"FCD": 40.0}),
     "seed": 4, "rms": 4.0, "slopes": True, "tol": 1e-8},
]
for case in CASES:
    case["t"], case["a"], case["da"] = floor_input(case["seed"], case["rms"])


class RawInstance:
    """One FMU instance on a given loaded library, stepped through
    preallocated ctypes buffers; every output stored at every point."""

    def __init__(self, lib: seatfmu.SeatFMU, name: str):
        self.lib, self.dll = lib, lib.dll
        self.c = self.dll.fmi2Instantiate(name.encode(), 1, GUID, b"", ctypes.byref(lib._callbacks), 0, 0)
        assert self.c, "fmi2Instantiate failed"
        self.fresh = True
        self.bufs = {}
        for kind, ctype in (("Real", fmi2Real), ("Integer", fmi2Integer), ("Boolean", fmi2Boolean)):
            vrs = [v.valueReference for v in OUTPUTS[kind]]
            self.bufs[kind] = ((fmi2ValueReference * len(vrs))(*vrs), len(vrs), (ctype * len(vrs))())
        self.vr_in = (fmi2ValueReference * 1)(VARS["a_floor"].valueReference)
        self.value_in = (fmi2Real * 1)()
        self.order = (fmi2Integer * 1)(1)
        self.value_der = (fmi2Real * 1)()

    def close(self):
        if self.c:
            self.dll.fmi2FreeInstance(self.c)
            self.c = None

    def start(self, case):
        dll, c = self.dll, self.c
        if not self.fresh:
            assert dll.fmi2Reset(c) == OK
        self.fresh = False
        for name, value in case["params"].items():
            v = VARS[name]
            vr = (fmi2ValueReference * 1)(v.valueReference)
            if v.type == "Real":
                assert dll.fmi2SetReal(c, vr, 1, (fmi2Real * 1)(float(value))) == OK
            else:
                iv = ENUMS[name][value] if isinstance(value, str) else int(value)
                assert dll.fmi2SetInteger(c, vr, 1, (fmi2Integer * 1)(iv)) == OK
        self.value_in[0] = case["a"][0]
        assert dll.fmi2SetReal(c, self.vr_in, 1, self.value_in) == OK
        tol = case["tol"]
        assert dll.fmi2SetupExperiment(c, tol is not None, tol or 0.0, float(case["t"][0]), 0, 0.0) == OK
        assert dll.fmi2EnterInitializationMode(c) == OK
        assert dll.fmi2ExitInitializationMode(c) == OK

    def _read(self, store, k):
        dll, c = self.dll, self.c
        for kind, getter in (("Real", dll.fmi2GetReal), ("Integer", dll.fmi2GetInteger),
                             ("Boolean", dll.fmi2GetBoolean)):
            vrs, n, buf = self.bufs[kind]
            if n:
                assert getter(c, vrs, n, buf) == OK
                store[kind][k] = buf

    def run(self, case, steps: int | None = None):
        """From a fresh start over the case's input; returns the outputs."""
        self.start(case)
        n = len(case["t"]) - 1 if steps is None else steps
        store = {"Real": np.empty((n + 1, self.bufs["Real"][1])),
                 "Integer": np.empty((n + 1, self.bufs["Integer"][1]), dtype=np.int32),
                 "Boolean": np.empty((n + 1, self.bufs["Boolean"][1]), dtype=np.int32)}
        self._read(store, 0)
        for k in range(n):
            self.step(case, k)
            self._read(store, k + 1)
        return store

    def step(self, case, k):
        dll, c = self.dll, self.c
        t = case["t"]
        self.value_in[0] = case["a"][k]
        assert dll.fmi2SetReal(c, self.vr_in, 1, self.value_in) == OK
        if case["slopes"]:
            self.value_der[0] = case["da"][k]
            assert dll.fmi2SetRealInputDerivatives(c, self.vr_in, 1, self.order, self.value_der) == OK
        status = dll.fmi2DoStep(c, t[k], t[k + 1] - t[k], 1)
        assert status == OK, f"fmi2DoStep at t = {t[k]}: {self.lib.messages[-1:]}"


def assert_bit_identical(got, want, label):
    for kind in want:
        g, w = np.ascontiguousarray(got[kind]), np.ascontiguousarray(want[kind])
        assert g.shape == w.shape, (label, kind)
        if g.tobytes() != w.tobytes():
            rows, cols = np.nonzero(g.view(np.uint8).reshape(g.shape[0], -1) != w.view(np.uint8).reshape(w.shape[0], -1))
            names = [v.name for v in OUTPUTS[kind]]
            col = cols[0] // g.itemsize
            raise AssertionError(f"{label}: {kind} output {names[col]} first differs at point {rows[0]} "
                                 f"({g[rows[0], col]!r} vs {w[rows[0], col]!r})")


@pytest.fixture(scope="module")
def lib():
    """One loaded copy of the FMU's shared library for the whole module."""
    with seatfmu.SeatFMU(instance_name="determinism-library") as fmu:
        yield fmu


def run_alone(lib, cases):
    """Each case run alone, one after the other, each on a fresh instance."""
    results = {}
    for case in cases:
        inst = RawInstance(lib, "serial-" + case["name"])
        try:
            results[case["name"]] = inst.run(case)
        finally:
            inst.close()
    return results


@pytest.fixture(scope="module")
def serial(lib):
    return run_alone(lib, CASES)


def test_cases_exercise_the_hybrid_modes(serial):
    """Bit-identical runs mean more when they pass through mode switches."""
    names = {kind: [v.name for v in OUTPUTS[kind]] for kind in OUTPUTS}
    locked = np.concatenate([r["Boolean"][:, names["Boolean"].index("friction_locked")] for r in serial.values()])
    impacts = [int(r["Integer"][-1, names["Integer"].index("stop_impacts")]) for r in serial.values()]
    stages = np.concatenate([r["Integer"][:, names["Integer"].index("damper_stage")] for r in serial.values()])
    assert set(np.unique(locked)) == {0, 1}, "friction never locks or never slides"
    assert max(impacts) > 0, "no case reaches a bump stop"
    assert set(np.unique(stages)) == {0, 1}, "the damper never changes stage"
    for r in serial.values():
        assert np.isfinite(r["Real"]).all()


def test_same_instance_after_reset(lib, serial):
    """Reset, other runs, an error and a terminate in between change nothing."""
    inst = RawInstance(lib, "reused")
    try:
        for case in CASES:  # every case on one instance, in turn
            assert_bit_identical(inst.run(case), serial[case["name"]], f"reused instance, {case['name']}")
        # leave the instance in the error state (non-finite input) ...
        first = CASES[0]
        inst.start(first)
        inst.value_in[0] = float("nan")
        assert inst.dll.fmi2SetReal(inst.c, inst.vr_in, 1, inst.value_in) == OK
        assert inst.dll.fmi2DoStep(inst.c, 0.0, DT, 1) == ERROR
        # ... and in the terminated state after part of another run
        assert_bit_identical(inst.run(first), serial[first["name"]], "after an error and reset")
        inst.run(CASES[1], steps=300)
        assert inst.dll.fmi2Terminate(inst.c) == OK
        for case in reversed(CASES):
            assert_bit_identical(inst.run(case), serial[case["name"]], f"after terminate and reset, {case['name']}")
    finally:
        inst.close()


def test_across_instances_on_one_library(lib, serial):
    """Several live instances of one library, stepped interleaved point by
    point, each equal to its case run alone."""
    instances = [RawInstance(lib, f"interleaved-{i}") for i in range(len(CASES))]
    try:
        stores = []
        for inst, case in zip(instances, CASES):
            inst.start(case)
            n = len(case["t"]) - 1
            store = {"Real": np.empty((n + 1, inst.bufs["Real"][1])),
                     "Integer": np.empty((n + 1, inst.bufs["Integer"][1]), dtype=np.int32),
                     "Boolean": np.empty((n + 1, inst.bufs["Boolean"][1]), dtype=np.int32)}
            inst._read(store, 0)
            stores.append(store)
        for k in range(len(CASES[0]["t"]) - 1):
            for inst, case, store in zip(instances, CASES, stores):
                inst.step(case, k)
                inst._read(store, k + 1)
        for case, store in zip(CASES, stores):
            assert_bit_identical(store, serial[case["name"]], f"interleaved, {case['name']}")
    finally:
        for inst in instances:
            inst.close()


def test_across_seatfmu_wrappers(lib, serial):
    """The public wrapper (its own library copy, its own stepping loop) gives
    the same bits as the raw instances, run after run."""
    case = CASES[1]
    outputs = tuple(v.name for kind in OUTPUTS for v in OUTPUTS[kind])
    with seatfmu.SeatFMU(instance_name="wrapper") as fmu:
        for _ in range(2):  # fresh, then after the wrapper's own reset
            got = fmu.simulate(case["t"], case["a"], a_floor_slope=case["da"], params=case["params"],
                               outputs=outputs, tolerance=case["tol"])
            for kind, variables in OUTPUTS.items():
                want = serial[case["name"]][kind]
                for j, v in enumerate(variables):
                    assert got[v.name].astype(want.dtype).tobytes() == want[:, j].tobytes(), v.name


def heavy(case):
    """The case with 10 ms steps and a very tight tolerance: far more time
    inside each fmi2DoStep, so that the threads' C code overlaps."""
    out = dict(case, name=case["name"] + "-heavy", tol=1e-12, params=dict(case["params"], atol=1e-14))
    out["t"], out["a"], out["da"] = floor_input(case["seed"], case["rms"], dt=0.01)
    return out


HEAVY_CASES = [heavy(case) for case in CASES]


@pytest.fixture(scope="module")
def serial_heavy(lib):
    return run_alone(lib, HEAVY_CASES)


@pytest.mark.parametrize("variant", ["1 ms steps", "10 ms steps, rtol 1e-12"])
def test_concurrent_threads_match_serial_runs(lib, serial, serial_heavy, variant):
    """4 threads, each its own instance and parameter set on the shared
    library, each running its 2 s case several times at the same time as
    the others; every run equals the serial one bit for bit."""
    cases, reference, repeats = (CASES, serial, 8) if variant == "1 ms steps" else (HEAVY_CASES, serial_heavy, 20)
    barrier = threading.Barrier(len(cases))
    results, spans, failures = {}, {}, []

    def worker(case):
        try:
            inst = RawInstance(lib, "thread-" + case["name"])
            try:
                barrier.wait(timeout=30)
                started = time.perf_counter()
                runs = [inst.run(case) for _ in range(repeats)]
                spans[case["name"]] = (started, time.perf_counter())
                results[case["name"]] = runs
            finally:
                inst.close()
        except Exception as exc:  # noqa: BLE001 -- reported in the main thread
            failures.append((case["name"], exc))
            barrier.abort()

    threads = [threading.Thread(target=worker, args=(case,), name=case["name"]) for case in cases]
    wall, cpu = time.perf_counter(), time.process_time()
    for th in threads:
        th.start()
    for th in threads:
        th.join(timeout=120)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    assert not any(th.is_alive() for th in threads), "a thread hung"
    assert not failures, failures
    # The runs really overlapped in time.
    assert max(s for s, _ in spans.values()) < min(e for _, e in spans.values()), spans
    steps = sum(len(case["t"]) - 1 for case in cases) * repeats
    print(f"\n{variant}: {len(cases)} threads, {steps} steps in {wall:.2f} s wall, {cpu:.2f} s CPU "
          f"(CPU/wall {cpu / wall:.2f}: above 1 means the instances' C code ran in parallel)")
    for case in cases:
        for i, run in enumerate(results[case["name"]]):
            assert_bit_identical(run, reference[case["name"]], f"thread {case['name']}, run {i}")
