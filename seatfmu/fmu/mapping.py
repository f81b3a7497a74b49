"""Any seat FMU under the lab's names and SI units: the one road into the lab.

A *mapping* says which variable of an FMU plays which role (the floor
acceleration input; the seat acceleration, travel and suspension
acceleration outputs), the scale of each (FMU value x scale = SI value), its
parameters and an optional SSP parameter file. It is the ``[fmu]`` table of
a verification plan, or a small TOML file of the same keys
(``--mapping FILE.toml``)::

    path = "LinearSeat.fmu"              # optional: the FMU (else --fmu, else ours)
    floor_acceleration = "floor_acc_g"   # role = FMU variable name
    seat_acceleration = "body_acc"
    travel = "stroke"
    scale = { floor_acceleration = 9.80665 }
    parameters = { damping = 300.0 }
    parameter_file = "seat.ssv"

``map_fmu`` opens the model description, checks that every mapped variable
can play its role (type, causality, unit: :func:`check_unit`) and returns an
:class:`FMUMapping`, which :class:`seatfmu.fmu.SeatFMU` takes: the lab then
drives the FMU under its own names (``a_floor`` in; ``a_seat``,
``a_suspension``, ``travel``, ``travel_velocity``, ``stop_impacts`` out), in
SI units, with the discard retry and the native loop. Our own FMU is the
default mapping (:func:`own_mapping`), not a special case.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import UsageError
from ..textfiles import read_toml


# Roles of the FMU's variables, with the unit the lab works in. ``travel`` is
# the suspension's deflection: the displacement of the suspension top (the seat
# frame, whose acceleration is ``suspension_acceleration``) relative to the
# floor, positive up (extension), as ours (x1 = z1 - z0). The sweep takes the
# suspension transmissibility from it, 1 - w^2 X / A (seatfmu.lab.sweep), and
# from the suspension acceleration only for an FMU without one.
ROLES = {"floor_acceleration": "m/s2", "seat_acceleration": "m/s2", "travel": "m",
         "suspension_acceleration": "m/s2"}
DEFAULT_NAMES = {"floor_acceleration": "a_floor", "seat_acceleration": "a_seat", "travel": "travel",
                 "suspension_acceleration": "a_suspension"}
# the lab's name of each role (what seatfmu.lab reads)
LAB_NAMES = dict(DEFAULT_NAMES)
REQUIRED_ROLES = ("floor_acceleration", "seat_acceleration")
# what only our FMU offers; used when present
COUNTER, TRAVEL_VELOCITY = "stop_impacts", "travel_velocity"
MAPPING_KEYS = {"path", "parameters", "parameter_file", "scale", *ROLES}

# spellings of the two units the lab works in, for FMUs that name a unit without defining it
_UNIT_SPELLINGS = {"m/s2": {"m/s2", "m/s^2", "m.s-2", "m/s/s", "m/s²"}, "m": {"m"}}
_UNIT_BASE = {"m/s2": {"m": 1, "s": -2}, "m": {"m": 1}}
_EXPONENTS = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")
_REAL = ("Real", "Float64")


class MappingError(UsageError, ValueError):
    """A mapping, or the FMU it maps, that cannot be used; one line naming
    the file and the key, variable or value."""


# -- what the user writes -------------------------------------------------------

@dataclass(frozen=True)
class MappingSpec:
    """A mapping as written (a plan's ``[fmu]`` table, or a mapping file):
    the FMU, the variable of each role, scale factors, parameters."""

    path: Path | None = None  # None: the FMU given elsewhere (--fmu), else this project's
    names: dict = field(default_factory=lambda: dict(DEFAULT_NAMES))
    mapped: frozenset = frozenset()  # roles named explicitly (they must exist)
    scale: dict = field(default_factory=dict)
    parameters: dict = field(default_factory=dict)
    parameter_file: Path | None = None


def _string(value, where: str) -> str:
    if not isinstance(value, str) or not value.strip():
        raise MappingError(f"{where}: expected a non-empty string, got {value!r}")
    return value


def _file(value, base: Path, where: str) -> Path:
    path = (base / _string(value, where)).resolve()
    if not path.exists():
        raise MappingError(f"{where}: file not found: {path}")
    return path


def _table(value, where: str) -> dict:
    if not isinstance(value, dict):
        raise MappingError(f"{where}: expected a table, got {type(value).__name__}")
    return value


def _unknown(table: dict, allowed, where: str) -> None:
    extra = sorted(set(table) - set(allowed))
    if extra:
        raise MappingError(f"{where}: unknown key {extra[0]!r} (allowed: {', '.join(sorted(allowed))})")


def parse_mapping(table: dict, base: Path, where: str = "[fmu]") -> MappingSpec:
    """A mapping table (files relative to ``base``); MappingError naming ``where`` and the key."""
    table = _table(table, where)
    _unknown(table, MAPPING_KEYS, where)
    names, mapped = dict(DEFAULT_NAMES), set()
    for role in ROLES:
        if role in table:
            names[role] = _string(table[role], f"{where}.{role}")
            mapped.add(role)
    scale = {}
    if "scale" in table:
        st = _table(table["scale"], f"{where}.scale")
        _unknown(st, ROLES, f"{where}.scale")
        for k, v in st.items():
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or not v > 0:
                raise MappingError(f"{where}.scale.{k}: expected a positive number, got {v!r}")
            scale[k] = float(v)
    params = _table(table.get("parameters", {}), f"{where}.parameters")
    for name, v in params.items():
        if isinstance(v, bool) or not isinstance(v, (int, float, str)):
            raise MappingError(f"{where}.parameters: parameter {name!r} = {v!r} is not a number or a code name")
    return MappingSpec(
        path=_file(table["path"], base, f"{where}.path") if "path" in table else None,
        names=names, mapped=frozenset(mapped), scale=scale, parameters=dict(params),
        parameter_file=_file(table["parameter_file"], base, f"{where}.parameter_file")
        if "parameter_file" in table else None)


def read_mapping(path) -> MappingSpec:
    """A mapping file (TOML, the keys of a plan's ``[fmu]`` table)."""
    path = Path(path).resolve()
    data = read_toml(path, lambda message: MappingError(message, file=str(path)), "mapping")
    try:
        return parse_mapping(data, path.parent, "mapping")
    except MappingError as exc:
        raise MappingError(f"{path}: {exc}", file=str(path)) from None


# -- the FMU under the lab's names ---------------------------------------------------

@dataclass(frozen=True)
class FMUMapping:
    """Everything a worker needs to drive one FMU under the lab's names:
    the FMU file, the FMU variable of each role (None: the FMU has none),
    the scale of each (FMU value x scale = SI value), whether it takes
    input derivatives, its stop-impact counter and travel-velocity output if
    it has them, and whether it is our own FMU under its own names
    (``native``: every lab capability, our parameters)."""

    path: str
    names: dict  # role -> FMU variable name or None
    scale: dict  # role -> float
    input_derivatives: bool
    counter: str | None = None
    travel_velocity: str | None = None
    native: bool = False
    notes: tuple = ()  # what the mapping decided, for the reader (units, missing outputs)

    def has(self, role: str) -> bool:
        return self.names.get(role) is not None

    @property
    def provides(self) -> frozenset:
        """The lab outputs this FMU gives (a_floor is its input)."""
        out = {LAB_NAMES[r] for r in ROLES if r != "floor_acceleration" and self.has(r)}
        if self.counter:
            out.add("stop_impacts")
        if self.travel_velocity:
            out.add("travel_velocity")
        return frozenset(out)

    def variable(self, lab_name: str) -> tuple[str | None, float]:
        """(FMU variable, scale) of a lab name; (None, 1.0) when the FMU has none."""
        if lab_name == "stop_impacts":
            return self.counter, 1.0
        if lab_name == "travel_velocity":
            return self.travel_velocity, self.scale.get("travel", 1.0)
        role = next((r for r, n in LAB_NAMES.items() if n == lab_name), None)
        if role is None:
            return lab_name, 1.0  # any other variable by its own name
        return self.names.get(role), self.scale.get(role, 1.0)

    def at(self, path) -> "FMUMapping":
        """The same mapping on another copy of the FMU (e.g. an unzipped directory)."""
        from dataclasses import replace

        return replace(self, path=str(path))


def file_sha256(path) -> str:
    """SHA-256 of an FMU file (or of an unzipped FMU directory's files and names)."""
    path = Path(path)
    h = hashlib.sha256()
    files = [path] if path.is_file() else sorted(p for p in path.rglob("*") if p.is_file())
    for p in files:
        if path.is_dir():
            h.update(str(p.relative_to(path)).encode())
        h.update(p.read_bytes())
    return h.hexdigest()


def _unit_definition(md, unit: str):
    return next((u for u in md.unitDefinitions if u.name == unit), None)


def check_unit(md, variable, role: str, scale: float | None, where: str) -> tuple[float, str | None]:
    """The scale to apply to a mapped variable and a note for the reader.

    A declared unit is compared by its definition (UnitDefinitions base-unit
    exponents and factor) where the FMU gives one, else by its spelling.
    Refused: a different dimension; a unit other than the role's without a
    scale; a scale that contradicts the definition's factor."""
    want = ROLES[role]
    unit = variable.unit or (variable.declaredType.unit if variable.declaredType is not None else None)
    if not unit:
        if scale is not None:
            return scale, f"{variable.name} declares no unit; the plan's scale {scale:g} makes it {want}"
        return 1.0, f"{variable.name} declares no unit: taken as {want}"
    definition = _unit_definition(md, unit)
    base = definition.baseUnit if definition is not None else None
    if base is not None:
        exps = {k: int(getattr(base, k) or 0) for k in _EXPONENTS}
        wanted = {k: _UNIT_BASE[want].get(k, 0) for k in _EXPONENTS}
        if exps != wanted:
            raise MappingError(f"{where}: variable {variable.name!r} has unit {unit!r}, not of the dimension of {want}")
        if float(base.offset or 0.0) != 0.0:
            raise MappingError(f"{where}: variable {variable.name!r}: unit {unit!r} has an offset")
        factor = float(base.factor if base.factor is not None else 1.0)
        if factor == 1.0 and scale is None:
            return 1.0, None
        if scale is None:
            raise MappingError(f"{where}: variable {variable.name!r} is in {unit!r} ({factor:g} {want}): "
                               f"give [fmu.scale] {role} = {factor:g}")
        if abs(scale - factor) > 1e-3 * factor:
            raise MappingError(f"{where}: [fmu.scale] {role} = {scale:g} contradicts the unit definition of "
                               f"{unit!r} (factor {factor:g})")
        return scale, f"{variable.name} in {unit!r}, scaled by {scale:g} to {want}"
    if unit in _UNIT_SPELLINGS[want] and scale is None:
        return 1.0, None
    if scale is None:
        raise MappingError(f"{where}: variable {variable.name!r} has unit {unit!r}, not {want}: "
                           f"give a scale factor in [fmu.scale] {role}")
    return scale, f"{variable.name} in {unit!r} (no unit definition), scaled by {scale:g} to {want}"


def read_description(path):
    """The model description of an FMU file; MappingError for anything unreadable."""
    from fmpy import read_model_description

    path = Path(path)
    if not path.exists():
        raise MappingError(f"{path}: FMU not found", file=str(path))
    try:
        md = read_model_description(str(path))
    except Exception as exc:  # fmpy raises many kinds for a broken archive
        reason = " ".join(line.strip() for line in str(exc).splitlines() if line.strip()) or type(exc).__name__
        raise MappingError(f"{path}: not a readable FMU: {reason}", file=str(path)) from None
    if md.coSimulation is None or not (md.fmiVersion == "2.0" or md.fmiVersion.startswith("3")):
        raise MappingError(f"{path}: not an FMI 2.0 Co-Simulation FMU", file=str(path))
    return md


def map_fmu(spec: MappingSpec | None = None, fmu=None, md=None) -> FMUMapping:
    """The mapping of ``spec`` (default: ours) onto the FMU ``fmu`` (default:
    the spec's path, else this project's FMU), checked against its model
    description; MappingError for anything that makes it unusable."""
    from .slave import fmu_path

    spec = spec or MappingSpec()
    path = Path(fmu).resolve() if fmu is not None else spec.path or fmu_path()
    where = str(path)
    md = md or read_description(path)
    variables = {v.name: v for v in md.modelVariables}
    names, scales, notes = {}, {}, []
    for role in ROLES:
        name = spec.names[role]
        v = variables.get(name)
        if v is None:
            if role in REQUIRED_ROLES or role in spec.mapped:
                raise MappingError(f"{where}: the FMU has no variable {name!r} (the {role} role)")
            names[role] = None
            if role in spec.scale:
                raise MappingError(f"{where}: [fmu.scale] {role}: the FMU has no {role} variable {name!r}")
            if role == "suspension_acceleration" and names.get("travel"):
                notes.append(f"no {role} output ({name!r}): the suspension transmissibility is taken from the travel")
            else:
                notes.append(f"no {role} output ({name!r}): its metrics are not reported")
            continue
        if v.type not in _REAL:
            raise MappingError(f"{where}: variable {name!r} ({role}) is {v.type}, not Real")
        causality = "input" if role == "floor_acceleration" else "output"
        if v.causality != causality:
            raise MappingError(f"{where}: variable {name!r} ({role}) has causality {v.causality!r}, "
                               f"not {causality!r}")
        scales[role], note = check_unit(md, v, role, spec.scale.get(role), where)
        names[role] = name
        if note:
            notes.append(note)
    counter, tv = variables.get(COUNTER), variables.get(TRAVEL_VELOCITY)
    has_counter = counter is not None and counter.type in ("Integer", "Int32") and counter.causality == "output"
    has_tv = tv is not None and tv.type in _REAL and tv.causality == "output"
    # FMI 3.0 has no input derivatives: our FMI 3.0 FMU takes the slope as an input of its own (a_floor_rate)
    derivatives = ("a_floor_rate" in variables if md.fmiVersion.startswith("3")
                   else bool(getattr(md.coSimulation, "canInterpolateInputs", False)))
    if not derivatives:
        notes.append("the FMU does not declare canInterpolateInputs: the floor input is held over each step")
    params = {v.name for v in md.modelVariables if v.causality == "parameter"}
    native = (all(names[r] == DEFAULT_NAMES[r] for r in ROLES) and all(s == 1.0 for s in scales.values())
              and has_counter and has_tv and derivatives and {"beta", "m0", "Cc", "FCD"} <= params)
    return FMUMapping(path=str(path), names=names, scale=scales, input_derivatives=derivatives,
                      counter=COUNTER if has_counter and names["travel"] else None,
                      travel_velocity=TRAVEL_VELOCITY if has_tv and names["travel"] else None,
                      native=native, notes=tuple(notes))


def own_mapping(path=None) -> FMUMapping:
    """This project's FMU (``path``: a copy of it) under its own names: the default mapping."""
    return map_fmu(MappingSpec(), path)


def start_values(path) -> dict:
    """Every parameter's start value as the FMU declares it (Real as float, else int)."""
    from . import parameters

    out = {}
    for name, v in parameters.variables(str(path)).items():
        if v.start is None:
            continue
        if v.type in _REAL:
            out[name] = float(v.start)
        elif v.type in ("Integer", "Enumeration", "Int32"):
            out[name] = int(v.start)
        elif v.type == "Boolean":
            out[name] = 1 if str(v.start).lower() in ("true", "1") else 0
    return out


def convert_parameters(values: dict, path, where: str) -> dict:
    """Values for the FMU at ``path``, each checked and converted
    (seatfmu.fmu.parameters.convert); MappingError naming ``where``."""
    from . import parameters

    known = parameters.variables(str(path))
    own = {v.name for v in known.values() if v.causality == "parameter"}
    out = {}
    for name, value in values.items():
        if name not in own:
            hint = parameters.unknown_hint(name, own, None)
            raise MappingError(f"{where}: {name!r} is not a parameter of the FMU {Path(path).name}"
                               + (f"; {hint}" if hint else ""))
        try:
            out[name] = parameters.convert(name, value, str(path))
        except parameters.ParameterError as exc:
            raise MappingError(f"{where}: {exc}") from None
    return out


def parameter_set(spec: MappingSpec, mapping: FMUMapping, *layers) -> dict:
    """A foreign FMU's complete parameter set: its start values, the
    mapping's parameter file (read strictly against the FMU), its
    parameters, then each ``(where, values)`` of ``layers``."""
    values = start_values(mapping.path)
    if spec.parameter_file is not None:
        from . import ssv

        try:
            read = ssv.read(spec.parameter_file, fmu=mapping.path)
        except ssv.SSVError as exc:
            raise MappingError(f"[fmu] parameter_file: {exc}") from None
        values.update(convert_parameters(read, mapping.path, f"[fmu] parameter_file {spec.parameter_file.name}"))
    values.update(convert_parameters(spec.parameters, mapping.path, "[fmu] parameters"))
    for where, more in layers:
        values.update(convert_parameters(more, mapping.path, where))
    return values
