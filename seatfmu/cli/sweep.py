"""``seatfmu sweep``: the laboratory sine sweep (seatfmu.lab.sweep)."""

from __future__ import annotations

import sys

from ..errors import UsageError
from . import options, seat, values

NAME = "sweep"
HELP = "laboratory sine sweep: transmissibility"


def add_arguments(p) -> None:
    from ..lab.sweep import DEFAULT_AMPLITUDES_PP, DEFAULT_FREQUENCY_GRID, DEFAULT_VEHICLE_FREQUENCY_HZ

    options.common(p)
    p.add_argument("--amplitudes-pp", default=",".join(f"{a:g}" for a in DEFAULT_AMPLITUDES_PP), metavar="A,B,...",
                   help="floor displacement peak-to-peak amplitudes (m)")
    p.add_argument("--frequencies", default=":".join(f"{v:g}" for v in DEFAULT_FREQUENCY_GRID),
                   metavar="START:STOP:STEP", help="frequency grid (Hz), inclusive, or a comma-separated list")
    p.add_argument("--vehicle-frequency", type=float, default=DEFAULT_VEHICLE_FREQUENCY_HZ, metavar="HZ",
                   help="frequency at which to report the transmissibility (Hz)")
    options.workers(p, scheduler=True)
    options.max_runs(p, options.DEFAULT_MAX_RUNS, "runs (one per amplitude and frequency)")
    options.resume(p, "sweep", "runs")
    options.fmu(p)
    options.controller(p)


def run(args) -> int:
    from ..fmu.mapping import file_sha256
    from ..lab.sweep import SweepSettings, planned_work, summary_table, sweep, write_sweep

    amplitudes = values.amplitudes(args.amplitudes_pp, "--amplitudes-pp")
    frequencies = values.frequencies(args.frequencies, args.max_runs)
    vehicle = values.frequency(args.vehicle_frequency, "--vehicle-frequency")
    values.workers(args.workers)
    scheduler = values.scheduler(args.scheduler)
    work = planned_work(amplitudes, frequencies, vehicle)
    values.count(work["runs"], args.max_runs, f"sweep: {work['runs']} runs ({len(amplitudes)} amplitudes x "
                                              f"{len(frequencies)} frequencies)")
    out = values.out(args)
    params, mapping, foreign = seat.run_params(args)
    controller = seat.controller(args, params)
    print(f"sweep: {work['runs']} runs ({len(amplitudes)} amplitudes x {len(frequencies)} frequencies"
          f"{', + the vehicle frequency' if work['extra'] else ''}) and at most {work['refinement']} break-away "
          f"refinement runs, each at most {work['max_steps_per_run']} FMU steps", file=sys.stderr)
    identity = {"params": params, "amplitudes": amplitudes, "frequencies": frequencies,
                "vehicle_frequency": vehicle, "settings": SweepSettings().__dict__,
                **({"controller": {**controller.describe(), "sha256": file_sha256(controller.path)}}
                   if controller is not None else {})}
    cp = values.checkpoint(args, out, "sweep", identity, mapping)
    try:
        result = sweep(params, amplitudes, frequencies, vehicle, workers=args.workers, checkpoint=cp,
                       mapping=mapping, controller=controller, scheduler=scheduler)
    except (OSError, TimeoutError) as exc:  # e.g. no scheduler at that address
        if scheduler is None:
            raise
        raise UsageError(f"--scheduler {args.scheduler}: {exc}") from None
    title = seat.title(args, params, mapping, foreign, controller)
    files = write_sweep(result, out, title=title)
    cp.remove()
    print(f"Sine sweep, {title} "
          f"({len(frequencies)} frequencies {frequencies[0]:g}-{frequencies[-1]:g} Hz)")
    print(summary_table(result))
    for note in result.notes:
        print(f"note: {note}", file=sys.stderr)
    unsettled = [f for s in result.summary.values() for f in s["unsettled_frequencies_hz"]]
    if unsettled:
        print(f"warning: not steady within the time cap at {sorted(set(unsettled))} Hz", file=sys.stderr)
    print("wrote " + ", ".join(str(p) for p in files.values()))
    return 0
