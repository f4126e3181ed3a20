"""The haptic layers' own pass (issue 28; method.md §2.12): ``resolution``, ``force_resolution``
and ``inertia`` summarized per workspace, over its usable locations, outside the map and sweep
kernels.

The map and sweep kernels never see these layers (:func:`samm.maps.layers.kernel_layer_names`),
so a study that does not name them compiles and loads none of their code: this module, and the
compiled kernels it calls (:mod:`samm.mechanisms._haptic_kernels`,
:mod:`samm.workspaces._haptic_pass`), are imported only by a study that names one.

Where it runs:

- **candidates** (:func:`candidate_columns`, from :func:`samm.sweep.sweep_designs`, after the
  sweep's own kernels): every design of the chunk that has a workspace is mapped again
  (:func:`samm.maps.location_value`, the sweep's checks, so the same usable locations and
  labels, checked against the sweep's rows), labelled, and at each usable location the figures
  are computed at every orientation and reduced to their worst; then summarized per
  workspace. The candidate table holds the summaries, so that thresholds, objectives and the
  explorer can use them like every other layer's;
- **one design** (:func:`characterize_haptic`, from :func:`samm.analysis.evaluate`: the final
  re-mapping of the kept designs, ``samm evaluate``, the report, the sheet): on that map's
  usable locations and labels.

Per location, each figure is the worst over the orientation range: the largest position and
force resolution, the smallest lightest-direction mass, the largest heaviest-direction mass and
the largest ratio. Per workspace: ``resolution_min/mean/max`` (the study's length unit),
``force_resolution_min/mean/max`` (N), ``inertia_min`` (the least lightest-direction mass, kg),
``inertia_mean``, ``inertia_max`` (the heaviest-direction mass's mean and most, kg),
``inertia_ratio_mean``, ``inertia_ratio_max``.
"""

from __future__ import annotations

import numpy as np

from ..errors import ConfigError
from ..maps.layers import haptic_layer_names
from .characteristics import layer_columns

__all__ = ["HAPTIC_COLUMNS", "candidate_columns", "characterize_haptic", "haptic_columns",
           "summarize_figures"]

HAPTIC_COLUMNS = ("resolution_min", "resolution_mean", "resolution_max",
                  "force_resolution_min", "force_resolution_mean", "force_resolution_max",
                  "inertia_min", "inertia_mean", "inertia_max", "inertia_ratio_mean",
                  "inertia_ratio_max")
"""Every summary the pass computes, in its kernels' column order."""

# (figure column of samm.mechanisms._haptic_kernels, statistic) of each summary
_SOURCES = ((0, "min"), (0, "mean"), (0, "max"), (1, "min"), (1, "mean"), (1, "max"),
            (2, "min"), (3, "mean"), (3, "max"), (4, "mean"), (4, "max"))


def haptic_columns(layers) -> tuple[str, ...]:
    """The summary columns of the haptic layers among ``layers``, in column order."""
    return layer_columns(haptic_layer_names(layers))


def _constants(settings) -> np.ndarray:
    """The kernels' constants from ``settings.haptic_inputs`` (a Study sets them)."""
    from ..mechanisms._haptic_kernels import N_CONSTS

    if settings.haptic_inputs is None:
        raise ConfigError("workspace.layers", list(settings.layers),
                          "the haptic layers need their inputs from a study's [actuators] and"
                          " [links] tables (workspace.haptic_inputs is not set)")
    consts = np.asarray(settings.haptic_inputs, dtype=np.float64)
    if consts.shape != (N_CONSTS,):
        raise ConfigError("workspace.haptic_inputs", list(settings.haptic_inputs),
                          f"must hold {N_CONSTS} numbers")
    return consts


def _phis(settings) -> np.ndarray:
    from ..maps import phi_samples

    return phi_samples(settings.phi_min, settings.phi_max, settings.phi_step)


