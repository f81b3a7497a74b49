"""The FMI 3.0 FMU's aarch64-linux binary (cross-compiled with Debian's
gcc-aarch64-linux-gnu): a 64-bit ARM library that exports exactly the FMI 3.0
API and binds no glibc symbol newer than aarch64's oldest (2.17), and, run
under qemu-user by tests/c/fmi3_run.c cross-compiled for aarch64, gives the
x86_64-linux library's outputs and FMU states to the last bit, with states
that move between the two architectures both ways. The Python harness cannot
load an aarch64 library on this x86-64 machine: everything here goes through
the C runner. The FMI 2.0 FMU carries no ARM binary (FMI 2.0 has no platform
name for it; docs/architecture.md)."""

from __future__ import annotations

import re
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest

import seatfmu

from conftest import require_tool
from test_fmi3_platforms import RUNNER, fmi3_api, fmu3_dir  # noqa: F401 (fmu3_dir is a fixture)
from test_platforms import CASES, C_FLAGS, random_record, write_case

AARCH64_CC = "aarch64-linux-gnu-gcc"
SYSROOT = Path("/usr/aarch64-linux-gnu")  # Debian package libc6-arm64-cross (a dependency of the cross compiler)
OLDEST_GLIBC = (2, 17)  # the first glibc for aarch64


def version(text: str) -> tuple[int, ...]:
    return tuple(int(p) for p in text.split("."))


@pytest.fixture(scope="module")
def aarch64_library(fmu3_dir) -> Path:  # noqa: F811 (the imported fixture)
    lib = fmu3_dir / "binaries" / "aarch64-linux" / "SeatSuspension.so"
    if not lib.is_file():
        require_tool(AARCH64_CC, "gcc-aarch64-linux-gnu")  # skips (or fails in CI) when the build had none
        pytest.fail(f"{AARCH64_CC} is installed but the FMI 3.0 FMU has no binaries/aarch64-linux: rebuild it")
    return lib


def readelf(*args) -> str:
    return subprocess.run([require_tool("readelf", "binutils"), "-W", *map(str, args)], check=True,
                          capture_output=True, text=True).stdout


def test_aarch64_library_exports_the_fmi3_api_and_needs_glibc_2_17(fmu3_dir, aarch64_library):  # noqa: F811
    """From binutils' readelf (any ELF, whatever this machine's CPU), not from
    the build's own reading: the machine, the exported functions, every
    version of every undefined symbol and of the version needs, the libraries
    it needs, no symbol table; and the documentation states the bound measured."""
    assert "AArch64" in re.search(r"Machine:\s+(.*)", readelf("-h", aarch64_library)).group(1)
    dyn = readelf("--dyn-syms", aarch64_library)
    rows = [line.split() for line in dyn.splitlines() if re.match(r"\s*\d+:", line)]
    defined = {r[7] for r in rows if len(r) >= 8 and r[3] == "FUNC" and r[4] == "GLOBAL" and r[6] != "UND"}
    assert defined == fmi3_api(fmu3_dir), (sorted(fmi3_api(fmu3_dir) - defined), sorted(defined - fmi3_api(fmu3_dir)))
    # an undefined symbol reads "... FUNC GLOBAL DEFAULT UND sqrt@GLIBC_2.17 (3)"
    used = [tuple(r[7].split("@", 1)) for r in rows if len(r) >= 8 and r[6] == "UND" and "@" in r[7]]
    assert "sqrt" in {name for name, _ in used} and "pow" not in {name for name, _ in used}, used
    assert all(ver.startswith("GLIBC_") for _, ver in used), used
    too_new = [(name, ver) for name, ver in used if version(ver[6:]) > OLDEST_GLIBC]
    assert not too_new, too_new
    needs = re.findall(r"Name: (GLIBC_[\d.]+)\s+Flags", readelf("-V", aarch64_library))
    assert needs and max(version(v[6:]) for v in needs) <= OLDEST_GLIBC, needs
    oldest = ".".join(map(str, max(version(v[6:]) for v in needs)))
    assert set(re.findall(r"\(NEEDED\).*\[(.+)\]", readelf("-d", aarch64_library))) <= {"libc.so.6", "libm.so.6"}
    assert ".symtab" not in readelf("-S", aarch64_library)
    doc = (fmu3_dir / "documentation" / "index.html").read_text()
    assert f"<code>binaries/aarch64-linux</code> (64-bit ARM (aarch64) Linux, glibc {oldest} or newer)" in doc


