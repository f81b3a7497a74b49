"""The FMU's shared library as a C importer sees it.

tests/c/fmi_driver*.c load the library with dlopen and drive it through the
raw FMI 2.0 Co-Simulation API (normal run, every function in every state
against tests/fmi2_states.json, NULL arguments, reset, FMU state and
corrupted blobs, bad inputs, step sizes from 1e-9 s to 10 s, feedthrough as
ModelStructure declares it, 200 instances, threads). Here it runs twice, each
time against a library compiled from every .c file of the FMU's own sources/
folder:

- with gcc -fsanitize=address,undefined: any ASan/UBSan/LSan report fails;
- a plain -O1 -g build under valgrind (memcheck, full leak check), with the
  driver's --quick loop counts (fewer steps in the long loops, every check
  kept).

Also checked: the exported dynamic symbols of the shipped binary are exactly
the FMI 2.0 co-simulation functions, and it needs nothing but libc and libm.
tests/c/repro_bugs.c holds reproductions of FMU bugs found and fixed (they
stay as regression tests).

Needs gcc, make, binutils (nm, readelf) and valgrind (Debian: gcc make
binutils valgrind); without one a test skips naming it (and fails under
SEATFMU_REQUIRE_TOOLS=1, as in CI).
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import pytest
from conftest import TESTS, require_tool

import seatfmu

pytestmark = pytest.mark.skipif(sys.platform != "linux", reason="the C driver uses dlopen, gcc and ELF tools")

C_DIR = TESTS / "c"
MODEL_IDENTIFIER = "SeatSuspension"

# FMI 2.0 standard, sections 2.1 (common) and 4.2 (co-simulation): the 34
# functions a co-simulation FMU exports, and nothing else; the state table
# lists each once.
FMI2_CS_FUNCTIONS = set(json.loads((TESTS / "fmi2_states.json").read_text())["functions"])
assert len(FMI2_CS_FUNCTIONS) == 34

# Weak references the C runtime's startup files put into every shared
# object (gprof and transactional-memory hooks); nothing calls them.
CRT_WEAK = {"__gmon_start__", "_ITM_deregisterTMCloneTable", "_ITM_registerTMCloneTable", "__cxa_finalize"}
# Linker-defined section bounds that older binutils export from every .so.
LINKER_DEFINED = {"_edata", "_end", "__bss_start", "_init", "_fini"}

SANITIZER_PATTERNS = ("ERROR: AddressSanitizer", "ERROR: LeakSanitizer", "runtime error:", "SUMMARY: UndefinedBehavior",
                      "AddressSanitizer:DEADLYSIGNAL")  # fmt: skip


def _run(cmd: list[str], timeout: float, env: dict | None = None) -> subprocess.CompletedProcess:
    try:
        return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env, check=False)
    except subprocess.TimeoutExpired as exc:
        pytest.fail(f"{' '.join(cmd)} did not finish in {timeout} s (hang?)\n{exc.stdout or ''}{exc.stderr or ''}")


def _report(proc: subprocess.CompletedProcess) -> str:
    out = proc.stdout[-6000:]
    err = proc.stderr[-6000:]
    return f"exit code {proc.returncode}\n--- stdout (tail) ---\n{out}\n--- stderr (tail) ---\n{err}"


def _make(targets: list[str], out_dir: Path, sources: Path, timeout: float = 300):
    require_tool("make", "make")
    require_tool("gcc", "gcc")
    cmd = ["make", "-s", "-j2", "-C", str(C_DIR), *targets, f"OUT={out_dir}", f"SRC={sources}",
           f"PYTHON={sys.executable}", "CC=gcc"]  # fmt: skip
    return _run(cmd, timeout)


@pytest.fixture(scope="module")
def fmu_unzipped(tmp_path_factory) -> Path:
    """The built FMU, unzipped: sources/ (with variables.h) and binaries/."""
    fmu = seatfmu.fmu_path()
    root = tmp_path_factory.mktemp("fmu")
    with zipfile.ZipFile(fmu) as zf:
        zf.extractall(root)
    assert (root / "sources" / "fmi2Functions.h").is_file(), "the FMU's sources/ folder lacks fmi2Functions.h"
    return root


def test_sources_folder_holds_exactly_the_source_files_the_model_description_lists(fmu_unzipped):
    """The Makefile compiles every .c file of sources/, an importer the
    <SourceFiles> of the model description: the same set."""
    root = ET.parse(fmu_unzipped / "modelDescription.xml").getroot()
    listed = {f.get("name") for f in root.findall("CoSimulation/SourceFiles/File")}
    shipped = {p.name for p in (fmu_unzipped / "sources").glob("*.c")}
    assert listed, "the model description lists no <SourceFiles>"
    assert listed == shipped, f"listed only: {sorted(listed - shipped)}; shipped only: {sorted(shipped - listed)}"


@pytest.fixture(scope="module")
def asan_build(fmu_unzipped, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("asan")
    proc = _make(["asan", f"{out}/asan/repro_bugs"], out, fmu_unzipped / "sources")
    assert proc.returncode == 0, "sanitizer build failed\n" + _report(proc)
    return out


def _driver_passed(proc: subprocess.CompletedProcess) -> None:
    report = _report(proc)
    assert proc.returncode == 0, "fmi_driver failed\n" + report
    assert re.search(r"^fmi_driver: \d+ scenarios passed, 0 failed", proc.stdout, re.MULTILINE), report
    assert "check failed" not in proc.stdout, report
    assert not re.search(r"^FAIL", proc.stdout, re.MULTILINE), report


def test_driver_under_address_and_undefined_behaviour_sanitizers(asan_build):
    env = dict(os.environ)
    env.update(
        ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:abort_on_error=0:exitcode=86:"
        "detect_stack_use_after_return=1:strict_string_checks=1:check_initialization_order=1",
        UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:exitcode=87",
    )
    env.pop("LD_PRELOAD", None)
    lib = asan_build / "asan" / f"{MODEL_IDENTIFIER}.so"
    proc = _run([str(asan_build / "asan" / "fmi_driver"), str(lib)], timeout=240, env=env)
    _driver_passed(proc)
    for pattern in SANITIZER_PATTERNS:
        assert pattern not in proc.stderr and pattern not in proc.stdout, _report(proc)


def test_driver_under_valgrind(fmu_unzipped, tmp_path):
    valgrind = require_tool("valgrind", "valgrind")
    proc = _make(["valgrind"], tmp_path, fmu_unzipped / "sources")
    assert proc.returncode == 0, "build failed\n" + _report(proc)
    cmd = [valgrind, "--error-exitcode=1", "--leak-check=full", "--show-leak-kinds=definite,indirect",
           "--errors-for-leak-kinds=definite,indirect", "--quiet",
           str(tmp_path / "valgrind" / "fmi_driver"), str(tmp_path / "valgrind" / f"{MODEL_IDENTIFIER}.so"),
           "--quick"]  # fmt: skip
    proc = _run(cmd, timeout=300)
    _driver_passed(proc)
    # --quiet: valgrind says nothing unless it found something.
    findings = [line for line in proc.stderr.splitlines() if re.match(r"==\d+==", line)]
    assert not findings, "valgrind reported:\n" + "\n".join(findings[:80])


def _nm(binary: Path, *flags: str) -> list[tuple[str, str]]:
    """(type letter, name without @version) for each dynamic symbol."""
    require_tool("nm", "binutils")
    proc = _run(["nm", "-D", *flags, str(binary)], timeout=60)
    assert proc.returncode == 0, _report(proc)
    symbols = []
    for line in proc.stdout.splitlines():
        parts = line.split()
        if len(parts) < 2:
            continue
        kind, name = parts[-2], parts[-1]
        symbols.append((kind, name.split("@")[0]))
    return symbols


def _shipped_binary(fmu_unzipped: Path) -> Path:
    binary = fmu_unzipped / "binaries" / "linux64" / f"{MODEL_IDENTIFIER}.so"
    assert binary.is_file(), f"the FMU has no {binary.relative_to(fmu_unzipped)}"
    return binary


def test_exported_symbols_are_exactly_the_fmi2_cosimulation_api(fmu_unzipped):
    defined = {name for _, name in _nm(_shipped_binary(fmu_unzipped), "--defined-only")} - LINKER_DEFINED
    missing, extra = FMI2_CS_FUNCTIONS - defined, defined - FMI2_CS_FUNCTIONS
    assert not missing and not extra, f"missing FMI functions: {sorted(missing)}; not FMI: {sorted(extra)}"
    kinds = {name: kind for kind, name in _nm(_shipped_binary(fmu_unzipped), "--defined-only")}
    not_code = {n: k for n, k in kinds.items() if n in FMI2_CS_FUNCTIONS and k != "T"}
    assert not not_code, f"FMI functions that are not plain global code symbols: {not_code}"


def _system_libraries(binary: Path) -> dict[str, Path]:
    """The libraries the loader resolves for the binary's NEEDED entries."""
    proc = _run([require_tool("ldd", "libc-bin"), str(binary)], timeout=60)
    assert proc.returncode == 0, _report(proc)
    libs = {}
    for line in proc.stdout.splitlines():
        m = re.match(r"\s*(\S+)\s+=>\s+(\S+)", line)
        if m:
            libs[m.group(1)] = Path(m.group(2))
    return libs


