"""ISRI seat, rigid 56.2 kg load: the laboratory sweep of the thesis,
compared with its measurements (thesis Tables 4.1 and 4.2, restated in
REFERENCE.md section 1). Nothing is tuned: the differences are reported.

    python examples/isri_lab_sweep.py [OUT_DIR]
"""

import sys
from pathlib import Path

import seatfmu
from seatfmu import presets, report
from seatfmu.lab.sweep import sweep, write_sweep

# Measured peak transmissibility (frequency, Hz) and value at 2.6 Hz, per
# peak-to-peak floor displacement.
MEASURED = {
    0.0125: {"suspension_peak": (1.05, 1.4), "seat_peak": (1.32, 1.8), "suspension_2_6": 0.66, "seat_2_6": 0.71},
    0.025: {"suspension_peak": (1.23, 1.6), "seat_peak": (1.39, 1.4), "suspension_2_6": 0.60, "seat_2_6": 0.72},
    0.0375: {"suspension_peak": (1.23, 1.6), "seat_peak": (1.41, 1.2), "suspension_2_6": 0.57, "seat_2_6": 0.72},
}


def main(out_dir="results/isri_lab_sweep"):
    out = Path(out_dir)
    result = sweep(presets.parameters("isri", "rigid"), amplitudes_pp=list(MEASURED))
    write_sweep(result, out, title="ISRI seat, rigid 56.2 kg load")
    rows = []
    for a, m in MEASURED.items():
        s = result.summary[f"{a:g}"]
        for label, model, model_f, measured, measured_f in (
            ("seat peak", s["peak_seat"], s["peak_seat_frequency_hz"], *m["seat_peak"]),
            ("suspension peak", s["peak_suspension"], s["peak_suspension_frequency_hz"], *m["suspension_peak"]),
            ("seat at 2.6 Hz", s["seat_at_vehicle_frequency"], None, m["seat_2_6"], None),
            ("suspension at 2.6 Hz", s["suspension_at_vehicle_frequency"], None, m["suspension_2_6"], None),
        ):
            rows.append({"amplitude_pp_m": a, "quantity": label, "model": model, "model_hz": model_f,
                         "measured": measured, "measured_hz": measured_f,
                         "difference_pct": 100 * (model / measured - 1)})
    report.write_csv(out / "model_vs_measured.csv", rows)
    print(report.format_table(rows, [("amplitude_pp_m", "p-p (m)", ".4f"), ("quantity", "quantity", ""),
                                     ("model", "model", ".3f"), ("model_hz", "at (Hz)", ".2f"),
                                     ("measured", "measured", ".2f"), ("measured_hz", "at (Hz)", ".1f"),
                                     ("difference_pct", "diff (%)", "+.1f")]))
    for a in MEASURED:
        print(f"break-away at {a * 100:g} cm p-p: {result.summary[f'{a:g}']['breakaway_frequency_hz']:.2f} Hz")
    # measured peaks and 2.6 Hz values, in the colour of their amplitude's line
    points = {f"measured {a * 100:g} cm": {"suspension": ([m["suspension_peak"][1], 2.6],
                                                          [m["suspension_peak"][0], m["suspension_2_6"]]),
                                           "seat": ([m["seat_peak"][1], 2.6], [m["seat_peak"][0], m["seat_2_6"]])}
              for a, m in MEASURED.items()}
    report.plot_transmissibility(result, out / "model_vs_measured.png", measured=points,
                                 title="ISRI seat, rigid load: model (lines), measured peaks and 2.6 Hz values")
    print(f"wrote {out}/ (FMU {seatfmu.fmu_path()})")


if __name__ == "__main__":
    main(*sys.argv[1:])
