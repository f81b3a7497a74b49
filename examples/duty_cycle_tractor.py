"""A tractor day's whole-body vibration exposure on the ISRI seat
(examples/duty_cycle_tractor.toml): A(8) and VDV of the vertical axis
against Directive 2002/44/EC's action and limit values.

    python examples/duty_cycle_tractor.py [OUT_DIR]
"""

import sys
from pathlib import Path

from seatfmu.workflows import exposure

DUTY = Path(__file__).resolve().with_name("duty_cycle_tractor.toml")


def main(out_dir="results/tractor_day"):
    duty = exposure.load_duty(DUTY)
    result = exposure.run_duty(duty)
    exposure.write_exposure(result, out_dir)
    print(duty.title)
    print("\n".join(exposure.summary_lines(result)))
    print(f"wrote {out_dir}/")


if __name__ == "__main__":
    main(*sys.argv[1:])