@pytest.fixture(scope="module")
def runners(fmu3_dir, aarch64_library, tmp_path_factory):  # noqa: F811
    """fmi3_run compiled natively (for x86_64-linux) and for aarch64 (run
    under qemu-user, given the aarch64 libc explicitly: no binfmt needed);
    each a function (args) -> stdout."""
    x86 = fmu3_dir / "binaries" / "x86_64-linux" / "SeatSuspension.so"
    gcc = require_tool("gcc", "gcc")
    cross = require_tool(AARCH64_CC, "gcc-aarch64-linux-gnu")
    qemu = require_tool("qemu-aarch64", "qemu-user")
    assert (SYSROOT / "lib" / "ld-linux-aarch64.so.1").is_file(), \
        f"{AARCH64_CC} is installed without the aarch64 libc in {SYSROOT} (Debian package libc6-arm64-cross)"
    out = tmp_path_factory.mktemp("aarch64")
    include = f"-I{fmu3_dir / 'sources'}"
    subprocess.run([gcc, *C_FLAGS, include, str(RUNNER), "-o", str(out / "run"), "-ldl"], check=True)
    subprocess.run([cross, *C_FLAGS, include, str(RUNNER), "-o", str(out / "run-aarch64"), "-ldl"], check=True)

    def run(command, args):
        result = subprocess.run(command + [str(a) for a in args], capture_output=True, text=True, timeout=300)
        assert result.returncode == 0, result.stderr[-2000:]
        return result.stdout

    return {"x86_64": lambda *args: run([str(out / "run"), str(x86)], args),
            "aarch64": lambda *args: run([qemu, "-L", str(SYSROOT), str(out / "run-aarch64"), str(aarch64_library)],
                                         args)}


def steps(stdout: str) -> np.ndarray:
    return np.array([[float.fromhex(x) for x in line.split(":")[1].split()]
                     for line in stdout.splitlines() if line.startswith("step ")])


@pytest.mark.parametrize("case", CASES)  # a faded-in sine (the sweep point) and a random record
def test_aarch64_under_qemu_gives_the_x86_64_bits(runners, tmp_path, case):
    """Every output at every step, and the FMU state at the end, to the last
    bit: the core calls no inexact libm function (fmu_src/portable_math.h)
    and is built with -ffp-contract=off, so aarch64's fused multiply-add,
    which GCC would otherwise use there, rounds nothing differently."""
    params, a = CASES[case]()
    path, names = write_case(tmp_path / "case.txt", seatfmu.fmu_path(), params, a, 1e-3)
    values = {arch: steps(runners[arch](path, "save", len(a) - 1, tmp_path / f"{arch}.state"))
              for arch in ("x86_64", "aarch64")}
    assert values["x86_64"].shape == (len(a), len(names))
    differing = [n for n, column in zip(names, (values["x86_64"] != values["aarch64"]).T) if column.any()]
    assert not differing, differing
    assert (tmp_path / "x86_64.state").read_bytes() == (tmp_path / "aarch64.state").read_bytes()
    assert np.abs(values["x86_64"][:, names.index("travel")]).max() > 1e-3  # the seat moves


def test_fmu_states_move_between_x86_64_and_aarch64(runners, tmp_path):
    """A state serialised on one architecture restores on the other, and the
    run continues exactly as it would have without the interruption."""
    params, a = random_record()
    path, _ = write_case(tmp_path / "case.txt", seatfmu.fmu_path(), params, a, 1e-3)
    k = 1999
    whole = runners["x86_64"](path, "run").splitlines()
    assert len(whole) == len(a)
    for here, there in (("x86_64", "aarch64"), ("aarch64", "x86_64")):
        saved = tmp_path / f"{here}.state"
        runners[here](path, "save", k, saved)
        continued = runners[there](path, "restore", k, saved).splitlines()
        assert continued == whole[k + 1:], (here, there)


def test_fmi3_fmu_carries_three_platforms_and_validates_and_fmi2_carries_no_arm(fmu3_dir, aarch64_library):  # noqa: F811
    from fmpy.validation import validate_fmu

    require_tool("x86_64-w64-mingw32-gcc", "mingw-w64")
    fmu3 = seatfmu.fmu_path().parent / "SeatSuspension-fmi3.fmu"
    platforms = {n.split("/")[1] for n in zipfile.ZipFile(fmu3).namelist() if re.match(r"binaries/[^/]+/.", n)}
    assert platforms == {"x86_64-linux", "x86_64-windows", "aarch64-linux"}
    assert validate_fmu(str(fmu3)) == []
    # FMI 2.0's linux64 holds the x86-64 library: no ARM binary, and its page sends ARM users to the FMI 3.0 FMU
    with zipfile.ZipFile(seatfmu.fmu_path()) as zf:
        assert {n.split("/")[1] for n in zf.namelist() if re.match(r"binaries/[^/]+/.", n)} == {"linux64", "win64"}
        assert "aarch64-linux" in zf.read("documentation/index.html").decode()
