"""The command line: output files and formats, and one-line errors."""

import csv
import json
import subprocess
import sys

import pytest

from seatfmu.cli import main
from conftest import ROOT, option_value_sets

SWEEP_COLUMNS = {"amplitude_pp_m", "frequency_hz", "transmissibility_suspension", "transmissibility_seat",
                 "phase_seat_deg", "max_abs_travel_m", "stop_contact", "locked"}
SWEEP_SUMMARY = {"peak_seat", "peak_seat_frequency_hz", "peak_suspension", "peak_suspension_frequency_hz",
                 "seat_at_vehicle_frequency", "breakaway_frequency_hz"}
RANDOM_SUMMARY = {"floor_rms", "floor_rms_wk", "seat_rms", "seat_rms_wk", "seat_value", "vdv_seat", "mtvv_seat",
                  "crest_factor_seat", "max_abs_travel_m", "stop_impacts", "fdp_exposure_hours"}


def test_sweep_writes_table_summary_and_plot(tmp_path):
    out = tmp_path / "sweep"
    # the console script itself, as a user runs it
    proc = subprocess.run([sys.executable, "-m", "seatfmu.cli", "sweep", "--preset", "sifra", "--driver", "one_dof",
                           "--set", "FCD=25", "--amplitudes-pp", "0.025", "--frequencies", "1:2:0.5",
                           "--workers", "1", "--out", str(out)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert "seat peak" in proc.stdout
    with open(out / "transmissibility.csv") as f:
        rows = list(csv.DictReader(f))
    assert SWEEP_COLUMNS <= set(rows[0])
    assert [float(r["frequency_hz"]) for r in rows if r["on_grid"] == "True"] == [1.0, 1.5, 2.0]
    summary = json.loads((out / "summary.json").read_text())
    assert SWEEP_SUMMARY <= set(summary["amplitudes"]["0.025"])
    assert summary["parameters"]["FCD"] == 25.0 and summary["parameters"]["driver"] == 2  # one_dof
    assert (out / "transmissibility.png").stat().st_size > 10000


def test_random_writes_summary_psd_and_plots(tmp_path, capsys):
    out = tmp_path / "random"
    assert main(["random", "--spectrum", "EM1", "--duration", "30", "--seed", "3", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert RANDOM_SUMMARY <= set(summary)
    for name in ("psd.csv", "third_octave.csv", "time_history.csv", "psd.png", "time_history.png"):
        assert (out / name).stat().st_size > 0, name
    assert "SEAT" in capsys.readouterr().out


def test_random_from_a_measured_floor_record(tmp_path):
    import numpy as np

    t = np.arange(0, 20, 0.002)
    a = 2.0 * np.sin(2 * np.pi * 2.0 * t) + 0.5 * np.sin(2 * np.pi * 5.3 * t)
    path = tmp_path / "floor.csv"
    np.savetxt(path, np.column_stack([t, a]), delimiter=",", header="time_s,a_floor", comments="")
    assert main(["random", "--floor-csv", str(path), "--out", str(tmp_path / "r")]) == 0
    summary = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert summary["sample_rate_hz"] == pytest.approx(500.0)
    assert summary["floor_rms"] == pytest.approx(np.sqrt((2.0**2 + 0.5**2) / 2), rel=0.02)


@pytest.mark.parametrize(
    "argv,needle",
    [
        (["sweep", "--set", "K1Z=3", "--out", "x"], "K1Z: unknown parameter"),
        (["sweep", "--set", "K1A=soft", "--out", "x"], "'soft' is not a number"),
        (["sweep", "--set", "K1A", "--out", "x"], "expects NAME=VALUE"),
        (["sweep", "--set", "damper_mount=sideways", "--out", "x"], "must be one of 1 (fixed_angle), 2 (variable_angle)"),
        (["sweep", "--set", "driver=one_dof", "--out", "x"], "use --driver"),
        (["sweep", "--preset", "recaro", "--out", "x"], "--preset: unknown seat 'recaro'"),
        (["sweep", "--driver", "sifra", "--out", "x"], "--driver: 'sifra' is not a driver preset"),
        (["sweep", "--driver", "human", "--out", "x"], "--driver: unknown driver 'human'"),
        (["sweep", "--frequencies", "8:1:0.1", "--out", "x"], "--frequencies"),
        (["sweep", "--amplitudes-pp", "0.02,big", "--out", "x"], "--amplitudes-pp"),
        (["sweep", "--workers", "0", "--out", "x"], "--workers"),
        (["sweep"], "required: --out"),
        (["random", "--spectrum", "EM12", "--out", "x"], "'EM12'"),
        (["random", "--spectrum", "EM2", "--phi-max", "4", "--out", "x"], "phi_max applies"),
        (["random", "--floor-csv", "/nonexistent.csv", "--out", "x"], "nonexistent"),
        (["launch"], "invalid choice"),
    ],
)
def test_bad_arguments_give_one_line_and_exit_2(argv, needle, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert needle in err
    assert err.count("\n") == 1 and "Traceback" not in err


def test_study_notes_an_absolute_value_that_looks_like_a_factor(tmp_path, capsys):
    from seatfmu.cli.study import parse_vary
    from seatfmu.fmu import presets

    base = presets.parameters()
    parse_vary(["K1A=0.75,1.25", "FCD=30,50"], base)  # K1A 0.75 N/m: surely meant x0.75; FCD 30 N: plausible
    err = capsys.readouterr().err
    assert "--vary K1A: 0.75 is an absolute value" in err and "write x0.75" in err and "FCD" not in err


def test_study_and_crosscheck_commands(tmp_path):
    out = tmp_path / "study"
    assert main(["study", "--vary", "FCD=x0.5,x1.5", "--vary", "K1B=20000", "--workers", "1",
                 "--out", str(out)]) == 0
    with open(out / "study.csv") as f:
        rows = list(csv.DictReader(f))
    assert {"parameter", "value", "method", "peak_seat", "peak_seat_frequency_hz", "seat_at_vehicle_frequency",
            "psd_seat_at_vehicle_frequency", "seat_value", "max_abs_travel_m"} <= set(rows[0])
    assert [r["parameter"] for r in rows] == ["baseline", "FCD", "FCD", "K1B"]
    assert (out / "sensitivity.png").is_file()
    cc = tmp_path / "cc"
    assert main(["crosscheck", "--preset", "sifra", "--frequencies", "1:3:1", "--workers", "1", "--out", str(cc)]) == 0
    assert (cc / "crosscheck.csv").is_file()


@pytest.mark.parametrize(
    "argv,needle",
    [
        (["study", "--vary", "Kq=x2", "--out", "x"], "--vary Kq: unknown parameter"),
        (["study", "--vary", "FCD=lots", "--out", "x"], "not a list of numbers"),
        (["study", "--vary", "driver=x2", "--out", "x"], "only numeric"),
        (["study", "--grid", "--out", "x"], "--grid needs --vary"),
        (["study", "--method", "magic", "--out", "x"], "invalid choice: 'magic'"),
        (["study", "--spectrum", "EM42", "--out", "x"], "'EM42'"),
    ],
)
def test_study_errors_are_one_line(argv, needle, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert needle in err and err.count("\n") == 1


SWEEP = ["sweep", "--amplitudes-pp", "0.025", "--frequencies", "1,2", "--workers", "1"]


def _sweep_result(out):
    summary = json.loads((out / "summary.json").read_text())
    return (out / "transmissibility.csv").read_text(), summary["amplitudes"], summary["parameters"]


def test_a_preset_file_equals_its_name(tmp_path, capsys):
    from seatfmu.fmu import presets

    copy = tmp_path / "elsewhere" / "sifra.ssv"
    copy.parent.mkdir()
    copy.write_bytes(presets.available()["sifra"].read_bytes())
    assert main([*SWEEP, "--preset", "sifra", "--out", str(tmp_path / "by_name")]) == 0
    assert main([*SWEEP, "--preset", str(copy), "--out", str(tmp_path / "by_path")]) == 0
    assert _sweep_result(tmp_path / "by_name") == _sweep_result(tmp_path / "by_path")


def test_parameters_ssv_reruns_the_result_exactly(tmp_path, capsys):
    from seatfmu.fmu import ssv

    extra = ssv.write(tmp_path / "extra.ssv", {"FCD": 30.0, "K1A": 5000.0}, "extra")
    first = tmp_path / "first"
    assert main([*SWEEP, "--preset", "sifra", "--driver", "two_dof", "--parameters", str(extra), "--set", "FCD=25",
                 "--out", str(first)]) == 0
    used = ssv.read(first / "parameters.ssv")
    summary = json.loads((first / "summary.json").read_text())
    assert used == summary["parameters"]
    # --parameters after the presets, --set after --parameters
    assert used["K1A"] == 5000.0 and used["FCD"] == 25.0 and used["driver"] == 3 and used["m2"] > 0
    again = tmp_path / "again"
    assert main([*SWEEP, "--preset", str(first / "parameters.ssv"), "--out", str(again)]) == 0
    assert _sweep_result(again) == _sweep_result(first)
    assert (again / "parameters.ssv").read_bytes() == (first / "parameters.ssv").read_bytes()
    # an explicit --driver still applies over a saved set
    assert main([*SWEEP, "--preset", str(first / "parameters.ssv"), "--driver", "rigid",
                 "--out", str(tmp_path / "rigid")]) == 0
    assert ssv.read(tmp_path / "rigid" / "parameters.ssv")["driver"] == 1


@pytest.mark.parametrize("argv", [
    ["random", "--spectrum", "EM1", "--duration", "8"],
    ["study", "--vary", "FCD=x1.5", "--workers", "1"],
    ["crosscheck", "--frequencies", "2", "--workers", "1"],
])
def test_every_result_command_writes_its_parameters(argv, tmp_path, capsys):
    from seatfmu.fmu import ssv

    out = tmp_path / "out"
    assert main([*argv, "--preset", "sifra", "--set", "Kc=80000", "--out", str(out)]) == 0
    used = ssv.read(out / "parameters.ssv")
    assert used["Kc"] == 80000.0 and used["damper_mount"] == 1
    assert json.loads((out / "summary.json").read_text())["parameters"] == used


def test_random_rerun_from_parameters_ssv(tmp_path, capsys):
    argv = ["random", "--spectrum", "EM1", "--duration", "8", "--seed", "2"]
    assert main([*argv, "--preset", "sifra", "--driver", "one_dof", "--out", str(tmp_path / "a")]) == 0
    assert main([*argv, "--preset", str(tmp_path / "a" / "parameters.ssv"), "--out", str(tmp_path / "b")]) == 0
    assert (tmp_path / "a" / "summary.json").read_text() == (tmp_path / "b" / "summary.json").read_text()


@pytest.mark.parametrize("text,needle", [
    ("not xml", "not an XML file"),
    ('<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" '
     'name="x"><ssv:Parameters><ssv:Parameter name="Kq"><ssv:Real value="1"/></ssv:Parameter></ssv:Parameters>'
     '</ssv:ParameterSet>', "parameter 'Kq': not a parameter of the FMU"),
    ('<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" '
     'name="x"><ssv:Parameters><ssv:Parameter name="FCD"><ssv:Real value="lots"/></ssv:Parameter>'
     '</ssv:Parameters></ssv:ParameterSet>', "parameter 'FCD': value 'lots' is not a number"),
])
@pytest.mark.parametrize("flag", ["--preset", "--parameters", "--driver"])
def test_a_bad_parameter_file_is_one_line_naming_it(flag, text, needle, tmp_path, capsys):
    bad = tmp_path / "bad.ssv"
    bad.write_text(text)
    assert main(["sweep", flag, str(bad), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"seatfmu: error: {bad}: ") and needle in err and err.count("\n") == 1, err
    assert not (tmp_path / "out").exists()


def test_crosscheck_pairs_by_frequency(tmp_path, capsys):
    """The methods agree within 1 % at 1.5 and 3 Hz (ISRI, sliding): an
    unsorted list gives the same rows as the sorted one."""
    rows = {}
    for order in ("3,1.5", "1.5,3"):
        out = tmp_path / order
        assert main(["crosscheck", "--frequencies", order, "--workers", "1", "--out", str(out)]) == 0
        with open(out / "crosscheck.csv") as f:
            rows[order] = list(csv.DictReader(f))
    assert rows["3,1.5"] == rows["1.5,3"]
    assert [float(r["frequency_hz"]) for r in rows["3,1.5"]] == [1.5, 3.0]
    for r in rows["3,1.5"]:
        assert abs(float(r["seat_difference_pct"])) < 1 and abs(float(r["suspension_difference_pct"])) < 1, r


def test_parse_overrides_reads_the_description_only(monkeypatch):
    """--set is checked without building or loading the FMU (a linearised
    study needs neither)."""
    from seatfmu import cli
    from seatfmu.fmu import slave

    def refuse(*args, **kw):
        raise AssertionError("the FMU was built or loaded")

    monkeypatch.setattr(slave, "fmu_path", refuse)
    monkeypatch.setattr(slave.SeatFMU, "__init__", refuse)
    assert cli.parse_overrides(["Kc=8e4", "damper_mount=fixed_angle"]) == {"Kc": 80000.0, "damper_mount": 1}


def _valid_fmu(path):
    from fmpy import read_model_description

    md = read_model_description(str(path))
    assert md.modelName and md.coSimulation is not None
    assert {"a_seat", "driver"} <= {v.name for v in md.modelVariables}


def test_fmu_out_copies_the_fmu_in_a_checkout(tmp_path, capsys):
    target = tmp_path / "x.fmu"
    assert main(["fmu", "--out", str(target)]) == 0
    assert capsys.readouterr().out.strip() == str(target)
    _valid_fmu(target)
    assert not [p for p in tmp_path.iterdir() if p.name != "x.fmu"]  # no temporary file left beside it
    assert main(["fmu", "--out", str(target)]) == 0  # replaces an existing file
    _valid_fmu(target)


def test_fmu_rebuild_in_a_checkout_rebuilds(capsys):
    from seatfmu.fmu import fmu_path

    before = fmu_path().stat().st_mtime_ns
    assert main(["fmu", "--rebuild"]) == 0
    path = capsys.readouterr().out.strip()
    assert path == str(fmu_path()) and fmu_path().stat().st_mtime_ns > before
    _valid_fmu(path)


@pytest.mark.parametrize("argv,needle", [
    (["fmu", "--out", "/nonexistent-dir/x.fmu"], "no such directory"),
    (["fmu", "--out", "."], "not a directory"),
])
def test_fmu_out_errors_are_one_line(argv, needle, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("seatfmu: error: ") and needle in err and err.count("\n") == 1, err


def test_fmu_out_and_rebuild_from_an_installed_package(tmp_path):
    """An installed package (a wheel: the package alone, the FMU inside it, no
    build_fmu.py beside it): --out copies the packaged FMU, --rebuild says
    that it is prebuilt and exits 2."""
    import shutil
    from pathlib import Path

    import seatfmu
    from seatfmu.fmu import fmu_path

    site = tmp_path / "site-packages"
    package = Path(seatfmu.__file__).parent
    shutil.copytree(package, site / "seatfmu", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copyfile(fmu_path(), site / "seatfmu" / "SeatSuspension.fmu")
    env = {k: v for k, v in __import__("os").environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(site)

    def run(*argv):
        return subprocess.run([sys.executable, "-c", "import sys; from seatfmu.cli import main; sys.exit(main())",
                               *argv], capture_output=True, text=True, env=env, cwd=tmp_path)

    proc = run("fmu")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == str(site / "seatfmu" / "SeatSuspension.fmu")  # not the checkout's build/
    proc = run("fmu", "--out", str(tmp_path / "x.fmu"))
    assert proc.returncode == 0, proc.stderr
    _valid_fmu(tmp_path / "x.fmu")
    proc = run("fmu", "--rebuild")
    assert proc.returncode == 2 and "prebuilt FMU" in proc.stderr and "reinstall" in proc.stderr, proc.stderr
    assert proc.stderr.count("\n") == 1


def _subparsers():
    import argparse

    from seatfmu.cli import build_parser

    action = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    return action.choices


def test_help_shows_every_default_it_uses():
    """Each option's --help entry names the value the command uses when it is not given."""
    import argparse

    for name, parser in _subparsers().items():
        for action in parser._actions:
            if not action.option_strings or action.default in (None, [], argparse.SUPPRESS) \
                    or action.default is False:
                continue
            entry = " ".join(parser._get_formatter()._format_action(action).split())
            values = {str(action.default)} | ({format(action.default, "g")} if isinstance(action.default, float)
                                              else set())
            assert "default: " in entry and any(v in entry for v in values), (name, entry)


def test_random_without_spectrum_runs_class2(tmp_path, capsys):
    # usage shows --spectrum as optional: it is, with class2 as its default
    assert main(["random", "--duration", "10", "--out", str(tmp_path / "r")]) == 0
    summary = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert summary["input"].startswith("class2")


def test_progress_without_a_terminal_is_a_line_every_few_seconds(monkeypatch, capsys):
    """In a CI log (stderr not a terminal) progress is a line every
    PROGRESS_INTERVAL_S with percent done and time left, none for short work."""
    from seatfmu import report

    clock = [100.0]
    monkeypatch.setattr(report, "_now", lambda: clock[0])
    with report.progress_bar(200, "sweep", "run", initial=20) as bar:
        assert isinstance(bar, report.LineProgress)
        for _ in range(180):
            clock[0] += 0.5  # 2 runs a second
            bar.update()
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 180 * 0.5 // report.PROGRESS_INTERVAL_S
    # after 10 s: 20 resumed + 20 done of 200; 160 to go at 2 a second
    assert lines[1] == "sweep: 20 % (40/200 runs), 10 s elapsed, about 1 min 20 s left"
    with report.progress_bar(200, "sweep", "run") as bar:  # ends within the interval: silent
        bar.update(200)
    assert capsys.readouterr().err == ""
    with report.progress_bar(200, "sweep", "run", enabled=False) as bar:
        bar.update(200)
    assert capsys.readouterr().err == ""


def test_progress_on_a_terminal_is_the_tqdm_bar(monkeypatch):
    import tqdm

    from seatfmu import report

    monkeypatch.setattr(report, "_is_tty", lambda stream: True)
    with report.progress_bar(10, "random", "step", unit_scale=True) as bar:
        assert isinstance(bar, tqdm.tqdm)


# --- --help, --version, params, "did you mean" -----------------------------------------------------------------

def _subparsers():
    import argparse

    from seatfmu.cli import build_parser

    parser = build_parser()
    sub, = (a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return sub.choices


def test_help_states_every_default_and_every_choice():
    """Every option a user may leave out says what happens then (its default), and every option that takes one
    of a fixed set of values lists them all: the help is where a user learns them."""
    import argparse

    value_sets = option_value_sets()
    missing = []
    for command, p in _subparsers().items():
        formatter = p._get_formatter()
        for action in p._actions:
            if not action.option_strings or action.required or action.nargs == 0:
                continue  # positional, required, or a flag (--resume, --help)
            text = " ".join(formatter._expand_help(action).split())
            flag = f"{command} {action.option_strings[-1]}"
            repeatable_empty = isinstance(action, argparse._AppendAction) and action.default == []
            if "default" not in text and not (repeatable_empty and "repeatable" in text):
                missing.append(f"{flag}: no default in {text!r}")
            choices = list(action.choices or []) + value_sets.get(action.dest, [])
            shown = text + " " + formatter._format_action_invocation(action)
            missing += [f"{flag}: choice {c!r} not in the help" for c in choices if str(c) not in shown]
    assert not missing, "\n".join(missing)


def test_version_is_the_package_version(capsys):
    import importlib.metadata

    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip() == f"seatfmu {importlib.metadata.version('seatfmu')}"


def test_params_lists_every_parameter_with_unit_value_bounds_and_description(capsys):
    """Every parameter of the model description, once, with its unit, the preset's value, min, max and the
    start of its description; an unknown --set gets the same one-line error as everywhere."""
    from seatfmu.fmu import parameters, presets

    assert main(["params", "--preset", "sifra", "--driver", "two_dof", "--set", "FCD=22.5"]) == 0
    out = capsys.readouterr().out
    rows = {line.split()[0]: line.split() for line in out.splitlines()[3:] if not line.startswith(" ")}
    known = parameters.variables()
    assert list(rows) == list(known)
    sifra = presets.parameters("sifra", "two_dof")
    for name, v in known.items():
        cells = rows[name]
        assert cells[1] == (getattr(v, "unit", None) or "-"), name
        expected = 22.5 if name == "FCD" else sifra[name]
        assert float(cells[2]) == pytest.approx(expected, rel=1e-5), name
        if v.min is not None:
            assert float(cells[-len(cells) + (4 if cells[3].startswith("(") else 3)]) == float(v.min), name
        assert " ".join(cells).find((v.description or "").split()[0]) > 0, name
    assert rows["driver"][2:4] == ["3", "(two_dof)"]
    assert rows["theta"][3:5] == ["0", "1.5708"]  # min and max


@pytest.mark.parametrize("argv,needle", [
    (["sweep", "--set", "c1a=3", "--out", "x"], "--set c1a: unknown parameter; did you mean C1A"),
    (["study", "--vary", "Kcc=x2", "--out", "x"], "--vary Kcc: unknown parameter; did you mean Kc"),
    (["fit", "examples/data/isri_lab_points.csv", "--free", "fcd", "--out", "x"], "did you mean FCD?"),
    (["optimize", "--free", "K1a=1:2", "--out", "x"], "did you mean K1A"),
    (["params", "--set", "beta0=0.03"], "did you mean beta"),
])
def test_an_unknown_parameter_gets_the_closest_names_in_one_line(argv, needle, capsys, monkeypatch):
    from pathlib import Path

    monkeypatch.chdir(ROOT)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert needle in err and "seatfmu params lists every parameter" in err, err
    assert err.count("\n") == 1 and len(err) < 200, err  # not the list of all 49 names
