"""What a semi-active or active seat buys, measured as a seat engineer would:
random cab-floor tests of the ISRI seat, with the rigid 56.2 kg load and with
the four_dof driver, on the thesis's class II floor and the ISO 7096 EM3
spectrum, for the passive damper, the MR damper under on-off and continuous
skyhook, and the actuator under the force skyhook, each controller with and
without a 40 ms transport delay (SeatController.fmu in the loop, stepped by
the harness as a Jacobi master: seatfmu.fmu.closed_loop).

    python examples/semi_active_table.py [OUT_DIR] [DURATION_S]

writes OUT_DIR/semi_active_table.csv and .md (default results/semi_active_table,
records of 120 s, seed 0, the first 5 s left out) and prints the table. Every
gain is the default its model description states (SeatController: c_sky
1500 N s/m, c_max 3000 N s/m; the MR damper's mr_* and the actuator's
1000 N and 20 Hz: docs/model.md): nothing is tuned to a result.
"""

from __future__ import annotations

import sys
from pathlib import Path

from seatfmu import presets, report
from seatfmu.fmu.closed_loop import controller
from seatfmu.lab.random_test import random_test

LOADS = {"rigid 56.2 kg": "rigid", "four_dof driver": "four_dof"}
INPUTS = {"class II": "class2", "EM3": "EM3"}
DELAY_S = 0.04
# name -> (damper_model, controller law or None)
DAMPERS = {
    "passive": (1, None),
    "MR, on-off skyhook": (2, "skyhook_on_off"),
    "MR, continuous skyhook": (2, "skyhook"),
    "actuator, force skyhook": (3, "force_skyhook"),
}
COLUMNS = [("load", "load", ""), ("input", "input", ""), ("damper", "damper, law", ""),
           ("delay_ms", "delay (ms)", ".0f"), ("seat_value", "SEAT", ".3f"), ("seat_change_pct", "SEAT vs passive (%)", "+.0f"),
           ("vdv_seat", "VDV (m/s1.75)", ".3f"), ("vdv_change_pct", "VDV vs passive (%)", "+.0f"),
           ("travel_rms_mm", "travel rms (mm)", ".2f"), ("travel_change_pct", "travel rms vs passive (%)", "+.0f"),
           ("stop_impacts", "stop impacts", "d"), ("actuator_mean_power_w", "actuator mean power (W)", ".1f")]


def cases():
    """(load, input, damper, delay) of every row, passive first in each group."""
    for load in LOADS:
        for name in INPUTS:
            for damper, (_, law) in DAMPERS.items():
                for delay in ((None,) if law is None else (0.0, DELAY_S)):
                    yield load, name, damper, delay


def run(load, input_name, damper, delay, duration, seed=0) -> dict:
    model, law = DAMPERS[damper]
    params = presets.parameters("isri", LOADS[load], {"damper_model": model})
    spec = None if law is None else controller(None, {"law": law, "delay": delay})
    result = random_test(params, INPUTS[input_name], duration=duration, seed=seed, controller=spec)
    m = result.metrics
    return {"load": load, "input": input_name, "damper": damper, "delay_ms": 1e3 * (delay or 0.0),
            "seat_value": m["seat_value"], "vdv_seat": m["vdv_seat"], "travel_rms_mm": 1e3 * m["travel_rms_m"],
            "stop_impacts": m["stop_impacts"], "actuator_mean_power_w": m.get("actuator_mean_power_w"),
            "seat_rms_wk": m["seat_rms_wk"]}


def table(duration: float = 120.0, progress: bool = True) -> list[dict]:
    rows, passive = [], None
    for load, input_name, damper, delay in cases():
        row = run(load, input_name, damper, delay, duration)
        if damper == "passive":
            passive = row
        for key, column in (("seat_value", "seat_change_pct"), ("vdv_seat", "vdv_change_pct"),
                            ("travel_rms_mm", "travel_change_pct")):
            row[column] = 100.0 * (row[key] / passive[key] - 1.0)
        rows.append(row)
        if progress:
            print(f"  {load}, {input_name}, {damper}, {row['delay_ms']:.0f} ms: SEAT {row['seat_value']:.3f}",
                  file=sys.stderr)
    return rows


def markdown(rows: list[dict]) -> str:
    def cell(row, key, fmt):
        v = row.get(key)
        return "" if v is None or (key.endswith("pct") and row["damper"] == "passive") \
            or (key == "delay_ms" and row["damper"] == "passive") else format(v, fmt)

    lines = ["| " + " | ".join(label for _, label, _ in COLUMNS) + " |",
             "|" + "|".join("---" if fmt == "" else "---:" for _, _, fmt in COLUMNS) + "|"]
    lines += ["| " + " | ".join(cell(r, k, f) for k, _, f in COLUMNS) + " |" for r in rows]
    return "\n".join(lines)


def main(out_dir="results/semi_active_table", duration="120") -> None:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rows = table(float(duration))
    report.write_csv(out / "semi_active_table.csv", rows, [k for k, _, _ in COLUMNS] + ["seat_rms_wk"])
    text = markdown(rows)
    (out / "semi_active_table.md").write_text(text + "\n", encoding="utf-8")
    print(f"ISRI seat, random floor records of {float(duration):g} s (seed 0), controller gains at their defaults:")
    print(text)
    print(f"wrote {out}/semi_active_table.csv, {out}/semi_active_table.md")


if __name__ == "__main__":
    main(*sys.argv[1:])
