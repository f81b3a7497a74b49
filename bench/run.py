"""Benchmarks: each row a ratio measured side by side in this run, on this
machine. Prints a table and writes bench/results.json.

    python bench/run.py [--quick | --smoke] [--out bench/results.json]

--quick shortens the records (the 1 h and 4 h memory runs stay as they are) and
finishes in about a minute and a half on 2 cores. --smoke runs every
measurement on tiny cases (the memory runs on 1 and 4 minutes), to check that the
script works; its numbers mean nothing.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # build_fmu, for the FMI headers

import seatfmu  # noqa: E402
from seatfmu import linearized, presets, reference  # noqa: E402
from seatfmu.fmu import native, parameters  # noqa: E402
from seatfmu.lab.random_test import floor_input  # noqa: E402
from seatfmu.lab.sweep import DEFAULT_AMPLITUDES_PP, DEFAULT_FREQUENCIES, sweep  # noqa: E402

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent


def timed(fn, *args, **kw):
    t0 = time.perf_counter()
    out = fn(*args, **kw)
    return time.perf_counter() - t0, out


def class2_input(duration, seed=0):
    t, a, slope, _ = floor_input("class2", duration, 1000.0, seed)
    return t, a[:-1], slope


def c_loop(fmu_file, a, slope, dt, workdir):
    """Run the FMU from bench/c_loop.c (a C importer); (seconds, a_seat at t[1:])."""
    import tempfile
    import zipfile

    from fmpy import read_model_description

    from build_fmu import fmi2_header_dir

    workdir = Path(tempfile.mkdtemp(dir=workdir))
    with zipfile.ZipFile(fmu_file) as zf:
        zf.extractall(workdir / "fmu")
    md = read_model_description(str(workdir / "fmu"))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    exe = workdir / "c_loop"
    subprocess.run(["cc", "-O2", f"-I{fmi2_header_dir()}", str(HERE / "c_loop.c"), "-o", str(exe), "-ldl"],
                   check=True)
    np.concatenate([[len(a), dt], a, slope]).astype("<f8").tofile(workdir / "in.bin")
    proc = subprocess.run([str(exe), str(workdir / "fmu" / "binaries" / "linux64" / "SeatSuspension.so"), md.guid,
                           str(vr["a_floor"]), str(vr["a_seat"]), str(workdir / "in.bin"), str(workdir / "out.bin")],
                          check=True, capture_output=True, text=True)
    return float(proc.stdout), np.fromfile(workdir / "out.bin", dtype="<f8")


def bench_fmu_vs_reference(duration):
    """Same Class II record, same nominal tolerances (rtol 1e-6, atol 1e-9);
    the accuracy of each is its deviation from the reference at rtol 1e-10.
    The FMU runs twice: from a C importer, and through the Python harness."""
    import tempfile

    p = parameters.defaults()  # the C importer sets no parameter: the FMU runs on its start values
    t, a, slope = class2_input(duration)
    with seatfmu.SeatFMU() as fmu:
        fmu.simulate(t[:1001], a[:1000], slope[:1000], params=p)  # warm up
        t_py, out = timed(fmu.simulate, t, a, slope, params=p, outputs=("a_seat", "travel"))
    with tempfile.TemporaryDirectory() as tmp:
        t_c, seat_c = c_loop(seatfmu.fmu_path(), a, slope, t[1] - t[0], tmp)
    t_ref, ref = timed(reference.simulate, p, t, a, slope, rtol=1e-6, atol=1e-9)
    tight = reference.simulate(p, t, a, slope, rtol=1e-10, atol=1e-12)
    scale = np.abs(tight["a_seat"]).max()
    return {
        "fmu_c_s": t_c, "fmu_python_s": t_py, "reference_s": t_ref,
        "speedup_c": t_ref / t_c, "speedup_python": t_ref / t_py,
        "fmu_error": float(np.abs(out["a_seat"] - tight["a_seat"]).max() / scale),
        "fmu_c_error": float(np.abs(seat_c - tight["a_seat"][1:]).max() / scale),
        "reference_error": float(np.abs(ref["a_seat"] - tight["a_seat"]).max() / scale),
        "duration_s": duration,
    }


def bare_loop(fmu_file, t, a, slope):
    """The floor of what Python can do: preallocated ctypes arrays and the
    four FMI calls per step, nothing else."""
    from fmpy.fmi2 import fmi2Integer, fmi2Real, fmi2ValueReference

    with seatfmu.SeatFMU(fmu_file) as fmu:
        fmu.start(presets.parameters("isri"), float(a[0]), 0.0)
        dll, c = fmu.dll, fmu.component
        vr_in = (fmi2ValueReference * 1)(fmu.variables["a_floor"].valueReference)
        vr_out = (fmi2ValueReference * 3)(*[fmu.variables[n].valueReference for n in ("a_seat", "a_suspension",
                                                                                      "travel")])
        val, der, order, out = (fmi2Real * 1)(), (fmi2Real * 1)(), (fmi2Integer * 1)(1), (fmi2Real * 3)()
        set_real, set_der, do_step, get_real = (dll.fmi2SetReal, dll.fmi2SetRealInputDerivatives, dll.fmi2DoStep,
                                                dll.fmi2GetReal)
        tl, al, sl = t.tolist(), a.tolist(), slope.tolist()
        h = tl[1] - tl[0]
        t0 = time.perf_counter()
        for k in range(len(al)):
            val[0] = al[k]
            set_real(c, vr_in, 1, val)
            der[0] = sl[k]
            set_der(c, vr_in, 1, order, der)
            do_step(c, tl[k], h, 1)
            get_real(c, vr_out, 3, out)
        return time.perf_counter() - t0


def bench_harness(quick, smoke=False):
    """The default three-amplitude ISRI sweep, and per-step cost against the bare loop."""
    fmu_file = seatfmu.fmu_path()
    freqs = DEFAULT_FREQUENCIES[::20] if smoke else DEFAULT_FREQUENCIES[::2] if quick else DEFAULT_FREQUENCIES
    t_sweep1, result = timed(sweep, presets.parameters("isri"), DEFAULT_AMPLITUDES_PP, freqs, workers=1,
                             progress=False)
    t_sweep2, _ = timed(sweep, presets.parameters("isri"), DEFAULT_AMPLITUDES_PP, freqs, workers=2, progress=False)
    steps = sum(r["cycles"] for r in result.rows) * result.settings.samples_per_cycle
    t, a, slope = class2_input(2.0 if smoke else 20.0 if quick else 60.0)
    bare = bare_loop(fmu_file, t, a, slope)
    with seatfmu.SeatFMU(fmu_file) as fmu:  # the native loop where it builds
        fmu.start(parameters.defaults(), float(a[0]), 0.0, ("a_seat",))
        harness, _ = timed(fmu.advance, t, a, slope)
    with seatfmu.SeatFMU(fmu_file, native=False) as fmu:
        fmu.start(parameters.defaults(), float(a[0]), 0.0, ("a_seat",))
        python_loop, _ = timed(fmu.advance, t, a, slope)
    with tempfile.TemporaryDirectory() as tmp:  # the FMU's own C importer, same record, same output
        c_importer, _ = c_loop(fmu_file, a, slope, t[1] - t[0], tmp)
    n = len(a)
    return {
        "harness_vs_native": harness / c_importer, "native_loop_vs_python_loop": python_loop / harness,
        "native_us_per_step": 1e6 * c_importer / n, "python_loop_us_per_step": 1e6 * python_loop / n,
        "native_loop_available": native.library() is not None,
        "sweep_s_1_worker": t_sweep1, "sweep_s_2_workers": t_sweep2, "sweep_steps": steps,
        "sweep_frequencies": len(freqs), "sweep_scaling_2_workers": t_sweep1 / t_sweep2,
        "harness_us_per_step": 1e6 * harness / n, "bare_us_per_step": 1e6 * bare / n,
        "harness_vs_bare_ctypes": harness / bare,
        "sweep_us_per_step": 1e6 * t_sweep1 / steps, "result": result,
    }


# The random command in a child process, as ``python -m seatfmu.cli`` runs
# it, with its parts timed (wall and the CPU time of the thread doing them):
# start-up (interpreter, imports, argument and parameter checks, up to the
# run), synthesis (the record's components and its period), FMU (stepping),
# assessment (Wk filters, PSDs, metrics, worst window), files and plots.
_PARTS_CHILD = r"""
import json, sys, time
t0 = time.perf_counter()
import seatfmu.cli as cli
from seatfmu.fmu import slave
from seatfmu.lab import random_test as rt
parts = {}
def timed(owner, name, part):
    fn = getattr(owner, name)
    def wrapper(*args, **kw):
        w, c = time.perf_counter(), time.thread_time()
        try:
            return fn(*args, **kw)
        finally:
            p = parts.setdefault(part, [0.0, 0.0])
            p[0] += time.perf_counter() - w
            p[1] += time.thread_time() - c
    setattr(owner, name, wrapper)
