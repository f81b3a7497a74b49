"""``seatfmu fit``: parameters fitted to measured transmissibility points or a time record
(seatfmu.workflows.fit)."""

from __future__ import annotations

import math
import sys
from pathlib import Path

from ..errors import RunError, UsageError
from . import options, seat, values

NAME = "fit"
HELP = "fit parameters to measured transmissibility points or a time record"


def add_arguments(p) -> None:
    from ..workflows.fit import PHYSICAL_RANGES, RANGE_FACTOR

    p.add_argument("data", metavar="DATA",
                   help="sweep points (frequency_hz,amplitude_pp_m,quantity,transmissibility[,phase_deg][,point]) "
                        "or a time record (time_s,a_floor,a_seat[,travel_m]) as CSV, or a laboratory file: "
                        "UFF dataset 58 (.uff, .unv), MATLAB (.mat), NI TDMS (.tdms), HDF5 (.h5, .hdf5)")
    p.add_argument("--channels", metavar="ROLE=NAME,...|MAP.toml",
                   help="which channel of a laboratory file is which: roles floor, seat, suspension, travel, time, "
                        "frequency, amplitude_pp_m (a channel or a number); default: a channel named as its role")
    p.add_argument("--free", action="append", required=True, metavar="NAME[=lo:hi],...",
                   help="the parameters to fit, each with its bounds or the default physical range (repeatable); "
                        "default ranges: " + ", ".join(f"{k} {lo:g}:{hi:g}" for k, (lo, hi) in
                                                       PHYSICAL_RANGES.items()) +
                        f", any other Real parameter its value /{RANGE_FACTOR:g} to x{RANGE_FACTOR:g}; always "
                        "widened to hold half to twice the value, within the model's min and max")
    options.common(p)
    p.add_argument("--starts", type=int, default=8, help="Latin hypercube starts of the linearised stage")
    p.add_argument("--seed", type=int, default=0, help="seed of the Latin hypercube")
    options.workers(p, "worker processes for the FMU runs (default: all cores; 1: this process)", scheduler=True)
    options.resume(p, "fit", "FMU evaluations")
    p.add_argument("--suggest", type=int, default=0, metavar="N",
                   help="propose the N measurements that would most shrink the parameter uncertainty "
                        "(D-optimal), written to suggested.csv")
    p.add_argument("--suggest-frequencies", metavar="LO:HI",
                   help="the shaker table's frequency range for --suggest (Hz; default: the data's)")
    p.add_argument("--suggest-amplitudes", metavar="A,B,...",
                   help="the amplitudes for --suggest (m peak-to-peak; default: the data's)")
    options.fmu(p)


def suggest_settings(args, data, fitting):
    """--suggest's candidates: --suggest-frequencies LO:HI and --suggest-amplitudes
    A,B,... (default: the sweep points' range and amplitudes, else the recovery
    example's 0.8-5 Hz at 1.25, 2.5 and 3.75 cm)."""
    if args.suggest < 0:
        raise UsageError(f"--suggest {args.suggest}: must be 1 or more")
    default = fitting.SuggestSettings()
    points = isinstance(data, fitting.SweepPoints)
    freqs = (float(data.frequency_hz.min()), float(data.frequency_hz.max())) if points else default.frequencies_hz
    amps = tuple(data.amplitudes()) if points else default.amplitudes_pp_m
    if args.suggest_frequencies:
        lo, colon, hi = args.suggest_frequencies.partition(":")
        try:
            freqs = (float(lo), float(hi))
        except ValueError:
            colon = ""
        if not colon or not (0 < freqs[0] < freqs[1] and math.isfinite(freqs[1])):
            raise UsageError(f"--suggest-frequencies {args.suggest_frequencies!r}: expects LO:HI in Hz, 0 < LO < HI")
    if args.suggest_amplitudes:
        try:
            amps = tuple(float(v) for v in args.suggest_amplitudes.split(",") if v.strip())
        except ValueError:
            amps = ()
        if not amps or not all(0 < a < 1 for a in amps):
            raise UsageError(f"--suggest-amplitudes {args.suggest_amplitudes!r}: expects peak-to-peak floor "
                             "displacements in m, e.g. 0.0125,0.025")
    if freqs[0] == freqs[1]:
        freqs = (freqs[0] / 1.5, freqs[1] * 1.5)
    return fitting.SuggestSettings(frequencies_hz=freqs, amplitudes_pp_m=amps)


