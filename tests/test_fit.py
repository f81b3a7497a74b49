"""seatfmu fit: recovery of known parameters from FMU-made sweep points,
identifiability warnings, the statistics against textbook formulas, the
peak of a curve, and the command's errors, outputs and --resume."""

import json
import math
import re

import numpy as np
import pytest

from seatfmu import cli
from seatfmu.fmu import presets
from seatfmu.lab.measurements import SweepPoints
from seatfmu.workflows import fit as F

BASE = presets.parameters("isri", "rigid")
FAST = F.FitSettings(starts=2, curve_points=0)


def _points(freqs, amps, quantities=("seat", "suspension"), values=None, point="at"):
    rows = [(f, a, q) for q in quantities for a in amps for f in freqs]
    f = np.array([r[0] for r in rows], float)
    return SweepPoints("synthetic", f, np.array([r[1] for r in rows], float), tuple(r[2] for r in rows),
                       np.ones(len(rows)) if values is None else np.asarray(values, float),
                       np.full(len(rows), np.nan), tuple([point] * len(rows)))


def _with_values(pts, values):
    return SweepPoints(pts.path, pts.frequency_hz, pts.amplitude_pp_m, pts.quantity, np.asarray(values, float),
                       pts.phase_deg, pts.point)


def _write(path, pts):
    with open(path, "w") as f:
        f.write("frequency_hz,amplitude_pp_m,quantity,transmissibility,point\n")
        for j in range(pts.n):
            f.write(f"{float(pts.frequency_hz[j])!r},{float(pts.amplitude_pp_m[j])!r},{pts.quantity[j]},"
                    f"{float(pts.transmissibility[j])!r},{pts.point[j]}\n")
    return path


def test_recovery_of_perturbed_isri_parameters_from_noisy_fmu_points():
    """Issue 16, 5a: sweep points made by the FMU from known parameters
    (ISRI seat, stiffness, bleed damping and friction moved 15-20 %), three
    amplitudes, 2.5 % multiplicative noise (seed: the issue's date). The
    stiffness is fitted back within 10 % (its standard error is about 1 %).
    The bleed damping and the friction both damp the resonance: these data
    fix mostly a combination of them (correlation below -0.8, standard
    errors 5-15 %), so 10 % is not what they promise; each must lie within 3
    of its standard errors of the truth (were the standard errors exact, it
    would fail for about 1 seed in 100; with the old 1 % forward-difference
    Jacobian, whose C1A and FCD errors came out 2-3 times too small on the
    recovery example, it would fail often). The residual is the noise's size."""
    truth = dict(BASE, K1A=BASE["K1A"] * 1.15, C1A=BASE["C1A"] * 0.85, FCD=BASE["FCD"] * 1.2)
    pts = _points([1.0, 1.4, 1.8, 2.2, 2.6, 3.5, 5.0], [0.0125, 0.025, 0.0375])
    exact = F.model_points(truth, pts)
    noise = 0.025
    noisy = _with_values(pts, exact * np.exp(noise * np.random.default_rng(20261216).standard_normal(pts.n)))
    result = F.fit(noisy, BASE, {"K1A": None, "C1A": None, "FCD": None}, FAST, workers=1)
    assert result.params["K1A"] == pytest.approx(truth["K1A"], rel=0.10)
    for name in ("K1A", "C1A", "FCD"):
        e = result.parameters[name]
        assert abs(e["value"] - truth[name]) <= 3 * e["stderr"], (name, e)
        assert e["ci95_profile"][0] < e["value"] < e["ci95_profile"][1], (name, e)
    assert result.correlation["C1A"]["FCD"] < -0.8
    # at the optimum the model fits to the noise: rms of the log residuals ~ the noise's sigma
    assert 0.6 * noise < result.rms_log_residual < 1.4 * noise
    assert result.evaluations["fmu"] > 0 and result.method["final_residual"] == "fmu"


