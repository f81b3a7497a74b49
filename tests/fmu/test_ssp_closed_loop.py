"""The closed loop in an SSP package (seatfmu ssp --controller, issue 28): the
seat and SeatController.fmu as two components connected by name, each with
its parameter set bound; run by libcosim and by fmpy.ssp, each stepping its
own Jacobi master, they give the harness's closed loop on the same held
floor input to 1e-8 of the range. With --floor the input is a third
component, SeatFloor.fmu, so that both masters feed the seat the same input
with nothing of their own."""

import math
import zipfile

import libcosimpy  # noqa: F401  (test extra; a missing consumer must fail, not skip)
import numpy as np
import pytest
from lxml import etree

from seatfmu import cli, presets
from seatfmu.fmu import ssp, ssv
from seatfmu.fmu.closed_loop import ClosedLoopFMU, controller

from test_ssp import SCHEMAS, validate  # noqa: F401  (the schemas the single-FMU package is checked against)

DT, DURATION = 1e-3, 3.0
N = int(round(DURATION / DT))
SEAT = {"damper_model": 3}
LAW = {"law": 5, "c_sky": 1200.0, "delay": 0.005}  # the actuator's force skyhook, 5 ms late
OUTPUTS = ("a_seat", "travel", "actuator_power")


SINES = ((3.0, 1.5), (1.5, 4.2))  # (m/s2, Hz)


def floor(t):
    """A floor of two sines, 0 at t = 0 (the seat starts at rest with a_floor = 0)."""
    return sum(a * math.sin(2 * math.pi * f * t) for a, f in SINES)


def _package(where, *extra):
    out = where / "closed_loop.ssp"
    assert cli.main(["ssp", "--set", "damper_model=active", "--controller", "--set", "controller.law=force_skyhook",
                     "--set", "controller.c_sky=1200", "--set", "controller.delay=0.005", "--out", str(out),
                     "--stop-time", str(DURATION), *extra]) == 0
    unpacked = out.parent / "unpacked"
    with zipfile.ZipFile(out) as zf:
        zf.extractall(unpacked)
    return out, unpacked


@pytest.fixture(scope="module")
def package(tmp_path_factory, fmu_file):
    return _package(tmp_path_factory.mktemp("ssp"))


@pytest.fixture(scope="module")
def floor_package(tmp_path_factory, fmu_file):
    return _package(tmp_path_factory.mktemp("ssp_floor"), "--floor", ",".join(f"{a:g}:{f:g}" for a, f in SINES))


def harness(a):
    """The harness's closed loop (seatfmu.fmu.closed_loop), a[k] held over step k; outputs after each step."""
    t = np.arange(len(a) + 1) * DT
    with ClosedLoopFMU(controller_spec=controller(None, LAW)) as fmu:
        out = fmu.simulate(t, np.append(a, a[-1]), params=presets.parameters("isri", "rigid", SEAT), outputs=OUTPUTS)
    return {k: v[1:] for k, v in out.items()}


def assert_same(consumer, got: dict, a):
    ours = harness(a)
    for name in OUTPUTS:
        span = np.ptp(ours[name])
        assert span > 0, name
        # not bitwise: libcosim counts time in integer nanoseconds, fmpy.ssp adds the step to the time
        assert np.abs(got[name] - ours[name]).max() <= 1e-8 * span, (consumer, name, np.abs(got[name] - ours[name]).max() / span)
    # the controller acted: the actuator did work
    assert np.abs(ours["actuator_power"]).max() > 1.0


def test_package_holds_both_components_connected_by_name(package):
    out, unpacked = package
    with zipfile.ZipFile(out) as zf:
        names = set(zf.namelist())
    assert {"resources/SeatSuspension.fmu", "resources/SeatController.fmu", "resources/controller.ssv"} <= names
    for ssd_name in ("SystemStructure.ssd", ssp.LIBCOSIM_SSD):
        validate(unpacked / ssd_name, "SystemStructureDescription.xsd")
        ns = {"ssd": ssp.SSD}
        root = etree.parse(str(unpacked / ssd_name))
        links = {(c.get("startElement"), c.get("startConnector"), c.get("endElement"), c.get("endConnector"))
                 for c in root.iterfind("ssd:System/ssd:Connections/ssd:Connection", ns)
                 if c.get("startElement") and c.get("endElement")}
        assert links == {("seat", n, "controller", n) for n in ("v_seat", "travel_velocity", "v_floor")} | \
            {("controller", n, "seat", n) for n in ("damper_command", "actuator_force")}
    validate(unpacked / "resources" / "controller.ssv", "SystemStructureParameterValues.xsd")
    bound = ssv.read(unpacked / "resources" / "controller.ssv", fmu=unpacked / "resources" / "SeatController.fmu")
    assert {k: bound[k] for k in LAW} == LAW


