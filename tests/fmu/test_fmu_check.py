"""The FMI community's FMU Compliance Checker (modelica-tools/
FMUComplianceChecker, built on the FMI Library) on every FMU the build
makes: it checks the model description against the standard and simulates
the FMU as a co-simulation master, driving the input a_floor from a CSV file.
It must report no warning and no error, and its results must equal fmpy's
simulation of the same input.

The checker is a developer tool kept beside the repository (shared/tools
next to the checkout, also in CI; built from the FMUComplianceChecker
sources at c704b98 with the FMI Library 2.0.3); in a clone without that
folder (a user's) these tests skip and say so; where the folder is there,
under SEATFMU_REQUIRE_TOOLS=1 (CI), a missing checker fails them.
"""

from __future__ import annotations

import math
import platform
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import require_developer_tool
from fmpy import read_model_description, simulate_fmu

import seatfmu

pytestmark = pytest.mark.skipif(not (sys.platform == "linux" and platform.machine() == "x86_64"),
                                reason="the compliance checker here is a linux64 binary")

STEP, STOP = 1e-3, 2.0


def built_fmus() -> list[Path]:
    """Every FMU the build makes (one today)."""
    return [seatfmu.fmu_path()]


def floor_input(t: np.ndarray) -> np.ndarray:
    """A shaker signal that slides the suspension and reverses it abruptly:
    a 1.7 Hz sine plus a 0.6 Hz square wave."""
    return 4.0 * np.sin(2 * math.pi * 1.7 * t) + 1.5 * np.where(np.sin(2 * math.pi * 0.6 * t) >= 0, 1.0, -1.0)


@pytest.fixture(scope="module", params=built_fmus(), ids=lambda p: p.name)
def checked(request, tmp_path_factory):
    """The checker's run of one FMU: (fmu, log text, output table, input table)."""
    checker = require_developer_tool("fmuCheck.linux64", "the FMI community's FMU Compliance Checker "
                                     "(modelica-tools/FMUComplianceChecker)")
    fmu = request.param
    work = tmp_path_factory.mktemp("fmucheck")
    t = np.arange(int(round(STOP / STEP)) + 1) * STEP
    inputs = np.rec.fromarrays([t, floor_input(t)], names="time,a_floor")
    with open(work / "input.csv", "w") as f:  # the checker interpolates linearly between rows
        f.write("time,a_floor\n")
        f.writelines(f"{float(row.time)!r},{float(row.a_floor)!r}\n" for row in inputs)
    (work / "unzipped").mkdir()
    cmd = [str(checker), "-h", repr(STEP), "-s", repr(STOP), "-n", "0", "-l", "3", "-i", str(work / "input.csv"),
           "-o", str(work / "output.csv"), "-z", str(work / "unzipped"), str(fmu)]  # fmt: skip
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300, check=False)
    log = proc.stdout + proc.stderr
    assert proc.returncode == 0, f"{' '.join(cmd)} exited with {proc.returncode}\n{log[-4000:]}"
    out = np.genfromtxt(work / "output.csv", delimiter=",", names=True, deletechars="")
    return fmu, log, out, inputs


def test_compliance_checker_reports_no_warning_and_no_error(checked):
    fmu, log, _, _ = checked
    summary = log[log.rfind("FMU check summary"):]
    assert "FMU check summary" in log, log[-4000:]
    assert re.search(r"^\s*0 Warning\(s\)\s*$", summary, re.MULTILINE), summary
    assert re.search(r"^\s*0 Error\(s\)\s*$", summary, re.MULTILINE), summary
    assert "0 warning(s) and error(s)" in summary, f"{fmu.name}: the FMU itself logged warnings or errors\n{summary}"


def test_compliance_checker_simulates_every_output(checked):
    fmu, _, out, _ = checked
    md = read_model_description(str(fmu))
    outputs = {v.name for v in md.modelVariables if v.causality == "output"}
    assert set(out.dtype.names) - {"time"} == outputs
    assert len(out) == int(round(STOP / STEP)) + 1
    np.testing.assert_allclose(out["time"][-1], STOP, rtol=0, atol=1e-9)


def test_compliance_checker_agrees_with_fmpy(checked):
    """The same FMU, input and communication points through another master.
    The checker adds the step up (t += h), fmpy multiplies it out, so their
    communication times differ by rounding (~1e-13 s at 2 s), which moves
    the linearly interpolated input by ~1e-12 of its range; 1e-9 of each
    output's range leaves room for that and still fails on any real
    difference (a 1 ms shift of the input changes outputs by ~1e-2)."""
    fmu, _, out, inputs = checked
    names = [n for n in out.dtype.names if n != "time"]
    ref = simulate_fmu(str(fmu), start_time=0.0, stop_time=STOP, step_size=STEP, output_interval=STEP,
                       input=inputs, output=names)
    assert len(ref) == len(out)
    np.testing.assert_allclose(ref["time"], out["time"], rtol=0, atol=1e-9)
    md = read_model_description(str(fmu))
    kinds = {v.name: v.type for v in md.modelVariables}
    worst = {}
    for name in names:
        mine, theirs = out[name].astype(float), ref[name].astype(float)
        if kinds[name] != "Real":  # counters and flags: the same events at the same steps
            np.testing.assert_array_equal(mine, theirs, err_msg=name)
            continue
        scale = max(np.ptp(theirs), np.abs(theirs).max(), 1e-300)
        worst[name] = float(np.abs(mine - theirs).max() / scale)
    bad = {k: v for k, v in worst.items() if not v <= 1e-9}
    assert not bad, f"outputs that differ from fmpy's run (relative to their range): {bad}"
    print(f"\n{fmu.name}: checker vs fmpy, largest relative difference {max(worst.values()):.2g} "
          f"({max(worst, key=worst.get)})")
