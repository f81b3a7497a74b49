"""The README and docs/ name only files a clone of the repository has."""

import re
from pathlib import Path

import pytest
from conftest import ROOT

PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
# Top-level folders whose files the pages name; a path under build/ or a
# results directory is made by a command, not shipped.
TRACKED_TOP = {"seatfmu", "fmu_src", "tests", "docs", "examples", "bench", "plans", ".ci"}
TOKEN = re.compile(r"`([^`\s]+)`|\]\(([^)\s#]+)\)|^ {4}([^\s`]+/[^\s`]*)", re.M)
GENERATED = {"bench/results.json"}  # written by bench/run.py
USERS = {"plans/seat.toml"}  # a seat team's own file, in its repository (docs/verification.md's CI recipe)


def named_paths(page: Path):
    for m in TOKEN.finditer(page.read_text()):
        text = (m.group(1) or m.group(2) or m.group(3)).rstrip(".,:;")
        if "://" in text or text.startswith("-"):
            continue
        if m.group(2):  # a markdown link: relative to the page
            yield text, (page.parent / text)
        elif text not in GENERATED | USERS and text.split("/")[0] in TRACKED_TOP and "/" in text:
            yield text, ROOT / text


def _exists(path: Path) -> bool:
    """A path, or a glob pattern such as ``fmu_src/model.[ch]`` matching every alternative."""
    if "[" not in str(path):
        return path.exists()
    head, alternatives, tail = re.match(r"(.*)\[(\w+)\](.*)", str(path)).groups()
    return all(Path(head + a + tail).exists() for a in alternatives)


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_every_named_file_exists(page):
    missing = [text for text, path in named_paths(page) if not _exists(path)]
    assert not missing, f"{page.name} names files a clone does not have: {missing}"


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_no_page_sends_users_outside_the_repository(page):
    assert "../shared" not in page.read_text()


# Debian packages that a skip may name but neither the README nor .ci/run
# lists: they come with Debian itself or with a listed package.
COMES_WITH = {"libc-bin": "essential in every Debian system", "binutils-mingw-w64-x86-64": "mingw-w64"}


def test_every_package_a_test_skips_for_is_listed():
    """A user who installs the README's packages (and CI, which installs
    .ci/run's) runs every test: no package a skip names is missing there."""
    named = {m.group(1) for f in (ROOT / "tests").rglob("*.py")
             for m in re.finditer(r'require_tool\(\s*"[^"]+",\s*"([^"]+)"', f.read_text())}
    assert {"gcc", "wine", "chromium-driver"} <= named  # the pattern still finds the calls
    readme = re.search(r"`apt-get install ([^`]+)`", (ROOT / "README.md").read_text()).group(1).split()
    ci = set(re.findall(r"\S+:(\S+)", re.search(r"for pair in (.*?); do", (ROOT / ".ci/run").read_text(),
                                                 re.S).group(1).replace("\\\n", " ")))
    for package in sorted(named - set(COMES_WITH)):
        assert package in readme, f"README's apt-get line lacks {package}"
        assert package in ci, f".ci/run does not install {package}"


# --- every command and code block of the pages runs -------------------------------------------------------------
#
# The pages' code is found by form: fenced blocks (their language), indented blocks and inline `seatfmu ...`,
# `python ...` and `pytest ...` commands. Each is run, checked against what it shows, or listed below with the
# reason it is not run; a block none of these covers fails the test, so a new example is run from the day it is
# written. Long examples run shortened by the substitutions of SHORTEN (applied to the text as written), never by
# editing the pages.

import functools
import os
import re as _re
import shlex
import subprocess
import sys
from dataclasses import dataclass

import seatfmu.cli as cli

PROGRAMS = ("seatfmu", ".venv/bin/seatfmu", "python", "python3", ".venv/bin/python", ".venv/bin/pip", "pip", "pytest")

