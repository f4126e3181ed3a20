"""The 3-RRR's constructor input: the symmetric call, points, per-leg lengths, the shortcut's
expansion (no kernels)."""

from __future__ import annotations

import numpy as np

from ..._checks import positive_number
from ...errors import ConfigError
from .._planar.shortcut import circle_points

__all__ = ["circle_points", "flat", "leg_lengths", "symmetric_call", "three_points"]


def _is_number(value) -> bool:
    return isinstance(value, int | float | np.floating | np.integer) and not isinstance(value,
                                                                                     bool)


def symmetric_call(kwargs) -> bool:
    """Whether constructor keywords use the symmetric keys only (module docstring)."""
    return (kwargs.get("base_radius") is not None and kwargs.get("plate_radius") is not None
            and kwargs.get("base_joints") is None and kwargs.get("plate_joints") is None
            and _is_number(kwargs.get("l1")) and _is_number(kwargs.get("l2")))


def three_points(key: str, value) -> tuple[tuple[float, float], ...]:
    """Three finite points [[x, y], [x, y], [x, y]] as a tuple of float pairs."""
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ConfigError(key, value, "must be three points [[x, y], [x, y], [x, y]]") from None
    if arr.shape != (3, 2):
        raise ConfigError(key, value, "must be three points [[x, y], [x, y], [x, y]]")
    if not np.all(np.isfinite(arr)):
        raise ConfigError(key, value, "must be finite")
    return tuple((float(x), float(y)) for x, y in arr)


def leg_lengths(key: str, value) -> float | tuple[float, float, float]:
    """One positive length, or three (one per leg)."""
    if value is None:
        raise ConfigError(key, None, "is required")
    if isinstance(value, list | tuple | np.ndarray):
        if len(value) != 3:
            raise ConfigError(key, value, "must be a positive number or three (one per leg)")
        return tuple(positive_number(key, v) for v in value)
    return positive_number(key, value)


def flat(c) -> bool:
    """Whether plate joints c (3, 2) are collinear (to rounding)."""
    c = np.asarray(c, dtype=np.float64)
    u, v = c[1] - c[0], c[2] - c[0]
    scale = max(float(np.max(np.abs(c))), 1e-300)
    return not abs(float(u[0] * v[1] - u[1] * v[0])) > 1e-12 * scale * scale
