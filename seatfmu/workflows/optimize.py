"""Design optimisation: the seat parameters that minimise a ride metric under
travel, stop-impact and transmissibility constraints (``seatfmu optimize``).

The problem
-----------
``free`` parameters with bounds; an ``objective`` (``seat_value``,
``seat_rms_wk`` or ``vdv_seat``, minimised); ``constraints`` "METRIC OP VALUE"
on the metric vocabulary of ``summary.json`` (docs/metrics.md):

- from a random test per spectrum and load (``seatfmu.lab.random_test``):
  the objectives, ``seat_rms``, ``max_abs_travel_m``, ``travel_rms_m``,
  ``stop_impacts``;
- from sine tests per load at ``amplitude_pp`` (``seatfmu.lab.sweep.run_frequency``):
  ``peak_seat`` (largest seat transmissibility on the ``frequencies`` grid,
  the damping test) and ``seat_at_vehicle_frequency`` (at ``vehicle_frequency_hz``).

Every spectrum and every load (the base parameters, or a verification
plan's loads) is evaluated; their values are combined as the worst case
(``combine="worst"``: the largest of a quantity to keep low, the smallest of
one to keep high) or the mean.

The method, and why Optuna
--------------------------
Optuna's TPE sampler (``--pareto``: NSGA-II), with each trial's constraint
violations told beside its objective (``Trial.set_constraint``), driven by
ask/tell. Why not scipy's ``differential_evolution`` with
``NonlinearConstraint``: scipy evaluates the constraints on their own, one
candidate at a time outside its ``workers`` map, and skips the objective of
infeasible candidates, so one FMU run could not give both; and it has no
multi-objective form. Optuna asks for any number of candidates at once,
takes back objective and constraint values from the same evaluation, and its
NSGA-II gives the Pareto front with the same constraints.

Reproducible whatever the number of workers: candidates are asked in
batches of ``BATCH`` (fixed, not the worker count), evaluated through
``Executor.map`` (results in item order) and told in trial order, with a seeded
sampler; so the sampler sees the same history on 1 worker or 100.

Screening: a first search runs on the statistical equivalent linearisation
(``seatfmu.analysis.linearized``: milliseconds a design instead of seconds;
travel peaks and stop impacts from Rice's formula for a Gaussian response,
VDV from the Gaussian fourth moment). Its best distinct feasible designs are
the first batch of the FMU search, which then goes on by TPE on FMU values
alone: the screen only proposes, the FMU decides, and every reported design
(best, Pareto front, robustness check) is an FMU evaluation in the time
domain. Every FMU trial is also linearised, so the screen's error against the
FMU is measured on the candidates themselves and reported (``screen`` in
optimum.json); above SCREEN_TOLERANCE a warning says the warm start may
mislead (give ``screen_trials=0`` to search on the FMU alone).

Robustness: the best design and the baseline are run again with other seeds
of the floor synthesis and with the light and heavy loads the driver model
offers (rigid load: 5/7 of a 55 kg and a 98 kg person, as the EEC 78/764
plans do; body tree: the four_dof_55kg / four_dof_98kg presets); the spread
of the objective is reported, and a design that beats the baseline on the
optimisation's seed but not on every other seed is flagged.

Infeasible problems (no FMU trial meets every constraint): the result is
still written, with ``feasible: false`` and the least-violating design
(smallest sum of relative constraint violations) as ``best``.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import asdict, dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..errors import UsageError
from ..lab import limits
from ..lab.limits import Limit
from ..lab.sweep import DEFAULT_VEHICLE_FREQUENCY_HZ, frequency_grid
from ..lab.executor import Executor, worker_fmu

OBJECTIVES = ("seat_value", "seat_rms_wk", "vdv_seat")
RANDOM_METRICS = OBJECTIVES + ("seat_rms", "max_abs_travel_m", "travel_rms_m", "stop_impacts",
                               # with a controller in the loop (Problem.controller)
                               "actuator_mean_power_w", "command_saturated_steps")
SINE_METRICS = ("peak_seat", "seat_at_vehicle_frequency")
METRICS = RANDOM_METRICS + SINE_METRICS
COMBINE = ("worst", "mean")
BATCH = 8  # candidates asked, evaluated and told together: fixed, so results do not depend on the workers
SCREEN_TOLERANCE = 0.10  # relative error of the objective above which the screen is said to mislead
DEFAULT_FREQUENCIES = frequency_grid(0.5, 6.0, 0.1)  # peak_seat grid (Hz): the seat's resonance lies in it
LIGHT_HEAVY_KG = (55.0, 98.0)  # EEC 78/764's drivers
LINEAR_DF_HZ = 0.05  # linearised bands over the synthesis band


class ProblemError(UsageError, ValueError):
    """A problem that cannot be posed (unknown metric, bad bounds...): the message says which."""


@dataclass(frozen=True)
class Free:
    name: str
    lo: float
    hi: float


@dataclass(frozen=True)
class Constraint:
    """A metric and its limit, in the grammar plans use (seatfmu.lab.limits)."""

    metric: str
    limit: Limit

    def margin(self, v: float) -> float:
        """How far inside the limit (>= 0 when met)."""
        return self.limit.margin(v)

    def holds(self, v: float) -> bool:
        return self.limit.holds(v)

    def violation(self, v: float) -> float:
        """Relative violation: 0 when met, else the distance to the bound over |bound| (over 1 for 0)."""
        return self.limit.violation(v)

    def text(self) -> str:
        return f"{self.metric} {self.limit.describe()}"


@dataclass(frozen=True)
class Problem:
    base: dict                       # the complete parameter set the free parameters change
    free: tuple                      # Free, ...
    objective: str = "seat_value"
    constraints: tuple = ()          # Constraint, ...
    spectra: tuple = ("class2",)
    loads: tuple = (("base", ()),)   # (label, ((name, value), ...)) applied over a design
    combine: str = "worst"
    duration_s: float = 60.0
    seed: int = 0
    amplitude_pp: float = 0.025      # sine tests (m peak-to-peak; the thesis's 2 x 0.0125 m)
    frequencies_hz: tuple = DEFAULT_FREQUENCIES
    vehicle_frequency_hz: float = DEFAULT_VEHICLE_FREQUENCY_HZ
    pareto: str | None = None        # second metric of a Pareto front (minimised)
    mapping: object = None           # another seat FMU (seatfmu.fmu.mapping.FMUMapping), None: ours
    controller: object = None        # a controller in the loop (seatfmu.fmu.closed_loop.Controller); its
    #                                  free parameters are controller.NAME in ``free`` and in a design

    @property
    def foreign(self) -> bool:
        """Another exporter's FMU: no linearisation of ours, no presets of ours."""
        return self.mapping is not None and not self.mapping.native

    def metrics(self) -> tuple:
        """Every metric the problem needs, objective first."""
        names = [self.objective, *(c.metric for c in self.constraints)] + ([self.pareto] if self.pareto else [])
        return tuple(dict.fromkeys(names))

    def design(self, x: dict) -> dict:
        """The complete parameter set of a design (free values over the base)."""
        return {**self.base, **{f.name: float(x[f.name]) for f in self.free}}


