"""``seatfmu verify``: run a verification plan on a seat FMU, with a verdict.

A plan (``seatfmu.workflows.plan``) lists tests (random, sweep, resonance),
loads and limits. ``run_plan`` opens the FMU, checks that its variables can
play the roles the plan maps (names, type Real, causality, units), runs every
test for every load in worker processes, evaluates every limit and, with
``out``, writes ``results.json``, ``junit.xml`` and ``report.html``.
``seatfmu verify`` (seatfmu.cli.verify, also ``python -m
seatfmu.workflows.verify``) is the command line: exit 0 when every limit
holds, 1 when one fails, 2 when the plan or the FMU cannot be used.

Any FMI 2.0 Co-Simulation FMU can be verified: the plan's ``[fmu]`` table is
a mapping (seatfmu.fmu.mapping) and the tests are the lab's own
(seatfmu.lab.random_test, seatfmu.lab.sweep) on the mapped FMU, so a plan's
random test and ``seatfmu random`` on the same input give the same metrics.
Metrics made from outputs the FMU lacks are dropped.
"""

from __future__ import annotations

import json
import math
import os
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import EXIT_FAILED, EXIT_UNUSABLE, RunError
from ..fmu import mapping as fmu_mapping
from ..fmu.closed_loop import ControllerError
from ..fmu.mapping import FMUMapping, MappingError, file_sha256  # noqa: F401  (old import paths)
from ..lab.executor import Executor
from ..report import plain
from .notes import random_notes, sweep_notes
from .plan import PlanError, load_plan, resolve_plan, shipped_plans

EXIT_PASSED = 0  # and seatfmu.errors' EXIT_FAILED (a failed verdict), EXIT_UNUSABLE (an unusable plan)


# -- the FMU and its variables ---------------------------------------------------

@dataclass
class FMUInfo:
    """What the report states about the FMU."""

    path: str
    model_name: str
    guid: str
    sha256: str
    generation_tool: str
    mapping: FMUMapping
    native: bool  # our FMU with its own names: every metric, our parameter rules
    parameters: dict  # parameter name -> type
    notes: list = field(default_factory=list)


def check_unit(md, variable, role: str, plan_scale: float | None, where: str) -> tuple[float, str | None]:
    """seatfmu.fmu.mapping.check_unit, its refusal a PlanError (as before it moved)."""
    try:
        return fmu_mapping.check_unit(md, variable, role, plan_scale, where)
    except MappingError as exc:
        raise PlanError(str(exc)) from None


def inspect_fmu(plan, fmu=None) -> FMUInfo:
    """Open the FMU's model description and map the plan's roles onto its
    variables (seatfmu.fmu.mapping.map_fmu); raises PlanError for anything
    that makes it unusable."""
    from ..fmu import fmu_path

    spec = plan.fmu
    path = Path(fmu).resolve() if fmu is not None else spec.path or fmu_path()
    try:
        md = fmu_mapping.read_description(path)
        mapping = fmu_mapping.map_fmu(spec, path, md)
    except MappingError as exc:
        raise PlanError(str(exc)) from None
    params = {v.name: v.type for v in md.modelVariables if v.causality == "parameter"}
    return FMUInfo(path=str(path), model_name=md.modelName, guid=md.guid, sha256=file_sha256(path),
                   generation_tool=md.generationTool or "", mapping=mapping, native=mapping.native,
                   parameters=params, notes=list(mapping.notes))


def common_parameters(plan, info: FMUInfo) -> dict:
    """The parameters every load starts from: the FMU's start values, then
    the [fmu] parameter_file and the [fmu] parameters."""
    from ..fmu import parameters

    base = fmu_mapping.start_values(info.path)
    layers = []
    if plan.fmu.parameter_file is not None:
        from ..fmu import ssv

        try:  # the strict reader: root, namespace, names, types, units and bounds of the plan's FMU
            values = ssv.read(plan.fmu.parameter_file, fmu=info.path)
        except ssv.SSVError as exc:
            raise PlanError(f"[fmu] parameter_file: {exc}") from None
        layers.append((f"[fmu] parameter_file {plan.fmu.parameter_file.name}", values))
    layers.append(("[fmu] parameters", plan.fmu.parameters))
    common = dict(base)
    for where, values in layers:
        common.update(_convert(values, info, where, parameters))
    return common


def load_parameters(plan, info: FMUInfo) -> dict:
    """Complete parameter set of every load: :func:`common_parameters`, then the load's own."""
    from ..fmu import parameters

    common = common_parameters(plan, info)
    out = {}
    for load in plan.loads:
        full = {**common, **_convert(load.parameters, info, f"load {load.name!r}", parameters)}
        if info.native and plan.fmu.path is None:
            from ..fmu import check_parameters

            try:  # the rules the XML cannot state live in the FMU's C core
                full = check_parameters(full)
            except parameters.ParameterError as exc:
                raise PlanError(f"load {load.name!r}: {exc}") from None
        out[load.name] = full
    return out


