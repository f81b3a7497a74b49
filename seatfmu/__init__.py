"""seatfmu: a driver seat-suspension model as an FMI 2.0 Co-Simulation FMU,
with the laboratory test harnesses that exercise it.

    seatfmu.fmu_path()            the FMU (built when missing)
    seatfmu.sweep(params, ...)    laboratory sine sweep -> transmissibility
    seatfmu.random_test(params, ...)  random floor vibration -> PSDs, ISO 2631-1 metrics
    seatfmu.presets.parameters(seat, driver)  parameter sets (SSP .ssv files; a name or a path)

The package's folders are its layers, each using only those above it:
``fmu`` (the FMU, its loop and parameter sets), ``lab`` (excitations, tests,
ISO 2631 metrics), ``analysis`` (linearisation, reference model,
cross-check), ``workflows`` (studies), then ``report`` and ``cli``.
"""

from .analysis import crosscheck, linearized, reference
from .fmu import FMIError, SeatFMU, fmu_path, presets
from .lab import excitation, iso2631
from .lab.random_test import random_test
from .lab.sweep import sweep
from .workflows import study

__all__ = ["FMIError", "SeatFMU", "crosscheck", "excitation", "fmu_path", "iso2631", "linearized", "presets",
           "random_test", "reference", "study", "sweep"]
__version__ = "0.2.0"