def test_undefined_symbols_come_only_from_libc_and_libm(fmu_unzipped):
    binary = _shipped_binary(fmu_unzipped)
    require_tool("readelf", "binutils")
    dyn = _run(["readelf", "-d", "-W", str(binary)], timeout=60)
    needed = set(re.findall(r"\(NEEDED\)\s+Shared library: \[([^\]]+)\]", dyn.stdout))
    assert needed <= {"libc.so.6", "libm.so.6"}, f"the FMU needs more than libc and libm: {sorted(needed)}"

    libs = _system_libraries(binary)
    provided: set[str] = set()
    for soname in ("libc.so.6", "libm.so.6"):
        if soname in libs:
            provided |= {name for _, name in _nm(libs[soname], "--defined-only")}
    assert provided, f"could not resolve libc/libm for {binary.name}: {libs}"

    undefined = _nm(binary, "--undefined-only")
    strange = [
        (kind, name)
        for kind, name in undefined
        if not (name in provided or (kind in ("w", "v") and name in CRT_WEAK))
    ]
    assert not strange, f"undefined symbols not provided by libc or libm: {strange}"


def test_generated_header_reads_the_model_description_as_fmpy_does(fmu_unzipped, tmp_path):
    """gen_header.py (the driver's view of the interface) against fmpy's
    reading of the same model description: the outputs, their value
    references and which depend on the input."""
    from fmpy import read_model_description

    header = tmp_path / "fmi_driver_generated.h"
    proc = _run([sys.executable, str(C_DIR / "gen_header.py"), str(fmu_unzipped / "modelDescription.xml"),
                 str(C_DIR.parent / "fmi2_states.json"), str(header)], timeout=60)  # fmt: skip
    assert proc.returncode == 0, _report(proc)
    text = header.read_text()
    generated = {name: (int(vr), flag == "1")
                 for name, vr, flag in re.findall(r'X\("(\w+)", (\d+)u, \'[RIB]\', ([01])\)', text)}
    md = read_model_description(str(fmu_unzipped / "modelDescription.xml"))
    inputs = {v.name for v in md.modelVariables if v.causality == "input"}
    expected = {u.variable.name: (u.variable.valueReference, any(d.name in inputs for d in u.dependencies))
                for u in md.outputs}
    assert generated == expected
    assert f'#define MD_GUID "{md.guid}"' in text


