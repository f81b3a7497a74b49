"""Laboratory sine sweep on the FMU: acceleration transmissibility.

As a vibration laboratory does it (docs/model.md section 7): the floor moves with
a constant *displacement* amplitude at each frequency of a grid; the floor
acceleration is the FMU's input, sampled ``samples_per_cycle`` times a cycle
and given with the slope to the next sample, so the FMU sees the continuous
piecewise-linear signal through the samples. Each frequency starts
from rest with the amplitude faded in over ``ramp_cycles`` cycles, then runs
cycle by cycle until steady state: the fundamental amplitudes of the seat and
suspension accelerations change by less than ``steady_tol`` (relative) from
one cycle to the next over ``steady_cycles`` consecutive cycles. The result
is measured over the last ``measure_cycles`` cycles. A run that has not
settled after ``max_time_s`` is reported with ``settled = False``.

Transmissibility is the ratio of complex fundamental (first-harmonic)
amplitudes over the floor acceleration the FMU received, computed over whole
cycles; phases are those of the same complex ratio. The received signal's
fundamental is that of the samples times sinc^2(pi f dt), exactly, for
linear interpolation (about 1 - 8e-5 at 200 samples a cycle), and times
sinc(pi f dt) exp(-j pi f dt) for an FMU that holds each sample over its step
(no canInterpolateInputs): dividing by it leaves the ratio free of the
sampling. The seat's is ``a_seat``'s. The
suspension's is taken from the travel ``x1 = z1 - z0`` (the suspension top
relative to the floor, positive up): ``z1'' = z0'' + x1''``, so with X and A
the fundamentals of travel and floor acceleration

    T_suspension = 1 + (j w)^2 X / A = 1 - w^2 X / A.

The travel is smooth where ``a_suspension`` jumps (at each travel reversal,
friction changes sign), and the samples of a jump alias into the
fundamental: the acceleration's ratio read about 0.4 % high at 2.6 Hz and
12.5 mm, 2 % at 5 Hz, at 200 samples a cycle. An FMU with no travel output
(``mapping``) falls back to its suspension acceleration, and the sweep's
``notes`` say so.

Any seat FMU can be swept (``mapping``, seatfmu.fmu.mapping): the summary
leaves out what its outputs cannot give (neither travel nor suspension
acceleration: no suspension transmissibility; no travel velocity: no
lock-up and no break-away frequency) and its ``notes`` say so. An FMU that
has both travel and suspension acceleration is checked: where the two
suspension transmissibilities differ by more than ``CONSISTENCY`` the notes
say so (a travel of the wrong sign or reference, say). An FMU of another exporter
always runs in worker processes, even for one run.
"""

from __future__ import annotations

import contextlib
import math
import os
from dataclasses import dataclass, field

import numpy as np

from .frequencies import frequency_grid  # noqa: F401  (also its old import path)
from ..fmu import presets
from .excitation import sine_floor
from .executor import Executor, worker_fmu

DEFAULT_AMPLITUDES_PP = (0.0125, 0.025, 0.0375)  # m peak-to-peak: the thesis's laboratory amplitudes
DEFAULT_FREQUENCY_GRID = (0.5, 8.0, 0.1)  # Hz: start, stop (inclusive), step
DEFAULT_VEHICLE_FREQUENCY_HZ = 2.6  # where the thesis reports the transmissibility


DEFAULT_FREQUENCIES = frequency_grid(*DEFAULT_FREQUENCY_GRID)
# Read at every step (one fmi2GetReal); the stop-impact counter once a cycle.
SWEEP_OUTPUTS = ("a_seat", "a_suspension", "travel", "travel_velocity")


@dataclass(frozen=True)
class SweepSettings:
    """How each frequency is run and judged steady."""

    samples_per_cycle: int = 200  # communication steps per cycle
    ramp_cycles: float = 3.0
    steady_tol: float = 1e-3
    steady_cycles: int = 3
    measure_cycles: int = 3
    min_cycles: int = 8
    max_time_s: float = 60.0


def _fundamental(x: np.ndarray, basis: np.ndarray) -> complex:
    """Complex first-harmonic amplitude of samples over one whole cycle,
    ``basis`` = exp(-j phase) at the samples."""
    return 2.0 * np.mean(x * basis)


