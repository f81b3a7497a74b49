"""seatfmu optimize: a known optimum found, the same result on any number of
workers, infeasible problems, bad arguments, --resume."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest
from scipy import integrate
from scipy import optimize as sopt

from seatfmu import cli, results
from seatfmu.fmu import presets, ssv
from seatfmu.lab import excitation
from seatfmu.lab.iso2631 import weighting_response
from seatfmu.workflows import optimize as opt

# A linear seat: no friction, no blow-off (Vs far above any velocity), the
# stops a metre away, a fixed damper angle.
LINEAR = {"FCD": 0.0, "Vs": 100.0, "beta": 1.0, "damper_mount": 1}
TRAVEL_RMS_LIMIT = 0.0085  # m: below the ISRI preset's 9 mm on class II, so the constraint binds


def _linear_seat_responses(p: dict, f: float, c: float):
    """Travel and seat acceleration per unit floor acceleration of the
    two-mass linear seat (suspension ms on K1A and c sin^2 theta, the rigid
    load m0 on the cushion Kc, Cc), solved here from its equations of motion."""
    s = 2j * math.pi * f
    cv = c * math.sin(p["theta"]) ** 2
    kc = p["Kc"] + p["Cc"] * s
    a = np.array([[p["ms"] * s**2 + p["K1A"] + cv * s, -kc], [p["m0"] * s**2, p["m0"] * s**2 + kc]])
    x1, x2 = np.linalg.solve(a, np.array([-p["ms"], -p["m0"]]))
    return x1, 1.0 + s**2 * (x1 + x2)


def _integral(fun):
    lo, hi = 0.2, 40.0  # the band the random test synthesises
    return integrate.quad(fun, lo, hi, points=[2.65], limit=400)[0]


def test_known_optimum_of_a_linear_seat():
    """Minimum SEAT under a travel-rms limit: SEAT rises with damping on class II
    (its power lies above the seat's resonance) while travel falls, so the
    optimum is the damping at which the travel meets its limit, found here by
    integrating |H|^2 S and root-finding; the optimiser must find it."""
    base = presets.parameters("isri", "rigid", LINEAR)
    S = lambda f: float(excitation.spectrum_psd(np.array([f]), "class2")[0])  # noqa: E731
    W2 = lambda f: abs(weighting_response(np.array([f]))[0]) ** 2  # noqa: E731

    def travel_rms(c):
        return math.sqrt(_integral(lambda f: abs(_linear_seat_responses(base, f, c)[0]) ** 2 * S(f)))

    def seat(c):
        num = _integral(lambda f: W2(f) * abs(_linear_seat_responses(base, f, c)[1]) ** 2 * S(f))
        return math.sqrt(num / _integral(lambda f: W2(f) * S(f)))

    lo, hi = 100.0, 3000.0
    c_star = sopt.brentq(lambda c: travel_rms(c) - TRAVEL_RMS_LIMIT, lo, hi, xtol=1e-6)
    assert seat(lo) < seat(c_star) < seat(hi)  # the constraint is what stops the damping going lower

    problem = opt.Problem(base=base, free=(opt.Free("C1A", lo, hi),),
                          constraints=(opt.parse_constraint(f"travel_rms_m <= {TRAVEL_RMS_LIMIT}"),),
                          duration_s=120.0)  # long enough for the record's travel rms to be within 0.5 %
    res = opt.optimize(problem, trials=8, screen_trials=100, robust_seeds=0, light_heavy=False, curves=False)
    screen = opt.best_trial([t for t in res.trials if t.stage == "screen"], problem)
    # the linearisation of a linear seat is exact: only the search's resolution is left
    assert screen.feasible(problem)
    assert screen.x["C1A"] == pytest.approx(c_star, rel=0.02)
    # the FMU's verdict, on a 120 s record
    assert res.feasible and res.best.stage == "fmu"
    assert res.best.x["C1A"] == pytest.approx(c_star, rel=0.05)
    assert res.best.value("travel_rms_m") <= TRAVEL_RMS_LIMIT


def _small_problem(**kw):
    base = presets.parameters("isri", "rigid")
    free = tuple(opt.Free(n, 0.5 * base[n], 1.5 * base[n]) for n in ("K1A", "C1A"))
    return opt.Problem(base=base, free=free, constraints=(opt.parse_constraint("stop_impacts <= 0"),
                                                          opt.parse_constraint("peak_seat <= 1.5")),
                       duration_s=6.0, frequencies_hz=(1.0, 1.5, 2.0), **kw)


def _comparable(res) -> dict:
    s = opt.summary(res)
    s.pop("wall_time_s")
    return s


def test_same_result_on_one_and_two_workers_and_on_a_running_cluster():
    """The same optimum in this process, on a local cluster of 2 and on a
    running Dask scheduler (--scheduler), which is left running."""
    from dask.distributed import LocalCluster

    problem = _small_problem()
    kw = dict(trials=16, screen_trials=16, robust_seeds=1, light_heavy=False, curves=False)
    one = json.dumps(_comparable(opt.optimize(problem, workers=1, **kw)), default=repr)
    assert json.dumps(_comparable(opt.optimize(problem, workers=2, **kw)), default=repr) == one
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster:
        remote = opt.optimize(problem, scheduler=cluster.scheduler_address, **kw)
        assert cluster.scheduler.status.name == "running"
    assert json.dumps(_comparable(remote), default=repr) == one


def test_resume_reuses_finished_trials(tmp_path):
    problem = _small_problem()
    kw = dict(trials=16, screen_trials=8, robust_seeds=1, light_heavy=False, curves=False)
    identity = {"problem": repr(problem), "trials": 16}
    first = opt.optimize(problem, checkpoint=results.Checkpoint(tmp_path, "optimize", identity), **kw)
    again = opt.optimize(problem, checkpoint=results.Checkpoint(tmp_path, "optimize", identity, resume=True), **kw)
    assert first.evaluations["fmu"] == 16
    assert again.evaluations["fmu"] == 0 and again.evaluations["fmu_resumed"] == 16
    a, b = _comparable(first), _comparable(again)
    a.pop("evaluations"), b.pop("evaluations")
    assert json.dumps(a, default=repr) == json.dumps(b, default=repr)


BASE_ARGS = ["optimize", "--free", "K1A=2450:7350,C1A=355:1065", "--trials", "8", "--screen-trials", "8",
             "--duration", "5", "--workers", "1", "--robust-seeds", "0"]


def test_infeasible_problem_gives_the_least_violating_design(tmp_path, capsys):
    out = tmp_path / "opt"
    rc = cli.main(BASE_ARGS + ["--constraint", "max_abs_travel_m <= 0.0005", "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 1
    assert "seatfmu: error: infeasible" in err.strip().splitlines()[-1]
    summary = json.loads((out / "optimum.json").read_text())
    assert summary["feasible"] is False and not summary["best"]["constraints"][0]["met"]
    with open(out / "trials.csv") as fh:
        rows = [r for r in csv.DictReader(fh) if r["stage"] == "fmu"]
    assert summary["best"]["violation"] == pytest.approx(min(float(r["violation"]) for r in rows), rel=1e-12)
    assert results.verify(out) == []
    # best.ssv is the whole design, and seatfmu random takes it as a preset
    design = ssv.read(out / "best.ssv")
    assert design["K1A"] == summary["best"]["parameters"]["K1A"] and "Kc" in design
    assert cli.main(["random", "--preset", str(out / "best.ssv"), "--duration", "2", "--out",
                     str(tmp_path / "rnd")]) == 0


def test_pareto_front_is_feasible_and_nondominated(tmp_path):
    out = tmp_path / "opt"
    # "== 0": the plans' grammar (seatfmu.lab.limits), which optimize shares
    assert cli.main(BASE_ARGS + ["--pareto", "--constraint", "stop_impacts == 0", "--out", str(out)]) == 0
    assert json.loads((out / "optimum.json").read_text())["best"]["constraints"][0]["constraint"] == "stop_impacts == 0"
    with open(out / "pareto.csv") as fh:
        front = [(float(r["seat_value"]), float(r["max_abs_travel_m"])) for r in csv.DictReader(fh)]
    assert front
    for a in front:
        assert not any(b[0] <= a[0] and b[1] <= a[1] and b != a for b in front)
    assert (out / "pareto.png").is_file()


@pytest.mark.parametrize("args, words", [
    (["--free", "XX=1:2"], "not a parameter"),
    (["--free", "K1A=3:2"], "lo < hi"),
    (["--free", "K1A=-5:2"], "outside the model"),
    (["--free", "K1A=1:2", "--constraint", "foo <= 1"], "unknown metric"),
    (["--free", "K1A=1:2", "--constraint", "seat_value ~ 1"], "unknown operator"),
    (["--free", "K1A=1:2", "--constraint", "seat_value <="], "METRIC OP VALUE"),
    (["--free", "K1A=1:2", "--objective", "peak_seat"], "--objective"),
    (["--free", "K1A=1:2", "--pareto", "nope"], "--pareto"),
])
def test_bad_arguments_one_line(tmp_path, capsys, args, words):
    rc = cli.main(["optimize", *args, "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and err[0].startswith("seatfmu: error:") and words in err[0]
