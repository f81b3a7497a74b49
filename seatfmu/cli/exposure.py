"""``seatfmu exposure``: a working day's vibration exposure, A(8) and VDV against
Directive 2002/44/EC (seatfmu.workflows.exposure)."""

from __future__ import annotations

import sys

from ..errors import RunError
from . import options, seat, values

NAME = "exposure"
HELP = "daily vibration exposure of a duty cycle: A(8) and VDV against Directive 2002/44/EC"


def add_arguments(p) -> None:
    p.add_argument("duty", metavar="DUTY.toml", help="duty cycle: the seat and the tasks of a working day")
    options.out(p, "directory for exposure.json, exposure_tasks.csv, exposure.png and parameters.ssv")
    options.parameter_set(p, over="the duty file's [seat]")


def run(args) -> int:
    """0 when the day is judged (whatever the verdict), 2 for a bad duty file,
    1 when a task's record cannot be run."""
    from ..workflows import exposure

    out = values.out(args)
    duty = exposure.load_duty(args.duty)
    chosen = exposure.override_seat(duty.seat, args.preset, args.driver, args.parameters,
                                    seat.parse_overrides(args.set))
    params = exposure.seat_parameters(chosen)
    exposure.check_records(duty)
    n = sum(not t.idle for t in duty.tasks)
    print(f"exposure: {n} random tests ({len(duty.tasks) - n} idle tasks)", file=sys.stderr)
    try:
        result = exposure.run_duty(duty, params)
    except (OSError, ValueError) as exc:  # a task's record the random test refuses (rate, values, file)
        raise RunError(f"{duty.path}: {' '.join(str(exc).split())}") from None
    files = exposure.write_exposure(result, out)
    print(f"Daily exposure, {duty.title}")
    print("\n".join(exposure.summary_lines(result)))
    print("wrote " + ", ".join(str(p) for p in files.values()))
    return 0
