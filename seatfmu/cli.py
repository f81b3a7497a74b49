"""Command line: ``seatfmu sweep``, ``random``, ``study``, ``crosscheck``, ``ssp``, ``fmu``.

Every run writes its tables (CSV), ``summary.json`` and PNG plots to
``--out DIR`` and prints a summary table. A wrong argument ends with one
line on stderr and exit status 2.
"""

from __future__ import annotations

import argparse
import sys

from .fmu import presets

EXIT_USAGE = 2


class UsageError(Exception):
    """A bad argument: reported in one line, no traceback."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line instead of argparse's usage block
        command = self.prog.partition(" ")[2]
        raise UsageError(f"{command}: {message}" if command else message)


def _floats(text: str, what: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise UsageError(f"{what} must be comma-separated numbers, not {text!r}") from None
    if not values or min(values) <= 0:
        raise UsageError(f"{what} must be positive numbers, not {text!r}")
    return values


def parse_frequencies(text: str) -> list[float]:
    """``start:stop:step`` (inclusive) or a comma-separated list, in Hz."""
    from .lab.sweep import frequency_grid

    if ":" in text:
        try:
            start, stop, step = (float(v) for v in text.split(":"))
        except ValueError:
            raise UsageError(f"--frequencies must be start:stop:step or a list, not {text!r}") from None
        if not (0 < start <= stop and step > 0):
            raise UsageError(f"--frequencies {text!r}: need 0 < start <= stop and step > 0")
        return list(frequency_grid(start, stop, step))
    return _floats(text, "--frequencies")


def parse_overrides(pairs: list[str]) -> dict:
    """``NAME=VALUE`` pairs checked against the FMU's model description
    (read, not built or loaded)."""
    from .fmu.parameters import ParameterError, convert, variables

    known = variables()
    out = {}
    for pair in pairs:
        name, sep, text = pair.partition("=")
        name, text = name.strip(), text.strip()
        if not sep or not name or not text:
            raise UsageError(f"--set expects NAME=VALUE, not {pair!r}")
        if name not in known:
            raise UsageError(f"--set {name}: unknown parameter (known: {', '.join(sorted(known))})")
        if name == "driver":  # a driver model comes with its masses and body parameters
            raise UsageError("--set driver: use --driver, which also sets the body model's parameters")
        try:
            out[name] = convert(name, text)
        except ParameterError as exc:
            raise UsageError(f"--set {exc}") from None
    return out


def _params(args) -> dict:
    """The run's parameter set: the FMU's start values, the seat preset,
    the driver preset, each ``--parameters`` file, then ``--set``."""
    from .fmu.parameters import resolve
    from .fmu.ssv import SSVError

    def load(flag, preset, kind=None):
        try:
            return presets.load(preset, kind)
        except SSVError as exc:
            raise UsageError(str(exc)) from None
        except ValueError as exc:
            raise UsageError(f"{flag}: {exc}") from None

    params = load("--preset", args.preset, "seat")
    # a preset file that sets the driver (a saved parameters.ssv) keeps it unless --driver is given
    if args.driver is not None or "driver" not in params:
        params.update(load("--driver", args.driver or "rigid", "driver"))
    for path in args.parameters:
        params.update(load("--parameters", path))
    params.update(parse_overrides(args.set))
    return resolve(params)


def _title(args, params: dict) -> str:
    """E.g. "SIFRA seat, two_dof driver" ("parameters.ssv, two_dof driver" for a preset file)."""
    from pathlib import Path

    from .fmu.parameters import code_name

    seat = f"{args.preset.upper()} seat" if args.preset in presets.available() else Path(args.preset).name
    return f"{seat}, {code_name('driver', params['driver'])} driver"


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--preset", default="isri", metavar="NAME|FILE.ssv",
                   help=f"seat parameter set: {', '.join(presets.seats())}, or any SSP parameter file (.ssv), "
                        "e.g. a run's parameters.ssv to rerun it (default: isri)")
    p.add_argument("--driver", default=None, metavar="NAME|FILE.ssv",
                   help=f"driver model: {', '.join(presets.drivers())}, or an .ssv file (default: rigid, "
                        "or the driver the --preset file sets)")
    p.add_argument("--parameters", action="append", default=[], metavar="FILE.ssv",
                   help="SSP parameter file applied after --preset and --driver, before --set (repeatable)")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="override any FMU parameter (repeatable)")
    p.add_argument("--out", required=True, metavar="DIR",
                   help="directory for CSV, JSON, PNG results and the parameters.ssv used")


def cmd_sweep(args) -> int:
    from .lab.sweep import sweep, summary_table, write_sweep

    params = _params(args)
    amplitudes = _floats(args.amplitudes_pp, "--amplitudes-pp")
    frequencies = parse_frequencies(args.frequencies)
    if args.workers is not None and args.workers < 1:
        raise UsageError("--workers must be at least 1")
    result = sweep(params, amplitudes, frequencies, args.vehicle_frequency, workers=args.workers)
    title = _title(args, params)
    files = write_sweep(result, args.out, title=title)
    print(f"Sine sweep, {title} "
          f"({len(frequencies)} frequencies {frequencies[0]:g}-{frequencies[-1]:g} Hz)")
    print(summary_table(result))
    unsettled = [f for s in result.summary.values() for f in s["unsettled_frequencies_hz"]]
    if unsettled:
        print(f"warning: not steady within the time cap at {sorted(set(unsettled))} Hz", file=sys.stderr)
    print("wrote " + ", ".join(str(p) for p in files.values()))
    return 0


def cmd_random(args) -> int:
    from .lab.excitation import spectrum_names
    from .lab.random_test import random_test, summary_lines, write_random

    params = _params(args)
    spectrum = args.spectrum
    if args.floor_csv is None and spectrum is None:
        raise UsageError("give --spectrum NAME (or a PSD CSV path) or --floor-csv PATH")
    if spectrum is not None and spectrum.lower() not in [n.lower() for n in spectrum_names()] \
            and not spectrum.lower().endswith(".csv"):
        raise UsageError(f"--spectrum {spectrum!r}: not one of {', '.join(spectrum_names())} nor a .csv file")
    if args.duration <= 0:
        raise UsageError("--duration must be positive")
    try:
        result = random_test(params, spectrum=spectrum, duration=args.duration, seed=args.seed,
                             floor_csv=args.floor_csv, method=args.method, phi_max=args.phi_max, progress=True)
    except (OSError, ValueError) as exc:
        raise UsageError(str(exc)) from None
    title = _title(args, params)
    files = write_random(result, args.out, title=title)
    print(f"Random test, {title}, input {result.input_label}")
    print("\n".join(summary_lines(result)))
    for w in result.metrics["warnings"]:
        print(f"warning: {w}", file=sys.stderr)
    print("wrote " + ", ".join(str(p) for p in files.values()))
    return 0


def _vary(pairs: list[str], base: dict) -> dict:
    from .workflows.study import TIED, parse_values

    vary = {}
    for pair in pairs:
        name, sep, text = pair.partition("=")
        name = name.strip()
        if not sep or not name or not text.strip():
            raise UsageError(f"--vary expects NAME=v1,v2,... or NAME=x0.5,x1.5, not {pair!r}")
        if name not in base and name not in TIED:
            raise UsageError(f"--vary {name}: unknown parameter")
        if not isinstance(base.get(name, 0.0), float):
            raise UsageError(f"--vary {name}: only numeric (Real) parameters can be varied")
        try:
            vary[name] = parse_values(text, float(base[TIED[name][0]] if name in TIED else base[name]))
        except ValueError:
            raise UsageError(f"--vary {name}: {text!r} is not a list of numbers or xFACTORs") from None
    return vary


def cmd_study(args) -> int:
    from .lab.excitation import spectrum_names
    from .workflows.study import StudySettings, grid, one_at_a_time, run_study, write_study

    base = _params(args)
    if args.spectrum.lower() not in [n.lower() for n in spectrum_names()]:
        raise UsageError(f"--spectrum {args.spectrum!r}: not one of {', '.join(spectrum_names())}")
    if args.amplitude_pp <= 0:
        raise UsageError("--amplitude-pp must be positive")
    vary = _vary(args.vary, base)
    if args.grid and not vary:
        raise UsageError("--grid needs --vary")
    cases = grid(base, vary) if args.grid else one_at_a_time(base, vary or None)
    settings = StudySettings(method=args.method, amplitude_pp=args.amplitude_pp, spectrum=args.spectrum,
                             vehicle_frequency_hz=args.vehicle_frequency)
    try:
        rows = run_study(cases, settings, scheduler=args.scheduler, workers=args.workers)
    except OSError as exc:  # e.g. no scheduler at that address
        raise UsageError(f"--scheduler {args.scheduler}: {exc}") from None
    files = write_study(rows, args.out, settings, base=base)
    failed = [r for r in rows if r["error"]]
    print(f"Study ({args.method}), {len(rows)} cases around the {_title(args, base)}")
    from . import report

    print(report.format_table(rows, [("parameter", "parameter", ""), ("value", "value", ""),
                                     ("peak_seat", "seat peak", ".3f"), ("peak_seat_frequency_hz", "at (Hz)", ".2f"),
                                     ("seat_at_vehicle_frequency", "at veh. f", ".3f"),
                                     ("seat_value", "SEAT", ".3f"), ("max_abs_travel_m", "max |travel|", ".4f")]))
    for r in failed:
        print(f"failed: {r['parameter']} = {r['value']}: {r['error']}", file=sys.stderr)
    print("wrote " + ", ".join(str(p) for p in files.values()))
    return 1 if failed and len(failed) == len(rows) else 0


def cmd_crosscheck(args) -> int:
    from . import report
    from .analysis.crosscheck import crosscheck, summarise, write_crosscheck

    params = _params(args)
    rows = crosscheck(params, args.amplitude_pp, parse_frequencies(args.frequencies), workers=args.workers,
                      progress=True)
    summary = summarise(rows)
    files = write_crosscheck(rows, args.out, params, args.amplitude_pp)
    print(report.format_table(rows, [("frequency_hz", "f (Hz)", ".2f"), ("seat_linearized", "seat lin.", ".4f"),
                                     ("seat_fmu", "seat FMU", ".4f"), ("seat_difference_pct", "diff (%)", "+.2f"),
                                     ("suspension_linearized", "susp. lin.", ".4f"),
                                     ("suspension_fmu", "susp. FMU", ".4f"),
                                     ("suspension_difference_pct", "diff (%)", "+.2f"),
                                     ("locked_fmu", "locked", "")]))
    if summary["sliding_from_hz"] is None:
        print("no frequency where both methods slide free of lock-up and stops")
    else:
        print(f"away from lock-up and stops (from {summary['sliding_from_hz']} Hz): seat within "
              f"{summary['max_seat_difference_pct_sliding']:.2f} %, suspension within "
              f"{summary['max_suspension_difference_pct_sliding']:.2f} %")
    print("wrote " + ", ".join(str(p) for p in files.values()))
    return 0


def cmd_fmu(args) -> int:
    from .fmu import fmu_path

    print(fmu_path(rebuild=args.rebuild))
    return 0


def cmd_ssp(args) -> int:
    """An SSP 1.0 package: the FMU with the run's parameter set bound to it."""
    from pathlib import Path

    from .fmu import ssp
    from .fmu.parameters import code_name

    params = _params(args)
    name = Path(args.preset).stem if args.preset not in presets.available() else args.preset
    try:
        path = ssp.write(args.out, params, name=f"{name}_{code_name('driver', params['driver'])}",
                         description=_title(args, params), stop_time=args.stop_time, step_size=args.step_size)
    except (ssp.SSPError, OSError) as exc:
        raise UsageError(f"--out {args.out}: {exc}") from None
    print(path)
    return 0


