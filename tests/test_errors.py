"""The one error base (seatfmu.errors): every error class of the library
derives from it with the exit status its kind means, keeps the builtin base
it had, and crosses a process boundary whole."""

import importlib
import inspect
import pickle
import pkgutil

import pytest

import seatfmu
from seatfmu.errors import EXIT_FAILED, EXIT_UNUSABLE, RunError, SeatfmuError, UsageError


def library_error_classes():
    found = {}
    for info in pkgutil.walk_packages(seatfmu.__path__, "seatfmu."):
        if info.name.startswith(("seatfmu.cli", "seatfmu.pytest_plugin")):
            continue
        module = importlib.import_module(info.name)
        for name, obj in vars(module).items():
            if (inspect.isclass(obj) and issubclass(obj, Exception) and obj.__module__ == info.name
                    and name.endswith("Error")):
                found[f"{info.name}.{name}"] = obj
    return found


def test_every_library_error_derives_from_the_one_base():
    classes = library_error_classes()
    assert "seatfmu.workflows.plan.PlanError" in classes and "seatfmu.fmu.ssv.SSVError" in classes
    outside = sorted(name for name, cls in classes.items() if not issubclass(cls, SeatfmuError))
    assert not outside, outside


def test_kinds_mean_their_exit_status_and_keep_their_builtin_base():
    from seatfmu.fmu.ssv import SSVError
    from seatfmu.workflows.plan import PlanError

    assert UsageError.exit_status == EXIT_UNUSABLE == 2 and RunError.exit_status == EXIT_FAILED == 1
    assert issubclass(PlanError, ValueError) and issubclass(SSVError, ValueError)


def test_the_cli_adds_the_flag_and_it_survives_pickling():
    from seatfmu.fmu.ssv import SSVError

    error = SSVError("seat.ssv: parameter 'K1A': not a number", file="seat.ssv", key="K1A").at(flag="--preset")
    assert str(error) == "--preset: seat.ssv: parameter 'K1A': not a number"
    again = pickle.loads(pickle.dumps(error))
    assert type(again) is SSVError and str(again) == str(error) and (again.file, again.key) == ("seat.ssv", "K1A")
    with pytest.raises(ValueError):  # old `except ValueError` still catches it
        raise again


# Named by code that other branches are rewriting now (verify's resume onto results.Checkpoint, the
# checkpoint's checksums): their messages lose the flag as they merge (the CLI adds it with .at(flag=...)).
FLAG_IN_MESSAGE_KNOWN = {("seatfmu/workflows/verify.py", "--resume")}


def test_library_errors_name_no_command_line_flag():
    """Below the CLI an error names its file, key and value; the CLI adds the
    flag (SeatfmuError.at). Read from the source: every string in a ``raise``."""
    import ast
    import re
    from pathlib import Path

    flag = re.compile(r"(?<![\w-])--[a-z][a-z0-9-]+")
    root = Path(seatfmu.__file__).parent
    found = []
    for path in sorted(root.rglob("*.py")):
        rel = path.relative_to(root.parent).as_posix()
        if rel.startswith(("seatfmu/cli/", "seatfmu/pytest_plugin.py")):
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Raise) and isinstance(node.exc, ast.Call):
                for sub in ast.walk(node.exc):
                    if isinstance(sub, ast.Constant) and isinstance(sub.value, str):
                        found += [(rel, f) for f in flag.findall(sub.value) if (rel, f) not in FLAG_IN_MESSAGE_KNOWN]
    assert not found, found
    assert flag.findall("raise FitError(f'--free {name}: ...')") == ["--free"] and not flag.findall("a--b, -- x")


def test_the_cli_adds_the_flag_to_a_library_message(tmp_path):
    from argparse import Namespace

    from seatfmu import results
    from seatfmu.cli import values
    from seatfmu.lab.measurements import MeasurementError, channel_map

    results.Checkpoint(tmp_path, "sweep", {"params": 1}).close()
    with pytest.raises(results.ResumeError) as caught:
        results.Checkpoint(tmp_path, "sweep", {"params": 2}, resume=True)
    assert f"{tmp_path / '.resume-sweep.jsonl'} belongs to a run with other" in str(caught.value)
    with pytest.raises(UsageError, match=rf"^--resume: {tmp_path / '.resume-sweep.jsonl'} belongs to a run"):
        values.checkpoint(Namespace(resume=True), tmp_path, "sweep", {"params": 2})
    with pytest.raises(MeasurementError) as caught:
        channel_map("sit=Ch2")
    assert caught.value.key == "channels" and str(caught.value.at(flag="--channels")).startswith(
        "--channels: 'sit' is not a channel role")
