"""A whole study, end to end: sweep → thresholds → Pareto → reduced set → final re-mapping → ranks.

:func:`run_study` is what ``samm optimize`` runs (method.md §2.5). It writes, in the run
directory beside the sweep's ``candidates.parquet``:

- ``pareto.parquet``: the Pareto-optimal candidates (the candidate table's columns);
- ``smart.parquet``: the reduced set (smart Pareto filter by default), re-mapped at
  ``workspace.final_h_step``: the candidate columns, then ``final_<characteristic>`` for each
  characteristic of the re-mapped workspace (with the per-layer ones of ``workspace.layers``),
  ``ratio_<objective>``, ``score`` and ``rank``, sorted by rank;
- ``summary.json``: counts at each stage, timings, the selection settings used and the ranked
  set.

The re-mapped workspace of a kept candidate is the workspace of the design's final map, of the
same sign, whose centroid is nearest the candidate's (the finer grid shifts boundaries, not
workspaces). A candidate whose workspace vanishes at the finer step keeps NaN final values and
is ranked last.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .designs import design_space
from .evaluation import evaluate
from .sweep import CHARACTERISTICS, DEFAULT_CHUNK_SIZE, open_run, sweep_into
from .workspaces.layers import layer_columns

__all__ = ["StudyResult", "run_study", "select_sets", "selection_settings"]


@dataclass
class StudyResult:
    """What a study produced.

    Attributes
    ----------
    path : Path
        The run directory.
    summary : dict
        The content of ``summary.json``.
    smart : dict of str to ndarray
        The ranked, re-mapped set (the columns of ``smart.parquet``).
    """

    path: Path
    summary: dict
    smart: dict


def selection_settings(study) -> dict:
    """The ``[selection]`` table with its defaults filled in (objectives parsed)."""
    table = dict(study.selection)
    objectives = table.get("objectives", ["area:max", "compactness:min", "mean:max", "std:min"])
    return {
        "candidates": table.get("candidates", "all"),
        "thresholds": {k: dict(v) for k, v in table.get("thresholds", {}).items()},
        "objectives": [tuple(o.split(":")) for o in objectives],
        "method": table.get("method", "smart"),
        "delta_t": table.get("delta_t", 0.0245),
        "delta_r": table.get("delta_r", 10.0),
        "normalize": table.get("normalize", True),
        "eps": table.get("eps", 0.05),
        "k": table.get("k", 8),
        "weights": dict(table.get("weights", {})),
    }


def select_sets(columns: dict, settings: dict):
    """Row indices after the thresholds, on the Pareto front, and in the reduced set.

    Parameters
    ----------
    columns : dict of str to ndarray
        The candidate table's columns.
    settings : dict
        As :func:`selection_settings` returns.

    Returns
    -------
    post, front, kept : ndarray of int
        Rows passing the thresholds, Pareto-optimal among them, kept by the reduction.
    objectives : list of Objective
    """
    from . import selection as sel

    n = len(columns["design_id"])
    mask = np.ones(n, dtype=bool)
    if settings["candidates"] == "best_per_design":
        mask &= columns["workspace"] == 0
    if settings["thresholds"]:
        bounds = {k: (v.get("min"), v.get("max")) for k, v in settings["thresholds"].items()}
        mask &= sel.apply_thresholds(columns, bounds)
    post = np.flatnonzero(mask)
    objectives = [sel.Objective(name, direction) for name, direction in settings["objectives"]]
    F = sel.objective_matrix({k: v[post] for k, v in columns.items()}, objectives)
    front = post[sel.pareto_front(F)] if len(post) else post
    if len(front) == 0:
        return post, front, front, objectives
    F_front = sel.objective_matrix({k: v[front] for k, v in columns.items()}, objectives)
    method = settings["method"]
    if method == "smart":
        options = {"delta_t": settings["delta_t"], "delta_r": settings["delta_r"],
                   "normalize": settings["normalize"]}
    elif method == "epsilon_box":
        options = {"eps": settings["eps"], "normalize": settings["normalize"]}
    else:
        options = {"k": settings["k"], "normalize": settings["normalize"]}
    kept = front[sel.reduce_front(F_front, method, **options)]
    return post, front, kept, objectives


def _final_characteristics(space, study, rows: dict, kept: np.ndarray) -> dict:
    """Re-map each kept design at the final step; pick the matching workspace."""
    extra = layer_columns(study.workspace.layers)
    final = {f"final_{c}": np.full(len(kept), np.nan) for c in (*CHARACTERISTICS, *extra)}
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
    return final


def run_study(study, out: str | os.PathLike, *, resume: bool = False,
              chunk_size: int = DEFAULT_CHUNK_SIZE,
              threads: int | None = None, progress: bool | None = None,
              scheduler: str | None = None, workers: int | None = None) -> StudyResult:
    """Run the whole study into the run directory ``out`` (see the module docstring).

    Parameters are those of :func:`samm.sweep.run_sweep`.

    Returns
    -------
    StudyResult
    """
    from .sweep.dask import dask_client

    t_start = time.perf_counter()
    space = design_space(study)
    with dask_client(scheduler, workers) as client:  # connect before creating the run
        store = open_run(study, out, space, resume=resume, chunk_size=chunk_size,
                         threads=threads)
        with store.lock():
            sweep = sweep_into(store, space, study, progress=progress, client=client)
            result = _select_and_rank(store, space, study, sweep, t_start)
    return result


def _select_and_rank(store, space, study, sweep, t_start) -> StudyResult:
    import pyarrow as pa
    import pyarrow.parquet as pq

    from . import selection as sel

    out = store.path
    settings = selection_settings(study)
    t0 = time.perf_counter()
    table = pq.read_table(sweep.candidates)
    columns = {name: table.column(name).to_numpy() for name in table.column_names}
    post, front, kept, objectives = select_sets(columns, settings)
    selection_s = time.perf_counter() - t0

    t0 = time.perf_counter()
    final = _final_characteristics(space, study, columns, kept)
    final_s = time.perf_counter() - t0

    smart = {name: columns[name][kept] for name in table.column_names}
    smart.update(final)
    usable = np.isfinite(final["final_area"])
    ratios = {f"ratio_{o.name}": np.full(len(kept), np.nan) for o in objectives}
    score = np.full(len(kept), np.nan)
    rank = np.zeros(len(kept), dtype=np.int64)
    if usable.any():
        fin = {o.name: final[f"final_{o.name}"][usable] for o in objectives}
        r, s, k = sel.tradeoff_scores(fin, objectives, weights=settings["weights"] or None)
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
    order = np.argsort(rank, kind="stable")
    smart = {k: np.asarray(v)[order] for k, v in smart.items()}

    _write_table(out / "pareto.parquet", table.take(pa.array(front, type=pa.int64())))
    _write_table(out / "smart.parquet", pa.table(smart))
    summary = {
        "study": study.name,
        "counts": {
            "designs": sweep.n_designs,
            "workspaces": sweep.n_workspaces,
            "post_threshold": len(post),
            "pareto": len(front),
            "smart": len(kept),
        },
        "timings": {
            "sweep_s": sweep.timings["sweep_s"],
            "selection_s": selection_s,
            "final_s": final_s,
            "total_s": time.perf_counter() - t_start,
            "compile_s": sweep.timings["compile_s"],
        },
        "selection": {**settings, "objectives": [f"{n}:{d}" for n, d in settings["objectives"]]},
        "sweep_step": study.workspace.h_step,
        "final_step": study.workspace.final_h_step,
        "resumed_chunks": sweep.resumed_chunks,
        "smart": [_summary_row(smart, i) for i in range(len(kept))],
    }
    store.write_json("summary.json", summary)
    return StudyResult(out, summary, smart)


def _summary_row(smart: dict, i: int) -> dict:
    keys = ("rank", "score", "design_id", "workspace", "base_q_x", "base_q_y", "base_r_x",
            "base_r_y", "final_area_points", "final_area", "final_compactness", "final_mean",
            "final_std")
    return {k: (int(smart[k][i]) if np.issubdtype(np.asarray(smart[k]).dtype, np.integer)
                else float(smart[k][i])) for k in keys}


def _write_table(path: Path, table) -> None:
    import io

    import pyarrow.parquet as pq

    from .io.store import atomic_write_bytes

    buf = io.BytesIO()
    pq.write_table(table, buf)
    atomic_write_bytes(path, buf.getvalue())
