"""Distributed sweeps on a real Dask LocalCluster (worker processes): identical results,
resume, and a worker killed mid-run."""

from __future__ import annotations

import os
import signal

import pyarrow.parquet as pq
import pytest

from samm.errors import SammError
from samm.study import load_study
from samm.sweep import run_sweep

distributed = pytest.importorskip("distributed")

STUDY = ["workspace.h_step=0.8", "design.q_step=2.2", "design.r_step=2.2"]


@pytest.fixture(scope="module")
def study():
    return load_study(overrides=STUDY)


@pytest.fixture(scope="module")
def reference(study, tmp_path_factory):
    out = tmp_path_factory.mktemp("ref") / "run"
    run_sweep(study, out, chunk_size=64, progress=False)
    return pq.read_table(out / "candidates.parquet")


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None,
                                  env={"NUMBA_NUM_THREADS": "1"}) as c:
        yield c


@pytest.mark.slow
def test_local_cluster_gives_identical_results(study, reference, tmp_path):
    result = run_sweep(study, tmp_path / "run", chunk_size=64, progress=False, workers=2)
    assert pq.read_table(result.candidates).equals(reference)


@pytest.mark.slow
def test_existing_scheduler_and_resume(study, reference, cluster, tmp_path):
    out = tmp_path / "run"

    class InterruptError(Exception):
        pass

    def stop_after_two(i, seen=[]):  # noqa: B006 - a counter across calls
        seen.append(i)
        if len(seen) == 2:
            raise InterruptError

    with pytest.raises(InterruptError):
        run_sweep(study, out, chunk_size=64, progress=False, on_chunk=stop_after_two)
    result = run_sweep(study, out, resume=True, progress=False,
                       scheduler=cluster.scheduler_address)
    assert result.resumed_chunks == 2
    assert pq.read_table(result.candidates).equals(reference)


@pytest.mark.slow
def test_a_killed_worker_is_survived(study, reference, cluster, tmp_path):
    with distributed.Client(cluster) as client:
        pids = list(client.run(os.getpid).values())
    killed = []

    def kill_one(i):
        if not killed:
            os.kill(pids[0], signal.SIGKILL)
            killed.append(pids[0])

    result = run_sweep(study, tmp_path / "run", chunk_size=32, progress=False,
                       scheduler=cluster.scheduler_address, on_chunk=kill_one)
    assert killed
    assert pq.read_table(result.candidates).equals(reference)
    manifest = (tmp_path / "run" / "manifest.json").read_text()
    assert '"finished"' in manifest


def test_scheduler_and_workers_are_exclusive(study, tmp_path):
    with pytest.raises(ValueError, match="not both"):
        run_sweep(study, tmp_path / "run", progress=False, scheduler="tcp://127.0.0.1:1",
                  workers=2)
    assert not (tmp_path / "run").exists()


@pytest.mark.slow
def test_unreachable_scheduler_leaves_no_run_behind(study, tmp_path):
    out = tmp_path / "run"
    with pytest.raises(SammError, match="cannot reach the Dask scheduler"):
        run_sweep(study, out, progress=False, scheduler="tcp://127.0.0.1:9")
    assert not out.exists()


def test_a_task_takes_the_study_itself(study):
    """The Dask task gets the pickled Study (the sweep never rebuilds it from tables through
    samm.study) and builds the design space once per study."""
    import pickle

    import numpy as np

    from samm.designs import design_space
    from samm.sweep import dask as sweep_dask
    from samm.sweep import sweep_designs

    copy = pickle.loads(pickle.dumps(study))
    assert copy == study
    rows = sweep_dask.chunk_task(copy, 2, 7)
    expected = sweep_designs(design_space(study), 2, 7, study.workspace)
    assert list(rows) == list(expected)
    for name in expected:
        np.testing.assert_array_equal(rows[name], expected[name])
    space = next(iter(sweep_dask._SPACES.values()))
    sweep_dask.chunk_task(pickle.loads(pickle.dumps(study)), 0, 1)
    assert next(iter(sweep_dask._SPACES.values())) is space  # kept, not rebuilt
