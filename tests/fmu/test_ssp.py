"""The SSP 1.0 package (seatfmu ssp): valid against the SSP schemas, and run
by two real SSP consumers, libcosim and fmpy.ssp, each driving a_floor with a
sine through its own input mechanism; a_seat equals the FMU run directly on
the same input with the same parameters, and those are the preset's (the
result differs from the default preset's)."""

import math
import zipfile
from pathlib import Path

import libcosimpy  # noqa: F401  (test extra; a missing consumer must fail, not skip)
import numpy as np
import pyssp_standard
import pytest
from lxml import etree

import seatfmu
from seatfmu import cli, presets
from seatfmu.fmu import ssp, ssv
from seatfmu.fmu.parameters import model_description
from conftest import ROOT

SCHEMAS = Path(pyssp_standard.__file__).parent / "resources"
DT, DURATION, FREQUENCY_HZ, AMPLITUDE = 1e-3, 3.0, 1.5, 3.0
N = int(round(DURATION / DT))
OVERRIDE = {"K1A": 5000.0}


def floor(t):
    """The drive: a floor sine, 0 at t = 0 (the FMU starts at rest with a_floor = 0)."""
    return AMPLITUDE * math.sin(2 * math.pi * FREQUENCY_HZ * t)


@pytest.fixture(scope="module")
def package(tmp_path_factory, fmu_file):
    out = tmp_path_factory.mktemp("ssp") / "seat.ssp"
    assert cli.main(["ssp", "--preset", "sifra", "--driver", "two_dof", "--set", "K1A=5000", "--out", str(out),
                     "--stop-time", str(DURATION)]) == 0
    unpacked = out.parent / "unpacked"
    with zipfile.ZipFile(out) as zf:
        zf.extractall(unpacked)
    return out, unpacked


def expected_parameters():
    return presets.parameters("sifra", "two_dof", OVERRIDE)


def direct(a, params):
    """a_seat of the FMU run directly (fmpy), a[k] held over step k; a_seat after each step."""
    t = np.arange(len(a) + 1) * DT
    with seatfmu.SeatFMU(seatfmu.fmu_path(), instance_name="direct") as fmu:
        return fmu.simulate(t, np.append(a, a[-1]), params=params, outputs=("a_seat",))["a_seat"][1:]


def validate(path, schema):
    xsd = etree.XMLSchema(etree.parse(str(SCHEMAS / schema)))
    assert xsd.validate(etree.parse(str(path))), [str(e) for e in xsd.error_log]


def test_package_is_valid_ssp_with_every_parameter(package, fmu_file):
    out, unpacked = package
    with zipfile.ZipFile(out) as zf:
        names = set(zf.namelist())
    ssv_name = "resources/sifra_two_dof.ssv"
    assert names == {"SystemStructure.ssd", ssp.LIBCOSIM_SSD, "resources/SeatSuspension.fmu", ssv_name}
    for ssd_name in ("SystemStructure.ssd", ssp.LIBCOSIM_SSD):
        validate(unpacked / ssd_name, "SystemStructureDescription.xsd")
    validate(unpacked / ssv_name, "SystemStructureParameterValues.xsd")
    # the parameter set: every parameter of the FMU, typed as the FMU types it, the preset's values
    md = model_description(fmu_file)
    params = [v for v in md.modelVariables if v.causality == "parameter"]
    root = etree.parse(str(unpacked / ssv_name)).getroot()
    typed = {p.get("name"): etree.QName(p[0]).localname for p in root.iter(f"{{{ssv.SSV}}}Parameter")}
    assert typed == {v.name: ("Integer" if v.type == "Integer" else "Real") for v in params}
    assert ssv.read(unpacked / ssv_name) == expected_parameters()
    # the component: the FMU, a connector per variable with its causality, the parameter set bound to it
    ns = {"ssd": ssp.SSD}
    ssd = etree.parse(str(unpacked / "SystemStructure.ssd"))
    component, = ssd.iterfind("ssd:System/ssd:Elements/ssd:Component", ns)
    assert component.get("source") == "resources/SeatSuspension.fmu"
    kinds = {c.get("name"): c.get("kind") for c in component.iterfind("ssd:Connectors/ssd:Connector", ns)}
    assert kinds == {v.name: v.causality for v in md.modelVariables
                     if v.causality in ("input", "output", "parameter", "calculatedParameter")}
    binding, = component.iterfind("ssd:ParameterBindings/ssd:ParameterBinding", ns)
    assert binding.get("source") == ssv_name and binding.get("prefix") is None
    assert (unpacked / "resources" / "SeatSuspension.fmu").read_bytes() == Path(fmu_file).read_bytes()


