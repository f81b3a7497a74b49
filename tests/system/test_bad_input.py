"""A hostile user's command lines and files (issue 10): every one ends with
exit status non-zero and one last stderr line ``seatfmu: error: ...`` naming
the bad value, never a traceback, before any computation, and writes
nothing that looks like a result."""

import os

import pytest

import seatfmu.analysis.crosscheck
import seatfmu.lab.random_test
import seatfmu.lab.sweep
import seatfmu.workflows.study
from seatfmu.cli import main

OUT = ["--out", "out"]
SWEEP = ["sweep", "--frequencies", "2", "--amplitudes-pp", "0.025"]
RANDOM = ["random", "--spectrum", "class2", "--duration", "10"]
STUDY = ["study", "--vary", "Kc=x2"]
CROSS = ["crosscheck", "--frequencies", "1,2"]


def _files():
    """Bad input files, written into the test's working directory: (name, text)."""
    floor = "time_s,a_floor\n" + "".join(f"{i / 1000:.3f},{i % 7}\n" for i in range(3000))
    return {
        "two_rows.csv": "time_s,a_floor\n0,0\n0.001,1\n",
        "tiny_step.csv": "time_s,a_floor\n" + "".join(f"{i * 1e-9:.12g},{i % 3}\n" for i in range(5000)),
        "huge_sample.csv": floor.replace("\n1.000,", "\n1.000,1e300\n1.0005,", 1),
        "backwards.csv": "time_s,a_floor\n0,0\n0.002,1\n0.001,2\n0.003,1\n",
        "nan_cell.csv": "time_s,a_floor\n0,0\n0.001,nan\n0.002,1\n",
        "empty.csv": "",
        "header_only.csv": "time_s,a_floor\n",
        "uneven.csv": "time_s,a_floor\n0,0\n0.001,1\n0.002,1\n0.010,2\n0.011,1\n",
        "text.csv": "time_s,a_floor\n0,zero\n0.001,one\n",
        "short.csv": "time_s,a_floor\n" + "".join(f"{i / 1000:.3f},{i % 3}\n" for i in range(500)),
        "slow_rate.csv": "time_s,a_floor\n" + "".join(f"{i / 10:.1f},{i % 3}\n" for i in range(100)),
        "psd_zero.csv": "frequency_hz,psd\n0.1,0\n10,0\n50,0\n",
        "psd_out_of_band.csv": "frequency_hz,psd\n100,1\n200,1\n",
        "psd_negative.csv": "frequency_hz,psd\n1,1\n2,-1\n3,1\n",
        "psd_one_row.csv": "frequency_hz,psd\n2,1\n",
        "psd_decreasing.csv": "frequency_hz,psd\n3,1\n2,1\n1,1\n",
        "psd_inf.csv": "frequency_hz,psd\n1,1\n2,inf\n3,1\n",
        "broken.ssv": "<ssv:ParameterSet this is not xml",
        "a_file": "not a directory\n",
        "deep.toml": "[plan]\nname = 'deep'\na = " + "[" * 5000 + "]" * 5000 + "\n",
        "user_dir/notes.txt": "the user's own file\n",
    }