def parse_constraint(text: str) -> Constraint:
    """``"METRIC LIMIT"``: a metric of METRICS and a limit of the plans'
    grammar (``<=``, ``<``, ``>=``, ``>``, ``==``, ``a..b``)."""
    try:
        metric, limit = limits.parse_constraint(text)
    except limits.LimitError as exc:
        raise ProblemError(str(exc)) from None
    if metric not in METRICS:
        raise ProblemError(f"constraint {text!r}: unknown metric {metric!r} (known: {', '.join(METRICS)})")
    return Constraint(metric, limit)


def parse_free(text: str, base: dict, fmu=None, controller=None) -> list[Free]:
    """``NAME=lo:hi,NAME=lo:hi`` (seatfmu.fmu.parameters.parse_free) checked
    against the model description's bounds (``fmu``: another seat FMU's
    file); every free parameter needs its bounds. With a ``controller``
    (seatfmu.fmu.closed_loop.Controller), ``controller.NAME`` is one of its
    parameters, checked against its model description."""
    from ..fmu.closed_loop import PREFIX, split_parameters
    from ..fmu.parameters import check_free
    from ..fmu.parameters import parse_free as parse

    seat, ctrl = split_parameters(parse(text))
    if ctrl and controller is None:
        raise ProblemError(f"{PREFIX}{next(iter(ctrl))}: a controller parameter needs a controller FMU in the loop",
                           key=PREFIX + next(iter(ctrl)))
    free = check_free(seat, fmu)
    if ctrl:
        try:
            found = check_free(ctrl, controller.path)
        except UsageError as exc:  # named as the command line names it, the controller's own file
            name = Path(controller.path).name
            text = str(exc).replace("(modelDescription.xml)", f"({name})").replace(
                "did you mean ", f"did you mean {PREFIX}").replace(" (seatfmu params lists every parameter)", "")
            raise ProblemError(f"{PREFIX}{text}".replace("not a parameter of the FMU", f"not a parameter of {name}")) \
                from None
        free.update({PREFIX + k: v for k, v in found.items()})
    for name, given in free.items():
        if given is None:
            raise ProblemError(f"{name!r}: expected NAME=lo:hi", key=name)
    return [Free(name, lo, hi) for name, (lo, hi) in free.items()]


# the FMU output each metric is made from, where not the seat's
METRIC_OUTPUTS = {"max_abs_travel_m": "travel", "travel_rms_m": "travel", "stop_impacts": "stop_impacts"}


def check_outputs(problem: "Problem") -> None:
    """ProblemError for a metric the problem needs that the FMU's outputs cannot give."""
    if problem.mapping is None:
        return
    for m in problem.metrics():
        need = METRIC_OUTPUTS.get(m)
        if need is not None and need not in problem.mapping.provides:
            raise ProblemError(f"{m}: the FMU {Path(problem.mapping.path).name} has no {need} output")


def plan_loads(plan, mapping=None) -> list[tuple[str, tuple]]:
    """A verification plan's loads as (name, overrides): each load's
    parameters on top of the plan's [fmu] parameter_file (read strictly,
    against ``mapping``'s FMU or ours) and [fmu] parameters, as ``seatfmu
    verify`` layers them. The FMU itself (path, variables, scale) comes from
    --fmu and --mapping, not the plan: a plan that names one is refused
    rather than ignored (PlanError naming the keys)."""
    from ..fmu import ssv
    from .plan import PlanError

    spec = plan.fmu
    named = (["path"] if spec.path is not None else []) + sorted(spec.mapped) + (["scale"] if spec.scale else [])
    if named:
        raise PlanError(f"{plan.path}: [fmu] {', '.join(named)}: optimize runs on the FMU and mapping it is given, "
                        "not on a plan's; give them to it (the plan's loads and [fmu] parameters are used)",
                        file=str(plan.path), key="fmu")
    common = {}
    if spec.parameter_file is not None:
        try:  # the strict reader, as verify reads it
            common.update(ssv.read(spec.parameter_file, fmu=None if mapping is None else mapping.path))
        except ssv.SSVError as exc:
            raise PlanError(f"{plan.path}: [fmu] parameter_file: {exc}") from None
    common.update(spec.parameters)
    return [(ld.name, tuple(sorted({**common, **ld.parameters}.items()))) for ld in plan.loads]


