"""Does `seatfmu fit` recover known parameters, and do its 95 % intervals
hold the truth 95 % of the time?

Synthetic sweeps: the FMU's transmissibility of the seat and of the
suspension at three amplitudes (1.25, 2.5, 3.75 cm p-p) and FREQUENCIES_HZ,
from the ISRI preset with five parameters perturbed (FACTORS), each value
multiplied by exp(0.025 e), e standard normal (2.5 % multiplicative noise),
one draw per seed. Each replicate is fitted from the preset with the five
parameters free (default bounds). Reported per parameter: the error of the
noise-free fit (the method's own bias), the replicates' largest error, how
many recover the truth within 10 %, and how many 95 % intervals hold it,
the linear ones (ci95) and the profile ones (ci95_profile) (coverage: with
20 replicates, true 95 % intervals hold it 17 to 20 times in 98 experiments
of 100), and how many fits warn that the linear intervals are too narrow.
Whatever it is, it is reported. Seeds FIRST_SEED, FIRST_SEED + 1, ...

    python examples/fit_recovery_coverage.py [OUT_DIR] [REPLICATES] [WORKERS] [FIRST_SEED]
"""

import sys
import time
from pathlib import Path

import numpy as np

from seatfmu import presets, report
from seatfmu.lab.measurements import SweepPoints
from seatfmu.workflows.fit import FitSettings, fit, model_points

AMPLITUDES_PP_M = (0.0125, 0.025, 0.0375)
FREQUENCIES_HZ = (0.8, 1.1, 1.4, 1.7, 2.0, 2.6, 3.5, 5.0)
NOISE = 0.025  # standard deviation of the log-transmissibility noise
# truth = preset x factor: stiffness, bleed and blow-off damping, friction, cushion
FACTORS = {"K1A": 1.12, "C1A": 0.85, "C1B": 1.15, "FCD": 1.25, "Kc": 0.9}


def sweep_points(values=None) -> SweepPoints:
    """The synthetic points (transmissibility 1 until ``values`` are given)."""
    grid = [(f, a, q) for a in AMPLITUDES_PP_M for q in ("seat", "suspension") for f in FREQUENCIES_HZ]
    n = len(grid)
    return SweepPoints("synthetic", np.array([g[0] for g in grid]), np.array([g[1] for g in grid]),
                       tuple(g[2] for g in grid), np.ones(n) if values is None else np.asarray(values),
                       np.full(n, np.nan), ("at",) * n)


def main(out_dir="results/fit_recovery_coverage", replicates=20, workers=2, first_seed=0):
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    replicates, workers, first_seed = int(replicates), int(workers), int(first_seed)
    started = time.perf_counter()
    base = presets.parameters("isri", "rigid")
    truth = {**base, **{k: base[k] * f for k, f in FACTORS.items()}}
    exact = model_points(truth, sweep_points())
    free = {name: None for name in FACTORS}
    rows = []
    for seed in [None, *range(first_seed, first_seed + replicates)]:  # None: the noise-free data
        noise = 0.0 if seed is None else NOISE * np.random.default_rng(seed).standard_normal(exact.size)
        t0 = time.perf_counter()
        result = fit(sweep_points(exact * np.exp(noise)), base, free, settings=FitSettings(), workers=workers)
        # the residual at the truth is the noise itself: a fit that ends above
        # it has not found the least-squares optimum
        row = {"seed": "none" if seed is None else seed, "rms_log_residual": result.rms_log_residual,
               "rms_log_residual_at_truth": float(np.sqrt(np.mean(noise**2))),
               "corr_C1A_FCD": result.correlation["C1A"]["FCD"],
               "fmu_evaluations": result.evaluations["fmu"], "seconds": time.perf_counter() - t0}
        for name in FACTORS:
            p = result.parameters[name]
            row[f"{name}_error_pct"] = 100 * (p["value"] / truth[name] - 1)
            row[f"{name}_covered"] = bool(p["ci95"][0] <= truth[name] <= p["ci95"][1])
            row[f"{name}_profile_covered"] = bool(p["ci95_profile"][0] <= truth[name] <= p["ci95_profile"][1])
            row[f"{name}_profile_lo"], row[f"{name}_profile_hi"] = p["ci95_profile"]
            row[f"{name}_stderr_pct"] = 100 * p["stderr"] / p["value"]
        rows.append(row)
        row["linearity_warning"] = any("too narrow" in w for w in result.warnings)
        outside = [n for n in FACTORS if not row[f"{n}_covered"]] if seed is not None else []
        outside_p = [n for n in FACTORS if not row[f"{n}_profile_covered"]] if seed is not None else []
        print(f"seed {row['seed']}: " + ", ".join(f"{n} {row[f'{n}_error_pct']:+.1f} %" for n in FACTORS)
              + (f"; truth outside the linear 95 % interval of {', '.join(outside)}" if outside else "")
              + (f"; outside the profile interval of {', '.join(outside_p)}" if outside_p else "")
              + ("; linearity warning" if row["linearity_warning"] else "")
              + f" [{row['seconds']:.0f} s]", flush=True)
    report.write_csv(out / "replicates.csv", rows)
    noisy = rows[1:]
    if not noisy:
        return
    summary = [{"parameter": name, "truth": truth[name], "preset": base[name],
                "noise_free_error_pct": rows[0][f"{name}_error_pct"],
                "max_abs_error_pct": max(abs(r[f"{name}_error_pct"]) for r in noisy),
                "within_10pct": sum(abs(r[f"{name}_error_pct"]) <= 10 for r in noisy),
                "median_stderr_pct": float(np.median([r[f"{name}_stderr_pct"] for r in noisy])),
                "covered": sum(r[f"{name}_covered"] for r in noisy),
                "profile_covered": sum(r[f"{name}_profile_covered"] for r in noisy), "replicates": len(noisy)}
               for name in FACTORS]
    report.write_csv(out / "coverage.csv", summary)
    below = sum(r["rms_log_residual"] <= r["rms_log_residual_at_truth"] for r in noisy)
    print(f"fits ending at or below the truth's residual (the noise): {below} of {len(noisy)}; "
          f"median correlation C1A-FCD {np.median([r['corr_C1A_FCD'] for r in noisy]):+.2f}; "
          f"linearity warnings: {sum(r['linearity_warning'] for r in noisy)} of {len(noisy)}; "
          f"noise-free fit: rms log residual {rows[0]['rms_log_residual']:.4f}")
    print(report.format_table(summary, [("parameter", "parameter", ""), ("truth", "truth", ".4g"),
                                        ("preset", "start", ".4g"), ("noise_free_error_pct", "noise-free (%)", "+.2f"),
                                        ("max_abs_error_pct", "max |err| (%)", ".1f"),
                                        ("within_10pct", "within 10 %", "d"),
                                        ("median_stderr_pct", "stderr (%)", ".1f"),
                                        ("covered", "linear 95 % covers", "d"),
                                        ("profile_covered", "profile 95 % covers", "d"), ("replicates", "of", "d")]))
    print(f"{len(rows)} fits, {sum(r['fmu_evaluations'] for r in rows)} FMU evaluations, "
          f"{time.perf_counter() - started:.0f} s on {workers} workers; wrote {out}/")


if __name__ == "__main__":
    main(*sys.argv[1:])
