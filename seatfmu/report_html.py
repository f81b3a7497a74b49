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

from .report import pyplot, unit_of

_CSS = """
body { font-family: sans-serif; margin: 2em auto; padding: 0 1.5em; max-width: 1150px; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em; }
caption { text-align: left; font-weight: bold; padding: 0.3em 0; }
th, td { border: 1px solid #bbb; padding: 0.25em 0.6em; text-align: left; }
th { background: #eee; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
td.unit { color: #555; }
td.pass { background: #d9f2d9; } td.fail { background: #f8d0d0; font-weight: bold; }
.banner { font-size: 1.3em; padding: 0.5em 1em; display: inline-block; }
.banner.pass { background: #d9f2d9; } .banner.fail { background: #f8d0d0; }
img { width: 100%; max-width: 1100px; height: auto; display: block; margin: 0.5em 0 1.5em; }
code { background: #f4f4f4; padding: 0 0.2em; }
ul#notes li { margin: 0.2em 0; }
"""


def drawn(fig) -> list[str]:
    """What a figure draws, read from its artists: ``line:<label>``,
    ``marker:<label>`` (a line drawn with markers), ``hline:<y>`` (a
    horizontal line across an axes), ``text:<annotation>``, ``band:<label>``
    (a shaded region). The page carries it beside each image
    (``data-drawn``), so that a check can see what a picture shows."""
    out = []
    for ax in fig.axes:
        for line in ax.lines:
            label = line.get_label()
            shown = "" if label.startswith("_") else label
            x = line.get_xdata()
            if len(x) == 2 and line.get_transform() is not ax.transData and len(set(line.get_ydata())) == 1:
                out.append(f"hline:{line.get_ydata()[0]:g}")
            if shown:
                out.append(f"line:{shown}")
            if line.get_marker() not in (None, "None", "", " "):
                out.append(f"marker:{shown}")
        out += [f"text:{t.get_text()}" for t in ax.texts]
        out += [f"band:{c.get_label()}" for c in ax.collections if not c.get_label().startswith("_")]
    return out


def literal(text: str) -> str:
    """A plan's name as matplotlib draws it literally: a ``$`` would start mathtext
    (``$\\frac{1}{$`` is a parse error, not a title)."""
    return str(text).replace("$", r"\$")


def _png(fig) -> tuple[str, list]:
    """A figure as base64 PNG, 1100 px wide for an 11-inch figure (the
    page's width), and what it draws."""
    plt = pyplot()
    buf = io.BytesIO()
    fig.tight_layout()
    what = drawn(fig)
    fig.savefig(buf, format="png", dpi=100)
    plt.close(fig)
    return base64.b64encode(buf.getvalue()).decode("ascii"), what


def plot_transmissibility(runs: list[dict], limits: list[tuple]) -> str:
    """The sweep or resonance runs of a test (one curve per load), with its limits drawn."""
    from .report import transmissibility_figure

    curves = [(literal(r["load"]), r["curves"]["transmissibility"]["frequency_hz"],
               {k: v for k, v in r["curves"]["transmissibility"].items() if k != "frequency_hz"}) for r in runs]
    breakaway = {literal(r["load"]): r["metrics"].get("breakaway_frequency_hz") for r in runs}
    vehicle = runs[0]["metrics"].get("vehicle_frequency_hz")
    return _png(transmissibility_figure(curves, vehicle, breakaway, limits=limits))


def plot_psd(run: dict) -> str:
    """The floor and seat PSDs of a random run and, beside them, the input check."""
    from .report import psd_figure

    c = run["curves"]["psd"]
    f = np.asarray(c["frequency_hz"], float)
    curves = {"floor (Welch)": np.asarray(c["floor"], float), "seat (Welch)": np.asarray(c["seat"], float)}
    check = run["curves"].get("input")
    return _png(psd_figure(f, curves, title=literal(f"{run['name']}, {run['load']}"), input_check=check))


