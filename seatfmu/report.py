"""Writing results: CSV tables, summary.json, PNG plots, printed tables.

Plots use matplotlib's non-interactive Agg backend, so they work on a
machine without a display.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np


def plain(value):
    """JSON-friendly: numpy scalars and arrays to Python, non-finite floats to null."""
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [plain(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def write_csv(path: Path, rows: list[dict], columns: list[str] | None = None) -> Path:
    columns = columns or list(rows[0])
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=columns, extrasaction="ignore")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: plain(row[k]) for k in columns})
    return path


def write_columns_csv(path: Path, columns: dict[str, np.ndarray]) -> Path:
    """A CSV of equal-length arrays, one column each."""
    names = list(columns)
    data = np.column_stack([np.asarray(columns[n], dtype=float) for n in names])
    np.savetxt(path, data, delimiter=",", header=",".join(names), comments="", fmt="%.9g")
    return path


def write_json(path: Path, data: dict) -> Path:
    path.write_text(json.dumps(plain(data), indent=2) + "\n")
    return path


def write_parameters(out_dir, params: dict, command: str, fmu=None) -> Path:
    """``parameters.ssv``: every FMU parameter a run used, as an SSP 1.0
    parameter file; ``seatfmu COMMAND --preset DIR/parameters.ssv`` reruns it
    (``fmu``: another FMU, whose parameters they are; --parameters reruns it)."""
    from .fmu import ssv

    again = "--preset parameters.ssv" if fmu is None else "--fmu and --parameters parameters.ssv"
    return ssv.write(Path(out_dir) / "parameters.ssv", params, name="parameters", fmu=fmu,
                     description=f"Every FMU parameter of a seatfmu {command} run; rerun it with "
                                 f"{again} (the FMU's start values for any parameter not listed)")


PROGRESS_INTERVAL_S = 5.0  # without a terminal: one progress line this often


def progress_bar(total: int, desc: str, unit: str, enabled: bool = True, **kw):
    """Progress on stderr: on a terminal a tqdm bar; elsewhere (a CI log, a
    pipe) a line every PROGRESS_INTERVAL_S seconds with the percent done and
    the time left. The bar's monitor thread is off: a live thread would make
    the sweep's worker processes start by spawn instead of the much faster fork."""
    import sys

    from tqdm import tqdm

    class _Bar(tqdm):
        monitor_interval = 0

    if enabled and not _is_tty(sys.stderr):
        return LineProgress(total, desc, unit, initial=kw.get("initial", 0))
    return _Bar(total=total, desc=desc, unit=unit, leave=False, disable=None if enabled else True, **kw)


def _is_tty(stream) -> bool:
    try:
        return stream.isatty()
    except (AttributeError, ValueError):  # no such method, or a closed stream
        return False


def _now() -> float:
    import time

    return time.monotonic()


def _duration(seconds: float) -> str:
    """E.g. "45 s", "3 min 20 s", "1 h 05 min"."""
    s = int(round(max(seconds, 0.0)))
    if s < 60:
        return f"{s} s"
    if s < 3600:
        return f"{s // 60} min {s % 60:02d} s"
    return f"{s // 3600} h {s % 3600 // 60:02d} min"


class LineProgress:
    """Progress for a log: a line "random: 42 % (25200/60000 steps), 1 min 10 s
    elapsed, about 1 min 37 s left" on stderr every ``interval`` seconds (none
    for work that ends sooner). The time left is the rate of this run's work
    (not of points resumed from a checkpoint) times the work still to do."""

    def __init__(self, total: int, desc: str, unit: str, initial: int = 0, interval: float = None):
        self.total, self.desc, self.unit = int(total), desc, unit
        self.n = self.initial = int(initial)
        self.interval = PROGRESS_INTERVAL_S if interval is None else interval
        self.start = self.last = _now()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def close(self) -> None:
        pass

    def update(self, n: int = 1) -> None:
        self.n += n
        now = _now()
        if now - self.last >= self.interval:
            self.last = now
            self._print(now)

    def _print(self, now: float) -> None:
        import sys

        elapsed = now - self.start
        done = self.n - self.initial
        pct = 100.0 * self.n / self.total if self.total else 100.0
        left = elapsed / done * (self.total - self.n) if done > 0 else None
        tail = f", about {_duration(left)} left" if left is not None else ""
        print(f"{self.desc}: {pct:.0f} % ({self.n}/{self.total} {self.unit}s), {_duration(elapsed)} elapsed{tail}",
              file=sys.stderr, flush=True)


