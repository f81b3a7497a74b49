"""Daily vibration exposure of a driver on a seat: a duty cycle of tasks.

A duty file (TOML, read with ``tomllib``; docs/exposure.md) names the seat
and the tasks of a working day, each a floor spectrum or a measured floor
record and its hours a day. Every task is a random test
(seatfmu.lab.random_test) on the seat; its weighted seat rms a_w and VDV
give the day's

- A(8) = k sqrt(sum a_w,i^2 T_i / 8 h)                     (ISO 2631-1, 2002/44/EC)
- VDV  = k (sum VDV_i^4)^(1/4), VDV_i = VDV_record,i (T_i / t_record,i)^(1/4)

with k = 1.0, the vertical (z) axis factor for health. A record may be
shorter than its task's hours: its rms is that of a stationary process,
and the VDV, a fourth-power integral, grows with the fourth root of time.
A task without vibration (``idle = true``) adds hours but no exposure.

Judged against Directive 2002/44/EC, Article 3 (whole-body vibration):
exposure action value 0.5 m/s2 A(8) or 9.1 m/s^1.75 VDV, exposure limit
value 1.15 m/s2 A(8) or 21 m/s^1.75 VDV. The Directive's A(8) is the
largest of three axes (1.4 a_wx, 1.4 a_wy, a_wz); ours is the vertical
axis only, so it is a lower bound of the Directive's value.

The arithmetic is in small functions (:func:`a8`, :func:`task_vdv`,
:func:`daily_vdv`, :func:`hours_to_reach`) shared by ``seatfmu exposure``
and the ``kind = "exposure"`` test of a verification plan.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import UsageError
from ..textfiles import read_toml


K_VERTICAL = 1.0  # ISO 2631-1:1997 7.2.2; 2002/44/EC Annex, Part B: k_z = 1.0 for health
REFERENCE_HOURS = 8.0
DAY_HOURS = 24.0  # a longer "day" is no day: beyond it a value is not reached
# Directive 2002/44/EC, Article 3(2) (whole-body vibration)
ACTION_A8, LIMIT_A8 = 0.5, 1.15  # m/s2
ACTION_VDV, LIMIT_VDV = 9.1, 21.0  # m/s^1.75
AXIS_NOTE = ("vertical axis only (k = 1.0): the Directive's A(8) and VDV are the largest of three axes "
             "(x and y with k = 1.4), so these values are lower bounds")



class DutyError(UsageError, ValueError):
    """A duty file that cannot be used; one line naming the file and key."""


# -- the arithmetic ---------------------------------------------------------------

def a8(a_w: list[float], hours: list[float], k: float = K_VERTICAL) -> float:
    """A(8) = k sqrt(sum a_w,i^2 T_i / 8 h) (m/s2) of tasks of rms a_w,i (m/s2) lasting T_i (h)."""
    return k * math.sqrt(sum(a * a * t for a, t in zip(a_w, hours)) / REFERENCE_HOURS)


def task_vdv(vdv_record: float, record_s: float, hours: float) -> float:
    """The VDV of a task of ``hours`` from a stationary record of ``record_s``
    seconds with VDV ``vdv_record``: the fourth-power integral scales with time."""
    return vdv_record * (hours * 3600.0 / record_s) ** 0.25


def daily_vdv(vdvs: list[float], k: float = K_VERTICAL) -> float:
    """Total VDV = k (sum VDV_i^4)^(1/4) (m/s^1.75) of the tasks' VDVs."""
    return k * sum(v ** 4 for v in vdvs) ** 0.25


def hours_to_reach(value: float, day_hours: float, target: float, power: float) -> float | None:
    """Hours a day at which a daily value reaches ``target`` when every task is
    lengthened alike (value ~ duration^(1/power): 2 for A(8), 4 for VDV);
    None when it is never reached within a 24 h day (no vibration, or later)."""
    if value <= 0.0:
        return None
    hours = day_hours * (target / value) ** power
    return hours if hours <= DAY_HOURS else None


