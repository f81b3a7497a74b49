"""Random cab-floor vibration test on the FMU: PSDs and ride metrics.

The floor acceleration is synthesised from a target PSD (docs/model.md
section 7) or read from a measured CSV, fed to the FMU at the sample rate
``fs`` as value plus slope (so the FMU sees the piecewise-linear signal
through the samples), and the responses are assessed as ISO 2631-1 asks,
plus the thesis's ISO 2631 (1985) fatigue-decreased-proficiency comparison. The first ``settle_s`` seconds,
where the seat starts from rest, are left out of every metric.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import signal

from ..fmu import presets
from . import excitation, iso2631

# Read at every step (one fmi2GetReal); the stop-impact counter once a chunk.
RANDOM_OUTPUTS = ("a_seat", "a_suspension", "travel")
FDP_HOURS = (1.0, 2.5, 4.0, 8.0)  # the thesis's exposure limits


@dataclass
class RandomResult:
    metrics: dict
    psd: dict              # frequency_hz and the Welch PSDs of floor, seat, suspension, travel
    bands: dict            # third-octave band rms of the seat and the FDP limits
    excerpt: dict          # the first seconds after settling: time_s, a_floor, a_seat, a_suspension, travel
    fs: float
    input_label: str
    params: dict = field(default_factory=dict)


def floor_input(spectrum=None, duration: float = 120.0, fs: float = 1000.0, seed: int = 0,
                floor_csv=None, method: str = "sines", phi_max: float | None = None,
                f_min: float = 0.2, f_max: float = 40.0):
    """(t, a, slope, label): floor acceleration at t[k] with the slope to use
    over [t[k], t[k+1]); len(t) = len(a) = len(slope) + 1."""
    if floor_csv is not None:
        t, a = excitation.read_floor_csv(floor_csv)
        return t - t[0], a, np.diff(a) / np.diff(t), f"measured floor {floor_csv}"
    name = spectrum if not str(spectrum).lower().endswith(".csv") else excitation.read_psd_csv(spectrum)
    if phi_max is not None and str(spectrum).lower() not in ("class1", "class2"):
        raise ValueError(f"phi_max applies to the thesis spectra class1 and class2, not {spectrum!r}")
    kw = {} if phi_max is None else {"phi_max": phi_max}
    psd = (lambda f: excitation.spectrum_psd(f, name, **kw)) if kw else name
    label = f"{spectrum} ({'sum of sines' if method == 'sines' else 'Gaussian noise'}, seed {seed})"
    n_duration = duration + 1.0 / fs  # one sample more: the value at the end of the last step
    if method == "sines":
        t, a = excitation.sum_of_sines(psd, n_duration, fs, seed=seed, f_min=f_min, f_max=f_max, df=1.0 / duration)
    elif method == "gaussian":
        t, a = excitation.gaussian_noise(psd, n_duration, fs, seed=seed, f_min=f_min, f_max=f_max)
    else:
        raise ValueError(f"unknown synthesis method {method!r} (sines or gaussian)")
    return t, a, np.diff(a) * fs, label  # chord slopes: the piecewise-linear signal through the samples


class _Welch:
    """Welch PSD (Hann, 50 % overlap, mean of segment periodograms) fed in
    pieces: each call averages the whole segments it completes, so the
    result equals one scipy.signal.welch call on the whole record."""

    def __init__(self, fs: float, nperseg: int):
        self.fs, self.nper = fs, nperseg
        self.hop = nperseg - int(round(0.5 * nperseg))
        self.buf = np.empty(0)
        self.acc, self.count, self.f = None, 0, None

    def add(self, x: np.ndarray) -> None:
        buf = np.concatenate([self.buf, x])
        if len(buf) >= self.nper:
            nseg = 1 + (len(buf) - self.nper) // self.hop
            used = buf[: (nseg - 1) * self.hop + self.nper]
            self.f, p = signal.welch(used, self.fs, window="hann", nperseg=self.nper,
                                     noverlap=self.nper - self.hop, detrend="constant", scaling="density")
            self.acc = p * nseg if self.acc is None else self.acc + p * nseg
            self.count += nseg
            buf = buf[nseg * self.hop:]
        self.buf = buf

    def result(self) -> tuple[np.ndarray, np.ndarray]:
        if self.count == 0:
            raise ValueError("record shorter than one PSD segment")
        return self.f, self.acc / self.count


class Assessor:
    """ISO 2631-1 metrics, PSDs and band rms, accumulated chunk by chunk so
    that a long record is never held in memory.

    The Wk filters run from the first sample (no start-up transient in the
    metrics); everything else counts only the chunks added with
    ``settling=False``. Definitions as in seatfmu.iso2631.
    """

    def __init__(self, fs: float, kept_duration_s: float, beta: float, segment_s: float = 10.0, tau: float = 1.0):
        self.fs, self.beta = fs, beta
        self.sos = iso2631.weighting_sos(fs)
        self.zi_floor = np.zeros((self.sos.shape[0], 2))
        self.zi_seat = np.zeros((self.sos.shape[0], 2))
        nper = int(round(min(segment_s, kept_duration_s / 4) * fs))
        self.welch = {k: _Welch(fs, nper) for k in ("floor", "seat", "suspension", "travel")}
        self.n_tau = max(int(round(tau * fs)), 1)
        self.tail = np.empty(0)  # last n_tau - 1 squared weighted seat samples, for the running rms
        self.sums = dict.fromkeys(("n", "floor2", "floor_w2", "seat2", "seat_w2", "seat_w4", "travel2"), 0.0)
        self.peak_seat_w = self.max_travel = self.max_run = 0.0
        self.impacts_start = self.impacts_end = 0

    def add(self, a_floor: np.ndarray, out: dict, impacts: int, settling: bool = False) -> None:
        """One chunk: floor acceleration and FMU outputs at its samples, and
        the stop-impact counter at its end."""
        floor_w, self.zi_floor = signal.sosfilt(self.sos, a_floor, zi=self.zi_floor)
        seat_w, self.zi_seat = signal.sosfilt(self.sos, out["a_seat"], zi=self.zi_seat)
        if settling:
            self.impacts_start = self.impacts_end = int(impacts)
            return
        self.impacts_end = int(impacts)
        fl, fw, se, sw, tr = a_floor, floor_w, out["a_seat"], seat_w, out["travel"]
        s = self.sums
        s["n"] += len(fl)
        s["floor2"] += float(fl @ fl)
        s["floor_w2"] += float(fw @ fw)
        s["seat2"] += float(se @ se)
        s["seat_w2"] += float(sw @ sw)
        s["seat_w4"] += float(np.sum(sw**4))
        s["travel2"] += float(tr @ tr)
        self.peak_seat_w = max(self.peak_seat_w, float(np.abs(sw).max()))
        self.max_travel = max(self.max_travel, float(np.abs(tr).max()))
        # running rms over tau, linear integration, zero before the record (iso2631.running_rms)
        sq = np.concatenate([self.tail, sw * sw])
        c = np.concatenate([[0.0], np.cumsum(sq)])
        ends = np.arange(len(self.tail) + 1, len(sq) + 1)
        window = c[ends] - c[np.maximum(ends - self.n_tau, 0)]
        self.max_run = max(self.max_run, float(window.max()))
        self.tail = sq[-(self.n_tau - 1):] if self.n_tau > 1 else np.empty(0)
        for key, x in (("floor", fl), ("seat", se), ("suspension", out["a_suspension"]), ("travel", tr)):
            self.welch[key].add(x)

    def result(self) -> tuple[dict, dict, dict]:
        s, fs = self.sums, self.fs
        n = s["n"]
        psd = {}
        for key, w in self.welch.items():
            psd["frequency_hz"], psd[key] = w.result()
        f, g_seat = psd["frequency_hz"], psd["seat"]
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


def _record_warnings(params: dict, settle_s: float, f: np.ndarray) -> list[str]:
    """What makes a record too short to trust: the seat's start from rest
    not yet decayed (the cushion mode, time constant 2 m0 / Cc, is the least
    damped), or a PSD resolution coarser than the 0.1 Hz the thesis spectra
    need (their bandwidth is 0.3 Hz)."""
    warnings = []
    if params["Cc"] > 0 and settle_s < 4 * 2 * params["m0"] / params["Cc"]:
        warnings.append(f"settling time {settle_s:.3g} s is shorter than 4 cushion time constants "
                        f"({8 * params['m0'] / params['Cc']:.3g} s): start-up transients reach VDV and MTVV")
    df = float(f[1] - f[0])
    if df > 0.1 + 1e-9:
        warnings.append(f"PSD resolution {df:.3g} Hz is coarser than 0.1 Hz: use a longer record")
    return warnings


def random_test(params: dict | None = None, spectrum="class2", duration: float = 120.0, fs: float = 1000.0,
                seed: int = 0, floor_csv=None, method: str = "sines", phi_max: float | None = None,
                settle_s: float | None = None, fmu=None, chunk_s: float = 60.0, excerpt_s: float = 10.0,
                progress: bool = False) -> RandomResult:
    """Synthesise (or read) the floor input, run the FMU chunk by chunk and
    assess the seat as it goes (memory does not grow with the record beyond
    the input itself).

    ``settle_s`` defaults to min(5 s, 10 % of the record).
    """
    from ..fmu import SeatFMU
    from ..report import progress_bar

    params = dict(params or presets.parameters())
    t, a, slope, label = floor_input(spectrum, duration, fs, seed, floor_csv, method, phi_max)
    if floor_csv is not None:
        fs = 1.0 / float(np.median(np.diff(t)))
    settle_s = min(5.0, 0.1 * (t[-1] - t[0])) if settle_s is None else settle_s
    n_steps = len(t) - 1
    k0 = max(int(np.searchsorted(t, t[0] + settle_s)), 1)  # first kept sample
    assessor = Assessor(fs, t[-1] - t[k0], params["beta"])
    excerpt = {k: [] for k in ("time_s", "a_floor", "a_seat", "a_suspension", "travel")}
    n_excerpt = int(round(excerpt_s * fs))
    # chunks of steps; one ends where the settling ends (outputs of steps
    # i..j-1 are the samples i+1..j), so that each chunk is wholly one or the other
    chunk = max(int(round(chunk_s * fs)), 1)
    edges = sorted({0, n_steps, *range(k0 - 1, n_steps, chunk)})
    own = fmu is None
    fmu = fmu or SeatFMU(instance_name="random")
    try:
        fmu.start(params, float(a[0]), float(t[0]), RANDOM_OUTPUTS)
        with progress_bar(n_steps, "random", "step", progress, unit_scale=True) as bar:
            for i, j in zip(edges[:-1], edges[1:]):
                out = fmu.advance(t[i:j + 1], a[i:j], slope[i:j])
                settling = j < k0
                assessor.add(a[i + 1:j + 1], out, fmu.get(["stop_impacts"])["stop_impacts"], settling)
                got = sum(len(x) for x in excerpt["time_s"])
                if not settling and got < n_excerpt:
                    for key, x in (("time_s", t[i + 1:j + 1]), ("a_floor", a[i + 1:j + 1]), ("a_seat", out["a_seat"]),
                                   ("a_suspension", out["a_suspension"]), ("travel", out["travel"])):
                        excerpt[key].append(x[: n_excerpt - got])
                bar.update(j - i)
    finally:
        if own:
            fmu.close()
    metrics, psd, bands = assessor.result()
    metrics["warnings"] = _record_warnings(params, settle_s, psd["frequency_hz"])
    return RandomResult(metrics=metrics, psd=psd, bands=bands, excerpt={k: np.concatenate(v) for k, v in excerpt.items()},
                        fs=fs, input_label=label, params=params)


SUMMARY_KEYS = [
    ("floor_rms", "floor rms (m/s2)"), ("floor_rms_wk", "floor rms Wk (m/s2)"),
    ("seat_rms", "seat rms (m/s2)"), ("seat_rms_wk", "seat rms Wk (m/s2)"),
    ("seat_value", "SEAT"), ("vdv_seat", "seat VDV (m/s1.75)"), ("mtvv_seat", "seat MTVV (m/s2)"),
    ("crest_factor_seat", "seat crest factor"), ("max_abs_travel_m", "max |travel| (m)"),
    ("stop_impacts", "stop impacts"), ("fdp_exposure_hours", "ISO 2631 (1985) FDP exposure (h)"),
]


def summary_lines(result: RandomResult) -> list[str]:
    width = max(len(label) for _, label in SUMMARY_KEYS)
    lines = []
    for key, label in SUMMARY_KEYS:
        v = result.metrics[key]
        lines.append(f"{label:<{width}}  {v:.4g}" if isinstance(v, float) else f"{label:<{width}}  {v}")
    if result.metrics["fdp_status"] != "in_table":
        lines.append(f"{'':<{width}}  ({result.metrics['fdp_status']}: beyond the 1 min - 24 h table)")
    return lines


def write_random(result: RandomResult, out_dir, title: str = "") -> dict:
    """summary.json, psd.csv, third_octave.csv, time_history.csv (excerpt), plots and parameters.ssv."""
    from pathlib import Path

    from .. import report

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    ex = result.excerpt
    f = result.psd["frequency_hz"]
    fc = result.bands["centre_hz"]
    limits = {f"FDP {h:g} h (PSD equivalent)": (fc, iso2631.fdp_psd_limit(fc, h)) for h in FDP_HOURS}
    files = {
        "summary": report.write_json(out / "summary.json", {**result.metrics, "input": result.input_label,
                                                            "sample_rate_hz": result.fs,
                                                            "parameters": result.params}),
        "psd": report.write_columns_csv(out / "psd.csv", {
            "frequency_hz": f, "floor_psd": result.psd["floor"], "seat_psd": result.psd["seat"],
            "suspension_psd": result.psd["suspension"], "travel_psd_m2_per_hz": result.psd["travel"]}),
        "bands": report.write_columns_csv(out / "third_octave.csv", result.bands),
        "time_history": report.write_columns_csv(out / "time_history.csv", {
            "time_s": ex["time_s"], "a_floor": ex["a_floor"], "a_seat": ex["a_seat"],
            "a_suspension": ex["a_suspension"], "travel_m": ex["travel"]}),
        "psd_plot": report.plot_psds(out / "psd.png", f, {"floor": result.psd["floor"], "seat": result.psd["seat"],
                                                          "suspension": result.psd["suspension"]},
                                     limits, title=title),
        "time_plot": report.plot_time_history(out / "time_history.png", ex["time_s"],
                                              {"floor": ex["a_floor"], "seat": ex["a_seat"]},
                                              ex["travel"], result.metrics["beta_m"], title=title),
        "parameters": report.write_parameters(out, result.params, "random"),
    }
    return files
