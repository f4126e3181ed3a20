"""Numba kernels of the symmetric planar 3-RRR mechanism.

Parameters (see :attr:`samm.mechanisms.rrr3.Rrr3.params` and :data:`PARAMS`): the base radius
R_b, the plate radius R_p, the proximal and distal links l1, l2, the working mode (the sign s_i
of each leg's b_i), the assembly mode (the sign of det A) and the type-2 margin t, then the motor
limits (lo_i, width_i) (a width > 2 pi: the motor is free) and ``motor_limited`` (1 when some
motor has limits, so the unlimited maps skip the check). Base joints
``A_i = R_b u(a_i)``, plate joints ``C_i = P + R_p u(phi + a_i)`` with
``a = (210, 330, 90)`` degrees; the elbows ``B_i = A_i + l1 u(q_i)``, ``|C_i - B_i| = l2``.
See :mod:`samm.mechanisms.rrr3` for the model and :mod:`samm.mechanisms._dispatch` for the map
kernels' contract. Kernels validate nothing.
"""

from __future__ import annotations

import math

import numpy as np

from ..._jit import jit
from .._limits import limit_weights3
from .._linalg import inverse_condition_3x3
from .._planar._kernels import CA, SNA, det3, motor_ok, torque_rows, wrench_prepare3, wrench_rows
from ..rpr3 import hanging
from ._params import (  # the layout and codes, also read without the kernels
    L1,
    L2,
    MOTOR_LIMITED,
    Q1_LO,
    Q1_WIDTH,
    Q2_LO,
    Q2_WIDTH,
    Q3_LO,
    Q3_WIDTH,
    RB,
    RP,
    S1,
    S2,
    S3,
    SA,
    T2,
    TRACK_INVALID_LENGTHS,
)