def test_a_parameter_the_points_do_not_depend_on_is_not_determined():
    """With Vs far above any damper velocity the blow-off rate C1B never acts:
    the fit says it is not determined, and still fits C1A."""
    base = dict(BASE, Vs=1.0)
    pts = _points([1.2, 1.8, 2.6, 4.0], [0.025], ("seat",))
    pts = _with_values(pts, F.model_points(base, pts))
    result = F.fit(pts, base, {"C1A": None, "C1B": None}, F.FitSettings(starts=0, curve_points=0), workers=1)
    assert any(w.startswith("C1B: not determined") for w in result.warnings), result.warnings
    assert math.isnan(result.parameters["C1B"]["stderr"])
    assert result.params["C1A"] == pytest.approx(base["C1A"], rel=1e-3)


def test_statistics_match_the_straight_line_formulas():
    """y = a + b x fitted by least squares: the standard errors are the
    textbook ones, s/sqrt(Sxx) and s sqrt(1/n + xbar^2/Sxx), the correlation
    of a and b is -xbar / sqrt(mean(x^2)); x far from 0 makes it > 0.95."""
    rng = np.random.default_rng(3)
    x = np.linspace(100.0, 101.0, 12)
    y = 2.0 + 0.5 * x + 0.01 * rng.standard_normal(x.size)
    J = np.column_stack([np.ones_like(x), x])
    coef = np.linalg.lstsq(J, y, rcond=None)[0]
    r = J @ coef - y
    stats = F.statistics(J, r, ["a", "b"], coef, [(-1e3, 1e3), (-1e3, 1e3)])
    n, sxx = x.size, np.sum((x - x.mean()) ** 2)
    s = math.sqrt(r @ r / (n - 2))
    assert stats["parameters"]["b"]["stderr"] == pytest.approx(s / math.sqrt(sxx), rel=1e-9)
    assert stats["parameters"]["a"]["stderr"] == pytest.approx(s * math.sqrt(1 / n + x.mean() ** 2 / sxx), rel=1e-9)
    assert stats["correlation"]["a"]["b"] == pytest.approx(-x.mean() / math.sqrt(np.mean(x ** 2)), rel=1e-9)
    assert any("a and b are correlated" in w for w in stats["warnings"])
    from scipy.stats import t

    half = t.ppf(0.975, n - 2) * s / math.sqrt(sxx)
    assert stats["parameters"]["b"]["ci95"] == pytest.approx([coef[1] - half, coef[1] + half], rel=1e-12)
    # a column the residuals do not depend on: singular, not determined
    stats = F.statistics(np.column_stack([J, np.zeros_like(x)]), r, ["a", "b", "c"], [*coef, 1.0],
                         [(-1e3, 1e3)] * 3)
    assert any(w.startswith("c: not determined") for w in stats["warnings"])
    assert stats["parameters"]["b"]["stderr"] == pytest.approx(s / math.sqrt(sxx) * math.sqrt((n - 2) / (n - 3)))


def _exponential_problem(seed=6):
    """y = a exp(-b t) + noise, few points and large noise: a curved valley."""
    t = np.linspace(0.0, 2.0, 8)
    y = 2.0 * np.exp(-1.5 * t) + 0.15 * np.random.default_rng(seed).standard_normal(t.size)

    def residuals(x):
        return x[0] * np.exp(-x[1] * t) - y

    from scipy.optimize import least_squares

    x = least_squares(residuals, [1.0, 1.0]).x
    J = np.column_stack([np.exp(-x[1] * t), -x[0] * t * np.exp(-x[1] * t)])
    r = residuals(x)
    cov = (r @ r / (t.size - 2)) * np.linalg.inv(J.T @ J)
    return residuals, x, J, cov, t, y


def test_profile_interval_is_the_linear_one_for_a_linear_model():
    """For residuals linear in x the profile interval is the linear
    x_i +- t(0.975, dof) stderr_i, and the residual at the linear region's
    edge grows exactly as predicted (ratio 1)."""
    from scipy.stats import t as student_t

    rng = np.random.default_rng(11)
    A = rng.standard_normal((20, 3))
    y = A @ [1.0, -2.0, 0.5] + 0.1 * rng.standard_normal(20)
    x = np.linalg.lstsq(A, y, rcond=None)[0]
    r = A @ x - y
    cov = (r @ r / 17) * np.linalg.inv(A.T @ A)
    lo, hi = np.full(3, -1e3), np.full(3, 1e3)
    for i in range(3):
        (a, b), crossed = F.profile_interval(lambda z: A @ z - y, x, A, cov, i, lo, hi, 17)
        half = student_t.ppf(0.975, 17) * math.sqrt(cov[i, i])
        assert (a, b) == pytest.approx((x[i] - half, x[i] + half), rel=1e-9, abs=1e-9) and all(crossed)
    check, warnings = F.linearity_check(lambda z: A @ z - y, x, cov, ["a", "b", "c"], 17)
    assert check["ratio"] == pytest.approx([1.0, 1.0], rel=1e-9) and not warnings


