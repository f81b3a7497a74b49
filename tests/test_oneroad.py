"""One road for every seat FMU: the pythonfmu linear seat of another exporter,
through one mapping file, in ``seatfmu sweep`` and ``seatfmu random``
(against its analytic transmissibility); ``seatfmu random`` and a plan's
random test give the same metrics to the bit, on our FMU and on that one;
another exporter's FMU runs in a worker process, so its crash is a one-line
error here, not the end of this process.
"""

import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from seatfmu.cli import main
from seatfmu.fmu import SeatFMU, map_fmu, own_mapping, read_mapping
from seatfmu.workflows import verify

DATA = Path(__file__).resolve().parent / "data" / "verify"
MAPPING = DATA / "linear_seat_mapping.toml"
M, K, C = 60.0, 6000.0, 300.0  # the FMU's mass and stiffness, the mapping's damping


def _build(script: Path, out: Path) -> Path:
    exe = Path(sys.executable).with_name("pythonfmu")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "pythonfmu"]
    subprocess.run([*cmd, "build", "-f", str(script), "-d", str(out)], check=True, capture_output=True)
    return out / f"{script.stem}.fmu"


@pytest.fixture(scope="module")
def linear_fmu(tmp_path_factory):
    pytest.importorskip("pythonfmu", reason="needs pythonfmu (pip install pythonfmu)")
    return _build(DATA / "LinearSeat.py", tmp_path_factory.mktemp("linear_fmu"))


def transmissibility(f, m=M, k=K, c=C):
    s = 2j * np.pi * np.asarray(f, dtype=float)
    return np.abs((k + c * s) / (m * s * s + c * s + k))


def test_mapping_states_what_the_fmu_provides(linear_fmu):
    ours = own_mapping()
    assert ours.native and ours.provides == {"a_seat", "a_suspension", "travel", "travel_velocity", "stop_impacts"}
    theirs = map_fmu(read_mapping(MAPPING), linear_fmu)
    assert not theirs.native and theirs.provides == {"a_seat", "travel"}
    assert theirs.scale["floor_acceleration"] == 9.80665 and not theirs.input_derivatives
    # the lab's names and SI units on the FMU's own variables: a constant 1 g floor
    # input settles the mass at its static deflection m g / k below the floor
    with SeatFMU(mapping=theirs) as fmu:
        fmu.start({"damping": C}, 9.80665)
        t = np.linspace(0.0, 5.0, 501)
        out = fmu.advance(t, np.full(501, 9.80665))
        assert out["travel"][-1] == pytest.approx(-M * 9.80665 / K, rel=1e-3)
        assert not out["a_suspension"].any() and fmu.get(["stop_impacts"]) == {"stop_impacts": 0}


