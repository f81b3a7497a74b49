"""The code's shape, as the architecture states it (docs/architecture.md):
the Python imports run one way, from higher layers to lower ones, with no
circle; no module imports another's private name (``_x``); the C files of
the FMU call each other without a circle either."""

from __future__ import annotations

import ast
import re
import subprocess
from pathlib import Path

import pytest

from conftest import ROOT, require_tool

PACKAGE = ROOT / "seatfmu"

# lowest first; a module may import its own layer and those below
LAYERS = [("seatfmu.errors", 0), ("seatfmu.locations", 0), ("seatfmu.textfiles", 0), ("seatfmu.results", 1), ("seatfmu.fmu", 2),
          ("seatfmu.report_html", 5), ("seatfmu.report", 3), ("seatfmu.lab", 4), ("seatfmu.analysis", 5),
          ("seatfmu.workflows", 6), ("seatfmu.pytest_plugin", 7), ("seatfmu.cli", 7)]


def layer(module: str) -> int | None:
    if module == "seatfmu":  # the package's namespace (its names are imported lazily, on first use)
        return None
    return next(rank for prefix, rank in LAYERS if module == prefix or module.startswith(prefix + "."))


def modules() -> dict[str, Path]:
    return {".".join(p.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__"): p
            for p in sorted(PACKAGE.rglob("*.py"))}


def _is_main_block(node) -> bool:
    """``if __name__ == "__main__":``: a module run as a program (``python -m``), never imported."""
    test = node.test if isinstance(node, ast.If) else None
    return (isinstance(test, ast.Compare) and isinstance(test.left, ast.Name) and test.left.id == "__name__"
            and len(test.comparators) == 1 and isinstance(test.comparators[0], ast.Constant)
            and test.comparators[0].value == "__main__")


def walk(tree):
    """ast.walk, without the ``if __name__ == "__main__":`` blocks: what runs
    when a module is imported (a library module's program entry, such as
    ``python -m seatfmu.workflows.verify`` calling the CLI, is no import)."""
    todo = [tree]
    while todo:
        node = todo.pop()
        yield node
        todo += [child for child in ast.iter_child_nodes(node) if not _is_main_block(child)]


def imports(module: str, path: Path, known: dict) -> list[tuple[str, str | None]]:
    """(imported module, imported name or None) for every import anywhere in
    the file, function-level imports included."""
    package = module.split(".") if path.name == "__init__.py" else module.split(".")[:-1]
    found = []
    for node in walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            base = package[:len(package) - node.level + 1] if node.level else []
            target = ".".join(base + ([node.module] if node.module else [])) if node.level else node.module
            if not target or not target.startswith("seatfmu"):
                continue
            for alias in node.names:
                full = f"{target}.{alias.name}"
                found.append((full, None) if full in known else (target, alias.name))
        elif isinstance(node, ast.Import):
            found += [(a.name, None) for a in node.names if a.name.startswith("seatfmu")]
    return found


def graph() -> dict[str, set[str]]:
    known = modules()
    return {m: {t for t, _ in imports(m, p, known) if t in known and t != m} for m, p in known.items()}


def cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one node (Tarjan)."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(edges[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(sorted(component))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return out


def test_the_checks_see_a_circle_and_an_upward_import():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    program = ast.parse("import seatfmu.a\ndef f():\n    import seatfmu.b\nif __name__ == '__main__':\n"
                        "    import seatfmu.c\n")
    found = sorted(a.name for n in walk(program) if isinstance(n, ast.Import) for a in n.names)
    assert found == ["seatfmu.a", "seatfmu.b"]
    edges = graph()
    assert "seatfmu.fmu" in edges["seatfmu.lab.sweep"] and "seatfmu.lab.excitation" in edges["seatfmu.lab.sweep"]
    assert layer("seatfmu.cli") > layer("seatfmu.workflows.verify") > layer("seatfmu.lab.sweep") > \
           layer("seatfmu.fmu.slave")


def test_python_imports_have_no_circle():
    assert cycles(graph()) == []


def test_no_module_imports_from_a_higher_layer():
    upward = [f"{a} -> {b}" for a, targets in graph().items() for b in sorted(targets)
              if layer(b) is not None and layer(b) > layer(a)]
    assert not upward, upward


def test_no_private_name_is_imported_across_modules():
    known = modules()
    found = []
    for module, path in known.items():
        for target, name in imports(module, path, known):
            if name and name.startswith("_") and not name.startswith("__") and target != module:
                found.append(f"{module}: from {target} import {name}")
        tree = ast.parse(path.read_text())
        aliases = {a.asname or a.name for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)
                   for a in node.names if f"{node.module}.{a.name}" in known or node.level}
        for node in ast.walk(tree):  # module._private, where module is an imported seatfmu module
            if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id in aliases
                    and node.attr.startswith("_") and not node.attr.startswith("__")
                    and any(k.endswith("." + node.value.id) for k in known)):
                found.append(f"{module}: {node.value.id}.{node.attr}")
    assert not found, found


