"""FMI-LS-REF reference results inside both FMUs: the manifest
extra/org.fmi-standard.fmi-ls-ref/fmi-ls-manifest.xml validates against the
layered standard's schemas (local copies in ../shared/fmi-ls-ref), lists an
input and the expected outputs of a sine and a random run, and those are
what the FMU computes: through fmpy on both FMUs, and through another
importer (the Reference FMUs' fmusim) within the tolerance the manifest
states."""

from __future__ import annotations

import io
import re
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu

import seatfmu

from conftest import require_developer_file, require_developer_tool, require_libraries

LS_REF = "extra/org.fmi-standard.fmi-ls-ref"
FMUS = {"fmi2": "SeatSuspension.fmu", "fmi3": "SeatSuspension-fmi3.fmu"}


def fmu(version: str) -> Path:
    return seatfmu.fmu_path().parent / FMUS[version]


def manifest(path: Path):
    from lxml import etree

    return etree.fromstring(zipfile.ZipFile(path).read(f"{LS_REF}/fmi-ls-manifest.xml"))


def table(path: Path, name: str) -> np.ndarray:
    return np.genfromtxt(io.BytesIO(zipfile.ZipFile(path).read(f"{LS_REF}/{name}")), delimiter=",", names=True)


def runs(path: Path) -> list[tuple[str, str, float]]:
    """(input file, output file, stated tolerance) of each reference run."""
    related = manifest(path).findall("Related")
    inputs = [r.get("source") for r in related if r.get("role") == "testcase"]
    out = []
    for r in related:
        if r.get("role") == "result":
            source = r.get("source")
            stated = re.search(r"within (\S+) of each output's range", r.get("description"))
            assert stated, r.get("description")
            (inp,) = [i for i in inputs if i in r.get("description")]
            out.append((inp, source, float(stated.group(1))))
    return out


@pytest.mark.parametrize("version", FMUS)
def test_manifest_validates_against_the_layered_standard_schemas(version, tmp_path):
    from lxml import etree

    schemas = require_developer_file("fmi-ls-ref/fmi3LayeredStandardReferenceManifest.xsd",
                                     "the FMI-LS-REF schemas (modelica/fmi-ls-ref), local copies for offline "
                                     "validation").parent
    # the schema imports and includes by URL: point them at the local copies
    text = (schemas / "fmi3LayeredStandardReferenceManifest.xsd").read_text()
    text = re.sub(r'schemaLocation="https://[^"]*/(fmi3\w+\.xsd)"', lambda m: f'schemaLocation="{schemas / m.group(1)}"',
                  text)
    local = tmp_path / "manifest.xsd"
    local.write_text(text)
    schema = etree.XMLSchema(etree.parse(str(local)))
    doc = manifest(fmu(version))
    assert schema.validate(doc), schema.error_log
    names = set(zipfile.ZipFile(fmu(version)).namelist())
    sources = [r.get("source") for r in doc.findall("Related")]
    assert len(sources) == 4 and all(f"{LS_REF}/{s}" in names for s in sources)


def test_both_fmus_carry_the_same_reference_files():
    for name in [r.get("source") for r in manifest(fmu("fmi2")).findall("Related")] + ["fmi-ls-manifest.xml"]:
        assert (zipfile.ZipFile(fmu("fmi2")).read(f"{LS_REF}/{name}")
                == zipfile.ZipFile(fmu("fmi3")).read(f"{LS_REF}/{name}")), name


def worst(result, expected) -> float:
    """The largest difference of any output, as a fraction of its range."""
    out = 0.0
    for name in expected.dtype.names[1:]:
        scale = np.ptp(expected[name]) or 1.0
        out = max(out, float(np.max(np.abs(np.asarray(result[name], dtype=float) - expected[name]))) / scale)
    return out


