"""Numba kernels of the planar 3-RRR mechanism in general geometry.

Parameters (see :attr:`samm.mechanisms.rrr3.Rrr3.params` and :data:`PARAMS`): the base joints
A_i (the motors' axes), the plate joints c_i in the plate frame (the handle P at its origin),
each leg's proximal and distal lengths l1_i, l2_i, the working mode (the sign s_i of each leg's
b_i), the assembly mode (the sign of det A) and the type-2 margin t, then the motor limits
(lo_i, width_i) (a width > 2 pi: the motor is free) and ``motor_limited`` (1 when some motor
has limits, so the unlimited maps skip the check). Plate joints ``C_i = P + R(phi) c_i``; the
elbows ``B_i = A_i + l1_i u(q_i)``, ``|C_i - B_i| = l2_i``. The symmetric design (base and plate
joints on circles at a = 210, 330, 90 degrees) is the special case its class expands.
See :mod:`samm.mechanisms.rrr3` for the model and :mod:`samm.mechanisms._dispatch` for the map
kernels' contract. Kernels validate nothing.
"""

from __future__ import annotations

import math

import numpy as np

from ..._jit import jit
from .._limits import limit_weights3
from .._linalg import inverse_condition_3x3
from .._planar._kernels import det3, motor_ok, torque_rows, wrench_prepare3, wrench_rows
from ..rpr3 import hanging
from ._params import (  # the layout and codes, also read without the kernels
    A1X,
    C1X,
    C1Y,
    C2X,
    C2Y,
    C3X,
    C3Y,
    L1A,
    L2A,
    MOTOR_LIMITED,
    Q1_LO,
    Q1_WIDTH,
    Q2_LO,
    Q2_WIDTH,
    Q3_LO,
    Q3_WIDTH,
    S1,
    S2,
    S3,
    SA,
    T2,
    TRACK_INVALID_LENGTHS,
)


@jit(inline="always")
def _leg(vx, vy, l1, l2, s):
    """One leg reaching ``v = C - A`` in working mode s: (ok, wx, wy, b).

    With r^2 = |v|^2, m = (l1^2 + r^2 - l2^2) / (2 l1) and h = s sqrt(r^2 - m^2), the elbow is
    ``B - A = (l1 / r^2) (m v + h (v_y, -v_x))``, the distal link ``w = C - B = v - (B - A)`` and
    ``b = (B - A) x w = l1 h``: one square root, no trigonometry.
    """
    r2 = vx * vx + vy * vy
    m = (l1 * l1 + r2 - l2 * l2) / (2.0 * l1)
    h2 = r2 - m * m
    if not (h2 >= 0.0) or r2 == 0.0:
        return False, 0.0, 0.0, 0.0
    h = s * math.sqrt(h2)
    k = l1 / r2
    ex = k * (m * vx + h * vy)
    ey = k * (m * vy - h * vx)
    return True, vx - ex, vy - ey, l1 * h


@jit(inline="always")
def _pose(params, x, y, o1x, o1y, o2x, o2y, o3x, o3y):
    """The implicit model at handle (x, y) with plate offsets o_i = C_i - P, in the design's
    working mode: (ok, det A, det B, rows of A (w_i, o_i x w_i), b_i). ``ok`` is False where a
    leg cannot reach; the assembly mode and the type-2 margin are not checked here."""
    ok1, w1x, w1y, b1 = _leg(x + o1x - params[A1X], y + o1y - params[A1X + 1], params[L1A],
                             params[L2A], params[S1])
    ok2, w2x, w2y, b2 = _leg(x + o2x - params[A1X + 2], y + o2y - params[A1X + 3],
                             params[L1A + 1], params[L2A + 1], params[S2])
    ok3, w3x, w3y, b3 = _leg(x + o3x - params[A1X + 4], y + o3y - params[A1X + 5],
                             params[L1A + 2], params[L2A + 2], params[S3])
    m1 = o1x * w1y - o1y * w1x
    m2 = o2x * w2y - o2y * w2x
    m3 = o3x * w3y - o3y * w3x
    det_a = det3(w1x, w1y, m1, w2x, w2y, m2, w3x, w3y, m3)
    return (ok1 and ok2 and ok3, det_a, b1 * b2 * b3, w1x, w1y, m1, w2x, w2y, m2, w3x, w3y, m3,
            b1, b2, b3)


