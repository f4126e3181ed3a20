"""Compiled kernels of the ``clearance`` map layer: the smallest distance between a design's
checked links at one usable pose (:mod:`samm.designs.buildability` states the pairs and is the
NumPy reference).

Each link is the segment of its centre line between its joints, at the pose's inverse
kinematics in the design's modes (the pose is usable, so every leg reaches). A pair is measured
exactly (:func:`segment_distance`) only when its bounding boxes are closer than the smallest
distance found so far at the pose (the cheap bound: the gap between the boxes is a lower bound
of the segments' distance).

The entry points (:func:`clearance`, :func:`clearance_point`, :func:`clearance_all`) are
compiled functions of their own, not inlined into the map and sweep kernels that dispatch to
them: inlined, their every-mechanism body tripled the first run's compile (rrr3-demo: 97 s
against 31 s, measured cold on a 2-core machine); called, it costs what it did before.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import jit
from ._ids import FIVEBAR, PRR3, RPR3, RRR3
from ._planar._kernels import CA, SNA
from .fivebar import _kernels as _fb
from .prr3 import _kernels as _prr3
from .rpr3 import _kernels as _rpr3
from .rrr3 import _kernels as _rrr3

__all__ = ["clearance", "clearance_all", "clearance_point", "segment_distance"]

COINCIDENT = 1e-9
"""Base pivots within this fraction of the design's scale are one (a shared axis)."""


@jit(inline="always")
def _point_segment(px, py, ax, ay, bx, by):
    ux = bx - ax
    uy = by - ay
    den = ux * ux + uy * uy
    t = 0.0
    if den > 0.0:
        t = min(1.0, max(0.0, ((px - ax) * ux + (py - ay) * uy) / den))
    return math.hypot(px - ax - t * ux, py - ay - t * uy)


@jit
def segment_distance(ax, ay, bx, by, cx, cy, dx, dy):
    """The smallest distance between segments a-b and c-d: 0 where they cross, else the least
    endpoint-to-segment distance."""
    d1 = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    d2 = (bx - ax) * (dy - ay) - (by - ay) * (dx - ax)
    d3 = (dx - cx) * (ay - cy) - (dy - cy) * (ax - cx)
    d4 = (dx - cx) * (by - cy) - (dy - cy) * (bx - cx)
    if d1 * d2 < 0.0 and d3 * d4 < 0.0:
        return 0.0
    return min(min(_point_segment(ax, ay, cx, cy, dx, dy), _point_segment(bx, by, cx, cy, dx, dy)),
               min(_point_segment(cx, cy, ax, ay, bx, by), _point_segment(dx, dy, ax, ay, bx, by)))


@jit(inline="always")
def _pair(best, s, i, j):
    """``min(best, distance of links i and j of s)``: measured only when their bounding boxes
    are closer than ``best``."""
    ax, ay, bx, by = s[i, 0], s[i, 1], s[i, 2], s[i, 3]
    cx, cy, dx, dy = s[j, 0], s[j, 1], s[j, 2], s[j, 3]
    gx = max(0.0, max(min(cx, dx) - max(ax, bx), min(ax, bx) - max(cx, dx)))
    gy = max(0.0, max(min(cy, dy) - max(ay, by), min(ay, by) - max(cy, dy)))
    if gx * gx + gy * gy >= best * best:
        return best
    return min(best, segment_distance(ax, ay, bx, by, cx, cy, dx, dy))


@jit(inline="always")
def _set(s, k, ax, ay, bx, by):
    s[k, 0] = ax
    s[k, 1] = ay
    s[k, 2] = bx
    s[k, 3] = by


@jit(inline="always")
def _plate_sides(s, k0, c1x, c1y, c2x, c2y, c3x, c3y):
    """The plate's sides opposite joints 1, 2, 3 into links k0, k0 + 1, k0 + 2."""
    _set(s, k0, c2x, c2y, c3x, c3y)
    _set(s, k0 + 1, c3x, c3y, c1x, c1y)
    _set(s, k0 + 2, c1x, c1y, c2x, c2y)


@jit(inline="always")
def _three_legs(s, n_per_leg, k_plate):
    """The checked pairs of a three-legged mechanism whose leg i has links i, i + 3, ...
    (``n_per_leg`` of them) and whose plate sides start at ``k_plate``."""
    best = math.inf
    for i in range(3):
        for j in range(i + 1, 3):
            for a in range(n_per_leg):
                for b in range(n_per_leg):
                    best = _pair(best, s, i + 3 * a, j + 3 * b)
    for i in range(3):
        for a in range(n_per_leg):
            best = _pair(best, s, i + 3 * a, k_plate + i)
    return best


