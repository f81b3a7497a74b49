"""Another CPU's floating-point paths, on this machine.

numpy picks its SIMD kernels by CPU and glibc picks FMA or non-FMA variants
of its libm functions by CPU; both can be told to pretend the CPU has less:

- numpy: NPY_DISABLE_CPU_FEATURES="X86_V3 ..." switches off dispatch targets;
- glibc: GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA clears those features
  (Debian 12's glibc 2.36 spells them so; the old "AVX2_Usable" spellings
  are ignored).

Both ignore a wrong name silently, so check() tells whether what the
environment asks for took effect; tests/conftest.py refuses to run the
suite when it did not.

    python tests/fp_paths.py COMMAND [ARG...]

runs COMMAND with this CPU's highest numpy level and glibc's FMA and AVX2
paths switched off (.ci/run's second pass)."""

from __future__ import annotations

import os
import re
import subprocess
import sys

GLIBC_OFF = "glibc.cpu.hwcaps=-AVX2,-FMA"
LD_SO = "/lib64/ld-linux-x86-64.so.2"
# CPUID leaf 1, ECX: bit 12 is FMA; leaf 7, EBX: bit 5 is AVX2 (as ld.so lists them, "active" after tunables).
_GLIBC_BITS = {"FMA": ("0x0", "0x2", 12), "AVX2": ("0x1", "0x1", 5)}


def numpy_levels() -> tuple[list[str], dict[str, bool]]:
    """numpy's dispatch targets (lowest first) and which this CPU has."""
    from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__

    return list(__cpu_dispatch__), dict(__cpu_features__)


def numpy_off() -> str:
    """NPY_DISABLE_CPU_FEATURES that switches off the highest X86_V* level
    this CPU has and every dispatch target above it ("" if it has none above
    the baseline)."""
    targets, has = numpy_levels()
    levels = [t for t in targets if re.fullmatch(r"X86_V\d", t) and has.get(t)]
    if not levels:
        return ""
    return " ".join(targets[targets.index(levels[-1]):])


def _diagnostics(environ) -> str | None:
    if not os.path.exists(LD_SO):
        return None
    out = subprocess.run([LD_SO, "--list-diagnostics"], capture_output=True, text=True, env=dict(environ)).stdout
    return out if "x86.cpu_features" in out else None


def glibc_active(environ=os.environ) -> dict[str, bool] | None:
    """Whether ld.so reports FMA and AVX2 active for a process started with
    ``environ``; None where there is no x86-64 ld.so that lists them."""
    out = _diagnostics(environ)
    if out is None:
        return None
    active = {}
    for name, (leaf, reg, bit) in _GLIBC_BITS.items():
        m = re.search(rf"^x86\.cpu_features\.features\[{leaf}\]\.active\[{reg}\]=(0x[0-9a-f]+)$", out, re.M)
        if not m:
            return None
        active[name] = bool(int(m.group(1), 16) >> bit & 1)
    return active


def _active_features(environ) -> list[str]:
    return re.findall(r"^x86\.cpu_features\.features\[\w+\]\.active\[\w+\]=\w+$", _diagnostics(environ) or "", re.M)


def check() -> list[str]:
    """What this process's environment asks of numpy and glibc but did not
    take effect (of glibc's features, FMA and AVX2 are checked)."""
    environ, problems = os.environ, []
    asked = environ.get("NPY_DISABLE_CPU_FEATURES", "").replace(",", " ").split()
    if asked:
        targets, has = numpy_levels()
        unknown = [f for f in asked if f not in has]
        still_on = [f for f in asked if has.get(f)]
        if unknown:
            problems.append(f"NPY_DISABLE_CPU_FEATURES names {unknown}, not numpy features (known: {targets})")
        if still_on:
            problems.append(f"NPY_DISABLE_CPU_FEATURES did not switch off {still_on}")
    tunables = environ.get("GLIBC_TUNABLES", "")
    m = re.search(r"glibc\.cpu\.hwcaps=([^:]*)", tunables)
    if m:
        cleared = [f[1:] for f in m.group(1).split(",") if f.startswith("-")]
        active = glibc_active()
        without = {k: v for k, v in environ.items() if k != "GLIBC_TUNABLES"}
        if active is None:
            problems.append(f"GLIBC_TUNABLES={tunables}: {LD_SO} --list-diagnostics does not list the CPU features")
        elif _active_features(environ) == _active_features(without):
            problems.append(f"GLIBC_TUNABLES={tunables} changed no CPU feature (glibc 2.36 spells them -AVX2,-FMA)")
        else:
            problems += [f"GLIBC_TUNABLES={tunables} did not clear {f}" for f in cleared if active.get(f)]
    return problems


def other_paths() -> dict[str, str]:
    """The environment of another CPU's paths (numpy's only where this CPU
    has a level above numpy's baseline)."""
    off = numpy_off()
    return {**({"NPY_DISABLE_CPU_FEATURES": off} if off else {}), "GLIBC_TUNABLES": GLIBC_OFF}


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    env = other_paths()
    print("fp_paths: " + " ".join(f"{k}='{v}'" for k, v in env.items()), file=sys.stderr, flush=True)
    os.execvpe(sys.argv[1], sys.argv[1:], {**os.environ, **env})
