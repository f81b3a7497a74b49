"""``seatfmu optimize``: the design that minimises a ride metric under constraints
(seatfmu.workflows.optimize). An infeasible problem writes its result (the
least-violating design, ``feasible: false``) and ends with status 1."""

from __future__ import annotations

import sys

from ..errors import EXIT_FAILED, RunError, UsageError
from . import options, seat, values

NAME = "optimize"
HELP = ("seat design optimisation: lowest ride metric under travel and impact constraints (Optuna; FMU-verified)")


def add_arguments(p) -> None:
    from ..lab.excitation import spectrum_names
    from ..lab.sweep import DEFAULT_VEHICLE_FREQUENCY_HZ
    from ..workflows import optimize as opt

    options.common(p)
    p.add_argument("--free", action="append", required=True, metavar="NAME=lo:hi,...",
                   help="free parameters and their bounds (repeatable, or comma-separated)")
    p.add_argument("--spectrum", action="append", default=[], metavar="S",
                   help=f"floor spectrum of the random tests: {', '.join(spectrum_names())} (case ignored; "
                        "repeatable; default: class2)")
    p.add_argument("--plan", default=None, metavar="PLAN.toml",
                   help="evaluate every design on the loads of this verification plan (default: none, the "
                        "parameter set alone)")
    p.add_argument("--objective", default="seat_value", metavar="METRIC",
                   help=f"metric to minimise: {', '.join(opt.OBJECTIVES)}")
    p.add_argument("--constraint", action="append", default=[], metavar='"METRIC OP VALUE"',
                   help=f"e.g. \"stop_impacts <= 0\" (repeatable); metrics: {', '.join(opt.METRICS)}")
    p.add_argument("--combine", default="worst", choices=list(opt.COMBINE),
                   help="several spectra or loads: worst case or mean")
    p.add_argument("--trials", type=int, default=48, help="FMU trials")
    p.add_argument("--screen-trials", type=int, default=200,
                   help="linearised screen trials before the FMU trials (0: none)")
    p.add_argument("--seed", type=int, default=0, help="seed of the sampler and of the floor synthesis")
    p.add_argument("--duration", type=float, default=60.0, help="random record length (s)")
    p.add_argument("--pareto", nargs="?", const="max_abs_travel_m", default=None, metavar="METRIC",
                   help=f"Pareto front of the objective against METRIC ({', '.join(opt.METRICS)}), by NSGA-II "
                        "(default: off, one best design by TPE; METRIC default: max_abs_travel_m)")
    p.add_argument("--amplitude-pp", type=float, default=0.025,
                   help="sine amplitude of peak_seat and seat_at_vehicle_frequency (m peak-to-peak)")
    p.add_argument("--frequencies", default="0.5:6:0.1", metavar="START:STOP:STEP",
                   help="grid on which peak_seat is the largest (Hz)")
    p.add_argument("--vehicle-frequency", type=float, default=DEFAULT_VEHICLE_FREQUENCY_HZ, metavar="HZ",
                   help="frequency of seat_at_vehicle_frequency (Hz)")
    p.add_argument("--robust-seeds", type=int, default=3, help="other seeds the best design is re-run with")
    options.workers(p, "worker processes (default: all cores; 1: this process)", scheduler=True)
    options.max_runs(p, options.DEFAULT_MAX_RUNS, "FMU trials")
    options.resume(p, "optimisation", "trials")
    options.fmu(p)
    options.controller(p)


