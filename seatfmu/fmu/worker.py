"""Run an FMU's work in a worker process: an FMU of another exporter always
runs there (even one job), so that its crash cannot take the caller down."""

from __future__ import annotations

import multiprocessing
import sys
import threading

from ..errors import RunError


def in_worker() -> bool:
    """True in a worker process (already apart from the process that started it)."""
    return multiprocessing.parent_process() is not None


def context():
    """fork starts a worker in milliseconds, spawn re-imports everything; fork
    only on Linux while this process runs no other thread, where it is safe."""
    fork_safe = sys.platform.startswith("linux") and threading.active_count() == 1
    return multiprocessing.get_context("fork" if fork_safe else "spawn")


def run_isolated(function, *args, **kwargs):
    """``function(*args, **kwargs)`` in one worker process; its result, or
    its error (raised here as it was raised there). A worker that dies (the
    FMU crashed) is a RunError."""
    from concurrent.futures import ProcessPoolExecutor
    from concurrent.futures.process import BrokenProcessPool

    with ProcessPoolExecutor(1, mp_context=context()) as pool:
        try:
            return pool.submit(function, *args, **kwargs).result()
        except BrokenProcessPool:
            raise RunError("the worker process running the FMU died (did the FMU crash?)") from None
