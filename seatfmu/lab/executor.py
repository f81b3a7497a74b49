"""The one executor: where the FMU runs of sweeps, plans, studies, fits and
optimisations execute.

``Executor`` opens one place to run, kept for as long as its block lasts
(every batch of a sweep's bisection, a fit's Jacobians, an optimiser's
rounds reuses the same workers and their loaded FMUs):

- ``client``: an open dask.distributed Client (the caller keeps it), or
  ``scheduler``: the address of a running Dask scheduler;
- else ``inline`` (default with one worker): this process, one run after
  another, no start-up cost;
- else a pool of ``workers`` worker processes (default: all cores), started
  by fork where that is safe (milliseconds, not the seconds a local Dask
  cluster takes), each loading the FMU once, before its first job, from one
  unpacked copy made here and removed when the block ends however it ends.
  If the block ends by an error, Ctrl-C or SIGTERM the workers are
  terminated, not waited for.

An FMU of another exporter (``mapping`` not our own) never runs in the
caller's process: it gets a worker process even for one job (so that its
crash cannot take ours down), unless this process is a worker already.

In a process pool every FMU call runs under a watchdog (seatfmu.fmu.watchdog):
a worker stuck in one call for ``step_timeout`` seconds is killed, and a
worker that dies is named by the FMU, the call and its time (a RunError
either way). Each worker dies with this process however it ends
(PR_SET_PDEATHSIG, Linux), and its temporary files (an FMU a job unpacks)
go into the pool's own directory, removed when the block ends. On Dask the
scheduler's workers are their own: no watchdog there.

A job is ``fn(item, *args)``, a module-level function; it finds its FMU with
``worker_fmu(executor.fmu_file, executor.mapping)``, which loads it once per
worker (and once per process when inline) and reuses it. ``map`` returns the
results in item order whatever order the workers finish in, so a batch's
outcome does not depend on the number of workers or where they run.
"""

from __future__ import annotations

import logging
import os
import shutil
import tempfile
import threading
import zipfile
from collections import OrderedDict

from ..errors import RunError
from ..fmu import watchdog

_local = threading.local()
_CACHED_FMUS = 8  # FMUs kept loaded per worker thread (a study of one FMU needs one)


def worker_fmu(fmu_file: str, mapping=None, controller=None):
    """One SeatFMU per worker thread, FMU file and mapping, loaded on first
    use and kept warm (``mapping``: another seat FMU's, seatfmu.fmu.mapping;
    ``controller``: a seatfmu.fmu.closed_loop.Controller, the seat then a
    ClosedLoopFMU with it in the loop)."""
    from ..fmu import SeatFMU

    cache = getattr(_local, "fmus", None)
    if cache is None or _local.pid != os.getpid():
        # a forked worker starts with none: closing a copy of the parent's would remove the parent's files
        cache = _local.fmus = OrderedDict()
        _local.pid = os.getpid()
    key = (str(fmu_file), None if mapping is None else repr(mapping.at(fmu_file)),
           None if controller is None else repr(controller))
    if key not in cache:
        name = f"worker-{os.getpid()}-{threading.get_ident()}"
        if controller is not None:
            from ..fmu.closed_loop import ClosedLoopFMU

            cache[key] = ClosedLoopFMU(fmu_file, controller, instance_name=name)
        else:
            cache[key] = SeatFMU(fmu_file, instance_name=name, mapping=None if mapping is None else mapping.at(fmu_file))
        while len(cache) > _CACHED_FMUS:
            cache.popitem(last=False)[1].close()
    cache.move_to_end(key)
    return cache[key]


def _process_init(fmu_file: str | None, mapping, scratch: str | None = None) -> None:
    import signal
    from multiprocessing.util import Finalize

    # The parent alone handles Ctrl-C (the terminal sends it to every process
    # of the group) and stops its workers; a worker told to terminate just
    # ends (a forked worker inherits the parent's handlers).
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    _die_with_parent()
    if scratch is not None:
        # the worker's temporary files go into the run's directory, which the parent removes
        # even after a worker was killed; its beat goes beside them
        tempfile.tempdir = os.path.join(scratch, "tmp")
        watchdog.start(os.path.join(scratch, "beats"))
    Finalize(None, _close_fmus, exitpriority=10)  # a worker ending normally frees its FMUs
    if fmu_file is not None:  # warm before the first job: the start-up is not in any batch
        worker_fmu(fmu_file, mapping)


def _die_with_parent() -> None:
    """On Linux the kernel kills this worker when its parent dies, however it
    dies (SIGKILL included: no worker is left running a sweep for nobody)."""
    import sys

    if not sys.platform.startswith("linux"):
        return
    import ctypes
    import multiprocessing
    import signal

    PR_SET_PDEATHSIG = 1
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    except (OSError, AttributeError):
        return
    parent = multiprocessing.parent_process()
    if parent is not None and os.getppid() != parent.pid:  # it died before the prctl: go now
        os._exit(1)


