"""ISRI seat, rigid 56.2 kg load: the laboratory sweep of the thesis,
compared with its measurements (thesis Tables 4.1 and 4.2). Nothing is
tuned: the differences are reported.

    python examples/isri_lab_sweep.py [OUT_DIR]
"""

import sys
from pathlib import Path

import seatfmu
from seatfmu import presets, report
from seatfmu.lab.sweep import sweep, write_sweep

# Measured peak transmissibility with its frequency (Hz), and the
# transmissibility at the vehicle frequency (2.6 Hz), per peak-to-peak floor
# displacement; named as the sweep's summary names the same quantities.
MEASURED = {
    0.0125: {"peak_seat": (1.32, 1.8), "peak_suspension": (1.05, 1.4),
             "seat_at_vehicle_frequency": 0.71, "suspension_at_vehicle_frequency": 0.66},
    0.025: {"peak_seat": (1.39, 1.4), "peak_suspension": (1.23, 1.6),
            "seat_at_vehicle_frequency": 0.72, "suspension_at_vehicle_frequency": 0.60},
    0.0375: {"peak_seat": (1.41, 1.2), "peak_suspension": (1.23, 1.6),
             "seat_at_vehicle_frequency": 0.72, "suspension_at_vehicle_frequency": 0.57},
}
VEHICLE_FREQUENCY_HZ = 2.6  # where the thesis measured


def main(out_dir="results/isri_lab_sweep"):
    out = Path(out_dir)
    result = sweep(presets.parameters("isri", "rigid"), amplitudes_pp=list(MEASURED),
                   vehicle_frequency_hz=VEHICLE_FREQUENCY_HZ)
    write_sweep(result, out, title="ISRI seat, rigid 56.2 kg load")
    rows = []
    for a, m in MEASURED.items():
        s = result.summary[f"{a:g}"]
        for key, measured in m.items():
            value, at = measured if isinstance(measured, tuple) else (measured, None)
            rows.append({"amplitude_pp_m": a, "quantity": key, "model": s[key],
                         "model_hz": s.get(f"{key}_frequency_hz"), "measured": value, "measured_hz": at,
                         "difference_pct": 100 * (s[key] / value - 1)})
    report.write_csv(out / "model_vs_measured.csv", rows)
    print(report.format_table(rows, [("amplitude_pp_m", "p-p (m)", ".4f"), ("quantity", "quantity", ""),
                                     ("model", "model", ".3f"), ("model_hz", "at (Hz)", ".2f"),
                                     ("measured", "measured", ".2f"), ("measured_hz", "at (Hz)", ".1f"),
                                     ("difference_pct", "diff (%)", "+.1f")]))
    for a in MEASURED:
        print(f"break-away at {a * 100:g} cm p-p: {result.summary[f'{a:g}']['breakaway_frequency_hz']:.2f} Hz")
    # measured peaks and vehicle-frequency values, in the colour of their amplitude's line
    points = {f"measured {a * 100:g} cm": {
        part: ([m[f"peak_{part}"][1], VEHICLE_FREQUENCY_HZ], [m[f"peak_{part}"][0], m[f"{part}_at_vehicle_frequency"]])
        for part in ("suspension", "seat")} for a, m in MEASURED.items()}
    report.plot_transmissibility(result, out / "model_vs_measured.png", measured=points,
                                 title="ISRI seat, rigid load: model (lines), measured peaks and 2.6 Hz values")
    print(f"wrote {out}/ (FMU {seatfmu.fmu_path()})")


if __name__ == "__main__":
    main(*sys.argv[1:])
