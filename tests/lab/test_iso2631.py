"""Tests of seatfmu.iso2631 against the vectors of shared/REFERENCE.md sections 3-4."""

import math

import numpy as np
import pytest
from scipy import signal

# seatfmu/ may have no __init__.py yet: import it from the repository root.

from seatfmu import iso2631 as iso

# ---------------------------------------------------------------------------
# Frequency weightings, frequency domain

NOMINAL = [1.0, 2.0, 4.0, 6.3, 8.0, 16.0]
TABLE3 = {  # ISO 2631-1 Table 3, |W| x 1000 at nominal third-octave centres
    "Wk": [482, 531, 967, 1054, 1036, 768],
    "Wd": [1011, 890, 512, 323, 253, 125],
}


@pytest.mark.parametrize("weighting", ["Wk", "Wd"])
def test_table3_at_nominal_centres(weighting):
    got = 1000 * np.abs(iso.weighting_response(NOMINAL, weighting))
    for f, g, want in zip(NOMINAL, got, TABLE3[weighting]):
        # The table is rounded to integers (x1000), evaluated at the nominal
        # frequencies.  Exception: Wk at 16 Hz evaluates to 768.70, which the
        # table gives as 768 (truncated, not rounded): allow one unit there.
        tol = 1.0 if (weighting == "Wk" and f == 16.0) else 0.5
        assert abs(g - want) <= tol, (weighting, f, g, want)


def test_wk_exact_centres_iso8041():
    # ISO 8041-1 Annex B at exact centres 10^(n/10) Hz, 0.1 % tolerance.
    # REFERENCE.md lists 0.5308 at "1.585 Hz"; that value belongs to
    # 10^(3/10) = 1.995 Hz (the 2 Hz band), as the nominal 2 Hz value 531
    # of the third-octave table confirms.
    cases = [(0, 0.4825), (3, 0.5308), (6, 0.9648), (8, 1.054), (9, 1.037)]
    for n, want in cases:
        f = 10 ** (n / 10)
        got = abs(iso.weighting_response(f, "Wk"))
        assert got == pytest.approx(want, rel=1e-3), (f, got, want)


def test_wk_peak_near_6_2_hz():
    f = np.linspace(1.0, 20.0, 190001)
    h = np.abs(iso.weighting_response(f, "Wk"))
    assert h.max() == pytest.approx(1.0545, abs=5e-4)
    assert 6.0 <= f[np.argmax(h)] <= 6.4


def test_weighting_name_case_and_error():
    np.testing.assert_allclose(iso.weighting_response(3.0, "wk"), iso.weighting_response(3.0, "Wk"))
    with pytest.raises(ValueError, match="Wk, Wd"):
        iso.weighting_response(3.0, "Wz")


def test_band_limiting_switch():
    f = np.array([0.05, 1.0, 5.0])
    full = np.abs(iso.weighting_response(f, "Wk"))
    bare = np.abs(iso.weighting_response(f, "Wk", band_limiting=False))
    assert full[0] < 0.02 * bare[0]  # high-pass active well below 0.4 Hz
    np.testing.assert_allclose(full[1:], bare[1:], rtol=0.02)


# ---------------------------------------------------------------------------
# Digital realisation


@pytest.mark.parametrize("weighting", ["Wk", "Wd"])
def test_digital_weighting_error_bound(weighting):
    # Measured: 3.5e-5 (Wk), 1.2e-5 (Wd) over 0.5-80 Hz at fs = 1000 Hz.
    assert iso.weighting_error(1000.0, weighting, 0.5, 80.0) < 1e-4
    assert iso.weighting_error(1000.0, weighting, 0.5, 80.0, kind="complex") < 1e-4
    assert iso.weighting_error(500.0, weighting, 0.5, 80.0) < 5e-4
    # the plain pre-warped bilinear transform, for comparison: 1.4e-2
    assert iso.weighting_error(1000.0, weighting, 0.5, 80.0, method="bilinear") < 0.02


def test_digital_filter_stable_over_sample_rates():
    for fs in (250.0, 1000.0, 5000.0, 50000.0):
        for w in ("Wk", "Wd"):
            for bl in (True, False):
                sos = iso.weighting_sos(fs, w, band_limiting=bl)
                poles = np.concatenate([np.roots(s[3:]) for s in sos])
                assert np.all(np.abs(poles) < 1.0)
    assert iso.weighting_error(50000.0, "Wk", 0.5, 80.0) < 1e-5
    assert iso.weighting_error(1000.0, "Wk", 0.5, 80.0, band_limiting=False) < 1e-3


def test_weight_sine_steady_state_amplitude():
    fs = 1000.0
    t = np.arange(int(20 * fs)) / fs
    for f in (1.0, 6.3, 40.0):
        y = iso.weight(np.sin(2 * np.pi * f * t), fs, "Wk")
        amp = math.sqrt(2) * iso.rms(y[int(10 * fs):])
        assert amp == pytest.approx(abs(iso.weighting_response(f, "Wk")), rel=2e-3)


