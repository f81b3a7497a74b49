"""``seatfmu body``: the seated body alone on a rigid seat, apparent mass, STHT
and the ISO 5982 target (seatfmu.analysis.body)."""

from __future__ import annotations

import sys
from pathlib import Path

from ..fmu import presets
from . import options, seat, values

NAME = "body"
HELP = ("the seated body alone on a rigid seat: apparent mass, STHT, ISO 5982 target (this project's model: it "
        "needs its body-tree parameters)")
DESCRIPTION = ("The seated body alone on a rigid seat: apparent mass, STHT, the ISO 5982 target. On this project's "
               "model only (its body models and their linearisation): no --fmu.")


def add_arguments(p) -> None:
    from ..analysis.body import CHECK_FREQUENCIES_HZ

    options.parameter_set(p, body=True)
    p.add_argument("--frequencies", default="0.5:20:0.1", metavar="START:STOP:STEP",
                   help="frequency grid of the linear model (Hz), inclusive, or a list (default: 0.5:20:0.1)")
    p.add_argument("--check-frequencies", default=",".join(f"{f:g}" for f in CHECK_FREQUENCIES_HZ), metavar="F,F,...",
                   help="frequencies of the FMU sine runs that check the linear model")
    p.add_argument("--no-fmu-check", action="store_true", help="linear model only, no FMU runs")
    p.add_argument("--head", type=int, default=None, metavar="N",
                   help="body mass taken as the head for the STHT (default: the last of a body tree; 0: none)")
    options.out(p, "directory for body.csv, body.json, body.png")


def run(args) -> int:
    from ..analysis import body
    from ..fmu.parameters import code_name

    params = seat.params(args)
    frequencies = values.frequencies(args.frequencies)
    check = None if args.no_fmu_check else values.floats(args.check_frequencies, "--check-frequencies")
    out = values.out(args)
    try:
        lin, comparison, fmu_check = body.analyse(params, frequencies, args.head, check)
    except body.BodyError as exc:
        raise exc.at(flag="--head" if exc.key == "head" else None) from None
    name = args.driver if args.driver in presets.available() else Path(args.driver).name
    title = f"{name} body ({code_name('driver', params['driver'])}) on a rigid seat"
    files = body.write_body(out, lin, comparison, fmu_check, body.rigid_seat(params), title)
    data = body.summary(lin, comparison)
    print(title)
    print("\n".join(body.summary_lines(data)))
    check_data = data.get("fmu_check") or {}
    worst = max((v for v in (check_data.get("max_apparent_mass_difference_pct"),
                             check_data.get("max_stht_difference_pct")) if v is not None), default=0.0)
    if worst > 1.0:
        print(f"warning: the FMU differs from the linear model by up to {worst:.3g} % (see body_fmu_check.csv)",
              file=sys.stderr)
    print("wrote " + ", ".join(str(p) for p in files.values()))
    return 0
