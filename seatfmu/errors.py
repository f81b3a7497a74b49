"""One base for every error seatfmu raises.

An error says, in one line, what is wrong; it carries where it happened
(``file``, ``key``, ``value``, and ``flag`` when a command line gave it)
and the exit status it means: 2 for input that cannot be used, 1 for a run
that could not finish. The library names files, keys and values, never a
command-line flag: the CLI adds the flag (:meth:`SeatfmuError.at`) and maps
every error to its status in one place (seatfmu.cli.main).

Each module keeps its own class (``PlanError``, ``SSVError``, ...), derived
from :class:`UsageError` or :class:`RunError` and from the builtin it was
before (``ValueError``, ``RuntimeError``), so ``except ValueError`` still
catches it.
"""

from __future__ import annotations

EXIT_FAILED = 1  # a run that could not finish, or a verdict that failed
EXIT_UNUSABLE = 2  # an argument, file or parameter that cannot be used


class SeatfmuError(Exception):
    """A one-line message, where it happened, and the exit status it means."""

    exit_status = EXIT_UNUSABLE

    def __init__(self, message: str = "", *, file=None, key=None, value=None, flag=None):
        super().__init__(message)
        self.message = str(message)
        self.file, self.key, self.value, self.flag = file, key, value, flag

    def at(self, *, flag=None, file=None, key=None) -> "SeatfmuError":
        """This error, told where it happened (what it knew already stays)."""
        self.flag = self.flag or flag
        self.file = self.file or file
        self.key = self.key or key
        return self

    def __str__(self) -> str:
        # The library's messages name their file, key and value already (the
        # attributes are for programs); the flag is the CLI's to add.
        if self.flag and not self.message.startswith(str(self.flag)):
            return f"{self.flag}: {self.message}"
        return self.message

    def __reduce__(self):  # across worker processes, with where it happened
        return _rebuild, (type(self), self.message, dict(self.__dict__))


def _rebuild(cls, message, state):
    error = cls.__new__(cls)
    Exception.__init__(error, message)
    error.__dict__.update(state)
    return error


class UsageError(SeatfmuError):
    """Input that cannot be used: an argument, a plan, a data or parameter file."""

    exit_status = EXIT_UNUSABLE


class RunError(SeatfmuError):
    """A run that could not finish: the FMU refused a step, a worker died."""

    exit_status = EXIT_FAILED
