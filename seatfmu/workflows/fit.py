"""Parameter identification: a seat's FMU parameters from its measurements
(``seatfmu fit``).

Data: sweep points or a time record (seatfmu.lab.measurements). The free
parameters are fitted by bounded nonlinear least squares
(``scipy.optimize.least_squares``, trust-region reflective) in the scaled
coordinates ``x = log(p / p_base)``: every parameter moves in relative terms
and the bounds stay bounds.

Residuals (one scale for all: a residual of 0.01 is a 1 % error):

- ``log(T_model) - log(T_measured)`` at every point (natural log of the
  transmissibility magnitude);
- where a point gives ``phase_deg``: the phase difference in radians,
  wrapped to (-pi, pi] (the imaginary part of ``log(H_model / H_measured)``),
  times ``FitSettings.phase_weight``;
- for a ``peak`` point also ``log(f_peak_model / f_measured)`` times
  ``peak_frequency_weight``: the frequency where the curve peaks is data too.

A ``peak`` point's model value is the peak of the model's curve near the
measured frequency: the top of a cubic spline, in log frequency and log
transmissibility, through the model on a grid of frequencies around it (on
the FMU a stencil of 5 frequencies 6 % apart, widened by one frequency at a
time while the highest is at its edge, at most 6 times each way; on the
linearisation 41 frequencies over a factor of 1.65 either way).

Stages (``FitSettings``):

1. on the equivalent linearisation (seatfmu.analysis.linearized.harmonic_response,
   a few milliseconds an evaluation) from the base values and from
   ``starts`` points of a seeded Latin hypercube over the log bounds; the
   best of these goes on to
2. the FMU in the time domain (seatfmu.lab.sweep.run_frequency, one run per
   frequency and amplitude, run on the workers of seatfmu.lab.executor);
   its Jacobian by forward differences of ``fd_step`` in ``x`` (central
   ones for the statistics at the optimum), all the perturbed parameter
   sets of one Jacobian run as one batch in parallel.
   Without the linearised stage the FMU stage runs from every start.

The final residual is always the FMU's. Time records skip the linearised
stage (the FMU is driven by the measured floor acceleration, and the H1
transmissibility estimated from its output is compared with that of the
record, weighted by the coherence).

Statistics, at the optimum, from the Jacobian ``J`` of the stage that gave
it (the FMU's unless its refinement is off): ``s^2 = SSR / (m - p)``,
``cov = s^2 (J^T J)^-1`` in the parameters' own units, 95 % intervals
``value +- t(0.975, m - p) * stderr``. A parameter the residuals do not
depend on (``J^T J`` singular along it) or whose interval covers its whole
bounded range is reported "not determined by these data"; a pair with
``|correlation| > 0.95`` is named. These linear intervals are checked along
the worst-determined direction (:func:`linearity_check`), and each
parameter gets a profile interval beside them (:func:`profile_interval`,
``ci95_profile``), which follows a curved valley.

No stage evaluates the model outside the bounds (``_Problem.inside``
refuses it). An evaluation that fails (an FMU error, a step discarded after
its retries, the step budget, NaN) is a :class:`Failure`, not an exception:
NaN residuals, from which the optimiser steps back; the fit reports each in
``failures``.

:func:`suggest` proposes the measurements that would most shrink the
parameter uncertainty (D-optimal on the FMU Jacobian at the fitted values).

Every FMU evaluation (a parameter vector: the model at all points) can be
kept in a seatfmu.results.Checkpoint: the fit is deterministic, so a resumed
fit retraces the same path and finds each evaluation already done.
"""

from __future__ import annotations

import json
import math
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from ..errors import UsageError
from ..lab.measurements import SweepPoints, TimeRecord
from ..lab.sweep import suspension_source


class FitError(UsageError, ValueError):
    """A fit that cannot be set up (free names, bounds, too few data); one line."""


@dataclass(frozen=True)
class FitSettings:
    """How a fit is done; every knob with its default."""

    starts: int = 8  # Latin hypercube starts (besides the base values)
    seed: int = 0  # of the Latin hypercube
    linearized: bool = True  # stage 1 on the equivalent linearisation (sweep points only)
    fmu: bool = True  # stage 2: refine on the FMU
    max_evaluations: int = 40  # residual evaluations per least-squares run on the FMU (Jacobians not counted)
    max_evaluations_linearized: int = 300  # the same, per run on the linearisation
    # The sweep takes the suspension's transmissibility from the travel (smooth),
    # not from the sampled a_suspension, whose jumps of 2 FCD / ms at each travel
    # reversal made it jump whenever a reversal crossed a sample (up to 1 % in
    # log T at 200 samples a cycle: 800 were needed then). A 5 % step in log(p)
    # keeps what noise is left (the steadiness, steady_tol) small against the
    # derivatives (0.2-1); the statistics' Jacobian is central (truncation
    # error second order in the step). Checked against a reference Jacobian
    # (3200 samples a cycle, central, 2 %) at the recovery example's truth:
    # stderr within 1.4 % at 200 samples (docs/fit.md, section 5).
    samples_per_cycle: int = 200  # of every FMU sweep run of the fit (SweepSettings.samples_per_cycle)
    fd_step: float = 0.05  # finite-difference step of the FMU Jacobian, in log(p): 5 %
    profile: bool = True  # profile 95 % intervals (ci95_profile) beside the linear ones: 10-15 FMU evaluations each
    steady_tol: float = 1e-4  # a sweep run's steadiness (SweepSettings.steady_tol): well below fd_step's effect
    phase_weight: float = 1.0  # a phase residual in radians counts as much as a log-magnitude one
    peak_frequency_weight: float = 1.0  # log(f_peak) residual of a peak point (0: the value alone)
    curve_points: int = 30  # frequencies per amplitude of the curves in fit.png (FMU runs)
    runs_per_task: int = 8  # FMU runs handed to a worker at a time (a run takes milliseconds)
    # time records
    band_hz: tuple[float, float] = (0.5, 10.0)  # where the H1 transmissibility is fitted
    nperseg: int | None = None  # Welch segment length (None: measurements.h1_transmissibility's default)
    settle_s: float = 5.0  # the start of a record left out (the model starts at rest)


CORRELATION_LIMIT = 0.95
_RANK_TOL = 1e-8  # singular value of J (log scale), relative to the largest, below which J^T J is singular

# Physical ranges (lo, hi) of the parameters a fit is usually asked to free,
# narrower than the model description's min 0 / no max. lo > 0 always: the fit
# works in log(p), and a parameter at 0 (no friction, no damper) is a
# different seat, to be set, not fitted.
PHYSICAL_RANGES = {
    # suspension natural frequency sqrt(K1A / m) about 0.3-5 Hz for 40-150 kg on it
    "K1A": (300.0, 60000.0),
    # bump-stop rates: soft buffers to steel stops
    "K1B_ext": (1000.0, 1e6), "K1B_comp": (1000.0, 1e6),
    # axial damper rates: almost none to a damper that locks the seat up to several Hz
    "C1A": (10.0, 20000.0), "C1B": (10.0, 20000.0),
    "Vs": (1e-3, 1.0),  # bleed/blow-off transition: a few mm/s to a damper that never blows off
    # linkage friction: well greased to most of a driver's weight
    "FCD": (0.1, 500.0),
    # cushion: soft foam on 40-150 kg (about 2 Hz) to a hard seat pan (about 25 Hz)
    "Kc": (5000.0, 1e6), "Cc": (1.0, 10000.0),
    "ms": (1.0, 100.0),  # suspended seat frame: a light pan to a heavy air-suspended seat
}
RANGE_FACTOR = 10.0  # any other Real parameter: a factor of 10 either way of its base value


def default_bounds(name: str, base_value: float, fmu=None) -> tuple[float, float]:
    """The physical range a free parameter is fitted in: the table above
    (else a factor of 10 about the base value), always including the base
    value (a factor of 2 around it), within the model description's min/max
    (``fmu``: another seat FMU's file, whose parameters take the factor of 10)."""
    from ..fmu.parameters import REAL_TYPES, bounds, unknown_hint, variables

    v = variables(fmu).get(name)
    if v is None:
        raise FitError(f"{name}: not a parameter of the FMU; {unknown_hint(name, variables(fmu))}", key=name)
    if v.type not in REAL_TYPES:
        raise FitError(f"{name}: only Real parameters can be fitted, {name} is {v.type}", key=name)
    base_value = float(base_value)
    if name in PHYSICAL_RANGES and fmu is None:
        lo, hi = PHYSICAL_RANGES[name]
    elif base_value > 0:
        lo, hi = base_value / RANGE_FACTOR, base_value * RANGE_FACTOR
    else:
        raise FitError(f"{name}: base value {base_value:g} is not positive: give bounds ({name}=lo:hi, lo > 0)",
                       key=name)
    if base_value > 0:
        lo, hi = min(lo, base_value / 2.0), max(hi, base_value * 2.0)
    mlo, mhi = bounds(name, fmu)
    lo, hi = max(lo, mlo), min(hi, mhi)
    if lo <= 0:  # a model minimum of 0 is allowed by the FMU but not in log(p)
        lo = hi / 1e6
    return lo, hi


def check_free(base: dict, free: dict, fmu=None) -> dict[str, tuple[float, float]]:
    """{name: (lo, hi)} of the free parameters ({name: (lo, hi) or None},
    seatfmu.fmu.parameters.check_free; ``fmu``: another seat FMU's file), the
    defaults filled in; FitError for bounds the fit cannot work in (lo <= 0)."""
    from ..fmu.parameters import check_free as checked

    if not free:
        raise FitError("no parameter to fit")
    out = {}
    for name, given in checked(free, fmu).items():
        if given is None:
            out[name] = default_bounds(name, base[name], fmu)
            continue
        lo, hi = given
        if lo <= 0:
            raise FitError(f"{name}={lo:g}:{hi:g}: need lo > 0 (the fit works in log of the parameter)", key=name)
        out[name] = (lo, hi)
    return out


# -- the model at the points ---------------------------------------------------

_FMU_STEP = 0.06  # log-frequency spacing of the FMU stencil around a peak point
_FMU_HALF, _FMU_EXTEND = 2, 6
_LIN_GRID = np.linspace(-0.5, 0.5, 41)  # log-frequency grid of the linearisation around a peak point


def _curve_peak(logf: np.ndarray, logt: np.ndarray) -> tuple[float, float]:
    """(log f, log T) of the top of the cubic spline through the samples (in
    log f and log T), found on a grid of 400 intervals and refined by the
    parabola through the grid's highest value and its neighbours: it moves
    continuously with the samples (a parabola through the three highest
    samples jumps when the highest changes). At an end: that end."""
    from scipy.interpolate import CubicSpline

    x = np.linspace(logf[0], logf[-1], 401)
    y = CubicSpline(logf, logt)(x)
    i = int(np.argmax(y))
    if i == 0 or i == len(x) - 1:
        return float(x[i]), float(y[i])
    a, b, c = np.polyfit(x[i - 1:i + 2] - x[i], y[i - 1:i + 2], 2)
    if a >= 0:
        return float(x[i]), float(y[i])
    return float(x[i] - b / (2 * a)), float(c - b * b / (4 * a))


