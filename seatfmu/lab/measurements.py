"""A seat's measurements, as a laboratory reports them: what ``seatfmu fit``
reads.

Two forms, told apart by the CSV header (lines starting with ``#`` are
comments, e.g. the data's source):

- sweep points ``frequency_hz,amplitude_pp_m,quantity,transmissibility[,phase_deg][,point]``:
  ``quantity`` is ``seat`` (a_seat / a_floor) or ``suspension`` (the
  suspension's acceleration / a_floor); ``point`` is ``at`` (the value at that
  frequency, the default) or ``peak`` (the curve's peak value, found at that
  frequency);
- a time record ``time_s,a_floor,a_seat[,travel_m]`` (m/s^2, m).
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

QUANTITIES = ("seat", "suspension")
POINTS = ("at", "peak")
SWEEP_COLUMNS = ("frequency_hz", "amplitude_pp_m", "quantity", "transmissibility")
SWEEP_OPTIONAL = ("phase_deg", "point")
TIME_COLUMNS = ("time_s", "a_floor", "a_seat")
TIME_OPTIONAL = ("travel_m",)


class MeasurementError(ValueError):
    """Bad measurement data: one line naming the file, and the row, column or value."""


@dataclass(frozen=True)
class SweepPoints:
    path: str
    frequency_hz: np.ndarray
    amplitude_pp_m: np.ndarray
    quantity: tuple[str, ...]
    transmissibility: np.ndarray
    phase_deg: np.ndarray  # NaN where not given
    point: tuple[str, ...]

    @property
    def n(self) -> int:
        return len(self.frequency_hz)

    def amplitudes(self) -> list[float]:
        return sorted(set(self.amplitude_pp_m.tolist()))

    def select(self, mask) -> "SweepPoints":
        """The points where ``mask`` is true (e.g. ``pts.amplitude_pp_m != 0.0375``)."""
        mask = np.asarray(mask, dtype=bool)
        return SweepPoints(self.path, self.frequency_hz[mask], self.amplitude_pp_m[mask],
                           tuple(q for q, m in zip(self.quantity, mask) if m), self.transmissibility[mask],
                           self.phase_deg[mask], tuple(p for p, m in zip(self.point, mask) if m))


@dataclass(frozen=True)
class TimeRecord:
    path: str
    time_s: np.ndarray
    a_floor: np.ndarray
    a_seat: np.ndarray
    travel_m: np.ndarray | None

    @property
    def fs(self) -> float:
        return (len(self.time_s) - 1) / (self.time_s[-1] - self.time_s[0])


def _rows(path: Path) -> tuple[list[str], list[list[str]]]:
    try:
        with open(path, newline="") as f:
            lines = [line for line in f if line.strip() and not line.lstrip().startswith("#")]
    except OSError as exc:
        raise MeasurementError(f"{path}: cannot read ({exc.strerror or exc})") from None
    rows = list(csv.reader(lines))
    if not rows:
        raise MeasurementError(f"{path}: no header and no data")
    return [h.strip() for h in rows[0]], rows[1:]


def _number(text: str, path, row: int, column: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise MeasurementError(f"{path}: row {row}, {column} = {text.strip()!r} is not a number") from None
    if not np.isfinite(value):
        raise MeasurementError(f"{path}: row {row}, {column} = {text.strip()!r} is not finite")
    return value


def load(path) -> SweepPoints | TimeRecord:
    """The measurements in ``path``, checked; MeasurementError otherwise."""
    path = Path(path)
    header, rows = _rows(path)
    if set(SWEEP_COLUMNS) <= set(header):
        return _sweep_points(path, header, rows)
    if set(TIME_COLUMNS) <= set(header):
        return _time_record(path, header, rows)
    raise MeasurementError(f"{path}: header {','.join(header)!r} is neither sweep points "
                           f"({','.join(SWEEP_COLUMNS)}[,phase_deg][,point]) nor a time record "
                           f"({','.join(TIME_COLUMNS)}[,travel_m])")


def _columns(path, header, rows, known):
    unknown = [h for h in header if h not in known]
    if unknown:
        raise MeasurementError(f"{path}: unknown column {unknown[0]!r} (known: {', '.join(known)})")
    out = {h: [] for h in header}
    for i, r in enumerate(rows, start=2):
        if len(r) != len(header):
            raise MeasurementError(f"{path}: row {i} has {len(r)} fields, the header {len(header)}")
        for h, v in zip(header, r):
            out[h].append(v.strip())
    return out


def _sweep_points(path, header, rows) -> SweepPoints:
    c = _columns(path, header, rows, SWEEP_COLUMNS + SWEEP_OPTIONAL)
    n = len(rows)
    if n == 0:
        raise MeasurementError(f"{path}: no data rows")
    f = np.array([_number(v, path, i + 2, "frequency_hz") for i, v in enumerate(c["frequency_hz"])])
    a = np.array([_number(v, path, i + 2, "amplitude_pp_m") for i, v in enumerate(c["amplitude_pp_m"])])
    t = np.array([_number(v, path, i + 2, "transmissibility") for i, v in enumerate(c["transmissibility"])])
    phase = np.array([_number(v, path, i + 2, "phase_deg") if v else np.nan
                      for i, v in enumerate(c.get("phase_deg", [""] * n))])
    for name, values in (("frequency_hz", f), ("amplitude_pp_m", a), ("transmissibility", t)):
        bad = np.flatnonzero(values <= 0)
        if bad.size:
            raise MeasurementError(f"{path}: row {bad[0] + 2}, {name} = {values[bad[0]]:g} must be positive")
    quantity = tuple(c["quantity"])
    point = tuple(v or "at" for v in c.get("point", [""] * n))
    for name, values, allowed in (("quantity", quantity, QUANTITIES), ("point", point, POINTS)):
        for i, v in enumerate(values):
            if v not in allowed:
                raise MeasurementError(f"{path}: row {i + 2}, {name} = {v!r} is not one of {', '.join(allowed)}")
    return SweepPoints(str(path), f, a, quantity, t, phase, point)


def _time_record(path, header, rows) -> TimeRecord:
    c = _columns(path, header, rows, TIME_COLUMNS + TIME_OPTIONAL)
    arrays = {h: np.array([_number(v, path, i + 2, h) for i, v in enumerate(c[h])]) for h in c}
    t = arrays["time_s"]
    if len(t) < 2:
        raise MeasurementError(f"{path}: a time record needs at least two rows")
    if np.any(np.diff(t) <= 0):
        i = int(np.flatnonzero(np.diff(t) <= 0)[0])
        raise MeasurementError(f"{path}: row {i + 3}, time_s = {t[i + 1]:g} does not increase")
    return TimeRecord(str(path), t, arrays["a_floor"], arrays["a_seat"], arrays.get("travel_m"))