def light_heavy_loads(base: dict) -> list[tuple[str, tuple]]:
    """The light and heavy loads the driver model offers, as (label, overrides):
    a rigid load of the seated share of a 55 kg and a 98 kg person, or the
    four_dof_55kg / four_dof_98kg presets for a body tree; none for the
    thesis's one- and two-DOF drivers (no such presets)."""
    from ..fmu import presets
    from ..fmu.parameters import code_name

    if "driver" not in base:  # another FMU: no driver model of ours
        return []
    driver = code_name("driver", base["driver"])
    if driver == "rigid":
        return [(f"{kg:g} kg driver (rigid m0 = {presets.SEATED_FRACTION * kg:.1f} kg)",
                 (("m0", round(presets.SEATED_FRACTION * kg, 1)),)) for kg in LIGHT_HEAVY_KG]
    if driver == "body_tree":
        return [(f"four_dof_{kg:g}kg", tuple(sorted(presets.load(f"four_dof_{kg:g}kg", "driver").items())))
                for kg in LIGHT_HEAVY_KG]
    return []


# -- one design: its metrics by the FMU or by linearisation ----------------------------------


def _needs_sine(metrics) -> bool:
    return any(m in SINE_METRICS for m in metrics)


def controller_baseline(base: dict, free, controller) -> dict:
    """``base`` with each free controller parameter's value in the loop
    (``controller.NAME``: as the controller's parameters give it, else its
    start value): the baseline of a controller's search."""
    if controller is None:
        return base
    from ..fmu.closed_loop import PREFIX
    from ..fmu.parameters import resolve

    given = resolve(controller.params, controller.path)
    return {**base, **{f.name: given[f.name[len(PREFIX):]] for f in free if f.name.startswith(PREFIX)}}


def _fmu(fmu_file: str, problem: Problem, params: dict):
    """(the worker's FMU, the seat's parameters) of a design: with a controller,
    the closed loop with the design's controller parameters (``controller.NAME``)."""
    from ..fmu.closed_loop import Controller, split_parameters

    seat, ctrl = split_parameters(params)
    if problem.controller is None:
        return worker_fmu(fmu_file, problem.mapping), seat
    fmu = worker_fmu(fmu_file, None, problem.controller)  # one closed loop per worker; its parameters per run
    fmu.controller_spec = Controller(problem.controller.path, {**problem.controller.params, **ctrl})
    return fmu, seat


def _random_fmu(fmu, p: dict, spectrum: str, problem: Problem, seed: int) -> dict:
    from ..lab.random_test import random_test

    m = random_test(p, spectrum, duration=problem.duration_s, seed=seed, fmu=fmu).metrics
    return {k: float(m[k]) for k in RANDOM_METRICS if k in m}  # (another FMU may lack what some need)


def _sine_fmu(fmu, p: dict, problem: Problem) -> dict:
    from ..lab.sweep import run_frequency

    seat = {f: run_frequency(fmu, p, f, problem.amplitude_pp)["transmissibility_seat"] for f in problem.frequencies_hz}
    peak = max(seat.values())
    at = seat.get(problem.vehicle_frequency_hz)  # on the grid: not run twice
    if at is None:
        at = run_frequency(fmu, p, problem.vehicle_frequency_hz, problem.amplitude_pp)["transmissibility_seat"]
    return {"peak_seat": float(peak), "seat_at_vehicle_frequency": float(at)}


@lru_cache(maxsize=16)
def _linear_bands(spectrum: str):
    """Band centres over the synthesis band and the spectrum's mean PSD in each
    band (its band integral over the width, as the FMU's record draws it):
    computed once per spectrum, not once per design."""
    from ..lab import excitation
    from ..lab.random_test import SYNTHESIS_BAND_HZ

    lo, hi = SYNTHESIS_BAND_HZ
    f = np.arange(lo + LINEAR_DF_HZ / 2, hi, LINEAR_DF_HZ)
    fun = excitation.psd_function(spectrum)
    s = excitation.band_integrals(fun, f, LINEAR_DF_HZ) / LINEAR_DF_HZ
    f.setflags(write=False)
    s.setflags(write=False)
    return f, s


def _random_linear(p: dict, spectrum: str, problem: Problem) -> dict:
    """The random-test metrics of the statistical linearisation. Peaks and
    crossings for a Gaussian response over the assessed record T: stop
    impacts = the most probable count (floor of the mean, crossings being
    rare and Poisson) of the expected outward crossings of +-beta,
    N = 2 nu0 T exp(-beta^2 / 2 sx^2) (Rice), nu0 = sv / (2 pi sx); max |travel| = Davenport's expected largest
    of 2 nu0 T peaks, sx (sqrt(2 ln n) + 0.5772 / sqrt(2 ln n)); VDV = (3 T)^(1/4) s_wk
    (E[a^4] = 3 s^4)."""
    from ..analysis import linearized
    from ..lab.random_test import default_settle_s

    f, s = _linear_bands(spectrum)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        r = linearized.random_response(p, f, s, band_edges=np.append(f - LINEAR_DF_HZ / 2, f[-1] + LINEAR_DF_HZ / 2))
    if not r.converged:
        raise RuntimeError("the statistical linearisation did not converge")
    T = problem.duration_s - default_settle_s(problem.duration_s)
    sx, sv = r.sigma_x, r.sigma_v
    nu0 = sv / (2 * math.pi * sx) if sx > 0 else 0.0
    n = max(2 * nu0 * T, math.e)
    peak = sx * (math.sqrt(2 * math.log(n)) + 0.5772 / math.sqrt(2 * math.log(n)))
    impacts = math.floor(2 * nu0 * T * math.exp(-p["beta"] ** 2 / (2 * sx ** 2))) if sx > 0 else 0
    return {"seat_value": r.seat_value, "seat_rms_wk": r.rms_seat_w, "vdv_seat": (3 * T) ** 0.25 * r.rms_seat_w,
            "seat_rms": r.rms_seat, "max_abs_travel_m": peak, "travel_rms_m": r.rms_travel,
            "stop_impacts": float(impacts)}