@jit(inline="always")
def _motors_ok(params, x, y, o1x, o1y, o2x, o2y, o3x, o3y, r):
    """Whether every motor angle of a pose's ``_pose`` result ``r`` lies in its range: the
    proximal link ``B_i - A_i = (C_i - A_i) - w_i`` of leg i, its angle modulo a full turn."""
    return (motor_ok(x + o1x - params[A1X] - r[3], y + o1y - params[A1X + 1] - r[4],
                      params[Q1_LO], params[Q1_WIDTH])
            and motor_ok(x + o2x - params[A1X + 2] - r[6], y + o2y - params[A1X + 3] - r[7],
                          params[Q2_LO], params[Q2_WIDTH])
            and motor_ok(x + o3x - params[A1X + 4] - r[9], y + o3y - params[A1X + 5] - r[10],
                          params[Q3_LO], params[Q3_WIDTH]))


@jit(inline="always")
def _scaled_leg(vx, vy, c, f, s):
    """One leg reaching ``v = C - A`` in working mode s, without a division: (ok, 2|v|^2 w_x,
    2|v|^2 w_y, g = 2 b, |v|^2).

    With mm = l1^2 + |v|^2 - l2^2 (``c = l1^2 - l2^2``) and g = s sqrt(4 l1^2 |v|^2 - mm^2)
    (``f = 4 l1^2``), :func:`_leg`'s distal link is ``w = ((2|v|^2 - mm) v - g (v_y, -v_x)) /
    (2|v|^2)`` and its b = l1 h = g / 2.
    """
    r2 = vx * vx + vy * vy
    mm = c + r2
    g2 = f * r2 - mm * mm
    ok = (g2 >= 0.0) & (r2 != 0.0)
    g = s * math.sqrt(max(g2, 0.0))
    a = 2.0 * r2 - mm
    return ok, a * vx - g * vy, a * vy + g * vx, g, r2


@jit(inline="always")
def plate_rho(params):
    """rho = max_i |c_i|, the plate joints' largest distance from the handle (R_p for the
    symmetric plate): the type-2 margin's moment unit."""
    return max(math.hypot(params[C1X], params[C1Y]), math.hypot(params[C2X], params[C2Y]),
               math.hypot(params[C3X], params[C3Y]))


@jit(inline="always")
def _omega_constants(params, rho):
    """:func:`_omega`'s per-design constants, read once (a loop that stores into an array
    would reload them from ``params`` at every pose, and not vectorize): (A_1, A_2, A_3 as six
    numbers, l1_i^2 - l2_i^2 and 4 l1_i^2 for each leg, t (l2_1 l2_2 l2_3) rho,
    1 / (64 l1_1 l1_2 l1_3 (l2_1 l2_2 l2_3)^2), s_1, s_2, s_3, s_A); ``rho`` is
    :func:`plate_rho`."""
    l1a = params[L1A]
    l1b = params[L1A + 1]
    l1c = params[L1A + 2]
    l2a = params[L2A]
    l2b = params[L2A + 1]
    l2c = params[L2A + 2]
    p2 = l2a * l2b * l2c
    return (params[A1X], params[A1X + 1], params[A1X + 2], params[A1X + 3], params[A1X + 4],
            params[A1X + 5], l1a * l1a - l2a * l2a, l1b * l1b - l2b * l2b,
            l1c * l1c - l2c * l2c, 4.0 * l1a * l1a, 4.0 * l1b * l1b, 4.0 * l1c * l1c,
            params[T2] * p2 * rho, 1.0 / (64.0 * (l1a * l1b * l1c) * (p2 * p2)), params[S1],
            params[S2], params[S3], params[SA])


