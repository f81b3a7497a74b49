"""Daily exposure (seatfmu.workflows.exposure): the formulas against a hand
calculation, the duty file's checks, and the command end to end."""

import json
import math

import pytest

from seatfmu.workflows import exposure as ex
from conftest import ROOT


def test_a8_and_vdv_against_a_hand_calculation():
    """A day of 4 h at a_w = 0.6 m/s2, 2 h at 0.3 m/s2 and 2 h idle:
    sum a^2 T = 0.36 * 4 + 0.09 * 2 + 0 * 2 = 1.44 + 0.18 = 1.62 (m/s2)^2 h,
    A(8) = sqrt(1.62 / 8) = sqrt(0.2025) = 0.45 m/s2 exactly."""
    assert ex.a8([0.6, 0.3, 0.0], [4, 2, 2]) == pytest.approx(0.45, rel=1e-12)
    # VDV of a record of 120 s with VDV 4 m/s1.75, over 4 h = 14400 s = 120 x 120 s:
    # the fourth-power integral is 120 times the record's: 4 * 120^(1/4) = 4 * 3.30975... = 13.2390
    assert ex.task_vdv(4.0, 120.0, 4.0) == pytest.approx(4.0 * 120 ** 0.25, rel=1e-12)
    assert ex.task_vdv(4.0, 120.0, 4.0) == pytest.approx(13.2390, rel=1e-5)
    # 2 h from a 60 s record of VDV 2: 120 records, 2 * 120^(1/4) = 6.61950
    # total: (13.2390^4 + 6.61950^4 + 0^4)^(1/4) = (30720 + 1920)^(1/4) = 32640^(1/4) = 13.4413
    #   (13.2390^4 = 4^4 * 120 = 30720, 6.61950^4 = 2^4 * 120 = 1920)
    total = ex.daily_vdv([ex.task_vdv(4.0, 120.0, 4.0), ex.task_vdv(2.0, 60.0, 2.0), 0.0])
    assert total == pytest.approx(32640 ** 0.25, rel=1e-12)
    assert total == pytest.approx(13.4413, rel=1e-5)
    # k multiplies: the x and y axes' 1.4
    assert ex.a8([0.6], [8], k=1.4) == pytest.approx(0.84, rel=1e-12)


def test_hours_to_reach_the_directives_values():
    """A(8) = 0.45 m/s2 from an 8 h day; lengthened by s every task, A(8) grows
    as sqrt(s): 0.5 is reached at s = (0.5/0.45)^2 = 1.234568, i.e. 9.8765 h;
    the limit 1.15 at s = (1.15/0.45)^2 = 6.5309, 52.2 h: more than a day, null."""
    j = ex.judge(0.45, 13.4413, 8.0)
    assert j["hours_to_a8_action"] == pytest.approx(9.87654, rel=1e-5)
    assert j["hours_to_a8_limit"] is None
    assert any(n.startswith("hours_to_a8_limit: null") and "52.2 h" in n for n in j["notes"])
    # VDV 13.4413 grows as s^(1/4): above the action value 9.1 already; 9.1 was reached at
    # 8 (9.1/13.4413)^4 = 8 * 0.21009 = 1.6807 h; the limit 21 at 8 (21/13.4413)^4 = 8 * 5.958 = 47.7 h: null
    assert j["hours_to_vdv_action"] == pytest.approx(8 * (9.1 / 13.4413) ** 4, rel=1e-9)
    assert j["hours_to_vdv_action"] == pytest.approx(1.6807, rel=1e-3)
    assert j["hours_to_vdv_limit"] is None
    assert j["a8_verdict"] == "below the exposure action value"
    assert j["vdv_verdict"] == "above the exposure action value"
    # no vibration at all: never reached, said so
    idle = ex.judge(0.0, 0.0, 8.0)
    assert all(idle[f"hours_to_{m}_{w}"] is None for m in ("a8", "vdv") for w in ("action", "limit"))
    assert all("no vibration" in n for n in idle["notes"])


