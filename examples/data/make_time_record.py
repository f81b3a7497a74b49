"""Makes examples/data/time_record_example.csv: the time-record form that
``seatfmu fit`` reads (``time_s,a_floor,a_seat[,travel_m]``), produced by the
FMU from a known parameter set, so that a fit to it can be checked against
the truth.

- seat: the ISRI preset, rigid 56.2 kg load, with TRUTH below changed;
- floor: Gaussian random acceleration, flat PSD over 0.5-10 Hz (the band a
  seat's transmissibility is identified over), 1.5 m/s^2 rms, seed 1;
- 60 s at 200 Hz (the FMU's communication step 5 ms, the floor linear
  between samples), the first 5 s (start from rest) left out;
- a_seat with 2 % (of its rms) white measurement noise added, seed 2, as an
  accelerometer would; travel_m as the FMU computes it.

    python examples/data/make_time_record.py [OUT.csv]
"""

import sys
from pathlib import Path

import numpy as np

import seatfmu
from seatfmu import presets
from seatfmu.lab import excitation, measurements

TRUTH = {"K1A": 5400.0, "C1A": 640.0, "FCD": 24.0}  # the preset's 4900, 710, 20
FS, DURATION, SETTLE = 200.0, 60.0, 5.0
BAND_HZ, FLOOR_RMS = (0.5, 10.0), 1.5
NOISE = 0.02  # of the seat's rms
OUT = Path(__file__).resolve().parent / "time_record_example.csv"


def make(out=OUT):
    preset = presets.parameters("isri", "rigid")
    params = {**preset, **TRUTH}
    level = FLOOR_RMS**2 / (BAND_HZ[1] - BAND_HZ[0])  # flat PSD, (m/s^2)^2/Hz
    flat = excitation.TabulatedPSD([0.0, 100.0], [level, level])
    n = int(round((SETTLE + DURATION) * FS)) + 1
    t, a = excitation.gaussian_noise(flat, n / FS, FS, seed=1, f_min=BAND_HZ[0], f_max=BAND_HZ[1])
    with seatfmu.SeatFMU() as fmu:
        out_fmu = fmu.simulate(t, a, np.diff(a) * FS, params=params)  # the chord slope: linear between samples
    keep = t >= SETTLE - 1e-9
    seat = out_fmu["a_seat"][keep]
    seat = seat + NOISE * seat.std() * np.random.default_rng(2).standard_normal(seat.size)
    rows = np.column_stack([t[keep] - t[keep][0], a[keep], seat, out_fmu["travel"][keep]])
    header = "\n".join([
        "# A time record made by the FMU (examples/data/make_time_record.py), not measured:",
        "# ISRI seat preset, rigid 56.2 kg load, with " + ", ".join(f"{k} = {v:g}" for k, v in TRUTH.items()),
        f"# (the preset's {', '.join(f'{preset[k]:g}' for k in TRUTH)}); floor: Gaussian random,"
        f" flat PSD {BAND_HZ[0]:g}-{BAND_HZ[1]:g} Hz,",
        f"# {FLOOR_RMS:g} m/s^2 rms, seed 1; {FS:g} Hz; a_seat with {NOISE * 100:g} % white noise (seed 2).",
        "time_s,a_floor,a_seat,travel_m"])
    np.savetxt(out, rows, fmt=["%.3f", "%.6g", "%.6g", "%.6g"], delimiter=",", header=header, comments="")
    return out


if __name__ == "__main__":
    path = make(*(Path(p) for p in sys.argv[1:]))
    record = measurements.load(path)
    f, h, coh = record.transmissibility()
    band = (f >= BAND_HZ[0]) & (f <= BAND_HZ[1])
    k = np.flatnonzero(band)[np.argmax(np.abs(h[band]))]
    print(f"wrote {path} ({path.stat().st_size / 1e6:.2f} MB, {len(record.time_s)} samples at {record.fs:g} Hz)")
    print(f"H1 peak {abs(h[k]):.2f} at {f[k]:.2f} Hz; coherence {coh[band].min():.2f}-{coh[band].max():.2f} "
          f"over {BAND_HZ[0]:g}-{BAND_HZ[1]:g} Hz; travel {np.abs(record.travel_m).max() * 1000:.1f} mm at most")
