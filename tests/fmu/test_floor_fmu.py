"""SeatFloor.fmu, the floor signal of an SSP package (seatfmu ssp --floor):
the FMI community's checker and fmpy's validation find nothing in it; its
output at every communication point is the sum of its sines there; a bad
parameter is refused at initialisation."""

from __future__ import annotations

import math
import re
import subprocess

import numpy as np
import pytest
from conftest import require_developer_tool
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

import seatfmu


@pytest.fixture(scope="module")
def floor_file():
    return seatfmu.floor_path()


def start(floor_file, **parameters):
    md = read_model_description(str(floor_file))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    f = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(floor_file)), modelIdentifier="SeatFloor",
                  instanceName="floor")
    f.instantiate()
    f.setupExperiment(startTime=0.5)
    f.enterInitializationMode()
    f.setReal([vr[n] for n in parameters], list(parameters.values()))
    return f, vr


def test_compliance_checker_and_fmpy_find_nothing(floor_file, tmp_path):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(floor_file)) == []
    checker = require_developer_tool("fmuCheck.linux64", "the FMI community's FMU Compliance Checker "
                                     "(modelica-tools/FMUComplianceChecker)")
    proc = subprocess.run([str(checker), "-h", "0.001", "-s", "1", "-l", "3", "-o", str(tmp_path / "out.csv"),
                           "-z", str(tmp_path), str(floor_file)], capture_output=True, text=True, timeout=120)
    log = proc.stdout + proc.stderr
    summary = log[log.rfind("FMU check summary"):]
    assert proc.returncode == 0 and "0 warning(s) and error(s)" in summary, log[-3000:]
    assert re.search(r"^\s*0 Error\(s\)\s*$", summary, re.MULTILINE), summary


def test_the_output_is_the_sum_of_the_sines_at_each_point(floor_file):
    sines = {"amplitude_1": 2.0, "frequency_1": 1.5, "phase_1": 0.3, "amplitude_2": -0.7, "frequency_2": 7.0,
             "amplitude_4": 0.25, "frequency_4": 0.2, "phase_4": -1.0}
    f, vr = start(floor_file, **sines)
    f.exitInitializationMode()
    t0, h = 0.5, 2.5e-3
    got = [f.getReal([vr["a_floor"]])[0]]
    for k in range(400):
        f.doStep(t0 + k * h, h)
        got.append(f.getReal([vr["a_floor"]])[0])
    f.terminate()
    f.freeInstance()
    t = t0 + np.arange(401) * h
    want = sum(sines.get(f"amplitude_{i}", 0.0) * np.sin(2 * math.pi * sines.get(f"frequency_{i}", 1.0) * (t - t0)
                                                         + sines.get(f"phase_{i}", 0.0)) for i in range(1, 5))
    assert np.abs(np.array(got) - want).max() < 1e-12 * np.abs(want).max()
    assert got[0] == pytest.approx(2.0 * math.sin(0.3) + 0.25 * math.sin(-1.0), rel=1e-15)


def test_a_negative_frequency_is_refused(floor_file):
    from fmpy.fmi1 import FMICallException

    f, _ = start(floor_file, frequency_3=-2.0)
    with pytest.raises(FMICallException):
        f.exitInitializationMode()
    f.freeInstance()