@jit(inline="always")
def _omega(consts, x, y, o1x, o1y, o2x, o2y, o3x, o3y):
    """(usable but for the motor limits, omega) at handle (x, y) with plate offsets o_i, with
    one division and no branch (so that a loop of it vectorizes).

    The manipulability (method.md §2.11) is ``omega = det Â det B̂`` with row i of A and B
    divided by l2_i (Â's rows ``(ŵ_i, o_i x ŵ_i)``, ŵ_i the unit distal directions) and B̂'s
    by l1_i too (``B̂_ii = b_i / (l1_i l2_i) = sin`` of the elbow angle): ``omega = det A b_1
    b_2 b_3 / (l1_1 l1_2 l1_3 (l2_1 l2_2 l2_3)^2)``, a length, 0 at both singularity types
    (``det A b_1 b_2 b_3 / (l1^3 l2^6)`` with equal legs). Each row of A is linear in its w_i,
    so with the rows scaled by 2|v_i|^2 (:func:`_scaled_leg`) det A = det Ã / (8 r_1 r_2 r_3),
    r_i = |v_i|^2, and b_1 b_2 b_3 = g_1 g_2 g_3 / 8: omega = det Ã g_1 g_2 g_3 / (64 l1_1 l1_2
    l1_3 (l2_1 l2_2 l2_3)^2 r_1 r_2 r_3), and the assembly mode with the type-2 margin, s_A
    det A >= t l2_1 l2_2 l2_3 rho (and > 0; rho = max_i |c_i|, R_p for the symmetric plate),
    reads s_A det Ã >= 8 r_1 r_2 r_3 t l2_1 l2_2 l2_3 rho (and > 0).
    """
    (a1x, a1y, a2x, a2y, a3x, a3y, c1, c2, c3, f1, f2, f3, margin, k, s1, s2, s3,
     sa) = consts
    ok1, w1x, w1y, g1, r1 = _scaled_leg(x + o1x - a1x, y + o1y - a1y, c1, f1, s1)
    ok2, w2x, w2y, g2, r2 = _scaled_leg(x + o2x - a2x, y + o2y - a2y, c2, f2, s2)
    ok3, w3x, w3y, g3, r3 = _scaled_leg(x + o3x - a3x, y + o3y - a3y, c3, f3, s3)
    det_a = det3(w1x, w1y, o1x * w1y - o1y * w1x, w2x, w2y, o2x * w2y - o2y * w2x,
                       w3x, w3y, o3x * w3y - o3y * w3x)
    rrr = r1 * r2 * r3
    v = sa * det_a
    lim = 8.0 * rrr * margin
    ok = ok1 & ok2 & ok3 & (v > 0.0) & (v >= lim)
    return ok, det_a * (g1 * g2 * g3) * k / rrr


@jit
def plate_offsets(params, phi):
    """C_i - P = R(phi) c_i for i = 1, 2, 3 at plate angle phi: (o1x, o1y, o2x, o2y, o3x,
    o3y)."""
    c = math.cos(phi)
    s = math.sin(phi)
    return (c * params[C1X] - s * params[C1Y], s * params[C1X] + c * params[C1Y],
            c * params[C2X] - s * params[C2Y], s * params[C2X] + c * params[C2Y],
            c * params[C3X] - s * params[C3Y], s * params[C3X] + c * params[C3Y])


@jit(inline="always")
def _usable_omega(params, rho, x, y, o1x, o1y, o2x, o2y, o3x, o3y):
    """(usable, omega) at handle (x, y) with plate offsets o_i: :func:`_omega`, then, for a
    design with motor limits, every motor's angle within its range."""
    ok, w = _omega(_omega_constants(params, rho), x, y, o1x, o1y, o2x, o2y, o3x, o3y)
    if not ok:
        return False, 0.0
    if params[MOTOR_LIMITED] != 0.0 and not _motors_ok(
            params, x, y, o1x, o1y, o2x, o2y, o3x, o3y,
            _pose(params, x, y, o1x, o1y, o2x, o2y, o3x, o3y)):
        return False, 0.0
    return True, w


@jit
def det_j_point(params, x, y, phi):
    """(ok, omega) at pose (x, y, phi) in the design's modes (:func:`_omega`: the mapped
    manipulability, the ``det_j`` layer); ok is False where a leg cannot reach, the pose is
    not in the assembly mode beyond the type-2 margin or a motor is beyond its limits."""
    o1x, o1y, o2x, o2y, o3x, o3y = plate_offsets(params, phi)
    return _usable_omega(params, plate_rho(params), x, y, o1x, o1y, o2x, o2y, o3x, o3y)


