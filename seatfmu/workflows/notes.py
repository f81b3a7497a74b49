"""Notes a verdict carries: what a tester writes in the margin of a test
sheet whether or not a limit asks (stop impacts, friction lock for most of
the record, an input outside its tolerance band, a record too short for the
spectrum). Used by ``seatfmu verify`` (every test) and ``seatfmu exposure``
(every task).
"""

from __future__ import annotations

LOCKED_MOST = 0.5  # friction locks the suspension for more than this share of the record: note it
DEFAULT_INPUT_TOLERANCE = 0.10  # the shipped plans' tolerance, for a note where a plan gives none
# a record shorter than this many periods of the spectrum's lowest frequency is noted: its rms and PSD
# there rest on too few cycles (20 give the Welch estimate at that frequency a few segments of 10 s)
CYCLES_AT_LOWEST = 20


def random_notes(metrics: dict, params: dict, tolerance: float | None = None, lowest_hz: float | None = None) -> list:
    """Notes on one random record (its metrics, as seatfmu.lab.random_test or
    verify reports them): stop impacts, friction lock for most of the record,
    the input outside its tolerance band (``tolerance`` None: the usual
    +-10 %), a record too short for the spectrum's lowest frequency
    ``lowest_hz``."""
    notes = []
    beta = params.get("beta")
    impacts = metrics.get("stop_impacts")
    travel = metrics.get("max_abs_travel_m")
    if impacts:
        reach = f"; travel reached {travel * 1000:.1f} mm" if travel is not None else ""
        stops = f" against the +-{beta * 1000:.1f} mm stops" if beta else ""
        notes.append(f"{impacts} end-stop impact{'s' if impacts != 1 else ''}{reach}{stops}")
    elif travel is not None and beta and travel >= beta:
        notes.append(f"travel reached the end stops ({travel * 1000:.1f} mm, stops at +-{beta * 1000:.1f} mm)")
    lock = metrics.get("friction_locked_fraction")
    if lock is not None and lock > LOCKED_MOST:
        notes.append(f"friction locked the suspension for {100 * lock:.0f} % of the record: the seat mostly moved with "
                     "the floor on its cushion")
    deviation = metrics.get("input_psd_deviation")
    tol = DEFAULT_INPUT_TOLERANCE if tolerance is None else tolerance
    if deviation is not None and deviation > tol:
        which = "the plan's" if tolerance is not None else "a laboratory's usual (none set)"
        notes.append(f"input outside its tolerance band: the floor PSD deviates from the target by "
                     f"{100 * deviation:.2g} % of its peak, beyond {which} +-{100 * tol:.2g} %")
    duration = metrics.get("duration_s")
    if lowest_hz and duration is not None and duration < CYCLES_AT_LOWEST / lowest_hz:
        notes.append(f"record of {duration:g} s is shorter than the {CYCLES_AT_LOWEST / lowest_hz:.3g} s "
                     f"({CYCLES_AT_LOWEST} periods) the spectrum's lowest frequency {lowest_hz:.3g} Hz needs")
    return notes


def sweep_notes(metrics: dict, params: dict) -> list:
    """Notes on a sweep: stop contact, unsettled frequencies."""
    notes = []
    travel, beta = metrics.get("max_abs_travel_m"), params.get("beta")
    if travel is not None and beta and travel >= beta:
        notes.append(f"travel reached the end stops ({travel * 1000:.1f} mm, stops at +-{beta * 1000:.1f} mm)")
    if metrics.get("all_settled") is False:
        notes.append("not steady within the time cap at some frequencies: their transmissibility is transient")
    return notes


