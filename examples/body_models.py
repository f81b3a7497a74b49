"""The thesis's driver comparison (rigid load, 1-DOF, 2-DOF) extended to the
4-DOF seated body (four_dof, after Boileau & Rakheja 1998 as widely quoted)
and to it scaled to 55 kg and 98 kg test persons, on the ISRI seat: the
laboratory sine sweep at 2.5 cm peak-to-peak, the Class II random floor,
and each body's own response on a rigid seat (apparent mass, STHT and its
largest deviation from the ISO 5982:2001 target; no model is tuned to it).

    python examples/body_models.py [OUT_DIR] [--quick]

``--quick`` (for the test suite): a 1 Hz sweep grid and a 30 s random record.
"""

import sys
from pathlib import Path

import numpy as np

from seatfmu import presets, report
from seatfmu.analysis import body
from seatfmu.lab.random_test import random_test
from seatfmu.lab.sweep import DEFAULT_FREQUENCIES, DEFAULT_VEHICLE_FREQUENCY_HZ, frequency_grid, sweep

MODELS = ("rigid", "one_dof", "two_dof", "four_dof", "four_dof_55kg", "four_dof_98kg")
AMPLITUDE_PP = 0.025


def main(out_dir="results/body_models", quick=False):
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    frequencies = frequency_grid(0.5, 8.0, 1.0) if quick else DEFAULT_FREQUENCIES
    duration = 30.0 if quick else 300.0
    rows, curves = [], {}
    for name in MODELS:
        params = presets.parameters("isri", name)
        result = sweep(params, amplitudes_pp=[AMPLITUDE_PP], frequencies_hz=frequencies, progress=False)
        f, seat = result.table(AMPLITUDE_PP, "transmissibility_seat")
        curves[name] = seat
        s = result.summary[f"{AMPLITUDE_PP:g}"]
        rand = random_test(params, "class2", duration=duration, seed=1).metrics
        own = body.summary(body.linear_response(params))
        rows.append({"model": name, "mass_kg": own["total_mass_kg"],
                     "peak_seat": s["peak_seat"], "peak_seat_frequency_hz": s["peak_seat_frequency_hz"],
                     "seat_at_vehicle_frequency": s["seat_at_vehicle_frequency"],
                     "seat_3hz": float(seat[np.argmin(abs(np.asarray(f) - 3.0))]),
                     "seat_rms_wk": rand["seat_rms_wk"], "seat_value": rand["seat_value"],
                     "max_abs_travel_m": rand["max_abs_travel_m"],
                     "stht_peak": own["stht_peak"], "stht_peak_hz": own["stht_peak_hz"],
                     "iso5982_max_deviation": own["iso5982_max_deviation"],
                     "iso5982_max_deviation_hz": own["iso5982_max_deviation_hz"]})
    report.write_csv(out / "body_models.csv", rows)
    report.write_csv(out / "sweep_seat.csv", [{"frequency_hz": x, **{m: curves[m][i] for m in curves}}
                                              for i, x in enumerate(f)])
    print(f"ISRI seat: sweep {AMPLITUDE_PP * 100:g} cm p-p, Class II random ({duration:g} s, seed 1); "
          "STHT on a rigid seat")
    print(report.format_table(rows, [
        ("model", "model", ""), ("mass_kg", "mass (kg)", ".4g"),
        ("peak_seat", "seat peak", ".3f"), ("peak_seat_frequency_hz", "at (Hz)", ".2f"),
        ("seat_at_vehicle_frequency", f"at {DEFAULT_VEHICLE_FREQUENCY_HZ:g} Hz", ".3f"),
        ("seat_3hz", "at 3 Hz", ".3f"), ("seat_rms_wk", "Class II Wk rms", ".3f"), ("seat_value", "SEAT", ".3f"),
        ("max_abs_travel_m", "max |travel| (m)", ".4f"), ("stht_peak", "STHT peak", ".3f"),
        ("stht_peak_hz", "at (Hz)", ".2f"), ("iso5982_max_deviation", "vs ISO 5982", "+.3f"),
        ("iso5982_max_deviation_hz", "at (Hz)", ".1f")]))
    print("STHT: left out (-) for the thesis drivers, which have no head mass")
    plt = report.pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.2))
    for m, y in curves.items():
        ax.plot(f, y, label=m)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("seat acceleration transmissibility")
    ax.set_title(f"ISRI seat, {AMPLITUDE_PP * 100:g} cm p-p: body models")
    ax.grid(alpha=0.3)
    ax.legend()
    report.save_figure(fig, out / "body_models.png")
    print(f"wrote {out}/")


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if a != "--quick"]
    main(*args, quick="--quick" in sys.argv[1:])
