"""Numba kernel of the design sweep: many designs' maps, workspaces and characteristics at once.

Generic over the mechanism (its kernels are reached through :mod:`samm.mechanisms._dispatch`); the
threads claim one design (or one group of designs sharing legs) at a time from a shared counter
(:mod:`samm._atomic`: designs differ widely in cost), each mapped only inside its ``box`` of usable
locations, then labelled and characterized without leaving compiled code; extra map layers, when
asked for, are evaluated at the usable locations and summarized per workspace in the same pass.

The loops are inlined functions that take the mechanism's ``kind`` (``_sweep_chunk``,
``_sweep_groups``, ...); the entry points at the end of the module (``sweep_chunk(kind, ...)``,
``sweep_groups(kind, ...)``, ...) are compiled once per kind, with that kind's dispatch
branches only (:func:`samm._jit.per_kind`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from .._atomic import WORKERS, fetch_add, new_counter
from .._jit import jit, per_kind
from ..maps import EARLY_CHECKS, location_value
from ..maps._kernels import check_layers, layer_constants, reduce_samples
from ..mechanisms import _clearance
from ..mechanisms import _dispatch as _kernels
from ..mechanisms._ids import RPR3
from ..mechanisms._layer_ids import CLEARANCE, N_LAYER_ARGS
from ..workspaces._kernels import _characterize_kernel, _label_kernel
from ..workspaces.characteristics import N_COLUMNS
from ..workspaces.layers import N_STATISTICS, _layer_summary_kernel
from ..workspaces.rectangle import _rect_scales_into

__all__ = ["count_chunk", "count_groups", "grid_half_widths", "sweep_chunk", "sweep_groups",
           "sweep_layer_chunk", "sweep_layer_groups"]


@jit(inline="always")
def _sweep_chunk(kind, layered, params, step, phis, threshold, layer_ids, reduces, layer_args,
                 rows, counts, flags=15, rect_w=0.0, rect_h=0.0):
    """Characterize the workspaces of every design (row of ``params``).

    Each design is mapped on its own handle grid (``grid`` of its mechanism, sampled as
    :func:`samm.maps.grid_axis` does); ``phis`` are the orientations in the order they are
    checked (:func:`samm.maps.check_order`).
    Writes up to ``rows.shape[1]`` workspaces per design into ``rows`` (n, capacity,
    N_COLUMNS + N_STATISTICS n_layers), sorted largest first, and their number into
    ``counts``; a design with more workspaces than that gets ``-count`` (the caller redoes it
    with room to spare).

    With ``layered`` (a compile-time constant: without it, the layers' code is not compiled),
    extra layers (``layer_ids``, ``reduces``, ``layer_args`` as
    :func:`samm.maps.layers.pack_layers` gives them) are evaluated at the usable locations and
    each workspace's summaries (:mod:`samm.workspaces.layers`) fill the columns after the
    N_COLUMNS characteristics.

    ``flags`` switches the pruning ideas off for benchmarks (the results do not change):
    bit 0 maps only the design's ``box`` (else the whole grid), bit 1 skips locations outside
    each row's ``span``, bit 2 tries the cheap ``reject`` bound before the orientations, bit 3
    computes the orientations after the first few in one vectorized loop (else one by one);
    bit 4 (off by default) measures the ``clearance`` layer's workspace minimum with no bound,
    every pair at every pose (the brute-force reference of the pruned minimum, the same bits).

    ``rect_w > 0``: each workspace's rectangle scale for a ``rect_w x rect_h`` rectangle
    (:mod:`samm.workspaces.rectangle`) fills the last column of ``rows``.
    """
    capacity = rows.shape[1]
    early = EARLY_CHECKS if flags & 8 else phis.shape[0]
    n_layers = layer_ids.shape[0]
    if layered and n_layers > 0 and params.shape[0] > 0:  # raise here, not in the parallel loop
        check_layers(kind, params[0], layer_ids, layer_args)
    claim = new_counter()  # dynamic: see samm._atomic
    for _worker in prange(WORKERS):
        while True:
            d = fetch_add(claim)
            if d >= params.shape[0]:
                break
            p = params[d]
            cx, cy, half = _kernels.grid(kind, p)
            x0 = cx - half
            y0 = cy - half
            n_grid = math.floor(2.0 * half / step + 1e-9) + 1
            table = _kernels.prepare(kind, p, phis)
            if flags & 1:
                bx0, bx1, by0, by1 = _kernels.box(kind, p)
            else:
                bx0, bx1, by0, by1 = x0, x0 + step * (n_grid - 1), y0, y0 + step * (n_grid - 1)
            ix0 = max(0, math.ceil((bx0 - x0) / step - 1e-9))
            ix1 = min(n_grid - 1, math.floor((bx1 - x0) / step + 1e-9))
            iy0 = max(0, math.ceil((by0 - y0) / step - 1e-9))
            iy1 = min(n_grid - 1, math.floor((by1 - y0) / step + 1e-9))
            if ix1 < ix0 or iy1 < iy0:
                counts[d] = 0
                continue
            nx = ix1 - ix0 + 1
            ny = iy1 - iy0 + 1
            values = np.zeros((ny, nx))
            scratch = np.empty(phis.shape[0])
            # Bounding box of the usable locations: labelling and characterization run on it only.
            ux0 = nx
            ux1 = -1
            uy0 = ny
            uy1 = -1
            for iy in range(ny):
                y = y0 + step * (iy0 + iy)
                if flags & 2:
                    lo, hi = _kernels.span(kind, p, table, y)
                else:
                    lo, hi = -math.inf, math.inf
                for ix in range(nx):
                    x = x0 + step * (ix0 + ix)
                    if lo <= x <= hi:
                        v = location_value(kind, p, table, x, y, phis, threshold, scratch,
                                           flags & 4 != 0, early)
                        if v != 0.0:
                            values[iy, ix] = v
                            ux0 = min(ux0, ix)
                            ux1 = max(ux1, ix)
                            uy0 = min(uy0, iy)
                            uy1 = max(uy1, iy)
            if ux1 < 0:
                counts[d] = 0
                continue
            used = np.ascontiguousarray(values[uy0 : uy1 + 1, ux0 : ux1 + 1])
            labels, signs = _label_kernel(used)
            k = signs.shape[0]
            if k > capacity:
                counts[d] = -k
                continue
            r = _characterize_kernel(used, labels, signs, step, x0 + step * (ix0 + ux0),
                                     y0 + step * (iy0 + uy0))
            for i in range(k):
                for c in range(N_COLUMNS):
                    rows[d, i, c] = r[i, c]
            if rect_w > 0.0:
                _rect_scales_into(rows, d, r, labels, k, step, rect_w, rect_h)
            if layered and n_layers > 0:
                consts, _ = layer_constants(kind, p, layer_ids, layer_args)
                lay = np.full((n_layers, uy1 - uy0 + 1, ux1 - ux0 + 1), np.nan)
                for iy in range(uy0, uy1 + 1):
                    y = y0 + step * (iy0 + iy)
                    for ix in range(ux0, ux1 + 1):
                        if values[iy, ix] != 0.0:  # as location_layers, but the clearance
                            xx = x0 + step * (ix0 + ix)
                            for i in range(n_layers):
                                if layer_ids[i] != CLEARANCE:
                                    _kernels.layer_all(kind, layer_ids[i], p, table, consts[i],
                                                       phis.shape[0], xx, y, phis, scratch)
                                    lay[i, iy - uy0, ix - ux0] = reduce_samples(
                                        scratch, phis.shape[0], reduces[i])
                summary = _layer_summary_kernel(lay, labels, k, step * step)
                _clearance_into(kind, p, layer_ids, summary, labels, k, x0, y0, ix0 + ux0,
                                iy0 + uy0, step, phis, flags & 16 == 0)
                for i in range(k):
                    j = int(r[i, 0]) - 1
                    for c in range(summary.shape[1]):
                        rows[d, i, N_COLUMNS + c] = summary[j, c]
            counts[d] = k


@jit(inline="always")
def _clearance_into(kind, params, layer_ids, summary, labels, k, x0, y0, ox, oy, step, phis,
                    prune=True):
    """The ``clearance`` layer's workspace minimum (issue 28), computed after the labelling
    (:func:`samm.mechanisms._clearance.workspace_min`: each workspace's least link distance,
    the minimum over its poses of the per-pose clearance, bit for bit), into its ``min``
    column of ``summary`` (its other statistics stay NaN: the table keeps only the minimum).
    The grid's location (iy, ix) of ``labels`` is at x0 + step (ox + ix), y0 + step (oy + iy),
    the eager loops' coordinates bit for bit. ``prune=False``: no bound (the reference)."""
    for i in range(layer_ids.shape[0]):
        if layer_ids[i] == CLEARANCE:
            if prune and kind == RPR3:  # a constant in each kind's kernel: one branch compiled
                mins = _clearance.rpr3_workspace_min(params, labels, k, x0, y0, ox, oy, step,
                                                     phis)
            else:
                mins = _clearance.workspace_min(kind, params, labels, k, x0, y0, ox, oy, step,
                                                phis, prune)
            for j in range(k):
                summary[j, N_STATISTICS * i] = mins[j]


@jit(inline="always")
def _grid_half_widths(kind, params, out):
    """The handle grid's half-width of each design (rows of ``params``) into ``out``: what
    :meth:`grid_half_width` of each design's mechanism gives (the work estimate's input)."""
    for d in range(params.shape[0]):
        out[d] = _kernels.grid(kind, params[d])[2]


# ----------------------------------------------------------------------------------------------
# Designs in groups that share legs (mechanisms with ``late_variables``; see the "shared legs"
# section of samm.mechanisms._dispatch)
# ----------------------------------------------------------------------------------------------
@jit(inline="always")
def late_location_value(kind, params, table, buf, x, y, phis, threshold, scratch, early):
    """:func:`samm.maps.location_value` at a location where the shared legs are within limits
    at every orientation (their quantities in ``buf``), and how many poses it evaluated.

    The first few orientations are tested one by one (``late_sign``: the same decisions, most
    without computing det J itself); a location that passes them has det J computed at every
    orientation in one vectorized loop, tested and summed in the order of ``phis`` as
    location_value sums it, so the value is the same, bit for bit. Returns (value,
    evaluations).
    """
    n = phis.shape[0]
    sign, evals = _late_first(kind, params, table, buf, x, y, n, threshold, early)
    if sign == 0:
        return 0.0, evals
    if not _kernels.late_omega_all(kind, params, table, buf, 0, n, x, y, scratch):
        return 0.0, evals + n
    return _late_rest(scratch, n, threshold, sign), evals + n


@jit(inline="always")
def _late_first(kind, params, table, buf, x, y, n, threshold, early):
    """The first ``early`` orientations of :func:`late_location_value`: (their common sign, or
    0 when the location fails there, and the poses evaluated)."""
    if _kernels.late_reject(kind, params, table, x, y):
        return 0, 0
    m = min(n, early)
    sign = 0
    for k in range(m):
        s = _kernels.late_sign(kind, params, table, buf, k, x, y, threshold)
        if s == 0:
            return 0, k + 1
        if k == 0:
            sign = s
        elif s != sign:
            return 0, k + 1
    return sign, m


@jit(inline="always")  # in the innermost loop: inlined for speed
def _late_rest(scratch, n, threshold, sign):
    """:func:`late_location_value`'s value from det J at every orientation (``scratch``)."""
    positive = sign > 0
    total = 0.0
    for k in range(n):
        w = scratch[k]
        if not (abs(w) >= threshold) or w == 0.0 or (w > 0.0) != positive:
            return 0.0
        total += w
    return total / n


@jit
def _grid_range(lo, hi, origin, step, n_grid):
    """Grid indices [i0, i1] of the grid points within [lo, hi] (as sweep_chunk's box)."""
    i0 = max(0, math.ceil((lo - origin) / step - 1e-9))
    i1 = min(n_grid - 1, math.floor((hi - origin) / step + 1e-9))
    return i0, i1


@jit(inline="always")
def _group_boxes(kind, params, s, e, x0, y0, step, n_grid):
    """Each design's box in grid indices (rows of (ix0, ix1, iy0, iy1)), and their union."""
    nd = e - s
    boxes = np.empty((nd, 4), dtype=np.int64)
    gx0 = n_grid
    gx1 = -1
    gy0 = n_grid
    gy1 = -1
    for dd in range(nd):
        bx0, bx1, by0, by1 = _kernels.box(kind, params[s + dd])
        ix0, ix1 = _grid_range(bx0, bx1, x0, step, n_grid)
        iy0, iy1 = _grid_range(by0, by1, y0, step, n_grid)
        boxes[dd, 0] = ix0
        boxes[dd, 1] = ix1
        boxes[dd, 2] = iy0
        boxes[dd, 3] = iy1
        if ix1 >= ix0 and iy1 >= iy0:
            gx0 = min(gx0, ix0)
            gx1 = max(gx1, ix1)
            gy0 = min(gy0, iy0)
            gy1 = max(gy1, iy1)
    return boxes, gx0, gx1, gy0, gy1


@jit(inline="always")
def _shared_locations(kind, p0, table, n, x0, y0, step, gx0, gx1, gy0, gy1, buf):
    """Grid indices (ix, iy) of the locations in [gx0, gx1] x [gy0, gy1] where the shared legs
    stay within their limits at every orientation."""
    nx = gx1 - gx0 + 1
    ny = gy1 - gy0 + 1
    lx = np.empty(nx * ny, dtype=np.int64)
    ly = np.empty(nx * ny, dtype=np.int64)
    m = 0
    for giy in range(gy0, gy1 + 1):
        y = y0 + step * giy
        for gix in range(gx0, gx1 + 1):
            x = x0 + step * gix
            if _kernels.shared_reject(kind, p0, table, x, y):
                continue
            if _kernels.shared_all(kind, p0, table, n, x, y, buf):
                lx[m] = gix
                ly[m] = giy
                m += 1
    return lx[:m], ly[:m]


@jit(inline="always")
def _group_grid(kind, params, starts, g, step, phis):
    """Group g's (designs ``starts[g]:starts[g + 1]``) grid: its first design ``s``, its end
    ``e``, the shared design ``p0``, grid origin and size, ``prepare`` table, the designs'
    boxes and their union (gx0, gx1, gy0, gy1; empty when gx1 < gx0)."""
    s = starts[g]
    e = starts[g + 1]
    p0 = params[s]
    cx, cy, half = _kernels.grid(kind, p0)
    x0 = cx - half
    y0 = cy - half
    n_grid = math.floor(2.0 * half / step + 1e-9) + 1
    table = _kernels.prepare(kind, p0, phis)
    boxes, gx0, gx1, gy0, gy1 = _group_boxes(kind, params, s, e, x0, y0, step, n_grid)
    return s, e, p0, x0, y0, n_grid, table, boxes, gx0, gx1, gy0, gy1


@jit(inline="always")
def _group_start(kind, params, starts, g, step, phis, ns, counts):
    """What both shared-legs kernels set up for group g (:func:`_group_grid`): its first
    design ``s``, its size ``nd``, the shared design ``p0``, grid origin and size, ``prepare``
    table, the designs' boxes, the shared locations (lx, ly) and buffers for the shared legs
    (``ns`` x n) and one location's samples (n). Where no design's box meets the grid, the
    group's counts are set to 0 and ``nd`` returned as 0 (nothing else to do)."""
    n = phis.shape[0]
    s, e, p0, x0, y0, n_grid, table, boxes, gx0, gx1, gy0, gy1 = _group_grid(
        kind, params, starts, g, step, phis)
    nd = e - s
    buf = np.empty((ns, n))
    scratch = np.empty(n)
    if gx1 < gx0:
        for dd in range(nd):
            counts[s + dd] = 0
        none = np.empty(0, dtype=np.int64)
        return s, 0, p0, x0, y0, n_grid, table, boxes, none, none, buf, scratch
    lx, ly = _shared_locations(kind, p0, table, n, x0, y0, step, gx0, gx1, gy0, gy1, buf)
    return s, nd, p0, x0, y0, n_grid, table, boxes, lx, ly, buf, scratch


@jit(inline="always")
def _sweep_groups(kind, params, starts, step, phis, threshold, budget, rows, counts, rect_w=0.0,
                 rect_h=0.0):
    """:func:`sweep_chunk`'s rows and counts (no extra layers), with work shared by designs.

    Designs ``starts[g]:starts[g + 1]`` form group g: they differ only in their mechanism's
    late variables, so they share the handle grid, the ``prepare`` table and the shared legs.
    The groups run in parallel, claimed one at a time by the threads. In each, the locations
    of the union of its designs' boxes where the shared legs stay within their limits at every
    orientation are found once; at each of them the shared legs' quantities are computed
    once (per batch of designs) and every design of the batch whose box holds the location
    evaluates only its late leg (:func:`late_location_value`). Then each design's map is
    rebuilt from those values, labelled and characterized as :func:`sweep_chunk` does. A batch
    holds at most ``budget`` values (designs x such locations). ``rect_w``, ``rect_h``: as
    :func:`sweep_chunk`'s.
    """
    capacity = rows.shape[1]
    n = phis.shape[0]
    ns = _kernels.shared_size(kind)
    claim = new_counter()  # dynamic: see samm._atomic
    for _worker in prange(WORKERS):
        while True:
            g = fetch_add(claim)
            if g >= starts.shape[0] - 1:
                break
            s, nd, p0, x0, y0, n_grid, table, boxes, lx, ly, buf, scratch = _group_start(
                kind, params, starts, g, step, phis, ns, counts)
            if nd == 0:  # no design of the group has a location on the grid: counts written
                continue
            m = lx.shape[0]
            batch = max(1, budget // max(1, m))
            for b0 in range(0, nd, batch):
                b1 = min(nd, b0 + batch)
                values = np.zeros((b1 - b0, m))
                for j in range(m):
                    gix = lx[j]
                    giy = ly[j]
                    x = x0 + step * gix
                    y = y0 + step * giy
                    _kernels.shared_all(kind, p0, table, n, x, y, buf)
                    for dd in range(b0, b1):
                        if (gix < boxes[dd, 0] or gix > boxes[dd, 1] or giy < boxes[dd, 2]
                                or giy > boxes[dd, 3]):
                            continue
                        v, _ = late_location_value(kind, params[s + dd], table, buf, x, y, phis,
                                                   threshold, scratch, EARLY_CHECKS)
                        values[dd - b0, j] = v
                for dd in range(b0, b1):
                    _characterize_design(values[dd - b0], lx, ly, n_grid, step, x0, y0, rows,
                                         counts, s + dd, capacity, rect_w, rect_h)


@jit(inline="always")
def _sweep_layer_groups(kind, params, starts, step, phis, threshold, budget, layer_ids,
                       reduces, layer_args, rows, counts, rect_w=0.0, rect_h=0.0):
    """:func:`sweep_groups` for a study with extra layers (``layer_ids``, ``reduces``,
    ``layer_args`` as for :func:`sweep_chunk`): its rows and counts, the layers' summaries
    included, with work shared by designs. (A kernel of its own, so that the plain sweep's
    compiled loop stays as it was, without the layers' branches.)

    The groups, batches (of at most ``budget`` values: designs x locations x (1 + layers))
    and shared legs are sweep_groups'. Each design's layers are evaluated, with its own
    constants, at each location as soon as it is found usable (as
    :func:`samm.maps.location_layers`, as sweep_chunk does; a layer the mechanism computes
    together with det J, :func:`samm.mechanisms._dispatch.fused_layer`, in det J's loop), and
    summarized per workspace as sweep_chunk does: the same columns, bit for bit. ``rect_w``,
    ``rect_h``: as :func:`sweep_chunk`'s.
    """
    capacity = rows.shape[1]
    n = phis.shape[0]
    ns = _kernels.shared_size(kind)
    n_layers = layer_ids.shape[0]
    if n_layers > 0 and params.shape[0] > 0:  # raise here, not in the parallel loop
        check_layers(kind, params[0], layer_ids, layer_args)
    fuse = _kernels.fused_layer(kind, layer_ids)
    claim = new_counter()  # dynamic: see samm._atomic
    for _worker in prange(WORKERS):
        while True:
            g = fetch_add(claim)
            if g >= starts.shape[0] - 1:
                break
            s, nd, p0, x0, y0, n_grid, table, boxes, lx, ly, buf, scratch = _group_start(
                kind, params, starts, g, step, phis, ns, counts)
            if nd == 0:  # no design of the group has a location on the grid: counts written
                continue
            fvalues = np.empty(n)
            m = lx.shape[0]
            batch = max(1, budget // max(1, m * (1 + n_layers)))
            for b0 in range(0, nd, batch):
                b1 = min(nd, b0 + batch)
                values = np.zeros((b1 - b0, m))
                consts = np.empty((b1 - b0, n_layers, N_LAYER_ARGS))
                lay = np.empty((b1 - b0, n_layers, m))
                for dd in range(b0, b1):
                    if n_layers > 0:
                        c, _ = layer_constants(kind, params[s + dd], layer_ids, layer_args)
                        consts[dd - b0] = c
                for j in range(m):
                    gix = lx[j]
                    giy = ly[j]
                    x = x0 + step * gix
                    y = y0 + step * giy
                    _kernels.shared_all(kind, p0, table, n, x, y, buf)
                    for dd in range(b0, b1):
                        if (gix < boxes[dd, 0] or gix > boxes[dd, 1] or giy < boxes[dd, 2]
                                or giy > boxes[dd, 3]):
                            continue
                        p = params[s + dd]
                        sign, _ = _late_first(kind, p, table, buf, x, y, n, threshold,
                                              EARLY_CHECKS)
                        if sign == 0:
                            continue
                        if fuse >= 0:  # det J and the fused layer's samples in one loop
                            ok = _kernels.late_omega_layer_all(kind, p, table, buf, n, x, y,
                                                               consts[dd - b0, fuse], scratch,
                                                               fvalues)
                        else:
                            ok = _kernels.late_omega_all(kind, p, table, buf, 0, n, x, y, scratch)
                        v = _late_rest(scratch, n, threshold, sign) if ok else 0.0
                        values[dd - b0, j] = v
                        if v == 0.0:
                            continue
                        for i in range(n_layers):  # as location_layers, the fused one ready
                            if layer_ids[i] == CLEARANCE:  # after the labelling: _clearance_into
                                lay[dd - b0, i, j] = math.nan
                            elif i == fuse:
                                lay[dd - b0, i, j] = reduce_samples(fvalues, n, reduces[i])
                            else:  # det J's samples in scratch are no longer needed
                                _kernels.layer_all(kind, layer_ids[i], p, table, consts[dd - b0, i],
                                                   n, x, y, phis, scratch)
                                lay[dd - b0, i, j] = reduce_samples(scratch, n, reduces[i])
                for dd in range(b0, b1):
                    _characterize_layer_design(values[dd - b0], lay[dd - b0], lx, ly, n_grid,
                                               step, x0, y0, rows, counts, s + dd, capacity,
                                               rect_w, rect_h, kind, params[s + dd], layer_ids,
                                               phis)


@jit
def _characterize_design(vals, lx, ly, n_grid, step, x0, y0, rows, counts, d, capacity,
                         rect_w=0.0, rect_h=0.0):
    """Design d's map from its values at locations (lx, ly), labelled and characterized as
    :func:`sweep_chunk` does (on the bounding box of its usable locations): ``rows[d, :k]``
    (with the rectangle scale where ``rect_w > 0``) and ``counts[d]`` written.

    Returns ``(k, labels, r, ux0, uy0)``: the workspace count (``k <= 0`` when no row was
    written), the labels on the bounding box, whose corner is grid index (ux0, uy0), and the
    characteristics rows.
    """
    m = lx.shape[0]
    ux0 = n_grid
    ux1 = -1
    uy0 = n_grid
    uy1 = -1
    for j in range(m):
        if vals[j] != 0.0:
            ux0 = min(ux0, lx[j])
            ux1 = max(ux1, lx[j])
            uy0 = min(uy0, ly[j])
            uy1 = max(uy1, ly[j])
    if ux1 < 0:
        counts[d] = 0
        return 0, np.zeros((0, 0), dtype=np.int32), np.zeros((0, N_COLUMNS)), 0, 0
    used = np.zeros((uy1 - uy0 + 1, ux1 - ux0 + 1))
    for j in range(m):
        if vals[j] != 0.0:
            used[ly[j] - uy0, lx[j] - ux0] = vals[j]
    labels, signs = _label_kernel(used)
    k = signs.shape[0]
    if k > capacity:
        counts[d] = -k
        return -k, labels, np.zeros((0, N_COLUMNS)), ux0, uy0
    r = _characterize_kernel(used, labels, signs, step, x0 + step * ux0, y0 + step * uy0)
    for i in range(k):
        for c in range(N_COLUMNS):
            rows[d, i, c] = r[i, c]
    if rect_w > 0.0:
        _rect_scales_into(rows, d, r, labels, k, step, rect_w, rect_h)
    counts[d] = k
    return k, labels, r, ux0, uy0


@jit(inline="always")
def _characterize_layer_design(vals, lay, lx, ly, n_grid, step, x0, y0, rows, counts, d,
                               capacity, rect_w, rect_h, kind, params, layer_ids, phis):
    """:func:`_characterize_design` for a design with extra layers: their values at the
    locations (``lay``, (n_layers, len(lx)), read where the value is not 0) summarized per
    workspace as sweep_chunk summarizes them, after the characteristics' columns (the
    clearance's minimum by :func:`_clearance_into`, design ``params`` of mechanism ``kind``)."""
    k, labels, r, ux0, uy0 = _characterize_design(vals, lx, ly, n_grid, step, x0, y0, rows,
                                                  counts, d, capacity, rect_w, rect_h)
    n_layers = lay.shape[0]
    if k <= 0 or n_layers == 0:
        return
    grid = np.full((n_layers, labels.shape[0], labels.shape[1]), np.nan)
    for j in range(lx.shape[0]):
        if vals[j] != 0.0:
            for i in range(n_layers):
                grid[i, ly[j] - uy0, lx[j] - ux0] = lay[i, j]
    summary = _layer_summary_kernel(grid, labels, k, step * step)
    _clearance_into(kind, params, layer_ids, summary, labels, k, x0, y0, ux0, uy0, step, phis)
    for i in range(k):
        jj = int(r[i, 0]) - 1
        for c in range(summary.shape[1]):
            rows[d, i, N_COLUMNS + c] = summary[jj, c]


# ----------------------------------------------------------------------------------------------
# Counting (benchmarks only: compiled on first use, never called by the sweep)
# ----------------------------------------------------------------------------------------------
@jit(inline="always")
def _location_value_counted(kind, params, table, x, y, phis, threshold, scratch, early):
    """:func:`samm.maps.location_value` (with the reach bound) and how many poses it evaluated:
    the same checks in the same order."""
    if _kernels.reject(kind, params, table, x, y):
        return 0.0, 0
    n = phis.shape[0]
    m = min(n, early)
    total = 0.0
    sign = 0.0
    for k in range(m):
        ok, w = _kernels.point(kind, params, table, k, x, y, phis[k])
        if not ok or not (abs(w) >= threshold) or w == 0.0:
            return 0.0, k + 1
        s = 1.0 if w > 0.0 else -1.0
        if k == 0:
            sign = s
        elif s != sign:
            return 0.0, k + 1
        total += w
    if n > m:
        if not _kernels.omega_all(kind, params, table, m, n, x, y, scratch):
            return 0.0, n
        for k in range(m, n):
            w = scratch[k]
            if not (abs(w) >= threshold) or w == 0.0 or (w > 0.0) != (sign > 0.0):
                return 0.0, n
            total += w
    return total / n, n


@jit(inline="always")
def _count_chunk(kind, params, step, phis, threshold, out):
    """What :func:`sweep_chunk` (all pruning ideas on) evaluates, design by design, into
    ``out`` (n, 3): locations visited (in the box and the row's span), poses evaluated
    (``point`` calls and ``omega_all`` samples) and usable locations."""
    n = phis.shape[0]
    scratch = np.empty(n)
    for d in range(params.shape[0]):
        p = params[d]
        cx, cy, half = _kernels.grid(kind, p)
        x0 = cx - half
        y0 = cy - half
        n_grid = math.floor(2.0 * half / step + 1e-9) + 1
        table = _kernels.prepare(kind, p, phis)
        bx0, bx1, by0, by1 = _kernels.box(kind, p)
        ix0, ix1 = _grid_range(bx0, bx1, x0, step, n_grid)
        iy0, iy1 = _grid_range(by0, by1, y0, step, n_grid)
        out[d, 0] = 0
        out[d, 1] = 0
        out[d, 2] = 0
        for giy in range(iy0, iy1 + 1):
            y = y0 + step * giy
            lo, hi = _kernels.span(kind, p, table, y)
            for gix in range(ix0, ix1 + 1):
                x = x0 + step * gix
                if lo <= x <= hi:
                    v, evals = _location_value_counted(kind, p, table, x, y, phis, threshold,
                                                       scratch, EARLY_CHECKS)
                    out[d, 0] += 1
                    out[d, 1] += evals
                    out[d, 2] += v != 0.0
    return out


@jit(inline="always")
def _count_groups(kind, params, starts, step, phis, threshold, budget, out, out_groups):
    """What :func:`sweep_groups` evaluates: per design into ``out`` (n, 3), the locations it
    visited (shared legs within limits and the location in its box), the poses evaluated for
    its late leg and its usable locations; per group into ``out_groups`` (n_groups, 2), the
    locations where the shared legs were evaluated and the poses they were evaluated at (in
    the search for those locations, then once per batch of designs)."""
    n = phis.shape[0]
    ns = _kernels.shared_size(kind)
    buf = np.empty((ns, n))
    scratch = np.empty(n)
    for g in range(starts.shape[0] - 1):
        s, e, p0, x0, y0, _, table, boxes, gx0, gx1, gy0, gy1 = _group_grid(
            kind, params, starts, g, step, phis)
        nd = e - s
        for dd in range(nd):
            out[s + dd, 0] = 0
            out[s + dd, 1] = 0
            out[s + dd, 2] = 0
        out_groups[g, 0] = 0
        out_groups[g, 1] = 0
        if gx1 < gx0:
            continue
        for giy in range(gy0, gy1 + 1):
            y = y0 + step * giy
            for gix in range(gx0, gx1 + 1):
                if not _kernels.shared_reject(kind, p0, table, x0 + step * gix, y):
                    out_groups[g, 0] += 1
                    out_groups[g, 1] += n
        lx, ly = _shared_locations(kind, p0, table, n, x0, y0, step, gx0, gx1, gy0, gy1, buf)
        m = lx.shape[0]
        batch = max(1, budget // max(1, m))
        for b0 in range(0, nd, batch):
            b1 = min(nd, b0 + batch)
            for j in range(m):
                gix = lx[j]
                giy = ly[j]
                x = x0 + step * gix
                y = y0 + step * giy
                _kernels.shared_all(kind, p0, table, n, x, y, buf)
                out_groups[g, 1] += n
                for dd in range(b0, b1):
                    if (gix < boxes[dd, 0] or gix > boxes[dd, 1] or giy < boxes[dd, 2]
                            or giy > boxes[dd, 3]):
                        continue
                    v, evals = late_location_value(kind, params[s + dd], table, buf, x, y,
                                                   phis, threshold, scratch, EARLY_CHECKS)
                    out[s + dd, 0] += 1
                    out[s + dd, 1] += evals
                    out[s + dd, 2] += v != 0.0
    return out


# ----------------------------------------------------------------------------------------------
# Entry points: one compiled kernel per mechanism kind (samm._jit.per_kind), each the function
# above with the kind fixed, so that it compiles only its own mechanism's dispatch branches
# ----------------------------------------------------------------------------------------------
@per_kind
def sweep_chunk(kind):
    """:func:`_sweep_chunk` of mechanism ``kind``, no extra layers:
    ``sweep_chunk(kind, params, step, phis, threshold, rows, counts, flags, rect_w, rect_h)``."""
    @jit(parallel=True)
    def sweep_chunk(params, step, phis, threshold, rows, counts, flags=15, rect_w=0.0,
                    rect_h=0.0):
        none = np.empty(0, dtype=np.int64)
        _sweep_chunk(kind, False, params, step, phis, threshold, none, none,
                     np.empty((0, N_LAYER_ARGS)), rows, counts, flags, rect_w, rect_h)
    return sweep_chunk


@per_kind
def sweep_layer_chunk(kind):
    """:func:`_sweep_chunk` of mechanism ``kind`` with extra layers:
    ``sweep_layer_chunk(kind, params, step, phis, threshold, layer_ids, reduces, layer_args,
    rows, counts, flags, rect_w, rect_h)``."""
    @jit(parallel=True)
    def sweep_layer_chunk(params, step, phis, threshold, layer_ids, reduces, layer_args, rows,
                          counts, flags=15, rect_w=0.0, rect_h=0.0):
        _sweep_chunk(kind, True, params, step, phis, threshold, layer_ids, reduces, layer_args,
                     rows, counts, flags, rect_w, rect_h)
    return sweep_layer_chunk


@per_kind
def sweep_groups(kind):
    """:func:`_sweep_groups` of mechanism ``kind``: ``sweep_groups(kind, params, ...)``."""
    @jit(parallel=True)
    def sweep_groups(params, starts, step, phis, threshold, budget, rows, counts, rect_w=0.0,
                     rect_h=0.0):
        _sweep_groups(kind, params, starts, step, phis, threshold, budget, rows, counts, rect_w,
                      rect_h)
    return sweep_groups


@per_kind
def sweep_layer_groups(kind):
    """:func:`_sweep_layer_groups` of mechanism ``kind``: ``sweep_layer_groups(kind, ...)``."""
    @jit(parallel=True)
    def sweep_layer_groups(params, starts, step, phis, threshold, budget, layer_ids, reduces,
                           layer_args, rows, counts, rect_w=0.0, rect_h=0.0):
        _sweep_layer_groups(kind, params, starts, step, phis, threshold, budget, layer_ids,
                            reduces, layer_args, rows, counts, rect_w, rect_h)
    return sweep_layer_groups


@per_kind
def grid_half_widths(kind):
    """:func:`_grid_half_widths` of mechanism ``kind``: ``grid_half_widths(kind, params, out)``."""
    @jit
    def grid_half_widths(params, out):
        _grid_half_widths(kind, params, out)
    return grid_half_widths


@per_kind
def count_chunk(kind):
    """:func:`_count_chunk` of mechanism ``kind``: ``count_chunk(kind, params, ...)``."""
    @jit
    def count_chunk(params, step, phis, threshold, out):
        return _count_chunk(kind, params, step, phis, threshold, out)
    return count_chunk


@per_kind
def count_groups(kind):
    """:func:`_count_groups` of mechanism ``kind``: ``count_groups(kind, params, ...)``."""
    @jit
    def count_groups(params, starts, step, phis, threshold, budget, out, out_groups):
        return _count_groups(kind, params, starts, step, phis, threshold, budget, out,
                             out_groups)
    return count_groups
