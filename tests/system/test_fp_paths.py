"""tests/fp_paths.py, which .ci/run's second pass relies on: numpy and glibc
take a wrong feature name without a word, so the check must catch it."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

import fp_paths
from conftest import TESTS

HERE = TESTS


def problems_under(**env):
    code = "import fp_paths; print(repr(fp_paths.check()))"
    clean = {k: v for k, v in os.environ.items() if k not in ("NPY_DISABLE_CPU_FEATURES", "GLIBC_TUNABLES")}
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=HERE,
                         env={**clean, **env}, check=True)
    return eval(run.stdout)


def test_wrong_names_are_caught_and_right_ones_pass():
    if fp_paths.glibc_active() is None:
        pytest.skip("needs x86-64 glibc 2.33 or newer, whose ld.so lists the CPU features")
    assert problems_under(**fp_paths.other_paths()) == []
    wrong = problems_under(NPY_DISABLE_CPU_FEATURES="X86_V9", GLIBC_TUNABLES="glibc.cpu.hwcaps=-FMA_Usable")
    assert len(wrong) == 2 and "X86_V9" in wrong[0] and "changed no CPU feature" in wrong[1], wrong


def test_other_paths_switch_off_what_this_cpu_has():
    env = fp_paths.other_paths()
    targets, has = fp_paths.numpy_levels()
    levels = [t for t in targets if t.startswith("X86_V") and has.get(t)]
    assert ("NPY_DISABLE_CPU_FEATURES" in env) == bool(levels)
    if levels:
        assert env["NPY_DISABLE_CPU_FEATURES"].split()[0] == levels[-1]
    active = fp_paths.glibc_active({**os.environ, **env})
    assert active is None or active == {"FMA": False, "AVX2": False}
