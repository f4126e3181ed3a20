"""A continuous search (``design.strategy = "nsga2"`` or ``"nsga3"``, :mod:`samm.optimizers`)
in place of the grid sweep: its goals, its run directory (one chunk per generation), the grid
baseline it is measured against, then the same selection and final re-mapping as a grid's."""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

import numpy as np

from ..io.layout import MANIFEST, SUMMARY, TABLES, RunLayout
from ..io.run import table_digests
from ..sweep.budget import check_search_work, check_work
from .finish import select_and_rank
from .options import StudyResult, baseline_study, selection_settings
from .space import run_design_space
from .summary import search_summary
from .tables import read_columns

__all__ = ["run_search", "search_goals"]


def run_search(study, out: Path, *, resume, threads, progress, scheduler, workers, baseline,
               t_start) -> StudyResult:
    """:func:`samm.runs.run_study` for a search, its options checked."""
    from ..sweep.dask import dask_client

    search = study.search
    check_work(study, _corners(study, search), threads=threads,
               chunk_size=search.population)
    check_search_work(study)  # before the run directory is made
    with dask_client(scheduler, workers) as client:
        return _run_search(study, Path(out), search, resume=resume, threads=threads,
                           progress=progress, client=client, baseline=baseline,
                           t_start=t_start)


def search_goals(study):
    """The search's :class:`samm.optimizers.Goals`: the objectives, thresholds and candidates
    of the study's ``[selection]``."""
    from ..optimizers import Goals

    settings = selection_settings(study)
    bounds = dict(settings.bounds())
    disc = study.search.constraints.get("workspace_disc")
    if disc is not None:  # a prescribed workspace: a bound on the inscribed radius
        lo, hi = bounds.get("inscribed_radius", (None, None))
        bounds["inscribed_radius"] = (disc if lo is None else max(lo, disc), hi)
    if "workspace_rect" in study.search.constraints:  # a bound on the rectangle scale
        from ..optimizers import RECT_SCALE

        bounds[RECT_SCALE] = (1.0, None)
    if study.build is not None and study.build.link_width is not None:  # issue 28
        from ..designs.buildability import CLEARANCE_COLUMN

        lo, hi = bounds.get(CLEARANCE_COLUMN, (None, None))
        w = study.build.link_width
        bounds[CLEARANCE_COLUMN] = (w if lo is None else max(lo, w), hi)
    return Goals(tuple((o.name, o.direction) for o in settings.objectives), bounds,
                 settings.candidates == "best_per_design")


def _open_search(study, out: Path, search, *, resume: bool, threads: int | None):
    """The run directory of a search: one chunk per generation. Unlike a sweep's, its identity
    includes ``[selection]`` (the objectives and thresholds steer the search)."""
    import numba

    from ..io.store import RunDirectoryError, RunStore
    from ..sweep import candidate_columns

    if threads is None:
        threads = numba.config.NUMBA_NUM_THREADS
    if not (isinstance(threads, int) and 1 <= threads <= numba.config.NUMBA_NUM_THREADS):
        raise ValueError(f"threads must be between 1 and {numba.config.NUMBA_NUM_THREADS},"
                         f" got {threads!r}")
    numba.set_num_threads(threads)
    columns = candidate_columns(study.mechanism, study.workspace.layers,
                                study.workspace.rectangle)
    if resume:
        if not RunLayout(out).manifest.exists():
            raise RunDirectoryError(out, f"holds no run to resume (no {MANIFEST})")
        return RunStore.open(out, study=study.to_dict(), columns=columns)
    return RunStore.create(out, study=study.to_dict(), n_designs=search.evaluations,
                           chunk_size=search.population, columns=columns)


