"""After the sweep (or the search): the designer's constraints → the selection (thresholds →
Pareto → reduced set) → the final re-mapping → the trade-off ranks and grid convergence → the
``pareto`` and ``smart`` tables and the run's :class:`~samm.io.summary.RunSummary`."""

from __future__ import annotations

import time

import numpy as np

from .._jit import compile_seconds
from ..analysis.stored import evaluation_path, save_evaluation
from ..io._arrow import arrow_array, arrow_table, read_parquet, to_numpy
from ..io.layout import TABLES
from ..io.summary import Counts, Timings
from ..selection import select_sets, tradeoff_scores
from ..selection.convergence import grid_convergence
from ..sweep.progress import Progress
from ..workspaces.characteristics import Units
from .convergence import convergence_summary
from .options import StudyResult, selection_settings
from .remap import final_characteristics
from .summary import run_summary
from .tables import write_table
from .thresholds import sweep_settings, threshold_warnings

__all__ = ["final_ranks", "select_and_rank"]


def _buildable(table, space, build):
    """The rows of candidate ``table`` that ``build`` keeps
    (:func:`samm.designs.buildability.build_keep`), with their design's ``pivot_spacing`` as
    a column when ``build.joint_diameter`` is given (the margin a designer sees)."""
    from ..designs.buildability import CLEARANCE_COLUMN, build_keep, pivot_spacing

    ids = to_numpy(table.column("design_id"))
    spacing = None
    if build.joint_diameter is not None:
        used, inverse = np.unique(ids, return_inverse=True)
        spacing = pivot_spacing(space, used)[inverse] if ids.size else np.zeros(0)
        table = table.append_column("pivot_spacing", arrow_array(spacing, np.float64))
    clearance = (to_numpy(table.column(CLEARANCE_COLUMN))
                 if CLEARANCE_COLUMN in table.column_names else None)
    keep = build_keep(build, spacing if spacing is not None else np.full(ids.size, np.inf),
                      clearance)
    return table.take(arrow_array(np.flatnonzero(keep), np.int64))


def _buildable_at_final(final: dict, build) -> np.ndarray | None:
    """Which kept candidates keep the build rule at the final step: their workspace's link
    clearance there (``final_clearance_min``, the final map's) at least ``build.link_width``
    (a workspace that vanished has none: False). None without ``build.link_width``.

    The sweep keeps a workspace by its clearance at the sweep's grid points; the final map's
    finer grid can find poses between them where two links come closer than a link's width.
    """
    if build is None or build.link_width is None or "final_clearance_min" not in final:
        return None
    with np.errstate(invalid="ignore"):
        return np.asarray(final["final_clearance_min"], dtype=np.float64) >= build.link_width


def final_ranks(final: dict, objectives, settings, usable: np.ndarray):
    """The trade-off ratios, scores and ranks of the kept candidates from their final values
    (``final_<objective>``): the ``usable`` ones ranked among themselves
    (:func:`samm.selection.tradeoff_scores`, the settings' weights), the others after them in
    their order (NaN ratios and scores)."""
    n = len(usable)
    ratios = {f"ratio_{o.name}": np.full(n, np.nan) for o in objectives}
    score = np.full(n, np.nan)
    rank = np.zeros(n, dtype=np.int64)
    if usable.any():
        fin = {o.name: final[f"final_{o.name}"][usable] for o in objectives}
        r, s, k = tradeoff_scores(fin, objectives, weights=settings.weights_by_name or None)
        for o in objectives:
            ratios[f"ratio_{o.name}"][usable] = r[o.name]
        score[usable] = s
        rank[usable] = k
    lost = np.flatnonzero(~usable)
    rank[lost] = usable.sum() + 1 + np.arange(len(lost))
    return ratios, score, rank


