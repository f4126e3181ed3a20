"""Reduced fronts: a Pareto set cut down to a few representatives (smart filter, ε-box,
farthest point), by name through :func:`reduce_front` (method, §2.5)."""

from __future__ import annotations

import numpy as np

from ._kernels import _smart_kernel
from ._methods import METHOD_OPTIONS, METHODS
from .pareto import _as_objectives_array, pareto_front

__all__ = ["METHODS", "epsilon_box", "farthest_point", "reduce_front", "smart_pareto"]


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


_REDUCERS = {name: (fn, *METHOD_OPTIONS[name]) for name, fn in (
    ("smart", smart_pareto), ("epsilon_box", epsilon_box), ("farthest_point", farthest_point))}
"""Each reduction method's function, required options and optional options
(:data:`~samm.selection._methods.METHOD_OPTIONS`)."""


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
