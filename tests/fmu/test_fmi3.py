"""The FMI 3.0 Co-Simulation FMU (build/SeatSuspension-fmi3.fmu): built from
the same C core and the same modelDescription.xml as the FMI 2.0 one, it
must describe the same interface in FMI 3.0's terms and compute the same
numbers.

* Its model description is the FMI 2.0 one's variables (names, value
  references, units, starts, bounds, descriptions) as Float64 / Int32 /
  Boolean, with `time` on a new value reference; both validate (fmpy).
* With the input held over each step (FMI 3.0 Co-Simulation has no input
  derivatives), its outputs equal the FMI 2.0 FMU's bit for bit, on an input
  that crosses every kind of switch (stops, friction lock, damper stages).
* An importer that allows early return gets fmi3DoStep back at the start of
  each stop impact, at the contact: as many times, in the same steps, as the
  FMI 2.0 FMU's stop_impacts counter rises.
* FMU state: get, set, serialise and deserialise repeat a run bit for bit.
* fmpy's simulate_fmu and the Reference FMUs' fmusim run it and agree.
"""

from __future__ import annotations

import csv
import ctypes
import json
import subprocess
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

import seatfmu
from seatfmu import presets
from seatfmu.fmu.parameters import convert

from conftest import require_developer_tool, require_libraries

FMUSIM_PACKAGES = "libxml2, libminizip1, libsundials-cvode6"
OUTPUTS = ("a_seat", "a_suspension", "travel", "travel_velocity", "F_spring", "stop_contact", "stop_impacts",
           "damper_stage", "friction_locked")
FMI3_OF = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}


@pytest.fixture(scope="module")
def fmu3() -> Path:
    path = seatfmu.fmu_path().parent / "SeatSuspension-fmi3.fmu"
    assert path.exists(), "build_fmu.py builds the FMI 3.0 FMU beside the FMI 2.0 one"
    return path


def rough_input(duration=4.0, dt=5e-3, rms=6.0, seed=3):
    """Random floor acceleration held over 50 ms blocks: large enough for
    the SIFRA seat with a 2-DOF driver to hit both stops."""
    rng = np.random.default_rng(seed)
    per = int(round(0.05 / dt))
    levels = rng.normal(0.0, rms, int(round(duration / 0.05)))
    t = np.arange(len(levels) * per + 1) * dt
    return t, np.repeat(levels, per)


PARAMS = presets.parameters("sifra", "two_dof")


class Raw3:
    """An FMI 3.0 instance on fmpy's FMU3Slave (each call checked by fmpy)."""

    def __init__(self, path: Path, early_return: bool = False, intermediate=None):
        self.md = read_model_description(str(path))
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.dir = extract(str(path))
        self.messages: list[str] = []
        self.slave = FMU3Slave(guid=self.md.guid, unzipDirectory=self.dir,
                               modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName="fmi3")
        self.slave.instantiate(earlyReturnAllowed=early_return, logMessage=self._log, intermediateUpdate=intermediate)

    def _log(self, env, status, category, message):
        self.messages.append(f"{status} {category.decode()}: {message.decode()}")

    def vr(self, name):
        return [self.vars[name].valueReference]

    def start(self, params: dict, a0: float, path: Path):
        for name, value in params.items():
            v = self.vars[name]
            value = convert(name, value)  # (judged by the FMI 2.0 description: the same variables)
            (self.slave.setFloat64 if v.type == "Float64" else self.slave.setInt32)(self.vr(name), [value])
        self.slave.setFloat64(self.vr("a_floor"), [a0])
        self.slave.enterInitializationMode()
        self.slave.exitInitializationMode()

    def outputs(self, names=OUTPUTS) -> list[float]:
        out = []
        for name in names:
            getter = {"Float64": self.slave.getFloat64, "Int32": self.slave.getInt32,
                      "Boolean": self.slave.getBoolean}[self.vars[name].type]
            out.append(float(getter(self.vr(name))[0]))
        return out

    def close(self):
        self.slave.freeInstance()


