"""``seatfmu fmu``: the FMU's path (``--fmi 3``: the FMI 3.0 one), or a copy of
it at ``--out FILE`` for another tool. A checkout (editable install) builds
it into build/; an installed package carries a prebuilt one inside."""

from __future__ import annotations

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


def run(args) -> int:
    import shutil

    from .. import results
    from ..fmu import fmu_path
    from ..locations import in_checkout

    if args.rebuild and not in_checkout():
        raise UsageError(f"--rebuild: this seatfmu is an installed package and carries a prebuilt FMU "
                         f"({fmu_path()}); nothing here to rebuild it from: reinstall the package to rebuild "
                         "(pip install --force-reinstall PATH-TO-CHECKOUT), or install a checkout editable "
                         "(pip install -e .), where --rebuild works")
    if args.out is not None:
        results.check_file(args.out)  # before a build: a target we may not write is refused at once
    path = fmu_path(rebuild=args.rebuild, fmi_version=args.fmi)
    if args.out is None:
        print(path)
        return 0

    def copy(tmp):  # the whole FMU or the target untouched; never over a device, FIFO or directory
        shutil.copyfile(path, tmp)
        tmp.chmod(0o644)

    print(results.write_file(args.out, copy))
    return 0
