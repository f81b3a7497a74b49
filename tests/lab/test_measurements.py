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
    # finite but no seat test: refused before any run, naming the line (the physical ranges, seatfmu.lab.ranges)
    "1e308 transmissibility": (_sweep(GOOD[0], "2.6,0.0125,seat,1e308,,at"), ["line 6", "transmissibility", "outside"]),
    "1e6 Hz": (_sweep(GOOD[0], "1e6,0.0125,seat,0.7,,at"), ["line 6", "frequency_hz", "outside 0.01 to 1000 Hz"]),
    "1e-6 Hz": (_sweep(GOOD[0], "1e-6,0.0125,seat,0.7,,at"), ["line 6", "frequency_hz", "outside"]),
    "5 m stroke": (_sweep(GOOD[0], "2.6,5,seat,0.7,,at"), ["line 6", "amplitude_pp_m", "outside 0 to 1 m"]),
    "time 1e308 floor": (_time(edit={20: "0.200000,1e308,1"}), ["line 22", "a_floor", "beyond"]),
    "time a week": ("time_s,a_floor,a_seat\n0,1,1\n302400,1,1\n604800,1,1\n", ["time_s spans 604800 s"]),
    "time at 1 GHz": ("time_s,a_floor,a_seat\n" + "".join(f"{i}e-9,1,1\n" for i in range(20)), ["sampling rate"]),
    "5 MB field": (_sweep(GOOD[0], "2.6,0.0125,seat,0.7,," + "x" * 5_000_000), ["line 6", "not a CSV row"]),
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


# -- laboratory formats: UFF 58, MAT v5 and v7.3, TDMS, HDF5 ----------------------
# Each test makes its example file with the library a laboratory's software
# would use, from the same numbers as a CSV file, and reads both.

LAB_F = np.array([1.2, 1.8, 2.6, 4.0])
LAB_A = (0.0125, 0.025)


def lab_curves():
    """{(quantity, amplitude): complex transmissibility at LAB_F}: the
    linearised ISRI seat, so that the values look like a seat's."""
    from seatfmu.analysis.linearized import harmonic_response
    from seatfmu.fmu import presets

    base = presets.parameters("isri", "rigid")
    out = {}
    for a in LAB_A:
        h = harmonic_response(base, LAB_F, a)
        out["seat", a], out["suspension", a] = np.asarray(h.T_seat), np.asarray(h.T_suspension)
    return out


def write_lab_points(path, curves=None):
    """The curves as a file of ``path``'s format (channels Ch_seat and Ch_susp,
    a frequency channel "f", amplitude channel "amp"; UFF: one FRF dataset
    per quantity and amplitude, the load case numbering the amplitude) and
    as CSV (``path`` with .csv), with the mapping that reads it."""
    curves = curves or lab_curves()
    names = {"seat": "Ch_seat", "suspension": "Ch_susp"}
    f = np.concatenate([LAB_F for _ in LAB_A])
    a = np.concatenate([np.full(LAB_F.size, amp) for amp in LAB_A])
    T = {q: np.concatenate([curves[q, amp] for amp in LAB_A]) for q in names}
    mapping = {"seat": "Ch_seat", "suspension": "Ch_susp", "frequency": "f", "amplitude_pp_m": "amp"}
    suffix = path.suffix
    if suffix == ".uff":
        import pyuff

        sets = [pyuff.prepare_58(func_type=4, load_case_id=case, rsp_ent_name=names[q], rsp_node=1, rsp_dir=3,
                                 ref_ent_name="floor", ref_node=1, ref_dir=3, data=curves[q, amp], x=LAB_F,
                                 abscissa_spacing=0, id1=f"{q} / floor, {amp} m p-p",
                                 abscissa_spec_data_type=18, ordinate_spec_data_type=12, orddenom_spec_data_type=12)
                for q in names for case, amp in enumerate(LAB_A, start=1)]
        pyuff.UFF(str(path)).write_sets(sets, mode="overwrite")
        mapping = {"seat": "Ch_seat", "suspension": "Ch_susp", "amplitude_pp_m": {"1": LAB_A[0], "2": LAB_A[1]}}
    elif path.name.endswith("_v73.mat"):
        write_mat73(path, {"f": f, "amp": a, "Ch_seat": T["seat"], "Ch_susp": T["suspension"]})
    elif suffix == ".mat":
        from scipy import io

        io.savemat(path, {"f": f, "amp": a, "Ch_seat": T["seat"], "Ch_susp": T["suspension"]})
    elif suffix == ".tdms":
        from nptdms import ChannelObject, TdmsWriter

        with TdmsWriter(str(path)) as w:
            w.write_segment([ChannelObject("sweep", n, v) for n, v in
                             (("f", f), ("amp", a), ("Ch_seat", T["seat"]), ("Ch_susp", T["suspension"]))])
        mapping = {"seat": "sweep/Ch_seat", "suspension": "Ch_susp", "frequency": "sweep/f", "amplitude_pp_m": "amp"}
    elif suffix == ".h5":
        import h5py

        with h5py.File(path, "w") as h:
            g = h.create_group("sweep")
            for n, v in (("f", f), ("amp", a), ("Ch_seat", T["seat"]), ("Ch_susp", T["suspension"])):
                g[n] = v
    csv = path.with_suffix(".csv")
    with open(csv, "w") as out:
        out.write(SWEEP)
        for q in names:
            for j in range(f.size):
                t = T[q][j]
                out.write(f"{float(f[j])!r},{float(a[j])!r},{q},{float(abs(t))!r},{float(np.degrees(np.angle(t)))!r},at\n")
    return mapping, csv


