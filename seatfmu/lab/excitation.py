"""Cab-floor excitations: sines, target PSDs and seeded time-history synthesis.

Plain functions over numpy arrays in the style of :mod:`scipy.signal`:
frequencies in Hz, times in s, sample rates in Hz, accelerations in m/s^2,
one-sided acceleration PSDs in (m/s^2)^2/Hz.  docs/model.md section 7
describes the excitations and their sources.

* :func:`sine_floor` - the laboratory constant-displacement sine;
* :func:`thesis_class_psd` - the thesis's Gaussian-shaped Class I / II floor
  spectra (after SAE J1384).  **The Class I peak 5.9 (m/s^2)^2/Hz is inferred**
  (illegible in our copy of the thesis; 5.9 keeps the Class I / Class II ratio
  of the 1981 EEC tractor-seat inputs): it is the default of the ``phi_max``
  parameter, not a measured value;
* :func:`standard_spectrum_psd` - the ISO 5007 (AG1-AG3) and ISO 7096 (EM1-EM9)
  seat-test spectra as Butterworth shapes (parameters from the ISVR HVLab
  toolbox ``hvtestspectrum``; we have not found an independent public source
  to cross-check them);
* :func:`spectrum_psd` - one entry point for all of them, for tabulated PSDs
  read by :func:`read_psd_csv`, and for any callable ``f -> S``;
* :func:`sum_of_sines` (the thesis's method) and :func:`gaussian_noise`
  (FFT-shaped white noise) - seeded time histories with a target PSD;
* :func:`welch_psd` - the PSD estimate to check them with.
"""

from __future__ import annotations

import csv
import math
import os
from typing import Callable, Iterator

import numpy as np

__all__ = [
    "THESIS_CLASSES",
    "TEST_SPECTRA",
    "thesis_class_psd",
    "standard_spectrum_psd",
    "spectrum_psd",
    "spectrum_names",
    "TabulatedPSD",
    "read_psd_csv",
    "read_floor_csv",
    "sum_of_sines",
    "gaussian_noise",
    "sine_floor",
    "welch_psd",
]

# ---------------------------------------------------------------------------
# Target spectra

#: Thesis classes, ``S(f) = phi_max exp(-(f - fm)^2 / (2 B^2))``: peak
#: ((m/s^2)^2/Hz), centre fm (Hz), width B (Hz).  Class I phi_max is inferred.
THESIS_CLASSES: dict[str, dict[str, float]] = {
    "class1": {"phi_max": 5.9, "fm": 3.25, "B": 0.33},  # phi_max inferred
    "class2": {"phi_max": 5.5, "fm": 2.65, "B": 0.30},
}

#: Seat-test spectra ``G0 |HP_n(f; fh)|^2 |LP_m(f; fl)|^2``:
#: name -> (fh (Hz), n, fl (Hz), m, G0 ((m/s^2)^2/Hz)).  EM7 = AG1.
TEST_SPECTRA: dict[str, tuple[float, int, float, int, float]] = {
    "AG1": (3.0, 8, 3.5, 8, 9.25),
    "AG2": (2.1, 8, 2.6, 8, 7.22),
    "AG3": (1.95, 8, 2.45, 8, 5.85),
    "EM1": (1.5, 4, 2.5, 4, 2.82),
    "EM2": (1.5, 4, 3.0, 4, 2.72),
    "EM3": (1.5, 4, 3.0, 4, 1.93),
    "EM4": (1.5, 4, 3.0, 4, 0.60),
    "EM5": (1.5, 4, 3.5, 1, 1.11),
    "EM6": (6.5, 2, 9.0, 2, 0.79),
    "EM7": (3.0, 8, 3.5, 8, 9.25),
    "EM8": (3.0, 4, 3.0, 2, 1.45),
    "EM9": (3.5, 4, 4.0, 2, 2.10),
    # EN 13490 (industrial trucks), in the same Butterworth form and source as
    # the EM table: IT2 = EM8, IT3 = EM4.
    "IT1": (4.5, 4, 5.0, 2, 1.66),
    "IT2": (3.0, 4, 3.0, 2, 1.45),
    "IT3": (1.5, 4, 3.0, 4, 0.60),
    "IT4": (1.5, 4, 3.0, 4, 1.64),
}

