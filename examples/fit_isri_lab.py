"""Fit the ISRI seat to its laboratory points at two amplitudes, predict the
third, and compare with the ISRI preset on the same points.

The data (examples/data/isri_lab_points.csv, thesis Tables 4.1 and 4.2) give,
per peak-to-peak floor displacement, the peak transmissibility of the seat
and of the suspension and both at 2.6 Hz: four numbers an amplitude. The fit
uses 1.25 and 2.5 cm (8 points) and predicts 3.75 cm: an extrapolation to a
harsher input, as a user who tested at small amplitudes would need, and the
harder test of whether the fitted friction and damping carry the seat's
amplitude dependence (fitting the two extremes would only test interpolating
between them). The preset is never changed: the fitted set is written to
OUT_DIR/fitted.ssv.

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
FITTED_AMPLITUDES = (0.0125, 0.025)
PREDICTED_AMPLITUDE = 0.0375
# What these points can inform: the suspension's spring rate, bleed damping
# and friction (the amplitude dependence), and the cushion's stiffness (the
# seat peak above the suspension's); default physical bounds.
FREE = {"K1A": None, "C1A": None, "FCD": None, "Kc": None}


def main(out_dir="results/fit_isri_lab", workers=2):
    out = Path(out_dir)
    started = time.perf_counter()
    points = measurements.load(DATA)
    fitted_mask = np.isin(points.amplitude_pp_m, FITTED_AMPLITUDES)
    fit_points = points.select(fitted_mask)
    predicted = points.select(points.amplitude_pp_m == PREDICTED_AMPLITUDE)
    base = presets.parameters("isri", "rigid")
    result = fit(fit_points, base, FREE, settings=FitSettings(), workers=int(workers))
    write_fit(result, fit_points, out, title="ISRI seat, rigid load: fit at 1.25 and 2.5 cm p-p")

    preset_values = model_points(base, points)
    fitted_values = model_points(result.params, points)
    rows = []
    for k in range(points.n):
        measured = points.transmissibility[k]
        rows.append({"role": "fitted" if fitted_mask[k] else "predicted",
                     "amplitude_pp_m": points.amplitude_pp_m[k], "quantity": points.quantity[k],
                     "point": points.point[k], "frequency_hz": points.frequency_hz[k], "measured": measured,
                     "preset": preset_values[k], "preset_error_pct": 100 * (preset_values[k] / measured - 1),
                     "fit": fitted_values[k], "fit_error_pct": 100 * (fitted_values[k] / measured - 1)})
    report.write_csv(out / "prediction.csv", rows)
    print(report.format_table(rows, [("role", "role", ""), ("amplitude_pp_m", "p-p (m)", ".4f"),
                                     ("quantity", "quantity", ""), ("point", "point", ""),
                                     ("frequency_hz", "f (Hz)", ".1f"), ("measured", "measured", ".2f"),
                                     ("preset", "preset", ".3f"), ("preset_error_pct", "err (%)", "+.1f"),
                                     ("fit", "fit", ".3f"), ("fit_error_pct", "err (%)", "+.1f")]))
    for role in ("fitted", "predicted"):
        sel = [r for r in rows if r["role"] == role]
        rms = {k: float(np.sqrt(np.mean([r[k] ** 2 for r in sel]))) for k in ("preset_error_pct", "fit_error_pct")}
        print(f"{role} points ({len(sel)}): rms error preset {rms['preset_error_pct']:.1f} %, "
              f"fit {rms['fit_error_pct']:.1f} %")
    for name, p in result.parameters.items():
        lo, hi = p["ci95"]
        print(f"{name:>4} = {p['value']:.4g} (preset {base[name]:g}; 95 % interval {lo:.4g} to {hi:.4g})")
    for warning in result.warnings:
        print(f"warning: {warning}")
    e = result.evaluations
    print(f"{e['linearized']} linearised and {e['fmu']} FMU evaluations ({e['fmu_runs']} FMU runs), "
          f"{time.perf_counter() - started:.0f} s on {workers} workers; wrote {out}/")


if __name__ == "__main__":
    main(*sys.argv[1:])
