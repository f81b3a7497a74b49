"""The benchmark script runs end to end (tiny cases; its numbers mean
nothing here) and writes every result key issue 6 asks for."""

import json
import subprocess
import sys
from pathlib import Path
from conftest import ROOT

BENCH = ROOT / "bench" / "run.py"


def test_benchmark_smoke_run(tmp_path):
    out = tmp_path / "results.json"
    proc = subprocess.run([sys.executable, str(BENCH), "--smoke", "--out", str(out)], capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    results = json.loads(out.read_text())
    for key in ("fmu_vs_reference_speedup", "harness_vs_bare_ctypes", "linearized_vs_time_domain_speedup",
                "sweep_scaling_2_workers", "closed_loop_vs_passive"):
        assert results[key] > 0, key
    assert "peak_rss_mb_1h" in results and results["details"]["memory_1h"]["peak_rss_mb"] > 0
    assert "real-time factor" in proc.stdout