def test_the_directives_numbers():
    """Directive 2002/44/EC, Article 3(2): action 0.5 m/s2 or 9.1 m/s^1.75,
    limit 1.15 m/s2 or 21 m/s^1.75 (docs/exposure.md quotes them)."""
    assert (ex.ACTION_A8, ex.LIMIT_A8, ex.ACTION_VDV, ex.LIMIT_VDV) == (0.5, 1.15, 9.1, 21.0)


def _duty(tmp_path, text):
    p = tmp_path / "duty.toml"
    p.write_text(text)
    return p


@pytest.mark.parametrize("text,expect", [
    ('[[task]]\nname = "a"\nspectrum = "class2"\n', "task 'a': missing key 'hours'"),
    ('[[task]]\nname = "a"\nhours = 2\n', "give one of 'spectrum' or 'floor_csv'"),
    ('[[task]]\nname = "a"\nhours = -1\nspectrum = "class2"\n', "task 'a'.hours: must be positive"),
    ('[[task]]\nname = "a"\nhours = 2\nspectrum = "nope"\n', "task 'a'.spectrum: 'nope' is not one of"),
    ('[[task]]\nname = "a"\nhours = 2\nidle = true\nspectrum = "class2"\n', "an idle task has no vibration"),
    ('[[task]]\nname = "a"\nhours = 2\nspectrm = "class2"\n', "task 'a': unknown key 'spectrm'"),
    ('[[task]]\nname = "a"\nhours = 20\nidle = true\n[[task]]\nname = "b"\nhours = 5\nidle = true\n',
     "25 h, more than a day"),
    ('[seat]\npreset = "nope"\n[[task]]\nname = "a"\nhours = 2\nidle = true\n', "[seat]: unknown seat 'nope'"),
    ('[seat]\nset = { m0 = -5 }\n[[task]]\nname = "a"\nhours = 2\nidle = true\n', "[seat]: m0 = -5"),
    ('title = "x"\n', "[[task]]: a duty cycle needs at least one task"),
    ('[[task]]\nname = "a"\nhours = 2\nfloor_csv = "missing.csv"\n', "task 'a'.floor_csv: file not found"),
])
def test_duty_file_errors_are_one_line_naming_the_key(tmp_path, text, expect):
    with pytest.raises(ex.DutyError) as err:
        ex.load_duty(_duty(tmp_path, text))
    msg = str(err.value)
    assert "\n" not in msg and str(tmp_path) in msg and expect in msg, msg


def test_command_end_to_end(tmp_path, capsys):
    """A short day through `seatfmu exposure`: the day's A(8) and VDV are the
    hand formulas over the tasks' rows that exposure.json reports, every file
    is written, an idle task adds hours but no exposure."""
    from seatfmu.cli import main

    duty = _duty(tmp_path, '''title = "short day"
[seat]
preset = "isri"
[[task]]
name = "field"
hours = 3
spectrum = "class2"
duration_s = 20
seed = 3
[[task]]
name = "idle"
hours = 1
idle = true
''')
    assert main(["exposure", str(duty), "--out", str(tmp_path / "out")]) == 0
    printed = capsys.readouterr().out
    assert "A(8) =" in printed and "vertical axis only" in printed
    data = json.loads((tmp_path / "out" / "exposure.json").read_text())
    field, idle = data["tasks"]
    assert idle["seat_rms_wk"] == 0.0 and idle["vdv_task"] == 0.0
    assert data["total_hours"] == 4.0
    assert data["a8"] == pytest.approx(math.sqrt(field["seat_rms_wk"] ** 2 * 3 / 8), rel=1e-12)
    assert data["vdv"] == pytest.approx(field["vdv_record"] * (3 * 3600 / field["record_s"]) ** 0.25, rel=1e-12)
    assert 0.3 < field["seat_rms_wk"] < 3.0  # a class II floor through a suspension seat
    assert data["notes"][0].startswith("vertical axis only")
    for name in ex.EXPOSURE_FILES + ("manifest.json",):
        assert (tmp_path / "out" / name).is_file(), name
    header = (tmp_path / "out" / "exposure_tasks.csv").read_text().splitlines()[0]
    assert header == ",".join(ex.TASK_COLUMNS)