def _sine_linear(p: dict, problem: Problem) -> dict:
    from ..analysis import linearized

    f = np.array([*problem.frequencies_hz, problem.vehicle_frequency_hz])
    h = linearized.harmonic_response(p, f, problem.amplitude_pp)
    ts = np.asarray(h.T_seat_abs)
    return {"peak_seat": float(np.nanmax(ts[:-1])), "seat_at_vehicle_frequency": float(ts[-1])}


def _combine(problem: Problem, per_load: list[dict]) -> dict:
    """One value per metric over every load and spectrum: worst case or mean."""
    out = {}
    worst = {problem.objective: max, problem.pareto: max}  # minimised: the highest is the worst
    for c in problem.constraints:
        worst.setdefault(c.metric, c.limit.worst)  # the least margin
    for m in problem.metrics():
        values = [r[m] for r in per_load if m in r]
        if problem.combine == "mean":
            out[m] = float(np.mean(values))
        else:
            out[m] = float(worst.get(m, max)(values))
    return out


def evaluate(params: dict, problem: Problem, method: str, fmu_file: str | None = None,
             seed: int | None = None, loads=None) -> dict:
    """Metrics of one complete parameter set: ``{"per_load": [...], "combined": {...}}``,
    or ``{"error": "..."}`` when the FMU (or the linearisation) cannot run it."""
    seed = problem.seed if seed is None else seed
    loads = problem.loads if loads is None else loads
    sine = _needs_sine(problem.metrics())
    rows = []
    try:
        fmu = None
        if method == "fmu":
            fmu, params = _fmu(fmu_file, problem, params)
        for label, overrides in loads:
            p = {**params, **dict(overrides)}
            sine_m = (_sine_fmu(fmu, p, problem) if fmu else _sine_linear(p, problem)) if sine else {}
            for spectrum in problem.spectra:
                m = _random_fmu(fmu, p, spectrum, problem, seed) if fmu else _random_linear(p, spectrum, problem)
                rows.append({"load": label, "spectrum": spectrum, **m, **sine_m})
        bad = [k for r in rows for k, v in r.items() if isinstance(v, float) and not math.isfinite(v)]
        if bad:
            raise RuntimeError(f"non-finite {', '.join(sorted(set(bad)))}")
    except Exception as exc:  # a design the model cannot run is an infeasible trial, not the end of the search
        return {"error": f"{type(exc).__name__}: {exc}"}
    return {"per_load": rows, "combined": _combine(problem, rows)}


def _evaluate_trial(item: tuple, problem: Problem, fmu_file: str | None) -> dict:
    """A worker's job: an FMU trial, and the same design linearised (the screen's error)."""
    method, x = item
    p = problem.design(x)
    out = evaluate(p, problem, method, fmu_file)
    if method == "fmu" and not problem.foreign and problem.controller is None:  # our model, no controller
        lin = evaluate(p, problem, "linearized")
        out["linearized"] = lin.get("combined")
    return out


def _evaluate_params(item: tuple, problem: Problem, fmu_file: str | None) -> dict:
    """A worker's job for the robustness check: (params, seed, loads)."""
    params, seed, loads = item
    return evaluate(params, problem, "fmu", fmu_file, seed=seed, loads=loads)


# -- the search --------------------------------------------------------------------------------


@dataclass
class Trial:
    number: int
    stage: str        # "screen" (linearised) or "fmu"
    x: dict
    result: dict      # evaluate()'s

    @property
    def ok(self) -> bool:
        return "error" not in self.result

    def value(self, metric: str) -> float:
        return self.result["combined"][metric] if self.ok else math.nan

    def violation(self, problem: Problem) -> float:
        if not self.ok:
            return math.inf
        return sum(c.violation(self.value(c.metric)) for c in problem.constraints)

    def feasible(self, problem: Problem) -> bool:
        return self.ok and self.violation(problem) == 0.0


def _sampler(problem: Problem, seed: int):
    """Seeded; constraints come with each told trial (Trial.set_constraint, Optuna >= 5)."""
    import optuna

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        if problem.pareto:
            return optuna.samplers.NSGAIISampler(population_size=BATCH, seed=seed)
        return optuna.samplers.TPESampler(seed=seed, multivariate=True, n_startup_trials=2 * BATCH,
                                          constant_liar=True)


def _study(problem: Problem, seed: int):
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    directions = ["minimize", "minimize"] if problem.pareto else ["minimize"]
    return optuna.create_study(directions=directions, sampler=_sampler(problem, seed))


def search(problem: Problem, n_trials: int, method: str, run_batch, seed: int, enqueue=(),
           first_number: int = 0, progress=None) -> list[Trial]:
    """``n_trials`` trials by ask/tell in batches of BATCH: ``run_batch([(method, x), ...])``
    returns evaluate()'s results in order. ``enqueue``: designs asked first."""
    import optuna

    study = _study(problem, seed)
    dists = {f.name: optuna.distributions.FloatDistribution(f.lo, f.hi) for f in problem.free}
    for x in enqueue:
        study.enqueue_trial(dict(x))
    trials = []
    while len(trials) < n_trials:
        asked = [study.ask(dists) for _ in range(min(BATCH, n_trials - len(trials)))]
        xs = [{f.name: float(t.params[f.name]) for f in problem.free} for t in asked]
        results = run_batch([(method, x) for x in xs], [first_number + len(trials) + i for i in range(len(xs))])
        for t, x, res in zip(asked, xs, results):
            tr = Trial(first_number + len(trials), method if method == "fmu" else "screen", x, res)
            trials.append(tr)
            if not tr.ok:
                study.tell(t, state=optuna.trial.TrialState.FAIL)
                continue
            for i, c in enumerate(problem.constraints):  # <= 0: met (Optuna's convention)
                t.set_constraint(f"{i}: {c.text()}", c.violation(tr.value(c.metric)))
            values = [tr.value(problem.objective)] + ([tr.value(problem.pareto)] if problem.pareto else [])
            study.tell(t, values)
        if progress is not None:
            progress(len(xs))
    return trials


