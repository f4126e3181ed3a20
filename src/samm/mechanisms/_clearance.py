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
:func:`workspace_min` (:func:`rpr3_workspace_min` for the 3-RPR) once per design after the
labelling, which carries the least distance so far over the workspace's poses and skips the
pairs and poses that bounds prove farther (for the 3-RPR, Lipschitz bounds in the handle's
position and in phi over boxes of poses), and stops a workspace at 0; the same bits as the
minimum of :func:`clearance` over the workspace.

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
from .fivebar import _kernels as _fb
from .prr3 import _kernels as _prr3
from .rpr3 import _kernels as _rpr3
from .rrr3 import _kernels as _rrr3

__all__ = ["clearance", "clearance_all", "clearance_point", "rpr3_workspace_min",
           "segment_distance", "segments", "workspace_min"]

COINCIDENT = 1e-9
"""Base pivots within this fraction of the design's scale are one (a shared axis)."""
MARGIN = 1e-12
"""A bound skips a pair only when it exceeds the best distance by this fraction of the
coordinates' size (far above the few ulps of rounding in a distance or a bound)."""


@jit(inline="always")
def _foot(px, py, ax, ay, bx, by):
    """The vector from the nearest point of segment a-b to the point p (its projection,
    clamped to the segment)."""
    ux = bx - ax
    uy = by - ay
    den = ux * ux + uy * uy
    t = 0.0
    if den > 0.0:
        t = min(1.0, max(0.0, ((px - ax) * ux + (py - ay) * uy) / den))
    return px - ax - t * ux, py - ay - t * uy


@jit
def _point_segment(px, py, ax, ay, bx, by):
    dx, dy = _foot(px, py, ax, ay, bx, by)
    return math.hypot(dx, dy)


@jit(inline="always")
def _cross(ax, ay, bx, by, cx, cy, dx, dy):
    """Whether segments a-b and c-d cross (each one's ends strictly on either side of the
    other's line)."""
    d1 = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    d2 = (bx - ax) * (dy - ay) - (by - ay) * (dx - ax)
    d3 = (dx - cx) * (ay - cy) - (dy - cy) * (ax - cx)
    d4 = (dx - cx) * (by - cy) - (dy - cy) * (bx - cx)
    return d1 * d2 < 0.0 and d3 * d4 < 0.0


