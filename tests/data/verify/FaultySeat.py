"""The pythonfmu LinearSeat with a fault switched on by its parameter ``fault``
(for the watchdog's tests): 1, fmi2DoStep crashes the process (SIGSEGV) once
t >= 0.5 s; 2, fmi2DoStep never returns once t >= 0.5 s; 0, no fault."""

import os
import signal
import time

from pythonfmu import Fmi2Causality, Fmi2Variability, Real

from LinearSeat import LinearSeat


class FaultySeat(LinearSeat):
    description = "linear 1-DOF seat whose fmi2DoStep crashes or hangs on request"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.fault = 0.0
        self.register_variable(Real("fault", causality=Fmi2Causality.parameter,
                                    variability=Fmi2Variability.tunable))

    def do_step(self, current_time, step_size):
        if current_time >= 0.5 and self.fault == 1.0:
            os.kill(os.getpid(), signal.SIGSEGV)
        while current_time >= 0.5 and self.fault == 2.0:
            time.sleep(0.05)
        return super().do_step(current_time, step_size)