# (page, text) -> why it is not run. Text: a block's first line, an inline command, or one part of an && chain.
NOT_RUN = {
    ("README.md", "python3 -m venv .venv"): "makes a virtual environment (test_ci_recipe makes one)",
    ("README.md", ".venv/bin/pip install ."): "installs the package: minutes with a package index "
                                               "(test_ci_recipe installs a copy of this checkout)",
    ("README.md", '.venv/bin/pip install ".[test]"'): "the same, with the test dependencies",
    ("README.md", ".venv/bin/python -m pytest -q"): "runs this test suite itself",
    ("README.md", "python build_fmu.py"): "builds the FMU every test runs (tests/c/test_fmu_build.py builds it again)",
    ("README.md", "seatfmu fmu --rebuild"): "rebuilds the checkout's FMU (tests/c/test_fmu_build.py)",
    ("README.md", "python bench/run.py"): "the benchmarks, minutes (tests/system/test_bench_smoke.py runs --smoke)",
    ("fit.md", "python examples/fit_recovery_coverage.py OUT 20 2 100"): "20 fits, about 10 minutes on 2 cores "
                                                                        "(tests/system/test_examples.py runs the script)",
    ("fit.md", "python examples/fit_suggest_design.py OUT 20 2 0"): "40 fits, about 17 minutes on 2 cores; its "
        "pilot and suggestion alone take a minute, more than the suite can give (tests/workflows/test_fit.py tests --suggest)",
    ("README.md", "python -c \"from seatfmu import presets; print(presets.parameters('sifra', 'two_dof'))\""):
        "prints a preset (presets.parameters, tests/fmu/test_presets.py)",
    ("verification.md", "pytest --junitxml"): "an option named in the text, not a command",
    ("verification.md", "seatfmu optimize --constraint"): "an option named in the text, not a command",
    ("README.md", "python examples/semi_active_table.py OUT"): "28 random tests of 120 s, half a minute on 2 cores "
                                                                 "(tests/system/test_examples.py runs it on 6 s records)",
    ("README.md", "python -m build"): "builds the sdist and the wheel, a minute (tests/system/test_wheel.py)",
    ("README.md", "seatfmu fit examples/data/isri_lab_points.csv --free K1A,C1A,FCD,Kc --out results/fit-isri"):
        "fit.md's first command with the preset and driver it defaults to, which runs",
}

# Blocks that are not code: (page, first line) -> what they are and how they are checked, if they are.
NOT_CODE = {
    ("README.md", "test                    load          metric                 value   limit    margin"):
        "verify's output (checked against the run of test_the_pages_commands_run)",
    ("verification.md", "test                    load          metric                 value   limit    margin"):
        "verify's output (checked against the run of test_the_pages_commands_run)",
    ("README.md", "modelDescription.xml   the FMU interface: names, value references, units, start values, "
                  "bounds, GUID"): "the layout (its paths: test_every_named_file_exists)",
    ("architecture.md", "command            seatfmu/cli/: one module a command, its options checked before any "
                        "work"): "a diagram",
    ("fit.md", "frequency_hz,amplitude_pp_m,quantity,transmissibility[,phase_deg][,point]"):
        "a file format (tests/lab/test_measurements.py)",
    ("fit.md", "time_s,a_floor,a_seat[,travel_m]"): "a file format (tests/lab/test_measurements.py)",
    ("fit.md", "frequency_hz,amplitude_pp_m,quantity,transmissibility,point"):
        "the start of a data file (test_data_excerpts_are_in_their_files)",
    ("fit.md", "seatfmu: error: points.csv: line 14, frequency_hz = -1.4 must be positive"):
        "error messages as printed (tests/lab/test_measurements.py provokes them)",
    ("model.md", "F_spring = K1A x1                            |x1| <= beta"): "equations",
    ("model.md", "FD = C1A Vr                                    |Vr| <= Vs"): "equations",
    ("model.md", "ms z1'' = -Fs + F_cushion [+ F_actuator]"): "equations",
    ("model.md", "FD  = s (c1 y' + k1 x)"): "equations",
    ("README.md", "task         hours  a_w (m/s2)  VDV of the task (m/s1.75)"):
        "seatfmu exposure's tractor day (checked against the run of test_the_pages_commands_run)",
    ("exposure.md", 'title = "Tractor day"'): "a duty file (test_duty_files_on_the_pages_load)",
    ("exposure.md", "[[test]]"): "a plan's exposure test (test_duty_files_on_the_pages_load)",
    ("verification.md", "mkdir -p baseline && cp verify/results.json baseline/ && git add baseline/results.json"):
        "how to keep the first baseline: run by test_ci_recipe_passes_on_its_first_run",
}