def _run_search(study, out: Path, search, *, resume, threads, progress, client, baseline,
                t_start) -> StudyResult:
    from ..optimizers import search_into

    goals = search_goals(study)
    if search.strategy == "nsga3":  # refused before the run directory is created
        from ..optimizers.nsga2 import import_pymoo
        from ..optimizers.nsga3 import reference_directions

        import_pymoo(search.strategy)
        reference_directions(len(goals.objectives), search.population)
    base_columns = _baseline_columns(baseline, study) if baseline is not None else None
    store = _open_search(study, out, search, resume=resume, threads=threads)
    with store.lock():
        run = search_into(store, study, search, goals, client=client, progress=progress)
        result = select_and_rank(store, run.space, study, run.sweep, t_start,
                                 progress=progress)
        table = read_columns(run.sweep.candidates)
        _with_rectangle_scales(table, run.space, study)
        summary = result.summary.replace(
            search=_with_pivot_name(search_summary(table, goals, search, run.feasible,
                                                   base_columns, baseline), study),
            timings=dataclasses.replace(result.summary.timings,
                                        total_s=time.perf_counter() - t_start),
            tables=table_digests(store.path))  # which every reader checks (issue 30)
        result = dataclasses.replace(result, summary=summary)
        store.write_json(SUMMARY, summary.to_json())
    return result


def _with_pivot_name(summary, study):
    """The search summary with ``pivot_spacing`` among its constraint names, before
    ``thresholds``, where the search had it (:func:`samm.optimizers.pivot_constrained`)."""
    from ..optimizers.constraints import pivot_constrained

    if not pivot_constrained(study):
        return summary
    names = list(summary.constraint_names)
    names.insert(len(names) - 1, "pivot_spacing")
    return dataclasses.replace(summary, constraint_names=tuple(names))


def _with_rectangle_scales(columns: dict, space, study) -> dict:
    """``columns`` (a candidate table of ``study``'s designs ``space``) with the rectangle
    scale of ``design.constraints.workspace_rect`` (the goals' bound reads it): the column the
    sweep computed, or for a table without it (a run made before it), computed here."""
    from ..optimizers import RECT_SCALE, rectangle_scales

    rect = study.search.constraints.get("workspace_rect")
    if rect is not None and RECT_SCALE not in columns:
        columns[RECT_SCALE] = rectangle_scales(space, study.workspace, columns, rect)
    return columns


def _baseline_columns(baseline, study) -> dict:
    """The candidate table of a finished grid run (``baseline``), refused naming it; with
    ``design.constraints.workspace_rect``, with the rectangle scale of ``study``'s rectangle
    (:func:`_baseline_rectangle_scales`)."""
    from ..io.store import RunDirectoryError

    path = Path(baseline) / TABLES["candidates"]
    if not path.is_file():
        raise RunDirectoryError(Path(baseline), f"holds no finished run ({TABLES['candidates']}"
                                " is missing): the baseline must be a finished grid run")
    columns = read_columns(path)
    if "workspace_rect" in study.search.constraints:
        _baseline_rectangle_scales(columns, Path(baseline), study)
    return columns


def _baseline_rectangle_scales(columns: dict, baseline: Path, study) -> None:
    """Give a baseline's candidate ``columns`` the rectangle scale of ``study``'s
    ``workspace_rect``: the baseline's own column when it was swept with the same rectangle,
    else computed from its designs' maps re-made with the baseline's own ``[workspace]``
    (:func:`samm.optimizers.rectangle_scales`: the same values)."""
    from ..optimizers import RECT_SCALE, rectangle_scales

    rect = study.search.constraints["workspace_rect"]
    base = baseline_study(baseline)
    if RECT_SCALE in columns and base.workspace.rectangle == rect:
        return
    columns[RECT_SCALE] = rectangle_scales(run_design_space(base, columns), base.workspace,
                                           columns, rect)


def _corners(study, search):
    """The corners of a search's box (a design space), to bound its work."""
    from ..designs import DesignSpace

    box = np.array(list(search.bounds.values()))
    grids = np.meshgrid(*box, indexing="ij")
    return DesignSpace(search.variables, np.column_stack([g.reshape(-1) for g in grids]),
                       study.mechanism)
