"""An FMU that crashes or hangs (issue 24, class 6), and what runs leave
behind (class 7): a foreign FMU runs in a worker process even for one job,
under a per-call watchdog (--step-timeout); a crash or a hang ends the run
with one line naming the FMU and the call, exit status 2 (no verdict), no
worker left running and $TMPDIR as it was.

The faulty FMU is the pythonfmu LinearSeat whose fmi2DoStep, from t = 0.5 s
on, sends itself SIGSEGV (fault = 1) or never returns (fault = 2)."""

import multiprocessing
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

from conftest import TESTS
from seatfmu.cli import main

DATA = TESTS / "data" / "verify"

PLAN = """
title = "a faulty seat"
[fmu]
floor_acceleration = "floor_acc_g"
seat_acceleration = "body_acc"
travel = "stroke"
scale = {{ floor_acceleration = 9.80665 }}
parameters = {{ fault = {fault} }}
[[test]]
name = "isolation"
kind = "sweep"
amplitude_pp_m = 0.02
frequencies_hz = [2.0]
"""


@pytest.fixture(scope="module")
def faulty_fmu(tmp_path_factory):
    pytest.importorskip("pythonfmu", reason="needs pythonfmu (pip install pythonfmu)")
    out = tmp_path_factory.mktemp("faulty_fmu")
    exe = Path(sys.executable).with_name("pythonfmu")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "pythonfmu"]
    subprocess.run([*cmd, "build", "-f", str(DATA / "FaultySeat.py"), str(DATA / "LinearSeat.py"), "-d", str(out)],
                   check=True, capture_output=True)
    return out / "FaultySeat.fmu"


@pytest.fixture
def tmpdir_env(tmp_path, monkeypatch):
    """$TMPDIR set to a directory of the test's own (empty), for this process and its workers."""
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    monkeypatch.setenv("TMPDIR", str(tmp))
    monkeypatch.setattr(tempfile, "tempdir", None)  # tempfile reads TMPDIR again
    yield tmp
    tempfile.tempdir = None


def _verify(tmp_path, fmu, fault, *extra):
    plan = tmp_path / f"fault{fault}.toml"
    plan.write_text(PLAN.format(fault=fault))
    return main(["verify", str(plan), "--fmu", str(fmu), "--out", str(tmp_path / f"out{fault}"),
                 "--workers", "1", *extra])


def _no_workers_left(within_s: float = 5.0) -> bool:
    deadline = time.monotonic() + within_s
    while multiprocessing.active_children() and time.monotonic() < deadline:
        time.sleep(0.05)
    return not multiprocessing.active_children()


def test_a_correct_foreign_fmu_passes_under_the_watchdog(faulty_fmu, tmp_path, tmpdir_env, capsys):
    assert _verify(tmp_path, faulty_fmu, 0, "--step-timeout", "5") == 0
    assert list(tmpdir_env.iterdir()) == [] and _no_workers_left()


def test_a_crashing_fmu_is_one_line_naming_it_and_the_call(faulty_fmu, tmp_path, tmpdir_env, capsys):
    assert _verify(tmp_path, faulty_fmu, 1) == 2
    err = capsys.readouterr().err.strip().split("\n")
    assert len(err) == 1 and err[0].startswith("seatfmu: error: "), err
    assert "FaultySeat.fmu" in err[0] and "fmi2DoStep at t = 0.5" in err[0] and "SIGSEGV" in err[0], err
    assert list(tmpdir_env.iterdir()) == [] and _no_workers_left()
    assert not (tmp_path / "out1" / "manifest.json").exists()  # no verdict


def test_a_hanging_fmu_is_stopped_by_the_watchdog(faulty_fmu, tmp_path, tmpdir_env, capsys):
    start = time.monotonic()
    assert _verify(tmp_path, faulty_fmu, 2, "--step-timeout", "1.5") == 2
    took = time.monotonic() - start
    err = capsys.readouterr().err.strip().split("\n")
    assert len(err) == 1 and err[0].startswith("seatfmu: error: "), err
    assert "FaultySeat.fmu" in err[0] and "fmi2DoStep at t = 0.5" in err[0] and "1.5 s" in err[0], err
    assert 1.5 <= took < 30, took
    assert list(tmpdir_env.iterdir()) == [] and _no_workers_left()


def test_step_timeout_is_a_positive_number(tmp_path, capsys):
    plan = tmp_path / "p.toml"
    plan.write_text(PLAN.format(fault=0))
    assert main(["verify", str(plan), "--out", str(tmp_path / "o"), "--step-timeout", "0"]) == 2
    assert "--step-timeout" in capsys.readouterr().err


MAPPING = DATA / "linear_seat_mapping.toml"


@pytest.mark.parametrize("argv", [
    ["random", "--duration", "4"],
    ["sweep", "--frequencies", "2.0,3.0", "--workers", "2"],
    ["sweep", "--frequencies", "2.0", "--workers", "1"],
], ids=["random", "sweep 2 workers", "sweep 1 worker"])
def test_a_crash_in_any_command_names_the_call_and_leaves_tmpdir_as_it_was(faulty_fmu, tmp_path, tmpdir_env,
                                                                           capsys, argv):
    code = main([*argv, "--fmu", str(faulty_fmu), "--mapping", str(MAPPING), "--set", "fault=1",
                 "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip().split("\n")
    errors = [line for line in err if line.startswith("seatfmu: error:")]
    assert code == 1 and errors == [err[-1]] and "Traceback" not in "".join(err), err
    assert "FaultySeat.fmu" in err[-1] and "fmi2DoStep at t = 0.5" in err[-1], err
    assert list(tmpdir_env.iterdir()) == [] and _no_workers_left()
    assert not (tmp_path / "out" / "manifest.json").exists()


def test_a_study_leaves_no_scratch_space(tmp_path, tmpdir_env):
    """No dask-scratch-space/ (nor anything else) in the working directory or $TMPDIR after a normal
    study on 2 workers (a command of its own: this process keeps FMUs it opened until it exits)."""
    import os

    work = tmp_path / "work"
    work.mkdir()
    run = subprocess.run([sys.executable, "-m", "seatfmu.cli", "study", "--vary", "Kc=x2", "--method", "fmu",
                          "--workers", "2", "--out", "st"], cwd=work, env={**os.environ, "TMPDIR": str(tmpdir_env)},
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    assert sorted(p.name for p in work.iterdir()) == ["st"]
    assert list(tmpdir_env.iterdir()) == []


def test_step_timeout_reaches_every_command_on_another_fmu(faulty_fmu, tmp_path, tmpdir_env, capsys):
    """sweep's --step-timeout is its pool's watchdog (a hang stopped after it, not after the default minute)."""
    start = time.monotonic()
    code = main(["sweep", "--frequencies", "2.0", "--workers", "1", "--fmu", str(faulty_fmu), "--mapping",
                 str(MAPPING), "--set", "fault=2", "--step-timeout", "1.5", "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip().split("\n")
    assert code == 1 and "fmi2DoStep at t = 0.5" in err[-1] and "within 1.5 s" in err[-1], err
    assert time.monotonic() - start < 30
    assert list(tmpdir_env.iterdir()) == [] and _no_workers_left()
    from seatfmu.fmu import watchdog

    assert watchdog.step_timeout() == watchdog.STEP_TIMEOUT_S  # the command's own, not this process's after it
