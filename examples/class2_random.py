"""Class II random cab-floor vibration (thesis form after SAE J1384) on the
ISRI and SIFRA seats with the rigid load: ISO 2631-1 metrics and the
thesis's ISO 2631 (1985) fatigue-decreased-proficiency comparison.

    python examples/class2_random.py [OUT_DIR]
"""

import sys
from pathlib import Path

from seatfmu import presets, report
from seatfmu.lab.random_test import SUMMARY_KEYS, random_test, write_random


def main(out_dir="results/class2_random", duration=300.0, seed=1):
    out = Path(out_dir)
    rows = []
    for seat in ("isri", "sifra"):
        result = random_test(presets.parameters(seat), "class2", duration=duration, seed=seed)
        write_random(result, out / seat, title=f"{seat.upper()} seat, Class II floor")
        rows.append({"seat": seat.upper(), **result.metrics})
        limiting = result.metrics["fdp_limiting_band_hz"]
        print(f"{seat.upper()}: the seat response allows {result.metrics['fdp_exposure_hours']:.2f} h before "
              f"the ISO 2631 (1985) FDP limit, set by the {limiting:g} Hz third-octave band")
    report.write_csv(out / "summary.csv", rows, ["seat"] + [k for k, _ in SUMMARY_KEYS])
    print(report.format_table(rows, [("seat", "seat", "")] + [(k, label, ".4g" if k != "stop_impacts" else "d")
                                                              for k, label in SUMMARY_KEYS]))
    print(f"wrote {out}/")


if __name__ == "__main__":
    main(*sys.argv[1:])
