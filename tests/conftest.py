"""Shared fixtures: the FMU is built (or found) once per test session;
``require_tool`` for tests that need an optional system tool,
``require_developer_tool`` / ``require_developer_file`` for the developers'
tools and schemas beside a checkout (skipped, named, in a user's clone); a run under another CPU's floating-point paths (fp_paths.py)
only when the switches took effect."""

import os
import shutil
from pathlib import Path

import numpy as np
import pytest

import seatfmu

# The test tree mirrors the package (tests/fmu, tests/lab, ...); files find
# the checkout and this folder through these, wherever they sit.
TESTS = Path(__file__).resolve().parent
ROOT = TESTS.parent

# CI (.ci/run) installs every optional tool and sets this, so that a missing
# tool fails the run instead of skipping the tests that need it.
REQUIRE_TOOLS = os.environ.get("SEATFMU_REQUIRE_TOOLS") == "1"
# The developers keep tools that are no Debian package (the FMU Compliance
# Checker, the Reference FMUs' fmusim) in shared/tools beside the checkout;
# a user's clone has no such folder.
DEVELOPER_SHARED = ROOT.parent / "shared"


def pytest_configure(config):
    """NPY_DISABLE_CPU_FEATURES and GLIBC_TUNABLES ignore a wrong name
    silently: a run meant for another CPU's paths that would be this one's
    stops here instead."""
    from fp_paths import check

    problems = check()
    if problems:
        raise pytest.UsageError("; ".join(problems))


def _missing(reason: str):
    if REQUIRE_TOOLS:
        pytest.fail(f"{reason}, and SEATFMU_REQUIRE_TOOLS=1 forbids skipping")
    pytest.skip(reason)


def require_tool(name: str, package: str) -> str:
    """Path of the system tool ``name``; skips the test (naming the Debian
    package that provides it) when it is missing, or fails under
    SEATFMU_REQUIRE_TOOLS=1."""
    path = shutil.which(name)
    if path:
        return path
    _missing(f"needs {name} (Debian package {package})")


def require_libraries(program, packages: str):
    """``program`` when the dynamic linker finds every library it needs;
    otherwise skips naming the Debian ``packages`` that provide them (or
    fails under SEATFMU_REQUIRE_TOOLS=1). ldd comes with libc-bin."""
    import subprocess

    result = subprocess.run(["ldd", str(program)], capture_output=True, text=True)
    missing = [line.split()[0] for line in result.stdout.splitlines() if "not found" in line]
    if result.returncode != 0 or missing:
        _missing(f"{program} needs {', '.join(missing) or 'its libraries'} (Debian packages {packages})")
    return program


def require_developer_file(relative: str, what: str) -> Path:
    """``shared/RELATIVE`` beside the checkout (the developers' tools and
    schemas); where a clone has no shared/ folder (a user's), skips saying
    what it is and where it comes from; where the folder exists but lacks the
    file, fails under SEATFMU_REQUIRE_TOOLS=1."""
    path = DEVELOPER_SHARED / relative
    if path.exists():
        return path
    if not DEVELOPER_SHARED.is_dir():
        pytest.skip(f"needs {what} ({relative}), which the developers keep in shared/ beside the repository "
                    f"({DEVELOPER_SHARED} is absent: a user's clone has none)")
    _missing(f"needs {what}: {path} is absent")


def require_developer_tool(name: str, what: str) -> Path:
    """A developer tool of shared/tools (require_developer_file)."""
    return require_developer_file(f"tools/{name}", what)


