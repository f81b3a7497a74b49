"""verify against hostile baselines, names and interruptions (issue 24,
classes 8 and 9): a --baseline that cannot be compared is refused before
any test runs; a test name that is mathtext or holds a control character
gives a well-formed report.html and junit.xml, or one clear line; an
interrupted command mentions --resume only where it takes it."""

import json
from xml.etree import ElementTree as ET

import pytest

from seatfmu.cli import main
from seatfmu.workflows import verify

PLAN = """
title = "one point"
[[test]]
name = "NAME"
kind = "sweep"
amplitude_pp_m = 0.025
frequencies_hz = [2.0]
"""


def _plan(tmp_path, name="isolation"):
    plan = tmp_path / "plan.toml"
    plan.write_text(PLAN.replace("NAME", name))
    return plan


GOOD_TEST = {"name": "isolation", "load": "as is", "metrics": {"peak_seat": 1.2},
             "curves": {"transmissibility": {"frequency_hz": [2.0], "seat": [1.1]}}}


@pytest.mark.parametrize("baseline, words", [
    ([], "no list of tests"),
    ({"tests": "all of them"}, "no list of tests"),
    ({"tests": [{"name": "isolation", "load": "as is"}]}, "tests[0] is not a verify test result"),
    ({"tests": [{**GOOD_TEST, "curves": {"transmissibility": {"frequency_hz": [2.0], "seat": ["high"]}}}]},
     "curve 'transmissibility'"),
    ({"tests": [{**GOOD_TEST, "curves": {"transmissibility": {"frequency_hz": [2.0, 3.0], "seat": [1.0]}}}]},
     "one length"),
    ({"tests": [{**GOOD_TEST, "name": "ride"}]}, "none of this plan's tests"),
], ids=["list", "tests not a list", "no metrics", "text curve", "ragged curve", "another plan"])
def test_a_baseline_that_cannot_be_compared_is_refused_before_running(tmp_path, capsys, monkeypatch, baseline,
                                                                      words):
    base = tmp_path / "base"
    base.mkdir()
    (base / "results.json").write_text(json.dumps(baseline))
    ran = []
    monkeypatch.setattr(verify, "run_job", lambda *a: ran.append(a))
    code = main(["verify", str(_plan(tmp_path)), "--out", str(tmp_path / "o"), "--workers", "1",
                 "--baseline", str(base)])
    err = capsys.readouterr().err.strip().split("\n")
    assert code == 2 and len(err) == 1 and "--baseline" in err[0] and words in err[0], err
    assert ran == [] and not (tmp_path / "o" / "manifest.json").exists()


def test_a_baseline_of_the_same_plan_is_taken(tmp_path):
    plan = _plan(tmp_path)
    verify.run_plan(plan, out=tmp_path / "base", workers=1)
    again = verify.run_plan(plan, out=tmp_path / "again", workers=1, baseline=tmp_path / "base")
    assert any(c["metric"].startswith("baseline ") for c in again["tests"][0]["checks"]) and again["passed"]


MATHTEXT = r"""
title = 'mathtext $\frac{1}{$'
[[load]]
name = 'load $\frac{1}{$'
[[test]]
name = 'isolation $\frac{1}{$'
kind = "sweep"
amplitude_pp_m = 0.025
frequencies_hz = [2.0, 3.0]
[[test]]
name = 'ride $\frac{1}{$'
kind = "random"
spectrum = "class2"
duration_s = 10
fs_hz = 500
"""


def test_a_mathtext_name_makes_the_report_and_a_well_formed_junit(tmp_path):
    """A ``$`` starts matplotlib's mathtext: a plan's names are drawn literally (the
    plots' titles and legends hold them), not parsed (``$\\frac{1}{$`` is a parse error)."""
    plan = tmp_path / "plan.toml"
    plan.write_text(MATHTEXT)
    assert main(["verify", str(plan), "--out", str(tmp_path / "o"), "--workers", "1"]) == 0
    suites = ET.parse(tmp_path / "o" / "junit.xml").getroot()
    assert [s.get("name") for s in suites] == [r"isolation $\frac{1}{$", r"ride $\frac{1}{$"]
    html = (tmp_path / "o" / "report.html").read_text()
    assert r"ride $\frac{1}{$" in html and html.count("<img") >= 3


