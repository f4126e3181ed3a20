"""Trade-off scores: ratios to the best, weighted scores and ranks of the final designs."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from ._columns import _real_column, _table_length
from .objectives import Objective, _objectives

__all__ = ["tradeoff_scores"]

# The range of the largest weight within which the weighted sums are exact enough as given.
_SAFE_WEIGHTS = (1e-150, 1e150)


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
        For a weight naming no objective, a negative, NaN or infinite weight, all weights
        zero, or a negative or non-finite characteristic. Huge or tiny finite weights are
        scaled by the largest when their sums would overflow or vanish, so scores and ranks
        are always finite.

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
    for obj in objectives:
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
    if n == 0:
        return ratios, np.zeros(0), np.empty(0, dtype=np.int64)
    if not _SAFE_WEIGHTS[0] <= w.max() <= _SAFE_WEIGHTS[1]:
        # Weights so large that the sums would overflow, or so small that they would lose
        # their precision or vanish: the scores do not change when every weight is divided by
        # the largest, so sum those instead (ordinary weights are summed as given).
        w = w / w.max()
    score = _scores(ratios, names, w)
    if not np.all(np.isfinite(score)):  # cannot happen for finite weights; never rank NaN
        raise ValueError(f"trade-off scores are not finite for the weights {weights!r}")
    rank = np.empty(n, dtype=np.int64)
    rank[np.argsort(-score, kind="stable")] = np.arange(1, n + 1)
    return ratios, score, rank


def _scores(ratios: Mapping[str, np.ndarray], names: Sequence[str],
            w: np.ndarray) -> np.ndarray:
    """The weighted sums of the ratios, divided by the largest (NaN where that is 0 or inf)."""
    total = np.zeros(len(ratios[names[0]]))
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        for name, wj in zip(names, w, strict=True):
            total += wj * ratios[name]
        return total / total.max()