# --------------------------------------------------------------------------------------------
# Forward kinematics and tracking: with the motor angles given, the elbows B_i are fixed and the
# plate hangs from them by the distal links l2_i -- a 3-RPR with base joints B_i and legs l2_i.
# Its polynomial forward kinematics (samm.mechanisms.rpr3.hanging.fk_all) gives every real
# assembly mode, each verified there by inverse kinematics. The 3-RPR's plate is
# A = H - e u(phi' + alpha), B = A + h2 u(phi'), C = A + h1 u(phi' + beta) with H the handle:
# with delta the angle of c_2 - c_1, h2 = |c_2 - c_1|, h1 = |c_3 - c_1|, beta = angle(c_3 -
# c_1) - delta, e = |c_1|, alpha = angle(-c_1) - delta, its A, B, C are C_1, C_2, C_3 and its
# angle phi' = phi + delta (delta = 0 for the symmetric plate).
# --------------------------------------------------------------------------------------------
@jit
def plate_delta(params):
    """delta, the angle of c_2 - c_1 in the plate frame (the 3-RPR's phi' = phi + delta)."""
    return math.atan2(params[C2Y] - params[C1Y], params[C2X] - params[C1X])


@jit
def rpr3_params(params, q1, q2, q3, out):
    """The equivalent 3-RPR's parameter vector (13) for motor angles q into ``out``; returns
    delta (:func:`plate_delta`)."""
    out[0] = params[A1X] + params[L1A] * math.cos(q1)
    out[1] = params[A1X + 1] + params[L1A] * math.sin(q1)
    out[2] = params[A1X + 2] + params[L1A + 1] * math.cos(q2)
    out[3] = params[A1X + 3] + params[L1A + 1] * math.sin(q2)
    out[4] = params[A1X + 4] + params[L1A + 2] * math.cos(q3)
    out[5] = params[A1X + 5] + params[L1A + 2] * math.sin(q3)
    delta = plate_delta(params)
    out[6] = math.hypot(params[C3X] - params[C1X], params[C3Y] - params[C1Y])  # h1
    out[7] = math.hypot(params[C2X] - params[C1X], params[C2Y] - params[C1Y])  # h2
    out[8] = math.atan2(params[C3Y] - params[C1Y], params[C3X] - params[C1X]) - delta  # beta
    out[9] = math.hypot(params[C1X], params[C1Y])  # e = |c_1|
    out[10] = math.atan2(-params[C1Y], -params[C1X]) - delta  # alpha
    out[11] = 0.5 * min(params[L2A], params[L2A + 1], params[L2A + 2])
    out[12] = 2.0 * max(params[L2A], params[L2A + 1], params[L2A + 2])
    return delta


@jit(inline="always")
def _leg_at(params, i, q, x, y, ox, oy):
    """(w_x, w_y, o x w, b) of leg i at motor angle q and handle (x, y), plate offset o."""
    ex = params[L1A + i] * math.cos(q)
    ey = params[L1A + i] * math.sin(q)
    wx = x + ox - params[A1X + 2 * i] - ex
    wy = y + oy - params[A1X + 2 * i + 1] - ey
    return wx, wy, ox * wy - oy * wx, ex * wy - ey * wx


@jit
def modes_at(params, q1, q2, q3, x, y, phi):
    """(det A, b1, b2, b3) at pose (x, y, phi) with motor angles q (any modes)."""
    o1x, o1y, o2x, o2y, o3x, o3y = plate_offsets(params, phi)
    w1x, w1y, m1, b1 = _leg_at(params, 0, q1, x, y, o1x, o1y)
    w2x, w2y, m2, b2 = _leg_at(params, 1, q2, x, y, o2x, o2y)
    w3x, w3y, m3, b3 = _leg_at(params, 2, q3, x, y, o3x, o3y)
    return det3(w1x, w1y, m1, w2x, w2y, m2, w3x, w3y, m3), b1, b2, b3