# How the examples are shortened: (pattern, replacement, why), applied to commands and snippets as written.
SHORTEN = [
    (r"--duration (120|3600)\b", "--duration 10", "records of 10 s, not minutes"),
    (r"duration_s = 60\b", "duration_s = 10", "the CI recipe's plan (the example plan runs as written: "
                                            "its results are checked)"),
    (r"--trials 96\b", "--trials 4 --screen-trials 8 --robust-seeds 1", "a few optimisation trials"),
    (r"(?m)^(seatfmu fit \S+)", r"\1 --starts 1", "one start of the linearised stage"),
    (r"(?m)(\.venv/bin/seatfmu sweep --out \S+)$", r"\1 --frequencies 0.5:8:0.5", "the default sweep on a coarser grid"),
    (r'out="results/eec2"\)', 'out="results/eec2", workers=1)', "the plan in this process"),
    (r"(seatfmu\.pytest_plugin \S+)", r"\1 --seatfmu-workers 1", "the plan in the pytest process"),
    (r"workers=2\)", "workers=1, settings=SHORT_FIT)", "a short fit in this process (SHORT_FIT below)"),
]
# fits run with these settings: one start, one FMU evaluation per least-squares run, coarse sweep runs, no
# profile intervals (the fit's own tests check what these change)
SHORT_FIT = dict(starts=1, max_evaluations=1, max_evaluations_linearized=10, profile=False, samples_per_cycle=100,
                 steady_tol=1e-2, curve_points=3)
# Placeholders of runnable commands: what a user would put there.
PLACEHOLDERS = {"P": "sifra", "D": "two_dof", "DIR": "results/placeholder-dir", "PLAN.toml": "eec-78-764-class2",
                "<it>": "5.5", "<seed>": "1"}
# Exit status other than 0 that the pages state: (page, command start) -> status.
EXPECTED_EXIT = {
    ("README.md", "seatfmu verify PLAN.toml"): 1,  # the class II plan fails for the 55 kg driver, as README says
    ("README.md", "seatfmu verify eec-78-764-class2"): 1,
    ("verification.md", "seatfmu verify eec-78-764-class2"): 1,
    ("verification.md", "seatfmu verify plans/eec-78-764-class2.toml"): 1,
    ("verification.md", "pytest -p seatfmu.pytest_plugin plans/eec-78-764-class2.toml"): 1,
}


@dataclass
class Block:
    page: str
    line: int
    kind: str  # a fenced block's language ("" none), "indented", or "inline"
    text: str

    @property
    def first(self) -> str:
        return self.text.strip().splitlines()[0].strip()

    def __str__(self):
        return f"{self.page}:{self.line}"


def code_blocks(page: Path) -> list[Block]:
    lines = page.read_text().splitlines()
    out, i = [], 0
    while i < len(lines):
        fence = _re.match(r"^(\s*)```(\w*)\s*$", lines[i])
        indented = _re.match(r"^( {4,})\S", lines[i])
        if fence:
            indent, lang = fence.groups()
            j = i + 1
            while not lines[j].strip().startswith("```"):
                j += 1
            out.append(Block(page.name, i + 1, lang, "\n".join(x[len(indent):] for x in lines[i + 1:j])))
            i = j + 1
        elif indented and (i == 0 or not lines[i - 1].strip()):
            width, j = len(indented.group(1)), i
            while j < len(lines) and (lines[j].startswith(" " * width) or (
                    not lines[j].strip() and j + 1 < len(lines) and lines[j + 1].startswith(" " * width))):
                j += 1
            text = "\n".join(x[width:] for x in lines[i:j])
            # an indented continuation of a list item is prose, not code
            if _re.match(r"^(\S+ {2,}|from |import |mkdir |" + "|".join(_re.escape(p) + " " for p in PROGRAMS) + ")",
                         text) or (page.name, text.splitlines()[0].strip()) in NOT_CODE:
                out.append(Block(page.name, i + 1, "indented", text))
            i = j
        else:
            i += 1
    text = page.read_text()
    for m in _re.finditer(r"`((?:seatfmu [a-z]+|python3?|pytest) [^`]+)`", text):  # a command, not a name
        out.append(Block(page.name, text[:m.start()].count("\n") + 1, "inline", " ".join(m.group(1).split())))
    return out


