"""A whole study, end to end: sweep → thresholds → Pareto → reduced set → final re-mapping → ranks.

:func:`run_study` is what ``samm optimize`` runs (method.md §2.5). It writes, in the run
directory beside the sweep's ``candidates.parquet``:

- ``pareto.parquet``: the Pareto-optimal candidates (the candidate table's columns);
- ``smart.parquet``: the reduced set (smart Pareto filter by default), re-mapped at
  ``workspace.final_h_step``: the candidate columns, then ``final_<characteristic>`` for each
  characteristic of the re-mapped workspace (with the per-layer ones of ``workspace.layers``),
  ``ratio_<objective>``, ``score`` and ``rank``,
  the grid-convergence columns ``pareto_at_final``, ``passes_thresholds_at_final`` and
  ``change_<objective>`` (see below), sorted by rank;
- ``summary.json``: the study's length ``unit``, counts at each stage, timings, the selection
  settings used, ``warnings`` (a threshold that removes no candidate is named there: it is
  probably in the wrong unit or too loose), the ranked set, the study's declared reference
  (:mod:`samm.references`, or null) and ``convergence``;
- with ``convergence_step``, ``convergence/``: the same study swept at that second step, a run
  directory of its own.

The Parquet tables carry the study's unit in their key-value metadata (``samm.unit``, and
``samm.units``: the unit of each characteristic column as JSON).

Grid convergence, in every run (:mod:`samm.selection.convergence`): for each kept design,
whether it is still non-dominated among the kept designs at the final step (``pareto_at_final``),
whether its final characteristics still pass the thresholds, and the relative change of each
objective between the sweep step and the final step (counts of points compared as physical
quantities); for the study, the stability: the fraction of kept designs still non-dominated at
the final step. With ``convergence_step`` the whole selection is run again on a sweep at that
step, and summary.json gives the overlap of the two kept sets (Jaccard index of design ids).

The re-mapped workspace of a kept candidate is the workspace of the design's final map, of the
same sign, whose centroid is nearest the candidate's (the finer grid shifts boundaries, not
workspaces). A candidate whose workspace vanishes at the finer step keeps NaN final values and
is ranked last.
"""

from __future__ import annotations

import dataclasses
import math
import os
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ._units import UNIT_NAMES
from .designs import design_space
from .errors import ConfigError, NotAvailableError
from .evaluation import evaluate
from .io.atomic import atomic_write
from .io.layout import CONVERGENCE, MANIFEST, SUMMARY, TABLES, RunLayout
from .io.summary import (
    ConvergenceDesign,
    ConvergenceSummary,
    Counts,
    ReferenceSummary,
    RunSummary,
    SearchBaseline,
    SearchReference,
    SearchSummary,
    SecondSweep,
    Spread,
    Timings,
    Uniqueness,
)
from .references import reference
from .selection import SelectionSettings, select_sets, tradeoff_scores
from .selection.convergence import grid_convergence, jaccard
from .sweep import CHARACTERISTICS, DEFAULT_CHUNK_SIZE, open_run, sweep_into
from .sweep.budget import check_work
from .workspaces.characteristics import KEPT_NAMES, Units, layers_in
from .workspaces.layers import layer_columns
from .workspaces.uniqueness import workspace_uniqueness

__all__ = ["StudyResult", "check_run_options", "idle_thresholds", "run_study", "select_sets",
           "selection_settings", "threshold_warnings"]


@dataclass
class StudyResult:
    """What a study produced.

    Attributes
    ----------
    path : Path
        The run directory.
    summary : RunSummary
        What ``summary.json`` holds (:meth:`RunSummary.to_json` is its content).
    smart : dict of str to ndarray
        The ranked, re-mapped set (the columns of ``smart.parquet``).
    """

    path: Path
    summary: RunSummary
    smart: dict


