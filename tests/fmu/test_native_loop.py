"""The native stepping loop makes the Python loop's FMI calls in the same
order, so both give bit-identical outputs, on our FMU and on an FMU another
exporter made (pythonfmu), and a failing call surfaces the same way."""

import math
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from seatfmu import presets
from seatfmu.fmu import FMIError, SeatFMU, native
from seatfmu.lab.random_test import floor_input

OUTPUTS = ("a_seat", "a_suspension", "travel", "stop_impacts", "damper_stage", "friction_locked")


@pytest.fixture(scope="module")
def both(fmu_file):
    if native.library() is None:
        pytest.fail("the native loop did not build (it needs the C compiler the FMU build uses)")
    with SeatFMU(fmu_file, native=False) as py, SeatFMU(fmu_file, native=True) as c:
        yield py, c


@pytest.mark.parametrize("seat,driver", [("isri", "rigid"), ("sifra", "two_dof")])
def test_bit_identical_on_a_random_record(both, seat, driver):
    t, a, slope, _ = floor_input("class2", 20.0, 1000.0, 7, None, "sines", None)
    a = a * 3.0  # into the stops: every mode switches
    p = presets.parameters(seat, driver)
    runs = [fmu.simulate(t, a, slope, params=p, outputs=OUTPUTS) for fmu in both]
    for name in OUTPUTS:
        assert np.array_equal(runs[0][name], runs[1][name]), name
    assert runs[0]["stop_impacts"][-1] > 0  # the record did reach the stops


def test_bit_identical_without_input_derivatives_and_in_chunks(both):
    t, a, _, _ = floor_input("class2", 6.0, 500.0, 2, None, "sines", None)
    p = presets.parameters("isri")
    runs = []
    for fmu in both:
        fmu.start(p, float(a[0]), 0.0, OUTPUTS)
        parts = [fmu.advance(t[i:j + 1], a[i:j]) for i, j in ((0, 1000), (1000, 1001), (1001, len(t) - 1))]
        runs.append({k: np.concatenate([part[k] for part in parts]) for k in OUTPUTS})
    for name in OUTPUTS:
        assert np.array_equal(runs[0][name], runs[1][name]), name


def test_a_failing_step_reports_the_same_error(both):
    t = np.arange(0, 1.0001, 0.001)
    a = np.sin(t)
    a[400] = math.nan
    errors = []
    for fmu in both:
        fmu.start(presets.parameters("isri"), 0.0, 0.0, OUTPUTS)
        with pytest.raises(FMIError) as info:
            fmu.advance(t, a)
        errors.append(str(info.value))
    # each of the two live instances gets its own FMU message (fmpy's logger
    # proxy is one per process: SeatFMU routes messages by instance)
    assert errors[0] == errors[1]
    assert "fmi2DoStep at t = 0.4 s" in errors[0] and "a_floor = nan" in errors[0]


FOREIGN = textwrap.dedent('''
    from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real


    class ForeignSeat(Fmi2Slave):
        """A linear 1-DOF seat, explicit Euler, as another exporter makes it."""

        def __init__(self, **kwargs):
            super().__init__(**kwargs)
            self.base = 0.0
            self.response = 0.0
            self.mass = 80.0
            self.x = 0.0
            self.v = 0.0
            self.register_variable(Real("base", causality=Fmi2Causality.input))
            self.register_variable(Real("response", causality=Fmi2Causality.output))
            self.register_variable(Real("mass", causality=Fmi2Causality.parameter,
                                        variability=Fmi2Variability.tunable))

        def do_step(self, current_time, step_size):
            for _ in range(4):
                h = step_size / 4
                rel = -(20000.0 * self.x + 600.0 * self.v) / self.mass - self.base
                self.v += h * rel
                self.x += h * self.v
            self.response = -(20000.0 * self.x + 600.0 * self.v) / self.mass
            return True
''')


@pytest.fixture(scope="module")
def foreign_fmu(tmp_path_factory):
    pytest.importorskip("pythonfmu")
    d = tmp_path_factory.mktemp("foreign")
    (d / "foreign_seat.py").write_text(FOREIGN)
    subprocess.run([sys.executable, "-m", "pythonfmu", "build", "-f", "foreign_seat.py"], cwd=d, check=True,
                   capture_output=True)
    return d / "ForeignSeat.fmu"


def _foreign_python_loop(slave, vr_in, vr_out, t, a):
    out = np.empty(len(t) - 1)
    for k in range(len(t) - 1):
        slave.setReal([vr_in], [a[k]])
        slave.doStep(t[k], t[k + 1] - t[k])
        out[k] = slave.getReal([vr_out])[0]
    return out


def test_bit_identical_on_an_fmu_of_another_exporter(foreign_fmu):
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(str(foreign_fmu))
    assert not md.coSimulation.canInterpolateInputs  # so no input derivatives are passed
    vr = {v.name: v.valueReference for v in md.modelVariables}
    t = np.arange(0, 2.0001, 0.002)
    a = 3.0 * np.sin(2 * np.pi * 1.7 * t)
    runs = []
    for use_native in (False, True):
        slave = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(foreign_fmu)),
                          modelIdentifier=md.coSimulation.modelIdentifier, instanceName="foreign")
        slave.instantiate()
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        if use_native:
            out, status, _, call = native.step(native.library(), slave.dll, slave.component, vr["base"], t, a, None,
                                               {"Real": [vr["response"]]})
            assert status == 0 and call is None
            runs.append(out["Real"][:, 0])
        else:
            runs.append(_foreign_python_loop(slave, vr["base"], vr["response"], t, a))
        slave.terminate()
        slave.freeInstance()
    assert np.array_equal(runs[0], runs[1])
    assert np.max(np.abs(runs[0])) > 1.0  # it did respond
