"""The FMU's parameters as the model description states them.

modelDescription.xml is the one source of every parameter's name, type,
start value, bounds and, for the coded Integer parameters (``driver``,
``damper_mount``), the meaning of each code (written in the description as
``Codes: 1 = rigid (...), 2 = one_dof (...)``). Nothing here repeats that
list; rules the XML cannot state (``m0 > 0`` strictly, ``MH > beta`` with the
variable-angle mount, ...) live once, in the FMU's C core, and
:func:`check` asks the FMU itself.
"""

from __future__ import annotations

import difflib
import math
import re
from functools import lru_cache
from pathlib import Path

from ..errors import UsageError

_CODE = re.compile(r"(\d+) = (\w+)")
LISTING = "seatfmu params"  # the command that lists every parameter of this project's FMU


class ParameterError(UsageError, ValueError):
    """A parameter name or value the FMU does not accept; the message names it."""


@lru_cache(maxsize=None)
def _description(path: str):
    from fmpy import read_model_description

    return read_model_description(path)


def model_description(fmu=None):
    """The model description of ``fmu`` (a path), else of this project's FMU:
    the checkout's modelDescription.xml, or the one inside the installed FMU
    (read without building or loading anything)."""
    return _description(_own_description() if fmu is None else _path_key(fmu))


@lru_cache(maxsize=64)
def _path_key(fmu) -> str:  # a str or Path, hashable: no path parsing at every conversion
    return str(Path(fmu))


@lru_cache(maxsize=None)
def _own_description() -> str:
    # asked for at every parameter conversion: where it is does not change while the process runs
    from ..locations import CHECKOUT, FMU_NAME, PACKAGE_DIR, in_checkout

    return str(CHECKOUT / "modelDescription.xml" if in_checkout() else PACKAGE_DIR / FMU_NAME)


def close_names(name: str, known) -> list[str]:
    """Up to three of the names ``known`` closest to ``name`` (spelling, case
    ignored), best first: ``close_names("c1a", variables()) == ["C1A", "C1", "C1B"]``."""
    by_lower: dict[str, str] = {}
    for k in known:
        by_lower.setdefault(str(k).lower(), str(k))
    found = difflib.get_close_matches(str(name).lower(), list(by_lower), n=3, cutoff=0.6)
    return [by_lower[m] for m in found]


def unknown_hint(name: str, known, listing: str | None = LISTING) -> str:
    """What to say after "unknown parameter": the closest names and where the
    full list is, e.g. "did you mean K1 or K1A? (seatfmu params lists every
    parameter)"; ``listing`` None for another FMU (``seatfmu params`` lists
    only this project's). Callers append it after "; "."""
    close = close_names(name, known)
    guess = ""
    if close:
        guess = "did you mean " + (close[0] if len(close) == 1 else f"{', '.join(close[:-1])} or {close[-1]}") + "?"
    if not listing:
        return guess
    where = f"{listing} lists every parameter"
    return f"{guess} ({where})" if guess else where


def unknown_parameter(name: str, fmu=None) -> ParameterError:
    """The error for a name that is not a parameter of the FMU: one line with
    the closest names, never the whole list."""
    hint = unknown_hint(name, variables(fmu), LISTING if fmu is None else None)
    return ParameterError(f"unknown parameter {name!r}" + (f"; {hint}" if hint else ""))


def variables(fmu=None) -> dict:
    """Every parameter (causality ``parameter``) by name, in XML order."""
    return _parameters(model_description(fmu))


@lru_cache(maxsize=None)
def _parameters(md) -> dict:  # md: one cached description object, hashed by identity
    return {v.name: v for v in md.modelVariables if v.causality == "parameter"}


@lru_cache(maxsize=None)
def _codes(name: str, description: str) -> dict[str, int]:
    found = {label: int(code) for code, label in _CODE.findall(description.partition("Codes:")[2])}
    if not found:
        raise ParameterError(f"{name} has no codes in its description")
    return found


# The integer types of FMI 2.0 and of FMI 3.0 (SeatSuspension-fmi3.fmu's Int32).
INTEGER_TYPES = ("Integer", "Enumeration", "Int32")