_CLASS_ALIASES = {"class1": "class1", "classi": "class1", "i": "class1", "1": "class1",
                  "class2": "class2", "classii": "class2", "ii": "class2", "2": "class2"}


def spectrum_names() -> list[str]:
    """Names accepted by :func:`spectrum_psd`: class1, class2, AG1-AG3, EM1-EM9, IT1-IT4."""
    return ["class1", "class2"] + sorted(k for k in TEST_SPECTRA if k.startswith("AG")) \
        + sorted(k for k in TEST_SPECTRA if k.startswith("EM")) + sorted(k for k in TEST_SPECTRA if k.startswith("IT"))


def _bad_name(name) -> ValueError:
    return ValueError(
        f"unknown spectrum name {name!r}; valid names (case-insensitive): "
        + ", ".join(spectrum_names())
    )


def thesis_class_psd(f, cls: str = "class2", phi_max: float | None = None):
    """Thesis floor PSD ``S(f) = phi_max exp(-(f - fm)^2 / (2 B^2))``.

    Parameters
    ----------
    f : array_like
        Frequencies (Hz).
    cls : {"class1", "class2"}
        Also accepted: "I", "II", 1, 2 (case-insensitive).  Class I:
        fm = 3.25 Hz, B = 0.33 Hz; Class II: fm = 2.65 Hz, B = 0.30 Hz.
    phi_max : float, optional
        Peak value ((m/s^2)^2/Hz).  Default 5.5 for Class II (thesis) and
        5.9 for Class I - **inferred**, not read from the thesis (see the
        module docstring); pass your own value if you have a better one.

    Returns
    -------
    S : ndarray
        One-sided acceleration PSD ((m/s^2)^2/Hz).
    """
    key = _CLASS_ALIASES.get(str(cls).replace(" ", "").replace("_", "").lower())
    if key is None:
        raise ValueError(f"unknown thesis class {cls!r}; valid: class1, class2")
    par = THESIS_CLASSES[key]
    peak = par["phi_max"] if phi_max is None else float(phi_max)
    f = np.asarray(f, dtype=float)
    return peak * np.exp(-((f - par["fm"]) ** 2) / (2 * par["B"] ** 2))


def standard_spectrum_psd(f, name: str):
    """ISO 5007 (AG1-AG3) / ISO 7096 (EM1-EM9) / EN 13490 (IT1-IT4) target PSD.

    ``G(f) = G0 |HP_n|^2 |LP_m|^2`` with Butterworth shapes
    ``|HP_n|^2 = (f/fh)^(2n) / (1 + (f/fh)^(2n))`` and
    ``|LP_m|^2 = 1 / (1 + (f/fl)^(2m))`` (parameters in :data:`TEST_SPECTRA`).
    Check value: EM1 peaks at 2.20 (m/s^2)^2/Hz near 1.94 Hz.

    Parameters
    ----------
    f : array_like
        Frequencies (Hz), ``f >= 0``.
    name : str
        "AG1".."AG3", "EM1".."EM9", "IT1".."IT4", case-insensitive.

    Returns
    -------
    G : ndarray
        One-sided acceleration PSD ((m/s^2)^2/Hz).
    """
    key = str(name).upper()
    if key not in TEST_SPECTRA:
        raise _bad_name(name)
    fh, n, fl, m, g0 = TEST_SPECTRA[key]
    f = np.asarray(f, dtype=float)
    xh = (f / fh) ** (2 * n)
    return g0 * xh / (1.0 + xh) / (1.0 + (f / fl) ** (2 * m))


