"""Where a workflow's many FMU runs execute: the one executor,
seatfmu.lab.executor (this module keeps its old names).

``cluster(...)`` opens an Executor and closes it when the block ends:
``client`` (an open dask.distributed Client) or ``scheduler`` (a running
Dask scheduler's address); else ``inline=True``: this process (what
``--workers 1`` means); else a pool of ``workers`` worker processes, each
loading one unpacked copy of the FMU once. ``Pool`` is the Executor.
"""

from __future__ import annotations

from contextlib import contextmanager

from ..lab.executor import Executor, worker_fmu

Pool = Executor
__all__ = ["Executor", "Pool", "cluster", "worker_fmu"]


@contextmanager
def cluster(fmu: bool = True, scheduler: str | None = None, workers: int | None = None, client=None,
            inline: bool = False, log_file=None, mapping=None):
    """Yield an open Executor (seatfmu.lab.executor): ``fmu`` whether the
    runs need the FMU (``pool.fmu_file``); ``mapping`` another seat FMU,
    which never runs in this process, even when ``inline`` asks for it."""
    with Executor(workers, fmu=fmu, mapping=mapping, scheduler=scheduler, client=client, inline=inline,
                  log_file=log_file) as pool:
        yield pool