def run_frequency(fmu, params: dict, frequency_hz: float, amplitude_pp: float,
                  settings: SweepSettings = SweepSettings()) -> dict:
    """One frequency of the sweep on an open SeatFMU; returns a table row."""
    n = settings.samples_per_cycle
    period = 1.0 / frequency_hz
    dt = period / n
    ramp_s = settings.ramp_cycles * period
    a_start = sine_floor(0.0, frequency_hz, amplitude_pp, ramp_s)[0]  # 0: the fade-in starts at rest
    foreign = getattr(fmu, "foreign", False)
    provides = getattr(fmu, "provides", frozenset(SWEEP_OUTPUTS) | {"stop_impacts"})
    if not foreign:  # our model's parameters complete the set; another FMU takes its own only
        params = {**presets.parameters(), **params}
    beta = params.get("beta", math.inf) if not foreign else math.inf  # the stop's travel: ours only
    # locked: the travel held exactly still and its rate exactly zero, which needs both outputs
    can_lock = {"travel", "travel_velocity"} <= provides
    # the suspension's transmissibility from the travel where the FMU has one (module docstring)
    susp_source = suspension_source(provides)
    cross_check = foreign and {"travel", "a_suspension"} <= provides
    w2 = (2.0 * math.pi * frequency_hz) ** 2
    fmu.start(params, float(a_start), 0.0, SWEEP_OUTPUTS)

    k = np.arange(n + 1)
    basis = np.exp(-2j * np.pi * k[1:] / n)  # the same at every cycle: whole cycles of n samples
    mapping = getattr(fmu, "mapping", None)
    if mapping is not None and not mapping.input_derivatives:
        # an FMU that holds each sample over its step receives a staircase: its
        # fundamental is the samples' times sinc(f dt) exp(-j pi f dt), half a step late
        interpolation_gain = np.sinc(1.0 / n) * np.exp(-1j * np.pi / n)
    else:
        interpolation_gain = np.sinc(1.0 / n) ** 2  # np.sinc(x) = sin(pi x)/(pi x); f dt = 1/n
    cycles: list[dict] = []
    history: list[tuple[complex, complex]] = []
    settled = False
    n_ramp = math.ceil(settings.ramp_cycles)
    max_cycles = max(settings.min_cycles + n_ramp, int(settings.max_time_s / period))
    steady_input = sine_floor(k * dt, frequency_hz, amplitude_pp)[0]  # after the fade-in every cycle is alike
    last_impacts, last_travel = 0, 0.0
    for c in range(max_cycles):
        t = (c * n + k) * dt
        a = sine_floor(t, frequency_hz, amplitude_pp, ramp_s)[0] if c * period < ramp_s else steady_input
        out = fmu.advance(t, a, np.diff(a) / dt)  # chord slopes: continuous, no jump at the samples
        floor = _fundamental(a[1:], basis) * interpolation_gain
        impacts = int(fmu.get(["stop_impacts"])["stop_impacts"])
        travel = out["travel"]
        from_acceleration = _fundamental(out["a_suspension"], basis) / floor
        cyc = {
            "suspension": (1.0 - w2 * _fundamental(travel, basis) / floor if susp_source == "travel"
                           else from_acceleration if susp_source == "a_suspension" else 0j),
            "suspension_acceleration": from_acceleration,
            "seat": _fundamental(out["a_seat"], basis) / floor,
            "max_abs_travel": float(np.abs(travel).max()),
            # in a stop at a sample, or an impact between samples
            "stop_contact": bool(np.abs(travel).max() > beta or impacts > last_impacts),
            # locked all cycle: the FMU holds the travel exactly still and its rate exactly zero
            "locked": can_lock and bool(np.all(travel == last_travel) and np.all(out["travel_velocity"] == 0.0)),
            "impacts": impacts,
        }
        last_impacts, last_travel = impacts, travel[-1]
        cycles.append(cyc)
        if c < n_ramp:
            continue
        history.append((cyc["suspension"], cyc["seat"]))
        if len(history) > settings.steady_cycles and c + 1 >= settings.min_cycles:
            recent = history[-(settings.steady_cycles + 1):]
            changes = [
                abs(abs(b[i]) - abs(a_[i])) / max(abs(b[i]), 1e-12)
                for a_, b in zip(recent[:-1], recent[1:])
                for i in (0, 1)
            ]
            if max(changes) <= settings.steady_tol:
                settled = True
                break
    measured = cycles[-settings.measure_cycles:]
    impacts_before = cycles[-settings.measure_cycles - 1]["impacts"] if len(cycles) > settings.measure_cycles else 0
    t_susp = np.mean([m["suspension"] for m in measured]) if susp_source else complex(math.nan)
    t_seat = np.mean([m["seat"] for m in measured])
    check = {}
    if cross_check:  # how far the FMU's suspension acceleration lies from its travel's
        t_acc = np.mean([m["suspension_acceleration"] for m in measured])
        check["suspension_acceleration_difference"] = float(abs(t_acc - t_susp) / max(abs(t_susp), 1e-12))
    return {
        "amplitude_pp_m": amplitude_pp,
        "frequency_hz": frequency_hz,
        "transmissibility_suspension": float(abs(t_susp)),
        "transmissibility_seat": float(abs(t_seat)),
        "phase_suspension_deg": float(np.degrees(np.angle(t_susp))),
        "phase_seat_deg": float(np.degrees(np.angle(t_seat))),
        "max_abs_travel_m": max(m["max_abs_travel"] for m in measured),
        "stop_contact": any(m["stop_contact"] for m in measured),
        "stop_impacts_per_cycle": (measured[-1]["impacts"] - impacts_before) / len(measured),
        "locked": all(m["locked"] for m in measured),
        "settled": settled,
        "cycles": len(cycles),
        "simulated_s": len(cycles) * period,
        **check,
    }


