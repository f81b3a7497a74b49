"""seatfmu verify on an FMU of another exporter (pythonfmu), with other
variable names, its input in g, no input derivatives, no stop counter:
the harness's transmissibility and SEAT value against the analytic ones of
the linear model it contains. And the unit rules on a model description.
"""

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description
from scipy import signal

from seatfmu.lab import iso2631
from seatfmu.lab.random_test import floor_input
from seatfmu.workflows import verify
from seatfmu.workflows.plan import PlanError, load_plan

DATA = Path(__file__).resolve().parent / "data" / "verify"
G = 9.80665


@pytest.fixture(scope="module")
def linear_fmu(tmp_path_factory):
    pytest.importorskip("pythonfmu", reason="needs pythonfmu (pip install pythonfmu)")
    out = tmp_path_factory.mktemp("linear_fmu")
    exe = Path(sys.executable).with_name("pythonfmu")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "pythonfmu"]
    subprocess.run([*cmd, "build", "-f", str(DATA / "LinearSeat.py"), "-d", str(out)], check=True,
                   capture_output=True)
    return out / "LinearSeat.fmu"


def transmissibility(f, m, k, c):
    """|absolute seat acceleration / floor acceleration| of the mass on k, c."""
    s = 2j * np.pi * np.asarray(f, dtype=float)
    return np.abs((k + c * s) / (m * s * s + c * s + k))


def verify_cli(plan, out, fmu=None, workers=2, baseline=None):
    """``seatfmu verify PLAN --out OUT ...``: its exit status."""
    from seatfmu.cli import main

    argv = ["verify", str(plan), "--out", str(out), "--workers", str(workers)]
    argv += ["--fmu", str(fmu)] if fmu is not None else []
    argv += ["--baseline", str(baseline)] if baseline is not None else []
    return main(argv)


def test_harness_equals_analytic(linear_fmu, tmp_path):
    res = verify.run_plan(DATA / "linear_seat.toml", fmu=linear_fmu, out=tmp_path, workers=2)
    m, k, c = 60.0, 6000.0, 300.0  # the plan's load and [fmu] parameters on the FMU's stiffness
    assert res["parameters"]["60 kg"] == {"mass": m, "stiffness": k, "damping": c}
    assert any("declares no unit; the plan's scale 9.80665" in n for n in res["fmu"]["notes"])
    by_name = {t["name"]: t for t in res["tests"]}

    grid = np.round(np.arange(1.2, 2.0 + 1e-9, 0.1), 10)
    res_m = by_name["resonance"]["metrics"]
    analytic = transmissibility(grid, m, k, c)
    assert res_m["peak_seat"] == pytest.approx(analytic.max(), rel=0.01)
    assert res_m["peak_seat_frequency_hz"] == pytest.approx(grid[np.argmax(analytic)])
    curve = by_name["isolation"]["curves"]["transmissibility"]
    np.testing.assert_allclose(curve["seat"], transmissibility(curve["frequency_hz"], m, k, c), rtol=0.01)
    assert by_name["isolation"]["metrics"]["seat at 2.6 Hz"] == pytest.approx(transmissibility(2.6, m, k, c), rel=0.01)
    # no suspension output: from the stroke, the mass's own travel (z - z0), through
    # 1 - w^2 X / A with the held input's staircase (measured 2.6e-5 from the seat's)
    assert res_m["peak_suspension"] == pytest.approx(res_m["peak_seat"], rel=1e-4)
    assert "stop_impacts" not in by_name["random EM3"]["metrics"]

    # random: the analytic steady-state response to the same record (one period
    # of a sum of sines, through T(j w) and the hold of each input sample over
    # its step), weighted and assessed over the same samples as the harness
    plan = load_plan(DATA / "linear_seat.toml")
    s = plan.tests[2].settings
    fs = s["fs_hz"]
    t, a, _, _ = floor_input(s["spectrum"], s["duration_s"], fs, s["seed"])
    n = int(round(s["duration_s"] * fs))
    f = np.fft.rfftfreq(n, 1 / fs)
    hold = np.sinc(f / fs) * np.exp(-1j * np.pi * f / fs)
    spec = np.fft.rfft(a[:n]) * hold * (k + c * 2j * np.pi * f) / (m * (2j * np.pi * f) ** 2 + c * 2j * np.pi * f + k)
    seat = np.roll(np.fft.irfft(spec, n), -1)  # seat[i] at t[i + 1], as the harness reads it after step i
    floor = a[1:n + 1]
    k0 = int(np.searchsorted(t, t[0] + min(5.0, 0.1 * (t[-1] - t[0]))))
    sos = iso2631.weighting_sos(fs)
    fw = signal.sosfilt(sos, floor)[k0 - 1:]
    sw = signal.sosfilt(sos, seat)[k0 - 1:]
    analytic_seat_wk = math.sqrt(np.mean(sw ** 2))
    analytic_value = analytic_seat_wk / math.sqrt(np.mean(fw ** 2))
    got = by_name["random EM3"]["metrics"]
    print({"seat_value": (got["seat_value"], analytic_value), "seat_rms_wk": (got["seat_rms_wk"], analytic_seat_wk)})
    assert got["seat_value"] == pytest.approx(analytic_value, rel=0.01)
    assert got["seat_rms_wk"] == pytest.approx(analytic_seat_wk, rel=0.01)


