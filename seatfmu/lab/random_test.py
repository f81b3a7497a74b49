"""Random cab-floor vibration test on the FMU: PSDs and ride metrics.

The floor acceleration is synthesised from a target PSD (docs/model.md
section 7) or read from a measured CSV, fed to the FMU at the sample rate
``fs`` as value plus slope (so the FMU sees the piecewise-linear signal
through the samples), and the responses are assessed as ISO 2631-1 asks,
plus the thesis's ISO 2631 (1985) fatigue-decreased-proficiency comparison. The first ``settle_s`` seconds,
where the seat starts from rest, are left out of every metric.

Any seat FMU can be tested (``mapping``, seatfmu.fmu.mapping): the metrics
its outputs cannot give are left out and ``notes`` says which. An FMU of
another exporter always runs in a worker process.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..fmu import presets
from . import excitation, iso2631
from .ranges import MAX_ACCELERATION as MAX_ABS_FLOOR  # m/s2, about 100 g: beyond any cab floor or shaker
from .ranges import MAX_SAMPLE_RATE_HZ, MIN_SAMPLE_RATE_HZ
from .ranges import MIN_DURATION_S as MIN_RECORD_S  # a PSD needs whole segments after the settling time

# Read at every step (one fmi2GetReal); the stop-impact counter once a chunk.
RANDOM_OUTPUTS = ("a_seat", "a_suspension", "travel")
FDP_HOURS = (1.0, 2.5, 4.0, 8.0)  # the thesis's exposure limits


@dataclass
class RandomResult:
    metrics: dict
    psd: dict              # frequency_hz and the Welch PSDs of floor, seat, suspension, travel
    bands: dict            # third-octave band rms of the seat and the FDP limits
    excerpt: dict          # the window around the worst event (largest |a_seat|): time_s, a_floor, a_seat, ...
    fs: float
    input_label: str
    params: dict = field(default_factory=dict)
    target_psd: np.ndarray | None = None  # the target floor PSD at psd["frequency_hz"] (None: a measured record)
    notes: list = field(default_factory=list)  # the metrics the FMU's outputs could not give
    settle_s: float = 0.0  # the start left out of every metric
    fmu: str | None = None  # the FMU of another exporter it ran on (None: ours)
    controller: dict | None = None  # the controller in the loop (seatfmu.fmu.closed_loop.Controller.describe)


# Bounds of a floor record that a random test can assess: ISO 2631-1's Wk
# weighting reaches 80 Hz (its band-limiting low-pass sits at 100 Hz, so the
# sample rate must be well above 200 Hz), and a sample rate far above what the
# seat can respond to only multiplies the work.
# (their values: seatfmu.lab.ranges, the one set of ranges, imported above)
SYNTHESIS_BAND_HZ = (0.2, 40.0)  # a synthesised record's components lie in this band
_BLOCK = 65536  # components or samples handled at once: constant working memory
# Up to this many samples a period (35 min at 1 kHz) a sum of sines comes from
# one inverse FFT, exactly as sum_of_sines computes it; above, in pieces (the
# same numbers to rounding, about 1e-15 of the signal) to hold less memory.
_ONE_FFT_MAX = 2**21


class FloorRecord:
    """The floor acceleration at ``n`` samples, handed out in pieces:
    ``values(i, j)`` is a[i..j] (j included), ``times(i, j)`` their times.
    A synthesised record holds at most the record itself (8 bytes a sample)
    plus constant working memory, or nothing at all (streamed)."""

    n: int
    fs: float
    label: str

    def times(self, i: int, j: int) -> np.ndarray:
        return np.arange(i, j + 1) / self.fs  # as np.arange(n) / fs sliced

    def values(self, i: int, j: int) -> np.ndarray:
        raise NotImplementedError

    def whole(self) -> tuple[np.ndarray, np.ndarray]:
        return self.times(0, self.n - 1), self.values(0, self.n - 1)

    def samples(self, n: int) -> np.ndarray:
        """a[0..n-1] (the values :meth:`whole` gives) as an array the caller
        may overwrite: one array, for a check of the whole record that holds
        no more than the record itself."""
        return self.values(0, self.n - 1)[:n]


class _SinesRecord(FloorRecord):
    """Sum of sines with random phases, the components and phases of
    seatfmu.lab.excitation.sum_of_sines (same band integrals, same random
    draws). One period of M = fs/df samples is held; up to _ONE_FFT_MAX
    samples it is one inverse FFT, as sum_of_sines does; above, the
    inverse FFT in L interleaved pieces of M/L samples each (a_k for k = r,
    r + L, ...: an inverse FFT of length M/L of the components turned by
    exp(2 pi i k r / M), exact because every component lies below (M/L)/2),
    so that besides the period only M/L-sized buffers are needed. Without an
    integer period the samples are summed directly, a block at a time, as
    sum_of_sines does."""

    def __init__(self, psd, duration, fs, seed, f_min, f_max, df):
        from .excitation import band_integrals, component_indices, n_samples, psd_function

        fun = psd_function(psd)
        self.n = n_samples(duration, fs)
        self.fs = fs = float(fs)
        df = float(df)
        self.k = component_indices(fs, df, f_min, f_max)
        k_hi = int(self.k[-1])
        fk = self.k * df
        self.amp = np.empty(self.k.size)
        for b in range(0, self.k.size, _BLOCK):
            self.amp[b:b + _BLOCK] = np.sqrt(2.0 * np.maximum(band_integrals(fun, fk[b:b + _BLOCK], df), 0.0))
        self.phi = np.random.default_rng(seed).uniform(0.0, 2 * math.pi, self.k.size)
        self.w = 2 * math.pi * fk
        m_real = fs / df
        m = int(round(m_real))
        # the period is computed when first read: a record made only to check
        # the arguments (seatfmu random does so before it runs) costs nothing
        self._period_args = (m, k_hi) if abs(m_real - m) <= 1e-9 * m_real else None
        self._period_cache = None
        if self._period_args is not None:
            self.w = None

    @property
    def period(self) -> np.ndarray | None:
        """One period of the record (None: no integer period)."""
        if self._period_cache is None and self._period_args is not None:
            self._period_cache = self._period(*self._period_args)
        return self._period_cache

    def _period(self, m: int, k_hi: int) -> np.ndarray:
        # the most pieces (least memory) that divide the period and keep every component below their Nyquist
        pieces = 1 if m <= _ONE_FFT_MAX else \
            next((L for L in range(16, 1, -1) if m % L == 0 and (m // L) > 2 * k_hi), 1)
        if pieces == 1:
            spec = np.zeros(m // 2 + 1, dtype=complex)
            spec[self.k] = 0.5 * m * self.amp * np.exp(1j * (self.phi - math.pi / 2))
            return np.fft.irfft(spec, n=m)
        size = m // pieces
        period = np.empty(m)
        spec = np.zeros(size // 2 + 1, dtype=complex)
        for r in range(pieces):
            for b in range(0, self.k.size, _BLOCK):
                k = self.k[b:b + _BLOCK]
                turn = 2 * math.pi * ((k * r) % m) / m  # exp(2 pi i k r / M), the product reduced exactly
                spec[k] = 0.5 * self.amp[b:b + _BLOCK] * np.exp(1j * (self.phi[b:b + _BLOCK] - math.pi / 2 + turn))
            np.fft.irfft(spec, n=size, norm="forward", out=period[r::pieces])
        return period

    def samples(self, n: int) -> np.ndarray:
        if self._period_args is not None and n == self._period_args[0]:
            # exactly one period: the period itself, given away (read again, it would be made again)
            period, self._period_cache = self.period, None
            return period
        return self.values(0, n - 1)

    def values(self, i, j):
        period = self.period
        if period is not None:  # periodic: a[k] = period[k mod M], copied a slice at a time
            m, out = period.size, np.empty(j + 1 - i)
            done = 0
            while done < out.size:
                start = (i + done) % m
                take = min(m - start, out.size - done)
                out[done:done + take] = period[start:start + take]
                done += take
            return out
        t = self.times(i, j)
        a = np.empty(t.size)
        block = max(1, int(2_000_000 // self.k.size))
        for i0 in range(0, t.size, block):
            a[i0:i0 + block] = np.sin(np.outer(t[i0:i0 + block], self.w) + self.phi) @ self.amp
        return a


class _GaussianRecord(FloorRecord):
    """Stationary Gaussian noise with a target PSD, streamed: white noise
    from numpy.random.default_rng(seed), drawn piece by piece, through a
    linear-phase FIR filter whose gain is sqrt(S(f) fs / 2) (zero at DC and
    outside [f_min, f_max]), designed by frequency sampling over ``fir_s``
    seconds and a Hann window (a PSD resolution of about 2 / fir_s Hz). The
    filter starts on noise drawn before t = 0, so the record is stationary
    from its first sample. Memory is constant: the filter and the last
    ``fir_s`` seconds of noise. Values must be asked for in order."""

    def __init__(self, psd, duration, fs, seed, f_min, f_max, fir_s: float = 32.0):
        from scipy.signal.windows import hann

        from .excitation import n_samples, psd_function

        fun = psd_function(psd)
        self.n = n_samples(duration, fs)
        self.fs = fs = float(fs)
        taps = 2 ** max(4, math.ceil(math.log2(fir_s * fs)))
        f = np.fft.rfftfreq(taps, 1.0 / fs)
        gain = np.sqrt(np.maximum(np.asarray(fun(f), dtype=float), 0.0) * fs / 2.0)
        gain[(f <= 0.0) | (f < f_min) | (f > (fs / 2 if f_max is None else f_max))] = 0.0
        self.h = np.roll(np.fft.irfft(gain, n=taps), taps // 2) * hann(taps, sym=False)
        self.rng = np.random.default_rng(seed)
        self.noise = self.rng.standard_normal(taps - 1)  # before t = 0
        self.next = 0  # index of the next sample not yet handed out
        self.last = None  # the last sample handed out (asked again as the start of the next piece)

    def values(self, i, j):
        from scipy.signal import oaconvolve

        if not (i == self.next or (i == self.next - 1 and self.last is not None)):
            raise ValueError("a streamed Gaussian record is read in order")
        new = j + 1 - self.next
        parts = [] if i == self.next else [self.last]
        if new > 0:
            w = np.concatenate([self.noise, self.rng.standard_normal(new)])
            parts.append(oaconvolve(w, self.h, mode="valid"))
            self.noise = w[-(self.h.size - 1):]
            self.next = j + 1
        out = np.concatenate(parts) if len(parts) > 1 else parts[0]
        self.last = out[-1:]
        return out


class _MeasuredRecord(FloorRecord):
    def __init__(self, path):
        t, a = excitation.read_floor_csv(path)
        self.t, self.a = t - t[0], a
        self.n = len(t)
        self.fs = 1.0 / float(np.median(np.diff(t)))
        self.label = f"measured floor {path}"
        bad = np.abs(a) > MAX_ABS_FLOOR
        if bad.any():
            i = int(np.argmax(bad))
            raise ValueError(f"{path}: a_floor = {a[i]:g} m/s2 at time {t[i]:g} s is beyond "
                             f"{MAX_ABS_FLOOR:g} m/s2 (about 100 g)")
        if not MIN_SAMPLE_RATE_HZ <= self.fs <= MAX_SAMPLE_RATE_HZ:
            raise ValueError(f"{path}: sample rate {self.fs:g} Hz (step {1 / self.fs:g} s) is outside "
                             f"{MIN_SAMPLE_RATE_HZ:g}-{MAX_SAMPLE_RATE_HZ:g} Hz")
        if self.t[-1] < MIN_RECORD_S:
            raise ValueError(f"{path}: a record of {self.t[-1]:g} s ({self.n} samples) is shorter than "
                             f"{MIN_RECORD_S:g} s")

    def times(self, i, j):
        return self.t[i:j + 1]

    def values(self, i, j):
        return self.a[i:j + 1]

    def samples(self, n: int) -> np.ndarray:
        return self.a[:n].copy()  # the record's own array stays as read


def _check_band_power(psd, f_min: float, f_max: float, what) -> None:
    """Refuse a target PSD with no power in the synthesis band (all zero, or outside it)."""
    f = np.linspace(f_min, f_max, 20001)
    s = np.asarray(psd(f), dtype=float)
    if not np.all(np.isfinite(s)) or not np.any(s > 0):
        raise ValueError(f"{what}: the PSD has no power in {f_min:g}-{f_max:g} Hz "
                         "(all zero there, or non-finite): nothing to synthesise")


def floor_record(spectrum=None, duration: float = 120.0, fs: float = 1000.0, seed: int = 0,
                 floor_csv=None, method: str = "sines", phi_max: float | None = None,
                 f_min: float = SYNTHESIS_BAND_HZ[0], f_max: float = SYNTHESIS_BAND_HZ[1]) -> FloorRecord:
    """The floor input of a random test, as a :class:`FloorRecord`; see :func:`floor_input`."""
    if floor_csv is not None:
        return _MeasuredRecord(floor_csv)
    name = spectrum if not str(spectrum).lower().endswith(".csv") else excitation.read_psd_csv(spectrum)
    if phi_max is not None and str(spectrum).lower() not in ("class1", "class2"):
        raise ValueError(f"phi_max applies to the thesis spectra class1 and class2, not {spectrum!r}")
    if phi_max is not None and not (math.isfinite(phi_max) and phi_max > 0):
        raise ValueError(f"phi_max = {phi_max!r} must be a positive finite PSD level")
    if seed is not None and not (isinstance(seed, (int, np.integer)) and seed >= 0):
        raise ValueError(f"seed = {seed!r} must be a non-negative integer")
    kw = {} if phi_max is None else {"phi_max": phi_max}
    psd = excitation.psd_function(name, **kw)
    _check_band_power(psd, f_min, f_max, spectrum)
    n_duration = duration + 1.0 / fs  # one sample more: the value at the end of the last step
    if method == "sines":
        record = _SinesRecord(psd, n_duration, fs, seed, f_min, f_max, df=1.0 / duration)
    elif method == "gaussian":
        record = _GaussianRecord(psd, n_duration, fs, seed, f_min, f_max)
    else:
        raise ValueError(f"unknown synthesis method {method!r} (sines or gaussian)")
    record.label = f"{spectrum} ({'sum of sines' if method == 'sines' else 'Gaussian noise'}, seed {seed})"
    return record


def floor_input(spectrum=None, duration: float = 120.0, fs: float = 1000.0, seed: int = 0,
                floor_csv=None, method: str = "sines", phi_max: float | None = None,
                f_min: float = 0.2, f_max: float = 40.0):
    """(t, a, slope, label): floor acceleration at t[k] with the slope to use
    over [t[k], t[k+1]); len(t) = len(a) = len(slope) + 1. The whole record
    of :func:`floor_record` (a random test reads it in pieces instead)."""
    record = floor_record(spectrum, duration, fs, seed, floor_csv, method, phi_max, f_min, f_max)
    t, a = record.whole()
    return t, a, np.diff(a) / np.diff(t) if floor_csv is not None else np.diff(a) * record.fs, record.label


def _sumsq(x: np.ndarray) -> float:
    """sum(x * x) without BLAS: numpy's ``x @ x`` calls a multithreaded BLAS
    dot whose threads, on a busy machine, cost some fifty times the sum
    itself (2.8 ms against 0.06 ms for 60 000 samples)."""
    return float(np.einsum("i,i->", x, x))


class _Welch:
    """Welch PSDs (periodic Hann window, 50 % overlap, constant detrend, one
    sided density, mean of the segment periodograms) of several channels
    fed in pieces (rows of a 2-D array): each call adds the whole segments
    it completes, so the result equals one scipy.signal.welch call on the
    whole record, channel by channel."""

    def __init__(self, fs: float, nperseg: int, channels: int):
        self.fs, self.nper = fs, nperseg
        self.hop = nperseg - int(round(0.5 * nperseg))
        self.window = 0.5 - 0.5 * np.cos(2 * math.pi * np.arange(nperseg) / nperseg)
        self.buf = np.empty((channels, 0))
        self.acc = np.zeros((channels, nperseg // 2 + 1))
        self.count = 0

    def add(self, x: np.ndarray) -> None:
        buf = np.concatenate([self.buf, x], axis=1)
        if buf.shape[1] >= self.nper:
            nseg = 1 + (buf.shape[1] - self.nper) // self.hop
            for k in range(nseg):  # a segment at a time: small temporaries, half the time of one batch
                seg = buf[:, k * self.hop:k * self.hop + self.nper]
                seg = seg - seg.mean(axis=1, keepdims=True)
                seg *= self.window
                spec = np.fft.rfft(seg, axis=1)
                self.acc += spec.real ** 2 + spec.imag ** 2
            self.count += nseg
            buf = buf[:, nseg * self.hop:]
        self.buf = buf

    def result(self) -> tuple[np.ndarray, np.ndarray]:
        """Frequencies and the PSDs, one row a channel."""
        if self.count == 0:
            raise ValueError("record shorter than one PSD segment")
        psd = self.acc / (self.count * self.fs * _sumsq(self.window))
        psd[:, 1:-1 if self.nper % 2 == 0 else None] *= 2  # one-sided: all but DC (and Nyquist) twice
        return np.fft.rfftfreq(self.nper, 1.0 / self.fs), psd


class Assessor:
    """ISO 2631-1 metrics, PSDs and band rms, accumulated chunk by chunk so
    that a long record is never held in memory.

    The Wk filters run from the first sample (no start-up transient in the
    metrics); everything else counts only the chunks added with
    ``settling=False``. Definitions as in seatfmu.iso2631.
    """

    PSD_KEYS = ("floor", "seat", "suspension", "travel")

    def __init__(self, fs: float, kept_duration_s: float, beta: float, segment_s: float = 10.0, tau: float = 1.0):
        from scipy.signal import sosfilt  # here: importing scipy.signal takes longer than a short run

        self.fs, self.beta, self.sosfilt = fs, beta, sosfilt
        self.sos = iso2631.weighting_sos(fs)
        self.zi = np.zeros((self.sos.shape[0], 2, 2))  # floor and seat, filtered together
        nper = int(round(min(segment_s, kept_duration_s / 4) * fs))
        self.welch = _Welch(fs, nper, len(self.PSD_KEYS))
        self.n_tau = max(int(round(tau * fs)), 1)
        self.tail = np.empty(0)  # last n_tau - 1 squared weighted seat samples, for the running rms
        self.sums = dict.fromkeys(("n", "floor2", "floor_w2", "seat2", "seat_w2", "seat_w4", "travel2"), 0.0)
        self.peak_seat_w = self.max_travel = self.max_run = 0.0
        self.impacts_start = self.impacts_end = 0

    def add(self, a_floor: np.ndarray, out: dict, impacts: int, settling: bool = False) -> None:
        """One chunk: floor acceleration and FMU outputs at its samples, and
        the stop-impact counter at its end."""
        (floor_w, seat_w), self.zi = self.sosfilt(self.sos, np.stack([a_floor, out["a_seat"]]), zi=self.zi)
        if settling:
            self.impacts_start = self.impacts_end = int(impacts)
            return
        self.impacts_end = int(impacts)
        fl, fw, se, sw, tr = a_floor, floor_w, out["a_seat"], seat_w, out["travel"]
        sw2 = sw * sw
        s = self.sums
        s["n"] += len(fl)
        s["floor2"] += _sumsq(fl)
        s["floor_w2"] += _sumsq(fw)
        s["seat2"] += _sumsq(se)
        s["seat_w2"] += float(np.sum(sw2))
        s["seat_w4"] += _sumsq(sw2)
        s["travel2"] += _sumsq(tr)
        self.peak_seat_w = max(self.peak_seat_w, float(np.abs(sw).max()))
        self.max_travel = max(self.max_travel, float(np.abs(tr).max()))
        # running rms over tau, linear integration, zero before the record (iso2631.running_rms)
        sq = np.concatenate([self.tail, sw2])
        c = np.concatenate([[0.0], np.cumsum(sq)])
        ends = np.arange(len(self.tail) + 1, len(sq) + 1)
        window = c[ends] - c[np.maximum(ends - self.n_tau, 0)]
        self.max_run = max(self.max_run, float(window.max()))
        self.tail = sq[-(self.n_tau - 1):] if self.n_tau > 1 else np.empty(0)
        self.welch.add(np.stack([fl, se, out["a_suspension"], tr]))

    def result(self) -> tuple[dict, dict, dict]:
        s, fs = self.sums, self.fs
        n = s["n"]
        f, rows = self.welch.result()
        psd = {"frequency_hz": f, **dict(zip(self.PSD_KEYS, rows))}
        g_seat = psd["seat"]
        exposure = iso2631.fdp_exposure_hours(f, g_seat)
        bands = iso2631.third_octave_bands(1.0, 80.0)
        seat_w_rms = np.sqrt(s["seat_w2"] / n)
        metrics = {
            "floor_rms": float(np.sqrt(s["floor2"] / n)),
            "floor_rms_wk": float(np.sqrt(s["floor_w2"] / n)),
            "seat_rms": float(np.sqrt(s["seat2"] / n)),
            "seat_rms_wk": float(seat_w_rms),
            "seat_value": float(seat_w_rms / np.sqrt(s["floor_w2"] / n)),
            "vdv_seat": float((s["seat_w4"] / fs) ** 0.25),
            "mtvv_seat": float(np.sqrt(self.max_run / self.n_tau)),
            "crest_factor_seat": float(self.peak_seat_w / seat_w_rms),
            "max_abs_travel_m": self.max_travel,
            "travel_rms_m": float(np.sqrt(s["travel2"] / n)),
            "stop_impacts": self.impacts_end - self.impacts_start,
            "fdp_exposure_hours": exposure.hours,
            "fdp_status": exposure.status,
            "fdp_limiting_band_hz": exposure.limiting_band_hz,
            "duration_s": n / fs,
            "beta_m": self.beta,
        }
        band_table = {"centre_hz": bands.centre, "nominal_hz": bands.nominal,
                      "seat_rms": iso2631.band_rms_from_psd(f, g_seat, bands.centre)}
        for h in FDP_HOURS:
            band_table[f"fdp_limit_{h:g}h"] = iso2631.fdp_limit(bands.centre, h)
        return metrics, psd, band_table


# the metrics each lab output is needed for
UNAVAILABLE = {"travel": ("max_abs_travel_m", "travel_rms_m"), "stop_impacts": ("stop_impacts",),
               "a_suspension": ("friction_locked_fraction",)}


def _record_warnings(params: dict, settle_s: float, f: np.ndarray) -> list[str]:
    """What makes a record too short to trust: the seat's start from rest
    not yet decayed (the cushion mode, time constant 2 m0 / Cc, is the least
    damped), or a PSD resolution coarser than the 0.1 Hz the thesis spectra
    need (their bandwidth is 0.3 Hz)."""
    warnings = []
    if params.get("Cc", 0) > 0 and "m0" in params and settle_s < 4 * 2 * params["m0"] / params["Cc"]:
        warnings.append(f"settling time {settle_s:.3g} s is shorter than 4 cushion time constants "
                        f"({8 * params['m0'] / params['Cc']:.3g} s): start-up transients reach VDV and MTVV")
    df = float(f[1] - f[0])
    if df > 0.1 + 1e-9:
        warnings.append(f"PSD resolution {df:.3g} Hz is coarser than 0.1 Hz: use a longer record")
    return warnings


class WorstWindow:
    """The ``n`` samples around the largest |a_seat| seen so far, kept while
    the record streams by in chunks (memory: two windows, never the record).
    The window is centred on that sample where the record allows, else moved
    to lie within it; ties keep the earliest."""

    KEYS = ("time_s", "a_floor", "a_seat", "a_suspension", "travel")

    def __init__(self, n: int):
        self.n, self.half = max(int(n), 1), max(int(n), 1) // 2
        self.peak = -1.0
        self.window = None                      # the finished window of the best peak
        self.pending, self.need = None, 0       # its start, still waiting for ``need`` samples
        self.recent = {k: np.empty(0) for k in self.KEYS}  # the last n samples seen

    def add(self, chunk: dict) -> None:
        if self.pending is not None:
            for k in self.KEYS:
                self.pending[k] = np.concatenate([self.pending[k], chunk[k][: self.need]])
            self.need -= min(self.need, len(chunk["a_seat"]))
            if self.need == 0:
                self.window, self.pending = self.pending, None
        seen = len(self.recent["a_seat"])  # samples before this chunk, at most n
        p = int(np.argmax(np.abs(chunk["a_seat"])))
        if abs(float(chunk["a_seat"][p])) > self.peak:
            self.peak = abs(float(chunk["a_seat"][p]))
            self.window = self.pending = None  # released first: one window at a time in memory
            start = max(seen + p - self.half, 0)  # in recent + chunk
            end = start + self.n
            part = {k: np.concatenate([self.recent[k][start:], chunk[k][max(start - seen, 0): end - seen]])
                    for k in self.KEYS}
            if end <= seen + len(chunk["a_seat"]):
                self.window = part
            else:  # the rest comes with the next chunks
                self.pending, self.need = part, end - seen - len(chunk["a_seat"])
        # copies: a view would keep the whole chunk alive
        self.recent = {k: np.concatenate([self.recent[k], chunk[k][-self.n:]])[-self.n:] for k in self.KEYS}

    def result(self) -> dict:
        """The window; one whose peak lies within n/2 of the record's end is
        its last n samples (which hold that peak)."""
        return self.recent if self.pending is not None else self.window


def _target_psd(spectrum, phi_max, f: np.ndarray) -> np.ndarray:
    """The target PSD of a synthesised record at ``f``, zero outside the band
    floor_record synthesises."""
    name = excitation.read_psd_csv(spectrum) if str(spectrum).lower().endswith(".csv") else spectrum
    fun = excitation.psd_function(name, **({} if phi_max is None else {"phi_max": phi_max}))
    band = (f >= SYNTHESIS_BAND_HZ[0]) & (f <= SYNTHESIS_BAND_HZ[1])
    return np.where(band, np.asarray(fun(f), dtype=float), 0.0)


def default_settle_s(record_s: float) -> float:
    """The start of a record left out of the metrics while the seat settles:
    min(5 s, 10 % of the record)."""
    return min(5.0, 0.1 * record_s)


def _isolated(arguments: tuple) -> "RandomResult":
    return random_test(*arguments)


def random_test(params: dict | None = None, spectrum="class2", duration: float = 120.0, fs: float = 1000.0,
                seed: int = 0, floor_csv=None, method: str = "sines", phi_max: float | None = None,
                settle_s: float | None = None, fmu=None, chunk_s: float = 60.0, excerpt_s: float = 10.0,
                progress: bool = False, mapping=None, input_scale: float = 1.0, controller=None) -> RandomResult:
    """Synthesise (or read) the floor input, run the FMU chunk by chunk and
    assess the seat as it goes (memory does not grow with the record beyond
    the input itself).

    ``settle_s`` defaults to default_settle_s(record length). ``fmu``: an
    open SeatFMU to run on, else one is opened on ``mapping`` (any seat FMU,
    seatfmu.fmu.mapping; ``params`` then are that FMU's own), else on ours.
    ``input_scale``: every floor sample multiplied by it (a laboratory's
    input set to a reference level). ``controller``: a
    seatfmu.fmu.closed_loop.Controller run in the loop with our seat (the
    metrics then add the steps whose command saturated and, for the
    actuator, its mean power).
    """
    from ..fmu import SeatFMU
    from ..fmu import worker as fmu_worker
    from ..report import progress_bar

    if fmu is None and mapping is not None and not mapping.native and not fmu_worker.in_worker():
        # another exporter's FMU: in a worker process of the one executor, so that its crash cannot
        # take this one down and its hang meets the watchdog
        from .executor import Executor

        with Executor(1, fmu=False, mapping=mapping) as pool:
            return pool.map(_isolated, [(params, spectrum, duration, fs, seed, floor_csv, method, phi_max,
                                         settle_s, None, chunk_s, excerpt_s, False, mapping, input_scale)])[0]
    own = fmu is None
    if fmu is None and controller is not None:
        from ..fmu.closed_loop import ClosedLoopFMU

        if mapping is not None and not mapping.native:
            raise ValueError("a controller runs in the loop with this project's seat FMU only")
        fmu = ClosedLoopFMU(controller_spec=controller, instance_name="random")
    fmu = fmu or SeatFMU(instance_name="random", mapping=mapping)
    controller = getattr(fmu, "controller_spec", None)
    foreign = getattr(fmu, "foreign", False)
    provides = getattr(fmu, "provides", frozenset(RANDOM_OUTPUTS) | {"stop_impacts"})
    params = dict(params or ({} if foreign else presets.parameters()))
    try:
        record = floor_record(spectrum, duration, fs, seed, floor_csv, method, phi_max)
    except BaseException:
        if own:
            fmu.close()
        raise
    fs = record.fs
    n_steps = record.n - 1
    t_end = float(record.times(n_steps, n_steps)[0])
    settle_s = default_settle_s(t_end) if settle_s is None else settle_s
    # first kept sample: the first at or after settle_s (np.searchsorted(t, settle_s) on the whole record)
    k0 = max(_first_at_or_after(record, settle_s), 1)
    assessor = Assessor(fs, t_end - float(record.times(k0, k0)[0]), params.get("beta", math.nan))
    worst = WorstWindow(int(round(excerpt_s * fs)))
    # chunks of steps; one ends where the settling ends (outputs of steps
    # i..j-1 are the samples i+1..j), so that each chunk is wholly one or the other
    chunk = max(int(round(chunk_s * fs)), 1)
    edges = sorted({0, n_steps, *range(k0 - 1, n_steps, chunk)})
    locked = kept = 0
    # in closed loop: the command's saturations and the actuator's energy, read where the settling ends and at the end
    counters = [] if controller is None else \
        ["command_saturated"] + (["actuator_energy"] if int(params.get("damper_model", 1)) == 3 else [])
    at_settled = at_end = None
    try:
        a0 = record.values(0, 0) * input_scale if input_scale != 1.0 else record.values(0, 0)
        fmu.start(params, float(a0[0]), 0.0, RANDOM_OUTPUTS)
        with progress_bar(n_steps, "random", "step", progress, unit_scale=True) as bar:
            for i, j in zip(edges[:-1], edges[1:]):
                t, a = record.times(i, j), record.values(i, j)  # samples i..j
                if input_scale != 1.0:
                    a = a * input_scale
                slope = np.diff(a) / np.diff(t) if floor_csv is not None else np.diff(a) * fs
                out = fmu.advance(t, a[:-1], slope)
                settling = j < k0
                ends = fmu.get(["stop_impacts", *counters])
                assessor.add(a[1:], out, ends["stop_impacts"], settling)
                if settling or at_settled is None:
                    at_settled = ends if settling else dict.fromkeys(ends, 0.0)
                at_end = ends
                if not settling:
                    # locked: the suspension moves with the floor (its acceleration is the floor's, to rounding)
                    floor = a[1:]
                    locked += int(np.count_nonzero(np.abs(out["a_suspension"] - floor) <= 1e-9 * (1.0 + np.abs(floor))))
                    kept += j - i
                    worst.add({"time_s": t[1:], "a_floor": a[1:], "a_seat": out["a_seat"],
                               "a_suspension": out["a_suspension"], "travel": out["travel"]})
                bar.update(j - i)
    finally:
        if own:
            fmu.close()
    metrics, psd, bands = assessor.result()
    metrics["friction_locked_fraction"] = locked / kept if kept else 0.0
    if counters:
        metrics["command_saturated_steps"] = int(at_end["command_saturated"] - at_settled["command_saturated"])
    if "actuator_energy" in counters:
        # the positive part of the actuator's power over the kept steps (what a drive without recuperation
        # draws, before its losses), integrated by the FMU
        steps_s = float(record.times(n_steps, n_steps)[0] - record.times(k0 - 1, k0 - 1)[0])
        metrics["actuator_energy_j"] = float(at_end["actuator_energy"] - at_settled["actuator_energy"])
        metrics["actuator_mean_power_w"] = metrics["actuator_energy_j"] / steps_s
    if not math.isfinite(metrics["beta_m"]):  # another FMU's model has no stops of ours
        metrics.pop("beta_m")
    notes = []
    for output, keys in UNAVAILABLE.items():
        if output not in provides:
            notes.append(f"the FMU has no {output} output: {', '.join(keys)} not reported")
            for k in keys:
                metrics.pop(k, None)
    metrics["warnings"] = _record_warnings(params, settle_s, psd["frequency_hz"])
    # (an exposure beyond the 24 h table is honestly infinite: fdp_status says so)
    bad = [k for k, v in metrics.items() if isinstance(v, float) and not math.isfinite(v)
           and not (k == "fdp_exposure_hours" and metrics["fdp_status"] == "exceeds_24h")]
    if bad:  # e.g. an absurd input the FMU followed to overflow: no result to report
        raise ValueError(f"the random test gave non-finite {', '.join(bad)}: check the input record and parameters")
    target = None if floor_csv is not None else _target_psd(spectrum, phi_max, psd["frequency_hz"])
    if target is not None and input_scale != 1.0:
        target = target * input_scale ** 2
    return RandomResult(metrics=metrics, psd=psd, bands=bands, excerpt=dict(worst.result()),
                        fs=fs, input_label=record.label, params=params, target_psd=target, notes=notes,
                        settle_s=settle_s, fmu=str(fmu.path) if foreign else None,
                        controller=None if controller is None else controller.describe())


def _first_at_or_after(record: FloorRecord, time_s: float) -> int:
    """np.searchsorted(t, time_s) over the record's times, read a block at a time."""
    for b in range(0, record.n, _BLOCK):
        t = record.times(b, min(b + _BLOCK, record.n) - 1)
        if t[-1] >= time_s:
            return b + int(np.searchsorted(t, time_s))
    return record.n


SUMMARY_KEYS = [
    ("floor_rms", "floor rms (m/s2)"), ("floor_rms_wk", "floor rms Wk (m/s2)"),
    ("seat_rms", "seat rms (m/s2)"), ("seat_rms_wk", "seat rms Wk (m/s2)"),
    ("seat_value", "SEAT"), ("vdv_seat", "seat VDV (m/s1.75)"), ("mtvv_seat", "seat MTVV (m/s2)"),
    ("crest_factor_seat", "seat crest factor"), ("max_abs_travel_m", "max |travel| (m)"),
    ("stop_impacts", "stop impacts"), ("fdp_exposure_hours", "ISO 2631 (1985) FDP exposure (h)"),
]
# the closed loop's, printed where a controller ran (not in SUMMARY_KEYS, which every random test has)
CLOSED_LOOP_KEYS = [("command_saturated_steps", "steps with a saturated command"),
                    ("actuator_mean_power_w", "actuator mean power (W)")]


def summary_lines(result: RandomResult) -> list[str]:
    width = max(len(label) for _, label in SUMMARY_KEYS + CLOSED_LOOP_KEYS)
    lines = []
    for key, label in SUMMARY_KEYS + CLOSED_LOOP_KEYS:
        if key not in result.metrics:  # not from this FMU's outputs (result.notes says so)
            continue
        v = result.metrics[key]
        lines.append(f"{label:<{width}}  {v:.4g}" if isinstance(v, float) else f"{label:<{width}}  {v}")
    if result.metrics["fdp_status"] != "in_table":
        lines.append(f"{'':<{width}}  ({result.metrics['fdp_status']}: beyond the 1 min - 24 h table)")
    return lines


RANDOM_FILES = ("summary.json", "psd.csv", "third_octave.csv", "time_history.csv", "psd.png", "time_history.png",
                "parameters.ssv")


def write_random(result: RandomResult, out_dir, title: str = "") -> dict:
    """summary.json, psd.csv, third_octave.csv, time_history.csv (the window around the worst event),
    plots and parameters.ssv,
    written whole or not at all, with manifest.json last (seatfmu.results)."""
    from .. import report, results

    ex = result.excerpt
    f = result.psd["frequency_hz"]
    fc = result.bands["centre_hz"]
    limits = {f"FDP {h:g} h (PSD equivalent)": (fc, iso2631.fdp_psd_limit(fc, h)) for h in FDP_HOURS}

    def files(out):
        return {
            "summary": report.write_json(out / "summary.json", {**result.metrics, "input": result.input_label,
                                                                "sample_rate_hz": result.fs,
                                                                "parameters": result.params,
                                                                **({"notes": result.notes} if result.notes else {}),
                                                                **({"controller": result.controller}
                                                                   if result.controller else {})}),
            "psd": report.write_columns_csv(out / "psd.csv", {
                "frequency_hz": f, "floor_psd": result.psd["floor"], "seat_psd": result.psd["seat"],
                "suspension_psd": result.psd["suspension"], "travel_psd_m2_per_hz": result.psd["travel"]}),
            "bands": report.write_columns_csv(out / "third_octave.csv", result.bands),
            "time_history": report.write_columns_csv(out / "time_history.csv", {
                "time_s": ex["time_s"], "a_floor": ex["a_floor"], "a_seat": ex["a_seat"],
                "a_suspension": ex["a_suspension"], "travel_m": ex["travel"]}),
            "psd_plot": report.plot_psds(out / "psd.png", f, {
                "floor": result.psd["floor"], "seat": result.psd["seat"],
                "seat, Wk-weighted": np.abs(iso2631.weighting_response(f, "Wk")) ** 2 * result.psd["seat"]},
                limits, title=f"{title}\ninput: {result.input_label}" if title else f"input: {result.input_label}",
                target=None if result.target_psd is None else
                (f, result.target_psd, "target floor PSD\n(no tolerance band known)")),
            "time_plot": report.plot_time_history(out / "time_history.png", ex["time_s"],
                                                  {"floor": ex["a_floor"], "seat": ex["a_seat"]},
                                                  ex["travel"], result.metrics.get("beta_m"), title=title, mark="seat"),
            "parameters": report.write_parameters(out, result.params, "random", fmu=result.fmu),
        }

    return results.write(out_dir, "random", files, known=RANDOM_FILES)