def plot_event(run: dict, beta: float | None) -> str:
    """The worst event of a random run, the end stops and their contacts drawn."""
    from .report import time_history_figure

    e = run["curves"]["event"]
    return _png(time_history_figure(e["time_s"], {"floor": e["a_floor"], "seat": e["a_seat"]}, e.get("travel"),
                                    beta, title=literal(f"{run['name']}, {run['load']}"), mark="seat"))


def _exposure_tasks(run: dict) -> str:
    """The tasks of an exposure test for one load, with their units."""
    e = html.escape
    rows = [f"<table class=\"tasks\"><caption>{e(run['load'])}: the tasks of the day</caption><tr><th>task</th>"
            "<th>hours (h)</th><th>a_w (m/s²)</th><th>VDV of the task (m/s¹·⁷⁵)</th><th>record (s)</th>"
            "<th>stop impacts (count)</th><th>input</th></tr>"]
    for t in run["curves"]["exposure"]["tasks"]:
        rows.append(f"<tr><td>{e(t['name'])}</td><td class=\"num\">{_fmt(t['hours'])}</td>"
                    f"<td class=\"num\">{_fmt(t['seat_rms_wk'])}</td><td class=\"num\">{_fmt(t['vdv_task'])}</td>"
                    f"<td class=\"num\">{_fmt(t['record_s'])}</td>"
                    f"<td class=\"num\">{t['stop_impacts']}</td><td>{e(t['input'])}</td></tr>")
    return "\n".join(rows) + "</table>"


def _fmt(v) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def _img(data: tuple, alt: str) -> str:
    import json

    png, what = data
    return (f'<img src="data:image/png;base64,{png}" alt="{html.escape(alt)}" '
            f'data-drawn="{html.escape(json.dumps(what))}">')


def _limits_drawn(runs: list[dict], test_kind: str) -> list[tuple]:
    """(panel, frequency or None, Limit) of a sweep or resonance test's checks."""
    from .lab.limits import parse_limit

    out, seen = [], set()
    for c in runs[0]["checks"]:
        metric = c["metric"]
        if metric.startswith("baseline") or c["limit"] in ("",) or (metric, c["limit"]) in seen:
            continue
        seen.add((metric, c["limit"]))
        if " at " in metric:  # "seat at 2.6 Hz"
            panel, _, rest = metric.partition(" at ")
            out.append((panel, float(rest.split()[0]), parse_limit(c["limit"])))
        elif metric in ("peak_seat", "peak_suspension", "seat_at_vehicle_frequency",
                        "suspension_at_vehicle_frequency"):
            panel = metric.split("_")[1] if metric.startswith("peak_") else metric.split("_")[0]
            freq = None if metric.startswith("peak_") else runs[0]["metrics"].get("vehicle_frequency_hz")
            if freq is None and not metric.startswith("peak_"):
                continue  # the vehicle frequency is not in the results: nothing to place it at
            out.append((panel, freq, parse_limit(c["limit"])))
    return out


def _parameter_rows(params: dict, loads: list, path: str | None, native: bool) -> tuple[list, list]:
    """The parameters the FMU reads for each load's driver, and the rest."""
    from .fmu import parameters

    names = list(dict.fromkeys(k for ld in loads for k in params[ld]))
    if not native:
        return names, []
    ignored = set.intersection(*(parameters.unused(params[ld]) for ld in loads)) if loads else set()
    return [n for n in names if n not in ignored], [n for n in names if n in ignored]


def _parameter_unit(name: str, path: str | None) -> str:
    """A parameter's declared unit; "code" for a coded Integer, "count" for
    another Integer, "1" for a Real without one."""
    from .fmu import parameters

    v = parameters.variables(path).get(name)
    if v is None:
        return ""
    if v.type in ("Integer", "Enumeration"):
        return "code" if "Codes:" in (v.description or "") else "count"
    return parameters.unit(name, path) or "1"