def run3(path, t, a, early_return=False):
    """The FMI 3.0 FMU over the points t with a[k] held on [t_k, t_k+1);
    outputs at every t_k, and the (step, time) of every early return."""
    fmu = Raw3(path, early_return)
    try:
        fmu.start(PARAMS, float(a[0]), path)
        rows, returns = [fmu.outputs()], []
        for k in range(len(t) - 1):
            fmu.slave.setFloat64(fmu.vr("a_floor"), [float(a[k])])
            now = float(t[k])
            while True:
                _, terminate, early, last = fmu.slave.doStep(now, float(t[k + 1]) - now)
                assert not terminate
                if not early:
                    break
                assert t[k] < last < t[k + 1], (k, last)
                returns.append((k, last, fmu.outputs(("stop_contact", "travel", "stop_impacts"))))
                now = last
            rows.append(fmu.outputs())
        return np.array(rows), returns
    finally:
        fmu.close()


def run2(t, a):
    """The FMI 2.0 FMU through the harness with the input held (no slope)."""
    with seatfmu.SeatFMU(native=False) as fmu:
        out = fmu.simulate(t, a, params=PARAMS, outputs=OUTPUTS)
    return np.column_stack([out[n] for n in OUTPUTS])


# -- the description -------------------------------------------------------------


def test_description_is_the_fmi2_one_in_fmi3_terms(fmu3):
    md2 = read_model_description(str(seatfmu.fmu_path()))
    md3 = read_model_description(str(fmu3), validate=True)
    assert (md2.fmiVersion, md3.fmiVersion) == ("2.0", "3.0")
    assert md3.instantiationToken == md2.guid
    v3 = {v.name: v for v in md3.modelVariables}
    for v in md2.modelVariables:
        w = v3.pop(v.name)
        assert w.type == FMI3_OF[v.type], v.name
        for attr in ("valueReference", "causality", "variability", "initial", "unit", "min", "max", "description"):
            assert getattr(w, attr) == getattr(v, attr), (v.name, attr)
        assert (w.start is None) == (v.start is None) and (v.start is None or float(w.start) == float(v.start))
    # what FMI 3.0 adds: its independent variable, and the input slope FMI 2.0 passes as a derivative
    time, rate = v3.pop("time"), v3.pop("a_floor_rate")
    assert v3 == {}
    assert (time.causality, time.type, time.unit) == ("independent", "Float64", "s")
    assert (rate.causality, rate.type, rate.unit, float(rate.start)) == ("input", "Float64", "m/s3", 0.0)
    taken = {v.valueReference for v in md2.modelVariables}
    assert time.valueReference not in taken and rate.valueReference not in taken
    cs = ET.fromstring(zipfile.ZipFile(fmu3).read("modelDescription.xml")).find("CoSimulation").attrib
    for capability in ("canHandleVariableCommunicationStepSize", "canGetAndSetFMUState", "canSerializeFMUState",
                       "mightReturnEarlyFromDoStep", "providesIntermediateUpdate"):
        assert cs[capability] == "true", capability  # each tested below
    for capability in ("hasEventMode", "canReturnEarlyAfterIntermediateUpdate"):
        assert cs.get(capability, "false") == "false", capability
    updated = {e.get("name") for e in ET.fromstring(zipfile.ZipFile(fmu3).read("modelDescription.xml"))
               .find("ModelVariables") if e.get("intermediateUpdate") == "true"}
    assert updated == {v.name for v in md2.modelVariables if v.causality == "output"}
    outputs2 = {u.variable.name: sorted(d.name for d in u.dependencies or []) for u in md2.outputs}
    outputs3 = {u.variable.name: sorted(d.name for d in u.dependencies or []) for u in md3.outputs}
    assert outputs3 == outputs2


def test_both_fmus_validate(fmu3):
    for path in (seatfmu.fmu_path(), fmu3):
        assert validate_fmu(str(path)) == [], path.name


def test_fmi3_fmu_files(fmu3):
    """Both binaries, the FMI 3.0 build description of the sources and only
    the FMI 3.0 API file; the FMI 2.0 FMU carries only its own."""
    names3 = set(zipfile.ZipFile(fmu3).namelist())
    assert {"binaries/x86_64-linux/SeatSuspension.so", "sources/buildDescription.xml", "sources/fmi3_cosim.c",
            "sources/fmi3Functions.h"} <= names3
    if "binaries/win64/SeatSuspension.dll" in zipfile.ZipFile(seatfmu.fmu_path()).namelist():
        assert "binaries/x86_64-windows/SeatSuspension.dll" in names3
    assert "sources/fmi2_cosim.c" not in names3
    assert "sources/fmi3_cosim.c" not in zipfile.ZipFile(seatfmu.fmu_path()).namelist()
    listed = [f.get("name") for f in ET.fromstring(zipfile.ZipFile(fmu3).read("sources/buildDescription.xml"))
              .iter("SourceFile")]
    assert "fmi3_cosim.c" in listed and all(f"sources/{f}" in names3 for f in listed)


