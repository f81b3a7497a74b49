"""Parametric studies: one-at-a-time variations around a preset, or full
grids, by either method (the FMU in the time domain or the equivalent
linearisation), run on dask.distributed.

By default a local cluster starts (no set-up); ``scheduler`` connects to an
existing one instead (seatfmu.workflows.cluster). A failing case is reported in its row (``error``) with its parameters and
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
from ..lab import excitation
from ..lab.sweep import DEFAULT_FREQUENCIES, DEFAULT_VEHICLE_FREQUENCY_HZ
from .cluster import cluster, worker_fmu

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


def _metrics_fmu(p: dict, s: StudySettings, fmu_file: str) -> dict:
    from ..lab.random_test import random_test
    from ..lab.sweep import run_frequency

    fmu = worker_fmu(fmu_file)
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
        "max_abs_travel_m": max(r["max_abs_travel_m"] for r in rows),
    }


def _row(case: Case, settings: StudySettings, error: str = "") -> dict:
    return {"parameter": case.parameter, "value": case.value, "factor": case.factor, "method": settings.method,
            **{m: None for m in METRICS}, "error": error, "params": case.params}


def run_case(case: Case, settings: StudySettings, fmu_file: str | None) -> dict:
    """Metrics of one case; an exception becomes the row's ``error``."""
    row = _row(case, settings)
    try:
        if settings.method == "linearized":
            row.update(_metrics_linearized(case.params, settings))
        elif settings.method == "fmu":
            row.update(_metrics_fmu(case.params, settings, fmu_file))
        else:
            raise ValueError(f"unknown method {settings.method!r} (linearized or fmu)")
    except Exception as exc:  # reported with the case's parameters, the study goes on
        row["error"] = f"{type(exc).__name__}: {exc}"
    return row


# -- the study on Dask ----------------------------------------------------------


def refused(cases: list[Case], settings: StudySettings) -> dict[int, dict]:
    """One validation for every method: the FMU judges each case's
    parameters (seatfmu.fmu.parameters.check), so that the linearised method
    refuses what the FMU method refuses. {index: error row} of the refused."""
    from ..fmu.parameters import ParameterError, check

    out = {}
    for i, case in enumerate(cases):
        try:
            check(case.params)
        except ParameterError as exc:
            out[i] = _row(case, settings, f"ParameterError: {exc}")
    return out


def _case_key(i: int) -> str:
    return str(i)  # the cases and settings are in the checkpoint's fingerprint


def run_study(cases: list[Case], settings: StudySettings = StudySettings(), scheduler: str | None = None,
              workers: int | None = None, progress: bool = True, client=None, checkpoint=None) -> list[dict]:
    """Run every case on a Dask cluster; rows in the order of ``cases``.

    ``client``: an existing dask.distributed Client; else ``scheduler``
    (address of a running scheduler); else a local cluster of ``workers``
    single-threaded worker processes (default: all cores). A case the FMU
    refuses is not run (its row says why). ``checkpoint``: a
    seatfmu.results.Checkpoint that records each finished case and supplies
    those an interrupted study already finished.
    """
    from dask.distributed import as_completed

    rows: list[dict | None] = [None] * len(cases)
    for i, row in refused(cases, settings).items():
        rows[i] = row
    if checkpoint is not None:
        for i in range(len(cases)):
            rows[i] = rows[i] or checkpoint.get(_case_key(i))
    todo = [i for i, r in enumerate(rows) if r is None]
    if not todo:
        return rows
    from ..report import progress_bar

    with cluster(settings.method == "fmu", scheduler, workers, client) as pool:
        futures = [pool.client.submit(run_case, cases[i], settings, pool.fmu_file, pure=False) for i in todo]
        order = {f.key: i for i, f in zip(todo, futures)}
        with progress_bar(len(cases), "study", "case", progress, initial=len(cases) - len(todo)) as bar:
            for future in as_completed(futures):
                i = order[future.key]
                try:
                    rows[i] = future.result()
                except Exception as exc:  # the worker itself died
                    rows[i] = _row(cases[i], settings, f"worker failed: {exc}")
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


