"""Running a study's design sweep in this process: chunks of designs streamed to disk.

Every design of the study's design space (:mod:`samm.designs`) is swept chunk by chunk
(:mod:`samm.sweep.engine`) and each chunk written to the run directory (:mod:`samm.io.store`),
so an interrupted run resumes where it stopped and memory does not grow with the number of
designs. With a Dask client the chunks run as tasks on its cluster (:mod:`samm.sweep.dask`).
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

from .._jit import compile_seconds
from ..designs import DesignSpace, design_space
from ..io.layout import MANIFEST, SUMMARY, RunLayout
from ..io.store import RunDirectoryError, RunStore
from ..io.summary import SweepSummary
from ..workspaces.characteristics import Units
from .budget import check_work
from .engine import DEFAULT_CHUNK_SIZE, candidate_columns, sweep_designs
from .progress import Progress

__all__ = ["SWEEP_INDEPENDENT", "SweepResult", "open_run", "run_sweep", "sweep_into"]

SWEEP_INDEPENDENT: tuple[str, ...] = ("selection",)
"""The study's top-level tables that do not change the candidate table: a run resumed with a
study that differs only in them is the same sweep (the selection is run again)."""

@dataclass
class SweepResult:
    """What a sweep produced.

    Attributes
    ----------
    path : Path
        The run directory.
    candidates : Path
        ``candidates.parquet`` in it.
    n_designs, n_workspaces : int
    timings : dict
        ``compile_s`` (kernel compilation or cache load, before the clock starts) and
        ``sweep_s`` (mapping, characterization and writing of every chunk run in this call).
    resumed_chunks : int
        Chunks already finished when this call started.
    redone_chunks : tuple of int
        Chunks whose part failed verification on resume (damaged, truncated or replaced) and
        were computed again (:attr:`samm.io.store.RunStore.redone`).
    """

    path: Path
    candidates: Path
    n_designs: int
    n_workspaces: int
    timings: dict = field(default_factory=dict)
    resumed_chunks: int = 0
    redone_chunks: tuple[int, ...] = ()


def run_sweep(
    study,
    out: str | os.PathLike,
    *,
    resume: bool = False,
    chunk_size: int = DEFAULT_CHUNK_SIZE,
    threads: int | None = None,
    progress: bool | None = None,
    on_chunk: Callable[[int], None] | None = None,
    scheduler: str | None = None,
    workers: int | None = None,
) -> SweepResult:
    """Sweep every design of ``study`` into the run directory ``out``.

    Parameters
    ----------
    study : Study
    out : path-like
        The run directory: created (it must not hold a run) or, with ``resume``, continued (it
        must hold a run of the same study).
    resume : bool
        Continue an interrupted run.
    chunk_size : int
        Designs per chunk (one Parquet part each); a resumed run keeps its own.
    threads : int, optional
        Numba threads (default: all cores).
    progress : bool or callable, optional
        Force the progress line on or off (default: on a terminal, not in CI); or a callable
        ``progress(stage, done, total)`` called instead as the sweep advances (stage
        ``"sweep"``, ``done`` designs of ``total``, strictly increasing, ending at ``total``).
    on_chunk : callable, optional
        Called with each chunk index after it is written (for tests and tools).
    scheduler : str, optional
        Run the chunks as tasks on the Dask cluster at this address.
    workers : int, optional
        Run the chunks on a local Dask cluster of this many processes.

    Returns
    -------
    SweepResult

    Raises
    ------
    RunDirectoryError
        If ``out`` holds another run (or, resuming, no run or a different study), or another
        process is writing it.
    """
    import numba

    from .dask import dask_client

    space = design_space(study)
    check_work(study, space, threads=threads, chunk_size=chunk_size, final=False)
    # Connect first: an unreachable scheduler must not leave a new, empty run behind.
    with dask_client(scheduler, workers) as client:
        store = open_run(study, out, space, resume=resume, chunk_size=chunk_size,
                         threads=threads)
        with store.lock():
            result = sweep_into(store, space, study, progress=progress, on_chunk=on_chunk,
                                client=client)
            store.write_json(SUMMARY, SweepSummary(
                study=study.name, designs=result.n_designs, workspaces=result.n_workspaces,
                timings=result.timings, threads=numba.get_num_threads(),
                chunks=store.n_chunks, resumed_chunks=result.resumed_chunks,
                redone_chunks=tuple(result.redone_chunks)).to_json())
    return result


def open_run(study, out: str | os.PathLike, space: DesignSpace, *, resume: bool = False,
             chunk_size: int = DEFAULT_CHUNK_SIZE, threads: int | None = None) -> RunStore:
    """Create (or, with ``resume``, open) the run directory of a study; set the thread count.

    Resuming accepts the study the run was created with, or one that differs from it only in
    its ``[selection]`` table (:data:`SWEEP_INDEPENDENT`), which is then recorded in the run's
    manifest: the candidate table does not depend on the selection.

    Raises
    ------
    ValueError
        For a bad ``chunk_size`` or ``threads``.
    RunDirectoryError
        See :func:`run_sweep`.
    """
    import numba

    if not (isinstance(chunk_size, int) and chunk_size > 0):
        raise ValueError(f"chunk_size must be a positive integer, got {chunk_size!r}")
    if threads is None:  # process-wide in Numba: an earlier call's count must not stick
        threads = numba.config.NUMBA_NUM_THREADS
    if not (isinstance(threads, int) and 1 <= threads <= numba.config.NUMBA_NUM_THREADS):
        raise ValueError(f"threads must be between 1 and {numba.config.NUMBA_NUM_THREADS},"
                         f" got {threads!r}")
    numba.set_num_threads(threads)
    out = Path(out)
    study_dict = study.to_dict()
    columns = candidate_columns(space.base, study.workspace.layers, study.workspace.rectangle)
    if resume:
        if not RunLayout(out).manifest.exists():
            raise RunDirectoryError(out, f"holds no run to resume (no {MANIFEST})")
        # The sweep's identity is the study without its [selection]: a changed selection
        # re-selects a run's candidates without sweeping again.
        return RunStore.open(out, study=study_dict, may_differ_in=SWEEP_INDEPENDENT,
                             columns=columns)
    return RunStore.create(out, study=study_dict, n_designs=len(space), chunk_size=chunk_size,
                           columns=columns)



def _finish_write(future, i: int, on_chunk) -> None:
    future.result()  # re-raises a failed write here
    if on_chunk is not None:
        on_chunk(i)


def sweep_into(store: RunStore, space: DesignSpace, study, *, progress: bool | None = None,
               on_chunk: Callable[[int], None] | None = None, client=None) -> SweepResult:
    """Sweep the pending chunks of ``store`` (whose lock the caller holds) and finalize it.

    With a Dask ``client``, chunks run as tasks on its cluster and this process writes them.
    """
    resumed = len(store.finished)
    t0 = time.perf_counter()
    if client is None:
        sweep_designs(space, 0, 1, study.workspace)  # compile (or load the cache) first
    else:  # each worker compiles or loads its cache once
        from .dask import warm_up

        client.run(warm_up, study)
    compile_s = time.perf_counter() - t0
    compile_s0 = compile_seconds()  # kernels first called by the loop: compile_s, not sweep_s
    bar = Progress(len(space), progress)
    done = sum(store.chunk_range(i)[1] - store.chunk_range(i)[0] for i in store.finished)
    bar.start(done)
    t0 = time.perf_counter()
    if client is not None:
        from .dask import sweep_on_cluster

        sweep_on_cluster(store, study, client, bar, done, on_chunk, _finish_write)
        return _finish(store, study, space, bar, t0, compile_s, resumed, compile_s0)
    # Chunk i is written (Parquet, fsync) by one background thread while chunk i + 1 is
    # computed (the kernels release the GIL); at most two chunks are in memory at once.
    with ThreadPoolExecutor(max_workers=1, thread_name_prefix="samm-writer") as writer:
        pending_write = None
        for i in store.pending():
            start, stop = store.chunk_range(i)
            rows = sweep_designs(space, start, stop, study.workspace)
            if pending_write is not None:
                _finish_write(*pending_write, on_chunk)
            pending_write = (writer.submit(store.write_chunk, i, rows), i)
            done += stop - start
            bar.update(done)
        if pending_write is not None:
            _finish_write(*pending_write, on_chunk)
    return _finish(store, study, space, bar, t0, compile_s, resumed, compile_s0)



def _finish(store: RunStore, study, space: DesignSpace, bar, t0: float, compile_s: float,
            resumed: int, compile_s0: float | None = None) -> SweepResult:
    import pyarrow.parquet as pq

    candidates = store.finalize(Units.of_study(study).table_metadata(store.columns))
    sweep_s = time.perf_counter() - t0
    if compile_s0 is not None:
        later = compile_seconds() - compile_s0
        sweep_s, compile_s = sweep_s - later, compile_s + later
    bar.update(len(space), force=True)
    bar.close()
    n_ws = pq.ParquetFile(candidates).metadata.num_rows
    return SweepResult(store.path, candidates, len(space), n_ws,
                       {"compile_s": compile_s, "sweep_s": sweep_s}, resumed,
                       tuple(store.redone))

