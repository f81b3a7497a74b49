"""Build build/SeatSuspension.fmu (FMI 2.0) and build/SeatSuspension-fmi3.fmu (FMI 3.0) from modelDescription.xml and fmu_src/.

modelDescription.xml is the one source of the interface: this script
validates it against the FMI 2.0 schema shipped in fmpy and generates from it,
into the FMU's sources/ (never into fmu_src/, never edited by hand):

* variables.h: GUID, value references (VR_<name>), log categories;
* parameters.h: the parameter struct (one field per parameter, named as in
  the XML, start values as the defaults), the output struct, and the codes of
  the coded Integer parameters (parsed from "Codes: 1 = rigid (...), ..." in
  their descriptions);
* variable_table.h: value reference -> type, causality, variability, the FMI
  states in which it may be set, min/max, and where its value lives.

It then compiles the C sources the XML lists in <SourceFiles> (the one list
of them: fmu_src/CMakeLists.txt reads it from the XML too) with the system C
compiler and zips the FMU with its binaries, its sources (compilable elsewhere
by fmpy.build.build_platform_binary or CMake), the parameter presets
(seatfmu/fmu/presets/*.ssv) in resources/ and the HTML documentation page
(fmu_src/documentation.html filled in from the XML).

    python build_fmu.py [--out DIR] [--cc CC] [--win64-cc CC] [--aarch64-cc CC]

Where x86_64-w64-mingw32-gcc (Debian: mingw-w64) is installed, the FMU also
carries binaries/win64, cross-compiled; where aarch64-linux-gnu-gcc (Debian:
gcc-aarch64-linux-gnu) is, the FMI 3.0 FMU carries binaries/aarch64-linux.

The FMI 3.0 FMU comes from the same core: its modelDescription.xml is
generated from the FMI 2.0 one (fmi3_model_description), its sources are
<SourceFiles> with fmi3_cosim.c for fmi2_cosim.c (listed in its
sources/buildDescription.xml), and its binaries go to x86_64-linux and
x86_64-windows (and aarch64-linux).
"""

from __future__ import annotations

import argparse
import importlib.util
import html
import os
import re
import shutil
import string
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent
MODEL_DESCRIPTION = ROOT / "modelDescription.xml"
SOURCE_DIR = ROOT / "fmu_src"
PRESET_DIR = ROOT / "seatfmu" / "fmu" / "presets"
MODEL_IDENTIFIER = "SeatSuspension"
GENERATED_HEADERS = ["variables.h", "parameters.h", "variable_table.h"]
FMI2_HEADERS = ["fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h"]
FMI3_HEADERS = ["fmi3Functions.h", "fmi3FunctionTypes.h", "fmi3PlatformTypes.h"]
FMI_HEADERS = {2: FMI2_HEADERS, 3: FMI3_HEADERS}
API_FILES = {2: "fmi2_cosim.c", 3: "fmi3_cosim.c"}  # the thin FMI API file of each build
# FMI 2.0 and 3.0 names of the binaries' platform folders
PLATFORM_DIRS = {2: {"linux64": "linux64", "win64": "win64"}, 3: {"linux64": "x86_64-linux", "win64": "x86_64-windows"}}
MINGW_CC = "x86_64-w64-mingw32-gcc"  # Debian package mingw-w64
# FMI 3.0 names 64-bit ARM Linux; FMI 2.0 does not (its linux64 holds the
# x86-64 library), so only the FMI 3.0 FMU carries it (docs/architecture.md).
AARCH64_PLATFORM = "aarch64-linux"
AARCH64_CC = "aarch64-linux-gnu-gcc"  # Debian package gcc-aarch64-linux-gnu
OLDEST_GLIBC = (2, 17)  # what the linux64 binary is built to need at most
# -ffp-contract=off: no fused multiply-add where the source has a multiply and
# an add (GCC contracts by default in its GNU dialects and wherever the target
# has FMA, e.g. aarch64 or -march=native), so that every build of the sources
# rounds as this one does. -std=c99 implies it; said here for every route.
CFLAGS = ["-std=c99", "-ffp-contract=off", "-O2", "-Wall", "-Wextra", "-Werror", "-pedantic", "-fPIC", "-fvisibility=hidden"]


class BuildError(RuntimeError):
    pass


def read_model_description(path: Path = MODEL_DESCRIPTION):
    """Parse and validate against the FMI 2.0 XSD; check our own invariants."""
    from fmpy.model_description import read_model_description as fmpy_read

    try:
        md = fmpy_read(str(path), validate=True)
    except Exception as exc:  # fmpy raises a plain Exception listing schema problems
        raise BuildError(f"{path.name} is not a valid FMI 2.0 model description: {exc}") from exc
    if md.fmiVersion != "2.0" or md.coSimulation is None:
        raise BuildError(f"{path.name} must describe an FMI 2.0 Co-Simulation FMU")
    if md.coSimulation.modelIdentifier != MODEL_IDENTIFIER:
        raise BuildError(f"modelIdentifier must be {MODEL_IDENTIFIER}")
    # One value-reference namespace for all types keeps the C switch statements unambiguous.
    seen: dict[int, str] = {}
    for v in md.modelVariables:
        if v.valueReference in seen:
            raise BuildError(f"value reference {v.valueReference} used by {seen[v.valueReference]} and {v.name}")
        seen[v.valueReference] = v.name
    check_inputs(md)
    for v in md.modelVariables:
        if v.type not in ("Real", "Integer", "Boolean"):
            raise BuildError(f"{v.name}: the C core has no {v.type} variables")
        if v.causality == "parameter" and v.start is None:
            raise BuildError(f"parameter {v.name} has no start value")
        if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", v.name):
            raise BuildError(f"{v.name!r} is not a C identifier")
        integer_codes(v)  # raises on a malformed "Codes:" list
    sources = c_sources(md)
    missing = [f for f in sources if not (SOURCE_DIR / f).is_file()]
    if missing:
        raise BuildError(f"<SourceFiles> lists {missing}, not in {SOURCE_DIR.name}/")
    listed = {u.variable.name for u in md.outputs}
    outputs = {v.name for v in md.modelVariables if v.causality == "output"}
    if listed != outputs:
        raise BuildError(f"ModelStructure/Outputs must list exactly the outputs; differs in {sorted(listed ^ outputs)}")
    return md


