"""Re-make the sweep pins of tests/data/regression_before_redesign.json after
the suspension transmissibility moved to the travel (issue 25): every sweep
row's pinned quantities from today's code, the random and direct pins left as
they are. Prints how far each quantity moved (as tests/test_regression.py
measures). Kept as the record of how the sweep pins were re-made.

    python tests/data/repin_sweep_from_travel.py
"""

import json
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

from test_regression import CASES, PINS, deviation, sweep_rows  # noqa: E402

moved: dict[str, float] = {}
for case in CASES:
    new = []
    for row, pinned in zip(sweep_rows(case), PINS["sweep"][case], strict=True):
        assert row["frequency_hz"] == pinned["frequency_hz"]
        new.append({k: row[k] for k in pinned})
        for k, v in pinned.items():
            moved[k] = max(moved.get(k, 0.0), float(np.max(deviation(k, row[k], v))))
    PINS["sweep"][case] = new
(HERE / "regression_before_redesign.json").write_text(json.dumps(PINS, indent=1))
for k, v in sorted(moved.items()):
    print(f"sweep.{k:35s} moved by {v:.3g}")