# ---------------------------------------------------------------------------
# Evaluation quantities


def test_rms_vdv_mtvv_crest_of_sine():
    fs, amp, dur = 1000.0, 2.0, 10.0
    t = np.arange(int(dur * fs)) / fs
    x = amp * np.sin(2 * np.pi * 5.0 * t)
    assert iso.rms(x) == pytest.approx(amp / math.sqrt(2), rel=1e-6)
    assert iso.vdv(x, fs) == pytest.approx((3 / 8 * amp ** 4 * dur) ** 0.25, rel=1e-6)
    assert iso.crest_factor(x) == pytest.approx(math.sqrt(2), rel=1e-4)
    r = iso.running_rms(x, fs, tau=1.0)
    assert r.shape == x.shape
    np.testing.assert_allclose(r[int(fs):], amp / math.sqrt(2), rtol=1e-6)
    # before tau the integral starts at 0, still divided by tau
    assert r[int(0.5 * fs) - 1] == pytest.approx(amp / math.sqrt(2) * math.sqrt(0.5), rel=1e-3)
    assert iso.mtvv(x, fs) == pytest.approx(amp / math.sqrt(2), rel=1e-6)


def test_running_rms_of_isolated_pulse():
    fs = 100.0
    x = np.zeros(1000)
    x[300:350] = 3.0  # 0.5 s at 3 m/s^2
    assert iso.mtvv(x, fs, tau=1.0) == pytest.approx(3.0 * math.sqrt(0.5), rel=1e-12)


def _sawtooth_bursts(fs, cycles):
    """ISO 8041-1 Wk test signal: 1 m/s^2 bipolar saw-tooth at 100 rad/s.

    Each cycle starts at zero, ramps linearly to +1 at half a period, jumps
    to -1 and ramps back to zero (a rising ramp sampled from its zero
    crossing).  Bursts of ``cycles`` whole cycles start at 1, 11, ..., 51 s;
    ``cycles=None`` is the continuous saw-tooth over the whole 60 s record.
    """
    period = 2 * math.pi / 100.0
    t = np.arange(int(60.0 * fs)) / fs

    def saw(tr):
        return 2.0 * np.mod(tr / period + 0.5, 1.0) - 1.0

    if cycles is None:
        return saw(t)
    x = np.zeros_like(t)
    for t0 in np.arange(1.0, 60.0, 10.0):
        m = (t >= t0) & (t < t0 + cycles * period)
        x[m] = saw(t[m] - t0)
    return x


@pytest.mark.parametrize(
    "cycles, rms, vdv, mtvv",
    [(1, 0.0299, 0.323, 0.0944), (16, 0.115, 0.648, 0.363), (None, 0.362, 1.15, 0.364)],
)
def test_iso8041_sawtooth_bursts(cycles, rms, vdv, mtvv):
    # Got (fs = 5 kHz): 1 cycle 0.02988 / 0.3231 / 0.09442; 16 cycles
    # 0.1149 / 0.6476 / 0.3631; continuous 0.3619 / 1.1528 / 0.3640.
    fs = 5000.0
    aw = iso.weight(_sawtooth_bursts(fs, cycles), fs, "Wk")
    assert iso.rms(aw) == pytest.approx(rms, rel=0.01)
    assert iso.vdv(aw, fs) == pytest.approx(vdv, rel=0.01)
    assert iso.mtvv(aw, fs, tau=1.0) == pytest.approx(mtvv, rel=0.01)


def test_eu_directive_values():
    assert (iso.A8_ACTION, iso.A8_LIMIT) == (0.5, 1.15)
    assert (iso.VDV_ACTION, iso.VDV_LIMIT) == (9.1, 21.0)


# ---------------------------------------------------------------------------
# SEAT


def test_seat_time_form_matches_spectral_form():
    """A known linear seat (1.5 Hz, 25 % damping, base-excited) on EM1-like noise."""
    fs, dur = 400.0, 400.0
    rng = np.random.default_rng(7)
    n = int(fs * dur)
    f = np.fft.rfftfreq(n, 1 / fs)
    g0 = 2.82 * (f / 1.5) ** 8 / (1 + (f / 1.5) ** 8) / (1 + (f / 2.5) ** 8)  # EM1 shape
    floor = np.fft.irfft(np.fft.rfft(rng.standard_normal(n)) * np.sqrt(g0 * fs / 2), n=n)
    wn, zeta = 2 * np.pi * 1.5, 0.25
    b, a = signal.bilinear([2 * zeta * wn, wn * wn], [1, 2 * zeta * wn, wn * wn], fs=fs)
    seat = signal.lfilter(b, a, floor)
    s_time = iso.seat_value(seat, floor, fs, "Wk", discard=20.0)
    fg = np.linspace(0.05, 100.0, 20000)
    _, h = signal.freqz(b, a, worN=fg, fs=fs)
    gg = 2.82 * (fg / 1.5) ** 8 / (1 + (fg / 1.5) ** 8) / (1 + (fg / 2.5) ** 8)
    s_spec = iso.seat_value_spectral(fg, np.abs(h), gg, "Wk")
    assert s_time == pytest.approx(s_spec, rel=0.03)
    assert iso.seat_value_spectral(fg, np.ones_like(fg), gg) == pytest.approx(1.0)


