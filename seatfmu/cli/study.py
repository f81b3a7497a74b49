"""``seatfmu study``: a parametric study, one at a time or a grid (seatfmu.workflows.study)."""

from __future__ import annotations

import math
import sys

from ..errors import UsageError
from . import options, seat, values

NAME = "study"
HELP = "parametric study (one at a time or grid) on Dask"


def add_arguments(p) -> None:
    from ..lab.excitation import spectrum_names
    from ..lab.sweep import DEFAULT_VEHICLE_FREQUENCY_HZ
    from ..workflows.study import DEFAULT_FACTORS, DEFAULT_VARY

    options.common(p)
    p.add_argument("--method", default="linearized", choices=["linearized", "fmu"],
                   help="metrics by equivalent linearisation (fast) or by FMU simulation")
    p.add_argument("--vary", action="append", default=[], metavar="NAME=v1,v2,...",
                   help="values, or factors of the preset value as x0.5,x1.5 (repeatable); default: "
                        f"{', '.join(DEFAULT_VARY)} by {', '.join(f'x{f:g}' for f in DEFAULT_FACTORS)}")
    p.add_argument("--grid", action="store_true", help="every combination of the --vary values")
    p.add_argument("--amplitude-pp", type=float, default=0.025, help="sine amplitude for harmonic metrics (m)")
    p.add_argument("--spectrum", default="class2", metavar="NAME",
                   help=f"floor spectrum for the random metrics: {', '.join(spectrum_names())} (case ignored)")
    p.add_argument("--vehicle-frequency", type=float, default=DEFAULT_VEHICLE_FREQUENCY_HZ, metavar="HZ",
                   help="frequency at which to report the transmissibility (Hz)")
    options.workers(p, "local cluster workers (default: all cores)", scheduler=True)
    options.max_runs(p, options.DEFAULT_MAX_CASES, "cases")
    options.resume(p, "study", "cases")
    options.fmu(p)


def parse_vary(pairs: list[str], base: dict) -> dict:
    """``--vary NAME=v1,v2,...|xF1,xF2,...`` (repeatable): {name: [(value, factor or None), ...]}."""
    from ..fmu.parameters import unknown_hint
    from ..workflows.study import TIED, parse_values

    vary = {}
    for pair in pairs:
        name, sep, text = pair.partition("=")
        name = name.strip()
        if not sep or not name or not text.strip():
            raise UsageError(f"--vary expects NAME=v1,v2,... or NAME=x0.5,x1.5, not {pair!r}")
        if name not in base and name not in TIED:
            raise UsageError(f"--vary {name}: unknown parameter; {unknown_hint(name, [*base, *TIED])}")
        if name in vary:
            raise UsageError(f"--vary {name}: given twice")
        if not isinstance(base.get(name, 0.0), float):
            raise UsageError(f"--vary {name}: only numeric (Real) parameters can be varied")
        base_value = float(base[TIED[name][0]] if name in TIED else base[name])
        try:
            found = parse_values(text, base_value)
        except (ValueError, IndexError):
            raise UsageError(f"--vary {name}: {text!r} is not a list of numbers or xFACTORs") from None
        for value, factor in found:
            if not math.isfinite(value) or (factor is not None and not math.isfinite(factor)):
                raise UsageError(f"--vary {name}: {text!r} holds a value that is not a finite number")
        odd = [v for v, factor in found if factor is None and base_value > 0 and 0 < v / base_value < 0.01]
        if odd:  # likely meant as factors: "K1A=0.75,1.25" is 0.75 N/m, "x0.75,x1.25" is 3675 N/m
            print(f"note: --vary {name}: {odd[0]:g} is an absolute value, {odd[0] / base_value:.3g} times the "
                  f"base {base_value:g}; write x{odd[0]:g} for a factor", file=sys.stderr)
        vary[name] = found
    return vary


def run(args) -> int:
    from dataclasses import asdict

    from .. import report
    from ..workflows.study import StudySettings, grid, one_at_a_time, plot_problems, run_study, write_study

    values.spectrum_name(args.spectrum)
    amplitude = values.number(args.amplitude_pp, "--amplitude-pp", 0.0, values.MAX_AMPLITUDE_PP_M)
    vehicle = values.frequency(args.vehicle_frequency, "--vehicle-frequency")
    scheduler = values.scheduler(args.scheduler)
    values.workers(args.workers)
    base, mapping, foreign = seat.run_params(args)
    vary = parse_vary(args.vary, base)
    if args.grid and not vary:
        raise UsageError("--grid needs --vary")
    if foreign and not vary:
        raise UsageError(f"--vary: the default variations are this project's parameters; name "
                         f"{seat.fmu_title(mapping)}'s")
    method = args.method
    if foreign and method == "linearized":  # our linearisation is our model's: the cases run on the FMU
        print(f"note: --method linearized: the equivalent linearisation is this project's model, not "
              f"{seat.fmu_title(mapping)}'s; every case runs on the FMU (method fmu)", file=sys.stderr)
        method = "fmu"
    n_cases = math.prod(len(v) for v in vary.values()) if args.grid else \
        1 + (sum(len(v) for v in vary.values()) if vary else 0)
    values.count(n_cases, args.max_runs, f"study: {n_cases} cases")
    out = values.out(args)
    cases = grid(base, vary) if args.grid else one_at_a_time(base, vary or None)
    if not foreign:  # one validation for every method: the FMU judges each case, as the FMU method would
        seat.fmu_check([base] + [c.params for c in cases],
                       ["parameters"] + [f"--vary: case {c.parameter} = {c.value}" for c in cases])
    settings = StudySettings(method=method, amplitude_pp=amplitude, spectrum=args.spectrum,
                             vehicle_frequency_hz=vehicle)
    print(f"study: {len(cases)} cases ({method})", file=sys.stderr)
    identity = {"cases": [[c.parameter, c.value, c.factor, c.params] for c in cases], "settings": asdict(settings)}
    cp = values.checkpoint(args, out, "study", identity, mapping)
    try:
        rows = run_study(cases, settings, scheduler=scheduler, workers=args.workers, checkpoint=cp, mapping=mapping)
    except (OSError, TimeoutError) as exc:  # e.g. no scheduler at that address
        raise UsageError(f"--scheduler {args.scheduler}: {exc}") from None
    files = write_study(rows, out, settings, base=base, fmu=mapping.path if foreign else None)
    cp.remove()
    failed = [r for r in rows if r["error"]]
    print(f"Study ({method}), {len(rows)} cases around the {seat.title(args, base, mapping, foreign)}")
    print(report.format_table(rows, [("parameter", "parameter", ""), ("value", "value", ""),
                                     ("peak_seat", "seat peak", ".3f"), ("peak_seat_frequency_hz", "at (Hz)", ".2f"),
                                     ("seat_at_vehicle_frequency", "at veh. f", ".3f"),
                                     ("seat_value", "SEAT", ".3f"), ("max_abs_travel_m", "max |travel|", ".4f")]))
    for r in failed:
        print(f"failed: {r['parameter']} = {r['value']}: {r['error']}", file=sys.stderr)
    for note in plot_problems(rows):  # also written in the plot
        print(f"note: {note}", file=sys.stderr)
    print("wrote " + ", ".join(str(p) for p in files.values()))
    return 1 if failed and len(failed) == len(rows) else 0