def commands(block: Block) -> list[str]:
    """A block's commands: continuation lines joined, && chains split."""
    joined = block.text.replace("\\\n", " ")
    return [part.strip() for line in joined.splitlines() if line.strip() and not line.lstrip().startswith("#")
            for part in line.split("&&")]


def classify(block: Block) -> str:
    """plan, ci, python, synopsis, command, or not-code; AssertionError for a block nothing covers."""
    key = (block.page, block.first)
    if key in NOT_CODE:
        return "not-code"
    if block.kind == "toml":
        return "plan"
    if block.kind == "yaml":
        return "ci"
    if block.kind == "python" or block.first.startswith(("from ", "import ")):
        return "python"
    if block.first.split()[0] in PROGRAMS:
        if _re.search(r"\[--|\[[A-Z]|\.\.\.", block.text):  # [--flag ...], [NAME], ...
            return "synopsis"
        return "command"
    raise AssertionError(f"{block}: a block no test runs or lists: {block.first!r}")


ALL_BLOCKS = [b for page in PAGES for b in code_blocks(page)]


def test_every_block_is_run_checked_or_listed():
    kinds = {str(b): classify(b) for b in ALL_BLOCKS}  # raises for an unclassified block
    assert {"plan", "ci", "python", "synopsis", "command", "not-code"} <= set(kinds.values())
    texts = {(b.page, c) for b in ALL_BLOCKS for c in [b.first, *commands(b)]}
    stale = [k for k in [*NOT_RUN, *NOT_CODE] if k not in texts]
    assert not stale, f"listed but no longer in the pages: {stale}"
    for pattern, _, why in SHORTEN:  # every substitution still applies somewhere
        assert any(_re.search(pattern, b.text) for b in ALL_BLOCKS), (pattern, why)


def shorten(text: str) -> str:
    for pattern, replacement, _ in SHORTEN:
        text = _re.sub(pattern, replacement, text)
    return text


