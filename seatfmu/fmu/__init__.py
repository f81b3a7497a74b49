"""The FMU layer: find or build the FMU, load it, step it, and the parameter
sets applied to it as start values."""

from . import presets
from .slave import DEFAULT_OUTPUTS, FMIError, SeatFMU, fmu_path

__all__ = ["DEFAULT_OUTPUTS", "FMIError", "SeatFMU", "fmu_path", "presets"]
