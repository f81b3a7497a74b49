"""Parametric studies: one-at-a-time variations around a preset, or full
grids, by either method (the FMU in the time domain or the equivalent
linearisation), run on the one executor (seatfmu.lab.executor).

By default worker processes on this machine run the cases (no set-up);
``scheduler`` connects to a running Dask cluster instead. A failing case is reported in its row (``error``) with its parameters and
does not stop the study.

Metrics per case:
- harmonic, at ``amplitude_pp``: seat peak transmissibility and its
  frequency, seat transmissibility at the vehicle frequency, max |travel|;
- random, for ``spectrum``: seat acceleration PSD at the vehicle frequency
  and the SEAT value (ISO 10326-1, Wk weighting).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import asdict, dataclass

import numpy as np

from ..analysis import linearized
from ..errors import UsageError
from ..lab import excitation
from ..lab.executor import Executor, worker_fmu
from ..lab.sweep import DEFAULT_FREQUENCIES, DEFAULT_VEHICLE_FREQUENCY_HZ

class StudyError(UsageError, ValueError):
    """A study that cannot run as asked; the message names the setting."""


DEFAULT_VARY = ("Kc", "Cc", "K1A", "C1A", "C1B", "Vs", "FCD", "ms", "beta")
DEFAULT_FACTORS = (0.5, 0.75, 1.25, 1.5)
# Parameters that come in pairs in the model: a study varies them together.
TIED = {"K1B": ("K1B_ext", "K1B_comp")}
METRICS = ("peak_seat", "peak_seat_frequency_hz", "seat_at_vehicle_frequency", "psd_seat_at_vehicle_frequency",
           "seat_value", "max_abs_travel_m")
CSV_COLUMNS = ["parameter", "value", "factor", "method"] + list(METRICS) + ["error"]
# The metrics a sensitivity table and plot show, with the plot's panel titles.
SENSITIVITY_METRICS = {"peak_seat": "seat peak transmissibility", "seat_at_vehicle_frequency": "seat at vehicle freq.",
                       "seat_value": "SEAT (Wk)", "max_abs_travel_m": "max |travel|"}


@dataclass(frozen=True)
class StudySettings:
    method: str = "linearized"  # or "fmu"
    amplitude_pp: float = 0.025  # harmonic metrics (thesis: Z0 = 0.0125 m)
    frequencies_hz: tuple = DEFAULT_FREQUENCIES
    vehicle_frequency_hz: float = DEFAULT_VEHICLE_FREQUENCY_HZ
    spectrum: str = "class2"
    random_duration_s: float = 120.0  # FMU method
    random_df_hz: float = 0.1  # linearised bands, the FMU's Welch resolution
    seed: int = 0


@dataclass(frozen=True)
class Case:
    parameter: str  # what was varied ("baseline", a name, or "A+B" on a grid)
    value: str      # its value(s) as text
    factor: float | None
    params: dict


def parse_values(text: str, base: float) -> list[tuple[float, float | None]]:
    """``v1,v2`` absolute values or ``x0.5,x1.5`` factors of ``base``:
    [(value, factor or None)]."""
    out = []
    for item in (s.strip() for s in text.split(",") if s.strip()):
        if item[0] in "x*":
            factor = float(item[1:])
            out.append((base * factor, factor))
        else:
            out.append((float(item), None))
    if not out:
        raise ValueError(f"no values in {text!r}")
    return out


def _with(params: dict, name: str, value: float) -> dict:
    p = dict(params)
    for n in TIED.get(name, (name,)):
        p[n] = value
    return p


def _base_value(params: dict, name: str) -> float:
    names = TIED.get(name, (name,))
    for n in names:
        if n not in params:
            raise ValueError(f"unknown parameter {name!r}")
    return float(params[names[0]])


def one_at_a_time(base: dict, vary: dict[str, list[tuple[float, float | None]]] | None = None) -> list[Case]:
    """The baseline and each parameter varied alone."""
    if vary is None:
        vary = {n: [(_base_value(base, n) * f, f) for f in DEFAULT_FACTORS] for n in DEFAULT_VARY}
    cases = [Case("baseline", "", 1.0, dict(base))]
    for name, values in vary.items():
        _base_value(base, name)
        for value, factor in values:
            cases.append(Case(name, f"{value:g}", factor, _with(base, name, value)))
    return cases


def grid(base: dict, vary: dict[str, list[tuple[float, float | None]]]) -> list[Case]:
    """Every combination of the given values."""
    names = list(vary)
    cases = []
    for combo in itertools.product(*(vary[n] for n in names)):
        p = dict(base)
        for n, (value, _) in zip(names, combo):
            _base_value(base, n)
            p = _with(p, n, value)
        factors = [f for _, f in combo]
        factor = math.prod(factors) if all(f is not None for f in factors) else None
        cases.append(Case("+".join(names), ";".join(f"{v:g}" for v, _ in combo), factor, p))
    return cases


# -- one case -----------------------------------------------------------------


def _metrics_linearized(p: dict, s: StudySettings) -> dict:
    h = linearized.harmonic_response(p, np.asarray(s.frequencies_hz), s.amplitude_pp)
    if not np.all(h.converged):
        bad = np.asarray(s.frequencies_hz)[~np.asarray(h.converged)]
        raise RuntimeError(f"linearisation did not converge at {bad.tolist()} Hz")
    summary = linearized.harmonic_summary(h, s.vehicle_frequency_hz)
    f = np.arange(s.random_df_hz, 20.0 + 1e-9, s.random_df_hz)
    r = linearized.random_response(p, f, excitation.spectrum_psd(f, s.spectrum))
    metrics = {k: summary[k] for k in ("peak_seat", "peak_seat_frequency_hz", "seat_at_vehicle_frequency",
                                         "max_abs_travel_m")}
    metrics["psd_seat_at_vehicle_frequency"] = float(np.interp(s.vehicle_frequency_hz, r.f, r.psd_seat))
    metrics["seat_value"] = r.seat_value
    return metrics


def _metrics_fmu(p: dict, s: StudySettings, fmu_file: str, mapping=None) -> dict:
    from ..lab.random_test import random_test
    from ..lab.sweep import run_frequency

    fmu = worker_fmu(fmu_file, mapping)
    rows = [run_frequency(fmu, p, f, s.amplitude_pp) for f in s.frequencies_hz]
    vehicle = next((r for r in rows if r["frequency_hz"] == s.vehicle_frequency_hz), None)
    vehicle = vehicle or run_frequency(fmu, p, s.vehicle_frequency_hz, s.amplitude_pp)
    peak = max(rows, key=lambda r: r["transmissibility_seat"])
    rnd = random_test(p, s.spectrum, duration=s.random_duration_s, seed=s.seed, fmu=fmu)
    f = rnd.psd["frequency_hz"]
    return {
        "peak_seat": peak["transmissibility_seat"],
        "peak_seat_frequency_hz": peak["frequency_hz"],
        "seat_at_vehicle_frequency": vehicle["transmissibility_seat"],
        "psd_seat_at_vehicle_frequency": float(np.interp(s.vehicle_frequency_hz, f, rnd.psd["seat"])),
        "seat_value": rnd.metrics["seat_value"],
        # (another FMU may have no travel output: not reported)
        "max_abs_travel_m": max(r["max_abs_travel_m"] for r in rows) if "travel" in fmu.provides else None,
    }


def _row(case: Case, settings: StudySettings, error: str = "") -> dict:
    return {"parameter": case.parameter, "value": case.value, "factor": case.factor, "method": settings.method,
            **{m: None for m in METRICS}, "error": error, "params": case.params}


def run_case(case: Case, settings: StudySettings, fmu_file: str | None, mapping=None) -> dict:
    """Metrics of one case (``mapping``: another seat FMU's, by the FMU
    method only); an exception becomes the row's ``error``."""
    row = _row(case, settings)
    try:
        if settings.method == "linearized":
            row.update(_metrics_linearized(case.params, settings))
        elif settings.method == "fmu":
            row.update(_metrics_fmu(case.params, settings, fmu_file, mapping))
        else:
            raise ValueError(f"unknown method {settings.method!r} (linearized or fmu)")
    except Exception as exc:  # reported with the case's parameters, the study goes on
        row["error"] = f"{type(exc).__name__}: {exc}"
    return row