def test_profile_interval_follows_a_curved_valley():
    """y = a exp(-b t): the profile interval of b against the brute-force
    one (the least SSR over a at each b is a linear least-squares problem,
    solved exactly on a fine grid of b); the linear interval differs."""
    from scipy.stats import t as student_t

    residuals, x, J, cov, t, y = _exponential_problem()
    ssr0 = float(residuals(x) @ residuals(x))
    target = ssr0 + student_t.ppf(0.975, 6) ** 2 * ssr0 / 6
    grid = np.linspace(x[1] - 3.0, x[1] + 6.0, 90001)
    e = np.exp(-np.outer(grid, t))
    a = (e @ y) / np.sum(e * e, axis=1)
    prof = np.sum((a[:, None] * e - y) ** 2, axis=1)
    inside = grid[prof <= target]
    (lo_b, hi_b), crossed = F.profile_interval(residuals, x, J, cov, 1, np.array([-10.0, -10.0]),
                                               np.array([10.0, 10.0]), 6)
    assert all(crossed)
    width = inside[-1] - inside[0]
    assert lo_b == pytest.approx(inside[0], abs=0.02 * width) and hi_b == pytest.approx(inside[-1], abs=0.02 * width)
    half = student_t.ppf(0.975, 6) * math.sqrt(cov[1, 1])
    assert abs((hi_b - x[1]) - half) > 0.1 * half  # the valley is curved: not the linear interval


def test_a_peak_point_is_the_top_of_the_fmu_curve(seat):
    """A peak point's FMU value is the maximum of a fine (0.005 Hz) FMU sweep
    around it, and its frequency where that maximum is."""
    from seatfmu.lab.sweep import SweepSettings, run_frequency
    from seatfmu.workflows.cluster import cluster

    pts = _points([1.3], [0.025], ("seat",), point="peak")
    with cluster(fmu=True, inline=True) as pool:
        v = F._fmu_values([BASE], pts, pool, SweepSettings(steady_tol=1e-4))[0]
    fine = np.arange(v.peak_hz[0] - 0.1, v.peak_hz[0] + 0.1, 0.005)
    t = [run_frequency(seat, BASE, f, 0.025, SweepSettings(steady_tol=1e-4))["transmissibility_seat"] for f in fine]
    assert v.magnitude[0] == pytest.approx(max(t), rel=2e-3)
    assert v.peak_hz[0] == pytest.approx(fine[int(np.argmax(t))], abs=0.02)