def test_sweep_of_another_fmu(linear_fmu, tmp_path):
    out = tmp_path / "sweep"
    assert main(["sweep", "--fmu", str(linear_fmu), "--mapping", str(MAPPING), "--amplitudes-pp", "0.02",
                 "--frequencies", "1.0,1.5,2.0", "--vehicle-frequency", "2.6", "--workers", "1",
                 "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    s = summary["amplitudes"]["0.02"]
    assert s["seat_at_vehicle_frequency"] == pytest.approx(transmissibility(2.6), rel=0.01)
    assert s["peak_seat"] == pytest.approx(transmissibility([1.0, 1.5, 2.0]).max(), rel=0.01)
    # no suspension acceleration output: from the stroke, the mass's own travel (z - z0)
    assert s["peak_suspension"] == pytest.approx(transmissibility([1.0, 1.5, 2.0]).max(), rel=0.01)
    assert s["suspension_at_vehicle_frequency"] == pytest.approx(transmissibility(2.6), rel=0.01)
    assert "breakaway_frequency_hz" not in s
    assert any("no travel velocity output" in n for n in summary["notes"])
    assert summary["parameters"]["damping"] == C
    assert (out / "manifest.json").is_file() and (out / "parameters.ssv").is_file()


def _plan(tmp_path, fmu_table: str, params: dict) -> Path:
    load = ", ".join(f"{k} = {v!r}" for k, v in params.items())
    plan = tmp_path / "plan.toml"
    plan.write_text(f"""
[fmu]
{fmu_table}
[[load]]
name = "the run's"
parameters = {{ {load} }}
[[test]]
name = "random"
kind = "random"
spectrum = "EM3"
duration_s = 12
seed = 4
fs_hz = 1000
""")
    return plan


def _same_metrics(random_dir: Path, verify_dir: Path) -> list:
    ran = json.loads((random_dir / "summary.json").read_text())
    planned = json.loads((verify_dir / "results.json").read_text())["tests"][0]["metrics"]
    shared = [k for k in planned if k in ran]
    assert len(shared) >= 12, shared
    assert {k: planned[k] for k in shared} == {k: ran[k] for k in shared}  # to the bit
    return shared


def test_random_and_plan_agree_to_the_bit_on_our_fmu(tmp_path):
    rnd = tmp_path / "random"
    assert main(["random", "--spectrum", "EM3", "--duration", "12", "--seed", "4", "--out", str(rnd)]) == 0
    params = json.loads((rnd / "summary.json").read_text())["parameters"]
    plan = _plan(tmp_path, "", params)
    assert main(["verify", str(plan), "--workers", "1", "--out", str(tmp_path / "verify")]) == 0
    shared = _same_metrics(rnd, tmp_path / "verify")
    assert {"stop_impacts", "seat_value", "vdv_seat", "friction_locked_fraction"} <= set(shared)


def test_random_and_plan_agree_to_the_bit_on_another_fmu(linear_fmu, tmp_path):
    rnd = tmp_path / "random"
    assert main(["random", "--fmu", str(linear_fmu), "--mapping", str(MAPPING), "--spectrum", "EM3",
                 "--duration", "12", "--seed", "4", "--out", str(rnd)]) == 0
    ran = json.loads((rnd / "summary.json").read_text())
    assert "stop_impacts" not in ran and any("no stop_impacts output" in n for n in ran["notes"])
    assert (rnd / "manifest.json").is_file() and (rnd / "parameters.ssv").is_file()
    plan = _plan(tmp_path, "", {"mass": M})  # the same mapping file instead of the plan's [fmu] table
    assert main(["verify", str(plan), "--fmu", str(linear_fmu), "--mapping", str(MAPPING), "--workers", "1",
                 "--out", str(tmp_path / "verify")]) == 0
    _same_metrics(rnd, tmp_path / "verify")


CRASH = """
    def do_step(self, current_time, step_size):
        if current_time > 0.5:
            import os
            os._exit(3)  # the FMU takes its process down
"""


def test_a_crashing_fmu_does_not_take_us_down(linear_fmu, tmp_path, capsys):
    script = tmp_path / "CrashSeat.py"
    script.write_text((DATA / "LinearSeat.py").read_text().replace("class LinearSeat", "class CrashSeat")
                      .replace("    def do_step(self, current_time, step_size):\n", CRASH, 1))
    crash = _build(script, tmp_path / "fmu")
    for argv in (["random", "--duration", "4"], ["sweep", "--frequencies", "2.0", "--workers", "1"]):
        code = main([*argv, "--fmu", str(crash), "--mapping", str(MAPPING), "--out", str(tmp_path / argv[0])])
        err = capsys.readouterr().err.strip().splitlines()
        assert code == 1 and "worker process" in err[-1] and err[-1].startswith("seatfmu: error:"), err


@pytest.mark.parametrize("mapping, extra, expected", [
    ('seat_acceleration = "body_acc"\nfloor_acceleration = "floor_acc_g"\nstroke = "stroke"', [],
     "--mapping: {map}: mapping: unknown key 'stroke'"),
    ('seat_acceleration = "body_acc"', [], "--fmu: {fmu}: the FMU has no variable 'a_floor'"),
    (MAPPING.read_text(), ["--preset", "sifra"], "--preset: this project's presets do not apply to"),
    (MAPPING.read_text(), ["--set", "beta=0.05"], "'beta' is not a parameter of the FMU"),
], ids=["unknown key", "no floor input", "our preset", "our parameter"])
def test_unusable_mapping_is_one_line(linear_fmu, tmp_path, capsys, mapping, extra, expected):
    path = tmp_path / "map.toml"
    path.write_text(mapping)
    argv = ["sweep", "--fmu", str(linear_fmu), "--mapping", str(path), "--frequencies", "2", *extra,
            "--out", str(tmp_path / "out")]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    expected = expected.format(map=path.resolve(), fmu=linear_fmu.resolve())
    assert len(err) == 1 and expected in err[0], err


def test_fit_recovers_the_other_fmus_own_damping(linear_fmu, tmp_path, capsys):
    """Points of the linear seat's own model (its damping 400 N s/m), fitted
    from the mapping's 300: the multistart runs on the FMU, and says so."""
    freqs = [1.0, 1.4, 1.6, 1.8, 2.0, 2.6, 3.5]
    rows = [f"{f},0.02,seat,{transmissibility(f, c=400.0):.8f}" for f in freqs]
    data = tmp_path / "points.csv"
    data.write_text("frequency_hz,amplitude_pp_m,quantity,transmissibility\n" + "\n".join(rows) + "\n")
    out = tmp_path / "fit"
    assert main(["fit", str(data), "--free", "damping", "--starts", "0", "--workers", "1",
                 "--fmu", str(linear_fmu), "--mapping", str(MAPPING), "--out", str(out)]) == 0
    fitted = json.loads((out / "fit.json").read_text())
    damping = fitted["parameters"]["damping"]
    assert damping["start"] == C and damping["value"] == pytest.approx(400.0, rel=0.02)
    assert "the multistart ran on the FMU" in capsys.readouterr().err
    assert (out / "manifest.json").is_file() and (out / "fitted.ssv").is_file()


def test_optimize_another_fmu(linear_fmu, tmp_path, capsys):
    """The linear seat's damping optimised on the FMU alone (no linearised
    screen of our model); a metric it has no output for is refused."""
    args = ["optimize", "--free", "damping=100:2000", "--spectrum", "EM3", "--trials", "8", "--duration", "6",
            "--robust-seeds", "0", "--workers", "1", "--fmu", str(linear_fmu), "--mapping", str(MAPPING)]
    assert main([*args, "--constraint", "stop_impacts == 0", "--out", str(tmp_path / "refused")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert "has no stop_impacts output" in err[-1], err
    out = tmp_path / "opt"
    assert main([*args, "--constraint", "max_abs_travel_m <= 0.05", "--out", str(out)]) == 0
    assert "no linearised screen" in capsys.readouterr().err
    optimum = json.loads((out / "optimum.json").read_text())
    # the mapping's light damping (zeta 0.25) amplifies EM3's band near the seat's 1.6 Hz resonance: more helps
    assert optimum["best"]["objective"] < optimum["baseline"]["objective"]
    assert optimum["best"]["parameters"]["damping"] > C
    assert (out / "manifest.json").is_file() and (out / "best.ssv").is_file()


def test_study_of_another_fmu_runs_on_the_fmu(linear_fmu, tmp_path, capsys):
    """--method linearized (the default) becomes FMU runs for another FMU, and says so."""
    out = tmp_path / "study"
    assert main(["study", "--vary", "damping=600", "--workers", "1", "--fmu", str(linear_fmu),
                 "--mapping", str(MAPPING), "--out", str(out)]) == 0
    assert "every case runs on the FMU" in capsys.readouterr().err
    rows = list(csv.DictReader((out / "study.csv").open()))
    assert [r["method"] for r in rows] == ["fmu", "fmu"]
    for row, c in zip(rows, (C, 600.0)):
        assert float(row["seat_at_vehicle_frequency"]) == pytest.approx(transmissibility(2.6, c=c), rel=0.01)
    assert (out / "manifest.json").is_file() and (out / "parameters.ssv").is_file()
