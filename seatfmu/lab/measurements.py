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

The same two forms from a laboratory file (UFF dataset 58, MATLAB v5/v7.3,
NI TDMS, HDF5: ``FORMATS``), its channels named by role (``channel_map``;
the layouts each reader takes: docs/fit.md, section 1).

Every error is one line naming the file and the line (as an editor numbers
it), channel or column at fault.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import signal

from ..errors import UsageError
from . import ranges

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


class MeasurementError(UsageError, ValueError):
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
    try:
        rows = [(i, next(csv.reader([line]))) for i, line in lines]
    except csv.Error as exc:  # e.g. a field over the csv module's limit: say where, not only what
        line = next(i for i, text in lines if _unreadable(text))
        raise MeasurementError(f"{path}: line {line}, not a CSV row ({exc})") from None
    (header_line, header), data = rows[0], rows[1:]
    return header_line, [h.strip() for h in header], data


def _unreadable(text: str) -> bool:
    try:
        next(csv.reader([text]))
        return False
    except csv.Error:
        return True


def _line(where) -> str:
    """A row as a message names it: "line 14" of a CSV file (an int), or a
    channel's sample of another format ("seat point 3", a str)."""
    return f"line {where}" if isinstance(where, int) else str(where)


def _number(text: str, path, line: int, column: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise MeasurementError(f"{path}: {_line(line)}, {column} = {text.strip()!r} is not a number") from None
    if not np.isfinite(value):
        raise MeasurementError(f"{path}: {_line(line)}, {column} = {text.strip()!r} is not finite")
    return value


def load(path, channels: dict | None = None) -> SweepPoints | TimeRecord:
    """The measurements in ``path``, checked; MeasurementError otherwise.
    The format goes by the file's suffix (FORMATS): CSV as above, or a
    laboratory format (UFF dataset 58, MATLAB, NI TDMS, HDF5) whose
    channels ``channels`` ({role: name}, :func:`channel_map`) names."""
    path = Path(path)
    fmt = FORMATS.get(path.suffix.lower(), "CSV")
    if fmt != "CSV":
        return _foreign(path, fmt, channels or {})
    if channels:
        raise MeasurementError(f"{path}: a CSV file's columns are named by its header: a channel map is for "
                               f"{', '.join(sorted(set(FORMATS.values()) - {'CSV'}))} files", key="channels")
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
        raise MeasurementError(f"{path}: {_line(rows[0][0])} is the only data row of {form} "
                               f"(one point determines nothing)")
    out = {h: [] for h in header}
    for line, r in rows:
        if len(r) != len(header):
            raise MeasurementError(f"{path}: {_line(line)} has {len(r)} fields, the header {len(header)}")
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
            raise MeasurementError(f"{path}: {_line(lines[bad[0]])}, {name} = {values[bad[0]]:g} must be positive")
        for line, value in zip(lines, values):
            why = ranges.out_of_range(name, float(value))
            if why:
                raise MeasurementError(f"{path}: {_line(line)}, {name} = {value:g} {why}")
    bad = np.flatnonzero(np.abs(phase) > 360)  # NaN (not given) compares False
    if bad.size:
        raise MeasurementError(f"{path}: {_line(lines[bad[0]])}, phase_deg = {phase[bad[0]]:g} "
                               f"is outside [-360, 360] degrees")
    quantity = tuple(c["quantity"])
    point = tuple(v or "at" for v in c.get("point", [""] * n))
    for name, values, allowed in (("quantity", quantity, QUANTITIES), ("point", point, POINTS)):
        for line, v in zip(lines, values):
            if v not in allowed:
                raise MeasurementError(f"{path}: {_line(line)}, {name} = {v!r} is not one of {', '.join(allowed)}")
    seen = {}
    for line, key in zip(lines, zip(f, a, quantity, point)):
        if key in seen:
            raise MeasurementError(f"{path}: {_line(line)} repeats {_line(seen[key])} (frequency_hz {key[0]:g}, "
                                   f"amplitude_pp_m {key[1]:g}, quantity {key[2]}, point {key[3]})")
        seen[key] = line
    return SweepPoints(str(path), f, a, quantity, t, phase, point)


def _time_record(path, header_line, header, rows) -> TimeRecord:
    c = _columns(path, header_line, header, rows, TIME_COLUMNS, TIME_OPTIONAL, "a time record")
    lines = [line for line, _ in rows]
    arrays = {h: np.array([_number(v, path, line, h) for line, v in zip(lines, c[h])]) for h in c}
    for h in ("a_floor", "a_seat", "travel_m"):
        for line, value in zip(lines, arrays.get(h, ())):
            why = ranges.out_of_range(h, float(value))
            if why:
                raise MeasurementError(f"{path}: {_line(line)}, {h} = {value:g} {why}")
    t = arrays["time_s"]
    if t[-1] - t[0] > ranges.MAX_DURATION_S:
        raise MeasurementError(f"{path}: time_s spans {t[-1] - t[0]:g} s, more than {ranges.MAX_DURATION_S:g} s "
                               "(24 h, the longest record a seat test takes)")
    dt = np.diff(t)
    if np.any(dt <= 0):
        i = int(np.flatnonzero(dt <= 0)[0])
        raise MeasurementError(f"{path}: {_line(lines[i + 1])}, time_s = {t[i + 1]:g} does not increase")
    step = float(np.median(dt))  # the record's step: a dropped or displaced sample stands out from it
    # times written as plain decimals are rounded to their last decimal
    # (exponent notation: taken as written to full precision)
    decimals = [len(v.partition(".")[2]) for v in c["time_s"] if "e" not in v.lower()]
    resolution = 10.0 ** -max(decimals) if decimals else 0.0
    allowed = max(MAX_SAMPLING_JITTER, resolution / step)  # the step differences' rounding
    jitter = np.abs(dt - step) / step
    if jitter.max() > allowed * (1 + 1e-9):
        i = int(np.flatnonzero(jitter > allowed * (1 + 1e-9))[0])
        raise MeasurementError(f"{path}: {_line(lines[i + 1])}, time_s = {c['time_s'][i + 1]} is {dt[i]:.9g} s "
                               f"after the previous sample, the record's step {step:.9g} s: the FMU runs a fixed "
                               f"step, so resample the record uniformly (relative jitter {jitter.max():.2g}, "
                               f"more than rounding, {allowed:.2g})")
    if 1.0 / step > ranges.MAX_SAMPLE_RATE_HZ:
        raise MeasurementError(f"{path}: time_s steps by {step:g} s, a sampling rate above "
                               f"{ranges.MAX_SAMPLE_RATE_HZ:g} Hz (resample the record)")
    return TimeRecord(str(path), t, arrays["a_floor"], arrays["a_seat"], arrays.get("travel_m"))


# -- laboratory formats besides CSV ----------------------------------------------
#
# What shaker-table software writes: a laboratory file holds named channels,
# and --channels says which is which (docs/fit.md, section 1). Sweep points
# come from frequency response functions (every frequency of each a point
# "at" it; complex: magnitude and phase, real: magnitude), a time record from
# time histories; both are checked as a CSV file's are, every number read
# exactly (a float's repr round trip), so a fit equals the one from the same
# data as CSV.

FORMATS = {".csv": "CSV", ".uff": "UFF", ".unv": "UFF", ".mat": "MAT", ".tdms": "TDMS", ".h5": "HDF5",
           ".hdf5": "HDF5"}
# what a channel can be; each is looked for under its own name unless mapped
ROLES = ("floor", "seat", "suspension", "travel", "time", "frequency", "amplitude_pp_m")
_PACKAGES = {"UFF": ("pyuff", "pyuff"), "TDMS": ("nptdms", "npTDMS"), "HDF5": ("h5py", "h5py")}
_UFF_TIME, _UFF_FRF = 1, 4  # UFF 58 function types: time response, frequency response function


@dataclass
class Channel:
    """One channel of a laboratory file: its values (real or complex) and,
    where the format keeps it with them, its abscissa (UFF, TDMS waveforms)
    and what it is (``time``, ``frf``); a UFF channel's load case."""

    values: np.ndarray
    x: np.ndarray | None = None
    kind: str | None = None
    load_case: int | None = None


def channel_map(spec: str) -> dict:
    """``--channels``: ``ROLE=NAME,...`` or a mapping file (``.toml``: ``ROLE =
    "NAME"`` lines; ``amplitude_pp_m`` a number, or a table by UFF load case:
    ``[amplitude_pp_m]`` then ``1 = 0.0125``). {role: name or value};
    MeasurementError naming the role or the file."""
    spec = spec.strip()
    if spec.lower().endswith(".toml"):
        try:
            import tomllib
        except ModuleNotFoundError:  # Python < 3.11
            import tomli as tomllib
        try:
            with open(spec, "rb") as f:
                raw = tomllib.load(f)
        except OSError as exc:
            raise MeasurementError(f"{spec}: cannot read ({exc.strerror or exc})", file=spec, key="channels") from None
        except tomllib.TOMLDecodeError as exc:
            raise MeasurementError(f"{spec}: not a TOML file ({exc})", file=spec, key="channels") from None
        where = f"{spec}: "
    else:
        raw, where = {}, ""
        for item in (v.strip() for v in spec.split(",") if v.strip()):
            role, sep, name = item.partition("=")
            if not sep or not name.strip():
                raise MeasurementError(f"{item!r}: expects ROLE=NAME (e.g. seat=Ch2,floor=Ch1) or a "
                                       "mapping file (.toml)", key="channels", value=item)
            raw[role.strip()] = name.strip()
    out = {}
    for role, name in raw.items():
        if role not in ROLES:
            raise MeasurementError(f"{where}{role!r} is not a channel role (roles: {', '.join(ROLES)})",
                                   key="channels", value=role)
        if role == "amplitude_pp_m":
            out[role] = _amplitude_spec(name, where)
        elif not isinstance(name, str):
            raise MeasurementError(f"{where}{role} = {name!r}: a channel name (a string)", key="channels")
        else:
            out[role] = name
    return out


def _amplitude_spec(value, where):
    """A number (every curve's), {load case: number}, or the name of a channel."""
    def number(v, key):
        try:
            a = float(v)
        except (TypeError, ValueError):
            return None
        if not (np.isfinite(a) and a > 0):
            raise MeasurementError(f"{where}{key} = {v!r} must be a positive number (m peak-to-peak)",
                                   key="channels")
        return a

    if isinstance(value, dict):
        out = {}
        for case, v in value.items():
            a = number(v, f"amplitude_pp_m.{case}")
            if a is None:
                raise MeasurementError(f"{where}amplitude_pp_m.{case} = {v!r} is not a number", key="channels")
            out[str(case)] = a
        return out
    a = number(value, "amplitude_pp_m")
    return a if a is not None else str(value)


def _need(fmt: str, path):
    module, package = _PACKAGES[fmt]
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError:
        raise MeasurementError(f"{path}: reading {fmt} files needs the Python package {package} "
                               "(pip install 'seatfmu[lab]')") from None


def _numeric(values) -> np.ndarray | None:
    a = np.asarray(values)
    if a.dtype.names and {"real", "imag"} <= set(a.dtype.names):  # MATLAB v7.3 complex
        a = a["real"] + 1j * a["imag"]
    if not (np.issubdtype(a.dtype, np.number) and a.size):
        return None
    return np.atleast_1d(a.astype(complex if np.iscomplexobj(a) else float)).ravel()


def _read_mat(path) -> dict:
    """MATLAB v4-v7 (scipy.io) or v7.3 (HDF5): its numeric variables."""
    from scipy import io

    try:
        data = io.loadmat(path, squeeze_me=True)
    except NotImplementedError:  # v7.3: an HDF5 file
        return _read_hdf5(path, "MAT")
    except (ValueError, TypeError, OSError) as exc:
        raise MeasurementError(f"{path}: not a MATLAB file ({exc})") from None
    out = {}
    for name, v in data.items():
        a = None if name.startswith("__") else _numeric(v)
        if a is not None:
            out[name] = [Channel(a)]
    return out


def _read_hdf5(path, fmt: str = "HDF5") -> dict:
    """Every numeric dataset, by its path ("run1/seat") and, where unique, its name."""
    h5py = _need("HDF5", path)
    out, short = {}, {}
    try:
        with h5py.File(path, "r") as f:
            def visit(name, obj):
                if isinstance(obj, h5py.Dataset) and not name.startswith("#"):
                    a = _numeric(obj[()])
                    if a is not None:
                        out[name] = [Channel(a)]
                        short.setdefault(name.rsplit("/", 1)[-1], []).append(name)
            f.visititems(visit)
    except OSError as exc:
        raise MeasurementError(f"{path}: not an {'HDF5' if fmt == 'HDF5' else 'MATLAB v7.3'} file ({exc})") from None
    for name, full in short.items():
        if len(full) == 1 and name not in out:
            out[name] = out[full[0]]
    return out


def _read_tdms(path) -> dict:
    """Every channel, by "group/channel" and, where unique, its name; a
    waveform's time (wf_increment, wf_start_offset) kept with it."""
    nptdms = _need("TDMS", path)
    try:
        tdms = nptdms.TdmsFile.read(path)
    except (ValueError, OSError, KeyError) as exc:
        raise MeasurementError(f"{path}: not a TDMS file ({exc})") from None
    out, short = {}, {}
    for group in tdms.groups():
        for ch in group.channels():
            a = _numeric(ch[:])
            if a is None:
                continue
            x = ch.time_track() if "wf_increment" in ch.properties else None
            full = f"{group.name}/{ch.name}"
            out[full] = [Channel(a, x, "time" if x is not None else None)]
            short.setdefault(ch.name, []).append(full)
    for name, full in short.items():
        if len(full) == 1 and name not in out:
            out[name] = out[full[0]]
    return out


def _read_uff(path) -> dict:
    """UFF dataset 58 functions of type 1 (time response) and 4 (frequency
    response function), by response entity name (record 6); the same name
    in several load cases: several curves."""
    pyuff = _need("UFF", path)
    try:
        sets = pyuff.UFF(str(path)).read_sets()
    except Exception as exc:  # noqa: BLE001 - pyuff raises whatever its parser meets
        raise MeasurementError(f"{path}: not a readable UFF file ({type(exc).__name__}: {exc})") from None
    sets = [sets] if isinstance(sets, dict) else list(sets)
    out = {}
    for d in sets:
        if d.get("type") != 58 or d.get("func_type") not in (_UFF_TIME, _UFF_FRF):
            continue
        a = _numeric(d["data"])
        if a is None:
            continue
        name = str(d.get("rsp_ent_name", "")).strip()
        out.setdefault(name, []).append(Channel(a, np.asarray(d["x"], float).ravel(),
                                                "time" if d["func_type"] == _UFF_TIME else "frf",
                                                int(d.get("load_case_id", 0))))
    return out


_READERS = {"UFF": _read_uff, "MAT": _read_mat, "TDMS": _read_tdms, "HDF5": _read_hdf5}


def _foreign(path: Path, fmt: str, mapping: dict) -> SweepPoints | TimeRecord:
    if not path.is_file():
        raise MeasurementError(f"{path}: no such file")
    found = _READERS[fmt](path)

    def name_of(role):
        return mapping.get(role, role)

    def missing(role, what):
        listed = ", ".join(sorted(found)) or "none"
        return MeasurementError(f"{path}: no channel {name_of(role)!r} ({role}: {what}) in this {fmt} file "
                                f"(its channels: {listed}); name it in the channel map: {role}=NAME")

    # sweep points: a frequency channel, or frequency response functions (UFF); else a time record
    points = name_of("frequency") in found or any(c.kind == "frf" for cs in found.values() for c in cs)
    if points:
        return _foreign_points(path, fmt, found, mapping, name_of, missing)
    return _foreign_record(path, found, name_of, missing)


def _foreign_points(path, fmt, found, mapping, name_of, missing) -> SweepPoints:
    rows = []
    if not any(name_of(q) in found for q in QUANTITIES):
        raise missing("seat", "the seat's transmissibility, or suspension: the suspension's")
    amp = mapping.get("amplitude_pp_m", "amplitude_pp_m")
    for q in QUANTITIES:
        for c in found.get(name_of(q), []):
            n = c.values.size
            if c.x is not None and c.kind == "frf":
                f = c.x
            elif name_of("frequency") in found:
                f = found[name_of("frequency")][0].values.real
            else:
                raise missing("frequency", "the frequencies of the transmissibility")
            if isinstance(amp, float):
                a = np.full(n, amp)
            elif isinstance(amp, dict):
                case = str(c.load_case)
                if case not in amp:
                    raise MeasurementError(f"{path}: {name_of(q)!r} of load case {case}: no amplitude_pp_m for "
                                           f"it in the mapping (load cases given: {', '.join(amp)})")
                a = np.full(n, amp[case])
            elif amp in found:
                a = found[amp][0].values.real
            else:
                raise missing("amplitude_pp_m", "the peak-to-peak floor displacement of each point, a channel "
                                                "or a number: amplitude_pp_m=0.025 in the channel map")
            for what, v in (("frequencies", f), ("amplitudes", a)):
                if v.size != n:
                    raise MeasurementError(f"{path}: {name_of(q)!r} has {n} values, its {what} {v.size}")
            t = c.values
            phase = np.degrees(np.angle(t)) if np.iscomplexobj(t) else None
            for k in range(n):
                rows.append((f"{q} point {k + 1} ({name_of(q)!r})",
                             [repr(float(f[k])), repr(float(a[k])), q, repr(float(abs(t[k]))),
                              repr(float(phase[k])) if phase is not None else "", "at"]))
    return _sweep_points(path, 0, list(SWEEP_COLUMNS + SWEEP_OPTIONAL), rows)


def _foreign_record(path, found, name_of, missing) -> TimeRecord:
    if name_of("floor") not in found:
        raise missing("floor", "the floor acceleration of a time record, or seat/suspension with frequency for "
                               "sweep points")
    if name_of("seat") not in found:
        raise missing("seat", "the seat acceleration")
    floor, seat = found[name_of("floor")][0], found[name_of("seat")][0]
    travel = found[name_of("travel")][0] if name_of("travel") in found else None
    if name_of("time") in found:
        t = found[name_of("time")][0].values.real
    elif floor.x is not None:
        t = floor.x
    else:
        raise missing("time", "the sample times (or a waveform's own, in UFF and TDMS)")
    columns = [("time_s", t), ("a_floor", floor.values), ("a_seat", seat.values)] + (
        [("travel_m", travel.values)] if travel is not None else [])
    for (label, v) in columns[1:]:
        if np.iscomplexobj(v):
            raise MeasurementError(f"{path}: {label} is complex: a time record is real")
        if v.size != t.size:
            raise MeasurementError(f"{path}: {label} has {v.size} samples, the time {t.size}")
    # times in exponent notation (17 digits, exact): the jitter check takes them as written
    rows = [(f"sample {i + 1}", [f"{float(t[i]):.16e}"] + [repr(float(v[i].real)) for _, v in columns[1:]])
            for i in range(t.size)]
    return _time_record(path, 0, [h for h, _ in columns], rows)