# (argv, what the error line must name). "out" is a fresh directory in the test's cwd.
CASES = [
    # -- issue 10, item 1: FMU errors are refused before the sweep, with the FMU's reason
    (SWEEP + ["--set", "ms=-1"] + OUT, "ms"),
    (SWEEP + ["--set", "ms=nan"] + OUT, "ms"),
    (SWEEP + ["--set", "rtol=2"] + OUT, "rtol"),
    (SWEEP + ["--set", "max_internal_steps=0"] + OUT, "max_internal_steps"),
    (CROSS + ["--set", "ms=-1"] + OUT, "ms"),
    (CROSS + ["--set", "m0=0"] + OUT, "m0"),
    # -- item 2: numbers
    (["sweep", "--amplitudes-pp", "nan"] + OUT, "nan"),
    (["sweep", "--amplitudes-pp", "inf"] + OUT, "inf"),
    (["sweep", "--amplitudes-pp", "1e300"] + OUT, "1e300"),
    (["sweep", "--amplitudes-pp", "-0.01"] + OUT, "-0.01"),
    (["sweep", "--amplitudes-pp", "0"] + OUT, "--amplitudes-pp"),
    (["sweep", "--amplitudes-pp", ","] + OUT, "--amplitudes-pp"),
    (["sweep", "--amplitudes-pp", "0.02,,x"] + OUT, "--amplitudes-pp"),
    (["sweep", "--frequencies", "nan"] + OUT, "nan"),
    (["sweep", "--frequencies", "2,nan"] + OUT, "nan"),
    (["sweep", "--frequencies", "inf"] + OUT, "inf"),
    (["sweep", "--frequencies=-inf"] + OUT, "inf"),
    (["sweep", "--frequencies", "0.5:inf:1"] + OUT, "0.5:inf:1"),
    (["sweep", "--frequencies", "0.5:8:nan"] + OUT, "0.5:8:nan"),
    (["sweep", "--frequencies", "1e-9"] + OUT, "1e-09"),
    (["sweep", "--frequencies", "0"] + OUT, "--frequencies"),
    (["sweep", "--frequencies", "-2"] + OUT, "--frequencies"),
    (["sweep", "--frequencies", "1:2"] + OUT, "1:2"),
    (["sweep", "--frequencies", "1:2:3:4"] + OUT, "1:2:3:4"),
    (["sweep", "--frequencies", "2:1:0.1"] + OUT, "2:1:0.1"),
    (["sweep", "--frequencies", "1:2:0"] + OUT, "1:2:0"),
    (["sweep", "--frequencies", "1:2:-0.1"] + OUT, "1:2:-0.1"),
    (["sweep", "--frequencies", "a:b:c"] + OUT, "a:b:c"),
    (["sweep", "--frequencies", ""] + OUT, "--frequencies"),
    (["sweep", "--frequencies", "5000"] + OUT, "5000"),
    (["sweep", "--vehicle-frequency", "0"] + OUT, "--vehicle-frequency"),
    (["sweep", "--vehicle-frequency", "-1"] + OUT, "--vehicle-frequency"),
    (["sweep", "--vehicle-frequency", "nan"] + OUT, "--vehicle-frequency"),
    (["sweep", "--vehicle-frequency", "inf"] + OUT, "--vehicle-frequency"),
    (["sweep", "--vehicle-frequency", "fast"] + OUT, "--vehicle-frequency"),
    (RANDOM + ["--phi-max", "nan"] + OUT, "--phi-max"),
    (RANDOM + ["--phi-max", "0"] + OUT, "--phi-max"),
    (RANDOM + ["--phi-max", "-1"] + OUT, "--phi-max"),
    (RANDOM + ["--phi-max", "inf"] + OUT, "--phi-max"),
    (["crosscheck", "--amplitude-pp", "-1"] + OUT, "--amplitude-pp"),
    (["crosscheck", "--amplitude-pp", "nan"] + OUT, "--amplitude-pp"),
    (["crosscheck", "--amplitude-pp", "1e300"] + OUT, "--amplitude-pp"),
    (["crosscheck", "--frequencies", "nan"] + OUT, "nan"),
    (["study", "--scheduler", "garbage"] + OUT, "garbage"),
    (["study", "--scheduler", "tcp://host:99999"] + OUT, "tcp://host:99999"),
    (["study", "--scheduler", ""] + OUT, "--scheduler"),
    (["study", "--amplitude-pp", "0"] + OUT, "--amplitude-pp"),
    (["study", "--amplitude-pp", "nan"] + OUT, "--amplitude-pp"),
    (["study", "--vehicle-frequency", "0"] + OUT, "--vehicle-frequency"),
    (["study", "--vary", "Kc=nan"] + OUT, "Kc"),
    (["study", "--vary", "Kc=xinf"] + OUT, "Kc"),
    (["study", "--vary", "Kc=x"] + OUT, "Kc"),
    (["study", "--vary", "Kc=1;2"] + OUT, "Kc"),
    (["study", "--vary", "Kc=1", "--vary", "Kc=2"] + OUT, "Kc"),
    (["study", "--vary", "max_internal_steps=5"] + OUT, "max_internal_steps"),
    (RANDOM[:3] + ["--duration", "0"] + OUT, "--duration"),
    (RANDOM[:3] + ["--duration", "-5"] + OUT, "--duration"),
    (RANDOM[:3] + ["--duration", "nan"] + OUT, "--duration"),
    (RANDOM[:3] + ["--duration", "inf"] + OUT, "--duration"),
    (RANDOM[:3] + ["--duration", "0.5"] + OUT, "--duration"),
    (RANDOM + ["--seed", "-1"] + OUT, "--seed"),
    (RANDOM + ["--seed", "1.5"] + OUT, "--seed"),
    (RANDOM + ["--method", "pink"] + OUT, "pink"),
    # -- item 3: bounded work
    (["sweep", "--frequencies", "0.5:1e6:1"] + OUT, "0.5:1e6:1"),
    (["sweep", "--frequencies", "0.5:1e9:1e-3"] + OUT, "0.5:1e9:1e-3"),
    (["sweep", "--frequencies", "0.5:900:0.01"] + OUT, "--max-runs"),
    (["sweep", "--frequencies", "0.5:8:0.1", "--max-runs", "10"] + OUT, "--max-runs"),
    (["sweep", "--max-runs", "0"] + OUT, "--max-runs"),
    (["crosscheck", "--frequencies", "0.5:900:0.1"] + OUT, "--max-runs"),
    (RANDOM[:3] + ["--duration", "1e7"] + OUT, "--max-duration"),
    (RANDOM[:3] + ["--duration", "7200", "--max-duration", "3600"] + OUT, "--max-duration"),
    (RANDOM + ["--max-duration", "nan"] + OUT, "--max-duration"),
    (["study", "--grid"] + [a for n in ("Kc", "Cc", "K1A", "C1A", "C1B", "Vs", "FCD", "ms", "beta", "MH", "theta")
                            for a in ("--vary", f"{n}=x0.5,x1,x1.5")] + OUT, "--max-runs"),
    (["study", "--vary", "Kc=" + ",".join(str(1000 + i) for i in range(1200))] + OUT, "--max-runs"),
    # -- item 6: silent nonsense
    (["study", "--vary", "Kc=-5"] + OUT, "Kc"),
    (["study", "--method", "fmu", "--vary", "Kc=-5"] + OUT, "Kc"),
    (["study", "--vary", "ms=-1,20"] + OUT, "ms"),
    (SWEEP + ["--set", "max_internal_steps=4295067296"] + OUT, "max_internal_steps"),
    (SWEEP + ["--set", "max_internal_steps=-1"] + OUT, "max_internal_steps"),
    (SWEEP + ["--set", "max_internal_steps=2.5"] + OUT, "max_internal_steps"),
    (SWEEP + ["--set", "body_count=6"] + OUT, "body_count"),
    (SWEEP + ["--set", "damper_mount=3"] + OUT, "damper_mount"),
    (SWEEP + ["--set", "Kc=inf"] + OUT, "Kc"),
    (SWEEP + ["--set", "Kc=1e999"] + OUT, "Kc"),
    (SWEEP + ["--set", "=3"] + OUT, "--set"),
    (SWEEP + ["--set", "Kc="] + OUT, "--set"),
    (SWEEP + ["--set", "a_seat=1"] + OUT, "a_seat"),
    (["random", "--spectrum", "psd_zero.csv"] + OUT, "psd_zero.csv"),
    (["random", "--spectrum", "psd_out_of_band.csv"] + OUT, "psd_out_of_band.csv"),
    (["random", "--spectrum", "psd_negative.csv"] + OUT, "psd_negative.csv"),
    (["random", "--spectrum", "psd_one_row.csv"] + OUT, "psd_one_row.csv"),
    (["random", "--spectrum", "psd_decreasing.csv"] + OUT, "psd_decreasing.csv"),
    (["random", "--spectrum", "psd_inf.csv"] + OUT, "psd_inf.csv"),
    (["random", "--spectrum", "missing.csv"] + OUT, "missing.csv"),
    (["random", "--spectrum", "class3"] + OUT, "class3"),
    (["random", "--floor-csv", "two_rows.csv"] + OUT, "two_rows.csv"),
    (["random", "--floor-csv", "tiny_step.csv"] + OUT, "tiny_step.csv"),
    (["random", "--floor-csv", "huge_sample.csv"] + OUT, "huge_sample.csv"),
    (["random", "--floor-csv", "backwards.csv"] + OUT, "backwards.csv"),
    (["random", "--floor-csv", "nan_cell.csv"] + OUT, "nan_cell.csv"),
    (["random", "--floor-csv", "empty.csv"] + OUT, "empty.csv"),
    (["random", "--floor-csv", "header_only.csv"] + OUT, "header_only.csv"),
    (["random", "--floor-csv", "uneven.csv"] + OUT, "uneven.csv"),
    (["random", "--floor-csv", "text.csv"] + OUT, "text.csv"),
    (["random", "--floor-csv", "short.csv"] + OUT, "short.csv"),
    (["random", "--floor-csv", "slow_rate.csv"] + OUT, "slow_rate.csv"),
    (["random", "--floor-csv", "a_file/x.csv"] + OUT, "a_file/x.csv"),
    # -- presets and parameter files
    (SWEEP + ["--preset", "broken.ssv"] + OUT, "broken.ssv"),
    (SWEEP + ["--preset", "missing.ssv"] + OUT, "missing.ssv"),
    (SWEEP + ["--parameters", "broken.ssv"] + OUT, "broken.ssv"),
    (SWEEP + ["--driver", "missing.ssv"] + OUT, "missing.ssv"),
    (SWEEP + ["--preset", "recaro"] + OUT, "recaro"),
    # -- workers, generic to every command
    *[(argv + ["--workers", w] + OUT, "--workers")
      for argv in (SWEEP, STUDY, CROSS) for w in ("0", "-2", "100000", "two")],
    # -- --out, checked before anything runs
    *[(argv + ["--out", out], "--out")
      for argv in (SWEEP, RANDOM, STUDY, CROSS)
      for out in ("", "/dev/null", "/proc/self", "a_file", "a_file/sub", "~nosuchuser/x", "user_dir")],
    # -- files that are no plan or preset, however they fail
    (["verify", "deep.toml"], "deep.toml"),
    (SWEEP + ["--preset", "~nosuchuser/x.ssv"] + OUT, "~nosuchuser"),
    # -- --scheduler wherever --workers is taken: an address, checked before anything runs
    *[(argv + ["--scheduler", "not an address"] + OUT, "--scheduler") for argv in (SWEEP, STUDY, CROSS)],
    (["verify", "a_file", "--scheduler", "not an address"], "--scheduler"),
    # -- resume of something else
    (SWEEP + ["--resume", "--out", "other_run"], "--resume"),
    # -- verify's generic arguments
    (["verify", "no_such_plan.toml"], "no_such_plan.toml"),
    (["verify", "a_file", "--workers", "0"], "--workers"),
    (["verify", "a_file", "--out", "/dev/null"], "--out"),
    (["verify", "a_file", "--baseline", "no_such_dir"], "no_such_dir"),
    (["verify", "a_file", "--fmu", "no_such.fmu"], "no_such.fmu"),
    # -- the parser itself
    (["sweep"], "--out"),
    (["sweep", "--bogus"] + OUT, "--bogus"),
    (["launch"], "launch"),
    ([], "command"),
]


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for name, text in _files().items():
        (tmp_path / name).parent.mkdir(exist_ok=True)
        (tmp_path / name).write_text(text)
    # a run of some other sweep, for --resume to refuse
    from seatfmu.results import Checkpoint

    (tmp_path / "other_run").mkdir()
    Checkpoint(tmp_path / "other_run", "sweep", {"something": "else"}).close()

    def computed(*args, **kw):
        raise AssertionError("the command started computing before refusing its input")

    for module, name in ((seatfmu.lab.sweep, "sweep"), (seatfmu.lab.random_test, "random_test"),
                         (seatfmu.workflows.study, "run_study"), (seatfmu.analysis.crosscheck, "crosscheck")):
        monkeypatch.setattr(module, name, computed)
    return tmp_path