class TabulatedPSD:
    """A PSD given as a table, usable as a callable ``f -> S``.

    Linear interpolation between the tabulated points, zero outside
    ``[frequency_hz[0], frequency_hz[-1]]``.  Also unpacks as
    ``f, S = table``.

    Attributes
    ----------
    frequency_hz : ndarray
        Increasing frequencies (Hz).
    psd : ndarray
        One-sided PSD ((m/s^2)^2/Hz), ``>= 0``.
    """

    def __init__(self, frequency_hz, psd):
        f = np.asarray(frequency_hz, dtype=float).ravel()
        s = np.asarray(psd, dtype=float).ravel()
        if f.size != s.size or f.size < 2:
            raise ValueError("a tabulated PSD needs two equal-length columns with >= 2 rows")
        if not (np.all(np.isfinite(f)) and np.all(np.isfinite(s))):
            raise ValueError("tabulated PSD contains non-finite values")
        if np.any(np.diff(f) <= 0) or f[0] < 0:
            raise ValueError("tabulated PSD frequencies must be >= 0 and strictly increasing")
        if np.any(s < 0):
            raise ValueError("tabulated PSD values must be >= 0")
        self.frequency_hz = f
        self.psd = s

    def __call__(self, f):
        return np.interp(np.asarray(f, dtype=float), self.frequency_hz, self.psd,
                         left=0.0, right=0.0)

    def __iter__(self) -> Iterator[np.ndarray]:
        return iter((self.frequency_hz, self.psd))

    def __repr__(self) -> str:
        return (f"TabulatedPSD({self.frequency_hz.size} points, "
                f"{self.frequency_hz[0]:g}-{self.frequency_hz[-1]:g} Hz)")


def psd_function(psd, **kw) -> Callable:
    """A PSD argument (a spectrum name, a callable, a TabulatedPSD or a
    (frequencies, values) pair) as a callable ``f -> S``."""
    if isinstance(psd, str):
        if str(psd).upper() in TEST_SPECTRA:
            if kw:
                raise TypeError(f"spectrum {psd!r} takes no keyword arguments, got {sorted(kw)}")
            return lambda f: standard_spectrum_psd(f, psd)
        if str(psd).lower() in ("class1", "class2"):
            return lambda f: thesis_class_psd(f, psd.lower(), **kw)
        raise _bad_name(psd)
    if kw:
        raise TypeError(f"keyword arguments {sorted(kw)} only apply to named spectra")
    if isinstance(psd, TabulatedPSD) or callable(psd):
        return psd
    if isinstance(psd, (tuple, list)) and len(psd) == 2:
        return TabulatedPSD(*psd)
    raise TypeError(
        "psd must be a spectrum name, a callable f -> S, a TabulatedPSD or a "
        f"(frequency_hz, psd) pair, got {type(psd).__name__}"
    )


def spectrum_psd(f, name, **kw):
    """Target PSD by name, table or callable.

    Parameters
    ----------
    f : array_like
        Frequencies (Hz).
    name : str, callable, TabulatedPSD or (f, S) pair
        "class1", "class2", "AG1".."AG3", "EM1".."EM9" (case-insensitive;
        :func:`spectrum_names`), or a PSD from :func:`read_psd_csv`, a
        ``(frequency_hz, psd)`` pair (linear interpolation, zero outside) or
        any callable ``f -> S``.
    **kw
        Passed to :func:`thesis_class_psd` for the classes (``phi_max``).

    Returns
    -------
    S : ndarray
        One-sided acceleration PSD ((m/s^2)^2/Hz).

    Raises
    ------
    ValueError
        For an unknown name; the message lists the valid names.
    """
    return np.asarray(psd_function(name, **kw)(np.asarray(f, dtype=float)), dtype=float)


# ---------------------------------------------------------------------------
# CSV input

