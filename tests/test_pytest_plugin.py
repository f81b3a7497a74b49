"""The pytest plugin as users start it: named with -p, and loaded by itself
from its pytest11 entry point so that the ini option seatfmu_plans works
without -p (before the entry point, pytest warned "Unknown config option"
and collected nothing)."""

import os
import subprocess
import sys
from importlib.metadata import entry_points

import junitparser
import pytest

# One load, one sweep test at one frequency: a second or two. The seat
# transmits vibration at 4 Hz (its transmissibility is positive), so a limit
# of 0 fails and one of 100 holds.
PLAN = """
title = "tiny"
[[load]]
name = "56 kg"
[[test]]
name = "isolation"
kind = "sweep"
amplitude_pp_m = 0.025
frequencies_hz = [4.0]
at = [{ frequency_hz = 4.0, seat = "<= LIMIT" }]
"""


def project(tmp_path, ini: str = ""):
    """A project of the user's: plans/ with a passing and a failing plan."""
    (tmp_path / "plans").mkdir()
    (tmp_path / "plans" / "holds.toml").write_text(PLAN.replace("LIMIT", "100"))
    (tmp_path / "plans" / "fails.toml").write_text(PLAN.replace("LIMIT", "0"))
    (tmp_path / "pytest.ini").write_text("[pytest]\n" + ini)
    return tmp_path


def run_pytest(cwd, *args, autoload=True):
    env = dict(os.environ)
    env.pop("PYTEST_DISABLE_PLUGIN_AUTOLOAD", None)
    if not autoload:
        env["PYTEST_DISABLE_PLUGIN_AUTOLOAD"] = "1"
    xml = cwd / "report.xml"
    proc = subprocess.run([sys.executable, "-m", "pytest", *args, f"--junitxml={xml}", "-q", "-p", "no:cacheprovider",
                           "--seatfmu-workers=1"], capture_output=True, text=True, cwd=cwd, env=env)
    out = proc.stdout + proc.stderr
    assert "already registered" not in out and "Unknown config option" not in out, out
    cases = [c for s in junitparser.JUnitXml.fromfile(str(xml)) for c in s] if xml.exists() else []
    verdicts = sorted((c.classname, c.name, "failed" if c.result else "passed") for c in cases)
    return proc.returncode, verdicts, out


def test_entry_point_named_as_the_module():
    # another name makes `-p seatfmu.pytest_plugin` fail: "Plugin already
    # registered under a different name"
    eps = [ep for ep in entry_points(group="pytest11") if ep.value == "seatfmu.pytest_plugin"]
    assert [ep.name for ep in eps] == ["seatfmu.pytest_plugin"], \
        "the seatfmu pytest11 entry point is missing or misnamed (reinstall: pip install -e .)"


@pytest.mark.parametrize("autoload", [True, False], ids=["entry point loaded too", "autoload off"])
def test_named_with_p(tmp_path, autoload):
    root = project(tmp_path)
    rc, verdicts, out = run_pytest(root, "-p", "seatfmu.pytest_plugin", "plans/fails.toml", autoload=autoload)
    assert rc == 1, out
    assert verdicts == [("plans.fails.toml", "isolation [56 kg]", "failed")], out


def test_ini_option_without_p(tmp_path):
    root = project(tmp_path, "seatfmu_plans = plans/*.toml\n")
    rc, verdicts, out = run_pytest(root)
    assert rc == 1, out
    assert verdicts == [("plans.fails.toml", "isolation [56 kg]", "failed"),
                        ("plans.holds.toml", "isolation [56 kg]", "passed")], out


def test_ini_option_names_a_shipped_plan(tmp_path):
    root = project(tmp_path, "seatfmu_plans = plans/holds.toml eec-78-764-class2\n")
    env = {k: v for k, v in os.environ.items() if k != "PYTEST_DISABLE_PLUGIN_AUTOLOAD"}
    proc = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q", "-p", "no:cacheprovider"],
                          capture_output=True, text=True, cwd=root, env=env)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert [line for line in proc.stdout.splitlines() if "::" in line] == [
        "plans/holds.toml::isolation [56 kg]",
        "seatfmu/plans/eec-78-764-class2.toml::EEC class II ride test [driver 55 kg]",
        "seatfmu/plans/eec-78-764-class2.toml::EEC class II ride test [driver 98 kg]"], proc.stdout
    (root / "pytest.ini").write_text("[pytest]\nseatfmu_plans = plans/*.toml no-such-plan\n")
    proc = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q", "-p", "no:cacheprovider"],
                          capture_output=True, text=True, cwd=root, env=env)
    assert proc.returncode == 4, proc.stdout + proc.stderr  # a usage error, in one line naming the shipped plans
    assert "seatfmu_plans: no-such-plan: no such plan file, nor a shipped plan (shipped: eec-78-764-class1" \
        in proc.stderr, proc.stderr
