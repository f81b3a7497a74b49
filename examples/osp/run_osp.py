"""Run OspSystemStructure.xml (beside this script) in libcosim: the seat FMU
driven by a floor-signal FMU through an OSP variable connection, as in a
vehicle co-simulation where a_floor comes from the cab model.

The floor signal is FloorSine, a minimal FMU built here from floor_sine.c and
floor_sine.xml with the system C compiler (Linux). Both FMUs and a copy of
the configuration go to OUT_DIR, since OSP configurations name their FMUs
relative to themselves; without OUT_DIR, to a temporary directory removed
afterwards.

    pip install "PATH-TO-SEATFMU[cosim]"   # a clone or wheel of seatfmu, with libcosimpy
    python examples/osp/run_osp.py [OUT_DIR]
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
DURATION_S = 10.0


def build_floor_fmu(out_dir: Path) -> Path:
    """FloorSine.fmu from floor_sine.c (FMI 2.0 headers as shipped in fmpy)."""
    import fmpy

    cc = shutil.which("cc") or shutil.which("gcc")
    if not cc:
        sys.exit("run_osp.py: needs a C compiler (Debian package gcc) to build the floor-signal FMU")
    library = out_dir / "FloorSine.so"
    subprocess.run([cc, "-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-pedantic", "-shared", "-fPIC",
                    f"-I{Path(fmpy.__file__).parent / 'c-code'}", str(HERE / "floor_sine.c"), "-o", str(library),
                    "-lm"], check=True)
    fmu = out_dir / "FloorSine.fmu"
    with zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as zf:
        zf.write(HERE / "floor_sine.xml", "modelDescription.xml")
        zf.write(library, "binaries/linux64/FloorSine.so")
    library.unlink()
    return fmu


def run(out_dir, duration_s: float = DURATION_S) -> dict:
    """Set up OUT_DIR, run the configuration; the floor's and the seat's
    signals after every step (numpy arrays; time in s)."""
    import numpy as np
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    import seatfmu

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    build_floor_fmu(out_dir)
    shutil.copy(seatfmu.fmu_path(), out_dir / "SeatSuspension.fmu")
    config = shutil.copy(HERE / "OspSystemStructure.xml", out_dir / "OspSystemStructure.xml")

    log_output_level(CosimLogLevel.WARNING)
    execution = CosimExecution.from_osp_config_file(str(config))
    observer = CosimObserver.create_time_series()
    execution.add_observer(observer=observer)
    signals = {"a_floor": "floor", "a_seat": "seat", "travel": "seat"}
    slaves = {name: execution.slave_index_from_instance_name(name) for name in ("floor", "seat")}
    refs = {name: {v.name.decode(): v.reference for v in execution.slave_variables(index)}
            for name, index in slaves.items()}
    for variable, slave in signals.items():
        observer.start_time_series(slaves[slave], value_reference=refs[slave][variable],
                                   variable_type=CosimVariableType.REAL)
    n = int(round(duration_s / 1e-3))  # the configuration's BaseStepSize
    assert execution.step(step_count=n), "libcosim failed to step"
    out = {}
    for variable, slave in signals.items():
        times, _, values = observer.time_series_real_samples(slaves[slave], refs[slave][variable], from_step=1,
                                                             sample_count=n)
        out[variable] = np.array(values)
    out["time"] = np.array(times) * 1e-9  # libcosim counts time in nanoseconds
    return out


def main(argv: list[str]) -> int:
    if len(argv) > 1:
        out = run(argv[1])
    else:  # nothing to keep: the FMUs and the configuration are copies
        with tempfile.TemporaryDirectory(prefix="osp_run_") as tmp:
            out = run(tmp)
    last = out["time"] > out["time"][-1] - 1.0
    print(f"last second: floor peak {abs(out['a_floor'][last]).max():.3f} m/s2, "
          f"seat acceleration peak {abs(out['a_seat'][last]).max():.3f} m/s2, "
          f"max |travel| {abs(out['travel'][last]).max() * 1000:.1f} mm")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