# A foreign FMU's suspension acceleration and travel agree to this (relative,
# complex) or the sweep's notes say they do not; the acceleration's sampling
# artefact stays well below it at 100 samples a cycle and more.
CONSISTENCY = 0.05


def suspension_source(provides) -> str | None:
    """The output the suspension transmissibility is taken from: the travel,
    else the suspension acceleration, else None (not reported)."""
    return "travel" if "travel" in provides else "a_suspension" if "a_suspension" in provides else None


def suspension_notes(rows: list[dict], source: str | None) -> list[str]:
    """What a sweep's notes say of its suspension transmissibility: taken from
    the acceleration (no travel), or a travel that disagrees with the
    acceleration (``CONSISTENCY``)."""
    notes = []
    if source == "a_suspension":
        notes.append("the FMU has no travel output: the suspension transmissibility is from its suspension "
                     "acceleration, whose samples alias any jump in it into the fundamental (friction reversing: "
                     "0.4 % at 2.6 Hz on the ISRI seat at 200 samples a cycle)")
    far = [r for r in rows if r.get("suspension_acceleration_difference", 0.0) > CONSISTENCY]
    if far:
        worst = max(far, key=lambda r: r["suspension_acceleration_difference"])
        notes.append(f"the FMU's travel and suspension acceleration disagree at {len(far)} of {len(rows)} runs "
                     f"(suspension transmissibilities {100 * worst['suspension_acceleration_difference']:.0f} % "
                     f"apart at {worst['frequency_hz']:g} Hz): the travel's is reported; is the travel the "
                     "suspension top's displacement relative to the floor, positive up?")
    return notes


# -- the runs on the executor ---------------------------------------------------


def _run_task(task: tuple, fmu_file: str, mapping=None, controller=None) -> dict:
    """One run on a worker's FMU, loaded once per worker (seatfmu.lab.executor);
    in closed loop with ``controller`` (seatfmu.fmu.closed_loop.Controller)."""
    params, frequency_hz, amplitude_pp, settings = task
    return run_frequency(worker_fmu(fmu_file, mapping, controller), params, frequency_hz, amplitude_pp, settings)


def _task_key(task: tuple) -> str:
    """A finished run's name in a checkpoint (the parameters and settings are in its fingerprint)."""
    _, frequency_hz, amplitude_pp, _ = task
    return f"{amplitude_pp!r}@{frequency_hz!r}"