def check_inputs(md) -> None:
    """The C core's inputs: a_floor first, then the commands, all Real."""
    inputs = [v for v in md.modelVariables if v.causality == "input"]
    if not inputs or inputs[0].name != "a_floor" or any(v.type != "Real" for v in inputs):
        raise BuildError("the C core's inputs are Real, a_floor first; the model description declares "
                         f"{[(v.name, v.type) for v in inputs]}")
    if len(inputs) - 1 > COMMAND_INPUTS:
        raise BuildError(f"the C core holds {COMMAND_INPUTS} command inputs besides a_floor; the model description "
                         f"declares {[v.name for v in inputs[1:]]}")


# Where an input lives in the instance (fmu_values.c): 0 a_floor, 1 the FMI
# 3.0 a_floor_rate, 2.. the command inputs in their XML order.
COMMAND_INPUTS = 2  # Instance.command_in in fmu_instance.h


def input_slot(md, v) -> int:
    names = [u.name for u in md.modelVariables if u.causality == "input"]
    return 0 if v.name == "a_floor" else 1 + names.index(v.name)


TIME_VALUE_REFERENCE = 999  # FMI 3.0's independent variable `time`: a new value reference (0 is a_floor)
# FMI 3.0 Co-Simulation has no input derivatives: the FMI 3.0 FMU takes the
# slope of a_floor over the coming step as an input of its own (0, its
# start, holds a_floor over the step as an importer that knows nothing of it
# expects). The FMI 2.0 FMU takes it through fmi2SetRealInputDerivatives.
RATE_VALUE_REFERENCE = 998
RATE_NAME = "a_floor_rate"
RATE_DESCRIPTION = ("Slope of a_floor over the coming communication step, from the step's start (FMI 3.0 has no "
                    "input derivatives): a_floor(t) = a_floor + a_floor_rate (t - t_step); 0 holds a_floor over "
                    "the step. Kept until set again")
FMI3_TYPES = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}
# What the FMI 3.0 build implements and tests (tests/fmu/test_fmi3*.py); the
# rest of <CoSimulation> is carried over from the FMI 2.0 description.
FMI3_COSIMULATION = {
    "canHandleVariableCommunicationStepSize": "true",
    "canGetAndSetFMUState": "true",
    "canSerializeFMUState": "true",
    "providesDirectionalDerivatives": "false",
    "providesAdjointDerivatives": "false",
    "hasEventMode": "false",
    "mightReturnEarlyFromDoStep": "true",
    "canReturnEarlyAfterIntermediateUpdate": "false",
    "providesIntermediateUpdate": "true",
}


def fmi3_sources(md) -> list[str]:
    """The FMI 3.0 build's C sources: the XML's <SourceFiles> with the FMI
    2.0 API file fmi2_cosim.c replaced by fmi3_cosim.c over the same core."""
    return ["fmi3_cosim.c" if f == "fmi2_cosim.c" else f for f in c_sources(md)]


def fmi3_model_description(path: Path = MODEL_DESCRIPTION) -> str:
    """The FMI 3.0 modelDescription.xml, generated from the hand-written FMI
    2.0 one: the same names, value references, units, starts, bounds and
    descriptions in FMI 3.0's typed elements, instantiationToken = the GUID,
    the independent variable `time` on TIME_VALUE_REFERENCE, and the model
    structure by value reference."""
    import xml.etree.ElementTree as ET

    src = ET.parse(path).getroot()
    root = ET.Element("fmiModelDescription")
    for key, value in src.attrib.items():
        if key == "fmiVersion":
            value = "3.0"
        elif key == "guid":
            key = "instantiationToken"
        elif key == "numberOfEventIndicators":
            continue
        root.set(key, value)
    cs_src = src.find("CoSimulation")
    cs = ET.SubElement(root, "CoSimulation")
    for key in ("modelIdentifier", "needsExecutionTool", "canBeInstantiatedOnlyOncePerProcess"):
        cs.set(key, cs_src.get(key))
    for key, value in FMI3_COSIMULATION.items():
        cs.set(key, value)
    units = src.find("UnitDefinitions")
    if units is not None:
        if not any(u.get("name") == "s" for u in units):
            ET.SubElement(ET.SubElement(units, "Unit", name="s"), "BaseUnit", s="1")
        root.append(units)
    for tag in ("LogCategories", "DefaultExperiment"):
        if src.find(tag) is not None:
            root.append(src.find(tag))
    variables = ET.SubElement(root, "ModelVariables")
    ET.SubElement(variables, "Float64", name="time", valueReference=str(TIME_VALUE_REFERENCE),
                  causality="independent", variability="continuous", unit="s",
                  description="Simulation time (FMI 3.0's independent variable)")
    vr_of_index = {}
    for i, sv in enumerate(src.find("ModelVariables").findall("ScalarVariable"), start=1):
        vr_of_index[str(i)] = sv.get("valueReference")
        (typed,) = list(sv)
        attrs = {k: sv.get(k) for k in ("name", "valueReference", "causality", "variability", "initial", "description")
                 if sv.get(k) is not None}
        attrs.update(typed.attrib)
        if sv.get("causality") == "output":
            attrs["intermediateUpdate"] = "true"  # what fmi3Get* may read in intermediate update mode
        ET.SubElement(variables, FMI3_TYPES[typed.tag], attrs)
        if sv.get("name") == "a_floor":
            ET.SubElement(variables, "Float64", name=RATE_NAME, valueReference=str(RATE_VALUE_REFERENCE),
                          causality="input", variability="continuous", description=RATE_DESCRIPTION,
                          unit="m/s3", start="0")
    if not any(u.get("name") == "m/s3" for u in root.find("UnitDefinitions")):
        ET.SubElement(ET.SubElement(root.find("UnitDefinitions"), "Unit", name="m/s3"), "BaseUnit", m="1", s="-3")
    structure = ET.SubElement(root, "ModelStructure")
    src_structure = src.find("ModelStructure")
    for group, tag in (("Outputs", "Output"), ("InitialUnknowns", "InitialUnknown")):
        for u in src_structure.findall(f"{group}/Unknown"):
            attrs = {"valueReference": vr_of_index[u.get("index")]}
            if u.get("dependencies") is not None:
                attrs["dependencies"] = " ".join(vr_of_index[i] for i in u.get("dependencies").split())
            if u.get("dependenciesKind") is not None:
                # FMI 3.0 has no "dependent" for a continuous input: "dependent" is its general kind too
                attrs["dependenciesKind"] = u.get("dependenciesKind")
            ET.SubElement(structure, tag, attrs)
    ET.indent(root, "  ")
    header = ("<!-- Generated by build_fmu.py from the FMI 2.0 modelDescription.xml, the one source of the\n"
              "     interface: do not edit. -->\n")
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + header + ET.tostring(root, encoding="unicode") + "\n"


