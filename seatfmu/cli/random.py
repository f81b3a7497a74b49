"""``seatfmu random``: the random cab-floor vibration test (seatfmu.lab.random_test)."""

from __future__ import annotations

import sys

from ..errors import RunError, UsageError
from . import options, seat, values

NAME = "random"
HELP = "random cab-floor vibration: PSDs and ride metrics"


def add_arguments(p) -> None:
    from ..lab.excitation import THESIS_CLASSES, spectrum_names

    options.common(p)
    p.add_argument("--spectrum", default="class2", metavar="NAME|PSD.csv",
                   help=f"target floor PSD: {', '.join(spectrum_names())} (case ignored), or a CSV of "
                        "frequency_hz,psd (default: class2; not used with --floor-csv)")
    p.add_argument("--phi-max", type=float, default=None, metavar="V",
                   help="peak PSD of the thesis classes ((m/s2)2/Hz; default: the class's own, " +
                        ", ".join(f"{k} {v['phi_max']:g}" for k, v in THESIS_CLASSES.items()) + ")")
    p.add_argument("--duration", type=float, default=120.0, help="record length (s)")
    p.add_argument("--seed", type=int, default=0, help="seed of the synthesis")
    p.add_argument("--method", default="sines", choices=["sines", "gaussian"],
                   help="synthesis: sum of sines with random phases (thesis) or filtered Gaussian noise")
    p.add_argument("--floor-csv", default=None, metavar="PATH",
                   help="measured floor acceleration (columns time_s,a_floor) instead of a spectrum "
                        "(default: none, the record is synthesised from --spectrum)")
    p.add_argument("--max-duration", type=float, default=options.DEFAULT_MAX_DURATION_S, metavar="S",
                   help=f"refuse a longer record (default: {options.DEFAULT_MAX_DURATION_S:g} s; 8 bytes a sample)")
    options.fmu(p)
    options.controller(p)


def run(args) -> int:
    from ..lab.random_test import floor_record, random_test, summary_lines, write_random

    spectrum = args.spectrum if args.floor_csv is None else None  # a measured record has no target spectrum
    if spectrum is not None:
        values.spectrum_name(spectrum, files=True)
    max_duration = values.number(args.max_duration, "--max-duration")
    length = values.number(args.duration, "--duration", 0.0)
    if args.floor_csv is None:
        values.duration(args.duration)
        if length > max_duration:
            gb = length * 1000.0 * 8 / 1e9
            raise UsageError(f"--duration {args.duration:g} s: more than --max-duration {max_duration:g} s "
                             f"(a record of {length * 1000.0:.3g} samples, {gb:.3g} GB); "
                             f"give --max-duration {args.duration:g} to run it anyway")
    if args.phi_max is not None:
        values.number(args.phi_max, "--phi-max")
    if args.seed < 0:
        raise UsageError(f"--seed {args.seed}: must be a non-negative integer")
    out = values.out(args)
    params, mapping, foreign = seat.run_params(args)
    controller = seat.controller(args, params)
    try:  # the input record first: a bad file or spectrum is found before the FMU runs
        record = floor_record(spectrum, length, 1000.0, args.seed, args.floor_csv, args.method, args.phi_max)
    except (OSError, ValueError) as exc:
        raise UsageError(str(exc)) from None
    if args.floor_csv is not None and record.n / record.fs > max_duration:
        raise UsageError(f"--floor-csv {args.floor_csv}: {record.n / record.fs:g} s is more than --max-duration "
                         f"{max_duration:g} s; give --max-duration to run it anyway")
    print(f"random: {record.n - 1} FMU steps ({(record.n - 1) / record.fs:g} s at {record.fs:g} Hz)",
          file=sys.stderr)
    del record
    try:
        result = random_test(params, spectrum=spectrum, duration=length, seed=args.seed,
                             floor_csv=args.floor_csv, method=args.method, phi_max=args.phi_max, progress=True,
                             mapping=mapping, controller=controller)
    except (OSError, ValueError) as exc:
        raise RunError(str(exc)) from None
    title = seat.title(args, params, mapping, foreign, controller)
    files = write_random(result, out, title=title)
    print(f"Random test, {title}, input {result.input_label}")
    print("\n".join(summary_lines(result)))
    for note in result.notes:
        print(f"note: {note}", file=sys.stderr)
    for w in result.metrics["warnings"]:
        print(f"warning: {w}", file=sys.stderr)
    print("wrote " + ", ".join(str(p) for p in files.values()))
    return 0
