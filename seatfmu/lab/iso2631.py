"""Ride metrics: ISO 2631-1 weightings, weighted rms, VDV, MTVV, SEAT and FDP.

Plain functions over numpy arrays in the style of :mod:`scipy.signal`:
accelerations in m/s^2, frequencies in Hz, sample rates in Hz, times in s.
What is implemented, each after its standard:

* ISO 2631-1:1997 frequency weightings ``Wk`` (vertical, seated) and ``Wd``
  (horizontal) in the ISO 8041 realisation ``H = Hh Hl Ht Hs`` (band-limiting
  high- and low-pass, acceleration-velocity transition, upward step);
* the ISO 2631-1 evaluation quantities: weighted rms, running rms with linear
  integration (``tau = 1 s``) and its maximum MTVV, the vibration dose value
  VDV (m/s^1.75), the crest factor;
* the SEAT value of ISO 10326-1 in its time and spectral forms;
* the EU Directive 2002/44/EC daily exposure action and limit values;
* the ISO 2631 (1978/1985) fatigue-decreased proficiency (FDP) limits for
  vertical vibration, which the thesis (Afework 1991) compares against.  The
  FDP numbers come from secondary sources.

Digital weighting filters
-------------------------
:func:`weighting_sos` gives second-order sections for
:func:`scipy.signal.sosfilt`.  Default method (``"fitted"`` up to 20 kHz):
the stages that are flat at high frequency (high-pass ``Hh``, upward step
``Hs``) by the bilinear transform with every numerator and denominator
polynomial pre-warped at its own corner frequency; the roll-off stages
(band-limiting low-pass ``Hl``, transition ``Ht``), which the bilinear warping
distorts near the top of the band, with matched-z poles ``exp(s_i / fs)`` and
one common numerator (two extra ``z^-1`` terms, i.e. two poles at the origin)
fitted by linear weighted least squares to the analog response (relative
complex error, 0.1 Hz to ``min(150 Hz, fs/4)``).  Measured with
:func:`weighting_error` over 0.5-80 Hz at ``fs = 1000 Hz``: max magnitude
deviation 3.5e-5 (Wk) and 1.2e-5 (Wd), magnitude and phase together 3.8e-5 /
1.3e-5; the plain pre-warped bilinear transform (``method="bilinear"``)
gives 1.4e-2 there.  At ``fs = 500 Hz`` the fitted filters are within 1.4e-4,
at 300 Hz within 1e-3 (complex 3e-3); below that the 100 Hz band-limiting
low-pass is too close to Nyquist.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

_trapz = getattr(np, "trapezoid", None) or np.trapz  # numpy < 2 fallback

__all__ = [
    "WEIGHTINGS",
    "A8_ACTION",
    "A8_LIMIT",
    "VDV_ACTION",
    "VDV_LIMIT",
    "THIRD_OCTAVE_BANDWIDTH",
    "FDP_TABLE_HOURS",
    "FDP_TABLE_A48",
    "weighting_response",
    "weighting_sos",
    "weighting_error",
    "weight",
    "rms",
    "running_rms",
    "mtvv",
    "vdv",
    "crest_factor",
    "seat_value",
    "seat_value_spectral",
    "ThirdOctaveBands",
    "third_octave_bands",
    "band_rms_from_psd",
    "fdp_a48",
    "fdp_limit",
    "fdp_psd_limit",
    "FDPExposure",
    "fdp_exposure_hours",
]

# ---------------------------------------------------------------------------
# Constants

#: EU Directive 2002/44/EC, whole-body vibration: daily exposure A(8) action
#: and limit values (m/s^2) and VDV action and limit values (m/s^1.75).
A8_ACTION = 0.5
A8_LIMIT = 1.15
VDV_ACTION = 9.1
VDV_LIMIT = 21.0

#: Relative bandwidth of a third-octave band used for the FDP PSD conversion,
#: ``2^(1/6) - 2^(-1/6) = 0.2316`` (base-2 definition).  With the base-10
#: edges of :func:`third_octave_bands` the exact value is
#: ``10^0.05 - 10^-0.05 = 0.2307``; 0.2316 is the conventional number.
THIRD_OCTAVE_BANDWIDTH = 0.2316

#: ISO 8041 weighting parameters.  Frequencies in Hz;
#: ``None`` means the stage is absent (unity).
WEIGHTINGS: dict[str, dict[str, float | None]] = {
    "Wk": {
        "f1": 0.4, "f2": 100.0, "Q1": 1 / math.sqrt(2), "Q2": 1 / math.sqrt(2),
        "f3": 12.5, "f4": 12.5, "Q4": 0.63,
        "f5": 2.37, "Q5": 0.91, "f6": 3.35, "Q6": 0.91,
    },
    "Wd": {
        "f1": 0.4, "f2": 100.0, "Q1": 1 / math.sqrt(2), "Q2": 1 / math.sqrt(2),
        "f3": 2.0, "f4": 2.0, "Q4": 0.63,
        "f5": None, "Q5": None, "f6": None, "Q6": None,
    },
}


def _canonical(weighting: str) -> str:
    for name in WEIGHTINGS:
        if str(weighting).lower() == name.lower():
            return name
    raise ValueError(
        f"unknown weighting {weighting!r}; valid: {', '.join(WEIGHTINGS)}"
    )


def _params(weighting: str) -> dict[str, float | None]:
    return WEIGHTINGS[_canonical(weighting)]


# Each stage is (numerator, denominator); each polynomial is a tuple
# (c0, c1, c2, w) meaning c0 + c1 p + c2 p^2 with natural angular frequency w
# (used for pre-warping; None for a polynomial without one).
def _stages(weighting: str, band_limiting: bool = True):
    par = _params(weighting)
    tw = 2 * math.pi
    st = []
    if band_limiting:
        w1, q1 = tw * par["f1"], par["Q1"]
        # Hh = p^2 / (p^2 + w1 p / Q1 + w1^2): both share w1
        st.append(((0.0, 0.0, 1.0, w1), (w1 * w1, w1 / q1, 1.0, w1)))
        w2, q2 = tw * par["f2"], par["Q2"]
        # Hl = 1 / (1 + p/(Q2 w2) + (p/w2)^2)
        st.append(((1.0, 0.0, 0.0, None), (1.0, 1 / (q2 * w2), 1 / (w2 * w2), w2)))
    if par["f3"] is not None:
        w3, w4, q4 = tw * par["f3"], tw * par["f4"], par["Q4"]
        st.append(((1.0, 1 / w3, 0.0, w3), (1.0, 1 / (q4 * w4), 1 / (w4 * w4), w4)))
    if par["f5"] is not None:
        w5, q5, w6, q6 = tw * par["f5"], par["Q5"], tw * par["f6"], par["Q6"]
        g = (w5 / w6) ** 2
        st.append(((g, g / (q5 * w5), g / (w5 * w5), w5),
                   (1.0, 1 / (q6 * w6), 1 / (w6 * w6), w6)))
    return st


def weighting_response(f, weighting: str = "Wk", band_limiting: bool = True):
    """Complex analog frequency response of an ISO 2631-1 weighting.

    Parameters
    ----------
    f : array_like
        Frequencies (Hz), ``f >= 0``.
    weighting : {"Wk", "Wd"}
        ``Wk`` vertical (z-axis, seated), ``Wd`` horizontal; case-insensitive.
    band_limiting : bool
        Include the 0.4-100 Hz band-limiting high- and low-pass (default, as
        in ISO 2631-1 Table 3 and ISO 8041).

    Returns
    -------
    H : ndarray of complex
        ``H(j 2 pi f) = Hh Hl Ht Hs`` (dimensionless); ``|H|`` is the
        weighting factor.  ``H(0) = 0`` with band-limiting.
    """
    f = np.asarray(f, dtype=float)
    p = 2j * math.pi * f
    h = np.ones_like(p)
    for num, den in _stages(weighting, band_limiting):
        n = num[0] + num[1] * p + num[2] * p * p
        d = den[0] + den[1] * p + den[2] * p * p
        h = h * n / d
    return h


def _bilinear_poly(c0, c1, c2, k):
    """z^-1 coefficients of (1+z^-1)^2 (c0 + c1 p + c2 p^2), p = k (1-z^-1)/(1+z^-1)."""
    # (1+z)^2 = [1, 2, 1]; (1-z)(1+z) = [1, 0, -1]; (1-z)^2 = [1, -2, 1]
    return np.array([
        c0 + c1 * k + c2 * k * k,
        2 * c0 - 2 * c2 * k * k,
        c0 - c1 * k + c2 * k * k,
    ])


def _bilinear_sos(fs, stages):
    """Per-polynomial pre-warped bilinear transform of the given stages."""
    w_cap = 2 * math.pi * fs / 4

    def k_of(w):
        w = min(w, w_cap)
        return w / math.tan(w / (2 * fs))

    sos = []
    for num, den in stages:
        kd = k_of(den[3])
        # a polynomial without its own corner (p^2 of the high-pass, the
        # constant of the low-pass) shares the denominator's constant
        kn = k_of(num[3]) if num[3] is not None else kd
        b = _bilinear_poly(*num[:3], kn)
        a = _bilinear_poly(*den[:3], kd)
        sos.append(np.concatenate([b / a[0], a / a[0]]))
    return np.array(sos).reshape(-1, 6)


def _fitted_sos(fs, weighting, band_limiting):
    """Matched poles and a least-squares numerator for the roll-off stages.

    Stages whose numerator degree equals their denominator degree (high-pass
    Hh, upward step Hs) are flat at high frequency, so the bilinear warping
    costs them nothing: they use :func:`_bilinear_sos`.  The stages with
    excess poles (band-limiting low-pass Hl, transition Ht) are what the
    bilinear warping distorts near the top of the band.  For those, the
    digital poles are the matched-z images ``exp(s_i / fs)`` of the analog
    poles plus ``n_extra`` poles at the origin, and one common numerator of
    the resulting degree is fitted by linear
    weighted least squares (relative complex error) to the analog response
    of the whole weighting, divided by the fixed stages, on 400 log-spaced
    frequencies from 0.1 Hz to ``min(1.5 f2, fs/4)`` (``n_extra = 2``);
    without band-limiting, whose analog response extends beyond Nyquist, to
    ``fs/8`` with ``n_extra = 4``.
    """
    def degree(poly):
        return 2 if poly[2] != 0 else (1 if poly[1] != 0 else 0)

    stages = _stages(weighting, band_limiting)
    flat = [st for st in stages if degree(st[0]) == degree(st[1])]
    roll = [st for st in stages if degree(st[0]) < degree(st[1])]
    sos_flat = _bilinear_sos(fs, flat)
    if not roll:
        return sos_flat
    poles = []
    for _, den in roll:
        c0, c1, c2, _w = den
        poles.extend(np.exp(np.roots([c2, c1, c0]) / fs))
    poles = np.array(poles)
    a = np.real(np.poly(poles))  # a[k] multiplies z^-k
    par = _params(weighting)
    # Without band-limiting the analog response extends beyond Nyquist: fit
    # a narrower range with more freedom.
    if band_limiting:
        f_hi, n_extra = min(1.5 * par["f2"], fs / 4), 2
    else:
        f_hi, n_extra = fs / 8, 4
    from scipy import signal as _sig  # here: importing scipy.signal takes longer than a short run

    f = np.geomspace(0.1, f_hi, 400)
    zinv = np.exp(-2j * np.pi * f / fs)
    _, h_flat = _sig.sosfreqz(sos_flat, worN=f, fs=fs) if len(sos_flat) else (None, 1.0)
    target = weighting_response(f, weighting, band_limiting) / h_flat
    target = target * np.polyval(a[::-1], zinv)  # required numerator values
    m = np.stack([zinv ** k for k in range(a.size + n_extra)], axis=1)
    wt = 1.0 / np.abs(target)
    mw, tw = m * wt[:, None], target * wt
    b, *_ = np.linalg.lstsq(np.vstack([mw.real, mw.imag]),
                            np.concatenate([tw.real, tw.imag]), rcond=None)
    zeros = np.roots(b)
    sos_roll = _sig.zpk2sos(zeros, np.concatenate([poles, np.zeros(n_extra)]), b[0])
    return np.vstack([sos_flat, sos_roll])


_SOS_CACHE: dict = {}


def weighting_sos(fs: float, weighting: str = "Wk", band_limiting: bool = True,
                  method: str = "auto"):
    """Digital ISO 2631-1 weighting filter as second-order sections.

    Methods
    -------
    ``"auto"`` (default)
        ``"fitted"`` for ``fs <= 20 kHz``, ``"bilinear"`` above (where the
        fit loses conditioning and the warping no longer matters).
    ``"fitted"``
        High-pass and upward-step stages by the pre-warped bilinear
        transform; the roll-off stages (band-limiting low-pass, a-v
        transition) with matched-z poles and a least-squares fitted
        numerator (see the module docstring).  Max relative deviation from
        the analog response over 0.5-80 Hz (magnitude; complex nearly the
        same): 3.5e-5 (Wk) and 1.2e-5 (Wd) at ``fs = 1000 Hz``; 1.4e-4 at
        500 Hz; 9e-6 (Wk) at 2 kHz.
    ``"bilinear"``
        Every numerator and denominator polynomial bilinear-transformed with
        its own pre-warping constant ``K = w / tan(w / (2 fs))`` (corners at
        or above ``fs/4`` warped at ``fs/4``).  Simple, but the warping of
        the transition stage costs 1.4e-2 at 80 Hz for ``fs = 1000 Hz``
        (5.7e-2 at 500 Hz, 3.5e-5 at 20 kHz).

    Parameters
    ----------
    fs : float
        Sample rate (Hz); ``fs >= 400 Hz`` for 0.5-80 Hz.
    weighting : {"Wk", "Wd"}
    band_limiting : bool
        Include the band-limiting filters (default True).
    method : {"auto", "fitted", "bilinear"}

    Returns
    -------
    sos : ndarray, shape (n_sections, 6)
        For :func:`scipy.signal.sosfilt`.
    """
    fs = float(fs)
    if not (fs > 0 and math.isfinite(fs)):
        raise ValueError(f"fs must be positive and finite, got {fs}")
    name = _canonical(weighting)
    key = (fs, name, bool(band_limiting), method)
    if key not in _SOS_CACHE:
        if method == "auto":
            # the least-squares fit loses conditioning at very high rates,
            # where the bilinear warping no longer matters (< 4e-5 at 20 kHz)
            method = "fitted" if fs <= 20000.0 else "bilinear"
        if method == "fitted":
            sos = _fitted_sos(fs, name, band_limiting)
        elif method == "bilinear":
            sos = _bilinear_sos(fs, _stages(name, band_limiting))
        else:
            raise ValueError(f"unknown method {method!r}; valid: auto, fitted, bilinear")
        if len(_SOS_CACHE) > 64:
            _SOS_CACHE.clear()
        _SOS_CACHE[key] = sos
    return _SOS_CACHE[key].copy()


def weighting_error(fs: float, weighting: str = "Wk", f_min: float = 0.5,
                    f_max: float = 80.0, n: int = 2000,
                    band_limiting: bool = True, method: str = "auto",
                    kind: str = "magnitude") -> float:
    """Max relative deviation of the digital weighting from the analog one.

    ``kind="magnitude"``: ``max | |H_d(f)| / |H_a(f)| - 1 |``;
    ``kind="complex"``: ``max | H_d(f) / H_a(f) - 1 |`` (magnitude and phase),
    over ``n`` log-spaced frequencies in ``[f_min, f_max]`` (Hz), for the
    filter of :func:`weighting_sos` at sample rate ``fs`` (Hz).

    Measured over 0.5-80 Hz at ``fs = 1000 Hz`` (magnitude): default
    (fitted) method 3.5e-5 (Wk) and 1.2e-5 (Wd); bilinear method 1.4e-2
    (Wk and Wd).

    Returns
    -------
    err : float
        Relative error (dimensionless, 0.01 = 1 %).
    """
    if not 0 < f_min < f_max < fs / 2:
        raise ValueError("need 0 < f_min < f_max < fs/2")
    from scipy import signal as _sig

    f = np.geomspace(f_min, f_max, int(n))
    _, hd = _sig.sosfreqz(weighting_sos(fs, weighting, band_limiting, method),
                          worN=f, fs=fs)
    ha = weighting_response(f, weighting, band_limiting)
    if kind == "magnitude":
        return float(np.max(np.abs(np.abs(hd) / np.abs(ha) - 1.0)))
    if kind == "complex":
        return float(np.max(np.abs(hd / ha - 1.0)))
    raise ValueError(f"unknown kind {kind!r}; valid: magnitude, complex")


def weight(signal, fs: float, weighting: str = "Wk", axis: int = -1,
           band_limiting: bool = True, method: str = "auto"):
    """Frequency-weight an acceleration time history (causal IIR filter).

    Parameters
    ----------
    signal : array_like
        Acceleration (m/s^2), uniformly sampled at ``fs``.
    fs : float
        Sample rate (Hz).  Use ``fs >= 400 Hz`` for accuracy up to 80 Hz.
    weighting : {"Wk", "Wd"}
    axis : int
        Time axis.
    band_limiting, method
        As for :func:`weighting_sos`.

    Returns
    -------
    a_w : ndarray
        Weighted acceleration (m/s^2), same shape; zero initial state.
    """
    from scipy import signal as _sig

    x = np.asarray(signal, dtype=float)
    return _sig.sosfilt(weighting_sos(fs, weighting, band_limiting, method), x, axis=axis)


# ---------------------------------------------------------------------------
# Evaluation quantities (ISO 2631-1:1997 section 6)

def rms(a, axis: int | None = None):
    """Root mean square ``[(1/T) int a^2 dt]^(1/2)`` of a uniformly sampled signal.

    ``a`` in m/s^2 (typically already weighted); result in the same unit.
    """
    a = np.asarray(a, dtype=float)
    return np.sqrt(np.mean(a * a, axis=axis))


def running_rms(a_w, fs: float, tau: float = 1.0):
    """Running rms with linear integration (ISO 2631-1 eq. 2).

    ``a_w(t0) = [(1/tau) int_{t0 - tau}^{t0} a_w(t)^2 dt]^(1/2)``, evaluated at
    every sample; before ``t = tau`` the signal is taken as zero (the
    integral runs from the start, the divisor is still ``tau``).

    Parameters
    ----------
    a_w : array_like, 1-D
        Weighted acceleration (m/s^2) sampled at ``fs`` (Hz).
    tau : float
        Integration time (s), 1 s for MTVV.

    Returns
    -------
    r : ndarray
        Running rms (m/s^2), same length as ``a_w``.
    """
    a = np.asarray(a_w, dtype=float).ravel()
    n = max(int(round(tau * fs)), 1)
    c = np.concatenate([[0.0], np.cumsum(a * a)])
    idx = np.arange(1, a.size + 1)
    s = c[idx] - c[np.maximum(idx - n, 0)]
    return np.sqrt(np.maximum(s, 0.0) / n)


def mtvv(a_w, fs: float, tau: float = 1.0) -> float:
    """Maximum transient vibration value: max of :func:`running_rms` (m/s^2)."""
    return float(np.max(running_rms(a_w, fs, tau)))


def vdv(a_w, fs: float) -> float:
    """Vibration dose value ``[int a_w^4 dt]^(1/4)`` (m/s^1.75).

    ``a_w``: weighted acceleration (m/s^2) sampled at ``fs`` (Hz).
    """
    a = np.asarray(a_w, dtype=float)
    return float((np.sum(a ** 4) / fs) ** 0.25)


def crest_factor(a_w) -> float:
    """Crest factor: peak ``|a_w|`` over the rms of ``a_w`` (dimensionless)."""
    a = np.asarray(a_w, dtype=float)
    return float(np.max(np.abs(a)) / rms(a))


def seat_value(a_seat, a_floor, fs: float, weighting: str = "Wk",
               discard: float = 0.0) -> float:
    """SEAT value (ISO 10326-1), time form: weighted rms seat / weighted rms floor.

    Parameters
    ----------
    a_seat, a_floor : array_like
        Accelerations (m/s^2) at the seat (driver-seat interface) and at the
        platform (cab floor), same length, sampled at ``fs`` (Hz).
    weighting : {"Wk", "Wd"}
    discard : float
        Seconds to drop from the start of both weighted signals (filter and
        system transients).

    Returns
    -------
    seat : float  (dimensionless)
    """
    a_seat = np.asarray(a_seat, dtype=float)
    a_floor = np.asarray(a_floor, dtype=float)
    if a_seat.shape != a_floor.shape:
        raise ValueError("a_seat and a_floor must have the same shape")
    i0 = int(round(discard * fs))
    ws = weight(a_seat, fs, weighting)[i0:]
    wf = weight(a_floor, fs, weighting)[i0:]
    return float(rms(ws) / rms(wf))


def seat_value_spectral(f, transmissibility_abs, psd_floor,
                        weighting: str = "Wk") -> float:
    """SEAT value, spectral form (ISO 10326-1).

    ``SEAT^2 = int |W|^2 |T|^2 G df / int |W|^2 G df`` (trapezoidal rule on
    the given grid).

    Parameters
    ----------
    f : array_like
        Increasing frequencies (Hz).
    transmissibility_abs : array_like
        ``|T(f)|``, seat over floor acceleration (dimensionless).
    psd_floor : array_like
        One-sided floor acceleration PSD ``G(f)`` ((m/s^2)^2/Hz).
    """
    f = np.asarray(f, dtype=float)
    t2 = np.abs(np.asarray(transmissibility_abs, dtype=float)) ** 2
    g = np.asarray(psd_floor, dtype=float)
    w2 = np.abs(weighting_response(f, weighting)) ** 2
    num = _trapz(w2 * t2 * g, f)
    den = _trapz(w2 * g, f)
    return float(math.sqrt(num / den))


# ---------------------------------------------------------------------------
# Third-octave bands

_NOMINAL = (1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0)


class ThirdOctaveBands(NamedTuple):
    """Base-10 third-octave bands: arrays of equal length, all in Hz."""

    centre: np.ndarray  #: exact centres 10^(n/10)
    nominal: np.ndarray  #: nominal (preferred-number) labels 1, 1.25, 1.6, ...
    lower: np.ndarray  #: lower edges 10^((n - 1/2)/10)
    upper: np.ndarray  #: upper edges 10^((n + 1/2)/10)


def third_octave_bands(f_min: float = 1.0, f_max: float = 80.0) -> ThirdOctaveBands:
    """Base-10 third-octave bands overlapping ``[f_min, f_max]`` (Hz).

    Band ``n`` has exact centre ``10^(n/10)`` and edges ``10^((n +- 0.5)/10)``;
    it is included when it overlaps the interval, so ``(1, 80)`` gives the
    20 bands with nominal centres 1, 1.25, ..., 63, 80 Hz.
    """
    if not 0 < f_min <= f_max:
        raise ValueError("need 0 < f_min <= f_max")
    eps = 1e-9
    n_lo = math.ceil(10 * math.log10(f_min) - 0.5 + eps)
    n_hi = math.floor(10 * math.log10(f_max) + 0.5 - eps)
    n = np.arange(n_lo, n_hi + 1)
    centre = 10.0 ** (n / 10)
    nominal = np.array([_NOMINAL[k % 10] * 10.0 ** (k // 10) for k in n])
    return ThirdOctaveBands(centre, nominal, 10.0 ** ((n - 0.5) / 10),
                            10.0 ** ((n + 0.5) / 10))


def band_rms_from_psd(f, psd, centres):
    """Rms in base-10 third-octave bands from a one-sided PSD.

    The PSD is integrated between the band edges
    ``centre * 10^(+-0.05)`` as a piecewise-linear function of frequency
    (exact trapezoidal integration with the edges inserted into the grid);
    outside the given frequency range it is taken as zero.

    Parameters
    ----------
    f : array_like
        Increasing frequencies (Hz).
    psd : array_like
        One-sided PSD ((m/s^2)^2/Hz).
    centres : array_like
        Band centre frequencies (Hz); exact or nominal centres both work
        (nominal centres are snapped to the exact base-10 band).

    Returns
    -------
    rms : ndarray
        Band rms (m/s^2), one per centre.
    """
    f = np.asarray(f, dtype=float)
    s = np.asarray(psd, dtype=float)
    if f.ndim != 1 or f.shape != s.shape or f.size < 2 or np.any(np.diff(f) <= 0):
        raise ValueError("f and psd must be 1-D, same length >= 2, f increasing")
    c = np.atleast_1d(np.asarray(centres, dtype=float))
    n = np.round(10 * np.log10(c))
    lo, hi = 10.0 ** ((n - 0.5) / 10), 10.0 ** ((n + 0.5) / 10)
    edges = np.concatenate([lo, hi])
    grid = np.union1d(f, edges[(edges > f[0]) & (edges < f[-1])])
    sg = np.interp(grid, f, s)
    cum = np.concatenate([[0.0], np.cumsum(np.diff(grid) * (sg[1:] + sg[:-1]) / 2)])
    ilo = np.interp(np.clip(lo, f[0], f[-1]), grid, cum)
    ihi = np.interp(np.clip(hi, f[0], f[-1]), grid, cum)
    return np.sqrt(np.maximum(ihi - ilo, 0.0))


# ---------------------------------------------------------------------------
# ISO 2631 (1978/1985) fatigue-decreased proficiency, vertical

#: Tabulated exposure times (h) and the 4-8 Hz FDP limit a48 (m/s^2 rms) for
#: each (secondary sources).
FDP_TABLE_HOURS = np.array([24.0, 16.0, 8.0, 4.0, 2.5, 1.0, 25 / 60, 16 / 60, 1 / 60])
FDP_TABLE_A48 = np.array([0.14, 0.212, 0.315, 0.53, 0.71, 1.18, 1.8, 2.12, 2.8])

_CRITERIA = {"fdp": 1.0, "exposure": 2.0, "comfort": 1 / 3.15}


def _criterion_factor(criterion: str) -> float:
    try:
        return _CRITERIA[str(criterion).lower()]
    except KeyError:
        raise ValueError(
            f"unknown criterion {criterion!r}; valid: {', '.join(_CRITERIA)}"
        ) from None


def fdp_a48(hours):
    """FDP limit in the 4-8 Hz range, a48(T) (m/s^2 rms).

    Linear interpolation of ``log a48`` against ``log T`` between the
    tabulated exposures (1 min to 24 h); exposures outside that range raise
    ``ValueError`` (the standard gives no values there).
    """
    t = np.asarray(hours, dtype=float)
    tmin, tmax = FDP_TABLE_HOURS[-1], FDP_TABLE_HOURS[0]
    if np.any(~np.isfinite(t)) or np.any(t < tmin * (1 - 1e-12)) or np.any(t > tmax * (1 + 1e-12)):
        raise ValueError(
            f"exposure must lie in the tabulated range {tmin * 60:g} min to {tmax:g} h"
        )
    lt = np.log(np.clip(t, tmin, tmax))
    xs = np.log(FDP_TABLE_HOURS[::-1])
    ys = np.log(FDP_TABLE_A48[::-1])
    return np.exp(np.interp(lt, xs, ys))


def _fdp_shape(f):
    """Frequency dependence of the FDP limit relative to a48 (NaN outside 1-80 Hz)."""
    f = np.asarray(f, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        shape = np.where(f < 4.0, np.sqrt(4.0 / f), np.where(f <= 8.0, 1.0, f / 8.0))
    return np.where((f >= 1.0 * (1 - 1e-9)) & (f <= 80.0 * (1 + 1e-9)), shape, np.nan)


def fdp_limit(f, hours, criterion: str = "fdp"):
    """ISO 2631 (1985) vertical FDP limit, rms acceleration per third-octave band.

    ``a(f, T) = a48(T) sqrt(4/f)`` for 1-4 Hz, ``a48(T)`` for 4-8 Hz,
    ``a48(T) f / 8`` for 8-80 Hz; NaN outside 1-80 Hz.  ``a48(T)`` from
    :func:`fdp_a48` (log-log interpolation between tabulated exposures).

    Parameters
    ----------
    f : array_like
        Band centre frequencies (Hz).
    hours : float
        Daily exposure T (h), 1/60 to 24.
    criterion : {"fdp", "exposure", "comfort"}
        ``"exposure"`` = 2 x FDP (exposure limit), ``"comfort"`` = FDP / 3.15
        (reduced comfort boundary).

    Returns
    -------
    a_lim : ndarray
        Limit (m/s^2 rms in the band).
    """
    return _criterion_factor(criterion) * fdp_a48(hours) * _fdp_shape(f)


def fdp_psd_limit(f, hours, criterion: str = "fdp"):
    """Equivalent PSD limit ``a_lim(f, T)^2 / (0.2316 f)`` ((m/s^2)^2/Hz).

    The PSD that, flat over a third-octave band centred at ``f`` (Hz), gives
    the band rms of :func:`fdp_limit` (the thesis's "equivalent PSD limits").
    """
    f = np.asarray(f, dtype=float)
    return fdp_limit(f, hours, criterion) ** 2 / (THIRD_OCTAVE_BANDWIDTH * f)


class FDPExposure(NamedTuple):
    """Result of :func:`fdp_exposure_hours`."""

    hours: float  #: allowed exposure (h); inf / 0.0 outside the table, see status
    status: str  #: "in_table", "exceeds_24h" (allowed > 24 h) or "below_1min"
    limiting_band_hz: float  #: nominal centre of the band that sets the limit
    a48_required: float  #: a48 (m/s^2) the spectrum needs: max band rms / shape


def fdp_exposure_hours(f, psd, criterion: str = "fdp", f_min: float = 1.0,
                       f_max: float = 80.0) -> FDPExposure:
    """Longest daily exposure for which a spectrum stays within the FDP limit.

    The third-octave band rms values (:func:`band_rms_from_psd`, bands 1-80 Hz
    by default) are compared with :func:`fdp_limit`; the longest ``T`` with
    every band within its limit is found by inverting the log-log
    interpolation of the a48 table.  Outside the tabulated range the result
    is reported honestly: ``hours = inf, status = "exceeds_24h"`` when the
    spectrum is within the 24 h limit (the table says nothing about longer
    exposures), ``hours = 0.0, status = "below_1min"`` when it exceeds even
    the 1 min limit.

    Parameters
    ----------
    f, psd : array_like
        One-sided acceleration PSD ((m/s^2)^2/Hz) at increasing ``f`` (Hz).
    criterion : {"fdp", "exposure", "comfort"}
    """
    k = _criterion_factor(criterion)
    bands = third_octave_bands(f_min, f_max)
    keep = (bands.nominal >= 1.0) & (bands.nominal <= 80.0)
    centre, nominal = bands.centre[keep], bands.nominal[keep]
    r = band_rms_from_psd(f, psd, centre)
    ratio = r / (k * _fdp_shape(centre))
    i = int(np.argmax(ratio))
    a_req = float(ratio[i])
    a_lo, a_hi = FDP_TABLE_A48[0], FDP_TABLE_A48[-1]  # 24 h, 1 min
    if a_req <= a_lo:
        return FDPExposure(math.inf, "exceeds_24h", float(nominal[i]), a_req)
    if a_req > a_hi:
        return FDPExposure(0.0, "below_1min", float(nominal[i]), a_req)
    lt = np.interp(math.log(a_req), np.log(FDP_TABLE_A48), np.log(FDP_TABLE_HOURS))
    return FDPExposure(float(math.exp(lt)), "in_table", float(nominal[i]), a_req)
