"""Plain NumPy references of the selection's kernels, for tests and benchmarks: an O(N²)
Pareto front and a vectorized smart filter."""

from __future__ import annotations

import numpy as np

from .pareto import _as_objectives_array
from .reduce import _front_values, _per_objective, _walk_order


def _pareto_brute(F, chunk_elements: int = 1 << 21) -> np.ndarray:
    """Plain NumPy O(N²) reference of :func:`pareto_front`, chunked to bound memory."""
    F = _as_objectives_array(F)
    n, m = F.shape
    rows = max(1, chunk_elements // max(1, n))
    index = np.arange(n)
    keep = np.zeros(n, dtype=bool)
    for start in range(0, n, rows):
        P = F[start:start + rows]
        weak = np.ones((P.shape[0], n), dtype=bool)  # weak[a, q]: F[q] <= P[a] everywhere
        strict = np.zeros((P.shape[0], n), dtype=bool)  # F[q] < P[a] somewhere
        for j in range(m):
            weak &= F[None, :, j] <= P[:, j, None]
            strict |= F[None, :, j] < P[:, j, None]
        dominated = (weak & strict).any(axis=1)
        # weak and not strict: identical rows (a NaN compares False, so NaN rows never match)
        earlier_twin = (weak & ~strict & (index[None, :] < index[start:start + rows, None]))
        keep[start:start + rows] = ~(dominated | earlier_twin.any(axis=1))
    keep &= ~np.isnan(F).any(axis=1)
    return np.flatnonzero(keep).astype(np.int64)


def _smart_reference(F_front, *, delta_t, delta_r, normalize=True) -> np.ndarray:
    """Plain NumPy reference of :func:`smart_pareto` (one vectorized pass per kept point)."""
    Z = _front_values(F_front, normalize)
    n, m = Z.shape
    dt = _per_objective(delta_t, m, "delta_t")
    dr = _per_objective(delta_r, m, "delta_r")
    order = _walk_order(Z)
    X = Z[order]
    removed = np.zeros(n, dtype=bool)
    kept = []
    for a in range(n):
        if removed[a]:
            continue
        kept.append(a)
        rest = a + 1 + np.flatnonzero(~removed[a + 1:])
        d = np.abs(X[rest] - X[a])
        in_t = d <= dt
        in_r = d <= dr
        others_in_r = in_r.sum(axis=1)[:, None] - in_r == m - 1
        removed[rest[(in_t & others_in_r).any(axis=1)]] = True
    return order[np.array(kept, dtype=np.int64)].astype(np.int64)