def selection_settings(study) -> SelectionSettings:
    """The study's ``[selection]`` table, validated, with its defaults filled in: its
    :attr:`~samm.study.Study.selection`."""
    return study.selection


def check_run_options(study, *, convergence_step: float | str | None = None,
                      baseline: str | os.PathLike | None = None) -> float | None:
    """Check :func:`run_study`'s ``convergence_step`` and ``baseline`` against the study.

    The one check of both, made by :func:`run_study` and by ``samm optimize`` before it
    creates anything.

    Parameters
    ----------
    study : Study
    convergence_step : float, str or None
        The handle step of a second sweep: a positive number (or its text) other than
        ``workspace.h_step``; ``"auto"``: ``workspace.final_h_step``, or half the sweep step
        when the two are equal. Only for a grid study.
    baseline : path-like or None
        A grid run for a search to be measured against; only with ``design.strategy =
        "nsga2"`` or ``"nsga3"``.

    Returns
    -------
    float or None
        The second sweep step (None: no second sweep).

    Raises
    ------
    ConfigError
        Naming ``convergence_step`` or ``baseline`` and the value.

    Examples
    --------
    >>> from samm.study import load_study
    >>> check_run_options(load_study(), convergence_step="auto")  # the final step
    0.3
    >>> check_run_options(load_study(), convergence_step=0)
    Traceback (most recent call last):
    ...
    samm.errors.ConfigError: convergence_step = 0: must be a positive handle step
    """
    ws = study.workspace
    step = None
    if convergence_step == "auto":
        step = ws.final_h_step if ws.final_h_step != ws.h_step else ws.h_step / 2
    elif convergence_step is not None:
        try:
            step = (math.nan if isinstance(convergence_step, bool)
                    else float(convergence_step))
        except (TypeError, ValueError):
            step = math.nan
        if not (math.isfinite(step) and step > 0):
            raise ConfigError("convergence_step", convergence_step,
                              "must be a positive handle step")
        if step == ws.h_step:
            raise ConfigError("convergence_step", convergence_step, "equals the sweep step"
                              " (workspace.h_step); nothing to compare")
    if study.search.strategy == "grid":
        if baseline is not None:
            raise ConfigError("baseline", str(baseline), 'needs design.strategy = "nsga2" or'
                              ' "nsga3" (a search to compare with the grid)')
    elif convergence_step is not None:
        raise ConfigError("convergence_step", convergence_step, "a grid study's check; not"
                          f' with design.strategy = "{study.search.strategy}"')
    return step


def idle_thresholds(columns: dict, settings: SelectionSettings | dict) -> list[str]:
    """The thresholds that remove no candidate, each applied alone.

    Parameters
    ----------
    columns : dict of str to ndarray
        The candidate table's columns.
    settings : SelectionSettings or dict
        As :func:`selection_settings` returns, or a ``[selection]`` table;
        ``candidates = "best_per_design"`` limits the candidates to the best workspace of each
        design.

    Returns
    -------
    list of str
        The names of the thresholds that keep every candidate (none when there is no candidate).

    Examples
    --------
    >>> import numpy as np
    >>> cols = {"design_id": np.arange(3), "workspace": np.zeros(3, dtype=int),
    ...         "area": np.array([1.0, 2.0, 3.0]), "mean": np.array([0.1, 0.2, 0.3])}
    >>> settings = SelectionSettings.from_table(
    ...     {"thresholds": {"area": {"min": 0.0}, "mean": {"min": 0.15}}})
    >>> idle_thresholds(cols, settings)
    ['area']
    """
    from . import selection as sel

    if not isinstance(settings, SelectionSettings):
        settings = SelectionSettings.from_table(settings, layers=layers_in(columns))
    pool = np.ones(len(columns["design_id"]), dtype=bool)
    if settings.candidates == "best_per_design":
        pool &= columns["workspace"] == 0
    if not pool.any():
        return []
    idle = []
    for name, bounds in settings.bounds().items():
        keep = sel.apply_thresholds(columns, {name: bounds})
        if keep[pool].all():
            idle.append(name)
    return idle


