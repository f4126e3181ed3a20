"""Compiled kernels of the ``clearance`` map layer: the smallest distance between a design's
checked links at one usable pose (:mod:`samm.designs.buildability` states the pairs and is the
NumPy reference).

Each link is the segment of its centre line between its joints, at the pose's inverse
kinematics in the design's modes (the pose is usable, so every leg reaches). A pair is measured
exactly (:func:`segment_distance`) only when its bounding boxes are not farther apart than the
smallest distance found so far at the pose (the cheap bound: the gap between the boxes is a
lower bound of the segments' distance), plus a margin far above rounding, so the result is
the least measured distance of all pairs whatever the order they are tried in.

The sweep needs only each workspace's minimum (the ``clearance_min`` column): it calls
:func:`workspace_min` once per design after the labelling, which carries the least distance
so far over the workspace's poses and skips the pairs, poses and locations that bounds prove
farther (for the 3-RPR, Lipschitz bounds in the handle's position and in phi), and stops a
workspace at 0; the same bits as the minimum of :func:`clearance` over the workspace.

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

__all__ = ["clearance", "clearance_all", "clearance_point", "segment_distance", "segments",
           "workspace_min"]

COINCIDENT = 1e-9
"""Base pivots within this fraction of the design's scale are one (a shared axis)."""
MARGIN = 1e-12
"""A bound skips a pair only when it exceeds the best distance by this fraction of the
coordinates' size (far above the few ulps of rounding in a distance or a bound)."""


@jit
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


@jit
def _gap(s, i, j):
    """The squared gap between the bounding boxes of links i and j of ``s`` (the gap is a lower
    bound of their distance) and a margin that exceeds the rounding of the gap and of the
    distance (:data:`MARGIN` of their coordinates)."""
    ax, ay, bx, by = s[i, 0], s[i, 1], s[i, 2], s[i, 3]
    cx, cy, dx, dy = s[j, 0], s[j, 1], s[j, 2], s[j, 3]
    gx = max(0.0, max(min(cx, dx) - max(ax, bx), min(ax, bx) - max(cx, dx)))
    gy = max(0.0, max(min(cy, dy) - max(ay, by), min(ay, by) - max(cy, dy)))
    size = max(max(max(abs(ax), abs(ay)), max(abs(bx), abs(by))),
               max(max(abs(cx), abs(cy)), max(abs(dx), abs(dy))))
    return gx * gx + gy * gy, MARGIN * size


@jit
def _exact(s, i, j):
    return segment_distance(s[i, 0], s[i, 1], s[i, 2], s[i, 3], s[j, 0], s[j, 1], s[j, 2],
                            s[j, 3])


@jit
def _pair(best, s, i, j):
    """``min(best, distance of links i and j of s)``: measured only when their bounding boxes
    are not farther apart than ``best`` (plus a margin above rounding: every pair skipped is
    farther than ``best``, so the result is the least measured distance whatever the order)."""
    g2, margin = _gap(s, i, j)
    if g2 >= (best + margin) * (best + margin):
        return best
    return min(best, _exact(s, i, j))


@jit
def _set(s, k, ax, ay, bx, by):
    s[k, 0] = ax
    s[k, 1] = ay
    s[k, 2] = bx
    s[k, 3] = by


@jit
def _plate_sides(s, k0, c1x, c1y, c2x, c2y, c3x, c3y):
    """The plate's sides opposite joints 1, 2, 3 into links k0, k0 + 1, k0 + 2."""
    _set(s, k0, c2x, c2y, c3x, c3y)
    _set(s, k0 + 1, c3x, c3y, c1x, c1y)
    _set(s, k0 + 2, c1x, c1y, c2x, c2y)


