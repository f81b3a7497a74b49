"""The measurement files ``seatfmu fit`` reads (seatfmu.lab.measurements):
every bad file gets one line naming the file and the line (the file's own
line number, comments counted) or column; the H1 transmissibility estimate
of a time record against a linear filter's exact response, and its coherence
against what theory says added noise does to it."""

import numpy as np
import pytest
from scipy import signal

from seatfmu.lab import measurements
from seatfmu.lab.measurements import MeasurementError, SweepPoints, TimeRecord, h1_transmissibility

SWEEP = "frequency_hz,amplitude_pp_m,quantity,transmissibility,phase_deg,point\n"
COMMENT = "# a source\n# a caveat\n\n"  # three lines before the header: the header is line 4


def _sweep(*rows):
    return COMMENT + SWEEP + "".join(r + "\n" for r in rows)


GOOD = ("1.8,0.0125,seat,1.32,,peak", "2.6,0.0125,seat,0.71,-40,at", "2.6,0.0125,suspension,0.66,,")


def _time(n=400, fs=100.0, edit=None):
    """A time record at ``fs``; ``edit`` maps a sample's index to its
    replacement row ("" drops it). Sample i is on line i + 2."""
    rows = [f"{i / fs:.6f},{np.sin(i / 7)},{np.cos(i / 5)}" for i in range(n)]
    for i, row in (edit or {}).items():
        rows[i] = row
    return "time_s,a_floor,a_seat\n" + "".join(r + "\n" for r in rows if r)


def test_sweep_points_read(tmp_path):
    p = tmp_path / "points.csv"
    p.write_text(_sweep(*GOOD))
    pts = measurements.load(p)
    assert isinstance(pts, SweepPoints) and pts.n == 3
    assert pts.point == ("peak", "at", "at")  # a blank point is a value "at" its frequency
    assert pts.quantity == ("seat", "seat", "suspension")
    assert np.isnan(pts.phase_deg[0]) and pts.phase_deg[1] == -40
    assert pts.amplitudes() == [0.0125]


def test_spreadsheet_csv_reads(tmp_path):
    # a spreadsheet's export: byte-order mark, CRLF line ends, spaces after commas
    p = tmp_path / "points.csv"
    p.write_bytes(b"\xef\xbb\xbf" + _sweep(*(r.replace(",", ", ") for r in GOOD)).replace("\n", "\r\n").encode())
    pts = measurements.load(p)
    assert pts.n == 3 and pts.quantity == ("seat", "seat", "suspension")


def test_time_record_read(tmp_path):
    p = tmp_path / "record.csv"
    p.write_text("# rig 3\n" + _time())
    rec = measurements.load(p)
    assert isinstance(rec, TimeRecord) and rec.travel_m is None
    assert rec.fs == pytest.approx(100.0, rel=1e-9)


def test_time_rounded_to_its_decimals_is_uniform(tmp_path):
    # 300 Hz written to 6 decimals: steps differ by 1e-6 s (3e-4 of a step), rounding, not jitter
    p = tmp_path / "record.csv"
    p.write_text(_time(fs=300.0))  # e.g. 0.003333, 0.006667
    assert measurements.load(p).fs == pytest.approx(300.0, rel=1e-5)


BAD_FILES = {
    # name: (text, what the one line must name: the line number or column, and the fault)
    "empty": ("", ["empty"]),
    "comments only": ("# nothing measured\n\n", ["empty"]),
    "header only": (COMMENT + SWEEP, ["no data rows"]),
    "one row": (_sweep(GOOD[0]), ["line 5", "only data row"]),
    "neither form": ("freq,T\n1,2\n2,3\n", ["line 1", "neither sweep points"]),
    "missing column": (COMMENT + "frequency_hz,amplitude_pp_m,transmissibility\n1,0.01,1\n2,0.01,1\n",
                       ["line 4", "quantity"]),
    "unknown column": (COMMENT + SWEEP.strip() + ",note\n" + "1,0.01,seat,1,,at,x\n2,0.01,seat,1,,at,y\n",
                       ["line 4", "'note'"]),
    "nan": (_sweep(GOOD[0], "2.6,0.0125,seat,nan,,at"), ["line 6", "transmissibility", "not finite"]),
    "inf": (_sweep(GOOD[0], "inf,0.0125,seat,0.7,,at"), ["line 6", "frequency_hz", "not finite"]),
    "text": (_sweep(GOOD[0], "2.6,big,seat,0.7,,at"), ["line 6", "amplitude_pp_m", "not a number"]),
    "negative frequency": (_sweep(GOOD[0], "-2.6,0.0125,seat,0.7,,at"), ["line 6", "frequency_hz", "positive"]),
    "zero amplitude": (_sweep(GOOD[0], "2.6,0,seat,0.7,,at"), ["line 6", "amplitude_pp_m", "positive"]),
    "zero transmissibility": (_sweep(GOOD[0], "2.6,0.0125,seat,0,,at"), ["line 6", "transmissibility",
                                                                           "positive"]),
    "phase out of range": (_sweep(GOOD[0], "2.6,0.0125,seat,0.7,-400,at"), ["line 6", "phase_deg", "-400"]),
    "bad quantity": (_sweep(GOOD[0], "2.6,0.0125,cushion,0.7,,at"), ["line 6", "quantity", "cushion"]),
    "bad point": (_sweep(GOOD[0], "2.6,0.0125,seat,0.7,,max"), ["line 6", "point", "max"]),
    "short row": (_sweep(GOOD[0], "2.6,0.0125,seat"), ["line 6", "fields"]),
    "duplicate": (_sweep(*GOOD, "2.6,0.0125,seat,0.73,,"), ["line 8", "line 6"]),
    "time one row": ("time_s,a_floor,a_seat\n0,1,1\n", ["line 2", "only data row"]),
    "time missing a_seat": ("time_s,a_floor\n0,1\n0.01,2\n", ["line 1", "a_seat"]),
    "time backwards": ("time_s,a_floor,a_seat\n0,1,1\n0.02,1,1\n0.01,1,1\n", ["line 4", "does not increase"]),
    "time jitter": (_time(edit={20: "0.200100,0,0"}), ["line 22", "0.200100", "resample"]),
    "time dropped sample": (_time(edit={20: ""}), ["line 22", "0.210000", "resample"]),
    "time nan": (_time(edit={20: "0.200000,nan,1"}), ["line 22", "a_floor", "not finite"]),
    "time inf": (_time(edit={20: "0.200000,1,-inf"}), ["line 22", "a_seat", "not finite"]),
}


