"""Numba kernels of the planar 3-PRR mechanism in general geometry.

Parameters (see :attr:`samm.mechanisms.prr3.Prr3.params` and :data:`PARAMS`): the rails'
origins A_i, their absolute direction angles theta_i (radians from +x), the plate joints c_i in
the plate frame (the handle P at its origin), the distal links l_i, the stroke
[rho_min, rho_max], the working mode (the sign s_i of each leg's b_i = w_i . d_i), the assembly
mode (the sign of det A) and the type-1 margin t. Rail i passes through A_i with direction
``d_i = u(theta_i)``; the slider is at ``B_i = A_i + rho_i d_i``; the plate joints
``C_i = P + R(phi) c_i``, ``|C_i - B_i| = l_i``. See :mod:`samm.mechanisms.prr3` for the model,
:mod:`samm.mechanisms._dispatch` for the map kernels' contract. Kernels validate nothing.
"""

from __future__ import annotations

import math

import numpy as np

from ..._jit import jit
from .._limits import limit_weights3
from .._linalg import inverse_condition_3x3
from .._planar._kernels import det3, torque_rows, wrench_prepare3, wrench_rows
from ..rpr3 import hanging
from ._params import (  # the layout and codes, also read without the kernels
    A1_X,
    C1_X,
    L1,
    RHO_MAX,
    RHO_MIN,
    S1,
    S2,
    S3,
    SA,
    T1,
    TH1,
    TRACK_INVALID_LENGTHS,
    TRACK_OK,
)


@jit
def rail(params, i):
    """(A_ix, A_iy, d_ix, d_iy): rail i's origin and unit direction u(theta_i)."""
    t = params[TH1 + i]
    return params[A1_X + 2 * i], params[A1_X + 2 * i + 1], math.cos(t), math.sin(t)


@jit
def plate_rho(params):
    """rho = max_i |c_i|, the plate joints' largest distance from the handle (R_p for the
    symmetric plate): the plate's padding of the reach and the type-2 margin's length."""
    out = 0.0
    for i in range(3):
        cx = params[C1_X + 2 * i]
        cy = params[C1_X + 2 * i + 1]
        out = max(out, math.sqrt(cx * cx + cy * cy))
    return out


@jit
def plate3(params):
    """The 3-RPR's plate constants of the plate joints c_i: (h1, h2, beta, e, alpha, delta).

    The 3-RPR's plate is ``A = H - e u(phi' + alpha)``, ``B = A + h2 u(phi')``,
    ``C = A + h1 u(phi' + beta)`` (:mod:`samm.mechanisms.rpr3.geometry`); with ``delta`` the
    angle of ``c_2 - c_1``: ``h2 = |c_2 - c_1|``, ``h1 = |c_3 - c_1|``, ``beta = angle(c_3 -
    c_1) - delta``, ``e = |c_1|``, ``alpha = angle(-c_1) - delta`` and ``phi = phi' - delta``.
    For the symmetric plate delta = 0 and these are sqrt(3) R_p, sqrt(3) R_p, pi/3, R_p, pi/6
    to rounding.
    """
    c1x = params[C1_X]
    c1y = params[C1_X + 1]
    ux = params[C1_X + 2] - c1x
    uy = params[C1_X + 3] - c1y
    vx = params[C1_X + 4] - c1x
    vy = params[C1_X + 5] - c1y
    delta = math.atan2(uy, ux)
    return (math.hypot(vx, vy), math.hypot(ux, uy), math.atan2(vy, vx) - delta,
            math.hypot(c1x, c1y), math.atan2(-c1y, -c1x) - delta, delta)


@jit
def _table_rail(table, i):
    """Rail i's (A_ix, A_iy, d_ix, d_iy) as :func:`map_prepare` stored it (row 7)."""
    return table[7, 4 * i], table[7, 4 * i + 1], table[7, 4 * i + 2], table[7, 4 * i + 3]


