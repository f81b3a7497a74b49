"""Rigid load versus the 1-DOF and 2-DOF seated-driver models on the ISRI
seat (2.5 cm peak-to-peak sweep). The thesis reports nearly the same
response up to about 1.4 Hz and 30-40 % lower transmissibility at 2-4 Hz
for the body models (docs/model.md section 10). Note that the rigid load is
56.2 kg (the laboratory sandbags) while both body models total 49.72 kg.

    python examples/driver_models.py [OUT_DIR]
"""

import sys
from pathlib import Path

import matplotlib
import numpy as np

from seatfmu import presets, report
from seatfmu.lab.sweep import DEFAULT_VEHICLE_FREQUENCY_HZ, sweep


def main(out_dir="results/driver_models"):
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    curves, rows = {}, []
    for driver in ("rigid", "one_dof", "two_dof"):
        result = sweep(presets.parameters("isri", driver), amplitudes_pp=[0.025])  # the default 0.5-8 Hz grid
        f, seat = result.table(0.025, "transmissibility_seat")
        curves[driver] = seat
        s = result.summary["0.025"]
        rows.append({"driver": driver, **{k: s[k] for k in ("peak_seat", "peak_seat_frequency_hz",
                                                             "seat_at_vehicle_frequency", "breakaway_frequency_hz")},
                     "seat_3hz": float(seat[np.argmin(abs(f - 3.0))])})
    for r in rows:
        r["vs_rigid_at_3hz_pct"] = 100 * (r["seat_3hz"] / rows[0]["seat_3hz"] - 1)
    report.write_csv(out / "driver_models.csv", [{"frequency_hz": x, **{d: curves[d][i] for d in curves}}
                                                 for i, x in enumerate(f)])
    print(report.format_table(rows, [("driver", "driver", ""), ("peak_seat", "seat peak", ".3f"),
                                     ("peak_seat_frequency_hz", "at (Hz)", ".2f"),
                                     ("seat_at_vehicle_frequency", f"at {DEFAULT_VEHICLE_FREQUENCY_HZ:g} Hz", ".3f"),
                                     ("seat_3hz", "at 3 Hz", ".3f"), ("vs_rigid_at_3hz_pct", "vs rigid (%)", "+.1f"),
                                     ("breakaway_frequency_hz", "break-away (Hz)", ".2f")]))
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.2))
    for d, y in curves.items():
        ax.plot(f, y, label=d)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("seat acceleration transmissibility")
    ax.set_title("ISRI seat, 2.5 cm p-p: driver models")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "driver_models.png", dpi=120)
    print(f"wrote {out}/")


if __name__ == "__main__":
    main(*sys.argv[1:])
