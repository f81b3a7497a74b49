"""The FMU as a file: contents, documentation, and its sources/ compiled
elsewhere (fmpy's builder, plain CMake) simulating like the shipped binary."""

import re
import shutil
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description

import seatfmu
from conftest import require_tool
from seatfmu import presets


def unzip(fmu_file, where):
    with zipfile.ZipFile(fmu_file) as zf:
        zf.extractall(where)
    return where


def reference_run(path):
    t = np.arange(0, 2.0001, 1e-3)
    a = 4.0 * np.sin(2 * np.pi * 1.7 * t) + 1.5 * np.sign(np.sin(2 * np.pi * 0.6 * t))
    with seatfmu.SeatFMU(path) as fmu:
        return fmu.simulate(t, a, params=presets.parameters("sifra", "two_dof"),
                            outputs=("a_seat", "travel", "stop_impacts"))


def test_fmu_contents_and_documentation(fmu_file, tmp_path):
    d = unzip(fmu_file, tmp_path / "fmu")
    md = read_model_description(str(d))
    listed = [f for b in md.buildConfigurations for fs in b.sourceFileSets for f in fs.sourceFiles]
    assert "fmi2_cosim.c" in listed and "body_tree.c" in listed
    generated = ["variables.h", "parameters.h", "variable_table.h"]
    for name in ("modelDescription.xml", "binaries/linux64/SeatSuspension.so", "sources/CMakeLists.txt",
                 "documentation/index.html", *(f"sources/{f}" for f in listed + generated)):
        assert (d / name).is_file(), name
    # the one list of C sources: nothing compiled that the XML does not name
    assert sorted(f.name for f in (d / "sources").glob("*.c")) == sorted(listed)
    doc = (d / "documentation" / "index.html").read_text()
    for v in md.modelVariables:
        assert f"<td>{v.name}</td>" in doc, v.name
    assert "../shared" not in doc
    assert "4 = body_tree" in doc and "2 = variable_angle" in doc
    assert md.guid in (d / "sources" / "variables.h").read_text()
    # every parameter preset of the package ships in resources/
    presets_dir = Path(seatfmu.__file__).parent / "fmu" / "presets"
    for ssv in presets_dir.glob("*.ssv"):
        assert (d / "resources" / ssv.name).read_bytes() == ssv.read_bytes(), ssv.name


def test_generated_variable_table_follows_the_model_description(fmu_file, tmp_path):
    """Every variable of the XML is a row of the generated table, with its
    value reference, type, min/max; every parameter a field of ModelParams
    with its start value; fmu_src/ holds no generated file."""
    d = unzip(fmu_file, tmp_path / "fmu")
    md = read_model_description(str(d))
    table = (d / "sources" / "variable_table.h").read_text()
    params = (d / "sources" / "parameters.h").read_text()
    for v in md.modelVariables:
        row = re.search(rf'\{{{v.valueReference}u, "{v.name}", [^\n]*VT_{v.type.upper()}, VC_{v.causality.upper()}',
                        table)
        assert row, v.name
        if v.causality == "parameter":
            assert re.search(rf"\b(double|int) {v.name};", params), v.name
            default = re.search(rf"^    ([^,\n]+), /\* {v.name} \*/", params, re.M).group(1)
            assert float(default) == float(v.start), v.name
    root = Path(seatfmu.__file__).resolve().parent.parent
    if (root / "fmu_src").is_dir():
        assert not {"variables.h", "parameters.h", "variable_table.h"} & {f.name for f in (root / "fmu_src").iterdir()}


def test_no_hand_written_c_file_spells_a_seat_parameter_outside_the_physics():
    """Parameter names appear among the C sources only in the physics
    (model.c, body_tree.c); the rest goes through the generated table."""
    root = Path(seatfmu.__file__).resolve().parent.parent
    if not (root / "fmu_src").is_dir():
        pytest.skip("not a source checkout")
    md = read_model_description(str(root / "modelDescription.xml"))
    seat_parameters = [v.name for v in md.modelVariables if v.causality == "parameter"
                       and v.name not in ("rtol", "atol", "max_internal_steps")]  # solver settings
    for f in sorted((root / "fmu_src").glob("*.[ch]")):
        if f.name in ("model.c", "body_tree.c"):
            continue
        code = re.sub(r"/\*.*?\*/", "", f.read_text(), flags=re.S)  # comments may name them
        spelled = [n for n in seat_parameters if re.search(rf"\b{n}\b", code)]
        assert not spelled, (f.name, spelled)


def test_c_files_stay_small():
    root = Path(seatfmu.__file__).resolve().parent.parent
    if not (root / "fmu_src").is_dir():
        pytest.skip("not a source checkout")
    for f in (root / "fmu_src").glob("*.[ch]"):
        assert len(f.read_text().splitlines()) <= 700, f.name


def rebuild_check(d, shipped):
    rebuilt = reference_run(d)
    for k in shipped:
        np.testing.assert_allclose(rebuilt[k], shipped[k], rtol=0, atol=1e-12 * np.abs(shipped[k]).max())


