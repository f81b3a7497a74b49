"""The ISRI seat with the lowest SEAT value on the class II floor, without
hitting its stops: spring rate K1A, bleed and blow-off damping C1A, C1B and
friction FCD free within +-50 % of the preset, no stop impacts and the
travel within the preset's +-beta. Then the winner is confirmed by
``seatfmu random --preset best.ssv`` on a seed the optimiser did not use,
against the preset on the same record.

    python examples/optimize_isri_class2.py [OUT_DIR]

The same as the commands

    seatfmu optimize --preset isri --free K1A=2450:7350,C1A=355:1065,C1B=296:888,FCD=10:30 \\
        --constraint "stop_impacts <= 0" --constraint "max_abs_travel_m <= 0.0375" \\
        --trials 96 --duration 120 --out OUT_DIR/optimize
    seatfmu random --preset OUT_DIR/optimize/best.ssv --duration 120 --seed 17 --out OUT_DIR/best
    seatfmu random --preset isri --duration 120 --seed 17 --out OUT_DIR/preset
"""

import json
import sys
from pathlib import Path

from seatfmu import cli, presets

FREE = ("K1A", "C1A", "C1B", "FCD")
CONFIRM_SEED = 17  # the optimiser uses seed 0 and, for its robustness check, 1000-1002


def main(out_dir="results/optimize_isri_class2", trials=96, duration=120.0):
    out = Path(out_dir)
    isri = presets.parameters("isri")
    free = ",".join(f"{n}={0.5 * isri[n]:g}:{1.5 * isri[n]:g}" for n in FREE)
    code = cli.main(["optimize", "--preset", "isri", "--free", free,
                     "--constraint", "stop_impacts <= 0", "--constraint", f"max_abs_travel_m <= {isri['beta']:g}",
                     "--trials", str(trials), "--duration", f"{duration:g}", "--out", str(out / "optimize")])
    if code != 0:
        sys.exit(code)
    seat = {}
    for name, preset in (("best", out / "optimize" / "best.ssv"), ("preset", "isri")):
        if cli.main(["random", "--preset", str(preset), "--duration", f"{duration:g}", "--seed", str(CONFIRM_SEED),
                     "--out", str(out / name)]) != 0:
            sys.exit(1)
        seat[name] = json.loads((out / name / "summary.json").read_text())
    best, pre = seat["best"], seat["preset"]
    print(f"\nconfirmation on seed {CONFIRM_SEED} ({duration:g} s class II record, a seed the optimiser did not use):")
    print(f"  SEAT preset {pre['seat_value']:.4f} -> best {best['seat_value']:.4f} "
          f"({100 * (1 - best['seat_value'] / pre['seat_value']):.1f} % lower); "
          f"stop impacts {pre['stop_impacts']} -> {best['stop_impacts']}; max |travel| "
          f"{1000 * pre['max_abs_travel_m']:.1f} -> {1000 * best['max_abs_travel_m']:.1f} mm "
          f"(stops at {1000 * isri['beta']:.1f} mm)")


if __name__ == "__main__":
    main(*sys.argv[1:])
