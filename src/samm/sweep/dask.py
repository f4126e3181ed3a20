"""The sweep on a Dask cluster: an existing one (``--scheduler``) or a local one (``--workers``).

Chunks of designs run as tasks (:func:`chunk_task`) that take the study itself (a frozen,
picklable :class:`samm.study.Study`; this module never imports :mod:`samm.study`); the client
writes each result as it arrives. Dask itself is imported only when asked for:
``import samm`` never imports it.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from ..designs import DesignSpace, design_space
from ..io.store import study_hash
from .engine import sweep_designs

__all__ = ["chunk_task", "dask_client", "max_local_workers", "sweep_on_cluster", "warm_up"]

_WORKERS_PER_CPU = 4


def max_local_workers() -> int:
    """The most worker processes a local cluster (``--workers``) may start: 4 per CPU of this
    machine (each is a Python process with NumPy and Numba loaded: ``--workers 214`` started
    189 processes before its first chunk, found by ``benchmarks/probe_hostile.py``)."""
    import os

    return _WORKERS_PER_CPU * (os.cpu_count() or 1)



@contextlib.contextmanager
def dask_client(scheduler: str | None = None, workers: int | None = None, *,
                timeout: float = 10.0) -> Iterator[object]:
    """A Dask client for the sweep, or None to run in this process.

    Parameters
    ----------
    scheduler : str, optional
        Address of a running scheduler, e.g. ``tcp://10.0.0.5:8786``.
    workers : int, optional
        Start a local cluster of this many worker processes (one thread each, Numba single
        threaded in each) for the duration of the block.
    timeout : float
        Seconds to wait for the scheduler.

    Yields
    ------
    distributed.Client or None
    """
    if scheduler is not None and workers is not None:
        raise ValueError("give a scheduler address or a number of workers, not both")
    if scheduler is None and workers is None:
        yield None
        return
    try:
        from distributed import Client, LocalCluster
    except ImportError:  # pragma: no cover - the extra is part of samm[all]
        from ..errors import SammError

        raise SammError("distributed runs need Dask: pip install 'samm[dask]'") from None
    if scheduler is not None:
        try:
            client = Client(scheduler, timeout=timeout)
        except (OSError, TimeoutError) as exc:
            from ..errors import SammError

            raise SammError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
        with client:
            yield client
        return
    if not (isinstance(workers, int) and workers >= 1):
        raise ValueError(f"workers must be a positive integer, got {workers!r}")
    if workers > max_local_workers():
        raise ValueError(f"workers = {workers}: a local cluster runs at most"
                         f" {max_local_workers()} worker processes on this machine"
                         f" ({_WORKERS_PER_CPU} per CPU)")
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                      dashboard_address=None, env={"NUMBA_NUM_THREADS": "1"}) as cluster, \
            Client(cluster, timeout=timeout) as client:
        yield client


_SPACES: dict[str, DesignSpace] = {}


def chunk_task(study, start: int, stop: int) -> dict[str, np.ndarray]:
    """Rows of designs ``start:stop`` of a study: a Dask task.

    Workers receive the study itself (a frozen :class:`samm.study.Study`, pickled), never
    closures over the client's state; each worker process builds the design space once per
    study (keyed by the study's hash) and keeps it.
    """
    key = study_hash(study.to_dict())
    if key not in _SPACES:
        _SPACES.clear()
        _SPACES[key] = design_space(study)
    return sweep_designs(_SPACES[key], start, stop, study.workspace)


def sweep_on_cluster(store, study, client, bar, done: int, on_chunk, finish_write) -> None:
    """Run the pending chunks as Dask tasks; the client writes each result as it arrives.

    The client writes (not the workers): one writer keeps the manifest consistent and the
    workers need no shared file system; a chunk's rows are small. A task whose worker dies is
    rerun elsewhere by the scheduler, and a chunk is written once, when its result arrives.
    """
    from distributed import as_completed

    queue = iter(store.pending())
    # A bounded number of tasks in flight keeps the client's memory flat for any study size.
    n_workers = len(client.scheduler_info().get("workers", {}))
    in_flight = max(2, 2 * n_workers)

    def submit(i: int):
        start, stop = store.chunk_range(i)
        return client.submit(chunk_task, study, start, stop, retries=3, pure=False,
                             key=f"samm-chunk-{store.study_hash[:12]}-{i}")

    chunk_of = {}
    for i in queue:
        chunk_of[submit(i)] = i
        if len(chunk_of) >= in_flight:
            break
    running = as_completed(list(chunk_of))
    # The next task is submitted before this result is written, and the writing (Parquet,
    # fsync) runs in one background thread, so the workers are not paced by the client's disk.
    with ThreadPoolExecutor(max_workers=1, thread_name_prefix="samm-writer") as writer:
        pending_write = None
        for fut in running:
            i = chunk_of.pop(fut)
            rows = fut.result()
            fut.release()
            nxt = next(queue, None)
            if nxt is not None:
                new = submit(nxt)
                chunk_of[new] = nxt
                running.add(new)
            if pending_write is not None:
                finish_write(*pending_write, on_chunk)
            pending_write = (writer.submit(store.write_chunk, i, rows), i)
            start, stop = store.chunk_range(i)
            done += stop - start
            bar.update(done)
        if pending_write is not None:
            finish_write(*pending_write, on_chunk)



def warm_up(study) -> None:
    """Compile the kernels (or load their cache) and build the design space on a worker."""
    chunk_task(study, 0, 1)
