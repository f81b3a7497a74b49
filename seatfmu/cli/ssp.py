"""``seatfmu ssp``: an SSP 1.0 package, the FMU with the parameter set bound to it (seatfmu.fmu.ssp)."""

from __future__ import annotations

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


def run(args) -> int:
    from ..fmu import ssp
    from ..fmu.parameters import code_name

    params = seat.params(args)
    controller = seat.controller(args, params)
    name = Path(args.preset).stem if args.preset not in presets.available() else args.preset
    try:
        path = ssp.write(args.out, params, name=f"{name}_{code_name('driver', params['driver'])}",
                         description=seat.title(args, params, controller=controller), stop_time=args.stop_time,
                         step_size=args.step_size, controller=controller)
    except (ssp.SSPError, OSError) as exc:
        raise UsageError(f"--out {args.out}: {exc}") from None
    print(path)
    return 0