@jit
def _leg(params, table, i, x, y, ox, oy, s):
    """Leg i reaching the plate joint P + o in working mode s: (ok, wx, wy, b, rho).

    With v = C - A, t = v . d and n = v x d, the slider is at rho = t - s sqrt(l_i^2 - n^2),
    the distal link w = C - B = v - rho d and b = w . d = s sqrt(l_i^2 - n^2). ``ok`` is False out
    of reach or beyond the stroke. The rail (A_i, d_i) is read from the ``map_prepare`` table
    (row 7), where :func:`rail` put it once per design: its cosine and sine are not recomputed
    at every pose.
    """
    ax, ay, dx, dy = _table_rail(table, i)
    vx = x + ox - ax
    vy = y + oy - ay
    t = vx * dx + vy * dy
    n = vx * dy - vy * dx
    h2 = params[L1 + i] * params[L1 + i] - n * n
    if not (h2 >= 0.0):
        return False, 0.0, 0.0, 0.0, 0.0
    b = s * math.sqrt(h2)
    rho = t - b
    ok = params[RHO_MIN] <= rho <= params[RHO_MAX]
    return ok, vx - rho * dx, vy - rho * dy, b, rho


@jit
def _pose(params, table, x, y, o1x, o1y, o2x, o2y, o3x, o3y):
    """(ok, det A, det B, rows of A (w_i, o_i x w_i), b_i) at handle (x, y) with plate offsets
    o_i, in the design's working mode (ok: every leg reaches within its stroke); the rails from
    the ``map_prepare`` table."""
    ok1, w1x, w1y, b1, _ = _leg(params, table, 0, x, y, o1x, o1y, params[S1])
    ok2, w2x, w2y, b2, _ = _leg(params, table, 1, x, y, o2x, o2y, params[S2])
    ok3, w3x, w3y, b3, _ = _leg(params, table, 2, x, y, o3x, o3y, params[S3])
    m1 = o1x * w1y - o1y * w1x
    m2 = o2x * w2y - o2y * w2x
    m3 = o3x * w3y - o3y * w3x
    det_a = det3(w1x, w1y, m1, w2x, w2y, m2, w3x, w3y, m3)
    return (ok1 and ok2 and ok3, det_a, b1 * b2 * b3, w1x, w1y, m1, w2x, w2y, m2, w3x, w3y, m3,
            b1, b2, b3)


@jit
def _usable(params, r):
    """The design's assembly mode (sign of det A) and the type-1 margin: every
    |b_i| >= t l_i (the distal link at least acos(t) from perpendicular to its rail)."""
    if not r[0] or not (params[SA] * r[1] > 0.0):
        return False
    t = params[T1]
    return (abs(r[12]) >= t * params[L1] and abs(r[13]) >= t * params[L1 + 1]
            and abs(r[14]) >= t * params[L1 + 2] and r[2] != 0.0)


@jit
def plate_offsets(params, phi):
    """C_i - P = R(phi) c_i for i = 1, 2, 3 at plate angle phi."""
    c = math.cos(phi)
    s = math.sin(phi)
    c1x, c1y = params[C1_X], params[C1_X + 1]
    c2x, c2y = params[C1_X + 2], params[C1_X + 3]
    c3x, c3y = params[C1_X + 4], params[C1_X + 5]
    return (c * c1x - s * c1y, s * c1x + c * c1y, c * c2x - s * c2y, s * c2x + c * c2y,
            c * c3x - s * c3y, s * c3x + c * c3y)


# Forward kinematics and tracking: the sliders given, B_i are fixed and the plate hangs from them
# like a 3-RPR with legs l_i (samm.mechanisms.rpr3.hanging.fk_all), its plate from plate3.
@jit
def rpr3_params(params, r1, r2, r3, out):
    """The equivalent 3-RPR's parameter vector (13) for slider positions rho into ``out``;
    returns delta (:func:`plate3`: the 3-RPR's plate angle is phi + delta)."""
    rs = (r1, r2, r3)
    for i in range(3):
        ax, ay, dx, dy = rail(params, i)
        out[2 * i] = ax + rs[i] * dx
        out[2 * i + 1] = ay + rs[i] * dy
    h1, h2, beta, e, alpha, delta = plate3(params)
    out[6] = h1
    out[7] = h2
    out[8] = beta
    out[9] = e
    out[10] = alpha
    out[11] = 0.5 * min(params[L1], params[L1 + 1], params[L1 + 2])
    out[12] = 2.0 * max(params[L1], params[L1 + 1], params[L1 + 2])
    return delta


