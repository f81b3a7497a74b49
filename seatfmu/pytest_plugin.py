"""pytest entry point: collect verification plans as tests.

A CI that already runs pytest can run its plans with it, and
``pytest --junitxml`` then reports them like any other test::

    pytest -p seatfmu.pytest_plugin plans/eec-78-764-class2.toml --junitxml=report.xml

Installed, pytest loads it by itself (the ``pytest11`` entry point
``seatfmu.pytest_plugin``), so ``-p`` is needed only where plugin autoloading
is off. A ``.toml`` file named on the command line, or matching a glob of the
ini option ``seatfmu_plans`` (``seatfmu_plans = plans/*.toml`` in a
project's pytest.ini), is collected as a plan; an entry of ``seatfmu_plans``
that is a shipped plan's name (``eec-78-764-class2``) collects that plan
when pytest runs without path arguments. Each plan gives one test item per plan
test and load, failing with each failed limit's value, limit and margin.
The plan runs once (all its tests in worker processes) when its first item
runs. Options: ``--seatfmu-fmu PATH``, ``--seatfmu-out DIR`` (default: a
temporary directory), ``--seatfmu-baseline DIR``, ``--seatfmu-workers N``.
Without the plugin, :func:`seatfmu.workflows.verify.assert_plan` does the
same from an ordinary test function.
"""

from __future__ import annotations

import fnmatch
from pathlib import Path

import pytest


def pytest_addoption(parser):
    group = parser.getgroup("seatfmu", "seatfmu verification plans")
    group.addoption("--seatfmu-fmu", default=None, metavar="PATH", help="FMU to verify instead of the plans' own")
    group.addoption("--seatfmu-out", default=None, metavar="DIR", help="directory for each plan's results")
    group.addoption("--seatfmu-baseline", default=None, metavar="DIR", help="baseline results to compare against")
    group.addoption("--seatfmu-workers", type=int, default=None, metavar="N", help="worker processes")
    parser.addini("seatfmu_plans", type="args", default=[], help="globs of plan files to collect as tests")


def pytest_configure(config):
    # seatfmu_plans may name shipped plans too (seatfmu_plans = plans/*.toml
    # eec-78-764-class2): collected as if named on the command line, when
    # pytest collects its default paths rather than the arguments given.
    names = [g for g in config.getini("seatfmu_plans")
             if not any(c in g for c in "*?[") and not (config.rootpath / g).exists()]
    source = getattr(config, "args_source", None)  # pytest >= 7.2
    if not names or source is None or source.name == "ARGS":
        return
    from .workflows.plan import PlanError, resolve_plan

    for name in names:
        try:
            config.args.append(str(resolve_plan(name)))
        except PlanError as exc:
            raise pytest.UsageError(f"seatfmu_plans: {exc}") from None


def _is_plan(file_path: Path, config) -> bool:
    if file_path.suffix != ".toml":
        return False
    named = {Path(a.split("::")[0]).resolve() for a in config.args}
    globs = config.getini("seatfmu_plans")
    rel = str(file_path.relative_to(config.rootpath)) if file_path.is_relative_to(config.rootpath) else str(file_path)
    return file_path.resolve() in named or any(fnmatch.fnmatch(rel, g) for g in globs)


def pytest_collect_file(file_path: Path, parent):
    if _is_plan(file_path, parent.config):
        if not file_path.is_relative_to(parent.config.rootpath):
            from .workflows.plan import shipped_plans

            if file_path.resolve() in {p.resolve() for p in shipped_plans().values()}:
                # outside the rootdir pytest would give it an empty node id
                return PlanFile.from_parent(parent, path=file_path, nodeid=f"seatfmu/plans/{file_path.name}")
        return PlanFile.from_parent(parent, path=file_path)
    return None


class PlanFile(pytest.File):
    def collect(self):
        from .workflows.plan import PlanError, load_plan

        try:
            self.plan = load_plan(self.path)
        except PlanError as exc:
            raise self.CollectError(str(exc)) from None
        self.summary = None
        for test in self.plan.tests:
            for load in test.loads:
                yield PlanItem.from_parent(self, name=f"{test.name} [{load}]", test_name=test.name, load=load)

    def run_once(self):
        if self.summary is None:
            import tempfile

            from .workflows.verify import run_plan

            opt = self.config.getoption
            out = opt("--seatfmu-out")
            out = Path(out) / self.path.stem if out else Path(tempfile.mkdtemp(prefix=f"verify-{self.path.stem}-"))
            self.summary = run_plan(self.plan, fmu=opt("--seatfmu-fmu"), out=out, workers=opt("--seatfmu-workers"),
                                    baseline=opt("--seatfmu-baseline"))
        return self.summary


class LimitFailed(Exception):
    pass


class PlanItem(pytest.Item):
    def __init__(self, *, test_name: str, load: str, **kw):
        super().__init__(**kw)
        self.test_name, self.load = test_name, load

    def runtest(self):
        from .workflows.plan import PlanError
        from .workflows.verify import check_text

        try:
            summary = self.parent.run_once()
        except PlanError as exc:
            raise LimitFailed(f"plan cannot be used: {exc}") from None
        result = next(r for r in summary["tests"] if r["name"] == self.test_name and r["load"] == self.load)
        failed = [check_text(c) for c in result["checks"] if not c["passed"]]
        if failed:
            raise LimitFailed("\n".join(failed))

    def repr_failure(self, excinfo):
        if isinstance(excinfo.value, LimitFailed):
            return str(excinfo.value)
        return super().repr_failure(excinfo)

    def reportinfo(self):
        return self.path, 0, f"{self.test_name} [{self.load}]"
