"""A semi-active or active seat in closed loop: SeatSuspension.fmu and
SeatController.fmu stepped by a plain fmpy master loop, in a Jacobi order
(both FMUs get their inputs from the outputs at the same communication
point, then both step), as libcosim's and fmpy.ssp's masters step them.

    python examples/closed_loop.py [OUT_DIR]

runs the ISRI seat with the rigid 56.2 kg load on a 2 Hz floor sine with
four dampers (passive; MR with on-off skyhook; MR with continuous skyhook;
actuator with the force-tracking skyhook) and prints the seat's
acceleration and travel for each. ``closed_loop`` is the loop to copy. The
harness steps the same loop, bit for bit (seatfmu.fmu.closed_loop;
``seatfmu random|sweep --controller``).
"""

from __future__ import annotations

import math
import sys

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

import seatfmu

# controller input <- seat output, seat input <- controller output
SEAT_TO_CONTROLLER = {"v_seat": "v_seat", "travel_velocity": "travel_velocity", "v_floor": "v_floor"}
CONTROLLER_TO_SEAT = {"damper_command": "damper_command", "actuator_force": "actuator_force"}


class Slave:
    """One FMI 2.0 Co-Simulation instance with its parameters set."""

    def __init__(self, path, identifier, parameters):
        self.md = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        types = {v.name: v.type for v in self.md.modelVariables}
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=extract(str(path)), modelIdentifier=identifier,
                             instanceName=identifier)
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        for name, value in parameters.items():
            if types[name] == "Integer":
                self.fmu.setInteger([self.vr[name]], [int(value)])
            else:
                self.fmu.setReal([self.vr[name]], [float(value)])
        self.fmu.exitInitializationMode()

    def get(self, names):
        return self.fmu.getReal([self.vr[n] for n in names])

    def set(self, names, values):
        self.fmu.setReal([self.vr[n] for n in names], list(values))

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def closed_loop(a_floor, step, seat_parameters, controller_parameters, outputs=("a_seat", "travel"), slope=None):
    """Seat and controller over the floor acceleration samples ``a_floor``
    (one per communication point, ``step`` apart; ``slope``: the floor
    input's rate over each step, passed as its input derivative, else held).
    Returns {output: samples at the points after each step}."""
    seat = Slave(seatfmu.fmu_path(), "SeatSuspension", seat_parameters)
    controller = Slave(seatfmu.controller_path(), "SeatController", controller_parameters)
    sensors, commands = list(SEAT_TO_CONTROLLER), list(CONTROLLER_TO_SEAT)
    rows = []
    t = 0.0
    try:
        for k, a in enumerate(a_floor):
            # Jacobi: every input from the outputs at t, then both FMUs step from t
            measured = seat.get(sensors)
            command = controller.get(commands)
            controller.set([SEAT_TO_CONTROLLER[n] for n in sensors], measured)
            seat.set([CONTROLLER_TO_SEAT[n] for n in commands], command)
            seat.set(["a_floor"], [a])
            if slope is not None:
                seat.fmu.setRealInputDerivatives([seat.vr["a_floor"]], [1], [slope[k]])
            seat.fmu.doStep(t, step)
            controller.fmu.doStep(t, step)
            t = (k + 1) * step
            rows.append(seat.get(outputs))
    finally:
        seat.close()
        controller.close()
    return dict(zip(outputs, np.array(rows).T))


CASES = {
    "passive": ({"damper_model": 1}, {}),
    "MR, on-off skyhook": ({"damper_model": 2}, {"law": 1}),
    "MR, continuous skyhook": ({"damper_model": 2}, {"law": 2}),
    "actuator, force skyhook": ({"damper_model": 3}, {"law": 5, "c_sky": 1500.0}),
}


def main() -> None:
    step, duration, f, amplitude = 1e-3, 6.0, 2.0, 0.01  # a 2 Hz floor sine of 1 cm
    w = 2 * math.pi * f
    t = np.arange(int(round(duration / step))) * step
    a_floor = amplitude * w * w * np.cos(w * t)
    settled = t >= duration - 2.0
    print(f"ISRI seat, rigid load, floor sine {f:g} Hz, {amplitude * 100:g} cm "
          f"(floor acceleration amplitude {amplitude * w * w:.2f} m/s2), last 2 s:")
    for name, (seat_parameters, controller_parameters) in CASES.items():
        out = closed_loop(a_floor, step, seat_parameters, controller_parameters,
                          outputs=("a_seat", "travel", "actuator_power"))
        rms = float(np.sqrt(np.mean(out["a_seat"][settled] ** 2)))
        travel = float(np.ptp(out["travel"][settled]))
        power = float(np.mean(np.maximum(out["actuator_power"][settled], 0.0)))
        print(f"  {name:26s} seat acceleration rms {rms:6.3f} m/s2, travel {travel * 1e3:5.1f} mm p-p"
              + (f", actuator mean positive power {power:5.1f} W" if seat_parameters["damper_model"] == 3 else ""))


if __name__ == "__main__":
    main()
    sys.exit(0)