@jit
def modes_at(params, r1, r2, r3, x, y, phi):
    """(det A, b1, b2, b3) at pose (x, y, phi) with slider positions rho (any modes)."""
    o = plate_offsets(params, phi)
    rs = (r1, r2, r3)
    w = np.empty(9)
    b = np.empty(3)
    for i in range(3):
        ax, ay, dx, dy = rail(params, i)
        wx = x + o[2 * i] - ax - rs[i] * dx
        wy = y + o[2 * i + 1] - ay - rs[i] * dy
        w[3 * i] = wx
        w[3 * i + 1] = wy
        w[3 * i + 2] = o[2 * i] * wy - o[2 * i + 1] * wx
        b[i] = wx * dx + wy * dy
    det_a = det3(w[0], w[1], w[2], w[3], w[4], w[5], w[6], w[7], w[8])
    return det_a, b[0], b[1], b[2]


@jit
def fk_all(params, r1, r2, r3, scratch, out_poses, out_det, out_modes):
    """Every real assembly mode of slider positions rho: poses (6, 3) sorted by phi, their
    det J = det A / det B, and (sign det A, sign b_1, sign b_2, sign b_3); returns the count
    (-1 for a continuum)."""
    delta = rpr3_params(params, r1, r2, r3, scratch)
    n = hanging.fk_all(scratch, params[L1], params[L1 + 1], params[L1 + 2], out_poses, out_det)
    if delta != 0.0:  # the 3-RPR's plate angle phi' = phi + delta: back to phi, sorted by phi
        for i in range(max(n, 0)):
            p = out_poses[i, 2] - delta
            out_poses[i, 2] = math.atan2(math.sin(p), math.cos(p))
        for i in range(1, max(n, 0)):
            x, y, p = out_poses[i, 0], out_poses[i, 1], out_poses[i, 2]
            j = i
            while j > 0 and out_poses[j - 1, 2] > p:
                out_poses[j, 0] = out_poses[j - 1, 0]
                out_poses[j, 1] = out_poses[j - 1, 1]
                out_poses[j, 2] = out_poses[j - 1, 2]
                j -= 1
            out_poses[j, 0] = x
            out_poses[j, 1] = y
            out_poses[j, 2] = p
    for i in range(max(n, 0)):
        det_a, b1, b2, b3 = modes_at(params, r1, r2, r3, out_poses[i, 0], out_poses[i, 1],
                                     out_poses[i, 2])
        out_det[i] = det_a / (b1 * b2 * b3)
        out_modes[i, 0] = math.copysign(1.0, det_a)
        out_modes[i, 1] = math.copysign(1.0, b1)
        out_modes[i, 2] = math.copysign(1.0, b2)
        out_modes[i, 3] = math.copysign(1.0, b3)
    return n


@jit
def fk_all_batch(params, rhos, out_poses, out_det, out_modes, out_count):
    """:func:`fk_all` for every row of ``rhos`` (m, 3)."""
    scratch = np.empty(13)
    for i in range(rhos.shape[0]):
        out_count[i] = fk_all(params, rhos[i, 0], rhos[i, 1], rhos[i, 2], scratch,
                              out_poses[i], out_det[i], out_modes[i])


@jit
def track(params, rho, previous, out, max_iter):
    """Tracking forward kinematics from ``previous`` (the equivalent 3-RPR's tracking: the
    assembly mode, sign det A, is kept); non-finite positions are refused."""
    if not (math.isfinite(rho[0]) and math.isfinite(rho[1]) and math.isfinite(rho[2])):
        out[0] = previous[0]
        out[1] = previous[1]
        out[2] = previous[2]
        return TRACK_INVALID_LENGTHS
    scratch = np.empty(13)
    delta = rpr3_params(params, rho[0], rho[1], rho[2], scratch)
    lengths = np.empty(3)
    prev = np.empty(3)
    for i in range(3):
        lengths[i] = params[L1 + i]
        prev[i] = previous[i]
    p0 = previous[2]
    prev[2] += delta  # the 3-RPR's plate angle
    status = hanging.track(scratch, lengths, prev, out, max_iter)
    if status == TRACK_OK:
        out[2] -= delta
    else:  # the previous pose, exactly (out may be previous)
        out[2] = p0
    return status