# -- the numbers --------------------------------------------------------------


def test_held_input_bit_for_bit_equal_to_fmi2(fmu3):
    t, a = rough_input()
    two = run2(t, a)
    three, returns = run3(fmu3, t, a)
    assert returns == []  # not allowed, so never
    impacts = OUTPUTS.index("stop_impacts")
    assert two[-1, impacts] >= 3, "the input must hit the stops"
    assert np.count_nonzero(np.diff(two[:, OUTPUTS.index("friction_locked")])) > 5
    assert np.array_equal(three.view(np.uint64), two.view(np.uint64)), np.max(np.abs(three - two), axis=0)


def test_early_return_at_each_stop_impact(fmu3):
    t, a = rough_input()
    two = run2(t, a)
    three, returns = run3(fmu3, t, a, early_return=True)
    impacts = two[:, OUTPUTS.index("stop_impacts")]
    per_step = {k: int(d) for k, d in enumerate(np.diff(impacts)) if d}
    assert sum(per_step.values()) >= 3
    returned = {}
    for k, _, _ in returns:
        returned[k] = returned.get(k, 0) + 1
    assert returned == per_step  # as many, in the same steps
    clearance = {}
    for n, (k, when, (contact, travel, count)) in enumerate(returns):
        assert contact in (-1.0, 1.0), (when, contact)  # at the contact, in the stop just entered
        assert count == impacts[k] + sum(1 for j, *_ in returns[:n + 1] if j == k)
        clearance.setdefault(contact, []).append(abs(travel))
    for contact, travels in clearance.items():  # every contact at the same travel, the stop's edge
        assert np.ptp(travels) < 1e-9 * max(travels), (contact, travels)
    # the run goes on as it would have: a step ending at the contact and
    # one from it give the uninterrupted step's result to within rounding
    # of the communication point (t_e + (t_k+1 - t_e) need not be t_k+1)
    scale = np.ptp(two, axis=0)
    scale[scale == 0] = 1.0
    assert np.max(np.abs(three - two) / scale) < 1e-9
    for col in ("stop_impacts", "stop_contact", "friction_locked", "damper_stage"):
        assert np.array_equal(three[:, OUTPUTS.index(col)], two[:, OUTPUTS.index(col)]), col


def test_fmu_state_repeats_a_run(fmu3):
    """fmi3GetFMUState / SetFMUState in the same instance, and the
    serialised state deserialised in a second one, repeat the run bit for bit."""
    t, a = rough_input(duration=1.0)
    first, second = Raw3(fmu3), Raw3(fmu3)
    try:
        first.start(PARAMS, float(a[0]), fmu3)
        second.start(PARAMS, 0.0, fmu3)
        half = len(t) // 2
        for k in range(half):
            first.slave.setFloat64(first.vr("a_floor"), [float(a[k])])
            first.slave.doStep(float(t[k]), float(t[k + 1] - t[k]))
        state = first.slave.getFMUState()
        blob = first.slave.serializeFMUState(state)

        def rest(fmu):
            rows = []
            for k in range(half, len(t) - 1):
                fmu.slave.setFloat64(fmu.vr("a_floor"), [float(a[k])])
                fmu.slave.doStep(float(t[k]), float(t[k + 1] - t[k]))
                rows.append(fmu.outputs())
            return np.array(rows)

        ref = rest(first)
        first.slave.setFMUState(state)
        again = rest(first)
        copied = second.slave.deserializeFMUState(blob)
        second.slave.setFMUState(copied)
        elsewhere = rest(second)
        assert ref[:, OUTPUTS.index("stop_impacts")].max() > 0
        assert np.array_equal(again, ref) and np.array_equal(elsewhere, ref)
        first.slave.freeFMUState(state)
        second.slave.freeFMUState(copied)
    finally:
        first.close()
        second.close()