for owner, name, part in ((rt._SinesRecord, "__init__", "synthesis"), (rt._SinesRecord, "_period", "synthesis"),
                          (slave.SeatFMU, "advance", "fmu"), (rt.Assessor, "__init__", "assessment"),
                          (rt.Assessor, "add", "assessment"), (rt.Assessor, "result", "assessment"),
                          (rt.WorstWindow, "add", "assessment"), (rt, "write_random", "files_plots")):
    timed(owner, name, part)
run = rt.random_test
def random_test(*args, **kw):
    parts["run_start"] = time.perf_counter() - t0
    return run(*args, **kw)
rt.random_test = random_test
rc = cli.main(sys.argv[1:])
parts["child_s"] = time.perf_counter() - t0
print("PARTS", json.dumps(parts))
sys.exit(rc)
"""


RANDOM_PARTS = {"start_up": "start-up", "synthesis": "synthesis", "fmu": "FMU", "assessment": "assessment",
                "files_plots": "files+plots"}


def bench_random_command(duration, repeats=3):
    """The whole ``seatfmu random --spectrum class2 --duration D`` command
    (start-up, synthesis, FMU, assessment, files and plots): wall and CPU
    (user + sys) time of the best of ``repeats`` runs, and its parts."""
    import resource

    runs = []
    for _ in range(repeats):
        with tempfile.TemporaryDirectory() as tmp:
            cmd = [sys.executable, "-c", _PARTS_CHILD, "random", "--spectrum", "class2", "--duration", str(duration),
                   "--out", tmp]
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            wall, proc = timed(subprocess.run, cmd, check=True, capture_output=True, text=True)
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
        parts = json.loads([line for line in proc.stdout.splitlines() if line.startswith("PARTS ")][-1][6:])
        boot = wall - parts["child_s"]  # the interpreter's own start, before the first line
        runs.append({
            "wall_s": wall, "cpu_s": (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime),
            "parts_wall_s": {"start_up": boot + parts["run_start"],
                             **{k: parts[k][0] for k in ("synthesis", "fmu", "assessment", "files_plots")}},
            "parts_cpu_s": {k: parts[k][1] for k in ("synthesis", "fmu", "assessment", "files_plots")},
        })
    best = min(runs, key=lambda r: r["wall_s"])
    return {"duration_s": duration, **best, "walls_s": [r["wall_s"] for r in runs],
            "cpus_s": [r["cpu_s"] for r in runs]}


def bench_parallel_scaling(quick, smoke=False):
    """Parallel efficiency on a job long enough that process start-up does
    not dominate: a sweep of the three default amplitudes on a fine grid."""
    step = 0.5 if smoke else 0.05 if quick else 0.01
    freqs = list(np.round(np.arange(0.5, 8.0 + 1e-9, step), 10))
    p = presets.parameters("isri")
    serial, _ = timed(sweep, p, DEFAULT_AMPLITUDES_PP, freqs, workers=1, progress=False)
    parallel, _ = timed(sweep, p, DEFAULT_AMPLITUDES_PP, freqs, workers=2, progress=False)
    return {"runs": len(freqs) * len(DEFAULT_AMPLITUDES_PP), "serial_s": serial, "two_workers_s": parallel,
            "speedup": serial / parallel, "efficiency": serial / parallel / 2}


def bench_verify(smoke=False):
    """Verification plans: the EEC 78/764 plans (2 loads each, classes I and
    II) and an ISO 7096-style EM3 plan (its placeholder limits filled in),
    serial and on 2 workers."""
    from seatfmu.workflows.verify import run_plan

    plans = {name: ROOT / "plans" / f"{name}.toml" for name in ("eec-78-764-class1", "eec-78-764-class2")}
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        em = Path(tmp) / "iso-7096-em.toml"
        em.write_text((ROOT / "plans" / "iso-7096-em.toml").read_text().replace('"<= ?"', '"<= 1e9"'))
        plans["iso-7096-em3"] = em
        if smoke:
            plans = {"eec-78-764-class2": plans["eec-78-764-class2"]}
        for name, plan in plans.items():
            serial, _ = timed(run_plan, plan, workers=1)
            parallel, _ = timed(run_plan, plan, workers=2)
            out[name] = {"serial_s": serial, "two_workers_s": parallel}
    return out


def bench_linearized(sweep_result, sweep_s):
    freqs = sorted({r["frequency_hz"] for r in sweep_result.rows if r["on_grid"]})
    p = sweep_result.params
    t0 = time.perf_counter()
    reps = 20
    f_all = np.tile(freqs, len(DEFAULT_AMPLITUDES_PP))
    a_all = np.repeat(DEFAULT_AMPLITUDES_PP, len(freqs))
    for _ in range(reps):  # every amplitude and frequency in one vectorised solve
        both = linearized.harmonic_response(p, f_all, a_all)
    t_lin = (time.perf_counter() - t0) / reps
    lin = {a: linearized.harmonic_response(p, np.array(freqs), a) for a in DEFAULT_AMPLITUDES_PP}
    assert np.array_equal(np.concatenate([lin[a].T_seat for a in DEFAULT_AMPLITUDES_PP]), both.T_seat)
    worst = 0.0
    for a in DEFAULT_AMPLITUDES_PP:
        f, seat = sweep_result.table(a, "transmissibility_seat")
        _, locked = sweep_result.table(a, "locked")
        sliding = f > (f[locked.astype(bool)].max() + 0.3 if locked.any() else 0)
        diff = np.abs(lin[a].T_seat_abs / seat - 1)[sliding]
        worst = max(worst, float(diff.max()))
    return {"linearized_s": t_lin, "time_domain_s": sweep_s, "speedup": sweep_s / t_lin,
            "max_seat_difference_sliding_pct": 100 * worst}


def bench_study(quick, smoke=False):
    from dask.distributed import Client, LocalCluster

    from seatfmu.workflows.study import DEFAULT_VARY, StudySettings, one_at_a_time, parse_values, run_serial, run_study

    base = presets.parameters("isri")
    names = DEFAULT_VARY[:1] if smoke else DEFAULT_VARY[:3]
    cases = one_at_a_time(base, {n: parse_values("x0.75,x1.25", base[n]) for n in names})
    settings = StudySettings(method="fmu", frequencies_hz=(1.0, 1.4, 2.0, 2.6),
                             random_duration_s=5 if smoke else 20 if quick else 60)
    t_serial, _ = timed(run_serial, cases, settings)
    with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=":0") as cluster, Client(cluster) as c:
        run_study(cases[:2], settings, client=c, progress=False)  # start-up and FMU loading not counted
        t_dask, _ = timed(run_study, cases, settings, client=c, progress=False)
    return {"cases": len(cases), "serial_s": t_serial, "dask_2_workers_s": t_dask, "scaling": t_serial / t_dask}


def bench_fit(quick, smoke=False):
    """seatfmu fit on FMU-made ISRI sweep points (3 amplitudes, 7 frequencies,
    seat and suspension): FMU evaluations (the model at every point for one
    parameter vector) per second, in this process and on 2 Dask workers (a
    Jacobian's batch), the linearised evaluation's speed-up over the FMU's,
    and one whole fit."""
    from seatfmu.lab.measurements import SweepPoints
    from seatfmu.workflows import fit as F
    from seatfmu.workflows.cluster import cluster

    base = presets.parameters("isri")
    truth = dict(base, K1A=base["K1A"] * 1.15, C1A=base["C1A"] * 0.85, FCD=base["FCD"] * 1.2)
    rows = [(f, a, q) for q in ("seat", "suspension") for a in DEFAULT_AMPLITUDES_PP
            for f in ((1.4, 2.6) if smoke else (1.0, 1.4, 1.8, 2.2, 2.6, 3.5, 5.0))]
    n = len(rows)
    pts = SweepPoints("bench", np.array([r[0] for r in rows]), np.array([r[1] for r in rows]),
                      tuple(r[2] for r in rows), np.ones(n), np.full(n, np.nan), ("at",) * n)
    pts = SweepPoints("bench", pts.frequency_hz, pts.amplitude_pp_m, pts.quantity,
                      F.model_points(truth, pts) * np.exp(0.025 * np.random.default_rng(0).standard_normal(n)),
                      pts.phase_deg, pts.point)
    free = {"K1A": None, "C1A": None, "FCD": None}
    batch = 2 if smoke else 8  # distinct parameter vectors, one batch
    xs = [np.full(3, 0.01 * (i + 1)) for i in range(batch)]
    settings = F.FitSettings(starts=1 if smoke else 4, curve_points=0)
    out = {"points": n, "batch": batch}
    for label, workers in (("1_worker", 1), ("2_workers", 2)):
        with cluster(fmu=True, workers=workers, inline=(workers == 1)) as pool:
            problem = F._Problem(pts, base, F.check_free(base, free), settings, pool, None)
            problem.values([np.zeros(3)], "fmu")  # worker start-up and FMU loading not counted
            t, _ = timed(problem.values, xs, "fmu")
        out[f"fmu_evaluations_per_s_{label}"] = batch / t
    sets = [problem.params(x) for x in xs]
    t_lin, _ = timed(F._linear_values_sets, sets, pts)  # the batch in one vectorised solve, as the fit asks
    out["linearized_evaluations_per_s"] = batch / t_lin
    out["linearized_speedup"] = out["linearized_evaluations_per_s"] / out["fmu_evaluations_per_s_1_worker"]
    t_fit, result = timed(F.fit, pts, base, free, settings, workers=1)
    out.update({"fit_s_1_worker": t_fit, "fit_fmu_evaluations": result.evaluations["fmu"],
                "fit_linearized_evaluations": result.evaluations["linearized"],
                "fit_errors_pct": {k: 100 * (result.params[k] / truth[k] - 1) for k in free}})
    return out


def bench_real_time(duration):
    """Simulated seconds per wall second through the harness (1 ms steps)
    and with 10 ms steps (the FMU's own cost dominates), per driver model,
    and the cost of a 100x tighter tolerance."""
    t, a, slope = class2_input(duration)
    start = parameters.defaults()
    rows = {}
    with seatfmu.SeatFMU() as fmu:
        for driver in presets.drivers():
            p = presets.parameters("isri", driver)
            t1, _ = timed(fmu.simulate, t, a, slope, params=p)
            t10, _ = timed(fmu.simulate, t[::10], a[::10], slope[::10], params=p)
            tight = dict(p, rtol=start["rtol"] / 100, atol=start["atol"] / 100)
            t10_tight, _ = timed(fmu.simulate, t[::10], a[::10], slope[::10], params=tight)
            rows[driver] = {"rtf_1ms": duration / t1, "rtf_10ms": duration / t10,
                            "rtf_10ms_tol_100x": duration / t10_tight, "tight_cost": t10_tight / t10}
    return rows


def bench_closed_loop(duration, repeats=3):
    """The seat with SeatController.fmu in the loop (two FMUs, 1 ms steps,
    seatfmu.fmu.closed_loop) against the passive seat alone, both through the
    harness on the same class II record (best of ``repeats``, side by side);
    also against the same damper model without the controller, which
    separates the loop's own cost from the damper model's."""
    from seatfmu.fmu.closed_loop import ClosedLoopFMU, controller

    t, a, slope = class2_input(duration)
    cases = {"actuator": ("active", "force_skyhook"), "mr": ("mr", "skyhook")}
    best = {}

    def run(fmu, params, key):
        seconds, _ = timed(fmu.simulate, t, a, slope, params=params)
        best[key] = min(best.get(key, seconds), seconds)

    passive = presets.parameters("isri")
    with seatfmu.SeatFMU() as alone:
        for name, (model, law) in cases.items():
            damped = presets.parameters("isri", "rigid", {"damper_model": model})
            with ClosedLoopFMU(controller_spec=controller(None, {"law": law})) as loop:
                for _ in range(repeats):  # interleaved: the busy machine's load falls on all alike
                    run(alone, passive, "passive")
                    run(alone, damped, f"{name}_alone")
                    run(loop, damped, f"{name}_closed_loop")
    n = len(a)
    out = {"duration_s": duration, "us_per_step": {k: 1e6 * v / n for k, v in best.items()},
           "native_loop_available": native.closed_loop_library() is not None}
    for name in cases:
        out[f"{name}_vs_passive"] = best[f"{name}_closed_loop"] / best["passive"]
        out[f"{name}_vs_open_loop"] = best[f"{name}_closed_loop"] / best[f"{name}_alone"]
    return out


def bench_runaway():
    """How long a doStep that hits the internal-step cap (default 100000)
    takes: a 1e6 m/s2 input step at rtol 1e-13 over a 1000 s step."""
    from fmpy.fmi2 import fmi2Real, fmi2ValueReference

    with seatfmu.SeatFMU() as fmu:
        fmu.start({"rtol": 1e-13, "atol": 1e-16}, 0.0)
        fmu.dll.fmi2SetReal(fmu.component, (fmi2ValueReference * 1)(fmu.variables["a_floor"].valueReference), 1,
                            (fmi2Real * 1)(1e6))
        wall, status = timed(fmu.dll.fmi2DoStep, fmu.component, 0.0, 1000.0, 1)
        return {"status": status, "seconds": wall, "message": fmu.messages[-1] if fmu.messages else ""}


# Runs the command, then prints its own peak resident set (VmHWM belongs to
# the process's memory map, which exec makes anew; ru_maxrss would carry the
# forking parent's size over exec on Linux).
_PEAK_CHILD = ("import sys\nfrom seatfmu.cli import main\nrc = main(sys.argv[1:])\n"
               "hwm = [l for l in open('/proc/self/status') if l.startswith('VmHWM:')][0].split()[1]\n"
               "print('VmHWM', hwm)\nsys.exit(rc)\n")


def _peak_rss(argv, tmp):
    """(peak resident MB, wall s) of one seatfmu command (``argv``, run in ``tmp``) in its own child process."""
    cmd = [sys.executable, "-c", _PEAK_CHILD, *argv]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=tmp)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd[3:])} failed: {proc.stderr[-500:]}")
    kb = [line.split()[1] for line in proc.stdout.splitlines() if line.startswith("VmHWM ")][-1]
    return int(kb) / 1024, wall


def _random_peak_rss(duration, method, out):
    """(peak resident MB, wall s) of one `seatfmu random` run in its own child process."""
    import tempfile

    with tempfile.TemporaryDirectory(dir=HERE) as tmp:
        return _peak_rss(["random", "--spectrum", "class2", "--duration", str(duration), "--method", method,
                          "--out", str(Path(tmp) / out)], tmp)


def bench_verify_memory(duration=2400.0):
    """Peak resident memory of `seatfmu verify` on a plan of one random test
    (class II, 1 kHz, ``duration``, on one worker: in its own process)
    against `seatfmu random` on the same record: the plan's test streams
    the record as the command does, its input check holding no more."""
    import tempfile

    plan = (f'title = "memory"\n[[test]]\nname = "ride"\nkind = "random"\nspectrum = "class2"\n'
            f"duration_s = {duration:g}\nfs_hz = 1000\n")
    with tempfile.TemporaryDirectory(dir=HERE) as tmp:
        (Path(tmp) / "plan.toml").write_text(plan)
        random_mb, random_s = _peak_rss(["random", "--spectrum", "class2", "--duration", f"{duration:g}",
                                         "--out", "random"], tmp)
        verify_mb, verify_s = _peak_rss(["verify", "plan.toml", "--workers", "1", "--out", "verify"], tmp)
    return {"duration_s": duration, "random_peak_rss_mb": random_mb, "verify_peak_rss_mb": verify_mb,
            "ratio": verify_mb / random_mb, "random_wall_s": random_s, "verify_wall_s": verify_s}


def bench_memory(duration=3600.0):
    """Peak resident memory of `seatfmu random` at 1 kHz, each run in its own
    child process: a one-hour and a four-hour record (``duration`` and 4x)
    by both synthesis methods, and the growth per simulated hour between them."""
    runs = {}
    for method in ("sines", "gaussian"):
        for d in (duration, 4 * duration):
            peak, wall = _random_peak_rss(d, method, f"{method}_{d:g}")
            runs[f"{method}_{d:g}s"] = {"peak_rss_mb": peak, "wall_s": wall, "duration_s": d}
    growth = {m: (runs[f"{m}_{4 * duration:g}s"]["peak_rss_mb"] - runs[f"{m}_{duration:g}s"]["peak_rss_mb"])
              / (3 * duration / 3600.0) for m in ("sines", "gaussian")}
    first = runs[f"sines_{duration:g}s"]
    return {"peak_rss_mb": first["peak_rss_mb"], "wall_s": first["wall_s"], "duration_s": duration,
            "runs": runs, "growth_mb_per_hour": growth}


def bench_optimize(quick, smoke=False):
    """seatfmu optimize's FMU trials per second, serial and on a 2-worker Dask
    cluster (its start-up not counted), and the linearised screen against the
    FMU on the same designs: time per design and the error of its SEAT value."""
    from dask.distributed import Client, LocalCluster

    from seatfmu.workflows import optimize as opt

    base = presets.parameters("isri")
    free = tuple(opt.Free(n, 0.5 * base[n], 1.5 * base[n]) for n in ("K1A", "C1A", "C1B", "FCD"))
    problem = opt.Problem(base=base, free=free, duration_s=5.0 if smoke else 20.0 if quick else 60.0,
                          constraints=(opt.parse_constraint("stop_impacts <= 0"),
                                       opt.parse_constraint(f"max_abs_travel_m <= {base['beta']}")))
    n = opt.BATCH if smoke else 2 * opt.BATCH if quick else 4 * opt.BATCH
    kw = dict(trials=n, screen_trials=0, robust_seeds=0, light_heavy=False, curves=False)
    opt.optimize(problem, workers=1, **{**kw, "trials": 2})  # imports and FMU loading not counted, as on 2 workers
    t_serial, serial = timed(opt.optimize, problem, workers=1, **kw)
    with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=":0") as cluster, Client(cluster) as c:
        opt.optimize(problem, client=c, **{**kw, "trials": 2})  # FMU loading on the workers not counted
        t_two, two = timed(opt.optimize, problem, client=c, **kw)
    same = opt.best_trial(serial.trials, problem).x == opt.best_trial(two.trials, problem).x
    designs = [problem.design(t.x) for t in serial.trials]
    from seatfmu.fmu import fmu_path

    fmu_file = str(fmu_path())
    t_fmu, fmu_rows = timed(lambda: [opt.evaluate(p, problem, "fmu", fmu_file) for p in designs])
    t_lin, lin_rows = timed(lambda: [opt.evaluate(p, problem, "linearized") for p in designs])
    err = [abs(lr["combined"]["seat_value"] / fr["combined"]["seat_value"] - 1) for fr, lr in zip(fmu_rows, lin_rows)
           if "error" not in fr and "error" not in lr]
    return {"trials": n, "duration_s": problem.duration_s, "serial_s": t_serial, "two_workers_s": t_two,
            "trials_per_s_serial": n / t_serial, "trials_per_s_2_workers": n / t_two,
            "same_best_1_and_2_workers": same, "fmu_s_per_design": t_fmu / len(designs),
            "linearized_s_per_design": t_lin / len(designs), "screen_speedup": t_fmu / t_lin,
            "screen_seat_value_error_pct_median": 100 * float(np.median(err)),
            "screen_seat_value_error_pct_max": 100 * float(np.max(err))}


def _spin(n: int) -> int:
    s = 0
    for i in range(n):
        s += i
    return s


def _bound(jobs: int, workers: int = 2) -> float:
    """The efficiency equal jobs allow on ``workers``: jobs / (workers x rounds)."""
    return jobs / (workers * -(-jobs // workers))


def bench_efficiency(smoke=False, repeats=2):
    """Parallel efficiency on 2 workers (serial time / (2 x time on 2)) of one
    named job per kind, each 10-20 s serial on this machine, every run on
    the one executor (seatfmu.lab.executor), the 2 workers' start-up and FMU
    loading counted (what a user waits for); ``bound``: what the work's
    division allows (equal jobs: jobs / (2 x rounds)). A local Dask
    cluster's start-up is measured on its own. Each figure: the best of
    ``repeats`` serial and of ``repeats`` parallel runs, interleaved."""
    import math

    from dask.distributed import Client, LocalCluster

    from seatfmu.workflows import fit as F
    from seatfmu.workflows import optimize as opt
    from seatfmu.workflows.study import StudySettings, one_at_a_time, parse_values, run_study
    from seatfmu.workflows.verify import run_plan

    from concurrent.futures import ProcessPoolExecutor

    base = presets.parameters("isri")
    out = {}
    # the control: two equal pure-CPU loops, what this machine gives 2 processes right now (1.0 on 2 idle cores)
    n = 2_000_000 if smoke else 20_000_000
    serial = two = math.inf
    with ProcessPoolExecutor(2) as pool:
        for _ in range(repeats):
            serial = min(serial, timed(lambda: [_spin(n), _spin(n)])[0])
            two = min(two, timed(lambda: list(pool.map(_spin, [n, n])))[0])
    out["control"] = {"job": "two equal pure-Python CPU loops in 2 processes", "serial_s": serial,
                      "two_workers_s": two, "efficiency": serial / (2 * two), "bound": 1.0}

    def measure(name, job, bound, what):
        # serial and parallel interleaved, the best of each: a burst of other load on a shared machine
        # spoils one run, not the ratio
        serial = two = math.inf
        for _ in range(repeats):
            serial = min(serial, timed(job, 1)[0])
            two = min(two, timed(job, 2)[0])
        out[name] = {"job": what, "serial_s": serial, "two_workers_s": two, "efficiency": serial / (2 * two),
                     "bound": bound, "repeats": repeats}

    # sweep: 3 amplitudes x 376 frequencies (0.5-8 Hz by 0.02), then the break-away bisection (3 runs a round)
    from seatfmu.lab.sweep import frequency_grid

    freqs = DEFAULT_FREQUENCIES[::10] if smoke else frequency_grid(0.5, 8.0, 0.02)
    measure("sweep", lambda w: sweep(base, DEFAULT_AMPLITUDES_PP, freqs, workers=w, progress=False), 1.0,
            f"seatfmu sweep: the default 3 amplitudes x {len(freqs)} frequencies (0.5-8 Hz)")

    # FMU study: 8 cases (4 parameters x0.75, x1.25; the base case left out), each 61 frequencies and a
    # 600 s random record
    names = ("K1A", "C1A") if smoke else ("K1A", "C1A", "FCD", "Kc")
    cases = one_at_a_time(base, {n: parse_values("x0.75,x1.25", base[n]) for n in names})[1:]
    settings = StudySettings(method="fmu", frequencies_hz=(1.0, 2.0) if smoke else frequency_grid(0.5, 8.0, 0.125),
                             random_duration_s=5 if smoke else 600)
    measure("study", lambda w: run_study(cases, settings, workers=w, progress=False), _bound(len(cases)),
            f"seatfmu study --method fmu: {len(cases)} cases")

    # fit: 4 free parameters on the FMU alone (no multistart): each Jacobian a batch of 5 parameter vectors
    from seatfmu.lab.measurements import SweepPoints

    truth = dict(base, K1A=base["K1A"] * 1.15, C1A=base["C1A"] * 0.85, FCD=base["FCD"] * 1.2)
    rows = [(f, a, q) for q in ("seat", "suspension") for a in ((0.025,) if smoke else (0.0125, 0.025))
            for f in ((1.4, 2.0, 2.6) if smoke else (1.0, 1.4, 2.0, 2.6, 3.5))]
    n = len(rows)
    pts = SweepPoints("bench", np.array([r[0] for r in rows]), np.array([r[1] for r in rows]),
                      tuple(r[2] for r in rows), np.ones(n), np.full(n, np.nan), ("at",) * n)
    pts = SweepPoints("bench", pts.frequency_hz, pts.amplitude_pp_m, pts.quantity, F.model_points(truth, pts),
                      pts.phase_deg, pts.point)
    free = {"K1A": None, "C1A": None, "FCD": None, "C1B": None}
    fs = F.FitSettings(starts=0, linearized=False, profile=False, curve_points=0,
                       max_evaluations=2 if smoke else 15)
    # a Jacobian's 5 parameter vectors would cap 2 workers at 5/6 if each were one task; the fit splits
    # every batch's runs (vectors x points) into tasks of nearly equal size, so the runs' costs bound it
    measure("fit", lambda w: F.fit(pts, base, free, fs, workers=w), 1.0,
            f"seatfmu fit --free K1A,C1A,FCD,C1B on the FMU, {n} points")

    # optimize: 6 batches of 8 FMU trials (150 s records), no screen, no robustness check
    ofree = tuple(opt.Free(k, 0.5 * base[k], 1.5 * base[k]) for k in ("K1A", "C1A", "C1B", "FCD"))
    problem = opt.Problem(base=base, free=ofree, duration_s=5.0 if smoke else 150.0,
                          constraints=(opt.parse_constraint("stop_impacts <= 0"),))
    okw = dict(trials=opt.BATCH if smoke else 6 * opt.BATCH, screen_trials=0, robust_seeds=0, light_heavy=False,
               curves=False)
    # the baseline design runs alone before the first batch
    n_opt = okw["trials"]
    measure("optimize", lambda w: opt.optimize(problem, workers=w, **okw),
            (n_opt + 1) / (2 * (n_opt // 2 + 1)),
            f"seatfmu optimize: {okw['trials']} FMU trials in batches of {opt.BATCH}")

    # plan: the EEC class II plan (2 loads of one random test), its record 50 min long: 2 jobs
    minutes = 2 if smoke else 50
    with tempfile.TemporaryDirectory() as tmp:
        plan = Path(tmp) / "eec-78-764-class2-long.toml"
        text = (ROOT / "plans" / "eec-78-764-class2.toml").read_text()
        assert "duration_s = 120\n" in text
        plan.write_text(text.replace("duration_s = 120\n", f"duration_s = {60 * minutes}\n"))
        measure("plan", lambda w: run_plan(plan, workers=w), _bound(2),
                f"seatfmu verify eec-78-764-class2 with a {minutes}-minute record: 2 loads, 2 jobs")

    t0 = time.perf_counter()
    with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=":0") as cluster, Client(cluster) as c:
        started = time.perf_counter() - t0
        warm, _ = timed(run_study, cases[:2], settings, client=c, progress=False)  # imports, FMU loading
        two, _ = timed(run_study, cases, settings, client=c, progress=False)
    out["dask_local_cluster_start_s"] = started
    out["study_on_started_dask_cluster"] = {"warm_up_s": warm, "two_workers_s": two,
                                            "efficiency": out["study"]["serial_s"] / (2 * two)}
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument("--quick", action="store_true")
    mode.add_argument("--smoke", action="store_true")
    parser.add_argument("--out", default=str(HERE / "results.json"))
    parser.add_argument("--skip-memory", action="store_true", help="leave out the 1 h and 4 h memory runs")
    args = parser.parse_args(argv)
    quick, smoke = args.quick, args.smoke

    ref = bench_fmu_vs_reference(1.0 if smoke else 10.0 if quick else 60.0)
    harness = bench_harness(quick, smoke)
    scaling = bench_parallel_scaling(quick, smoke)
    random_cmd = bench_random_command(10.0, repeats=1) if smoke else bench_random_command(3600.0)
    plans = bench_verify(smoke)
    lin = bench_linearized(harness.pop("result"), harness["sweep_s_1_worker"])
    study = bench_study(quick, smoke)
    fit = bench_fit(quick, smoke)
    rtf = bench_real_time(2.0 if smoke else 20.0 if quick else 60.0)
    runaway = bench_runaway()
    closed = bench_closed_loop(2.0 if smoke else 20.0 if quick else 60.0)
    optim = bench_optimize(quick, smoke)
    eff = bench_efficiency(smoke, repeats=1 if smoke or quick else 2)
    memory = None if args.skip_memory else bench_memory(10.0 if smoke else 3600.0)
    verify_memory = None if args.skip_memory else bench_verify_memory(60.0 if smoke else 2400.0)

    results = {
        "fmu_vs_reference_speedup": ref["speedup_c"],
        "fmu_via_python_harness_vs_reference_speedup": ref["speedup_python"],
        "harness_vs_bare_ctypes": harness["harness_vs_bare_ctypes"],
        "harness_vs_native": harness["harness_vs_native"],
        "native_loop_vs_python_loop": harness["native_loop_vs_python_loop"],
        "parallel_efficiency_2_workers": scaling["efficiency"],
        "random_command_1h_s": random_cmd["wall_s"] if random_cmd["duration_s"] == 3600.0 else None,
        "linearized_vs_time_domain_speedup": lin["speedup"],
        "sweep_scaling_2_workers": harness["sweep_scaling_2_workers"],
        "study_scaling_2_workers": study["scaling"],
        "fit_fmu_evaluations_per_s": fit["fmu_evaluations_per_s_1_worker"],
        "fit_linearized_speedup": fit["linearized_speedup"],
        "peak_rss_mb_1h": memory["peak_rss_mb"] if memory and memory["duration_s"] == 3600.0 else None,
        "peak_rss_mb_4h": (memory["runs"]["sines_14400s"]["peak_rss_mb"]
                           if memory and memory["duration_s"] == 3600.0 else None),
        "memory_growth_mb_per_hour": memory["growth_mb_per_hour"] if memory else None,
        "closed_loop_vs_passive": closed["actuator_vs_passive"],
        "verify_vs_random_peak_rss": verify_memory["ratio"] if verify_memory else None,
        "details": {"fmu_vs_reference": ref, "harness": harness, "parallel_scaling": scaling,
                    "random_command": random_cmd, "verify": plans, "linearized": lin, "study": study, "fit": fit,
                    "real_time_factor": rtf, "memory_1h": memory, "runaway": runaway, "closed_loop": closed,
                    "verify_memory": verify_memory},
        "machine": {"cpus": os.cpu_count(), "platform": platform.platform(), "python": platform.python_version(),
                    "processor": platform.processor()},
        "quick": quick, "smoke": smoke,
    }
    results.update({"optimize_trials_per_s_serial": optim["trials_per_s_serial"],
                    "optimize_trials_per_s_2_workers": optim["trials_per_s_2_workers"],
                    "optimize_screen_speedup": optim["screen_speedup"]})
    results["details"]["optimize"] = optim
    results["efficiency_2_workers"] = {k: v["efficiency"] for k, v in eff.items() if isinstance(v, dict)
                                       and "bound" in v}
    results["dask_local_cluster_start_s"] = eff["dask_local_cluster_start_s"]
    results["details"]["efficiency"] = eff
    Path(args.out).write_text(json.dumps(results, indent=2) + "\n")

    rows = [
        ("FMU (C importer) vs scipy reference", f"{ref['speedup_c']:.0f}x", ">= 200x",
         f"{ref['duration_s']:.0f} s Class II record at 1 kHz: FMU {ref['fmu_c_s']:.3f} s, reference "
         f"{ref['reference_s']:.2f} s; error vs rtol 1e-10: FMU {ref['fmu_c_error']:.1e}, reference "
         f"{ref['reference_error']:.1e}"),
        ("FMU (Python harness) vs scipy reference", f"{ref['speedup_python']:.0f}x", "",
         f"FMU through SeatFMU {ref['fmu_python_s']:.2f} s (its stepping loop in C where it builds)"),
        ("harness per step vs bare ctypes loop", f"{harness['harness_vs_bare_ctypes']:.2f}x", "<= 2x",
         f"{harness['harness_us_per_step']:.2f} vs {harness['bare_us_per_step']:.2f} us per step"),
        ("harness stepping vs the FMU's own C loop", f"{harness['harness_vs_native']:.2f}x", "<= 1.5x",
         f"native loop {'on' if harness['native_loop_available'] else 'NOT BUILT'}; C importer "
         f"{harness['native_us_per_step']:.2f} us per step, same record and output"),
        ("native stepping loop vs Python loop", f"{harness['native_loop_vs_python_loop']:.1f}x", "",
         f"Python loop {harness['python_loop_us_per_step']:.2f} us per step (before the native loop)"),
        (f"seatfmu random, class II, {random_cmd['duration_s']:.0f} s record (whole command)",
         f"{random_cmd['wall_s']:.1f} s", "< 6 s" if random_cmd["duration_s"] == 3600.0 else "",
         f"best of {len(random_cmd['walls_s'])}; CPU (user + sys) {random_cmd['cpu_s']:.1f} s; wall of its parts: "
         + ", ".join(f"{label} {random_cmd['parts_wall_s'][k]:.2f} s" for k, label in RANDOM_PARTS.items())),
        ("parallel sweep, 2 workers vs 1", f"{scaling['speedup']:.2f}x", "",
         f"{scaling['runs']} runs: {scaling['serial_s']:.1f} s serial, {scaling['two_workers_s']:.1f} s on 2; "
         f"efficiency {100 * scaling['efficiency']:.0f} %"),
        ("linearised vs time-domain sweep", f"{lin['speedup']:.0f}x", ">= 300x",
         f"{lin['linearized_s'] * 1e3:.1f} ms vs {lin['time_domain_s']:.1f} s; seat within "
         f"{lin['max_seat_difference_sliding_pct']:.2f} % away from lock-up"),
        ("sweep, 2 workers vs 1", f"{harness['sweep_scaling_2_workers']:.2f}x", ">= 1.7x",
         f"{harness['sweep_s_1_worker']:.1f} s vs {harness['sweep_s_2_workers']:.1f} s, "
         f"{harness['sweep_frequencies']} frequencies x 3 amplitudes"),
        ("study, 2-worker Dask cluster vs serial", f"{study['scaling']:.2f}x", "",
         f"{study['cases']} FMU cases: {study['serial_s']:.1f} s vs {study['dask_2_workers_s']:.1f} s"),
        ("fit: linearised vs FMU evaluation", f"{fit['linearized_speedup']:.0f}x", ">= 300x",
         f"FMU {fit['fmu_evaluations_per_s_1_worker']:.1f} evaluations/s in this process, "
         f"{fit['fmu_evaluations_per_s_2_workers']:.1f}/s on 2 workers ({fit['points']} points); a fit of 3 "
         f"parameters {fit['fit_s_1_worker']:.1f} s ({fit['fit_fmu_evaluations']} FMU evaluations)"),
        (f"peak memory, {memory['duration_s'] / 60 if memory else 60:.0f}-minute random test at 1 kHz",
         f"{memory['peak_rss_mb']:.0f} MB" if memory else "skipped", "< 500 MB",
         f"{memory['wall_s']:.0f} s wall" if memory else ""),
    ]
    if memory:
        d = memory["duration_s"]
        for m, label in (("sines", "sum of sines"), ("gaussian", "streamed Gaussian")):
            r1, r4 = memory["runs"][f"{m}_{d:g}s"], memory["runs"][f"{m}_{4 * d:g}s"]
            rows.append((f"memory growth per simulated hour, {label}", f"{memory['growth_mb_per_hour'][m]:.1f} MB",
                         "<= 40 MB" if m == "sines" else "flat",
                         f"peak {r1['peak_rss_mb']:.0f} MB at {d / 3600:g} h, {r4['peak_rss_mb']:.0f} MB at "
                         f"{4 * d / 3600:g} h"))
    if verify_memory:
        vm = verify_memory
        rows.append((f"verify vs random, peak memory, {vm['duration_s'] / 60:.0f}-minute random test",
                     f"{vm['ratio']:.2f}x", "<= 1.10x",
                     f"{vm['verify_peak_rss_mb']:.0f} MB vs {vm['random_peak_rss_mb']:.0f} MB (one worker, 1 kHz)"))
    for name, v in plans.items():
        rows.append((f"verify {name}", f"{v['serial_s']:.1f} s", "", f"{v['two_workers_s']:.1f} s on 2 workers"))
    rows.append((f"optimize, FMU trials per second ({optim['duration_s']:g} s records)",
                 f"{optim['trials_per_s_serial']:.2f}/s", "",
                 f"{optim['trials_per_s_2_workers']:.2f}/s on 2 workers ({optim['trials']} trials; same best: "
                 f"{optim['same_best_1_and_2_workers']})"))
    rows.append(("optimize, linearised screen vs FMU per design", f"{optim['screen_speedup']:.0f}x", ">= 300x",
                 f"{1e3 * optim['linearized_s_per_design']:.1f} ms vs {1e3 * optim['fmu_s_per_design']:.0f} ms; "
                 f"SEAT within {optim['screen_seat_value_error_pct_median']:.1f} % (median), "
                 f"{optim['screen_seat_value_error_pct_max']:.1f} % (max)"))
    for kind in ("control", "sweep", "study", "fit", "optimize", "plan"):
        e = eff[kind]
        rows.append((f"efficiency on 2 workers, {kind}", f"{e['efficiency']:.2f}",
                     f">= {min(0.9, e['bound']):.2f}" + ("" if e["bound"] >= 0.9 else f" (bound {e['bound']:.2f})"),
                     f"{e['job']}: {e['serial_s']:.1f} s serial, {e['two_workers_s']:.1f} s on 2"
                     + ("" if kind == "control" else
                        f" (start-up counted); {e['efficiency'] / eff['control']['efficiency']:.2f} of the control's")))
    dask = eff["study_on_started_dask_cluster"]
    rows.append(("local Dask cluster start-up (2 workers)", f"{eff['dask_local_cluster_start_s']:.1f} s", "",
                 f"then {dask['warm_up_s']:.1f} s for the workers' first 2 cases (imports, FMU loading); the study "
                 f"on the warm cluster {dask['two_workers_s']:.1f} s, efficiency {dask['efficiency']:.2f}"))
    us = closed["us_per_step"]
    rows.append(("closed loop (seat + SeatController, 1 ms) vs passive seat alone", f"{closed['actuator_vs_passive']:.2f}x",
                 "<= 1.5x", f"actuator, force skyhook: {us['actuator_closed_loop']:.2f} vs {us['passive']:.2f} us per "
                 f"step ({closed['actuator_vs_open_loop']:.2f}x the actuator without the controller); native closed "
                 f"loop {'on' if closed['native_loop_available'] else 'NOT BUILT'}"))
    rows.append(("closed loop, MR damper, vs passive seat alone", f"{closed['mr_vs_passive']:.2f}x", "",
                 f"MR, continuous skyhook: {us['mr_closed_loop']:.2f} us per step, {closed['mr_vs_open_loop']:.2f}x "
                 f"the MR damper without the controller (its Bouc-Wen states cost the rest)"))
    rows.append(("runaway doStep, time to the step cap", f"{runaway['seconds'] * 1e3:.0f} ms", "bounded",
                 "fmi2Discard, logged: too many internal steps" if runaway["status"] == 2 else str(runaway)))
    for d, r in rtf.items():
        rows.append((f"real-time factor, {d}", f"{r['rtf_1ms']:.0f}x", "",
                     f"1 ms steps; {r['rtf_10ms']:.0f}x at 10 ms steps; 100x tighter tolerance costs "
                     f"{r['tight_cost']:.2f}x"))
    width = [max(len(r[i]) for r in rows) for i in range(3)]
    print(f"{'measure':<{width[0]}}  {'ratio':>{width[1]}}  {'target':<{width[2]}}  detail")
    for r in rows:
        print(f"{r[0]:<{width[0]}}  {r[1]:>{width[1]}}  {r[2]:<{width[2]}}  {r[3]}")
    print(f"\nmachine: {os.cpu_count()} cores, {platform.platform()}, Python {platform.python_version()}")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
