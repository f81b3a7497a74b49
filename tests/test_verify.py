"""seatfmu verify: plans, limits, verdicts, exit codes, outputs, baseline, resume.

Physics oracles: the harness's random metrics against seatfmu.random_test
run independently on the same input; the weighted floor rms against the
plan's reference input; junit.xml read by a JUnit consumer (junitparser).
"""

import json
import math
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import seatfmu
from seatfmu.fmu import presets
from seatfmu.lab.random_test import floor_input
from seatfmu.report import plain
from seatfmu.workflows import verify
from seatfmu.workflows.plan import PlanError, load_plan, parse_limit

ROOT = Path(__file__).resolve().parents[1]
PLANS = ROOT / "plans"


def verify_cli(plan, out, fmu=None, workers=1, baseline=None):
    """``seatfmu verify PLAN --out OUT ...``: its exit status."""
    from seatfmu.cli import main

    argv = ["verify", str(plan), "--out", str(out), "--workers", str(workers)]
    argv += ["--fmu", str(fmu)] if fmu is not None else []
    argv += ["--baseline", str(baseline)] if baseline is not None else []
    return main(argv)


def write(tmp_path, text, name="plan.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


SMALL = """
title = "small"
[[load]]
name = "56 kg"
[[load]]
name = "80 kg"
parameters = { m0 = 80.0 }
[[test]]
name = "ride"
kind = "random"
spectrum = "class2"
duration_s = 30
fs_hz = 500
seed = 2
input_tolerance = 0.10
limits = { seat_value = "<= SEAT", stop_impacts = "== 0" }
[[test]]
name = "isolation"
kind = "sweep"
amplitude_pp_m = 0.025
frequencies_hz = [1.0, 2.6]
at = [{ frequency_hz = 2.6, seat = "<= 0.95" }]
loads = ["56 kg"]
"""


def small(seat_limit):
    return SMALL.replace("SEAT", str(seat_limit))


# -- limits ---------------------------------------------------------------------

@pytest.mark.parametrize("text, inside, outside", [
    ("<= 0.9", 0.9, 0.9000001), (">= 1", 1.0, 0.99), ("== 0", 0, 1), ("0.5..1.2", 0.5, 1.21),
    ("<=-1e-3", -0.002, 0.0),
])
def test_limit_forms(text, inside, outside):
    lim = parse_limit(text, "here")
    assert lim.holds(inside) and lim.margin(inside) >= 0
    assert not lim.holds(outside) and lim.margin(outside) < 0
    assert not lim.holds(math.nan)


# -- pass and fail: exit codes, results.json, junit.xml ------------------------------

def test_pass_and_fail(tmp_path, capsys):
    import junitparser

    ok = write(tmp_path, small(5.0), "ok.toml")
    assert verify_cli(ok, tmp_path / "ok") == 0
    res = json.loads((tmp_path / "ok" / "results.json").read_text())
    assert res["passed"] is True and set(res) >= {"passed", "plan", "tests"}
    for t in res["tests"]:
        assert set(t) >= {"name", "load", "kind", "metrics", "checks"}
        for c in t["checks"]:
            assert set(c) >= {"metric", "limit", "value", "passed"}
    # 2 loads x (seat_value, stop_impacts, input check) + 1 load x 1 'at' limit
    assert sum(len(t["checks"]) for t in res["tests"]) == 7

    # the same plan with a seat limit the 80 kg load cannot meet but the light one does
    values = {t["load"]: t["metrics"]["seat_value"] for t in res["tests"] if t["name"] == "ride"}
    between = 0.5 * (values["56 kg"] + values["80 kg"])
    failing_load = max(values, key=values.get)
    bad = write(tmp_path, small(round(between, 4)), "bad.toml")
    capsys.readouterr()
    assert verify_cli(bad, tmp_path / "bad") == 1
    printed = capsys.readouterr().out
    assert "FAIL" in printed and "FAILED (6 of 7 limits hold)" in printed

    xml = junitparser.JUnitXml.fromfile(str(tmp_path / "bad" / "junit.xml"))
    suites = {s.name: s for s in xml}
    assert set(suites) == {"ride", "isolation"}
    assert suites["ride"].tests == 6 and suites["ride"].failures == 1
    assert suites["isolation"].tests == 1 and suites["isolation"].failures == 0
    failed = [c for c in suites["ride"] if c.result and isinstance(c.result[0], junitparser.Failure)]
    assert len(failed) == 1 and failed[0].name.startswith(failing_load)
    msg = failed[0].result[0].message
    assert f"{values[failing_load]:.4g}" in msg and f"<= {round(between, 4)}" in msg and "margin -" in msg


# -- the input check ----------------------------------------------------------------

def test_input_tolerance_fails_on_wrong_spectrum(tmp_path):
    """A measured floor record made from EM3 is within +-10 % of EM3's peak
    but not of EM1's (EM1 peaks at 2.20, EM3 at 1.71 (m/s2)2/Hz)."""
    t, a, _, _ = floor_input("EM3", 40.0, 500.0, seed=4)
    csv = tmp_path / "floor.csv"
    np.savetxt(csv, np.column_stack([t, a]), delimiter=",", header="time_s,a_floor", comments="")
    plan = """
[[test]]
name = "input"
kind = "random"
floor_csv = "floor.csv"
spectrum = "TARGET"
input_tolerance = 0.10
input_band_hz = [0.89, 11.22]
"""
    right = write(tmp_path, plan.replace("TARGET", "EM3"), "right.toml")
    wrong = write(tmp_path, plan.replace("TARGET", "EM1"), "wrong.toml")
    r = verify.run_plan(right, workers=1)
    w = verify.run_plan(wrong, workers=1)
    assert r["passed"] and r["tests"][0]["metrics"]["input_psd_deviation"] < 0.05
    assert not w["passed"]
    (check,) = w["tests"][0]["checks"]
    assert check["metric"] == "input_psd_deviation" and check["value"] > 0.15


# -- the EEC plan against seatfmu.random_test ------------------------------------------

def test_eec_class2_matches_random_test(tmp_path):
    start = time.perf_counter()
    res = verify.run_plan(PLANS / "eec-78-764-class2.toml", out=tmp_path / "out", workers=2)
    wall = time.perf_counter() - start
    print(f"EEC class II plan: {wall:.1f} s on 2 workers")
    plan = load_plan(PLANS / "eec-78-764-class2.toml")
    s = plan.tests[0].settings
    assert len(res["tests"]) == 2
    for t in res["tests"]:
        m = t["metrics"]
        assert m["floor_rms_wk"] == pytest.approx(1.7, rel=1e-9)  # scaled to the reference input
        assert m["seat_rms_wk_corrected"] == pytest.approx(m["seat_rms_wk"] * 1.7 / m["floor_rms_wk"], rel=1e-12)
        phi = t["input"]["equivalent_phi_max"]
        params = presets.parameters(overrides=plan.load(t["load"]).parameters)
        ref = seatfmu.random_test(params, spectrum="class2", phi_max=phi, duration=s["duration_s"], seed=s["seed"])
        for key in ("floor_rms_wk", "seat_rms_wk", "seat_value"):
            assert m[key] == pytest.approx(ref.metrics[key], rel=0.01), key
        print(t["load"], {k: (round(m[k], 5), round(ref.metrics[k], 5)) for k in
                          ("floor_rms_wk", "seat_rms_wk", "seat_value")})
        assert t["checks"][0]["passed"] == (m["seat_rms_wk_corrected"] <= 1.25)


# -- bad plans: exit 2, one line naming the file and the key -----------------------------

BASE = """
[[test]]
name = "t"
kind = "random"
spectrum = "class2"
duration_s = 10
"""

BAD = [
    ("colour = 1\n" + BASE, "unknown key 'colour'"),
    (BASE + "durration = 3\n", "unknown key 'durration'"),
    (BASE + 'limits = { seat_valu = "<= 1" }\n', "unknown metric 'seat_valu'"),
    (BASE + 'limits = { seat_value = "~ 1" }\n', "limit '~ 1': unknown operator"),
    (BASE + 'limits = { seat_value = "<= ?" }\n', "placeholder"),
    (BASE + 'limits = { seat_value = 1.0 }\n', "a limit is a string"),
    (BASE + 'limits = { seat_value = "2..1" }\n', "lower bound exceeds"),
    (BASE.replace('"random"', '"shake"'), "kind: 'shake'"),
    (BASE.replace('spectrum = "class2"', 'spectrum = "class9"'), "'class9' is not one of"),
    (BASE.replace('spectrum = "class2"', ''), "needs 'spectrum'"),
    (BASE + "duration_s = 5\n", "not a valid TOML"),
    (BASE + 'loads = ["nobody"]\n', "no [[load]] named 'nobody'"),
    (BASE + 'weighting = "Wd"\n', "weighting: 'Wd' is not available"),
    ("title = 'x'\n", "no [[test]]"),
    ('[fmu]\nparameters = { Kcc = 1 }\n' + BASE, "'Kcc' is not a parameter"),
    ('[[load]]\nname = "l"\nparameters = { m0 = -5 }\n' + BASE, "m0"),
    ('[fmu]\nseat_acceleration = "a_sit"\n' + BASE, "no variable 'a_sit'"),
    ('[fmu]\nseat_acceleration = "stop_impacts"\n' + BASE, "'stop_impacts' (seat_acceleration) is Integer, not Real"),
    ('[fmu]\nseat_acceleration = "a_floor"\n' + BASE, "causality 'input', not 'output'"),
    ('[fmu]\nseat_acceleration = "travel"\n' + BASE, "unit 'm', not of the dimension of m/s2"),
    ('[fmu]\npath = "missing.fmu"\n' + BASE, "file not found"),
    ('[fmu]\nparameter_file = "p.ssv"\n' + BASE, "file not found"),
    ("[regression]\nrtol = -1\n" + BASE, "must be positive"),
]


@pytest.mark.parametrize("text, expected", BAD, ids=[e for _, e in BAD])
def test_bad_plan_exit_2(tmp_path, capsys, text, expected):
    plan = write(tmp_path, text)
    assert verify_cli(plan, tmp_path / "out") == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1, err
    assert expected in err and str(plan) in err


def test_missing_plan_file(tmp_path, capsys):
    assert verify_cli(tmp_path / "nope.toml", tmp_path / "out") == 2
    assert "nope.toml" in capsys.readouterr().err


def test_command_line_entry(tmp_path):
    """python -m seatfmu.workflows.verify: exit status and one stderr line, no traceback."""
    plan = write(tmp_path, BASE + 'limits = { seat_value = "<= ?" }\n')
    proc = subprocess.run([sys.executable, "-m", "seatfmu.workflows.verify", str(plan), "--out", str(tmp_path / "o")],
                          capture_output=True, text=True)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr and len(proc.stderr.splitlines()) == 1


def test_the_module_entry_is_the_cli_command(tmp_path, monkeypatch):
    """python -m seatfmu.workflows.verify is a shim for `seatfmu verify`: the
    same help (test_command_line_entry: the same one-line refusal)."""
    import argparse
    import os

    from seatfmu.cli import build_parser

    monkeypatch.setenv("COLUMNS", "100")
    shim = subprocess.run([sys.executable, "-m", "seatfmu.workflows.verify", "--help"], capture_output=True, text=True,
                          env={**os.environ, "COLUMNS": "100"}, cwd=tmp_path)
    sub, = (a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    assert shim.returncode == 0 and shim.stdout == sub.choices["verify"].format_help() and "--baseline" in shim.stdout


def test_a_plans_grid_and_the_command_lines_follow_one_rule(tmp_path, capsys):
    """A plan's frequencies_hz and --frequencies go through one rule
    (seatfmu.lab.frequencies): the same grid, the same refusal in the same words."""
    from seatfmu.cli import main
    from seatfmu.lab.frequencies import parse_frequencies
    from seatfmu.workflows.plan import frequency_grid

    grid = frequency_grid({"start": 0.5, "stop": 8.0, "step": 0.1}, "f")
    assert grid == parse_frequencies("0.5:8:0.1") and len(grid) == 76  # (8 - 0.5) / 0.1 + 1, stop included
    assert (grid[0], grid[25], grid[-1]) == (0.5, 3.0, 8.0)
    assert frequency_grid([1, 2.6], "f") == parse_frequencies("1,2.6") == [1.0, 2.6]
    for value, text in (({"start": 0.5, "stop": 2000, "step": 1}, "0.5:2000:1"),
                        ({"start": 2, "stop": 1, "step": 0.1}, "2:1:0.1"), ([0.005], "0.005")):
        with pytest.raises(PlanError) as plan_error:
            frequency_grid(value, "f")
        reason = str(plan_error.value).removeprefix("f: ").partition(": ")[2] or str(plan_error.value)
        assert main(["sweep", "--frequencies", text, "--out", str(tmp_path / "o")]) == 2
        err = capsys.readouterr().err.strip()
        assert err.startswith("seatfmu: error: --frequencies") and err.endswith(reason), (err, reason)


# -- parameters: SSP file, [fmu] parameters, loads -------------------------------------

def test_parameter_layers(tmp_path):
    (tmp_path / "seat.ssv").write_text(
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        '<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" '
        'version="1.0" name="seat"><ssv:Parameters>'
        '<ssv:Parameter name="Kc"><ssv:Real value="60000"/></ssv:Parameter>'
        '<ssv:Parameter name="FCD"><ssv:Real value="25"/></ssv:Parameter>'
        '<ssv:Parameter name="driver"><ssv:Integer value="1"/></ssv:Parameter>'
        '</ssv:Parameters></ssv:ParameterSet>\n')
    plan = load_plan(write(tmp_path, '[fmu]\nparameter_file = "seat.ssv"\nparameters = { FCD = 30 }\n'
                                     '[[load]]\nname = "a"\nparameters = { m0 = 70 }\n' + BASE))
    info = verify.inspect_fmu(plan)
    p = verify.load_parameters(plan, info)["a"]
    defaults = presets.parameters()
    assert p["Kc"] == 60000.0 and p["FCD"] == 30.0 and p["m0"] == 70.0 and p["driver"] == 1
    assert p["Cc"] == defaults["Cc"]  # untouched: the FMU's start value


@pytest.mark.parametrize("edit, words", [
    (lambda t: t.replace("SSP1/SystemStructureParameterValues", "SSP1/Other"), "not an SSP 1.0 parameter file"),
    (lambda t: t.replace('<ssv:Real value="25"/>', '<ssv:Real value="25" unit="kN"/>'), "unit 'kN'"),
    (lambda t: t.replace('name="FCD"', 'name="Kc"'), "given twice"),
    (lambda t: t.replace('name="FCD"', 'name="FDC"'), "not a parameter of the FMU"),
])
def test_a_wrong_parameter_file_is_refused_not_ignored(tmp_path, edit, words):
    """The plan's [fmu] parameter_file goes through the strict .ssv reader:
    a file that would apply nothing, or not what it says, gives no verdict."""
    good = ('<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" '
            'version="1.0" name="seat"><ssv:Parameters>'
            '<ssv:Parameter name="Kc"><ssv:Real value="60000"/></ssv:Parameter>'
            '<ssv:Parameter name="FCD"><ssv:Real value="25"/></ssv:Parameter>'
            '</ssv:Parameters></ssv:ParameterSet>\n')
    (tmp_path / "seat.ssv").write_text(edit(good))
    plan = load_plan(write(tmp_path, '[fmu]\nparameter_file = "seat.ssv"\n' + BASE))
    with pytest.raises(PlanError, match=f"parameter_file: .*seat.ssv.*{words}"):
        verify.load_parameters(plan, verify.inspect_fmu(plan))


# -- baseline regression --------------------------------------------------------------

def test_baseline_drift(tmp_path):
    plan = """
[fmu]
parameters = { Kc = KC }
[regression]
rtol = 0.02
[[test]]
name = "isolation"
kind = "sweep"
amplitude_pp_m = 0.025
frequencies_hz = [1.2, 2.0, 2.6]
"""
    same = write(tmp_path, plan.replace("KC", "70000.0"), "a.toml")
    assert verify_cli(same, tmp_path / "base") == 0
    # the same model against itself: every metric and curve within rtol
    assert verify_cli(same, tmp_path / "again", baseline=str(tmp_path / "base")) == 0
    again = json.loads((tmp_path / "again" / "results.json").read_text())
    names = [c["metric"] for c in again["tests"][0]["checks"]]
    assert "baseline peak_seat" in names and "baseline transmissibility seat" in names
    # a softer cushion moves the seat's transmissibility: drift
    soft = write(tmp_path, plan.replace("KC", "35000.0"), "b.toml")
    assert verify_cli(soft, tmp_path / "soft", baseline=str(tmp_path / "base")) == 1
    res = json.loads((tmp_path / "soft" / "results.json").read_text())
    failed = {c["metric"] for c in res["tests"][0]["checks"] if not c["passed"]}
    assert "baseline transmissibility seat" in failed


# -- resume ----------------------------------------------------------------------------

def test_resume_continues_and_ends_with_the_same_results(tmp_path, monkeypatch):
    from seatfmu import results

    plan = write(tmp_path, small(5.0))
    out = tmp_path / "out"
    full = verify.run_plan(plan, out=out, workers=2)
    assert not results.verify(out) and (out / "parameters.ssv").is_file()
    assert not (out / ".resume-verify.jsonl").exists()  # the result is written: no checkpoint left
    # an interrupted run elsewhere: Ctrl-C once the first test has finished
    part = tmp_path / "part"
    put = results.Checkpoint.put

    def interrupted(self, key, value):
        put(self, key, value)
        raise KeyboardInterrupt

    monkeypatch.setattr(results.Checkpoint, "put", interrupted)
    with pytest.raises(KeyboardInterrupt):
        verify.run_plan(plan, out=part, workers=1)
    monkeypatch.setattr(results.Checkpoint, "put", put)
    assert not (part / "manifest.json").exists()  # no complete result claimed
    keep = json.loads((part / ".resume-verify.jsonl").read_text().splitlines()[1])["key"]
    # another plan cannot resume this run
    other = write(tmp_path, small(4.0), "other.toml")
    with pytest.raises(PlanError, match="another plan"):
        verify.run_plan(other, out=part, resume=True)

    ran = []
    real = verify.run_job
    monkeypatch.setattr(verify, "run_job", lambda test, load, *a: ran.append((test.name, load)) or real(test, load, *a))
    resumed = verify.run_plan(plan, out=part, workers=1, resume=True)
    assert resumed["resumed"] == [keep] and len(ran) == len(full["tests"]) - 1
    assert not results.verify(part) and not (part / ".resume-verify.jsonl").exists()
    # the same results; numbers to rounding (a BLAS dot product may sum in
    # another order in another process: a difference of one ulp was seen)
    after = json.loads((part / "results.json").read_text())
    before = json.loads(json.dumps(plain(full)))
    assert [(t["name"], t["load"]) for t in after["tests"]] == [(t["name"], t["load"]) for t in before["tests"]]
    for a, b in zip(after["tests"], before["tests"]):
        numbers = {k for k, v in b["metrics"].items() if isinstance(v, (int, float))}
        assert {k: a["metrics"][k] for k in numbers} == pytest.approx({k: b["metrics"][k] for k in numbers}, rel=1e-12)
        assert {k: v for k, v in a["metrics"].items() if k not in numbers} == \
            {k: v for k, v in b["metrics"].items() if k not in numbers}
        assert [(c["metric"], c["limit"], c["passed"]) for c in a["checks"]] == \
            [(c["metric"], c["limit"], c["passed"]) for c in b["checks"]]


# -- shipped plans ------------------------------------------------------------------------

def test_shipped_plans():
    plans = sorted(PLANS.glob("*.toml"))
    assert {p.name for p in plans} >= {"eec-78-764-class1.toml", "eec-78-764-class2.toml", "iso-7096-em.toml",
                                       "iso-5007-ag.toml"}
    for p in plans:
        text = p.read_text()
        if '"<= ?"' in text:
            with pytest.raises(PlanError, match="placeholder"):
                load_plan(p)
            filled = p.with_name("_filled.toml")
            try:
                filled.write_text(text.replace('"<= ?"', '"<= 1.0"'))
                plan = load_plan(filled)
            finally:
                filled.unlink()
        else:
            plan = load_plan(p)
        assert plan.tests and plan.loads


# -- pytest entry points -------------------------------------------------------------------

def test_assert_plan(tmp_path):
    ok = write(tmp_path, small(5.0))
    assert verify.assert_plan(ok, workers=1)["passed"]
    bad = write(tmp_path, small(0.01), "bad.toml")
    with pytest.raises(AssertionError, match="seat_value = .*limit <= 0.01"):
        verify.assert_plan(bad, workers=1)


def test_pytest_plugin_junit(tmp_path):
    import junitparser

    plan = write(tmp_path, small(0.01))  # seat_value fails for both loads
    xml = tmp_path / "report.xml"
    proc = subprocess.run([sys.executable, "-m", "pytest", "-p", "seatfmu.pytest_plugin", str(plan),
                           f"--junitxml={xml}", "-q", "--seatfmu-workers=2", "-p", "no:cacheprovider"],
                          capture_output=True, text=True, cwd=tmp_path)
    assert proc.returncode == 1, proc.stdout + proc.stderr
    suites = list(junitparser.JUnitXml.fromfile(str(xml)))
    cases = [c for s in suites for c in s]
    assert len(cases) == 3  # ride x 2 loads, isolation x 1 load
    failed = sorted(c.name for c in cases if c.result and isinstance(c.result[0], junitparser.Failure))
    assert failed == ["ride [56 kg]", "ride [80 kg]"]
