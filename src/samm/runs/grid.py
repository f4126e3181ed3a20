"""A grid study: the sweep of its design space into the run store, then the selection and the
final re-mapping (:func:`samm.runs.finish.select_and_rank`); with ``convergence_step``, the same
again at a second sweep step into ``convergence/``."""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

from ..designs import design_space
from ..io.layout import CONVERGENCE, SUMMARY, RunLayout
from ..io.run import table_digests
from ..sweep import open_run, sweep_into
from ..sweep.budget import check_work
from .convergence import at_sweep_step, second_sweep
from .finish import select_and_rank
from .options import StudyResult

__all__ = ["run_grid"]


def run_grid(study, out: Path, *, resume, chunk_size, threads, progress, scheduler, workers,
             convergence_step, t_start) -> StudyResult:
    """:func:`samm.runs.run_study` for ``design.strategy = "grid"``, its options checked."""
    from ..sweep.dask import dask_client

    # Bound the work before anything is allocated or created (the final step included: a
    # study must not fail after its whole sweep).
    space = design_space(study)
    check_work(study, space, threads=threads, chunk_size=chunk_size)
    if convergence_step is not None:
        check_work(study, space, threads=threads, chunk_size=chunk_size,
                   step=convergence_step, step_key="convergence_step", final=False)
    with dask_client(scheduler, workers) as client:  # connect before creating the run
        options = {"chunk_size": chunk_size, "threads": threads, "progress": progress,
                   "client": client}
        return _run(study, Path(out), space, resume=resume, t_start=t_start,
                    convergence_step=convergence_step, **options)


def _prefixed(progress, prefix: str):
    """A progress callback whose stages are named with ``prefix`` (the second sweep's), or
    ``progress`` itself when it is not a callable (a flag for the line)."""
    if not callable(progress):
        return progress
    return lambda stage, done, total: progress(prefix + stage, done, total)


def _run(study, out: Path, space, *, resume, t_start, convergence_step, chunk_size, threads,
         progress, client) -> StudyResult:
    store = open_run(study, out, space, resume=resume, chunk_size=chunk_size, threads=threads)
    with store.lock():
        sweep = sweep_into(store, space, study, progress=progress, client=client)
        result = select_and_rank(store, space, study, sweep, t_start, progress=progress)
        if convergence_step is not None:
            t0 = time.perf_counter()
            second_dir = out / CONVERGENCE
            second = _run(at_sweep_step(study, convergence_step), second_dir, space,
                          resume=resume and RunLayout(second_dir).manifest.exists(),
                          t_start=t0, convergence_step=None, chunk_size=chunk_size,
                          threads=threads, progress=_prefixed(progress, "convergence "),
                          client=client)
            summary = result.summary
            summary = summary.replace(
                convergence=dataclasses.replace(summary.convergence,
                                                second_sweep=second_sweep(result, second)),
                timings=dataclasses.replace(summary.timings,
                                            convergence_s=time.perf_counter() - t0,
                                            total_s=time.perf_counter() - t_start))
            result = dataclasses.replace(result, summary=summary)
        # the tables' checksums, which every reader checks (one damage policy, issue 30)
        result = dataclasses.replace(result, summary=result.summary.replace(
            tables=table_digests(store.path)))
        store.write_json(SUMMARY, result.summary.to_json())
    return result