@jit
def segment_distance(ax, ay, bx, by, cx, cy, dx, dy):
    """The smallest distance between segments a-b and c-d: 0 where they cross, else the least
    endpoint-to-segment distance."""
    if _cross(ax, ay, bx, by, cx, cy, dx, dy):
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
        for i in range(3):
            ox = o1x if i == 0 else (o2x if i == 1 else o3x)
            oy = o1y if i == 0 else (o2y if i == 1 else o3y)
            axi = params[_rrr3.A1X + 2 * i]
            ayi = params[_rrr3.A1X + 2 * i + 1]
            sg = params[_rrr3.S1 + i]
            _, wx, wy, _ = _rrr3._leg(x + ox - axi, y + oy - ayi, params[_rrr3.L1A + i],
                                      params[_rrr3.L2A + i], sg)
            cx = x + ox
            cy = y + oy
            _set(s, i, axi, ayi, cx - wx, cy - wy)  # proximal: A_i to the elbow B_i = C_i - w_i
            _set(s, 3 + i, cx - wx, cy - wy, cx, cy)  # distal: B_i to C_i
        _plate_sides(s, 6, x + o1x, y + o1y, x + o2x, y + o2y, x + o3x, y + o3y)
    elif kind == PRR3:
        o1x, o1y, o2x, o2y, o3x, o3y = _prr3.plate_offsets(params, phi)
        for i in range(3):
            ox = o1x if i == 0 else (o2x if i == 1 else o3x)
            oy = o1y if i == 0 else (o2y if i == 1 else o3y)
            ax, ay, dx, dy = _prr3.rail(params, i)
            ll = params[_prr3.L1 + i]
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
    handle location. A turn by dphi about the handle H moves a plate point S by (R - I)(S - H),
    |R - I| = 2 sin(|dphi| / 2) <= |dphi|; a leg's base is fixed, so its point at t moves by
    t (R - I)(J - H). Two matched points move apart by at most |dphi| |t (J_i - H) - (S - H)|,
    largest at a corner of the parameters (a convex function of them): for legs i and j,
    max(r_i, r_j, |J_i J_j|); for leg i and the side J_k J_l, max(r_k, r_l, |J_i J_k|,
    |J_i J_l|) (r: a joint's distance from the handle)."""
    e = params[_rpr3.E]
    ca = e * math.cos(params[_rpr3.ALPHA])
    sa = e * math.sin(params[_rpr3.ALPHA])
    h1 = params[_rpr3.H1]
    be = params[_rpr3.BETA]
    jx = np.array([-ca, params[_rpr3.H2] - ca, h1 * math.cos(be) - ca])  # joints - handle
    jy = np.array([-sa, -sa, h1 * math.sin(be) - sa])
    out = np.empty(pairs.shape[0])
    for p in range(pairs.shape[0]):
        i = pairs[p, 0]
        j = pairs[p, 1]
        if j < 3:  # two legs
            v = max(max(math.hypot(jx[i], jy[i]), math.hypot(jx[j], jy[j])),
                    math.hypot(jx[i] - jx[j], jy[i] - jy[j]))
        else:  # leg i and the side opposite its joint (joints a, b)
            a = (j - 2) % 3
            b = (j - 1) % 3
            v = max(max(math.hypot(jx[a], jy[a]), math.hypot(jx[b], jy[b])),
                    max(math.hypot(jx[i] - jx[a], jy[i] - jy[a]),
                        math.hypot(jx[i] - jx[b], jy[i] - jy[b])))
        out[p] = v * (1.0 + 1e-9)
    return out


@jit
def _point_segment2(px, py, ax, ay, bx, by):
    """:func:`_point_segment` squared, without its hypot (the same projection)."""
    dx, dy = _foot(px, py, ax, ay, bx, by)
    return dx * dx + dy * dy


@jit
def _near(s, i, j):
    """The distance of links i and j of ``s`` as :func:`segment_distance` finds it, from
    squared distances (cheaper: no hypot; within a few ulps of :func:`_exact`, far below the
    tolerance it is compared with): a bound, never a result."""
    ax, ay, bx, by = s[i, 0], s[i, 1], s[i, 2], s[i, 3]
    cx, cy, dx, dy = s[j, 0], s[j, 1], s[j, 2], s[j, 3]
    if _cross(ax, ay, bx, by, cx, cy, dx, dy):
        return 0.0
    return math.sqrt(min(min(_point_segment2(ax, ay, cx, cy, dx, dy),
                             _point_segment2(bx, by, cx, cy, dx, dy)),
                         min(_point_segment2(cx, cy, ax, ay, bx, by),
                             _point_segment2(dx, dy, ax, ay, bx, by))))


@jit
def _rpr3_links(params, tab, done, s, kk, phi, x, y):
    """:func:`segments` of the 3-RPR at (x, y, phi), phi the kk-th orientation, bit for bit:
    the plate's offsets (each e cos(phi + alpha), ... as :func:`plate_point` computes them)
    computed once per orientation into ``tab`` (row kk, valid where ``done[kk]``)."""
    if not done[kk]:
        tab[kk, 0] = params[_rpr3.E] * math.cos(phi + params[_rpr3.ALPHA])
        tab[kk, 1] = params[_rpr3.E] * math.sin(phi + params[_rpr3.ALPHA])
        tab[kk, 2] = params[_rpr3.H2] * math.cos(phi)
        tab[kk, 3] = params[_rpr3.H2] * math.sin(phi)
        tab[kk, 4] = params[_rpr3.H1] * math.cos(phi + params[_rpr3.BETA])
        tab[kk, 5] = params[_rpr3.H1] * math.sin(phi + params[_rpr3.BETA])
        done[kk] = True
    ax = x - tab[kk, 0]
    ay = y - tab[kk, 1]
    bx = ax + tab[kk, 2]
    by = ay + tab[kk, 3]
    cx = ax + tab[kk, 4]
    cy = ay + tab[kk, 5]
    _set(s, 0, params[_rpr3.P_X], params[_rpr3.P_Y], ax, ay)
    _set(s, 1, params[_rpr3.Q_X], params[_rpr3.Q_Y], bx, by)
    _set(s, 2, params[_rpr3.R_X], params[_rpr3.R_Y], cx, cy)
    _plate_sides(s, 3, ax, ay, bx, by, cx, cy)


@jit
def _gap2(s, i, j):
    """:func:`_gap`'s squared gap alone (the pruning here has its own tolerance)."""
    ax, ay, bx, by = s[i, 0], s[i, 1], s[i, 2], s[i, 3]
    cx, cy, dx, dy = s[j, 0], s[j, 1], s[j, 2], s[j, 3]
    gx = max(0.0, max(min(cx, dx) - max(ax, bx), min(ax, bx) - max(cx, dx)))
    gy = max(0.0, max(min(cy, dy) - max(ay, by), min(ay, by) - max(cy, dy)))
    return gx * gx + gy * gy


@jit
def _in_box(pre, y0, y1, x0, x1):
    """How many locations of the workspace lie in rows y0..y1, columns x0..x1 (its table of
    prefix counts ``pre``)."""
    return pre[y1 + 1, x1 + 1] - pre[y0, x1 + 1] - pre[y1 + 1, x0] + pre[y0, x0]


@jit
def _rpr3_box(params, labels, lab, box, alive_in, lbc, alive, sp, rate, pairs, tab, done, s,
              x0, y0, ox, oy, step, best, tol):
    """One box of :func:`_rpr3_workspace_min`: its centre pose measured. ``box`` = (rows
    ya..yb, columns xa..xb, sorted orientations ka..kb); the pairs of ``alive_in`` are
    measured at its centre (the cheap bounds first: the bounding boxes' gap, then
    :func:`_near`; :func:`_exact`, which alone updates ``best``, only where the centre is a
    location of the workspace and the pair may be below ``best``), and each pair's lower bound
    over the box (``lbc``: its distance at the centre less 1 x the handle's largest move in the
    box and its turn rate x the largest turn) decides whether it stays ``alive``. Returns
    (best, whether any pair stays, the least bound of those)."""
    ya, yb, xa, xb, ka, kb = box[0], box[1], box[2], box[3], box[4], box[5]
    yc = (ya + yb) // 2
    xc = (xa + xb) // 2
    kc = (ka + kb) // 2
    x = x0 + step * (ox + xc)
    y = y0 + step * (oy + yc)
    move = (1.0 + 1e-9) * math.hypot(step * max(xc - xa, xb - xc), step * max(yc - ya, yb - yc))
    turn = max(sp[kc] - sp[ka], sp[kb] - sp[kc])
    inside = labels[yc, xc] == lab
    posed = False
    still = False
    lo = math.inf
    for p in range(pairs.shape[0]):
        alive[p] = False
        if not alive_in[p]:
            continue
        if not posed:
            _rpr3_links(params, tab, done, s, kc, sp[kc], x, y)
            posed = True
        r = move + rate[p] * turn
        g2 = _gap2(s, pairs[p, 0], pairs[p, 1])
        c = best + tol + r
        if g2 >= c * c:
            continue
        v = _near(s, pairs[p, 0], pairs[p, 1])
        if inside and v < best + tol:
            v = _exact(s, pairs[p, 0], pairs[p, 1])
            best = min(best, v)
        lbc[p] = v - r
        if lbc[p] >= best + tol:
            continue
        alive[p] = True
        still = True
        lo = min(lo, lbc[p])
    return best, still, lo


@jit
def rpr3_workspace_min(params, labels, k, x0, y0, ox, oy, step, phis):
    """:func:`workspace_min` of a 3-RPR design, pruned: a branch and bound per workspace over
    the boxes of its (location, orientation) grid.

    A box's centre pose is measured (:func:`_rpr3_box`); a pair whose distance there, less
    the most it can change within the box, is not below the workspace's least distance so
    far (plus ``tol``, far above rounding) is done in the box; a box with pairs left is split
    in two across its widest extent (rows, columns, or orientations weighed by the pairs'
    turn rate), the child whose bound is lower searched first (the least distance falls
    early). The changes: at a fixed orientation a translation dH of the handle moves the
    matched points of two links apart by at most |dH| (the plate moves by dH, a leg's point at
    t by t dH: (t - s) dH or (1 - t) dH); at a fixed location a turn by at most the pair's
    turn rate x |dphi| (:func:`_rpr3_turn_rates`). Every pose of the workspace is then a
    measured centre or proven farther than the result: the minimum of :func:`clearance` over
    the workspace, bit for bit. A workspace is done as soon as its least distance is 0."""
    out = np.full(k, math.inf)
    pairs = _pair_list(RPR3, params)
    npairs = pairs.shape[0]
    n = phis.shape[0]
    if k == 0 or n == 0:
        return out
    ny, nx = labels.shape
    sp = np.sort(phis)
    rate = _rpr3_turn_rates(params, pairs)
    size = 1.0 + abs(x0) + abs(y0) + step * (abs(ox) + abs(oy) + nx + ny)
    for i in range(params.shape[0]):
        size += abs(params[i])
    tol = 1e-9 * size  # above the rounding of any distance or bound here (and of MARGIN's)
    tab = np.empty((n, 6))
    done = np.zeros(n, dtype=np.bool_)
    s = np.empty((9, 4))
    bb = np.empty((k, 4), dtype=np.int64)  # each workspace's rows and columns
    bb[:, 0] = ny
    bb[:, 1] = -1
    bb[:, 2] = nx
    bb[:, 3] = -1
    for iy in range(ny):
        for ix in range(nx):
            j = labels[iy, ix] - 1
            if j >= 0:
                bb[j, 0] = min(bb[j, 0], iy)
                bb[j, 1] = max(bb[j, 1], iy)
                bb[j, 2] = min(bb[j, 2], ix)
                bb[j, 3] = max(bb[j, 3], ix)
    depth = 4  # a split halves one extent: the depth is at most the extents' bit lengths
    for m in (nx, ny, n):
        while m > 0:
            depth += 1
            m //= 2
    stack = np.empty((depth + 2, 6), dtype=np.int64)  # depth-first: one open sibling a level
    bounds = np.empty((depth + 2, npairs))
    lbc = np.empty((2, npairs))
    alive2 = np.empty((2, npairs), dtype=np.bool_)
    alive = np.empty(npairs, dtype=np.bool_)
    boxes = np.empty((2, 6), dtype=np.int64)
    still2 = np.zeros(2, dtype=np.bool_)
    lo2 = np.empty(2)
    for j in range(k):
        lab = j + 1
        a0, a1, b0, b1 = bb[j, 0], bb[j, 1], bb[j, 2], bb[j, 3]
        pre = np.zeros((a1 - a0 + 2, b1 - b0 + 2), dtype=np.int64)
        for iy in range(a1 - a0 + 1):
            for ix in range(b1 - b0 + 1):
                pre[iy + 1, ix + 1] = (pre[iy, ix + 1] + pre[iy + 1, ix] - pre[iy, ix]
                                       + (labels[a0 + iy, b0 + ix] == lab))
        best = math.inf
        boxes[0, 0], boxes[0, 1], boxes[0, 2], boxes[0, 3] = a0, a1, b0, b1
        boxes[0, 4], boxes[0, 5] = 0, n - 1
        alive[:] = True
        best, still, _ = _rpr3_box(params, labels, lab, boxes[0], alive, lbc[0], alive2[0], sp,
                                   rate, pairs, tab, done, s, x0, y0, ox, oy, step, best, tol)
        top = 0
        if still and not (a0 == a1 and b0 == b1 and n == 1):
            stack[0] = boxes[0]
            for p in range(npairs):
                bounds[0, p] = lbc[0, p] if alive2[0, p] else math.inf
            top = 1
        while top > 0 and best > 0.0:
            top -= 1
            ya, yb, xa, xb, ka, kb = (stack[top, 0], stack[top, 1], stack[top, 2],
                                      stack[top, 3], stack[top, 4], stack[top, 5])
            fastest = -1.0
            for p in range(npairs):
                alive[p] = bounds[top, p] < best + tol
                if alive[p]:
                    fastest = max(fastest, rate[p])
            if fastest < 0.0:
                continue
            xc = (xa + xb) // 2
            yc = (ya + yb) // 2
            kc = (ka + kb) // 2
            ex = step * max(xc - xa, xb - xc) if xb > xa else -1.0
            ey = step * max(yc - ya, yb - yc) if yb > ya else -1.0
            ep = fastest * max(sp[kc] - sp[ka], sp[kb] - sp[kc]) if kb > ka else -1.0
            boxes[0] = stack[top]
            boxes[1] = stack[top]
            if ex >= ey and ex >= ep:
                boxes[0, 3] = xc
                boxes[1, 2] = xc + 1
            elif ey >= ep:
                boxes[0, 1] = yc
                boxes[1, 0] = yc + 1
            else:
                boxes[0, 5] = kc
                boxes[1, 4] = kc + 1
            for q in range(2):
                c = boxes[q]
                still2[q] = False
                lo2[q] = math.inf
                if _in_box(pre, c[0] - a0, c[1] - a0, c[2] - b0, c[3] - b0) == 0:
                    continue
                best, st, lo = _rpr3_box(params, labels, lab, c, alive, lbc[q], alive2[q], sp,
                                         rate, pairs, tab, done, s, x0, y0, ox, oy, step, best,
                                         tol)
                for p in range(npairs):  # the parent's bound holds in its children too
                    if alive2[q, p]:
                        lbc[q, p] = max(lbc[q, p], bounds[top, p])
                still2[q] = st and not (c[0] == c[1] and c[2] == c[3] and c[4] == c[5])
                lo2[q] = lo
            first = 0 if lo2[0] >= lo2[1] else 1  # pushed first, searched second
            for qq in range(2):
                q = first if qq == 0 else 1 - first
                if still2[q]:
                    stack[top] = boxes[q]
                    for p in range(npairs):
                        bounds[top, p] = lbc[q, p] if alive2[q, p] else math.inf
                    top += 1
        out[j] = best
    return out


@jit
def workspace_min(kind, params, labels, k, x0, y0, ox, oy, step, phis, prune=True):
    """The smallest :func:`clearance` over every usable pose of each workspace: ``out[j]`` over
    the locations labelled j + 1 in ``labels`` (location (iy, ix) at x = x0 + step (ox + ix),
    y = y0 + step (oy + iy)) and every orientation ``phis``; inf where no pair is checked.

    The value is the least measured pair distance, as the minimum of :func:`clearance` over
    the same poses is, bit for bit: a pair at a pose is measured unless a lower bound of its
    distance exceeds the workspace's least distance so far (plus a margin far above
    rounding), so every skipped distance is larger than the result: here the bounding boxes'
    gap at each pose, and a workspace whose least distance is 0 (links crossing or touching)
    is done. For the 3-RPR (whose links' ends move at most as fast as the handle and the
    turn: no elbow) the sweep calls :func:`rpr3_workspace_min` instead (Lipschitz bounds over
    boxes of poses; a kernel of its own, compiled only where a 3-RPR sweep needs it).

    ``prune=False``: every pair measured at every pose, with no bound (the brute-force
    reference, for tests and benchmarks).
    """
    out = np.full(k, math.inf)
    pairs = _pair_list(kind, params)
    npairs = pairs.shape[0]
    n = phis.shape[0]
    if npairs == 0 or k == 0 or n == 0:
        return out
    s = np.empty((9, 4))
    ny, nx = labels.shape
    size = 1.0 + abs(x0) + abs(y0) + step * (abs(ox) + abs(oy) + nx + ny)
    for i in range(params.shape[0]):
        size += abs(params[i])
    tol = 1e-9 * size  # above the rounding of any distance or bound here (and of MARGIN's)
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
            for kk in range(n):
                segments(kind, params, s, x, y, phis[kk])
                for p in range(npairs):
                    g2, _ = _gap(s, pairs[p, 0], pairs[p, 1])
                    if not (prune and g2 >= (best + tol) * (best + tol)):
                        best = min(best, _exact(s, pairs[p, 0], pairs[p, 1]))
                if prune and best <= 0.0:
                    break
            out[lab - 1] = best
    return out