@jit
def fk_all(params, q1, q2, q3, scratch, out_poses, out_det, out_modes):
    """Every real assembly mode of motor angles (q1, q2, q3).

    Writes up to six poses (x, y, phi) into ``out_poses`` (6, 3), sorted by phi, their
    det J = det B / det A into ``out_det`` (6,) and (sign det A, sign b_1, sign b_2, sign b_3)
    into ``out_modes`` (6, 4); ``scratch`` has length 13. Returns the number of poses, -1 for a
    continuum (an architecture singularity of the equivalent 3-RPR). The 3-RPR's angles phi'
    become phi = phi' - delta, wrapped to (-pi, pi] (no change when delta = 0); sorted by
    the 3-RPR's phi', so re-sorted by phi where delta != 0 (the caller,
    :func:`samm.mechanisms.rrr3.forward_kinematics_batch`).
    """
    delta = rpr3_params(params, q1, q2, q3, scratch)
    n = hanging.fk_all(scratch, params[L2A], params[L2A + 1], params[L2A + 2], out_poses,
                       out_det)
    for i in range(max(n, 0)):
        phi = out_poses[i, 2] - delta
        if phi > math.pi:
            phi -= 2.0 * math.pi
        elif phi <= -math.pi:
            phi += 2.0 * math.pi
        out_poses[i, 2] = phi
    for i in range(max(n, 0)):
        det_a, b1, b2, b3 = modes_at(params, q1, q2, q3, out_poses[i, 0], out_poses[i, 1],
                                     out_poses[i, 2])
        out_det[i] = b1 * b2 * b3 / det_a
        out_modes[i, 0] = math.copysign(1.0, det_a)
        out_modes[i, 1] = math.copysign(1.0, b1)
        out_modes[i, 2] = math.copysign(1.0, b2)
        out_modes[i, 3] = math.copysign(1.0, b3)
    return n


@jit
def fk_all_batch(params, qs, out_poses, out_det, out_modes, out_count):
    """:func:`fk_all` for every row of ``qs`` (m, 3); outputs (m, 6, 3), (m, 6), (m, 6, 4),
    (m,)."""
    scratch = np.empty(13)
    for i in range(qs.shape[0]):
        out_count[i] = fk_all(params, qs[i, 0], qs[i, 1], qs[i, 2], scratch, out_poses[i],
                              out_det[i], out_modes[i])


@jit
def track(params, q, previous, out, max_iter):
    """Tracking forward kinematics: the pose of motor angles ``q`` (3,) nearest ``previous``.

    Newton's method on the three loop closures from ``previous`` (the equivalent 3-RPR's
    :func:`samm.mechanisms.rpr3.hanging.track`, its angle phi' = phi + delta); a change of the
    sign of det A (the assembly mode) is refused (``TRACK_MODE_CHANGE``), as are non-finite
    angles (``TRACK_INVALID_LENGTHS``). Writes the pose (or ``previous`` on failure) into
    ``out``.
    """
    if not (math.isfinite(q[0]) and math.isfinite(q[1]) and math.isfinite(q[2])):
        out[0] = previous[0]
        out[1] = previous[1]
        out[2] = previous[2]
        return TRACK_INVALID_LENGTHS
    scratch = np.empty(13)
    delta = rpr3_params(params, q[0], q[1], q[2], scratch)
    lengths = np.empty(3)
    lengths[0] = params[L2A]
    lengths[1] = params[L2A + 1]
    lengths[2] = params[L2A + 2]
    prev = np.empty(3)
    prev[0] = previous[0]
    prev[1] = previous[1]
    prev[2] = previous[2] + delta
    status = hanging.track(scratch, lengths, prev, out, max_iter)
    out[2] = out[2] - delta
    if status != 0:
        out[2] = previous[2]
    return status


# --------------------------------------------------------------------------------------------
# Map kernels (the contract is in samm.mechanisms._dispatch).
# --------------------------------------------------------------------------------------------
@jit
def map_prepare(params, phis):
    """Per-design table, shape (8, max(n_phi, 6)): rows 0-5 the plate offsets C_i - P at each
    phi (column j); row 6 the squared reach bounds of |H - A_i| for each leg i (columns 2 i,
    2 i + 1), ((l1_i + l2_i + |c_i|)^2, max(|l1_i - l2_i| - |c_i|, 0)^2); row 7 column 0
    rho = max_i |c_i| (:func:`plate_rho`)."""
    n = phis.shape[0]
    table = np.zeros((8, max(n, 6)))
    for k in range(n):
        o = plate_offsets(params, phis[k])
        for i in range(6):
            table[i, k] = o[i]
    for i in range(3):
        ci = math.hypot(params[C1X + 2 * i], params[C1X + 2 * i + 1])
        l1 = params[L1A + i]
        l2 = params[L2A + i]
        table[6, 2 * i] = (l1 + l2 + ci) ** 2
        table[6, 2 * i + 1] = max(abs(l1 - l2) - ci, 0.0) ** 2
    table[7, 0] = plate_rho(params)
    return table


