"""The standards' repeat rule (ISO 10326-1: a seat value is the mean of runs
agreeing within +-5 %): a random test with ``repeats = N`` runs N records of
different seeds, reports their mean and spread and judges the spread."""

import pytest

PLAN = '''title = "repeats"
[[test]]
name = "ride"
kind = "random"
spectrum = "class2"
duration_s = 12
seed = 4
{extra}
limits = {{ seat_rms_wk = "<= 100", stop_impacts = ">= 0" }}
'''


def _run(tmp_path, extra, name="plan.toml"):
    from seatfmu.workflows.verify import run_plan

    path = tmp_path / name
    path.write_text(PLAN.format(extra=extra))
    (r,) = run_plan(path, workers=1)["tests"]
    return r


def test_repeats_are_the_mean_of_single_runs_and_the_spread_is_judged(tmp_path):
    single = _run(tmp_path, "")
    # the three seeds as separate plans (the independent road)
    runs = []
    for seed in (4, 5, 6):
        path_text = PLAN.format(extra="").replace("seed = 4", f"seed = {seed}")
        (tmp_path / f"seed{seed}.toml").write_text(path_text)
        from seatfmu.workflows.verify import run_plan

        runs.append(run_plan(tmp_path / f"seed{seed}.toml", workers=1)["tests"][0]["metrics"])
    assert single["metrics"]["seat_rms_wk"] == runs[0]["seat_rms_wk"]
    values = [m["seat_rms_wk"] for m in runs]
    mean = sum(values) / 3
    spread = max(abs(v - mean) for v in values) / mean  # the largest deviation from the mean, relative
    assert spread > 0  # different seeds, different records

    loose = _run(tmp_path, "repeats = 3\nrepeat_tolerance = 0.5")
    assert loose["metrics"]["repeats"] == 3
    assert loose["metrics"]["seat_rms_wk"] == pytest.approx(mean, rel=1e-12)
    assert loose["metrics"]["seat_rms_wk_spread"] == pytest.approx(spread, rel=1e-12)
    assert loose["metrics"]["stop_impacts"] == max(m["stop_impacts"] for m in runs)  # the worst, not the mean
    checks = {c["metric"]: c for c in loose["checks"]}
    assert checks["seat_rms_wk_spread"]["passed"] and "stop_impacts_spread" not in checks
    assert loose["input"]["repeats"]["seeds"] == [4, 5, 6]

    tight = _run(tmp_path, f"repeats = 3\nrepeat_tolerance = {spread / 2!r}")
    assert not tight["passed"]
    assert [c["metric"] for c in tight["checks"] if not c["passed"]] == ["seat_rms_wk_spread"]
    # default: ISO 10326-1's +-5 %
    default = _run(tmp_path, "repeats = 3")
    assert next(c for c in default["checks"] if c["metric"] == "seat_rms_wk_spread")["limit"] == "<= 0.05"


@pytest.mark.parametrize("extra,expect", [
    ("repeats = 0", "repeats: must be at least 1"),
    ("repeat_tolerance = 0.05", "repeat_tolerance: needs repeats of at least 2"),
    ("repeats = 2\nrepeat_tolerance = -1", "repeat_tolerance: must be positive"),
    ("repeats = 2.5", "repeats: expected an integer"),
])
def test_repeat_keys_are_checked(tmp_path, extra, expect):
    from seatfmu.workflows.plan import PlanError, load_plan

    path = tmp_path / "plan.toml"
    path.write_text(PLAN.format(extra=extra))
    with pytest.raises(PlanError, match=expect):
        load_plan(path)
