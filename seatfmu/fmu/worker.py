"""Worker processes for FMU runs: an FMU of another exporter always runs in
one (even one job; seatfmu.lab.executor), so that its crash cannot take the
caller down."""

from __future__ import annotations

import multiprocessing
import sys
import threading


def in_worker() -> bool:
    """True in a worker process (already apart from the process that started it)."""
    return multiprocessing.parent_process() is not None


def context():
    """fork starts a worker in milliseconds, spawn re-imports everything; fork
    only on Linux while this process runs no other thread, where it is safe."""
    fork_safe = sys.platform.startswith("linux") and threading.active_count() == 1
    return multiprocessing.get_context("fork" if fork_safe else "spawn")