def best_trial(trials: list[Trial], problem: Problem) -> Trial | None:
    """The feasible trial of lowest objective; none feasible: the least violating (ties: lower objective)."""
    ok = [t for t in trials if t.ok]
    if not ok:
        return None
    feasible = [t for t in ok if t.feasible(problem)]
    if feasible:
        return min(feasible, key=lambda t: (t.value(problem.objective), t.number))
    return min(ok, key=lambda t: (t.violation(problem), t.value(problem.objective), t.number))


def pareto_front(trials: list[Trial], problem: Problem) -> list[Trial]:
    """Feasible trials no other feasible trial beats in both objective and the second metric."""
    pts = [t for t in trials if t.feasible(problem)]
    a, b = problem.objective, problem.pareto

    def dominated(t):
        return any(o.value(a) <= t.value(a) and o.value(b) <= t.value(b) and
                   (o.value(a) < t.value(a) or o.value(b) < t.value(b)) for o in pts)

    return sorted((t for t in pts if not dominated(t)), key=lambda t: (t.value(b), t.number))


def _screen_picks(screen: list[Trial], problem: Problem, n: int) -> list[dict]:
    """The screen's best ``n`` distinct designs: feasible by objective (Pareto: the
    front by the second metric), then the least violating."""
    ok = [t for t in screen if t.ok]
    if problem.pareto:
        front = pareto_front(ok, problem)
        ranked = front + sorted((t for t in ok if t not in front), key=lambda t: (t.violation(problem), t.number))
    else:
        ranked = sorted(ok, key=lambda t: (t.violation(problem), t.value(problem.objective), t.number))
    picks = []
    for t in ranked:
        if t.x not in picks:
            picks.append(t.x)
        if len(picks) == n:
            break
    return picks


def screen_error(trials: list[Trial], problem: Problem) -> dict:
    """Linearised against FMU on the FMU trials, per metric: relative error
    (linearised / FMU - 1) median and largest in size; stop impacts as counts."""
    out = {}
    pairs = [(t.result["combined"], t.result.get("linearized")) for t in trials if t.ok and t.result.get("linearized")]
    for m in problem.metrics():
        if m == "stop_impacts":
            d = [lin[m] - fmu[m] for fmu, lin in pairs]
            key = "difference"
        else:
            d = [lin[m] / fmu[m] - 1 for fmu, lin in pairs if fmu[m] != 0]
            key = "relative_error"
        if d:
            a = np.abs(d)
            out[m] = {f"median_abs_{key}": float(np.median(a)), f"max_abs_{key}": float(a.max()),
                      "candidates": len(d)}
    return out


# -- the whole run -------------------------------------------------------------------------------


@dataclass
class OptimizeResult:
    problem: Problem
    trials: list            # every Trial, screen then FMU
    best: Trial | None
    feasible: bool
    baseline: dict          # evaluate() of the base parameters (FMU)
    pareto: list = field(default_factory=list)
    robustness: dict = field(default_factory=dict)
    screen: dict = field(default_factory=dict)
    wall_time_s: float = 0.0
    evaluations: dict = field(default_factory=dict)
    curves: dict = field(default_factory=dict)  # transmissibility and PSD of the best and the baseline
    warnings: list = field(default_factory=list)


def _key(label) -> str:
    return str(label)



def run_identity(problem: Problem, trials: int, screen_trials: int, robust_seeds: int) -> dict:
    """Everything that decides an optimisation's trials, for its checkpoint's
    fingerprint: the problem (another FMU and a controller FMU by their
    checksums too), the trial counts, the batch and Optuna's version."""
    from dataclasses import asdict

    import optuna

    from ..fmu.mapping import file_sha256

    identity = {k: v for k, v in asdict(problem).items() if k != "mapping" or v is not None}
    if problem.mapping is not None:  # another FMU: its trials are not ours
        identity["mapping"] = {"path": problem.mapping.path, "sha256": file_sha256(problem.mapping.path)}
    if problem.controller is not None:  # a changed controller FMU: not the same trials
        identity["controller"] = {**identity["controller"], "sha256": file_sha256(problem.controller.path)}
    return {"problem": identity, "trials": trials, "screen_trials": screen_trials, "robust_seeds": robust_seeds,
            "batch": BATCH, "optuna": optuna.__version__}