PLAN = """
[fmu]
MAPPING
[[test]]
name = "t"
kind = "sweep"
amplitude_pp_m = 0.02
frequencies_hz = [1.5]
LIMITS
"""

REFUSED = [
    ("", "", "no variable 'a_floor'"),
    ('floor_acceleration = "floor_acc_g"\nseat_acceleration = "mode"', "", "'mode' (seat_acceleration) is Integer"),
    ('floor_acceleration = "floor_acc_g"\nseat_acceleration = "body_acc"\ntravel = "stroke_m"', "",
     "no variable 'stroke_m'"),
    ('floor_acceleration = "floor_acc_g"\nseat_acceleration = "body_acc"', 'limits = { peak_suspension = "<= 2" }',
     "'peak_suspension' is not available from this FMU"),
    ('floor_acceleration = "floor_acc_g"\nseat_acceleration = "body_acc"\nparameters = { m0 = 50 }', "",
     "'m0' is not a parameter of the FMU LinearSeat.fmu"),
]


@pytest.mark.parametrize("mapping, limits, expected", REFUSED, ids=[e for *_, e in REFUSED])
def test_foreign_fmu_refused(linear_fmu, tmp_path, capsys, mapping, limits, expected):
    plan = tmp_path / "plan.toml"
    plan.write_text(PLAN.replace("MAPPING", mapping).replace("LIMITS", limits))
    assert verify_cli(plan, tmp_path / "out", linear_fmu, workers=1) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and expected in err, err


# -- units by their definitions -----------------------------------------------------------

@pytest.fixture(scope="module")
def units():
    md = read_model_description(str(DATA / "units_modelDescription.xml"))
    return md, {v.name: v for v in md.modelVariables}


@pytest.mark.parametrize("name, role, scale, expected", [
    ("acc_si", "seat_acceleration", None, 1.0),
    ("acc_g", "seat_acceleration", 9.80665, 9.80665),
    ("acc_g", "seat_acceleration", 9.81, 9.81),  # g as users write it: within 1e-3 of the definition
    ("acc_undefined", "seat_acceleration", 0.3048, 0.3048),  # a unit without a definition: the plan's scale
    ("acc_plain", "seat_acceleration", None, 1.0),  # no unit: taken as m/s2
    ("travel_mm", "travel", 0.001, 0.001),
])
def test_units_accepted(units, name, role, scale, expected):
    md, v = units
    got, note = verify.check_unit(md, v[name], role, scale, "here")
    assert got == expected
    assert (note is None) == (name == "acc_si")


@pytest.mark.parametrize("name, role, scale, expected", [
    ("acc_g", "seat_acceleration", None, "give [fmu.scale] seat_acceleration = 9.80665"),
    ("acc_g", "seat_acceleration", 2.0, "contradicts the unit definition"),
    ("force", "seat_acceleration", 1.0, "not of the dimension of m/s2"),
    ("acc_si", "travel", None, "not of the dimension of m"),
    ("acc_undefined", "seat_acceleration", None, "give a scale factor"),
    ("travel_mm", "travel", None, "give [fmu.scale] travel = 0.001"),
])
def test_units_refused(units, name, role, scale, expected):
    md, v = units
    with pytest.raises(PlanError, match=expected.replace("[", r"\[").replace("]", r"\]")):
        verify.check_unit(md, v[name], role, scale, "here")
