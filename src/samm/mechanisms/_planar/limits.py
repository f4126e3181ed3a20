"""Angle limits of revolute joints, shared by the planar mechanisms (five-bar, 3-RRR).

Limits are ``(lo, hi)`` in radians, taken modulo a full turn; None means no limits.
"""

from __future__ import annotations

import math

import numpy as np

from ..._checks import finite_number
from ...errors import ConfigError

__all__ = ["angle_pair", "in_angle_range", "motor_limits"]

_TWO_PI = 2.0 * np.pi


def angle_pair(key: str, value) -> tuple[float, float]:
    """Two finite numbers ``[lo, hi]`` with ``lo < hi`` (ConfigError naming ``key`` otherwise)."""
    try:
        lo, hi = value
    except (TypeError, ValueError):
        raise ConfigError(key, value, "must be two angles [lo, hi]") from None
    lo, hi = finite_number(key, lo), finite_number(key, hi)
    if not lo < hi:
        raise ConfigError(key, list(value), "needs lo < hi")
    return lo, hi


def motor_limits(key: str, value) -> tuple[float, float] | None:
    """A revolute motor's limits ``[lo, hi]`` (radians) spanning at most a full turn, or None
    (no limits); ConfigError naming ``key`` otherwise."""
    if value is None:
        return None
    lo, hi = angle_pair(key, value)
    if hi - lo > _TWO_PI + 1e-12:
        raise ConfigError(key, [math.degrees(lo), math.degrees(hi)],
                          "spans more than a full turn (hi - lo must be <= 360 degrees)")
    return lo, hi


def in_angle_range(q, limits: tuple[float, float] | None) -> np.ndarray:
    """Whether angles ``q`` (radians) lie in ``limits = (lo, hi)`` taken modulo a full turn
    (``q`` in [lo, hi] up to a multiple of 2 pi); every finite angle when ``limits`` is None."""
    q = np.asarray(q, dtype=np.float64)
    if limits is None:
        return np.isfinite(q)
    lo, hi = limits
    with np.errstate(invalid="ignore"):
        return np.mod(q - lo, _TWO_PI) <= hi - lo