@jit
def map_reject(params, table, x, y):
    """True if some leg cannot reach (x, y) at any plate angle: |H - A_i| outside
    [|l1_i - l2_i| - |c_i|, l1_i + l2_i + |c_i|]."""
    for i in range(3):
        dx = x - params[A1X + 2 * i]
        dy = y - params[A1X + 2 * i + 1]
        d2 = dx * dx + dy * dy
        if d2 > table[6, 2 * i] or d2 < table[6, 2 * i + 1]:
            return True
    return False


@jit
def map_span(params, table, y):
    """(x_lo, x_hi) on the row at height y: the chords of the reach discs about A_i."""
    lo_x = -math.inf
    hi_x = math.inf
    for i in range(3):
        dy = y - params[A1X + 2 * i + 1]
        h2 = table[6, 2 * i] - dy * dy
        if h2 < 0.0:
            return 1.0, 0.0
        h = math.sqrt(h2)
        lo_x = max(lo_x, params[A1X + 2 * i] - h)
        hi_x = min(hi_x, params[A1X + 2 * i] + h)
    return lo_x, hi_x


@jit
def map_box(params):
    """The intersection of the reach discs' bounding boxes (empty when x_min > x_max): disc i
    about A_i of radius l1_i + l2_i + |c_i|."""
    x0 = -math.inf
    x1 = math.inf
    y0 = -math.inf
    y1 = math.inf
    for i in range(3):
        r = params[L1A + i] + params[L2A + i] + math.hypot(params[C1X + 2 * i],
                                                           params[C1X + 2 * i + 1])
        ax = params[A1X + 2 * i]
        ay = params[A1X + 2 * i + 1]
        x0 = max(x0, ax - r)
        x1 = min(x1, ax + r)
        y0 = max(y0, ay - r)
        y1 = min(y1, ay + r)
    return x0, x1, y0, y1


@jit
def map_grid(params):
    """(0, 0, L): the grid is centred on the base frame's origin, L the farthest side of
    :func:`map_box` from it (so the square covers every reachable handle position of any
    geometry; the symmetric base's centre is the origin)."""
    x0, x1, y0, y1 = map_box(params)
    if x1 < x0 or y1 < y0:
        return 0.0, 0.0, 0.0
    return 0.0, 0.0, max(abs(x0), abs(x1), abs(y0), abs(y1))


@jit
def map_point(params, table, k, x, y, phi):
    """(usable, omega) at pose (x, y, phis[k]): every leg reaches in its working mode, the
    pose is in the design's assembly mode beyond the type-2 margin and every motor within its
    limits; omega = det A b_1 b_2 b_3 / (l1_1 l1_2 l1_3 (l2_1 l2_2 l2_3)^2) (:func:`_omega`)."""
    return _usable_omega(params, table[7, 0], x, y, table[0, k], table[1, k], table[2, k],
                         table[3, k], table[4, k], table[5, k])


@jit
def map_omega_all(params, table, k0, n, x, y, out):
    """omega at (x, y, phis[k]) into ``out[k]`` for k0 <= k < n, with no early exit and no
    branch (the loop vectorizes; :func:`map_point`'s arithmetic, :func:`_omega`, so both give
    the same bits where usable); whether every pose was usable. With motor limits, the poses
    go through :func:`map_point` one by one (the limits need each motor's angle)."""
    if params[MOTOR_LIMITED] != 0.0:
        every = True
        for k in range(k0, n):
            ok, w = map_point(params, table, k, x, y, 0.0)
            out[k] = w
            every &= ok
        return every
    consts = _omega_constants(params, table[7, 0])
    bad = 0
    for k in range(k0, n):
        ok, w = _omega(consts, x, y, table[0, k], table[1, k], table[2, k],
                       table[3, k], table[4, k], table[5, k])
        bad += not ok
        out[k] = w
    return bad == 0


# --------------------------------------------------------------------------------------------
# Layer kernels (the contract is in samm.mechanisms._dispatch; the layers in samm.maps.layers).
# --------------------------------------------------------------------------------------------
@jit
def characteristic_length(params):
    """The default characteristic length: the rms distance ``sqrt(mean_i |c_i|^2)`` from the
    handle to the plate joints (the 3-RPR's definition; R_p for the symmetric plate)."""
    return math.sqrt((params[C1X] * params[C1X] + params[C1Y] * params[C1Y]
                      + params[C2X] * params[C2X] + params[C2Y] * params[C2Y]
                      + params[C3X] * params[C3X] + params[C3Y] * params[C3Y]) / 3.0)


