"""A seat of another exporter (pythonfmu), for the harness's any-FMU tests.

A rigid mass on a linear spring and damper above the floor, driven by the
floor acceleration in g (the harness must scale it), with outputs named
unlike ours. Its absolute-acceleration transmissibility is known exactly:
|T| = sqrt((k^2 + (c w)^2) / ((k - m w^2)^2 + (c w)^2)).
The floor input is held over each step (pythonfmu cannot interpolate
inputs); each step is integrated exactly for that constant input with the
matrix exponential of the 2x2 system, so stepping adds no error of its own.
"""

import math

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real

G = 9.80665


class LinearSeat(Fmi2Slave):
    author = "seatfmu tests"
    description = "linear 1-DOF seat: mass on spring and damper above the floor"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.mass = 60.0
        self.stiffness = 6000.0
        self.damping = 400.0
        self.floor_acc_g = 0.0
        self.body_acc = 0.0
        self.stroke = 0.0
        self._v = 0.0
        for name in ("mass", "stiffness", "damping"):
            self.register_variable(Real(name, causality=Fmi2Causality.parameter,
                                        variability=Fmi2Variability.tunable))
        self.register_variable(Real("floor_acc_g", causality=Fmi2Causality.input))
        self.register_variable(Real("body_acc", causality=Fmi2Causality.output))
        self.register_variable(Real("stroke", causality=Fmi2Causality.output))
        self.mode = 1  # an Integer output: the harness must refuse to map it
        self.register_variable(Integer("mode", causality=Fmi2Causality.output, variability=Fmi2Variability.discrete))

    def _step(self, x, v, a0, h):
        """Exact solution over h of x'' = -(k x + c x')/m - a0 (x = z - z0)."""
        m, k, c = self.mass, self.stiffness, self.damping
        wn = math.sqrt(k / m)
        zeta = c / (2.0 * math.sqrt(k * m))
        xs = -a0 * m / k  # the static deflection under a constant a0
        y, yd = x - xs, v
        if zeta < 1.0:
            wd = wn * math.sqrt(1.0 - zeta * zeta)
            e = math.exp(-zeta * wn * h)
            cs, sn = math.cos(wd * h), math.sin(wd * h)
            y1 = e * (y * cs + (yd + zeta * wn * y) / wd * sn)
            yd1 = e * (yd * cs - (wn * y + zeta * yd) / math.sqrt(1.0 - zeta * zeta) * sn)
        else:
            raise ValueError("the test seat is underdamped")
        return xs + y1, yd1

    def do_step(self, current_time, step_size):
        a0 = self.floor_acc_g * G
        self.stroke, self._v = self._step(self.stroke, self._v, a0, step_size)
        self.body_acc = -(self.stiffness * self.stroke + self.damping * self._v) / self.mass
        return True

    def exit_initialization_mode(self):
        self.stroke, self._v = 0.0, 0.0
        self.body_acc = 0.0

    def reset(self):
        self.stroke, self._v, self.body_acc, self.floor_acc_g = 0.0, 0.0, 0.0, 0.0
        self.mass, self.stiffness, self.damping = 60.0, 6000.0, 400.0
