"""Tests of seatfmu.excitation: target spectra, CSV input, synthesis, Welch."""

import math

import numpy as np
import pytest

# seatfmu/ may have no __init__.py yet: import it from the repository root.

from seatfmu import excitation as ex

# ---------------------------------------------------------------------------
# Target spectra


def test_em1_check_value():
    f = np.linspace(0.5, 5.0, 45001)
    g = ex.standard_spectrum_psd(f, "EM1")
    # REFERENCE.md: "peaks at 2.20 near 1.94 Hz".  The Butterworth formula
    # with the tabulated parameters gives 2.2100 at 1.936 Hz (0.45 % above
    # 2.20, which is presumably the standard's rounded figure): 1 % tolerance.
    assert g.max() == pytest.approx(2.20, rel=0.01)
    assert f[np.argmax(g)] == pytest.approx(1.94, abs=0.01)


def test_test_spectra_shapes():
    f = np.array([0.5, 2.0, 3.0, 10.0])
    np.testing.assert_array_equal(ex.standard_spectrum_psd(f, "EM7"), ex.standard_spectrum_psd(f, "AG1"))
    # Butterworth corners: EM6 at fh = 6.5 Hz is G0 * 1/2 * |LP|^2
    lp = 1 / (1 + (6.5 / 9.0) ** 4)
    assert ex.standard_spectrum_psd(6.5, "EM6") == pytest.approx(0.79 * 0.5 * lp)
    for name in ex.spectrum_names()[2:]:
        g = ex.standard_spectrum_psd(np.linspace(0, 50, 501), name)
        assert g[0] == 0.0 and np.all(g >= 0) and g.max() > 0


def test_thesis_classes():
    assert ex.thesis_class_psd(2.65, "class2") == pytest.approx(5.5)
    assert ex.thesis_class_psd(3.25, "class1") == pytest.approx(5.9)  # inferred default
    assert ex.thesis_class_psd(3.25, "I", phi_max=4.0) == pytest.approx(4.0)
    # one B away from the centre: exp(-1/2)
    assert ex.thesis_class_psd(2.95, "II") == pytest.approx(5.5 * math.exp(-0.5))
    with pytest.raises(ValueError, match="class1, class2"):
        ex.thesis_class_psd(1.0, "class3")


def test_spectrum_psd_dispatch_and_names():
    names = ex.spectrum_names()
    assert names == ["class1", "class2", "AG1", "AG2", "AG3"] + [f"EM{i}" for i in range(1, 10)] \
        + [f"IT{i}" for i in range(1, 5)]
    f = np.linspace(0.5, 10, 50)
    np.testing.assert_array_equal(ex.spectrum_psd(f, "em3"), ex.standard_spectrum_psd(f, "EM3"))
    np.testing.assert_array_equal(ex.spectrum_psd(f, "Class2"), ex.thesis_class_psd(f, "class2"))
    np.testing.assert_allclose(ex.spectrum_psd(f, "class1", phi_max=2.0),
                               ex.thesis_class_psd(f, "class1", phi_max=2.0))
    np.testing.assert_allclose(ex.spectrum_psd(f, lambda x: 2 * x), 2 * f)
    np.testing.assert_allclose(ex.spectrum_psd([1.5], ([1.0, 2.0], [1.0, 3.0])), [2.0])


def test_bad_spectrum_name_message():
    with pytest.raises(ValueError) as err:
        ex.spectrum_psd(1.0, "EM10")
    msg = str(err.value)
    assert "'EM10'" in msg
    for name in ex.spectrum_names():
        assert name in msg
    with pytest.raises(ValueError, match="'tractor'"):
        ex.sum_of_sines("tractor", 10.0, 20.0, seed=0)


# ---------------------------------------------------------------------------
# CSV input


def test_read_psd_csv_with_and_without_header(tmp_path):
    p1 = tmp_path / "a.csv"
    p1.write_text("# measured\nfrequency_hz,psd\n1.0,0.5\n2.0,1.5\n4.0,0.5\n")
    p2 = tmp_path / "b.csv"
    p2.write_text("1.0; 0.5\n2.0; 1.5\n4.0; 0.5\n")
    p3 = tmp_path / "c.csv"
    p3.write_text("note,psd,frequency_hz\nx,0.5,1.0\ny,1.5,2.0\nz,0.5,4.0\n")
    for p in (p1, p2, p3):
        tab = ex.read_psd_csv(p)
        f, s = tab
        np.testing.assert_allclose(f, [1, 2, 4])
        np.testing.assert_allclose(s, [0.5, 1.5, 0.5])
        np.testing.assert_allclose(tab([0.5, 1.5, 3.0, 5.0]), [0.0, 1.0, 1.0, 0.0])
        np.testing.assert_allclose(ex.spectrum_psd([1.5], tab), [1.0])


