"""The project as a user receives it: ``python -m build`` makes the sdist and,
from the sdist alone, a wheel a package index accepts (py3-none-manylinux,
confirmed by auditwheel); installed into a fresh virtual environment with no
C compiler on PATH, ``seatfmu sweep``, ``seatfmu verify`` on a shipped plan by
name and the README's fmpy snippet run, nothing is compiled, and the native
stepping loop loaded is the wheel's (the Python loop would also run: the test
looks at which library the process mapped).

The fresh environment installs only the wheel: its dependencies are the
running interpreter's (a .pth file names a folder of links to them, without
this checkout's own seatfmu), so the test needs no index but the build's."""

import json
import os
import platform
import re
import shutil
import site
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

from conftest import ROOT


VERSION = "0.2.0"

pytestmark = pytest.mark.skipif(not (sys.platform == "linux" and platform.machine() == "x86_64"),
                                reason="the wheel's manylinux tag is checked on x86-64 Linux")

# What a C compiler on PATH might be called: each is a trap that records its
# call and fails, so that any attempt to compile shows.
COMPILERS = ["cc", "gcc", "clang", "c99", "tcc", "x86_64-linux-gnu-gcc", "x86_64-w64-mingw32-gcc"]

# The README's snippet ("Using the FMU in a co-simulation tool") with the floor
# it leaves to the reader, and the harness's own loop on the same input; then
# which native loop the process mapped.
SNIPPET = """
import json, sys
import numpy as np
from fmpy import simulate_fmu
import seatfmu
from seatfmu import presets

t = np.round(np.arange(0, 10001) * 0.001, 9)
floor = np.zeros(len(t), dtype=[("time", np.float64), ("a_floor", np.float64)])
floor["time"], floor["a_floor"] = t, np.sin(2 * np.pi * 2.0 * t)   # 2 Hz, 1 m/s2
result = simulate_fmu(seatfmu.fmu_path(), start_values=presets.parameters("sifra", "two_dof"),
                      input=floor, stop_time=10.0, output_interval=0.001, output=["a_seat", "travel"])

from seatfmu.fmu import native
seat = seatfmu.SeatFMU()
own = seat.simulate(t, floor["a_floor"], params=presets.parameters("sifra", "two_dof"), outputs=("a_seat", "travel"))
maps = sorted({line.split()[-1] for line in open("/proc/self/maps") if "_native_loop" in line})
json.dump({"fmu": str(seatfmu.fmu_path()), "seatfmu": seatfmu.__file__, "native": native.library() is not None,
           "maps": maps, "fmpy_time": result["time"].tolist(), "fmpy_a_seat": result["a_seat"].tolist(),
           "own_a_seat": own["a_seat"].tolist()}, open(sys.argv[1], "w"))
"""


def _dependency_links(dst: Path) -> Path:
    """A folder of links to the running interpreter's installed packages,
    leaving out seatfmu itself (installed or editable)."""
    dst.mkdir()
    for folder in dict.fromkeys([*site.getsitepackages(), site.getusersitepackages()]):
        if not os.path.isdir(folder):
            continue
        for entry in sorted(os.listdir(folder)):
            if (entry.lower().startswith(("seatfmu", "__editable__", "_seatfmu")) or entry.endswith(".pth")
                    or (dst / entry).exists()):
                continue
            (dst / entry).symlink_to(Path(folder) / entry)
    return dst


