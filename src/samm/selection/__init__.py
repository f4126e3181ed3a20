"""Selection of candidate workspaces: thresholds, Pareto front, reduced fronts, trade-off scores.

The selection stage of a study (method, §2.5) is a chain of pure functions on ndarrays:

1. :func:`apply_thresholds` screens candidates on their characteristics;
2. :func:`objective_matrix` turns characteristics into objectives, all to be minimized
   (the thesis's (−λ, ζ, −ω̄, σ) is :data:`DEFAULT_OBJECTIVES`);
3. :func:`pareto_front` keeps the non-dominated candidates;
4. :func:`smart_pareto` (the thesis's choice), :func:`epsilon_box` or :func:`farthest_point`,
   all reachable through :func:`reduce_front`, reduce the front to a few representatives;
5. :func:`tradeoff_scores` ranks the final designs for the designer.

A *characteristic table* (``columns``) is a mapping from a characteristic's name to a 1-D array,
one element per candidate, such as the columns of :data:`samm.workspaces.COLUMNS`.

References
----------
.. [1] W. K. Harris, "Optimal Design of a Planar 3-RPR Haptic Interface Based on
   Manipulability", MSc thesis, Brigham Young University, 2010.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from .._jit import jit

__all__ = [
    "DEFAULT_OBJECTIVES",
    "Objective",
    "apply_thresholds",
    "epsilon_box",
    "farthest_point",
    "objective_matrix",
    "pareto_front",
    "reduce_front",
    "smart_pareto",
    "tradeoff_scores",
]

_LEAF = 32
"""Block size below which the divide-and-conquer kernel compares pairs directly."""
_PREFILTER_MIN_ROWS = 4096
_PREFILTER_PIVOTS = 32
_PREFILTER_SAMPLE = 2048
_PREFILTER_MIN_RATE = 0.5
"""The pivot prefilter runs when at least this fraction of a sample of rows is dominated."""


# --------------------------------------------------------------------------------------------------
# Thresholds and objectives
# --------------------------------------------------------------------------------------------------


def _table_length(columns: Mapping[str, object]) -> int:
    """The common length of the 1-D columns of a characteristic table."""
    if len(columns) == 0:
        raise ValueError("columns is empty: the number of candidates is unknown")
    lengths = {}
    for name in columns:
        arr = np.asarray(columns[name])
        if arr.ndim != 1:
            raise ValueError(f"column {name!r} must be 1-D, got shape {arr.shape}")
        lengths[name] = arr.shape[0]
    if len(set(lengths.values())) > 1:
        raise ValueError(f"columns have different lengths: {lengths}")
    return next(iter(lengths.values()))


def _real_column(columns: Mapping[str, object], name: str) -> np.ndarray:
    if name not in columns:
        raise ValueError(f"unknown column {name!r}; columns are {sorted(columns)}")
    arr = np.asarray(columns[name])
    if arr.dtype.kind not in "biuf":
        raise ValueError(f"column {name!r} must be real numbers, got dtype {arr.dtype}")
    return arr.astype(np.float64, copy=False)


def _bound(value, what: str) -> float | None:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise ValueError(f"{what} must be a real number or None, got {value!r}")
    if math.isnan(value):
        raise ValueError(f"{what} is NaN")
    return float(value)


def apply_thresholds(
    columns: Mapping[str, np.ndarray],
    thresholds: Mapping[str, tuple[float | None, float | None]],
) -> np.ndarray:
    """Mask of the candidates whose characteristics lie within the given bounds.

    Parameters
    ----------
    columns : mapping of str to ndarray of shape (n,)
        The characteristic table, all columns of the same length.
    thresholds : mapping of str to (float or None, float or None)
        ``name -> (lo, hi)``: keep the rows with ``lo <= columns[name] <= hi``; ``None`` leaves
        that side unbounded. Bounds are inclusive.

    Returns
    -------
    ndarray of shape (n,), bool
        True for the rows that pass every threshold. A NaN value fails any bound on its column
        (and passes ``(None, None)``).

    Raises
    ------
    ValueError
        If a threshold names an unknown column, a bound is NaN or not a number, ``lo > hi``, or
        the columns are not 1-D arrays of one length.

    Examples
    --------
    >>> import numpy as np
    >>> cols = {"area_points": np.array([100, 192, 300]), "mean": np.array([0.2, 0.1, 0.3])}
    >>> apply_thresholds(cols, {"area_points": (192, None)})
    array([False,  True,  True])
    >>> apply_thresholds(cols, {"area_points": (192, None), "mean": (None, 0.25)})
    array([False,  True, False])
    """
    n = _table_length(columns)
    keep = np.ones(n, dtype=bool)
    for name, bounds in thresholds.items():
        values = _real_column(columns, name)
        if not isinstance(bounds, Sequence) or isinstance(bounds, str) or len(bounds) != 2:
            raise ValueError(f"threshold for {name!r} must be a pair (lo, hi), got {bounds!r}")
        lo = _bound(bounds[0], f"lower bound for {name!r}")
        hi = _bound(bounds[1], f"upper bound for {name!r}")
        if lo is not None and hi is not None and lo > hi:
            raise ValueError(f"threshold for {name!r} is empty: lower bound {lo} > upper {hi}")
        if lo is not None:
            keep &= values >= lo
        if hi is not None:
            keep &= values <= hi
    return keep


@dataclass(frozen=True)
class Objective:
    """One objective of the selection: a characteristic to maximize or minimize.

    Attributes
    ----------
    name : str
        The characteristic's column name (e.g. ``"area"``).
    direction : {"max", "min"}
        Whether larger or smaller values are better.

    Examples
    --------
    >>> Objective("area", "max")
    Objective(name='area', direction='max')
    """

    name: str
    direction: Literal["max", "min"]

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"objective name must be a non-empty string, got {self.name!r}")
        if self.direction not in ("max", "min"):
            raise ValueError(f"objective {self.name!r}: direction must be 'max' or 'min',"
                             f" got {self.direction!r}")


DEFAULT_OBJECTIVES: tuple[Objective, ...] = (
    Objective("area", "max"),
    Objective("compactness", "min"),
    Objective("mean", "max"),
    Objective("std", "min"),
)
"""The thesis's objectives: area λ and mean manipulability ω̄ maximized, compactness ζ and the
standard deviation σ minimized, i.e. (−λ, ζ, −ω̄, σ) minimized."""


def _objectives(objectives: Sequence[Objective] | None) -> tuple[Objective, ...]:
    if objectives is None:
        return DEFAULT_OBJECTIVES
    objectives = tuple(objectives)
    if not objectives:
        raise ValueError("objectives is empty")
    for obj in objectives:
        if not isinstance(obj, Objective):
            raise ValueError(f"objectives must be Objective instances, got {obj!r}")
    names = [obj.name for obj in objectives]
    if len(set(names)) != len(names):
        raise ValueError(f"objectives name a characteristic twice: {names}")
    return objectives


def objective_matrix(
    columns: Mapping[str, np.ndarray], objectives: Sequence[Objective] | None = None
) -> np.ndarray:
    """The objective values of every candidate, in "minimize" form.

    Parameters
    ----------
    columns : mapping of str to ndarray of shape (n,)
        The characteristic table.
    objectives : sequence of Objective, optional
        The objectives, in column order; default :data:`DEFAULT_OBJECTIVES`.

    Returns
    -------
    ndarray of shape (n, m), float64
        ``F[:, j]`` is the characteristic of objective ``j``, negated when it is maximized, so that
        every column is to be minimized (the input of :func:`pareto_front`). NaN stays NaN.

    Examples
    --------
    >>> import numpy as np
    >>> cols = {"area": np.array([3.0, 5.0]), "compactness": np.array([12.0, 10.5]),
    ...         "mean": np.array([0.4, 0.2]), "std": np.array([0.05, 0.1])}
    >>> objective_matrix(cols)
    array([[-3.  , 12.  , -0.4 ,  0.05],
           [-5.  , 10.5 , -0.2 ,  0.1 ]])
    """
    objectives = _objectives(objectives)
    n = _table_length(columns)
    F = np.empty((n, len(objectives)), dtype=np.float64)
    for j, obj in enumerate(objectives):
        values = _real_column(columns, obj.name)
        F[:, j] = -values if obj.direction == "max" else values
    return F


# --------------------------------------------------------------------------------------------------
# Pareto front
# --------------------------------------------------------------------------------------------------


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


@jit
def _pivot_scores(F):
    """Sum over objectives of the value normalized to [0, 1] by the finite values' range; rows
    with a non-finite score get +inf (the score only guides the choice of pivots)."""
    n, m = F.shape
    lo = np.full(m, np.inf)
    hi = np.full(m, -np.inf)
    for t in range(n):
        for j in range(m):
            v = F[t, j]
            if np.isfinite(v):
                lo[j] = min(lo[j], v)
                hi[j] = max(hi[j], v)
    scale = np.ones(m)
    for j in range(m):
        if hi[j] > lo[j]:
            scale[j] = 1.0 / (hi[j] - lo[j])
        elif not np.isfinite(lo[j]):
            lo[j] = 0.0
    out = np.empty(n)
    for t in range(n):
        s = 0.0
        for j in range(m):
            s += (F[t, j] - lo[j]) * scale[j]
        out[t] = s if np.isfinite(s) else np.inf
    return out


@jit
def _cull_by_pivots(F, P, keep):
    """Clear ``keep[t]`` for every row of ``F`` that some row of ``P`` dominates."""
    n, m = F.shape
    k = P.shape[0]
    last = 0  # the last pivot that dominated is tried first
    for t in range(n):
        for s0 in range(k):
            if s0 == 0:
                s = last
            elif s0 == last:
                s = 0
            else:
                s = s0
            weak = True
            strict = False
            for j in range(m):
                a = P[s, j]
                b = F[t, j]
                if a > b:
                    weak = False
                    break
                if a < b:
                    strict = True
            if weak and strict:
                keep[t] = False
                last = s
                break


@jit
def _front_kernel(seq, role, k, R, dominated, fenwick, leaf):
    """Mark the rows dominated in objectives ``k..m-1`` by an earlier row of ``seq``.

    ``seq`` lists row numbers of the rank matrix ``R`` (distinct rows); ``role[t]`` says whether
    ``seq[t]`` may dominate (bit 0, an "inserter") and may be dominated (bit 1, a "query"). The
    order of ``seq`` stands for objectives ``0..k-1``: an inserter before a query is <= it there.
    Sets ``dominated[q] = 1`` for each query ``q`` with an inserter ``p`` before it and
    ``R[p, j] <= R[q, j]`` for every ``j >= k``. Rows already marked are skipped both ways (their
    dominator does their work). ``fenwick`` (size >= max rank + 2, 1-based) holds a value above
    every rank everywhere on entry and on return; ``fenwick[0]`` is that sentinel.
    """
    n = seq.size
    m = R.shape[1]
    big = fenwick[0]
    if m - k == 1:  # one objective left: a running minimum
        best = big
        for t in range(n):
            p = seq[t]
            if dominated[p]:
                continue
            if role[t] & 2 and best <= R[p, k]:
                dominated[p] = 1
                continue
            if role[t] & 1 and R[p, k] < best:
                best = R[p, k]
        return
    if m - k == 2:  # two left: Fenwick tree over the ranks of objective k, min rank of k + 1
        size = fenwick.size - 1
        for t in range(n):
            p = seq[t]
            if dominated[p]:
                continue
            a = R[p, k]
            b = R[p, k + 1]
            if role[t] & 2:
                i = a + 1
                best = big
                while i > 0:
                    if fenwick[i] < best:
                        best = fenwick[i]
                    i -= i & -i
                if best <= b:
                    dominated[p] = 1
                    continue
            if role[t] & 1:
                i = a + 1
                while i <= size:
                    if b < fenwick[i]:
                        fenwick[i] = b
                    i += i & -i
        for t in range(n):  # undo the insertions (paths merge: stop at a cleared entry)
            p = seq[t]
            if role[t] & 1 and not dominated[p]:
                i = R[p, k] + 1
                while i <= size and fenwick[i] != big:
                    fenwick[i] = big
                    i += i & -i
        return

    # Three or more left: bottom-up divide and conquer over the order of seq. Blocks of `leaf`
    # are compared pairwise; then each pair of neighbouring blocks (A before B) is merged by the
    # ranks of objective k, and A's inserters against B's queries is the same problem with
    # objective k settled by the merged order.
    order = seq.copy()
    orole = role.copy()
    for lo in range(0, n, leaf):
        hi = min(lo + leaf, n)
        for t in range(lo + 1, hi):
            q = seq[t]
            if not role[t] & 2 or dominated[q]:
                continue
            for s in range(lo, t):
                p = seq[s]
                if not role[s] & 1 or dominated[p]:
                    continue
                j = k
                while j < m and R[p, j] <= R[q, j]:
                    j += 1
                if j == m:
                    dominated[q] = 1
                    break
        for t in range(lo + 1, hi):  # stable insertion sort of the block by objective k
            x = order[t]
            xr = orole[t]
            key = R[x, k]
            s = t - 1
            while s >= lo and R[order[s], k] > key:
                order[s + 1] = order[s]
                orole[s + 1] = orole[s]
                s -= 1
            order[s + 1] = x
            orole[s + 1] = xr
    buf = np.empty_like(order)
    brole = np.empty_like(orole)
    cross = np.empty(n, dtype=np.int64)
    crole = np.empty(n, dtype=np.int8)
    width = leaf
    while width < n:
        for lo in range(0, n, 2 * width):
            mid = min(lo + width, n)
            hi = min(lo + 2 * width, n)
            i = lo
            j = mid
            o = lo
            c = 0
            n_ins = 0
            n_query = 0
            while i < mid or j < hi:
                # ties: A first, so that an inserter precedes the query it may dominate
                if j >= hi or (i < mid and R[order[i], k] <= R[order[j], k]):
                    x = order[i]
                    xr = orole[i]
                    i += 1
                    if xr & 1 and not dominated[x]:
                        cross[c] = x
                        crole[c] = 1
                        c += 1
                        n_ins += 1
                else:
                    x = order[j]
                    xr = orole[j]
                    j += 1
                    if xr & 2 and not dominated[x]:
                        cross[c] = x
                        crole[c] = 2
                        c += 1
                        n_query += 1
                buf[o] = x
                brole[o] = xr
                o += 1
            if n_ins > 0 and n_query > 0:
                _front_kernel(cross[:c].copy(), crole[:c].copy(), k + 1, R, dominated, fenwick,
                              leaf)
        order, buf = buf, order
        orole, brole = brole, orole
        width *= 2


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


# --------------------------------------------------------------------------------------------------
# Reduced fronts
# --------------------------------------------------------------------------------------------------


def _front_values(F_front, normalize: bool) -> np.ndarray:
    """Validated finite (n, m) float64 values, normalized to [0, 1] per objective if asked."""
    F = _as_objectives_array(F_front, "F_front")
    if not np.all(np.isfinite(F)):
        raise ValueError("F_front must be finite (no NaN or inf); screen it with pareto_front")
    if not normalize or F.shape[0] == 0:
        return F
    lo = F.min(axis=0)
    span = F.max(axis=0) - lo
    Z = np.zeros_like(F)  # a constant objective normalizes to 0
    varying = span > 0
    Z[:, varying] = (F[:, varying] - lo[varying]) / span[varying]
    return Z


def _per_objective(value, m: int, what: str, *, positive: bool = False) -> np.ndarray:
    """A scalar or a length-m sequence of non-negative (or positive) numbers, as (m,) float64."""
    arr = np.asarray(value)
    if arr.dtype.kind not in "biuf":
        raise ValueError(f"{what} must be a number or a sequence of {m} numbers, got {value!r}")
    arr = arr.astype(np.float64)
    if arr.ndim == 0:
        arr = np.full(m, float(arr))
    elif arr.shape != (m,):
        raise ValueError(f"{what} must be a number or a sequence of {m} numbers (one per"
                         f" objective), got shape {arr.shape}")
    if np.isnan(arr).any():
        raise ValueError(f"{what} must not be NaN, got {value!r}")
    if positive and np.any(arr <= 0):
        raise ValueError(f"{what} must be > 0, got {value!r}")
    if np.any(arr < 0):
        raise ValueError(f"{what} must be >= 0, got {value!r}")
    return arr


def _walk_order(Z: np.ndarray) -> np.ndarray:
    """Ascending first objective, ties by the next objectives, then by index."""
    n, m = Z.shape
    keys = (np.arange(n), *(Z[:, j] for j in range(m - 1, -1, -1)))
    return np.lexsort(keys)


def smart_pareto(
    F_front: np.ndarray,
    *,
    delta_t,
    delta_r,
    normalize: bool = True,
) -> np.ndarray:
    """Reduce a Pareto set to the points that show its significant trade-offs (smart filter).

    This is OUR READING of the smart Pareto filter of Mattson, Mullur and Messac [1]_, written
    without the paper's text at hand (method, §2.5):

    1. normalize each objective to [0, 1] over the given set (``normalize=False`` keeps the raw
       values; a constant objective normalizes to 0);
    2. walk the points in ascending order of the first objective (ties by the next objectives,
       then by index);
    3. keep the next point ``p`` not yet removed, and remove every remaining point ``q`` in its
       region of practically insignificant trade-off: there is an objective ``i`` with
       ``|q_i - p_i| <= delta_t[i]`` while every other objective ``j != i`` has
       ``|q_j - p_j| <= delta_r[j]``.

    Parameters
    ----------
    F_front : array_like of shape (n, m)
        The objective values of a Pareto set, all minimized (e.g. ``F[pareto_front(F)]``). Any
        finite set is accepted; dominance is not checked.
    delta_t : float or sequence of m floats
        Δt, per objective or one for all, >= 0 (in normalized units when ``normalize``).
    delta_r : float or sequence of m floats
        Δr, per objective or one for all, >= 0 (may be inf).
    normalize : bool, default True
        Normalize each objective to [0, 1] before the filter.

    Returns
    -------
    ndarray of shape (k,), int64
        Indices into ``F_front`` of the kept points, in the order they were kept.

    Raises
    ------
    ValueError
        If ``F_front`` is not a finite 2-D array, or a delta is negative, NaN or of the wrong
        length.

    Notes
    -----
    The thesis [2]_ uses Δt = 0.0245 and Δr = 10: with normalized objectives that Δr bounds
    nothing, so a point goes as soon as one of its objectives is within Δt of a kept point's.
    With one objective, a point goes when it is within Δt of a kept one. A constant objective
    (normalized to 0) is within any Δt of every point, so with the other objectives within Δr
    every later point goes (even with Δt = 0 there): drop constant objectives before the filter.

    References
    ----------
    .. [1] C. A. Mattson, A. A. Mullur and A. Messac, "Smart Pareto filter: obtaining a minimal
       representation of multiobjective design space", Engineering Optimization 36(6), 721–740,
       2004.
    .. [2] W. K. Harris, "Optimal Design of a Planar 3-RPR Haptic Interface Based on
       Manipulability", MSc thesis, Brigham Young University, 2010.

    Examples
    --------
    Eleven points on the line f1 = 1 - f0: each kept point removes its neighbour within 0.15.

    >>> import numpy as np
    >>> x = np.linspace(0.0, 1.0, 11)
    >>> smart_pareto(np.column_stack([x, 1 - x]), delta_t=0.15, delta_r=1.0)
    array([ 0,  2,  4,  6,  8, 10])

    A Δr too small for the other objective's change removes nothing:

    >>> smart_pareto(np.column_stack([x, 1 - x]), delta_t=0.15, delta_r=0.05).size
    11
    """
    Z = _front_values(F_front, normalize)
    n, m = Z.shape
    dt = _per_objective(delta_t, m, "delta_t")
    dr = _per_objective(delta_r, m, "delta_r")
    if n == 0:
        return np.empty(0, dtype=np.int64)
    order = _walk_order(Z)
    kept = _smart_kernel(np.ascontiguousarray(Z[order]), dt, dr)
    return order[kept].astype(np.int64)


@jit
def _smart_kernel(X, dt, dr):
    """Positions (rows of X, already in walk order) kept by the smart filter."""
    n, m = X.shape
    removed = np.zeros(n, dtype=np.bool_)
    kept = np.empty(n, dtype=np.int64)
    nk = 0
    for a in range(n):
        if removed[a]:
            continue
        kept[nk] = a
        nk += 1
        for b in range(a + 1, n):
            if removed[b]:
                continue
            n_r = 0  # objectives within delta_r
            for j in range(m):
                if abs(X[b, j] - X[a, j]) <= dr[j]:
                    n_r += 1
            for i in range(m):
                d = abs(X[b, i] - X[a, i])
                in_r = 1 if d <= dr[i] else 0
                if d <= dt[i] and n_r - in_r == m - 1:
                    removed[b] = True
                    break
    return kept[:nk].copy()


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


def epsilon_box(F_front: np.ndarray, eps, *, normalize: bool = True) -> np.ndarray:
    """One representative per non-dominated ε-box (the ε-dominance archive of Laumanns et al.).

    Objective space is cut into boxes ``b = floor(f / eps)`` (additive ε, per objective); the
    boxes occupied by the set are compared by Pareto dominance of their box vectors, and each
    non-dominated box is represented by its point closest (Euclidean) to the box's lower corner
    ``b * eps``, the lowest index on ties. For a Pareto set this is the archive that Laumanns,
    Thiele, Deb and Zitzler's update rule [1]_ converges to.

    Parameters
    ----------
    F_front : array_like of shape (n, m)
        Objective values, all minimized, finite.
    eps : float or sequence of m floats
        Box sides, > 0 (in normalized units when ``normalize``).
    normalize : bool, default True
        Normalize each objective to [0, 1] over the set first (a constant one to 0).

    Returns
    -------
    ndarray of shape (k,), int64
        Indices into ``F_front`` of the representatives, in ascending order of the first
        objective (ties by the next ones, then by index), like :func:`smart_pareto`.

    References
    ----------
    .. [1] M. Laumanns, L. Thiele, K. Deb and E. Zitzler, "Combining convergence and diversity
       in evolutionary multiobjective optimization", Evolutionary Computation 10(3), 263–282,
       2002.

    Examples
    --------
    >>> import numpy as np
    >>> F = np.array([[0.1, 0.9], [0.2, 0.8], [0.6, 0.3], [0.9, 0.1], [1.0, 0.0]])
    >>> epsilon_box(F, 0.5, normalize=False)
    array([1, 2])
    """
    Z = _front_values(F_front, normalize)
    n, m = Z.shape
    e = _per_objective(eps, m, "eps", positive=True)
    if n == 0:
        return np.empty(0, dtype=np.int64)
    boxes = np.floor(Z / e)
    if not np.all(np.isfinite(boxes)):
        raise ValueError("eps is too small for the range of F_front (box numbers overflow)")
    unique_boxes, group = np.unique(boxes, axis=0, return_inverse=True)
    group = group.reshape(-1)
    dist2 = np.sum((Z - boxes * e) ** 2, axis=1)
    by_group = np.lexsort((np.arange(n), dist2, group))
    first = np.ones(n, dtype=bool)
    first[1:] = group[by_group][1:] != group[by_group][:-1]
    representative = np.empty(unique_boxes.shape[0], dtype=np.int64)
    representative[group[by_group][first]] = by_group[first]
    chosen = representative[pareto_front(unique_boxes)]
    return chosen[_walk_order(Z[chosen])].astype(np.int64)


def farthest_point(F_front: np.ndarray, k: int, *, normalize: bool = True) -> np.ndarray:
    """A k-point subset spread over the set by greedy max-min distance (farthest-point sampling).

    Starts from the point best in the first objective (ties by the next objectives, then by
    index), then repeatedly adds the point farthest (Euclidean) from those chosen, the lowest
    index on ties: Gonzalez's 2-approximation of the k-center problem [1]_.

    Parameters
    ----------
    F_front : array_like of shape (n, m)
        Objective values, all minimized, finite.
    k : int
        How many points to choose, >= 1; all ``n`` when ``k >= n``.
    normalize : bool, default True
        Normalize each objective to [0, 1] over the set first (a constant one to 0).

    Returns
    -------
    ndarray of shape (min(k, n),), int64
        Indices into ``F_front`` in the order chosen (any prefix is itself a greedy choice).

    References
    ----------
    .. [1] T. F. Gonzalez, "Clustering to minimize the maximum intercluster distance",
       Theoretical Computer Science 38, 293–306, 1985.

    Examples
    --------
    >>> import numpy as np
    >>> x = np.array([0.0, 0.1, 0.2, 0.5, 1.0])
    >>> farthest_point(np.column_stack([x, 1 - x]), 3)
    array([0, 4, 3])
    """
    if isinstance(k, bool) or not isinstance(k, int | np.integer):
        raise ValueError(f"k must be an integer, got {k!r}")
    if k < 1:
        raise ValueError(f"k must be >= 1, got {k}")
    Z = _front_values(F_front, normalize)
    n = Z.shape[0]
    if n == 0:
        return np.empty(0, dtype=np.int64)
    chosen = [int(_walk_order(Z)[0])]
    nearest = np.sum((Z - Z[chosen[0]]) ** 2, axis=1)
    for _ in range(min(int(k), n) - 1):
        nearest[chosen[-1]] = -1.0  # never pick a chosen point again
        nxt = int(np.argmax(nearest))
        chosen.append(nxt)
        np.minimum(nearest, np.sum((Z - Z[nxt]) ** 2, axis=1), out=nearest)
        nearest[chosen] = -1.0
    return np.array(chosen, dtype=np.int64)


_REDUCERS = {
    "smart": (smart_pareto, ("delta_r", "delta_t"), ("normalize",)),
    "epsilon_box": (epsilon_box, ("eps",), ("normalize",)),
    "farthest_point": (farthest_point, ("k",), ("normalize",)),
}


def reduce_front(F_front: np.ndarray, method: str, **options) -> np.ndarray:
    """Reduce a Pareto set to a small representative set by a method chosen by name.

    Parameters
    ----------
    F_front : array_like of shape (n, m)
        Objective values of the Pareto set, all minimized, finite.
    method : {"smart", "epsilon_box", "farthest_point"}
        :func:`smart_pareto` (options ``delta_t``, ``delta_r``, ``normalize``),
        :func:`epsilon_box` (``eps``, ``normalize``) or :func:`farthest_point`
        (``k``, ``normalize``).
    **options
        The method's options.

    Returns
    -------
    ndarray of shape (k,), int64
        Indices into ``F_front``, in the method's order.

    Raises
    ------
    ValueError
        For an unknown method, an option the method does not take, or a missing option.

    Examples
    --------
    >>> import numpy as np
    >>> x = np.linspace(0.0, 1.0, 11)
    >>> F = np.column_stack([x, 1 - x])
    >>> reduce_front(F, "smart", delta_t=0.15, delta_r=1.0)
    array([ 0,  2,  4,  6,  8, 10])
    >>> reduce_front(F, "farthest_point", k=2)
    array([ 0, 10])
    """
    if method not in _REDUCERS:
        raise ValueError(f"unknown reduction method {method!r}; expected one of"
                         f" {', '.join(map(repr, sorted(_REDUCERS)))}")
    fn, required, optional = _REDUCERS[method]
    unknown = sorted(set(options) - set(required) - set(optional))
    if unknown:
        raise ValueError(f"unknown option(s) {', '.join(unknown)} for method {method!r};"
                         f" it accepts {', '.join(sorted(required + optional))}")
    missing = [name for name in required if name not in options]
    if missing:
        raise ValueError(f"method {method!r} requires option(s) {', '.join(missing)}")
    if method == "smart":
        return fn(F_front, **options)
    positional = options.pop(required[0])
    return fn(F_front, positional, **options)


# --------------------------------------------------------------------------------------------------
# Trade-off scores
# --------------------------------------------------------------------------------------------------


def tradeoff_scores(
    columns: Mapping[str, np.ndarray],
    objectives: Sequence[Objective] | None = None,
    weights: Mapping[str, float] | None = None,
) -> tuple[dict[str, np.ndarray], np.ndarray, np.ndarray]:
    """Trade-off ratios, scores and ranks of a final set of designs (the thesis's guide).

    For each objective's characteristic, a design's ratio to the best value in the set is
    ``value / best`` for a maximized one and ``best / value`` for a minimized one, so the best
    design has ratio 1 and the others less. A design's score is the weighted sum of its ratios
    divided by the largest such sum in the set (the best design scores 1).

    Parameters
    ----------
    columns : mapping of str to ndarray of shape (n,)
        The characteristic table of the final set; the objectives' characteristics must be
        finite and >= 0.
    objectives : sequence of Objective, optional
        Default :data:`DEFAULT_OBJECTIVES` (area, compactness, mean, std).
    weights : mapping of str to float, optional
        ``objective name -> weight >= 0``; objectives not named weigh 1. At least one weight
        must be positive.

    Returns
    -------
    ratios : dict of str to ndarray of shape (n,)
        Each objective's ratios, in ``[0, 1]``.
    score : ndarray of shape (n,)
        The normalized weighted sums.
    rank : ndarray of shape (n,), int64
        1 for the highest score, up to n; equal scores are ranked by index.

    Raises
    ------
    ValueError
        For a weight naming no objective, a negative or NaN weight, all weights zero, or a
        negative or non-finite characteristic.

    Notes
    -----
    A value equal to the best has ratio 1, which defines the ratio when both are 0; otherwise
    the division is safe: for a maximized objective ``best > value >= 0``, for a minimized one
    ``value > best >= 0``. A minimized characteristic whose best is 0 gives every other design
    the ratio 0.

    Examples
    --------
    >>> import numpy as np
    >>> cols = {"area": np.array([10.0, 8.0, 5.0]), "compactness": np.array([12.0, 10.0, 20.0]),
    ...         "mean": np.array([0.5, 0.4, 0.5]), "std": np.array([0.1, 0.2, 0.05])}
    >>> ratios, score, rank = tradeoff_scores(cols)
    >>> ratios["compactness"]
    array([0.83333333, 1.        , 0.5       ])
    >>> score
    array([1.   , 0.855, 0.9  ])
    >>> rank
    array([1, 3, 2])
    >>> tradeoff_scores(cols, weights={"std": 3.0})[2]
    array([2, 3, 1])
    """
    objectives = _objectives(objectives)
    names = [obj.name for obj in objectives]
    weights = {} if weights is None else dict(weights)
    unknown = sorted(set(weights) - set(names))
    if unknown:
        raise ValueError(f"weights name no objective: {', '.join(map(repr, unknown))};"
                         f" objectives are {', '.join(map(repr, names))}")
    w = np.ones(len(names))
    for j, name in enumerate(names):
        if name in weights:
            value = weights[name]
            if isinstance(value, bool) or not isinstance(value, int | float | np.integer
                                                          | np.floating):
                raise ValueError(f"weight of {name!r} must be a number, got {value!r}")
            if not value >= 0 or math.isinf(value):
                raise ValueError(f"weight of {name!r} must be finite and >= 0, got {value!r}")
            w[j] = float(value)
    if not np.any(w > 0):
        raise ValueError("at least one weight must be positive")

    n = _table_length(columns)
    ratios: dict[str, np.ndarray] = {}
    total = np.zeros(n)
    for obj, wj in zip(objectives, w, strict=True):
        values = _real_column(columns, obj.name)
        if not np.all(np.isfinite(values)) or np.any(values < 0):
            raise ValueError(f"column {obj.name!r} must be finite and >= 0 for trade-off"
                             " ratios")
        ratio = np.ones(n)
        if n:
            best = values.max() if obj.direction == "max" else values.min()
            other = values != best
            if obj.direction == "max":
                ratio[other] = values[other] / best
            else:
                ratio[other] = best / values[other]
        ratios[obj.name] = ratio
        total += wj * ratio
    if n == 0:
        return ratios, total, np.empty(0, dtype=np.int64)
    score = total / total.max()
    rank = np.empty(n, dtype=np.int64)
    rank[np.argsort(-score, kind="stable")] = np.arange(1, n + 1)
    return ratios, score, rank
