""":func:`run_study`, the one entry of a whole study (``samm optimize``): its options checked,
then a grid sweep (:mod:`.grid`) or a search (:mod:`.search`)."""

from __future__ import annotations

import os
import time

from ..sweep import DEFAULT_CHUNK_SIZE
from .grid import run_grid
from .options import StudyResult, check_run_options
from .search import run_search

__all__ = ["run_study"]


def run_study(study, out: str | os.PathLike, *, resume: bool = False,
              chunk_size: int = DEFAULT_CHUNK_SIZE,
              threads: int | None = None, progress: bool | None = None,
              scheduler: str | None = None, workers: int | None = None,
              convergence_step: float | None = None,
              baseline: str | os.PathLike | None = None) -> StudyResult:
    """Run the whole study into the run directory ``out`` (see :mod:`samm.runs`).

    Parameters
    ----------
    study, out, resume, chunk_size, threads, progress, scheduler, workers
        As :func:`samm.sweep.run_sweep` takes them.
    convergence_step : float or "auto", optional
        Also run the study with its sweep at this handle step, into ``out/convergence/``, and
        report the overlap of the two kept sets in ``summary["convergence"]["second_sweep"]``.
        It must differ from ``study.workspace.h_step``. Not with ``design.strategy =
        "nsga2"``. Checked, and ``"auto"`` resolved, by :func:`check_run_options`.
    baseline : path-like, optional
        With ``design.strategy = "nsga2"``: a finished grid run of the same objectives whose
        front the search's hypervolume is measured against (``summary["search"]``).

    Returns
    -------
    StudyResult

    Raises
    ------
    ConfigError
        If ``convergence_step`` or ``baseline`` does not fit the study
        (:func:`check_run_options`; a ConfigError is a ValueError), or if the sweep, the final
        re-mapping (or the convergence sweep) would need more memory than
        :func:`samm._checks.memory_limit` allows (:func:`samm.sweep.budget.check_work`):
        refused before the run directory is created.
    """
    convergence_step = check_run_options(study, convergence_step=convergence_step,
                                         baseline=baseline)
    t_start = time.perf_counter()
    if study.search.strategy != "grid":
        return run_search(study, out, resume=resume, threads=threads, progress=progress,
                          scheduler=scheduler, workers=workers, baseline=baseline,
                          t_start=t_start)
    return run_grid(study, out, resume=resume, chunk_size=chunk_size, threads=threads,
                    progress=progress, scheduler=scheduler, workers=workers,
                    convergence_step=convergence_step, t_start=t_start)
