"""The Pareto front: the non-dominated rows of an objective matrix (method, §2.5)."""

from __future__ import annotations

import numpy as np

from ._kernels import _cull_by_pivots, _front_kernel, _pivot_scores

__all__ = ["pareto_front"]

_LEAF = 32
"""Block size below which the divide-and-conquer kernel compares pairs directly."""
_PREFILTER_MIN_ROWS = 4096
_PREFILTER_PIVOTS = 32
_PREFILTER_SAMPLE = 2048
_PREFILTER_MIN_RATE = 0.5
"""The pivot prefilter runs when at least this fraction of a sample of rows is dominated."""


def _as_objectives_array(F, what: str = "F") -> np.ndarray:
    arr = np.asarray(F)
    if arr.ndim != 2:
        raise ValueError(f"{what} must be a 2-D array (n, m), got shape {arr.shape}")
    if arr.shape[1] < 1:
        raise ValueError(f"{what} must have at least one objective (column), got shape"
                         f" {arr.shape}")
    if arr.dtype.kind not in "biuf":
        raise ValueError(f"{what} must hold real numbers, got dtype {arr.dtype}")
    return np.ascontiguousarray(arr, dtype=np.float64)


def pareto_front(F: np.ndarray) -> np.ndarray:
    """Indices of the non-dominated rows of an objective matrix (all objectives minimized).

    Row ``q`` dominates row ``p`` when ``F[q] <= F[p]`` in every objective and ``F[q] < F[p]``
    in at least one. Of a group of identical non-dominated rows only the one with the lowest
    index is kept. A row holding a NaN is never kept and dominates nothing; ±inf are ordinary
    values.

    Parameters
    ----------
    F : array_like of shape (n, m)
        Objective values, one row per candidate, every column to be minimized (see
        :func:`objective_matrix`).

    Returns
    -------
    ndarray of shape (k,), int64
        The indices of the Pareto-optimal rows, ascending.

    Notes
    -----
    The rows are sorted lexicographically, so that a row can be dominated only by rows before
    it, and duplicates are dropped. Each objective is replaced by its dense rank. The rows still
    to be decided are then handled by Kung, Luccio and Preparata's divide and conquer [1]_ in
    the offline form of Bentley [2]_ and Jensen [3]_: split the sorted rows in halves, solve each,
    then find the rows of the second half dominated by the first half with one objective fewer.
    Two objectives are left as a sort and a running minimum, three as a sweep with a Fenwick tree
    over the ranks of the second objective storing the minimum rank of the third. The cost is
    O(N log N) for m = 2 and 3 and O(N log^(m-2) N) for m >= 4, whatever the size of the front.
    Before all this, when a sample shows it pays, the rows dominated by a few pivot rows (those
    of smallest normalized objective sum) are dropped in one linear pass; this leaves the result
    unchanged.

    References
    ----------
    .. [1] H. T. Kung, F. Luccio and F. P. Preparata, "On finding the maxima of a set of
       vectors", Journal of the ACM 22(4), 469–476, 1975.
    .. [2] J. L. Bentley, "Multidimensional divide-and-conquer", Communications of the ACM
       23(4), 214–229, 1980.
    .. [3] M. T. Jensen, "Reducing the run-time complexity of multiobjective EAs: the NSGA-II
       and other algorithms", IEEE Transactions on Evolutionary Computation 7(5), 503–515,
       2003.

    Examples
    --------
    >>> import numpy as np
    >>> F = np.array([[1.0, 4.0], [2.0, 2.0], [3.0, 3.0], [2.0, 2.0], [4.0, 1.0], [np.nan, 0.0]])
    >>> pareto_front(F)
    array([0, 1, 4])
    """
    F = _as_objectives_array(F)
    return _front_indices(F)


def _front_indices(
    F: np.ndarray,
    *,
    leaf: int = _LEAF,
    prefilter_min_rows: int = _PREFILTER_MIN_ROWS,
) -> np.ndarray:
    """:func:`pareto_front` on a C-contiguous float64 (n, m) array; the knobs are for tests."""
    n, m = F.shape
    nan_rows = np.isnan(F).any(axis=1)
    idx = np.arange(n, dtype=np.int64)
    if nan_rows.any():
        idx = np.flatnonzero(~nan_rows)
        F = np.ascontiguousarray(F[idx])
    if idx.size == 0:
        return idx
    if m == 1:
        return idx[[int(np.argmin(F[:, 0]))]]

    if idx.size >= prefilter_min_rows:
        keep = _pivot_prefilter(F)
        if keep is not None:
            idx = idx[keep]
            F = np.ascontiguousarray(F[keep])

    # Dense ranks: dominance depends only on the order within each objective.
    rank_type = np.int32 if idx.size < np.iinfo(np.int32).max else np.int64
    R = np.empty(F.shape, dtype=rank_type)
    dense = np.empty(idx.size, dtype=rank_type)
    column = np.empty(idx.size, dtype=rank_type)
    for j in range(m):
        order = np.argsort(F[:, j])  # ties may come in any order: their ranks are equal
        values = F[order, j]
        dense[0] = 0
        np.cumsum(values[1:] != values[:-1], out=dense[1:])
        column[order] = dense
        R[:, j] = column
        if j == 0:
            first_ties = bool(np.any(values[1:] == values[:-1]))
            lex = order
    if first_ties:  # order ties in the first objective by the others, then by index
        lex = np.lexsort((np.arange(idx.size), *(R[:, j] for j in range(m - 1, -1, -1))))
    R = R[lex]
    first = np.ones(lex.size, dtype=bool)
    first[1:] = np.any(R[1:] != R[:-1], axis=1)  # identical rows: the lowest index comes first
    lex = lex[first]
    R = np.ascontiguousarray(R[first])

    nr = lex.size
    dominated = np.zeros(nr, dtype=np.uint8)
    # 1-based tree; nr exceeds every rank and is the "empty" sentinel, read from fenwick[0]
    fenwick = np.full(nr + 1, nr, dtype=rank_type)
    _front_kernel(np.arange(nr, dtype=np.int64), np.full(nr, 3, dtype=np.int8), 1, R,
                  dominated, fenwick, max(1, int(leaf)))
    return np.sort(idx[lex[dominated == 0]])


def _pivot_prefilter(F: np.ndarray) -> np.ndarray | None:
    """Mask of the rows not dominated by a few pivots, or None when a sample says it won't pay."""
    n = F.shape[0]
    scores = _pivot_scores(F)
    k = min(_PREFILTER_PIVOTS, n)
    pivots = np.ascontiguousarray(F[np.argpartition(scores, k - 1)[:k]])
    step = max(1, n // _PREFILTER_SAMPLE)
    sample = np.ascontiguousarray(F[::step])
    keep = np.ones(sample.shape[0], dtype=bool)
    _cull_by_pivots(sample, pivots, keep)
    if 1.0 - keep.mean() < _PREFILTER_MIN_RATE:
        return None
    keep = np.ones(n, dtype=bool)
    _cull_by_pivots(F, pivots, keep)
    return keep