# -- the study on the executor ----------------------------------------------------------


def refused(cases: list[Case], settings: StudySettings, mapping=None) -> dict[int, dict]:
    """One validation for every method: the FMU judges each case's
    parameters (seatfmu.fmu.check_parameters), so that the linearised method
    refuses what the FMU method refuses. {index: error row} of the refused.
    (Another seat FMU judges its cases when each starts: a refused one's row
    holds its error.)"""
    from ..fmu import check_parameters
    from ..fmu.parameters import ParameterError

    out = {}
    if mapping is not None and not mapping.native:
        return out
    for i, case in enumerate(cases):
        try:
            check_parameters(case.params)
        except ParameterError as exc:
            out[i] = _row(case, settings, f"ParameterError: {exc}")
    return out


def _case_key(i: int) -> str:
    return str(i)  # the cases and settings are in the checkpoint's fingerprint


def run_study(cases: list[Case], settings: StudySettings = StudySettings(), scheduler: str | None = None,
              workers: int | None = None, progress: bool = True, client=None, checkpoint=None,
              mapping=None) -> list[dict]:
    """Run every case on the executor; rows in the order of ``cases``.

    ``client``: an existing dask.distributed Client; else ``scheduler``
    (address of a running scheduler); else ``workers`` worker processes
    (default: all cores; 1: this process). A case the FMU
    refuses is not run (its row says why). ``checkpoint``: a
    seatfmu.results.Checkpoint that records each finished case and supplies
    those an interrupted study already finished. ``mapping``: another seat
    FMU (seatfmu.fmu.mapping), by the FMU method (our linearisation is our
    model's).
    """
    if mapping is not None and not mapping.native and settings.method != "fmu":
        raise StudyError(f"method {settings.method!r}: the equivalent linearisation is this project's model, "
                         f"not {mapping.path}'s: use method 'fmu'")
    rows: list[dict | None] = [None] * len(cases)
    for i, row in refused(cases, settings, mapping).items():
        rows[i] = row
    if checkpoint is not None:
        for i in range(len(cases)):
            rows[i] = rows[i] or checkpoint.get(_case_key(i))
    todo = [i for i, r in enumerate(rows) if r is None]
    if not todo:
        return rows
    from ..report import progress_bar

    with Executor(workers, fmu=settings.method == "fmu", scheduler=scheduler, client=client, mapping=mapping,
                  inline=workers == 1) as pool:
        with progress_bar(len(cases), "study", "case", progress, initial=len(cases) - len(todo)) as bar:
            for k, row in pool.as_completed(run_case, [cases[i] for i in todo], settings, pool.fmu_file,
                                            pool.mapping, return_exceptions=True):
                i = todo[k]
                # run_case reports a failing case in its row: an exception here is the worker itself
                rows[i] = _row(cases[i], settings, f"worker failed: {row}") if isinstance(row, Exception) else row
                if checkpoint is not None and not rows[i]["error"].startswith("worker failed"):
                    checkpoint.put(_case_key(i), rows[i])  # a lost worker is tried again on --resume
                bar.update()
    return rows