@pytest.mark.parametrize(
    "text, match",
    [
        ("", "empty"),
        ("frequency_hz,psd\n1.0,0.5\n", "at least two data rows"),
        ("1.0,0.5\n2.0,abc\n", "line 2"),
        ("1.0,0.5\n0.5,0.5\n", "strictly increasing"),
        ("1.0,0.5\n2.0,-0.5\n", ">= 0"),
        ("1.0,0.5\n2.0,nan\n", "non-finite"),
        ("a,b,c\n1,2,3\n2,3,4\n", "neither"),
    ],
)
def test_read_psd_csv_errors(tmp_path, text, match):
    p = tmp_path / "bad.csv"
    p.write_text(text)
    with pytest.raises(ValueError, match=match):
        ex.read_psd_csv(p)


def test_read_psd_csv_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError):
        ex.read_psd_csv(tmp_path / "nope.csv")


def test_read_floor_csv(tmp_path):
    t = np.arange(500) / 200.0
    a = np.sin(2 * np.pi * 2 * t)
    p = tmp_path / "floor.csv"
    p.write_text("time_s,a_floor\n" + "".join(f"{ti:.6f},{ai:.9f}\n" for ti, ai in zip(t, a)))
    tt, aa = ex.read_floor_csv(p)
    np.testing.assert_allclose(tt, t, atol=1e-6)
    np.testing.assert_allclose(aa, a, atol=1e-8)
    t2 = t.copy()
    t2[100:] += 0.002  # a gap
    p.write_text("".join(f"{ti:.6f},{ai:.9f}\n" for ti, ai in zip(t2, a)))
    with pytest.raises(ValueError, match="non-uniform sampling"):
        ex.read_floor_csv(p)


# ---------------------------------------------------------------------------
# Synthesis


def _band_check(a, fs, name, tol_bin, tol_mean):
    f, s = ex.welch_psd(a, fs)
    assert f[1] - f[0] == pytest.approx(0.1)
    g = ex.spectrum_psd(f, name)
    band = g > 0.1 * g.max()
    ratio = s[band] / g[band]
    assert np.max(np.abs(ratio - 1)) < tol_bin, np.max(np.abs(ratio - 1))
    assert abs(np.mean(ratio) - 1) < tol_mean


def _variance(name, f_max):
    f = np.linspace(0.0, f_max, 200001)
    return np.trapezoid(ex.spectrum_psd(f, name), f)


@pytest.mark.parametrize("name", ["class2", "EM1"])
def test_sum_of_sines_psd_and_variance(name):
    fs, dur = 20.0, 2000.0
    t, a = ex.sum_of_sines(name, dur, fs, seed=3)
    assert t.size == a.size == int(fs * dur) and t[1] == pytest.approx(1 / fs)
    _band_check(a, fs, name, tol_bin=0.12, tol_mean=0.03)
    # the variance is deterministic: sum A_k^2 / 2 = int S df
    assert np.var(a) == pytest.approx(_variance(name, fs / 2), rel=1e-3)


@pytest.mark.parametrize("name", ["class2", "EM1"])
def test_gaussian_noise_psd_and_variance(name):
    fs, dur = 20.0, 10000.0
    t, a = ex.gaussian_noise(name, dur, fs, seed=3)
    _band_check(a, fs, name, tol_bin=0.15, tol_mean=0.05)
    # relative std of the variance estimate ~ 1 % here
    assert np.var(a) == pytest.approx(_variance(name, fs / 2), rel=0.04)
    assert abs(np.mean(a)) < 1e-10


def test_sum_of_sines_definition_and_band():
    # the FFT path equals the explicit sum of sines, with the documented
    # frequencies, amplitudes and phase draw
    fs, dur, seed = 50.0, 20.0, 11
    psd = lambda f: 0.3 + 0.0 * f  # noqa: E731
    t, a = ex.sum_of_sines(psd, dur, fs, seed=seed, f_min=1.0, f_max=3.0, df=0.25)
    fk = np.arange(4, 13) * 0.25
    amp = np.sqrt(2 * 0.3 * 0.25)
    phi = np.random.default_rng(seed).uniform(0, 2 * np.pi, fk.size)
    direct = (amp * np.sin(2 * np.pi * np.outer(t, fk) + phi)).sum(axis=1)
    np.testing.assert_allclose(a, direct, atol=1e-10)
    # a df with non-integer fs/df goes through direct summation
    t2, a2 = ex.sum_of_sines(psd, dur, fs, seed=seed, f_min=1.0, f_max=3.0, df=0.3)
    fk2 = np.arange(4, 11) * 0.3
    phi2 = np.random.default_rng(seed).uniform(0, 2 * np.pi, fk2.size)
    direct2 = (np.sqrt(2 * 0.3 * 0.3) * np.sin(2 * np.pi * np.outer(t2, fk2) + phi2)).sum(axis=1)
    np.testing.assert_allclose(a2, direct2, atol=1e-10)