def write_mat73(path, arrays):
    """A MATLAB v7.3 MAT-file as MATLAB writes it: HDF5 behind a 512-byte
    header, each vector a 1 x n dataset, a complex one a (real, imag) compound."""
    import h5py

    with h5py.File(path, "w", userblock_size=512) as h:
        for name, v in arrays.items():
            v = np.asarray(v)
            if np.iscomplexobj(v):
                c = np.empty(v.shape, dtype=[("real", "<f8"), ("imag", "<f8")])
                c["real"], c["imag"] = v.real, v.imag
                v = c
            h.create_dataset(name, data=v.reshape(-1, 1))  # MATLAB's column-major 1 x n
            h[name].attrs["MATLAB_class"] = np.bytes_("double")
    header = b"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: Fri Dec 18 12:00:00 2026 HDF5 schema 1.00 ."
    with open(path, "r+b") as f:
        f.write(header.ljust(116, b" ") + b"\0" * 8 + b"\x00\x02" + b"IM")


@pytest.mark.parametrize("name", ["points.uff", "points.mat", "points_v73.mat", "points.tdms", "points.h5"])
def test_lab_format_points_equal_csv(tmp_path, name):
    """Issue 25: transmissibility curves from each laboratory format, the
    channels mapped by name, are the points of the same data as CSV: every
    frequency a point "at" it, magnitude and phase (UFF's ASCII numbers to
    about 1e-12, the binary formats exactly)."""
    mapping, csv = write_lab_points(tmp_path / name)
    pts, ref = measurements.load(tmp_path / name, mapping), measurements.load(csv)
    assert isinstance(pts, SweepPoints) and pts.n == ref.n == 16
    order = np.lexsort((pts.frequency_hz, pts.amplitude_pp_m, pts.quantity))
    ref_order = np.lexsort((ref.frequency_hz, ref.amplitude_pp_m, ref.quantity))
    tol = 1e-11 if name.endswith(".uff") else 0.0
    for field in ("frequency_hz", "amplitude_pp_m", "transmissibility", "phase_deg"):
        assert getattr(pts, field)[order] == pytest.approx(getattr(ref, field)[ref_order], rel=tol, abs=tol), field
    assert [pts.quantity[i] for i in order] == [ref.quantity[i] for i in ref_order]


def test_lab_format_time_records_equal_csv(tmp_path):
    """A time record from UFF (function type 1), MAT, TDMS (a waveform: its
    time from wf_increment) and HDF5 is the CSV's."""
    import h5py
    import pyuff
    from nptdms import ChannelObject, TdmsWriter
    from scipy import io

    fs, n = 200.0, 400
    t = np.arange(n) / fs
    floor, seat = np.sin(2 * np.pi * 1.5 * t), 0.8 * np.sin(2 * np.pi * 1.5 * t - 0.4)
    ref = tmp_path / "record.csv"
    ref.write_text("time_s,a_floor,a_seat\n" + "".join(f"{float(t[i])!r},{float(floor[i])!r},{float(seat[i])!r}\n"
                                                            for i in range(n)))
    pyuff.UFF(str(tmp_path / "record.uff")).write_sets(
        [pyuff.prepare_58(func_type=1, rsp_ent_name=ch, rsp_node=1, rsp_dir=3, ref_ent_name="none", ref_node=0,
                          ref_dir=0, data=v, x=t, abscissa_spacing=1, abscissa_min=0.0, abscissa_inc=1 / fs,
                          id1=ch, load_case_id=1, abscissa_spec_data_type=17, ordinate_spec_data_type=12,
                          orddenom_spec_data_type=0) for ch, v in (("floor", floor), ("seat", seat))], mode="overwrite")
    io.savemat(tmp_path / "record.mat", {"t": t, "floor": floor, "seat": seat})
    with TdmsWriter(str(tmp_path / "record.tdms")) as w:
        w.write_segment([ChannelObject("rig", ch, v, properties={"wf_increment": 1 / fs, "wf_start_offset": 0.0})
                         for ch, v in (("floor", floor), ("seat", seat))])
    with h5py.File(tmp_path / "record.h5", "w") as h:
        h["t"], h["acc/floor"], h["acc/seat"] = t, floor, seat
    want = measurements.load(ref)
    for name, mapping in (("record.uff", {}), ("record.mat", {"time": "t"}), ("record.tdms", {}),
                          ("record.h5", {"time": "t", "floor": "acc/floor", "seat": "seat"})):
        rec = measurements.load(tmp_path / name, mapping)
        assert isinstance(rec, TimeRecord) and rec.travel_m is None, name
        # UFF: ASCII to 12 digits; TDMS: a waveform's times computed, start + i increment
        tol = 1e-11 if name.endswith(".uff") else 1e-15 if name.endswith(".tdms") else 0.0
        for field in ("time_s", "a_floor", "a_seat"):
            assert getattr(rec, field) == pytest.approx(getattr(want, field), rel=tol, abs=tol), (name, field)