_R3 = math.sqrt(3.0)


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
    rb = params[RB]
    l1 = params[L1]
    l2 = params[L2]
    ok1, w1x, w1y, b1 = _leg(x + o1x - rb * CA[0], y + o1y - rb * SNA[0], l1, l2, params[S1])
    ok2, w2x, w2y, b2 = _leg(x + o2x - rb * CA[1], y + o2y - rb * SNA[1], l1, l2, params[S2])
    ok3, w3x, w3y, b3 = _leg(x + o3x - rb * CA[2], y + o3y - rb * SNA[2], l1, l2, params[S3])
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
    rb = params[RB]
    return (motor_ok(x + o1x - rb * CA[0] - r[3], y + o1y - rb * SNA[0] - r[4],
                      params[Q1_LO], params[Q1_WIDTH])
            and motor_ok(x + o2x - rb * CA[1] - r[6], y + o2y - rb * SNA[1] - r[7],
                          params[Q2_LO], params[Q2_WIDTH])
            and motor_ok(x + o3x - rb * CA[2] - r[9], y + o3y - rb * SNA[2] - r[10],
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
def _omega_constants(params):
    """:func:`_omega`'s per-design constants, read once (a loop that stores into an array
    would reload them from ``params`` at every pose, and not vectorize): (R_b, l1^2 - l2^2,
    4 l1^2, t l2^3 R_p, 1 / (64 l1^3 l2^6), s_1, s_2, s_3, s_A)."""
    l1 = params[L1]
    l2 = params[L2]
    return (params[RB], l1 * l1 - l2 * l2, 4.0 * l1 * l1, params[T2] * l2 ** 3 * params[RP],
            1.0 / (64.0 * l1 ** 3 * l2 ** 6), params[S1], params[S2], params[S3], params[SA])


@jit(inline="always")
def _omega(consts, x, y, o1x, o1y, o2x, o2y, o3x, o3y):
    """(usable but for the motor limits, omega) at handle (x, y) with plate offsets o_i, with
    one division and no branch (so that a loop of it vectorizes).

    The manipulability (method.md §2.11) is ``omega = det Â det B̂`` with each row of A and B
    divided by l2 (Â's rows ``(ŵ_i, o_i x ŵ_i)``, ŵ_i the unit distal directions) and B̂ by
    l1 too (``B̂_ii = b_i / (l1 l2) = sin`` of the elbow angle): ``omega = det A b_1 b_2 b_3 /
    (l1^3 l2^6)``, a length, 0 at both singularity types. Each row of A is linear in its w_i,
    so with the rows scaled by 2|v_i|^2 (:func:`_scaled_leg`) det A = det Ã / (8 r_1 r_2 r_3),
    r_i = |v_i|^2, and b_1 b_2 b_3 = g_1 g_2 g_3 / 8: omega = det Ã g_1 g_2 g_3 / (64 l1^3
    l2^6 r_1 r_2 r_3), and the assembly mode with the type-2 margin, s_A det A >= t l2^3 R_p
    (and > 0), reads s_A det Ã >= 8 r_1 r_2 r_3 t l2^3 R_p (and > 0).
    """
    rb, c, f, margin, k, s1, s2, s3, sa = consts
    ok1, w1x, w1y, g1, r1 = _scaled_leg(x + o1x - rb * CA[0], y + o1y - rb * SNA[0], c, f, s1)
    ok2, w2x, w2y, g2, r2 = _scaled_leg(x + o2x - rb * CA[1], y + o2y - rb * SNA[1], c, f, s2)
    ok3, w3x, w3y, g3, r3 = _scaled_leg(x + o3x - rb * CA[2], y + o3y - rb * SNA[2], c, f, s3)
    det_a = det3(w1x, w1y, o1x * w1y - o1y * w1x, w2x, w2y, o2x * w2y - o2y * w2x,
                       w3x, w3y, o3x * w3y - o3y * w3x)
    rrr = r1 * r2 * r3
    v = sa * det_a
    lim = 8.0 * rrr * margin
    ok = ok1 & ok2 & ok3 & (v > 0.0) & (v >= lim)
    return ok, det_a * (g1 * g2 * g3) * k / rrr


@jit
def plate_offsets(params, phi):
    """C_i - P for i = 1, 2, 3 at plate angle phi: (o1x, o1y, o2x, o2y, o3x, o3y)."""
    rp = params[RP]
    c = math.cos(phi)
    s = math.sin(phi)
    return (rp * (c * CA[0] - s * SNA[0]), rp * (s * CA[0] + c * SNA[0]),
            rp * (c * CA[1] - s * SNA[1]), rp * (s * CA[1] + c * SNA[1]),
            rp * (c * CA[2] - s * SNA[2]), rp * (s * CA[2] + c * SNA[2]))


@jit(inline="always")
def _usable_omega(params, x, y, o1x, o1y, o2x, o2y, o3x, o3y):
    """(usable, omega) at handle (x, y) with plate offsets o_i: :func:`_omega`, then, for a
    design with motor limits, every motor's angle within its range."""
    ok, w = _omega(_omega_constants(params), x, y, o1x, o1y, o2x, o2y, o3x, o3y)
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
    return _usable_omega(params, x, y, o1x, o1y, o2x, o2y, o3x, o3y)


# --------------------------------------------------------------------------------------------
# Forward kinematics and tracking: with the motor angles given, the elbows B_i are fixed and the
# plate hangs from them by three links of length l2 -- a 3-RPR with base joints B_i and every
# leg l2 long, whose plate is the thesis's (side sqrt(3) R_p, handle at the centroid). Its
# polynomial forward kinematics (samm.mechanisms.rpr3.hanging.fk_all) gives every real
# assembly mode, each verified there by inverse kinematics.
# --------------------------------------------------------------------------------------------
@jit
def rpr3_params(params, q1, q2, q3, out):
    """The equivalent 3-RPR's parameter vector (13) for motor angles q into ``out``."""
    rb = params[RB]
    l1 = params[L1]
    rp = params[RP]
    out[0] = rb * CA[0] + l1 * math.cos(q1)
    out[1] = rb * SNA[0] + l1 * math.sin(q1)
    out[2] = rb * CA[1] + l1 * math.cos(q2)
    out[3] = rb * SNA[1] + l1 * math.sin(q2)
    out[4] = rb * CA[2] + l1 * math.cos(q3)
    out[5] = rb * SNA[2] + l1 * math.sin(q3)
    out[6] = _R3 * rp  # h1 = |C3 - C1|
    out[7] = _R3 * rp  # h2 = |C2 - C1|
    out[8] = math.pi / 3.0  # beta
    out[9] = rp  # e = |C1 - P|
    out[10] = math.pi / 6.0  # alpha
    out[11] = 0.5 * params[L2]
    out[12] = 2.0 * params[L2]


@jit(inline="always")
def _leg_at(params, i, q, x, y, ox, oy):
    """(w_x, w_y, o x w, b) of leg i at motor angle q and handle (x, y), plate offset o."""
    ex = params[L1] * math.cos(q)
    ey = params[L1] * math.sin(q)
    wx = x + ox - params[RB] * CA[i] - ex
    wy = y + oy - params[RB] * SNA[i] - ey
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
    continuum (an architecture singularity of the equivalent 3-RPR).
    """
    rpr3_params(params, q1, q2, q3, scratch)
    l2 = params[L2]
    n = hanging.fk_all(scratch, l2, l2, l2, out_poses, out_det)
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
    :func:`samm.mechanisms.rpr3.hanging.track`); a change of the sign of det A (the assembly
    mode) is refused (``TRACK_MODE_CHANGE``), as are non-finite angles
    (``TRACK_INVALID_LENGTHS``). Writes the pose (or ``previous`` on failure) into ``out``.
    """
    if not (math.isfinite(q[0]) and math.isfinite(q[1]) and math.isfinite(q[2])):
        out[0] = previous[0]
        out[1] = previous[1]
        out[2] = previous[2]
        return TRACK_INVALID_LENGTHS
    scratch = np.empty(13)
    rpr3_params(params, q[0], q[1], q[2], scratch)
    lengths = np.full(3, params[L2])
    return hanging.track(scratch, lengths, previous, out, max_iter)


# --------------------------------------------------------------------------------------------
# Map kernels (the contract is in samm.mechanisms._dispatch).
# --------------------------------------------------------------------------------------------
@jit
def map_prepare(params, phis):
    """Per-design table, shape (7, max(n_phi, 2)): rows 0-5 the plate offsets C_i - P at each
    phi (column j); row 6 the squared reach bounds of |H - A_i|,
    ((l1 + l2 + R_p)^2, max(|l1 - l2| - R_p, 0)^2)."""
    n = phis.shape[0]
    table = np.zeros((7, max(n, 2)))
    for k in range(n):
        o = plate_offsets(params, phis[k])
        for i in range(6):
            table[i, k] = o[i]
    table[6, 0] = (params[L1] + params[L2] + params[RP]) ** 2
    table[6, 1] = max(abs(params[L1] - params[L2]) - params[RP], 0.0) ** 2
    return table


@jit
def map_reject(params, table, x, y):
    """True if some leg cannot reach (x, y) at any plate angle: |H - A_i| outside
    [|l1 - l2| - R_p, l1 + l2 + R_p]."""
    hi = table[6, 0]
    lo = table[6, 1]
    rb = params[RB]
    for i in range(3):
        dx = x - rb * CA[i]
        dy = y - rb * SNA[i]
        d2 = dx * dx + dy * dy
        if d2 > hi or d2 < lo:
            return True
    return False


@jit
def map_span(params, table, y):
    """(x_lo, x_hi) on the row at height y: the chords of the reach discs about A_i."""
    hi = table[6, 0]
    rb = params[RB]
    lo_x = -math.inf
    hi_x = math.inf
    for i in range(3):
        dy = y - rb * SNA[i]
        h2 = hi - dy * dy
        if h2 < 0.0:
            return 1.0, 0.0
        h = math.sqrt(h2)
        lo_x = max(lo_x, rb * CA[i] - h)
        hi_x = min(hi_x, rb * CA[i] + h)
    return lo_x, hi_x


@jit
def map_box(params):
    """The intersection of the reach discs' bounding boxes (empty when x_min > x_max)."""
    r = params[L1] + params[L2] + params[RP]
    rb = params[RB]
    x0 = max(rb * CA[0], rb * CA[1], rb * CA[2]) - r
    x1 = min(rb * CA[0], rb * CA[1], rb * CA[2]) + r
    y0 = max(rb * SNA[0], rb * SNA[1], rb * SNA[2]) - r
    y1 = min(rb * SNA[0], rb * SNA[1], rb * SNA[2]) + r
    return x0, x1, y0, y1


@jit
def map_grid(params):
    """(0, 0, L): the grid is centred on the base's centre, L the box's farthest side."""
    x0, x1, y0, y1 = map_box(params)
    if x1 < x0 or y1 < y0:
        return 0.0, 0.0, 0.0
    return 0.0, 0.0, max(abs(x0), abs(x1), abs(y0), abs(y1))


@jit
def map_point(params, table, k, x, y, phi):
    """(usable, omega) at pose (x, y, phis[k]): every leg reaches in its working mode, the
    pose is in the design's assembly mode beyond the type-2 margin and every motor within its
    limits; omega = det A b_1 b_2 b_3 / (l1^3 l2^6) (:func:`_omega`)."""
    return _usable_omega(params, x, y, table[0, k], table[1, k], table[2, k], table[3, k],
                         table[4, k], table[5, k])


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
    consts = _omega_constants(params)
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
    """The default characteristic length: the distance R_p from the handle to the plate joints
    (the 3-RPR's rms definition, for this plate)."""
    return params[RP]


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