def pyplot():
    """matplotlib.pyplot on the Agg backend (no display needed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path: Path, title: str = "") -> Path:
    """Lay out, write the PNG and release the figure."""
    import matplotlib.pyplot as plt

    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


# One spelling of every unit in plots and pages (CSV column names keep theirs).
ACC = "m/s²"
PSD_ACC = "(m/s²)²/Hz"
VDV = "m/s¹·⁷⁵"
# The unit of every result key a page shows (docs/metrics.md); "1" for a ratio.
UNITS = {
    "floor_rms": ACC, "floor_rms_wk": ACC, "seat_rms": ACC, "seat_rms_wk": ACC, "seat_rms_wk_corrected": ACC,
    "mtvv_seat": ACC, "vdv_seat": VDV, "seat_value": "1", "crest_factor_seat": "1", "travel_rms_m": "m",
    "stop_impacts": "count", "fdp_exposure_hours": "h", "input_psd_deviation": "1 (of the target's peak)",
    "friction_locked_fraction": "1", "peak_seat": "1", "peak_suspension": "1", "seat_at_vehicle_frequency": "1",
    "suspension_at_vehicle_frequency": "1", "a8": ACC, "vdv": VDV, "total_hours": "h", "repeats": "count",
    "equivalent_phi_max": PSD_ACC, "input_scale": "1",
}


def unit_of(key: str) -> str:
    """The unit of a result key: UNITS, else by its suffix (``_hz``, ``_m``,
    ``_s``, ``hours_``...); "" if unknown."""
    if key in UNITS:
        return UNITS[key]
    if key.startswith("baseline "):
        rest = key[len("baseline "):]
        return unit_of(rest) if rest in UNITS or "_" in rest else "1"
    if key.endswith("_spread") or " at " in key:
        return "1"  # a relative spread; a transmissibility at a frequency
    if key.startswith("hours_"):
        return "h"
    for suffix, u in (("_hz", "Hz"), ("_m", "m"), ("_s", "s")):
        if key.endswith(suffix):
            return u
    return ""


SPARSE_POINTS = 15  # a curve of at most this many points is drawn with a marker on each


def _marker(n: int) -> dict:
    return {"marker": "o", "ms": 4} if n <= SPARSE_POINTS else {}


def transmissibility_figure(curves: list[tuple], vehicle: float | None = None, breakaway: dict | None = None,
                            measured: dict | None = None, limits: tuple = (), title: str = ""):
    """Suspension and seat transmissibility against frequency, one line per
    curve ``(label, f, {"suspension": T, "seat": T})`` (either may be absent),
    each peak marked; the vehicle frequency (grey dashed), each curve's
    break-away frequency (dotted, in its colour: below it friction locks the
    suspension; ``breakaway`` {label: Hz}); ``measured`` adds points {label:
    {"suspension": (f, T), "seat": (f, T)}}; ``limits`` draws limits as
    ``(panel, frequency_hz or None, Limit)``: at a frequency a bound marker, a
    peak limit (None) a line across the panel, each labelled. Sparse curves
    get a marker on every point. The figure of transmissibility.png and of
    report.html."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6), sharey=True, sharex=True)
    panels = (("suspension", "suspension  z1''/z0''"), ("seat", "seat  z2''/z0''"))
    for ax, (panel, name) in zip(axes, panels):
        drawn = False
        for i, (label, f, values) in enumerate(curves):
            if panel not in values or not np.isfinite(np.asarray(values[panel], float)).any():
                continue  # (an FMU without this output: NaN throughout)
            drawn = True
            f, v = np.asarray(f, float), np.asarray(values[panel], float)
            ax.plot(f, v, color=f"C{i}", label=label, **_marker(len(f)))
            if len(v):
                k = int(np.argmax(v))
                ax.plot(f[k], v[k], "^", color=f"C{i}", ms=9, mec="k", mew=0.6,
                        label=f"peak {v[k]:.3g} at {f[k]:g} Hz" + (f" ({label})" if len(curves) > 1 else ""))
            fb = (breakaway or {}).get(label)
            if fb is not None:
                ax.axvline(fb, color=f"C{i}", ls=":", lw=1.2, label=f"break-away {label}: {fb:.2f} Hz (locked below)")
        for i, (label, points) in enumerate((measured or {}).items()):
            if panel in points:
                ax.plot(*points[panel], "o", mfc="none", ms=7, mew=1.5, color=f"C{i}", label=label)
        if not drawn and not any(panel in points for points in (measured or {}).values()):
            ax.text(0.5, 0.5, f"no {panel} output in this FMU", transform=ax.transAxes, ha="center",
                    va="center", color="0.4")
        if vehicle is not None:
            ax.axvline(vehicle, color="0.35", ls="--", lw=1, label=f"vehicle frequency {vehicle:g} Hz")
        ax.axhline(1.0, color="0.6", lw=0.8)
        ax.set_xlabel("frequency (Hz)")
        ax.set_title(name)
        ax.grid(alpha=0.3)
    for panel, f, limit in limits:
        ax = axes[0 if panel == "suspension" else 1]
        bounds = [b for b in (limit.lo, limit.hi) if math.isfinite(b)]
        for b in bounds:
            if f is None:  # a limit on the peak: a line across the panel
                ax.axhline(b, color="C3", ls="--", lw=1.2, label=f"limit: peak {limit.text}")
                ax.annotate(f"limit: peak {limit.text}", (0.01, b), xycoords=("axes fraction", "data"),
                            xytext=(0, 3), textcoords="offset points", color="C3", fontsize=8)
            else:  # a limit at one frequency: a bar at the bound, the side it allows shown by the triangle
                ax.plot([f], [b], "v" if b == limit.hi else "^", color="C3", ms=9,
                        label=f"limit {limit.text} at {f:g} Hz")
                ax.hlines(b, f - 0.15, f + 0.15, color="C3", lw=2)
                ax.annotate(f"{limit.text} at {f:g} Hz", (f, b), xytext=(14, -6 if b == limit.hi else 6),
                            textcoords="offset points", color="C3", fontsize=8,
                            va="top" if b == limit.hi else "bottom",
                            bbox={"fc": "white", "ec": "none", "alpha": 0.85, "pad": 1})
    axes[0].set_ylabel("acceleration transmissibility")
    for ax in axes:
        if ax.get_legend_handles_labels()[1]:
            ax.legend(fontsize=7)
    if title:
        fig.suptitle(title)
    return fig