def threshold_warnings(columns: dict, settings: SelectionSettings,
                       units: Units) -> dict[str, str]:
    """``{name: sentence}`` for each threshold that removes no candidate (see
    :func:`idle_thresholds`), the sentence naming its bounds and the candidates' range."""
    n = len(columns["design_id"])
    if settings.candidates == "best_per_design":
        n = int(np.count_nonzero(columns["workspace"] == 0))
    out = {}
    all_bounds = settings.bounds()
    for name in idle_thresholds(columns, settings):
        u = units.of(name)
        shown = ", ".join(f"{side} = {value:g}{' ' + u if u else ''}"
                          for side, value in zip(("min", "max"), all_bounds[name], strict=True)
                          if value is not None)
        v = np.asarray(columns[name], dtype=float)
        v = v[np.isfinite(v)]
        span = (f"; the candidates' {name} ranges from {v.min():.4g} to {v.max():.4g}"
                f"{' ' + u if u else ''}") if v.size else ""
        out[name] = (f"the threshold selection.thresholds.{name} ({shown}) keeps every one of"
                     f" the {n:,} candidates: it removes none{span} (the study's lengths are in"
                     f" {UNIT_NAMES.get(units.length, units.length)})")
    return out


def _sweep_settings(settings: SelectionSettings) -> SelectionSettings:
    """The settings without the thresholds on characteristics of the kept designs only
    (``uniqueness``): those are checked after selection, on the final workspaces."""
    return dataclasses.replace(settings, thresholds=tuple(
        t for t in settings.thresholds if t.name not in KEPT_NAMES))


def uniqueness_stride(study) -> int:
    """The stride of the poses whose uniqueness a study checks on a kept design's final map:
    every ``round(h_step / final_h_step)``-th grid point along x and y (about the sweep's
    spacing; every point when the steps are equal) and every as many orientations (and the
    last). Membership of the other assembly modes is tested on the full final map."""
    return max(1, round(study.workspace.h_step / study.workspace.final_h_step))


def _uniqueness(ev, label: int, stride: int) -> float:
    """``uniqueness`` of workspace ``label`` of an evaluation (NaN without an FK)."""
    try:
        u = workspace_uniqueness(ev.mechanism, ev.map, ev.labels, which=[label],
                                 max_witnesses=1, stride=stride)
    except NotAvailableError:
        return math.nan
    return float(u.uniqueness[0])


def _final_characteristics(space, study, rows: dict, kept: np.ndarray) -> dict:
    """Re-map each kept design at the final step; pick the matching workspace; check whether
    it is a uniqueness domain (``final_uniqueness``). Returns the final columns and the
    seconds the uniqueness checks took."""
    extra = layer_columns(study.workspace.layers)
    final = {f"final_{c}": np.full(len(kept), np.nan)
             for c in (*CHARACTERISTICS, *extra, *KEPT_NAMES)}
    stride = uniqueness_stride(study)
    seconds = 0.0
    cache: dict[int, object] = {}
    for i, r in enumerate(kept):
        d = int(rows["design_id"][r])
        if d not in cache:
            cache[d] = evaluate(space.mechanism(d), study.workspace,
                                step=study.workspace.final_h_step)
        ws = cache[d].workspaces
        same = np.flatnonzero(ws.sign == rows["sign"][r])
        if len(same) == 0:
            continue
        dist = np.hypot(ws.centroid_x[same] - rows["centroid_x"][r],
                        ws.centroid_y[same] - rows["centroid_y"][r])
        j = same[int(np.argmin(dist))]
        for c in CHARACTERISTICS:
            final[f"final_{c}"][i] = getattr(ws, c)[j]
        for c in extra:
            final[f"final_{c}"][i] = cache[d].layer_characteristics[c][j]
        t0 = time.perf_counter()
        final["final_uniqueness"][i] = _uniqueness(cache[d], int(ws.label[j]), stride)
        seconds += time.perf_counter() - t0
    return final, seconds


