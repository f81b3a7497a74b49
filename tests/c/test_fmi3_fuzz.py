"""The FMI 3.0 state machine fuzzed: tests/c/fmi3_fuzz.c drives random call
sequences (random arguments, bad value references and counts, non-finite
times and inputs, wrong communication points, FMU states and corrupted
serialised ones, NULL and freed instances) against the FMI 3.0 FMU's
library built from its own sources/, and checks every status against its
model of the FMI 3.0 Co-Simulation state machine (its header comment). It
runs under AddressSanitizer + UBSan and under valgrind (memcheck, full leak
check): an illegal call is refused with fmi3Error, never a crash, a leak or
a read of freed memory.

Needs gcc and valgrind (Debian: gcc, valgrind).
"""

from __future__ import annotations

import os
import subprocess
import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description

import seatfmu

from conftest import TESTS, require_tool

C_DIR = TESTS / "c"
WARN = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic"]
SANITIZE = ["-fsanitize=address,undefined,float-cast-overflow", "-fno-sanitize-recover=all",
            "-fno-omit-frame-pointer", "-g", "-O1"]
ASAN_ENV = {"ASAN_OPTIONS": "halt_on_error=1:detect_leaks=1:abort_on_error=0:exitcode=86",
            "UBSAN_OPTIONS": "halt_on_error=1:print_stacktrace=1:exitcode=87"}
# the value references the driver uses, by its macro name
VARIABLES = {"A_FLOOR": "a_floor", "A_SEAT": "a_seat", "TRAVEL": "travel", "STOP_IMPACTS": "stop_impacts",
             "FRICTION_LOCKED": "friction_locked", "M0": "m0", "DRIVER": "driver",
             "MAX_INTERNAL_STEPS": "max_internal_steps", "TIME": "time"}


@pytest.fixture(scope="module")
def fmu3_dir(tmp_path_factory) -> Path:
    path = seatfmu.fmu_path().parent / "SeatSuspension-fmi3.fmu"
    out = tmp_path_factory.mktemp("fmi3")
    zipfile.ZipFile(path).extractall(out)
    return out


def build(fmu3_dir: Path, out: Path, flags: list[str]) -> tuple[Path, Path]:
    gcc = require_tool("gcc", "gcc")
    src = fmu3_dir / "sources"
    md = read_model_description(str(fmu3_dir / "modelDescription.xml"))
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    lib, driver = out / "SeatSuspension.so", out / "fmi3_fuzz"
    sources = sorted(str(p) for p in src.glob("*.c"))
    subprocess.run([gcc, *WARN, *flags, "-fPIC", "-fvisibility=hidden", "-shared", "-Wl,-z,defs", f"-I{src}",
                    *sources, "-o", str(lib), "-lm", "-pthread"], check=True)
    defines = [f"-DVR_{macro}={vrs[name]}" for macro, name in VARIABLES.items()]
    subprocess.run([gcc, *WARN, *flags, *defines, f"-I{src}", str(C_DIR / "fmi3_fuzz.c"), "-o", str(driver),
                    "-ldl", "-lm"], check=True)
    return lib, driver


def token(fmu3_dir: Path) -> str:
    return read_model_description(str(fmu3_dir / "modelDescription.xml")).instantiationToken


def test_fmi3_fuzz_under_address_and_undefined_behaviour_sanitizers(fmu3_dir, tmp_path):
    lib, driver = build(fmu3_dir, tmp_path, SANITIZE)
    proc = subprocess.run([str(driver), str(lib), token(fmu3_dir), "2000", "200", "1"], capture_output=True,
                          text=True, timeout=300, env={**os.environ, **ASAN_ENV})
    assert proc.returncode == 0, (proc.stdout + proc.stderr)[-4000:]
    assert "all as the model expects" in proc.stdout
    print(proc.stdout.strip())


def test_fmi3_fuzz_under_valgrind(fmu3_dir, tmp_path):
    valgrind = require_tool("valgrind", "valgrind")
    lib, driver = build(fmu3_dir, tmp_path, ["-g", "-O1"])
    cmd = [valgrind, "--error-exitcode=1", "--leak-check=full", "--show-leak-kinds=definite,indirect",
           "--errors-for-leak-kinds=definite,indirect", "--quiet",
           str(driver), str(lib), token(fmu3_dir), "200", "200", "2"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, (proc.stdout + proc.stderr)[-4000:]
    assert "all as the model expects" in proc.stdout
    findings = [line for line in proc.stderr.splitlines() if line.startswith("==")]
    assert not findings, "valgrind reported:\n" + "\n".join(findings[:80])