def plot_transmissibility(result, path: Path, measured: dict | None = None, title: str = "") -> Path:
    """transmissibility.png of a sweep: :func:`transmissibility_figure`, one
    curve per amplitude."""
    amps = sorted({r["amplitude_pp_m"] for r in result.rows})
    summary = {s["amplitude_pp_m"]: s for s in result.summary.values()}
    vehicle = next((s["vehicle_frequency_hz"] for s in summary.values()), None)
    curves, breakaway = [], {}
    for a in amps:
        label = f"{a * 100:g} cm p-p"
        f, seat = result.table(a, "transmissibility_seat")
        _, susp = result.table(a, "transmissibility_suspension")
        curves.append((label, f, {"suspension": susp, "seat": seat}))
        breakaway[label] = summary.get(a, {}).get("breakaway_frequency_hz")
    return save_figure(transmissibility_figure(curves, vehicle, breakaway, measured), path, title)


def psd_figure(f: np.ndarray, curves: dict[str, np.ndarray], limits: dict[str, tuple] | None = None,
               title: str = "", ylabel: str = f"PSD ({PSD_ACC})", target: tuple | None = None,
               input_check: dict | None = None):
    """PSDs on log axes; ``limits`` adds thin dashed reference lines {label: (f, psd)};
    ``target`` = (f, psd, label) the target input PSD (thick black dashed).
    ``input_check`` (verify's: frequency_hz, psd, target, band_hz,
    tolerance_psd) adds a panel on linear axes: the floor PSD the FMU
    received against the target, the tolerance band shaded between its
    bounds. The figure of psd.png and of report.html."""
    plt = pyplot()
    if input_check is not None:
        fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4.6), gridspec_kw={"width_ratios": [3, 2]})
    else:
        fig, ax = plt.subplots(figsize=(10, 5))
    band = (f > 0) & (f <= 20)
    if target is not None:
        ft, gt, label = target
        keep = (ft > 0) & (ft <= 20) & (gt > 0)
        ax.loglog(ft[keep], gt[keep], "k--", lw=1.8, label=label)
    for label, psd in curves.items():
        ax.loglog(f[band], np.maximum(psd[band], 1e-12), label=label)
    for i, (label, (fl, gl)) in enumerate((limits or {}).items()):
        ax.loglog(fl, gl, ls=(0, (4, 3)), lw=0.8, color=str(0.25 + 0.15 * i), label=label)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel(ylabel)
    ax.set_xlim(0.3, 20)
    top = max(float(np.max(p[band])) for p in curves.values())
    ax.set_ylim(top * 1e-5, top * 5)
    ax.grid(alpha=0.3, which="both")
    ax.set_title(title, fontsize=10)
    if input_check is None:
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))  # beside: the curves stay visible
        return fig
    ax.legend(fontsize=7, loc="lower left")
    c = input_check
    fi, got, want = (np.asarray(c[k], float) for k in ("frequency_hz", "psd", "target"))
    lo, hi = c["band_hz"]
    tol = c.get("tolerance_psd")
    span = hi - lo
    show = (fi >= max(lo - 0.5 * span, 0)) & (fi <= hi + 0.5 * span)
    if tol is not None:
        inside = (fi >= lo) & (fi <= hi)
        ax2.fill_between(fi[inside], want[inside] - tol, want[inside] + tol, color="C2", alpha=0.25, lw=0,
                         label=f"tolerance band: target ± {tol:.3g} {PSD_ACC}")
    ax2.plot(fi[show], want[show], "k--", lw=1.5, label="target")
    ax2.plot(fi[show], got[show], color="C3", lw=1.0, label="floor received (periodogram)", **_marker(show.sum()))
    ax2.axvspan(lo, hi, color="0.9", zorder=0, label=f"checked band {lo:.3g}-{hi:.3g} Hz")
    ax2.set_xlabel("frequency (Hz)")
    ax2.set_ylabel(f"PSD ({PSD_ACC}), linear")
    ax2.set_title("input check: what the FMU received", fontsize=10)
    ax2.grid(alpha=0.3)
    ax2.legend(fontsize=7, loc="upper right")
    return fig


