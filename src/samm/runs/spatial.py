"""A spatial study (the Delta's, issue 35) from its design grid to its ranked designs: the
design sweep in three dimensions chunk by chunk into the run store (resumable, as the planar
sweep), the selection (thresholds → Pareto → reduced set) on the 3-D characteristics, the kept
designs re-mapped at ``workspace.final_h_step`` (their largest inscribed box found there), the
trade-off ranks and the grid convergence, the ``pareto`` and ``smart`` tables and
``summary.json``.

The candidate table's columns: every design variable of the mechanism (table units), then
``design_id``, ``workspace`` (its rank within the design, 0 the largest), ``n_workspaces`` (the
design's count: at most :data:`MAX_WORKSPACES` rows are kept per design) and the 3-D
characteristics (:mod:`samm.workspaces.spatial.characteristics`); the ``box_*`` columns only
when the selection names one (the box is the costliest characteristic). A kept candidate's final
workspace is the final map's workspace of the same sign whose centroid is nearest its own.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from .._checks import check_memory
from ..designs import design_space
from ..io._arrow import arrow_array, arrow_table, read_parquet, to_numpy
from ..io.layout import MANIFEST, SUMMARY, TABLES, RunLayout
from ..io.run import table_digests
from ..io.store import RunDirectoryError, RunStore
from ..io.summary import Counts, RunSummary, Timings
from ..maps.spatial import SPATIAL_BYTES_PER_POINT
from ..selection import select_sets
from ..selection.convergence import grid_convergence
from ..sweep.progress import Progress
from ..workspaces.spatial.characteristics import (
    SPATIAL_TABLE_CHARACTERISTICS,
    SpatialUnits,
    spatial_layer_columns,
)
from .convergence import convergence_summary
from .finish import final_ranks
from .options import StudyResult
from .tables import write_table
from .thresholds import threshold_warnings

__all__ = ["MAX_WORKSPACES", "run_spatial", "spatial_candidate_columns"]

MAX_WORKSPACES = 16
"""Workspaces kept per design in the candidate table (its largest; ``n_workspaces`` counts
them all)."""
_SWEEP_INDEPENDENT = ("selection",)


def _needs_box(settings) -> bool:
    """Whether a threshold or an objective names a characteristic of the inscribed box."""
    names = [t.name for t in settings.thresholds] + [o.name for o in settings.objectives]
    return any(n.startswith("box_") for n in names)


def spatial_candidate_columns(mechanism_class, box: bool = False, layers=()) -> list[str]:
    """The candidate table's columns of a spatial study (module docstring), then the
    per-workspace columns of its 3-D layers (``conditioning``: ``conditioning_mean``,
    ``conditioning_min``, ``gci_integral``)."""
    return [*mechanism_class.variable_names(), "design_id", "workspace", "n_workspaces",
            *(c.name for c in SPATIAL_TABLE_CHARACTERISTICS
              if box or not c.name.startswith("box_")), *spatial_layer_columns(layers)]


def spatial_layers(study) -> tuple[str, ...]:
    """The study's ``workspace.layers`` that a 3-D map carries (``conditioning``); a
    ConfigError naming the key for any other (none is available in 3-D yet)."""
    from ..errors import ConfigError
    from ..workspaces.spatial._columns import LAYERS3D

    layers = tuple(study.workspace.layers)
    other = [name for name in layers if name not in LAYERS3D]
    if other:
        raise ConfigError("workspace.layers", list(layers),
                          f"{other[0]!r} is not available for a spatial study (mechanism"
                          f" {study.mechanism.type}) yet; its maps carry"
                          f" {', '.join(LAYERS3D)}")
    return layers


def _check_work(space, study, chunk_size: int, threads: int | None) -> None:
    """Bound the run's memory before the run is created: the sweep's (the threads' buffers for
    the largest design's grid and one chunk's rows: the figures of
    :func:`samm.sweep.spatial.sweep_spatial`, which checks each chunk again) and the final
    re-mapping's (the largest design's map at ``workspace.final_h_step``, its labels, the
    characterization's scratch and a layer: four times the map's bytes a point)."""
    import numba

    from ..mechanisms._spatial_dispatch import sweep_inputs
    from ..sweep.spatial import SWEEP3D_BYTES_PER_POINT
    from ..workspaces.spatial._columns import N_COLUMNS3D

    cls = space.mechanism_class
    packed = cls.pack(space.base, space.names, space.values)
    packed = packed[~cls.invalid(packed)]
    _, _, _, lo, hi = sweep_inputs(space.base.type, packed)
    reach = np.all(lo <= hi, axis=1)
    step = study.workspace.h_step
    points = np.prod(np.ceil(hi[reach] / step) - np.floor(lo[reach] / step) + 1, axis=1)
    largest = float(points.max()) if points.size else 0.0
    threads = numba.config.NUMBA_NUM_THREADS if threads is None else threads
    need = (min(threads, max(1, points.size)) * largest * SWEEP3D_BYTES_PER_POINT
            + float(min(chunk_size, len(space))) * MAX_WORKSPACES * N_COLUMNS3D * 8)
    check_memory("workspace.h_step", step, need,
                 f"the sweep (its largest design's grid {largest:,.0f} points, on {threads}"
                 " threads) needs")
    # the final re-mapping: one kept design at a time, the largest's grid at the final step
    final = study.workspace.final_h_step
    points = np.prod(np.ceil(hi[reach] / final) - np.floor(lo[reach] / final) + 1, axis=1)
    largest = float(points.max()) if points.size else 0.0
    check_memory("workspace.final_h_step", final, largest * SPATIAL_BYTES_PER_POINT * 4,
                 f"the final map of the largest design ({largest:,.0f} grid points) needs")


def _open(study, out: Path, space, columns, *, resume: bool, chunk_size: int) -> RunStore:
    if not (isinstance(chunk_size, int) and chunk_size > 0):
        raise ValueError(f"chunk_size must be a positive integer, got {chunk_size!r}")
    if resume:
        if not RunLayout(out).manifest.exists():
            raise RunDirectoryError(out, f"holds no run to resume (no {MANIFEST})")
        return RunStore.open(out, study=study.to_dict(), may_differ_in=_SWEEP_INDEPENDENT,
                             columns=columns)
    return RunStore.create(out, study=study.to_dict(), n_designs=len(space),
                           chunk_size=chunk_size, columns=columns)


def _chunk_rows(space, study, start: int, stop: int, columns, box: bool, threads) -> dict:
    """The candidate rows of designs ``start:stop`` in the table's column order."""
    from ..sweep.spatial import sweep_spatial

    ws = study.workspace
    rows = sweep_spatial(space.base, space.names, space.values[start:stop], ws.h_step,
                         ws.threshold, box=box, max_workspaces=MAX_WORKSPACES, threads=threads,
                         layers=ws.layers)
    n = len(rows["design_id"])
    base = space.base.variable_values()
    out = {}
    for name in columns:
        if name in rows:
            out[name] = rows[name]
        else:  # a design variable the grid does not vary: the base design's value
            out[name] = np.full(n, float(base[name]))
    out["design_id"] = out["design_id"] + start
    return out


