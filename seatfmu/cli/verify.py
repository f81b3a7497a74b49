"""``seatfmu verify`` (and ``python -m seatfmu.workflows.verify``): a
verification plan run on a seat FMU (seatfmu.workflows.verify), exit 0 when
every limit holds, 1 when one fails, 2 when the plan or the FMU cannot be used."""

from __future__ import annotations

from pathlib import Path

from ..errors import EXIT_FAILED, UsageError
from . import options, values

NAME = "verify"
HELP = "run a verification plan on a seat FMU (exit 0 pass, 1 fail, 2 unusable)"


def add_arguments(p) -> None:
    from ..workflows.plan import shipped_plans

    p.add_argument("plan", metavar="PLAN.toml",
                   help="verification plan: a file, or a shipped plan's name (" + ", ".join(shipped_plans()) + ")")
    options.fmu(p, plan=True)
    options.out(p, "directory for results.json, junit.xml, report.html (default: verify-<plan name>)",
                required=False)
    options.workers(p, scheduler=True)
    p.add_argument("--baseline", default=None, metavar="DIR",
                   help="a previous --out (its results.json) to compare against: a drift fails (default: none)")
    options.resume(p, "run", None)


def run(args) -> int:
    from ..workflows import verify
    from ..workflows.plan import load_plan, resolve_plan

    plan = resolve_plan(args.plan)  # a file, or a shipped plan's name
    values.workers(args.workers)
    scheduler = values.scheduler(args.scheduler)
    values.step_timeout(args)
    if args.out is None:
        args.out = f"verify-{plan.stem}"
    out = values.out(args)  # before any computation: made, writable, locked, holding only a verify result
    if args.baseline is not None and not Path(args.baseline).is_dir():
        raise UsageError(f"--baseline {args.baseline}: no such directory")
    if args.fmu is not None and not Path(args.fmu).exists():
        raise UsageError(f"--fmu {args.fmu}: no such file")
    if args.mapping is not None:
        plan = verify.with_mapping(load_plan(plan), args.mapping)
    try:
        summary = verify.run_plan(plan, fmu=args.fmu, out=out, workers=args.workers, scheduler=scheduler,
                                  baseline=args.baseline, resume=args.resume, progress=False,
                                  step_timeout=args.step_timeout)
    except (OSError, TimeoutError) as exc:  # e.g. no scheduler at that address
        if scheduler is None:
            raise
        raise UsageError(f"--scheduler {args.scheduler}: {exc}") from None
    print(verify.verdict_table(summary))
    for note in summary["fmu"]["notes"]:
        print(f"note: {note}")
    print(f"results in {out}/ (results.json, junit.xml, report.html)")
    return 0 if summary["passed"] else EXIT_FAILED