def run(args) -> int:
    from ..lab.measurements import MeasurementError, channel_map, load
    from ..workflows import fit as fitting

    try:
        data = load(args.data, channel_map(args.channels) if args.channels else None)
    except MeasurementError as exc:
        raise exc.at(flag="--channels" if exc.key == "channels" else None) from None
    free = values.free(args.free)
    if args.seed < 0:
        raise UsageError(f"--seed {args.seed}: must be a non-negative integer")
    if args.starts < 0:
        raise UsageError(f"--starts {args.starts}: must be 0 or more")
    scheduler = values.scheduler(args.scheduler)
    values.workers(args.workers)
    base, mapping, foreign = seat.run_params(args)
    settings = fitting.FitSettings(starts=args.starts, seed=args.seed)
    suggest = suggest_settings(args, data, fitting)
    if foreign and args.suggest:
        raise UsageError(f"--suggest: its candidates are judged on this project's model, not on "
                         f"{seat.fmu_title(mapping)}")
    try:
        bounds = fitting.check(data, base, free, settings, mapping)
    except UsageError as exc:  # a free parameter's (key: its name), or the data's
        raise exc.at(flag="--free" if exc.key in free else None) from None
    out = values.out(args, keep=(fitting.LOG,))
    kind = "sweep points" if isinstance(data, fitting.SweepPoints) else "a time record"
    print(f"fit: {', '.join(bounds)} to {kind} ({args.data}); {args.starts} Latin hypercube starts "
          f"(seed {args.seed})", file=sys.stderr)
    identity = {"data": {k: (v.tolist() if hasattr(v, "tolist") else v) for k, v in vars(data).items()
                         if k != "path"},
                "params": base, "free": bounds, "settings": settings.__dict__}
    cp = values.checkpoint(args, out, "fit", identity, mapping)
    try:
        result = fitting.fit(data, base, free, settings, workers=args.workers, scheduler=scheduler, checkpoint=cp,
                             progress=True, log_file=out / fitting.LOG, mapping=mapping)
    except fitting.FitError as exc:
        raise RunError(str(exc)) from None
    except (OSError, TimeoutError) as exc:  # e.g. no scheduler at that address
        if scheduler is None:
            raise
        raise UsageError(f"--scheduler {args.scheduler}: {exc}") from None
    suggestion = None
    if args.suggest:
        print(f"fit: choosing {args.suggest} measurements among {len(suggest.amplitudes_pp_m)} amplitudes x "
              f"{suggest.n_frequencies} frequencies x {len(suggest.quantities)} quantities", file=sys.stderr)
        try:
            suggestion = fitting.suggest(result, args.suggest, suggest, settings, workers=args.workers,
                                         scheduler=scheduler)
        except fitting.FitError as exc:
            raise RunError(str(exc.at(flag="--suggest"))) from None
    seat_title = seat.title(args, base, mapping, foreign)
    files = fitting.write_fit(result, data, out, title=f"seatfmu fit: {seat_title}, to {Path(args.data).name}",
                              suggestion=suggestion, fmu=mapping.path if foreign else None)
    cp.remove()
    report(args, result, seat_title, suggestion, files)
    return 0


def report(args, result, seat_title, suggestion, files) -> None:
    """The fit's summary on the terminal."""
    from ..workflows import fit as fitting

    print(f"Fit of {seat_title} to {args.data}: rms log residual {result.rms_log_residual:.4f}")
    print(fitting.parameter_table(result))
    for a, e in result.per_amplitude.items():
        print(f"  {a}: rms log residual {e['rms_log_residual']:.4f} over {e['points']} points")
    print(f"evaluations: {result.evaluations['linearized']} linearised, {result.evaluations['fmu']} FMU "
          f"({result.evaluations['fmu_runs']} runs, {result.evaluations['from_checkpoint']} from the checkpoint, "
          f"{result.evaluations['failed']} failed)")
    if suggestion is not None:
        print(f"suggested: {suggestion['points'].n} measurements (suggested.csv); predicted standard errors with "
              "them: " + "; ".join(f"{k} {a:.4g} -> {b:.4g}" for k, (a, b) in suggestion["stderr"].items()))
    for w in result.warnings:
        print(f"warning: {w}", file=sys.stderr)
    print("wrote " + ", ".join(str(p) for p in files.values()))