def optimize(problem: Problem, trials: int = 48, screen_trials: int = 200, workers: int | None = 1,
             scheduler: str | None = None, checkpoint=None, robust_seeds: int = 3, light_heavy: bool = True,
             curves: bool = True, progress: bool = False, client=None) -> OptimizeResult:
    """Screen on the linearisation (``screen_trials``, in this process), then
    ``trials`` FMU trials warm-started by the screen's best designs, then the
    robustness check; the FMU runs on ``workers`` (1: in this process), a
    Dask ``scheduler`` or an open dask.distributed ``client``. ``checkpoint``: seatfmu.results.Checkpoint that keeps
    every finished FMU evaluation (a resumed run repeats the same asks and
    takes the kept results)."""
    from ..report import progress_bar

    if problem.controller is not None and scheduler is None and client is None \
            and not Path(problem.controller.path).is_dir():
        # one unpacked copy of the controller for every local worker (a forked worker could not remove one of
        # its own); the result names the problem as given
        from dataclasses import replace

        from ..fmu.closed_loop import unpacked

        with unpacked(problem.controller) as local:
            result = optimize(replace(problem, controller=local), trials, screen_trials, workers, scheduler,
                              checkpoint, robust_seeds, light_heavy, curves, progress, client)
        return replace(result, problem=problem)
    t0 = time.perf_counter()
    counts = {"screen": 0, "fmu": 0, "fmu_resumed": 0, "robustness": 0}
    result_warnings = []

    screen: list[Trial] = []
    if screen_trials > 0 and problem.foreign:
        result_warnings.append(f"no linearised screen: the equivalent linearisation is this project's model, not "
                               f"{Path(problem.mapping.path).name}'s; every trial ran on the FMU")
        screen_trials = 0
    if screen_trials > 0 and problem.controller is not None:
        result_warnings.append("no linearised screen: the equivalent linearisation has no controller in its loop; "
                               "every trial ran on the FMU")
        screen_trials = 0
    if screen_trials > 0:
        def run_screen(items, numbers):
            counts["screen"] += len(items)
            return [_evaluate_trial(it, problem, None) for it in items]

        screen = search(problem, screen_trials, "linearized", run_screen, problem.seed)
    picks = _screen_picks(screen, problem, BATCH) if screen else []

    with Executor(workers, scheduler=scheduler, client=client, inline=(workers == 1),
                  mapping=problem.mapping) as pool:
        def cached_map(fn, keyed_items):
            """pool.map over the items the checkpoint does not hold, in item order."""
            out = [checkpoint.get(_key(k)) if checkpoint is not None else None for k, _ in keyed_items]
            todo = [i for i, r in enumerate(out) if r is None]
            fresh = pool.map(fn, [keyed_items[i][1] for i in todo], problem, pool.fmu_file) if todo else []
            for i, r in zip(todo, fresh):
                out[i] = r
                if checkpoint is not None:
                    checkpoint.put(_key(keyed_items[i][0]), r)
            return out, len(keyed_items) - len(todo)

        def run_fmu(items, numbers):
            out, kept = cached_map(_evaluate_trial, [(f"fmu-{n}", it) for n, it in zip(numbers, items)])
            counts["fmu"] += len(items) - kept
            counts["fmu_resumed"] += kept
            return out

        (baseline,), _ = cached_map(_evaluate_params, [("baseline", (problem.base, problem.seed, problem.loads))])
        if "error" in baseline:
            raise RuntimeError(f"the baseline design cannot be evaluated: {baseline['error']}")
        with progress_bar(trials, "optimize", "trial", progress) as bar:
            fmu_trials = search(problem, trials, "fmu", run_fmu, problem.seed + 1, enqueue=picks,
                                first_number=len(screen), progress=bar.update)
        best = best_trial(fmu_trials, problem)
        if best is None:
            raise RuntimeError("no FMU trial could be evaluated: " + fmu_trials[0].result["error"])
        feasible = best.feasible(problem)
        front = pareto_front(fmu_trials, problem) if problem.pareto else []
        err = screen_error(fmu_trials, problem)
        obj_err = err.get(problem.objective, {}).get("median_abs_relative_error")
        if screen and obj_err is not None and obj_err > SCREEN_TOLERANCE:
            result_warnings.append(f"the linearised screen's {problem.objective} is off the FMU's by "
                                   f"{100 * obj_err:.0f} % (median) on these candidates: its warm start may "
                                   "mislead; try screen_trials 0 (--screen-trials 0)")
        robustness = {}
        if robust_seeds > 0 or (light_heavy and light_heavy_loads(problem.base)):
            robustness = _robustness(problem, best, cached_map, robust_seeds, light_heavy)
            counts["robustness"] = robustness.pop("_evaluations")
        extra = _curves(problem, best, pool, cached_map) if curves else {}
    counts["fmu_total"] = counts["fmu"] + counts["fmu_resumed"] + 1
    return OptimizeResult(problem, screen + fmu_trials, best, feasible, baseline, front, robustness,
                          {"trials": len(screen), "picks": len(picks), "error_vs_fmu": err},
                          time.perf_counter() - t0, counts, extra, result_warnings)


def _robustness(problem: Problem, best: Trial, cached_map, n_seeds: int, light_heavy: bool) -> dict:
    """The best design and the baseline with other seeds and the light/heavy loads."""
    seeds = [problem.seed + 1000 + i for i in range(n_seeds)]
    cases = [(f"seed {s}", s, problem.loads) for s in seeds]
    if light_heavy:
        cases += [(label, problem.seed, ((label, overrides),)) for label, overrides in light_heavy_loads(problem.base)]
    best_p = problem.design(best.x)
    items = []
    for label, seed, loads in cases:
        items.append((f"robust-best-{label}", (best_p, seed, loads)))
        items.append((f"robust-baseline-{label}", (problem.base, seed, loads)))
    results, _ = cached_map(_evaluate_params, items)
    rows = []
    for (label, seed, _), b, base in zip(cases, results[0::2], results[1::2]):
        row = {"case": label, "seed": seed}
        for who, r in (("best", b), ("baseline", base)):
            if "error" in r:
                row[f"{who}_error"] = r["error"]
                continue
            for m in problem.metrics():  # the objective, then each constrained metric
                row[f"{who}_{m}"] = r["combined"][m]
            row[f"{who}_violations"] = [c.text() for c in problem.constraints if not c.holds(r["combined"][c.metric])]
        rows.append(row)
    obj = problem.objective
    seed_rows = [r for r in rows if r["case"].startswith("seed ") and f"best_{obj}" in r and f"baseline_{obj}" in r]
    values = [r[f"best_{obj}"] for r in seed_rows]
    wins = [r[f"best_{obj}"] < r[f"baseline_{obj}"] for r in seed_rows]
    gains = [1 - r[f"best_{obj}"] / r[f"baseline_{obj}"] for r in seed_rows]
    out = {
        "cases": rows,
        "seeds": seeds,
        "objective_spread": {"min": min(values), "max": max(values), "std": float(np.std(values))} if values else {},
        "gain_pct_over_seeds": {"min": 100 * min(gains), "max": 100 * max(gains)} if gains else {},
        "wins_on_every_seed": bool(all(wins)) if wins else None,
        "constraints_hold_everywhere": all(not r.get("best_violations") and "best_error" not in r for r in rows),
        "_evaluations": len(items),
    }
    out["flag"] = "" if (not wins or all(wins)) else \
        f"the best design beats the baseline on the optimisation's seed but not on seeds " \
        f"{[s for s, w in zip(seeds, wins) if not w]}: its gain is within the record's random spread"
    return out


