"""Does `seatfmu fit --suggest` choose better measurements than the
three-amplitude grid of the recovery study?

The recovery example (examples/fit_recovery_coverage.py: the ISRI seat
with five parameters perturbed, 2.5 % multiplicative noise) measures 48
points, seat and suspension at 8 frequencies and 3 amplitudes; the bleed
damping C1A comes out within 10 % in 11 of 20 replicates. Here a small pilot
(seat and suspension at PILOT_HZ, 2.5 cm p-p: 12 points, noise seed
PILOT_SEED) is fitted, and `suggest` adds the 36 measurements that most
shrink the uncertainty at the pilot's fit (candidates: 0.8-5 Hz, 25 log-
spaced frequencies, the same 3 amplitudes, both quantities): 48 points as
well. Reported: the predicted standard errors of both designs (at the
pilot's fit, with the recovery design's misfit), then REPLICATES noise
replicates of each design's data fitted from the preset: how often each
parameter is within 10 % and how often its 95 % intervals (linear and
profile) hold the truth.

    python examples/fit_suggest_design.py [OUT_DIR] [REPLICATES] [WORKERS] [PROFILE]

PROFILE 0 leaves out the profile intervals of the replicates' fits (about
half their time; the linear intervals' coverage is still reported).
"""

import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from fit_recovery_coverage import AMPLITUDES_PP_M, FACTORS, NOISE, sweep_points  # noqa: E402

from seatfmu import presets, report  # noqa: E402
from seatfmu.lab.measurements import SweepPoints  # noqa: E402
from seatfmu.workflows.fit import (FitSettings, SuggestSettings, fit, model_points, points_jacobian,  # noqa: E402
                                   predicted_stderr, suggest)

PILOT_HZ = (0.9, 1.3, 1.8, 2.6, 3.6, 5.0)
PILOT_AMPLITUDE = 0.025
PILOT_SEED = 1000
N_SUGGEST = 36


def points(freqs, amps, quantities, values=None) -> SweepPoints:
    n = len(freqs)
    return SweepPoints("synthetic", np.asarray(freqs, float), np.asarray(amps, float), tuple(quantities),
                       np.ones(n) if values is None else np.asarray(values, float), np.full(n, np.nan), ("at",) * n)


def main(out_dir="results/fit_suggest_design", replicates=20, workers=2, profile=1):
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    replicates, workers, profile = int(replicates), int(workers), bool(int(profile))
    started = time.perf_counter()
    base = presets.parameters("isri", "rigid")
    truth = {**base, **{k: base[k] * f for k, f in FACTORS.items()}}
    free = {name: None for name in FACTORS}
    # the pilot and its fit
    rows = [(f, PILOT_AMPLITUDE, q) for q in ("seat", "suspension") for f in PILOT_HZ]
    pilot = points(*zip(*rows))
    exact = model_points(truth, pilot)
    noisy = exact * np.exp(NOISE * np.random.default_rng(PILOT_SEED).standard_normal(exact.size))
    pilot_fit = fit(points(*zip(*rows), values=noisy), base, free, FitSettings(curve_points=0), workers=workers)
    s = suggest(pilot_fit, N_SUGGEST, SuggestSettings(amplitudes_pp_m=AMPLITUDES_PP_M), workers=workers)
    sp = s["points"]
    design = points(list(pilot.frequency_hz) + list(sp.frequency_hz), list(pilot.amplitude_pp_m) + list(sp.amplitude_pp_m),
                    list(pilot.quantity) + list(sp.quantity))
    grid = sweep_points()
    # predicted standard errors of both designs at the pilot's fit, one noise level (the recovery data's)
    values = np.array([pilot_fit.parameters[k]["value"] for k in FACTORS])
    J_design, _ = points_jacobian(pilot_fit, design, workers=workers)
    J_grid, _ = points_jacobian(pilot_fit, grid, workers=workers)
    se_design = predicted_stderr(J_design, NOISE ** 2, values)
    se_grid = predicted_stderr(J_grid, NOISE ** 2, values)
    summary = {"pilot": {"points": pilot.n, "fit": {k: pilot_fit.parameters[k]["value"] for k in FACTORS}},
               "suggested": [[float(f), float(a), q] for f, a, q in zip(sp.frequency_hz, sp.amplitude_pp_m, sp.quantity)],
               "predicted_stderr_pct": {k: {"suggested": 100 * a / v, "grid": 100 * b / v}
                                        for k, a, b, v in zip(FACTORS, se_design, se_grid, values)}}
    print("predicted stderr (%), suggested design vs three-amplitude grid: " + ", ".join(
        f"{k} {e['suggested']:.1f} vs {e['grid']:.1f}" for k, e in summary["predicted_stderr_pct"].items()))
    report.write_json(out / "design.json", summary)
    design_exact = model_points(truth, design)
    results = []
    for seed in range(replicates):
        noise = NOISE * np.random.default_rng(seed).standard_normal(design_exact.size)
        t0 = time.perf_counter()
        r = fit(points(design.frequency_hz, design.amplitude_pp_m, design.quantity, design_exact * np.exp(noise)),
                base, free, FitSettings(curve_points=0, profile=profile), workers=workers)
        row = {"seed": seed, "seconds": time.perf_counter() - t0, "rms_log_residual": r.rms_log_residual}
        for k in FACTORS:
            e = r.parameters[k]
            row[f"{k}_error_pct"] = 100 * (e["value"] / truth[k] - 1)
            row[f"{k}_covered"] = bool(e["ci95"][0] <= truth[k] <= e["ci95"][1])
            prof = e.get("ci95_profile", [np.nan, np.nan])
            row[f"{k}_profile_covered"] = bool(prof[0] <= truth[k] <= prof[1])
        results.append(row)
        report.write_csv(out / "replicates.csv", results)  # as they come: a long study can be read part way
        outside = [k for k in FACTORS if not row[f"{k}_covered"]]
        print(f"seed {seed}: " + ", ".join(f"{k} {row[f'{k}_error_pct']:+.1f} %" for k in FACTORS)
              + (f"; truth outside the linear 95 % interval of {', '.join(outside)}" if outside else ""), flush=True)
    table = {k: {"within_10pct": sum(abs(r[f"{k}_error_pct"]) <= 10 for r in results),
                 "linear_covered": sum(r[f"{k}_covered"] for r in results),
                 **({"profile_covered": sum(r[f"{k}_profile_covered"] for r in results)} if profile else {}),
                 "largest_error_pct": max(abs(r[f"{k}_error_pct"]) for r in results)} for k in FACTORS}
    summary.update(replicates=replicates, per_parameter=table, seconds=time.perf_counter() - started)
    report.write_json(out / "summary.json", summary)
    report.write_csv(out / "replicates.csv", results)
    print(json.dumps(table, indent=1))
    print(f"{time.perf_counter() - started:.0f} s")


if __name__ == "__main__":
    main(*sys.argv[1:])
