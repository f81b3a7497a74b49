"""SeatController.fmu: the FMI community's checker and fmpy's validation find
nothing in it; each law gives the command its definition states; the
transport delay and the sample time shift and hold the commands as stated;
a bad parameter is refused at initialisation with a message naming it."""

from __future__ import annotations

import ctypes
import re
import subprocess

import numpy as np
import pytest
from conftest import require_developer_tool
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, defaultCallbacks, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
from fmpy.logging import addLoggerProxy

import seatfmu

H = 1e-3


@pytest.fixture(scope="module")
def controller_file():
    return seatfmu.controller_path()


@pytest.fixture(scope="module")
def unzipped(controller_file):
    md = read_model_description(str(controller_file))
    return md, extract(str(controller_file)), {v.name: v.valueReference for v in md.modelVariables}


MESSAGES: list[str] = []


@fmi2CallbackLoggerTYPE
def _logger(env, instance, status, category, message):
    MESSAGES.append(message.decode(errors="replace"))


CALLBACKS = fmi2CallbackFunctions()
CALLBACKS.logger = _logger
CALLBACKS.allocateMemory = defaultCallbacks.allocateMemory
CALLBACKS.freeMemory = defaultCallbacks.freeMemory


def controller(unzipped, **parameters):
    md, d, vr = unzipped
    c = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier="SeatController", instanceName="c")
    CALLBACKS.logger = _logger
    addLoggerProxy(ctypes.byref(CALLBACKS))  # fmpy's proxy formats the printf-style message (one at a time)
    c.instantiate(callbacks=CALLBACKS)
    c.setupExperiment(startTime=0.0)
    c.enterInitializationMode()
    for name, value in parameters.items():
        if name == "law":
            c.setInteger([vr[name]], [value])
        else:
            c.setReal([vr[name]], [value])
    c.exitInitializationMode()
    return c, vr


def outputs_after_one_step(unzipped, inputs, **parameters):
    c, vr = controller(unzipped, **parameters)
    c.setReal([vr[n] for n in inputs], list(inputs.values()))
    c.doStep(0.0, H)
    out = c.getReal([vr["damper_command"], vr["actuator_force"]])
    c.terminate()
    c.freeInstance()
    return out


def test_compliance_checker_and_fmpy_find_nothing(controller_file, tmp_path):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(controller_file)) == []
    checker = require_developer_tool("fmuCheck.linux64", "the FMI community's FMU Compliance Checker "
                                     "(modelica-tools/FMUComplianceChecker)")
    proc = subprocess.run([str(checker), "-h", "0.001", "-s", "1", "-l", "3", "-o", str(tmp_path / "out.csv"),
                           "-z", str(tmp_path), str(controller_file)], capture_output=True, text=True, timeout=120)
    log = proc.stdout + proc.stderr
    summary = log[log.rfind("FMU check summary"):]
    assert proc.returncode == 0 and "0 warning(s) and error(s)" in summary, log[-3000:]
    assert re.search(r"^\s*0 Warning\(s\)\s*$", summary, re.MULTILINE), summary
    assert re.search(r"^\s*0 Error\(s\)\s*$", summary, re.MULTILINE), summary


@pytest.mark.parametrize("inputs,parameters,expected", [
    # on-off skyhook: full command while the damper's force can pull against the seat's velocity
    ({"v_seat": 0.2, "travel_velocity": 0.1}, {"law": 1}, (1.0, 0.0)),
    ({"v_seat": 0.2, "travel_velocity": -0.1}, {"law": 1}, (0.0, 0.0)),
    ({"v_seat": -0.2, "travel_velocity": -0.1}, {"law": 1}, (1.0, 0.0)),
    # continuous skyhook: c_sky v / (c_max vr), 1500 * 0.05 / (3000 * 0.1) = 0.25; clipped at 1; 0 when it cannot
    ({"v_seat": 0.05, "travel_velocity": 0.1}, {"law": 2}, (0.25, 0.0)),
    ({"v_seat": 0.5, "travel_velocity": 0.1}, {"law": 2}, (1.0, 0.0)),
    ({"v_seat": -0.05, "travel_velocity": 0.1}, {"law": 2}, (0.0, 0.0)),
    # groundhook on the floor, which moves at -travel_velocity relative to the seat
    ({"v_floor": -0.05, "travel_velocity": 0.1}, {"law": 3, "c_ground": 3000.0}, (0.5, 0.0)),
    ({"v_floor": 0.05, "travel_velocity": 0.1}, {"law": 3}, (0.0, 0.0)),
    # hybrid: 0.3 sky + 0.7 ground = 0.3 * 0.25 + 0.7 * 0.5
    ({"v_seat": 0.05, "v_floor": -0.05, "travel_velocity": 0.1},
     {"law": 4, "hybrid_ratio": 0.3, "c_ground": 3000.0}, (0.3 * 0.25 + 0.7 * 0.5, 0.0)),
    # force skyhook for the actuator
    ({"v_seat": 0.04, "travel_velocity": 0.1}, {"law": 5, "c_sky": 2000.0}, (0.0, -80.0)),
])
def test_each_law_gives_its_command(unzipped, inputs, parameters, expected):
    assert outputs_after_one_step(unzipped, inputs, **parameters) == pytest.approx(expected, rel=1e-15, abs=0)


def test_delay_and_sample_time_shift_and_hold_the_command(unzipped):
    """v_seat = k at step k, law 5 with c_sky = 1: without delay the output
    after step k is -k (the sample at its start); with a 10 ms delay it is
    the sample of step k - 9 (the first point at least 10 ms after it); with
    a 5 ms sample time it holds the sample of the last multiple of 5 ms."""
    def run(**parameters):
        c, vr = controller(unzipped, law=5, c_sky=1.0, **parameters)
        out = []
        for k in range(40):
            c.setReal([vr["v_seat"]], [float(k)])
            c.doStep(k * H, H)
            out.append(c.getReal([vr["actuator_force"]])[0])
        c.terminate()
        c.freeInstance()
        return np.array(out)

    k = np.arange(40)
    np.testing.assert_array_equal(run(), -k)
    np.testing.assert_array_equal(run(delay=0.010), np.where(k >= 9, -(k - 9), 0.0))
    np.testing.assert_array_equal(run(sample_time=0.005), -(k // 5) * 5)


def test_a_bad_parameter_is_refused_with_its_name(unzipped):
    MESSAGES.clear()
    with pytest.raises(Exception):
        controller(unzipped, law=9)
    assert any("parameter law = 9 is not one of" in m for m in MESSAGES), MESSAGES
    with pytest.raises(Exception):
        controller(unzipped, law=2, c_max=0.0)
    assert any("c_max" in m for m in MESSAGES), MESSAGES