@pytest.mark.parametrize("name", ["points.uff", "points.mat", "points.tdms", "points.h5"])
def test_lab_format_missing_channel_is_one_line(tmp_path, name):
    mapping, _ = write_lab_points(tmp_path / name)
    mapping = {**mapping, "seat": "Ch_nope", "suspension": "Ch_nada"}
    with pytest.raises(MeasurementError, match=rf"^{tmp_path / name}: no channel 'Ch_nope' \(seat: .*its channels: "
                                               r".*Ch_seat.*in the channel map: seat=NAME$"):
        measurements.load(tmp_path / name, mapping)


def test_channel_map_from_the_command_line_and_a_file(tmp_path):
    assert measurements.channel_map("seat=Ch2, floor=Ch1,amplitude_pp_m=0.025") == {
        "seat": "Ch2", "floor": "Ch1", "amplitude_pp_m": 0.025}
    f = tmp_path / "rig.toml"
    f.write_text('seat = "sweep/Ch_seat"\n[amplitude_pp_m]\n1 = 0.0125\n2 = 0.025\n')
    assert measurements.channel_map(str(f)) == {"seat": "sweep/Ch_seat", "amplitude_pp_m": {"1": 0.0125, "2": 0.025}}
    for bad, message in (("sit=Ch2", "'sit' is not a channel role"), ("seat", "expects ROLE=NAME"),
                         ("amplitude_pp_m=-1", "must be a positive number")):
        with pytest.raises(MeasurementError, match=message):
            measurements.channel_map(bad)


def test_a_fit_from_each_lab_format_equals_the_csv_fit(tmp_path):
    """Issue 25: the fit (K1A and C1A, the linearised stage, its final
    residuals the FMU's) from each format equals the fit from the same data
    as CSV within 1e-9 relative."""
    from seatfmu.fmu import presets
    from seatfmu.workflows import fit as F

    base = presets.parameters("isri", "rigid")
    # measured curves: the seat's with its bleed damping and spring moved
    truth = dict(base, K1A=base["K1A"] * 1.1, C1A=base["C1A"] * 0.8)
    from seatfmu.analysis.linearized import harmonic_response

    curves = {}
    for a in LAB_A:
        h = harmonic_response(truth, LAB_F, a)
        curves["seat", a], curves["suspension", a] = np.asarray(h.T_seat), np.asarray(h.T_suspension)
    settings = F.FitSettings(fmu=False, starts=0, curve_points=0, samples_per_cycle=200)
    results = {}
    for name in ("points.uff", "points.mat", "points_v73.mat", "points.tdms", "points.h5"):
        mapping, csv = write_lab_points(tmp_path / name, curves)
        results[name] = F.fit(measurements.load(tmp_path / name, mapping), base, {"K1A": None, "C1A": None},
                              settings, workers=1)
    ref = F.fit(measurements.load(csv), base, {"K1A": None, "C1A": None}, settings, workers=1)
    assert ref.params["K1A"] == pytest.approx(truth["K1A"], rel=1e-4)  # the data are the linearisation's
    for name, r in results.items():
        for n in ("K1A", "C1A"):
            assert r.params[n] == pytest.approx(ref.params[n], rel=1e-9), (name, n)
        assert r.rms_log_residual == pytest.approx(ref.rms_log_residual, rel=1e-9), name


def test_fit_command_names_the_missing_channel_in_one_line(tmp_path, capsys):
    from seatfmu import cli

    mapping, _ = write_lab_points(tmp_path / "points.mat")
    code = cli.main(["fit", str(tmp_path / "points.mat"), "--free", "K1A", "--channels", "seat=Ch_x,frequency=f",
                     "--out", str(tmp_path / "out"), "--workers", "1"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1, err
    assert err[0].startswith("seatfmu: error: ") and "no channel 'Ch_x' (seat:" in err[0] and "Ch_seat" in err[0]
