"""How far this machine's results lie from the regression pins, per quantity.

    python tests/data/pin_deviation.py [OUT.json]

Prints (and writes) the largest deviation of each pinned quantity from
tests/data/regression_before_redesign.json, measured as tests/system/test_regression.py
compares: relative to the pinned value (for a curve, not below 1e-3 of its
peak), absolute in degrees for phases. Run it under the floating-point paths
of other CPUs (NPY_DISABLE_CPU_FEATURES, GLIBC_TUNABLES=glibc.cpu.hwcaps=...)
to measure the tolerance that test uses (README, "What is bit-identical
where")."""

import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests"))  # conftest, which test_regression imports
sys.path.insert(0, str(ROOT / "tests" / "system"))

from test_regression import CASES, PINS, deviation, direct_runs, random_results, sweep_rows  # noqa: E402


def worst() -> dict[str, float]:
    found: dict[str, float] = {}

    def note(group, key, got, pinned):
        name = f"{group}.{key}"
        found[name] = max(found.get(name, 0.0), float(np.max(deviation(key, got, pinned))))

    for case in CASES:
        for row, pinned in zip(sweep_rows(case), PINS["sweep"][case]):
            for key, value in pinned.items():
                note("sweep", key, row[key], value)
        result = random_results(case)
        for key, value in PINS["random"][case]["metrics"].items():
            note("random", key, result.metrics[key], value)
        for key, values in PINS["random"][case]["psd"].items():
            note("psd", key, np.asarray(result.psd[key])[::50], values)
    for driver, outputs in direct_runs().items():
        for name, values in PINS["direct"][driver].items():
            note("direct", name, outputs[name][::400], values)
    return found


if __name__ == "__main__":
    found = worst()
    for name, value in sorted(found.items()):
        print(f"{name:45s} {value:.3g}")
    if len(sys.argv) > 1:
        Path(sys.argv[1]).write_text(json.dumps(found, indent=1, sort_keys=True))