def _run_all(executor, tasks: list[tuple], checkpoint=None, progress: bool = False, controller=None) -> list[dict]:
    """The rows of ``tasks`` in their order; with a ``checkpoint`` every
    finished run is recorded as it finishes, and a run it holds already is
    not run again."""
    from ..report import progress_bar

    cp = checkpoint
    rows = [cp.get(_task_key(t)) if cp is not None else None for t in tasks]
    todo = [i for i, row in enumerate(rows) if row is None]
    with progress_bar(len(tasks), "sweep", "run", progress, initial=len(tasks) - len(todo)) as bar:
        for k, row in executor.as_completed(_run_task, [tasks[i] for i in todo], executor.fmu_file,
                                            executor.mapping, controller):
            i = todo[k]
            if cp is not None:
                cp.put(_task_key(tasks[i]), row)
            rows[i] = row
            bar.update()
    return rows


# -- the sweep -----------------------------------------------------------------


def planned_work(amplitudes_pp, frequencies_hz, vehicle_frequency_hz: float,
                 settings: SweepSettings = SweepSettings(), breakaway_resolution_hz: float = 0.01) -> dict:
    """How much a sweep will do, before it starts: ``runs`` (one per
    amplitude and grid frequency, ``extra`` of them at the vehicle frequency
    when it is off the grid), at most ``refinement`` bisection runs for the
    break-away frequencies, and at most ``max_steps_per_run`` FMU steps a run
    (the cycle cap at the highest frequency)."""
    freqs = sorted(float(f) for f in frequencies_hz)
    extra = 0 if vehicle_frequency_hz in freqs else len(amplitudes_pp)
    widest = max([b - a for a, b in zip(freqs, freqs[1:])] + [0.0])
    halvings = math.ceil(math.log2(widest / breakaway_resolution_hz)) if widest > breakaway_resolution_hz else 0
    top = max(freqs + [vehicle_frequency_hz])
    cycles = max(settings.min_cycles + math.ceil(settings.ramp_cycles), int(settings.max_time_s * top))
    return {"runs": len(amplitudes_pp) * len(freqs) + extra, "extra": extra,
            "refinement": len(amplitudes_pp) * halvings, "max_steps_per_run": cycles * settings.samples_per_cycle}


@dataclass
class SweepResult:
    """Rows (one per amplitude and frequency) and a summary per amplitude."""

    rows: list[dict]
    summary: dict
    params: dict
    settings: SweepSettings = field(default_factory=SweepSettings)
    notes: list = field(default_factory=list)  # what the FMU's outputs could not give
    fmu: str | None = None  # the FMU of another exporter it ran on (None: ours)
    controller: dict | None = None  # the controller in the loop (seatfmu.fmu.closed_loop.Controller.describe)

    def table(self, amplitude_pp: float, column: str) -> tuple[np.ndarray, np.ndarray]:
        """(frequencies, values) of one column for one amplitude, grid only."""
        sel = [r for r in self.rows if r["amplitude_pp_m"] == amplitude_pp and r["on_grid"]]
        return np.array([r["frequency_hz"] for r in sel]), np.array([r[column] for r in sel])


def _breakaway(rows: list[dict]) -> tuple[float, float] | None:
    """(last locked, first sliding) frequencies on the grid above the lock-up,
    or None if the suspension never locks."""
    rows = sorted(rows, key=lambda r: r["frequency_hz"])
    locked = [r["frequency_hz"] for r in rows if r["locked"]]
    if not locked:
        return None
    last = max(locked)
    above = [r["frequency_hz"] for r in rows if r["frequency_hz"] > last]
    return (last, above[0]) if above else (last, math.inf)


