"""The examples users copy from still run (each in well under 10 s)."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT

EXAMPLES = ROOT / "examples"


@pytest.mark.parametrize("script,expect", [
    ("isri_lab_sweep.py", "break-away at 2.5 cm p-p"),
    ("driver_models.py", "two_dof"),
    ("class2_random.py", "FDP limit"),
    ("cosim_libcosim.py", "seat acceleration peak"),
    ("closed_loop.py", "actuator, force skyhook"),
])
def test_example_runs(script, expect, tmp_path):
    proc = subprocess.run([sys.executable, str(EXAMPLES / script), str(tmp_path / "out")], capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert expect in proc.stdout


def test_isri_lab_points_are_the_thesis_tables_form():
    """The ISRI laboratory data file reads as sweep points: per amplitude, the
    peak and the 2.6 Hz value of the seat and of the suspension."""
    sys.path.insert(0, str(EXAMPLES))
    try:
        import isri_lab_sweep
    finally:
        sys.path.remove(str(EXAMPLES))
    assert list(isri_lab_sweep.MEASURED) == [0.0125, 0.025, 0.0375]
    for values in isri_lab_sweep.MEASURED.values():
        assert tuple(values) == isri_lab_sweep.KEYS


def test_time_record_example_is_what_its_script_makes(tmp_path):
    """examples/data/time_record_example.csv is reproduced by the script that
    documents it (to its written precision), and reads as a time record."""
    from seatfmu.lab import measurements

    made = tmp_path / "record.csv"
    proc = subprocess.run([sys.executable, str(EXAMPLES / "data" / "make_time_record.py"), str(made)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    ours, shipped = measurements.load(made), measurements.load(EXAMPLES / "data" / "time_record_example.csv")
    assert shipped.fs == 200.0 and shipped.travel_m is not None
    for name in ("time_s", "a_floor", "a_seat", "travel_m"):
        a, b = getattr(ours, name), getattr(shipped, name)
        assert np.allclose(a, b, rtol=1e-5, atol=1e-5 * np.abs(b).max()), name


def test_fit_isri_lab_short_form(tmp_path, capsys):
    """The ISRI fit-and-predict example, with a short fit (no multistart, 3
    FMU iterations): it fits, predicts and writes its tables and fit results."""
    from seatfmu.workflows.fit import FitSettings

    sys.path.insert(0, str(EXAMPLES))
    try:
        import fit_isri_lab
    finally:
        sys.path.remove(str(EXAMPLES))
    fit_isri_lab.main(tmp_path, 1, FitSettings(starts=0, max_evaluations=3, curve_points=6))
    printed = capsys.readouterr().out
    assert printed.count("predicted (4)") == 2
    rows = (tmp_path / "prediction.csv").read_text().strip().splitlines()
    assert len(rows) == 1 + 2 * 12  # every point in both splits
    for split in tmp_path.iterdir():
        if split.is_dir():
            assert (split / "fitted.ssv").exists() and (split / "fit.json").exists()


def test_semi_active_table_short_records(tmp_path, capsys):
    """The table of what the semi-active and active seats buy, on 6 s records
    (the script's default is 120 s; too short to judge the dampers by, which
    the README's table does): every row, the passive reference first in each
    group, the power of the actuator alone, the delay passed to the controller."""
    sys.path.insert(0, str(EXAMPLES))
    try:
        import semi_active_table
    finally:
        sys.path.remove(str(EXAMPLES))
    semi_active_table.main(tmp_path, "6")
    text = (tmp_path / "semi_active_table.md").read_text()
    rows = text.strip().splitlines()[2:]
    assert len(rows) == 2 * 2 * 7 and text in capsys.readouterr().out
    table = [dict(zip([k for k, _, _ in semi_active_table.COLUMNS], (c.strip() for c in r.strip("|").split("|"))))
             for r in rows]
    for row in table:
        assert (row["actuator_mean_power_w"] != "") == row["damper"].startswith("actuator")
        if row["actuator_mean_power_w"]:
            assert float(row["actuator_mean_power_w"]) > 0
    groups = [table[i:i + 7] for i in range(0, len(table), 7)]
    for group in groups:
        assert group[0]["damper"] == "passive"
        assert group[1]["delay_ms"] == "0" and group[2]["delay_ms"] == "40" and group[1]["seat_value"] != group[2]["seat_value"]
