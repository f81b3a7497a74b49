"""Fit the ISRI seat to its laboratory points at two amplitudes, predict the
third, and compare with the ISRI preset on the same points.

The data (examples/data/isri_lab_points.csv, thesis Tables 4.1 and 4.2) give,
per peak-to-peak floor displacement, the peak transmissibility of the seat
and of the suspension and both at 2.6 Hz: four numbers an amplitude. The
main split fits 1.25 and 2.5 cm (8 points) and predicts 3.75 cm: an
extrapolation to a harsher input, as a user who tested at small amplitudes
would need, and the harder test of whether the fitted friction and damping
carry the seat's amplitude dependence. The second split (fit the extremes,
predict 2.5 cm) tests interpolation. The preset is never changed: each fitted
set is written to OUT_DIR/<split>/fitted.ssv.

    python examples/fit_isri_lab.py [OUT_DIR] [WORKERS]
"""

import sys
import time
from pathlib import Path

import numpy as np

from seatfmu import presets, report
from seatfmu.lab import measurements
from seatfmu.workflows.fit import FitSettings, fit, model_points, write_fit

DATA = Path(__file__).resolve().parent / "data" / "isri_lab_points.csv"
# (fitted amplitudes, predicted amplitude), m p-p
SPLITS = (((0.0125, 0.025), 0.0375), ((0.0125, 0.0375), 0.025))
# What these points can inform: the suspension's spring rate, bleed damping
# and friction (the amplitude dependence), and the cushion's stiffness (the
# seat peak above the suspension's); default physical bounds.
FREE = {"K1A": None, "C1A": None, "FCD": None, "Kc": None}


def _cm(a):
    return f"{a * 100:g}"


def main(out_dir="results/fit_isri_lab", workers=2, settings=FitSettings()):
    out = Path(out_dir)
    started = time.perf_counter()
    points = measurements.load(DATA)
    base = presets.parameters("isri", "rigid")
    preset_values, preset_peak_hz = model_points(base, points, settings=settings, peak_hz=True)
    rows, summary = [], []
    for fitted_amplitudes, predicted in SPLITS:
        split = f"fit {' and '.join(_cm(a) for a in fitted_amplitudes)} cm, predict {_cm(predicted)} cm"
        fitted_mask = np.isin(points.amplitude_pp_m, fitted_amplitudes)
        fit_points = points.select(fitted_mask)
        t0 = time.perf_counter()
        result = fit(fit_points, base, FREE, settings=settings, workers=int(workers))
        seconds = time.perf_counter() - t0
        write_fit(result, fit_points, out / split.replace(" ", "_").replace(",", ""),
                  title=f"ISRI seat, rigid load: {split}")
        fitted_values, fitted_peak_hz = model_points(result.params, points, settings=settings, peak_hz=True)
        split_rows = []
        for k in np.flatnonzero(fitted_mask | (points.amplitude_pp_m == predicted)):
            measured = points.transmissibility[k]
            split_rows.append({"split": split, "role": "fitted" if fitted_mask[k] else "predicted",
                               "amplitude_pp_m": points.amplitude_pp_m[k], "quantity": points.quantity[k],
                               "point": points.point[k], "frequency_hz": points.frequency_hz[k],
                               "measured": measured, "preset": preset_values[k],
                               "preset_error_pct": 100 * (preset_values[k] / measured - 1),
                               "fit": fitted_values[k], "fit_error_pct": 100 * (fitted_values[k] / measured - 1),
                               # where the model's peak is (NaN at an "at" point)
                               "preset_peak_hz": preset_peak_hz[k], "fit_peak_hz": fitted_peak_hz[k]})
        rows += split_rows
        # printed: a peak's model frequency, blank at an "at" point
        shown = [dict(r, **{f"{k}_peak": f"{r[f'{k}_peak_hz']:.2f}" if np.isfinite(r[f"{k}_peak_hz"]) else ""
                            for k in ("preset", "fit")}) for r in split_rows]
        print(f"\n{split}:")
        print(report.format_table(shown, [
            ("role", "role", ""), ("amplitude_pp_m", "p-p (m)", ".4f"), ("quantity", "quantity", ""),
            ("point", "point", ""), ("frequency_hz", "f (Hz)", ".1f"), ("measured", "measured", ".2f"),
            ("preset", "preset", ".3f"), ("preset_error_pct", "err (%)", "+.1f"), ("preset_peak", "at (Hz)", ""),
            ("fit", "fit", ".3f"), ("fit_error_pct", "err (%)", "+.1f"), ("fit_peak", "at (Hz)", "")]))
        for role in ("fitted", "predicted"):
            sel = [r for r in split_rows if r["role"] == role]
            rms = {k: float(np.sqrt(np.mean([r[k] ** 2 for r in sel]))) for k in ("preset_error_pct", "fit_error_pct")}
            worst = {k: max(abs(r[k]) for r in sel) for k in ("preset_error_pct", "fit_error_pct")}
            summary.append({"split": split, "points": f"{role} ({len(sel)})",
                            "preset_rms_pct": rms["preset_error_pct"], "preset_max_pct": worst["preset_error_pct"],
                            "fit_rms_pct": rms["fit_error_pct"], "fit_max_pct": worst["fit_error_pct"]})
        for name, p in result.parameters.items():
            lo, hi = p["ci95"]
            prof = p.get("ci95_profile")
            print(f"  {name:>4} = {p['value']:.4g} (preset {base[name]:g}; 95 % interval {lo:.4g} to {hi:.4g}"
                  + (f", profile {prof[0]:.4g} to {prof[1]:.4g})" if prof else ")"))
        for warning in result.warnings:
            print(f"  warning: {warning}")
        e = result.evaluations
        print(f"  {e['linearized']} linearised and {e['fmu']} FMU evaluations ({e['fmu_runs']} FMU runs), "
              f"{seconds:.0f} s")
    report.write_csv(out / "prediction.csv", rows)
    report.write_csv(out / "prediction_summary.csv", summary)
    print("\nErrors against the measurements (%), the ISRI preset and the fit:")
    print(report.format_table(summary, [("split", "split", ""), ("points", "points", ""),
                                        ("preset_rms_pct", "preset rms", ".1f"), ("preset_max_pct", "max", ".1f"),
                                        ("fit_rms_pct", "fit rms", ".1f"), ("fit_max_pct", "max", ".1f")]))
    print(f"{time.perf_counter() - started:.0f} s on {workers} worker{'s' if int(workers) != 1 else ''}; "
          f"wrote {out}/")


if __name__ == "__main__":
    main(*sys.argv[1:])
