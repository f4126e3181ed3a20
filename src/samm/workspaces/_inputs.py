"""Validation of the workspace stage's inputs (a map, its grid, given labels)."""

from __future__ import annotations

import math

import numpy as np

# --------------------------------------------------------------------------------------------------
# Validation
# --------------------------------------------------------------------------------------------------


def _check_values(values) -> np.ndarray:
    arr = np.asarray(values)
    if arr.ndim != 2:
        raise ValueError(f"values: must be a 2-D array of shape (ny, nx), got shape {arr.shape}")
    if not (
        np.issubdtype(arr.dtype, np.floating)
        or np.issubdtype(arr.dtype, np.integer)
        or arr.dtype == np.bool_
    ):
        raise ValueError(f"values: must be a real float array, got dtype {arr.dtype}")
    arr = np.ascontiguousarray(arr, dtype=np.float64)
    if np.isinf(arr).any():
        raise ValueError("values: must be finite or NaN (NaN means unusable), got ±inf")
    return arr


def _check_grid(step, origin) -> tuple[float, float, float]:
    try:
        s = float(step)
    except (TypeError, ValueError):
        raise ValueError(f"step = {step!r}: must be a positive finite number") from None
    if not (math.isfinite(s) and s > 0.0):
        raise ValueError(f"step = {step!r}: must be a positive finite number")
    try:
        x0, y0 = (float(c) for c in origin)
    except (TypeError, ValueError):
        raise ValueError(
            f"origin = {origin!r}: must be a pair of finite numbers (x0, y0)"
        ) from None
    if not (math.isfinite(x0) and math.isfinite(y0)):
        raise ValueError(f"origin = {origin!r}: must be a pair of finite numbers (x0, y0)")
    return s, x0, y0


def _check_labels(values: np.ndarray, labels, signs) -> tuple[np.ndarray, np.ndarray]:
    if (labels is None) != (signs is None):
        raise ValueError("labels and signs: pass both (as returned by label(values)) or neither")
    lab = np.asarray(labels)
    sgn = np.asarray(signs)
    if lab.shape != values.shape:
        raise ValueError(f"labels: shape {lab.shape} differs from values' shape {values.shape}")
    if not np.issubdtype(lab.dtype, np.integer):
        raise ValueError(f"labels: must be an integer array, got dtype {lab.dtype}")
    if sgn.ndim != 1 or not (np.issubdtype(sgn.dtype, np.integer) or sgn.size == 0):
        raise ValueError(
            f"signs: must be a 1-D integer array, got {sgn.dtype} of shape {sgn.shape}"
        )
    if not np.isin(sgn, (-1, 1)).all():
        raise ValueError("signs: every element must be +1 or -1")
    k = sgn.shape[0]
    if lab.size and (lab.min() < 0 or lab.max() > k):
        raise ValueError(f"labels: must lie in 0..{k} (len(signs)), got {lab.min()}..{lab.max()}")
    lab = np.ascontiguousarray(lab, dtype=np.int32)
    sgn = np.ascontiguousarray(sgn, dtype=np.int8)
    point_sign = np.sign(np.nan_to_num(values, nan=0.0)).astype(np.int8)
    expected = np.where(lab > 0, sgn[np.maximum(lab, 1) - 1] if k else 0, 0)
    if not np.array_equal(point_sign, expected):
        raise ValueError(
            "labels, signs: inconsistent with values (labels must be > 0 exactly on the usable "
            "points, with signs[label - 1] the sign of their values); use label(values)"
        )
    return lab, sgn