def sensitivity(rows: list[dict]) -> list[dict]:
    """Direction of change of each metric per one-at-a-time parameter:
    relative change from the baseline at the lowest and highest value."""
    base = next((r for r in rows if r["parameter"] == "baseline" and not r["error"]), None)
    if base is None:
        return []
    out = []
    for name in dict.fromkeys(r["parameter"] for r in rows if r["parameter"] != "baseline"):
        sel = sorted((r for r in rows if r["parameter"] == name and not r["error"]), key=lambda r: float(r["value"]))
        if len(sel) < 2:
            continue
        lo, hi = sel[0], sel[-1]
        entry = {"parameter": name, "low": lo["value"], "high": hi["value"]}
        for m in SENSITIVITY_METRICS:
            entry[f"{m}_change_pct_low"] = 100 * (lo[m] / base[m] - 1)
            entry[f"{m}_change_pct_high"] = 100 * (hi[m] / base[m] - 1)
        out.append(entry)
    return out


def plot_sensitivity(rows: list[dict], path) -> None:
    from ..report import pyplot, save_figure

    plt = pyplot()
    base = next((r for r in rows if r["parameter"] == "baseline" and not r["error"]), None)
    metrics = SENSITIVITY_METRICS.items()
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    names = list(dict.fromkeys(r["parameter"] for r in rows if r["parameter"] != "baseline" and r["factor"]))
    for ax, (m, label) in zip(axes.flat, metrics):
        for name in names:
            sel = sorted((r for r in rows if r["parameter"] == name and not r["error"] and r["factor"]),
                         key=lambda r: r["factor"])
            if base is not None:
                sel = sorted(sel + [{**base, "factor": 1.0}], key=lambda r: r["factor"])
            ax.plot([r["factor"] for r in sel], [r[m] / base[m] if base else r[m] for r in sel], "o-", ms=3,
                    label=name)
        ax.axhline(1.0, color="0.6", lw=0.8)
        ax.set_title(f"{label} / baseline")
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("parameter / baseline value")
    axes[0, 0].legend(fontsize=8, ncol=2)
    save_figure(fig, path)


STUDY_FILES = ("study.csv", "sensitivity.csv", "sensitivity.png", "summary.json", "parameters.ssv")


def write_study(rows: list[dict], out_dir, settings: StudySettings, base: dict | None = None) -> dict:
    """study.csv, sensitivity.csv and .png (one at a time), summary.json and
    parameters.ssv (``base``, the set the cases vary; default: the first case's),
    written whole or not at all, with manifest.json last (seatfmu.results)."""
    from .. import report, results

    base = dict(base if base is not None else rows[0]["params"])
    varied = sorted({k for r in rows for k in r["params"] if r["params"][k] != rows[0]["params"].get(k)})
    table = [{**r, **{k: r["params"][k] for k in varied}} for r in rows]
    sens = sensitivity(rows)

    def files(out):
        written = {"table": report.write_csv(out / "study.csv", table, CSV_COLUMNS + varied)}
        if sens:
            written["sensitivity"] = report.write_csv(out / "sensitivity.csv", sens)
        if any(r["factor"] for r in rows if r["parameter"] != "baseline"):
            plot_sensitivity(rows, out / "sensitivity.png")
            written["plot"] = out / "sensitivity.png"
        written["summary"] = report.write_json(out / "summary.json", {
            "settings": asdict(settings), "cases": len(rows), "failed": [
                {"parameter": r["parameter"], "value": r["value"], "error": r["error"], "params": r["params"]}
                for r in rows if r["error"]],
            "sensitivity": sens,
            "parameters": base,
        })
        written["parameters"] = report.write_parameters(out, base, "study")
        return written

    return results.write(out_dir, "study", files, known=STUDY_FILES)
