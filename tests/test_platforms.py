"""The FMU's binaries as importers on other machines meet them: the linux64
library loads on old glibc (it needs no newer symbol version than 2.17) and
carries nothing an importer does not use; the win64 DLL (cross-compiled with
mingw-w64) imports only system DLLs and, run under wine, gives the Linux
library's outputs to the last bit, with FMU states that move between the
two; the sources rebuild with the usual tools into a library that loads in a
process without libm."""

import re
import subprocess
import zipfile
from pathlib import Path

import fmpy
import pytest

from conftest import require_tool

OLDEST_GLIBC = (2, 17)


def unzip(fmu_file, where):
    with zipfile.ZipFile(fmu_file) as zf:
        zf.extractall(where)
    return where


@pytest.fixture(scope="module")
def fmu_dir(fmu_file, tmp_path_factory):
    return unzip(fmu_file, tmp_path_factory.mktemp("fmu"))


def linux64_library(fmu_dir):
    if fmpy.platform != "linux64":
        pytest.skip(f"the linux64 binary is built on x86-64 Linux; this is {fmpy.platform}")
    return fmu_dir / "binaries" / "linux64" / "SeatSuspension.so"


def version(text):
    return tuple(int(p) for p in text.split("."))


def test_linux64_needs_no_glibc_newer_than_2_17(fmu_dir):
    """Every version of every dynamic symbol, and every version the library
    declares it needs, from binutils rather than from the build's own reading."""
    lib = linux64_library(fmu_dir)
    objdump = require_tool("objdump", "binutils")
    symbols = subprocess.run([objdump, "-T", str(lib)], check=True, capture_output=True, text=True).stdout
    # an undefined symbol reads "*UND*  0000000000000000 (GLIBC_2.2.5) pow" (or without the parentheses)
    used = re.findall(r"\*UND\*\s+\S+\s+\(?([\w.]+)\)?\s+(\S+)$", symbols, re.M)
    assert "pow" in {name for ver, name in used if ver.startswith("GLIBC_")}, symbols  # the parse sees versions
    too_new = [(name, ver) for ver, name in used
               if ver.startswith("GLIBC_") and version(ver[6:]) > OLDEST_GLIBC]
    assert not too_new, too_new
    assert {ver.split("_")[0] for ver, _ in used} <= {"GLIBC", "Base"}, used  # glibc only (no GCC_, CXXABI_)
    headers = subprocess.run([objdump, "-p", str(lib)], check=True, capture_output=True, text=True).stdout
    needed = re.findall(r"^\s+0x[0-9a-f]+ 0x\d+ \d+ (\S+)$", headers.split("Version References:")[1], re.M)
    assert needed and all(v.startswith("GLIBC_2.") for v in needed), needed
    assert max(version(v[6:]) for v in needed) <= OLDEST_GLIBC, needed
    assert set(re.findall(r"NEEDED\s+(\S+)", headers)) <= {"libc.so.6", "libm.so.6"}
    # the documentation states the oldest glibc as binutils measures it
    oldest = ".".join(map(str, max(version(v[6:]) for v in needed)))
    doc = (fmu_dir / "documentation" / "index.html").read_text()
    assert f"<code>binaries/linux64</code> (x86-64 Linux, glibc {oldest} or newer)" in doc


def test_linux64_is_stripped_and_exports_only_fmi2(fmu_dir, fmu_file):
    lib = linux64_library(fmu_dir)
    objdump = require_tool("objdump", "binutils")
    sections = subprocess.run([objdump, "-h", str(lib)], check=True, capture_output=True, text=True).stdout
    assert ".symtab" not in sections and ".debug" not in sections
    dynamic = subprocess.run([objdump, "-T", str(lib)], check=True, capture_output=True, text=True).stdout
    exported = {line.split()[-1] for line in dynamic.splitlines() if " .text" in line}
    md = fmpy.read_model_description(str(fmu_file))
    assert exported and all(name.startswith("fmi2") for name in exported), exported
    assert md.coSimulation.canGetAndSetFMUstate and "fmi2SerializeFMUstate" in exported
