"""The random-excitation harness on cases with known answers."""

import numpy as np
import pytest

from conftest import linear_transmissibility
from seatfmu import iso2631, presets
from seatfmu.lab.excitation import thesis_class_psd
from seatfmu.lab.random_test import random_test

LINEAR = {"FCD": 0.0, "C1B": 710.0, "damper_mount": "fixed_angle", "beta": 10.0}


@pytest.fixture(scope="module")
def linear_run(seat):
    p = presets.parameters("isri", "rigid", LINEAR)
    return p, random_test(p, "class2", duration=200.0, seed=11, fmu=seat)


def test_floor_input_has_the_target_rms(linear_run):
    _, r = linear_run
    f = np.linspace(0.01, 10, 20001)
    target = np.sqrt(np.trapezoid(thesis_class_psd(f, "class2"), f))
    assert r.metrics["floor_rms"] == pytest.approx(target, rel=0.02)


def test_linear_seat_psd_ratio_is_the_squared_frequency_response(linear_run):
    p, r = linear_run
    f = r.psd["frequency_hz"]
    band = (f > 2.0) & (f < 3.4)  # where the Class II floor carries its energy
    ratio = r.psd["seat"][band] / r.psd["floor"][band]
    expected = np.array([linear_transmissibility(p, x, 1) for x in f[band]]) ** 2
    assert np.median(np.abs(ratio / expected - 1)) < 0.05


def test_seat_value_time_form_equals_spectral_form(linear_run):
    p, r = linear_run
    f = np.linspace(0.2, 20, 2000)
    T = np.array([linear_transmissibility(p, x, 1) for x in f])
    spectral = iso2631.seat_value_spectral(f, T, thesis_class_psd(f, "class2"))
    assert r.metrics["seat_value"] == pytest.approx(spectral, rel=0.03)


def test_stop_impacts_are_counted(seat):
    p = presets.parameters("isri")
    r = random_test(p, "class2", duration=40.0, seed=2, phi_max=40.0, fmu=seat)
    assert r.metrics["max_abs_travel_m"] > p["beta"]
    assert r.metrics["stop_impacts"] > 0
    calm = random_test(p, "class2", duration=40.0, seed=2, fmu=seat)
    assert calm.metrics["stop_impacts"] == 0


def test_seed_reproduces_and_changes_the_record(seat):
    a = random_test(None, "AG2", duration=20.0, seed=5, fmu=seat)
    b = random_test(None, "AG2", duration=20.0, seed=5, fmu=seat)
    c = random_test(None, "AG2", duration=20.0, seed=6, fmu=seat, method="gaussian")
    assert a.metrics == b.metrics
    assert a.metrics["seat_rms"] != c.metrics["seat_rms"]