@pytest.mark.parametrize("compiler", ["gcc", "clang"])
def test_sources_build_with_fmpy_and_simulate_alike(fmu_file, tmp_path, monkeypatch, compiler):
    """fmpy's builder in a clean directory, with all warnings as errors."""
    from fmpy.build import build_platform_binary

    require_tool(compiler, compiler)  # the Debian packages are named like the compilers
    require_tool("cmake", "cmake")
    monkeypatch.setenv("CC", compiler)  # CMake takes the compiler from CC in a fresh build directory
    shipped = reference_run(fmu_file)
    d = unzip(fmu_file, tmp_path / "fmu")
    shutil.rmtree(d / "binaries")
    (tmp_path / "cmake-build").mkdir()
    build_platform_binary(str(d), build_dir=str(tmp_path / "cmake-build"), all_warnings=True,
                          cmake_options={"CMAKE_C_FLAGS:STRING": "-Werror"})
    cache = (tmp_path / "cmake-build" / "CMakeCache.txt").read_text()
    assert f"CMAKE_C_COMPILER:FILEPATH={shutil.which(compiler)}\n" in cache
    assert (d / "binaries" / "linux64" / "SeatSuspension.so").is_file()
    rebuild_check(d, shipped)


def test_sources_build_with_their_own_cmakelists(fmu_file, tmp_path):
    """The FMU's CMakeLists.txt compiles the sources the XML lists."""
    require_tool("cmake", "cmake")
    shipped = reference_run(fmu_file)
    d = unzip(fmu_file, tmp_path / "fmu")
    shutil.rmtree(d / "binaries")
    build = tmp_path / "b"
    subprocess.run(["cmake", "-S", str(d / "sources"), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
                    "-DCMAKE_C_FLAGS=-Wall -Wextra -Werror"], check=True, capture_output=True)
    subprocess.run(["cmake", "--build", str(build)], check=True, capture_output=True)
    (d / "binaries" / "linux64").mkdir(parents=True)
    shutil.copy(build / "SeatSuspension.so", d / "binaries" / "linux64" / "SeatSuspension.so")
    rebuild_check(d, shipped)


def test_build_refuses_an_invalid_model_description(tmp_path, monkeypatch):
    import importlib.util
    from pathlib import Path

    root = Path(seatfmu.__file__).resolve().parent.parent
    if not (root / "build_fmu.py").exists():
        pytest.skip("not a source checkout")
    spec = importlib.util.spec_from_file_location("build_fmu", root / "build_fmu.py")
    build_fmu = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(build_fmu)
    bad = tmp_path / "modelDescription.xml"
    text = (root / "modelDescription.xml").read_text()
    bad.write_text(text.replace('causality="input"', 'causality="sideways"'))
    with pytest.raises(build_fmu.BuildError, match="not a valid FMI 2.0"):
        build_fmu.read_model_description(bad)
    bad.write_text(text.replace('valueReference="201"', 'valueReference="200"'))
    with pytest.raises(build_fmu.BuildError, match="value reference 200"):
        build_fmu.read_model_description(bad)


def test_installed_package_carries_a_working_fmu():
    """`pip install .` builds the FMU into the wheel (CI installs that way);
    an editable install has none and uses the checkout's build/."""
    import sysconfig
    from pathlib import Path

    from fmpy.validation import validate_fmu

    path = Path(sysconfig.get_paths()["platlib"]) / "seatfmu" / "SeatSuspension.fmu"  # the wheel is not pure
    if not path.exists():
        pytest.skip("seatfmu is installed editable (or not at all): the FMU lives in the checkout's build/")
    assert validate_fmu(str(path)) == []
    out = reference_run(path)
    assert np.isfinite(out["a_seat"]).all() and np.abs(out["travel"]).max() > 0


def test_fmi2GetStatus_logs_the_status_it_returns(fmu_file, tmp_path):
    """The logged status and the returned one agree (an importer filters its
    log by status)."""
    import ctypes

    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2Discard
    from fmpy.fmi2 import defaultCallbacks

    md = read_model_description(str(fmu_file))
    logged = []

    def logger(env, name, status, category, message):
        logged.append((status, message.decode()))

    callback = fmi2CallbackLoggerTYPE(logger)
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = callback
    callbacks.allocateMemory = defaultCallbacks.allocateMemory
    callbacks.freeMemory = defaultCallbacks.freeMemory
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(fmu_file), str(tmp_path / "x")),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="status")
    fmu.instantiate(callbacks=callbacks)
    try:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        value = ctypes.c_int()
        status = fmu.dll.fmi2GetStatus(fmu.component, 0, ctypes.byref(value))  # fmi2DoStepStatus
        assert status == fmi2Discard
        assert [s for s, m in logged if m.startswith("fmi2GetStatus")] == [status]
    finally:
        fmu.terminate()
        fmu.freeInstance()
