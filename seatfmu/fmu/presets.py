"""Parameter sets of the seat-suspension-driver model, as plain data.

Values are those of Y. Afework (1991), restated in ../shared/MODEL.md:
suspension sets from thesis Table 4.3, driver models from thesis Table 2.3.
Names are the FMU's parameter names (modelDescription.xml); coded
parameters (``driver``, ``damper_mount``) are given here by their names.

A preset is applied to the FMU as start values; nothing here is hidden
inside the FMU.
"""

from __future__ import annotations

import math

# Suspension, cushion and geometry, per seat (thesis Table 4.3).
SEATS: dict[str, dict[str, float | str]] = {
    "isri": {  # under-the-seat cross linkage: damper angle varies with travel
        "ms": 15.0,
        "Kc": 70000.0,
        "Cc": 150.0,
        "K1A": 4900.0,
        "K1B_ext": 10000.0,  # the thesis uses one rate for both stops
        "K1B_comp": 10000.0,
        "beta": 0.075 / 2,  # half the 75 mm between the stops
        "theta": 1.1,  # rad, at mid-ride
        "MH": 0.15,  # m, our choice: the thesis gives only the angle
        "damper_mount": "variable_angle",
        "C1A": 710.0,
        "C1B": 592.0,
        "Vs": 0.032,
        "FCD": 20.0,
        "stiction_ratio": 1.0,
    },
    "sifra": {  # behind-the-seat vertical rail: fixed damper angle
        "ms": 10.0,
        "Kc": 82300.0,
        "Cc": 300.0,
        "K1A": 5300.0,
        "K1B_ext": 69000.0,
        "K1B_comp": 69000.0,
        "beta": 0.10 / 2,
        "theta": 1.22,
        "MH": 0.15,  # unused with a fixed angle
        "damper_mount": "fixed_angle",
        "C1A": 710.0,
        "C1B": 592.0,
        "Vs": 0.032,
        "FCD": 15.0,
        "stiction_ratio": 1.0,
    },
}

# Seated-driver models (thesis Table 2.3, 50th-percentile male). The rigid
# mass is the laboratory load of thesis Table 4.3 (see MODEL.md section 3).
# Parameters a model does not use keep their FMU start values.
DRIVERS: dict[str, dict[str, float | str]] = {
    "rigid": {"driver": "rigid", "m0": 56.2},
    "one_dof": {
        "driver": "one_dof",
        "m0": 14.62,
        "m1": 35.1,
        "C1": 500.1,
        "K1": 27951.4,
    },
    "two_dof": {
        "driver": "two_dof",
        "m0": 14.62,
        "m1": 29.25,
        "m2": 5.85,
        "C1": 364.7,
        "C2": 145.9,
        "K1": 23297.7,
        "K2": 14728.4,
    },
}

def parameters(seat: str = "isri", driver: str = "rigid", overrides: dict | None = None) -> dict:
    """Complete parameter set: the FMU's start values, a seat, a driver
    model, then overrides; coded Integer parameters (``driver``,
    ``damper_mount``) as their codes, as the FMU takes them.

    Raises ValueError naming an unknown seat, driver, parameter or value.
    """
    from .parameters import resolve

    if seat not in SEATS:
        raise ValueError(f"unknown preset {seat!r}; choose one of {', '.join(SEATS)}")
    if driver not in DRIVERS:
        raise ValueError(f"unknown driver {driver!r}; choose one of {', '.join(DRIVERS)}")
    return resolve({**SEATS[seat], **DRIVERS[driver], **(overrides or {})})


def damper_horizontal_distance(p: dict) -> float:
    """HD, horizontal distance between the damper mounts: MH / tan(theta).

    With a variable angle, theta is the mid-ride angle and
    theta(x1) = atan((MH + x1) / HD) (MODEL.md section 4).
    """
    return p["MH"] / math.tan(p["theta"])
