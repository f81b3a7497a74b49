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
