"""Result directories (seatfmu.results): whole or nothing, never mixed with an
earlier run, a manifest that tells a complete result from a partial one."""

import errno
import json

import pytest

from seatfmu import results
from seatfmu.cli import main

SWEEP = ["sweep", "--amplitudes-pp", "0.025", "--frequencies", "1,2", "--vehicle-frequency", "2", "--workers", "1"]


def _writer(names, fail_at=None):
    def write(d):
        out = {}
        for i, name in enumerate(names):
            if i == fail_at:
                (d / name).write_text("half a fi")  # as a full disk leaves it
                raise OSError(errno.ENOSPC, "No space left on device", str(d / name))
            (d / name).write_text(f"{name} of this run\n")
            out[name] = d / name
        return out

    return write


def test_manifest_lists_every_file_with_its_checksum(tmp_path):
    files = results.write(tmp_path, "test", _writer(["a.csv", "b.json"]))
    assert set(files) == {"a.csv", "b.json", "manifest"}
    manifest = json.loads((tmp_path / "manifest.json").read_text())
    assert set(manifest["files"]) == {"a.csv", "b.json"} and manifest["command"] == "test"
    assert results.verify(tmp_path) == []
    (tmp_path / "a.csv").write_text("edited\n")
    assert "changed" in results.verify(tmp_path)[0]


def test_a_failed_write_leaves_the_previous_result_whole(tmp_path):
    results.write(tmp_path, "test", _writer(["a.csv", "b.json", "c.png"]))
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    with pytest.raises(OSError):
        results.write(tmp_path, "test", _writer(["a.csv", "b.json", "c.png"], fail_at=1))
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before  # no staging directory left either
    assert results.verify(tmp_path) == []


def test_a_failed_first_write_leaves_no_result(tmp_path):
    with pytest.raises(OSError):
        results.write(tmp_path, "test", _writer(["a.csv", "b.json"], fail_at=1))
    assert list(tmp_path.iterdir()) == []
    assert results.verify(tmp_path)  # not a result


def test_a_new_result_leaves_no_file_of_the_previous_one(tmp_path):
    results.write(tmp_path, "test", _writer(["a.csv", "old_only.png"]))
    results.write(tmp_path, "test", _writer(["a.csv"]), known=("a.csv", "other.png"))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.csv", "manifest.json"]
    assert (tmp_path / "a.csv").read_text() == "a.csv of this run\n"


def test_check_out_refuses_before_writing(tmp_path):
    (tmp_path / "f").write_text("x")
    for bad in ("", "  ", "/dev/null", "/proc/self", str(tmp_path / "f"), str(tmp_path / "f" / "sub")):
        with pytest.raises(results.OutputError):
            results.check_out(bad)
    assert results.check_out(tmp_path / "new" / "deep").is_dir()


