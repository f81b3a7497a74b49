"""``seatfmu fmu``: the FMU's path (``--fmi 3``: the FMI 3.0 one), or a copy of
it at ``--out FILE`` for another tool. A checkout (editable install) builds
it into build/; an installed package carries a prebuilt one inside."""

from __future__ import annotations

import os
from pathlib import Path

from ..errors import UsageError
from . import options

NAME = "fmu"
HELP = ("print the path of SeatSuspension.fmu (building it in a checkout if needed), or copy it to --out FILE; "
        "--fmi 3 for the FMI 3.0 one")


def add_arguments(p) -> None:
    options.out(p, "copy the FMU to this file (for another tool: OMSimulator, Simulink, Dymola, ...; "
                   "default: none, print the FMU's path)", metavar="FILE.fmu", required=False)
    p.add_argument("--rebuild", action="store_true",
                   help="rebuild it from modelDescription.xml and fmu_src/ (in a checkout; an installed "
                        "package carries a prebuilt FMU: reinstall to rebuild)")
    p.add_argument("--fmi", type=int, choices=[2, 3], default=2,
                   help="FMI version: 2 (SeatSuspension.fmu, default) or 3 (SeatSuspension-fmi3.fmu, FMI 3.0 "
                        "Co-Simulation from the same core, for importers that take FMI 3.0)")


def target(text) -> Path | None:
    """--out FILE: a file name in a writable directory (None: print the path)."""
    if text is None:
        return None
    path = Path(os.path.expanduser(str(text).strip())) if str(text).strip() else None
    if path is None or path.is_dir() or str(text).endswith(("/", os.sep)):
        raise UsageError(f"--out {text!r}: give a file name (e.g. SeatSuspension.fmu), not a directory")
    if not path.parent.is_dir():
        raise UsageError(f"--out {text}: no such directory {path.parent}")
    if not os.access(path.parent, os.W_OK):
        raise UsageError(f"--out {text}: directory {path.parent} is not writable")
    return path


def run(args) -> int:
    import shutil
    import tempfile

    from ..fmu import fmu_path
    from ..locations import in_checkout

    if args.rebuild and not in_checkout():
        raise UsageError(f"--rebuild: this seatfmu is an installed package and carries a prebuilt FMU "
                         f"({fmu_path()}); nothing here to rebuild it from: reinstall the package to rebuild "
                         "(pip install --force-reinstall PATH-TO-CHECKOUT), or install a checkout editable "
                         "(pip install -e .), where --rebuild works")
    copy = target(args.out)
    path = fmu_path(rebuild=args.rebuild, fmi_version=args.fmi)
    if copy is None:
        print(path)
        return 0
    # a temporary name beside the target, then one rename: the target is the whole FMU or untouched
    fd, tmp = tempfile.mkstemp(prefix=f".{copy.name}.", suffix=".tmp", dir=copy.parent)
    os.close(fd)
    try:
        shutil.copyfile(path, tmp)
        os.chmod(tmp, 0o644)
        os.replace(tmp, copy)
    except BaseException:
        os.unlink(tmp)
        raise
    print(copy)
    return 0