def _curve_job(item: tuple, problem: Problem, fmu_file: str) -> dict:
    """Transmissibility (FMU sine runs) and seat PSD of one design, first load and spectrum."""
    from ..lab.random_test import random_test
    from ..lab.sweep import run_frequency

    params, freqs = item
    fmu, params = _fmu(fmu_file, problem, params)
    p = {**params, **dict(problem.loads[0][1])}
    t = [run_frequency(fmu, p, f, problem.amplitude_pp)["transmissibility_seat"] for f in freqs]
    r = random_test(p, problem.spectra[0], duration=problem.duration_s, seed=problem.seed, fmu=fmu)
    return {"frequency_hz": list(freqs), "transmissibility_seat": t,
            "psd_frequency_hz": r.psd["frequency_hz"].tolist(), "psd_seat": r.psd["seat"].tolist(),
            "psd_floor": r.psd["floor"].tolist()}


def _curves(problem: Problem, best: Trial, pool, cached_map) -> dict:
    freqs = frequency_grid(0.5, 8.0, 0.25)
    (b, base), _ = cached_map(_curve_job, [("curves-best", (problem.design(best.x), freqs)),
                                           ("curves-baseline", (problem.base, freqs))])
    return {"best": b, "baseline": base}


# -- output -------------------------------------------------------------------------------------

OPTIMIZE_FILES = ("optimum.json", "best.ssv", "trials.csv", "pareto.csv", "convergence.png", "pareto.png",
                  "best_vs_baseline.png", "robustness.csv")


def _constraint_table(problem: Problem, combined: dict) -> list[dict]:
    return [{"constraint": c.text(), "value": combined[c.metric], "margin": c.margin(combined[c.metric]),
             "met": c.holds(combined[c.metric])} for c in problem.constraints]


def summary(res: OptimizeResult) -> dict:
    p = res.problem
    b = res.best
    base = res.baseline["combined"]
    out = {
        "feasible": res.feasible,
        "status": "optimum" if res.feasible else "infeasible: no design met every constraint; best is the "
                                                 "least-violating design",
        "objective": p.objective,
        "best": {"trial": b.number, "parameters": b.x, "objective": b.value(p.objective),
                 "metrics": b.result["combined"], "constraints": _constraint_table(p, b.result["combined"]),
                 "violation": b.violation(p), "per_load": b.result["per_load"]},
        "baseline": {"parameters": {f.name: p.base[f.name] for f in p.free}, "objective": base[p.objective],
                     "metrics": base, "constraints": _constraint_table(p, base),
                     "per_load": res.baseline["per_load"]},
        "gain_pct": 100 * (1 - b.value(p.objective) / base[p.objective]),
        "problem": {"free": [asdict(f) for f in p.free], "constraints": [c.text() for c in p.constraints],
                    "spectra": list(p.spectra), "loads": [{"name": n, "parameters": dict(o)} for n, o in p.loads],
                    "combine": p.combine, "duration_s": p.duration_s, "seed": p.seed,
                    "amplitude_pp_m": p.amplitude_pp, "vehicle_frequency_hz": p.vehicle_frequency_hz,
                    "pareto": p.pareto, "batch": BATCH},
        "evaluations": res.evaluations,
        "screen": res.screen,
        "robustness": res.robustness,
        "pareto": [{"trial": t.number, "parameters": t.x, p.objective: t.value(p.objective),
                    p.pareto: t.value(p.pareto)} for t in res.pareto],
        "warnings": res.warnings,
        "wall_time_s": res.wall_time_s,
    }
    return out


def _trial_rows(res: OptimizeResult) -> tuple[list[dict], list[str]]:
    p = res.problem
    metrics = list(p.metrics())
    rows = []
    for t in res.trials:
        row = {"trial": t.number, "stage": t.stage, **t.x}
        for m in metrics:
            row[m] = t.value(m)
        lin = t.result.get("linearized") or {}  # the FMU trials' screen values (the screen's are its own)
        for m in metrics:
            row[f"{m}_linearized"] = lin.get(m)
        row["feasible"] = t.feasible(p)
        row["violation"] = t.violation(p)
        row["error"] = t.result.get("error", "")
        rows.append(row)
    cols = ["trial", "stage", *(f.name for f in p.free), *metrics, *(f"{m}_linearized" for m in metrics),
            "feasible", "violation", "error"]
    return rows, cols


