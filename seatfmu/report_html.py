"""report.html of ``seatfmu verify``: one self-contained page.

The verdict table, each test's plots (PNG, embedded as base64: the page
needs no other file and no script), the FMU's name, GUID and SHA-256, the
notes on its variables and the parameters of every load. Everything comes
from the results dictionary of ``run_plan``, so a resumed run draws the
same page.
"""

from __future__ import annotations

import base64
import html
import io

import numpy as np

from .report import pyplot

_CSS = """
body { font-family: sans-serif; margin: 2em; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em; }
th, td { border: 1px solid #bbb; padding: 0.25em 0.6em; text-align: left; }
th { background: #eee; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
td.pass { background: #d9f2d9; } td.fail { background: #f8d0d0; font-weight: bold; }
.banner { font-size: 1.3em; padding: 0.5em 1em; display: inline-block; }
.banner.pass { background: #d9f2d9; } .banner.fail { background: #f8d0d0; }
img { max-width: 100%; display: block; margin: 0.5em 0; }
code { background: #f4f4f4; padding: 0 0.2em; }
"""


def _png(fig) -> str:
    plt = pyplot()
    buf = io.BytesIO()
    fig.tight_layout()
    fig.savefig(buf, format="png", dpi=90)
    plt.close(fig)
    return base64.b64encode(buf.getvalue()).decode("ascii")


def plot_transmissibility(runs: list[dict], at_limits: list[tuple]) -> str:
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 4))
    for i, r in enumerate(runs):
        c = r["curves"]["transmissibility"]
        ax.plot(c["frequency_hz"], c["seat"], color=f"C{i}", label=f"seat, {r['load']}")
        if "suspension" in c:
            ax.plot(c["frequency_hz"], c["suspension"], "--", color=f"C{i}", label=f"suspension, {r['load']}")
    for f, text in at_limits:
        ax.axvline(f, color="0.5", lw=0.8, ls=":")
        ax.annotate(text, (f, ax.get_ylim()[1]), fontsize=7, va="top", rotation=90)
    ax.axhline(1.0, color="0.6", lw=0.8)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("acceleration transmissibility")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return _png(fig)