def test_a_full_disk_during_a_sweep_keeps_the_previous_result(tmp_path, capsys, monkeypatch):
    """The issue's case: a nearly full disk must not leave a truncated table
    beside the previous run's summary and plot."""
    import seatfmu.report

    out = tmp_path / "o"
    assert main(SWEEP + ["--out", str(out)]) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    real = seatfmu.report.write_json

    def full_disk(path, data):
        path.write_text(json.dumps(data)[:10])
        raise OSError(errno.ENOSPC, "No space left on device", str(path))

    monkeypatch.setattr(seatfmu.report, "write_json", full_disk)
    capsys.readouterr()
    assert main(SWEEP + ["--set", "FCD=10", "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert err.rstrip().split("\n")[-1].startswith("seatfmu: error: ") and "No space left" in err
    monkeypatch.setattr(seatfmu.report, "write_json", real)
    after = {p.name: p.read_bytes() for p in out.iterdir() if not p.name.startswith(".resume")}
    assert after == before and results.verify(out) == []


def test_every_result_command_writes_a_manifest(tmp_path, capsys):
    out = tmp_path / "r"
    assert main(["random", "--spectrum", "class2", "--duration", "10", "--out", str(out)]) == 0
    assert results.verify(out) == []
    names = set(json.loads((out / "manifest.json").read_text())["files"])
    assert names == {p.name for p in out.iterdir()} - {"manifest.json"}
    assert "manifest.json" in capsys.readouterr().out


# --- what is not ours: never written over, never deleted, one run at a time ---

def _nodes(tmp_path):
    """A FIFO, a character device like /dev/null (made here, as root may) and a directory."""
    import os
    import stat

    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    nodes = {"fifo": (fifo, stat.S_ISFIFO)}
    try:
        os.mknod(tmp_path / "null", stat.S_IFCHR | 0o600, os.makedev(1, 3))
        nodes["device"] = (tmp_path / "null", stat.S_ISCHR)
    except PermissionError:  # not root: the FIFO stands for every node that is not a regular file
        pass
    (tmp_path / "dir").mkdir()
    nodes["directory"] = (tmp_path / "dir", stat.S_ISDIR)
    return nodes


def test_a_one_file_result_never_replaces_a_device_fifo_or_directory(tmp_path):
    import os

    for kind, (node, is_kind) in _nodes(tmp_path).items():
        with pytest.raises(results.OutputError, match=str(node)):
            results.write_file(node, lambda p: p.write_bytes(b"PK zip"))
        assert is_kind(os.lstat(node).st_mode), kind
    for bad in ("", str(tmp_path / "newdir") + "/", str(tmp_path / "no" / "such" / "x.fmu")):
        with pytest.raises(results.OutputError):
            results.write_file(bad, lambda p: p.write_bytes(b"PK zip"))
    assert not (tmp_path / "newdir").exists() and not (tmp_path / "no").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["fifo", "dir"] + (["null"] if (tmp_path / "null").exists() else []))


def test_a_one_file_result_is_whole_or_the_old_file_stays(tmp_path):
    target = tmp_path / "x.ssp"
    target.write_bytes(b"the old package")

    def fails(p):
        p.write_bytes(b"half a pack")
        raise OSError(errno.ENOSPC, "No space left on device", str(p))

    with pytest.raises(OSError):
        results.write_file(target, fails)
    assert target.read_bytes() == b"the old package" and [p.name for p in tmp_path.iterdir()] == ["x.ssp"]
    results.write_file(target, lambda p: p.write_bytes(b"the new package"))
    assert target.read_bytes() == b"the new package" and [p.name for p in tmp_path.iterdir()] == ["x.ssp"]


def test_a_result_never_goes_into_a_directory_holding_other_files(tmp_path):
    (tmp_path / "mine.txt").write_text("the user's notes")
    with pytest.raises(results.OutputError, match="mine.txt"):
        results.write(tmp_path, "test", _writer(["a.csv"]))
    assert [p.name for p in tmp_path.iterdir()] == ["mine.txt"]
    other = tmp_path / "other"
    results.write(other, "random", _writer(["summary.json"]))
    with pytest.raises(results.OutputError, match="seatfmu random"):
        results.write(other, "sweep", _writer(["summary.json"]))
    assert results.verify(other) == [] and json.loads((other / "manifest.json").read_text())["command"] == "random"
    results.write(other, "random", _writer(["summary.json"]))  # its own result it replaces


def test_a_second_run_on_the_same_directory_is_refused_while_the_first_writes(tmp_path):
    import subprocess
    import sys

    out = tmp_path / "o"
    out.mkdir()
    holder = subprocess.Popen([sys.executable, "-c", "import sys, time; from seatfmu import results; "
                               f"results.check_out({str(out)!r}, command='test'); print('held', flush=True); "
                               "sys.stdin.read()"], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline() == "held\n"
        with pytest.raises(results.OutputError, match=f"another seatfmu run is writing there \\(process {holder.pid}\\)"):
            results.write(out, "test", _writer(["a.csv"]))
        assert results.read_manifest(out) is None
    finally:
        holder.communicate("")
    results.write(out, "test", _writer(["a.csv"]))  # the first run ended: its lock went with it
    assert results.verify(out) == [] and sorted(p.name for p in out.iterdir()) == ["a.csv", "manifest.json"]


@pytest.mark.parametrize("command", ["ssp", "fmu"])
@pytest.mark.parametrize("target", ["fifo", "newdir/", "."])
def test_ssp_and_fmu_out_is_a_file_they_may_replace(tmp_path, capsys, monkeypatch, command, target):
    import os

    monkeypatch.chdir(tmp_path)
    os.mkfifo("fifo")
    assert main([command, "--out", target]) == 2
    err = capsys.readouterr().err.strip().split("\n")
    assert len(err) == 1 and err[0].startswith("seatfmu: error: --out") and target.rstrip("/") in err[0]
    assert sorted(os.listdir()) == ["fifo"]



def test_a_resume_refuses_an_edited_or_corrupt_checkpoint_line(tmp_path):
    identity = {"run": 1}
    cp = results.Checkpoint(tmp_path, "test", identity)
    for i in range(3):
        cp.put(f"p{i}", {"value": 0.1 * i})
    cp.close()
    good = (tmp_path / ".resume-test.jsonl").read_text()
    assert results.Checkpoint(tmp_path, "test", identity, resume=True).done["p2"] == {"value": 0.1 * 2}

    lines = good.splitlines()
    cases = {"an edited number": lines[2].replace("0.1", "0.2"),
             "a line of another type": "[1, 2]",
             "NUL bytes": "\0" * 40,
             "a line without its checksum": json.dumps({"key": "p1", "value": {"value": 0.1}})}
    for what, bad in cases.items():
        (tmp_path / ".resume-test.jsonl").write_text("\n".join([lines[0], lines[1], bad, lines[3]]) + "\n")
        with pytest.raises(results.ResumeError, match="line 3: corrupt or edited"):
            results.Checkpoint(tmp_path, "test", identity, resume=True)
    # the interruption's own mark, a last line cut short, is dropped and the rest kept
    (tmp_path / ".resume-test.jsonl").write_text(good[:-20])
    assert sorted(results.Checkpoint(tmp_path, "test", identity, resume=True).done) == ["p0", "p1"]
    # a line copied from a run with other settings does not pass as this run's
    (tmp_path / "o").mkdir()
    other = results.Checkpoint(tmp_path / "o", "test", {"run": 2})
    other.put("p1", {"value": 0.1})
    other.close()
    foreign = (tmp_path / "o" / ".resume-test.jsonl").read_text().splitlines()[1]
    (tmp_path / ".resume-test.jsonl").write_text("\n".join([lines[0], foreign]) + "\n")
    with pytest.raises(results.ResumeError, match="line 2"):
        results.Checkpoint(tmp_path, "test", identity, resume=True)
    (tmp_path / ".resume-test.jsonl").write_text("[]\n")
    with pytest.raises(results.ResumeError, match="belongs to a run with other"):
        results.Checkpoint(tmp_path, "test", identity, resume=True)


def test_a_sweep_into_a_directory_of_user_files_deletes_nothing(tmp_path, capsys):
    out = tmp_path / "o"
    out.mkdir()
    (out / "summary.json").write_text("the user's own summary")  # a name the sweep writes, not its result
    assert main(SWEEP + ["--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().split("\n")
    assert err[-1].startswith("seatfmu: error: --out") and "summary.json" in err[-1]
    assert [p.name for p in out.iterdir()] == ["summary.json"] and (out / "summary.json").read_text() == "the user's own summary"


# --- verify claims its --out like every other command ---

VERIFY_PLAN = """
title = "one point"
[[test]]
name = "isolation"
kind = "sweep"
amplitude_pp_m = 0.025
frequencies_hz = [2.0]
"""


def _tree(path):
    return sorted((str(p.relative_to(path)), p.read_bytes() if p.is_file() else None) for p in path.rglob("*"))


@pytest.mark.parametrize("case", ["older seatfmu", "user file", "other command"])
def test_verify_refuses_an_out_it_did_not_write_and_deletes_nothing(tmp_path, capsys, case):
    plan = tmp_path / "plan.toml"
    plan.write_text(VERIFY_PLAN)
    out = tmp_path / "out"
    out.mkdir()
    if case == "older seatfmu":  # verify before the one writer: its manifest listed finished jobs
        (out / "manifest.json").write_text(json.dumps({"plan_sha256": "0" * 64, "fmu_sha256": "1" * 64,
                                                       "finished": ["0-0"]}))
        (out / "jobs").mkdir()
        (out / "jobs" / "0-0.json").write_text("{}")
        (out / "results.json").write_text("{}")
        words = "names no seatfmu command"
    elif case == "user file":
        (out / "notes.txt").write_text("the user's own notes")
        words = "notes.txt"
    else:
        results.write(out, "random", _writer(["summary.json"]))
        words = "seatfmu random"
    before = _tree(out)
    assert main(["verify", str(plan), "--out", str(out), "--workers", "1"]) == 2
    err = capsys.readouterr().err.strip().split("\n")
    assert len(err) == 1 and err[0].startswith(f"seatfmu: error: --out {out}") and words in err[0], err
    assert "None" not in err[0]
    assert _tree(out) == before


def test_verify_refuses_an_out_another_run_is_writing(tmp_path, capsys):
    import subprocess
    import sys

    plan = tmp_path / "plan.toml"
    plan.write_text(VERIFY_PLAN)
    out = tmp_path / "out"
    out.mkdir()
    holder = subprocess.Popen([sys.executable, "-c", "import sys; from seatfmu import results; "
                               f"results.check_out({str(out)!r}, command='verify'); print('held', flush=True); "
                               "sys.stdin.read()"], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline() == "held\n"
        assert main(["verify", str(plan), "--out", str(out), "--workers", "1"]) == 2
        err = capsys.readouterr().err.strip().split("\n")
        assert len(err) == 1 and "another seatfmu run is writing there" in err[0]
    finally:
        holder.communicate("")
    assert main(["verify", str(plan), "--out", str(out), "--workers", "1"]) == 0  # the first run ended
    assert results.verify(out) == [] and results.read_manifest(out)["command"] == "verify"
    assert sorted(p.name for p in out.iterdir()) == ["junit.xml", "manifest.json", "parameters.ssv",
                                                     "report.html", "results.json"]


def test_fmu_out_replaces_its_own_kind_of_file_whole(tmp_path, capsys):
    target = tmp_path / "x.fmu"
    target.write_bytes(b"an older copy")
    assert main(["fmu", "--out", str(target)]) == 0
    import zipfile

    with zipfile.ZipFile(target) as zf:
        assert "modelDescription.xml" in zf.namelist()
    assert [p.name for p in tmp_path.iterdir()] == ["x.fmu"]  # no temporary file left beside it
