"""Drive SeatSuspension.fmu from libcosim (the Open Simulation Platform's
co-simulation library, through libcosimpy): parameters as initial values,
the floor acceleration set by an override manipulator every step, outputs
recorded by a time-series observer. In a real co-simulation a_floor would be
connected to a vehicle model's output with execution.connect_real_variables.

    pip install libcosimpy
    python examples/cosim_libcosim.py
"""

import math

from libcosimpy.CosimEnums import CosimVariableType
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimManipulator import CosimManipulator
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

from fmpy import read_model_description

import seatfmu
from seatfmu import presets

STEP_NS = 1_000_000  # 1 ms: libcosim counts time in nanoseconds
DURATION_S = 10.0


def main():
    log_output_level(CosimLogLevel.WARNING)
    execution = CosimExecution.from_step_size(step_size=STEP_NS)
    seat = execution.add_local_slave(CosimLocalSlave(fmu_path=str(seatfmu.fmu_path()), instance_name="seat"))
    ref = {(v.name.decode() if isinstance(v.name, bytes) else v.name): v.reference
           for v in execution.slave_variables(seat)}

    # Parameters are start values set before the run: here the ISRI seat with
    # the 2-DOF seated driver, read from the SSP parameter files that ship with
    # seatfmu (also in the FMU's resources/). Coded parameters such as `driver`
    # are Integers, which libcosim sets like any other.
    types = {v.name: v.type for v in read_model_description(seatfmu.fmu_path()).modelVariables}
    for name, value in presets.parameters("isri", "two_dof").items():
        if types[name] == "Integer":
            execution.integer_initial_value(seat, ref[name], value)
        else:
            execution.real_initial_value(seat, ref[name], value)

    manipulator = CosimManipulator.create_override()
    execution.add_manipulator(manipulator=manipulator)
    observer = CosimObserver.create_time_series()
    execution.add_observer(observer=observer)
    for name in ("a_seat", "travel"):
        observer.start_time_series(seat, value_reference=ref[name], variable_type=CosimVariableType.REAL)

    # floor: 2.5 cm peak-to-peak displacement at 1.5 Hz
    w, z = 2 * math.pi * 1.5, 0.0125
    n = int(DURATION_S * 1e9 / STEP_NS)
    for k in range(n):
        t = k * STEP_NS * 1e-9
        manipulator.slave_real_values(seat, [ref["a_floor"]], [-w * w * z * math.sin(w * t)])
        execution.step()

    steps, times, seat_acc = observer.time_series_real_samples(seat, ref["a_seat"], from_step=n - 1000,
                                                               sample_count=1000)
    _, _, travel = observer.time_series_real_samples(seat, ref["travel"], from_step=n - 1000, sample_count=1000)
    print(f"last second: seat acceleration peak {max(map(abs, seat_acc)):.3f} m/s2 "
          f"(floor peak {w * w * z:.3f} m/s2), max |travel| {max(map(abs, travel)) * 1000:.1f} mm")


if __name__ == "__main__":
    main()