def _final(space, study, columns: dict, kept) -> dict:
    """Each kept candidate's workspace re-mapped at the final step (module docstring)."""
    from ..analysis.spatial import evaluate_spatial

    names = [c.name for c in SPATIAL_TABLE_CHARACTERISTICS]
    names += list(spatial_layer_columns(study.workspace.layers))
    final = {f"final_{c}": np.full(len(kept), np.nan) for c in names}
    cache: dict[int, object] = {}
    for i, r in enumerate(kept):
        d = int(columns["design_id"][r])
        if d not in cache:
            cache[d] = evaluate_spatial(space.mechanism(d), study.workspace,
                                        step=study.workspace.final_h_step, box=True,
                                        layers=study.workspace.layers)
        ws = cache[d].workspaces
        same = np.flatnonzero(ws.sign == columns["sign"][r])
        if len(same) == 0:
            continue
        dist = np.sqrt((ws.centroid_x[same] - columns["centroid_x"][r]) ** 2
                       + (ws.centroid_y[same] - columns["centroid_y"][r]) ** 2
                       + (ws.centroid_z[same] - columns["centroid_z"][r]) ** 2)
        j = same[int(np.argmin(dist))]
        for c in names:
            column = cache[d].layer_columns.get(c)
            final[f"final_{c}"][i] = (getattr(ws, c) if column is None else column)[j]
    return final


def _summary_rows(smart: dict, key_variables) -> tuple[dict, ...]:
    """summary.json's ``smart``: rank, score, ids, the key variables and the final values."""
    out = []
    finals = [k for k in smart if k.startswith("final_")]
    for i in range(len(smart["rank"])):
        row = {"rank": int(smart["rank"][i]), "score": _plain(smart["score"][i]),
               "design_id": int(smart["design_id"][i]),
               "workspace": int(smart["workspace"][i])}
        row.update({k: _plain(smart[k][i]) for k in key_variables})
        row.update({k: _plain(smart[k][i]) for k in finals})
        out.append(row)
    return tuple(out)


def _plain(v):
    v = float(v)
    return v if np.isfinite(v) else None


