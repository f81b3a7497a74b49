"""The README and docs/ name only files a clone of the repository has."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
# Top-level folders whose files the pages name; a path under build/ or a
# results directory is made by a command, not shipped.
TRACKED_TOP = {"seatfmu", "fmu_src", "tests", "docs", "examples", "bench", "plans", ".ci"}
TOKEN = re.compile(r"`([^`\s]+)`|\]\(([^)\s#]+)\)|^ {4}([^\s`]+/[^\s`]*)", re.M)
GENERATED = {"bench/results.json"}  # written by bench/run.py


def named_paths(page: Path):
    for m in TOKEN.finditer(page.read_text()):
        text = (m.group(1) or m.group(2) or m.group(3)).rstrip(".,:;")
        if "://" in text or text.startswith("-"):
            continue
        if m.group(2):  # a markdown link: relative to the page
            yield text, (page.parent / text)
        elif text not in GENERATED and text.split("/")[0] in TRACKED_TOP and "/" in text:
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
