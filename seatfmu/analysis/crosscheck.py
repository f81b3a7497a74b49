"""The thesis's built-in cross-check: the same sine sweep by the
frequency-domain equivalent linearisation (seatfmu.linearized) and by the
FMU in the time domain, difference per frequency.

The linearisation replaces each nonlinear element by the spring and damper
that store or dissipate the same energy per cycle of a harmonic travel; it
is poor where the travel is far from harmonic: near friction lock-up (the
suspension sticks part of each cycle; the linearisation knows only "locked"
or "sliding"), and at stop impacts.
"""

from __future__ import annotations

import numpy as np

from ..fmu import presets
from . import linearized
from ..lab.sweep import DEFAULT_FREQUENCIES, sweep


def crosscheck(params: dict | None = None, amplitude_pp: float = 0.025, frequencies_hz=DEFAULT_FREQUENCIES,
               workers: int | None = None, progress: bool = False, scheduler: str | None = None) -> list[dict]:
    """One row per frequency, in increasing order: both transmissibilities
    and their difference (%); the FMU's sweep on ``workers`` or a Dask
    ``scheduler`` (seatfmu.lab.executor). The two methods' results are paired by
    frequency (the sweep returns its rows sorted, whatever order it was given)."""
    params = dict(params or presets.parameters())
    freqs = np.unique(np.asarray(frequencies_hz, dtype=float))
    lin = linearized.harmonic_response(params, freqs, amplitude_pp)
    # the vehicle frequency is not needed here: naming a grid frequency costs no extra run
    fmu = sweep(params, [amplitude_pp], list(freqs), vehicle_frequency_hz=float(freqs[0]), workers=workers,
                progress=progress, scheduler=scheduler)
    by_frequency = {r["frequency_hz"]: r for r in fmu.rows if r["on_grid"]}
    rows = []
    for i, f in enumerate(freqs):
        r = by_frequency[float(f)]
        seat_lin, susp_lin = float(lin.T_seat_abs[i]), float(lin.T_suspension_abs[i])
        rows.append({
            "frequency_hz": r["frequency_hz"],
            "seat_linearized": seat_lin,
            "seat_fmu": r["transmissibility_seat"],
            "seat_difference_pct": 100 * (seat_lin / r["transmissibility_seat"] - 1),
            "suspension_linearized": susp_lin,
            "suspension_fmu": r["transmissibility_suspension"],
            "suspension_difference_pct": 100 * (susp_lin / r["transmissibility_suspension"] - 1),
            "travel_linearized_m": float(lin.X[i]),
            "max_abs_travel_fmu_m": r["max_abs_travel_m"],
            "locked_linearized": bool(lin.locked[i]),
            "locked_fmu": r["locked"],
            "stop_contact_fmu": r["stop_contact"],
            "converged_linearized": bool(lin.converged[i]),
        })
    return rows


def sliding_mask(rows: list[dict], margin_hz: float = 0.3) -> np.ndarray:
    """Frequencies where both methods slide freely: not locked in either,
    no stop contact, and at least ``margin_hz`` above the highest frequency
    that either method finds locked."""
    f = np.array([r["frequency_hz"] for r in rows])
    locked = np.array([r["locked_linearized"] or r["locked_fmu"] for r in rows])
    top = f[locked].max() if locked.any() else -np.inf
    stops = np.array([r["stop_contact_fmu"] for r in rows])
    return (f > top + margin_hz) & ~stops


def summarise(rows: list[dict]) -> dict:
    mask = sliding_mask(rows)
    seat = np.abs([r["seat_difference_pct"] for r in rows])
    susp = np.abs([r["suspension_difference_pct"] for r in rows])
    return {
        "max_seat_difference_pct_sliding": float(seat[mask].max()) if mask.any() else None,
        "max_suspension_difference_pct_sliding": float(susp[mask].max()) if mask.any() else None,
        "max_seat_difference_pct_all": float(seat.max()),
        "sliding_from_hz": float(min(r["frequency_hz"] for r, m in zip(rows, mask) if m)) if mask.any() else None,
    }


def write_crosscheck(rows: list[dict], out_dir, params: dict, amplitude_pp: float) -> dict:
    """crosscheck.csv, summary.json and the parameters.ssv used, in out_dir."""
    from pathlib import Path

    from .. import report

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    return {
        "table": report.write_csv(out / "crosscheck.csv", rows),
        "summary": report.write_json(out / "summary.json", {**summarise(rows), "amplitude_pp_m": amplitude_pp,
                                                            "parameters": params}),
        "parameters": report.write_parameters(out, params, "crosscheck"),
    }
