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

from conftest import ROOT, TESTS, require_tool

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
    # an undefined symbol reads "*UND*  0000000000000000 (GLIBC_2.2.5) sqrt" (or without the parentheses)
    used = re.findall(r"\*UND\*\s+\S+\s+\(?([\w.]+)\)?\s+(\S+)$", symbols, re.M)
    assert "sqrt" in {name for ver, name in used if ver.startswith("GLIBC_")}, symbols  # the parse sees versions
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


# --- win64: the DLL, run under wine against the Linux library ------------------------------------------------

PROGRAM = TESTS / "c" / "platform" / "fmu_run.c"
C_FLAGS = ["-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-pedantic"]


@pytest.fixture(scope="module")
def runners(fmu_dir, tmp_path_factory):
    """fmu_run compiled natively (for the linux64 library) and with mingw-w64
    (for the win64 DLL, run under wine); each a function (args) -> stdout."""
    lib = linux64_library(fmu_dir)
    gcc = require_tool("gcc", "gcc")
    mingw = require_tool("x86_64-w64-mingw32-gcc", "mingw-w64")
    wine = require_tool("wine", "wine")
    out = tmp_path_factory.mktemp("runners")
    include = f"-I{fmu_dir / 'sources'}"
    subprocess.run([gcc, *C_FLAGS, include, str(PROGRAM), "-o", str(out / "fmu_run"), "-ldl"], check=True)
    # a static runtime, so that wine needs no mingw DLLs
    subprocess.run([mingw, *C_FLAGS, include, str(PROGRAM), "-o", str(out / "fmu_run.exe"), "-static"], check=True)
    dll = fmu_dir / "binaries" / "win64" / "SeatSuspension.dll"
    assert dll.is_file(), "the FMU carries no win64 binary though mingw-w64 is installed"

    def run(command, args):
        result = subprocess.run(command + [str(a) for a in args], capture_output=True, text=True, timeout=600,
                                env={**__import__("os").environ, "WINEDEBUG": "-all"})
        assert result.returncode == 0, result.stderr[-2000:]
        return result.stdout.replace("\r\n", "\n")

    return {"linux64": lambda *args: run([str(out / "fmu_run"), str(lib)], args),
            "win64": lambda *args: run([wine, str(out / "fmu_run.exe"), str(dll)], args)}


def bits(x):
    import struct

    return struct.pack(">d", float(x)).hex()


