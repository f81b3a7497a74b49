"""The one executor (seatfmu.lab.executor): results in item order whatever
order the workers finish in; one FMU per worker, loaded once and kept warm
across batches from one unpacked copy that is gone when the executor closes
(also after an error); another exporter's FMU never in this process; a
worker that dies is one RunError; the old import paths still work."""

import dataclasses
import os
import time
from pathlib import Path

import pytest

from seatfmu.errors import RunError
from seatfmu.fmu import fmu_path, own_mapping
from seatfmu.lab.executor import Executor, worker_fmu


def _slow_first(item):
    time.sleep(0.3 if item == 0 else 0.0)  # the first item finishes last
    return item * item


def _whose_fmu(item, fmu_file, mapping):
    fmu = worker_fmu(fmu_file, mapping)
    return os.getpid(), id(fmu), fmu_file


def _pid(item):
    return os.getpid()


def _fail(item):
    if item == 1:
        raise ValueError(f"item {item} refused")
    return item


def _die(item):
    os._exit(3)  # an FMU that crashes its process


@pytest.mark.parametrize("workers", [1, 2])
def test_results_come_in_item_order(workers):
    with Executor(workers, fmu=False) as ex:
        assert ex.kind == ("inline" if workers == 1 else "processes")
        done = []
        assert ex.map(_slow_first, range(5), on_done=lambda: done.append(1)) == [0, 1, 4, 9, 16]
        assert len(done) == 5
        if workers == 2:  # the slow first item really finished last
            assert [i for i, _ in ex.as_completed(_slow_first, range(3))][-1] == 0


def test_each_worker_loads_the_fmu_once_across_batches_from_one_unpacked_copy():
    with Executor(2, fmu_file=fmu_path()) as ex:
        unpacked = Path(ex.fmu_file)
        assert unpacked.is_dir() and (unpacked / "modelDescription.xml").is_file()
        first = ex.map(_whose_fmu, range(8), ex.fmu_file, ex.mapping)
        second = ex.map(_whose_fmu, range(8), ex.fmu_file, ex.mapping)
    pids = {pid for pid, _, _ in first + second}
    assert len(pids) <= 2 and os.getpid() not in pids
    for pid in pids:  # one FMU object per worker, the same in both batches
        assert len({fmu for p, fmu, _ in first + second if p == pid}) == 1
    assert {f for _, _, f in first + second} == {str(unpacked)}
    assert not unpacked.exists()


def test_an_error_ends_the_workers_and_removes_the_copy():
    with pytest.raises(ValueError, match="item 1 refused"):
        with Executor(2, fmu_file=fmu_path()) as ex:
            unpacked = Path(ex.fmu_file)
            ex.map(_fail, range(4))
    assert not unpacked.exists()
    with Executor(2, fmu=False) as ex:  # or kept as a result, for a caller that reports it
        out = dict(ex.as_completed(_fail, range(3), return_exceptions=True))
    assert out[0] == 0 and out[2] == 2 and isinstance(out[1], ValueError)


def test_another_exporters_fmu_runs_in_a_worker_process_even_alone():
    foreign = dataclasses.replace(own_mapping(), native=False)
    with Executor(1, mapping=foreign) as ex:
        assert ex.kind == "processes"
        assert ex.map(_pid, [0]) != [os.getpid()]
    with Executor(1, mapping=own_mapping()) as ex:  # ours may run here
        assert ex.kind == "inline" and ex.map(_pid, [0]) == [os.getpid()]


def test_a_worker_that_dies_is_one_run_error():
    with pytest.raises(RunError, match="worker process died"):
        with Executor(2, fmu=False) as ex:
            ex.map(_die, range(2))


def test_old_import_paths():
    from seatfmu.workflows import cluster

    assert cluster.worker_fmu is worker_fmu and cluster.Pool is Executor
    with cluster.cluster(fmu=False, inline=True) as pool:
        assert pool.client is None and pool.map(_slow_first, [2, 3]) == [4, 9]


def test_a_sweep_on_a_dask_scheduler_gives_the_rows_of_this_process():
    """--scheduler ADDRESS: the same runs on a running Dask cluster, the
    same rows to the bit (each run starts from rest on a warm FMU)."""
    distributed = pytest.importorskip("dask.distributed")
    from seatfmu.fmu import presets
    from seatfmu.lab.sweep import sweep

    p, freqs = presets.parameters("isri"), [1.0, 1.7, 2.6, 4.0]
    here = sweep(p, [0.025], freqs, vehicle_frequency_hz=2.6, workers=1, progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=":0") as cluster:
        there = sweep(p, [0.025], freqs, vehicle_frequency_hz=2.6, scheduler=cluster.scheduler_address,
                      progress=False)
    assert there.rows == here.rows and there.summary == here.summary