def codes(name: str, fmu=None) -> dict[str, int]:
    """Code of each named choice of a coded Integer parameter, e.g.
    ``codes("driver") == {"rigid": 1, "one_dof": 2, "two_dof": 3, "body_tree": 4}``."""
    v = variables(fmu).get(name)
    if v is None or "Codes:" not in (v.description or ""):
        raise ParameterError(f"{name} is not a coded parameter of the FMU")
    return _codes(name, v.description)


def code_name(name: str, value, fmu=None) -> str:
    """The name of a code (``code_name("driver", 3) == "two_dof"``); a name is returned as it is."""
    table = codes(name, fmu)
    if isinstance(value, str) and value in table:
        return value
    for label, code in table.items():
        if code == value:
            return label
    raise ParameterError(f"{name} must be one of {_choices(table)}, not {value!r}")


def _choices(table: dict[str, int]) -> str:
    return ", ".join(f"{c} ({n})" for n, c in table.items())


def defaults(fmu=None) -> dict:
    """Start value of every parameter (Integer parameters as int)."""
    return dict(_defaults(model_description(fmu)))


@lru_cache(maxsize=None)
def _defaults(md) -> dict:  # md: one cached description object, hashed by identity; callers copy
    return {name: int(v.start) if v.type in INTEGER_TYPES else float(v.start) for name, v in _parameters(md).items()}


def bounds(name: str, fmu=None) -> tuple[float, float]:
    """``(min, max)`` of a parameter from the model description (-inf / inf where none is stated)."""
    v = variables(fmu).get(name)
    if v is None:
        raise unknown_parameter(name, fmu)
    lo = -math.inf if v.min is None else float(v.min)
    hi = math.inf if v.max is None else float(v.max)
    return lo, hi


@lru_cache(maxsize=4096)
def _spec(name: str, fmu):
    """(variable, lo, hi) of a parameter, or None: looked up once (convert is
    called for every parameter of every set the linearisation solves)."""
    v = variables(fmu).get(name)
    return None if v is None else (v, *bounds(name, fmu))


def convert(name: str, value, fmu=None):
    """One value as the FMU takes it: float for Real, int for Integer (a
    coded parameter also by its name). Checks type, finiteness and the XML
    bounds; raises ParameterError naming the parameter and value."""
    try:
        spec = _spec(name, fmu)
    except TypeError:  # an unhashable fmu argument
        spec = _spec.__wrapped__(name, fmu)
    if spec is None:
        raise unknown_parameter(name, fmu)
    v, lo, hi = spec
    if v.type not in INTEGER_TYPES and type(value) is float and math.isfinite(value):
        if not lo <= value <= hi:  # the common case first: a finite float for a Real
            raise ParameterError(f"{name} = {value!r} is outside [{lo:g}, {hi:g}] (modelDescription.xml)")
        return value
    if v.type in INTEGER_TYPES:
        if isinstance(value, str) and "Codes:" in (v.description or "") and not value.strip().isdigit():
            # (a code by its name; its number, e.g. from --set damper_model=3, is checked below)
            table = codes(name, fmu)
            if value not in table:
                raise ParameterError(f"{name} must be one of {_choices(table)}, not {value!r}")
            value = table[value]
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise ParameterError(f"{name} = {value!r} is not an integer") from None
        if not (math.isfinite(number) and number == int(number)):
            raise ParameterError(f"{name} = {value!r} is not an integer")
        out = int(number)
    else:
        try:
            out = float(value)
        except (TypeError, ValueError):
            raise ParameterError(f"{name} = {value!r} is not a number") from None
        if not math.isfinite(out):
            raise ParameterError(f"{name} = {value!r} must be finite")
    if not lo <= out <= hi:
        raise ParameterError(f"{name} = {value!r} is outside [{lo:g}, {hi:g}] (modelDescription.xml)")
    return out


def describe(values: dict | None = None, fmu=None) -> list[dict]:
    """One row per parameter, in XML order: ``name``, ``type``, ``unit``
    ("" where none), ``value`` (``values``' or the start value), ``start``,
    ``min`` and ``max`` (None where the XML states none) and ``description``."""
    values = values or {}
    rows = []
    for name, v in variables(fmu).items():
        integer = v.type in ("Integer", "Enumeration")
        number = int if integer else float
        rows.append({"name": name, "type": v.type, "unit": getattr(v, "unit", None) or "",
                     "value": values.get(name, number(v.start)), "start": number(v.start),
                     "min": None if v.min is None else number(v.min), "max": None if v.max is None else number(v.max),
                     "description": v.description or ""})
    return rows