def _subparser(name: str):
    import argparse

    parser = cli.build_parser()
    sub, = (a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return sub.choices[name]


def _options(parser) -> dict:
    return {o: a for a in parser._actions for o in a.option_strings}


SYNOPSES = [b for b in ALL_BLOCKS if classify(b) == "synopsis"]


@pytest.mark.parametrize("block", SYNOPSES, ids=str)
def test_synopsis_flags_are_the_commands(block):
    """Every flag a synopsis shows exists, and every value it offers an option (``--method sines|gaussian``) the
    option takes; the README's command list shows every command with every option."""
    from conftest import option_value_sets

    value_sets = option_value_sets()
    text = block.text.replace("\\\n", " ")
    # one synopsis per "seatfmu NAME" (the README's list holds them all)
    parts = _re.split(r"(?m)^(?=(?:\.venv/bin/)?seatfmu (?:\w|--))|(?=\bpython -m seatfmu\.workflows\.verify\b)", text)
    seen = set()
    for part in (p for p in parts if p.strip()):
        m = _re.match(r"\s*(?:\.venv/bin/)?seatfmu (\w+)|\s*python -m seatfmu\.workflows\.(verify)", part)
        if not m:
            continue
        name = m.group(1) or m.group(2)
        seen.add(name)
        opts = _options(_subparser(name))
        for flag, values in _re.findall(r"(--[a-z][a-z0-9-]*)(?:[ =]\[?([a-z_0-9]+(?:\|[A-Za-z_0-9.]+)+))?", part):
            assert flag in opts, f"{block}: seatfmu {name} has no {flag}"
            action = opts[flag]
            allowed = [str(c) for c in (action.choices or [])] + value_sets.get(action.dest, [])
            for v in (values.split("|") if values else []):
                if allowed and v.islower():
                    assert v in allowed, f"{block}: seatfmu {name} {flag} takes no {v!r}"
        if block.page == "README.md" and block.first.startswith("seatfmu sweep"):
            shown = set(_re.findall(r"--[a-z][a-z0-9-]*", part))
            missing = sorted(o for o in opts if o.startswith("--") and o != "--help" and o not in shown)
            assert not missing, f"README's command list: seatfmu {name} lacks {missing}"
    if block.page == "README.md" and block.first.startswith("seatfmu sweep"):
        import argparse

        sub, = (a for a in cli.build_parser()._actions if isinstance(a, argparse._SubParsersAction))
        assert seen == set(sub.choices), f"README's command list lacks {sorted(set(sub.choices) - seen)}"
        assert "seatfmu --version" in text


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    """A user's directory: the repository's examples/ and plans/ at hand, results written here."""
    for name in ("examples", "plans"):
        (tmp_path / name).symlink_to(ROOT / name)
    monkeypatch.chdir(tmp_path)
    return tmp_path


def _argv(command: str) -> list[str]:
    words = shlex.split(shorten(command))
    return [PLACEHOLDERS.get(w, w) for w in words]


def _run_command(block: Block, command: str, capsys) -> tuple[int, str]:
    argv = _argv(command)
    program, args = argv[0], argv[1:]
    if program in ("seatfmu", ".venv/bin/seatfmu"):
        if "--workers" in _options(_subparser(args[0])) and "--workers" not in args:
            args += ["--workers", "1"]  # in this process: starting workers would take longer than the short runs
        code = cli.main(args)
        captured = capsys.readouterr()
        return code, captured.out + captured.err
    if program == "pytest":
        proc = subprocess.run([sys.executable, "-m", "pytest", "-p", "no:cacheprovider", *args],
                              capture_output=True, text=True, timeout=600)
        return proc.returncode, proc.stdout + proc.stderr
    raise AssertionError(f"{block}: no way to run {command!r}: run it here or list it in NOT_RUN")


def _runnable(page: str):
    for b in ALL_BLOCKS:
        if b.page != page or classify(b) != "command":
            continue
        for command in commands(b):
            if (page, command) in NOT_RUN or (page, b.first) in NOT_RUN:
                continue
            if b.kind == "inline" and not _complete(command):
                continue  # a fragment in the text (no --out): parsed by test_inline_commands_parse
            yield b, command


def _complete(command: str) -> bool:
    """Does the parser take it as it is (required arguments given)?"""
    argv = _argv(command)
    if argv[0] not in ("seatfmu", ".venv/bin/seatfmu"):
        return True
    try:
        cli.build_parser().parse_args(argv[1:])
    except cli.UsageError:
        return False
    return True


@pytest.mark.parametrize("page", [p.name for p in PAGES if any(True for _ in _runnable(p.name))])
def test_the_pages_commands_run(page, workdir, capsys, monkeypatch):
    """Each page's commands, in the page's order, in one directory (a later one may use an earlier one's
    results), shortened as SHORTEN says; each ends with status 0 or the one the page states."""
    from seatfmu.workflows import fit

    monkeypatch.setattr(fit, "FitSettings", functools.partial(fit.FitSettings, **SHORT_FIT))
    for block, command in _runnable(page):
        argv = _argv(command)
        same = tuple(w for i, w in enumerate(argv) if w != "--out" and (i == 0 or argv[i - 1] != "--out"))
        if same in _RUN:  # the same run as an earlier block's (README and verification.md both run the class II plan)
            continue
        _RUN.add(same)
        code, output = _run_command(block, command, capsys)
        expected = next((v for (p, start), v in EXPECTED_EXIT.items() if p == page and command.startswith(start)),
                        0)
        assert code == expected, f"{block}: {command!r} ended with {code}, not {expected}:\n{output[-3000:]}"
        if argv[:2] == ["seatfmu", "verify"] and argv[2] in ("eec-78-764-class2", "plans/eec-78-764-class2.toml"):
            _check_verdict_tables(output)
        if argv[:3] == ["seatfmu", "exposure", "examples/duty_cycle_tractor.toml"]:
            _check_exposure_table(Path(argv[argv.index("--out") + 1]))


_RUN: set = set()  # the commands run in this session, without their --out


def _check_verdict_tables(printed: str) -> None:
    """The verdict table README and verification.md show is what the class II plan prints on this FMU (values to
    the digits shown; runs agree to 5 digits)."""
    row = _re.compile(r"^(.+?)  +(driver \d+ kg)  +(\S+)  +(\S+)  +(<= \S+)  +(\S+)  +(pass|FAIL)$", _re.M)
    got = {m[:3]: m for m in row.findall(printed)}
    for page in ("README.md", "verification.md"):
        block = _page_block(page, "indented", "test                    load")
        shown = row.findall(block.text)
        assert len(shown) == 2, block
        for m in shown:
            run = got[m[:3]]
            assert float(run[3]) == pytest.approx(float(m[3]), rel=2e-3), (page, m)
            assert (run[4], run[6]) == (m[4], m[6]), (page, m)


def _check_exposure_table(out: Path) -> None:
    """The tractor day the README shows is what seatfmu exposure computes (to the digits shown)."""
    import json

    day = json.loads((out / "exposure.json").read_text())
    block = _page_block("README.md", "indented", "task         hours  a_w (m/s2)")
    rows = _re.findall(r"^(\w[\w ]*?)  +(\d+)  +(\S+)  +(\S+)$", block.text, _re.M)
    assert [(r[0], float(r[1])) for r in rows] == [(t["name"], t["hours"]) for t in day["tasks"]], rows
    for (_, _, a_w, vdv), task in zip(rows, day["tasks"]):
        assert float(a_w) == pytest.approx(task.get("seat_rms_wk") or 0.0, abs=0.006), task["name"]
        assert float(vdv) == pytest.approx(task.get("vdv_task") or 0.0, abs=0.006), task["name"]
    stated = dict(_re.findall(r"^(A\(8\)|VDV) += (\S+) ", block.text, _re.M))
    assert float(stated["A(8)"]) == pytest.approx(day["a8"], abs=6e-4)
    assert float(stated["VDV"]) == pytest.approx(day["vdv"], abs=6e-3)
    hours = [float(h) for h in _re.findall(r"reached after (\S+) h", block.text)]
    assert hours == pytest.approx([day["hours_to_a8_action"], day["hours_to_vdv_action"]], abs=0.06)
    assert day["hours_to_a8_limit"] is None and day["hours_to_vdv_limit"] is None  # "limit not within 24 h"


def test_inline_commands_parse():
    """A command the text names without its output directory (`seatfmu random --preset best.ssv --seed 17`)
    still takes the flags and values it shows."""
    for b in ALL_BLOCKS:
        if b.kind != "inline" or classify(b) != "command" or not b.text.startswith("seatfmu") \
                or (b.page, b.text) in NOT_RUN:
            continue
        argv = _argv(b.text)[1:]
        sub = _subparser(argv[0])
        required = [a for a in sub._actions if a.required and a.option_strings]
        argv += [x for a in required if a.option_strings[0] not in argv for x in (a.option_strings[0], "x")]
        try:
            cli.build_parser().parse_args(argv)
        except cli.UsageError as exc:
            raise AssertionError(f"{b}: {b.text!r}: {exc}") from None


PYTHON = [b for b in ALL_BLOCKS if classify(b) == "python"]
# snippets that end with an exception the page describes: (page, first line) -> exception type, text in it
EXPECTED_RAISE = {
    ("verification.md", "from seatfmu.workflows.verify import assert_plan"):
        (AssertionError, "driver 55 kg"),  # the default seat fails the class II plan for 55 kg, as README says
}


@pytest.mark.parametrize("block", PYTHON, ids=str)
def test_python_snippets_run(block, workdir):
    """Each snippet runs as written (shortened by SHORTEN); a snippet defining test functions has them called."""
    from seatfmu.workflows import fit

    namespace = {"__name__": "docs_snippet", "SHORT_FIT": fit.FitSettings(**SHORT_FIT)}
    code = compile(shorten(block.text), str(block), "exec")
    expected = EXPECTED_RAISE.get((block.page, block.first))

    def run():
        exec(code, namespace)
        for name, f in list(namespace.items()):
            if name.startswith("test_") and callable(f):
                f()

    if expected:
        with pytest.raises(expected[0], match=expected[1]):
            run()
    else:
        run()


def _page_block(page: str, kind: str, starts: str) -> Block:
    block, = (b for b in ALL_BLOCKS if b.page == page and b.kind == kind and b.text.lstrip().startswith(starts))
    return block


def test_duty_files_on_the_pages_load(tmp_path):
    """exposure.md's duty file and its plan test, as written, are read without an error (the parameter file it
    names made here)."""
    import shutil

    from seatfmu.workflows import exposure, plan

    shutil.copy(ROOT / "seatfmu" / "fmu" / "presets" / "isri.ssv", tmp_path / "my.ssv")
    (tmp_path / "duty.toml").write_text(_page_block("exposure.md", "toml", 'title = "Tractor day"').text)
    duty = exposure.load_duty(tmp_path / "duty.toml")
    assert [t.hours for t in duty.tasks] == [4, 2]
    test = _page_block("exposure.md", "toml", "[[test]]").text
    (tmp_path / "plan.toml").write_text('title = "day"\n[[load]]\nname = "driver"\n' + test)
    loaded = plan.load_plan(tmp_path / "plan.toml")
    assert [t.kind for t in loaded.tests] == ["exposure"]


def test_example_plan_runs_on_this_fmu_and_gives_what_the_page_says(tmp_path, capsys):
    """verification.md's example plan, with seat.fmu this project's FMU and seat.ssv the ISRI preset (as the page
    says), exits 1 with the numbers the page states; its commented g-scale line is refused on this FMU."""
    import json
    import shutil

    import seatfmu

    block = _page_block("verification.md", "toml", 'title = "Operator seat')
    shutil.copy(seatfmu.fmu_path(), tmp_path / "seat.fmu")
    shutil.copy(ROOT / "seatfmu" / "fmu" / "presets" / "isri.ssv", tmp_path / "seat.ssv")
    plan = tmp_path / "seat.toml"
    plan.write_text(shorten(block.text))
    assert cli.main(["verify", str(plan), "--workers", "1", "--out", str(tmp_path / "out")]) == 1
    capsys.readouterr()
    tests = json.loads((tmp_path / "out" / "results.json").read_text())["tests"]
    checks = {c["metric"]: c for t in tests if t["load"] == "light" for c in t["checks"]}
    failed = sorted(m for m, c in checks.items() if not c["passed"])
    assert failed == ["seat at 2.6 Hz", "suspension at 2.6 Hz"], failed
    person = [(t["name"], c["metric"]) for t in tests if t["load"] == "person 98 kg" for c in t["checks"]
              if not c["passed"]]
    assert person == [], person  # "the 98 kg person meets every limit"
    stated = {"seat_value": 0.85, "peak_seat": 1.22, "seat at 2.6 Hz": 0.85, "suspension at 2.6 Hz": 0.725}
    for metric, value in stated.items():  # the page gives 2-3 digits
        assert checks[metric]["value"] == pytest.approx(value, abs=0.006), metric
    plan.write_text(block.text.replace("# scale = {", "scale = {"))
    assert cli.main(["verify", str(plan), "--workers", "1", "--out", str(tmp_path / "scaled")]) == 2
    assert "contradicts the unit definition of 'm/s2'" in capsys.readouterr().err


def test_data_excerpts_are_in_their_files():
    block = _page_block("fit.md", "indented", "frequency_hz,amplitude_pp_m,quantity,transmissibility,point")
    lines = (ROOT / "examples" / "data" / "isri_lab_points.csv").read_text().splitlines()
    data = [x for x in lines if not x.startswith("#")]
    shown = [x for x in block.text.splitlines() if x.strip() != "..."]
    assert shown[0] == data[0]  # the header
    assert all(x in data for x in shown[1:]), shown


def test_ci_recipe_passes_on_its_first_run(tmp_path, built_distributions):
    """verification.md's CI job, run as its shell lines in a fresh directory (a seat team's repository: the
    page's plan to start from as plans/seat.toml, an FMU at build/seat.fmu), passes on the first run, with no
    baseline yet; the page's way of keeping the first baseline works, and the next run passes against it.

    Substituted: SEATFMU (where seatfmu comes from) is the wheel this session built from this checkout
    (conftest.built_distributions), the wheel form the page offers; pip installs it into a fresh virtual
    environment without its dependencies, which that environment takes from this one (installing them from an
    index takes minutes); the plan's record is 10 s, not 60 s."""
    import json
    import sysconfig

    import yaml
    from conftest import require_tool

    require_tool("git", "git")  # the page's way of keeping the baseline commits it
    github = yaml.safe_load(_page_block("verification.md", "yaml", "name: seat verification").text)
    gitlab = yaml.safe_load(_page_block("verification.md", "yaml", "seat-verification:").text)["seat-verification"]
    steps = [s["run"].strip() for s in github["jobs"]["verify"]["steps"] if "run" in s]
    assert steps == [s.strip() for s in gitlab["script"]], "the GitHub and GitLab jobs run different lines"
    assert github["env"]["SEATFMU"] == gitlab["variables"]["SEATFMU"]
    install, verify = steps
    assert install == 'pip install "$SEATFMU"'

    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    site, = (venv / "lib").glob("python*/site-packages")
    (site / "zz_test_environment.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    env = {**os.environ, "SEATFMU": str(built_distributions["wheel"]), "PATH": f"{venv / 'bin'}{os.pathsep}{os.environ['PATH']}"}
    env.pop("PYTHONPATH", None)
    # --ignore-installed: this environment sees the test run's own seatfmu through the .pth file
    pip = f"{venv / 'bin' / 'python'} -m pip install -q --no-deps --ignore-installed"

    project = tmp_path / "project"
    (project / "plans").mkdir(parents=True)
    (project / "plans" / "seat.toml").write_text(shorten(_page_block("verification.md", "toml", 'title = "Our seat').text))
    subprocess.run(["git", "init", "-q", str(project)], check=True)

    def sh(script: str) -> subprocess.CompletedProcess:
        return subprocess.run(["bash", "-e", "-c", script], cwd=project, env=env, capture_output=True, text=True,
                              timeout=600)

    done = sh(install.replace("pip install", pip, 1))
    assert done.returncode == 0, done.stderr[-3000:]
    seatfmu_bin = venv / "bin" / "seatfmu"
    assert seatfmu_bin.exists()
    # the seat team's FMU (here this project's, from the package just installed)
    done = sh(f"mkdir -p build && seatfmu fmu --out build/seat.fmu")
    assert done.returncode == 0, done.stderr[-3000:]

    first = sh(verify)
    assert first.returncode == 0, first.stdout[-3000:] + first.stderr[-3000:]
    result = json.loads((project / "verify" / "results.json").read_text())
    assert result["passed"] and not any(c["metric"].startswith("baseline ") for t in result["tests"]
                                        for c in t["checks"])

    keep = _page_block("verification.md", "indented", "mkdir -p baseline")
    done = sh(keep.text)
    assert done.returncode == 0, done.stderr
    assert (project / "baseline" / "results.json").is_file()

    second = sh(verify)
    assert second.returncode == 0, second.stdout[-3000:] + second.stderr[-3000:]
    checks = [c for t in json.loads((project / "verify" / "results.json").read_text())["tests"] for c in t["checks"]]
    assert any(c["metric"].startswith("baseline ") for c in checks) and all(c["passed"] for c in checks)
