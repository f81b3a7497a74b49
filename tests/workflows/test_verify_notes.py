"""Notes a verdict carries (seatfmu.workflows.notes): stop impacts, friction
lock for most of the record, an input outside its tolerance band, a record
too short for its spectrum; in the verdict table, results.json, junit.xml
(system-out) and report.html. And junit.xml's time on every testcase."""

import json

import pytest

from seatfmu.workflows.notes import CYCLES_AT_LOWEST, random_notes
from conftest import ROOT

PLAN = '''title = "notes"
[fmu]
parameters = { driver = "rigid" }
[[test]]
name = "rough"
kind = "random"
spectrum = "class2"
phi_max = 40.0
duration_s = 8
seed = 1
input_tolerance = 0.002
limits = { seat_rms_wk = "<= 100" }
[[test]]
name = "smooth"
kind = "random"
spectrum = "class2"
phi_max = 0.0005
duration_s = 60
seed = 1
limits = { seat_rms_wk = "<= 100" }
'''


def test_random_notes_thresholds():
    """Each note where its condition holds and not where it does not."""
    params = {"beta": 0.0375}
    clean = {"stop_impacts": 0, "max_abs_travel_m": 0.02, "friction_locked_fraction": 0.4,
             "input_psd_deviation": 0.05, "duration_s": 120.0}
    assert random_notes(clean, params, 0.1, 2.0) == []
    assert random_notes({**clean, "stop_impacts": 3, "max_abs_travel_m": 0.039}, params) == [
        "3 end-stop impacts; travel reached 39.0 mm against the +-37.5 mm stops"]
    assert "locked the suspension for 60 %" in random_notes({**clean, "friction_locked_fraction": 0.6}, params)[0]
    assert "beyond the plan's +-3 %" in random_notes(clean, params, 0.03)[0]
    assert "none set" in random_notes({**clean, "input_psd_deviation": 0.2}, params)[0]
    short = random_notes({**clean, "duration_s": 9.0}, params, None, 2.0)
    assert short and f"{CYCLES_AT_LOWEST / 2.0:.3g} s" in short[0]


def test_notes_in_every_output(tmp_path, capsys):
    import junitparser

    from seatfmu.workflows import verify

    plan = tmp_path / "plan.toml"
    plan.write_text(PLAN)
    assert verify_cli(plan, tmp_path / "out") == 1  # only the input check fails; the notes say what no limit asks
    table = capsys.readouterr().out
    results = json.loads((tmp_path / "out" / "results.json").read_text())
    rough, smooth = results["tests"]
    assert [c["metric"] for c in rough["checks"] if not c["passed"]] == ["input_psd_deviation"]
    assert any("end-stop impacts" in n for n in rough["notes"]), rough["notes"]
    assert any("input outside its tolerance band" in n for n in rough["notes"])
    assert any("is shorter than" in n for n in rough["notes"])  # 8 s of a spectrum from about 1.8 Hz
    assert not any("friction locked" in n for n in rough["notes"])
    assert any("friction locked the suspension" in n for n in smooth["notes"]), smooth["notes"]
    assert not any("end-stop" in n or "shorter than" in n for n in smooth["notes"])
    for r in (rough, smooth):
        for n in r["notes"]:
            assert f"note: {r['name']} [{r['load']}]: {n}" in table
    page = (tmp_path / "out" / "report.html").read_text()
    for n in rough["notes"] + smooth["notes"]:
        assert n.replace("'", "&#x27;") in page
    xml = junitparser.JUnitXml.fromfile(str(tmp_path / "out" / "junit.xml"))
    cases = {s.name: list(s) for s in xml}
    assert all(float(c.time) > 0 for cs in cases.values() for c in cs)
    assert all(s.time is not None for s in xml)
    assert all(n in cases["rough"][0].system_out for n in rough["notes"])


def verify_cli(plan, out) -> int:
    """``seatfmu verify PLAN --out OUT --workers 1``: its exit status."""
    from seatfmu.cli import main

    return main(["verify", str(plan), "--out", str(out), "--workers", "1"])


@pytest.mark.parametrize("plan", ["eec-78-764-class2.toml"])
def test_the_issues_hidden_pass_now_speaks(plan, tmp_path):
    """The EEC class II plan's 98 kg load passes with end-stop impacts: the
    note says so (issue 29)."""
    from pathlib import Path

    from seatfmu.workflows.verify import run_plan

    root = ROOT
    summary = run_plan(root / "plans" / plan, workers=2)
    heavy = next(r for r in summary["tests"] if r["load"] == "driver 98 kg")
    assert heavy["passed"] and heavy["metrics"]["stop_impacts"] > 0
    assert any("end-stop impact" in n for n in heavy["notes"])
