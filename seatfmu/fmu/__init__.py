"""The FMU layer: find or build the FMU, load it, step it; its parameters as
the model description states them (``parameters``), SSP parameter files
(``ssv``), the parameter sets shipped as such files (``presets``), and any
other seat FMU under the lab's names (``mapping``)."""

from . import mapping, parameters, presets, ssv
from .mapping import FMUMapping, MappingError, map_fmu, own_mapping, read_mapping
from .slave import DEFAULT_OUTPUTS, FMIError, SeatFMU, check_parameters, controller_path, floor_path, fmu_path

__all__ = ["DEFAULT_OUTPUTS", "FMIError", "FMUMapping", "MappingError", "SeatFMU", "check_parameters", "controller_path", "floor_path",
           "fmu_path",
           "map_fmu", "mapping", "own_mapping", "parameters", "presets", "read_mapping", "ssv"]
