"""The FMI 3.0 FMU's binaries: x86_64-linux and x86_64-windows (mingw-w64)
export exactly the FMI 3.0 API, the DLL imports only system DLLs, and run
under wine it gives the Linux library's outputs to the last bit (as the FMI
2.0 FMU's, tests/c/test_platforms.py, whose case files tests/c/fmi3_run.c
reads), which are those of the FMI 2.0 FMU."""

from __future__ import annotations

import os
import re
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest

import seatfmu

from conftest import TESTS, require_tool
from test_platforms import CASES, C_FLAGS, write_case

RUNNER = TESTS / "c" / "fmi3_run.c"


@pytest.fixture(scope="module")
def fmu3_dir(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("fmi3")
    zipfile.ZipFile(seatfmu.fmu_path().parent / "SeatSuspension-fmi3.fmu").extractall(out)
    return out


def fmi3_api(fmu3_dir: Path) -> set[str]:
    header = (fmu3_dir / "sources" / "fmi3Functions.h").read_text()
    return set(re.findall(r"^FMI3_Export\s+\w+TYPE\s+(fmi3\w+);", header, re.M))


def test_linux_library_exports_exactly_the_fmi3_api(fmu3_dir):
    nm = require_tool("nm", "binutils")
    lib = fmu3_dir / "binaries" / "x86_64-linux" / "SeatSuspension.so"
    out = subprocess.run([nm, "-D", "--defined-only", str(lib)], check=True, capture_output=True, text=True).stdout
    defined = {line.split()[-1] for line in out.splitlines() if line.split() and line.split()[-2] == "T"}
    api = fmi3_api(fmu3_dir)
    assert len(api) == 75 and defined == api, (sorted(api - defined), sorted(defined - api))


def test_windows_dll_exports_the_fmi3_api_and_imports_only_system_dlls(fmu3_dir):
    objdump = require_tool("x86_64-w64-mingw32-objdump", "binutils-mingw-w64-x86-64")
    dll = fmu3_dir / "binaries" / "x86_64-windows" / "SeatSuspension.dll"
    if not dll.is_file():
        require_tool("x86_64-w64-mingw32-gcc", "mingw-w64")
        pytest.fail("mingw-w64 is installed but the FMU has no binaries/x86_64-windows")
    headers = subprocess.run([objdump, "-p", str(dll)], check=True, capture_output=True, text=True).stdout
    assert sorted(re.findall(r"DLL Name: (\S+)", headers)) == ["KERNEL32.dll", "msvcrt.dll"]
    exports = set(re.findall(r"^\s+\[\s*\d+\] (\w+)$", headers.split("[Ordinal/Name Pointer] Table")[1], re.M))
    assert exports == fmi3_api(fmu3_dir)


# One case: the core is the FMI 2.0 FMU's, tested on both there; the sweep point
# runs the most of it (variable damper angle: atan, tan, sin).
@pytest.mark.parametrize("case", ["sweep point"])
def test_windows_dll_under_wine_gives_the_linux_bits(fmu3_dir, tmp_path, case):
    gcc = require_tool("gcc", "gcc")
    mingw = require_tool("x86_64-w64-mingw32-gcc", "mingw-w64")
    wine = require_tool("wine", "wine")
    include = f"-I{fmu3_dir / 'sources'}"
    subprocess.run([gcc, *C_FLAGS, include, str(RUNNER), "-o", str(tmp_path / "run"), "-ldl"], check=True)
    subprocess.run([mingw, *C_FLAGS, include, str(RUNNER), "-o", str(tmp_path / "run.exe"), "-static"], check=True)
    params, a = CASES[case]()
    # the case from the FMI 2.0 description: the same value references, and the GUID is the token
    path, names = write_case(tmp_path / "case.txt", seatfmu.fmu_path(), params, a, 1e-3)
    runs = {}
    for platform, cmd in (("linux", [str(tmp_path / "run"), str(fmu3_dir / "binaries" / "x86_64-linux" /
                                                                  "SeatSuspension.so")]),
                          ("windows", [wine, str(tmp_path / "run.exe"), str(fmu3_dir / "binaries" / "x86_64-windows" /
                                                                            "SeatSuspension.dll")])):
        proc = subprocess.run(cmd + [str(path)], capture_output=True, text=True, timeout=600,
                              env={**os.environ, "WINEDEBUG": "-all"})
        assert proc.returncode == 0, proc.stderr[-2000:]
        runs[platform] = np.array([[float.fromhex(x) for x in line.split(":")[1].split()]
                                   for line in proc.stdout.replace("\r\n", "\n").splitlines() if line.startswith("step ")])
    assert runs["linux"].shape == (len(a), len(names))
    # every output to the last bit (the core calls no inexact libm function: fmu_src/portable_math.h)
    differing = [n for n, column in zip(names, (runs["linux"] != runs["windows"]).T) if column.any()]
    assert not differing, differing
    assert np.abs(runs["linux"][:, names.index("travel")]).max() > 1e-3