def test_command_bad_duty_is_one_line(tmp_path, capsys):
    from seatfmu.cli import main

    duty = _duty(tmp_path, '[[task]]\nname = "a"\nhours = 2\n')
    assert main(["exposure", str(duty), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("seatfmu: error: ") and "\n" not in err and "task 'a'" in err


PLAN = '''title = "exposure plan"
[fmu]
parameters = {{ driver = "rigid" }}
[[load]]
name = "rigid 70 kg"
parameters = {{ m0 = 70.0 }}
[[test]]
name = "day"
kind = "exposure"
limits = {{ a8 = "{a8}", hours_to_vdv_limit = ">= 8" }}
tasks = [
  {{ name = "field", hours = 3, spectrum = "class2", duration_s = 20, seed = 3 }},
  {{ name = "idle", hours = 1, idle = true }},
]
'''


def test_plan_exposure_kind_is_the_commands_day(tmp_path):
    """kind = "exposure" in a plan: the same day as `seatfmu exposure` on the
    same seat (the plan drives the FMU through verify's stepping protocol, the
    command through seatfmu.random_test: two roads, one answer within 1 %),
    limits judged, hours never reached within a day pass a '>=' limit."""
    from seatfmu.workflows.plan import load_plan
    from seatfmu.workflows.verify import run_plan

    path = tmp_path / "plan.toml"
    path.write_text(PLAN.format(a8="<= 0.01"))
    summary = run_plan(load_plan(path), workers=1, out=tmp_path / "out")
    (r,) = summary["tests"]
    checks = {c["metric"]: c for c in r["checks"]}
    assert not checks["a8"]["passed"] and checks["hours_to_vdv_limit"]["passed"]
    duty = ex.Duty(path=path, title="d", tasks=load_plan(path).tests[0].settings["tasks"])
    direct = ex.run_duty(duty, ex.seat_parameters({"set": {"m0": 70.0}}))
    assert r["metrics"]["a8"] == pytest.approx(direct["a8"], rel=0.01)
    assert r["metrics"]["vdv"] == pytest.approx(direct["vdv"], rel=0.01)
    saved = json.loads((tmp_path / "out" / "results.json").read_text())["tests"][0]["metrics"]
    assert saved["hours_to_vdv_limit"] is None  # never reached: null, as every unlimited value
    assert "exposure" in (tmp_path / "out" / "report.html").read_text()


def test_plan_exposure_errors_name_the_test(tmp_path):
    from seatfmu.workflows.plan import PlanError, load_plan

    path = tmp_path / "plan.toml"
    path.write_text(PLAN.format(a8="<= 0.5").replace('hours = 3, ', ''))
    with pytest.raises(PlanError) as err:
        load_plan(path)
    assert "test 'day': task 'field': missing key 'hours'" in str(err.value)
    path.write_text(PLAN.format(a8="<= 0.5").replace('a8 = ', 'a9 = '))
    with pytest.raises(PlanError, match="unknown metric 'a9' for a exposure test"):
        load_plan(path)


def test_a_record_the_random_test_refuses_is_one_line(tmp_path, capsys):
    """A measured task record at 200 samples/s (below the 250 the Wk weighting
    needs): refused before any run, exit 2 with one line naming the task."""
    from pathlib import Path

    from seatfmu.cli import main

    record = ROOT / "examples" / "data" / "time_record_example.csv"
    duty = _duty(tmp_path, f'[[task]]\nname = "measured"\nhours = 2\nfloor_csv = "{record}"\n')
    assert main(["exposure", str(duty), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("seatfmu: error: ") and "\n" not in err and "task 'measured'" in err, err
    assert "200 Hz" in err


def test_the_shipped_tractor_day():
    """examples/duty_cycle_tractor.toml is the issue's day: 4 h class II, 2 h
    class I, 2 h idle, on the ISRI seat with the 98 kg person as four_dof."""
    from pathlib import Path

    duty = ex.load_duty(ROOT / "examples" / "duty_cycle_tractor.toml")
    assert [(t.name, t.hours, t.spectrum, t.idle) for t in duty.tasks] == [
        ("field work", 4.0, "class2", False), ("road", 2.0, "class1", False), ("idle", 2.0, None, True)]
    params = ex.seat_parameters(duty.seat)
    assert params["driver"] == 4 and params["body_count"] == 3
