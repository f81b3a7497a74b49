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
