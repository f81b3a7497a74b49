"""ISRI seat, rigid 56.2 kg load: the laboratory sweep of the thesis,
compared with its measurements (thesis Tables 4.1 and 4.2, read from
examples/data/isri_lab_points.csv). Nothing is tuned: the differences are
reported.

    python examples/isri_lab_sweep.py [OUT_DIR]
"""

import sys
from pathlib import Path

import seatfmu
from seatfmu import presets, report
from seatfmu.lab import measurements
from seatfmu.lab.sweep import sweep, write_sweep

VEHICLE_FREQUENCY_HZ = 2.6  # where the thesis measured
# The laboratory's points, with their source and caveats
DATA = Path(__file__).resolve().parent / "data" / "isri_lab_points.csv"
KEYS = ("peak_seat", "peak_suspension", "seat_at_vehicle_frequency", "suspension_at_vehicle_frequency")


def by_amplitude(points) -> dict:
    """Per peak-to-peak floor displacement, the measured peak transmissibility
    with its frequency (Hz) and the transmissibility at the vehicle
    frequency, named as the sweep's summary names the same quantities."""
    table = {}
    for k in range(points.n):
        m = table.setdefault(float(points.amplitude_pp_m[k]), {})
        q, f, value = points.quantity[k], float(points.frequency_hz[k]), float(points.transmissibility[k])
        if points.point[k] == "peak":
            m[f"peak_{q}"] = (value, f)
        elif f == VEHICLE_FREQUENCY_HZ:
            m[f"{q}_at_vehicle_frequency"] = value
    return {a: {key: m[key] for key in KEYS if key in m} for a, m in sorted(table.items())}


MEASURED = by_amplitude(measurements.load(DATA))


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