def test_a_control_character_in_a_name_is_one_line(tmp_path, capsys):
    assert main(["verify", str(_plan(tmp_path, "iso\\u0001lation")), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().split("\n")
    assert len(err) == 1 and "control character" in err[0] and "name" in err[0], err


def test_junit_is_well_formed_whatever_the_names(tmp_path):
    """From the Python API a summary's names are the caller's: what XML 1.0 cannot hold is replaced."""
    summary = {"plan": {"title": "t\x1b[31m"}, "tests": [{"name": "a\x01b", "load": "l\x00", "time_s": 1.0,
                                                         "checks": [{"metric": "m\x07", "limit": "<= 1",
                                                                     "value": 2.0, "passed": False,
                                                                     "margin": -1.0}]}]}
    verify.write_junit(summary, tmp_path / "j.xml")
    suites = ET.parse(tmp_path / "j.xml").getroot()
    assert suites[0].get("name") == "a\ufffdb" and suites[0][0].find("failure") is not None


@pytest.mark.parametrize("command, argv, resumable", [
    ("random", ["random", "--spectrum", "class2", "--duration", "10"], False),
    ("crosscheck", ["crosscheck", "--frequencies", "1,2"], False),
    ("sweep", ["sweep", "--frequencies", "2", "--amplitudes-pp", "0.025"], True),
])
def test_an_interruption_mentions_resume_only_where_the_command_takes_it(tmp_path, capsys, monkeypatch,
                                                                         command, argv, resumable):
    import importlib

    module = importlib.import_module(f"seatfmu.cli.{command}")

    def interrupted(args):
        raise KeyboardInterrupt

    monkeypatch.setattr(module, "run", interrupted)
    assert main([*argv, "--out", str(tmp_path / "o")]) == 130
    err = capsys.readouterr().err.strip().split("\n")
    assert len(err) == 1 and err[0].startswith("seatfmu: error: interrupted"), err
    assert ("--resume" in err[0]) == resumable, err


RESUMED = """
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
duration_s = 10
fs_hz = 500
seed = 2
[[test]]
name = "isolation"
kind = "sweep"
amplitude_pp_m = 0.025
frequencies_hz = [2.6]
"""


def _without_run_facts(out):
    """A verify result's files with its documented run facts taken out: each test's
    time_s and the resumed list (results.json), the time attributes (junit.xml)."""
    res = json.loads((out / "results.json").read_text())
    res.pop("resumed")
    for t in res["tests"]:
        t.pop("time_s")
    junit = ET.parse(out / "junit.xml").getroot()
    for element in junit.iter():
        element.attrib.pop("time", None)
    return res, ET.tostring(junit), (out / "report.html").read_bytes(), (out / "parameters.ssv").read_bytes()


def test_a_resumed_result_is_the_uninterrupted_one_but_for_its_run_facts(tmp_path, monkeypatch):
    from seatfmu import results

    plan = tmp_path / "plan.toml"
    plan.write_text(RESUMED)
    verify.run_plan(plan, out=tmp_path / "whole", workers=1)
    put = results.Checkpoint.put

    def interrupted(self, key, value):
        put(self, key, value)
        raise KeyboardInterrupt

    monkeypatch.setattr(results.Checkpoint, "put", interrupted)
    with pytest.raises(KeyboardInterrupt):
        verify.run_plan(plan, out=tmp_path / "part", workers=1)
    monkeypatch.setattr(results.Checkpoint, "put", put)
    resumed = verify.run_plan(plan, out=tmp_path / "part", workers=1, resume=True)
    assert resumed["resumed"] == ["0-0"]
    assert _without_run_facts(tmp_path / "part") == _without_run_facts(tmp_path / "whole")