def run_study(study, out: str | os.PathLike, *, resume: bool = False,
              chunk_size: int = DEFAULT_CHUNK_SIZE,
              threads: int | None = None, progress: bool | None = None,
              scheduler: str | None = None, workers: int | None = None,
              convergence_step: float | None = None,
              baseline: str | os.PathLike | None = None) -> StudyResult:
    """Run the whole study into the run directory ``out`` (see the module docstring).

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
    from .sweep.dask import dask_client

    convergence_step = check_run_options(study, convergence_step=convergence_step,
                                         baseline=baseline)
    t_start = time.perf_counter()
    search = study.search
    if search.strategy != "grid":
        check_work(study, _corners(study, search), threads=threads,
                   chunk_size=search.population)
        with dask_client(scheduler, workers) as client:
            return _run_search(study, Path(out), search, resume=resume, threads=threads,
                               progress=progress, client=client, baseline=baseline,
                               t_start=t_start)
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


# ----------------------------------------------------------------------------------------------
# A continuous search (design.strategy = "nsga2", samm.optimizers) in place of the grid sweep
# ----------------------------------------------------------------------------------------------
def search_goals(study):
    """The search's :class:`samm.optimizers.Goals`: the objectives, thresholds and candidates
    of the study's ``[selection]``."""
    from .optimizers import Goals

    settings = selection_settings(study)
    bounds = dict(settings.bounds())
    disc = study.search.constraints.get("workspace_disc")
    if disc is not None:  # a prescribed workspace: a bound on the inscribed radius
        lo, hi = bounds.get("inscribed_radius", (None, None))
        bounds["inscribed_radius"] = (disc if lo is None else max(lo, disc), hi)
    if "workspace_rect" in study.search.constraints:  # a bound on the rectangle scale
        from .optimizers import RECT_SCALE

        bounds[RECT_SCALE] = (1.0, None)
    return Goals(tuple((o.name, o.direction) for o in settings.objectives), bounds,
                 settings.candidates == "best_per_design")


def _open_search(study, out: Path, search, *, resume: bool, threads: int | None):
    """The run directory of a search: one chunk per generation. Unlike a sweep's, its identity
    includes ``[selection]`` (the objectives and thresholds steer the search)."""
    import numba

    from .io.store import RunDirectoryError, RunStore
    from .sweep import candidate_columns

    if threads is None:
        threads = numba.config.NUMBA_NUM_THREADS
    if not (isinstance(threads, int) and 1 <= threads <= numba.config.NUMBA_NUM_THREADS):
        raise ValueError(f"threads must be between 1 and {numba.config.NUMBA_NUM_THREADS},"
                         f" got {threads!r}")
    numba.set_num_threads(threads)
    if resume:
        if not RunLayout(out).manifest.exists():
            raise RunDirectoryError(out, f"holds no run to resume (no {MANIFEST})")
        return RunStore.open(out, study=study.to_dict())
    return RunStore.create(out, study=study.to_dict(), n_designs=search.evaluations,
                           chunk_size=search.population,
                           columns=candidate_columns(study.mechanism, study.workspace.layers,
                                                     study.workspace.rectangle))


