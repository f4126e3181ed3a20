"""Validation of the 3-D workspace stage's inputs (a map, its grid)."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["_check_grid3d", "_check_values3d"]


def _check_values3d(values) -> np.ndarray:
    arr = np.asarray(values)
    if arr.ndim != 3:
        raise ValueError(
            f"values: must be a 3-D array of shape (nz, ny, nx), got shape {arr.shape}")
    if not (np.issubdtype(arr.dtype, np.floating) or np.issubdtype(arr.dtype, np.integer)
            or arr.dtype == np.bool_):
        raise ValueError(f"values: must be a real float array, got dtype {arr.dtype}")
    arr = np.ascontiguousarray(arr, dtype=np.float64)
    if np.isinf(arr).any():
        raise ValueError("values: must be finite or NaN (NaN means unusable), got ±inf")
    return arr


def _check_grid3d(step, origin) -> tuple[float, float, float, float]:
    try:
        s = float(step)
    except (TypeError, ValueError):
        raise ValueError(f"step = {step!r}: must be a positive finite number") from None
    if not (math.isfinite(s) and s > 0.0):
        raise ValueError(f"step = {step!r}: must be a positive finite number")
    bad = f"origin = {origin!r}: must be three finite numbers (x0, y0, z0)"
    try:
        x0, y0, z0 = (float(c) for c in origin)
    except (TypeError, ValueError):
        raise ValueError(bad) from None
    if not (math.isfinite(x0) and math.isfinite(y0) and math.isfinite(z0)):
        raise ValueError(bad)
    return s, x0, y0, z0
