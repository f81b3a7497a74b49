"""A seat's measurements, as a laboratory reports them: what ``seatfmu fit``
reads.

Two forms, told apart by the CSV header (blank lines and lines starting with
``#`` are comments, e.g. the data's source):

- sweep points ``frequency_hz,amplitude_pp_m,quantity,transmissibility[,phase_deg][,point]``:
  ``quantity`` is ``seat`` (a_seat / a_floor) or ``suspension`` (the
  suspension's acceleration / a_floor); ``point`` is ``at`` (the value at that
  frequency, the default) or ``peak`` (the curve's peak value, found at that
  frequency);
- a time record ``time_s,a_floor,a_seat[,travel_m]`` (m/s^2, m), sampled
  uniformly (the FMU runs at a fixed communication step).

Every error is one line naming the file and the line (as an editor numbers
it) or column at fault.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import signal

QUANTITIES = ("seat", "suspension")
POINTS = ("at", "peak")
SWEEP_COLUMNS = ("frequency_hz", "amplitude_pp_m", "quantity", "transmissibility")
SWEEP_OPTIONAL = ("phase_deg", "point")
TIME_COLUMNS = ("time_s", "a_floor", "a_seat")
TIME_OPTIONAL = ("travel_m",)
# A time record's steps may differ by rounding only: the FMU steps at one
# fixed communication step, so a record with real jitter must be resampled
# by the user (who knows how it was recorded), not silently here. Rounding
# is the larger of this and one unit of the last decimal written.
MAX_SAMPLING_JITTER = 1e-6  # max |dt - step| / step, step the median dt
# Default Welch segments for H1: an eighth of the record, so about 15
# half-overlapping Hann segments are averaged (coherence and H1 need several).
SEGMENTS_PER_RECORD = 8


class MeasurementError(ValueError):
    """Bad measurement data: one line naming the file, and the line, column or value."""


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

    def transmissibility(self, nperseg: int | None = None):
        """``(f, H, coherence)``: the H1 estimate of a_seat / a_floor (see
        h1_transmissibility)."""
        return h1_transmissibility(self.a_floor, self.a_seat, self.fs, nperseg)


def h1_transmissibility(a_floor, a_seat, fs: float, nperseg: int | None = None):
    """The H1 estimate of the transmissibility a_seat / a_floor from a record:
    ``(f, H, coherence)`` with ``H = Pxy / Pxx`` (complex) and the magnitude
    squared coherence, all from the same Welch segments (Hann window, half
    overlap, mean removed). H1 is unbiased by noise on the seat signal;
    coherence below 1 says how much of the seat's power the floor does not
    explain (noise, nonlinearity). ``nperseg`` defaults to an eighth of the
    record (about 15 averages; resolution ``8 fs / n``, i.e. 8 / duration Hz).
    The zero-frequency bin (the mean, removed) is left out."""
    x = np.asarray(a_floor, dtype=float)
    y = np.asarray(a_seat, dtype=float)
    if x.shape != y.shape or x.ndim != 1:
        raise ValueError(f"a_floor and a_seat must be 1-D of one length (got {x.shape} and {y.shape})")
    if nperseg is None:
        nperseg = len(x) // SEGMENTS_PER_RECORD
    nperseg = int(nperseg)
    if nperseg < 16 or nperseg > len(x):
        raise ValueError(f"{len(x)} samples cannot make Welch segments of {nperseg} samples "
                         f"(need 16 <= nperseg <= the record's length)")
    kw = dict(fs=fs, window="hann", nperseg=nperseg, noverlap=nperseg // 2, detrend="constant")
    f, pxx = signal.welch(x, **kw)
    _, pxy = signal.csd(x, y, **kw)
    _, coh = signal.coherence(x, y, **kw)
    if not np.any(pxx[1:] > 0):
        raise ValueError("the floor signal has no power: no transmissibility to estimate")
    with np.errstate(divide="ignore", invalid="ignore"):
        h = pxy / pxx
    return f[1:], h[1:], coh[1:]


# -- reading ----------------------------------------------------------------

def _rows(path: Path) -> tuple[int, list[str], list[tuple[int, list[str]]]]:
    """(header line number, header, [(line number, fields)]) with comments and
    blank lines skipped, every row keeping the file's line number."""
    try:
        with open(path, newline="", encoding="utf-8-sig") as f:  # a spreadsheet's byte-order mark is not a column name
            lines = [(i, line) for i, line in enumerate(f, start=1)
                     if line.strip() and not line.lstrip().startswith("#")]
    except OSError as exc:
        raise MeasurementError(f"{path}: cannot read ({exc.strerror or exc})") from None
    except UnicodeDecodeError as exc:
        raise MeasurementError(f"{path}: not a text CSV file ({exc.reason})") from None
    if not lines:
        raise MeasurementError(f"{path}: empty (no header and no data)")
    rows = [(i, next(csv.reader([line]))) for i, line in lines]
    (header_line, header), data = rows[0], rows[1:]
    return header_line, [h.strip() for h in header], data