# ---------------------------------------------------------------------------
# Third-octave bands and FDP


def test_third_octave_bands():
    b = iso.third_octave_bands(1.0, 80.0)
    np.testing.assert_allclose(
        b.nominal, [1, 1.25, 1.6, 2, 2.5, 3.15, 4, 5, 6.3, 8, 10, 12.5, 16, 20, 25,
                    31.5, 40, 50, 63, 80])
    np.testing.assert_allclose(b.centre, 10 ** (np.arange(20) / 10))
    np.testing.assert_allclose(b.upper[:-1], b.lower[1:])
    np.testing.assert_allclose(b.upper / b.lower, 10 ** 0.1)


def test_band_rms_from_flat_psd():
    f = np.linspace(0.0, 200.0, 20001)
    c = iso.third_octave_bands(1.0, 80.0).centre
    r = iso.band_rms_from_psd(f, np.full_like(f, 0.04), c)
    np.testing.assert_allclose(r, np.sqrt(0.04 * c * (10 ** 0.05 - 10 ** -0.05)), rtol=1e-10)


def test_fdp_limit_known_points():
    assert iso.fdp_limit(4.0, 8.0) == pytest.approx(0.315)
    assert iso.fdp_limit(8.0, 8.0) == pytest.approx(0.315)
    assert iso.fdp_limit(1.0, 8.0) == pytest.approx(0.63)
    assert iso.fdp_limit(80.0, 8.0) == pytest.approx(3.15)
    assert iso.fdp_limit(16.0, 1.0) == pytest.approx(2.36)
    assert iso.fdp_limit(2.0, 2.5) == pytest.approx(0.71 * math.sqrt(2))
    assert iso.fdp_limit(5.0, 25 / 60) == pytest.approx(1.8)
    assert iso.fdp_limit(5.0, 8.0, criterion="exposure") == pytest.approx(0.63)
    assert iso.fdp_limit(5.0, 8.0, criterion="comfort") == pytest.approx(0.1)
    assert np.isnan(iso.fdp_limit(0.5, 8.0)) and np.isnan(iso.fdp_limit(100.0, 8.0))
    # log-log interpolation between 4 h and 8 h
    assert iso.fdp_a48(math.sqrt(32.0)) == pytest.approx(math.sqrt(0.315 * 0.53))
    np.testing.assert_allclose(iso.fdp_a48(iso.FDP_TABLE_HOURS), iso.FDP_TABLE_A48)
    for bad in (0.5 / 60, 25.0):
        with pytest.raises(ValueError):
            iso.fdp_a48(bad)


def test_fdp_psd_limit():
    f = np.array([1.0, 5.0, 20.0])
    np.testing.assert_allclose(iso.fdp_psd_limit(f, 4.0),
                               iso.fdp_limit(f, 4.0) ** 2 / (0.2316 * f))


def _narrow_psd(fc, band_rms):
    """A PSD confined to the band at fc with the given band rms."""
    f = np.linspace(0.5, 100.0, 99501)
    s = np.where(np.abs(f - fc) < 0.02 * fc, 1.0, 0.0)
    return f, s * band_rms ** 2 / np.trapezoid(s, f)


def test_fdp_exposure_hours_inverts_limit():
    for hours in (16.0, 4.0, 1.0, 0.3):
        for fc, nominal in ((10 ** 0.7, 5.0), (10 ** 1.2, 16.0)):
            f, s = _narrow_psd(fc, float(iso.fdp_limit(fc, hours)))
            res = iso.fdp_exposure_hours(f, s)
            assert res.status == "in_table"
            assert res.hours == pytest.approx(hours, rel=1e-6)
            assert res.limiting_band_hz == nominal


def test_fdp_exposure_hours_monotonic_and_bounds():
    f = np.linspace(0.5, 100.0, 2000)
    base = np.exp(-((f - 2.65) ** 2) / (2 * 0.3 ** 2))
    levels = np.geomspace(1e-4, 1e3, 40)
    res = [iso.fdp_exposure_hours(f, k * base) for k in levels]
    hours = np.array([r.hours for r in res])
    assert np.all(hours[1:] <= hours[:-1])
    assert res[0].status == "exceeds_24h" and math.isinf(res[0].hours)
    assert res[-1].status == "below_1min" and res[-1].hours == 0.0
    inside = [r for r in res if r.status == "in_table"]
    assert inside and all(1 / 60 <= r.hours <= 24 for r in inside)
    assert all(r.limiting_band_hz in (2.5, 3.15) for r in inside)