def sweep(
    params: dict | None = None,
    amplitudes_pp=DEFAULT_AMPLITUDES_PP,
    frequencies_hz=DEFAULT_FREQUENCIES,
    vehicle_frequency_hz: float = DEFAULT_VEHICLE_FREQUENCY_HZ,
    workers: int | None = None,
    settings: SweepSettings = SweepSettings(),
    breakaway_resolution_hz: float = 0.01,
    fmu_file=None,
    progress: bool = True,
    checkpoint=None,
    mapping=None,
    scheduler: str | None = None,
    client=None,
    controller=None,
) -> SweepResult:
    """Run the laboratory sweep; returns rows and per-amplitude summary.

    ``params``: full FMU parameter set (default ISRI seat, rigid driver).
    The break-away frequency (where the suspension stops being locked by
    friction) is refined by bisection between grid points to
    ``breakaway_resolution_hz``; the vehicle frequency is run exactly.
    ``checkpoint``: a seatfmu.results.Checkpoint that records each finished
    run and supplies those an interrupted sweep already finished.
    ``mapping``: any seat FMU (seatfmu.fmu.mapping.FMUMapping; its file
    unless ``fmu_file`` is given); ``params`` then are that FMU's own.
    ``workers`` worker processes (1: this process, for our FMU), or a Dask
    ``scheduler`` address or open ``client`` (seatfmu.lab.executor).
    ``controller``: a seatfmu.fmu.closed_loop.Controller in the loop with our
    seat in every run (one unpacked copy of its FMU for every worker).
    """
    from ..fmu import fmu_path
    from ..fmu.closed_loop import unpacked

    if controller is not None and mapping is not None and not mapping.native:
        raise ValueError("a controller runs in the loop with this project's seat FMU only")

    foreign = mapping is not None and not mapping.native
    params = dict(params or ({} if foreign else presets.parameters()))
    fmu_file = str(fmu_file or (mapping.path if mapping is not None else fmu_path()))
    provides = mapping.provides if mapping is not None else frozenset(SWEEP_OUTPUTS) | {"stop_impacts"}
    workers = workers or os.cpu_count() or 1
    freqs = [float(f) for f in frequencies_hz]
    amps = [float(a) for a in amplitudes_pp]
    if not freqs or min(freqs) <= 0 or not amps or min(amps) <= 0:
        raise ValueError("frequencies and amplitudes must be positive")
    tasks = [(params, f, a, settings) for a in amps for f in freqs]
    extra = [(params, vehicle_frequency_hz, a, settings) for a in amps if vehicle_frequency_hz not in freqs]
    # the controller unpacked once for every local worker (a Dask worker loads the file where it runs)
    stack = contextlib.ExitStack()
    local = None if controller is None else \
        stack.enter_context(unpacked(controller)) if scheduler is None and client is None else controller
    with stack, Executor(min(workers, len(tasks + extra)), fmu_file=fmu_file, mapping=mapping, scheduler=scheduler,
                         client=client) as runner:
        rows = _run_all(runner, tasks + extra, checkpoint, progress, local)
        for r in rows[: len(tasks)]:
            r["on_grid"] = True
        for r in rows[len(tasks):]:
            r["on_grid"] = False

        # Refine each break-away bracket by bisection, all amplitudes in parallel.
        brackets = {a: _breakaway([r for r in rows if r["amplitude_pp_m"] == a and r["on_grid"]]) for a in amps}
        live = {a: b for a, b in brackets.items() if b is not None and math.isfinite(b[1])}
        while live and any(hi - lo > breakaway_resolution_hz for lo, hi in live.values()):
            mids = {a: 0.5 * (lo + hi) for a, (lo, hi) in live.items() if hi - lo > breakaway_resolution_hz}
            probe = _run_all(runner, [(params, f, a, settings) for a, f in mids.items()], checkpoint, False, local)
            for (a, f), r in zip(mids.items(), probe):
                lo, hi = live[a]
                live[a] = (f, hi) if r["locked"] else (lo, f)
        brackets.update(live)

    summary = {}
    for a in amps:
        grid = [r for r in rows if r["amplitude_pp_m"] == a and r["on_grid"]]
        seat_peak = max(grid, key=lambda r: r["transmissibility_seat"])
        susp_peak = max(grid, key=lambda r: r["transmissibility_suspension"])
        at_vehicle = next(r for r in rows if r["amplitude_pp_m"] == a and r["frequency_hz"] == vehicle_frequency_hz)
        b = brackets[a]
        summary[f"{a:g}"] = {
            "amplitude_pp_m": a,
            "peak_seat": seat_peak["transmissibility_seat"],
            "peak_seat_frequency_hz": seat_peak["frequency_hz"],
            "peak_suspension": susp_peak["transmissibility_suspension"],
            "peak_suspension_frequency_hz": susp_peak["frequency_hz"],
            "vehicle_frequency_hz": vehicle_frequency_hz,
            "seat_at_vehicle_frequency": at_vehicle["transmissibility_seat"],
            "suspension_at_vehicle_frequency": at_vehicle["transmissibility_suspension"],
            # boundary between lock-up and sliding: midpoint of the final bracket
            "breakaway_frequency_hz": None if b is None or not math.isfinite(b[1]) else 0.5 * (b[0] + b[1]),
            "breakaway_status": ("locked at every frequency" if b is not None and not math.isfinite(b[1])
                                 else "found" if b is not None
                                 else "no friction" if params.get("FCD") == 0
                                 else "not in the grid: sliding already at its lowest frequency"),
            "locked_at_all_frequencies": b is not None and not math.isfinite(b[1]),
            "max_abs_travel_m": max(r["max_abs_travel_m"] for r in grid),
            "all_settled": all(r["settled"] for r in grid),
            "unsettled_frequencies_hz": [r["frequency_hz"] for r in grid if not r["settled"]],
        }
    source = suspension_source(provides)
    notes = suspension_notes(rows, source)
    for keys, output, what in (
            (UNAVAILABLE["a_suspension"], "a_suspension" if source is None else None,
             "neither travel nor suspension acceleration output"),
            (UNAVAILABLE["travel"], "travel", "no travel output"),
            (UNAVAILABLE["travel_velocity"], "travel_velocity", "no travel velocity output (lock-up unknown)")):
        if output is not None and output not in provides:
            notes.append(f"the FMU has {what}: {', '.join(keys)} not reported")
            for s in summary.values():
                for k in keys:
                    s.pop(k, None)
    return SweepResult(rows=sorted(rows, key=lambda r: (r["amplitude_pp_m"], r["frequency_hz"])),
                       summary=summary, params=params, settings=settings, notes=notes,
                       fmu=mapping.path if foreign else None,
                       controller=None if controller is None else controller.describe())


