"""Where seatfmu's files are: the package, and the source checkout it may
run from. In a checkout (``pip install -e .``) the FMU and the native
stepping loop are built into ``build/`` on first use and the plans are the
top-level ``plans/``; an installed package (a wheel) carries all three
inside the package directory."""

from __future__ import annotations

from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent  # seatfmu/: a wheel puts the FMUs, the loop and plans/ here
CHECKOUT = PACKAGE_DIR.parent  # the repository root, when this is a source checkout
BUILD_DIR = CHECKOUT / "build"  # where a checkout builds the FMUs and the native loop
FMU_NAME = "SeatSuspension.fmu"
FMU3_NAME = "SeatSuspension-fmi3.fmu"  # FMI 3.0, from the same core (build_fmu.py builds both)
FMU_NAMES = {2: FMU_NAME, 3: FMU3_NAME}


def in_checkout() -> bool:
    """Whether seatfmu runs from a source checkout (the FMU's sources and build script beside it)."""
    return (CHECKOUT / "build_fmu.py").is_file() and (CHECKOUT / "fmu_src").is_dir()


def plans_dir() -> Path:
    """The shipped verification plans: the package's plans/ once installed, the checkout's plans/ in a checkout."""
    packaged = PACKAGE_DIR / "plans"
    return packaged if packaged.is_dir() or not in_checkout() else CHECKOUT / "plans"
