"""The option groups several commands share, each declared once: the
parameter set (``--preset``, ``--driver``, ``--parameters``, ``--set``),
``--out``, ``--workers`` and ``--scheduler``, ``--resume``, ``--max-runs``,
``--fmu``/``--mapping``, ``--controller``; and the parser that turns argparse's usage block
into one ``seatfmu: error:`` line."""

from __future__ import annotations

import argparse

from ..errors import UsageError
from ..fmu import presets
from ..lab import ranges

DEFAULT_MAX_RUNS = ranges.MAX_RUNS  # sweep and crosscheck runs (one per amplitude and frequency)
DEFAULT_MAX_CASES = 1000  # study cases
DEFAULT_MAX_DURATION_S = ranges.MAX_DURATION_S  # random test: the ISO 2631 (1985) table ends at 24 h
MAX_WORKERS = 256


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Shows an option's default after its help, unless the help already says
    it or there is none to show (a flag, an unset option, an empty list)."""

    def _get_help_string(self, action):
        text = action.help or ""
        if ("default:" in text or "(default" in text or not action.option_strings
                or action.default is None or action.default is False or action.default == []
                or action.default is argparse.SUPPRESS):
            return text
        return f"{text} (default: %(default)s)"


class Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message):  # one line instead of argparse's usage block
        command = self.prog.partition(" ")[2]
        raise UsageError(f"{command}: {message}" if command else message)


def parameter_set(p: argparse.ArgumentParser, over: str | None = None, body: bool = False) -> None:
    """--preset, --driver, --parameters, --set: the options every command builds its parameter set from
    (read by seatfmu.cli.seat.params); ``over``: a file whose own seat they replace or extend (exposure's
    duty file); ``body``: the body alone on a rigid seat (no --preset: the seat's only fills the rest)."""
    seats, drivers = ", ".join(presets.seats()), ", ".join(presets.drivers())
    if body:
        p.add_argument("--driver", default="four_dof", metavar="NAME|FILE.ssv",
                       help=f"body model: {drivers}, or an .ssv file (default: four_dof)")
        p.set_defaults(preset="isri")  # the seat is made rigid; its preset only fills the other parameters
        after = "--driver"
    elif over is None:
        p.add_argument("--preset", default="isri", metavar="NAME|FILE.ssv",
                       help=f"seat parameter set: {seats}, or any SSP parameter file (.ssv), "
                            "e.g. a run's parameters.ssv to rerun it (default: isri)")
        p.add_argument("--driver", default=None, metavar="NAME|FILE.ssv",
                       help=f"driver model: {drivers}, or an .ssv file (default: rigid, "
                            "or the driver the --preset file sets)")
        after = "--preset and --driver"
    else:
        p.add_argument("--preset", default=None, metavar="NAME|FILE.ssv",
                       help=f"seat parameter set instead of {over} preset: {seats}, or an .ssv file "
                            "(default: the file's, else isri)")
        p.add_argument("--driver", default=None, metavar="NAME|FILE.ssv",
                       help=f"driver model instead of {over} driver: {drivers}, or an .ssv file "
                            "(default: the file's, else rigid)")
        after = f"{over} parameter files"
    p.add_argument("--parameters", action="append", default=[], metavar="FILE.ssv",
                   help=f"SSP parameter file applied after {after}, before --set (repeatable)")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="override any FMU parameter, by the names `seatfmu params` lists (repeatable)")


def out(p: argparse.ArgumentParser, help: str = "directory for CSV, JSON, PNG results and the parameters.ssv used",
        metavar: str = "DIR", required: bool = True, default=None) -> None:
    """--out: where the command writes (checked before any work by seatfmu.cli.values.out)."""
    p.add_argument("--out", required=required, default=default, metavar=metavar, help=help)


def common(p: argparse.ArgumentParser) -> None:
    """The parameter set and --out DIR: a command that runs our seat and writes a result directory."""
    parameter_set(p)
    out(p)


def workers(p: argparse.ArgumentParser, help: str = "worker processes (default: all cores)",
            scheduler: bool = False) -> None:
    """--workers N (1 to MAX_WORKERS, checked by seatfmu.cli.values.workers), and with ``scheduler``
    --scheduler ADDRESS (a running Dask scheduler)."""
    if scheduler:
        p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                       help="address of a running Dask scheduler (default: worker processes on this machine)")
    p.add_argument("--workers", type=int, default=None, help=help)


def resume(p: argparse.ArgumentParser, what: str, units: str | None) -> None:
    """--resume: continue an interrupted ``what`` in --out (from its finished ``units``)."""
    p.add_argument("--resume", action="store_true",
                   help=f"continue an interrupted {what} in --out" +
                        (f" from its finished {units} (same result)" if units else ""))


def max_runs(p: argparse.ArgumentParser, default: int, what: str) -> None:
    """--max-runs N: the most ``what`` the command starts without being told to."""
    p.add_argument("--max-runs", type=int, default=default, metavar="N",
                   help=f"refuse to start more than N {what} (default: {default})")


def fmu(p: argparse.ArgumentParser, plan: bool = False) -> None:
    """--fmu, --mapping: any seat FMU instead of this project's (read by seatfmu.cli.seat.mapped); with
    ``plan``, instead of a verification plan's own [fmu] path and table. And --step-timeout, the
    watchdog of the FMU's calls in worker processes (seatfmu.cli.values.step_timeout)."""
    p.add_argument("--step-timeout", type=float, default=None, metavar="S",
                   help="seconds one FMU call in a worker process may take before the FMU is called hung and "
                        "its worker stopped (default: 60, which no correct seat FMU meets)")
    if plan:
        p.add_argument("--fmu", default=None, metavar="PATH",
                       help="FMU to verify instead of the plan's [fmu] path (default: that path, or this project's "
                            "FMU when the plan names none)")
        p.add_argument("--mapping", default=None, metavar="FILE.toml",
                       help="a mapping file (the keys of the plan's [fmu] table) used instead of the plan's [fmu] "
                            "table (default: the plan's)")
        return
    p.add_argument("--fmu", default=None, metavar="FILE.fmu",
                   help="run on this FMI 2.0 Co-Simulation seat FMU (or our FMI 3.0 one) instead of this project's "
                        "(default: ours; "
                        "its variables as --mapping maps them, else by our names)")
    p.add_argument("--mapping", default=None, metavar="FILE.toml",
                   help="which variable of the FMU plays which role, unit scales, parameters: the keys of a "
                        "verification plan's [fmu] table (default: our variable names)")


def controller(p: argparse.ArgumentParser) -> None:
    """--controller [FILE.fmu]: a controller FMU in the loop with the seat (read by seatfmu.cli.seat.controller),
    its parameters by --set controller.NAME=VALUE."""
    p.add_argument("--controller", nargs="?", const="", default=None, metavar="FILE.fmu",
                   help="run the seat in closed loop with a controller FMU (default FILE: the shipped "
                        "SeatController.fmu), connected by name, its parameters set by --set controller.NAME=VALUE "
                        "(e.g. controller.law=skyhook); the seat's damper_model must be 2 (mr) or 3 (active)")