def _read_two_columns(path, names: tuple[str, str], what: str):
    """Rows of two numeric columns; optional header; '#' comments, blank lines skipped."""
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise FileNotFoundError(f"{what} file not found: {path}")
    with open(path, newline="", encoding="utf-8-sig") as fh:
        lines = [(i + 1, ln) for i, ln in enumerate(fh)
                 if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise ValueError(f"{path}: empty {what} file")
    sample = lines[0][1]
    delim = "," if "," in sample else (";" if ";" in sample else None)

    def split(ln):
        if delim is None:
            return ln.split()
        return [c.strip() for c in next(csv.reader([ln], delimiter=delim))]

    first = split(lines[0][1])
    cols = (0, 1)
    try:
        [float(c) for c in first]
        body = lines
    except ValueError:  # a header line
        header = [c.strip().lower() for c in first]
        if all(n in header for n in names):
            cols = (header.index(names[0]), header.index(names[1]))
        elif len(header) != 2:
            raise ValueError(
                f"{path}: header {first} has neither the columns {list(names)} "
                "nor exactly two columns"
            ) from None
        body = lines[1:]
    if len(body) < 2:
        raise ValueError(f"{path}: need at least two data rows, found {len(body)}")
    x, y = [], []
    for lineno, ln in body:
        cells = split(ln)
        try:
            x.append(float(cells[cols[0]]))
            y.append(float(cells[cols[1]]))
        except (ValueError, IndexError):
            raise ValueError(
                f"{path}, line {lineno}: expected numeric columns {list(names)}, got {ln.strip()!r}"
            ) from None
    x, y = np.array(x), np.array(y)
    bad = ~(np.isfinite(x) & np.isfinite(y))
    if np.any(bad):
        raise ValueError(f"{path}: non-finite value in data row {int(np.argmax(bad)) + 1}")
    return x, y


def read_psd_csv(path) -> TabulatedPSD:
    """Read a PSD table from CSV.

    Two columns ``frequency_hz, psd`` (Hz, (m/s^2)^2/Hz); the header line is
    optional (if present with other names and more than two columns the
    columns are chosen by these names); comma, semicolon or whitespace
    separated; lines starting with ``#`` are comments.

    Returns
    -------
    table : TabulatedPSD
        Callable ``f -> S`` (linear interpolation, zero outside the table)
        that also unpacks as ``f, S = table``; :func:`spectrum_psd`,
        :func:`sum_of_sines` and :func:`gaussian_noise` accept it.

    Raises
    ------
    FileNotFoundError, ValueError
        Missing file; empty file, non-numeric or non-finite cells, fewer than
        two rows, frequencies not strictly increasing, negative PSD values.
    """
    f, s = _read_two_columns(path, ("frequency_hz", "psd"), "PSD")
    try:
        return TabulatedPSD(f, s)
    except ValueError as exc:
        raise ValueError(f"{os.fspath(path)}: {exc}") from None


def read_floor_csv(path, rtol: float = 1e-2):
    """Read a measured floor acceleration from CSV.

    Two columns ``time_s, a_floor`` (s, m/s^2); header optional (as
    :func:`read_psd_csv`).  The sampling must be uniform: every time step
    within ``rtol`` (relative) of the median step.

    Returns
    -------
    t : ndarray
        Times (s) as in the file.
    a : ndarray
        Floor acceleration (m/s^2).  The sample rate is ``1 / (t[1] - t[0])``.

    Raises
    ------
    FileNotFoundError, ValueError
        As :func:`read_psd_csv`; also times not strictly increasing or not
        uniformly sampled.
    """
    t, a = _read_two_columns(path, ("time_s", "a_floor"), "floor acceleration")
    dt = np.diff(t)
    if np.any(dt <= 0):
        i = int(np.argmax(dt <= 0))
        raise ValueError(f"{os.fspath(path)}: time_s not strictly increasing at data row {i + 2}")
    step = float(np.median(dt))
    dev = np.abs(dt - step)
    if np.any(dev > rtol * step):
        i = int(np.argmax(dev))
        raise ValueError(
            f"{os.fspath(path)}: non-uniform sampling: step {dt[i]:g} s at data row {i + 2} "
            f"differs from the median step {step:g} s by more than {rtol:g} (relative)"
        )
    return t, a


# ---------------------------------------------------------------------------
# Time-history synthesis

def n_samples(duration, fs) -> int:
    """Samples of a record of ``duration`` s at ``fs`` Hz (at least 2)."""
    if not (duration > 0 and fs > 0 and math.isfinite(duration) and math.isfinite(fs)):
        raise ValueError("duration and fs must be positive and finite")
    n = int(round(duration * fs))
    if n < 2:
        raise ValueError("duration * fs must give at least 2 samples")
    return n


def band_integrals(fun, fk, df, n_gauss: int = 5):
    """int_{fk - df/2}^{fk + df/2} S(f) df by Gauss-Legendre per band."""
    x, w = np.polynomial.legendre.leggauss(n_gauss)
    ff = fk[:, None] + 0.5 * df * x[None, :]
    s = np.asarray(fun(np.clip(ff, 0.0, None).ravel()), dtype=float).reshape(ff.shape)
    return 0.5 * df * (s @ w)


def component_indices(fs: float, df: float, f_min: float = 0.0, f_max: float | None = None) -> np.ndarray:
    """Indices k of the sum-of-sines components k*df within [f_min, f_max]
    (at most below Nyquist: a component there cannot be represented)."""
    f_hi = fs / 2 if f_max is None else min(float(f_max), fs / 2)
    eps = 1e-9
    k_lo = max(1, math.ceil(f_min / df - eps))
    k_hi = math.floor(f_hi / df + eps)
    if k_hi * df >= fs / 2 * (1 - 1e-12):
        k_hi -= 1
    if k_hi < k_lo:
        raise ValueError(f"no component frequency k*df in [{f_min}, {f_hi}] Hz (df = {df} Hz)")
    return np.arange(k_lo, k_hi + 1)


def sum_of_sines(psd, duration: float, fs: float, seed=None, f_min: float = 0.0,
                 f_max: float | None = None, df: float | None = None,
                 return_derivative: bool = False):
    """Sum of sines with random phases (the thesis's synthesis method).

    ``a0(t) = sum_k A_k sin(2 pi f_k t + phi_k)`` with ``f_k = k df`` for
    every ``f_min <= f_k <= f_max`` (``f_k > 0``, ``f_k < fs/2``),
    ``A_k = sqrt(2 int S df)`` over the band ``[f_k - df/2, f_k + df/2]``
    (5-point Gauss-Legendre), and phases ``phi_k`` uniform on ``[0, 2 pi)``
    from ``numpy.random.default_rng(seed)``.  The variance of the signal is
    ``sum A_k^2 / 2``, the PSD integral over the bands.

    Evaluated exactly at the sample times by an inverse real FFT when
    ``fs / df`` is an integer (the default ``df = 1 / (N / fs)``, one
    record, always is; the signal is then periodic with period ``1/df``),
    otherwise by direct summation in blocks (cost ~ samples x components).

    Parameters
    ----------
    psd : str, callable, TabulatedPSD or (f, S) pair
        Target one-sided PSD ((m/s^2)^2/Hz), as :func:`spectrum_psd`.
    duration : float
        Length (s); ``N = round(duration * fs)`` samples.
    fs : float
        Sample rate (Hz).
    seed : int or numpy.random.Generator, optional
        For ``numpy.random.default_rng``.
    f_min, f_max : float
        Band of the components (Hz); default all of ``(0, fs/2)``.
    df : float, optional
        Component spacing (Hz); default ``fs / N`` (the record's
        frequency resolution).
    return_derivative : bool
        Also return ``da0/dt = sum A_k 2 pi f_k cos(2 pi f_k t + phi_k)``
        (m/s^3), e.g. to feed an FMU with input derivatives.

    Returns
    -------
    t : ndarray
        Times ``k / fs`` (s).
    a : ndarray
        Acceleration (m/s^2).
    da : ndarray
        Only with ``return_derivative``: its time derivative (m/s^3).
    """
    fun = psd_function(psd)
    n = n_samples(duration, fs)
    fs = float(fs)
    df = fs / n if df is None else float(df)
    if not df > 0:
        raise ValueError("df must be positive")
    k = component_indices(fs, df, f_min, f_max)
    fk = k * df
    amp = np.sqrt(2.0 * np.maximum(band_integrals(fun, fk, df), 0.0))
    rng = np.random.default_rng(seed)
    phi = rng.uniform(0.0, 2 * math.pi, k.size)
    t = np.arange(n) / fs

    m_real = fs / df
    m = int(round(m_real))
    if abs(m_real - m) <= 1e-9 * m_real:
        # one period of M samples by inverse FFT, then repeated
        spec = np.zeros(m // 2 + 1, dtype=complex)
        spec[k] = 0.5 * m * amp * np.exp(1j * (phi - math.pi / 2))
        a = np.resize(np.fft.irfft(spec, n=m), n)
        if return_derivative:
            spec[k] = 0.5 * m * amp * (2 * math.pi * fk) * np.exp(1j * phi)
            da = np.resize(np.fft.irfft(spec, n=m), n)
    else:
        a = np.empty(n)
        da = np.empty(n) if return_derivative else None
        block = max(1, int(2_000_000 // k.size))
        w = 2 * math.pi * fk
        for i0 in range(0, n, block):
            arg = np.outer(t[i0:i0 + block], w) + phi
            a[i0:i0 + block] = np.sin(arg) @ amp
            if return_derivative:
                da[i0:i0 + block] = np.cos(arg) @ (amp * w)
    return (t, a, da) if return_derivative else (t, a)


def gaussian_noise(psd, duration: float, fs: float, seed=None, f_min: float = 0.0,
                   f_max: float | None = None, return_derivative: bool = False):
    """Stationary Gaussian noise with a target PSD (FFT-domain shaping).

    White Gaussian noise of ``N = round(duration * fs)`` samples from
    ``numpy.random.default_rng(seed)`` is transformed (``rfft``), each bin is
    multiplied by ``sqrt(S(f) fs / 2)`` (zero at DC and outside
    ``[f_min, f_max]``) and transformed back: a periodic (circularly
    filtered) record whose expected periodogram is ``S``.

    Parameters
    ----------
    psd : str, callable, TabulatedPSD or (f, S) pair
        Target one-sided PSD ((m/s^2)^2/Hz), as :func:`spectrum_psd`.
    duration : float
        Length (s).
    fs : float
        Sample rate (Hz).
    seed : int or numpy.random.Generator, optional
    f_min, f_max : float
        Pass band (Hz); default the whole ``(0, fs/2]``.
    return_derivative : bool
        Also return the time derivative (m/s^3), computed spectrally
        (multiplication by ``j 2 pi f``).

    Returns
    -------
    t, a[, da] : ndarray
        Times (s), acceleration (m/s^2)[, derivative (m/s^3)].
    """
    fun = psd_function(psd)
    n = n_samples(duration, fs)
    fs = float(fs)
    rng = np.random.default_rng(seed)
    white = rng.standard_normal(n)
    spec = np.fft.rfft(white)
    f = np.fft.rfftfreq(n, 1.0 / fs)
    s = np.asarray(fun(f), dtype=float)
    f_hi = fs / 2 if f_max is None else float(f_max)
    gain = np.sqrt(np.maximum(s, 0.0) * fs / 2.0)
    gain[(f <= 0.0) | (f < f_min) | (f > f_hi)] = 0.0
    spec = spec * gain
    t = np.arange(n) / fs
    a = np.fft.irfft(spec, n=n)
    if return_derivative:
        dspec = spec * (2j * math.pi * f)
        if n % 2 == 0:
            dspec[-1] = 0.0  # the derivative of a Nyquist cosine is not representable
        return t, a, np.fft.irfft(dspec, n=n)
    return t, a


def sine_floor(t, frequency_hz: float, amplitude_pp: float, ramp_s: float = 0.0):
    """Constant-displacement floor sine (laboratory sweep, docs/model.md section 7).

    Floor displacement ``z0 = e(t) (pp/2) sin(2 pi f t)``; returned are its
    acceleration ``a0 = z0''`` and the time derivative ``da0/dt`` (for input
    derivatives). Without a ramp ``e = 1``: ``a0 = -(2 pi f)^2 (pp/2)
    sin(2 pi f t)``. With ``ramp_s > 0`` the amplitude rises over the first
    ``ramp_s`` seconds along the quintic smoothstep ``e = 10 s^3 - 15 s^4 +
    6 s^5`` (s = t/ramp_s), as a shaker controller fades in: acceleration and
    its slope start at zero and stay continuous, so the start-up transient
    is small.

    Parameters
    ----------
    t : array_like
        Times (s), from 0.
    frequency_hz : float
        Frequency f (Hz).
    amplitude_pp : float
        Peak-to-peak displacement pp (m), e.g. 0.0125, 0.025, 0.0375.
    ramp_s : float
        Fade-in time (s); 0 for none.

    Returns
    -------
    a0 : ndarray
        Floor acceleration (m/s^2).
    da0 : ndarray
        Its time derivative (m/s^3).
    """
    t = np.asarray(t, dtype=float)
    w = 2 * math.pi * float(frequency_hz)
    z = 0.5 * float(amplitude_pp)
    sn, cs = np.sin(w * t), np.cos(w * t)
    if ramp_s <= 0.0:
        return -w * w * z * sn, -w ** 3 * z * cs
    s = np.clip(t / ramp_s, 0.0, 1.0)
    ramping = (t < ramp_s).astype(float)
    # envelope and its first three time derivatives (zero after the ramp)
    e = s ** 3 * (10 - 15 * s + 6 * s * s)
    e1 = ramping * 30 * s * s * (1 - s) ** 2 / ramp_s
    e2 = ramping * 60 * s * (1 - s) * (1 - 2 * s) / ramp_s ** 2
    e3 = ramping * 60 * (1 - 6 * s + 6 * s * s) / ramp_s ** 3
    a0 = z * (e2 * sn + 2 * w * e1 * cs - w * w * e * sn)
    da0 = z * (e3 * sn + 3 * w * e2 * cs - 3 * w * w * e1 * sn - w ** 3 * e * cs)
    return a0, da0


def welch_psd(x, fs: float, segment_s: float = 10.0, overlap: float = 0.5,
              window: str = "hann", detrend: str | bool = "constant", axis: int = -1):
    """One-sided PSD estimate by Welch's method (:func:`scipy.signal.welch`).

    Defaults: 10 s Hann segments (0.1 Hz resolution), 50 % overlap, mean
    removed per segment, density scaling.  A record shorter than one segment
    is analysed as a single segment.

    Parameters
    ----------
    x : array_like
        Signal (e.g. m/s^2) sampled at ``fs`` (Hz).
    segment_s : float
        Segment length (s); resolution ``1 / segment_s`` Hz.
    overlap : float
        Fraction of a segment shared with the next, ``0 <= overlap < 1``.

    Returns
    -------
    f : ndarray
        Frequencies (Hz).
    S : ndarray
        PSD (unit of x squared per Hz, e.g. (m/s^2)^2/Hz).
    """
    from scipy import signal as _sig  # here: importing scipy.signal costs a command 0.7 s of start-up

    x = np.asarray(x, dtype=float)
    if not 0 <= overlap < 1:
        raise ValueError("overlap must be in [0, 1)")
    nper = max(2, min(int(round(segment_s * fs)), x.shape[axis]))
    return _sig.welch(x, fs=fs, window=window, nperseg=nper,
                      noverlap=int(round(overlap * nper)), detrend=detrend,
                      scaling="density", axis=axis)
