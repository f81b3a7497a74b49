"""The FMU's shared library as a C importer sees it.

tests/c/fmi_driver.c loads the library with dlopen and drives it through the
raw FMI 2.0 Co-Simulation API (normal run, forbidden calls in every state,
NULL arguments, reset, FMU state and corrupted blobs, bad inputs, step sizes
from 1e-9 s to 10 s, 200 instances, threads). Here it runs twice, each time
against a library compiled from the FMU's own sources/ folder:

- with gcc -fsanitize=address,undefined: any ASan/UBSan/LSan report fails;
- a plain -O1 -g build under valgrind (memcheck, full leak check), with the
  driver's --quick loop counts (fewer steps in the long loops, every check
  kept). valgrind is required: without it the test fails, it does not skip.

Also checked: the exported dynamic symbols of the shipped binary are exactly
the FMI 2.0 co-simulation functions, and it needs nothing but libc and libm.
tests/c/repro_bugs.c holds reproductions of FMU bugs found and fixed (they
stay as regression tests).

Needs gcc, make, binutils (nm, readelf) and valgrind (Debian: gcc make
binutils valgrind).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

import seatfmu

pytestmark = pytest.mark.skipif(sys.platform != "linux", reason="the C driver uses dlopen, gcc and ELF tools")

C_DIR = Path(__file__).resolve().parent / "c"
MODEL_IDENTIFIER = "SeatSuspension"

# FMI 2.0 standard, section 2.1 (common) and 4.2 (co-simulation): every
# function a co-simulation FMU exports, and nothing else.
FMI2_CS_FUNCTIONS = {
    # inquire platform and version, logging
    "fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2SetDebugLogging",
    # creation, destruction, initialization
    "fmi2Instantiate", "fmi2FreeInstance", "fmi2SetupExperiment", "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2Reset",
    # get and set values
    "fmi2GetReal", "fmi2GetInteger", "fmi2GetBoolean", "fmi2GetString",
    "fmi2SetReal", "fmi2SetInteger", "fmi2SetBoolean", "fmi2SetString",
    # FMU state
    "fmi2GetFMUstate", "fmi2SetFMUstate", "fmi2FreeFMUstate", "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate",
    # partial derivatives
    "fmi2GetDirectionalDerivative",
    # co-simulation
    "fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives", "fmi2DoStep", "fmi2CancelStep",
    "fmi2GetStatus", "fmi2GetRealStatus", "fmi2GetIntegerStatus", "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
}  # fmt: skip
assert len(FMI2_CS_FUNCTIONS) == 34

# Weak references the C runtime's startup files put into every shared
# object (gprof and transactional-memory hooks); nothing calls them.
CRT_WEAK = {"__gmon_start__", "_ITM_deregisterTMCloneTable", "_ITM_registerTMCloneTable", "__cxa_finalize"}
# Linker-defined section bounds that older binutils export from every .so.
LINKER_DEFINED = {"_edata", "_end", "__bss_start", "_init", "_fini"}

# The outputs fmi_driver.c treats as directly dependent on a_floor
# (declared_feedthrough); must match ModelStructure.
DRIVER_FEEDTHROUGH = {"a_seat", "a_suspension", "F_friction", "F_suspension", "friction_locked"}

SANITIZER_PATTERNS = ("ERROR: AddressSanitizer", "ERROR: LeakSanitizer", "runtime error:", "SUMMARY: UndefinedBehavior",
                      "AddressSanitizer:DEADLYSIGNAL")  # fmt: skip


def _need(tool: str, package: str) -> str:
    path = shutil.which(tool)
    if path is None:
        pytest.fail(f"{tool} is not installed; CI must install the Debian package '{package}' (apt-get install {package})")
    return path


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
    _need("make", "make")
    _need("gcc", "gcc")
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
    for name in ("model.c", "solver.c", "fmi2_cosim.c", "variables.h", "fmi2Functions.h"):
        assert (root / "sources" / name).is_file(), f"the FMU's sources/ folder lacks {name}"
    return root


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
    valgrind = _need("valgrind", "valgrind")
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
    _need("nm", "binutils")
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
    proc = _run(["ldd", str(binary)], timeout=60)
    assert proc.returncode == 0, _report(proc)
    libs = {}
    for line in proc.stdout.splitlines():
        m = re.match(r"\s*(\S+)\s+=>\s+(\S+)", line)
        if m:
            libs[m.group(1)] = Path(m.group(2))
    return libs


def test_undefined_symbols_come_only_from_libc_and_libm(fmu_unzipped):
    binary = _shipped_binary(fmu_unzipped)
    _need("readelf", "binutils")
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


def test_driver_feedthrough_list_matches_model_structure(fmu_unzipped):
    from fmpy import read_model_description

    md = read_model_description(str(fmu_unzipped / "modelDescription.xml"))
    declared = {u.variable.name for u in md.outputs if u.dependencies}
    assert declared == DRIVER_FEEDTHROUGH, (
        "ModelStructure changed: update declared_feedthrough() in tests/c/fmi_driver.c and DRIVER_FEEDTHROUGH"
    )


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