def run_serial(cases: list[Case], settings: StudySettings = StudySettings()) -> list[dict]:
    """The same cases in this process, one after another (for comparison)."""
    fmu_file = None
    if settings.method == "fmu":
        from ..fmu import fmu_path

        fmu_file = str(fmu_path())
    bad = refused(cases, settings)
    return [bad[i] if i in bad else run_case(c, settings, fmu_file) for i, c in enumerate(cases)]


# -- output -----------------------------------------------------------------------

# Units of the plotted metrics (docs/metrics.md); "1": a ratio, no unit on the axis.
METRIC_UNITS = {"peak_seat": "1", "seat_at_vehicle_frequency": "1", "seat_value": "1", "max_abs_travel_m": "m"}
GRID_CELL_TEXT_MAX = 8  # values printed in the heat-map cells up to this many per axis
GRID_MAX_SLICES = 4  # grids of more than 2 parameters: heat maps for this many combinations of the others


def _is_grid(rows: list[dict]) -> bool:
    return bool(rows) and rows[0]["parameter"] != "baseline"  # one_at_a_time() puts the baseline first


def _baseline(rows: list[dict]) -> dict | None:
    return next((r for r in rows if r["parameter"] == "baseline" and not r["error"]), None)


def _value(row: dict, name: str) -> float:
    """The value of parameter ``name`` (a tied pair: its first member) in a case."""
    return float(row["params"][TIED.get(name, (name,))[0]])


