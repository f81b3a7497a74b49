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