def problem(args):
    """(the checked Problem, whether it runs on another FMU, --out) from the arguments."""
    from ..workflows import optimize as opt

    spectra = args.spectrum or ["class2"]
    for s in spectra:
        values.spectrum_name(s)
    if args.objective not in opt.OBJECTIVES:
        raise UsageError(f"--objective {args.objective!r}: not one of {', '.join(opt.OBJECTIVES)}")
    if args.pareto is not None and args.pareto not in opt.METRICS:
        raise UsageError(f"--pareto {args.pareto!r}: unknown metric (known: {', '.join(opt.METRICS)})")
    if args.pareto == args.objective:
        raise UsageError(f"--pareto {args.pareto}: is the objective itself; give a second metric")
    duration = values.duration(args.duration, hi=options.DEFAULT_MAX_DURATION_S)
    amplitude = values.number(args.amplitude_pp, "--amplitude-pp", 0.0, values.MAX_AMPLITUDE_PP_M)
    vehicle = values.frequency(args.vehicle_frequency, "--vehicle-frequency")
    frequencies = values.frequencies(args.frequencies, args.max_runs)
    for flag, n, lo in (("--trials", args.trials, 1), ("--screen-trials", args.screen_trials, 0),
                        ("--robust-seeds", args.robust_seeds, 0), ("--seed", args.seed, 0)):
        if n < lo:
            raise UsageError(f"{flag} {n}: must be at least {lo}")
    values.count(args.trials, args.max_runs, f"optimize: {args.trials} FMU trials")
    values.scheduler(args.scheduler)
    values.workers(args.workers)
    base, mapping, foreign = seat.run_params(args)
    controller = seat.controller(args, base)
    try:
        free = opt.parse_free(args.free, base, mapping.path if foreign else None, controller)
    except UsageError as exc:
        if controller is None and str(exc.key).startswith("controller."):  # the library's: no controller given
            raise UsageError(f"--free {exc.key}: a controller parameter needs --controller") from None
        raise exc.at(flag="--free") from None
    try:
        constraints = [opt.parse_constraint(c) for c in args.constraint]
    except opt.ProblemError as exc:
        raise exc.at(flag="--constraint") from None
    loads = [("base", ())]
    if args.plan is not None:
        from ..workflows.plan import PlanError, load_plan

        try:
            loads = opt.plan_loads(load_plan(args.plan), mapping if foreign else None)
        except PlanError as exc:
            if exc.key != "fmu":
                raise
            raise UsageError(f"{exc}: --fmu and --mapping") from None
    out = values.out(args)
    corners = [{**base, **{f.name: getattr(f, side) for f in free if not f.name.startswith("controller.")}}
               for side in ("lo", "hi")]
    if not foreign:
        seat.fmu_check([base] + [{**base, **dict(o)} for _, o in loads] + corners,
                       ["parameters"] + [f"--plan load {n!r}" for n, _ in loads] +
                       ["--free: every lower bound", "--free: every upper bound"])
    base = opt.controller_baseline(base, free, controller)
    found = opt.Problem(base=base, free=tuple(free), objective=args.objective, constraints=tuple(constraints),
                        spectra=tuple(spectra), loads=tuple(loads), combine=args.combine, duration_s=duration,
                        seed=args.seed, amplitude_pp=amplitude, frequencies_hz=tuple(frequencies),
                        vehicle_frequency_hz=vehicle, pareto=args.pareto, mapping=mapping, controller=controller)
    try:
        opt.check_outputs(found)
    except opt.ProblemError as exc:
        raise exc.at(flag="--constraint") from None
    return found, foreign, out


def run(args) -> int:
    from ..workflows import optimize as opt

    prob, foreign, out = problem(args)
    mapping = prob.mapping
    print(f"optimize: {0 if foreign or prob.controller else args.screen_trials} linearised screen trials, then {args.trials} FMU "
          f"trials ({len(prob.loads)} loads x {len(prob.spectra)} spectra, {prob.duration_s:g} s records) and the "
          "robustness check", file=sys.stderr)
    cp = values.checkpoint(args, out, "optimize",
                           opt.run_identity(prob, args.trials, args.screen_trials, args.robust_seeds))
    try:
        res = opt.optimize(prob, trials=args.trials, screen_trials=args.screen_trials, workers=args.workers,
                           scheduler=values.scheduler(args.scheduler), checkpoint=cp, robust_seeds=args.robust_seeds,
                           progress=True)
    except (OSError, TimeoutError) as exc:  # e.g. no scheduler at that address
        raise UsageError(f"--scheduler {args.scheduler}: {exc}") from None
    except RuntimeError as exc:
        raise RunError(str(exc)) from None
    files = opt.write_optimize(res, out)
    cp.remove()
    return report(args, res, opt.summary(res), files, seat.title(args, prob.base, mapping, foreign, prob.controller))


def report(args, res, s: dict, files: dict, title: str) -> int:
    """The result on the terminal; EXIT_FAILED when no design met every constraint."""
    print(f"Optimisation of {args.objective}, {title}: {s['status']}")
    print(f"  best (trial {s['best']['trial']}): " +
          ", ".join(f"{k} = {v:.6g}" for k, v in s["best"]["parameters"].items()))
    print(f"  {args.objective}: {s['best']['objective']:.4f} (baseline {s['baseline']['objective']:.4f}, "
          f"{s['gain_pct']:+.1f} % gained)")
    for c in s["best"]["constraints"]:
        print(f"  {c['constraint']}: {c['value']:.5g} (margin {c['margin']:+.3g}){'' if c['met'] else '  VIOLATED'}")
    rob = s["robustness"]
    if rob.get("objective_spread"):
        sp = rob["objective_spread"]
        print(f"  robustness: {args.objective} {sp['min']:.4f}-{sp['max']:.4f} over seeds {rob['seeds']}"
              f"{'' if rob['constraints_hold_everywhere'] else '; a constraint fails in a robustness case'}")
    for w in res.warnings + ([rob["flag"]] if rob.get("flag") else []):
        print(f"warning: {w}", file=sys.stderr)
    print("wrote " + ", ".join(str(p) for p in files.values()))
    if not res.feasible:
        print(f"seatfmu: error: infeasible: no design met every constraint in {args.trials} FMU trials; the "
              f"least-violating one (trial {s['best']['trial']}, relative violation {s['best']['violation']:.3g}) "
              f"is in {files['optimum']} and {files['best']}", file=sys.stderr)
        return EXIT_FAILED
    return 0