def generate_header(md, path: Path) -> None:
    """Write variables.h: GUID, value references, log categories."""
    lines = [
        "/* Generated by build_fmu.py from modelDescription.xml: do not edit. */",
        "#ifndef SEAT_VARIABLES_H",
        "#define SEAT_VARIABLES_H",
        "",
        f'#define MODEL_GUID "{md.guid}"',
        "",
    ]
    for v in md.modelVariables:
        lines.append(f"#define VR_{v.name} {v.valueReference}u /* {v.type}, {v.causality} */")
    cats = [c.name if hasattr(c, "name") else c for c in md.logCategories]
    lines += ["", "enum {"]
    lines += [f"    LOG_{name} = {i}," for i, name in enumerate(cats)]
    lines += [f"    N_LOG_CATEGORIES = {len(cats)}", "};", ""]
    lines.append("static const char *const LOG_CATEGORY_NAMES[N_LOG_CATEGORIES] = {")
    lines += [f'    "{name}",' for name in cats]
    lines += ["};", "", "#endif", ""]
    path.write_text("\n".join(lines))


def c_sources(md) -> list[str]:
    """The FMU's C sources: the XML's <SourceFiles>, the one list of them."""
    return [f for b in md.buildConfigurations for fs in b.sourceFileSets for f in fs.sourceFiles]


_CODES = re.compile(r"Codes:\s*(.*)$", re.S)
_CODE = re.compile(r"(-?\d+)\s*=\s*([A-Za-z_][A-Za-z0-9_]*)\s*\(")


def integer_codes(v) -> list[tuple[int, str]]:
    """The codes of a coded Integer parameter, from "Codes: 1 = rigid (...),
    2 = one_dof (...)" in its description; [] if it has none."""
    m = _CODES.search(v.description or "")
    if not m:
        return []
    codes = [(int(c), name) for c, name in _CODE.findall(m.group(1))]
    if v.type != "Integer" or not codes:
        raise BuildError(f"{v.name}: a 'Codes:' list needs an Integer and the form 'Codes: 1 = name (...), ...'")
    values = [c for c, _ in codes]
    if v.min is None or v.max is None or values != list(range(int(v.min), int(v.max) + 1)):
        raise BuildError(f"{v.name}: codes {values} must be min..max = {v.min}..{v.max}, in order")
    return codes


def _c_double(x) -> str:
    r = repr(float(x))
    return r if ("." in r or "e" in r or "inf" in r or "nan" in r) else r + ".0"