def test_derivatives():
    fs, dur = 200.0, 20.0
    for fun in (ex.sum_of_sines, ex.gaussian_noise):
        t, a, da = fun("class2", dur, fs, seed=5, return_derivative=True)
        _, a_only = fun("class2", dur, fs, seed=5)
        np.testing.assert_array_equal(a, a_only)
        num = np.gradient(a, 1 / fs)
        scale = np.max(np.abs(da))
        assert np.max(np.abs(num[2:-2] - da[2:-2])) < 2e-3 * scale


def test_seeding_reproducible():
    for fun in (ex.sum_of_sines, ex.gaussian_noise):
        _, a1 = fun("AG2", 60.0, 50.0, seed=42)
        _, a2 = fun("AG2", 60.0, 50.0, seed=42)
        _, a3 = fun("AG2", 60.0, 50.0, seed=43)
        np.testing.assert_array_equal(a1, a2)
        assert not np.allclose(a1, a3)


def test_sine_floor():
    f, pp = 1.6, 0.025
    t = np.linspace(0.0, 2.0, 4001)
    a, da = ex.sine_floor(t, f, pp)
    w = 2 * np.pi * f
    np.testing.assert_allclose(a, -w * w * pp / 2 * np.sin(w * t))
    assert np.max(np.abs(a)) == pytest.approx(w * w * pp / 2, rel=1e-5)
    np.testing.assert_allclose(np.gradient(a, t)[1:-1], da[1:-1], atol=1e-3 * w ** 3 * pp / 2)


def test_welch_psd_white_noise_level():
    fs = 100.0
    x = np.random.default_rng(0).standard_normal(int(600 * fs))
    f, s = ex.welch_psd(x, fs)
    assert f[1] - f[0] == pytest.approx(0.1)
    assert np.mean(s[5:-5]) == pytest.approx(2 / fs, rel=0.02)
    f2, _ = ex.welch_psd(x[:300], fs)  # shorter than one segment: one segment
    assert f2.size == 151


def test_ramped_sine_integrates_to_the_faded_displacement():
    """The fade-in's acceleration and slope are the exact derivatives of
    e(t) (pp/2) sin(2 pi f t): integrate twice and compare."""
    t = np.linspace(0.0, 3.0, 600001)
    f, pp, ramp = 1.3, 0.025, 1.5
    a, da = ex.sine_floor(t, f, pp, ramp)
    dt = t[1] - t[0]
    v = np.concatenate(([0.0], np.cumsum(0.5 * (a[1:] + a[:-1]) * dt)))
    z = np.concatenate(([0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * dt)))
    s = np.clip(t / ramp, 0, 1)
    want = s**3 * (10 - 15 * s + 6 * s * s) * pp / 2 * np.sin(2 * np.pi * f * t)
    assert np.abs(z - want).max() < 1e-8
    slope = np.concatenate(([0.0], np.cumsum(0.5 * (da[1:] + da[:-1]) * dt)))
    assert np.abs(slope - a).max() < 1e-6 * np.abs(a).max()
    assert a[0] == 0.0 and da[0] == 0.0
    steady = t > ramp
    np.testing.assert_allclose(a[steady], ex.sine_floor(t[steady], f, pp)[0], atol=1e-12)


def test_en13490_spectra_are_the_published_butterworth_shapes():
    """IT2 is EM8 and IT3 is EM4 (EN 13490 reuses them); IT1 and IT4 from
    their filter orders, corners and gains, computed here independently."""
    f = np.linspace(0.1, 20.0, 400)
    np.testing.assert_array_equal(ex.standard_spectrum_psd(f, "IT2"), ex.standard_spectrum_psd(f, "EM8"))
    np.testing.assert_array_equal(ex.standard_spectrum_psd(f, "IT3"), ex.standard_spectrum_psd(f, "EM4"))

    def butterworth(f, fh, n, fl, m, g0):
        hp = 1.0 / np.abs(1.0 + (fh / f) ** (2 * n))  # |HP_n|^2 = 1 / (1 + (fh/f)^2n)
        lp = 1.0 / (1.0 + (f / fl) ** (2 * m))
        return g0 * hp * lp

    np.testing.assert_allclose(ex.standard_spectrum_psd(f, "IT1"), butterworth(f, 4.5, 4, 5.0, 2, 1.66), rtol=1e-12)
    np.testing.assert_allclose(ex.standard_spectrum_psd(f, "it4"), butterworth(f, 1.5, 4, 3.0, 4, 1.64), rtol=1e-12)
    assert {"IT1", "IT2", "IT3", "IT4"} <= set(ex.spectrum_names())
