"""Thresholds: which candidates' characteristics lie within given bounds (method, §2.5)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from ._columns import _real_column, _table_length

__all__ = ["apply_thresholds"]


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