def _c_string(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


GENERATED = "/* Generated by build_fmu.py from modelDescription.xml: do not edit. */"


def generate_parameters_header(md, path: Path) -> None:
    """parameters.h: ModelParams (the parameters), ModelOutputs (outputs and
    calculated parameters), their defaults, and the Integer codes."""
    params = [v for v in md.modelVariables if v.causality == "parameter"]
    outputs = [v for v in md.modelVariables if v.causality in ("output", "calculatedParameter")]
    ctype = {"Real": "double", "Integer": "int", "Boolean": "int"}
    lines = [GENERATED, "#ifndef SEAT_PARAMETERS_H", "#define SEAT_PARAMETERS_H", ""]
    for v in params:
        for code, name in integer_codes(v):
            lines.append(f"#define {v.name.upper()}_{name.upper()} {code}")
    lines += ["", "/* Every parameter of modelDescription.xml, named as there. */", "typedef struct {"]
    lines += [f"    {ctype[v.type]} {v.name}; /* {v.unit or v.type} */" for v in params]
    lines += ["} ModelParams;", "", "/* The start values of modelDescription.xml. */", "#define MODEL_PARAMS_DEFAULTS { \\"]
    for v in params:
        value = _c_double(v.start) if v.type == "Real" else str(int(v.start))
        lines.append(f"    {value}, /* {v.name} */ \\")
    lines += ["}", "", "/* Every output and calculated parameter, named as in modelDescription.xml. */", "typedef struct {"]
    lines += [f"    {ctype[v.type]} {v.name};" for v in outputs]
    lines += ["} ModelOutputs;", ""]
    n_real = sum(v.type == "Real" for v in params)
    lines += [f"#define N_REAL_PARAMETERS {n_real}", f"#define N_INTEGER_PARAMETERS {len(params) - n_real}", "",
              "#endif", ""]
    path.write_text("\n".join(lines))


def generate_variable_table(md, path: Path, fmi_version: int = 2) -> None:
    """variable_table.h: one VarInfo (fmu_vars.h) per variable, and the
    lookup from value reference to table row. Included by fmu_vars.c only.
    The FMI 3.0 build's table has FMI 3.0's `time` too."""
    # FMI 2.0 co-simulation: which states allow fmi2Set (section 4.2.4): a
    # fixed parameter before initialisation ends; inputs and tunable
    # parameters also while stepping.
    masks = {"fixed": "ST_INSTANTIATED | ST_INIT", "tunable": "ST_INSTANTIATED | ST_INIT | ST_STEP"}
    rows = []
    for v in md.modelVariables:
        if v.causality == "parameter":
            where = f"offsetof(ModelParams, {v.name})"
            mask = masks[v.variability]
        elif v.causality == "input":
            where, mask = str(input_slot(md, v)), masks["tunable"]  # input_slot: which input
        else:
            where, mask = f"offsetof(ModelOutputs, {v.name})", "0"
        codes = integer_codes(v)
        code_text = _c_string(", ".join(f"{c} ({n})" for c, n in codes)) if codes else "NULL"
        has_min, has_max = v.min is not None, v.max is not None
        rows.append(
            f"    {{{v.valueReference}u, {_c_string(v.name)}, {_c_string(v.unit or '')}, VT_{v.type.upper()}, "
            f"VC_{v.causality.upper()}, VV_{v.variability.upper()}, {where}, {mask}, "
            f"{int(has_min)}, {int(has_max)}, {_c_double(v.min) if has_min else '0.0'}, "
            f"{_c_double(v.max) if has_max else '0.0'}, {code_text}}},"
        )
    vrs = [v.valueReference for v in md.modelVariables]
    if fmi_version == 3:
        rows.append(f'    {{{TIME_VALUE_REFERENCE}u, "time", "s", VT_REAL, VC_INDEPENDENT, VV_CONTINUOUS, 0, 0, '
                    '0, 0, 0.0, 0.0, NULL},')
        # an input at offset 1: the slope of a_floor (fmu_vars.c)
        rows.append(f'    {{{RATE_VALUE_REFERENCE}u, "{RATE_NAME}", "m/s3", VT_REAL, VC_INPUT, VV_CONTINUOUS, 1, '
                    f'{masks["tunable"]}, 0, 0, 0.0, 0.0, NULL}},')
        vrs += [TIME_VALUE_REFERENCE, RATE_VALUE_REFERENCE]
    max_vr = max(vrs)
    index = [-1] * (max_vr + 1)
    for i, vr in enumerate(vrs):
        index[vr] = i
    lines = [GENERATED, "#ifndef SEAT_VARIABLE_TABLE_H", "#define SEAT_VARIABLE_TABLE_H", "",
             "/* vr, name, unit, type, causality, variability, where the value lives (offset into",
             " * ModelParams or ModelOutputs; the input lives in the instance), FMI states that allow",
             " * fmi2Set, has min, has max, min, max, Integer codes. */",
             f"#define N_VARIABLES {len(rows)}", "static const VarInfo VARIABLES[N_VARIABLES] = {", *rows, "};", "",
             f"#define MAX_VALUE_REFERENCE {max_vr}u",
             "/* Row of VARIABLES for each value reference; -1 where there is none. */",
             "static const short VARIABLE_ROW[MAX_VALUE_REFERENCE + 1] = {"]
    for k in range(0, len(index), 16):
        lines.append("    " + ", ".join(str(i) for i in index[k:k + 16]) + ",")
    lines += ["};", "", "#endif", ""]
    path.write_text("\n".join(lines))


def generate_sources(md, sources: Path, fmi_version: int = 2) -> None:
    generate_header(md, sources / "variables.h")
    generate_parameters_header(md, sources / "parameters.h")
    generate_variable_table(md, sources / "variable_table.h", fmi_version)


def fmi3_build_description(md) -> str:
    """sources/buildDescription.xml of the FMI 3.0 FMU (FMI 3.0's list of
    the C sources, which the FMI 2.0 description keeps in <SourceFiles>)."""
    files = "\n".join(f'      <SourceFile name="{f}"/>' for f in fmi3_sources(md))
    return ('<?xml version="1.0" encoding="UTF-8"?>\n'
            '<!-- Generated by build_fmu.py from modelDescription.xml\'s <SourceFiles>: do not edit. -->\n'
            '<fmiBuildDescription fmiVersion="3.0">\n'
            f'  <BuildConfiguration modelIdentifier="{MODEL_IDENTIFIER}">\n'
            '    <SourceFileSet language="C99">\n'
            f"{files}\n"
            '    </SourceFileSet>\n'
            '  </BuildConfiguration>\n'
            '</fmiBuildDescription>\n')


def fmi2_header_dir() -> Path:
    """The standard FMI 2.0 and 3.0 headers, as shipped inside fmpy."""
    import fmpy

    d = Path(fmpy.__file__).parent / "c-code"
    missing = [h for h in FMI2_HEADERS + FMI3_HEADERS if not (d / h).exists()]
    if missing:
        raise BuildError(f"fmpy does not ship {missing} in {d}")
    return d


def default_cc() -> str:
    cc = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if not cc:
        raise BuildError("no C compiler found (install gcc, or set CC)")
    return cc


def compile_library(source_dir: Path, include_dirs: list[Path], output: Path, sources: list[str],
                    cc: str | None = None, platform: str | None = None) -> None:
    """Compile the shared library for ``platform`` (an FMI platform name;
    default: this machine's). linux64 and aarch64-linux strip the symbol
    table (an importer needs only the dynamic one); the libm functions it calls (sqrt, fmin,
    fmax, frexp, ldexp: exact, so the same on every CPU) are all as old as
    x86-64 glibc (2.2.5); win64 (mingw-w64) links its
    runtime statically, so the DLL imports only KERNEL32.dll and msvcrt.dll."""
    import fmpy

    platform = platform or fmpy.platform
    cc = cc or default_cc()
    cmd = [cc, *CFLAGS, "-shared"]
    if platform == "win64":
        cmd = [c for c in cmd if c not in ("-fPIC", "-fvisibility=hidden")]  # PE exports only dllexport
        link = ["-static", "-static-libgcc", "-s", "-Wl,--no-undefined"]
    else:
        link = ["-Wl,-z,defs", "-lm", "-pthread"]  # the handle registry's mutex
    if platform in ("linux64", AARCH64_PLATFORM):
        link += ["-s"]
    cmd += [f"-I{d}" for d in include_dirs]
    cmd += [str(source_dir / s) for s in sources]
    cmd += ["-o", str(output), *link]
    result = subprocess.run(cmd, capture_output=True, text=True)
    if result.returncode != 0:
        raise BuildError(f"C compilation for {platform} failed:\n" + " ".join(cmd) + "\n" + result.stdout
                         + result.stderr)


_GLIBC_VERSION = re.compile(rb"(?<=\0)GLIBC_(\d+)\.(\d+)(?:\.(\d+))?(?=\0)")


def glibc_needed(library: Path) -> tuple[int, ...] | None:
    """The newest GLIBC_x.y symbol version a Linux library requires, None if
    it names none: the version names the dynamic linker checks are the
    NUL-terminated "GLIBC_x.y" strings of its dynamic string table (read
    here without binutils; tests/c/test_platforms.py checks it against
    objdump -T)."""
    found = [tuple(int(g) for g in m.groups() if g is not None) for m in _GLIBC_VERSION.finditer(library.read_bytes())]
    return max(found) if found else None


def _variable_rows(md) -> str:
    rows = []
    for v in md.modelVariables:
        start = "" if v.start is None else v.start
        codes = dict(integer_codes(v))
        if codes:
            start = f"{start} ({codes[int(start)]})"
        rows.append(
            "<tr>"
            + "".join(
                f"<td>{html.escape(str(x))}</td>"
                for x in (v.name, v.causality, v.type, v.unit or "", start, v.valueReference, v.description or "")
            )
            + "</tr>"
        )
    return "\n".join(rows)


def _codes_text(md, name: str) -> str:
    v = next(v for v in md.modelVariables if v.name == name)
    return ", ".join(f"{c} = {html.escape(n)}" for c, n in integer_codes(v))


def _platforms_text(platforms: dict[str, str]) -> str:
    return "; ".join(f"<code>binaries/{html.escape(p)}</code> ({html.escape(what)})" for p, what in platforms.items())


def write_documentation(md, path: Path, platforms: dict[str, str], fmi_version: int = 2) -> None:
    """documentation/index.html: fmu_src/documentation.html with the
    description, the codes and the variable table from the XML, and the
    binaries the FMU carries (``platforms``: name -> what it needs)."""
    page = string.Template((SOURCE_DIR / "documentation.html").read_text()).substitute(
        platforms=_platforms_text(platforms),
        fmi_version=f"{fmi_version}.0",
        description=html.escape(md.description or ""),
        version=html.escape(md.version or ""),
        guid=html.escape(md.guid),
        driver_codes=_codes_text(md, "driver"),
        damper_mount_codes=_codes_text(md, "damper_mount"),
        damper_model_codes=_codes_text(md, "damper_model"),
        variable_rows=_variable_rows(md) + ("" if fmi_version == 2 else "\n" + "\n".join(
            "<tr>" + "".join(f"<td>{html.escape(str(x))}</td>" for x in row) + "</tr>"
            for row in (("a_floor_rate", "input", "Float64", "m/s3", 0, RATE_VALUE_REFERENCE, RATE_DESCRIPTION),
                        ("time", "independent", "Float64", "s", "", TIME_VALUE_REFERENCE,
                         "Simulation time (FMI 3.0's independent variable)")))),
    )
    path.write_text(page)


FMI3_FMU_NAME = f"{MODEL_IDENTIFIER}-fmi3.fmu"

# FMI-LS-REF: files related to the FMU, listed in a manifest under extra/
LS_REF_DIR = "extra/org.fmi-standard.fmi-ls-ref"
LS_REF_VERSION = "1.0.0-alpha.1"
LS_REF_DESCRIPTION = "Layered Standard providing information on related files included in an FMU."
# The reference runs: the model description's start values, 2 s at 2 ms with
# a_floor held over each step; the floor input as a function of t.
REFERENCE_STEP = 2e-3
REFERENCE_DURATION = 2.0
REFERENCE_TOLERANCE = "1e-6"  # stated in the manifest: the FMU's default rtol, of each output's range


def reference_inputs():
    """name -> (what it is, t, a_floor) of the reference runs: a 2 Hz sine
    of 8 m/s2 and a random floor (normal, 6 m/s2 RMS, held over 50 ms, seed
    1); both reach the bump stops with the default seat."""
    import numpy as np

    t = np.arange(int(round(REFERENCE_DURATION / REFERENCE_STEP)) + 1) * REFERENCE_STEP
    per = int(round(0.05 / REFERENCE_STEP))
    levels = np.random.default_rng(1).normal(0.0, 6.0, len(t) // per + 1)
    return {"sine": ("a 2 Hz floor sine of 8 m/s2 amplitude", t, 8.0 * np.sin(2 * np.pi * 2.0 * t)),
            "random": ("a random floor, 6 m/s2 RMS, held over 50 ms blocks", t, np.repeat(levels, per)[:len(t)])}


def _csv(names, columns) -> str:
    lines = [",".join(names)]
    lines += [",".join(repr(float(x)) for x in row) for row in zip(*columns)]
    return "\n".join(lines) + "\n"


def reference_results(fmu_path: Path) -> dict[str, str]:
    """FMI-LS-REF files (name -> text) of the reference runs of the built FMU
    on this machine: each input and the expected outputs as CSV, and the
    manifest listing them with the tolerance."""
    from fmpy import simulate_fmu

    files, related = {}, []
    for name, (what, t, a) in reference_inputs().items():
        import numpy as np

        # the command inputs at their start (0), as an importer without them leaves them
        signal = np.array([(ti, ai, 0.0, 0.0) for ti, ai in zip(t, a)],
                          dtype=[("time", float), ("a_floor", float), ("damper_command", float),
                                 ("actuator_force", float)])
        result = simulate_fmu(str(fmu_path), stop_time=float(t[-1]), output_interval=REFERENCE_STEP, input=signal)
        stem = f"{MODEL_IDENTIFIER}_{name}"
        files[f"{stem}_in.csv"] = _csv(["time", "a_floor"], [t, a])
        files[f"{stem}_out.csv"] = _csv(result.dtype.names, [result[n].astype(float) for n in result.dtype.names])
        related += [
            f'  <Related type="text/csv" source="{stem}_in.csv" role="testcase" description="Input of the {name} '
            f'reference run: {what}, sampled every {REFERENCE_STEP * 1e3:g} ms over {REFERENCE_DURATION:g} s"/>',
            f'  <Related type="text/csv" source="{stem}_out.csv" role="result" description="Expected outputs of '
            f"the {name} reference run: the start values of modelDescription.xml, communication step "
            f"{REFERENCE_STEP * 1e3:g} ms, a_floor from {stem}_in.csv held over each step; an importer reproduces "
            f'them within {REFERENCE_TOLERANCE} of each output\'s range"/>',
        ]
    files["fmi-ls-manifest.xml"] = (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        "<fmiReferences\n"
        '    xmlns:fmi-ls="http://fmi-standard.org/fmi-ls-manifest"\n'
        '    fmi-ls:fmi-ls-name="org.fmi-standard.fmi-ls-ref"\n'
        f'    fmi-ls:fmi-ls-version="{LS_REF_VERSION}"\n'
        f'    fmi-ls:fmi-ls-description="{LS_REF_DESCRIPTION}">\n' + "\n".join(related) + "\n</fmiReferences>\n")
    return files


def add_reference_results(fmu_paths, files: dict[str, str]) -> None:
    for path in fmu_paths:
        with zipfile.ZipFile(path, "a", zipfile.ZIP_DEFLATED) as zf:
            for name, text in files.items():
                zf.writestr(f"{LS_REF_DIR}/{name}", text)


def build(out_dir: Path | str = ROOT / "build", cc: str | None = None, quiet: bool = False,
          win64_cc: str | None = None, aarch64_cc: str | None = None) -> Path:
    """Build the FMI 2.0 FMU and, beside it, the FMI 3.0 one
    (SeatSuspension-fmi3.fmu) from the same core; return the FMI 2.0 one's
    path. Besides this machine's binary, a Linux or macOS machine
    cross-compiles the Windows one with ``win64_cc`` (default:
    $SEATFMU_MINGW_CC or x86_64-w64-mingw32-gcc on the PATH; "" for none),
    saying so in one line on stderr when there is none; the FMI 3.0 one
    also carries aarch64-linux, cross-compiled with ``aarch64_cc``
    (aarch64_compiler)."""
    import fmpy

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    md = read_model_description()
    unlisted = sorted({f.name for f in SOURCE_DIR.glob("*.c")} - set(c_sources(md)) - set(API_FILES.values()))
    if unlisted:
        raise BuildError(f"{unlisted} in {SOURCE_DIR.name}/ are not in the XML's <SourceFiles>")
    if win64_cc is None:
        win64_cc = os.environ.get("SEATFMU_MINGW_CC", shutil.which(MINGW_CC) or "")
    if not win64_cc and fmpy.platform != "win64":
        print(f"build_fmu.py: no {MINGW_CC} (Debian package mingw-w64): "
              f"the FMUs carry binaries for {fmpy.platform} only, no win64", file=sys.stderr)
    aarch64_cc = aarch64_compiler(aarch64_cc)
    fmu_path = out_dir / f"{MODEL_IDENTIFIER}.fmu"
    built = []
    paths = (fmu_path, out_dir / FMI3_FMU_NAME)
    for version, path in zip((2, 3), paths):
        built.append(f"{path} ({', '.join(_build_one(md, version, path, cc, win64_cc, aarch64_cc))})")
    # the reference results, run on this machine's binary (the same numbers
    # from both FMUs), into both
    add_reference_results(paths, reference_results(fmu_path))
    built.append(str(build_controller(out_dir, cc, win64_cc)))
    built.append(str(build_floor(out_dir, cc, win64_cc)))
    if not quiet:
        print("built " + "; ".join(built))
    return fmu_path


def _build_one(md, version: int, fmu_path: Path, cc: str | None, win64_cc: str, aarch64_cc: str = "") -> list[str]:
    """Stage, compile and zip the FMI ``version`` FMU; return its platforms."""
    import fmpy

    sources_list = c_sources(md) if version == 2 else fmi3_sources(md)
    other_api = API_FILES[5 - version]
    with tempfile.TemporaryDirectory() as tmp:
        stage = Path(tmp) / "fmu"
        sources = stage / "sources"
        docs = stage / "documentation"
        resources = stage / "resources"
        for d in (sources, docs, resources):
            d.mkdir(parents=True)
        if version == 2:
            shutil.copy(MODEL_DESCRIPTION, stage / "modelDescription.xml")
        else:
            (stage / "modelDescription.xml").write_text(fmi3_model_description())
            (sources / "buildDescription.xml").write_text(fmi3_build_description(md))
        # Every hand-written file of fmu_src/ ships (but the other FMI
        # version's API file): the listed .c files, their headers and the
        # CMakeLists.txt that reads the same list.
        for f in sorted(SOURCE_DIR.iterdir()):
            if f.is_file() and (f.suffix in (".c", ".h") or f.name == "CMakeLists.txt") and f.name != other_api:
                if f.name in GENERATED_HEADERS:
                    raise BuildError(f"{SOURCE_DIR.name}/{f.name} is generated: remove it from {SOURCE_DIR.name}/")
                shutil.copy(f, sources / f.name)
        for name in FMI_HEADERS[version]:
            shutil.copy(fmi2_header_dir() / name, sources / name)
        generate_sources(md, sources, version)
        for preset in sorted(PRESET_DIR.glob("*.ssv")):
            shutil.copy(preset, resources / preset.name)
        platforms: dict[str, str] = {}
        dirs = PLATFORM_DIRS[version]
        here = fmpy.platform_tuple if version == 3 else dirs.get(fmpy.platform, fmpy.platform)
        library = stage / "binaries" / here / f"{MODEL_IDENTIFIER}{fmpy.sharedLibraryExtension}"
        library.parent.mkdir(parents=True)
        compile_library(sources, [sources], library, sources_list, cc)
        platforms[here] = "this build machine's platform"
        if fmpy.platform.startswith("linux"):
            glibc = glibc_needed(library)
            if fmpy.platform == "linux64" and glibc and glibc > OLDEST_GLIBC:
                print(f"build_fmu.py: warning: {library.name} needs glibc {'.'.join(map(str, glibc))}, "
                      f"newer than the intended {'.'.join(map(str, OLDEST_GLIBC))}", file=sys.stderr)
            arch = {"x86_64": "x86-64", "aarch64": "64-bit ARM (aarch64)"}.get(fmpy.architecture, fmpy.platform)
            platforms[here] = (f"{arch} Linux, glibc {'.'.join(map(str, glibc))} or newer"
                               if glibc else f"{arch} Linux")
        if fmpy.platform != "win64" and win64_cc:
            dll = stage / "binaries" / dirs["win64"] / f"{MODEL_IDENTIFIER}.dll"
            dll.parent.mkdir(parents=True)
            compile_library(sources, [sources], dll, sources_list, win64_cc, platform="win64")
            platforms[dirs["win64"]] = "64-bit Windows; imports only KERNEL32.dll and msvcrt.dll"
        if version == 3 and aarch64_cc:
            platforms[AARCH64_PLATFORM] = build_aarch64(sources, stage / "binaries", sources_list, aarch64_cc)
        write_documentation(md, docs / "index.html", platforms, version)
        zip_fmu(stage, Path(tmp) / fmu_path.name, fmu_path)
    return list(platforms)


def zip_fmu(stage: Path, tmp_fmu: Path, fmu_path: Path) -> None:
    """Zip the staged FMU tree (its files in sorted order) at ``tmp_fmu``, then
    move it over ``fmu_path`` in one step: the target is the old FMU or the whole new one."""
    with zipfile.ZipFile(tmp_fmu, "w", zipfile.ZIP_DEFLATED) as zf:
        for f in sorted(stage.rglob("*")):
            if f.is_file():
                zf.write(f, f.relative_to(stage).as_posix())
    shutil.move(str(tmp_fmu), fmu_path)


def aarch64_compiler(aarch64_cc: str | None) -> str:
    """The cross compiler for the FMI 3.0 FMU's aarch64-linux binary:
    ``aarch64_cc``, else $SEATFMU_AARCH64_CC, else aarch64-linux-gnu-gcc on
    the PATH; "" for none: silently when told "", in one line on stderr when
    none is found. "" on an aarch64 machine, whose own build is that binary."""
    import fmpy

    if fmpy.platform_tuple == AARCH64_PLATFORM:
        return ""
    if aarch64_cc is None:
        aarch64_cc = os.environ.get("SEATFMU_AARCH64_CC", shutil.which(AARCH64_CC) or "")
        if not aarch64_cc:
            print(f"build_fmu.py: no {AARCH64_CC} (Debian package gcc-aarch64-linux-gnu): "
                  f"the FMI 3.0 FMU carries no {AARCH64_PLATFORM}", file=sys.stderr)
    return aarch64_cc


def build_aarch64(sources: Path, binaries: Path, sources_list: list[str], cc: str) -> str:
    """Cross-compile binaries/aarch64-linux/SeatSuspension.so; return what it
    needs (the newest glibc symbol version it binds, measured). The core
    calls only exact libm functions (sqrt, frexp, ldexp: no pow, whose
    aarch64 default version is 2.29), all as old as aarch64 glibc (2.17)."""
    library = binaries / AARCH64_PLATFORM / f"{MODEL_IDENTIFIER}.so"
    library.parent.mkdir(parents=True)
    compile_library(sources, [sources], library, sources_list, cc, platform=AARCH64_PLATFORM)
    glibc = glibc_needed(library)
    if glibc and glibc > OLDEST_GLIBC:
        print(f"build_fmu.py: warning: {AARCH64_PLATFORM}/{library.name} needs glibc "
              f"{'.'.join(map(str, glibc))}, newer than the intended {'.'.join(map(str, OLDEST_GLIBC))}",
              file=sys.stderr)
    return f"64-bit ARM (aarch64) Linux, glibc {'.'.join(map(str, glibc))} or newer" if glibc else "aarch64 Linux"


CONTROLLER_DIR = ROOT / "controller_src"
CONTROLLER_IDENTIFIER = "SeatController"
CONTROLLER_FMU_NAME = f"{CONTROLLER_IDENTIFIER}.fmu"


FLOOR_DIR = ROOT / "floor_src"
FLOOR_IDENTIFIER = "SeatFloor"
FLOOR_FMU_NAME = f"{FLOOR_IDENTIFIER}.fmu"


def build_controller(out_dir: Path | str = ROOT / "build", cc: str | None = None, win64_cc: str | None = None) -> Path:
    """Build SeatController.fmu (FMI 2.0 Co-Simulation) from controller_src/:
    its modelDescription.xml validated against the FMI 2.0 schema, the same
    generated headers (variables.h, parameters.h with the law codes) and the
    same compiler flags and platforms as SeatSuspension.fmu."""
    return build_small_fmu(CONTROLLER_DIR, CONTROLLER_IDENTIFIER, out_dir, cc, win64_cc)


def build_floor(out_dir: Path | str = ROOT / "build", cc: str | None = None, win64_cc: str | None = None) -> Path:
    """Build SeatFloor.fmu (the floor signal of an SSP package) from floor_src/, as build_controller builds."""
    return build_small_fmu(FLOOR_DIR, FLOOR_IDENTIFIER, out_dir, cc, win64_cc)


def build_small_fmu(source_dir: Path, identifier: str, out_dir: Path | str = ROOT / "build", cc: str | None = None,
                    win64_cc: str | None = None) -> Path:
    """Build ``identifier``.fmu (FMI 2.0 Co-Simulation, one C file or a few)
    from ``source_dir``: its modelDescription.xml validated, variables.h and
    parameters.h generated from it, this machine's binary and the win64 one."""
    import fmpy
    from fmpy.model_description import read_model_description as fmpy_read

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    xml = source_dir / "modelDescription.xml"
    where = f"{source_dir.name}/modelDescription.xml"
    try:
        md = fmpy_read(str(xml), validate=True)
    except Exception as exc:  # fmpy raises a plain Exception listing schema problems
        raise BuildError(f"{where} is not a valid FMI 2.0 model description: {exc}") from exc
    if md.coSimulation is None or md.coSimulation.modelIdentifier != identifier:
        raise BuildError(f"{where} must describe the Co-Simulation FMU {identifier}")
    for v in md.modelVariables:
        integer_codes(v)
    sources_list = c_sources(md)
    if win64_cc is None:
        win64_cc = os.environ.get("SEATFMU_MINGW_CC", shutil.which(MINGW_CC) or "")
    fmu_path = out_dir / f"{identifier}.fmu"
    with tempfile.TemporaryDirectory() as tmp:
        stage = Path(tmp) / "fmu"
        sources = stage / "sources"
        sources.mkdir(parents=True)
        shutil.copy(xml, stage / "modelDescription.xml")
        for f in sources_list:
            shutil.copy(source_dir / f, sources / f)
        for name in FMI2_HEADERS:
            shutil.copy(fmi2_header_dir() / name, sources / name)
        generate_header(md, sources / "variables.h")
        generate_parameters_header(md, sources / "parameters.h")
        here = PLATFORM_DIRS[2].get(fmpy.platform, fmpy.platform)
        library = stage / "binaries" / here / f"{identifier}{fmpy.sharedLibraryExtension}"
        library.parent.mkdir(parents=True)
        compile_library(sources, [sources], library, sources_list, cc)
        if fmpy.platform != "win64" and win64_cc:
            dll = stage / "binaries" / "win64" / f"{identifier}.dll"
            dll.parent.mkdir(parents=True)
            compile_library(sources, [sources], dll, sources_list, win64_cc, platform="win64")
        zip_fmu(stage, Path(tmp) / fmu_path.name, fmu_path)
    return fmu_path


def build_native_loop(target: Path) -> None:
    """The harness's native stepping loop beside the FMU in the package; a
    machine that cannot compile it keeps the (slower) Python loop."""
    spec = importlib.util.spec_from_file_location("seatfmu_native", ROOT / "seatfmu" / "fmu" / "native.py")
    native = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(native)
    try:
        native.compile_library(target / native.LIBRARY_NAME)
    except (RuntimeError, OSError) as exc:
        print(f"build_fmu.py: {exc}; the harness will step from Python", file=sys.stderr)


MANYLINUX_FLOOR = (2, 17)  # the oldest manylinux policy auditwheel knows (manylinux2014)


def wheel_binaries(root: Path) -> dict[str, bytes]:
    """The Linux binaries a built package tree under ``root`` carries: the
    native loop beside the FMU and the FMU's own binaries (inside its zip,
    where auditwheel does not look)."""
    found = {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.glob("seatfmu/_native_loop.so"))}
    for fmu in sorted(root.glob("seatfmu/Seat*.fmu")):  # the FMI 2.0 and 3.0 ones and the controller
        with zipfile.ZipFile(fmu) as zf:
            for name in zf.namelist():
                if name.startswith(("binaries/linux", "binaries/x86_64-linux")) and name.endswith(".so"):
                    found[f"{fmu.relative_to(root)}!{name}"] = zf.read(name)
    return found


def manylinux_tag(plat: str, root: Path) -> str:
    """``plat`` (e.g. linux_x86_64) as the manylinux tag its binaries under
    ``root`` allow: manylinux_X_Y for the newest GLIBC_X.Y symbol version any
    of them needs, at least 2.17. Not on a glibc Linux: ``plat`` unchanged."""
    import platform

    if not plat.startswith("linux_") or platform.libc_ver()[0] != "glibc":
        return plat
    need = MANYLINUX_FLOOR
    for data in wheel_binaries(root).values():
        for m in _GLIBC_VERSION.finditer(data):
            need = max(need, tuple(int(g) for g in m.groups() if g is not None)[:2])
    return f"manylinux_{need[0]}_{need[1]}_{plat[len('linux_'):]}"


try:  # setuptools hook: `pip install .` ships a freshly built FMU inside the package
    from setuptools.command.build_py import build_py as _build_py

    class BuildPy(_build_py):
        def run(self):
            super().run()
            target = Path(self.build_lib) / "seatfmu"
            target.mkdir(parents=True, exist_ok=True)
            build(out_dir=target, quiet=True)
            build_native_loop(target)
            # the plans, runnable by name (seatfmu.workflows.plan.resolve_plan)
            plans = target / "plans"
            plans.mkdir(exist_ok=True)
            for plan in sorted((ROOT / "plans").glob("*.toml")):
                shutil.copy(plan, plans / plan.name)

    try:
        from setuptools.command.bdist_wheel import bdist_wheel as _bdist_wheel
    except ImportError:  # setuptools < 70.1
        from wheel.bdist_wheel import bdist_wheel as _bdist_wheel

    class BdistWheel(_bdist_wheel):
        """The wheel carries native code (the stepping loop, a ctypes library
        rather than a CPython extension, and the FMU's binaries): it installs
        into platlib and is tagged py3-none-<platform>, manylinux on Linux,
        since its Python code runs on any Python 3."""

        def finalize_options(self):
            # setuptools installs a distribution without ext_modules into
            # purelib, where auditwheel refuses a native library
            self.distribution.has_ext_modules = lambda: True
            super().finalize_options()
            self.root_is_pure = False

        def get_tag(self):
            return ("py3", "none", manylinux_tag(super().get_tag()[2], Path(self.bdist_dir)))

except ImportError:  # building the FMU alone does not need setuptools
    pass


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(ROOT / "build"), help="output directory (default: build/)")
    parser.add_argument("--cc", default=None, help="C compiler (default: $CC, cc or gcc)")
    parser.add_argument("--win64-cc", default=None,
                        help=f"mingw-w64 compiler for binaries/win64 (default: $SEATFMU_MINGW_CC or {MINGW_CC}; "
                             "'' for none)")
    parser.add_argument("--aarch64-cc", default=None,
                        help=f"cross compiler for the FMI 3.0 FMU's binaries/{AARCH64_PLATFORM} (default: "
                             f"$SEATFMU_AARCH64_CC or {AARCH64_CC}; '' for none)")
    args = parser.parse_args(argv)
    try:
        build(args.out, args.cc, win64_cc=args.win64_cc, aarch64_cc=args.aarch64_cc)
    except BuildError as exc:
        print(f"build_fmu.py: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