@jit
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
def segments(kind, params, s, x, y, phi):
    """The links of design ``params`` (mechanism ``kind``) at the usable pose (x, y, phi) into
    ``s`` ((9, 4) scratch: rows of (start x, start y, end x, end y)), in
    :func:`samm.designs.buildability.links_at`'s order. (A compiled function of its own: the
    mechanisms' inverse kinematics compiled once, for :func:`clearance` and
    :func:`workspace_min`.)"""
    if kind == RPR3:
        ax, ay, bx, by, cx, cy = _rpr3.plate_point(params, x, y, phi)
        _set(s, 0, params[_rpr3.P_X], params[_rpr3.P_Y], ax, ay)
        _set(s, 1, params[_rpr3.Q_X], params[_rpr3.Q_Y], bx, by)
        _set(s, 2, params[_rpr3.R_X], params[_rpr3.R_Y], cx, cy)
        _plate_sides(s, 3, ax, ay, bx, by, cx, cy)
    elif kind == FIVEBAR:
        d = params[0]
        _, e1x, e1y, _ = _fb._leg(x, y, 0.0, params[1], params[3], params[5])
        _, e2x, e2y, _ = _fb._leg(x, y, d, params[2], params[4], params[6])
        _set(s, 0, 0.0, 0.0, e1x, e1y)
        _set(s, 1, e1x, e1y, x, y)
        _set(s, 2, d, 0.0, e2x, e2y)
        _set(s, 3, e2x, e2y, x, y)
    elif kind == RRR3:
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
    elif kind == PRR3:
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


@jit
def clearance(kind, params, s, x, y, phi):
    """The smallest distance between the checked links of design ``params`` (mechanism
    ``kind``) at the usable pose (x, y, phi); ``s`` is a (9, 4) scratch array of segments.
    inf where the mechanism has no checked pair (the serial 2R)."""
    if kind != RPR3 and kind != FIVEBAR and kind != RRR3 and kind != PRR3:
        return math.inf
    segments(kind, params, s, x, y, phi)
    if kind == FIVEBAR:
        best = _pair(math.inf, s, 0, 3)
        best = _pair(best, s, 2, 1)
        d = params[0]
        scale = max(abs(d), max(params[1], params[2]))
        if abs(d) > COINCIDENT * scale:  # else the motors share one axis: joined there
            best = _pair(best, s, 0, 2)
        return best
    if kind == RRR3:
        return _three_legs(s, 2, 6)
    return _three_legs(s, 1, 3)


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


@jit(inline="always")
def _pair_list(kind, params):
    """The checked pairs of links (rows of two indices into :func:`segments`' links), as
    :func:`clearance` checks them."""
    out = np.empty((18, 2), dtype=np.int64)
    m = 0
    if kind == RRR3:
        for i in range(3):
            for j in range(i + 1, 3):
                for a in range(2):
                    for b in range(2):
                        out[m, 0] = i + 3 * a
                        out[m, 1] = j + 3 * b
                        m += 1
        for i in range(3):
            for a in range(2):
                out[m, 0] = i + 3 * a
                out[m, 1] = 6 + i
                m += 1
    elif kind in (RPR3, PRR3):
        for i in range(3):
            for j in range(i + 1, 3):
                out[m, 0] = i
                out[m, 1] = j
                m += 1
        for i in range(3):
            out[m, 0] = i
            out[m, 1] = 3 + i
            m += 1
    elif kind == FIVEBAR:
        out[0, 0], out[0, 1], out[1, 0], out[1, 1] = 0, 3, 2, 1
        m = 2
        d = params[0]
        if abs(d) > COINCIDENT * max(abs(d), max(params[1], params[2])):
            out[2, 0], out[2, 1] = 0, 2
            m = 3
    return out[:m]


@jit
def _rpr3_turn_rates(params, pairs):
    """For the 3-RPR, each pair's bound on how fast its distance changes with phi at a fixed
    handle location: the sum of its links' largest joint speeds (a plate joint at distance r
    from the handle moves 2 r sin(|dphi| / 2) <= r |dphi|; a leg's base joint is fixed)."""
    e = params[_rpr3.E]
    al = params[_rpr3.ALPHA]
    be = params[_rpr3.BETA]
    ra = abs(e)
    rb = math.hypot(params[_rpr3.H2] - e * math.cos(al), e * math.sin(al))
    rc = math.hypot(params[_rpr3.H1] * math.cos(be) - e * math.cos(al),
                    params[_rpr3.H1] * math.sin(be) - e * math.sin(al))
    r = np.array([ra, rb, rc, max(rb, rc), max(rc, ra), max(ra, rb)])
    out = np.empty(pairs.shape[0])
    for p in range(pairs.shape[0]):
        out[p] = (r[pairs[p, 0]] + r[pairs[p, 1]]) * (1.0 + 1e-9)
    return out