# Map kernels (the contract is in samm.mechanisms._dispatch).
@jit
def map_prepare(params, phis):
    """Per-design table, shape (8, max(n_phi, 12)): rows 0-5 the plate offsets C_i - P at each
    phi (column j); row 6: in column i (l_i + |c_i|)^2, the squared reach of H from a point of
    rail i's stroke, in column 3 the product l_1 l_2 l_3 (omega's normalization), in column 4
    the padding of :func:`map_span`, in column 5 + i the reach l_i + |c_i| itself; row 7: each
    rail's :func:`rail` (A_ix, A_iy, d_ix, d_iy) in columns 4i to 4i + 3."""
    n = phis.shape[0]
    table = np.zeros((8, max(n, 12)))
    for k in range(n):
        o = plate_offsets(params, phis[k])
        for i in range(6):
            table[i, k] = o[i]
    size = 0.0
    for i in range(3):
        cx = params[C1_X + 2 * i]
        cy = params[C1_X + 2 * i + 1]
        r = params[L1 + i] + math.sqrt(cx * cx + cy * cy)
        table[6, i] = r * r
        table[6, 5 + i] = r
        ax = params[A1_X + 2 * i]
        ay = params[A1_X + 2 * i + 1]
        size = max(size, r + math.sqrt(ax * ax + ay * ay))
    table[6, 3] = params[L1] * params[L1 + 1] * params[L1 + 2]
    table[6, 4] = 1e-9 * (size + abs(params[RHO_MIN]) + abs(params[RHO_MAX]))
    for i in range(3):
        ax, ay, dx, dy = rail(params, i)
        table[7, 4 * i] = ax
        table[7, 4 * i + 1] = ay
        table[7, 4 * i + 2] = dx
        table[7, 4 * i + 3] = dy
    return table


@jit
def _segment_dist2(params, table, i, x, y):
    """Squared distance from (x, y) to rail i's stroke segment (the rail from the table)."""
    ax, ay, dx, dy = _table_rail(table, i)
    t = (x - ax) * dx + (y - ay) * dy
    t = min(max(t, params[RHO_MIN]), params[RHO_MAX])
    ex = x - ax - t * dx
    ey = y - ay - t * dy
    return ex * ex + ey * ey


@jit
def map_reject(params, table, x, y):
    """True if H is farther than l_i + |c_i| from some rail i's stroke."""
    return (_segment_dist2(params, table, 0, x, y) > table[6, 0]
            or _segment_dist2(params, table, 1, x, y) > table[6, 1]
            or _segment_dist2(params, table, 2, x, y) > table[6, 2])


@jit
def map_box(params):
    """The intersection of the boxes of the three capsules (rail i's stroke segment widened by
    l_i + |c_i|): it holds every reachable handle position of any geometry."""
    x0 = -math.inf
    x1 = math.inf
    y0 = -math.inf
    y1 = math.inf
    for i in range(3):
        ax, ay, dx, dy = rail(params, i)
        cx = params[C1_X + 2 * i]
        cy = params[C1_X + 2 * i + 1]
        r = params[L1 + i] + math.sqrt(cx * cx + cy * cy)
        px = ax + params[RHO_MIN] * dx
        py = ay + params[RHO_MIN] * dy
        qx = ax + params[RHO_MAX] * dx
        qy = ay + params[RHO_MAX] * dy
        x0 = max(x0, min(px, qx) - r)
        x1 = min(x1, max(px, qx) + r)
        y0 = max(y0, min(py, qy) - r)
        y1 = min(y1, max(py, qy) + r)
    return x0, x1, y0, y1


@jit
def _chord(lo, hi, a, b):
    """The union of intervals [lo, hi] and [a, b] (an empty one has lo > hi)."""
    if a > b:
        return lo, hi
    if lo > hi:
        return a, b
    return min(lo, a), max(hi, b)


