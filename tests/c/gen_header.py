"""Writes fmi_driver_generated.h, everything the C driver knows about the FMU's
interface, from the two files that state it:

- the FMU's modelDescription.xml (as an importer reads it): GUID, log
  categories, a VR_<name> define per variable, the outputs with their type and
  whether ModelStructure declares them dependent on an input;
- tests/fmi2_states.json: the FMI 2.0 functions and the states each is
  allowed in.

The driver includes only this header and the FMI 2.0 headers, never the
FMU's own generated variables.h, so it sees the FMU as a tool does.

    python gen_header.py MODEL_DESCRIPTION.xml STATES.json OUT.h
"""

from __future__ import annotations

import json
import re
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

# The driver's bring_to() reaches these states, in this order (bit k of a mask = state k).
DRIVER_STATES = ["instantiated", "initializationMode", "stepComplete", "stepFailed", "terminated", "error"]
TYPE_LETTER = {"Real": "R", "Integer": "I", "Enumeration": "I", "Boolean": "B"}


def fail(msg: str) -> None:
    sys.exit(f"gen_header.py: {msg}")


def c_string(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def interface_lines(md_path: Path) -> list[str]:
    root = ET.parse(md_path).getroot()
    guid = root.get("guid")
    if not guid:
        fail(f"{md_path}: no guid attribute")
    variables = root.findall("ModelVariables/ScalarVariable")
    lines = [f"#define MD_GUID {c_string(guid)}", ""]
    for v in variables:
        name = v.get("name")
        if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name):
            fail(f"{md_path}: variable name {name!r} is not a C identifier")
        kind = next(iter(v)).tag
        lines.append(f"#define VR_{name} {int(v.get('valueReference'))}u /* {kind}, {v.get('causality', 'local')} */")
    cats = [c.get("name") for c in root.findall("LogCategories/Category")]
    lines += ["", f"#define MD_N_LOG_CATEGORIES {len(cats)}",
              "#define MD_LOG_CATEGORIES(X) " + " ".join(f"X({c_string(c)})" for c in cats), ""]

    # ModelStructure/Outputs: index (1-based into ModelVariables) and dependencies;
    # no dependencies attribute means "depends on every known", FMI 2.0 section 2.2.8.
    inputs = {i + 1 for i, v in enumerate(variables) if v.get("causality") == "input"}
    unknowns = root.findall("ModelStructure/Outputs/Unknown")
    outputs = []
    for u in unknowns:
        v = variables[int(u.get("index")) - 1]
        deps = u.get("dependencies")
        feedthrough = deps is None or bool(inputs & {int(d) for d in deps.split()})
        kind = next(iter(v)).tag
        if kind not in TYPE_LETTER:
            fail(f"{md_path}: output {v.get('name')} is a {kind}; the driver reads Real, Integer and Boolean outputs")
        outputs.append((v.get("name"), int(v.get("valueReference")), TYPE_LETTER[kind], int(feedthrough)))
    declared = {v.get("name") for v in variables if v.get("causality") == "output"}
    if {o[0] for o in outputs} != declared:
        fail(f"{md_path}: ModelStructure/Outputs does not list exactly the outputs")
    lines += ["/* The outputs in ModelStructure order: X(name, value reference, type R/I/B, "
              "dependent on an input) */",
              f"#define MD_N_OUTPUTS {len(outputs)}",
              "#define MD_OUTPUTS(X) \\"]
    lines += [f"    X({c_string(n)}, {vr}u, '{t}', {f}) \\" for n, vr, t, f in outputs]
    lines += ["", ""]
    return lines


def states_lines(json_path: Path) -> list[str]:
    table = json.loads(json_path.read_text())
    if table["states"] != DRIVER_STATES:
        fail(f"{json_path}: states must be {DRIVER_STATES} (the driver's bring_to() reaches these)")
    bit = {s: 1 << k for k, s in enumerate(table["states"])}

    def mask(states) -> int:
        if states is None:
            return -1
        unknown = set(states) - set(bit)
        if unknown:
            fail(f"{json_path}: unknown states {sorted(unknown)}")
        return sum(bit[s] for s in set(states))

    lines = [f"#define FMI2_N_STATES {len(table['states'])}",
             "#define FMI2_STATES(X) " + " ".join(f"X({c_string(s)})" for s in table["states"]),
             "/* X(function without the fmi2 prefix, FMI 2.0 state mask, this FMU's state mask);",
             " * bit k = states[k], -1 = called without an instance */",
             "#define FMI2_FUNCTIONS(X) \\"]
    for name, entry in table["functions"].items():
        if not name.startswith("fmi2"):
            fail(f"{json_path}: {name} does not start with fmi2")
        fmi = mask(entry["fmi"])
        fmu = mask(entry["fmu"]) if "fmu" in entry else fmi
        lines.append(f"    X({name[4:]}, {fmi}, {fmu}) \\")
    lines += ["", ""]
    return lines


def main(argv: list[str]) -> int:
    if len(argv) != 3:
        fail("usage: gen_header.py MODEL_DESCRIPTION.xml STATES.json OUT.h")
    md_path, json_path, out = Path(argv[0]), Path(argv[1]), Path(argv[2])
    lines = [f"/* Generated by tests/c/gen_header.py from {md_path.name} and {json_path.name}: do not edit. */",
             "#ifndef FMI_DRIVER_GENERATED_H", "#define FMI_DRIVER_GENERATED_H", ""]
    lines += interface_lines(md_path) + states_lines(json_path) + ["#endif"]
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