def plot_psds(path: Path, f: np.ndarray, curves: dict[str, np.ndarray], limits: dict[str, tuple] | None = None,
              title: str = "", ylabel: str = f"PSD ({PSD_ACC})", target: tuple | None = None) -> Path:
    """psd.png: :func:`psd_figure`."""
    return save_figure(psd_figure(f, curves, limits, title, ylabel, target), path)


def time_history_figure(t: np.ndarray, series: dict[str, np.ndarray], travel: np.ndarray | None = None,
                        beta: float | None = None, title: str = "", mark: str | None = None):
    """Acceleration series (and the travel against the end stops +-beta,
    drawn) over ``t``; ``mark`` names the series whose largest |value| is
    marked (the worst event), and the stop contacts (|travel| >= beta) are
    shaded. The figure of time_history.png and of report.html."""
    plt = pyplot()
    t = np.asarray(t, float)
    series = {k: np.asarray(v, float) for k, v in series.items()}
    travel = None if travel is None else np.asarray(travel, float)
    rows = 2 if travel is not None else 1
    fig, axes = plt.subplots(rows, 1, figsize=(11, 2.6 * rows + 0.8), sharex=True, squeeze=False)
    ax = axes[0, 0]
    for label, x in series.items():
        ax.plot(t, x, lw=0.8, label=label)
    heading = ""
    if mark is not None and len(t):
        k = int(np.argmax(np.abs(series[mark])))
        ax.plot(t[k], series[mark][k], "v" if series[mark][k] < 0 else "^", color="C3", ms=8,
                label=f"largest |a_{mark}|\n{abs(series[mark][k]):.3g} {ACC} at {t[k]:.2f} s")
        heading = f"the worst event: largest |a_{mark}| at t = {t[k]:.2f} s"
    contact = travel is not None and beta and np.abs(travel) >= beta
    if contact is not False and contact is not None and np.any(contact):
        for a in axes[:, 0]:
            a.fill_between(t, 0, 1, where=contact, color="C3", alpha=0.15, lw=0, transform=a.get_xaxis_transform(),
                           label="end-stop contact" if a is ax else None)
        heading += ", with end-stop contact" if heading else "end-stop contact"
    ax.set_ylabel(f"acceleration ({ACC})")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))  # beside: the event stays visible
    ax.grid(alpha=0.3)
    if heading:
        ax.set_title(heading, fontsize=10)
    if travel is not None:
        ax = axes[1, 0]
        ax.plot(t, travel * 1000, lw=0.8, color="C3", label="travel")
        if beta:
            for s in (1, -1):
                ax.axhline(s * beta * 1000, color="0.2", ls="--", lw=1.0,
                           label=f"end stops ±{beta * 1000:.1f} mm" if s == 1 else None)
        ax.set_ylabel("travel (mm)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    axes[-1, 0].set_xlabel("time (s)")
    if title:
        fig.suptitle(title)
    return fig


def plot_time_history(path: Path, t: np.ndarray, series: dict[str, np.ndarray], travel: np.ndarray | None = None,
                      beta: float | None = None, title: str = "", mark: str | None = None) -> Path:
    """time_history.png: :func:`time_history_figure`."""
    return save_figure(time_history_figure(t, series, travel, beta, mark=mark), path, title)


def format_table(rows: list[dict], columns: list[tuple[str, str, str]]) -> str:
    """Plain-text table; columns are (key, header, format)."""
    cells = [[h for _, h, _ in columns]]
    for r in rows:
        line = []
        for key, _, fmt in columns:
            v = r.get(key)
            line.append("-" if v is None else format(v, fmt) if fmt else str(v))
        cells.append(line)
    widths = [max(len(row[i]) for row in cells) for i in range(len(columns))]
    out = ["  ".join(c.rjust(w) for c, w in zip(row, widths)) for row in cells]
    out.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(out)


def exposure_figure(result: dict, title: str = "", day_hours: float = 24.0):
    """A(8) and VDV against hours a day (every task lengthened alike), the
    Directive's action and limit values as labelled lines, the duty's own day
    marked (the figure of exposure.png and of report.html). ``result``:
    seatfmu.workflows.exposure's day (a8, vdv, total_hours, action_value,
    limit_value, hours_to_*)."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.4))
    day = result["total_hours"]
    h = np.linspace(0.0, day_hours, 241)[1:]
    for ax, key, power, unit, name in ((axes[0], "a8", 2, ACC, "A(8)"), (axes[1], "vdv", 4, VDV, "VDV")):
        action, limit = result["action_value"][key], result["limit_value"][key]
        value = result[key]
        ax.plot(h, value * (h / day) ** (1.0 / power), color="C0", label=f"{name}, tasks lengthened alike")
        ax.plot([day], [value], "o", color="C0", ms=8, label=f"this duty: {day:g} h, {name} = {value:.3g} {unit}")
        for level, label, color in ((action, "action value", "C1"), (limit, "limit value", "C3")):
            ax.axhline(level, color=color, ls="--", lw=1.2)
            ax.annotate(f"{label} {level:g} {unit}", (0.01, level), xycoords=("axes fraction", "data"),
                        xytext=(0, 3), textcoords="offset points", color=color, fontsize=8)
            reach = result[f"hours_to_{key}_{label.split()[0]}"]
            if reach is not None:
                ax.plot([reach], [level], "x", color=color, ms=8, mew=2, label=f"{label} reached at {reach:.3g} h")
        ax.set_xlim(0, day_hours)
        ax.set_ylim(0, max(limit, value) * 1.25)
        ax.set_xlabel("hours a day (h)")
        ax.set_ylabel(f"{name} ({unit})")
        ax.set_title(f"daily {name}, vertical axis (a lower bound)", fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="lower right")
    if title:
        fig.suptitle(title)
    return fig
