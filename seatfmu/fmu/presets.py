"""Parameter sets of the seat-suspension-driver model: SSP 1.0 parameter
files (``.ssv``) in ``seatfmu/fmu/presets/`` (also in the FMU's
``resources/``), the one place their values are written.

A *seat* file (``isri``, ``sifra``) sets the suspension, cushion and
geometry (thesis Table 4.3); a *driver* file (``rigid``, ``one_dof``,
``two_dof``) sets the ``driver`` code and the body model's parameters
(thesis Table 2.3; the rigid mass is the laboratory load of Table 4.3). A
file that sets ``driver`` is a driver file. Any ``.ssv`` path may stand
where a name does. A preset is applied to the FMU as start values; nothing
here is hidden inside the FMU.
"""

from __future__ import annotations

import math
from functools import lru_cache
from pathlib import Path

from . import ssv

PRESET_DIR = Path(__file__).resolve().with_name("presets")
# The share of a seated person's weight the seat carries (the thesis's rigid
# load: 56.2 kg of a 78.7 kg driver; docs/model.md): a rigid load for a person.
SEATED_FRACTION = 5.0 / 7.0


def available() -> dict[str, Path]:
    """Every preset shipped with the package, by name (the file's stem)."""
    return {p.stem: p for p in sorted(PRESET_DIR.glob("*.ssv"))}


@lru_cache(maxsize=None)
def _read(path: str, mtime_ns: int) -> dict:
    return ssv.read(path)


def _file(path: Path) -> dict:
    return dict(_read(str(path), path.stat().st_mtime_ns))


def _names(driver_files: bool) -> tuple[str, ...]:
    return tuple(n for n, p in available().items() if ("driver" in _file(p)) == driver_files)


def seats() -> tuple[str, ...]:
    """Names of the seat presets (the shipped files that do not set ``driver``)."""
    return _names(False)


def drivers() -> tuple[str, ...]:
    """Names of the driver presets (the shipped files that set ``driver``)."""
    return _names(True)


def load(preset, kind: str | None = None) -> dict:
    """The parameters of a preset: a name (of a ``kind`` preset, "seat" or
    "driver", if given) or the path of any ``.ssv`` file. Raises ValueError
    naming the preset (an SSVError naming the file for a bad file)."""
    text = str(preset)
    names = {"seat": seats, "driver": drivers, None: lambda: tuple(available())}[kind]()
    if text in names:
        return _file(available()[text])
    if text in available():
        raise ValueError(f"{text!r} is not a {kind} preset; choose one of {', '.join(names)} or give an .ssv file")
    try:
        path = Path(text).expanduser()
    except RuntimeError:  # ~user of a user this machine does not have
        raise ssv.SSVError(f"{text}: no such user's home directory ({text.split('/')[0]})") from None
    if text.lower().endswith(".ssv") or path.is_file():
        if not path.is_file():
            raise ssv.SSVError(f"{path}: no such file")
        return _file(path)
    raise ValueError(f"unknown {kind or 'preset'} {text!r}; choose one of {', '.join(names)} or give an .ssv file")


def parameters(seat="isri", driver="rigid", overrides: dict | None = None) -> dict:
    """Complete parameter set: the FMU's start values (model description),
    then the seat file, then the driver file (``None``: none), then
    ``overrides``; coded Integer parameters (``driver``, ``damper_mount``)
    as their codes, as the FMU takes them (``overrides`` may give a code's name).

    ``seat`` and ``driver`` are preset names or ``.ssv`` paths. Raises
    ValueError naming an unknown seat, driver, file, parameter or value.
    """
    from .parameters import resolve

    params = load(seat, "seat")
    if driver is not None:
        params.update(load(driver, "driver"))
    return resolve({**params, **(overrides or {})})


def __getattr__(name):
    # SEATS and DRIVERS: the preset names, read from the files (no values here)
    if name == "SEATS":
        return seats()
    if name == "DRIVERS":
        return drivers()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def damper_horizontal_distance(p: dict) -> float:
    """HD, horizontal distance between the damper mounts: MH / tan(theta).

    With a variable angle, theta is the mid-ride angle and
    theta(x1) = atan((MH + x1) / HD).
    """
    return p["MH"] / math.tan(p["theta"])
