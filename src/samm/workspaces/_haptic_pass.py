"""The candidate pass of the haptic layers (issue 28; :mod:`samm.workspaces.haptic`): one
compiled kernel per mechanism kind, imported only by a study that names a haptic layer.

For each design (threads claim them one at a time, :mod:`samm._atomic`), the map is made as
:func:`samm.sweep._kernels.sweep_chunk` makes it with every pruning idea on (the design's box,
each row's span, the reach bound, the first orientations one by one): the same usable locations
and values, so the same labels and the same workspaces in the same order
(:func:`samm.workspaces._kernels._characterize_kernel`). At each usable location the haptic
figures (:func:`samm.mechanisms._haptic_kernels.location_figures`) are reduced over the
orientations, then summarized per workspace (min, mean, max) into the rows, in the order of
:data:`samm.workspaces.haptic.HAPTIC_COLUMNS`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from .._atomic import WORKERS, fetch_add, new_counter
from .._jit import jit, per_kind
from ..maps import EARLY_CHECKS, location_value
from ..mechanisms import _dispatch as _kernels
from ..mechanisms._haptic_kernels import N_FIGURES, location_figures
from ._kernels import _characterize_kernel, _label_kernel
from .characteristics import COL

__all__ = ["N_SUMMARIES", "haptic_sweep"]

N_SUMMARIES = 11
"""Summaries per workspace (:data:`samm.workspaces.haptic.HAPTIC_COLUMNS`)."""


@jit
def _summaries(fig, lab, m, rank_of, k, out, d):
    """The summaries of figures ``fig[:m]`` (at locations of labels ``lab[:m]``) per workspace
    (``rank_of[label - 1]``) into ``out[d, :k]``: per figure its min, sum and max, NaN-aware
    (a NaN figure makes that figure's summaries of its workspace NaN, as NumPy's would be)."""
    lo = np.full((k, N_FIGURES), math.inf)
    hi = np.full((k, N_FIGURES), -math.inf)
    total = np.zeros((k, N_FIGURES))
    nan = np.zeros((k, N_FIGURES), dtype=np.bool_)
    count = np.zeros(k, dtype=np.int64)
    for j in range(m):
        r = rank_of[lab[j] - 1]
        count[r] += 1
        for c in range(N_FIGURES):
            v = fig[j, c]
            if v != v:
                nan[r, c] = True
                continue
            lo[r, c] = min(lo[r, c], v)
            hi[r, c] = max(hi[r, c], v)
            total[r, c] += v
    for r in range(k):
        for c in range(N_FIGURES):
            if nan[r, c] or count[r] == 0:
                lo[r, c] = hi[r, c] = total[r, c] = math.nan
        n = count[r]
        out[d, r, 0] = lo[r, 0]
        out[d, r, 1] = total[r, 0] / n
        out[d, r, 2] = hi[r, 0]
        out[d, r, 3] = lo[r, 1]
        out[d, r, 4] = total[r, 1] / n
        out[d, r, 5] = hi[r, 1]
        out[d, r, 6] = lo[r, 2]
        out[d, r, 7] = total[r, 3] / n
        out[d, r, 8] = hi[r, 3]
        out[d, r, 9] = total[r, 4] / n
        out[d, r, 10] = hi[r, 4]


@jit(inline="always")
def _haptic_design(kind, params, d, step, phis, threshold, consts, out, counts, areas):
    """Design d's workspaces' haptic summaries into ``out[d]`` (capacity, N_SUMMARIES), their
    count into ``counts[d]`` and their area in points into ``areas[d]``, in the sweep's order
    (largest first); ``-count`` where the design has more workspaces than the capacity."""
    capacity = out.shape[1]
    n_phi = phis.shape[0]
    p = params[d]
    cx, cy, half = _kernels.grid(kind, p)
    x0 = cx - half
    y0 = cy - half
    n_grid = math.floor(2.0 * half / step + 1e-9) + 1
    table = _kernels.prepare(kind, p, phis)
    bx0, bx1, by0, by1 = _kernels.box(kind, p)
    ix0 = max(0, math.ceil((bx0 - x0) / step - 1e-9))
    ix1 = min(n_grid - 1, math.floor((bx1 - x0) / step + 1e-9))
    iy0 = max(0, math.ceil((by0 - y0) / step - 1e-9))
    iy1 = min(n_grid - 1, math.floor((by1 - y0) / step + 1e-9))
    counts[d] = 0
    if ix1 < ix0 or iy1 < iy0:
        return
    nx = ix1 - ix0 + 1
    ny = iy1 - iy0 + 1
    values = np.zeros((ny, nx))
    scratch = np.empty(n_phi)
    ux0 = nx
    ux1 = -1
    uy0 = ny
    uy1 = -1
    for iy in range(ny):
        y = y0 + step * (iy0 + iy)
        lo, hi = _kernels.span(kind, p, table, y)
        for ix in range(nx):
            x = x0 + step * (ix0 + ix)
            if lo <= x <= hi:
                v = location_value(kind, p, table, x, y, phis, threshold, scratch, True,
                                   EARLY_CHECKS)
                if v != 0.0:
                    values[iy, ix] = v
                    ux0 = min(ux0, ix)
                    ux1 = max(ux1, ix)
                    uy0 = min(uy0, iy)
                    uy1 = max(uy1, iy)
    if ux1 < 0:
        return
    used = np.ascontiguousarray(values[uy0 : uy1 + 1, ux0 : ux1 + 1])
    labels, signs = _label_kernel(used)
    k = signs.shape[0]
    if k > capacity:
        counts[d] = -k
        return
    ox = x0 + step * (ix0 + ux0)
    oy = y0 + step * (iy0 + uy0)
    r = _characterize_kernel(used, labels, signs, step, ox, oy)
    rank_of = np.empty(k, dtype=np.int64)
    for i in range(k):
        rank_of[int(r[i, 0]) - 1] = i
        areas[d, i] = int(r[i, COL.area_points])
    m = 0
    for iy in range(labels.shape[0]):
        for ix in range(labels.shape[1]):
            if labels[iy, ix] != 0:
                m += 1
    fig = np.empty((m, N_FIGURES))
    lab = np.empty(m, dtype=np.int64)
    j = 0
    for iy in range(labels.shape[0]):
        y = y0 + step * (iy0 + uy0 + iy)  # as the map's own locations
        for ix in range(labels.shape[1]):
            if labels[iy, ix] != 0:
                location_figures(kind, p, table, consts, n_phi,
                                 x0 + step * (ix0 + ux0 + ix), y, fig, j)
                lab[j] = labels[iy, ix]
                j += 1
    _summaries(fig, lab, m, rank_of, k, out, d)
    counts[d] = k


@per_kind
def haptic_design(kind):
    """:func:`_haptic_design` of mechanism ``kind``, one design (compiled apart from the
    parallel loop, whose analysis does not take the figures' tuples):
    ``haptic_design(kind, params, d, step, phis, threshold, consts, out, counts, areas)``."""
    @jit
    def haptic_design(params, d, step, phis, threshold, consts, out, counts, areas):
        _haptic_design(kind, params, d, step, phis, threshold, consts, out, counts, areas)
    return haptic_design


@per_kind
def haptic_sweep(kind):
    """Every design (row of ``params``) through :func:`haptic_design`, the threads claiming
    them one at a time (:mod:`samm._atomic`): ``haptic_sweep(kind, params, step, phis,
    threshold, consts, out, counts, areas)``."""
    one = haptic_design[kind]

    @jit(parallel=True)
    def haptic_sweep(params, step, phis, threshold, consts, out, counts, areas):
        claim = new_counter()
        for _worker in prange(WORKERS):
            while True:
                d = fetch_add(claim)
                if d >= params.shape[0]:
                    break
                one(params, d, step, phis, threshold, consts, out, counts, areas)
    return haptic_sweep