def _run_search(study, out: Path, search, *, resume, threads, progress, client, baseline,
                t_start) -> StudyResult:
    from .optimizers import search_into

    goals = search_goals(study)
    if search.strategy == "nsga3":  # refused before the run directory is created
        from .optimizers.nsga2 import import_pymoo
        from .optimizers.nsga3 import reference_directions

        import_pymoo(search.strategy)
        reference_directions(len(goals.objectives), search.population)
    base_columns = _baseline_columns(baseline, study) if baseline is not None else None
    store = _open_search(study, out, search, resume=resume, threads=threads)
    with store.lock():
        run = search_into(store, study, search, goals, client=client, progress=progress)
        result = _select_and_rank(store, run.space, study, run.sweep, t_start)
        table = _read_columns(run.sweep.candidates)
        _with_rectangle_scales(table, run.space, study)
        summary = result.summary.replace(
            search=search_summary(table, goals, search, run.feasible, base_columns, baseline),
            timings=dataclasses.replace(result.summary.timings,
                                        total_s=time.perf_counter() - t_start))
        result = dataclasses.replace(result, summary=summary)
        store.write_json(SUMMARY, summary.to_json())
    return result


def _with_rectangle_scales(columns: dict, space, study) -> dict:
    """``columns`` (a candidate table of ``study``'s designs ``space``) with the rectangle
    scale of ``design.constraints.workspace_rect`` (the goals' bound reads it): the column the
    sweep computed, or for a table without it (a run made before it), computed here."""
    from .optimizers import RECT_SCALE, rectangle_scales

    rect = study.search.constraints.get("workspace_rect")
    if rect is not None and RECT_SCALE not in columns:
        columns[RECT_SCALE] = rectangle_scales(space, study.workspace, columns, rect)
    return columns


def _read_columns(path) -> dict:
    import pyarrow.parquet as pq

    table = pq.read_table(path)
    return {name: table.column(name).to_numpy() for name in table.column_names}


def _baseline_columns(baseline, study) -> dict:
    """The candidate table of a finished grid run (``baseline``), refused naming it; with
    ``design.constraints.workspace_rect``, with the rectangle scale of ``study``'s rectangle
    (:func:`_baseline_rectangle_scales`)."""
    from .io.store import RunDirectoryError

    path = Path(baseline) / TABLES["candidates"]
    if not path.is_file():
        raise RunDirectoryError(Path(baseline), f"holds no finished run ({TABLES['candidates']}"
                                " is missing): the baseline must be a finished grid run")
    columns = _read_columns(path)
    if "workspace_rect" in study.search.constraints:
        _baseline_rectangle_scales(columns, Path(baseline), study)
    return columns


def _baseline_rectangle_scales(columns: dict, baseline: Path, study) -> None:
    """Give a baseline's candidate ``columns`` the rectangle scale of ``study``'s
    ``workspace_rect``: the baseline's own column when it was swept with the same rectangle,
    else computed from its designs' maps re-made with the baseline's own ``[workspace]``
    (:func:`samm.optimizers.rectangle_scales`: the same values)."""
    from .io.store import read_manifest
    from .optimizers import RECT_SCALE, rectangle_scales, run_design_space
    from .study import study_from_tables

    rect = study.search.constraints["workspace_rect"]
    base = study_from_tables(read_manifest(baseline)["study"])
    if RECT_SCALE in columns and base.workspace.rectangle == rect:
        return
    columns[RECT_SCALE] = rectangle_scales(run_design_space(base, columns), base.workspace,
                                           columns, rect)