def _change_pct(row: dict, base: dict, metric: str) -> float | None:
    if not base[metric]:
        return None  # no relative change from zero
    return 100 * (row[metric] / base[metric] - 1)


def _extremes(rows: list[dict], name: str) -> tuple[dict, dict] | None:
    """The successful cases of ``name`` (one at a time) at its lowest and highest value."""
    sel = sorted((r for r in rows if r["parameter"] == name and not r["error"]), key=lambda r: _value(r, name))
    return (sel[0], sel[-1]) if sel else None


def _varied_alone(rows: list[dict]) -> list[str]:
    return list(dict.fromkeys(r["parameter"] for r in rows if r["parameter"] != "baseline"))


def sensitivity(rows: list[dict]) -> list[dict]:
    """Direction of change of each metric per one-at-a-time parameter:
    relative change (%) from the baseline at the lowest and highest value
    (one value: both the same; None where the baseline metric is 0)."""
    base = _baseline(rows)
    if base is None or _is_grid(rows):
        return []
    out = []
    for name in _varied_alone(rows):
        ends = _extremes(rows, name)
        if ends is None:
            continue
        lo, hi = ends
        entry = {"parameter": name, "low": lo["value"], "high": hi["value"]}
        for m in SENSITIVITY_METRICS:
            entry[f"{m}_change_pct_low"] = _change_pct(lo, base, m)
            entry[f"{m}_change_pct_high"] = _change_pct(hi, base, m)
        out.append(entry)
    return out


def _unit(name: str) -> str:
    """A parameter's unit from the model description ("" if it has none)."""
    from ..fmu.parameters import variables

    v = variables().get(TIED.get(name, (name,))[0])
    return (v.unit or "") if v is not None else ""


def _axis_label(name: str) -> str:
    unit = _unit(name)
    return f"{name} ({unit})" if unit else name


def _metric_label(metric: str) -> str:
    unit = METRIC_UNITS.get(metric, "1")
    return SENSITIVITY_METRICS[metric] + ("" if unit == "1" else f" ({unit})")


def _level(row: dict, name: str) -> str:
    """A tornado bar's label: the factor if the case gave one, else the value and unit."""
    if row["factor"] is not None:
        return f"×{row['factor']:g}"
    unit = _unit(name)
    return f"{_value(row, name):g}" + (f" {unit}" if unit else "")


def tornado(rows: list[dict], metric: str) -> list[dict]:
    """What the tornado panel of ``metric`` draws, top bar first: per
    parameter varied one at a time, ``low_pct`` and ``high_pct`` (the
    sensitivity table's change from the baseline at the lowest and highest
    value), ``swing`` (the width of the pair, 0 included), the labels, and
    ``note``: why a parameter has no bars ("n/a ..."), or which of its cases
    failed. Sorted by swing, largest first; parameters without bars last."""
    base = _baseline(rows)
    table = {s["parameter"]: s for s in sensitivity(rows)}
    bars, missing = [], []
    for name in _varied_alone(rows):
        cases = [r for r in rows if r["parameter"] == name]
        failed = [r for r in cases if r["error"]]
        note = f"{len(failed)} of {len(cases)} failed" if failed else ""
        ends = _extremes(rows, name)
        low = table[name][f"{metric}_change_pct_low"] if name in table else None
        high = table[name][f"{metric}_change_pct_high"] if name in table else None
        if base is None or ends is None or low is None:
            why = ("the baseline failed" if base is None else "all its cases failed" if ends is None
                   else f"the baseline's {metric} is 0")
            missing.append({"parameter": name, "low_pct": None, "high_pct": None, "swing": None,
                            "low_label": "", "high_label": "", "note": f"n/a: {why}"})
            continue
        single = ends[0] is ends[1]
        bars.append({"parameter": name, "low_pct": low, "high_pct": None if single else high,
                     "swing": max(low, high, 0.0) - min(low, high, 0.0),
                     "low_label": _level(ends[0], name), "high_label": "" if single else _level(ends[1], name),
                     "note": note})
    return sorted(bars, key=lambda b: -b["swing"]) + missing