@dataclass
class _Values:
    """The model at every point: magnitude, phase (rad; NaN at a peak point),
    peak frequency (Hz; NaN at an ``at`` point); FMU runs made, not settled."""

    magnitude: np.ndarray
    phase: np.ndarray
    peak_hz: np.ndarray
    runs: int = 0
    unsettled: int = 0

    def to_json(self):
        return [self.magnitude.tolist(), self.phase.tolist(), self.peak_hz.tolist(), self.runs, self.unsettled]

    @classmethod
    def from_json(cls, v):
        return cls(np.array(v[0], float), np.array(v[1], float), np.array(v[2], float), v[3], v[4])



@dataclass
class Failure:
    """An evaluation of the model that gave no values: the FMU returned an
    error or discarded a step after its retries, hit its step budget, or
    its state or output became NaN; ``error`` says which and where (the
    run's frequency and amplitude, or the record)."""

    error: str
    runs: int = 0

    def to_json(self):
        return {"failure": self.error, "runs": self.runs}


def _from_checkpoint(held, record: bool):
    if isinstance(held, dict) and "failure" in held:
        return Failure(held["failure"], held.get("runs", 0))
    return np.array(held) if record else _Values.from_json(held)


def _linear_values(params: dict, pts: SweepPoints) -> _Values:
    return _linear_values_sets([params], pts)[0]


def _linear_values_sets(param_sets: list, pts: SweepPoints) -> list:
    """The linearisation at every point for several parameter sets, in one
    vectorised solve (linearized.harmonic_responses); each (frequency,
    amplitude) once, whichever quantities ask for it. A set the
    linearisation refuses gives a Failure (the others are solved without it)."""
    from ..analysis.linearized import harmonic_responses

    is_peak = np.array([p == "peak" for p in pts.point])
    freqs, amps = [pts.frequency_hz[~is_peak]], [pts.amplitude_pp_m[~is_peak]]
    for j in np.flatnonzero(is_peak):
        freqs.append(pts.frequency_hz[j] * np.exp(_LIN_GRID))
        amps.append(np.full(len(_LIN_GRID), pts.amplitude_pp_m[j]))
    # the seat and the suspension at one frequency and amplitude are one solve
    pairs, where = np.unique(np.column_stack([np.concatenate(freqs), np.concatenate(amps)]), axis=0,
                             return_inverse=True)
    where = where.ravel()
    try:
        responses = harmonic_responses(param_sets, pairs[:, 0], pairs[:, 1])
    except (ArithmeticError, ValueError, np.linalg.LinAlgError):
        if len(param_sets) == 1:
            responses = [None]
        else:  # one set spoils the batch: each on its own, to say which
            return [v for p in param_sets for v in _linear_values_sets([p], pts)]
    out = []
    for params, h in zip(param_sets, responses):
        if h is None:
            try:
                harmonic_responses([params], pairs[:, 0], pairs[:, 1])
            except (ArithmeticError, ValueError, np.linalg.LinAlgError) as exc:
                out.append(Failure(f"the linearisation: {exc}"))
                continue
        seat, susp = np.asarray(h.T_seat)[where], np.asarray(h.T_suspension)[where]
        out.append(_values_at(pts, is_peak, seat, susp))
    return out


def _values_at(pts: SweepPoints, is_peak, seat, susp) -> _Values:
    """_Values of the points from the linearisation's seat and suspension
    transmissibilities at the non-peak points, then each peak's grid."""
    n = pts.n
    mag, phase, peak = np.full(n, np.nan), np.full(n, np.nan), np.full(n, np.nan)
    at = np.flatnonzero(~is_peak)
    is_seat = np.array([q == "seat" for q in pts.quantity])
    t = np.where(is_seat[at], seat[:at.size], susp[:at.size])
    mag[at], phase[at] = np.abs(t), np.angle(t)
    k = at.size
    for j in np.flatnonzero(is_peak):
        t = np.abs(seat[k:k + len(_LIN_GRID)] if is_seat[j] else susp[k:k + len(_LIN_GRID)])
        lf, lt = _curve_peak(np.log(pts.frequency_hz[j]) + _LIN_GRID, np.log(t))
        peak[j], mag[j] = math.exp(lf), math.exp(lt)
        k += len(_LIN_GRID)
    return _Values(mag, phase, peak)


def _fmu_task(chunk: list, fmu_file: str, settings, mapping=None) -> list:
    """Worker: one sweep run per (params, frequency, amplitude); the seat and
    suspension transmissibilities as complex numbers, whether it settled, and
    None or, for a run that failed (an FMU error, a discarded step after its
    retries, the step budget, NaN), what went wrong: a failed run is a result
    for the fit to handle, not an exception that ends the batch (and whose
    traceback a Dask worker would print)."""
    from ..lab.sweep import run_frequency
    from ..lab.executor import worker_fmu

    fmu = worker_fmu(fmu_file, mapping)
    needs_suspension = suspension_source(fmu.provides) is not None  # another FMU may give none
    out = []
    for params, f, a in chunk:
        try:
            r = run_frequency(fmu, params, f, a, settings)
            seat = r["transmissibility_seat"] * np.exp(1j * np.radians(r["phase_seat_deg"]))
            susp = r["transmissibility_suspension"] * np.exp(1j * np.radians(r["phase_suspension_deg"]))
            error = None if np.isfinite(seat) and (np.isfinite(susp) or not needs_suspension) \
                else "a transmissibility is not finite"
        except Exception as exc:  # noqa: BLE001 - whatever the FMU or the sweep raised, reported with the run
            seat = susp = complex(math.nan, math.nan)
            error = f"{type(exc).__name__}: {exc}"
        if error is not None:
            error = f"at {f:g} Hz, {a * 1000:g} mm p-p: {error}"
        out.append((seat, susp, error is None and bool(r["settled"]), error))
    return out