@pytest.mark.parametrize("version", FMUS)
def test_fmpy_reproduces_the_reference_results(version):
    path = fmu(version)
    for inp, out, tolerance in runs(path):
        signal, expected = table(path, inp), table(path, out)
        assert expected["stop_impacts"][-1] > 0  # the runs reach the stops
        t = signal["time"]
        result = simulate_fmu(str(path), stop_time=float(t[-1]), output_interval=float(t[1] - t[0]), input=signal)
        assert len(result) == len(expected) and np.array_equal(result["time"], expected["time"])
        assert worst(result, expected) <= tolerance, (out, worst(result, expected))


def test_fmusim_reproduces_the_reference_results(tmp_path):
    fmusim = require_libraries(require_developer_tool("fmusim.linux64", "the Reference FMUs' FMI importer"),
                               "libxml2, libminizip1, libsundials-cvode6")
    path = fmu("fmi3")
    for inp, out, tolerance in runs(path):
        (tmp_path / inp).write_bytes(zipfile.ZipFile(path).read(f"{LS_REF}/{inp}"))
        expected = table(path, out)
        t = expected["time"]
        cmd = [str(fmusim), "--interface-type", "cs", "--stop-time", repr(float(t[-1])), "--output-interval",
               repr(float(t[1] - t[0])), "--input-file", str(tmp_path / inp), "--output-file", str(tmp_path / out)]
        for name in expected.dtype.names[1:]:
            cmd += ["--output-variable", name]
        proc = subprocess.run(cmd + [str(path)], capture_output=True, text=True, timeout=120)
        assert proc.returncode == 0, proc.stdout + proc.stderr
        result = np.genfromtxt(tmp_path / out, delimiter=",", names=True)
        assert len(result) == len(expected)
        assert worst(result, expected) <= tolerance, (out, worst(result, expected))


def test_fmusim_with_early_return_allowed(tmp_path):
    """fmusim as an importer that allows early return: it records a row at
    every early return, one per stop impact of the reference run, in the
    step where that run's counter rises, each at the stop's edge."""
    fmusim = require_libraries(require_developer_tool("fmusim.linux64", "the Reference FMUs' FMI importer"),
                               "libxml2, libminizip1, libsundials-cvode6")
    path = fmu("fmi3")
    inp, out, tolerance = runs(path)[0]
    (tmp_path / inp).write_bytes(zipfile.ZipFile(path).read(f"{LS_REF}/{inp}"))
    expected = table(path, out)
    t = expected["time"]
    cmd = [str(fmusim), "--interface-type", "cs", "--early-return-allowed", "--stop-time", repr(float(t[-1])),
           "--output-interval", repr(float(t[1] - t[0])), "--input-file", str(tmp_path / inp),
           "--output-file", str(tmp_path / out), "--output-variable", "a_seat", "--output-variable", "travel",
           "--output-variable", "stop_impacts", "--output-variable", "stop_contact"]
    proc = subprocess.run(cmd + [str(path)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    result = np.genfromtxt(tmp_path / out, delimiter=",", names=True)
    # (fmusim counts its communication points as it likes: 0.018 for 9 * 0.002)
    nearest = np.abs(result["time"][:, None] - t[None, :]).min(axis=1)
    on_grid = nearest < 1e-12
    extra = result[~on_grid]
    assert len(extra) == int(expected["stop_impacts"][-1]) > 0  # a row at each impact
    assert set(np.abs(extra["stop_contact"])) == {1.0}  # each in the stop just entered
    grid = result[on_grid]
    assert len(grid) == len(t)
    # each at an impact of the reference run: in a step where its counter rises, at the stop's edge
    rises = t[1:][np.diff(expected["stop_impacts"]) > 0]
    after = np.searchsorted(t, extra["time"])
    assert set(t[after]) == set(rises)
    assert np.ptp(np.abs(extra["travel"])) < 1e-9 * np.max(np.abs(extra["travel"]))
    # (the rows on the grid are not compared with the reference: after an early return fmusim
    # sets the input it interpolates at that time, where the reference run held the sample)