def _convert(values: dict, info: FMUInfo, where: str, parameters) -> dict:
    out = {}
    for name, value in values.items():
        if name not in info.parameters:
            hint = parameters.unknown_hint(name, info.parameters, parameters.LISTING if info.native else None)
            raise PlanError(f"{where}: {name!r} is not a parameter of the FMU {Path(info.path).name}"
                            + (f"; {hint}" if hint else ""))
        try:
            out[name] = parameters.convert(name, value, info.path)
        except parameters.ParameterError as exc:
            raise PlanError(f"{where}: {exc}") from None
    return out


def open_fmu(info: FMUInfo, test=None):
    """The plan's FMU, open under the lab's names (seatfmu.fmu.SeatFMU on its
    mapping); with ``test``'s controller, in closed loop with it."""
    from ..fmu import SeatFMU

    controller = _controller(test, info)
    if controller is not None:
        from ..fmu.closed_loop import ClosedLoopFMU

        return ClosedLoopFMU(info.path, controller, instance_name=f"verify-{os.getpid()}")
    return SeatFMU(instance_name=f"verify-{os.getpid()}", mapping=info.mapping)


def _controller(test, info: FMUInfo):
    """``test``'s controller (None: none), on our seat FMU only."""
    controller = getattr(test, "controller", None)
    if controller is not None and info.mapping is not None and not info.mapping.native:
        raise PlanError(f"test {test.name!r}.controller: a controller runs in the loop with this project's seat "
                        f"FMU, not with {Path(info.path).name}")
    return controller


# -- the tests -------------------------------------------------------------------

def _band_average(x: np.ndarray, n: int) -> np.ndarray:
    k = len(x) // n
    return x[: k * n].reshape(k, n).mean(axis=1)


class _Spectrum:
    """The DFT X[j] = sum_k x[k] exp(-2 pi i j k / n) of a real record x
    (j = 0..n/2), computed in x's own memory: an even-length record is read
    as n/2 complex samples z[k] = x[2k] + i x[2k+1], transformed in place,
    and X taken from Z a block of bins at a time,
    X[j] = (Z[j] + conj Z[m-j]) / 2 - i exp(-2 pi i j / n) (Z[j] - conj Z[m-j]) / 2
    with m = n/2: the whole record's spectrum with no copy of it (numpy's
    rfft holds the record, a copy and the spectrum, three times its size).
    An odd-length record takes numpy's rfft."""

    def __init__(self, x: np.ndarray):
        self.n = len(x)
        if self.n % 2:
            self.full = np.fft.rfft(x)
            return
        self.full = None
        z = x.view(np.complex128)
        try:  # numpy >= 2.0: in place, and no plan of the record's length kept afterwards
            self.z = np.fft.fft(z, out=z)
        except TypeError:  # older numpy: scipy's, in place as well
            import scipy.fft

            self.z = scipy.fft.fft(z, overwrite_x=True, workers=1)

    def bins(self, j0: int, j1: int) -> np.ndarray:
        if self.full is not None:
            return self.full[j0:j1]
        m = self.z.size
        j = np.arange(j0, j1)
        zj, zc = self.z[j % m], np.conj(self.z[(m - j) % m])
        return 0.5 * (zj + zc) - 0.5j * np.exp(-2j * np.pi * j / self.n) * (zj - zc)


