"""What the plots show, where it can go wrong: the time-history window holds
the worst event, the PSD plot's target is the requested spectrum, the study
writes a tornado chart (one bar pair per parameter) or a heat map for a grid.
Not pixels."""

import numpy as np
import pytest

from seatfmu.fmu import presets
from seatfmu.lab import excitation
from seatfmu.lab.random_test import SYNTHESIS_BAND_HZ, WorstWindow, floor_input, random_test


def _brute_force_window(x: np.ndarray, n: int) -> slice:
    """The n samples centred on the first largest |x|, moved to lie within x."""
    p = int(np.argmax(np.abs(x)))
    start = min(max(p - n // 2, 0), max(len(x) - n, 0))
    return slice(start, start + n)


@pytest.mark.parametrize("chunk", [1, 7, 50, 333, 5000])
@pytest.mark.parametrize("n", [1, 10, 64])
@pytest.mark.parametrize("where", ["start", "middle", "end", "random"])
def test_worst_window_streamed_equals_the_whole_record(chunk, n, where):
    rng = np.random.default_rng(chunk * 1000 + n)
    seat = rng.standard_normal(2000)
    at = {"start": 3, "middle": 1234, "end": 1996, "random": None}[where]
    if at is not None:
        seat[at] = -9.0  # the worst event, negative: |a_seat| counts
    series = {"time_s": np.arange(2000) * 1e-3, "a_floor": rng.standard_normal(2000), "a_seat": seat,
              "a_suspension": -seat, "travel": 0.01 * seat}
    worst = WorstWindow(n)
    for i in range(0, 2000, chunk):
        worst.add({k: v[i:i + chunk] for k, v in series.items()})
    got = worst.result()
    expected = _brute_force_window(seat, n)
    for k, v in series.items():
        np.testing.assert_array_equal(got[k], v[expected], err_msg=k)
    assert np.abs(got["a_seat"]).max() == np.abs(seat).max()


def test_random_test_window_holds_the_global_largest_seat_acceleration():
    """Streamed in chunks shorter than the window, the time history still
    holds the largest |a_seat| of the whole kept record, as a whole-record
    run of the FMU finds it."""
    from seatfmu.fmu import SeatFMU

    params = presets.parameters("isri", "rigid")
    params["beta"] = 0.03  # end-stop impacts: the worst events are short spikes
    result = random_test(params, "EM1", duration=40.0, seed=5, chunk_s=3.0, excerpt_s=4.0)
    t, a, slope, _ = floor_input("EM1", 40.0, 1000.0, 5)
    with SeatFMU() as fmu:
        fmu.start(params, float(a[0]), 0.0, ("a_seat",))
        seat = fmu.advance(t, a[:-1], slope)["a_seat"]
    kept = t[1:] >= min(5.0, 0.1 * t[-1])
    k = int(np.argmax(np.abs(seat) * kept))
    ex = result.excerpt
    assert len(ex["time_s"]) == 4000
    assert ex["time_s"][0] <= t[1 + k] <= ex["time_s"][-1]
    assert np.abs(ex["a_seat"]).max() == pytest.approx(abs(seat[k]), rel=1e-12)
    assert result.metrics["stop_impacts"] > 0


def test_psd_target_is_the_requested_spectrum_and_absent_for_a_measured_record(tmp_path):
    result = random_test(presets.parameters(), "class2", duration=20.0)
    f = result.psd["frequency_hz"]
    band = (f >= SYNTHESIS_BAND_HZ[0]) & (f <= SYNTHESIS_BAND_HZ[1])
    np.testing.assert_allclose(result.target_psd[band], excitation.spectrum_psd(f[band], "class2"))
    assert not result.target_psd[~band].any()
    # the floor record follows its target where the target has its power
    peak = np.argmax(result.target_psd)
    assert result.psd["floor"][peak] == pytest.approx(result.target_psd[peak], rel=0.5)

    t = np.arange(0, 20, 0.002)
    path = tmp_path / "floor.csv"
    np.savetxt(path, np.column_stack([t, np.sin(2 * np.pi * 2.0 * t)]), delimiter=",", header="time_s,a_floor",
               comments="")
    assert random_test(presets.parameters(), floor_csv=path).target_psd is None
