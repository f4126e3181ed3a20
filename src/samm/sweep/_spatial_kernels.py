"""Numba kernel of the 3-D design sweep (issue 35): many spatial designs' maps, workspaces and
characteristics at once.

Generic over the spatial mechanism (its map is reached through
:mod:`samm.mechanisms._spatial_dispatch`); the threads claim one design at a time from a shared
counter (:mod:`samm._atomic`: designs' grids differ in size). Each thread maps a design into
its own buffers, sized for the largest design's grid, then labels and characterizes it with
the 3-D workspace stage's own kernels (:mod:`samm.workspaces.spatial._kernels`), so a design's
rows are those of its one-design evaluation (:func:`samm.analysis.spatial.evaluate_spatial`)
bit for bit. The entry point, ``sweep3d(kind, ...)``, is compiled once per kind
(:func:`samm._jit.per_kind`). ``sweep3d_cond(kind, ...)`` is the same with the
``conditioning`` layer (a second map, 1/kappa at the usable points) and its per-workspace
columns; it is a kernel of its own, compiled on first use, so the sweep without the layer
compiles and runs exactly as before.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from .._atomic import WORKERS, fetch_add, new_counter
from .._jit import jit, per_kind
from ..mechanisms import _spatial_dispatch as _kernels
from ..workspaces.spatial._columns import C3, N_COLUMNS3D
from ..workspaces.spatial._kernels import (
    _characterize3d_kernel,
    _label3d_kernel,
    _layer3d_kernel,
)

__all__ = ["sweep3d", "sweep3d_cond"]


@jit(inline="always")
def _largest_grid(shapes):
    """The most points and the most (x, y) columns of the designs' grids ``shapes`` (n, 3),
    each at least 1: the size of a thread's buffers."""
    max_points = 1
    max_columns = 1
    for d in range(shapes.shape[0]):
        max_points = max(max_points, shapes[d, 0] * shapes[d, 1] * shapes[d, 2])
        max_columns = max(max_columns, shapes[d, 0] * shapes[d, 1])
    return max_points, max_columns


@jit(inline="always")
def _sweep3d(kind, params, modes, origins, shapes, step, threshold, box, rows, counts):
    """Map, label and characterize every design (row of ``params``).

    Design ``d`` is mapped on the grid ``origins[d] + step (ix, iy, iz)`` of ``shapes[d] =
    (nx, ny, nz)`` points in working modes ``modes[d]``; its workspaces' rows (largest first,
    :data:`~samm.workspaces.spatial.COLUMNS3D` order) go to ``rows[d, :capacity]`` and their
    number, all of them, to ``counts[d]`` (those beyond ``rows.shape[1]`` are dropped).
    ``box``: the largest inscribed box too (else its columns are NaN).
    """
    n = params.shape[0]
    capacity = rows.shape[1]
    max_points, max_columns = _largest_grid(shapes)
    claim = new_counter()  # dynamic: see samm._atomic
    for _worker in prange(WORKERS):
        d = fetch_add(claim)
        if d < n:  # the buffers of this thread, for every design it claims
            buf = np.empty(max_points)
            tab = np.empty((_kernels.N_TABLE, max_columns))
            good = np.empty(max_columns, dtype=np.bool_)
            while d < n:
                nx, ny, nz = shapes[d, 0], shapes[d, 1], shapes[d, 2]
                x0, y0, z0 = origins[d, 0], origins[d, 1], origins[d, 2]
                values = buf[:nx * ny * nz].reshape((nz, ny, nx))
                _kernels.map_into(kind, params[d], modes[d], x0, y0, z0, step, nx, ny, nz,
                                  threshold, tab, good, values)
                labels, signs = _label3d_kernel(values)
                k = signs.shape[0]
                counts[d] = k
                if k > 0:
                    r = _characterize3d_kernel(values, labels, signs, step, x0, y0, z0, box)
                    for i in range(min(k, capacity)):
                        for c in range(N_COLUMNS3D):
                            rows[d, i, c] = r[i, c]
                d = fetch_add(claim)


@per_kind
def sweep3d(kind):
    """:func:`_sweep3d` of spatial mechanism ``kind``: ``sweep3d(kind, params, modes, origins,
    shapes, step, threshold, box, rows, counts)``."""
    @jit(parallel=True)
    def sweep3d(params, modes, origins, shapes, step, threshold, box, rows, counts):
        _sweep3d(kind, params, modes, origins, shapes, step, threshold, box, rows, counts)
    return sweep3d


@jit(inline="always")
def _sweep3d_cond(kind, params, modes, origins, shapes, step, threshold, box, rows, counts,
                  lrows):
    """:func:`_sweep3d` with the ``conditioning`` layer: after each design's map, 1/kappa at
    its usable points into a second buffer (:func:`samm.mechanisms._spatial_dispatch.cond_into`,
    from the map's own per-column table), and each kept workspace's layer columns (mean, min,
    integral: :func:`~samm.workspaces.spatial._kernels._layer3d_kernel`) into
    ``lrows[d, i, :3]``."""
    n = params.shape[0]
    capacity = rows.shape[1]
    max_points, max_columns = _largest_grid(shapes)
    claim = new_counter()  # dynamic: see samm._atomic
    for _worker in prange(WORKERS):
        d = fetch_add(claim)
        if d < n:  # the buffers of this thread, for every design it claims
            buf = np.empty(max_points)
            lbuf = np.empty(max_points)
            tab = np.empty((_kernels.N_TABLE, max_columns))
            good = np.empty(max_columns, dtype=np.bool_)
            while d < n:
                nx, ny, nz = shapes[d, 0], shapes[d, 1], shapes[d, 2]
                x0, y0, z0 = origins[d, 0], origins[d, 1], origins[d, 2]
                values = buf[:nx * ny * nz].reshape((nz, ny, nx))
                layer = lbuf[:nx * ny * nz].reshape((nz, ny, nx))
                _kernels.map_into(kind, params[d], modes[d], x0, y0, z0, step, nx, ny, nz,
                                  threshold, tab, good, values)
                _kernels.cond_into(kind, params[d], modes[d], z0, step, nx, ny, nz, values,
                                   tab, layer)
                labels, signs = _label3d_kernel(values)
                k = signs.shape[0]
                counts[d] = k
                if k > 0:
                    r = _characterize3d_kernel(values, labels, signs, step, x0, y0, z0, box)
                    order = np.empty(k, dtype=np.int64)
                    for i in range(k):
                        order[i] = int(r[i, C3.label])
                    lr = _layer3d_kernel(layer, labels, order, step)
                    for i in range(min(k, capacity)):
                        for c in range(N_COLUMNS3D):
                            rows[d, i, c] = r[i, c]
                        for c in range(3):
                            lrows[d, i, c] = lr[i, c]
                d = fetch_add(claim)


@per_kind
def sweep3d_cond(kind):
    """:func:`_sweep3d_cond` of spatial mechanism ``kind``: ``sweep3d_cond(kind, params, modes,
    origins, shapes, step, threshold, box, rows, counts, lrows)``."""
    @jit(parallel=True)
    def sweep3d_cond(params, modes, origins, shapes, step, threshold, box, rows, counts, lrows):
        _sweep3d_cond(kind, params, modes, origins, shapes, step, threshold, box, rows, counts,
                      lrows)
    return sweep3d_cond