def input_check(a: np.ndarray, fs: float, target, tolerance: float | None, band, resolution_hz: float,
                overwrite: bool = False) -> dict:
    """The floor PSD the FMU received against the target.

    The estimate is the periodogram of the whole record, averaged over bands
    of ``resolution_hz``: for the synthesised record (one period of a sum of
    sines on the periodogram's own bins) it recovers each component's power
    exactly, with none of the statistical scatter (about +-20 % at 0.1 Hz
    from 2 minutes) a Welch estimate of a random-phase signal has. The
    deviation is max |PSD - target| over the band, relative to the target's
    peak there. ``band`` None: where the target exceeds 1 % of its peak.
    ``overwrite``: ``a`` may be changed (its mean removed in place). The
    bands are formed a block at a time: besides ``a`` only its spectrum is
    held whole."""
    x = np.ascontiguousarray(a, dtype=float) if overwrite else np.array(a, dtype=float)
    x -= x.mean()
    n = len(x)
    spectrum = _Spectrum(x)  # the record's DFT, computed in x's own memory
    step = 1.0 / (n * (1.0 / fs))  # np.fft.rfftfreq's bin spacing
    df = step  # f[1] - f[0]
    nb = max(1, int(round(resolution_hz / df)))
    bands = (n // 2) // nb
    fb, pb, tb = np.empty(bands), np.empty(bands), np.empty(bands)
    per_block = max(1, (1 << 16) // nb)  # bands a block: constant working memory
    for b0 in range(0, bands, per_block):
        b1 = min(bands, b0 + per_block)
        j0, j1 = 1 + b0 * nb, 1 + b1 * nb  # the bins of bands b0..b1-1 (bin 0, the mean, left out)
        f = np.arange(j0, j1) * step
        fb[b0:b1] = _band_average(f, nb)
        pb[b0:b1] = _band_average(2.0 * np.abs(spectrum.bins(j0, j1) / n) ** 2 / df, nb)
        tb[b0:b1] = _band_average(np.asarray(target(f), dtype=float), nb)
    del spectrum, x
    if band is None:
        above = np.nonzero(tb >= 0.01 * tb.max())[0]
        band = [float(fb[above[0]]), float(fb[above[-1]])]
    sel = (fb >= band[0]) & (fb <= band[1])
    peak = float(tb[sel].max())
    deviation = float(np.max(np.abs(pb[sel] - tb[sel])) / peak)
    shown = fb <= 20.0
    return {"deviation": deviation, "band_hz": band, "peak": peak,
            "tolerance_psd": None if tolerance is None else tolerance * peak,
            "frequency_hz": fb[shown], "psd": pb[shown], "target": tb[shown]}


def reference_scale(s: dict) -> float:
    """The input scale that sets a synthesised record's weighted floor rms
    (over the assessed samples, filtered from the first, as the Assessor
    does) to the test's ``reference_weighted_input``: what a laboratory aims at."""
    from scipy import signal

    from ..lab import iso2631
    from ..lab.random_test import default_settle_s, floor_input

    t, a, _, _ = floor_input(s["spectrum"], s["duration_s"], s["fs_hz"], s["seed"], None, s["method"], s["phi_max"])
    settle_s = default_settle_s(t[-1] - t[0]) if s["settle_s"] is None else s["settle_s"]
    k0 = max(int(np.searchsorted(t, t[0] + settle_s)), 1)
    weighted = signal.sosfilt(iso2631.weighting_sos(s["fs_hz"]), a[1:])[k0 - 1:]
    return s["reference_weighted_input"] / float(np.sqrt(np.mean(weighted ** 2)))


def plan_random(fmu, params: dict, s: dict) -> tuple[dict, dict, dict]:
    """A plan's random test: the lab's random_test on the open ``fmu`` with the
    test's settings ``s``; returns its metrics, curves and notes about the input."""
    from ..lab import excitation
    from ..lab.random_test import random_test

    reference = s["reference_weighted_input"]
    scale = reference_scale(s) if reference is not None and not s["floor_csv"] else 1.0
    # the input check first: it holds the whole record and its spectrum, which then are
    # gone before the test streams the record again (the two peaks do not add up)
    check = received_input_check(s, scale) if s["spectrum"] is not None else None
    result = random_test(params, s["spectrum"], s["duration_s"], s["fs_hz"], s["seed"], s["floor_csv"], s["method"],
                         s["phi_max"], s["settle_s"], fmu=fmu, excerpt_s=5.0, input_scale=scale)
    metrics = dict(result.metrics)
    for key in ("warnings", "beta_m"):  # a plan's notes say what matters (seatfmu.workflows.notes)
        metrics.pop(key, None)
    if "a_suspension" not in fmu.provides:
        metrics.pop("friction_locked_fraction", None)
    fs = result.fs
    info = {"input": result.input_label, "settle_s": result.settle_s, "sample_rate_hz": fs, "input_scale": scale}
    if reference is not None:
        metrics["seat_rms_wk_corrected"] = metrics["seat_rms_wk"] * reference / metrics["floor_rms_wk"]
        if str(s["spectrum"]).lower() in ("class1", "class2"):
            phi = s["phi_max"] or excitation.THESIS_CLASSES[str(s["spectrum"]).lower()]["phi_max"]
            info["equivalent_phi_max"] = phi * scale ** 2  # the same input from `seatfmu random --phi-max`
    f = result.psd["frequency_hz"]
    shown = f <= 20.0
    curves = {"psd": {"frequency_hz": f[shown], "floor": result.psd["floor"][shown],
                      "seat": result.psd["seat"][shown]}}
    if check is not None:
        metrics["input_psd_deviation"] = check["deviation"]
        curves["input"] = check
    # the worst event: 5 s around the largest seat acceleration after settling
    ex = result.excerpt
    curves["event"] = {"time_s": ex["time_s"], "a_floor": ex["a_floor"], "a_seat": ex["a_seat"]}
    if "travel" in fmu.provides:
        curves["event"]["travel"] = ex["travel"]
    info["notes"] = list(result.notes)
    return metrics, curves, info


def received_input_check(s: dict, scale: float) -> dict:
    """:func:`input_check` of the record a random test with settings ``s``
    gives the FMU (times ``scale``), against the spectrum's target: the record
    made once more, as one array checked in place."""
    from ..lab import excitation
    from ..lab.random_test import floor_record

    name = excitation.read_psd_csv(s["spectrum"]) if str(s["spectrum"]).lower().endswith(".csv") else s["spectrum"]
    kw = {"phi_max": s["phi_max"]} if s["phi_max"] is not None else {}
    level = scale ** 2

    def target(x):
        return level * excitation.spectrum_psd(x, name, **kw)

    floor = floor_record(s["spectrum"], s["duration_s"], s["fs_hz"], s["seed"], s["floor_csv"], s["method"],
                         s["phi_max"])
    fs = floor.fs
    received = floor.samples(floor.n if s["floor_csv"] else int(round(s["duration_s"] * fs)))
    del floor
    if not s["floor_csv"]:
        received *= scale
    return input_check(received, fs, target, s["input_tolerance"], s["input_band_hz"], s["input_resolution_hz"],
                       overwrite=True)


def run_sweep(test, params: dict, info: FMUInfo) -> tuple[dict, dict, dict]:
    """A plan's sweep or resonance test: the lab's sweep on the mapped FMU
    (in this worker), its ``at`` frequencies off the grid run too."""
    from ..lab.sweep import suspension_source, sweep

    s = test.settings
    extra = [f for f, _ in test.at if f not in s["frequencies_hz"]]
    common = dict(vehicle_frequency_hz=s["vehicle_frequency_hz"], workers=1, fmu_file=info.path, progress=False,
                  mapping=info.mapping, controller=_controller(test, info))
    result = sweep(params, [s["amplitude_pp_m"]], s["frequencies_hz"], **common)
    rows = list(result.rows)
    if extra:
        rows += [{**r, "on_grid": False} for r in sweep(params, [s["amplitude_pp_m"]], extra, **common).rows]
    summary = next(iter(result.summary.values()))
    keys = plan_metrics(test.kind)
    metrics = {k: summary[k] for k in summary if k in keys or k in ("all_settled", "breakaway_status")}
    grid = sorted((r for r in rows if r["on_grid"]), key=lambda r: r["frequency_hz"])
    curves = {"transmissibility": {"frequency_hz": [r["frequency_hz"] for r in grid],
                                   "seat": [r["transmissibility_seat"] for r in grid]}}
    has_suspension = suspension_source(info.mapping.provides) is not None  # from its travel or acceleration
    if has_suspension:
        curves["transmissibility"]["suspension"] = [r["transmissibility_suspension"] for r in grid]
    points = {}
    for f, limits in test.at:
        row = min(rows, key=lambda r: abs(r["frequency_hz"] - f))
        for panel in limits:
            if panel == "suspension" and not has_suspension:
                raise PlanError(f"test {test.name!r}: an 'at' suspension limit needs a travel or "
                                "suspension_acceleration output")
            points[f"{panel} at {f:g} Hz"] = row[f"transmissibility_{panel}"]
    return metrics, curves, {"at": points}


# the worst of the repeats, not their mean: counts and extremes (a stop impact in one run is one too many)
WORST_OF_REPEATS = ("stop_impacts", "max_abs_travel_m", "mtvv_seat", "crest_factor_seat", "input_psd_deviation",
                    "friction_locked_fraction")


def repeat_spread(values: list[float]) -> float:
    """The spread of repeated runs: the largest deviation from their mean,
    relative to the mean (ISO 10326-1: runs within +-5 % of their mean)."""
    mean = sum(values) / len(values)
    return max(abs(v - mean) for v in values) / abs(mean) if mean else 0.0


def run_repeated_random(test, params: dict, info: FMUInfo):
    """A random test of ``repeats`` records (seeds seed, seed + 1, ...): every
    metric the mean of the runs (the worst for WORST_OF_REPEATS), the spread
    of each limited metric judged against ``repeat_tolerance``; the curves
    are the first run's. Returns metrics, curves, extra, notes, checks."""
    from .plan import parse_limit

    s = test.settings
    runs = []
    with open_fmu(info, test) as fmu:
        for k in range(s["repeats"]):
            m, c, extra = plan_random(fmu, params, {**s, "seed": s["seed"] + k})
            extra.pop("notes")
            runs.append((m, c, extra, random_notes(m, params, s["input_tolerance"], lowest_hz(c))))
    off = _without_controller(test, params, info) if getattr(test, "without_controller", False) else None
    metrics, curves, extra, notes = runs[0]
    if len(runs) == 1:
        return (_with_ratios(metrics, off[0], extra) if off else metrics), curves, extra, notes, []
    metrics = dict(metrics)
    for key, v in runs[0][0].items():
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            continue
        values = [r[0][key] for r in runs]
        metrics[key] = max(values) if key in WORST_OF_REPEATS else sum(values) / len(values)
    # the standard's rule is for the seat's values, not for counts and extremes
    judged = [k for k in test.limits if k in metrics and k not in WORST_OF_REPEATS] or ["seat_rms_wk"]
    limit = parse_limit(f"<= {s['repeat_tolerance']!r}", "repeat_tolerance")
    checks, repeats = [], []
    for key in judged:
        values = [r[0][key] for r in runs]
        metrics[f"{key}_spread"] = repeat_spread(values)
        checks.append(_check(f"{key}_spread", limit, metrics[f"{key}_spread"]))
        repeats.append({"metric": key, "values": values, "mean": sum(values) / len(values),
                        "spread": metrics[f"{key}_spread"]})
    extra = {**extra, "repeats": {"seeds": [s["seed"] + k for k in range(len(runs))], "metrics": repeats}}
    notes = list(dict.fromkeys(f"seed {s['seed'] + k}: {n}" for k, r in enumerate(runs) for n in r[3]))
    metrics["repeats"] = len(runs)
    if off:
        metrics = _with_ratios(metrics, {k: sum(r[k] for r in off) / len(off) for k in off[0]}, extra)
    return metrics, curves, extra, notes, checks


def _without_controller(test, params: dict, info: FMUInfo) -> list[dict]:
    """The metrics of each repeat's record with the controller off: the same
    seat and damper model, its command inputs at their start values (0)."""
    from .plan import RATIO_METRICS

    s = test.settings
    out = []
    with open_fmu(info) as fmu:
        for k in range(s["repeats"]):
            m, _, _ = plan_random(fmu, params, {**s, "seed": s["seed"] + k})
            out.append({key: m[key] for key in RATIO_METRICS.values()})
    return out


def _with_ratios(metrics: dict, off: dict, extra: dict) -> dict:
    """``metrics`` with each *_ratio (with the controller over without); the values without go to ``extra``."""
    from .plan import RATIO_METRICS

    extra["without_controller"] = dict(off)
    return {**metrics, **{ratio: metrics[key] / off[key] if off[key] else math.inf
                          for ratio, key in RATIO_METRICS.items()}}


def run_exposure(test, params: dict, info: FMUInfo) -> tuple[dict, dict, dict]:
    """A plan's exposure test: each task a random test through the stepping
    protocol (as a random test of the plan), the day judged by
    seatfmu.workflows.exposure."""
    from . import exposure
    from .plan import RANDOM_DEFAULTS

    rows = []
    with open_fmu(info) as fmu:
        for task in test.settings["tasks"]:
            if task.idle:
                rows.append(exposure.task_result(task, None))
                continue
            s = {**RANDOM_DEFAULTS, "spectrum": task.spectrum, "floor_csv": task.floor_csv,
                 "duration_s": task.duration_s, "seed": task.seed, "method": task.method, "phi_max": task.phi_max,
                 "fs_hz": test.settings["fs_hz"]}
            m, c, extra = plan_random(fmu, params, s)
            extra.pop("notes")
            rows.append(exposure.task_result(task, m, extra["input"], random_notes(m, params, None, lowest_hz(c))))
    day = exposure.combine(rows)
    metrics = {k: day[k] for k in plan_metrics("exposure")}
    if info.mapping.counter is None:  # the FMU counts no impacts: not zero, unknown
        metrics.pop("stop_impacts")
    metrics.update(a8_verdict=day["a8_verdict"], vdv_verdict=day["vdv_verdict"])
    # a limit on the hours judges the hours a longer day would take (null beyond 24 h in the results)
    return metrics, {"exposure": {"tasks": rows, "day": day}}, {"notes": day["notes"],
                                                                "check_values": day["hours_unbounded"]}


def plan_metrics(kind: str):
    from .plan import METRICS

    return METRICS[kind]


def run_job(test, load_name: str, params: dict, info: FMUInfo) -> dict:
    """One test with one load: metrics, checks, curves, notes and its time (s)."""
    import time

    started = time.perf_counter()
    result = _run_job(test, load_name, params, info)
    result["time_s"] = time.perf_counter() - started
    return result


def _run_job(test, load_name: str, params: dict, info: FMUInfo) -> dict:
    repeat_checks = []
    if test.kind == "random":
        metrics, curves, extra, notes, repeat_checks = run_repeated_random(test, params, info)
        at = {}
    elif test.kind == "exposure":
        metrics, curves, extra = run_exposure(test, params, info)
        at = {}
        notes = extra.pop("notes")
    else:
        metrics, curves, extra = run_sweep(test, params, info)
        at = extra.pop("at")
        notes = sweep_notes(metrics, params)
    checks = []
    values = {**metrics, **extra.pop("check_values", {})}
    for metric, limit in test.limits.items():
        if metric not in metrics:
            raise PlanError(f"test {test.name!r}: metric {metric!r} is not available from this FMU "
                            "(it lacks the output it is made from)")
        checks.append(_check(metric, limit, values[metric]))
    checks += repeat_checks
    tol = test.settings.get("input_tolerance")
    if tol is not None:
        from .plan import parse_limit

        checks.append(_check("input_psd_deviation", parse_limit(f"<= {tol!r}", "input_tolerance"),
                             metrics["input_psd_deviation"]))
    for f, limits in test.at:
        for panel, limit in limits.items():
            name = f"{panel} at {f:g} Hz"
            checks.append(_check(name, limit, at[name]))
    metrics.update(at)
    return {"name": test.name, "load": load_name, "kind": test.kind, "metrics": metrics, "checks": checks,
            "passed": all(c["passed"] for c in checks), "curves": curves, "input": extra, "notes": notes}


def lowest_hz(curves: dict) -> float | None:
    """The lowest frequency of the input check's band (None without a target spectrum)."""
    check = curves.get("input")
    return None if check is None else float(check["band_hz"][0])


def _check(metric: str, limit, value) -> dict:
    value = None if value is None else float(value)
    return {"metric": metric, "limit": limit.text, "value": value, "passed": limit.holds(value),
            "margin": limit.margin(value)}


def _worker(job: tuple) -> tuple:
    key, test, load_name, params, info = job
    try:
        return key, run_job(test, load_name, params, info), None
    except PlanError as exc:
        return key, None, str(exc)
    except ControllerError as exc:  # e.g. the load's damper_model takes no command
        return key, None, f"test {test.name!r}, load {load_name!r}: controller: {exc.message}"
    except Exception as exc:  # an FMU failing during a run: the FMU cannot be used
        return key, None, f"test {test.name!r}, load {load_name!r}: {type(exc).__name__}: {str(exc).splitlines()[0]}"


# -- regression against a baseline -------------------------------------------------

REGRESSION_CURVES = {"transmissibility": ("seat", "suspension"), "psd": ("floor", "seat")}


def check_baseline(base, path, runs: list[tuple[str, str]]) -> None:
    """A baseline (a verify results.json) the plan's ``runs`` (test name,
    load) can be compared with: the shape regression_checks reads, and at
    least one of the runs in it (a baseline of another plan would pass with
    no check at all). PlanError naming the file and what is wrong."""
    where = f"--baseline {path}"
    if not isinstance(base, dict) or not isinstance(base.get("tests"), list):
        raise PlanError(f"{where}: not a seatfmu verify result (no list of tests)")
    have = set()
    for i, t in enumerate(base["tests"]):
        if not (isinstance(t, dict) and isinstance(t.get("name"), str) and isinstance(t.get("load"), str)
                and isinstance(t.get("metrics"), dict) and isinstance(t.get("curves", {}), dict)):
            raise PlanError(f"{where}: tests[{i}] is not a verify test result (name, load, metrics, curves)")
        for curve, columns in REGRESSION_CURVES.items():
            c = t.get("curves", {}).get(curve)
            if c is not None and not _columns(c, ("frequency_hz", *columns)):
                raise PlanError(f"{where}: tests[{i}] ({t['name']!r}, {t['load']!r}): curve {curve!r} is not "
                                "columns of numbers of one length")
        have.add((t["name"], t["load"]))
    if not have & set(runs):
        raise PlanError(f"{where}: holds none of this plan's tests and loads (it has "
                        f"{', '.join(sorted(f'{n!r} / {ld!r}' for n, ld in have)[:3]) or 'none'}): "
                        "a baseline of another plan compares nothing")


def _columns(curve, names) -> bool:
    """``curve`` is {name: [number or null, ...]} with every present column of one, non-zero length."""
    if not isinstance(curve, dict):
        return False
    cols = [curve[k] for k in names if k in curve]
    return all(isinstance(c, list) and c and len(c) == len(cols[0])
               and all(v is None or (isinstance(v, (int, float)) and not isinstance(v, bool)) for v in c)
               for c in cols)


def regression_checks(result: dict, baseline: dict, rtol: float) -> list[dict]:
    """Every numeric metric within rtol of the baseline's (relative), every
    curve within rtol of the baseline curve's peak at every point."""
    base = next((b for b in baseline["tests"] if b["name"] == result["name"] and b["load"] == result["load"]), None)
    if base is None:
        return []
    checks = []
    for key, old in base["metrics"].items():
        new = result["metrics"].get(key)
        if isinstance(old, bool) or not isinstance(old, (int, float)) or not isinstance(new, (int, float)):
            continue
        drift = abs(new - old) / abs(old) if old else abs(new)
        checks.append({"metric": f"baseline {key}", "limit": f"within {rtol:g} of {old:.6g}", "value": float(new),
                       "passed": drift <= rtol, "margin": rtol - drift})
    for curve, columns in REGRESSION_CURVES.items():
        old_c, new_c = base.get("curves", {}).get(curve), result["curves"].get(curve)
        if not old_c or not new_c:
            continue
        for col in columns:
            if col not in old_c or col not in new_c:
                continue
            fo, fn = np.asarray(old_c["frequency_hz"], float), np.asarray(new_c["frequency_hz"], float)
            vo, vn = np.asarray(old_c[col], float), np.asarray(new_c[col], float)
            if fo.shape != fn.shape or not np.allclose(fo, fn):
                checks.append({"metric": f"baseline {curve} {col}", "limit": "same frequencies as the baseline",
                               "value": None, "passed": False, "margin": -math.inf})
                continue
            drift = float(np.max(np.abs(vn - vo)) / np.max(np.abs(vo)))
            checks.append({"metric": f"baseline {curve} {col}", "limit": f"within {rtol:g} of the baseline's peak",
                           "value": drift, "passed": drift <= rtol, "margin": rtol - drift})
    return checks


# -- the plan --------------------------------------------------------------------

def run_plan(plan, fmu=None, out=None, workers: int | None = None, baseline=None, resume: bool = False,
             progress: bool = False, scheduler: str | None = None, client=None,
             step_timeout: float | None = None) -> dict:
    """Run every test of ``plan`` (a Plan or a path) for each of its loads.

    ``fmu``: an FMU path instead of the plan's; ``out``: directory for
    results.json, junit.xml, report.html, parameters.ssv and manifest.json
    (seatfmu.results.write), and the finished tests (a
    seatfmu.results.Checkpoint) that ``resume`` continues from; ``workers``,
    ``scheduler``, ``client``: where the tests run (seatfmu.lab.executor); ``baseline``: a
    previous ``out`` to compare against with the plan's [regression] rtol;
    ``step_timeout``: seconds an FMU call in a worker process may take
    (default seatfmu.fmu.watchdog.STEP_TIMEOUT_S).
    Raises PlanError when the plan or the FMU cannot be used (it crashed, or hung in a call)."""
    plan = plan if not isinstance(plan, (str, Path)) else load_plan(plan)
    try:
        return _run_plan(plan, fmu, out, workers, baseline, resume, progress, scheduler, client, step_timeout)
    except PlanError as exc:
        msg = str(exc)
        raise PlanError(msg if msg.startswith(str(plan.path)) else f"{plan.path}: {msg}") from None
    finally:
        if out is not None:  # a run that failed before writing gives its claim on ``out`` up
            from ..results import release

            release(out)


def _run_plan(plan, fmu, out, workers, baseline, resume, progress, scheduler=None, client=None,
              step_timeout=None) -> dict:
    info = inspect_fmu(plan, fmu)
    params = load_parameters(plan, info)
    base = None
    if baseline is not None:
        bpath = Path(baseline) / "results.json"
        try:
            base = json.loads(bpath.read_text())
        except (OSError, ValueError) as exc:
            raise PlanError(f"{bpath}: not a readable baseline ({exc})") from None
    jobs = [(f"{ti}-{li}", test, ld, params[ld], info) for ti, test in enumerate(plan.tests)
            for li, ld in enumerate(test.loads)]
    if base is not None:  # before any test runs: a baseline that cannot be compared is refused, not passed
        check_baseline(base, bpath, [(j[1].name, j[2]) for j in jobs])
    checkpoint = _checkpoint(plan, info, Path(out), resume) if out is not None else None
    done = dict(checkpoint.done) if checkpoint is not None else {}
    todo = [j for j in jobs if j[0] not in done]
    workers = max(1, min(workers or os.cpu_count() or 1, len(todo) or 1))
    # each job opens the plan's FMU itself; another exporter's always in a worker process
    with Executor(workers, fmu=False, mapping=info.mapping, scheduler=scheduler, client=client,
                  step_timeout=step_timeout) as pool:
        try:
            for _, answer in pool.as_completed(_worker, todo):
                key, result = _collect(answer)
                done[key] = result
                if checkpoint is not None:
                    checkpoint.put(key, plain(result))
        except RunError as exc:  # the FMU crashed or hung: the plan's verdict is no verdict
            raise PlanError(str(exc)) from None
    results = [done[j[0]] for j in jobs]
    for r in results:
        r["checks"] = [c for c in r["checks"] if not c["metric"].startswith("baseline ")]
        if base is not None:
            r["checks"] += regression_checks(r, base, plan.regression_rtol)
        r["passed"] = all(c["passed"] for c in r["checks"])
    summary = {
        "passed": all(r["passed"] for r in results),
        "plan": {"path": str(plan.path), "title": plan.title, "sha256": plan.sha256,
                 "regression_rtol": plan.regression_rtol, "baseline": None if baseline is None else str(baseline)},
        "fmu": {"path": info.path, "model_name": info.model_name, "guid": info.guid, "sha256": info.sha256,
                "generation_tool": info.generation_tool, "notes": info.notes, "native": info.native,
                "variables": {r: n for r, n in info.mapping.names.items()}, "scale": info.mapping.scale},
        "parameters": params,
        "tests": results,
        "resumed": sorted(k for k in done if k not in {j[0] for j in todo}),
    }
    if out is not None:
        write_outputs(summary, Path(out), common_parameters(plan, info))
        checkpoint.remove()
    return summary


def _collect(answer: tuple) -> tuple:
    key, result, error = answer
    if error is not None:
        raise PlanError(error)
    return key, result


def _fingerprint(plan, info) -> dict:
    return {"plan_sha256": plan.sha256, "fmu_sha256": info.sha256}


def _checkpoint(plan, info, out: Path, resume: bool):
    """The finished tests of this run (seatfmu.results.Checkpoint), with those
    of an earlier run of the same plan on the same FMU when resuming."""
    from ..results import Checkpoint, ResumeError, check_out

    # before any test runs: this run's directory (locked, holding nothing but an earlier verify result)
    check_out(out, command="verify", known=VERIFY_FILES)
    try:
        return Checkpoint(out, "verify", _fingerprint(plan, info), resume=resume)
    except ResumeError:
        raise PlanError(f"{out}: --resume: this directory holds a run of another plan or FMU; "
                        "remove it or run without --resume") from None


# -- outputs ---------------------------------------------------------------------

VERIFY_FILES = ("results.json", "junit.xml", "report.html", "parameters.ssv")


def write_outputs(summary: dict, out: Path, parameters: dict | None = None) -> dict:
    """results.json, junit.xml, report.html and parameters.ssv (``parameters``:
    the set every load starts from; default the first load's) in ``out``,
    written whole or not at all, manifest.json last (seatfmu.results)."""
    from .. import report, results
    from ..report_html import write_report

    if parameters is None:
        parameters = next(iter(summary["parameters"].values()), {})
    foreign = None if summary["fmu"].get("native", True) else summary["fmu"]["path"]

    def files(stage):
        return {"results": report.write_json(stage / "results.json", summary),
                "junit": write_junit(summary, stage / "junit.xml"),
                "report": write_report(summary, stage / "report.html"),
                "parameters": report.write_parameters(stage, parameters, "verify", fmu=foreign)}

    return results.write(out, "verify", files, known=VERIFY_FILES)


def write_junit(summary: dict, path: Path) -> Path:
    """One testsuite per test, one testcase per load and limit."""
    from xml.etree import ElementTree as ET

    root = ET.Element("testsuites", name=summary["plan"]["title"])
    by_test: dict[str, list] = {}
    for r in summary["tests"]:
        by_test.setdefault(r["name"], []).append(r)
    for name, runs in by_test.items():
        cases = [(r, c) for r in runs for c in r["checks"]]
        failures = sum(not c["passed"] for _, c in cases)
        suite = ET.SubElement(root, "testsuite", name=name, tests=str(len(cases)), failures=str(failures),
                              errors="0", skipped="0")
        suite.set("time", f"{sum(r.get('time_s', 0.0) for r in runs):.3f}")
        for r, c in cases:
            case = ET.SubElement(suite, "testcase", classname=f"{name}.{r['load']}",
                                 name=f"{r['load']}: {c['metric']} {c['limit']}", time=f"{case_time(r):.3f}")
            if not c["passed"]:
                failure = ET.SubElement(case, "failure", message=check_text(c), type="LimitFailed")
                failure.text = check_text(c)
            if r.get("notes"):  # what the tester writes in the margin, on every case of the run
                ET.SubElement(case, "system-out").text = "\n".join(f"note: {n}" for n in r["notes"])
    for element in root.iter():  # what XML 1.0 cannot hold (a control character from the Python API's names)
        element.text = _xml_text(element.text)
        for key, value in element.attrib.items():
            element.set(key, _xml_text(value))
    ET.ElementTree(root).write(path, encoding="utf-8", xml_declaration=True)
    return path


_XML_ILLEGAL = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ufffe\uffff]")


def _xml_text(text):
    return text if text is None else _XML_ILLEGAL.sub("\ufffd", text)


def case_time(run: dict) -> float:
    """A testcase's time: its run's time shared among the run's limits (the
    run is timed once; the suite's time is the runs' total)."""
    return run.get("time_s", 0.0) / max(len(run["checks"]), 1)


def _fmt(v) -> str:
    return "-" if v is None else f"{v:.4g}" if isinstance(v, float) else str(v)


def check_text(c: dict) -> str:
    return f"{c['metric']} = {_fmt(c['value'])}, limit {c['limit']}, margin {_fmt(c['margin'])}"


def verdict_table(summary: dict) -> str:
    """The one-screen verdict: one line per test, load and limit."""
    rows = [("test", "load", "metric", "value", "limit", "margin", "")]
    for r in summary["tests"]:
        for c in r["checks"]:
            rows.append((r["name"], r["load"], c["metric"], _fmt(c["value"]), c["limit"], _fmt(c["margin"]),
                         "pass" if c["passed"] else "FAIL"))
        if not r["checks"]:
            rows.append((r["name"], r["load"], "(no limits)", "", "", "", "pass"))
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(row, widths)).rstrip() for row in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    notes = [f"note: {r['name']} [{r['load']}]: {n}" for r in summary["tests"] for n in r.get("notes", [])]
    lines += notes
    n = sum(len(r["checks"]) for r in summary["tests"])
    failed = sum(not c["passed"] for r in summary["tests"] for c in r["checks"])
    lines.append(f"{summary['plan']['title']}: {'PASSED' if summary['passed'] else 'FAILED'} "
                 f"({n - failed} of {n} limits hold)")
    return "\n".join(lines)