def plot_problems(rows: list[dict]) -> list[str]:
    """What the study's plot cannot show, in words (also written in the plot)."""
    if not rows:
        return ["no cases, nothing to plot"]
    if _is_grid(rows):
        out = []
        failed = sum(1 for r in rows if r["error"])
        if failed:
            out.append(f"grid.png: {failed} of {len(rows)} cases failed, shown as n/a")
        names = rows[0]["parameter"].split("+")
        if len(names) > 2:
            slices = len({tuple(_value(r, n) for n in names[2:]) for r in rows})
            out.append(f"grid.png: heat maps over {names[0]} and {names[1]} for "
                       + (f"the first {GRID_MAX_SLICES} of {slices}" if slices > GRID_MAX_SLICES else f"all {slices}")
                       + f" combinations of {', '.join(names[2:])} (every case is in study.csv)")
        return out
    if _baseline(rows) is None:
        return ["sensitivity.png: no tornado chart: the baseline case failed"]
    out = []
    for m in SENSITIVITY_METRICS:
        for t in tornado(rows, m):
            if t["note"].startswith("n/a"):
                out.append(f"sensitivity.png: {t['parameter']} {t['note']}")
    return list(dict.fromkeys(out))


def plot_sensitivity(rows: list[dict], path) -> None:
    """Tornado chart, one panel per metric: the change (%) from the baseline
    at each parameter's lowest and highest value."""
    from ..report import pyplot, save_figure

    plt = pyplot()
    panels = {m: tornado(rows, m) for m in SENSITIVITY_METRICS}
    n = max((len(p) for p in panels.values()), default=0)
    fig, axes = plt.subplots(2, 2, figsize=(12, 3.0 + 0.55 * max(n, 1) * 2))
    base = _baseline(rows)
    for ax, (m, entries) in zip(axes.flat, panels.items()):
        y = np.arange(len(entries))[::-1]  # the first entry on top
        for yi, e in zip(y, entries):
            for pct, label, dy, colour in ((e["low_pct"], e["low_label"], 0.2, "tab:blue"),
                                           (e["high_pct"], e["high_label"], -0.2, "tab:red")):
                if pct is None:
                    continue
                ax.barh(yi + dy, pct, height=0.38, color=colour)
                size = "0.0" if pct == 0 else f"{pct:+.1f}" if abs(pct) >= 0.1 else f"{pct:+.2g}"  # no "-0.0"
                text = f"{label}: {size} %".replace("-", "\u2212")  # the minus sign of the axis ticks
                ax.annotate(text, (pct, yi + dy), xytext=(3 if pct >= 0 else -3, 0), textcoords="offset points",
                            ha="left" if pct >= 0 else "right", va="center", fontsize=7)
            if e["low_pct"] is None:
                ax.text(0, yi, f"  {e['note']}", va="center", fontsize=8, color="0.4")
        ax.set_yticks(y, [e["parameter"] + (f"\n({e['note']})" if e["note"] and e["low_pct"] is not None else "")
                          for e in entries], fontsize=8)
        ax.set_ylim(-0.7, max(len(entries), 1) - 0.3)
        ax.axvline(0.0, color="k", lw=0.8)
        widest = max([abs(e[k]) for e in entries for k in ("low_pct", "high_pct") if e[k] is not None], default=0.0)
        half = widest / 0.55 or 1.0  # symmetric about 0, room for the bar labels beyond the longest bar
        ax.set_xlim(-half, half)
        ax.set_xlabel("change from the baseline (%)")
        ax.grid(axis="x", alpha=0.3)
        unit = METRIC_UNITS.get(m, "1")
        ax.set_title(SENSITIVITY_METRICS[m] + (f", baseline {base[m]:.4g}" + ("" if unit == "1" else f" {unit}")
                                               if base is not None else ""), fontsize=10)
    from matplotlib.patches import Patch

    fig.legend(handles=[Patch(color="tab:blue", label="lowest value"), Patch(color="tab:red", label="highest value")],
               loc="upper right", fontsize=8)
    problems = plot_problems(rows)
    title = "One at a time: change of each metric from the baseline"
    if base is None:
        title += "\n" + "; ".join(p.partition(": ")[2] for p in problems)
    save_figure(fig, path, title)


def _grid_levels(rows: list[dict]) -> tuple[list[str], list[list[float]]]:
    names = rows[0]["parameter"].split("+")
    return names, [sorted({_value(r, n) for r in rows}) for n in names]