def test_streamed_assessment_equals_whole_record_definitions():
    """Chunk by chunk (any chunk size) gives the metrics of seatfmu.iso2631
    and the PSD of one scipy Welch call over the whole record."""
    from scipy import signal

    from seatfmu.lab.random_test import Assessor

    fs, n, k0 = 200.0, 20000, 300
    rng = np.random.default_rng(0)
    floor = signal.lfilter([1.0], [1.0, -0.95], rng.normal(size=n))
    out = {"a_seat": 0.6 * np.roll(floor, 3) + 0.1 * rng.normal(size=n), "a_suspension": 0.5 * floor,
           "travel": np.cumsum(floor) * 1e-4, "stop_impacts": np.repeat(np.arange(10), n // 10)}
    results = []
    for chunk in (n - k0, 997, 50):
        acc = Assessor(fs, (n - k0) / fs, beta=0.05)
        edges = sorted({0, n, *range(k0, n, chunk)})  # the settling ends on a chunk edge, as random_test does
        for i, j in zip(edges[:-1], edges[1:]):
            acc.add(floor[i:j], {k: v[i:j] for k, v in out.items()}, out["stop_impacts"][j - 1], settling=j <= k0)
        results.append(acc.result())
    seat_w = iso2631.weight(out["a_seat"], fs)[k0:]  # filtered from the start, assessed after settling
    floor_w = iso2631.weight(floor, fs)[k0:]
    want = {"seat_rms_wk": iso2631.rms(seat_w), "vdv_seat": iso2631.vdv(seat_w, fs),
            "mtvv_seat": iso2631.mtvv(seat_w, fs), "crest_factor_seat": iso2631.crest_factor(seat_w),
            "seat_value": iso2631.rms(seat_w) / iso2631.rms(floor_w), "floor_rms": iso2631.rms(floor[k0:]),
            "stop_impacts": int(out["stop_impacts"][-1] - out["stop_impacts"][k0 - 1])}
    f, g = signal.welch(out["a_seat"][k0:], fs, window="hann", nperseg=2000, noverlap=1000)
    for metrics, psd, _ in results:
        for key, value in want.items():
            assert metrics[key] == pytest.approx(value, rel=1e-10), key
        np.testing.assert_allclose(psd["seat"][: len(g)], g, rtol=1e-10)


def test_streamed_psds_of_every_channel_equal_scipy_welch():
    """The Welch accumulator (all four channels together, fed in uneven
    pieces) gives scipy.signal.welch of each whole channel, also for an odd
    segment length (no Nyquist bin) and a record that ends mid-segment."""
    from scipy import signal

    from seatfmu.lab.random_test import _Welch

    rng = np.random.default_rng(3)
    x = signal.lfilter([1.0], [1.0, -0.9], rng.normal(size=(4, 7777)), axis=1) * [[1.0], [3.0], [0.01], [1e-4]]
    for nper in (1000, 999):
        welch = _Welch(250.0, nper, 4)
        for i, j in zip((0, 1, 998, 2500), (1, 998, 2500, x.shape[1])):
            welch.add(x[:, i:j])
        f, got = welch.result()
        f_ref, want = signal.welch(x, 250.0, window="hann", nperseg=nper, noverlap=nper - (nper - round(nper / 2)))
        np.testing.assert_array_equal(f, f_ref)
        np.testing.assert_allclose(got, want, rtol=1e-10, atol=0)


def test_a_sum_of_sines_read_in_pieces_is_the_whole_record():
    """The periodic record is the same read whole or in pieces, across the
    end of its period (its last sample is the first of the next period)."""
    import seatfmu.lab.random_test as rt

    record = rt.floor_record("class2", 30.0, 1000.0, seed=2)
    t, a = record.whole()
    assert len(a) == record.period.size + 1 and a[-1] == a[0]
    for i, j in ((0, 0), (5, 29999), (29990, 30000), (30000, 30000), (12345, 23456)):
        np.testing.assert_array_equal(record.values(i, j), a[i:j + 1])


def _peak_traced_bytes(**kw):
    import tracemalloc

    tracemalloc.start()
    try:
        random_test(None, "class2", **kw)
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def test_memory_holds_the_record_at_most_and_streams_the_gaussian(seat, monkeypatch):
    """Peak Python-traced memory against the record length (issue 10): the
    sum of sines holds one period (8 bytes a sample) and buffers of a
    fraction of it; the streamed Gaussian method holds no record at all.
    The sum of sines is forced onto its long-record path (in pieces)."""
    import seatfmu.lab.random_test as rt

    monkeypatch.setattr(rt, "_ONE_FFT_MAX", 0)
    short, long_ = 240.0, 960.0  # beyond the first minutes, where caches (FFT plans) fill
    samples = (long_ - short) * 1000.0
    sines = (_peak_traced_bytes(duration=long_, fmu=seat) - _peak_traced_bytes(duration=short, fmu=seat)) / samples
    gauss = (_peak_traced_bytes(duration=long_, fmu=seat, method="gaussian")
             - _peak_traced_bytes(duration=short, fmu=seat, method="gaussian")) / samples
    print(f"peak growth: sum of sines {sines:.2f}, Gaussian {gauss:.2f} bytes a sample")
    assert sines <= 11.1, sines  # 40 MB per simulated hour at 1 kHz
    assert gauss <= 0.5, gauss  # flat: nothing grows with the record


def test_the_long_record_sum_of_sines_is_the_same_signal(monkeypatch):
    """In pieces (long records) and in one inverse FFT (as
    excitation.sum_of_sines): the same samples to rounding."""
    import seatfmu.lab.random_test as rt
    from seatfmu.lab.excitation import sum_of_sines

    monkeypatch.setattr(rt, "_ONE_FFT_MAX", 0)
    _, a, _, _ = rt.floor_input("class2", 60.0, 1000.0, 4)
    _, ref = sum_of_sines("class2", 60.001, 1000.0, seed=4, f_min=0.2, f_max=40.0, df=1 / 60.0)
    assert np.max(np.abs(a - ref)) <= 1e-13 * np.max(np.abs(ref))


def test_the_streamed_gaussian_record_has_the_target_psd():
    from scipy import signal

    t, a, _, _ = __import__("seatfmu.lab.random_test", fromlist=["floor_input"]).floor_input(
        "class2", 600.0, 1000.0, 9, method="gaussian")
    f, p = signal.welch(a, 1000.0, nperseg=10000)
    band = (f > 2.2) & (f < 3.1)  # the band power: about 1000 averaged periodogram values, 3 % standard error
    assert np.mean(p[band]) == pytest.approx(np.mean(thesis_class_psd(f[band], "class2")), rel=0.1)
    total = np.sqrt(np.trapezoid(thesis_class_psd(np.linspace(0.2, 40, 40000), "class2"), np.linspace(0.2, 40, 40000)))
    assert np.std(a) == pytest.approx(total, rel=0.03)
