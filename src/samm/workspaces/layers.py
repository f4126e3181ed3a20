"""Per-layer characteristics of workspaces: each extra map layer summarized over each workspace.

A phi-range map's extra layers (:mod:`samm.maps.layers`, e.g. ``conditioning``) hold one value
per usable location; over the points of each workspace (:func:`samm.workspaces.label`) this
module reports their minimum and mean, as the characteristics ``<layer>_min`` and
``<layer>_mean``, and for the force layers their 5th percentile ``<layer>_p05`` too (e.g.
``conditioning_min``: the worst inverse condition number anywhere in the workspace over the
whole orientation range; ``force_p05``: the force guaranteed over the whole orientation range at
95 % of the workspace's points). The compiled kernel is used by :func:`characterize_layers` and
by the sweep; :func:`_characterize_layers_reference` is the plain NumPy reference.

The characteristics themselves (names, column order, dtype, dimension, symbol, label, doc) are
entries of the characteristics registry,
:data:`samm.workspaces.characteristics.LAYER_CHARACTERISTICS`, built from the layer registry;
:func:`layer_columns` and :func:`layer_characteristics` are the registry's, re-exported here.

Examples
--------
>>> import numpy as np
>>> from samm.workspaces import characterize, label
>>> values = np.array([[0.5, 0.4, 0.0, -0.2]])
>>> labels, signs = label(values)
>>> ws = characterize(values, labels, signs, step=1.0)
>>> cols = characterize_layers({"conditioning": np.array([[0.9, 0.7, np.nan, 0.3]])},
...                            labels, ws)
>>> cols["conditioning_min"], cols["conditioning_mean"]
(array([0.7, 0.3]), array([0.8, 0.3]))
>>> characterize_layers({"force": np.array([[9.0, 7.0, np.nan, 3.0]])}, labels, ws)["force_p05"]
array([7.1, 3. ])
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from .._jit import jit
from ..maps.layers import check_layer_names
from .characteristics import (
    KERNEL_STATISTICS,
    LAYER_STATISTICS,
    layer_characteristics,
    layer_columns,
    layer_kernel_offsets,
)

__all__ = ["KERNEL_STATISTICS", "LAYER_STATISTICS", "characterize_layers",
           "layer_characteristics", "layer_columns"]

N_STATISTICS = len(KERNEL_STATISTICS)
if KERNEL_STATISTICS != ("min", "mean", "p05", "area"):  # pragma: no cover - kernel order
    raise RuntimeError(f"KERNEL_STATISTICS = {KERNEL_STATISTICS}: _layer_summary_kernel"
                       " computes ('min', 'mean', 'p05', 'area')")

P05 = 0.05  # the p05 statistic's quantile


@jit
def _quantile_sorted(a, q):
    """Quantile ``q`` of the sorted, NaN-free samples ``a`` (len >= 1), interpolated linearly
    as ``numpy.percentile``/``quantile`` do by default (the same operations, so the same bits):
    the virtual index (n - 1) q between samples lo and lo + 1, blended from the nearer one."""
    n = a.shape[0]
    h = (n - 1) * q
    lo = math.floor(h)
    hi = min(lo + 1, n - 1)
    t = h - lo
    d = a[hi] - a[lo]
    if t >= 0.5:
        return a[hi] - d * (1.0 - t)
    return a[lo] + d * t


@jit
def _layer_summary_kernel(layers, labels, k, cell_area=1.0):
    """Per label j (row j - 1): min, mean, 5th percentile and the area of the points where it
    is >= 1 (their count times ``cell_area``, the grid step squared) of every layer
    (``layers`` (n, ny, nx)) over the label's points, as columns (layer 0 min, layer 0 mean,
    layer 0 p05, layer 0 area, layer 1 min, ...). A NaN on a point makes its label's
    statistics NaN (the area counts the points known to be >= 1). Means use a compensated
    (Neumaier) sum; the percentile sorts each label's values (gathered by a counting sort on
    the labels)."""
    n_layers, ny, nx = layers.shape
    count = np.zeros(k, dtype=np.int64)
    lo = np.full((k, n_layers), np.inf)
    total = np.zeros((k, n_layers))
    comp = np.zeros((k, n_layers))
    above = np.zeros((k, n_layers), dtype=np.int64)
    for iy in range(ny):
        for ix in range(nx):
            lab = labels[iy, ix]
            if lab == 0:
                continue
            j = lab - 1
            count[j] += 1
            for i in range(n_layers):
                a = layers[i, iy, ix]
                if a >= 1.0:
                    above[j, i] += 1
                if a != a or lo[j, i] != lo[j, i]:
                    lo[j, i] = np.nan
                elif a < lo[j, i]:
                    lo[j, i] = a
                t = total[j, i] + a
                if abs(total[j, i]) >= abs(a):
                    comp[j, i] += (total[j, i] - t) + a
                else:
                    comp[j, i] += (a - t) + total[j, i]
                total[j, i] = t
    # each label's points, in one buffer (segment j at start[j]:start[j + 1])
    start = np.zeros(k + 1, dtype=np.int64)
    for j in range(k):
        start[j + 1] = start[j] + count[j]
    gathered = np.empty((n_layers, start[k]))
    fill = start[:k].copy()
    for iy in range(ny):
        for ix in range(nx):
            lab = labels[iy, ix]
            if lab != 0:
                for i in range(n_layers):
                    gathered[i, fill[lab - 1]] = layers[i, iy, ix]
                fill[lab - 1] += 1
    out = np.empty((k, N_STATISTICS * n_layers))
    for j in range(k):
        for i in range(n_layers):
            c = N_STATISTICS * i
            if count[j] == 0:
                out[j, c] = np.nan
                out[j, c + 1] = np.nan
                out[j, c + 2] = np.nan
                out[j, c + 3] = np.nan
                continue
            out[j, c] = lo[j, i]
            out[j, c + 1] = (total[j, i] + comp[j, i]) / count[j]
            out[j, c + 3] = np.nan if lo[j, i] != lo[j, i] else above[j, i] * cell_area
            if lo[j, i] != lo[j, i]:  # a NaN point
                out[j, c + 2] = np.nan
            else:
                out[j, c + 2] = _p05(gathered[i, start[j]:start[j + 1]])
    return out


@jit
def _p05(a):
    """:func:`_quantile_sorted` of the sorted NaN-free samples ``a`` at P05, from the two
    order statistics it reads, selected (np.partition, linear time) instead of sorted: the
    same values, and the same bits unless one is zero (0.0 and -0.0 are equal, so which of
    them a sort puts there is the sort's choice): then from the sorted samples."""
    n = a.shape[0]
    h = (n - 1) * P05
    lo = math.floor(h)
    hi = min(lo + 1, n - 1)
    if n < 16:
        return _quantile_sorted(np.sort(a), P05)
    part = np.partition(a, hi)
    b = part[hi]
    c = part[:hi].max() if hi > lo else b  # the largest of the hi smallest is order stat lo
    if b == 0.0 or c == 0.0:
        return _quantile_sorted(np.sort(a), P05)
    t = h - lo
    d = b - c
    if t >= 0.5:
        return b - d * (1.0 - t)
    return c + d * t


def _check(layers: Mapping[str, np.ndarray], labels, workspaces):
    names = check_layer_names(list(layers))
    lab = np.asarray(labels)
    if lab.ndim != 2 or not np.issubdtype(lab.dtype, np.integer):
        raise ValueError(f"labels: must be a 2-D integer array, got {lab.dtype} of shape"
                         f" {lab.shape}")
    stack = np.empty((len(names), *lab.shape))
    for i, n in enumerate(names):
        arr = np.asarray(layers[n], dtype=np.float64)
        if arr.shape != lab.shape:
            raise ValueError(f"layers[{n!r}]: shape {arr.shape} differs from labels' shape"
                             f" {lab.shape}")
        stack[i] = arr
    order = np.asarray(workspaces.label, dtype=np.int64)
    if order.size and (order.min() < 1 or (lab.size and order.max() > lab.max())):
        raise ValueError("workspaces: its labels are not those of `labels`; characterize the"
                         " same labels")
    return names, np.ascontiguousarray(lab, dtype=np.int32), stack, order


def _cell_area(workspaces, step) -> float:
    """The area of one grid point: ``step`` squared, else the workspaces' area per point."""
    if step is not None:
        return float(step) * float(step)
    area = np.asarray(workspaces.area, dtype=np.float64)
    points = np.asarray(workspaces.area_points, dtype=np.float64)
    return float(area[0] / points[0]) if area.size else 1.0


def characterize_layers(layers: Mapping[str, np.ndarray], labels, workspaces, step=None
                        ) -> dict[str, np.ndarray]:
    """Summarize each extra layer over each workspace.

    Parameters
    ----------
    layers : mapping of str to ndarray of shape (ny, nx)
        Extra layers of a map by name (:attr:`samm.maps.ManipulabilityMap.layers`).
    labels : ndarray of shape (ny, nx), integer
        The map's workspace labels (:func:`samm.workspaces.label`).
    workspaces : Workspaces
        The characterization of those labels (:func:`samm.workspaces.characterize`): the
        columns follow its order (largest first).
    step : float, optional
        The grid step, for the ``area`` statistic (default: the workspaces' area per point).

    Returns
    -------
    dict of str to ndarray of shape (k,)
        ``<layer>_<statistic>`` for each layer and each of :data:`LAYER_STATISTICS`, in the
        order of :func:`layer_columns`; NaN where a layer is NaN on a point of the workspace.

    Raises
    ------
    ConfigError
        For an unknown layer name.
    ValueError
        For arrays of the wrong shape, or workspaces not characterized from these labels.
    """
    names, lab, stack, order = _check(layers, labels, workspaces)
    k = int(lab.max()) if lab.size else 0
    summary = _layer_summary_kernel(stack, lab, k, _cell_area(workspaces, step))
    rows = summary[order - 1] if order.size else np.empty((0, summary.shape[1]))
    columns = layer_columns(names)
    offsets = layer_kernel_offsets(names)
    return {c: np.ascontiguousarray(rows[:, j]) for j, c in zip(offsets, columns, strict=True)}


def _characterize_layers_reference(layers: Mapping[str, np.ndarray], labels, workspaces,
                                   step=None) -> dict[str, np.ndarray]:
    """Reference of :func:`characterize_layers`: NumPy, one workspace (label) at a time."""
    names, lab, stack, order = _check(layers, labels, workspaces)
    cell = _cell_area(workspaces, step)
    reduce = {"min": np.min, "mean": np.mean, "p05": lambda v: np.quantile(v, P05),
              "area": lambda v: np.nan if np.isnan(v).any() else np.sum(v >= 1.0) * cell}
    out: dict[str, list] = {c: [] for c in layer_columns(names)}
    chars = {n: [c.statistic for c in layer_characteristics([n])] for n in names}
    for label in order:
        mask = lab == label
        for i, n in enumerate(names):
            for s in chars[n]:
                out[f"{n}_{s}"].append(reduce[s](stack[i][mask]))
    return {c: np.asarray(v, dtype=np.float64) for c, v in out.items()}