# -- a plan with another mapping ---------------------------------------------------

def with_mapping(plan, mapping_file):
    """The plan with a mapping file's table instead of its own [fmu] table
    (its fingerprint then covers both: a resumed run is of the same pair)."""
    import hashlib
    from dataclasses import replace

    try:
        spec = fmu_mapping.read_mapping(mapping_file)
    except MappingError as exc:
        raise PlanError(str(exc)) from None
    if spec.path is None and plan.fmu.path is not None:
        spec = replace(spec, path=plan.fmu.path)
    digest = hashlib.sha256((plan.sha256 + Path(mapping_file).read_text(encoding="utf-8")).encode()).hexdigest()
    return replace(plan, fmu=spec, sha256=digest)


def assert_plan(plan, **kw) -> dict:
    """Run a plan from a test function (``run_plan``'s arguments); raises
    AssertionError listing every failed limit, returns the results."""
    summary = run_plan(plan, **kw)
    failed = [f"{r['name']} [{r['load']}]: {check_text(c)}" for r in summary["tests"] for c in r["checks"]
              if not c["passed"]]
    assert not failed, "limits failed:\n" + "\n".join(failed)
    return summary


if __name__ == "__main__":  # python -m seatfmu.workflows.verify (documented): the CLI's verify command
    from ..cli import main

    sys.exit(main(["verify", *sys.argv[1:]]))