def plot_psd(run: dict) -> str:
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 4))
    c = run["curves"]["psd"]
    f = np.asarray(c["frequency_hz"], float)
    pos = f > 0
    ax.semilogy(f[pos], np.maximum(np.asarray(c["floor"], float)[pos], 1e-9), label="floor (Welch)")
    ax.semilogy(f[pos], np.maximum(np.asarray(c["seat"], float)[pos], 1e-9), label="seat (Welch)")
    check = run["curves"].get("input")
    if check:
        fi = np.asarray(check["frequency_hz"], float)
        target = np.asarray(check["target"], float)
        ax.semilogy(fi, np.maximum(np.asarray(check["psd"], float), 1e-9), lw=0.8, label="floor received (periodogram)")
        ax.semilogy(fi, np.maximum(target, 1e-9), "k--", lw=1, label="target")
        if check["tolerance_psd"] is not None:
            lo, hi = check["band_hz"]
            band = (fi >= lo) & (fi <= hi)
            tol = check["tolerance_psd"]
            ax.fill_between(fi[band], np.maximum(target[band] - tol, 1e-9), target[band] + tol, color="0.7",
                            alpha=0.5, label=f"input tolerance +-{tol:.3g}")
    top = float(np.max(c["floor"]))
    ax.set_ylim(top * 1e-4, top * 3)
    ax.set_xlim(0, 20)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("PSD ((m/s2)2/Hz)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    ax.set_title(f"{run['name']}, {run['load']}", fontsize=10)
    return _png(fig)


def plot_event(run: dict) -> str:
    plt = pyplot()
    e = run["curves"]["event"]
    rows = 2 if "travel" in e else 1
    fig, axes = plt.subplots(rows, 1, figsize=(7.5, 2.4 * rows + 0.5), sharex=True, squeeze=False)
    axes[0, 0].plot(e["time_s"], e["a_floor"], lw=0.7, label="floor")
    axes[0, 0].plot(e["time_s"], e["a_seat"], lw=0.7, label="seat")
    axes[0, 0].set_ylabel("acceleration (m/s2)")
    axes[0, 0].legend(fontsize=8, loc="upper right")
    axes[0, 0].set_title(f"worst event (largest seat acceleration): {run['name']}, {run['load']}", fontsize=10)
    if rows == 2:
        axes[1, 0].plot(e["time_s"], np.asarray(e["travel"], float) * 1000, lw=0.7, color="C3")
        axes[1, 0].set_ylabel("travel (mm)")
    for ax in axes[:, 0]:
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time (s)")
    return _png(fig)


def _exposure_tasks(run: dict) -> str:
    """The tasks of an exposure test for one load, with their units."""
    e = html.escape
    rows = [f"<table class=\"tasks\"><caption>{e(run['load'])}: tasks of the day</caption><tr><th>task</th>"
            "<th>hours (h)</th><th>a_w (m/s²)</th><th>VDV of the task (m/s^1.75)</th><th>record (s)</th>"
            "<th>stop impacts</th><th>input</th></tr>"]
    for t in run["curves"]["exposure"]["tasks"]:
        rows.append(f"<tr><td>{e(t['name'])}</td><td class=\"num\">{_fmt(t['hours'])} h</td>"
                    f"<td class=\"num\">{_fmt(t['seat_rms_wk'])} m/s²</td>"
                    f"<td class=\"num\">{_fmt(t['vdv_task'])} m/s^1.75</td>"
                    f"<td class=\"num\">{'-' if t['record_s'] is None else _fmt(t['record_s']) + ' s'}</td>"
                    f"<td class=\"num\">{t['stop_impacts']}</td><td>{e(t['input'])}</td></tr>")
    return "\n".join(rows) + "</table>"


def _fmt(v) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def _img(data: str, alt: str) -> str:
    return f'<img src="data:image/png;base64,{data}" alt="{html.escape(alt)}">'


def render(summary: dict) -> str:
    e = html.escape
    plan, fmu = summary["plan"], summary["fmu"]
    verdict = "pass" if summary["passed"] else "fail"
    out = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
           f"<title>{e(plan['title'])}: seatfmu verify</title><style>{_CSS}</style>",
           '<link rel="icon" href="data:,">', "</head><body>",
           f"<h1>{e(plan['title'])}</h1>",
           f'<p class="banner {verdict}" id="overall">{"PASSED" if summary["passed"] else "FAILED"}</p>',
           "<h2>Verdicts</h2>",
           "<table id=\"verdicts\"><tr><th>test</th><th>load</th><th>metric</th><th>value</th><th>limit</th>"
           "<th>margin</th><th>verdict</th></tr>"]
    for r in summary["tests"]:
        for c in r["checks"]:
            cls = "pass" if c["passed"] else "fail"
            out.append(f"<tr><td>{e(r['name'])}</td><td>{e(r['load'])}</td><td>{e(c['metric'])}</td>"
                       f"<td class=\"num\">{_fmt(c['value'])}</td><td>{e(c['limit'])}</td>"
                       f"<td class=\"num\">{_fmt(c['margin'])}</td>"
                       f"<td class=\"verdict {cls}\">{'pass' if c['passed'] else 'FAIL'}</td></tr>")
    out.append("</table>")
    notes = [(r, n) for r in summary["tests"] for n in r.get("notes", [])]
    if notes:  # what a tester writes in the margin, whatever the limits
        out.append("<h3>Notes</h3><ul id=\"notes\">" + "".join(
            f"<li><b>{e(r['name'])}, {e(r['load'])}</b>: {e(n)}</li>" for r, n in notes) + "</ul>")

    out.append("<h2>FMU</h2><table>")
    for label, key in (("model name", "model_name"), ("GUID", "guid"), ("SHA-256", "sha256"), ("file", "path"),
                       ("generation tool", "generation_tool")):
        out.append(f"<tr><th>{label}</th><td><code>{e(str(fmu[key]))}</code></td></tr>")
    mapping = ", ".join(f"{role} = {name}" for role, name in fmu["variables"].items() if name)
    out.append(f"<tr><th>variables</th><td>{e(mapping)}</td></tr>")
    out.append("</table>")
    if fmu["notes"]:
        out.append("<ul>" + "".join(f"<li>{e(n)}</li>" for n in fmu["notes"]) + "</ul>")
    out.append(f"<p>Plan <code>{e(plan['path'])}</code>, SHA-256 <code>{e(plan['sha256'])}</code>"
               + (f"; compared with the baseline <code>{e(plan['baseline'])}</code> "
                  f"(rtol {plan['regression_rtol']:g})" if plan.get("baseline") else "") + ".</p>")

    by_test: dict[str, list] = {}
    for r in summary["tests"]:
        by_test.setdefault(r["name"], []).append(r)
    for name, runs in by_test.items():
        out.append(f"<h2>{e(name)} ({e(runs[0]['kind'])})</h2>")
        keys = sorted({k for r in runs for k, v in r["metrics"].items() if isinstance(v, (int, float))
                       and not isinstance(v, bool)})
        out.append("<table><tr><th>metric</th>" + "".join(f"<th>{e(r['load'])}</th>" for r in runs) + "</tr>")
        for k in keys:
            out.append(f"<tr><td>{e(k)}</td>" + "".join(f"<td class=\"num\">{_fmt(r['metrics'].get(k))}</td>"
                                                       for r in runs) + "</tr>")
        out.append("</table>")
        for r in runs:
            note = r.get("input", {})
            if note.get("input"):
                scale = note.get("input_scale", 1.0)
                out.append(f"<p>{e(r['load'])}: input {e(note['input'])}"
                           + (f", scaled by {scale:.5g} to the reference weighted input" if scale != 1.0 else "")
                           + "</p>")
        if runs[0]["kind"] == "random":
            for r in runs:
                out.append(_img(plot_psd(r), f"PSDs, {name}, {r['load']}"))
                out.append(_img(plot_event(r), f"worst event, {name}, {r['load']}"))
        elif runs[0]["kind"] == "exposure":
            from .workflows.exposure import exposure_figure

            for r in runs:
                out.append(_exposure_tasks(r))
                out.append(_img(_png(exposure_figure(r["curves"]["exposure"]["day"], f"{name}, {r['load']}")),
                                f"daily exposure, {name}, {r['load']}"))
        else:
            at = [(float(c["metric"].split(" at ")[1].split()[0]), f"{c['metric']} {c['limit']}")
                  for c in runs[0]["checks"] if " at " in c["metric"] and not c["metric"].startswith("baseline")]
            out.append(_img(plot_transmissibility(runs, at), f"transmissibility, {name}"))

    params = summary["parameters"]
    loads = list(params)
    out.append("<h2>Parameters</h2><table><tr><th>parameter</th>"
               + "".join(f"<th>{e(ld)}</th>" for ld in loads) + "</tr>")
    names = list(dict.fromkeys(k for ld in loads for k in params[ld]))
    for n in names:
        out.append(f"<tr><td>{e(n)}</td>" + "".join(f"<td class=\"num\">{_fmt(params[ld].get(n))}</td>"
                                                   for ld in loads) + "</tr>")
    out.append("</table></body></html>")
    return "\n".join(out)


def write_report(summary: dict, path) -> str:
    from pathlib import Path

    Path(path).write_text(render(summary), encoding="utf-8")
    return str(path)