@jit
def clearance(kind, params, s, x, y, phi):
    """The smallest distance between the checked links of design ``params`` (mechanism
    ``kind``) at the usable pose (x, y, phi); ``s`` is a (9, 4) scratch array of segments.
    inf where the mechanism has no checked pair (the serial 2R)."""
    if kind == RPR3:
        ax, ay, bx, by, cx, cy = _rpr3.plate_point(params, x, y, phi)
        _set(s, 0, params[_rpr3.P_X], params[_rpr3.P_Y], ax, ay)
        _set(s, 1, params[_rpr3.Q_X], params[_rpr3.Q_Y], bx, by)
        _set(s, 2, params[_rpr3.R_X], params[_rpr3.R_Y], cx, cy)
        _plate_sides(s, 3, ax, ay, bx, by, cx, cy)
        return _three_legs(s, 1, 3)
    if kind == FIVEBAR:
        d = params[0]
        _, e1x, e1y, _ = _fb._leg(x, y, 0.0, params[1], params[3], params[5])
        _, e2x, e2y, _ = _fb._leg(x, y, d, params[2], params[4], params[6])
        _set(s, 0, 0.0, 0.0, e1x, e1y)
        _set(s, 1, e1x, e1y, x, y)
        _set(s, 2, d, 0.0, e2x, e2y)
        _set(s, 3, e2x, e2y, x, y)
        best = _pair(math.inf, s, 0, 3)
        best = _pair(best, s, 2, 1)
        scale = max(abs(d), max(params[1], params[2]))
        if abs(d) > COINCIDENT * scale:  # else the motors share one axis: joined there
            best = _pair(best, s, 0, 2)
        return best
    if kind == RRR3:
        o1x, o1y, o2x, o2y, o3x, o3y = _rrr3.plate_offsets(params, phi)
        rb = params[_rrr3.RB]
        for i in range(3):
            ox = o1x if i == 0 else (o2x if i == 1 else o3x)
            oy = o1y if i == 0 else (o2y if i == 1 else o3y)
            axi = rb * CA[i]
            ayi = rb * SNA[i]
            sg = params[_rrr3.S1 + i]
            _, wx, wy, _ = _rrr3._leg(x + ox - axi, y + oy - ayi, params[_rrr3.L1],
                                      params[_rrr3.L2], sg)
            cx = x + ox
            cy = y + oy
            _set(s, i, axi, ayi, cx - wx, cy - wy)  # proximal: A_i to the elbow B_i = C_i - w_i
            _set(s, 3 + i, cx - wx, cy - wy, cx, cy)  # distal: B_i to C_i
        _plate_sides(s, 6, x + o1x, y + o1y, x + o2x, y + o2y, x + o3x, y + o3y)
        return _three_legs(s, 2, 6)
    if kind == PRR3:
        o1x, o1y, o2x, o2y, o3x, o3y = _prr3.plate_offsets(params, phi)
        ll = params[_prr3.L]
        for i in range(3):
            ox = o1x if i == 0 else (o2x if i == 1 else o3x)
            oy = o1y if i == 0 else (o2y if i == 1 else o3y)
            ax, ay, dx, dy = _prr3.rail(params, i)
            vx = x + ox - ax
            vy = y + oy - ay
            n = vx * dy - vy * dx
            rho = vx * dx + vy * dy - params[_prr3.S1 + i] * math.sqrt(max(ll * ll - n * n, 0.0))
            _set(s, i, ax + rho * dx, ay + rho * dy, x + ox, y + oy)  # distal: slider to C_i
        _plate_sides(s, 3, x + o1x, y + o1y, x + o2x, y + o2y, x + o3x, y + o3y)
        return _three_legs(s, 1, 3)
    return math.inf


@jit
def clearance_point(kind, params, x, y, phi):
    """:func:`clearance` at one pose (its own scratch)."""
    return clearance(kind, params, np.empty((9, 4)), x, y, phi)


@jit
def clearance_all(kind, params, n, x, y, phis, out):
    """:func:`clearance` at (x, y, phis[k]) into ``out[k]`` for 0 <= k < n (one scratch)."""
    s = np.empty((9, 4))
    for k in range(n):
        out[k] = clearance(kind, params, s, x, y, phis[k])