def test_the_battery_is_large():
    assert len(CASES) >= 100


RESULT_SUFFIXES = (".csv", ".json", ".png", ".ssv", ".xml", ".html")


@pytest.mark.parametrize("argv,needle", CASES, ids=[" ".join(a)[:80] for a, _ in CASES])
def test_bad_input_is_one_line_and_writes_nothing(argv, needle, workdir, capsys):
    before = {p for p in workdir.rglob("*")}
    code = main(argv)
    err = capsys.readouterr().err
    assert code not in (0, None), err
    last = err.rstrip("\n").split("\n")[-1]
    assert last.startswith("seatfmu: error: "), err
    assert needle in last, (needle, last)
    assert "Traceback" not in err
    new = {p for p in workdir.rglob("*")} - before
    assert not [p for p in new if p.is_file() and p.suffix in RESULT_SUFFIXES], new
    assert not (workdir / "out").exists() or not any((workdir / "out").iterdir())


def test_a_few_bad_command_lines_in_a_real_process(tmp_path):
    """The installed entry point (no in-process shortcuts): exit 2, one line."""
    import subprocess
    import sys

    for argv in (["sweep", "--frequencies", "0.5:inf:1", "--out", "o"], ["random", "--duration", "1e7", "--out", "o"],
                 ["study", "--vary", "Kc=-5", "--out", "o"], ["sweep", "--out", "/dev/null"]):
        proc = subprocess.run([sys.executable, "-m", "seatfmu.cli", *argv], cwd=tmp_path, capture_output=True,
                              text=True, timeout=120)
        assert proc.returncode == 2, proc.stderr
        assert proc.stderr.count("\n") == 1 and proc.stderr.startswith("seatfmu: error: "), proc.stderr
        assert not (tmp_path / "o").exists()