def run_spatial(study, out, *, resume: bool = False, chunk_size: int = 8192,
                threads: int | None = None, progress=None,
                t_start: float | None = None) -> StudyResult:
    """Run a spatial grid study into the run directory ``out`` (module docstring).

    Parameters
    ----------
    study : Study
        A study of a spatial mechanism, ``design.strategy = "grid"``.
    out : path-like
        The run directory: created (it must not hold a run) or, with ``resume``, continued.
    resume, chunk_size, threads, progress
        As :func:`samm.runs.run_study` takes them.
    t_start : float, optional
        ``time.perf_counter()`` when the command started (default: now).

    Returns
    -------
    StudyResult
    """
    t_start = time.perf_counter() if t_start is None else t_start
    out = Path(out)
    space = design_space(study)
    settings = study.selection
    box = _needs_box(settings)
    columns = spatial_candidate_columns(space.mechanism_class, box, spatial_layers(study))
    _check_work(space, study, chunk_size, threads)
    units = SpatialUnits.of_study(study)
    store = _open(study, out, space, columns, resume=resume, chunk_size=chunk_size)
    with store.lock():
        resumed = len(store.finished)
        t0 = time.perf_counter()
        _chunk_rows(space, study, 0, min(1, len(space)), columns, box, threads)  # compile
        compile_s = time.perf_counter() - t0
        bar = Progress(len(space), progress)
        done = sum(store.chunk_range(i)[1] - store.chunk_range(i)[0] for i in store.finished)
        bar.start(done)
        t0 = time.perf_counter()
        for i in store.pending():
            start, stop = store.chunk_range(i)
            store.write_chunk(i, _chunk_rows(space, study, start, stop, columns, box, threads))
            done += stop - start
            bar.update(done)
        candidates = store.finalize(units.table_metadata(columns))
        bar.update(len(space), force=True)
        bar.close()
        sweep_s = time.perf_counter() - t0

        t0 = time.perf_counter()
        table = read_parquet(candidates)
        cols = {name: to_numpy(table.column(name)) for name in table.column_names}
        post, front, kept, objectives = select_sets(cols, settings)
        warnings = threshold_warnings(cols, settings, units)
        selection_s = time.perf_counter() - t0

        t0 = time.perf_counter()
        final = _final(space, study, cols, kept)
        final_s = time.perf_counter() - t0
        smart = {name: cols[name][kept] for name in table.column_names}
        smart.update(final)
        usable = np.isfinite(final["final_volume"])  # vanished at the final step: last
        ratios, score, rank = final_ranks(final, objectives, settings, usable)
        smart.update(ratios)
        smart["score"] = score
        smart["rank"] = rank
        conv = grid_convergence(
            {o.name: cols[o.name][kept] for o in objectives}
            | {k: cols[k][kept] for k in settings.bounds()},
            {o.name: final[f"final_{o.name}"] for o in objectives}
            | {k: final[f"final_{k}"] for k in settings.bounds()},
            objectives, sweep_step=study.workspace.h_step,
            final_step=study.workspace.final_h_step, thresholds=settings.bounds())
        smart["pareto_at_final"] = conv["pareto"]
        smart["passes_thresholds_at_final"] = conv["passes_thresholds"]
        for o in objectives:
            smart[f"change_{o.name}"] = conv["change"][o.name]
        order = np.argsort(rank, kind="stable")
        smart = {k: np.asarray(v)[order] for k, v in smart.items()}
        write_table(out / TABLES["pareto"], table.take(arrow_array(front, np.int64)), units)
        write_table(out / TABLES["smart"], arrow_table(smart), units)
        counts = Counts(designs=len(space), workspaces=table.num_rows,
                        post_threshold=len(post), pareto=len(front), smart=len(kept))
        timings = Timings(sweep_s=sweep_s, selection_s=selection_s, final_s=final_s,
                          total_s=time.perf_counter() - t_start, compile_s=compile_s)
        summary = RunSummary(
            study=study.name, unit=study.unit, counts=counts, timings=timings,
            selection=settings.to_table(), warnings=tuple(warnings.values()),
            idle_thresholds=tuple(warnings), sweep_step=study.workspace.h_step,
            final_step=study.workspace.final_h_step, resumed_chunks=resumed,
            redone_chunks=tuple(int(i) for i in store.redone),
            smart=_summary_rows(smart, space.mechanism_class.key_variables()),
            convergence=convergence_summary(conv, cols, kept, order, objectives, study),
        )
        summary = summary.replace(tables=table_digests(store.path))
        store.write_json(SUMMARY, summary.to_json())
    return StudyResult(out, summary, smart)
