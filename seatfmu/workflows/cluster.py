"""Where a workflow's many FMU runs execute: a Dask cluster, or this process.

Studies, fits and optimisations all hand plain parameter dicts and the FMU's
path to the workers, never FMU objects; each worker thread loads the FMU once
(``worker_fmu``) and reuses it.

``cluster()`` opens the place to run:
- ``client``: an existing dask.distributed Client (the caller keeps it);
- else ``scheduler``: the address of a running Dask scheduler;
- else, with ``inline=True``: this process, one run after another (no start-up cost;
  what ``--workers 1`` means for fits and optimisations);
- else a local cluster of ``workers`` single-threaded worker processes
  (default: all cores), which load one unpacked copy of the FMU in place,
  removed when the cluster closes (a worker process killed at the end cannot
  remove a copy of its own).

``log_file``: distributed's logging (the scheduler's, the nannies' and every
worker's, e.g. a task's traceback) goes to that file instead of stderr, for
as long as the cluster is open: a command's stderr keeps its own lines.

``Pool.map`` returns results in the order of its items whatever order the
workers finish in, so a batch's outcome does not depend on the number of
workers.
"""

from __future__ import annotations

import logging
import os
import shutil
import tempfile
import threading
import zipfile
from contextlib import contextmanager

_local = threading.local()


def worker_fmu(fmu_file: str, mapping=None):
    """One SeatFMU per worker thread and FMU file, loaded on first use
    (``mapping``: another seat FMU's, seatfmu.fmu.mapping)."""
    from ..fmu import SeatFMU

    cache = getattr(_local, "fmus", None)
    if cache is None:
        cache = _local.fmus = {}
    if fmu_file not in cache:
        cache[fmu_file] = SeatFMU(fmu_file, instance_name=f"worker-{threading.get_ident()}",
                                  mapping=None if mapping is None else mapping.at(fmu_file))
    return cache[fmu_file]


def _log_to(path) -> list:
    """Route the ``distributed`` logger (which does not propagate) to ``path``;
    returns the handlers it had, for :func:`_restore_log`."""
    log = logging.getLogger("distributed")
    old = list(log.handlers)
    handler = logging.FileHandler(path, mode="a", encoding="utf-8")
    handler.setFormatter(logging.Formatter("%(asctime)s %(process)d %(name)s - %(levelname)s - %(message)s"))
    for h in old:
        log.removeHandler(h)
    log.addHandler(handler)
    return old


def _restore_log(old: list) -> None:
    log = logging.getLogger("distributed")
    for h in list(log.handlers):
        log.removeHandler(h)
        h.close()
    for h in old:
        log.addHandler(h)


class _WorkerLogToFile:
    """A worker plugin: the worker process's distributed logging to the file
    (run again on a worker that restarts)."""

    name = "seatfmu-log-to-file"

    def __init__(self, path: str):
        self.path = path

    def setup(self, worker) -> None:
        _log_to(self.path)

    def teardown(self, worker) -> None:
        pass


class Pool:
    """An open place to run: ``client`` (None when inline), ``fmu_file``
    (the path the workers load, None when the runs need no FMU) and
    ``mapping`` (another seat FMU's, None for ours)."""

    def __init__(self, client, fmu_file: str | None, mapping=None):
        self.client = client
        self.fmu_file = fmu_file
        self.mapping = mapping

    def map(self, fn, items, *args, on_done=None) -> list:
        """[fn(item, *args) for item in items], on the workers; in item order.
        An exception in ``fn`` propagates (let ``fn`` catch what it can report).
        ``on_done()`` is called as each item finishes (progress)."""
        items = list(items)
        if self.client is None:
            out = []
            for item in items:
                out.append(fn(item, *args))
                if on_done is not None:
                    on_done()
            return out
        futures = [self.client.submit(fn, item, *args, pure=False) for item in items]
        if on_done is not None:
            from dask.distributed import as_completed

            for _ in as_completed(futures):
                on_done()
        return self.client.gather(futures)


@contextmanager
def cluster(fmu: bool = True, scheduler: str | None = None, workers: int | None = None, client=None,
            inline: bool = False, log_file=None, mapping=None):
    """Yield a Pool; close what was opened here when the block ends.
    ``fmu``: whether the runs need the FMU (its path is then ``pool.fmu_file``);
    ``mapping``: another seat FMU (seatfmu.fmu.mapping), which never runs in
    this process: in worker processes even when ``inline`` asks for one."""
    from ..fmu import worker as fmu_worker

    foreign = mapping is not None and not mapping.native
    inline = inline and client is None and not scheduler and not (foreign and not fmu_worker.in_worker())
    fmu_file = unzip_dir = None
    own_cluster = own_client = None
    old_handlers = None
    try:
        if fmu:
            from ..fmu import fmu_path

            fmu_file = str(mapping.path if mapping is not None else fmu_path())
            if client is None and not scheduler and not inline:
                unzip_dir = tempfile.mkdtemp(prefix="seatfmu-workers-")
                with zipfile.ZipFile(fmu_file) as zf:
                    zf.extractall(unzip_dir)
                fmu_file = unzip_dir
        if client is None and not inline:
            from dask.distributed import Client, LocalCluster

            if log_file is not None:
                old_handlers = _log_to(log_file)
            if scheduler:
                client = own_client = Client(scheduler, timeout=10)
            else:
                own_cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1,
                                           processes=True, dashboard_address=":0")
                client = own_client = Client(own_cluster)
            if log_file is not None and own_cluster is not None:  # a remote scheduler's workers log where they run
                from distributed.diagnostics.plugin import WorkerPlugin

                plugin = type("WorkerLogToFile", (_WorkerLogToFile, WorkerPlugin), {})(str(log_file))
                client.register_plugin(plugin)
        yield Pool(client, fmu_file, None if mapping is None else mapping.at(fmu_file))
    finally:
        if own_client is not None:
            own_client.close()
        if own_cluster is not None:
            own_cluster.close()
        if unzip_dir is not None:
            shutil.rmtree(unzip_dir, ignore_errors=True)
        if old_handlers is not None:
            _restore_log(old_handlers)
