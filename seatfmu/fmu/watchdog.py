"""The per-call watchdog of FMUs run in worker processes (seatfmu.lab.executor).

Each worker process keeps a :class:`Beat` in a small file of its own that
the parent maps too: the FMI call in progress, the simulation time it was
made at and a count that grows with every call (the native stepping loop
writes it before each call: a few stores per call, nothing else). The
parent reads the beats while it waits for results:

- a worker whose count has not moved for ``step_timeout`` seconds while it
  is inside an FMU call hangs in that call: it is killed and the run ends
  with one line naming the FMU, the call and the time;
- a worker that dies (the FMU crashed) is named the same way, from the
  last call its beat holds, with the signal that ended it.

The harness's own work between calls (assessing a record) is not inside a
call (``call`` 0) and is never timed out. This process without a beat
(inline runs, the parent itself) pays nothing.
"""

from __future__ import annotations

import ctypes
import mmap
import os
import signal
import time
from pathlib import Path

from .native import CALLS as LOOP_CALLS

STEP_TIMEOUT_S = 60.0  # no FMU call of a correct seat model takes a minute; a hang is detected within it
_step_timeout: float | None = None  # this process's default, when set (the command line's --step-timeout)


def step_timeout() -> float:
    """The step timeout a pool takes when given none: set_step_timeout's, else STEP_TIMEOUT_S."""
    return STEP_TIMEOUT_S if _step_timeout is None else _step_timeout


def set_step_timeout(seconds: float | None) -> None:
    """This process's default step timeout (None: STEP_TIMEOUT_S again)."""
    global _step_timeout
    _step_timeout = None if seconds is None else float(seconds)

# the native loop's calls (seatfmu.fmu.native.CALLS, the closed loop's included) and, from 21 on, those
# the Python side makes
CALLS = {**LOOP_CALLS, 21: "fmi2Instantiate", 22: "fmi2Reset", 23: "fmi2SetReal of the parameters",
         24: "fmi2SetupExperiment", 25: "fmi2EnterInitializationMode", 26: "fmi2ExitInitializationMode",
         27: "fmi2GetFMUstate", 28: "fmi2SetFMUstate", 29: "fmi2FreeInstance"}
CODES = {**{name: code for code, name in CALLS.items()}, "parameters": 23}
_TIMED = {*LOOP_CALLS, 27, 28}  # calls made at a point of the record: their time is named


class Beat(ctypes.Structure):
    """The layout native_loop.c writes (its Beat)."""
    _fields_ = [("count", ctypes.c_ulonglong), ("call", ctypes.c_int), ("t", ctypes.c_double)]


_beat: Beat | None = None  # this worker's, once started
_map = None


def current() -> Beat | None:
    """This process's beat (None outside a watched worker)."""
    return _beat


def start(directory) -> None:
    """In a worker process: a beat of its own in ``directory`` (the executor's)."""
    global _beat, _map
    path = Path(directory) / str(os.getpid())
    with open(path, "wb+") as f:
        f.write(b"\0" * ctypes.sizeof(Beat))
        f.flush()
        _map = mmap.mmap(f.fileno(), ctypes.sizeof(Beat))
    _beat = Beat.from_buffer(_map)


def calling(name: str, t: float = 0.0) -> None:
    """Say that this worker enters FMI call ``name`` (a key of CODES) at time ``t``."""
    beat = _beat
    if beat is not None:
        beat.call, beat.t = CODES[name], t
        beat.count += 1


def idle() -> None:
    """Out of the FMU again (the harness's own work is not timed)."""
    beat = _beat
    if beat is not None:
        beat.call = 0
        beat.count += 1


def read(directory, pid: int) -> tuple[int, int, float] | None:
    """(count, call, t) of worker ``pid``'s beat, or None if it has none."""
    try:
        data = (Path(directory) / str(pid)).read_bytes()
    except OSError:
        return None
    if len(data) < ctypes.sizeof(Beat):
        return None
    beat = Beat.from_buffer_copy(data)
    return beat.count, beat.call, beat.t


def describe(call: int, t: float) -> str:
    """``fmi2DoStep at t = 1.25 s``, or the harness's own work."""
    if not call:
        return "the harness, outside any FMU call"
    name = CALLS.get(call, f"FMI call {call}")
    return f"{name} at t = {t:.6g} s" if call in _TIMED else name


def exit_reason(exitcode: int | None) -> str:
    if exitcode is None:
        return "it stopped answering"
    if exitcode < 0:
        try:
            return f"killed by signal {signal.Signals(-exitcode).name}"
        except ValueError:
            return f"killed by signal {-exitcode}"
    return f"exit status {exitcode}"


class Watch:
    """The parent's side: the beats of a pool's workers, polled."""

    def __init__(self, directory, step_timeout: float):
        self.directory, self.step_timeout = Path(directory), float(step_timeout)
        self._seen: dict[int, tuple[int, float]] = {}  # pid -> (count, when it last changed)

    def hung(self, pids) -> tuple[int, int, float] | None:
        """(pid, call, t) of a worker inside an FMU call whose beat has not
        moved for step_timeout seconds, else None."""
        now = time.monotonic()
        for pid in pids:
            beat = self.read(pid)
            if beat is None:
                continue
            count, call, t = beat
            last = self._seen.get(pid)
            if last is None or last[0] != count:
                self._seen[pid] = (count, now)
            elif call and now - last[1] >= self.step_timeout:
                return pid, call, t
        return None

    def read(self, pid: int):
        return read(self.directory, pid)
