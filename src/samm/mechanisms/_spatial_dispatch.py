"""One switch over the spatial mechanisms' map kernels, for the generic 3-D design sweep
(:mod:`samm.sweep._spatial_kernels`), the spatial counterpart of :mod:`._dispatch`.

The sweep's entry point is compiled per kind (:func:`samm._jit.per_kind`) with ``kind`` a
constant of its closure, so the switch below, inlined, keeps one mechanism's branch only. Each
spatial mechanism supplies, under its id in :data:`SPATIAL_KINDS`:

``map_into(kind, params, modes, x0, y0, z0, step, nx, ny, nz, threshold, tab, good, out)``
    Its map over the grid ``(x0 + ix step, y0 + iy step, z0 + iz step)`` into ``out``
    (nz, ny, nx): omega where usable, else 0, in one thread, with ``tab`` (:data:`N_TABLE`,
    >= nx ny) and ``good`` (>= nx ny) as its scratch; bit for bit its one-design map.

``cond_into(kind, params, modes, z0, step, nx, ny, nz, omega, tab, out)``
    Its ``conditioning`` layer, 1/kappa of its Jacobian, at the usable (nonzero) points of the
    map ``omega`` that ``map_into`` has just written with ``tab``, NaN elsewhere, into ``out``;
    bit for bit its one-design layer. Only the layered sweep's kernel reaches it.

and, in Python, :func:`sweep_inputs`: the kernels' parameter rows, working modes and reach
boxes of many packed designs (``Mechanism.pack``'s rows).
"""

from __future__ import annotations

import numpy as np

from .._jit import jit
from .delta import _conditioning as _delta_cond
from .delta import _kernels as _delta

__all__ = ["DELTA", "N_TABLE", "SPATIAL_KINDS", "cond_into", "map_into", "sweep_inputs"]

DELTA = 0
SPATIAL_KINDS = {"delta": DELTA}
"""Mechanism type -> its spatial kernel id (a branch in every switch below)."""
N_TABLE = 15
"""Rows of the per-column scratch table ``tab`` (the Delta's: five numbers a leg)."""


@jit(inline="always")
def map_into(kind, params, modes, x0, y0, z0, step, nx, ny, nz, threshold, tab, good, out):
    if kind == DELTA:
        _delta.omega_map_into(params, modes[0], modes[1], modes[2], x0, y0, z0, step, nx, ny,
                              nz, threshold, tab, good, out)
        return True
    return False


@jit(inline="always")
def cond_into(kind, params, modes, z0, step, nx, ny, nz, omega, tab, out):
    if kind == DELTA:
        _delta_cond.cond_map_into(params, modes[0], modes[1], modes[2], z0, step, nx, ny, nz,
                                  omega, tab, out)
        return True
    return False


def sweep_inputs(mech_type: str, rows: np.ndarray):
    """The spatial kernels' inputs of packed designs (rows of ``Mechanism.pack``, each a valid
    design).

    Returns
    -------
    kind : int
        The kernel id.
    params : ndarray of shape (n, p), float64
        Each design's kernel parameters (the Delta's :func:`.delta._params.pack`).
    modes : ndarray of shape (n, 3), int64
        Each design's working modes.
    lo, hi : ndarray of shape (n, 3)
        Each design's reach box (``spatial_box()``; ``lo > hi`` where empty).
    """
    if mech_type not in SPATIAL_KINDS:
        raise ValueError(f"mechanism {mech_type!r} has no spatial sweep kernels (known:"
                         f" {', '.join(SPATIAL_KINDS)})")
    from .delta._geometry import Delta
    from .delta._params import N_PARAMS, pack

    rows = np.asarray(rows, dtype=np.float64)
    n = rows.shape[0]
    params = np.empty((n, N_PARAMS))
    modes = np.empty((n, 3), dtype=np.int64)
    lo = np.empty((n, 3))
    hi = np.empty((n, 3))
    for i in range(n):
        # the very design evaluate_spatial would map, and so its very numbers
        r = rows[i]
        delta = Delta(a=r[0], b=r[1], c=r[2], d=r[3], e=r[4], f=r[5], r=r[6], s=r[7],
                      phi=(r[8], r[9], r[10]), working_mode=tuple(int(m) for m in r[11:14]))
        params[i] = pack(delta)
        modes[i] = delta.working_mode
        lo[i], hi[i] = delta.spatial_box()
    return SPATIAL_KINDS[mech_type], params, modes, lo, hi