@pytest.fixture(scope="module")
def installed(built_distributions, tmp_path_factory):
    """The session's wheel (conftest.built_distributions) installed into a
    fresh venv; returns a dict of paths and the environment to run it in."""
    tmp = tmp_path_factory.mktemp("wheel")
    venv = tmp / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    py = venv / "bin" / "python"
    site_dir = Path(subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['platlib'])"],
                                   capture_output=True, text=True, check=True).stdout.strip())
    (site_dir / "seatfmu-test-dependencies.pth").write_text(f"{_dependency_links(tmp / 'deps')}\n")
    wheel = built_distributions["wheel"]
    # no index: the dependencies must be found, and satisfied, among the links
    proc = subprocess.run([sys.executable, "-m", "pip", "--python", str(py), "install", "--no-index", "-q",
                           str(wheel)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    traps = tmp / "traps"
    traps.mkdir()
    log = tmp / "compiler-calls.log"
    for name in COMPILERS:
        (traps / name).write_text(f'#!/bin/sh\necho "$0 $*" >> {log}\nexit 1\n')
        (traps / name).chmod(0o755)
    env = {k: v for k, v in os.environ.items()
           if not k.startswith(("PYTHON", "SEATFMU_", "VIRTUAL_ENV")) and k not in ("CC", "CFLAGS", "LDFLAGS")}
    env.update(PATH=f"{venv / 'bin'}:{traps}", CC="")
    run = tmp / "run"  # outside any checkout: nothing here is importable
    run.mkdir()
    return {"sdist": built_distributions["sdist"], "wheel": wheel, "venv": venv, "site": site_dir,
            "env": env, "run": run, "log": log}


def _run(installed, *cmd, check=True):
    proc = subprocess.run(list(cmd), capture_output=True, text=True, cwd=installed["run"], env=installed["env"])
    if check:
        assert proc.returncode == 0, proc.stdout + proc.stderr
    return proc


def test_sdist_holds_what_the_wheel_is_built_from(installed):
    import tarfile

    assert [p.name for p in installed["sdist"]] == [f"seatfmu-{VERSION}.tar.gz"]
    with tarfile.open(installed["sdist"][0]) as tf:
        names = {n.split("/", 1)[1] for n in tf.getnames() if "/" in n}
    shipped = {"build_fmu.py", "modelDescription.xml", "seatfmu/fmu/native_loop.c", "MANIFEST.in",
               *(p.relative_to(ROOT).as_posix() for p in (ROOT / "fmu_src").iterdir() if p.is_file()),
               *(p.relative_to(ROOT).as_posix() for p in (ROOT / "plans").glob("*.toml"))}
    assert shipped <= names, sorted(shipped - names)
    assert not any(n.startswith("tests/") for n in names)  # not a partial test suite (MANIFEST.in)


def test_wheel_tag_layout_and_auditwheel(installed):
    wheel = installed["wheel"]
    assert wheel.name == f"seatfmu-{VERSION}-py3-none-manylinux_2_17_x86_64.whl"
    with zipfile.ZipFile(wheel) as zf:
        names = set(zf.namelist())
        meta = zf.read(f"seatfmu-{VERSION}.dist-info/WHEEL").decode()
        entry_points = zf.read(f"seatfmu-{VERSION}.dist-info/entry_points.txt").decode()
    assert "Root-Is-Purelib: false" in meta and "Tag: py3-none-manylinux_2_17_x86_64" in meta, meta
    # the native library in platlib (the wheel's root), never in .data/purelib
    assert {"seatfmu/_native_loop.so", "seatfmu/SeatSuspension.fmu", "seatfmu/SeatSuspension-fmi3.fmu"} <= names
    assert not any(".data/" in n for n in names), sorted(n for n in names if ".data/" in n)
    assert {f"seatfmu/plans/{p.name}" for p in (ROOT / "plans").glob("*.toml")} <= names
    assert "seatfmu.pytest_plugin = seatfmu.pytest_plugin" in entry_points
    auditwheel = shutil.which("auditwheel", path=os.path.dirname(sys.executable)) or shutil.which("auditwheel")
    if auditwheel is None:
        pytest.skip("needs auditwheel (the PyPI package, in the test extra)")
    proc = subprocess.run([auditwheel, "show", str(wheel)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    text = " ".join(proc.stdout.split())
    m = re.search(r'consistent with the following platform tag: "manylinux_(\d+)_(\d+)_x86_64"', text)
    assert m, text
    assert (int(m[1]), int(m[2])) <= (2, 17), text  # the tag claims no less than auditwheel confirms
    assert "requires no external shared libraries" in text, text


def test_an_index_accepts_the_metadata(installed):
    # twine check: the metadata and the README as the index would render it
    pytest.importorskip("twine", reason="needs the PyPI package twine (the test extra)")
    proc = subprocess.run([sys.executable, "-m", "twine", "check", "--strict", str(installed["wheel"]),
                           *map(str, installed["sdist"])], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_sweep_runs_from_the_wheel_as_from_the_checkout(installed, tmp_path):
    from seatfmu.cli import main

    args = ["sweep", "--frequencies", "1,2.6,4", "--amplitudes-pp", "0.025", "--workers", "1"]
    _run(installed, str(installed["venv"] / "bin" / "seatfmu"), *args, "--out", "sweep")
    assert main([*args, "--out", str(tmp_path / "sweep")]) == 0  # this checkout's build
    wheel = np.genfromtxt(installed["run"] / "sweep" / "transmissibility.csv", delimiter=",", names=True)
    checkout = np.genfromtxt(tmp_path / "sweep" / "transmissibility.csv", delimiter=",", names=True)
    # same sources, same compiler, same machine: the same numbers
    for column in ("transmissibility_seat", "transmissibility_suspension", "max_abs_travel_m"):
        np.testing.assert_allclose(wheel[column], checkout[column], rtol=1e-12, err_msg=column)
    assert not installed["log"].exists(), installed["log"].read_text()


def test_verify_a_shipped_plan_by_name(installed):
    proc = _run(installed, str(installed["venv"] / "bin" / "seatfmu"), "verify", "eec-78-764-class2",
                "--out", "eec2", "--workers", "2", check=False)
    assert proc.returncode in (0, 1), proc.stdout + proc.stderr  # ran: passed or a limit failed
    results = json.loads((installed["run"] / "eec2" / "results.json").read_text())
    assert Path(results["plan"]["path"]) == installed["site"] / "seatfmu" / "plans" / "eec-78-764-class2.toml"
    assert Path(results["fmu"]["path"]) == installed["site"] / "seatfmu" / "SeatSuspension.fmu"
    assert sorted(t["load"] for t in results["tests"]) == ["driver 55 kg", "driver 98 kg"]
    proc = _run(installed, str(installed["venv"] / "bin" / "seatfmu"), "verify", "no-such-plan", check=False)
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1, proc.stderr
    assert "eec-78-764-class2" in proc.stderr and "Traceback" not in proc.stderr
    assert not installed["log"].exists(), installed["log"].read_text()


def test_readme_snippet_and_the_wheels_native_loop(installed):
    (installed["run"] / "snippet.py").write_text(SNIPPET)
    _run(installed, str(installed["venv"] / "bin" / "python"), "snippet.py", "snippet.json")
    got = json.loads((installed["run"] / "snippet.json").read_text())
    package = installed["site"] / "seatfmu"
    assert Path(got["seatfmu"]).parent == package
    assert Path(got["fmu"]) == package / "SeatSuspension.fmu"
    # the loop the harness ran is the wheel's library, not one compiled now
    assert got["native"] and got["maps"] == [str(package / "_native_loop.so")], got["maps"]
    assert not installed["log"].exists(), installed["log"].read_text()
    assert not (package / "build").exists() and not (installed["site"] / "build").exists()
    # fmpy's own loop and the harness's native loop: the same seat acceleration
    assert got["fmpy_time"][0] == 0.0 and abs(got["fmpy_time"][-1] - 10.0) < 1e-9
    fmpy_a, own_a = np.array(got["fmpy_a_seat"]), np.array(got["own_a_seat"])
    assert fmpy_a.shape == own_a.shape
    np.testing.assert_allclose(fmpy_a, own_a, rtol=0, atol=1e-9 * np.abs(own_a).max())
    assert 0.05 < np.abs(own_a[5000:]).max() < 5.0  # a 1 m/s2 floor moves the seat, within reason


def _build_script():
    import importlib.util

    spec = importlib.util.spec_from_file_location("build_fmu", ROOT / "build_fmu.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_manylinux_tag_follows_the_newest_glibc_any_binary_needs(tmp_path):
    build_fmu = _build_script()
    (tmp_path / "seatfmu").mkdir()
    loop = tmp_path / "seatfmu" / "_native_loop.so"
    loop.write_bytes(b"\x7fELF\0GLIBC_2.2.5\0")
    assert build_fmu.manylinux_tag("linux_x86_64", tmp_path) == "manylinux_2_17_x86_64"  # the floor
    with zipfile.ZipFile(tmp_path / "seatfmu" / "SeatSuspension.fmu", "w") as zf:  # auditwheel cannot see these
        zf.writestr("binaries/linux64/SeatSuspension.so", b"\x7fELF\0GLIBC_2.14\0GLIBC_2.28\0")
        zf.writestr("binaries/win64/SeatSuspension.dll", b"MZ\0GLIBC_2.99\0")  # not a Linux binary
    assert build_fmu.manylinux_tag("linux_x86_64", tmp_path) == "manylinux_2_28_x86_64"
    loop.write_bytes(b"\x7fELF\0GLIBC_2.34\0")
    assert build_fmu.manylinux_tag("linux_x86_64", tmp_path) == "manylinux_2_34_x86_64"
    assert build_fmu.manylinux_tag("win_amd64", tmp_path) == "win_amd64"