def test_out_problems_are_found_before_a_long_computation(workdir, capsys):
    """The default sweep (hundreds of runs) with an unusable --out stops at once:
    the patched sweep() would fail the test if it were reached."""
    for out in ("/dev/null", "/proc/self", "a_file", ""):
        assert main(["sweep", "--out", out]) == 2
        assert "--out" in capsys.readouterr().err


def test_the_fmus_warnings_are_shown(workdir, capsys):
    """sweep --driver one_dof --set m0=56.2: the body model left on the rigid load's mass."""
    main(["sweep", "--driver", "one_dof", "--set", "m0=56.2"] + OUT)
    err = capsys.readouterr().err
    assert err.startswith("warning: ") and "m0 = 56.2" in err and "started computing" in err


def test_max_runs_lifts_the_guard(workdir, capsys):
    main(["sweep", "--frequencies", "0.5:8:0.1", "--max-runs", "500"] + OUT)
    err = capsys.readouterr().err
    assert "sweep: 228 runs" in err and "started computing" in err


def test_a_step_the_fmu_refuses_mid_run_is_one_line(tmp_path, capsys):
    """Parameters the FMU accepts, but a step it cannot finish within its
    work budget: exit 1, the FMU's reason, no result."""
    argv = ["sweep", "--frequencies", "2", "--amplitudes-pp", "0.025", "--workers", "2", "--vehicle-frequency", "2",
            "--set", "max_internal_steps=1", "--out", str(tmp_path / "o")]
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 1, err
    assert err.rstrip().split("\n")[-1].startswith("seatfmu: error: fmi2DoStep"), err
    assert "Traceback" not in err
    assert not [p for p in (tmp_path / "o").iterdir() if not p.name.startswith(".")]
    assert not [p for p in os.listdir(tmp_path / "o") if p.startswith(".partial")]