@pytest.mark.parametrize("content, free, message", [
    ("frequency_hz,amplitude_pp_m,transmissibility\n1,0.025,1.1\n2,0.025,0.9\n", "K1A", "neither sweep points"),
    ("frequency_hz,amplitude_pp_m,quantity,transmissibility\n-1,0.025,seat,1.1\n2,0.025,seat,0.9\n", "K1A",
     "frequency_hz"),
    ("frequency_hz,amplitude_pp_m,quantity,transmissibility\nnan,0.025,seat,1.1\n2,0.025,seat,0.9\n", "K1A",
     "frequency_hz"),
    ("frequency_hz,amplitude_pp_m,quantity,transmissibility\n1.5,0.025,seat,1.1\n", "K1A", "1 point|only data row"),
    ("frequency_hz,amplitude_pp_m,quantity,transmissibility\n1,0.025,seat,1.1\n2,0.025,seat,0.9\n",
     "K1A,C1A,FCD", "free parameters"),
    ("frequency_hz,amplitude_pp_m,quantity,transmissibility\n1,0.025,seat,1.1\n2,0.025,seat,0.9\n"
     "3,0.025,seat,0.5\n", "K2A", "K2A"),
    ("frequency_hz,amplitude_pp_m,quantity,transmissibility\n1,0.025,seat,1.1\n2,0.025,seat,0.9\n"
     "3,0.025,seat,0.5\n", "theta=0.5:2", "outside the model's range"),
    ("frequency_hz,amplitude_pp_m,quantity,transmissibility\n1,0.025,seat,1.1\n2,0.025,seat,0.9\n"
     "3,0.025,seat,0.5\n", "K1A=5000:3000", "lo < hi"),
    ("frequency_hz,amplitude_pp_m,quantity,transmissibility\n1,0.025,seat,1.1\n2,0.025,seat,0.9\n"
     "3,0.025,seat,0.5\n", "K1A=3000", "NAME=lo:hi"),
    ("frequency_hz,amplitude_pp_m,quantity,transmissibility\n1,0.025,seat,1.1\n2,0.025,seat,0.9\n"
     "3,0.025,seat,0.5\n", "driver", "Real"),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, content, free, message):
    data = tmp_path / "data.csv"
    data.write_text(content)
    code = cli.main(["fit", str(data), "--free", free, "--out", str(tmp_path / "out"), "--workers", "1"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) == 1 and err[0].startswith("seatfmu: error: ") and re.search(message, err[0]), err
    assert not (tmp_path / "out").exists()


def test_command_outputs_and_resume(tmp_path, capsys, monkeypatch):
    """fit.json has exactly the issue's keys (and the warnings); fitted.ssv is the whole fitted
    parameter set and runs as --preset; an interrupted fit resumed with
    --resume reruns no FMU evaluation and gives the same fit."""
    truth = dict(BASE, K1A=BASE["K1A"] * 1.1)
    pts = _points([1.2, 1.8, 2.6, 4.0], [0.025], ("seat",))
    data = _write(tmp_path / "points.csv", _with_values(pts, F.model_points(truth, pts)))
    out = tmp_path / "out"
    args = ["fit", str(data), "--free", "K1A", "--out", str(out), "--workers", "1", "--starts", "1"]

    def interrupted(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(F, "write_fit", interrupted)
    assert cli.main(args) == cli.EXIT_INTERRUPTED
    assert (out / ".resume-fit.jsonl").is_file() and not (out / "fit.json").exists()
    monkeypatch.undo()
    capsys.readouterr()
    assert cli.main(args + ["--resume"]) == 0
    printed = capsys.readouterr()
    assert "K1A" in printed.out and "resuming" in printed.err
    fit_json = json.loads((out / "fit.json").read_text())
    assert set(fit_json) == {"parameters", "correlation", "rms_log_residual", "per_amplitude", "evaluations", "method",
                             "warnings", "linearity_check", "failures"}
    assert fit_json["failures"] == [] and fit_json["evaluations"]["failed"] == 0
    # the keys, and beside them the profile interval (none here: noise-free data, a zero-width interval)
    assert {"value", "stderr", "ci95", "start", "bounds"} <= set(fit_json["parameters"]["K1A"]) <= {
        "value", "stderr", "ci95", "start", "bounds", "ci95_profile"}
    assert fit_json["evaluations"]["fmu"] == 0 and fit_json["evaluations"]["from_checkpoint"] > 0
    assert fit_json["parameters"]["K1A"]["value"] == pytest.approx(truth["K1A"], rel=2e-3)
    assert not (out / ".resume-fit.jsonl").exists()
    fitted = presets.load(str(out / "fitted.ssv"))
    assert set(fitted) == set(BASE) and fitted["K1A"] == fit_json["parameters"]["K1A"]["value"]
    assert all(fitted[n] == BASE[n] for n in BASE if n != "K1A")
    assert cli.main(["sweep", "--preset", str(out / "fitted.ssv"), "--frequencies", "2.6", "--amplitudes-pp", "0.025",
                     "--out", str(tmp_path / "sweep"), "--workers", "1"]) == 0


# -- hard cases: bounds, failed runs -----------------------------------------------

HARD = F.FitSettings(starts=2, curve_points=0, samples_per_cycle=200)


def _inconsistent_isri_points():
    """The issue's hard case: the ISRI laboratory points at 1.25 and 2.5 cm,
    the peaks given as plain frequency points and 1.6 times too high, which
    no parameter set fits (the fit ends 10 % rms off, C1A and FCD fully
    correlated; with the suspension's old sampling artefact it drove C1A to
    its lower bound); it left the bounds before (C1A = 3e-69 N s/m)."""
    from pathlib import Path

    from seatfmu.lab import measurements

    pts = measurements.load(Path(__file__).parent.parent / "examples" / "data" / "isri_lab_points.csv")
    pts = pts.select(pts.amplitude_pp_m < 0.03)
    peak = np.array([p == "peak" for p in pts.point])
    return SweepPoints(pts.path, pts.frequency_hz, pts.amplitude_pp_m, pts.quantity,
                       pts.transmissibility * np.where(peak, 1.6, 1.0), pts.phase_deg, ("at",) * pts.n)


def _record_evaluations(monkeypatch, names):
    """Every parameter set the fit evaluates, on the linearisation and on the FMU."""
    seen = []
    linear, task = F._linear_values_sets, F._fmu_task

    def linear_values(param_sets, pts):
        seen.extend({n: params[n] for n in names} for params in param_sets)
        return linear(param_sets, pts)

    def fmu_task(chunk, *args):
        seen.extend({n: p[n] for n in names} for p, _, _ in chunk)
        return task(chunk, *args)

    monkeypatch.setattr(F, "_linear_values_sets", linear_values)
    monkeypatch.setattr(F, "_fmu_task", fmu_task)
    return seen


@pytest.mark.parametrize("case", ["inconsistent data", "undetermined, start at a bound"])
def test_no_evaluation_leaves_the_bounds(monkeypatch, case):
    """Issue 25: no stage (starts, refinement, Jacobian stencils, statistics,
    linearity check, profiles) evaluates the model outside the bounds, on
    inconsistent data and on a parameter the data cannot determine (the
    blow-off rate C1B with Vs far above any damper velocity) fitted with
    the bleed damping starting on its lower bound."""
    if case == "inconsistent data":
        data, base, free = _inconsistent_isri_points(), BASE, {"K1A": None, "C1A": None, "FCD": None}
    else:
        base = dict(BASE, Vs=1.0)
        data = _points([1.2, 1.8, 2.6, 4.0], [0.025], ("seat",))
        data = _with_values(data, F.model_points(dict(base, C1A=base["C1A"] * 1.3), data, settings=HARD))
        free = {"C1A": (base["C1A"], 20000.0), "C1B": None}
    bounds = F.check_free(base, free)
    seen = _record_evaluations(monkeypatch, list(bounds))
    result = F.fit(data, base, free, HARD, workers=1)
    assert len(seen) > 100 and result.evaluations["fmu"] > 0
    outside = [s for s in seen if any(not bounds[n][0] * (1 - 1e-12) <= v <= bounds[n][1] * (1 + 1e-12)
                                      for n, v in s.items())]
    assert not outside, outside[:3]
    if case == "inconsistent data":
        # no set fits: 9.9 % rms (measured), along a valley where C1A and FCD trade off
        assert result.rms_log_residual > 0.05
        assert any(w.startswith("C1A and FCD are correlated") for w in result.warnings), result.warnings
    else:
        assert any(w.startswith("C1B: not determined") for w in result.warnings), result.warnings


def _failing_below(monkeypatch, name, limit):
    """run_frequency raising the FMU's error wherever ``name`` < ``limit``
    (as the FMU does where its state becomes NaN)."""
    from seatfmu.fmu.slave import FMIError
    from seatfmu.lab import sweep

    run = sweep.run_frequency

    def run_frequency(fmu, params, *args, **kw):
        if params[name] < limit:
            raise FMIError("fmi2DoStep", 3, ["[error] the state became NaN or infinite"])
        return run(fmu, params, *args, **kw)

    monkeypatch.setattr(sweep, "run_frequency", run_frequency)


def test_a_fit_whose_runs_partly_fail_finishes_and_reports_them(monkeypatch):
    """Issue 25: where the FMU fails (here: wherever C1A < 150 N s/m, where
    the inconsistent data drive it), the optimiser steps back, the profile
    walk stops, and the fit ends inside the region that evaluates, saying how
    many evaluations failed and where."""
    _failing_below(monkeypatch, "C1A", 150.0)
    result = F.fit(_inconsistent_isri_points(), BASE, {"K1A": None, "C1A": None, "FCD": None}, HARD, workers=1)
    assert result.evaluations["failed"] == len(result.failures) > 0
    assert all(f["stage"] == "fmu" and f["parameters"]["C1A"] < 150.0 and "NaN or infinite" in f["error"]
               and "Hz" in f["error"] for f in result.failures)
    assert result.params["C1A"] >= 150.0
    assert result.parameters["C1A"]["ci95_profile"][0] >= 150.0
    assert any(re.match(rf"{len(result.failures)} model evaluations failed .*C1A=", w) for w in result.warnings)
    assert json.loads(json.dumps(result.to_json()))["failures"] == result.failures


def test_a_fit_nothing_of_which_evaluates_is_one_error_line(tmp_path, capsys):
    """Issue 25: an FMU that fails every run (a step budget of one internal
    step), on two Dask workers: one `seatfmu: error:` line naming the
    parameters, no worker traceback on stderr, the workers' log in fit.log."""
    pts = _points([1.2, 1.8, 2.6, 4.0], [0.025], ("seat",))
    data = _write(tmp_path / "points.csv", _with_values(pts, np.ones(pts.n)))
    out = tmp_path / "out"
    code = cli.main(["fit", str(data), "--free", "K1A,C1A", "--preset", "isri", "--driver", "rigid",
                     "--set", "max_internal_steps=1", "--out", str(out), "--workers", "2", "--starts", "0"])
    err = capsys.readouterr().err
    assert code == 1, err
    errors = [line for line in err.splitlines() if line.startswith("seatfmu: error:")]
    assert len(errors) == 1 and re.search(r"K1A=[\d.]+, C1A=[\d.]+: at [\d.]+ Hz", errors[0]), err
    assert "Traceback" not in err and "distributed" not in err, err
    assert (out / "fit.log").is_file()


def test_progress_lines_name_the_stage_evaluations_and_best_residual(monkeypatch, capsys):
    """A fit prints a progress line at least every PROGRESS_INTERVAL_S (5 s;
    here 0: at every tick) with the stage, the evaluations and the best rms
    log residual so far."""
    from seatfmu import report

    monkeypatch.setattr(report, "PROGRESS_INTERVAL_S", 0.0)
    pts = _points([1.2, 1.8, 2.6, 4.0], [0.025], ("seat",))
    pts = _with_values(pts, F.model_points(BASE, pts, settings=HARD))
    F.fit(pts, BASE, {"K1A": None}, F.FitSettings(starts=1, curve_points=0, samples_per_cycle=200), workers=1,
          progress=True)
    lines = capsys.readouterr().err.splitlines()
    pattern = (r"fit: (?P<stage>[^;]+); (\d+) linearised and (\d+) FMU evaluations \((\d+) runs\); best rms log "
               r"residual so far (fmu [\d.]+; )?(linearized [\d.]+|none yet); \d+ s elapsed")
    stages = {re.fullmatch(pattern, line).group("stage") for line in lines}
    assert {"linearised stage, start 1 of 2", "FMU refinement", "statistics",
            "profile interval of K1A"} <= stages, stages


# -- what to measure next ------------------------------------------------------------


def test_d_optimal_adds_the_ends_of_a_line():
    """A straight line measured near x = 0: the measurements that most
    shrink the uncertainty of its intercept and slope are at the ends of the
    range (the D-optimal design for a line is its two end points), the
    farther end from the existing points first; each pick lowers both
    predicted standard errors."""
    x = np.linspace(-1.0, 1.0, 21)
    candidates = np.column_stack([np.ones_like(x), x])
    J0 = np.array([[1.0, 0.0], [1.0, 0.1]])
    chosen = F.d_optimal(J0, candidates, 2)
    assert [x[i] for i in chosen] == [-1.0, 1.0]
    se = [F.predicted_stderr(np.vstack([J0, candidates[chosen[:k]]]), 1.0, np.ones(2)) for k in range(3)]
    assert np.all(se[1] < se[0]) and np.all(se[2] < se[1])


def test_suggest_writes_points_the_fit_reads(tmp_path):
    """fit --suggest N: suggested.csv holds N distinct measurements in the
    data file's format (seatfmu fit reads it), within the shaker table's
    frequencies and amplitudes given, and with them the predicted standard
    error of every parameter falls."""
    from seatfmu.lab import measurements

    truth = dict(BASE, K1A=BASE["K1A"] * 1.1, C1A=BASE["C1A"] * 0.9)
    pts = _points([1.2, 1.8, 2.6, 4.0], [0.025], ("seat",))
    pts = _with_values(pts, F.model_points(truth, pts, settings=HARD)
                       * np.exp(0.02 * np.random.default_rng(1).standard_normal(pts.n)))
    settings = F.FitSettings(starts=0, curve_points=0, samples_per_cycle=200, profile=False)
    result = F.fit(pts, BASE, {"K1A": None, "C1A": None}, settings, workers=1)
    table = F.SuggestSettings(frequencies_hz=(1.0, 6.0), amplitudes_pp_m=(0.0125, 0.025), n_frequencies=8)
    suggestion = F.suggest(result, 3, table, settings, workers=1)
    F.write_fit(result, pts, tmp_path / "out", suggestion=suggestion)
    s = measurements.load(tmp_path / "out" / "suggested.csv")
    assert s.n == 3 and len(set(zip(s.frequency_hz, s.amplitude_pp_m, s.quantity))) == 3
    assert np.all((s.frequency_hz >= 1.0 * (1 - 1e-3)) & (s.frequency_hz <= 6.0 * (1 + 1e-3)))
    assert set(s.amplitude_pp_m) <= {0.0125, 0.025}
    doc = json.loads((tmp_path / "out" / "fit.json").read_text())["suggested"]
    assert all(after < now for now, after in doc["stderr"].values()), doc


@pytest.mark.parametrize("flags, message", [(["--suggest", "-1"], "--suggest -1"),
                                            (["--suggest", "2", "--suggest-frequencies", "5:1"], "LO:HI"),
                                            (["--suggest", "2", "--suggest-amplitudes", "25"], "in m")])
def test_suggest_options_refused_in_one_line(tmp_path, capsys, flags, message):
    data = tmp_path / "points.csv"
    data.write_text("frequency_hz,amplitude_pp_m,quantity,transmissibility\n1,0.025,seat,1.1\n2,0.025,seat,0.9\n"
                    "3,0.025,seat,0.5\n")
    code = cli.main(["fit", str(data), "--free", "K1A", "--out", str(tmp_path / "out"), "--workers", "1", *flags])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and err[0].startswith("seatfmu: error: ") and message in err[0], err


@pytest.mark.parametrize("text, words", [
    ("K1A=3:2", "K1A=3:2: need lo < hi"),
    ("K1A=1:inf", "K1A=1:inf: bounds must be finite"),
    ("K1A=-5:2", "K1A=-5:2: outside the model's range"),
    ("XX=1:2", "XX: not a parameter of the FMU"),
    ("driver=1:2", "driver: only Real parameters can be free"),
    ("K1A=1:2,K1A=2:3", "K1A: given twice"),
    ("K1A=a:b", "'K1A=a:b': expects NAME or NAME=lo:hi"),
])
def test_one_free_parser_for_fit_and_optimize(text, words, tmp_path, capsys):
    """``--free`` is read by one parser (seatfmu.fmu.parameters): the library
    names the item, not the flag; fit and optimize refuse it alike, the CLI
    adding the flag."""
    from seatfmu.fmu.parameters import ParameterError, check_free, parse_free
    from seatfmu.workflows import optimize

    with pytest.raises(ParameterError) as caught:
        check_free(parse_free(text))
    assert str(caught.value).startswith(words) and "--" not in str(caught.value)
    for fitting in (lambda: F.check_free(BASE, parse_free(text)), lambda: optimize.parse_free(text, BASE)):
        with pytest.raises(ParameterError, match=re.escape(words)):
            fitting()
    from pathlib import Path

    data = Path(__file__).resolve().parents[1] / "examples" / "data" / "isri_lab_points.csv"
    for argv in (["fit", str(data)], ["optimize"]):
        assert cli.main([*argv, "--free", text, "--out", str(tmp_path / "o")]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith(f"seatfmu: error: --free: {words}"), err