def select_and_rank(store, space, study, sweep, t_start, *, progress=None) -> StudyResult:
    """Select, re-map and rank the candidates of the finished ``sweep`` of ``study`` (over the
    designs ``space``) in the run ``store``; write its ``pareto`` and ``smart`` tables. The
    summary is returned, not written (the caller adds its own entries). A callable
    ``progress(stage, done, total)`` is told of the final re-mapping (stage ``"final"``,
    ``done`` kept candidates of ``total``); anything else is ignored (no line: it is quick)."""
    out = store.path
    settings = selection_settings(study)
    c0 = compile_seconds()  # a stage's kernels compiled or loaded: not its own work
    t0 = time.perf_counter()
    table = read_parquet(sweep.candidates)
    constraints = study.search.constraints
    if constraints:  # the designer's constraints: a stage before the thresholds
        from ..optimizers import RECT_COLUMNS, RECT_SCALE, rows_within_constraints

        keep = rows_within_constraints(
            space, {k: to_numpy(table.column(k))
                    for k in ("inscribed_radius", *RECT_COLUMNS, RECT_SCALE)
                    if k in table.column_names},
            constraints, workspace=study.workspace)
        table = table.take(arrow_array(np.flatnonzero(keep), np.int64))
    if study.build is not None:  # issue 28: only buildable designs are kept
        table = _buildable(table, space, study.build)
    columns = {name: to_numpy(table.column(name)) for name in table.column_names}
    post, front, kept, objectives = select_sets(columns, sweep_settings(settings))
    c1 = compile_seconds()
    selection_s = time.perf_counter() - t0 - (c1 - c0)
    units = Units.of_study(study)
    warnings = threshold_warnings(columns, sweep_settings(settings), units)

    t0 = time.perf_counter()
    evaluations: dict = {}
    bar = None
    if callable(progress):
        bar = Progress(len(kept), progress, stage="final")
        bar.start(0)
    final, uniqueness_s = final_characteristics(space, study, columns, kept,
                                                evaluations=evaluations, progress=bar)
    c2 = compile_seconds()
    final_s = time.perf_counter() - t0 - (c2 - c1)
    for d, ev in evaluations.items():  # for samm export and datasheet: read, not re-mapped
        save_evaluation(evaluation_path(out, d), ev, study.workspace.final_h_step)

    smart = {name: columns[name][kept] for name in table.column_names}
    smart.update(final)
    usable = np.isfinite(final["final_area"])
    buildable = _buildable_at_final(final, study.build)
    if buildable is not None:  # issue 28: a design buildable only between the sweep's points
        smart["buildable_at_final"] = buildable  # ranks after every buildable one
        usable &= buildable
    # Candidates whose workspace vanished at the final step (or, with [build], whose links
    # come closer there than build.link_width) rank after all the others.
    ratios, score, rank = final_ranks(final, objectives, settings, usable)
    smart.update(ratios)
    smart["score"] = score
    smart["rank"] = rank
    conv = grid_convergence(
        {o.name: columns[o.name][kept] for o in objectives}
        | {k: columns[k][kept] if k in columns else final[f"final_{k}"]
           for k in settings.bounds()},
        {o.name: final[f"final_{o.name}"] for o in objectives}
        | {k: final[f"final_{k}"] for k in settings.bounds()},
        objectives, sweep_step=study.workspace.h_step, final_step=study.workspace.final_h_step,
        thresholds=settings.bounds(),
    )
    smart["pareto_at_final"] = conv["pareto"]
    smart["passes_thresholds_at_final"] = conv["passes_thresholds"]
    for o in objectives:
        smart[f"change_{o.name}"] = conv["change"][o.name]
    order = np.argsort(rank, kind="stable")
    smart = {k: np.asarray(v)[order] for k, v in smart.items()}

    write_table(out / TABLES["pareto"], table.take(arrow_array(front, np.int64)), units)
    write_table(out / TABLES["smart"], arrow_table(smart), units)
    counts = Counts(
        designs=int(sweep.n_designs),
        workspaces=int(sweep.n_workspaces),
        within_constraints=table.num_rows if constraints else None,
        post_threshold=len(post),
        pareto=len(front),
        smart=len(kept),
    )
    timings = Timings(
        sweep_s=sweep.timings["sweep_s"],
        selection_s=selection_s,
        final_s=final_s,
        uniqueness_s=uniqueness_s,
        total_s=time.perf_counter() - t_start,
        compile_s=sweep.timings["compile_s"] + (c2 - c0),
    )
    summary = run_summary(
        study, space, sweep, counts=counts, timings=timings, settings=settings,
        warnings=warnings, smart=smart,
        convergence=convergence_summary(conv, columns, kept, order, objectives, study,
                                        buildable=buildable))
    return StudyResult(out, summary, smart)