@jit
def layer_conditioning_prepare(params, args, consts):
    """``consts[0] = 1 / L``: L is ``args[0]`` when positive, else :func:`characteristic_length`."""
    length = args[0] if args[0] > 0.0 else characteristic_length(params)
    consts[0] = 1.0 / length
    return True


@jit
def layer_conditioning(params, table, consts, k, x, y, phi):
    """1/kappa of the inverse Jacobian ``B^-1 A`` with its phi column divided by L
    (``consts[0] = 1/L``): kappa of a matrix is that of its inverse, so this is 1/kappa of
    ``diag(1, 1, L) J``. Rows ``(w_i, (o_i x w_i) / L) / b_i``; NaN where a leg cannot reach,
    0 at a type-1 singularity (some b_i = 0)."""
    r = _pose(params, x, y, table[0, k], table[1, k], table[2, k], table[3, k], table[4, k],
              table[5, k])
    if not r[0]:
        return math.nan
    b1 = r[12]
    b2 = r[13]
    b3 = r[14]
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
    """The isotropic force at (x, y, phis[k]): the largest |f| the motors hold in
    every direction with zero moment, motor i within +-c_i (``consts[0]`` the largest limit,
    ``consts[1:4]`` the weights (c_max / c_i)^2: :func:`layer_force_prepare`).

    ``tau = J^T (f, 0)`` with ``J = A^-1 B``: tau_i = b_i (adj A)[:2, i] . f / det A, and column
    i of adj A is the cross product ``a_j x a_k`` of the other two rows of A (i, j, k cyclic),
    so the isotropic force is ``limit |det A| / max_i |b_i| ||(a_j x a_k)_xy||``. NaN where a
    leg cannot reach.
    """
    r = _pose(params, x, y, table[0, k], table[1, k], table[2, k], table[3, k], table[4, k],
              table[5, k])
    if not r[0]:
        return math.nan
    w1x, w1y, m1 = r[3], r[4], r[5]
    w2x, w2y, m2 = r[6], r[7], r[8]
    w3x, w3y, m3 = r[9], r[10], r[11]
    # (x, y) components of a2 x a3, a3 x a1, a1 x a2.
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


# ---- torque and wrench layers (issue 15) ------------------------------------------------------
@jit
def layer_torque_prepare(params, args, consts):
    """The ``torque`` layer's constants: :func:`layer_force_prepare`'s (the largest limit and
    the weights (c_max / c_i)^2 in ``consts[:4]``)."""
    return limit_weights3(args, consts)


@jit
def layer_torque(params, table, consts, k, x, y, phi):
    """The isotropic torque at (x, y, phis[k]): the largest |m| about P the motors (each
    within +-c_i) render in either sense with zero force, ``min_i c_i / |(J^T)[i, 2]|`` with
    ``tau = J^T w``; NaN where a leg cannot reach."""
    r = _pose(params, x, y, table[0, k], table[1, k], table[2, k], table[3, k], table[4, k],
              table[5, k])
    if not r[0]:
        return math.nan
    return torque_rows(r, consts)


@jit
def layer_wrench_prepare(params, args, consts):
    """The ``wrench`` layer's constants, as the 3-RPR's
    (:func:`samm.mechanisms._planar._kernels.wrench_prepare3`): the motors' limits
    ``args[:3]`` into ``consts[:3]``, the required force F and torque M (``args[4]``,
    ``args[5]``) into ``consts[4]``, ``consts[5]``."""
    return wrench_prepare3(params, args, consts)


@jit
def layer_wrench(params, table, consts, k, x, y, phi):
    """The wrench margin at (x, y, phis[k]): the largest s such that every wrench of
    ``s {(f, m) : |f| <= F, |m| <= M}`` is rendered with motor i within +-c_i (feasible where
    s >= 1); NaN where a leg cannot reach."""
    r = _pose(params, x, y, table[0, k], table[1, k], table[2, k], table[3, k], table[4, k],
              table[5, k])
    if not r[0]:
        return math.nan
    return wrench_rows(r, consts)