def run_libcosim(unpacked, drive: bool):
    """libcosim on libcosim.ssd: the seat's outputs after each of N steps; ``drive``: a_floor by the override
    manipulator, the floor sine held over each step (else the package's floor FMU drives it)."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.WARNING)
    execution = CosimExecution.from_ssp_file(str(unpacked / ssp.LIBCOSIM_SSD))
    index = execution.slave_index_from_instance_name(ssp.COMPONENT)
    refs = {v.name.decode(): v.reference for v in execution.slave_variables(index)}
    manipulator = CosimManipulator.create_override()
    execution.add_manipulator(manipulator=manipulator)
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer=observer)
    a = np.array([floor(k * DT) for k in range(N)])
    rows = []
    for value in a:
        if drive:
            manipulator.slave_real_values(index, [refs[ssp.INPUT]], [float(value)])
        assert execution.step()
        rows.append(observer.last_real_values(index, [refs[n] for n in OUTPUTS]))
    assert execution.status().error_code == 0
    return dict(zip(OUTPUTS, np.array(rows).T)), a


def test_libcosim_runs_the_closed_loop(package):
    got, a = run_libcosim(package[1], drive=True)
    assert_same("libcosim", got, a)


def bound_parameters(out):
    """fmpy.ssp applies only a parameter set passed to it, by hierarchical
    names: the package's bound sets, named for their components."""
    from fmpy.ssp.ssd import read_ssd, read_ssv

    merged = None
    for element in read_ssd(str(out)).system.elements:
        binding, = element.parameterBindings
        parameter_set = read_ssv(str(out), resource=binding.source)
        for p in parameter_set.parameters:
            p.name = f"{element.name}.{p.name}"
        if merged is None:
            merged = parameter_set
        else:
            merged.parameters += parameter_set.parameters
    return merged


def test_fmpy_ssp_runs_the_closed_loop(package):
    from fmpy.ssp.simulation import simulate_ssp

    out, _ = package
    result = simulate_ssp(str(out), stop_time=DURATION - DT / 2, step_size=DT, parameter_set=bound_parameters(out),
                          input={ssp.INPUT: floor})
    assert len(result) == N
    # the system input reaches the seat one step late (test_ssp.py): a_floor = 0 over the first step
    a = np.array([0.0] + [floor(t) for t in result["time"][:-1]])
    assert_same("fmpy.ssp", {n: result[n] for n in OUTPUTS}, a)


def test_the_floor_fmu_feeds_every_master_the_same_input(floor_package):
    """SeatFloor.fmu in the package drives seat.a_floor: libcosim with no
    manipulator and fmpy.ssp with no input give the harness's closed loop on
    the floor's samples held over each step, and each other's."""
    from fmpy.ssp.simulation import simulate_ssp

    out, unpacked = floor_package
    ns = {"ssd": ssp.SSD}
    root = etree.parse(str(unpacked / "SystemStructure.ssd"))
    assert not [c for c in root.iterfind("ssd:System/ssd:Connectors/ssd:Connector", ns) if c.get("kind") == "input"]
    validate(unpacked / "SystemStructure.ssd", "SystemStructureDescription.xsd")
    validate(unpacked / "resources" / "floor.ssv", "SystemStructureParameterValues.xsd")
    cosim, a = run_libcosim(unpacked, drive=False)
    assert_same("libcosim, floor FMU", cosim, a)
    result = simulate_ssp(str(out), stop_time=DURATION - DT / 2, step_size=DT, parameter_set=bound_parameters(out))
    assert len(result) == N
    got = {n: result[n] for n in OUTPUTS}
    assert_same("fmpy.ssp, floor FMU", got, a)
    span = np.ptp(cosim["a_seat"])
    assert np.abs(got["a_seat"] - cosim["a_seat"]).max() <= 1e-8 * span