def resolve(params: dict, fmu=None, complete: bool = True) -> dict:
    """A parameter set as the FMU takes it (see :func:`convert`); with
    ``complete`` the start values fill in every parameter not given."""
    out = defaults(fmu) if complete else {}
    for name, value in params.items():
        out[name] = convert(name, value, fmu)
    return out


# The body-model parameters each `driver` code reads (modelDescription.xml: 1 rigid, 2 one_dof,
# 3 two_dof, 4 body_tree); every other parameter is read whatever the driver.
_BODY_PARAMETERS = {1: (), 2: ("m1", "K1", "C1"), 3: ("m1", "m2", "K1", "C1", "K2", "C2"),
                    4: ("body_count", "contact_k", "contact_c")}
_TREE = ("body_mass_", "body_parent_", "body_k_", "body_c_")


def unused(params: dict) -> set:
    """The parameters of ``params`` this project's FMU does not read for
    its ``driver``: the other drivers' body parameters and, in a body tree,
    the masses above ``body_count``."""
    driver = params.get("driver")
    if driver not in _BODY_PARAMETERS:
        return set()
    used = set(_BODY_PARAMETERS[driver])
    every = {n for names in _BODY_PARAMETERS.values() for n in names}
    out = {n for n in params if n in every and n not in used}
    count = int(params.get("body_count", 0)) if driver == 4 else 0
    for name in params:
        prefix = next((t for t in _TREE if name.startswith(t)), None)
        if prefix is not None and name[len(prefix):].isdigit() and int(name[len(prefix):]) > count:
            out.add(name)
    return out


def unit(name: str, fmu=None) -> str:
    """The unit of a parameter as the model description declares it ("" for none)."""
    v = variables(fmu).get(name)
    if v is None:
        return ""
    return v.unit or (v.declaredType.unit if getattr(v, "declaredType", None) is not None else None) or ""


REAL_TYPES = ("Real", "Float64")  # FMI 2.0 and FMI 3.0 names of a real parameter


def parse_free(texts) -> dict[str, tuple[float, float] | None]:
    """Free parameters as written ``NAME[=lo:hi],...`` (a text or several):
    {name: (lo, hi), or None where no bounds are given}, in the order given.
    The syntax only; :func:`check_free` judges them against the FMU."""
    free: dict = {}
    for item in (v.strip() for text in ([texts] if isinstance(texts, str) else texts) for v in str(text).split(",")):
        if not item:
            continue
        name, sep, span = item.partition("=")
        name = name.strip()
        lo, colon, hi = span.partition(":")
        try:
            bounds_given = (float(lo), float(hi)) if sep else None
        except ValueError:
            colon = ""
        if not name or (sep and not colon):
            raise ParameterError(f"{item!r}: expects NAME or NAME=lo:hi (e.g. K1A=2000:10000)", value=item)
        if name in free:
            raise ParameterError(f"{name}: given twice", key=name)
        free[name] = bounds_given
    if not free:
        raise ParameterError("give the free parameters, e.g. K1A,C1A,FCD or K1A=2000:10000")
    return free


def check_free(free: dict, fmu=None) -> dict[str, tuple[float, float] | None]:
    """``free`` ({name: (lo, hi) or None}) checked against the model
    description (``fmu``: another seat FMU's file): each a Real parameter,
    its bounds finite, lo < hi, within the parameter's min and max."""
    known = variables(fmu)
    out = {}
    for name, given in free.items():
        if name not in known:
            raise ParameterError(f"{name}: not a parameter of the FMU; {unknown_hint(name, known)}", key=name)
        if known[name].type not in REAL_TYPES:
            raise ParameterError(f"{name}: only Real parameters can be free, {name} is {known[name].type}", key=name)
        if given is None:
            out[name] = None
            continue
        lo, hi = (float(v) for v in given)
        where = f"{name}={lo:g}:{hi:g}"
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise ParameterError(f"{where}: bounds must be finite", key=name)
        if lo >= hi:
            raise ParameterError(f"{where}: need lo < hi", key=name)
        mlo, mhi = bounds(name, fmu)
        if lo < mlo or hi > mhi:
            raise ParameterError(f"{where}: outside the model's range [{mlo:g}, {mhi:g}] (modelDescription.xml)",
                                 key=name)
        out[name] = (lo, hi)
    return out
