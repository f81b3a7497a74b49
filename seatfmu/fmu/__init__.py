"""The FMU layer: find or build the FMU, load it, step it; its parameters as
the model description states them (``parameters``), SSP parameter files
(``ssv``) and the parameter sets shipped as such files (``presets``)."""

from . import parameters, presets, ssv
from .slave import DEFAULT_OUTPUTS, FMIError, SeatFMU, check_parameters, fmu_path

__all__ = ["DEFAULT_OUTPUTS", "FMIError", "SeatFMU", "check_parameters", "fmu_path", "parameters", "presets", "ssv"]