def _number(text: str, path, line: int, column: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise MeasurementError(f"{path}: line {line}, {column} = {text.strip()!r} is not a number") from None
    if not np.isfinite(value):
        raise MeasurementError(f"{path}: line {line}, {column} = {text.strip()!r} is not finite")
    return value


def load(path) -> SweepPoints | TimeRecord:
    """The measurements in ``path``, checked; MeasurementError otherwise."""
    path = Path(path)
    header_line, header, rows = _rows(path)
    sweep_only = set(SWEEP_COLUMNS + SWEEP_OPTIONAL)
    time_only = set(TIME_COLUMNS + TIME_OPTIONAL)
    if sweep_only & set(header) and not time_only & set(header):
        return _sweep_points(path, header_line, header, rows)
    if time_only & set(header) and not sweep_only & set(header):
        return _time_record(path, header_line, header, rows)
    raise MeasurementError(f"{path}: line {header_line}, header {','.join(header)!r} is neither sweep points "
                           f"({','.join(SWEEP_COLUMNS)}[,phase_deg][,point]) nor a time record "
                           f"({','.join(TIME_COLUMNS)}[,travel_m])")


def _columns(path, header_line, header, rows, required, optional, form, min_rows=2):
    known = required + optional
    unknown = [h for h in header if h not in known]
    if unknown:
        raise MeasurementError(f"{path}: line {header_line}, unknown column {unknown[0]!r} in {form} "
                               f"(known: {', '.join(known)})")
    missing = [h for h in required if h not in header]
    if missing:
        raise MeasurementError(f"{path}: line {header_line}, header {','.join(header)!r} is neither sweep points "
                               f"nor a time record: {form} lack{'s' if form.startswith('a ') else ''} column"
                               f"{'s' if len(missing) > 1 else ''} {', '.join(missing)} "
                               f"(needs {','.join(required)}{''.join(f'[,{o}]' for o in optional)})")
    repeated = [h for h in header if header.count(h) > 1]
    if repeated:
        raise MeasurementError(f"{path}: line {header_line}, column {repeated[0]!r} appears twice")
    if not rows:
        raise MeasurementError(f"{path}: a header and no data rows")
    if len(rows) < min_rows:
        raise MeasurementError(f"{path}: line {rows[0][0]} is the only data row of {form} "
                               f"(one point determines nothing)")
    out = {h: [] for h in header}
    for line, r in rows:
        if len(r) != len(header):
            raise MeasurementError(f"{path}: line {line} has {len(r)} fields, the header {len(header)}")
        for h, v in zip(header, r):
            out[h].append(v.strip())
    return out


def _sweep_points(path, header_line, header, rows) -> SweepPoints:
    c = _columns(path, header_line, header, rows, SWEEP_COLUMNS, SWEEP_OPTIONAL, "sweep points")
    lines = [line for line, _ in rows]
    n = len(rows)

    def numbers(column, blank=None):
        return np.array([blank if (blank is not None and not v) else _number(v, path, line, column)
                         for line, v in zip(lines, c.get(column, [""] * n))])

    f, a, t = numbers("frequency_hz"), numbers("amplitude_pp_m"), numbers("transmissibility")
    phase = numbers("phase_deg", blank=np.nan)
    for name, values in (("frequency_hz", f), ("amplitude_pp_m", a), ("transmissibility", t)):
        bad = np.flatnonzero(values <= 0)
        if bad.size:
            raise MeasurementError(f"{path}: line {lines[bad[0]]}, {name} = {values[bad[0]]:g} must be positive")
    bad = np.flatnonzero(np.abs(phase) > 360)  # NaN (not given) compares False
    if bad.size:
        raise MeasurementError(f"{path}: line {lines[bad[0]]}, phase_deg = {phase[bad[0]]:g} "
                               f"is outside [-360, 360] degrees")
    quantity = tuple(c["quantity"])
    point = tuple(v or "at" for v in c.get("point", [""] * n))
    for name, values, allowed in (("quantity", quantity, QUANTITIES), ("point", point, POINTS)):
        for line, v in zip(lines, values):
            if v not in allowed:
                raise MeasurementError(f"{path}: line {line}, {name} = {v!r} is not one of {', '.join(allowed)}")
    seen = {}
    for line, key in zip(lines, zip(f, a, quantity, point)):
        if key in seen:
            raise MeasurementError(f"{path}: line {line} repeats line {seen[key]} (frequency_hz {key[0]:g}, "
                                   f"amplitude_pp_m {key[1]:g}, quantity {key[2]}, point {key[3]})")
        seen[key] = line
    return SweepPoints(str(path), f, a, quantity, t, phase, point)


def _time_record(path, header_line, header, rows) -> TimeRecord:
    c = _columns(path, header_line, header, rows, TIME_COLUMNS, TIME_OPTIONAL, "a time record")
    lines = [line for line, _ in rows]
    arrays = {h: np.array([_number(v, path, line, h) for line, v in zip(lines, c[h])]) for h in c}
    t = arrays["time_s"]
    dt = np.diff(t)
    if np.any(dt <= 0):
        i = int(np.flatnonzero(dt <= 0)[0])
        raise MeasurementError(f"{path}: line {lines[i + 1]}, time_s = {t[i + 1]:g} does not increase")
    step = float(np.median(dt))  # the record's step: a dropped or displaced sample stands out from it
    # times written as plain decimals are rounded to their last decimal
    # (exponent notation: taken as written to full precision)
    decimals = [len(v.partition(".")[2]) for v in c["time_s"] if "e" not in v.lower()]
    resolution = 10.0 ** -max(decimals) if decimals else 0.0
    allowed = max(MAX_SAMPLING_JITTER, resolution / step)  # the step differences' rounding
    jitter = np.abs(dt - step) / step
    if jitter.max() > allowed * (1 + 1e-9):
        i = int(np.flatnonzero(jitter > allowed * (1 + 1e-9))[0])
        raise MeasurementError(f"{path}: line {lines[i + 1]}, time_s = {c['time_s'][i + 1]} is {dt[i]:.9g} s "
                               f"after the previous sample, the record's step {step:.9g} s: the FMU runs a fixed "
                               f"step, so resample the record uniformly (relative jitter {jitter.max():.2g}, "
                               f"more than rounding, {allowed:.2g})")
    return TimeRecord(str(path), t, arrays["a_floor"], arrays["a_seat"], arrays.get("travel_m"))
