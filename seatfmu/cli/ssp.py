"""``seatfmu ssp``: an SSP 1.0 package, the FMU with the parameter set bound to it (seatfmu.fmu.ssp)."""

from __future__ import annotations

import math
from pathlib import Path

from ..errors import UsageError
from ..fmu import presets
from . import options, seat

NAME = "ssp"
HELP = "write an SSP 1.0 package: the FMU with the parameter set bound to it"
DESCRIPTION = ("Write an SSP 1.0 package: this project's FMU with the parameter set bound to it (with --controller, "
               "the controller FMU beside it, connected by name, its parameters bound too). On this project's "
               "FMU only (it binds our model's parameters): no --fmu.")


def add_arguments(p) -> None:
    options.parameter_set(p)
    options.out(p, "the SSP package to write", metavar="FILE.ssp")
    p.add_argument("--stop-time", type=float, default=10.0, help="the default experiment's stop time (s)")
    p.add_argument("--step-size", type=float, default=1e-3,
                   help="the default experiment's fixed step size (s), for libcosim (OSP annotation)")
    options.controller(p)
    p.add_argument("--floor", default=None, metavar="A:F[:PHASE],...",
                   help="drive the seat from a floor FMU in the package (SeatFloor.fmu), a sum of up to 4 sines of "
                        "amplitude A (m/s2), frequency F (Hz) and phase (rad, default 0), so that every master feeds "
                        "the same input (default: none, the floor input is the system's)")


def floor_sines(text: str | None):
    """``--floor A:F[:PHASE],...`` as [(amplitude, frequency, phase), ...], or None."""
    from . import values

    if text is None:
        return None
    sines = []
    for part in text.split(","):
        fields = part.strip().split(":")
        if len(fields) not in (2, 3):
            raise UsageError(f"--floor {text}: expected A:F[:PHASE],..., not {part.strip()!r}")
        try:
            numbers = [float(x) for x in fields] + [0.0] * (3 - len(fields))
        except ValueError:
            raise UsageError(f"--floor {text}: {part.strip()!r} is not numbers A:F[:PHASE]") from None
        amplitude = values.number(numbers[0], "--floor amplitude")
        frequency = values.number(numbers[1], "--floor frequency")
        phase = values.number(numbers[2], "--floor phase", -math.inf)
        sines.append((amplitude, frequency, phase))
    from ..fmu.ssp import FLOOR_COMPONENTS

    if len(sines) > FLOOR_COMPONENTS:
        raise UsageError(f"--floor {text}: at most {FLOOR_COMPONENTS} sines, not {len(sines)}")
    return sines


def run(args) -> int:
    from ..fmu import ssp
    from ..fmu.parameters import code_name

    params = seat.params(args)
    controller = seat.controller(args, params)
    floor = floor_sines(args.floor)
    name = Path(args.preset).stem if args.preset not in presets.available() else args.preset
    try:
        path = ssp.write(args.out, params, name=f"{name}_{code_name('driver', params['driver'])}",
                         description=seat.title(args, params, controller=controller), stop_time=args.stop_time,
                         step_size=args.step_size, controller=controller, floor=floor)
    except (ssp.SSPError, OSError) as exc:
        raise UsageError(f"--out {args.out}: {exc}") from None
    print(path)
    return 0