def summarize_figures(figures: np.ndarray, labels: np.ndarray, k: int) -> np.ndarray:
    """Every summary of :data:`HAPTIC_COLUMNS` per label 1..k (rows), from the per-location
    figures (``figures`` (m, 5), :data:`samm.mechanisms._haptic_kernels.N_FIGURES`) of
    locations of labels ``labels`` (m,); NaN for a label without locations or with a NaN
    figure (the NumPy reduction; the candidate pass's kernel reduces the same way)."""
    out = np.full((k, len(_SOURCES)), np.nan)
    if figures.shape[0] == 0:
        return out
    order = np.argsort(labels, kind="stable")
    lab = labels[order]
    fig = figures[order]
    starts = np.searchsorted(lab, np.arange(1, k + 2))
    for j in range(k):
        a, b = starts[j], starts[j + 1]
        if b <= a:
            continue
        seg = fig[a:b]
        for c, (f, stat) in enumerate(_SOURCES):
            v = seg[:, f]
            out[j, c] = (v.min() if stat == "min" else v.max() if stat == "max"
                         else v.mean())
    return out


def characterize_haptic(mech, settings, m, labels, workspaces) -> dict[str, np.ndarray]:
    """The haptic layers' summaries (those of ``settings.layers``) of each workspace of one
    design's map ``m`` (its ``labels``; ``workspaces`` its characterization, whose order the
    columns follow), from the figures at its usable locations."""
    from ..mechanisms._haptic_kernels import N_FIGURES, haptic_locations

    consts = _constants(settings)
    lab = np.asarray(labels)
    iy, ix = np.nonzero(lab)
    xs = np.ascontiguousarray(np.asarray(m.xs, dtype=np.float64)[ix])
    ys = np.ascontiguousarray(np.asarray(m.ys, dtype=np.float64)[iy])
    fig = np.empty((xs.size, N_FIGURES))
    if xs.size:
        haptic_locations(mech.kernel_id, mech.params, _phis(settings), consts, xs, ys, fig)
    k = int(lab.max()) if lab.size else 0
    summary = summarize_figures(fig, lab[iy, ix].astype(np.int64), k)
    order = np.asarray(workspaces.label, dtype=np.int64)
    rows = summary[order - 1] if order.size else np.empty((0, summary.shape[1]))
    wanted = haptic_columns(settings.layers)
    return {c: np.ascontiguousarray(rows[:, HAPTIC_COLUMNS.index(c)]) for c in wanted}


def candidate_columns(kind: int, params: np.ndarray, start: int, settings, step: float,
                      phis: np.ndarray, columns: dict) -> dict[str, np.ndarray]:
    """The haptic summaries of the candidate rows ``columns`` (the sweep's, of the designs
    ``params`` in order, of ids ``start``, ``start + 1``, ...) of one chunk.

    ``phis`` are the orientations in the sweep's checking order (the same usability). Raises
    RuntimeError where the pass's workspaces are not the sweep's (a count or an area differs):
    they are mapped by the same checks and must be.
    """
    from ._haptic_pass import N_SUMMARIES, haptic_sweep

    consts = _constants(settings)
    ids = np.asarray(columns["design_id"], dtype=np.int64)
    n = params.shape[0]
    wanted = haptic_columns(settings.layers)
    if ids.size == 0:
        return {c: np.empty(0) for c in wanted}
    local = ids - int(start)
    counts = np.bincount(local, minlength=n)
    todo = np.flatnonzero(counts > 0)
    capacity = int(counts.max())
    sub = np.ascontiguousarray(params[todo])
    rows = np.full((todo.size, capacity, N_SUMMARIES), np.nan)
    got = np.zeros(todo.size, dtype=np.int64)
    areas = np.zeros((todo.size, capacity), dtype=np.int64)
    haptic_sweep(kind, sub, float(step), phis, float(settings.threshold), consts, rows, got,
                 areas)
    if not np.array_equal(got, counts[todo]):
        raise RuntimeError("the haptic pass's workspaces are not the sweep's (counts differ)")
    where = np.searchsorted(todo, local)
    rank = np.asarray(columns["workspace"], dtype=np.int64)
    if not np.array_equal(areas[where, rank], np.asarray(columns["area_points"])):
        raise RuntimeError("the haptic pass's workspaces are not the sweep's (areas differ)")
    picked = rows[where, rank]
    return {c: np.ascontiguousarray(picked[:, HAPTIC_COLUMNS.index(c)]) for c in wanted}
