"""SSP 1.0 parameter files (System Structure Parameter Values, ``.ssv``).

A parameter set is a plain ``{name: value}`` dict of FMU parameters. The
file gives each parameter as ``ssv:Real`` (with its unit) or ``ssv:Integer``,
as the FMU's model description types it; reading checks every entry against
the model description (known name, type, unit, a finite number within the
stated bounds) and refuses a bad one with an :class:`SSVError` that names
the file and the parameter. Any SSP 1.0 tool (and the schema) reads these
files; the FMU itself ships them in its ``resources/``.
"""

from __future__ import annotations

import math
from pathlib import Path

from lxml import etree

from ..errors import UsageError
from .parameters import ParameterError, convert, model_description, variables

SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
_BASE_UNITS = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")


class SSVError(UsageError, ValueError):
    """A parameter file that cannot be used; the message names the file (and the parameter)."""


def read(path, fmu=None) -> dict:
    """The parameter set of an ``.ssv`` file, values as the FMU takes them
    (float for Real, int for Integer), in file order."""
    path = Path(path)
    try:
        root = etree.parse(str(path), etree.XMLParser(resolve_entities=False, no_network=True)).getroot()
    except OSError as exc:
        raise SSVError(f"{path}: cannot read: {exc}") from None
    except etree.XMLSyntaxError as exc:
        raise SSVError(f"{path}: not an XML file: {exc}") from None
    if root.tag != f"{{{SSV}}}ParameterSet":
        raise SSVError(f"{path}: not an SSP 1.0 parameter file: the root element is {root.tag!r}, "
                       f"expected ParameterSet in namespace {SSV}")
    known = variables(fmu)
    out: dict = {}
    for entry in root.iterfind(f"{{{SSV}}}Parameters/{{{SSV}}}Parameter"):
        name = entry.get("name")
        where = f"{path}: parameter {name!r}"
        if name not in known:
            raise SSVError(f"{where}: not a parameter of the FMU")
        if name in out:
            raise SSVError(f"{where}: given twice")
        values = [c for c in entry if isinstance(c.tag, str) and etree.QName(c).localname != "Annotations"]
        want = "Integer" if known[name].type in ("Integer", "Enumeration") else "Real"
        if len(values) != 1 or values[0].tag != f"{{{SSV}}}{want}":
            got = ", ".join(etree.QName(c).localname for c in values) or "no value"
            raise SSVError(f"{where}: the FMU's parameter is {want}, the file gives {got} (use ssv:{want})")
        text = values[0].get("value")
        unit, fmu_unit = values[0].get("unit"), getattr(known[name], "unit", None)
        if unit is not None and unit != fmu_unit:
            raise SSVError(f"{where}: unit {unit!r}, the FMU's is {fmu_unit!r} (no conversion is made)")
        try:
            number = float(text)
        except (TypeError, ValueError):
            raise SSVError(f"{where}: value {text!r} is not a number") from None
        try:
            whole = want == "Integer" and math.isfinite(number) and number.is_integer()
            out[name] = convert(name, int(number) if whole else number, fmu)
        except ParameterError as exc:
            raise SSVError(f"{path}: {exc}") from None
    return out


def write(path, params: dict, name: str, description: str = "", sources: dict[str, str] | None = None,
          fmu=None) -> Path:
    """Write ``params`` (every value checked as :func:`read` would) as an SSP
    1.0 parameter file; ``sources`` gives a parameter's description (where
    its value comes from). Real values are written exactly (shortest
    round-trip form), so reading the file gives the same floats back."""
    known = variables(fmu)
    sources = sources or {}
    root = etree.Element(f"{{{SSV}}}ParameterSet", nsmap={"ssv": SSV, "ssc": SSC})
    root.set("version", "1.0")
    root.set("name", name)
    if description:
        root.set("description", description)
    root.set("generationTool", "seatfmu")
    table = etree.SubElement(root, f"{{{SSV}}}Parameters")
    units = []
    for key, value in params.items():
        if key not in known:
            raise SSVError(f"{path}: parameter {key!r}: not a parameter of the FMU")
        try:
            value = convert(key, value, fmu)
        except ParameterError as exc:
            raise SSVError(f"{path}: {exc}") from None
        entry = etree.SubElement(table, f"{{{SSV}}}Parameter", name=key)
        if key in sources:
            entry.set("description", sources[key])
        if isinstance(value, int):
            etree.SubElement(entry, f"{{{SSV}}}Integer", value=str(value))
        else:
            real = etree.SubElement(entry, f"{{{SSV}}}Real", value=repr(float(value)))
            unit = getattr(known[key], "unit", None)
            if unit:
                real.set("unit", unit)
                if unit not in units:
                    units.append(unit)
    if units:
        defined = {u.name: u for u in model_description(fmu).unitDefinitions}
        unit_table = etree.SubElement(root, f"{{{SSV}}}Units")
        for unit in units:
            element = etree.SubElement(unit_table, f"{{{SSC}}}Unit", name=unit)
            base = etree.SubElement(element, f"{{{SSC}}}BaseUnit")
            bu = defined[unit].baseUnit if unit in defined else None
            for k in _BASE_UNITS:
                exponent = getattr(bu, k, 0) if bu is not None else 0
                if exponent:
                    base.set(k, str(exponent))
            for k, neutral in (("factor", 1.0), ("offset", 0.0)):
                v = getattr(bu, k, neutral) if bu is not None else neutral
                if v != neutral and math.isfinite(v):
                    base.set(k, repr(float(v)))
    path = Path(path)
    path.write_bytes(etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True))
    return path