def plot_convergence(res: OptimizeResult, path) -> None:
    from ..report import pyplot, save_figure

    plt = pyplot()
    p = res.problem
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for stage, colour in (("screen", "0.7"), ("fmu", "C0")):
        sel = [t for t in res.trials if t.stage == stage and t.ok]
        ok = [t for t in sel if t.feasible(p)]
        bad = [t for t in sel if not t.feasible(p)]
        label = "linearised screen" if stage == "screen" else "FMU trial"
        ax.plot([t.number for t in ok], [t.value(p.objective) for t in ok], "o", ms=3, color=colour,
                label=f"{label}, feasible")
        ax.plot([t.number for t in bad], [t.value(p.objective) for t in bad], "x", ms=3, color=colour,
                label=f"{label}, infeasible")
    fmu = [t for t in res.trials if t.stage == "fmu"]
    best, run = [], math.inf
    for t in fmu:
        if t.feasible(p):
            run = min(run, t.value(p.objective))
        best.append(run)
    ax.step([t.number for t in fmu], best, where="post", color="C3", label="best feasible (FMU)")
    ax.axhline(res.baseline["combined"][p.objective], color="k", ls="--", lw=1, label="baseline (FMU)")
    ax.set_xlabel("trial")
    ax.set_ylabel(p.objective)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    save_figure(fig, path, "Convergence")


def plot_pareto(res: OptimizeResult, path) -> None:
    from ..report import pyplot, save_figure

    plt = pyplot()
    p = res.problem
    fig, ax = plt.subplots(figsize=(7, 5))
    fmu = [t for t in res.trials if t.stage == "fmu" and t.ok]
    ax.plot([t.value(p.pareto) for t in fmu if t.feasible(p)], [t.value(p.objective) for t in fmu if t.feasible(p)],
            "o", ms=3, color="0.6", label="feasible FMU trials")
    ax.plot([t.value(p.pareto) for t in fmu if not t.feasible(p)],
            [t.value(p.objective) for t in fmu if not t.feasible(p)], "x", ms=3, color="0.8", label="infeasible")
    ax.plot([t.value(p.pareto) for t in res.pareto], [t.value(p.objective) for t in res.pareto], "o-", color="C0",
            label="Pareto front (FMU)")
    base = res.baseline["combined"]
    ax.plot([base[p.pareto]], [base[p.objective]], "*", ms=14, color="C3", label="baseline")
    ax.set_xlabel(p.pareto)
    ax.set_ylabel(p.objective)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    save_figure(fig, path, "Pareto front")


def plot_best_vs_baseline(res: OptimizeResult, path) -> None:
    from ..report import pyplot, save_figure

    plt = pyplot()
    p = res.problem
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.5))
    for who, style in (("baseline", "k--"), ("best", "C0-")):
        c = res.curves[who]
        a1.plot(c["frequency_hz"], c["transmissibility_seat"], style, label=who)
        a2.semilogy(c["psd_frequency_hz"], c["psd_seat"], style, label=f"seat, {who}")
    c = res.curves["baseline"]
    a2.semilogy(c["psd_frequency_hz"], c["psd_floor"], color="0.6", lw=0.8, label="floor")
    a1.set_xlabel("frequency (Hz)")
    a1.set_ylabel("seat transmissibility")
    a1.set_title(f"sine {1000 * p.amplitude_pp:g} mm p-p, {p.loads[0][0]} load")
    a2.set_xlabel("frequency (Hz)")
    a2.set_ylabel("PSD ((m/s²)²/Hz)")
    a2.set_xlim(0, 10)
    top = max(max(res.curves[w]["psd_seat"]) for w in ("best", "baseline"))
    a2.set_ylim(top * 1e-6, top * 3)  # the floor PSD falls by orders of magnitude outside its band
    a2.set_title(f"{p.spectra[0]}, seed {p.seed}")
    for a in (a1, a2):
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    save_figure(fig, path, "Best design against the baseline (FMU)")


def write_optimize(res: OptimizeResult, out_dir) -> dict:
    """optimum.json, best.ssv, trials.csv, pareto.csv (with a Pareto metric),
    robustness.csv and the plots, written whole or not at all (seatfmu.results)."""
    from .. import report, results
    from ..fmu import ssv
    from ..fmu.closed_loop import split_parameters

    p = res.problem

    def files(out):
        written = {"optimum": report.write_json(out / "optimum.json", summary(res))}
        status = "optimum" if res.feasible else "least-violating design (no design met every constraint)"
        # the seat's parameters (a controller's best ones are in optimum.json, controller.NAME)
        written["best"] = ssv.write(out / "best.ssv", split_parameters(p.design(res.best.x))[0], name="best",
                                    fmu=p.mapping.path if p.foreign else None,
                                    description=f"seatfmu optimize: {status} for {p.objective} "
                                                f"({', '.join(c.text() for c in p.constraints) or 'no constraints'})")
        rows, cols = _trial_rows(res)
        written["trials"] = report.write_csv(out / "trials.csv", rows, cols)
        if res.robustness.get("cases"):
            written["robustness"] = report.write_csv(out / "robustness.csv", [
                {**r, **{k: "; ".join(v) for k, v in r.items() if isinstance(v, list)}}
                for r in res.robustness["cases"]])
        plot_convergence(res, out / "convergence.png")
        written["convergence"] = out / "convergence.png"
        if p.pareto:
            written["pareto"] = report.write_csv(out / "pareto.csv", [
                {"trial": t.number, **t.x, p.objective: t.value(p.objective), p.pareto: t.value(p.pareto)}
                for t in res.pareto], ["trial", *(f.name for f in p.free), p.objective, p.pareto])
            plot_pareto(res, out / "pareto.png")
            written["pareto_plot"] = out / "pareto.png"
        if res.curves:
            plot_best_vs_baseline(res, out / "best_vs_baseline.png")
            written["best_vs_baseline"] = out / "best_vs_baseline.png"
        return written

    return results.write(out_dir, "optimize", files, known=OPTIMIZE_FILES)
