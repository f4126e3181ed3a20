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


def _run_spatial(study, out, *, scheduler, workers, convergence_step, **options):
    """A spatial study (issue 35): a grid sweep in this process, without the planar run's
    options it does not have yet (refused, naming them, before anything is created)."""
    from ..errors import ConfigError
    from .spatial import run_spatial

    if study.search.strategy != "grid":
        raise ConfigError("design.strategy", study.search.strategy,
                          "a spatial study (mechanism delta) runs a grid only so far")
    for name, value in (("scheduler", scheduler), ("workers", workers),
                        ("convergence_step", convergence_step)):
        if value is not None:
            raise ConfigError(name, value, "is not available for a spatial study yet")
    if study.search.constraints:
        raise ConfigError("design.constraints", dict(study.search.constraints),
                          "are not available for a spatial study yet")
    if study.build is not None:
        raise ConfigError("build", study.to_dict().get("build"),
                          "a spatial study has no build rule yet (its joints and links are not"
                          " modelled): remove the [build] table")
    return run_spatial(study, out, **options)


def _temporary_run_directory() -> str:
    """A new, empty temporary directory for a run, removed (with what the run wrote there)
    when the process exits."""
    import atexit
    import shutil
    import tempfile

    path = tempfile.mkdtemp(prefix="samm-run-")
    atexit.register(shutil.rmtree, path, ignore_errors=True)
    return path


def run_study(study, out: str | os.PathLike | None = None, *, resume: bool = False,
              chunk_size: int = DEFAULT_CHUNK_SIZE,
              threads: int | None = None, progress=None,
              scheduler: str | None = None, workers: int | None = None,
              convergence_step: float | None = None,
              baseline: str | os.PathLike | None = None) -> StudyResult:
    """Run the whole study into the run directory ``out`` (see :mod:`samm.runs`).

    Parameters
    ----------
    study, resume, chunk_size, threads, scheduler, workers
        As :func:`samm.sweep.run_sweep` takes them.
    out : path-like, optional
        The run directory. None: a new temporary directory (``samm-run-*`` in the system's
        temporary folder, ``result.path``), removed when the Python process exits: for a
        notebook's look at a small study. Not with ``resume``.
    progress : bool or callable, optional
        True or False: force the terminal's progress line on or off (default: on a terminal,
        not in CI). A callable ``progress(stage, done, total)`` is called instead, in this
        thread, as each stage advances: ``"sweep"`` (designs of the grid) or ``"search"``
        (evaluations of an NSGA search), then ``"final"`` (the kept candidates re-mapped at
        the final step); with ``convergence_step``, ``"convergence sweep"`` and
        ``"convergence final"`` after them. Within a stage ``done`` increases strictly and
        ends at ``total`` (a resumed sweep starts where it stopped).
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
    if progress is not None and not (isinstance(progress, bool) or callable(progress)):
        raise TypeError("progress must be True, False, None or a callable"
                        f" progress(stage, done, total); got {type(progress).__name__}")
    if out is None:
        if resume:
            raise ValueError("resume needs the run directory (out) of the run to resume")
        out = _temporary_run_directory()
    t_start = time.perf_counter()
    if getattr(study.mechanism, "spatial", False):
        return _run_spatial(study, out, resume=resume, chunk_size=chunk_size, threads=threads,
                            progress=progress, scheduler=scheduler, workers=workers,
                            convergence_step=convergence_step, t_start=t_start)
    if study.search.strategy != "grid":
        return run_search(study, out, resume=resume, threads=threads, progress=progress,
                          scheduler=scheduler, workers=workers, baseline=baseline,
                          t_start=t_start)
    return run_grid(study, out, resume=resume, chunk_size=chunk_size, threads=threads,
                    progress=progress, scheduler=scheduler, workers=workers,
                    convergence_step=convergence_step, t_start=t_start)