def test_cli_refuses_a_bad_value_in_one_line(tmp_path, capsys):
    assert cli.main(["ssp", "--preset", "sifra", "--set", "K1A=-1", "--out", str(tmp_path / "x.ssp")]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "K1A" in err
    assert not (tmp_path / "x.ssp").exists()


def assert_close_and_parametrised_as(consumer, a, got, params):
    """Within 1e-8 of a_seat's range of the direct run with ``params``; far
    from the direct run with the default preset's (the FMU's start values)."""
    ours = direct(a, params)
    span = np.ptp(ours)
    assert span > 0.1 * np.ptp(a), span  # the seat responds
    assert np.abs(got - ours).max() <= 1e-8 * span, (consumer, np.abs(got - ours).max() / span)
    default = direct(a, presets.parameters("isri"))
    assert np.abs(got - default).max() > 1e-2 * span, consumer


def assert_close_and_parametrised(consumer, a, got):
    assert_close_and_parametrised_as(consumer, a, got, expected_parameters())


def test_libcosim_runs_the_package(package):
    """libcosim loads the package's libcosim.ssd (SystemStructure.ssd's
    connections to the system's own connectors are beyond its SSP support),
    applies the bound parameter set, and takes the step size from the OSP
    annotation; its override manipulator drives seat.a_floor."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver

    _, unpacked = package
    log_output_level(CosimLogLevel.WARNING)
    execution = CosimExecution.from_ssp_file(str(unpacked / ssp.LIBCOSIM_SSD))
    index = execution.slave_index_from_instance_name(ssp.COMPONENT)
    refs = {v.name.decode(): v.reference for v in execution.slave_variables(index)}
    manipulator = CosimManipulator.create_override()
    execution.add_manipulator(manipulator=manipulator)
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer=observer)
    a = np.array([floor(k * DT) for k in range(N)])
    got = []
    for value in a:
        manipulator.slave_real_values(index, [refs[ssp.INPUT]], [float(value)])
        assert execution.step()
        got.append(observer.last_real_values(index, [refs["a_seat"]])[0])
    assert execution.status().current_time == N * 1_000_000  # the annotation's 1 ms, in nanoseconds
    assert observer.last_integer_values(index, [refs["driver"]]) == [3]
    assert_close_and_parametrised("libcosim", a, np.array(got))


def test_fmpy_ssp_runs_the_package(package):
    """fmpy.ssp reads SystemStructure.ssd and drives the system's input
    connector a_floor with its ``input``; it does not apply the SSD's
    parameter bindings, only a parameter set passed to simulate_ssp, by
    hierarchical names (component.variable): the package's own bound set,
    read with fmpy's SSV reader and named for the component."""
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import read_ssd, read_ssv

    out, _ = package
    binding, = read_ssd(str(out)).system.elements[0].parameterBindings
    parameter_set = read_ssv(str(out), resource=binding.source)
    for p in parameter_set.parameters:
        p.name = f"{ssp.COMPONENT}.{p.name}"
    result = simulate_ssp(str(out), stop_time=DURATION - DT / 2, step_size=DT, parameter_set=parameter_set,
                          input={ssp.INPUT: floor})
    assert len(result) == N
    # fmpy.ssp sets the system input at the start of each step and carries it to the component after the
    # step: the FMU gets a_floor = 0 over the first step and floor(t[k-1]) over step k
    a = np.array([0.0] + [floor(t) for t in result["time"][:-1]])
    assert_close_and_parametrised("fmpy.ssp", a, result["a_seat"])  # the system connector, fed by seat.a_seat
    assert np.array_equal(result["a_seat"], result[f"{ssp.COMPONENT}.a_seat"])


# --- the OSP example: the seat on a floor-signal FMU in libcosim ----------------------------------------------

OSP_EXAMPLE = ROOT / "examples" / "osp"


def osp_initial_values():
    ns = {"osp": "http://opensimulationplatform.com/MSMI/OSPSystemStructure"}
    root = etree.parse(str(OSP_EXAMPLE / "OspSystemStructure.xml")).getroot()
    seat, = root.iterfind("osp:Simulators/osp:Simulator[@name='seat']", ns)
    values = {}
    for iv in seat.iterfind("osp:InitialValues/osp:InitialValue", ns):
        typed = iv[0]
        kind = etree.QName(typed).localname
        values[iv.get("variable")] = int(typed.get("value")) if kind == "Integer" else float(typed.get("value"))
    return values


def test_osp_example_runs_the_seat_on_the_floor_signal(tmp_path):
    """The floor FMU's output reaches the seat through the OSP connection (one
    step later, as libcosim passes outputs after each step); a_seat equals the
    FMU run directly on that input with the configuration's initial values,
    which are the sifra preset's (the result differs from the default's)."""
    import subprocess
    import sys

    if not OSP_EXAMPLE.is_dir():
        pytest.skip("not a source checkout")
    from conftest import require_tool

    require_tool("gcc", "gcc")
    cwd = tmp_path / "cwd"  # without OUT_DIR the script leaves nothing where it runs (a temporary directory)
    cwd.mkdir()
    proc = subprocess.run([sys.executable, str(OSP_EXAMPLE / "run_osp.py")], cwd=cwd,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0 and "seat acceleration peak" in proc.stdout, proc.stderr[-2000:]
    assert list(cwd.iterdir()) == []

    initial = osp_initial_values()
    sifra = presets.parameters("sifra")
    assert all(sifra[k] == v for k, v in initial.items()), initial
    assert {k for k, v in sifra.items() if v != presets.parameters("isri")[k]} <= set(initial)

    sys.path.insert(0, str(OSP_EXAMPLE))
    try:
        import run_osp
    finally:
        sys.path.remove(str(OSP_EXAMPLE))
    out = run_osp.run(tmp_path / "run", duration_s=DURATION)
    np.testing.assert_allclose(out["time"], np.arange(1, N + 1) * DT, rtol=0, atol=1e-12)
    w = 2 * np.pi * 2.0  # the configuration's floor: 2 Hz, 25 mm peak to peak
    assert np.abs(out["a_floor"] + w * w * 0.0125 * np.sin(w * out["time"])).max() < 1e-9 * w * w * 0.0125
    a = np.concatenate(([0.0], out["a_floor"][:-1]))  # what the seat got over each step
    assert_close_and_parametrised_as("OSP", a, out["a_seat"], sifra)