def search_summary(columns: dict, goals, search, feasible, base_columns=None,
                   baseline=None) -> SearchSummary:
    """The ``search`` entry of summary.json: the settings, the feasible designs and the
    hypervolume of the front per generation (:mod:`samm.optimizers.quality`), against the
    grid baseline's front when there is one."""
    from .optimizers.quality import (
        candidate_objectives,
        hypervolume,
        hypervolume_by_generation,
        normalizer,
    )

    ref_set = (candidate_objectives(base_columns, goals) if base_columns is not None
               else candidate_objectives(columns, goals))
    out = SearchSummary(
        strategy=search.strategy,
        evaluations=search.evaluations,
        population=search.population,
        generations=search.generations,
        seed=search.seed,
        bounds={k: tuple(v) for k, v in search.bounds.items()},
        constraints=dict(search.constraints),
        constraint_names=tuple(search.constraint_names()),
        objectives=tuple(f"{n}:{d}" for n, d in goals.objectives),
        feasible_per_generation=tuple(feasible),
    )
    if len(ref_set) == 0:
        return out
    ideal, nadir = normalizer(ref_set)
    hv = hypervolume_by_generation(columns, goals, search.population, search.generations,
                                   ideal, nadir)
    reference = SearchReference(
        reference_set="baseline" if base_columns is not None else "search",
        ideal=tuple(ideal.tolist()), nadir=tuple(nadir.tolist()),
        note="objectives in minimize form, normalized to (f - ideal) / (nadir - ideal);"
             " reference point (1, ..., 1)")
    base = None
    if base_columns is not None:
        grid_hv = hypervolume(ref_set, ideal, nadir)
        reached = [i for i, v in enumerate(hv) if v >= grid_hv]
        base = SearchBaseline(
            run=str(baseline),
            workspaces=len(base_columns["design_id"]),
            hypervolume=grid_hv,
            ratio=tuple(v / grid_hv if grid_hv > 0 else None for v in hv),
            evaluations_to_reach=((reached[0] + 1) * search.population if reached else None),
        )
    return dataclasses.replace(out, hypervolume=tuple(hv), reference=reference, baseline=base)


def _corners(study, search):
    """The corners of a search's box (a design space), to bound its work."""
    from .designs import DesignSpace

    box = np.array(list(search.bounds.values()))
    grids = np.meshgrid(*box, indexing="ij")
    return DesignSpace(search.variables, np.column_stack([g.reshape(-1) for g in grids]),
                       study.mechanism)


def _run(study, out: Path, space, *, resume, t_start, convergence_step, chunk_size, threads,
         progress, client) -> StudyResult:
    store = open_run(study, out, space, resume=resume, chunk_size=chunk_size, threads=threads)
    with store.lock():
        sweep = sweep_into(store, space, study, progress=progress, client=client)
        result = _select_and_rank(store, space, study, sweep, t_start)
        if convergence_step is not None:
            t0 = time.perf_counter()
            second_dir = out / CONVERGENCE
            second = _run(_at_sweep_step(study, convergence_step), second_dir, space,
                          resume=resume and RunLayout(second_dir).manifest.exists(),
                          t_start=t0, convergence_step=None, chunk_size=chunk_size,
                          threads=threads, progress=progress, client=client)
            summary = result.summary
            summary = summary.replace(
                convergence=dataclasses.replace(summary.convergence,
                                                second_sweep=_second_sweep(result, second)),
                timings=dataclasses.replace(summary.timings,
                                            convergence_s=time.perf_counter() - t0,
                                            total_s=time.perf_counter() - t_start))
            result = dataclasses.replace(result, summary=summary)
        store.write_json(SUMMARY, result.summary.to_json())
    return result


def _at_sweep_step(study, step: float):
    """The same study with its sweep at ``step``."""
    return dataclasses.replace(study, workspace=dataclasses.replace(study.workspace,
                                                                    h_step=float(step)))


def _second_sweep(first: StudyResult, second: StudyResult) -> SecondSweep:
    """How the kept set of a sweep at a second step compares with the first's."""
    import pyarrow.parquet as pq

    def ids(path):
        return set(pq.read_table(path, columns=["design_id"]).column(0).to_pylist())

    kept_a = {int(d) for d in first.smart["design_id"]}
    kept_b = {int(d) for d in second.smart["design_id"]}
    front_a = ids(first.path / TABLES["pareto"])
    front_b = ids(second.path / TABLES["pareto"])
    return SecondSweep(
        step=second.summary.sweep_step,
        run=second.path.name,
        counts=second.summary.counts,
        stability=second.summary.convergence.stability,
        kept_jaccard=jaccard(kept_a, kept_b),
        pareto_jaccard=jaccard(front_a, front_b),
        kept_both=tuple(sorted(kept_a & kept_b)),
        kept_only_first=tuple(sorted(kept_a - kept_b)),
        kept_only_second=tuple(sorted(kept_b - kept_a)),
    )