def _parameter_table(params: dict, loads: list, names: list, path: str | None) -> str:
    from .fmu import parameters

    e = html.escape
    rows = ["<table class=\"parameters\"><tr><th>parameter</th><th>unit</th>"
            + "".join(f"<th>{e(ld)}</th>" for ld in loads) + "</tr>"]
    for n in names:
        u = _parameter_unit(n, path)
        rows.append(f"<tr><td>{e(n)}</td><td class=\"unit\">{e(u)}</td>"
                    + "".join(f"<td class=\"num\">{_fmt(params[ld].get(n))}</td>" for ld in loads) + "</tr>")
    return "\n".join(rows) + "</table>"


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
           "<th>margin</th><th>unit</th><th>verdict</th></tr>"]
    for r in summary["tests"]:
        for c in r["checks"]:
            cls = "pass" if c["passed"] else "fail"
            out.append(f"<tr><td>{e(r['name'])}</td><td>{e(r['load'])}</td><td>{e(c['metric'])}</td>"
                       f"<td class=\"num\">{_fmt(c['value'])}</td><td>{e(c['limit'])}</td>"
                       f"<td class=\"num\">{_fmt(c['margin'])}</td><td class=\"unit\">{e(unit_of(c['metric']))}</td>"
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
        out.append("<table class=\"metrics\"><tr><th>metric</th><th>unit</th>"
                   + "".join(f"<th>{e(r['load'])}</th>" for r in runs) + "</tr>")
        for k in keys:
            out.append(f"<tr><td>{e(k)}</td><td class=\"unit\">{e(unit_of(k))}</td>"
                       + "".join(f"<td class=\"num\">{_fmt(r['metrics'].get(k))}</td>" for r in runs) + "</tr>")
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
                beta = summary["parameters"].get(r["load"], {}).get("beta") if summary["fmu"].get("native", True) \
                    else None
                out.append(_img(plot_psd(r), f"PSDs, {name}, {r['load']}"))
                out.append(_img(plot_event(r, beta), f"worst event, {name}, {r['load']}"))
        elif runs[0]["kind"] == "exposure":
            from .report import exposure_figure

            for r in runs:
                day = r["curves"]["exposure"]["day"]
                out.append(f"<p><b>{e(r['load'])}</b>: A(8) {_fmt(day['a8'])} m/s², {e(day['a8_verdict'])}; "
                           f"VDV {_fmt(day['vdv'])} m/s¹·⁷⁵, {e(day['vdv_verdict'])} (Directive 2002/44/EC; "
                           "vertical axis only, a lower bound).</p>")
                out.append(_exposure_tasks(r))
                out.append(_img(_png(exposure_figure(r["curves"]["exposure"]["day"], literal(f"{name}, {r['load']}"))),
                                f"daily exposure, {name}, {r['load']}"))
        else:
            out.append(_img(plot_transmissibility(runs, _limits_drawn(runs, runs[0]["kind"])),
                            f"transmissibility, {name}"))

    params = summary["parameters"]
    loads = list(params)
    native = summary["fmu"].get("native", False)
    used, ignored = _parameter_rows(params, loads, fmu["path"], native)
    out.append("<h2>Parameters</h2>")
    if native:
        out.append("<p>The parameters the FMU reads for each load's driver model.</p>")
    out.append(_parameter_table(params, loads, used, fmu["path"]))
    if ignored:
        out.append(f"<details><summary>{len(ignored)} parameters the FMU does not read for these drivers "
                   "(other body models' parameters)</summary>")
        out.append(_parameter_table(params, loads, ignored, fmu["path"]) + "</details>")
    out.append("</body></html>")
    return "\n".join(out)


def write_report(summary: dict, path) -> str:
    from pathlib import Path

    Path(path).write_text(render(summary), encoding="utf-8")
    return str(path)
