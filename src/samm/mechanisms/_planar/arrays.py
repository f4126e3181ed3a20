"""The array arguments of the planar mechanisms' batch functions, checked: a pair per row."""

from __future__ import annotations

import numpy as np

__all__ = ["pairs"]


def pairs(name: str, value, what: str = "(x, y)") -> np.ndarray:
    """``value`` as a float array of shape (..., 2), or ValueError naming ``name`` and the
    shape: a scalar, or a row of another length (the first two of three coordinates would be
    taken silently), is refused.

    Examples
    --------
    >>> pairs("point", [1, 2]).shape
    (2,)
    >>> pairs("point", (0.0, 0.1, 0.3))
    Traceback (most recent call last):
    ...
    ValueError: point must have shape (..., 2) as (x, y); got shape (3,)
    """
    a = np.asarray(value, dtype=np.float64)
    if a.ndim == 0 or a.shape[-1] != 2:
        raise ValueError(f"{name} must have shape (..., 2) as {what}; got shape {a.shape}")
    return a