def build_parser() -> argparse.ArgumentParser:
    from .lab.sweep import DEFAULT_AMPLITUDES_PP, DEFAULT_FREQUENCY_GRID, DEFAULT_VEHICLE_FREQUENCY_HZ
    from .workflows.study import DEFAULT_FACTORS, DEFAULT_VARY

    grid = ":".join(f"{v:g}" for v in DEFAULT_FREQUENCY_GRID)
    parser = _Parser(prog="seatfmu", description="Driver seat-suspension FMU: laboratory tests")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("sweep", help="laboratory sine sweep: transmissibility")
    _common(p)
    p.add_argument("--amplitudes-pp", default=",".join(f"{a:g}" for a in DEFAULT_AMPLITUDES_PP), metavar="A,B,...",
                   help="floor displacement peak-to-peak amplitudes (m)")
    p.add_argument("--frequencies", default=grid, metavar="START:STOP:STEP",
                   help="frequency grid (Hz), inclusive, or a comma-separated list")
    p.add_argument("--vehicle-frequency", type=float, default=DEFAULT_VEHICLE_FREQUENCY_HZ, metavar="HZ",
                   help="frequency at which to report the transmissibility (Hz)")
    p.add_argument("--workers", type=int, default=None, help="worker processes (default: all cores)")
    p.set_defaults(func=cmd_sweep)

    p = sub.add_parser("random", help="random cab-floor vibration: PSDs and ride metrics")
    _common(p)
    p.add_argument("--spectrum", default=None,
                   help="class1, class2, AG1..AG3, EM1..EM9, or a CSV of frequency_hz,psd")
    p.add_argument("--phi-max", type=float, default=None, help="peak PSD of the thesis classes ((m/s2)2/Hz)")
    p.add_argument("--duration", type=float, default=120.0, help="record length (s)")
    p.add_argument("--seed", type=int, default=0, help="seed of the synthesis")
    p.add_argument("--method", default="sines", choices=["sines", "gaussian"],
                   help="synthesis: sum of sines with random phases (thesis) or filtered Gaussian noise")
    p.add_argument("--floor-csv", default=None, metavar="PATH",
                   help="measured floor acceleration (columns time_s,a_floor) instead of a spectrum")
    p.set_defaults(func=cmd_random)

    p = sub.add_parser("study", help="parametric study (one at a time or grid) on Dask")
    _common(p)
    p.add_argument("--method", default="linearized", choices=["linearized", "fmu"])
    p.add_argument("--vary", action="append", default=[], metavar="NAME=v1,v2,...",
                   help="values, or factors of the preset value as x0.5,x1.5 (repeatable); default: "
                        f"{', '.join(DEFAULT_VARY)} by {', '.join(f'x{f:g}' for f in DEFAULT_FACTORS)}")
    p.add_argument("--grid", action="store_true", help="every combination of the --vary values")
    p.add_argument("--amplitude-pp", type=float, default=0.025, help="sine amplitude for harmonic metrics (m)")
    p.add_argument("--spectrum", default="class2", help="floor spectrum for the random metrics")
    p.add_argument("--vehicle-frequency", type=float, default=DEFAULT_VEHICLE_FREQUENCY_HZ, metavar="HZ")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="address of a running Dask scheduler (default: a local cluster)")
    p.add_argument("--workers", type=int, default=None, help="local cluster workers (default: all cores)")
    p.set_defaults(func=cmd_study)

    p = sub.add_parser("crosscheck", help="the same sweep linearised and by the FMU, difference per frequency")
    _common(p)
    p.add_argument("--amplitude-pp", type=float, default=0.025, help="peak-to-peak floor displacement (m)")
    p.add_argument("--frequencies", default=grid, metavar="START:STOP:STEP")
    p.add_argument("--workers", type=int, default=None)
    p.set_defaults(func=cmd_crosscheck)

    p = sub.add_parser("ssp", help="write an SSP 1.0 package: the FMU with the parameter set bound to it")
    p.add_argument("--preset", default="isri", metavar="NAME|FILE.ssv", help="seat parameter set, as for sweep")
    p.add_argument("--driver", default=None, metavar="NAME|FILE.ssv", help="driver model, as for sweep")
    p.add_argument("--parameters", action="append", default=[], metavar="FILE.ssv",
                   help="SSP parameter file applied after --preset and --driver (repeatable)")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE", help="override a parameter")
    p.add_argument("--out", required=True, metavar="FILE.ssp", help="the SSP package to write")
    p.add_argument("--stop-time", type=float, default=10.0, help="the default experiment's stop time (s)")
    p.add_argument("--step-size", type=float, default=1e-3,
                   help="the default experiment's fixed step size (s), for libcosim (OSP annotation)")
    p.set_defaults(func=cmd_ssp)

    p = sub.add_parser("fmu", help="print the path of SeatSuspension.fmu (building it if needed)")
    p.add_argument("--rebuild", action="store_true")
    p.set_defaults(func=cmd_fmu)
    return parser


def main(argv: list[str] | None = None) -> int:
    try:
        args = build_parser().parse_args(argv)
        return args.func(args)
    except UsageError as exc:
        print(f"seatfmu: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("seatfmu: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