def test_no_private_module_of_a_dependency():
    def private(name):
        return any(part.startswith("_") and not part.startswith("__") for part in name.split("."))

    used = []
    for module, path in modules().items():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            elif isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            else:
                continue
            used += [f"{module}: {n}" for n in names if not n.startswith("seatfmu") and private(n)]
    assert not used, used
    assert private("scipy.optimize._numdiff") and not private("__future__")


def test_c_files_call_each_other_without_a_circle(tmp_path):
    """Each C file of the FMU compiled alone: the functions it defines and
    those of the other files it calls (nm), as a graph of files."""
    gcc, nm = require_tool("gcc", "gcc"), require_tool("nm", "binutils")
    import seatfmu

    fmu = Path(seatfmu.fmu_path())
    import zipfile

    with zipfile.ZipFile(fmu) as zf:
        zf.extractall(tmp_path / "fmu")
    sources = tmp_path / "fmu" / "sources"
    files = sorted(p for p in sources.glob("*.c"))
    assert {"fmi2_cosim.c", "model.c", "solver.c"} <= {p.name for p in files}
    defined, needed = {}, {}
    for c in files:
        obj = tmp_path / (c.stem + ".o")
        subprocess.run([gcc, "-std=c99", "-c", f"-I{sources}", str(c), "-o", str(obj)], check=True)
        symbols = subprocess.run([nm, str(obj)], check=True, capture_output=True, text=True).stdout
        defined[c.name] = set(re.findall(r"^[0-9a-f]+ [TD] (\w+)$", symbols, re.M))
        needed[c.name] = set(re.findall(r"^\s+U (\w+)$", symbols, re.M))
    owner = {s: f for f, names in defined.items() for s in names}
    edges = {f: {owner[s] for s in needed[f] if s in owner and owner[s] != f} for f in defined}
    assert edges["fmi2_cosim.c"], "the scan sees the API file's calls"
    assert cycles(edges) == [], edges
    # the instance services and the variable table are used by the API files and use none of them
    api = {f for f in edges if f.startswith(("fmi2_", "fmi3_"))}
    assert all(not (edges[f] & api) for f in edges if f not in api), edges


def test_cli_commands_are_thin_and_share_their_options():
    """One module a command, named as it; a command imports the shared option
    and value modules, never another command (what two need lives once, in
    seatfmu.cli.options / values / seat), and stays short."""
    import seatfmu.cli as cli

    shared = {"seatfmu.cli.options", "seatfmu.cli.values", "seatfmu.cli.seat"}
    edges = graph()
    names = {c.__name__ for c in cli.COMMANDS}
    for command in cli.COMMANDS:
        assert command.__name__ == f"seatfmu.cli.{command.NAME}" and callable(command.run)
        within = {m for m in edges[command.__name__] if m.startswith("seatfmu.cli")}
        assert within <= shared, (command.__name__, within - shared)
        lines = len(Path(command.__file__).read_text().splitlines())
        assert lines <= 175, f"{command.__name__}: {lines} lines; its logic belongs in the library"
    assert names == {m for m in modules() if m.startswith("seatfmu.cli.")} - shared - {"seatfmu.cli.__main__"}