@pytest.mark.parametrize("name", list(BAD_FILES))
def test_bad_file_one_line(name, tmp_path):
    text, expect = BAD_FILES[name]
    p = tmp_path / "data.csv"
    p.write_text(text)
    with pytest.raises(MeasurementError) as info:
        measurements.load(p)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"{p}: ")
    for part in expect:
        assert part in message, message


def test_unreadable_file_one_line(tmp_path):
    with pytest.raises(MeasurementError, match="cannot read"):
        measurements.load(tmp_path / "absent.csv")


# -- H1 ---------------------------------------------------------------------

FS = 50.0
FN, ZETA = 1.5, 0.2  # a seat-like base-excited second-order system


def _filter():
    """A digital filter whose frequency response is known exactly (freqz):
    the bilinear transform of the base-excitation transmissibility
    (2 zeta wn s + wn^2) / (s^2 + 2 zeta wn s + wn^2)."""
    wn = 2 * np.pi * FN
    return signal.bilinear([2 * ZETA * wn, wn**2], [1, 2 * ZETA * wn, wn**2], fs=FS)


def _white(n, seed):
    return np.random.default_rng(seed).standard_normal(n)


def test_h1_matches_a_linear_filter():
    b, a = _filter()
    x = _white(2**18, 1)
    y = signal.lfilter(b, a, x)
    nperseg = 2048  # 0.024 Hz bins: the Hann window's bandwidth is a 0.06 of the resonance's 0.6 Hz
    f, h, coh = h1_transmissibility(x, y, FS, nperseg=nperseg)
    _, exact = signal.freqz(b, a, worN=f, fs=FS)
    band = (f >= 0.3) & (f <= 10.0)
    assert np.all(coh[band] > 0.99)
    # Tolerance from theory, not from this run: the window's smoothing biases
    # a spectrum by about (Be / Br)^2 / 3 at a resonance of half-power
    # bandwidth Br (Be = 1.5 bins for Hann), here 0.1 %, and the impulse
    # response leaking across segment ends (decay time 1 / (zeta wn) = 0.5 s
    # against 41 s segments) about 1 %: 2 % on |H|, 1 degree on its phase.
    assert np.max(np.abs(np.abs(h[band]) / np.abs(exact[band]) - 1)) < 0.02
    assert np.max(np.abs(np.angle(h[band] / exact[band], deg=True))) < 1.0


def test_coherence_falls_with_uncorrelated_noise_as_theory_says():
    b, a = _filter()
    n = 2**20
    x = _white(n, 2)
    clean = signal.lfilter(b, a, x)
    sigma = 0.5
    noise = sigma * _white(n, 3)
    nperseg = 1024
    f, h, coh = h1_transmissibility(x, clean + noise, FS, nperseg=nperseg)
    _, exact = signal.freqz(b, a, worN=f, fs=FS)
    # one-sided PSDs of unit white noise: 2 / fs; of the clean output |H|^2 2 / fs
    s_clean, s_noise = np.abs(exact) ** 2 * 2 / FS, sigma**2 * 2 / FS
    theory = s_clean / (s_clean + s_noise)
    band = (f >= 0.3) & (f <= 20.0)
    assert theory[band].min() < 0.3 and theory[band].max() > 0.9  # the noise matters over the band
    # About 2000 half-overlapping segments: the estimate's random error is
    # sqrt(2) (1 - g2) sqrt(g2) / sqrt(nd) < 0.02, its bias (1 - g2)^2 / nd
    # below 1e-3; 0.06 is three standard deviations at the worst bin.
    assert np.max(np.abs(coh[band] - theory[band])) < 0.06
    assert abs(np.mean(coh[band] - theory[band])) < 0.005
    # and H1 stays unbiased by output noise where coherence is still fair
    fair = band & (theory > 0.5)
    assert np.median(np.abs(np.abs(h[fair]) / np.abs(exact[fair]) - 1)) < 0.02


def test_time_record_transmissibility_uses_h1(tmp_path):
    b, a = _filter()
    x = _white(6000, 4)
    y = signal.lfilter(b, a, x)
    p = tmp_path / "record.csv"
    p.write_text("time_s,a_floor,a_seat\n" + "".join(f"{i / FS:.4f},{u:.17g},{v:.17g}\n" for i, (u, v) in
                                                     enumerate(zip(x, y))))
    rec = measurements.load(p)
    f, h, coh = rec.transmissibility()
    f2, h2, coh2 = h1_transmissibility(x, y, FS, nperseg=len(x) // 8)  # the stated default
    assert np.allclose(f, f2) and np.allclose(h, h2) and np.allclose(coh, coh2)
    assert f[0] > 0 and f[0] == pytest.approx(FS / (len(x) // 8))


def test_h1_refuses_segments_longer_than_the_record():
    with pytest.raises(ValueError, match="Welch segments"):
        h1_transmissibility(np.ones(100), np.ones(100), 10.0, nperseg=200)