def test_refusals_are_errors_with_a_reason(fmu3):
    """Event mode, a wrong token, calls out of state: refused, logged, no crash."""
    md = read_model_description(str(fmu3))
    d = extract(str(fmu3))
    slave = FMU3Slave(guid=md.guid, unzipDirectory=d, modelIdentifier="SeatSuspension", instanceName="x")
    messages = []
    log = lambda env, status, cat, msg: messages.append(msg.decode())  # noqa: E731
    with pytest.raises(Exception):
        slave.instantiate(eventModeUsed=True, logMessage=log)
    assert "no event mode" in messages[-1]
    fmu = Raw3(fmu3)
    try:
        dll, c = fmu.slave.dll, fmu.slave.component
        assert dll.fmi3DoStep(c, ctypes.c_double(0.0), ctypes.c_double(1e-3), ctypes.c_bool(True), None, None,
                              None, None) == 3
        assert "fmi3DoStep is not allowed in state instantiated" in fmu.messages[-1]
        assert dll.fmi3Reset(c) == 0
        assert dll.fmi3EnterEventMode(c) == 3 and "hasEventMode = false" in fmu.messages[-1]
    finally:
        fmu.close()


def test_fmpy_simulate_fmu_runs_it_as_the_fmi2_one(fmu3):
    """fmpy's own simulation loop on both FMUs, with an input signal: the same
    numbers (fmpy gives neither FMU input derivatives)."""
    t, a = rough_input(duration=2.0)
    signal = np.array(list(zip(t, a)), dtype=[("time", float), ("a_floor", float)])
    kwargs = dict(stop_time=float(t[-1]), output_interval=float(t[1] - t[0]), input=signal,
                  start_values={k: convert(k, v) for k, v in PARAMS.items()}, output=list(OUTPUTS))
    r2 = simulate_fmu(str(seatfmu.fmu_path()), **kwargs)
    r3 = simulate_fmu(str(fmu3), **kwargs)
    assert len(r3) == len(r2) == len(t)
    assert r2["stop_impacts"][-1] > 0
    for name in OUTPUTS:
        assert np.array_equal(r3[name], r2[name]), name