# Regression tests: bugs this driver found, each reproduced by tests/c/repro_bugs.c
# (exit 1 while the bug is there) and since fixed.
FIXED_BUGS = {
    "input-derivative-order": "fmi2SetRealInputDerivatives returned at the first order != 1 entry, "
    "dropping the entries after it",
    "deserialize-tolerances": "fmi2DeSerializeFMUstate accepted atol = inf and rtol >= 1, which "
    "fmi2ExitInitializationMode refuses",
    "tight-tolerance-message": "an unattainable tolerance was reported as 'the state became NaN or infinite' "
    "(the RMS error norm overflowed)",
}


@pytest.mark.parametrize("name", list(FIXED_BUGS))
def test_known_fmu_bug_is_fixed(name, asan_build):
    """Each reproduction exits 0 once its bug is fixed; 1 means it is back,
    anything else (e.g. a sanitizer report) is another failure."""
    env = dict(os.environ, ASAN_OPTIONS="halt_on_error=1:detect_leaks=1", UBSAN_OPTIONS="halt_on_error=1")
    binary, lib = asan_build / "asan" / "repro_bugs", asan_build / "asan" / f"{MODEL_IDENTIFIER}.so"
    proc = _run([str(binary), str(lib), name], timeout=60, env=env)
    assert proc.returncode in (0, 1), "the reproduction could not run\n" + _report(proc)
    assert proc.returncode == 0, f"{FIXED_BUGS[name]}: back again\n{proc.stdout}"