def grid_maps(rows: list[dict], metric: str) -> list[tuple[dict, np.ndarray]]:
    """What the grid heat maps of ``metric`` draw: per combination of the
    parameters after the first two (up to GRID_MAX_SLICES; one combination,
    ``{}``, for a 2-parameter grid), the array [i2, i1] of the metric over
    the sorted values of parameter 2 (rows) and 1 (columns); NaN where a case
    failed. A 1-parameter grid: one array of shape (1, n)."""
    names, levels = _grid_levels(rows)
    rest = names[2:]
    slices = list(dict.fromkeys(tuple(_value(r, n) for n in rest) for r in rows))[:GRID_MAX_SLICES]
    out = []
    for combo in slices:
        a = np.full((len(levels[1]) if len(names) > 1 else 1, len(levels[0])), np.nan)
        for r in rows:
            if r["error"] or tuple(_value(r, n) for n in rest) != combo:
                continue
            i = levels[1].index(_value(r, names[1])) if len(names) > 1 else 0
            a[i, levels[0].index(_value(r, names[0]))] = r[metric]
        out.append((dict(zip(rest, combo)), a))
    return out


def _ticks(name: str, values: list[float], base: dict | None, factors: bool) -> list[str]:
    """Tick labels: the values, and the factors of the base value when the study gave factors."""
    if factors and base is not None and _value({"params": base}, name):
        b = _value({"params": base}, name)
        return [f"{v:g}\n×{v / b:.3g}" for v in values]
    return [f"{v:g}" for v in values]


FLAT_SPREAD = 1e-4  # a heat map whose values spread less (relative) is drawn in one colour


def _colour_range(values: np.ndarray) -> tuple[float, float, int, bool]:
    """Colour limits, decimals for the cells (three significant digits at the
    largest value, more, up to two, to tell the cells apart) and whether the
    values are constant (relative spread below FLAT_SPREAD: a flat map)."""
    if not values.size:
        return 0.0, 1.0, 3, False
    lo, hi = float(values.min()), float(values.max())
    scale = max(abs(lo), abs(hi))
    if scale == 0:
        return -1.0, 1.0, 3, True
    sig3 = 2 - math.floor(math.log10(scale))
    if hi - lo <= FLAT_SPREAD * scale:
        mid = (lo + hi) / 2
        return mid - 0.01 * scale, mid + 0.01 * scale, max(0, sig3 + 1), True
    return lo, hi, max(0, min(sig3 + 2, max(sig3, 1 - math.floor(math.log10(hi - lo))))), False