def judge(a8_value: float, vdv_value: float, day_hours: float) -> dict:
    """A(8) and VDV against the Directive's action and limit values, with the
    hours a day until each is reached (None + a note where never)."""
    out = {"a8": a8_value, "vdv": vdv_value, "total_hours": day_hours,
           "action_value": {"a8": ACTION_A8, "vdv": ACTION_VDV}, "limit_value": {"a8": LIMIT_A8, "vdv": LIMIT_VDV}}
    notes = []
    for measure, value, power, values in (("a8", a8_value, 2, (ACTION_A8, LIMIT_A8)),
                                          ("vdv", vdv_value, 4, (ACTION_VDV, LIMIT_VDV))):
        for which, target in zip(("action", "limit"), values):
            key = f"hours_to_{measure}_{which}"
            out[key] = hours_to_reach(value, day_hours, target, power)
            # for a limit on it: the hours a longer "day" would take (inf without vibration)
            out.setdefault("hours_unbounded", {})[key] = day_hours * (target / value) ** power if value > 0 \
                else math.inf
            if out[key] is None:
                why = "no vibration" if value <= 0 else f"it would take {day_hours * (target / value) ** power:.3g} h"
                notes.append(f"{key}: null, the {which} value is not reached within {DAY_HOURS:g} h a day ({why})")
        action, limit = values
        out[f"{measure}_verdict"] = ("above the exposure limit value" if value > limit else
                                     "above the exposure action value" if value > action else
                                     "below the exposure action value")
    out["notes"] = notes
    return out


# -- the duty file ------------------------------------------------------------------

_TOP_KEYS = {"title", "description", "seat", "task"}
_SEAT_KEYS = {"preset", "driver", "parameters", "set"}
_TASK_KEYS = {"name", "description", "hours", "idle", "spectrum", "floor_csv", "duration_s", "seed", "phi_max",
              "method"}


@dataclass(frozen=True)
class Task:
    name: str
    hours: float
    idle: bool = False
    spectrum: str | None = None
    floor_csv: str | None = None
    duration_s: float = 120.0
    seed: int = 0
    phi_max: float | None = None
    method: str = "sines"
    description: str = ""


@dataclass(frozen=True)
class Duty:
    path: Path
    title: str
    seat: dict = field(default_factory=dict)  # preset, driver, parameters (list of .ssv), set
    tasks: tuple = ()