# the summary keys each lab output is needed for
UNAVAILABLE = {
    "a_suspension": ("peak_suspension", "peak_suspension_frequency_hz", "suspension_at_vehicle_frequency"),
    "travel": ("max_abs_travel_m",),
    "travel_velocity": ("breakaway_frequency_hz", "breakaway_status", "locked_at_all_frequencies"),
}


# -- output --------------------------------------------------------------------

CSV_COLUMNS = [
    "amplitude_pp_m", "frequency_hz", "transmissibility_suspension", "transmissibility_seat",
    "phase_suspension_deg", "phase_seat_deg", "max_abs_travel_m", "stop_contact", "stop_impacts_per_cycle",
    "locked", "settled", "cycles", "simulated_s", "on_grid",
]
SUMMARY_COLUMNS = [
    ("amplitude_pp_m", "p-p (m)", ".4f"),
    ("peak_seat", "seat peak", ".3f"),
    ("peak_seat_frequency_hz", "at (Hz)", ".2f"),
    ("peak_suspension", "susp. peak", ".3f"),
    ("peak_suspension_frequency_hz", "at (Hz)", ".2f"),
    ("seat_at_vehicle_frequency", "seat @ veh. f", ".3f"),
    ("suspension_at_vehicle_frequency", "susp. @ veh. f", ".3f"),
    ("breakaway_frequency_hz", "break-away (Hz)", ".2f"),
    ("max_abs_travel_m", "max |travel| (m)", ".4f"),
]


SWEEP_FILES = ("transmissibility.csv", "summary.json", "transmissibility.png", "parameters.ssv")


def write_sweep(result: SweepResult, out_dir, title: str = "") -> dict:
    """transmissibility.csv, summary.json, transmissibility.png and parameters.ssv
    in out_dir, written whole or not at all, with manifest.json last (seatfmu.results)."""
    from .. import report, results

    def files(out):
        return {
            "table": report.write_csv(out / "transmissibility.csv", result.rows, CSV_COLUMNS),
            "summary": report.write_json(out / "summary.json", {
                "amplitudes": result.summary,
                "parameters": result.params,
                "settings": result.settings.__dict__,
                **({"notes": result.notes} if result.notes else {}),
                **({"controller": result.controller} if result.controller else {}),
            }),
            "plot": report.plot_transmissibility(result, out / "transmissibility.png", title=title),
            "parameters": report.write_parameters(out, result.params, "sweep", fmu=result.fmu),
        }

    return results.write(out_dir, "sweep", files, known=SWEEP_FILES)


def summary_table(result: SweepResult) -> str:
    from .. import report

    return report.format_table(list(result.summary.values()), SUMMARY_COLUMNS)
