"""Are the fit's standard errors right at 200 samples a cycle? The FMU
Jacobian of the recovery example (fit_recovery_coverage.py: 48 points, five
parameters, at its truth) at the fit's settings and others, against a
reference made at 3200 samples a cycle with a central 2 % step: the standard
errors each gives (the residual variance cancels), relative to the
reference's (docs/fit.md, section 5, "Why 200 samples a cycle").

    python examples/fit_jacobian_check.py
"""
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from fit_recovery_coverage import FACTORS, sweep_points
from seatfmu import presets
from seatfmu.workflows.fit import FitSettings, model_points
from seatfmu.workflows.cluster import cluster

base = presets.parameters("isri", "rigid")
truth = {**base, **{k: base[k] * f for k, f in FACTORS.items()}}
pts = sweep_points()
names = list(FACTORS)

def jac(n, h, central, pool):
    st = FitSettings(samples_per_cycle=n)
    f0 = np.log(model_points(truth, pts, pool=pool, settings=st))
    cols = []
    for k in names:
        up = np.log(model_points({**truth, k: truth[k] * np.exp(h)}, pts, pool=pool, settings=st))
        if central:
            dn = np.log(model_points({**truth, k: truth[k] * np.exp(-h)}, pts, pool=pool, settings=st))
            cols.append((up - dn) / (2 * h))
        else:
            cols.append((up - f0) / h)
    return np.column_stack(cols)

def se(J):
    return np.sqrt(np.diag(np.linalg.pinv(J.T @ J)))

if __name__ == '__main__':
    with cluster(workers=2, fmu=True) as pool:
        t = time.time(); ref = jac(3200, 0.02, True, pool); print("ref", time.time() - t, flush=True)
        s_ref = se(ref)
        for n, h, c in ((200, 0.05, True), (800, 0.05, True), (200, 0.02, True), (200, 0.05, False), (200, 0.01, False)):
            t = time.time(); J = jac(n, h, c, pool)
            print(f"n={n} h={h} {'central' if c else 'forward'}: stderr / reference - 1 = "
                  + ", ".join(f"{k} {100 * (a / b - 1):+.2f} %" for k, a, b in zip(names, se(J), s_ref))
                  + f"  ({time.time() - t:.0f} s)", flush=True)