def _number(value, where: str, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise DutyError(f"{where}: expected a number, got {value!r}")
    if positive and not value > 0:
        raise DutyError(f"{where}: must be positive, got {value!r}")
    return float(value)


def _string(value, where: str) -> str:
    if not isinstance(value, str) or not value.strip():
        raise DutyError(f"{where}: expected a non-empty string, got {value!r}")
    return value


def _unknown(table: dict, allowed: set, where: str) -> None:
    extra = sorted(set(table) - allowed)
    if extra:
        raise DutyError(f"{where}: unknown key {extra[0]!r} (allowed: {', '.join(sorted(allowed))})")


def _file(value, base: Path, where: str) -> str:
    path = (base / _string(value, where)).resolve()
    if not path.is_file():
        raise DutyError(f"{where}: file not found: {path}")
    return str(path)


def parse_task(t, base: Path, where: str) -> Task:
    """One task (a table of a duty file, or of a plan's exposure test)."""
    from ..lab import excitation

    if not isinstance(t, dict):
        raise DutyError(f"{where}: expected a table, got {type(t).__name__}")
    if "name" not in t:
        raise DutyError(f"{where}: missing key 'name'")
    name = _string(t["name"], f"{where}.name")
    where = f"task {name!r}"
    _unknown(t, _TASK_KEYS, where)
    if "hours" not in t:
        raise DutyError(f"{where}: missing key 'hours' (its hours a day)")
    hours = _number(t["hours"], f"{where}.hours", positive=True)
    idle = t.get("idle", False)
    if not isinstance(idle, bool):
        raise DutyError(f"{where}.idle: expected true or false, got {idle!r}")
    given = [k for k in ("spectrum", "floor_csv") if k in t]
    if idle:
        if given or any(k in t for k in ("duration_s", "seed", "phi_max", "method")):
            raise DutyError(f"{where}: an idle task has no vibration: drop {(given or ['its record keys'])[0]!r}")
        return Task(name, hours, idle=True, description=str(t.get("description", "")))
    if len(given) != 1:
        raise DutyError(f"{where}: give one of 'spectrum' or 'floor_csv' (or idle = true for a task without "
                        "vibration)")
    kw = {}
    if "spectrum" in t:
        spec = _string(t["spectrum"], f"{where}.spectrum")
        if spec.lower().endswith(".csv"):
            kw["spectrum"] = _file(spec, base, f"{where}.spectrum")
        elif spec.lower() in [n.lower() for n in excitation.spectrum_names()]:
            kw["spectrum"] = spec
        else:
            raise DutyError(f"{where}.spectrum: {spec!r} is not one of {', '.join(excitation.spectrum_names())} "
                            "nor a .csv file")
    else:
        kw["floor_csv"] = _file(t["floor_csv"], base, f"{where}.floor_csv")
        if "duration_s" in t:
            raise DutyError(f"{where}.duration_s: a measured floor_csv has its own duration")
    if "duration_s" in t:
        kw["duration_s"] = _number(t["duration_s"], f"{where}.duration_s", positive=True)
        if kw["duration_s"] < 2.0:
            raise DutyError(f"{where}.duration_s: a random test needs at least 2 s, got {t['duration_s']!r}")
    if "seed" in t:
        if isinstance(t["seed"], bool) or not isinstance(t["seed"], int) or t["seed"] < 0:
            raise DutyError(f"{where}.seed: expected a non-negative integer, got {t['seed']!r}")
        kw["seed"] = t["seed"]
    if "phi_max" in t:
        if str(kw.get("spectrum")).lower() not in ("class1", "class2"):
            raise DutyError(f"{where}.phi_max: applies to the thesis spectra class1 and class2 only")
        kw["phi_max"] = _number(t["phi_max"], f"{where}.phi_max", positive=True)
    if "method" in t:
        if t["method"] not in ("sines", "gaussian"):
            raise DutyError(f"{where}.method: {t['method']!r} is not 'sines' or 'gaussian'")
        kw["method"] = t["method"]
    return Task(name, hours, description=str(t.get("description", "")), **kw)


def parse_tasks(raw, base: Path, where: str = "[[task]]") -> tuple:
    if not isinstance(raw, list) or not raw:
        raise DutyError(f"{where}: a duty cycle needs at least one task")
    tasks = []
    for i, t in enumerate(raw):
        task = parse_task(t, base, f"{where} {i + 1}")
        if any(x.name == task.name for x in tasks):
            raise DutyError(f"task {task.name!r}: a second task with this name")
        tasks.append(task)
    if sum(t.hours for t in tasks) > DAY_HOURS:
        raise DutyError(f"{where}: the tasks add up to {sum(t.hours for t in tasks):g} h, more than a day")
    return tuple(tasks)


def _seat(table, base: Path) -> dict:
    if not isinstance(table, dict):
        raise DutyError(f"[seat]: expected a table, got {type(table).__name__}")
    _unknown(table, _SEAT_KEYS, "[seat]")
    seat = {}
    for key in ("preset", "driver"):
        if key in table:
            value = _string(table[key], f"[seat].{key}")
            seat[key] = _file(value, base, f"[seat].{key}") if value.lower().endswith(".ssv") else value
    files = table.get("parameters", [])
    if not isinstance(files, list):
        raise DutyError(f"[seat].parameters: expected a list of .ssv files, got {files!r}")
    seat["parameters"] = [_file(p, base, "[seat].parameters") for p in files]
    overrides = table.get("set", {})
    if not isinstance(overrides, dict):
        raise DutyError(f"[seat].set: expected a table of NAME = VALUE, got {overrides!r}")
    for name, v in overrides.items():
        if isinstance(v, bool) or not isinstance(v, (int, float, str)):
            raise DutyError(f"[seat].set.{name}: {v!r} is not a number or a code name")
    seat["set"] = dict(overrides)
    return seat


def load_duty(path) -> Duty:
    """Read and check a duty file; raises DutyError (one line) on any problem."""
    path = Path(path).resolve()
    data = read_toml(path, DutyError, "duty file")
    try:
        _unknown(data, _TOP_KEYS, "duty file")
        title = _string(data["title"], "title") if "title" in data else path.stem
        seat = _seat(data.get("seat", {}), path.parent)
        tasks = parse_tasks(data.get("task"), path.parent)
        duty = Duty(path=path, title=title, seat=seat, tasks=tasks)
        seat_parameters(duty.seat)  # a wrong preset or parameter is found before any run
        return duty
    except DutyError as exc:
        raise DutyError(f"{path}: {exc}") from None


def check_records(duty: Duty) -> None:
    """Every task's floor record made (a measured one read) before any run:
    a record the random test refuses raises DutyError naming the task."""
    from ..lab.random_test import floor_record

    for t in duty.tasks:
        if t.idle:
            continue
        try:
            floor_record(t.spectrum, t.duration_s, 1000.0, t.seed, t.floor_csv, t.method, t.phi_max)
        except (OSError, ValueError) as exc:
            raise DutyError(f"{duty.path}: task {t.name!r}: {' '.join(str(exc).split())}") from None


def seat_parameters(seat: dict) -> dict:
    """The parameter set of ``[seat]``: the FMU's start values, the seat preset
    (default isri), the driver (default rigid, or the one the preset file
    sets), each parameter file, then ``set`` (as ``seatfmu random`` takes them)."""
    from ..fmu import presets
    from ..fmu.parameters import ParameterError, resolve
    from ..fmu.ssv import SSVError

    try:
        params = presets.load(seat.get("preset", "isri"), "seat")
        if seat.get("driver") is not None or "driver" not in params:
            params.update(presets.load(seat.get("driver") or "rigid", "driver"))
        for p in seat.get("parameters", []):
            params.update(presets.load(p))
        return resolve({**params, **seat.get("set", {})})
    except (SSVError, ParameterError, ValueError) as exc:
        raise DutyError(f"[seat]: {exc}") from None


# -- running it -----------------------------------------------------------------

def task_result(task: Task, metrics: dict | None, input_label: str = "", notes=()) -> dict:
    """One task's row: its record's a_w and VDV and the VDV over its hours,
    and the notes on its record; ``metrics`` None for an idle task."""
    if metrics is None:
        return {"name": task.name, "hours": task.hours, "idle": True, "input": "idle (no vibration)",
                "seat_rms_wk": 0.0, "vdv_record": 0.0, "record_s": None, "vdv_task": 0.0, "stop_impacts": 0,
                "notes": []}
    notes = list(notes)
    return {"name": task.name, "hours": task.hours, "idle": False, "input": input_label,
            "seat_rms_wk": metrics["seat_rms_wk"], "vdv_record": metrics["vdv_seat"],
            "record_s": metrics["duration_s"],
            "vdv_task": task_vdv(metrics["vdv_seat"], metrics["duration_s"], task.hours),
            "stop_impacts": int(metrics.get("stop_impacts", 0)), "notes": notes}


def combine(rows: list[dict]) -> dict:
    """The day from its tasks' rows: A(8), VDV, verdicts, hours to each value."""
    hours = [r["hours"] for r in rows]
    out = judge(a8([r["seat_rms_wk"] for r in rows], hours), daily_vdv([r["vdv_task"] for r in rows]), sum(hours))
    out["stop_impacts"] = sum(r["stop_impacts"] for r in rows)
    out["notes"] = [AXIS_NOTE] + out["notes"] + [f"task {r['name']!r}: {n}" for r in rows for n in r["notes"]]
    return out


def lowest_hz(f, target) -> float | None:
    """The lowest frequency at which a target PSD reaches 1 % of its peak
    (as verify's input check takes its band); None for a measured record."""
    if target is None:
        return None
    import numpy as np

    above = np.nonzero(np.asarray(target) >= 0.01 * np.max(target))[0]
    return float(np.asarray(f)[above[0]]) if len(above) else None


def run_duty(duty: Duty, params: dict | None = None, progress: bool = False) -> dict:
    """Every task of ``duty`` on the seat (``params``: its parameter set,
    default that of ``[seat]``) and the day's exposure."""
    from ..lab.random_test import random_test
    from .notes import random_notes

    params = seat_parameters(duty.seat) if params is None else params
    rows, curves = [], {}
    for task in duty.tasks:
        if task.idle:
            rows.append(task_result(task, None))
            continue
        r = random_test(params, spectrum=task.spectrum, duration=task.duration_s, seed=task.seed,
                        floor_csv=task.floor_csv, method=task.method, phi_max=task.phi_max, progress=progress)
        notes = random_notes(r.metrics, params, lowest_hz=lowest_hz(r.psd["frequency_hz"], r.target_psd))
        rows.append(task_result(task, r.metrics, r.input_label, [*r.metrics.get("warnings", ()), *notes]))
    return {"title": duty.title, "duty_file": str(duty.path), "axis": "z (vertical), k = 1.0",
            "source": "Directive 2002/44/EC, Article 3(2)", **combine(rows), "tasks": rows, "parameters": params}


# -- outputs --------------------------------------------------------------------

EXPOSURE_FILES = ("exposure.json", "exposure_tasks.csv", "exposure.png", "parameters.ssv")
TASK_COLUMNS = ("name", "hours", "input", "seat_rms_wk", "vdv_record", "record_s", "vdv_task", "stop_impacts")


def plot_exposure(path: Path, result: dict, title: str = "") -> Path:
    """exposure.png: seatfmu.report.exposure_figure, up to a day of DAY_HOURS."""
    from ..report import exposure_figure, save_figure

    return save_figure(exposure_figure(result, day_hours=DAY_HOURS), path, title)


def write_exposure(result: dict, out_dir, title: str = "") -> dict:
    """exposure.json, exposure_tasks.csv (one row a task), exposure.png and
    parameters.ssv, written whole or not at all (seatfmu.results)."""
    from .. import report, results

    def files(out):
        return {
            "exposure": report.write_json(out / "exposure.json", result),
            "tasks": report.write_csv(out / "exposure_tasks.csv", result["tasks"], list(TASK_COLUMNS)),
            "plot": plot_exposure(out / "exposure.png", result, title or result["title"]),
            "parameters": report.write_parameters(out, result["parameters"], "exposure"),
        }

    return results.write(out_dir, "exposure", files, known=EXPOSURE_FILES)


def _fmt(v, unit: str = "") -> str:
    return "null" if v is None else f"{v:.3g}{(' ' + unit) if unit else ''}"


def summary_lines(result: dict) -> list[str]:
    """The printed verdict: one line a task, then the day."""
    lines = [f"{'task':<16} {'hours':>5}  {'a_w (m/s2)':>10}  {'VDV task (m/s1.75)':>18}  impacts  input"]
    for r in result["tasks"]:
        lines.append(f"{r['name']:<16} {r['hours']:>5g}  {r['seat_rms_wk']:>10.3g}  {r['vdv_task']:>18.3g}  "
                     f"{r['stop_impacts']:>7}  {r['input']}")
    lines.append(f"A(8) = {result['a8']:.3g} m/s2 ({result['a8_verdict']}: action {ACTION_A8:g}, limit "
                 f"{LIMIT_A8:g}); reached at {_fmt(result['hours_to_a8_action'], 'h')} / "
                 f"{_fmt(result['hours_to_a8_limit'], 'h')} a day")
    lines.append(f"VDV  = {result['vdv']:.3g} m/s1.75 ({result['vdv_verdict']}: action {ACTION_VDV:g}, limit "
                 f"{LIMIT_VDV:g}); reached at {_fmt(result['hours_to_vdv_action'], 'h')} / "
                 f"{_fmt(result['hours_to_vdv_limit'], 'h')} a day")
    lines += [f"note: {n}" for n in result["notes"]]
    return lines


# -- command line ------------------------------------------------------------------

def override_seat(seat: dict, preset=None, driver=None, parameters=(), values=None) -> dict:
    """The duty file's [seat] with a preset, a driver, parameter files and
    single values given beside it (the command line's) applied over it."""
    seat = {**seat, "parameters": list(seat.get("parameters", [])) + list(parameters),
            "set": {**seat.get("set", {}), **(values or {})}}
    for key, value in (("preset", preset), ("driver", driver)):
        if value is not None:
            seat[key] = value
    return seat
