"""seatfmu: a driver seat-suspension model as an FMI 2.0 Co-Simulation FMU,
with the laboratory test harnesses that exercise it.

    seatfmu.fmu_path()            the FMU (built when missing)
    seatfmu.sweep(params, ...)    laboratory sine sweep -> transmissibility
    seatfmu.random_test(params, ...)  random floor vibration -> PSDs, ISO 2631-1 metrics
    seatfmu.presets.parameters(seat, driver)  parameter sets (SSP .ssv files; a name or a path)

The package's folders are its layers, each using only those above it:
``fmu`` (the FMU, its loop and parameter sets), ``lab`` (excitations, tests,
ISO 2631 metrics), ``analysis`` (linearisation, reference model,
cross-check), ``workflows`` (studies, verification plans, fits, optimisation),
then ``report`` and ``cli``.

The names below are imported when first used, so that a command (``seatfmu
random``) loads only what it needs: scipy's optimisers, dask and the
reference model take longer to import than a short run takes.
"""

import importlib

# name -> (module, attribute or None for the module itself)
_LAZY = {
    "crosscheck": (".analysis.crosscheck", None),
    "linearized": (".analysis.linearized", None),
    "reference": (".analysis.reference", None),
    "FMIError": (".fmu", "FMIError"),
    "SeatFMU": (".fmu", "SeatFMU"),
    "fmu_path": (".fmu", "fmu_path"),
    "controller_path": (".fmu", "controller_path"),
    "floor_path": (".fmu", "floor_path"),
    "presets": (".fmu.presets", None),
    "excitation": (".lab.excitation", None),
    "iso2631": (".lab.iso2631", None),
    "random_test": (".lab.random_test", "random_test"),
    "sweep": (".lab.sweep", "sweep"),
    "study": (".workflows.study", None),
}

# subpackage -> the modules in it that ``import seatfmu`` used to load, so
# that ``seatfmu.lab.sweep`` still works after a bare ``import seatfmu``
_SUBPACKAGES = {
    "fmu": (),
    "lab": ("excitation", "iso2631", "random_test", "sweep"),
    "analysis": ("crosscheck", "linearized", "reference"),
    "workflows": ("study",),
}

__all__ = sorted(_LAZY, key=str.lower)


def _version() -> str:
    """The version of the code running: a checkout's pyproject.toml (what an
    editable install or none at all runs), else the installed distribution's."""
    from pathlib import Path

    pyproject = Path(__file__).resolve().parent.parent / "pyproject.toml"
    if pyproject.is_file():
        try:
            import tomllib
        except ImportError:  # Python 3.10
            import tomli as tomllib
        project = tomllib.loads(pyproject.read_text()).get("project", {})
        if project.get("name") == "seatfmu" and "version" in project:
            return project["version"]
    from importlib.metadata import version

    return version("seatfmu")


def __getattr__(name):
    if name == "__version__":
        value = _version()
    elif name in _SUBPACKAGES:
        value = importlib.import_module(f".{name}", __name__)
        for module in _SUBPACKAGES[name]:
            importlib.import_module(f".{name}.{module}", __name__)
    elif name in _LAZY:
        module, attribute = _LAZY[name]
        value = importlib.import_module(module, __name__)
        if attribute is not None:
            value = getattr(value, attribute)
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value  # once: later look-ups are plain attributes
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY) | set(_SUBPACKAGES))