def _fmu_runs(pool, items: list, settings, runs_per_task: int, on_done=None) -> list:
    """The runs in tasks of at most ``runs_per_task``, and at least four per
    worker where there are runs enough, of nearly equal size: one parameter
    set's few runs keep every worker busy (runs differ in cost, a low
    frequency simulating longer). Each run starts afresh: the split does not
    change a result."""
    n = len(items)
    tasks = min(n, max(-(-n // runs_per_task), 4 * getattr(pool, "workers", 1)))
    size, extra = divmod(n, tasks) if tasks else (0, 0)
    bounds = [k * size + min(k, extra) for k in range(tasks + 1)]
    chunks = [items[a:b] for a, b in zip(bounds, bounds[1:])]
    return [r for part in pool.map(_fmu_task, chunks, pool.fmu_file, settings, pool.mapping, on_done=on_done)
            for r in part]


def _fmu_values(param_sets: list[dict], pts: SweepPoints, pool, sweep_settings, runs_per_task: int = 8,
                on_done=None) -> list:
    """The FMU at every point, for several parameter sets at once: every run
    of every set in one batch (then one more batch for each widening of a
    peak stencil). A set one of whose runs failed gives a Failure (and no
    more runs)."""
    is_peak = [p == "peak" for p in pts.point]
    spans = [[[-_FMU_HALF, _FMU_HALF] for _ in range(pts.n)] for _ in param_sets]
    runs: list[dict] = [{} for _ in param_sets]
    failed: list = [None] * len(param_sets)

    def freq(j, k):
        return float(pts.frequency_hz[j] * math.exp(k * _FMU_STEP)) if k else float(pts.frequency_hz[j])

    def needed(s):
        if failed[s] is not None:
            return
        for j in range(pts.n):
            ks = range(spans[s][j][0], spans[s][j][1] + 1) if is_peak[j] else (0,)
            for k in ks:
                key = (freq(j, k), float(pts.amplitude_pp_m[j]))
                if key not in runs[s]:
                    yield key

    n_runs = [0] * len(param_sets)
    for _ in range(_FMU_EXTEND + 1):
        todo = [(s, key) for s in range(len(param_sets)) for key in dict.fromkeys(needed(s))]
        if not todo:
            break
        results = _fmu_runs(pool, [(param_sets[s], f, a) for s, (f, a) in todo], sweep_settings, runs_per_task,
                            on_done)
        for (s, key), r in zip(todo, results):
            runs[s][key] = r
            n_runs[s] += 1
            if r[3] is not None and failed[s] is None:
                failed[s] = r[3]
        for s in range(len(param_sets)):  # widen a stencil whose highest value is at its edge
            if failed[s] is not None:
                continue
            for j in np.flatnonzero(is_peak):
                lo, hi = spans[s][j]
                t = [abs(runs[s][(freq(j, k), float(pts.amplitude_pp_m[j]))][0 if pts.quantity[j] == "seat" else 1])
                     for k in range(lo, hi + 1)]
                i = int(np.argmax(t))
                if i == 0 and lo > -_FMU_HALF - _FMU_EXTEND:
                    spans[s][j][0] -= 1
                elif i == len(t) - 1 and hi < _FMU_HALF + _FMU_EXTEND:
                    spans[s][j][1] += 1
    out = []
    for s in range(len(param_sets)):
        if failed[s] is not None:
            out.append(Failure(failed[s], n_runs[s]))
            continue
        mag, phase, peak = np.full(pts.n, np.nan), np.full(pts.n, np.nan), np.full(pts.n, np.nan)
        unsettled = sum(not r[2] for r in runs[s].values())
        for j in range(pts.n):
            q = 0 if pts.quantity[j] == "seat" else 1
            a = float(pts.amplitude_pp_m[j])
            if is_peak[j]:
                ks = np.arange(spans[s][j][0], spans[s][j][1] + 1)
                t = np.array([abs(runs[s][(freq(j, k), a)][q]) for k in ks])
                lf, lt = _curve_peak(math.log(pts.frequency_hz[j]) + ks * _FMU_STEP, np.log(t))
                peak[j], mag[j] = math.exp(lf), math.exp(lt)
            else:
                t = runs[s][(freq(j, 0), a)][q]
                mag[j], phase[j] = abs(t), np.angle(t)
        out.append(_Values(mag, phase, peak, n_runs[s], unsettled))
    return out


def _sweep_settings(settings: FitSettings):
    from ..lab.sweep import SweepSettings

    return SweepSettings(steady_tol=settings.steady_tol, samples_per_cycle=settings.samples_per_cycle)


def model_points(params: dict, points: SweepPoints, method: str = "fmu", pool=None,
                 settings: FitSettings = FitSettings(), peak_hz: bool = False):
    """The model's transmissibility at every point (its quantity; ``at``: the
    value at its frequency, ``peak``: the curve's peak near it), by the FMU
    (``pool``: an open seatfmu.lab.executor pool, else this process) or
    the linearisation (``method="linearized"``): to predict unseen points.
    ``peak_hz=True``: ``(values, peak_hz)``, the second the frequency of each
    ``peak`` point's model peak (NaN at an ``at`` point)."""
    from ..fmu import presets

    params = {**presets.parameters(), **params}
    if method == "linearized":
        v = _linear_values(params, points)
    elif method != "fmu":
        raise ValueError(f"method must be fmu or linearized, not {method!r}")
    elif pool is None:
        from ..lab.executor import Executor

        with Executor(1, inline=True) as own:
            v = _fmu_values([params], points, own, _sweep_settings(settings), settings.runs_per_task)[0]
    else:
        v = _fmu_values([params], points, pool, _sweep_settings(settings), settings.runs_per_task)[0]
    if isinstance(v, Failure):
        raise FitError(f"the model cannot be evaluated with these parameters ({method}): {v.error}")
    return (v.magnitude, v.peak_hz) if peak_hz else v.magnitude


# -- the least-squares problem ---------------------------------------------------


def _residual_labels(data, settings: FitSettings):
    """Which residual is what: its amplitude, kind and point, in residual
    order (and, for a record, its measured H1 transmissibility)."""
    amp, kind, index, h1 = [], [], [], None
    if isinstance(data, SweepPoints):
        for j in range(data.n):
            amp.append(data.amplitude_pp_m[j]), kind.append("log"), index.append(j)
        for j in range(data.n):
            if data.point[j] == "at" and np.isfinite(data.phase_deg[j]) and settings.phase_weight > 0:
                amp.append(data.amplitude_pp_m[j]), kind.append("phase"), index.append(j)
        for j in range(data.n):
            if data.point[j] == "peak" and settings.peak_frequency_weight > 0:
                amp.append(data.amplitude_pp_m[j]), kind.append("log_peak_frequency"), index.append(j)
    elif isinstance(data, TimeRecord):
        h1 = _record_h1(data, settings)
        n = len(h1["f"])
        amp, kind, index = [np.nan] * 2 * n, ["log"] * n + ["phase"] * n, list(range(n)) * 2
    else:
        raise FitError(f"data must be SweepPoints or a TimeRecord, not {type(data).__name__}")
    return np.array(amp, float), kind, np.array(index, int), h1


def check(data, base: dict, free: dict, settings: FitSettings = FitSettings(), mapping=None
          ) -> dict[str, tuple[float, float]]:
    """Everything a fit can refuse before it runs: the free names and their
    bounds (:func:`check_free`), and enough data for them, the outputs they
    need (``mapping``: another seat FMU's); FitError otherwise.
    Returns {name: (lo, hi)}."""
    foreign = mapping is not None and not mapping.native
    bounds = check_free(base, free, mapping.path if foreign else None)
    if foreign and isinstance(data, SweepPoints) and "suspension" in set(data.quantity) \
            and suspension_source(mapping.provides) is None:
        raise FitError(f"{data.path}: suspension points, but the FMU {Path(mapping.path).name} has neither travel "
                       "nor suspension acceleration output")
    _, kind, _, _ = _residual_labels(data, settings)
    _check_data(data, len(bounds), len(kind))
    return bounds


_BOUND_SLACK = 1e-12  # in x: what rounding may put beyond a bound (pulled back onto it)


def free_text(names, values) -> str:
    """"K1A=5488, C1A=603.5": a parameter set as a message names it."""
    return ", ".join(f"{n}={v:.6g}" for n, v in zip(names, values))


class _Problem:
    """Residuals and Jacobians of a fit in x = log(p / p_base), with every
    evaluation counted and (FMU) kept in the checkpoint. No evaluation leaves
    the bounds (one that would is a bug, refused here); one that fails gives
    NaN residuals (the optimiser steps back from it) and is recorded in
    ``failures``."""

    def __init__(self, data, base: dict, bounds: dict, settings: FitSettings, pool, checkpoint, progress=None):
        self.data, self.settings, self.pool, self.checkpoint = data, settings, pool, checkpoint
        self.names = list(bounds)
        self.base = dict(base)
        # the scale: the base value, pulled into the bounds
        self.scale = np.array([min(max(float(base[n]), bounds[n][0]), bounds[n][1]) for n in self.names])
        self.lo = np.log(np.array([bounds[n][0] for n in self.names]) / self.scale)
        self.hi = np.log(np.array([bounds[n][1] for n in self.names]) / self.scale)
        self.evaluations = {"linearized": 0, "fmu": 0, "fmu_runs": 0, "from_checkpoint": 0, "failed": 0}
        self.cache: dict = {}
        self.failures: list[dict] = []  # {"stage", "parameters", "error"} of every evaluation that failed
        self.unsettled = 0
        self.sweep_settings = _sweep_settings(settings)
        self.res_amplitude, self.res_kind, self.res_index, self.h1 = _residual_labels(data, settings)
        self.progress = progress
        self.best = {}  # per method: the least rms log residual evaluated

    @property
    def m(self) -> int:
        return len(self.res_kind)

    def inside(self, x) -> np.ndarray:
        """x, checked to be within the bounds (rounding pulled onto them)."""
        x = np.asarray(x, float)
        if not (np.all(x >= self.lo - _BOUND_SLACK) and np.all(x <= self.hi + _BOUND_SLACK)):
            raise RuntimeError("internal error: the fit asked for an evaluation outside the bounds: "
                               + free_text(self.names, self.scale * np.exp(x)))
        return np.clip(x, self.lo, self.hi)

    def params(self, x) -> dict:
        p = dict(self.base)
        for n, v in zip(self.names, self.scale * np.exp(np.asarray(x, float))):
            p[n] = float(v)
        return p

    def _key(self, method, x) -> str:
        # the free values exactly (repr round trip): the same x gives the same key in a resumed fit
        return method + ":" + json.dumps([self.params(x)[n] for n in self.names])

    def values(self, xs: list, method: str) -> list:
        """The model at every point for each x (cached; FMU ones in one
        batch): _Values (a record: its residuals), or a Failure."""
        xs = [self.inside(x) for x in xs]
        keys = [self._key(method, x) for x in xs]
        todo = []
        record = isinstance(self.data, TimeRecord)
        for i, k in enumerate(keys):
            if k in self.cache:
                continue
            held = self.checkpoint.get(k) if (self.checkpoint is not None and method == "fmu") else None
            if held is not None:
                self.cache[k] = _from_checkpoint(held, record)
                self.evaluations["from_checkpoint"] += 1
                self._seen(method, xs[i], self.cache[k])
            elif i not in todo and k not in [keys[t] for t in todo]:
                todo.append(i)
        if todo:
            sets = [self.params(xs[i]) for i in todo]
            tick = self.progress.tick if self.progress is not None else None
            if record:
                new = _record_values(sets, self.data, self.h1, self.pool, self.settings, tick)
            elif method == "linearized":
                new = _linear_values_sets(sets, self.data)
            else:
                new = _fmu_values(sets, self.data, self.pool, self.sweep_settings, self.settings.runs_per_task,
                                  tick)
            for i, v in zip(todo, new):
                if not isinstance(v, Failure) and not np.all(np.isfinite(self._residual(v))):
                    v = Failure("the model gave a transmissibility that is zero or not finite at some point",
                                getattr(v, "runs", 0))
                self.cache[keys[i]] = v
                self.evaluations[method] += 1
                if method == "fmu":  # a record's evaluation is one run of the FMU over the whole record
                    self.evaluations["fmu_runs"] += v.runs if isinstance(v, (_Values, Failure)) else 1
                if method == "fmu" and self.checkpoint is not None:
                    self.checkpoint.put(keys[i], v.to_json() if isinstance(v, (_Values, Failure))
                                        else np.asarray(v).tolist())
                self._seen(method, xs[i], v)
        if self.progress is not None:
            self.progress.tick(0)
        return [self.cache[k] for k in keys]

    def _seen(self, method: str, x, v) -> None:
        if isinstance(v, Failure):
            self.evaluations["failed"] += 1
            self.failures.append({"stage": method, "parameters": dict(zip(self.names, map(float, self.scale
                                                                                              * np.exp(x)))),
                                  "error": v.error})
        else:
            rms = _rms_log(self, self._residual(v))
            if rms < self.best.get(method, math.inf):
                self.best[method] = rms

    def _residual(self, v) -> np.ndarray:
        if isinstance(self.data, TimeRecord):
            return np.asarray(v, float)
        d, s = self.data, self.settings
        out = []
        with np.errstate(divide="ignore", invalid="ignore"):
            for kind, j in zip(self.res_kind, self.res_index):
                if kind == "log":
                    out.append(np.log(v.magnitude[j]) - math.log(d.transmissibility[j]))
                elif kind == "phase":
                    out.append(s.phase_weight * _wrap(v.phase[j] - math.radians(d.phase_deg[j])))
                else:
                    out.append(s.peak_frequency_weight * (np.log(v.peak_hz[j]) - math.log(d.frequency_hz[j])))
        return np.array(out, float)

    def residual_of(self, v) -> np.ndarray:
        """The residuals of an evaluation; NaN everywhere for a Failure."""
        return np.full(self.m, np.nan) if isinstance(v, Failure) else self._residual(v)

    def residuals(self, x, method: str) -> np.ndarray:
        return self.residual_of(self.values([x], method)[0])

    def steps(self, x, central: bool, step: float | None = None) -> list[tuple[float, float]]:
        """Per parameter the finite-difference offsets (up >= 0, down <= 0)
        in x, within the bounds: ``step`` (default ``fd_step``) forward
        (backward where forward leaves the bounds), or, ``central``, both
        ways where both fit (one-sided at a bound); where neither fits
        (bounds closer than the step), the larger room."""
        h = self.settings.fd_step if step is None else step
        out = []
        for xi, lo, hi in zip(x, self.lo, self.hi):
            up, down = hi - xi >= h, xi - lo >= h
            if central and up and down:
                out.append((h, -h))
            elif up:
                out.append((h, 0.0))
            elif down:
                out.append((0.0, -h))
            else:
                out.append((hi - xi, 0.0) if hi - xi >= xi - lo else (0.0, lo - xi))
        return out

    def jacobian(self, x, method: str, central: bool = False, step: float | None = None) -> np.ndarray:
        """Finite differences (:meth:`steps`), all in one batch. Where an
        evaluation of the stencil fails, the column is one-sided from the
        other side (one more batch); where that fails too, zero (the
        parameter moves no residual that can be computed; counted in
        ``failures``)."""
        x = self.inside(x)
        p = len(x)
        e = np.eye(p)
        steps = self.steps(x, central, step)
        pts = [x] + [x + s[0] * e[i] for i, s in enumerate(steps)] + [x + s[1] * e[i] for i, s in enumerate(steps)]
        r = [self.residual_of(v) for v in self.values(pts, method)]
        r0 = r[0]
        if not np.all(np.isfinite(r0)):
            raise FitError("internal error: a Jacobian asked for at a point that cannot be evaluated")
        ok = [np.all(np.isfinite(v)) for v in r]
        cols, retry = [], {}
        for i, (up, down) in enumerate(steps):
            rp, rm = r[1 + i], r[1 + p + i]
            good_p, good_m = ok[1 + i], ok[1 + p + i]
            if good_p and good_m:
                cols.append((rp - rm) / (up - down))
                continue
            cols.append(None)
            # the side that failed is dropped; a side that was not taken (0) is tried instead
            if good_p and up > 0:
                cols[i] = (rp - r0) / up
            elif good_m and down < 0:
                cols[i] = (r0 - rm) / -down
            else:
                h = self.settings.fd_step if step is None else step
                other = -min(h, x[i] - self.lo[i]) if up > 0 else min(h, self.hi[i] - x[i])
                if other != 0.0:
                    retry[i] = other
        if retry:
            vals = self.values([x + d * e[i] for i, d in retry.items()], method)
            for (i, d), v in zip(retry.items(), vals):
                rv = self.residual_of(v)
                if np.all(np.isfinite(rv)):
                    cols[i] = (rv - r0) / d
        for i, c in enumerate(cols):
            if c is None:
                cols[i] = np.zeros(self.m)
        return np.column_stack(cols)


def _wrap(angle: float) -> float:
    return float((angle + math.pi) % (2 * math.pi) - math.pi)


# -- time records -----------------------------------------------------------------


def _record_h1(record: TimeRecord, settings: FitSettings) -> dict:
    """The measured H1 transmissibility and coherence in the fitted band, and the weights."""
    from ..lab.measurements import h1_transmissibility

    k0 = int(settings.settle_s * record.fs)
    try:
        f, H, coh = h1_transmissibility(record.a_floor[k0:], record.a_seat[k0:], record.fs, settings.nperseg)
    except ValueError as exc:
        raise FitError(f"{record.path}: no transmissibility from the record after its first {settings.settle_s:g} s "
                       f"(left out as settling): {exc}") from None
    band = (f >= settings.band_hz[0]) & (f <= settings.band_hz[1]) & (coh > 0) & np.isfinite(H) & (np.abs(H) > 0)
    # the H1 estimate's relative standard deviation goes as sqrt((1 - coh) / coh)
    w = np.sqrt(np.clip(coh[band], 0, 0.999) / (1 - np.clip(coh[band], 0, 0.999)))
    return {"f": f[band], "H": H[band], "coherence": coh[band], "weight": w / np.sqrt(np.mean(w ** 2)), "k0": k0,
            "band": band}


def _record_task(params: dict, fmu_file: str, record: TimeRecord, mapping=None):
    """Worker: the FMU's a_seat over the record, or what went wrong (a str)."""
    from ..lab.executor import worker_fmu

    fmu = worker_fmu(fmu_file, mapping)
    t, a = record.time_s, record.a_floor
    try:
        # chord slopes: the FMU sees the piecewise-linear signal through the samples
        out = fmu.simulate(t, a[:-1], np.diff(a) / np.diff(t), params=params, outputs=("a_seat",))
    except Exception as exc:  # noqa: BLE001 - reported with its parameter set (see _fmu_task)
        return f"over the record: {type(exc).__name__}: {exc}"
    if not np.all(np.isfinite(out["a_seat"])):
        return "over the record: a_seat is not finite"
    return out["a_seat"]


def _record_values(sets, record: TimeRecord, h1: dict, pool, settings: FitSettings, on_done=None) -> list:
    from ..lab.measurements import h1_transmissibility

    out = []
    for a_seat in pool.map(_record_task, sets, pool.fmu_file, record, pool.mapping, on_done=on_done):
        if isinstance(a_seat, str):
            out.append(Failure(a_seat, 1))
            continue
        k0 = h1["k0"]
        f, H, _ = h1_transmissibility(record.a_floor[k0:], a_seat[k0:], record.fs, settings.nperseg)
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = H[h1["band"]] / h1["H"]
        w = h1["weight"]
        out.append(np.concatenate([w * np.log(np.abs(ratio)), w * settings.phase_weight * np.angle(ratio)]))
    return out


# -- statistics ---------------------------------------------------------------------


def statistics(jac: np.ndarray, residuals: np.ndarray, names: list[str], values, bounds) -> dict:
    """Standard errors, 95 % intervals, correlations and warnings from the
    Jacobian ``jac`` (m x p, d residual / d parameter in its own units) and
    the residuals at the optimum ``values`` (see the module docstring)."""
    from scipy.stats import t as student_t

    jac, r = np.asarray(jac, float), np.asarray(residuals, float)
    m, p = jac.shape
    values = np.asarray(values, float)
    dof = m - p
    s2 = float(r @ r) / dof if dof > 0 else math.nan
    # the SVD of the Jacobian scaled to relative changes (columns times the value): singular = not determined
    js = jac * values
    _, sv, vt = np.linalg.svd(js, full_matrices=False)
    rank_ok = sv > _RANK_TOL * (sv[0] if sv.size and sv[0] > 0 else 1.0)
    null = vt[~rank_ok]
    undetermined = [bool(np.any(np.abs(null[:, i]) > 1e-6)) if null.size else False for i in range(p)]
    inv_sv2 = np.where(rank_ok, 1.0 / np.where(rank_ok, sv, 1.0) ** 2, 0.0)
    cov_rel = (vt.T * inv_sv2) @ vt * s2
    cov = cov_rel * np.outer(values, values)
    tq = float(student_t.ppf(0.975, dof)) if dof > 0 else math.nan
    warnings, table = [], {}
    stderr = np.sqrt(np.clip(np.diag(cov), 0, None))
    for i, n in enumerate(names):
        lo, hi = bounds[i]
        if undetermined[i] or not math.isfinite(stderr[i]):
            se, ci = math.nan, [math.nan, math.nan]
        else:
            se, ci = float(stderr[i]), [float(values[i] - tq * stderr[i]), float(values[i] + tq * stderr[i])]
        table[n] = {"value": float(values[i]), "stderr": se, "ci95": ci, "bounds": [float(lo), float(hi)]}
        if undetermined[i]:
            warnings.append(f"{n}: not determined by these data (the residuals do not depend on it: "
                            "J^T J is singular)")
        elif dof > 0 and ci[0] <= lo and ci[1] >= hi:
            warnings.append(f"{n}: not determined by these data (its 95 % interval "
                            f"[{ci[0]:.4g}, {ci[1]:.4g}] spans its bounds [{lo:.4g}, {hi:.4g}])")
        if not undetermined[i]:
            for side, bound in (("lower", lo), ("upper", hi)):
                if abs(values[i] - bound) <= 1e-6 * max(abs(bound), hi - lo):  # the optimiser stops on the bound
                    warnings.append(f"{n} = {values[i]:.4g} is at its {side} bound: the optimum may lie "
                                    "beyond it (widen the bounds, or fix it); its interval assumes an inner optimum")
    if dof <= 0:
        warnings.append(f"{m} residuals for {p} free parameters: no degrees of freedom left, no standard errors")
    d = np.sqrt(np.diag(cov_rel))
    corr = {}
    for i, a in enumerate(names):
        corr[a] = {}
        for j, b in enumerate(names):
            ok = not (undetermined[i] or undetermined[j]) and d[i] > 0 and d[j] > 0
            corr[a][b] = float(cov_rel[i, j] / (d[i] * d[j])) if ok else (1.0 if i == j else math.nan)
    for i, a in enumerate(names):
        for j in range(i + 1, p):
            c = corr[a][names[j]]
            if math.isfinite(c) and abs(c) > CORRELATION_LIMIT:
                warnings.append(f"{a} and {names[j]} are correlated ({c:+.3f}): these data determine a "
                                "combination of the two rather than each")
    return {"parameters": table, "correlation": corr, "warnings": warnings, "s2": s2, "dof": dof,
            "covariance": cov}


# The residual along the worst-determined direction, at the edge of the
# linear 95 % region, must have grown by at least this share of what the
# linearisation predicts; below it the linear intervals understate the
# uncertainty by sqrt(1 / share) or more (about 1.4 times) along it.
LINEARITY_LIMIT = 0.5
# A profile interval reaching past the linear one by more than this share of
# the linear half-width on a side is named in a warning.
PROFILE_WIDER = 0.5
_NAMED_COMPONENT = 0.2  # a warning names the parameters with this much of the worst-determined direction
_PROFILE_DOUBLINGS = 3  # a profile walks out to 2^3 = 8 times the linear half-width
_PROFILE_GN_STEPS = 3  # Gauss-Newton steps at each profile point: 3 and 5 agree on far profile ends, 2 fell short
_PROFILE_REFINE = True  # one more profile point, at the interpolated crossing, to interpolate again


def linearity_check(residuals, x: np.ndarray, cov_x: np.ndarray, names: list[str], dof: int,
                    lo: np.ndarray | None = None, hi: np.ndarray | None = None) -> tuple[dict, list[str]]:
    """Whether the linear 95 % intervals hold along the direction the data
    determine worst (the covariance's principal axis ``v``, eigenvalue
    ``lambda``, in x = log(p / scale)): the linear model predicts that the
    sum of squared residuals grows by ``(d^2 / lambda) s^2`` at ``x +- d v``,
    ``t^2 s^2`` at the edge of the linear 95 % region ``d = t sqrt(lambda)``
    (``s^2 = SSR / dof``); ``residuals(x)`` (the FMU's) says by how much it
    does. Within bounds ``lo``, ``hi`` a side goes only as far as they let it
    (``distance``; its prediction scaled to it). Returns fit.json's
    ``linearity_check`` and its warnings."""
    from scipy.stats import t as student_t

    if dof <= 0 or not np.all(np.isfinite(cov_x)):
        return {}, []
    lam, vecs = np.linalg.eigh(cov_x)
    if not lam[-1] > 0:
        return {}, []
    v = vecs[:, -1] * np.sign(vecs[np.argmax(np.abs(vecs[:, -1])), -1])
    ssr0 = float(np.sum(residuals(x) ** 2))
    tq = float(student_t.ppf(0.975, dof))
    c = tq * math.sqrt(lam[-1])
    distance, predicted, grow = [], [], []
    for sign in (-1.0, 1.0):
        d = c
        if lo is not None and hi is not None:  # as far as the bounds allow along sign * v
            with np.errstate(divide="ignore", invalid="ignore"):
                room = np.where(sign * v > 0, (hi - x) / (sign * v), np.where(sign * v < 0, (lo - x) / (sign * v),
                                                                                np.inf))
            d = min(c, float(np.min(room)))
        distance.append(d)
        predicted.append((d / c) ** 2 * tq ** 2 * ssr0 / dof)
        grow.append(float(np.sum(residuals(x + sign * d * v) ** 2)) - ssr0 if d > 0 else math.nan)
    main = ", ".join(f"{n} {vi:+.2f}" for n, vi in zip(names, v) if abs(vi) >= _NAMED_COMPONENT)
    if not all(math.isfinite(g) for g in grow):
        return {}, [f"the linearity check along the worst-determined direction ({main}, in log) was not made: "
                    "the model could not be evaluated at the edge of the linear 95 % region"]
    ratio = [g / t for g, t in zip(grow, predicted)]
    out = {"direction": {n: float(vi) for n, vi in zip(names, v)}, "linear_half_width": c,
           "ssr_increase_linear": tq ** 2 * ssr0 / dof, "ssr_increase": grow, "ratio": ratio}
    if any(d < c for d in distance):
        out["distance"] = distance  # where a bound cut a side short
    warnings = []
    if min(ratio) < 0:
        warnings.append(f"along the worst-determined direction ({main}, in log) the residual is smaller a linear "
                        "95 % interval away than at the optimum: the optimiser stopped short of the optimum")
    elif min(ratio) < LINEARITY_LIMIT:
        warnings.append(f"the linear 95 % intervals are too narrow along the worst-determined direction ({main}, "
                        f"in log): at their edge the residual grows only {100 * min(ratio):.0f} % of what "
                        "the linearisation predicts (see ci95_profile)")
    return out, warnings


def _crossing(d0: float, g0: float, d1: float, g1: float, target: float) -> float:
    """Where g reaches target between (d0, g0) and (d1, g1), linear in sqrt(g)."""
    a, b = math.sqrt(max(g0, 0.0)), math.sqrt(max(g1, 0.0))
    return d0 + (d1 - d0) * (math.sqrt(target) - a) / (b - a) if b > a else d1


def profile_interval(residuals, x: np.ndarray, jac: np.ndarray, cov_x: np.ndarray, i: int, lo: np.ndarray,
                     hi: np.ndarray, dof: int) -> list:
    """The profile 95 % interval of parameter ``i`` in x: where the least SSR
    with x_i held rises by ``t^2 s^2`` (F(1, dof) = t^2: the likelihood-ratio
    interval, which follows a curved valley). Walking out from the optimum,
    at each x_i the others start from the previous point's, moved along the
    linear model's conditional line, and take ``_PROFILE_GN_STEPS``
    Gauss-Newton steps (a step kept only if the SSR falls) with the
    optimum's Jacobian, Broyden-updated along the way: an upper bound of
    the least SSR, so the interval is at most as wide as the exact profile
    one. Walks out from the linear half-width,
    doubling, and interpolates the crossing in sqrt(SSR - SSR0) (twice:
    once more at the first estimate). Returns
    [(lo, hi) in x, whether each end crossed] (an end that did not cross
    within the walk or the bounds, or where the model fails: the farthest
    point walked)."""
    from scipy.stats import t as student_t

    p = len(x)
    ssr0 = float(np.sum(residuals(x) ** 2))
    tq = float(student_t.ppf(0.975, dof))
    target = tq ** 2 * ssr0 / dof
    others = [k for k in range(p) if k != i]
    slope = cov_x[others, i] / cov_x[i, i]  # the conditional line of the others

    state = {}  # per side: the last profile point's others and the Jacobian as updated along the way

    def least_ssr(xi: float, side: float) -> float:
        # continuation: from the side's last point, shifted along the conditional line (the valley curves)
        x0, y0, jo = state.get(side, (x[i], x[others], jac[:, others].copy()))
        y = x.copy()
        y[i] = xi
        y[others] = np.clip(y0 + slope * (xi - x0), lo[others], hi[others])
        r = residuals(y)
        if not np.all(np.isfinite(r)):
            # a start that fails: from the side's last point unshifted, else the walk ends here
            y[others] = y0
            r = residuals(y)
            if not np.all(np.isfinite(r)):
                return None
        best = float(r @ r)
        for _ in range(_PROFILE_GN_STEPS):
            z = y.copy()
            z[others] = np.clip(y[others] + np.linalg.lstsq(jo, -r, rcond=_RANK_TOL)[0], lo[others], hi[others])
            rz = residuals(z)
            if not np.all(np.isfinite(rz)):  # a step to where the model fails is not taken
                break
            dz = z[others] - y[others]
            if dz @ dz > 0:  # Broyden's update: the Jacobian follows the valley without new evaluations
                jo = jo + np.outer(rz - r - jo @ dz, dz) / (dz @ dz)
            if float(rz @ rz) >= best:
                break
            y, r, best = z, rz, float(rz @ rz)
        state[side] = (xi, y[others], jo)
        return best - ssr0

    ends = []
    d0 = tq * math.sqrt(cov_x[i, i])
    for sign in (-1.0, 1.0):
        limit = (x[i] - lo[i]) if sign < 0 else (hi[i] - x[i])
        d, last_d, last_g, found = min(d0, limit), 0.0, 0.0, None
        for _ in range(_PROFILE_DOUBLINGS + 1):
            g = least_ssr(x[i] + sign * d, sign)
            if g is None:  # the model fails out there: the end is the last point walked
                d = last_d
                break
            if g >= target:  # crossed: interpolate in sqrt(increase), linear in d for a linear model
                found = _crossing(last_d, last_g, d, g, target)
                if _PROFILE_REFINE and found < d:  # once more, in the part of the bracket that holds it
                    gf = least_ssr(x[i] + sign * found, sign)
                    if gf is not None:
                        found = _crossing(found, gf, d, g, target) if gf < target else _crossing(
                            last_d, last_g, found, gf, target)
                break
            if d >= limit:
                break
            last_d, last_g, d = d, max(g, last_g), min(2 * d, limit)
        ends.append((x[i] + sign * (found if found is not None else d), found is not None))
    return [(ends[0][0], ends[1][0]), (ends[0][1], ends[1][1])]


# -- the fit ---------------------------------------------------------------------------


@dataclass
class FitResult:
    """A fit: ``params`` the whole fitted parameter set; ``parameters``
    {name: {value, stderr, ci95, start, bounds}}; ``to_json()`` fit.json."""

    params: dict
    parameters: dict
    correlation: dict
    rms_log_residual: float
    per_amplitude: dict
    evaluations: dict
    method: dict
    warnings: list
    linearity_check: dict  # fit.json's linearity_check ({} if not made): see linearity_check()
    start_params: dict
    residuals: np.ndarray = field(repr=False)
    start_residuals: np.ndarray = field(repr=False)
    residual_kind: list = field(repr=False, default_factory=list)
    residual_amplitude: np.ndarray = field(repr=False, default=None)
    residual_index: np.ndarray = field(repr=False, default=None)
    fitted_values: object = field(repr=False, default=None)  # the FMU at the points (sweep points)
    start_values: object = field(repr=False, default=None)
    curves: dict = field(repr=False, default_factory=dict)
    failures: list = field(default_factory=list)  # {"stage", "parameters", "error"} of each failed evaluation
    jacobian: np.ndarray = field(repr=False, default=None)  # d residual / d log(p) at the optimum (the statistics')
    s2: float = math.nan  # SSR / (m - p) at the optimum

    def to_json(self) -> dict:
        return {"parameters": self.parameters, "correlation": self.correlation,
                "rms_log_residual": self.rms_log_residual, "per_amplitude": self.per_amplitude,
                "evaluations": self.evaluations, "method": self.method, "warnings": self.warnings,
                "linearity_check": self.linearity_check, "failures": self.failures}


def _check_data(data, n_free: int, m: int) -> None:
    if isinstance(data, SweepPoints):
        if data.n < 2:
            raise FitError(f"{data.path}: {data.n} point: a fit needs at least two")
        if data.n < n_free:
            raise FitError(f"{data.path}: {data.n} points for {n_free} free parameters: need at least as many "
                           "points as free parameters")
    if m <= n_free:
        raise FitError(f"{data.path}: {m} residuals for {n_free} free parameters: a fit needs more residuals "
                       "than free parameters")


def _latin_hypercube(n: int, lo: np.ndarray, hi: np.ndarray, seed: int) -> list[np.ndarray]:
    if n <= 0:
        return []
    from scipy.stats import qmc

    u = qmc.LatinHypercube(d=len(lo), seed=seed).random(n)
    return [lo + row * (hi - lo) for row in u]


def _per_amplitude(problem: _Problem, r: np.ndarray) -> dict:
    if isinstance(problem.data, TimeRecord):
        sel = [k == "log" for k in problem.res_kind]
        return {"record": {"rms_log_residual": float(np.sqrt(np.mean(r[sel] ** 2))), "points": int(sum(sel))}}
    out = {}
    for a in problem.data.amplitudes():
        sel = np.array([k == "log" for k in problem.res_kind]) & (problem.res_amplitude == a)
        out[f"{a:g}"] = {"rms_log_residual": float(np.sqrt(np.mean(r[sel] ** 2))), "points": int(sel.sum())}
    return out


def _rms_log(problem: _Problem, r: np.ndarray) -> float:
    sel = np.array([k == "log" for k in problem.res_kind])
    return float(np.sqrt(np.mean(r[sel] ** 2)))


class _FitProgress:
    """A line on stderr at least every PROGRESS_INTERVAL_S while a fit runs
    (as the other commands' progress): the stage, the evaluations made and
    the least rms log residual so far. ``tick()`` is called as each FMU task
    and each evaluation finishes."""

    def __init__(self, enabled: bool):
        self.enabled, self.problem, self.stage = enabled, None, "starting"
        self.start = self.last = time.monotonic()

    def set(self, stage: str) -> None:
        self.stage = stage
        self.tick(0)

    def tick(self, n: int = 1) -> None:
        if not self.enabled or self.problem is None:
            return
        from ..report import PROGRESS_INTERVAL_S

        now = time.monotonic()
        if now - self.last < PROGRESS_INTERVAL_S:
            return
        self.last = now
        ev, best = self.problem.evaluations, self.problem.best
        failed = f", {ev['failed']} failed" if ev["failed"] else ""
        best_text = "; ".join(f"{m} {best[m]:.4f}" for m in ("fmu", "linearized") if m in best) or "none yet"
        print(f"fit: {self.stage}; {ev['linearized']} linearised and {ev['fmu']} FMU evaluations ({ev['fmu_runs']} "
              f"runs{failed}); best rms log residual so far {best_text}; {now - self.start:.0f} s elapsed",
              file=sys.stderr, flush=True)


def _first_failure(problem: _Problem, x) -> str:
    v = problem.values([x], "fmu")[0]
    return v.error if isinstance(v, Failure) else "its residuals are not finite"


def _linear_stage(problem: _Problem, starts: list, settings: FitSettings, stages: list, progress) -> list:
    """The least-squares runs on the linearisation from every start; their
    optima, best first (the FMU stage starts from the best it can evaluate)."""
    from scipy.optimize import least_squares

    done, skipped = [], 0
    for i, x0 in enumerate(starts):
        progress.set(f"linearised stage, start {i + 1} of {len(starts)}")
        if not np.all(np.isfinite(problem.residuals(x0, "linearized"))):
            skipped += 1  # a start where the linearisation fails: the next one
            continue
        res = least_squares(lambda x: problem.residuals(x, "linearized"), x0, bounds=(problem.lo, problem.hi),
                            method="trf", diff_step=1e-6, max_nfev=settings.max_evaluations_linearized)
        done.append((float(res.cost), i, res))
    if not done:
        raise FitError(f"the linearisation fails at every start ({len(starts)}), e.g. "
                       + free_text(problem.names, problem.scale * np.exp(starts[0])) + ": "
                       + problem.failures[0]["error"])
    done.sort(key=lambda d: (d[0], d[1]))
    stages.append({"stage": "linearized", "starts": len(starts), "best_start": done[0][1], "cost": done[0][0],
                   "status": done[0][2].message, **({"failed_starts": skipped} if skipped else {})})
    return [d[2].x for d in done]


def _fmu_stage(problem: _Problem, starts: list, settings: FitSettings, stages: list, progress,
               first_only: bool) -> np.ndarray:
    """The least-squares runs on the FMU: from every start (``first_only``:
    from the first one the FMU can evaluate, the others being fallbacks). A
    start the FMU cannot evaluate is skipped; a trial step to a point where it
    fails gives NaN residuals, and the trust region shrinks back from it."""
    from scipy.optimize import least_squares

    best, ran, skipped = None, 0, 0
    for i, x0 in enumerate(starts):
        progress.set(("FMU refinement" if i == 0 else f"FMU refinement, fallback start {i}") if first_only
                     else f"FMU refinement, start {i + 1} of {len(starts)}")
        if not np.all(np.isfinite(problem.residuals(x0, "fmu"))):
            skipped += 1
            continue
        res = least_squares(lambda x: problem.residuals(x, "fmu"), x0,
                            jac=lambda x: problem.jacobian(x, "fmu"), bounds=(problem.lo, problem.hi),
                            method="trf", xtol=1e-4, ftol=1e-6, max_nfev=settings.max_evaluations)
        ran += 1
        if best is None or res.cost < best.cost:
            best = res
        if first_only:
            break
    if best is None:
        raise FitError(f"the FMU cannot be evaluated at any start ({len(starts)}); the first, "
                       + free_text(problem.names, problem.scale * np.exp(starts[0])) + ": "
                       + _first_failure(problem, starts[0]))
    stages.append({"stage": "fmu", "starts": ran, "cost": float(best.cost), "status": best.message,
                   **({"failed_starts": skipped} if skipped else {})})
    return best.x


def _intervals(problem: _Problem, x_best, J, stats: dict, settings: FitSettings, progress) -> tuple:
    """The linearity check and the profile intervals at the FMU optimum:
    (linearity_check, {name: [lo, hi]}, warnings)."""
    values = problem.scale * np.exp(x_best)

    def fmu_residuals(x):
        return problem.residuals(x, "fmu")

    progress.set("linearity check")
    cov_x = stats["covariance"] / np.outer(values, values)
    linearity, warnings = linearity_check(fmu_residuals, x_best, cov_x, problem.names, stats["dof"], problem.lo,
                                          problem.hi)
    profiles, wider = {}, []
    for i, n in enumerate(problem.names):
        if not (settings.profile and math.isfinite(stats["parameters"][n]["stderr"]) and cov_x[i, i] > 0):
            continue
        progress.set(f"profile interval of {n}")
        (a, b), crossed = profile_interval(fmu_residuals, x_best, J, cov_x, i, problem.lo, problem.hi, stats["dof"])
        profiles[n] = [float(problem.scale[i] * math.exp(a)), float(problem.scale[i] * math.exp(b))]
        lo_lin, hi_lin = stats["parameters"][n]["ci95"]
        half = (hi_lin - lo_lin) / 2
        if profiles[n][0] < lo_lin - PROFILE_WIDER * half or profiles[n][1] > hi_lin + PROFILE_WIDER * half:
            # an end that did not cross: at the bound, or as far as the walk went
            at_bound = [min(abs(xe - problem.lo[i]), abs(xe - problem.hi[i])) < 1e-9 for xe in (a, b)]
            ends = [f"{v:.4g}" + ("" if c else " (its bound)" if bound else (" or less", " or more")[k])
                    for k, (v, c, bound) in enumerate(zip(profiles[n], crossed, at_bound))]
            wider.append(f"{n} [{ends[0]}, {ends[1]}] (linear [{lo_lin:.4g}, {hi_lin:.4g}])")
    if wider:
        warnings.append("the profile 95 % intervals (ci95_profile) reach well beyond the linear ones: "
                        + "; ".join(wider))
    return linearity, profiles, warnings


def _failure_warning(problem: _Problem) -> list[str]:
    f = problem.failures
    if not f:
        return []
    by_stage = ", ".join(f"{sum(e['stage'] == m for e in f)} {m}" for m in ("fmu", "linearized")
                         if any(e["stage"] == m for e in f))
    first = f[0]
    return [f"{len(f)} model evaluations failed ({by_stage}) and were stepped back from or left out; the first, "
            f"{free_text(first['parameters'], first['parameters'].values())}: {first['error']} (every one in "
            "fit.json's failures)"]


def _write_log(log_file, problem: _Problem) -> None:
    if log_file is None or not problem.failures:
        return
    with open(log_file, "a", encoding="utf-8") as f:
        for e in problem.failures:
            f.write(f"seatfmu fit: a {e['stage']} evaluation failed at "
                    f"{free_text(e['parameters'], e['parameters'].values())}: {e['error']}\n")


def fit(data, base: dict, free: dict, settings: FitSettings = FitSettings(), workers: int | None = None,
        scheduler: str | None = None, checkpoint=None, progress: bool = False, log_file=None,
        mapping=None) -> FitResult:
    """Fit the ``free`` parameters ({name: (lo, hi) or None for the default
    bounds}) of the full parameter set ``base`` to ``data`` (SweepPoints or
    a TimeRecord). ``workers`` / ``scheduler``: where the FMU runs
    (seatfmu.lab.executor; ``workers=1``: this process).
    ``checkpoint``: a seatfmu.results.Checkpoint keeping every FMU evaluation.
    ``progress``: a progress line on stderr at least every 5 s. ``log_file``:
    where the workers' logging and every failed evaluation go (never stderr).
    ``mapping``: another seat FMU (seatfmu.fmu.mapping), ``base`` its own
    parameters; our linearisation does not describe it, so the multistart
    runs on the FMU (the result's warnings say so)."""
    from dataclasses import replace

    from ..fmu import presets
    from ..lab.executor import Executor

    foreign = mapping is not None and not mapping.native
    base = dict(base) if foreign else {**presets.parameters(), **base}
    bounds = check(data, base, free, settings, mapping)
    notes = []
    if foreign and settings.linearized:
        settings = replace(settings, linearized=False)
        notes.append(f"the multistart ran on the FMU: the equivalent linearisation is this project's model, not "
                     f"{Path(mapping.path).name}'s")
    record = isinstance(data, TimeRecord)
    linear = settings.linearized and not record
    if not (linear or settings.fmu):
        raise FitError("FitSettings: neither the linearised stage nor the FMU refinement is on")
    if log_file is not None:
        open(log_file, "w").close()  # this fit's log only (the cluster and the failures append)
    with Executor(workers, scheduler=scheduler, inline=(workers == 1), log_file=log_file,
                  mapping=mapping) as pool:
        prog = _FitProgress(progress)
        problem = _Problem(data, base, bounds, settings, pool, checkpoint, prog)
        prog.problem = problem
        try:
            result = _fit(problem, data, base, bounds, settings, pool, prog, [])
            result.warnings[:0] = notes
            return result
        finally:
            _write_log(log_file, problem)


def _fit(problem: _Problem, data, base: dict, bounds: dict, settings: FitSettings, pool, prog, stages: list
         ) -> FitResult:
    """The stages of :func:`fit` on an open pool."""
    record = isinstance(data, TimeRecord)
    linear = settings.linearized and not record
    p = len(problem.names)
    x_base = np.clip(np.zeros(p), problem.lo, problem.hi)
    starts = [x_base] + _latin_hypercube(settings.starts, problem.lo, problem.hi, settings.seed)
    fmu_starts, jac_method = starts, "fmu"
    if linear:
        optima = _linear_stage(problem, starts, settings, stages, prog)
        # should the FMU fail at every optimum of the linearisation, its own starts are the fallback
        fmu_starts, x_best, jac_method = optima + starts, optima[0], "linearized"
    if settings.fmu:
        x_best = _fmu_stage(problem, fmu_starts, settings, stages, prog, first_only=linear)
        jac_method = "fmu"
    r = problem.residuals(x_best, "fmu")
    if not np.all(np.isfinite(r)):  # the linearisation's optimum, with the FMU stage off
        raise FitError("the fitted parameters cannot be evaluated on the FMU ("
                       + free_text(problem.names, problem.scale * np.exp(x_best)) + "): "
                       + _first_failure(problem, x_best))
    prog.set("statistics")
    if jac_method == "fmu":
        J = problem.jacobian(x_best, "fmu", central=True)
    else:
        # the linearisation is smooth: a small forward step (1e-6 in log parameters) is exact enough
        J = problem.jacobian(x_best, "linearized", step=1e-6)
    r0 = problem.residuals(x_base, "fmu")
    values = problem.scale * np.exp(x_best)
    stats = statistics(J / values, r, problem.names, values, [bounds[n] for n in problem.names])
    fitted, start = problem.params(x_best), problem.params(np.zeros(p))
    fitted_v, start_v = problem.values([x_best, np.zeros(p)], "fmu") if not record else (None, None)
    if isinstance(start_v, Failure):
        start_v = _Values(*(np.full(data.n, np.nan) for _ in range(3)))
    warnings = list(stats["warnings"])
    linearity, profiles = {}, {}
    if jac_method == "fmu" and stats["dof"] > 0:
        linearity, profiles, more = _intervals(problem, x_best, J, stats, settings, prog)
        warnings += more
    if isinstance(fitted_v, _Values) and (fitted_v.unsettled or start_v.unsettled):
        warnings.append(f"{fitted_v.unsettled} FMU runs at the optimum did not settle within the time cap")
    prog.set("the curves of fit.png")
    curves = _curves(data, start, fitted, pool, settings) if settings.curve_points > 0 else {}
    warnings += _failure_warning(problem)
    table = {}
    for n in problem.names:
        e = stats["parameters"][n]
        table[n] = {"value": e["value"], "stderr": e["stderr"], "ci95": e["ci95"], "start": float(base[n]),
                    "bounds": e["bounds"]}
        if n in profiles:
            table[n]["ci95_profile"] = profiles[n]
    method = {
        "optimizer": "scipy.optimize.least_squares (trf), bounded, in x = log(p / start)",
        "residuals": "log transmissibility; phase in rad (x phase_weight) where given; "
                     "log peak frequency (x peak_frequency_weight) at peak points"
                     if not record else "H1 transmissibility from the record: coherence-weighted log ratio and "
                                        "phase (rad) in the band",
        "stages": stages,
        "statistics": f"from the {jac_method} Jacobian at the optimum; s^2 = SSR/(m - p) with the FMU residual, "
                      f"m = {problem.m}, p = {p}; 95 % intervals with Student's t",
        "final_residual": "fmu",
        "settings": {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(settings).items()},
    }
    return FitResult(params=fitted, parameters=table, correlation=stats["correlation"],
                     rms_log_residual=_rms_log(problem, r), per_amplitude=_per_amplitude(problem, r),
                     evaluations=dict(problem.evaluations), method=method, warnings=warnings,
                     linearity_check=linearity, start_params=start,
                     residuals=r, start_residuals=r0, residual_kind=problem.res_kind,
                     residual_amplitude=problem.res_amplitude, residual_index=problem.res_index,
                     fitted_values=fitted_v, start_values=start_v, curves=curves, failures=list(problem.failures),
                     jacobian=J, s2=stats["s2"])


def _curves(data, start: dict, fitted: dict, pool, settings: FitSettings) -> dict:
    """The FMU's curves for fit.png: {amplitude: {"f", "start_seat", ...}} on a
    log grid over the measured frequencies (sweep points); for a record the H1
    transmissibility of the measurement and of the model at start and fit."""
    if isinstance(data, TimeRecord):
        h1 = _record_h1(data, settings)
        from ..lab.measurements import h1_transmissibility

        out = {"f": h1["f"], "measured": h1["H"], "coherence": h1["coherence"]}
        for label, seat in zip(("start", "fitted"), pool.map(_record_task, [start, fitted], pool.fmu_file, data,
                                                                    pool.mapping)):
            if isinstance(seat, str):  # the start may fail where the fit does not: no curve
                out[label] = np.full(len(h1["f"]), np.nan, complex)
                continue
            _, H, _ = h1_transmissibility(data.a_floor[h1["k0"]:], seat[h1["k0"]:], data.fs, settings.nperseg)
            out[label] = H[h1["band"]]
        return out
    f = np.geomspace(data.frequency_hz.min() / 1.25, data.frequency_hz.max() * 1.25, settings.curve_points)
    items = [(p, float(fi), a) for p in (start, fitted) for a in data.amplitudes() for fi in f]
    runs = _fmu_runs(pool, items, _sweep_settings(settings), settings.runs_per_task)
    out, k = {}, 0
    for label in ("start", "fitted"):
        for a in data.amplitudes():
            block = runs[k:k + len(f)]
            k += len(f)
            c = out.setdefault(a, {"f": f})
            c[f"{label}_seat"] = np.array([abs(r[0]) for r in block])
            c[f"{label}_suspension"] = np.array([abs(r[1]) for r in block])
    return out


# -- what to measure next ------------------------------------------------------------


@dataclass(frozen=True)
class SuggestSettings:
    """The measurements a shaker table can make, among which ``suggest``
    chooses: sine points at ``n_frequencies`` log-spaced frequencies over
    ``frequencies_hz`` (lo, hi), each amplitude, each quantity."""

    frequencies_hz: tuple[float, float] = (0.8, 5.0)
    amplitudes_pp_m: tuple[float, ...] = (0.0125, 0.025, 0.0375)
    quantities: tuple[str, ...] = ("seat", "suspension")
    n_frequencies: int = 25


def candidate_points(s: SuggestSettings) -> SweepPoints:
    """Every measurement of ``s``, as sweep points (transmissibility 1: a placeholder)."""
    f = np.geomspace(s.frequencies_hz[0], s.frequencies_hz[1], s.n_frequencies)
    rows = [(float(fi), float(a), q) for q in s.quantities for a in s.amplitudes_pp_m for fi in f]
    n = len(rows)
    return SweepPoints("candidates", np.array([r[0] for r in rows]), np.array([r[1] for r in rows]),
                       tuple(r[2] for r in rows), np.ones(n), np.full(n, np.nan), ("at",) * n)


def d_optimal(J0: np.ndarray, candidates: np.ndarray, n: int) -> list[int]:
    """Greedy D-optimal choice of ``n`` distinct rows of ``candidates`` (their
    Jacobian rows) to add to a design whose Jacobian is ``J0``: each step
    adds the row that most raises det(M), M = J^T J, i.e. the largest
    j^T M^-1 j (det(M + j j^T) = det(M) (1 + j^T M^-1 j)). A tiny ridge keeps
    a singular M (a parameter the data do not determine yet) invertible, so
    that the first choices go where that parameter acts."""
    p = J0.shape[1]
    M = J0.T @ J0
    ridge = 1e-9 * max(np.trace(M) / p, 1e-12) * np.eye(p)
    chosen: list[int] = []
    for _ in range(min(n, len(candidates))):
        Minv = np.linalg.inv(M + ridge)
        score = np.einsum("ij,jk,ik->i", candidates, Minv, candidates)
        score[chosen] = -np.inf
        i = int(np.argmax(score))
        chosen.append(i)
        M = M + np.outer(candidates[i], candidates[i])
    return chosen


def predicted_stderr(J: np.ndarray, s2: float, values: np.ndarray) -> np.ndarray:
    """The standard errors (in the parameters' units) a design with Jacobian
    ``J`` (in log p) would give with residual variance ``s2``, linearised at ``values``."""
    cov_x = s2 * np.linalg.pinv(J.T @ J)
    return values * np.sqrt(np.clip(np.diag(cov_x), 0, None))


def points_jacobian(result: FitResult, points: SweepPoints, fit_settings: FitSettings = FitSettings(),
                    workers: int | None = None, scheduler: str | None = None) -> tuple[np.ndarray, _Values]:
    """(J, values): the FMU's Jacobian of the log transmissibility at sweep
    points ``points`` (their "at" values) in the log of the fit's free
    parameters, forward differences of ``fd_step`` at the fitted values, and
    the model's values there."""
    from ..lab.executor import Executor

    names = list(result.parameters)
    bounds = {k: tuple(result.parameters[k]["bounds"]) for k in names}
    with Executor(workers, scheduler=scheduler, inline=(workers == 1)) as pool:
        problem = _Problem(points, result.params, bounds, fit_settings, pool, None)
        x = np.zeros(len(names))  # the fitted values are the scale: x = 0 is the fit
        J = problem.jacobian(x, "fmu")
        values = problem.values([x], "fmu")[0]
    if isinstance(values, Failure):
        raise FitError(f"the FMU fails at the fitted values on these points: {values.error}")
    return J[:points.n], values  # the log-magnitude rows (phase or peak rows, if any, follow)


def suggest(result: FitResult, n: int, settings: SuggestSettings = SuggestSettings(),
            fit_settings: FitSettings = FitSettings(), workers: int | None = None, scheduler: str | None = None
            ) -> dict:
    """The ``n`` measurements (frequency, amplitude, quantity) of ``settings``
    that would most shrink the parameter uncertainty at the fitted point
    (greedy D-optimal, :func:`d_optimal`, on the FMU's Jacobian of every
    candidate, forward differences of ``fd_step`` at the fitted values, and
    the fit's own Jacobian), assuming their noise is the fit's misfit ``s``.
    Returns {"points": SweepPoints (transmissibility: the fitted model's
    prediction), "stderr": {name: [now, predicted with them]}, ...}."""
    if n <= 0:
        raise FitError(f"{n}: give the number of measurements to suggest (1 or more)", key="suggest", value=n)
    if result.jacobian is None or not math.isfinite(result.s2):
        raise FitError("the fit has no statistics (no degrees of freedom left) to improve on", key="suggest")
    cand = candidate_points(settings)
    names = list(result.parameters)
    Jc, predicted = points_jacobian(result, cand, fit_settings, workers, scheduler)
    chosen = d_optimal(result.jacobian, Jc, n)
    values = np.array([result.parameters[k]["value"] for k in names])
    now = predicted_stderr(result.jacobian, result.s2, values)
    after = predicted_stderr(np.vstack([result.jacobian, Jc[chosen]]), result.s2, values)
    order = list(chosen)
    pts = SweepPoints("suggested", cand.frequency_hz[order], cand.amplitude_pp_m[order],
                      tuple(cand.quantity[i] for i in order), predicted.magnitude[order], np.full(len(order), np.nan),
                      ("at",) * len(order))
    return {"points": pts, "criterion": "greedy D-optimal on the FMU Jacobian (log parameters) at the fitted values",
            "candidates": {"frequencies_hz": list(settings.frequencies_hz), "n_frequencies": settings.n_frequencies,
                           "amplitudes_pp_m": list(settings.amplitudes_pp_m), "quantities": list(settings.quantities)},
            "stderr": {k: [float(a), float(b)] for k, a, b in zip(names, now, after)}}


def write_suggested(path: Path, suggestion: dict) -> Path:
    """suggested.csv: the suggested measurements as sweep points (the format
    seatfmu fit reads), their transmissibility the fitted model's prediction,
    to be replaced by what is measured."""
    pts = suggestion["points"]
    with open(path, "w", encoding="utf-8") as f:
        f.write(f"# seatfmu fit --suggest: {pts.n} measurements, {suggestion['criterion']}\n")
        f.write("# transmissibility: the fitted model's prediction; replace it with the measured value\n")
        f.write("# predicted standard errors with them (now -> after): " + "; ".join(
            f"{k} {a:.4g} -> {b:.4g}" for k, (a, b) in suggestion["stderr"].items()) + "\n")
        f.write("frequency_hz,amplitude_pp_m,quantity,transmissibility,point\n")
        for j in range(pts.n):
            f.write(f"{pts.frequency_hz[j]:.4g},{pts.amplitude_pp_m[j]:g},{pts.quantity[j]},"
                    f"{pts.transmissibility[j]:.4g},at\n")
    return path


# -- outputs ---------------------------------------------------------------------------

FILES = ("fit.json", "fitted.ssv", "fit.png", "fit_points.csv", "suggested.csv")
LOG = "fit.log"  # failed runs and the workers' logging, beside the result (not in its manifest)


def write_fit(result: FitResult, data, out_dir, title: str = "", suggestion: dict | None = None,
              fmu=None) -> dict:
    """fit.json, fitted.ssv (the whole fitted parameter set; ``fmu``: of that
    other seat FMU), fit_points.csv (sweep points: measured, start and fitted
    model values), fit.png and, with a ``suggestion`` (:func:`suggest`),
    suggested.csv, whole or not at all (seatfmu.results.write)."""
    from .. import report, results
    from ..fmu import ssv

    def writer(d: Path) -> dict:
        doc = result.to_json()
        if suggestion is not None:
            doc["suggested"] = {k: v for k, v in suggestion.items() if k != "points"}
            files_suggested = write_suggested(d / "suggested.csv", suggestion)
        files = {"fit": report.write_json(d / "fit.json", doc)}
        if suggestion is not None:
            files["suggested"] = files_suggested
        sources = {n: f"fitted by seatfmu fit to {Path(getattr(data, 'path', '')).name}: "
                      f"{e['value']:.6g} +- {e['stderr']:.3g} (1 s.e.)" for n, e in result.parameters.items()}
        files["fitted"] = ssv.write(d / "fitted.ssv", result.params, name="fitted", fmu=fmu,
                                    description="Every FMU parameter after seatfmu fit; use it with "
                                                + ("--preset fitted.ssv" if fmu is None
                                                   else "--fmu and --parameters fitted.ssv"), sources=sources)
        if isinstance(data, SweepPoints):
            rows = []
            for j in range(data.n):
                rows.append({"frequency_hz": data.frequency_hz[j], "amplitude_pp_m": data.amplitude_pp_m[j],
                             "quantity": data.quantity[j], "point": data.point[j],
                             "transmissibility": data.transmissibility[j],
                             "start": result.start_values.magnitude[j], "fitted": result.fitted_values.magnitude[j],
                             "fitted_peak_hz": result.fitted_values.peak_hz[j],
                             "log_residual": math.log(result.fitted_values.magnitude[j] / data.transmissibility[j])})
            files["points"] = report.write_csv(d / "fit_points.csv", rows)
        files["plot"] = plot_fit(result, data, d / "fit.png", title)
        return files

    return results.write(out_dir, "fit", writer, known=FILES, keep=(LOG,))


_FREQUENCY_TICKS = [0.2, 0.3, 0.5, 0.7, 1, 1.5, 2, 3, 4, 5, 7, 10, 15, 20, 30, 50, 100]
_FREQUENCY_TICKS_DENSE = [0.2, 0.25, 0.3, 0.35, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1, 1.2, 1.4, 1.6, 1.8, 2, 2.5, 3, 3.5, 4,
                          5, 6, 7, 8, 9, 10, 12, 14, 16, 18, 20, 25, 30, 40, 50, 60, 70, 80, 100]


def _log_frequency_axis(ax) -> None:
    """A log frequency axis labelled 0.5, 1, 1.5, 2, 3 ... (not 2 x 10^0), and
    1.2, 1.4, 1.6 ... where the panel spans too little for four of those
    (call it once the data are plotted: it looks at the limits)."""
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullFormatter

    ax.set_xscale("log")
    lo, hi = ax.get_xlim()
    ticks = _FREQUENCY_TICKS
    if sum(lo <= t <= hi for t in ticks) < 4:
        ticks = _FREQUENCY_TICKS_DENSE
    ax.xaxis.set_major_locator(FixedLocator(ticks))
    ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlim(lo, hi)


def _plain_log_y(ax) -> None:
    """A log y axis labelled in plain numbers, 0.3, 0.5, 1, 2 ... (not 6 x 10^-1):
    the decades and, between them, 2, 3 and 5 times them; a panel spanning
    less than a decade gets more (0.4, 0.5, 0.6, 0.8, 1, 1.5), one spanning
    less than a factor of 3 0.1 steps (0.6, 0.7 ... 1.2, 1.4)."""
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullFormatter

    ax.set_yscale("log")
    lo, hi = ax.get_ylim()
    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    if hi / lo < 10:
        steps = (1, 1.2, 1.4, 1.6, 1.8, 2, 2.5, 3, 4, 5, 6, 7, 8, 9) if hi / lo < 3 else (1, 1.5, 2, 3, 4, 5, 6, 8)
        ticks = [m * 10.0 ** e for e in range(math.floor(math.log10(lo)) - 1, math.ceil(math.log10(hi)) + 1)
                 for m in steps]
        ax.yaxis.set_major_locator(FixedLocator(ticks))
        ax.yaxis.set_minor_formatter(NullFormatter())
        ax.set_ylim(lo, hi)
        return
    ax.yaxis.set_minor_formatter(FuncFormatter(
        lambda v, _: f"{v:g}" if v > 0 and round(v / 10 ** math.floor(math.log10(v) + 1e-9), 6) in (2, 3, 5) else ""))


_QUANTITY_MARKER = {"seat": "o", "suspension": "s"}


def _plot_record(result: FitResult, path: Path, title: str) -> Path:
    """A time record: the H1 transmissibility's magnitude, phase and
    coherence, measured and model (start, fitted), and the residuals."""
    from .. import report

    plt = report.pyplot()
    c = result.curves
    fig, (ax, axp, axc, axr) = plt.subplots(4, 1, figsize=(8, 10), sharex=True,
                                            gridspec_kw={"height_ratios": [3, 1.6, 1, 1.2]})
    n = len(result.residuals) // 2
    f = c["f"] if c else np.arange(1, n + 1, dtype=float)
    if c:
        for H, style, color, label in ((c["measured"], ".", "k", "measured (H1)"), (c["start"], "--", "0.5", "start"),
                                       (c["fitted"], "-", "C0", "fitted")):
            kw = dict(ms=3) if style == "." else {}
            ax.plot(c["f"], np.abs(H), style, color=color, label=label, **kw)
            axp.plot(c["f"], np.degrees(np.angle(H)), style, color=color, label=label, **kw)
        axc.plot(c["f"], c["coherence"], "-", color="k", lw=1)
    _plain_log_y(ax)
    ax.set_ylabel("seat transmissibility")
    ax.legend()
    axp.set_ylabel("phase (deg)")
    axc.set_ylabel("coherence\n(measured)")
    axc.set_ylim(0, 1.05)
    axr.plot(f, result.start_residuals[:n], ".", color="0.5", label="start")
    axr.plot(f, result.residuals[:n], ".", color="C0", label="fitted")
    axr.axhline(0, color="k", lw=0.5)
    axr.set_xlabel("frequency (Hz)")
    axr.set_ylabel("weighted log\nresidual")
    for a in (ax, axp, axc, axr):
        a.grid(True, which="both", alpha=0.3)
    _log_frequency_axis(axr)
    return report.save_figure(fig, path, title or "seatfmu fit")


def plot_fit(result: FitResult, data, path: Path, title: str = "") -> Path:
    """Measured vs model (start dashed, fitted solid) per amplitude and
    quantity, and the log residuals before and after, the seat's and the
    suspension's told apart."""
    from .. import report

    if isinstance(data, TimeRecord):
        return _plot_record(result, path, title)
    plt = report.pyplot()
    amps = data.amplitudes()
    quantities = [q for q in ("seat", "suspension") if q in data.quantity]
    fig = plt.figure(figsize=(4.2 * len(amps), 3.2 * len(quantities) + 2.8))
    gs = fig.add_gridspec(len(quantities) + 1, len(amps))
    for ci, a in enumerate(amps):
        for qi, q in enumerate(quantities):
            ax = fig.add_subplot(gs[qi, ci])
            c = result.curves.get(a)
            if c is not None:
                ax.plot(c["f"], c[f"start_{q}"], "--", color="0.5", label="start (FMU)")
                ax.plot(c["f"], c[f"fitted_{q}"], "-", color="C0", label="fitted (FMU)")
            for point, marker, fitted_marker, color in (("at", "o", "x", "C1"), ("peak", "^", "*", "C3")):
                sel = [j for j in range(data.n) if data.amplitude_pp_m[j] == a and data.quantity[j] == q
                       and data.point[j] == point]
                if sel:
                    ax.plot(data.frequency_hz[sel], data.transmissibility[sel], marker, color="k", mfc="none",
                            label=f"measured ({point})")
                    f_model = [result.fitted_values.peak_hz[j] if point == "peak" else data.frequency_hz[j]
                               for j in sel]
                    ax.plot(f_model, result.fitted_values.magnitude[sel], fitted_marker, color=color, ms=8,
                            label=f"fitted ({point})")
            ax.set_title(f"{q}, {a * 1000:g} mm p-p")
            ax.set_xlabel("frequency (Hz)")
            ax.set_ylabel("transmissibility")
            ax.grid(True, which="both", alpha=0.3)
            _log_frequency_axis(ax)
            _plain_log_y(ax)
            if ci == 0 and qi == 0:
                ax.legend(fontsize=7)
    axr = fig.add_subplot(gs[len(quantities), :])
    sel = [i for i, k in enumerate(result.residual_kind) if k == "log"]
    idx = result.residual_index[sel]
    for ai, a in enumerate(amps):
        for q in quantities:
            s = [i for i, j in zip(sel, idx) if data.amplitude_pp_m[j] == a and data.quantity[j] == q]
            if not s:
                continue
            fj = data.frequency_hz[result.residual_index[s]]
            m = _QUANTITY_MARKER[q]
            axr.plot(fj, result.start_residuals[s], m, color=f"C{ai}", mfc="none", alpha=0.6)
            axr.plot(fj, result.residuals[s], m, color=f"C{ai}", label=f"{q}, {a * 1000:g} mm p-p")
    axr.axhline(0, color="k", lw=0.5)
    axr.set_xlabel("frequency (Hz)")
    axr.set_ylabel("log residual\n(open: start, filled: fitted)")
    axr.legend(fontsize=7, ncol=len(amps) * len(quantities), loc="best")
    axr.grid(True, which="both", alpha=0.3)
    _log_frequency_axis(axr)
    return report.save_figure(fig, path, title or "seatfmu fit: measured and model transmissibility")


def parameter_table(result: FitResult) -> str:
    """The printed table of the fitted parameters."""
    from ..report import format_table

    rows = []
    for n, e in result.parameters.items():
        rows.append({"name": n, "value": e["value"], "start": e["start"],
                     "stderr": e["stderr"] if math.isfinite(e["stderr"]) else None,
                     "ci": ("[" + ", ".join(f"{v:.4g}" for v in e["ci95"]) + "]") if all(
                         math.isfinite(v) for v in e["ci95"]) else "not determined",
                     "profile": ("[" + ", ".join(f"{v:.4g}" for v in e["ci95_profile"]) + "]")
                     if "ci95_profile" in e else "",
                     "bounds": f"[{e['bounds'][0]:.4g}, {e['bounds'][1]:.4g}]"})
    return format_table(rows, [("name", "parameter", ""), ("value", "fitted", ".5g"), ("stderr", "stderr", ".3g"),
                               ("ci", "95 % interval", ""), ("profile", "profile 95 %", ""),
                               ("start", "start", ".5g"), ("bounds", "bounds", "")])