@jit
def workspace_min(kind, params, labels, k, x0, y0, ox, oy, step, phis, prune=True):
    """The smallest :func:`clearance` over every usable pose of each workspace: ``out[j]`` over
    the locations labelled j + 1 in ``labels`` (location (iy, ix) at x = x0 + step (ox + ix),
    y = y0 + step (oy + iy)) and every orientation ``phis``; inf where no pair is checked.

    The value is the least measured pair distance, as the minimum of :func:`clearance` over
    the same poses is, bit for bit: a pair at a pose is measured unless a lower bound of its
    distance exceeds the workspace's least distance so far (plus a margin far above
    rounding), so every skipped distance is larger than the result. The bounds: the bounding
    boxes' gap, and for the 3-RPR (whose links' ends move at most as fast as the handle and
    the turn: no elbow) Lipschitz bounds from distances known at other poses: a pair's
    distance changes by at most 2 |dH| when the handle moves by dH at a fixed phi (each link
    moves at most |dH|), and by at most its turn rate (:func:`_rpr3_turn_rates`) times |dphi|
    at a fixed location. A pair whose bounds over all orientations at a location exceed the
    least distance is skipped there in one test. A workspace whose least distance is 0 (links
    crossing or touching) is done.

    ``prune=False``: every pair measured at every pose, with no bound (the brute-force
    reference, for tests and benchmarks).
    """
    out = np.full(k, math.inf)
    pairs = _pair_list(kind, params)
    npairs = pairs.shape[0]
    n = phis.shape[0]
    if npairs == 0 or k == 0 or n == 0:
        return out
    order = np.argsort(phis)
    s = np.empty((9, 4))
    lip = prune and kind == RPR3
    rate = _rpr3_turn_rates(params, pairs) if lip else np.zeros(npairs)
    ny, nx = labels.shape
    size = 1.0 + abs(x0) + abs(y0) + step * (abs(ox) + abs(oy) + nx + ny)
    for i in range(params.shape[0]):
        size += abs(params[i])
    tol = 1e-9 * size  # above the rounding of any distance or bound here (and of MARGIN's)
    row = np.empty((npairs, n))  # lower bounds of each pair's distance at (ax, ay, phi)
    row_min = np.empty(npairs)
    has = np.zeros(npairs, dtype=np.bool_)
    ax = np.zeros(npairs)
    ay = np.zeros(npairs)
    active = np.zeros(npairs, dtype=np.bool_)
    last_d = np.empty(npairs)
    last_phi = np.empty(npairs)
    for iy in range(ny):
        y = y0 + step * (oy + iy)
        for ix in range(nx):
            lab = labels[iy, ix]
            if lab == 0:
                continue
            best = out[lab - 1]
            if prune and best <= 0.0:
                continue
            x = x0 + step * (ox + ix)
            n_active = 0
            for p in range(npairs):
                shift = 2.0 * math.hypot(x - ax[p], y - ay[p]) if has[p] else math.inf
                active[p] = not (lip and has[p] and row_min[p] - shift >= best + tol)
                n_active += active[p]
                last_d[p] = -math.inf
                last_phi[p] = 0.0
            if n_active == 0:
                continue
            for kk in range(n):
                phi = phis[order[kk]]
                posed = False
                for p in range(npairs):
                    if not active[p]:
                        continue
                    lb = -math.inf
                    if lip:
                        if has[p]:
                            lb = row[p, kk] - 2.0 * math.hypot(x - ax[p], y - ay[p])
                        lb = max(lb, last_d[p] - rate[p] * (phi - last_phi[p]))
                        if lb >= best + tol:
                            row[p, kk] = lb
                            continue
                    if not posed:
                        segments(kind, params, s, x, y, phi)
                        posed = True
                    g2, _ = _gap(s, pairs[p, 0], pairs[p, 1])
                    if prune and g2 >= (best + tol) * (best + tol):
                        v = max(math.sqrt(g2), lb)
                    else:
                        v = _exact(s, pairs[p, 0], pairs[p, 1])
                        best = min(best, v)
                    row[p, kk] = v
                    last_d[p] = v
                    last_phi[p] = phi
                if prune and best <= 0.0:
                    break
            out[lab - 1] = best
            for p in range(npairs):
                if active[p]:
                    if best <= 0.0:  # the rows are part done: dropped
                        has[p] = False
                        continue
                    has[p] = True
                    ax[p] = x
                    ay[p] = y
                    m = math.inf
                    for kk in range(n):
                        m = min(m, row[p, kk])
                    row_min[p] = m
    return out