def _select_and_rank(store, space, study, sweep, t_start) -> StudyResult:
    import pyarrow as pa
    import pyarrow.parquet as pq

    out = store.path
    settings = selection_settings(study)
    t0 = time.perf_counter()
    table = pq.read_table(sweep.candidates)
    constraints = study.search.constraints
    if constraints:  # the designer's constraints: a stage before the thresholds
        from .optimizers import RECT_COLUMNS, RECT_SCALE, rows_within_constraints

        keep = rows_within_constraints(
            space, {k: table.column(k).to_numpy()
                    for k in ("inscribed_radius", *RECT_COLUMNS, RECT_SCALE)
                    if k in table.column_names},
            constraints, workspace=study.workspace)
        table = table.take(pa.array(np.flatnonzero(keep), type=pa.int64()))
    columns = {name: table.column(name).to_numpy() for name in table.column_names}
    post, front, kept, objectives = select_sets(columns, _sweep_settings(settings))
    selection_s = time.perf_counter() - t0
    units = Units.of_study(study)
    warnings = threshold_warnings(columns, _sweep_settings(settings), units)

    t0 = time.perf_counter()
    final, uniqueness_s = _final_characteristics(space, study, columns, kept)
    final_s = time.perf_counter() - t0

    smart = {name: columns[name][kept] for name in table.column_names}
    smart.update(final)
    usable = np.isfinite(final["final_area"])
    ratios = {f"ratio_{o.name}": np.full(len(kept), np.nan) for o in objectives}
    score = np.full(len(kept), np.nan)
    rank = np.zeros(len(kept), dtype=np.int64)
    if usable.any():
        fin = {o.name: final[f"final_{o.name}"][usable] for o in objectives}
        r, s, k = tradeoff_scores(fin, objectives, weights=settings.weights_by_name or None)
        for o in objectives:
            ratios[f"ratio_{o.name}"][usable] = r[o.name]
        score[usable] = s
        rank[usable] = k
    # Candidates whose workspace vanished at the final step rank after all the others.
    lost = np.flatnonzero(~usable)
    rank[lost] = usable.sum() + 1 + np.arange(len(lost))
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

    _write_table(out / TABLES["pareto"], table.take(pa.array(front, type=pa.int64())), units)
    _write_table(out / TABLES["smart"], pa.table(smart), units)
    summary = RunSummary(
        study=study.name,
        unit=study.unit,
        counts=Counts(
            designs=int(sweep.n_designs),
            workspaces=int(sweep.n_workspaces),
            within_constraints=table.num_rows if constraints else None,
            post_threshold=len(post),
            pareto=len(front),
            smart=len(kept),
        ),
        timings=Timings(
            sweep_s=sweep.timings["sweep_s"],
            selection_s=selection_s,
            final_s=final_s,
            uniqueness_s=uniqueness_s,
            total_s=time.perf_counter() - t_start,
            compile_s=sweep.timings["compile_s"],
        ),
        selection=settings.to_table(),
        warnings=tuple(warnings.values()),
        idle_thresholds=tuple(warnings),
        sweep_step=study.workspace.h_step,
        final_step=study.workspace.final_h_step,
        resumed_chunks=int(sweep.resumed_chunks),
        redone_chunks=tuple(int(i) for i in sweep.redone_chunks),
        smart=tuple(_summary_row(smart, i, space.mechanism_class.key_variables(),
                                 layer_columns(study.workspace.layers))
                    for i in range(len(kept))),
        uniqueness=_uniqueness_summary(smart),
        reference=_reference_summary(study),
        convergence=_convergence_summary(conv, columns, kept, order, objectives, study),
    )
    return StudyResult(out, summary, smart)