def _close_fmus() -> None:
    cache = getattr(_local, "fmus", None)
    if cache is not None and _local.pid == os.getpid():
        while cache:
            try:
                cache.popitem()[1].close()
            except Exception:  # a worker's exit is no place to report an FMU that fails to free itself
                pass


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


class Executor:
    """An open place to run (see the module). After ``__enter__``:
    ``kind`` ("inline", "processes" or "dask"), ``client`` (Dask's, else
    None), ``fmu_file`` (the path the jobs load: an unpacked copy in a
    process pool; None when the jobs need no FMU), ``mapping`` (another seat
    FMU's, at ``fmu_file``; None for ours) and ``workers``.

    ``fmu``: whether the jobs use the executor's FMU (``fmu_file``, default
    the mapping's or this project's); ``log_file``: on Dask, distributed's
    logging goes to that file, not stderr, while the executor is open."""

    def __init__(self, workers: int | None = None, *, fmu: bool = True, fmu_file=None, mapping=None,
                 scheduler: str | None = None, client=None, inline: bool | None = None, log_file=None,
                 step_timeout: float | None = None):
        self.workers = max(1, int(workers or os.cpu_count() or 1))
        self._want_fmu, self._source, self._mapping = fmu, fmu_file, mapping
        self._scheduler, self._given_client, self._log_file = scheduler, client, log_file
        self._inline = (self.workers == 1) if inline is None else inline
        self.kind = self.client = self.fmu_file = self.mapping = None
        self._pool = self._scratch = self._own_client = self._old_handlers = None
        self.step_timeout = watchdog.step_timeout() if step_timeout is None else float(step_timeout)
        self._watch = None  # the workers' beats (seatfmu.fmu.watchdog), in a process pool
        self._seen_workers: dict = {}  # pid -> process, kept to name one that died

    # -- opening and closing ------------------------------------------------------

    def __enter__(self):
        from ..fmu import worker as fmu_worker

        mapping = self._mapping
        foreign = mapping is not None and not mapping.native
        source = None
        if self._want_fmu:
            from ..fmu import fmu_path

            source = str(self._source or (mapping.path if mapping is not None else fmu_path()))
        try:
            if self._given_client is not None or self._scheduler:
                self.kind, self.fmu_file = "dask", source  # the workers load the file where they run
                self._open_dask()
            elif self._inline and not (foreign and not fmu_worker.in_worker()):
                self.kind, self.fmu_file = "inline", source
            else:
                self.kind = "processes"
                # one directory for the run's files: the unpacked FMU, the workers' beats and their
                # temporary files (an FMU a job unpacks itself), removed however the workers end
                self._scratch = tempfile.mkdtemp(prefix="seatfmu-workers-")
                for sub in ("beats", "tmp"):
                    os.mkdir(os.path.join(self._scratch, sub))
                self.fmu_file = self._unpack(source) if source is not None else None
                self.mapping = None if mapping is None else mapping.at(self.fmu_file or mapping.path)
                from concurrent.futures import ProcessPoolExecutor

                self._watch = watchdog.Watch(os.path.join(self._scratch, "beats"), self.step_timeout)
                self._pool = ProcessPoolExecutor(self.workers, mp_context=fmu_worker.context(),
                                                 initializer=_process_init,
                                                 initargs=(self.fmu_file, self.mapping, self._scratch))
            if self.kind != "processes":
                self.mapping = None if mapping is None else mapping.at(self.fmu_file or mapping.path)
        except BaseException:
            self._close(failed=True)
            raise
        return self

    def __exit__(self, exc_type, *exc):
        self._close(failed=exc_type is not None)

    def _unpack(self, source: str) -> str:
        """One unpacked copy for every worker, loaded in place (a worker killed
        at the end could not remove a copy of its own)."""
        if os.path.isdir(source):
            return source
        unzip_dir = os.path.join(self._scratch, "fmu")
        with zipfile.ZipFile(source) as zf:
            zf.extractall(unzip_dir)
        return unzip_dir

    def _open_dask(self) -> None:
        if self._given_client is not None:
            self.client = self._given_client
            return
        from dask.distributed import Client

        if self._log_file is not None:
            self._old_handlers = _log_to(self._log_file)
        self.client = self._own_client = Client(self._scheduler, timeout=10)

    def _close(self, failed: bool) -> None:
        try:
            if self._pool is not None:
                if not failed:
                    self._pool.shutdown()
                else:
                    # ProcessPoolExecutor has no public way to stop running workers
                    # before Python 3.14 (terminate_workers): end them ourselves.
                    processes = list((getattr(self._pool, "_processes", None) or {}).values())
                    self._pool.shutdown(wait=False, cancel_futures=True)
                    for p in processes:
                        p.terminate()
                    for p in processes:
                        p.join(5)
                self._pool = None
            if self._own_client is not None:
                self._own_client.close()
                self._own_client = None
        finally:
            if self._scratch is not None:
                shutil.rmtree(self._scratch, ignore_errors=True)
                self._scratch = None
            if self._old_handlers is not None:
                _restore_log(self._old_handlers)
                self._old_handlers = None

    # -- running ------------------------------------------------------------------

    def as_completed(self, fn, items, *args, return_exceptions: bool = False):
        """``(index, fn(items[index], *args))`` as each job finishes. A job's
        exception propagates (``return_exceptions``: it is yielded as the
        result instead); a worker process that dies (the FMU crashed) is a
        RunError."""
        items = list(items)
        if self.kind == "inline":
            for i, item in enumerate(items):
                try:
                    result = fn(item, *args)
                except Exception as exc:
                    if not return_exceptions:
                        raise
                    result = exc
                yield i, result
            return
        if self.kind == "dask":
            from dask.distributed import as_completed

            futures = [self.client.submit(fn, item, *args, pure=False) for item in items]
            index = {f.key: i for i, f in enumerate(futures)}
            try:
                for future in as_completed(futures):
                    yield index[future.key], self._outcome(future.result, return_exceptions)
            except BaseException:
                for f in futures:
                    f.cancel()
                raise
            return
        from concurrent.futures import FIRST_COMPLETED, wait

        futures = {self._pool.submit(fn, item, *args): i for i, item in enumerate(items)}
        self._seen_workers.update(self._workers())
        pending = set(futures)
        poll = min(1.0, self.step_timeout / 4)
        try:
            while pending:
                finished, pending = wait(pending, timeout=poll, return_when=FIRST_COMPLETED)
                for future in finished:
                    yield futures[future], self._outcome(future.result, return_exceptions)
                self._seen_workers.update(self._workers())
                if pending:  # also while other workers finish jobs: one of them may hang meanwhile
                    self._check_hang()
        except BaseException:
            for f in futures:
                f.cancel()
            raise

    def _workers(self) -> dict:
        """pid -> process of the pool's workers (ProcessPoolExecutor keeps them in _processes)."""
        return dict(getattr(self._pool, "_processes", None) or {})

    def _fmu_name(self) -> str:
        source = self._source or (self._mapping.path if self._mapping is not None else None)
        if source is None and self._want_fmu:
            from ..fmu import fmu_path

            source = fmu_path()
        return os.path.basename(str(source)) if source is not None else "the FMU"

    def _check_hang(self) -> None:
        """A worker stuck in one FMU call for step_timeout seconds: killed, and named."""
        import signal

        hung = self._watch.hung(self._workers())
        if hung is None:
            return
        pid, call, t = hung
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        raise RunError(f"{self._fmu_name()}: {watchdog.describe(call, t)} did not return within "
                       f"{self.step_timeout:g} s (the step timeout); its worker process was stopped")

    def _outcome(self, result, return_exceptions: bool):
        from concurrent.futures.process import BrokenProcessPool

        try:
            return result()
        except BrokenProcessPool:
            raise RunError(self._death()) from None
        except Exception as exc:
            if not return_exceptions:
                raise
            return exc

    def _death(self) -> str:
        """What a worker's death says: the FMU, the call it was in, the signal."""
        import signal
        import time

        # The pool is broken: its workers are ending, the dead one ended. The pool's own thread reaps
        # them too, and a join that loses that race reads no exit code for a moment: ask again.
        deadline = time.monotonic() + 5.0
        for p in self._seen_workers.values():
            while p.exitcode is None and time.monotonic() < deadline:
                p.join(0.05)
        # the one that died first, not those the broken pool terminated after it
        dead = sorted(((pid, p.exitcode) for pid, p in self._seen_workers.items() if p.exitcode not in (None, 0)),
                      key=lambda d: d[1] == -signal.SIGTERM)
        for pid, code in dead:
            beat = self._watch.read(pid) if self._watch is not None else None
            if beat is not None and beat[1]:
                return (f"{self._fmu_name()}: the worker process running it died in "
                        f"{watchdog.describe(beat[1], beat[2])} ({watchdog.exit_reason(code)})")
            return f"a worker process died outside any FMU call ({watchdog.exit_reason(code)})"
        return "a worker process died while running the FMU (did the FMU crash?)"

    def map(self, fn, items, *args, on_done=None) -> list:
        """[fn(item, *args) for item in items] on the workers, in item order.
        An exception in ``fn`` propagates (let ``fn`` catch what it can
        report). ``on_done()`` is called as each item finishes (progress)."""
        items = list(items)
        out = [None] * len(items)
        for i, result in self.as_completed(fn, items, *args):
            out[i] = result
            if on_done is not None:
                on_done()
        return out
