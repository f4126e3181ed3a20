"""The handle grid and the orientation samples of a map (method.md §2.2): plain Python."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["check_order", "check_step", "grid_axis", "handle_grid", "phi_samples"]


def grid_axis(center: float, half_width: float, step: float) -> np.ndarray:
    """Grid coordinates ``center - L + k step`` for k = 0, 1, ... while <= center + L.

    A tolerance of 1e-9 steps keeps the last point when rounding would drop it.
    """
    check_step("step", step)
    n = math.floor(2.0 * half_width / step + 1e-9) + 1
    return center - half_width + step * np.arange(n)


def phi_samples(phi_min: float, phi_max: float, phi_step: float) -> np.ndarray:
    """Orientations ``phi_min + k phi_step`` while <= phi_max (radians; 1e-9-step tolerance)."""
    check_step("phi_step", phi_step)
    if phi_max < phi_min:
        raise ValueError(f"phi_min ({phi_min}) must not exceed phi_max ({phi_max})")
    n = math.floor((phi_max - phi_min) / phi_step + 1e-9) + 1
    return phi_min + phi_step * np.arange(n)


def check_step(name: str, step: float) -> None:
    """ValueError unless ``step`` is a positive finite number."""
    if not (isinstance(step, int | float) and math.isfinite(step) and step > 0):
        raise ValueError(f"{name} must be a positive finite number, got {step!r}")


def check_order(n: int) -> np.ndarray:
    """The order in which the phi samples are checked: both ends, then ever finer midpoints.

    A location usually fails at the ends of the range first; every order gives the same map
    (all samples must pass), so this only makes the failures cheaper.
    """
    order = [0] if n == 1 else [0, n - 1]
    seen = set(order)
    level = [(0, n - 1)]
    while level:
        nxt = []
        for lo, hi in level:
            if hi - lo < 2:
                continue
            mid = (lo + hi) // 2
            if mid not in seen:
                seen.add(mid)
                order.append(mid)
            nxt += [(lo, mid), (mid, hi)]
        level = nxt
    return np.array(order, dtype=np.int64)


def handle_grid(mech, step: float) -> tuple[np.ndarray, np.ndarray]:
    """The x and y axes of a design's handle grid (its ``grid_center()`` and
    ``grid_half_width()``) at ``step``."""
    cx, cy = mech.grid_center()
    half = mech.grid_half_width()
    return grid_axis(cx, half, step), grid_axis(cy, half, step)