@jit
def map_span(params, table, y):
    """(x_lo, x_hi) on the row at height y: the intersection of the three capsules' chords (a
    capsule is the points within r_i = l_i + |c_i| of rail i's stroke segment PQ, the disc at
    P, the disc at Q and the band between them; it is convex, so its chord is the union of
    theirs), widened by 1e-9 of the mechanism's size (``table[6, 4]``) so that rounding never
    drops a location that :func:`map_reject` keeps."""
    pad = table[6, 4]
    length = params[RHO_MAX] - params[RHO_MIN]
    lo_x = -math.inf
    hi_x = math.inf
    for i in range(3):
        r = table[6, 5 + i]
        ax, ay, dx, dy = _table_rail(table, i)
        px = ax + params[RHO_MIN] * dx
        py = ay + params[RHO_MIN] * dy
        lo = 1.0
        hi = 0.0
        for e in range(2):  # the end discs
            cx = px + e * length * dx
            cy = py + e * length * dy
            h2 = r * r - (y - cy) * (y - cy)
            if h2 >= 0.0:
                h = math.sqrt(h2)
                lo, hi = _chord(lo, hi, cx - h, cx + h)
        # the band: 0 <= (X - P) . d <= length and |(X - P) x d| <= r, both linear in x
        ey = y - py
        b_lo = -math.inf
        b_hi = math.inf
        if dx != 0.0:
            u0 = (0.0 - ey * dy) / dx
            u1 = (length - ey * dy) / dx
            b_lo = max(b_lo, min(u0, u1))
            b_hi = min(b_hi, max(u0, u1))
        elif not (0.0 <= ey * dy <= length):
            b_lo = 1.0
            b_hi = 0.0
        if dy != 0.0:
            v0 = (ey * dx - r) / dy
            v1 = (ey * dx + r) / dy
            b_lo = max(b_lo, min(v0, v1))
            b_hi = min(b_hi, max(v0, v1))
        elif not (abs(ey * dx) <= r):
            b_lo = 1.0
            b_hi = 0.0
        lo, hi = _chord(lo, hi, px + b_lo, px + b_hi)
        if lo > hi:
            return 1.0, 0.0
        lo_x = max(lo_x, lo - pad)
        hi_x = min(hi_x, hi + pad)
    return lo_x, hi_x


@jit
def map_grid(params):
    """(0, 0, L): the grid is centred on the base frame's origin, L the farthest side of
    :func:`map_box` (which holds every reachable handle position, whatever the geometry)."""
    x0, x1, y0, y1 = map_box(params)
    if x1 < x0 or y1 < y0:
        return 0.0, 0.0, 0.0
    return 0.0, 0.0, max(abs(x0), abs(x1), abs(y0), abs(y1))


@jit
def map_point(params, table, k, x, y, phi):
    """(usable, omega) at pose (x, y, phis[k]): every slider within its stroke in the working
    mode, the assembly mode, the type-1 margin. The manipulability ``omega = det Â det B̂ =
    det A b_1 b_2 b_3 / l^6`` (each row of A and B divided by l: Â's rows ``(ŵ_i, o_i x
    ŵ_i)`` with unit distal directions, ``B̂_ii = ŵ_i . d_i``), a length, 0 at both
    singularity types (method.md §2.11); with legs l_i the rows are divided by l_i, so
    ``omega = det A b_1 b_2 b_3 / (l_1 l_2 l_3)^2`` (``table[6, 3]`` the product)."""
    r = _pose(params, table, x, y, table[0, k], table[1, k], table[2, k], table[3, k],
              table[4, k], table[5, k])
    if not _usable(params, r):
        return False, 0.0
    l3 = table[6, 3]
    return True, r[1] * r[2] / (l3 * l3)


@jit
def map_omega_all(params, table, k0, n, x, y, out):
    """omega at (x, y, phis[k]) into ``out[k]`` for k0 <= k < n; whether all were usable."""
    good = True
    for k in range(k0, n):
        ok, w = map_point(params, table, k, x, y, 0.0)
        out[k] = w
        good = good and ok
    return good


# Layer kernels.
@jit
def layer_conditioning_prepare(params, args, consts):
    """``consts[0] = 1 / L``: L is ``args[0]`` when positive, else max_i |c_i|
    (:func:`plate_rho`; R_p for the symmetric plate)."""
    consts[0] = 1.0 / (args[0] if args[0] > 0.0 else plate_rho(params))
    return True