def test_fmusim_agrees_with_fmpy(fmu3, tmp_path):
    """The Reference FMUs' importer (fmusim) against fmpy, on the same input
    and output grid: within 1e-10 of each output's range."""
    fmusim = require_libraries(require_developer_tool("fmusim.linux64", "the Reference FMUs' FMI importer"),
                               FMUSIM_PACKAGES)
    t, a = rough_input(duration=2.0)
    dt = float(t[1] - t[0])
    inp = tmp_path / "in.csv"
    with inp.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time", "a_floor"])
        w.writerows((repr(float(x)), repr(float(y))) for x, y in zip(t, a))
    out = tmp_path / "out.csv"
    cmd = [str(fmusim), "--interface-type", "cs", "--stop-time", repr(float(t[-1])), "--output-interval", repr(dt),
           "--input-file", str(inp), "--output-file", str(out)]
    for k, v in PARAMS.items():
        cmd += ["--start-value", k, repr(convert(k, v))]
    for name in OUTPUTS:
        cmd += ["--output-variable", name]
    result = subprocess.run(cmd + [str(fmu3)], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr
    sim = np.genfromtxt(out, delimiter=",", names=True)
    signal = np.array(list(zip(t, a)), dtype=[("time", float), ("a_floor", float)])
    ref = simulate_fmu(str(fmu3), stop_time=float(t[-1]), output_interval=dt, input=signal,
                       start_values={k: convert(k, v) for k, v in PARAMS.items()}, output=list(OUTPUTS))
    assert len(sim) == len(ref)
    assert np.max(np.abs(sim["time"] - ref["time"])) < 1e-9
    assert ref["stop_impacts"][-1] > 0
    worst = {}
    for name in OUTPUTS:
        expected = ref[name].astype(float)
        scale = np.ptp(expected) or 1.0
        worst[name] = np.max(np.abs(sim[name] - expected)) / scale
    assert max(worst.values()) <= 1e-10, worst


# -- the harness ----------------------------------------------------------------


def test_harness_runs_the_fmi3_fmu_as_the_fmi2_one(fmu3):
    """SeatFMU on the FMI 3.0 FMU (the Python loop) against the FMI 2.0 FMU:
    bit for bit with the input held, and with slopes (fmi2SetRealInputDerivatives
    there, the a_floor_rate input here)."""
    t, a = rough_input()
    a = np.append(a, a[-1])
    slope = 40.0 * np.sin(7.0 * t[:-1])  # any slope: both must use it the same way
    with seatfmu.SeatFMU() as two, seatfmu.SeatFMU(fmu3) as three:
        assert (two.fmi_version, three.fmi_version) == (2, 3)
        for s in (None, slope):
            x = two.simulate(t, a, s, params=PARAMS, outputs=OUTPUTS)
            y = three.simulate(t, a, s, params=PARAMS, outputs=OUTPUTS)
            assert x["stop_impacts"][-1] >= 3
            for name in OUTPUTS:
                assert np.array_equal(x[name], y[name]), (name, s is None)
        held = two.simulate(t, a, params=PARAMS, outputs=("a_seat",))["a_seat"]
        assert not np.array_equal(held, x["a_seat"])  # the slope mattered


def test_harness_retries_a_discarded_fmi3_step_as_on_fmi2(fmu3):
    """A stiff seat with a small internal-step budget: every step is
    discarded (fmi3Discard) and retried in halves, with the FMI 3.0 FMU
    state, to the FMI 2.0 FMU's result."""
    stiff = presets.parameters("isri", "two_dof", {"Kc": 1e9, "m0": 1e-3, "max_internal_steps": 3000})
    t = np.arange(9) * 0.01
    a = np.full(9, 3.0)
    with seatfmu.SeatFMU(native=False) as two, seatfmu.SeatFMU(fmu3) as three:
        x = two.simulate(t, a, params=stiff)
        y = three.simulate(t, a, params=stiff)
        assert any(m.startswith("[discard]") and "fmi3DoStep" in m for m in three.messages)
    for name in x:
        assert np.array_equal(x[name], y[name]), name


def test_sweep_and_random_test_take_the_fmi3_fmu(fmu3):
    from seatfmu.lab import random_test, sweep

    kw = dict(frequencies_hz=[1.5], amplitudes_pp=[0.02], workers=1, progress=False)
    rows = {f: json.dumps(sweep.sweep(fmu_file=f, **kw).rows, sort_keys=True) for f in (seatfmu.fmu_path(), fmu3)}
    assert rows[seatfmu.fmu_path()] == rows[fmu3]
    with seatfmu.SeatFMU() as two, seatfmu.SeatFMU(fmu3) as three:
        r2 = random_test.random_test(duration=4.0, fmu=two, progress=False)
        r3 = random_test.random_test(duration=4.0, fmu=three, progress=False)
    assert json.dumps(r2.metrics, sort_keys=True, default=str) == json.dumps(r3.metrics, sort_keys=True, default=str)


def test_cli_fmu_fmi3_copies_the_fmi3_fmu(fmu3, tmp_path):
    from seatfmu import cli

    out = tmp_path / "seat3.fmu"
    assert cli.main(["fmu", "--fmi", "3", "--out", str(out)]) == 0
    assert out.read_bytes() == fmu3.read_bytes()
    assert read_model_description(str(out)).fmiVersion == "3.0"


# -- intermediate update ------------------------------------------------------------


def test_intermediate_update_shows_the_outputs_at_every_internal_point(fmu3):
    """An importer with an intermediateUpdate callback is called at each
    internal point of each step (inside it, in time order) and reads the
    outputs there: they are those of a run that makes those points
    communication points (an independent trajectory: its internal steps land
    on them), the stop contacts appear at the stop's edge, and the results
    at the communication points are unchanged, bit for bit."""
    t, a = rough_input(duration=2.0)
    points, flags = [], set()
    names = ("a_seat", "travel", "stop_contact")

    def update(env, when, set_requested, get_allowed, finished, can_return, early_requested, early_time):
        flags.add((set_requested, get_allowed, finished, can_return))
        points.append((when, *fmu.outputs(names)))

    fmu = Raw3(fmu3, intermediate=update)
    try:
        fmu.start(PARAMS, float(a[0]), fmu3)
        rows, steps = [fmu.outputs()], []
        for k in range(len(t) - 1):
            fmu.slave.setFloat64(fmu.vr("a_floor"), [float(a[k])])
            n = len(points)
            fmu.slave.doStep(float(t[k]), float(t[k + 1] - t[k]))
            inside = [p[0] for p in points[n:]]
            assert all(t[k] < x < t[k + 1] for x in inside) and inside == sorted(inside), k
            steps.append(len(inside))
            rows.append(fmu.outputs())
    finally:
        fmu.close()
    assert flags == {(False, True, True, False)}  # outputs may be read; no input asked, no early return offered
    assert len(points) > len(t)  # more internal points than steps: the stops and friction need them
    two = run2(t, a)[: len(t)]
    assert np.array_equal(np.array(rows).view(np.uint64), two.view(np.uint64))
    # an independent run through all the points: communication points at the internal ones
    when = np.array([p[0] for p in points])
    grid = np.union1d(t, when)
    held = a[np.searchsorted(t, grid[:-1], side="right") - 1]
    with seatfmu.SeatFMU(native=False) as ref:
        fine = ref.simulate(grid, np.append(held, held[-1]), params=PARAMS, outputs=names)
    at = np.searchsorted(grid, when)
    for j, name in enumerate(names):
        got = np.array([p[1 + j] for p in points])
        scale = np.ptp(fine[name]) or 1.0
        # within the integrator's tolerance (rtol 1e-6): the two runs take different internal steps
        # (measured: a_seat 1.9e-7, travel 3e-9 of the range)
        assert np.max(np.abs(got - fine[name][at])) < 1e-5 * scale, name
    entries = [p for p, q in zip(points[1:], points[:-1]) if q[3] == 0 and p[3] != 0]
    assert entries and all(abs(abs(p[2]) - PARAMS["beta"]) < 1e-9 for p in entries)  # at the stop's edge


def test_intermediate_update_mode_allows_only_output_reads(fmu3):
    """Reading a parameter, setting the input or stepping inside the callback
    is refused with fmi3Error, and the step that called it fails."""
    seen = []

    def update(env, when, *args):
        dll, c = fmu.slave.dll, fmu.slave.component
        vr = (ctypes.c_uint * 1)(fmu.vars["m0"].valueReference)
        value = (ctypes.c_double * 1)()
        seen.append(dll.fmi3GetFloat64(c, vr, 1, value, 1))

    fmu = Raw3(fmu3, intermediate=update)
    try:
        fmu.start(PARAMS, 8.0, fmu3)
        status = fmu.slave.dll.fmi3DoStep(fmu.slave.component, ctypes.c_double(0.0), ctypes.c_double(0.1),
                                          ctypes.c_bool(True), *[ctypes.byref(ctypes.c_bool()) for _ in range(3)],
                                          ctypes.byref(ctypes.c_double()))
        assert seen == [3] and status == 3
        assert "not updated in intermediate update mode" in "".join(fmu.messages)
    finally:
        fmu.close()


PLAN = """
title = "FMI 3.0 beside FMI 2.0"
[[load]]
name = "rigid"
[[test]]
name = "ride"
kind = "random"
spectrum = "class2"
duration_s = 20
seed = 3
limits = { seat_value = "<= 2" }
[[test]]
name = "isolation"
kind = "sweep"
amplitude_pp_m = 0.025
frequencies_hz = [1.5, 2.6]
at = [{ frequency_hz = 2.6, seat = "<= 2" }]
"""


def test_a_plan_on_the_fmi3_fmu_gives_the_fmi2_results(fmu3, tmp_path):
    """seatfmu verify --fmu SeatSuspension-fmi3.fmu: the same metrics as on the FMI 2.0 FMU, to the bit
    (held inputs on one, the a_floor_rate input on the other give the same slopes)."""
    from seatfmu import cli

    plan = tmp_path / "plan.toml"
    plan.write_text(PLAN)
    runs = {}
    for name, fmu in (("fmi2", seatfmu.fmu_path()), ("fmi3", fmu3)):
        assert cli.main(["verify", str(plan), "--fmu", str(fmu), "--workers", "1", "--out", str(tmp_path / name)]) == 0
        runs[name] = [t["metrics"] for t in json.loads((tmp_path / name / "results.json").read_text())["tests"]]
    assert runs["fmi3"] == runs["fmi2"] and runs["fmi2"][0]["seat_value"] > 0.1
