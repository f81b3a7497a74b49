"""Plans hold to the one set of physical ranges (seatfmu.lab.ranges) and a
bound on their work, refused by the plan reader naming the key (issue 24,
class 5); ``optimize --plan`` uses the plan's [fmu] parameters and refuses
the FMU a plan names instead of ignoring it (class 3)."""

import pytest

from seatfmu.cli import main
from seatfmu.lab import ranges
from seatfmu.workflows.plan import PlanError, load_plan

SWEEP = """
[[test]]
name = "isolation"
kind = "sweep"
amplitude_pp_m = {amplitude}
frequencies_hz = {frequencies}
vehicle_frequency_hz = {vehicle}
"""
RANDOM = """
[[test]]
name = "ride {i}"
kind = "random"
spectrum = "class2"
duration_s = {duration}
fs_hz = {fs}
repeats = {repeats}
"""


def _sweep(amplitude=0.025, frequencies="[1.0, 2.0]", vehicle=2.6):
    return SWEEP.format(amplitude=amplitude, frequencies=frequencies, vehicle=vehicle)


def _random(duration=30, fs=500, repeats=1, i=0):
    return RANDOM.format(duration=duration, fs=fs, repeats=repeats, i=i)


@pytest.mark.parametrize("text, key", [
    (_sweep(amplitude=5.0), "amplitude_pp_m"),
    (_sweep(vehicle=1e6), "vehicle_frequency_hz"),
    (_sweep(frequencies="[1e-6, 2.0]"), "frequencies_hz"),
    (_sweep(frequencies="{ start = 0.01, stop = 1000, step = 1e-6 }"), "frequencies_hz"),
    (_random(duration=1e9), "duration_s"),
    (_random(duration=0.5), "duration_s"),
    (_random(fs=1e9), "fs_hz"),
    (_random(fs=10), "fs_hz"),
    (_random(repeats=100000), "5000 FMU runs"),
    ("".join(_random(i=i) for i in range(10000)), "10000 tests make more than 5000 FMU runs"),
], ids=["5 m", "1e6 Hz vehicle", "1e-6 Hz", "step 1e-6 Hz", "1e9 s", "0.5 s", "1e9 Hz", "10 Hz",
        "1e5 repeats", "10000 tests"])
def test_a_plan_outside_the_ranges_is_refused_naming_the_key(tmp_path, text, key):
    plan = tmp_path / "plan.toml"
    plan.write_text(text)
    with pytest.raises(PlanError, match=key) as err:
        load_plan(plan)
    assert str(plan) in str(err.value) and "\n" not in str(err.value)


def test_the_ranges_edges_are_plans_too(tmp_path):
    """The edges themselves are valid (the plan and the CLI take one set of ranges)."""
    plan = tmp_path / "plan.toml"
    plan.write_text(_sweep(amplitude=ranges.MAX_AMPLITUDE_PP_M, vehicle=ranges.FREQUENCY_HZ[1])
                    + _random(duration=ranges.MIN_DURATION_S, fs=ranges.MIN_SAMPLE_RATE_HZ))
    loaded = load_plan(plan)
    assert loaded.tests[0].settings["amplitude_pp_m"] == ranges.MAX_AMPLITUDE_PP_M
    from seatfmu.cli import options, values

    assert values.MAX_AMPLITUDE_PP_M == ranges.MAX_AMPLITUDE_PP_M
    assert options.DEFAULT_MAX_DURATION_S == ranges.MAX_DURATION_S and options.DEFAULT_MAX_RUNS == ranges.MAX_RUNS


def test_the_cli_refuses_a_plan_beyond_the_ranges_in_one_line(tmp_path, capsys):
    plan = tmp_path / "plan.toml"
    plan.write_text(_sweep(amplitude=5.0))
    assert main(["verify", str(plan), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().split("\n")
    assert len(err) == 1 and err[0].startswith("seatfmu: error: ") and "amplitude_pp_m" in err[0]


OPTIMIZE = ["optimize", "--free", "Kc=50000:90000", "--trials", "1", "--screen-trials", "0", "--robust-seeds", "0",
            "--duration", "10"]


def test_optimize_uses_the_plans_fmu_parameters(tmp_path, capsys):
    """The plan's [fmu] parameters reach every load: an impossible one is refused by
    the FMU's own check, naming the plan's load (ignored, it would have run)."""
    plan = tmp_path / "plan.toml"
    plan.write_text('[fmu]\nparameters = { ms = -1.0 }\n[[load]]\nname = "light"\nparameters = { m0 = 40.0 }\n'
                    + _sweep())
    assert main([*OPTIMIZE, "--plan", str(plan), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().split("\n")
    assert err[-1].startswith("seatfmu: error: ") and "ms" in err[-1] and "light" in err[-1], err


@pytest.mark.parametrize("fmu_table, named", [
    ('path = "other.fmu"', "path"),
    ('seat_acceleration = "body_acc"', "seat_acceleration"),
    ("scale = { floor_acceleration = 9.80665 }", "scale"),
])
def test_optimize_refuses_a_plan_naming_another_fmu(tmp_path, capsys, fmu_table, named):
    (tmp_path / "other.fmu").write_bytes(b"PK")
    plan = tmp_path / "plan.toml"
    plan.write_text(f"[fmu]\n{fmu_table}\n" + _sweep())
    assert main([*OPTIMIZE, "--plan", str(plan), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().split("\n")
    assert len(err) == 1 and f"[fmu] {named}" in err[0] and "--fmu" in err[0], err
    assert not (tmp_path / "o").exists()
