"""The handle grid and the orientation samples of a map (method.md §2.2): plain Python."""

from __future__ import annotations

import math

import numpy as np

from .._checks import check_memory, format_bytes

__all__ = ["LAYER_BYTES_PER_POINT", "MAP_BYTES_PER_POINT", "PHI_BYTES", "axis_length",
           "check_map_size", "check_order", "check_step", "grid_axis", "handle_grid",
           "map_bytes", "phi_count", "phi_samples"]

MAP_BYTES_PER_POINT = 20
"""Bytes one handle-grid location of a map costs: its float64 value, its int32 workspace label
and a float64 copy (the sweep's box of usable locations, the labelling's scratch)."""
LAYER_BYTES_PER_POINT = 8
"""Bytes each extra map layer adds per location (float64)."""
PHI_BYTES = 128
"""Bytes one orientation sample costs (the samples, their checking order, the kernels'
per-orientation table of a design)."""


def axis_length(half_width: float, step: float) -> int:
    """The number of points of :func:`grid_axis` (computed, nothing allocated)."""
    check_step("step", step)
    return _count(2.0 * half_width, step)


def _count(span: float, step: float) -> int:
    """``floor(span / step + 1e-9) + 1``, exact where the ratio passes a float (a step of
    1e-308: a count the memory check then refuses, not an OverflowError)."""
    ratio = span / step
    if math.isfinite(ratio):
        return math.floor(ratio + 1e-9) + 1
    from fractions import Fraction

    return math.floor(Fraction(span) / Fraction(step)) + 1


def phi_count(phi_min: float, phi_max: float, phi_step: float) -> int:
    """The number of :func:`phi_samples` (computed, nothing allocated)."""
    check_step("phi_step", phi_step)
    if phi_max < phi_min:
        raise ValueError(f"phi_min ({phi_min}) must not exceed phi_max ({phi_max})")
    return _count(phi_max - phi_min, phi_step)


def map_bytes(n_axis: int, n_phi: int, n_layers: int = 0) -> int:
    """Bytes a map of ``n_axis`` x ``n_axis`` locations at ``n_phi`` orientations with
    ``n_layers`` extra layers needs (an estimate from :data:`MAP_BYTES_PER_POINT`,
    :data:`LAYER_BYTES_PER_POINT` and :data:`PHI_BYTES`)."""
    per_point = MAP_BYTES_PER_POINT + LAYER_BYTES_PER_POINT * n_layers
    return n_axis * n_axis * per_point + n_phi * PHI_BYTES


def check_map_size(half_width: float, step: float, n_phi: int, n_layers: int = 0, *,
                   key: str = "step", value: object = None, copies: int = 1,
                   phi_key: str = "phi_step", phi_value: object = None) -> int:
    """Refuse (ConfigError naming ``key``) a map that would need more memory than
    :func:`samm._checks.memory_limit`, before anything is allocated; return its bytes.

    ``copies`` maps are held at once (the sweep's threads); ``value`` is shown as the key's
    value (``step`` by default).
    """
    n = axis_length(half_width, step)
    per_point = MAP_BYTES_PER_POINT + LAYER_BYTES_PER_POINT * n_layers
    check_memory(phi_key, phi_value, n_phi * PHI_BYTES * copies,
                 (f"{n_phi:,}" if n_phi < 10**15 else f"about 10^{len(str(n_phi)) - 1}")
                 + " orientation samples" + (f" in each of {copies} threads"
                                                      if copies > 1 else "") + " need")
    need = map_bytes(n, n_phi, n_layers)
    shown = f"{n:,}" if n < 10**15 else f"about 10^{len(str(n)) - 1}"
    what = f"one design's map is {shown} x {shown} grid points x {per_point} bytes"
    if copies > 1:
        what += f" = {format_bytes(need)}, and {copies} threads map at once: they need"
    else:
        what += ": it needs"
    check_memory(key, step if value is None else value, need * copies, what)
    return need


def grid_axis(center: float, half_width: float, step: float) -> np.ndarray:
    """Grid coordinates ``center - L + k step`` for k = 0, 1, ... while <= center + L.

    A tolerance of 1e-9 steps keeps the last point when rounding would drop it.
    """
    n = axis_length(half_width, step)
    return center - half_width + step * np.arange(n)


def phi_samples(phi_min: float, phi_max: float, phi_step: float) -> np.ndarray:
    """Orientations ``phi_min + k phi_step`` while <= phi_max (radians; 1e-9-step tolerance)."""
    n = phi_count(phi_min, phi_max, phi_step)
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
