"""Interruption (issue 10): SIGTERM and SIGINT end a run cleanly and stop its
workers; --resume finishes it with the files of an uninterrupted run; a
parallel sweep leaves no unpacked FMU copy behind."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

psutil = pytest.importorskip("psutil")

# ~2 s of work on 2 workers after the first points: the run is surely still
# going when the test looks for its workers or signals it (13 points could
# end between two polls)
SWEEP = ["sweep", "--amplitudes-pp", "0.025", "--frequencies", "0.2:4:0.005", "--vehicle-frequency", "2",
         "--workers", "2"]


def _start(argv, out, tmpdir):
    env = {**os.environ, "TMPDIR": str(tmpdir)}
    return subprocess.Popen([sys.executable, "-m", "seatfmu.cli", *argv, "--out", str(out)], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_for_points(proc, out, command, n, timeout=120):
    """Wait until the run has finished ``n`` points (its checkpoint holds them)."""
    checkpoint = Path(out) / f".resume-{command}.jsonl"
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if proc.poll() is not None:
            pytest.fail(f"the run ended before it could be interrupted: {proc.communicate()}")
        if checkpoint.is_file() and len(checkpoint.read_text().splitlines()) > n:
            return
        time.sleep(0.02)
    pytest.fail("the run did not progress")


def _files(out):
    """Every file of a result, the manifest without its timestamp."""
    files = {p.name: p.read_bytes() for p in Path(out).iterdir()}
    manifest = json.loads(files.pop("manifest.json"))
    manifest.pop("created")
    return files, manifest


def test_sigterm_stops_a_parallel_sweep_and_its_workers(tmp_path):
    proc = _start(SWEEP, tmp_path / "o", tmp_path)
    _wait_for_points(proc, tmp_path / "o", "sweep", 1)
    workers = psutil.Process(proc.pid).children(recursive=True)
    assert len(workers) >= 2
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143, err
    assert err.rstrip().split("\n")[-1].startswith("seatfmu: error: terminated") and "Traceback" not in err
    gone, alive = psutil.wait_procs(workers, timeout=10)
    assert not alive, alive
    assert not [p for p in tmp_path.iterdir() if p.name.startswith("seatfmu-") or p.name.startswith("tmp")]
    assert not (tmp_path / "o" / "manifest.json").exists()  # no result claimed


def test_sigint_then_resume_gives_the_files_of_an_uninterrupted_sweep(tmp_path):
    whole = _start(SWEEP, tmp_path / "whole", tmp_path)
    part = _start(SWEEP, tmp_path / "part", tmp_path)
    _wait_for_points(part, tmp_path / "part", "sweep", 4)
    part.send_signal(signal.SIGINT)
    _, err = part.communicate(timeout=60)
    assert part.returncode == 130, err
    assert "Traceback" not in err
    assert not (tmp_path / "part" / "manifest.json").exists()
    assert whole.wait(timeout=300) == 0, whole.communicate()
    resumed = _start(SWEEP + ["--resume"], tmp_path / "part", tmp_path)
    _, err = resumed.communicate(timeout=300)
    assert resumed.returncode == 0, err
    assert "resuming: " in err
    assert _files(tmp_path / "part") == _files(tmp_path / "whole")
    # nothing unpacked left behind by the workers of three parallel sweeps
    assert not [p.name for p in tmp_path.iterdir() if p.name not in ("whole", "part")]


def test_an_interrupted_study_resumes_to_the_same_files(tmp_path, monkeypatch, capsys):
    """Ctrl-C arrives while the study collects its cases (simulated in
    this process, after the fifth finished case); --resume runs only the
    rest and writes what an uninterrupted study writes."""
    from seatfmu import results
    from seatfmu.cli import main

    argv = ["study", "--vary", "Kc=x0.5,x1.5", "--vary", "FCD=x0.5,x2", "--vary", "ms=x0.8,x1.2", "--workers", "1"]
    assert main(argv + ["--out", str(tmp_path / "whole")]) == 0
    put = results.Checkpoint.put

    def interrupted(self, key, value):
        put(self, key, value)
        if len(self.done) == 5:
            raise KeyboardInterrupt

    monkeypatch.setattr(results.Checkpoint, "put", interrupted)
    assert main(argv + ["--out", str(tmp_path / "part")]) == 130
    monkeypatch.setattr(results.Checkpoint, "put", put)
    assert not (tmp_path / "part" / "manifest.json").exists()
    capsys.readouterr()
    assert main(argv + ["--resume", "--out", str(tmp_path / "part")]) == 0
    assert "resuming: 5 finished points" in capsys.readouterr().err
    assert _files(tmp_path / "part") == _files(tmp_path / "whole")


def test_workers_die_with_their_parent_even_on_sigkill(tmp_path):
    """SIGKILL leaves the parent no chance to stop its workers: the kernel
    does (PR_SET_PDEATHSIG in each worker, Linux)."""
    if not sys.platform.startswith("linux"):
        pytest.skip("PR_SET_PDEATHSIG is Linux's")
    proc = _start(SWEEP, tmp_path / "o", tmp_path)
    _wait_for_points(proc, tmp_path / "o", "sweep", 1)
    workers = psutil.Process(proc.pid).children(recursive=True)
    assert len(workers) >= 2
    proc.kill()
    proc.communicate(timeout=30)

    def running(p):
        try:
            return p.status() != psutil.STATUS_ZOMBIE  # an orphan's zombie waits for its new parent to reap it
        except psutil.NoSuchProcess:
            return False

    deadline = time.monotonic() + 5
    while any(running(p) for p in workers) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not [p for p in workers if running(p)]
