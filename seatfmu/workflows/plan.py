"""Verification plans: the TOML file a team keeps beside its seat model.

``load_plan(path)`` reads a plan with the standard library's ``tomllib`` and
checks every key: an unknown key, a value of the wrong type, a limit outside
the one grammar (seatfmu.lab.limits), or a limit still left as
a placeholder (``"<= ?"``, as the shipped procedure plans carry them) raises
:class:`PlanError`, whose message is one line naming the file and the key or
value. The plan format is documented in docs/verification.md.

What a plan cannot know until the FMU is opened (its variables, units and
parameters) is checked by ``seatfmu.workflows.verify`` with the same error.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from pathlib import Path

from ..errors import UsageError
from ..textfiles import parse_toml
# ``[fmu]`` is a mapping (seatfmu.fmu.mapping): which FMU, the variable of each
# role, scale factors (FMU value x scale = SI value) and start values;
# ROLES, DEFAULT_NAMES and FMUSpec keep their old import paths here
from ..fmu.mapping import DEFAULT_NAMES, ROLES, MappingError, parse_mapping  # noqa: F401
from ..fmu.mapping import MappingSpec as FMUSpec
from ..lab import frequencies, limits, ranges
from ..lab.limits import Limit



class PlanError(UsageError, ValueError):
    """A plan, or the FMU it names, that cannot be used; the message is one
    line naming the file and the key, variable or value."""


# -- metric vocabulary: the keys `seatfmu random` and `seatfmu sweep` write ------

RANDOM_METRICS = (
    "floor_rms", "floor_rms_wk", "seat_rms", "seat_rms_wk", "seat_value", "vdv_seat", "mtvv_seat",
    "crest_factor_seat", "max_abs_travel_m", "travel_rms_m", "stop_impacts", "fdp_exposure_hours", "duration_s",
    # added by the harness: the corrected seat value of the EEC directive (with
    # reference_weighted_input), and the input check's largest PSD deviation
    "seat_rms_wk_corrected", "input_psd_deviation",
    # with a controller in the loop (the test's `controller`): its saturated commands and the actuator's power
    "command_saturated_steps", "actuator_mean_power_w",
    # and `without_controller = true`: the value with the controller over the value with it off (RATIO_METRICS)
    "seat_value_ratio", "vdv_seat_ratio", "travel_rms_ratio",
)
# a *_ratio metric -> the metric it is the ratio of
RATIO_METRICS = {"seat_value_ratio": "seat_value", "vdv_seat_ratio": "vdv_seat", "travel_rms_ratio": "travel_rms_m"}
SWEEP_METRICS = (
    "peak_seat", "peak_seat_frequency_hz", "peak_suspension", "peak_suspension_frequency_hz",
    "seat_at_vehicle_frequency", "suspension_at_vehicle_frequency", "breakaway_frequency_hz", "max_abs_travel_m",
)
RESONANCE_METRICS = ("peak_seat", "peak_seat_frequency_hz", "peak_suspension", "peak_suspension_frequency_hz",
                     "max_abs_travel_m")
# a duty cycle of random tests judged as a day (seatfmu.workflows.exposure)
EXPOSURE_METRICS = ("a8", "vdv", "hours_to_a8_action", "hours_to_a8_limit", "hours_to_vdv_action",
                    "hours_to_vdv_limit", "total_hours", "stop_impacts")
METRICS = {"random": RANDOM_METRICS, "sweep": SWEEP_METRICS, "resonance": RESONANCE_METRICS,
           "exposure": EXPOSURE_METRICS}


_TOP_KEYS = {"title", "description", "fmu", "load", "test", "regression"}
_LOAD_KEYS = {"name", "description", "parameters", "body"}
_COMMON_TEST_KEYS = {"name", "kind", "description", "loads", "limits"}
# the kinds a controller can run in the loop of (the test's `controller` table)
_CONTROLLED_KINDS = ("random", "sweep", "resonance")
_TEST_KEYS = {
    "random": {"spectrum", "floor_csv", "duration_s", "seed", "fs_hz", "method", "phi_max", "settle_s",
               "input_tolerance", "input_band_hz", "input_resolution_hz", "reference_weighted_input", "weighting",
               "repeats", "repeat_tolerance"},
    "sweep": {"amplitude_pp_m", "frequencies_hz", "vehicle_frequency_hz", "at"},
    "resonance": {"amplitude_pp_m", "frequencies_hz"},
    "exposure": {"tasks", "fs_hz"},
}
_REGRESSION_KEYS = {"rtol"}


def parse_limit(text, where: str) -> Limit:
    """A plan's limit (seatfmu.lab.limits: the one grammar); ``where`` names
    the plan key in the error."""
    try:
        return limits.parse_limit(text)
    except limits.LimitError as exc:
        raise PlanError(f"{where}: {exc}") from None




@dataclass(frozen=True)
class Load:
    name: str
    parameters: dict  # with a body model's parameters first
    description: str = ""
    body: str | None = None  # the body model (driver preset or .ssv) it names, if any


@dataclass(frozen=True)
class Test:
    name: str
    kind: str  # random | sweep | resonance
    loads: tuple  # names of the loads it runs with
    limits: dict  # metric -> Limit
    settings: dict  # the kind's own keys, defaults filled in
    at: tuple = ()  # ((frequency_hz, {"seat": Limit, "suspension": Limit}), ...)
    description: str = ""
    controller: object = None  # a seatfmu.fmu.closed_loop.Controller in the loop (the test's `controller` table)
    without_controller: bool = False  # a random test also run with the controller off: the *_ratio metrics


@dataclass(frozen=True)
class Plan:
    path: Path
    title: str
    fmu: FMUSpec
    loads: tuple
    tests: tuple
    regression_rtol: float
    sha256: str
    text: str = ""

    def load(self, name: str) -> Load:
        return next(ld for ld in self.loads if ld.name == name)


# -- checking helpers ------------------------------------------------------------

def _unknown(table: dict, allowed: set, where: str) -> None:
    extra = sorted(set(table) - allowed)
    if extra:
        raise PlanError(f"{where}: unknown key {extra[0]!r} (allowed: {', '.join(sorted(allowed))})")


def _table(value, where: str) -> dict:
    if not isinstance(value, dict):
        raise PlanError(f"{where}: expected a table, got {type(value).__name__}")
    return value


def _string(value, where: str) -> str:
    """A one-line name or value: no control character (a test's name becomes a
    JUnit testcase, an HTML heading and a plot title)."""
    if not isinstance(value, str) or not value.strip():
        raise PlanError(f"{where}: expected a non-empty string, got {value!r}")
    bad = next((ch for ch in value if ord(ch) < 0x20 or 0x7f <= ord(ch) < 0xa0), None)
    if bad is not None:
        raise PlanError(f"{where}: {value!r} holds a control character ({bad!r}); give a one-line text")
    return value


def _number(value, where: str, positive: bool = False, minimum: float | None = None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise PlanError(f"{where}: expected a number, got {value!r}")
    if positive and not value > 0:
        raise PlanError(f"{where}: must be positive, got {value!r}")
    if minimum is not None and value < minimum:
        raise PlanError(f"{where}: must be at least {minimum:g}, got {value!r}")
    return float(value)


def _ranged(value, where: str, low: float, high: float, unit: str) -> float:
    """A number in [low, high] (seatfmu.lab.ranges), else PlanError naming the key and the range."""
    value = _number(value, where, positive=True)
    if not low <= value <= high:
        raise PlanError(f"{where}: {value:g} is outside {low:g} to {high:g} {unit}".rstrip())
    return value


def _frequency(value, where: str) -> float:
    return _ranged(value, where, *ranges.FREQUENCY_HZ, "Hz")


def _integer(value, where: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise PlanError(f"{where}: expected an integer, got {value!r}")
    return value


def _parameters(value, where: str) -> dict:
    table = _table(value, where)
    for name, v in table.items():
        if isinstance(v, bool) or not isinstance(v, (int, float, str)):
            raise PlanError(f"{where}: parameter {name!r} = {v!r} is not a number or a code name")
    return dict(table)


def _file(value, base: Path, where: str) -> Path:
    path = (base / _string(value, where)).resolve()
    if not path.exists():
        raise PlanError(f"{where}: file not found: {path}")
    return path


def _body(value, base: Path, where: str) -> dict:
    """A load's body model: a driver preset name (four_dof_55kg, ...) or an
    .ssv file of one (it sets ``driver``)."""
    from ..fmu import presets, ssv

    text = _string(value, where)
    try:
        if text.lower().endswith(".ssv"):
            values = presets.load(_file(text, base, where))
            if "driver" not in values:
                raise PlanError(f"{where}: {text} sets no 'driver': not a body model")
            return values
        return presets.load(text, "driver")
    except (ValueError, ssv.SSVError) as exc:
        if isinstance(exc, PlanError):
            raise
        raise PlanError(f"{where}: {exc}") from None


def frequency_grid(value, where: str, max_count: int | None = None) -> list[float]:
    """A list of frequencies, or ``{start, stop, step}`` (stop included), by
    the one grid rule (seatfmu.lab.frequencies); more than ``max_count``
    frequencies is refused before the grid is made."""
    if isinstance(value, list):
        values = [_number(v, where, positive=True) for v in value]
        if not values:
            raise PlanError(f"{where}: empty list")
    else:
        table = _table(value, where)
        _unknown(table, {"start", "stop", "step"}, where)
        missing = {"start", "stop", "step"} - set(table)
        if missing:
            raise PlanError(f"{where}: missing key {sorted(missing)[0]!r}")
        start, stop, step = (_number(table[k], f"{where}.{k}", positive=True) for k in ("start", "stop", "step"))
    try:
        return frequencies.checked(values, max_count) if isinstance(value, list) \
            else frequencies.grid(start, stop, step, max_count)
    except frequencies.GridError as exc:
        raise PlanError(f"{where}: {exc}", key=where) from None


# -- the plan --------------------------------------------------------------------

def _fmu_spec(table: dict, base: Path, where: str) -> FMUSpec:
    try:  # the same keys as a mapping file (seatfmu.fmu.mapping)
        return parse_mapping(table, base, where)
    except MappingError as exc:
        raise PlanError(str(exc)) from None


# a random test's settings where the plan gives none
RANDOM_DEFAULTS = {"spectrum": None, "floor_csv": None, "duration_s": 120.0, "seed": 0, "fs_hz": 1000.0,
                   "method": "sines", "phi_max": None, "settle_s": None, "input_tolerance": None,
                   "input_band_hz": None, "input_resolution_hz": 0.1, "reference_weighted_input": None,
                   "weighting": "Wk", "repeats": 1, "repeat_tolerance": None}
# ISO 10326-1: a seat value is the mean of runs that agree within +-5 %
DEFAULT_REPEAT_TOLERANCE = 0.05


def _random_settings(t: dict, base: Path, where: str) -> dict:
    from ..lab import excitation

    s = dict(RANDOM_DEFAULTS)
    if "spectrum" in t:
        spec = _string(t["spectrum"], f"{where}.spectrum")
        if spec.lower().endswith(".csv"):
            s["spectrum"] = str(_file(spec, base, f"{where}.spectrum"))
        elif spec.lower() in [n.lower() for n in excitation.spectrum_names()]:
            s["spectrum"] = spec
        else:
            raise PlanError(f"{where}.spectrum: {spec!r} is not one of {', '.join(excitation.spectrum_names())} "
                            "nor a .csv file")
    if "floor_csv" in t:
        s["floor_csv"] = str(_file(t["floor_csv"], base, f"{where}.floor_csv"))
    if s["spectrum"] is None and s["floor_csv"] is None:
        raise PlanError(f"{where}: a random test needs 'spectrum' (or 'floor_csv')")
    if "duration_s" in t:
        if s["floor_csv"]:
            raise PlanError(f"{where}.duration_s: a measured floor_csv has its own duration")
        s["duration_s"] = _ranged(t["duration_s"], f"{where}.duration_s", ranges.MIN_DURATION_S,
                                  ranges.MAX_DURATION_S, "s")
    if "seed" in t:
        s["seed"] = _integer(t["seed"], f"{where}.seed")
    if "fs_hz" in t:
        s["fs_hz"] = _ranged(t["fs_hz"], f"{where}.fs_hz", ranges.MIN_SAMPLE_RATE_HZ, ranges.MAX_SAMPLE_RATE_HZ, "Hz")
    if "method" in t:
        if t["method"] not in ("sines", "gaussian"):
            raise PlanError(f"{where}.method: {t['method']!r} is not 'sines' or 'gaussian'")
        s["method"] = t["method"]
    if "phi_max" in t:
        if str(s["spectrum"]).lower() not in ("class1", "class2"):
            raise PlanError(f"{where}.phi_max: applies to the thesis spectra class1 and class2 only")
        s["phi_max"] = _number(t["phi_max"], f"{where}.phi_max", positive=True)
    if "settle_s" in t:
        s["settle_s"] = _number(t["settle_s"], f"{where}.settle_s", minimum=0.0)
    if "input_tolerance" in t:
        if s["spectrum"] is None:
            raise PlanError(f"{where}.input_tolerance: needs 'spectrum', the target the floor is checked against")
        s["input_tolerance"] = _number(t["input_tolerance"], f"{where}.input_tolerance", positive=True)
    if "input_band_hz" in t:
        band = t["input_band_hz"]
        if not (isinstance(band, list) and len(band) == 2):
            raise PlanError(f"{where}.input_band_hz: expected [low, high] in Hz, got {band!r}")
        lo, hi = (_number(b, f"{where}.input_band_hz", positive=True) for b in band)
        if lo >= hi:
            raise PlanError(f"{where}.input_band_hz: low {lo:g} is not below high {hi:g}")
        s["input_band_hz"] = [lo, hi]
    if "input_resolution_hz" in t:
        s["input_resolution_hz"] = _number(t["input_resolution_hz"], f"{where}.input_resolution_hz", positive=True)
    if "reference_weighted_input" in t:
        s["reference_weighted_input"] = _number(t["reference_weighted_input"], f"{where}.reference_weighted_input",
                                                positive=True)
    if "repeats" in t:
        s["repeats"] = _integer(t["repeats"], f"{where}.repeats")
        if s["repeats"] < 1:
            raise PlanError(f"{where}.repeats: must be at least 1, got {s['repeats']}")
        if s["floor_csv"] and s["repeats"] > 1:
            raise PlanError(f"{where}.repeats: a measured floor_csv is one record; repeats need synthesised "
                            "records of different seeds")
    if "repeat_tolerance" in t:
        if s["repeats"] < 2:
            raise PlanError(f"{where}.repeat_tolerance: needs repeats of at least 2")
        s["repeat_tolerance"] = _number(t["repeat_tolerance"], f"{where}.repeat_tolerance", positive=True)
    elif s["repeats"] > 1:
        s["repeat_tolerance"] = DEFAULT_REPEAT_TOLERANCE
    if "weighting" in t:
        if t["weighting"] != "Wk":
            raise PlanError(f"{where}.weighting: {t['weighting']!r} is not available; the harness weights with "
                            "ISO 2631-1 'Wk'")
    return s


def _exposure_settings(t: dict, base: Path, where: str) -> dict:
    """An exposure test: its tasks as a duty file's (seatfmu.workflows.exposure),
    each a random test at ``fs_hz``."""
    from .exposure import DutyError, parse_tasks

    try:
        tasks = parse_tasks(t.get("tasks"), base, f"{where}.tasks")
    except DutyError as exc:
        raise PlanError(f"{where}: {exc}" if not str(exc).startswith(where) else str(exc)) from None
    fs = _ranged(t["fs_hz"], f"{where}.fs_hz", ranges.MIN_SAMPLE_RATE_HZ, ranges.MAX_SAMPLE_RATE_HZ, "Hz") \
        if "fs_hz" in t else RANDOM_DEFAULTS["fs_hz"]
    return {"tasks": tasks, "fs_hz": fs}


def _sweep_settings(t: dict, where: str, kind: str) -> dict:
    for key in ("amplitude_pp_m", "frequencies_hz"):
        if key not in t:
            raise PlanError(f"{where}: a {kind} test needs {key!r}")
    s = {"amplitude_pp_m": _ranged(t["amplitude_pp_m"], f"{where}.amplitude_pp_m", 0.0,
                                   ranges.MAX_AMPLITUDE_PP_M, "m peak to peak"),
         "frequencies_hz": frequency_grid(t["frequencies_hz"], f"{where}.frequencies_hz", ranges.MAX_RUNS),
         "vehicle_frequency_hz": 2.6}
    if "vehicle_frequency_hz" in t:
        s["vehicle_frequency_hz"] = _frequency(t["vehicle_frequency_hz"], f"{where}.vehicle_frequency_hz")
    return s


def _at(value, where: str) -> tuple:
    if not isinstance(value, list):
        raise PlanError(f"{where}: expected a list of {{ frequency_hz = ..., seat = ..., suspension = ... }}")
    out = []
    for i, point in enumerate(value):
        w = f"{where}[{i}]"
        point = _table(point, w)
        _unknown(point, {"frequency_hz", "seat", "suspension"}, w)
        if "frequency_hz" not in point:
            raise PlanError(f"{w}: missing key 'frequency_hz'")
        limits = {k: parse_limit(point[k], f"{w}.{k}") for k in ("seat", "suspension") if k in point}
        if not limits:
            raise PlanError(f"{w}: give a 'seat' or 'suspension' limit")
        out.append((_frequency(point["frequency_hz"], f"{w}.frequency_hz"), limits))
    return tuple(out)


def _test(t: dict, index: int, loads: tuple, base: Path, where: str) -> Test:
    t = _table(t, where)
    name = _string(t.get("name"), f"{where}.name") if "name" in t else None
    if name is None:
        raise PlanError(f"{where}: missing key 'name'")
    where = f"test {name!r}"
    kind = t.get("kind")
    if kind not in _TEST_KEYS:
        raise PlanError(f"{where}.kind: {kind!r} is not one of {', '.join(_TEST_KEYS)}")
    _unknown(t, _COMMON_TEST_KEYS | _TEST_KEYS[kind] | ({"controller"} if kind in _CONTROLLED_KINDS else set())
             | ({"without_controller"} if kind == "random" else set()), where)
    settings = _random_settings(t, base, where) if kind == "random" else _exposure_settings(t, base, where) \
        if kind == "exposure" else _sweep_settings(t, where, kind)
    names = [ld.name for ld in loads]
    if "loads" in t:
        chosen = t["loads"]
        if not isinstance(chosen, list) or not chosen:
            raise PlanError(f"{where}.loads: expected a list of load names")
        for c in chosen:
            if c not in names:
                raise PlanError(f"{where}.loads: no [[load]] named {c!r} (loads: {', '.join(names)})")
        names = list(chosen)
    limits = {}
    for metric, text in _table(t.get("limits", {}), f"{where}.limits").items():
        if metric not in METRICS[kind]:
            raise PlanError(f"{where}.limits: unknown metric {metric!r} for a {kind} test "
                            f"(metrics: {', '.join(METRICS[kind])})")
        limits[metric] = parse_limit(text, f"{where}.limits.{metric}")
    if "seat_rms_wk_corrected" in limits and settings.get("reference_weighted_input") is None:
        raise PlanError(f"{where}.limits.seat_rms_wk_corrected: needs 'reference_weighted_input'")
    at = _at(t["at"], f"{where}.at") if "at" in t else ()
    ctrl = _controller(t["controller"], base, f"{where}.controller") if "controller" in t else None
    if ctrl is None and {"command_saturated_steps", "actuator_mean_power_w"} & set(limits):
        raise PlanError(f"{where}.limits: command_saturated_steps and actuator_mean_power_w need a 'controller'")
    off = t.get("without_controller", False)
    if not isinstance(off, bool):
        raise PlanError(f"{where}.without_controller: expected true or false, got {off!r}")
    if off and ctrl is None:
        raise PlanError(f"{where}.without_controller: needs a 'controller' to switch off")
    ratios = sorted(set(RATIO_METRICS) & set(limits))
    if ratios and not off:
        raise PlanError(f"{where}.limits.{ratios[0]}: needs 'without_controller = true'")
    return Test(name=name, kind=kind, loads=tuple(names), limits=limits, settings=settings, at=at,
                description=str(t.get("description", "")), controller=ctrl, without_controller=off)


def _controller(value, base: Path, where: str):
    """A test's ``controller`` table: ``fmu`` (a path from the plan's folder;
    default the shipped SeatController.fmu) and the controller's parameters by
    its own names (``law = "skyhook"``, ``c_sky = 1500``, ...)."""
    from ..fmu.closed_loop import ControllerError, controller

    table = dict(_table(value, where))
    path = _file(table.pop("fmu"), base, f"{where}.fmu") if "fmu" in table else None
    try:
        return controller(path, table)
    except ControllerError as exc:
        raise PlanError(f"{where}: {exc.message}") from None


def _runs(test: Test) -> int:
    """The FMU runs of a test: a sine run per load and frequency, a record per load and repeat (or task)."""
    s = test.settings
    per_load = len(s["frequencies_hz"]) if "frequencies_hz" in s else len(s["tasks"]) if "tasks" in s \
        else s.get("repeats", 1)
    return len(test.loads) * per_load


def shipped_plans() -> dict[str, Path]:
    """The plans that come with seatfmu, by name (the file's stem): the
    package's plans/ once installed, the checkout's top-level plans/ in a
    source checkout."""
    from ..locations import plans_dir

    return {p.stem: p for p in sorted(plans_dir().glob("*.toml"))}


def resolve_plan(plan) -> Path:
    """A plan argument as a file: an existing path, else the name of a
    shipped plan (with or without .toml). Raises PlanError (one line, listing
    the shipped names) for anything else."""
    path = Path(plan)
    if path.is_file():
        return path
    shipped = shipped_plans()
    name = path.name[:-len(".toml")] if path.name.endswith(".toml") else path.name
    if path.name == str(plan) and name in shipped:
        return shipped[name]
    what = "not a plan file" if path.exists() else "no such plan file"
    raise PlanError(f"{plan}: {what}, nor a shipped plan (shipped: {', '.join(shipped) or 'none'})")


def load_plan(path) -> Plan:
    """Read and check a plan file; raises PlanError (one line) on any problem."""
    path = Path(path).resolve()
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise PlanError(f"{path}: cannot read the plan: {exc.strerror}") from None
    data = parse_toml(raw, path, PlanError, "plan")
    text = raw.decode("utf-8")
    try:
        return _plan(data, path, raw, text)
    except PlanError as exc:
        raise PlanError(f"{path}: {exc}") from None


def _plan(data: dict, path: Path, raw: bytes, text: str) -> Plan:
    base = path.parent
    _unknown(data, _TOP_KEYS, "plan")
    title = _string(data["title"], "title") if "title" in data else path.stem
    fmu = _fmu_spec(_table(data.get("fmu", {}), "[fmu]"), base, "[fmu]")
    raw_loads = data.get("load", [{"name": "as is", "parameters": {}}])
    if not isinstance(raw_loads, list) or not raw_loads:
        raise PlanError("[[load]]: expected an array of tables")
    loads = []
    for i, ld in enumerate(raw_loads):
        w = f"[[load]] {i + 1}"
        ld = _table(ld, w)
        _unknown(ld, _LOAD_KEYS, w)
        if "name" not in ld:
            raise PlanError(f"{w}: missing key 'name'")
        name = _string(ld["name"], f"{w}.name")
        if any(x.name == name for x in loads):
            raise PlanError(f"{w}.name: a second load named {name!r}")
        params = _parameters(ld.get("parameters", {}), f"load {name!r}.parameters")
        if "body" in ld:  # a person, as a body model: the driver preset's parameters, then the load's own
            params = {**_body(ld["body"], base, f"load {name!r}.body"), **params}
        loads.append(Load(name, params, str(ld.get("description", "")), body=ld.get("body")))
    raw_tests = data.get("test")
    if not isinstance(raw_tests, list) or not raw_tests:
        raise PlanError("no [[test]]: a plan needs at least one test")
    tests, runs, names = [], 0, set()
    for i, t in enumerate(raw_tests):
        test = _test(t, i, tuple(loads), base, f"[[test]] {i + 1}")
        if test.name in names:
            raise PlanError(f"test {test.name!r}: a second test with this name")
        names.add(test.name)
        tests.append(test)
        runs += _runs(test)
        if runs > ranges.MAX_RUNS:  # the work, bounded before any test runs (and before the rest is read)
            raise PlanError(f"plan: {len(raw_tests)} tests make more than {ranges.MAX_RUNS} FMU runs ({runs} in the "
                            f"first {i + 1}: a sine run per load and frequency, a record per load and repeat); "
                            "split the plan")
    rtol = 0.02
    if "regression" in data:
        reg = _table(data["regression"], "[regression]")
        _unknown(reg, _REGRESSION_KEYS, "[regression]")
        if "rtol" in reg:
            rtol = _number(reg["rtol"], "[regression].rtol", positive=True)
    return Plan(path=path, title=title, fmu=fmu, loads=tuple(loads), tests=tuple(tests), regression_rtol=rtol,
                sha256=hashlib.sha256(raw).hexdigest(), text=text)