def plot_grid(rows: list[dict], path, base: dict | None = None) -> None:
    """A 2-parameter grid: one heat map per metric over the two parameters'
    values. More parameters: one row of heat maps per combination of the
    others (up to GRID_MAX_SLICES, one colour scale per metric). One
    parameter: each metric against the value."""
    from ..report import pyplot, save_figure

    plt = pyplot()
    names, levels = _grid_levels(rows)
    factors = all(r["factor"] is not None for r in rows)
    metrics = list(SENSITIVITY_METRICS)
    problems = plot_problems(rows)
    if len(names) == 1:
        fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
        x = np.array(levels[0])
        for ax, m in zip(axes.flat, metrics):
            y = grid_maps(rows, m)[0][1][0]
            ok = ~np.isnan(y)
            ax.plot(x[ok], y[ok], "o-", ms=4)
            for xf in x[~ok]:
                ax.annotate("n/a", (xf, 0.02), xycoords=("data", "axes fraction"), ha="center", fontsize=8, color="0.4")
            ax.set_title(SENSITIVITY_METRICS[m], fontsize=10)
            ax.set_ylabel(_metric_label(m))
            ax.grid(alpha=0.3)
            if len(x) <= 12:
                ax.set_xticks(x, _ticks(names[0], list(x), base, factors), fontsize=8)
        for ax in axes[1]:
            ax.set_xlabel(_axis_label(names[0]))
        save_figure(fig, path, "\n".join(["Grid over " + names[0]] + [p.partition(": ")[2] for p in problems]))
        return
    maps = {m: grid_maps(rows, m) for m in metrics}
    n_rows = len(maps[metrics[0]])
    nx, ny = len(levels[0]), len(levels[1])
    if n_rows == 1:  # a 2 x 2 page: larger cells than one row of four
        fig, axes = plt.subplots(2, 2, figsize=(11, 8.5))
        axes = axes.reshape(1, 4)
    else:
        fig, axes = plt.subplots(n_rows, len(metrics), squeeze=False, figsize=(4.6 * len(metrics), 1.2 + 3.6 * n_rows))
    text = nx <= GRID_CELL_TEXT_MAX and ny <= GRID_CELL_TEXT_MAX
    for j, m in enumerate(metrics):
        arrays = [a for _, a in maps[m]]
        finite = np.concatenate([a[~np.isnan(a)] for a in arrays])
        vmin, vmax, decimals, flat = _colour_range(finite)
        cmap = plt.get_cmap("viridis").with_extremes(bad="0.85")  # failed cases grey
        for i, (fixed, a) in enumerate(maps[m]):
            ax = axes[i, j]
            im = ax.imshow(a, origin="lower", aspect="auto", cmap=cmap, vmin=vmin, vmax=vmax)
            if text:
                for (iy, ix), v in np.ndenumerate(a):
                    if np.isnan(v):
                        ax.text(ix, iy, "n/a", ha="center", va="center", fontsize=7, color="0.3")
                    else:
                        dark = (v - vmin) / ((vmax - vmin) or 1.0) < 0.6  # viridis: light text on the dark end
                        ax.text(ix, iy, f"{v:.{decimals}f}", ha="center", va="center", fontsize=8,
                                color="w" if dark else "k")
            step_x, step_y = max(1, nx // 10), max(1, ny // 10)
            ax.set_xticks(range(0, nx, step_x), _ticks(names[0], levels[0][::step_x], base, factors), fontsize=7)
            ax.set_yticks(range(0, ny, step_y), _ticks(names[1], levels[1][::step_y], base, factors), fontsize=7)
            ax.set_xlabel(_axis_label(names[0]), fontsize=8)
            ax.set_ylabel(_axis_label(names[1]), fontsize=8)
            title = SENSITIVITY_METRICS[m] + (f" (constant to {100 * FLAT_SPREAD:g} %)" if flat else "")
            if fixed:
                title += "\n" + ", ".join(f"{k} = {v:g}" for k, v in fixed.items())
            ax.set_title(title, fontsize=9)
            bar = fig.colorbar(im, ax=ax, format=f"%.{decimals}f")  # as the cells, no offset notation
            bar.set_label(_metric_label(m), fontsize=8)
            bar.ax.tick_params(labelsize=7)
    save_figure(fig, path, "\n".join([f"Grid over {', '.join(names)}"] + [p.partition(": ")[2] for p in problems]))


STUDY_FILES = ("study.csv", "sensitivity.csv", "sensitivity.png", "grid.png", "summary.json", "parameters.ssv")


def write_study(rows: list[dict], out_dir, settings: StudySettings, base: dict | None = None, fmu=None) -> dict:
    """study.csv; one at a time: sensitivity.csv and sensitivity.png (tornado
    chart); a grid: grid.png (heat maps); summary.json and parameters.ssv
    (``base``, the set the cases vary; default: the first case's), written
    whole or not at all, with manifest.json last (seatfmu.results). What a
    plot cannot show is written in it and listed by plot_problems(rows).
    ``fmu``: another seat FMU, whose parameters they are."""
    from .. import report, results

    base = dict(base if base is not None else rows[0]["params"])
    varied = sorted({k for r in rows for k in r["params"] if r["params"][k] != rows[0]["params"].get(k)})
    table = [{**r, **{k: r["params"][k] for k in varied}} for r in rows]
    sens = sensitivity(rows)

    def files(out):
        written = {"table": report.write_csv(out / "study.csv", table, CSV_COLUMNS + varied)}
        if sens:
            written["sensitivity"] = report.write_csv(out / "sensitivity.csv", sens)
        if _is_grid(rows):
            plot_grid(rows, out / "grid.png", base)
            written["plot"] = out / "grid.png"
        elif rows:
            plot_sensitivity(rows, out / "sensitivity.png")
            written["plot"] = out / "sensitivity.png"
        written["summary"] = report.write_json(out / "summary.json", {
            "settings": asdict(settings), "cases": len(rows), "failed": [
                {"parameter": r["parameter"], "value": r["value"], "error": r["error"], "params": r["params"]}
                for r in rows if r["error"]],
            "sensitivity": sens,
            "parameters": base,
        })
        written["parameters"] = report.write_parameters(out, base, "study", fmu=fmu)
        return written

    return results.write(out_dir, "study", files, known=STUDY_FILES)