def write_case(path, fmu_dir, params, a, dt):
    """The case file fmu_run reads (its header comment): every double as its bits."""
    md = fmpy.read_model_description(str(fmu_dir))
    by_name = {v.name: v for v in md.modelVariables}
    lines = [f"guid {md.guid}", f"dt {bits(dt)}"]
    for name, value in params.items():
        v = by_name[name]
        lines.append(f"real {v.valueReference} {bits(value)}" if v.type == "Real"
                     else f"integer {v.valueReference} {int(value)}")
    outputs = [v for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    lines += [f"output {v.valueReference}" for v in outputs]
    lines.append(f"input {by_name['a_floor'].valueReference} " + " ".join(bits(x) for x in a))
    path.write_text("\n".join(lines) + "\n")
    return path, [v.name for v in outputs]


def sweep_point(dt=1e-3):
    """One point of a laboratory sweep: the ISRI seat (variable damper angle,
    so atan, tan and sin all run) at 1.5 Hz, 25 mm peak to peak, faded in."""
    import numpy as np

    from seatfmu import presets
    from seatfmu.lab.excitation import sine_floor

    t = np.arange(4000) * dt
    a, _ = sine_floor(t, 1.5, 0.025, ramp_s=0.5)
    return presets.parameters("isri"), a


def random_record(dt=1e-3):
    """A random-test record: the SIFRA seat with the two-DOF driver on the
    thesis class 2 floor (sum of sines, seed 3)."""
    from seatfmu import presets
    from seatfmu.lab.random_test import floor_input

    _, a, _, _ = floor_input("class2", duration=4.0, fs=1 / dt, seed=3)
    return presets.parameters("sifra", "two_dof"), a[:-1]


CASES = {"sweep point": sweep_point, "random record": random_record}


def test_win64_dll_imports_only_system_dlls(fmu_dir):
    objdump = require_tool("x86_64-w64-mingw32-objdump", "binutils-mingw-w64-x86-64")
    dll = fmu_dir / "binaries" / "win64" / "SeatSuspension.dll"
    if not dll.is_file():
        require_tool("x86_64-w64-mingw32-gcc", "mingw-w64")  # skips (or fails in CI) when the build had no mingw
        pytest.fail("mingw-w64 is installed but the FMU has no binaries/win64")
    headers = subprocess.run([objdump, "-p", str(dll)], check=True, capture_output=True, text=True).stdout
    assert sorted(re.findall(r"DLL Name: (\S+)", headers)) == ["KERNEL32.dll", "msvcrt.dll"]
    exports = re.findall(r"^\s+\[\s*\d+\] (\w+)$", headers.split("[Ordinal/Name Pointer] Table")[1], re.M)
    assert exports and all(e.startswith("fmi2") for e in exports), exports
    md = fmpy.read_model_description(str(fmu_dir))
    assert "fmi2DoStep" in exports and "fmi2SerializeFMUstate" in exports and md.coSimulation is not None


@pytest.mark.parametrize("case", CASES)
def test_win64_under_wine_gives_the_linux_bits(runners, fmu_dir, tmp_path, case):
    """Every output at every step, and the FMU state at the end, to the last bit."""
    import numpy as np

    params, a = CASES[case]()
    path, names = write_case(tmp_path / "case.txt", fmu_dir, params, a, 1e-3)
    runs = {p: runners[p](path, "save", len(a) - 1, tmp_path / f"{p}.state") for p in ("linux64", "win64")}
    assert (tmp_path / "linux64.state").read_bytes() == (tmp_path / "win64.state").read_bytes()
    values = {p: np.array([[float.fromhex(x) for x in line.split(":")[1].split()]
                           for line in run.splitlines() if line.startswith("step ")]) for p, run in runs.items()}
    assert values["linux64"].shape == (len(a), len(names))
    # The FMU calls no libm function that rounds inexactly (fmu_src/portable_math.h), so msvcrt's
    # (or wine's) atan, tan and pow, which differ from glibc's in the last bit, are not in the way.
    differing = [n for n, column in zip(names, (values["linux64"] != values["win64"]).T) if column.any()]
    assert not differing, differing
    # and the run is not trivial: the seat moves
    assert np.abs(values["linux64"][:, names.index("travel")]).max() > 1e-3


def test_fmu_states_move_between_linux_and_windows(runners, fmu_dir, tmp_path):
    """A state serialised on one platform restores on the other, and the run
    continues exactly as it would have without the interruption."""
    params, a = random_record()
    path, _ = write_case(tmp_path / "case.txt", fmu_dir, params, a, 1e-3)
    k = 1999
    whole = runners["linux64"](path, "run").splitlines()
    for here, there in (("linux64", "win64"), ("win64", "linux64")):
        saved = tmp_path / f"{here}.state"
        runners[here](path, "save", k, saved)
        continued = runners[there](path, "restore", k, saved).splitlines()
        assert continued == whole[k + 1:], (here, there)
    assert (tmp_path / "linux64.state").read_bytes() == (tmp_path / "win64.state").read_bytes()


def test_fmu_carries_linux64_and_win64_and_validates(fmu_file):
    from fmpy.validation import validate_fmu

    require_tool("x86_64-w64-mingw32-gcc", "mingw-w64")
    with zipfile.ZipFile(fmu_file) as zf:
        names = set(zf.namelist())
    assert {"binaries/linux64/SeatSuspension.so", "binaries/win64/SeatSuspension.dll"} <= names
    assert validate_fmu(str(fmu_file)) == []


def test_build_without_mingw_builds_linux64_and_says_so(tmp_path, capsys, monkeypatch):
    """Without mingw-w64 the FMUs carry only this machine's binary; without
    the aarch64 cross compiler (none on the PATH) the FMI 3.0 FMU carries no
    aarch64-linux either: each said in one line naming its Debian package."""
    import importlib.util

    root = ROOT
    if not (root / "build_fmu.py").exists():
        pytest.skip("not a source checkout")
    spec = importlib.util.spec_from_file_location("build_fmu", root / "build_fmu.py")
    build_fmu = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(build_fmu)
    monkeypatch.delenv("SEATFMU_AARCH64_CC", raising=False)
    monkeypatch.setattr(build_fmu, "AARCH64_CC", "no-such-aarch64-linux-gnu-gcc")
    fmu = build_fmu.build(tmp_path, win64_cc="", quiet=True)
    lines = capsys.readouterr().err.strip().splitlines()
    mingw = [line for line in lines if "mingw-w64" in line]
    arm = [line for line in lines if "gcc-aarch64-linux-gnu" in line]
    assert len(mingw) == 1 and "no win64" in mingw[0], lines
    native_arm = fmpy.platform_tuple == "aarch64-linux"  # its own build is the aarch64 binary: nothing to say
    assert len(arm) == (0 if native_arm else 1) and all("no aarch64-linux" in line for line in arm), lines
    assert len(lines) == len(mingw) + len(arm), lines
    library = f"SeatSuspension{fmpy.sharedLibraryExtension}"
    for path, platform in ((fmu, fmpy.platform), (tmp_path / "SeatSuspension-fmi3.fmu", fmpy.platform_tuple)):
        with zipfile.ZipFile(path) as zf:
            binaries = sorted(n for n in zf.namelist() if n.startswith("binaries/"))
        assert binaries == [f"binaries/{platform}/{library}"], path.name


# --- rebuilt from sources/, loaded by a C program (Python has libm loaded already, which would hide a
# library that does not declare it)

# The call that makes fmpy's generic CMake file link the C math library (FMI 2.0 cannot declare a library
# dependency): the "standard libraries" go at the end of the link line, after the objects that need them.
FMPY_OPTIONS = {"CMAKE_C_STANDARD_LIBRARIES:STRING": "-lm", "CMAKE_C_FLAGS:STRING": "-ffp-contract=off"}


@pytest.fixture(scope="module")
def loader(fmu_dir, tmp_path_factory):
    """fmu_run built natively, without libm: it loads a library with dlopen."""
    linux64_library(fmu_dir)
    gcc = require_tool("gcc", "gcc")
    objdump = require_tool("objdump", "binutils")
    exe = tmp_path_factory.mktemp("loader") / "fmu_run"
    subprocess.run([gcc, *C_FLAGS, f"-I{fmu_dir / 'sources'}", str(PROGRAM), "-o", str(exe), "-ldl"], check=True)
    needed = subprocess.run([objdump, "-p", str(exe)], check=True, capture_output=True, text=True).stdout
    assert "libm.so" not in needed  # else the test could not see a library that lacks it

    def run(library, case, env=None):
        return subprocess.run([str(exe), str(library), str(case), "run"], capture_output=True, text=True, timeout=300,
                              env=env)

    return run


@pytest.mark.parametrize("case", CASES)
def test_linux64_gives_the_same_bits_on_a_cpu_without_fma(loader, fmu_dir, tmp_path, case):
    """glibc picks an FMA or a non-FMA variant of sin, tan, atan and pow by
    CPU (they differed in the last bit of damper_angle); the FMU calls no
    libm function that rounds inexactly and is built without contraction, so
    glibc's non-FMA path, as on a CPU without FMA, gives the same bits."""
    import os

    from fp_paths import GLIBC_OFF, glibc_active

    # this CPU's own path (whatever the suite runs under: .ci/run's second pass clears FMA) and the non-FMA one
    own = {k: v for k, v in os.environ.items() if k != "GLIBC_TUNABLES"}
    other = {**own, "GLIBC_TUNABLES": GLIBC_OFF}
    here, there = glibc_active(own), glibc_active(other)
    if here is None or not here["FMA"]:
        pytest.skip("needs an x86-64 CPU with FMA and an ld.so that lists its features (glibc 2.33 or newer)")
    assert there == {"FMA": False, "AVX2": False}, there  # the tunable took effect
    params, a = CASES[case]()
    path, names = write_case(tmp_path / "case.txt", fmu_dir, params, a, 1e-3)
    runs = [loader(linux64_library(fmu_dir), path, env) for env in (own, other)]
    assert all(r.returncode == 0 for r in runs), [r.stderr for r in runs]
    assert len(runs[0].stdout.splitlines()) == len(a) and runs[0].stdout == runs[1].stdout


def rebuild(fmu_dir, where, route, cmake_options=None):
    import shutil

    require_tool("cmake", "cmake")
    d = where / "fmu"
    shutil.copytree(fmu_dir, d)
    shutil.rmtree(d / "binaries")
    if route == "fmpy":
        from fmpy.build import build_platform_binary

        (where / "build").mkdir()
        options = dict(cmake_options or {})
        options["CMAKE_C_FLAGS:STRING"] = " ".join(["-Werror", options.get("CMAKE_C_FLAGS:STRING", "")]).strip()
        build_platform_binary(str(d), build_dir=str(where / "build"), all_warnings=True, cmake_options=options)
        return d / "binaries" / "linux64" / "SeatSuspension.so"
    subprocess.run(["cmake", "-S", str(d / "sources"), "-B", str(where / "build"), "-DCMAKE_BUILD_TYPE=Release",
                    "-DCMAKE_C_FLAGS=-Wall -Wextra -Werror"], check=True, capture_output=True)
    subprocess.run(["cmake", "--build", str(where / "build")], check=True, capture_output=True)
    return where / "build" / "SeatSuspension.so"


@pytest.mark.parametrize("route", ["fmpy", "cmakelists"])
def test_rebuilt_library_loads_without_libm_in_the_process(loader, fmu_dir, tmp_path, route):
    """fmpy.build.build_platform_binary with FMPY_OPTIONS, and the FMU's own
    CMakeLists.txt: the library declares libm, loads with dlopen into a
    program that has none, and gives the shipped library's bits (other
    optimisation flags, -O3, but no contraction into fused multiply-adds and
    no libm function that rounds inexactly)."""
    import numpy as np

    library = rebuild(fmu_dir, tmp_path, route, FMPY_OPTIONS if route == "fmpy" else None)
    params, a = random_record()
    case, names = write_case(tmp_path / "case.txt", fmu_dir, params, a[:1000], 1e-3)
    rebuilt, shipped = loader(library, case), loader(linux64_library(fmu_dir), case)
    assert rebuilt.returncode == 0, rebuilt.stderr
    assert shipped.returncode == 0 and len(shipped.stdout.splitlines()) == 1000
    assert rebuilt.stdout == shipped.stdout  # every output, printed as its bits


def test_fmpy_build_without_libm_gives_a_library_that_fails_to_load(loader, fmu_dir, tmp_path):
    """Why FMPY_OPTIONS links libm (and the documentation says so): without it fmpy's CMake file
    links no libm, and the library does not load in a process without it."""
    library = rebuild(fmu_dir, tmp_path, "fmpy")
    params, a = random_record()
    case, _ = write_case(tmp_path / "case.txt", fmu_dir, params, a[:10], 1e-3)
    run = loader(library, case)
    assert run.returncode != 0 and "undefined symbol" in run.stderr, run.stderr


def test_documentation_gives_the_fmpy_call_that_links_libm_and_does_not_contract(fmu_dir):
    doc = (fmu_dir / "documentation" / "index.html").read_text()
    options = ", ".join(f'"{name}": "{value}"' for name, value in FMPY_OPTIONS.items())
    assert f"cmake_options={{{options}}}" in doc


# The accuracy fmu_src/portable_math.h states, in units in the last place.
PORTABLE_MATH_ULPS = {"sin": 1, "cos": 2, "tan": 3, "atan": 3, "fifth_root": 1, "inverse_fifth_root": 2}


def test_portable_math_is_as_accurate_as_it_says(fmu_dir, tmp_path):
    """The FMU's own sin, cos, tan, atan and fifth root against the C
    library's long-double functions (an independent implementation with 11
    more bits) over 2e6 points each, and their edge cases."""
    gcc = require_tool("gcc", "gcc")
    exe = tmp_path / "portable_math"
    source = TESTS / "c" / "platform" / "portable_math.c"
    subprocess.run([gcc, *C_FLAGS, "-ffp-contract=off", f"-I{fmu_dir / 'sources'}", str(source), "-o", str(exe),
                    "-lm"], check=True)
    run = subprocess.run([str(exe)], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0 and run.stdout.endswith("edge ok\n"), run.stdout
    measured = {name: float(u) for name, u in (line.split() for line in run.stdout.splitlines()[:-1])}
    assert measured.keys() == PORTABLE_MATH_ULPS.keys()
    assert all(measured[n] <= PORTABLE_MATH_ULPS[n] for n in measured), measured
    stated = (fmu_dir / "sources" / "portable_math.h").read_text()
    assert "sin 1, cos 2, tan 3, atan 3, fifth root 1 ulp" in " ".join(stated.replace("*", " ").split())
