"""The MR damper's force loops (damper_model = 2) under Spencer et al.'s
(1997) test: a 2.5 Hz sine of the damper, 1.5 cm amplitude, at zero and at
full command (0 and 2.25 V), with their prototype's force (mr_force_scale =
1) and with the seat damper's default scale 0.25.

    python examples/mr_damper_loops.py [OUT_DIR]

The FMU prescribes the damper's motion through a seat frame and load of
1e7 kg, which the damper cannot move, on a vertical damper axis; the floor
moves X (1 - cos w t). Prints the force range of the last cycle at each
command and writes OUT_DIR/mr_damper_loops.png (force against displacement
and against velocity), to set beside the paper's Figure of the same test.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

import seatfmu

F_HZ, AMPLITUDE, STEP, CYCLES = 2.5, 0.015, 1e-3, 75  # 30 s: the internal displacement y settles (about 6.5 s)


def loop(command: float, scale: float):
    """(displacement, velocity, force) of the damper over the last cycle."""
    path = seatfmu.fmu_path()
    md = read_model_description(str(path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path)), modelIdentifier="SeatSuspension",
                    instanceName="mr")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    for name, value in {"ms": 1e7, "m0": 1e7, "FCD": 0.0, "theta": math.pi / 2, "mr_force_scale": scale}.items():
        fmu.setReal([vr[name]], [value])
    fmu.setInteger([vr["damper_model"], vr["damper_mount"]], [2, 1])
    fmu.exitInitializationMode()
    w = 2 * math.pi * F_HZ
    n = int(round(CYCLES / F_HZ / STEP))
    rows = []
    for k in range(n):
        t0 = k * STEP
        a0, a1 = AMPLITUDE * w * w * math.cos(w * t0), AMPLITUDE * w * w * math.cos(w * (t0 + STEP))
        fmu.setReal([vr["a_floor"], vr["damper_command"]], [a0, command])
        fmu.setRealInputDerivatives([vr["a_floor"]], [1], [(a1 - a0) / STEP])
        fmu.doStep(t0, STEP)
        rows.append(fmu.getReal([vr["travel"], vr["damper_velocity"], vr["F_damper_axial"]]))
    fmu.terminate()
    fmu.freeInstance()
    x, v, F = np.array(rows[-int(round(1 / F_HZ / STEP)):]).T
    return x - x.mean(), v, F  # displacement about the cycle's middle, as the paper plots it


def main(out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    print(f"MR damper, {F_HZ:g} Hz sine of {AMPLITUDE * 100:g} cm (Spencer et al. 1997's test), last cycle:")
    for scale, style in ((1.0, "-"), (0.25, "--")):
        for command, volts in ((0.0, 0.0), (1.0, 2.25)):
            x, v, F = loop(command, scale)
            print(f"  mr_force_scale {scale:4g}, command {command:g} ({volts:g} V): force {F.min():8.1f} to "
                  f"{F.max():7.1f} N")
            label = f"{volts:g} V, scale {scale:g}"
            axes[0].plot(x * 100, F, style, label=label)
            axes[1].plot(v * 100, F, style, label=label)
    axes[0].set_xlabel("displacement (cm)")
    axes[1].set_xlabel("velocity (cm/s)")
    for ax in axes:
        ax.set_ylabel("axial force (N)")
        ax.grid(True, alpha=0.3)
    axes[1].legend(fontsize=8)
    fig.suptitle(f"Modified Bouc-Wen MR damper, {F_HZ:g} Hz, {AMPLITUDE * 100:g} cm")
    fig.tight_layout()
    fig.savefig(out / "mr_damper_loops.png", dpi=110)
    print(f"wrote {out / 'mr_damper_loops.png'}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("results/mr_damper_loops"))