@pytest.fixture(scope="session")
def built_distributions(tmp_path_factory):
    """``python -m build`` on a copy of the checkout as a clone has it (no
    venv, builds or caches): the sdist, then the wheel from the sdist alone.
    Made once a session: tests/system/test_wheel.py and the CI recipe of
    tests/system/test_docs.py install the same wheel. Returns dist, sdist, wheel."""
    import importlib.util
    import subprocess
    import sys

    require_tool("gcc", "gcc")  # the build compiles the FMU and the native loop
    pytest.importorskip("build", reason="needs the PyPI package build (the test extra)")
    tmp = tmp_path_factory.mktemp("distributions")
    src, dist = tmp / "src", tmp / "dist"
    shutil.copytree(Path(__file__).resolve().parents[1], src, ignore=shutil.ignore_patterns(
        ".git", ".venv", "build", "dist", "*.egg-info", "__pycache__", ".pytest_cache", ".hypothesis", "results",
        "*.so", "verify-*"))
    # uv (build[uv], the test extra) fills the two isolated build environments
    # in a third of pip's time; what they hold, and the build, are the same
    installer = ["--installer", "uv"] if importlib.util.find_spec("uv") else []
    proc = subprocess.run([sys.executable, "-m", "build", *installer, "--outdir", str(dist), str(src)],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    wheels = sorted(dist.glob("*.whl"))
    assert len(wheels) == 1, wheels
    return {"dist": dist, "sdist": sorted(dist.glob("*.tar.gz")), "wheel": wheels[0]}


@pytest.fixture(scope="session")
def fmu_file():
    return seatfmu.fmu_path()


@pytest.fixture(scope="session")
def seat(fmu_file):
    """One FMU instance reused across tests (SeatFMU.simulate resets it)."""
    with seatfmu.SeatFMU(fmu_file, instance_name="tests") as fmu:
        yield fmu


def sine_input(frequency_hz, amplitude_pp, duration, dt):
    """Constant-displacement-amplitude floor sine: communication points,
    floor acceleration at each point and the chord slope to the next one
    (the FMU then sees the piecewise-linear signal through the samples,
    whose fundamental is sinc^2(pi f dt) times theirs)."""
    t = np.arange(int(round(duration / dt)) + 1) * dt
    w = 2 * np.pi * frequency_hz
    a = -w * w * (amplitude_pp / 2) * np.sin(w * t)
    return t, a, np.diff(a) / dt


def fundamental_amplitude(t, x, frequency_hz):
    """Amplitude of the component of x at frequency_hz over the given
    samples (which must span whole periods)."""
    w = 2 * np.pi * frequency_hz
    basis = np.column_stack([np.sin(w * t), np.cos(w * t), np.ones_like(t)])
    coef, *_ = np.linalg.lstsq(basis, x, rcond=None)
    return float(np.hypot(coef[0], coef[1]))


def linear_transmissibility(p, f, body=1):
    """|z''/z0''| of the linearised seat (no friction, no stops, C1A = C1B,
    fixed angle), assembled in absolute coordinates from MODEL.md section 5;
    body 0 = suspension mass ms, 1 = seat mass m0."""
    w = 2 * np.pi * f
    s2 = np.sin(p["theta"]) ** 2
    masses = [p["ms"], p["m0"]]
    # (i, j, k, c): element between bodies i and j, index -1 = floor
    links = [(-1, 0, p["K1A"], p["C1A"] * s2), (0, 1, p["Kc"], p["Cc"])]
    if p["driver"] in (2, 3):  # one_dof, two_dof
        masses.append(p["m1"])
        links.append((1, 2, p["K1"], p["C1"]))
    if p["driver"] == 3:  # two_dof
        masses.append(p["m2"])
        links.append((1, 3, p["K2"], p["C2"]))
    return abs(linear_node_response(masses, links, w)[body])


def linear_node_response(masses, links, w):
    """Complex response Z (per unit floor displacement) of masses joined by
    linear springs and dampers, at angular frequency w: ``links`` holds
    (i, j, k, c), an element between nodes i and j, i = -1 the floor."""
    A = np.diag(-(w**2) * np.asarray(masses, dtype=float)).astype(complex)
    b = np.zeros(len(masses), complex)
    for i, j, k, c in links:
        z = k + 1j * w * c
        A[j, j] += z
        if i >= 0:
            A[i, i] += z
            A[i, j] -= z
            A[j, i] -= z
        else:
            b[j] += z  # floor displacement Z0 = 1
    return np.linalg.solve(A, b)


def option_value_sets():
    """Options whose values are a fixed set defined elsewhere than argparse's choices (checked by the command,
    case-insensitively or beside a file form): dest -> the set, from where it is defined."""
    from seatfmu.fmu import presets
    from seatfmu.lab.excitation import spectrum_names
    from seatfmu.workflows import optimize

    return {"spectrum": list(spectrum_names()), "preset": list(presets.seats()), "driver": list(presets.drivers()),
            "objective": list(optimize.OBJECTIVES), "pareto": list(optimize.METRICS),
            "constraint": list(optimize.METRICS)}