def _uniqueness_summary(smart: dict) -> Uniqueness:
    """Which kept designs' final workspaces are not uniqueness domains (ids in rank order)."""
    u = np.asarray(smart["final_uniqueness"], dtype=np.float64)
    checked = np.isfinite(u)
    bad = checked & (u < 1.0)
    return Uniqueness(checked=int(checked.sum()),
                      not_domains=tuple(int(d) for d in np.asarray(smart["design_id"])[bad]))


def _reference_summary(study) -> ReferenceSummary | None:
    """The declared reference (:mod:`samm.references`), with ``study_differs_in``: the keys in
    which this study differs from the reference's own preset (empty: it is that study)."""
    if study.reference is None:
        return None
    from .study import differing_keys, load_study

    ref = reference(study.reference)
    differs = differing_keys(study, load_study(preset=ref.preset)) if ref.preset else None
    return dataclasses.replace(ReferenceSummary.from_json(ref.to_dict()),
                               study_differs_in=None if differs is None else tuple(differs))


def _finite(value) -> float | None:
    """A float for JSON: None for NaN or infinity."""
    v = float(value)
    return v if math.isfinite(v) else None


def _convergence_summary(conv: dict, columns: dict, kept, order, objectives,
                         study) -> ConvergenceSummary:
    """The ``convergence`` entry of summary.json (designs, and who dominates them, in rank
    order)."""
    designs = []
    ids = columns["design_id"][kept]
    position = np.empty(len(order), dtype=np.int64)
    position[order] = np.arange(len(order))
    for i in order:
        designs.append(ConvergenceDesign(
            design_id=int(ids[i]),
            workspace=int(columns["workspace"][kept[i]]),
            pareto_at_final=bool(conv["pareto"][i]),
            vanished_at_final=bool(conv["vanished"][i]),
            dominated_by=tuple(int(ids[j]) for j in sorted(conv["dominated_by"][i],
                                                           key=lambda j: position[j])),
            passes_thresholds_at_final=bool(conv["passes_thresholds"][i]),
            change={o.name: _finite(conv["change"][o.name][i]) for o in objectives},
        ))
    change = {}
    for o in objectives:
        v = np.abs(conv["change"][o.name])
        v = v[np.isfinite(v)]
        change[o.name] = (Spread(float(np.median(v)), float(v.max())) if len(v)
                          else Spread(None, None))
    return ConvergenceSummary(
        sweep_step=study.workspace.h_step,
        final_step=study.workspace.final_h_step,
        kept=len(kept),
        still_pareto=int(np.count_nonzero(conv["pareto"])),
        stability=conv["stability"],
        vanished=int(np.count_nonzero(conv["vanished"])),
        failing_thresholds=int(np.count_nonzero(~conv["passes_thresholds"])),
        abs_relative_change=change,
        designs=tuple(designs),
    )


def _summary_row(smart: dict, i: int, key_variables: tuple[str, ...],
                 layer_names: tuple[str, ...] = ()) -> dict:
    """One ranked design for summary.json: ids, the variables that name it, final values (with
    the final summaries ``layer_names`` of the study's extra layers)."""
    keys = ("rank", "score", "design_id", "workspace", *key_variables, "final_area_points",
            "final_area", "final_compactness", "final_mean", "final_std",
            *(f"final_{c}" for c in layer_names), "final_uniqueness")
    return {k: (int(smart[k][i]) if np.issubdtype(np.asarray(smart[k]).dtype, np.integer)
                else float(smart[k][i])) for k in keys}


def _write_table(path: Path, table, units: Units) -> None:
    import pyarrow.parquet as pq

    meta = {**(table.schema.metadata or {}),
            **{k.encode(): v.encode() for k, v in units.table_metadata(table.column_names).items()}}
    table = table.replace_schema_metadata(meta)
    atomic_write(path, lambda f: pq.write_table(table, f))
