"""``seatfmu crosscheck``: the same sweep linearised and by the FMU (seatfmu.analysis.crosscheck)."""

from __future__ import annotations

import sys

from . import options, seat, values

NAME = "crosscheck"
HELP = "the same sweep linearised and by the FMU, difference per frequency"
DESCRIPTION = ("The same sweep by this project's equivalent linearisation and by its FMU, difference per frequency. "
               "On this project's FMU only (it needs our model's linearisation): no --fmu.")


def add_arguments(p) -> None:
    from ..lab.sweep import DEFAULT_FREQUENCY_GRID

    options.common(p)
    p.add_argument("--amplitude-pp", type=float, default=0.025, help="peak-to-peak floor displacement (m)")
    p.add_argument("--frequencies", default=":".join(f"{v:g}" for v in DEFAULT_FREQUENCY_GRID),
                   metavar="START:STOP:STEP", help="frequency grid (Hz), inclusive, or a comma-separated list")
    options.workers(p)
    options.max_runs(p, options.DEFAULT_MAX_RUNS, "FMU runs (one per frequency)")


def run(args) -> int:
    from .. import report, results
    from ..analysis.crosscheck import crosscheck, summarise, write_crosscheck
    from ..lab.sweep import planned_work

    amplitude = values.number(args.amplitude_pp, "--amplitude-pp", 0.0, values.MAX_AMPLITUDE_PP_M)
    frequencies = values.frequencies(args.frequencies, args.max_runs)
    values.workers(args.workers)
    work = planned_work([amplitude], frequencies, frequencies[0])
    values.count(work["runs"], args.max_runs, f"crosscheck: {work['runs']} runs")
    out = values.out(args)
    params = seat.params(args)
    seat.fmu_check([params])
    print(f"crosscheck: {work['runs']} FMU runs and their linearisation", file=sys.stderr)
    rows = crosscheck(params, amplitude, frequencies, workers=args.workers, progress=True)
    summary = summarise(rows)
    # written whole or not at all, as every command's result (seatfmu.results)
    files = results.write(out, "crosscheck", lambda d: write_crosscheck(rows, d, params, amplitude),
                          known=("crosscheck.csv", "summary.json", "parameters.ssv"))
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