@jit
def layer_conditioning(params, table, consts, k, x, y, phi):
    """1/kappa of J = B^-1 A (``qdot = J xdot``) with its phi column divided by L: rows
    ``(w_i, (o_i x w_i) / L) / b_i``; NaN where a leg cannot reach, 0 where some b_i = 0."""
    r = _pose(params, table, x, y, table[0, k], table[1, k], table[2, k], table[3, k],
              table[4, k], table[5, k])
    b1 = r[12]
    b2 = r[13]
    b3 = r[14]
    if not r[0]:
        return math.nan
    if b1 == 0.0 or b2 == 0.0 or b3 == 0.0:
        return 0.0
    inv_l = consts[0]
    return inverse_condition_3x3(r[3] / b1, r[4] / b1, r[5] * inv_l / b1,
                                 r[6] / b2, r[7] / b2, r[8] * inv_l / b2,
                                 r[9] / b3, r[10] / b3, r[11] * inv_l / b3)


@jit
def layer_force_prepare(params, args, consts):
    """``consts[:4]`` from the actuators' limits ``args[:3]``: the largest limit and each
    actuator's weight (:func:`samm.mechanisms._limits.limit_weights3`)."""
    return limit_weights3(args, consts)


@jit
def layer_force(params, table, consts, k, x, y, phi):
    """The isotropic force: with ``tau = J^-T w = B A^-T w``, ``limit |det A| / max_i |b_i|
    ||(a_j x a_k)_xy||`` (as the 3-RRR's); NaN where a leg cannot reach."""
    r = _pose(params, table, x, y, table[0, k], table[1, k], table[2, k], table[3, k],
              table[4, k], table[5, k])
    if not r[0]:
        return math.nan
    w1x, w1y, m1 = r[3], r[4], r[5]
    w2x, w2y, m2 = r[6], r[7], r[8]
    w3x, w3y, m3 = r[9], r[10], r[11]
    e1 = w2y * m3 - m2 * w3y
    f1 = m2 * w3x - w2x * m3
    e2 = w3y * m1 - m3 * w1y
    f2 = m3 * w1x - w3x * m1
    e3 = w1y * m2 - m1 * w2y
    f3 = m1 * w2x - w1x * m2
    g = max(consts[1] * (r[12] * r[12] * (e1 * e1 + f1 * f1)),
            consts[2] * (r[13] * r[13] * (e2 * e2 + f2 * f2)),
            consts[3] * (r[14] * r[14] * (e3 * e3 + f3 * f3)))
    if g == 0.0:
        return math.inf
    return consts[0] * abs(r[1]) / math.sqrt(g)


# ---- torque and wrench layers (issue 15): the 3-RRR's rows (its _pose returns the same) -------
@jit
def layer_torque_prepare(params, args, consts):
    """The ``torque`` layer's constants: :func:`layer_force_prepare`'s."""
    return limit_weights3(args, consts)


@jit
def layer_torque(params, table, consts, k, x, y, phi):
    """The isotropic torque ``min_i c_i / |(J^-T)[i, 2]|`` with ``tau = J^-T w = B A^-T w``
    (:func:`samm.mechanisms._planar._kernels.torque_rows`); NaN where a leg cannot reach."""
    r = _pose(params, table, x, y, table[0, k], table[1, k], table[2, k], table[3, k],
              table[4, k], table[5, k])
    if not r[0]:
        return math.nan
    return torque_rows(r, consts)


@jit
def layer_wrench_prepare(params, args, consts):
    """The ``wrench`` layer's constants, as the 3-RPR's (limits, F, M)."""
    return wrench_prepare3(params, args, consts)


@jit
def layer_wrench(params, table, consts, k, x, y, phi):
    """The wrench margin ``min_i c_i / (F ||(J^-T)[i, :2]|| + M |(J^-T)[i, 2]|)``
    (:func:`samm.mechanisms._planar._kernels.wrench_rows`); NaN where a leg cannot reach."""
    r = _pose(params, table, x, y, table[0, k], table[1, k], table[2, k], table[3, k],
              table[4, k], table[5, k])
    if not r[0]:
        return math.nan
    return wrench_rows(r, consts)
