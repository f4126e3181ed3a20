"""Numba map kernels of the five-bar pantograph.

Parameters (see :attr:`samm.mechanisms.fivebar.FiveBar.params`): ``d, l1, l2, L1, L2, s1, s2,
sa, t2`` -- the base distance, the proximal and distal links, the working mode (the sign of each
leg's det B_ii), the assembly mode (the sign of det A) and the type-2 margin (the least
|sin| of the angle between the distal links) -- then the joint limits ``q1_lo, q1_width,
q2_lo, q2_width`` (a width > 2 pi: the motor is free) and ``elbow_limited, cos_lo, cos_hi``
(the elbow angle alpha, between the proximal and the distal link, within [lo, hi]:
cos hi <= cos alpha <= cos lo) and ``y_limited, handle_y_min`` (the handle region: y >=
handle_y_min). The device has no orientation: phi is ignored.
See :mod:`samm.mechanisms._dispatch` for the kernels' contract.
"""

from __future__ import annotations

import math

import numpy as np

from ..._jit import jit
from .._limits import wrench_consts2
from .._linalg import inverse_condition_2x2
from .._planar._kernels import motor_ok


@jit
def _leg(x, y, ox, lp, ld, s):
    """Elbow of one leg (base at (ox, 0)) reaching (x, y) in working mode s: (ok, ax, ay, b).

    b = (A - O) x (P - A), the leg's entry of det B (its sign is s)."""
    px = x - ox
    r2 = px * px + y * y
    r = math.sqrt(r2)
    if r == 0.0:
        return False, 0.0, 0.0, 0.0
    c = (lp * lp + r2 - ld * ld) / (2.0 * lp * r)
    if c < -1.0 or c > 1.0:
        return False, 0.0, 0.0, 0.0
    sg = s * math.sqrt(1.0 - c * c)  # the elbow turns by -s*gamma from the direction to P
    ex = px / r
    ey = y / r
    ax = lp * (ex * c + ey * sg)
    ay = lp * (ey * c - ex * sg)
    return True, ox + ax, ay, lp * r * sg


TWO_PI = 2.0 * math.pi


@jit
def _elbow_ok(params, ex, ey, ux, uy, lp, ld):
    """Whether the elbow angle between the proximal link (elbow to motor: -(ex, ey)) and the
    distal link (elbow to handle: (ux, uy)) lies within the limits (no arccos)."""
    c = -(ex * ux + ey * uy)  # l L cos(alpha)
    s = lp * ld
    return params[15] * s <= c <= params[14] * s


@jit
def _pose(params, x, y):
    """(ok, u1x, u1y, u2x, u2y, b1, b2, det_a) at (x, y) in the chosen modes, joint limits
    respected, within the handle region."""
    if params[16] != 0.0 and y < params[17]:
        return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    ok1, a1x, a1y, b1 = _leg(x, y, 0.0, params[1], params[3], params[5])
    ok2, a2x, a2y, b2 = _leg(x, y, params[0], params[2], params[4], params[6])
    if not (ok1 and ok2):
        return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    u1x = x - a1x
    u1y = y - a1y
    u2x = x - a2x
    u2y = y - a2y
    det_a = u1x * u2y - u1y * u2x
    if params[7] * det_a <= 0.0 or params[7] * det_a < params[8] * params[3] * params[4]:
        return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    e2x = a2x - params[0]
    if not (motor_ok(a1x, a1y, params[9], params[10])
            and motor_ok(e2x, a2y, params[11], params[12])):
        return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    if params[13] != 0.0 and not (_elbow_ok(params, a1x, a1y, u1x, u1y, params[1], params[3])
                                  and _elbow_ok(params, e2x, a2y, u2x, u2y, params[2],
                                                params[4])):
        return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    return True, u1x, u1y, u2x, u2y, b1, b2, det_a


@jit
def map_reject(params, table, x, y):
    """Out of a leg's annulus |l - L| <= r <= l + L (squared distances: no square root), or
    below the handle region."""
    if params[16] != 0.0 and y < params[17]:
        return True
    y2 = y * y
    s1 = x * x + y2
    u = x - params[0]
    s2 = u * u + y2
    o1 = params[1] + params[3]
    i1 = params[1] - params[3]
    o2 = params[2] + params[4]
    i2 = params[2] - params[4]
    return s1 > o1 * o1 or s1 < i1 * i1 or s2 > o2 * o2 or s2 < i2 * i2


@jit
def map_span(params, table, y):
    ra = params[1] + params[3]
    rb = params[2] + params[4]
    if abs(y) > ra or abs(y) > rb or (params[16] != 0.0 and y < params[17]):
        return 1.0, 0.0
    ha = math.sqrt(ra * ra - y * y)
    hb = math.sqrt(rb * rb - y * y)
    return max(-ha, params[0] - hb), min(ha, params[0] + hb)


@jit
def map_box(params):
    ra = params[1] + params[3]
    rb = params[2] + params[4]
    h = min(ra, rb)
    y0 = max(-h, params[17]) if params[16] != 0.0 else -h
    return max(-ra, params[0] - rb), min(ra, params[0] + rb), y0, h


@jit
def map_grid(params):
    x0, x1, y0, y1 = map_box(params)
    if x1 < x0 or y1 < y0:
        return 0.5 * params[0], 0.0, 0.0
    if params[16] != 0.0:
        return 0.5 * (x0 + x1), 0.5 * (y0 + y1), max(0.5 * (x1 - x0), 0.5 * (y1 - y0))
    return 0.5 * (x0 + x1), 0.0, max(0.5 * (x1 - x0), y1)


@jit
def map_prepare(params, phis):
    return np.zeros((phis.shape[0], 1))


@jit
def map_point(params, table, k, x, y, phi):
    """(usable, omega) at (x, y): the manipulability ``omega = det Â det B̂ = det A b1 b2 /
    (L1 L2)^2`` (rows of A and B divided by L_i: Â's rows the unit distal directions), i.e.
    det J (= b1 b2 / det A) times the squared transmission (det A / (L1 L2))^2; 0 at both
    singularity types, the sign of det J (method.md §2.11)."""
    ok, _, _, _, _, b1, b2, det_a = _pose(params, x, y)
    if not ok:
        return False, 0.0
    ll = params[3] * params[4]
    return True, b1 * b2 * det_a / (ll * ll)


@jit
def map_omega_all(params, table, k0, n, x, y, out):
    # the same at every orientation; at k0, not a literal 0 (a second compiled specialization)
    ok, w = map_point(params, table, k0, x, y, 0.0)
    for k in range(k0, n):
        out[k] = w
    return ok


# Layer kernels (the contract is in samm.mechanisms._dispatch; the layers in samm.maps.layers).
@jit
def layer_conditioning_prepare(params, args, consts):
    """J = d(x, y)/d(q) has one unit (length per radian) in both columns."""
    return True


@jit
def layer_conditioning(params, table, consts, k, x, y, phi):
    """1/kappa of J = A^-1 B at the handle (x, y); NaN where it is not usable."""
    ok, u1x, u1y, u2x, u2y, b1, b2, _ = _pose(params, x, y)
    if not ok:
        return math.nan
    return inverse_condition_2x2(u2y * b1, -u1y * b2, -u2x * b1, u1x * b2)


@jit
def layer_force_prepare(params, args, consts):
    """The motors' torque limits ``args[:2]`` (``args[0]`` 0: 1;
    ``args[1]`` 0: ``args[0]``'s): ``consts[0]`` = the largest,
    c_max, and ``consts[1:3]`` = c_max / c_i (exactly 1 with one shared limit)."""
    c1 = args[0] if args[0] > 0.0 else 1.0
    c2 = args[1] if args.shape[0] > 1 and args[1] > 0.0 else c1
    cmax = max(c1, c2)
    consts[0] = cmax
    consts[1] = 1.0 if c1 == cmax else cmax / c1
    consts[2] = 1.0 if c2 == cmax else cmax / c2
    return True


@jit
def layer_force(params, table, consts, k, x, y, phi):
    """The isotropic handle force at (x, y): the largest |f| the motors (motor i within
    +-c_i) hold in every direction; NaN where not usable.

    ``tau = J^T f`` with ``J = A^-1 B``: tau_i is f dotted with column i of J, whose norms are
    ``|b_i| |u_j| / |det A|`` (j the other leg), so the isotropic force is
    ``|det A| min_i c_i / (|b_i| |u_j|)``.
    """
    ok, u1x, u1y, u2x, u2y, b1, b2, det_a = _pose(params, x, y)
    if not ok:
        return math.nan
    c1 = abs(b1) * math.sqrt(u2x * u2x + u2y * u2y)
    c2 = abs(b2) * math.sqrt(u1x * u1x + u1y * u1y)
    m = max(c1 * consts[1], c2 * consts[2])
    if m == 0.0:  # both legs at a type-1 singularity: no force reaches the motors
        return math.inf
    return consts[0] * abs(det_a) / m


# Forward kinematics and tracking (the haptic loop; see samm.mechanisms.fivebar.tracking).
TRACK_OK = 0
TRACK_UNREACHABLE = 1
TRACK_MODE_CHANGE = 2
TRACK_SINGULAR = 3
TRACK_INVALID_ANGLES = 4
SINGULAR_CHORD = 1e-7  # half-chord / L1 below which the two modes are one (h^2 carries ~eps L1^2)


@jit
def fk_both(params, q1, q2):
    """Both handle points of motor angles (q1, q2): (ok, x+, y+, x-, y-, h), "+" the one with
    det A > 0, h the half-chord (0 at a type-2 singularity); ok False where the distal circles
    do not meet. The same construction as the NumPy ``forward_kinematics``."""
    a1x = params[1] * math.cos(q1)
    a1y = params[1] * math.sin(q1)
    a2x = params[0] + params[2] * math.cos(q2)
    a2y = params[2] * math.sin(q2)
    vx = a2x - a1x
    vy = a2y - a1y
    dist = math.sqrt(vx * vx + vy * vy)
    if not dist > 0.0:
        return False, 0.0, 0.0, 0.0, 0.0, 0.0
    L1 = params[3]
    along = (L1 * L1 - params[4] * params[4] + dist * dist) / (2.0 * dist)
    h2 = L1 * L1 - along * along
    if not h2 >= 0.0:
        return False, 0.0, 0.0, 0.0, 0.0, 0.0
    h = math.sqrt(h2)
    ux = vx / dist
    uy = vy / dist
    mx = a1x + along * ux
    my = a1y + along * uy
    return True, mx - h * uy, my + h * ux, mx + h * uy, my - h * ux, h


@jit
def fk_batch(params, qs, sa, out):
    """The handle point in assembly mode ``sa`` (+1: det A > 0, -1) of each row of motor angles
    ``qs`` (n, 2) into ``out`` (n, 2), NaN where the legs cannot be assembled; returns the
    number assembled. Allocates nothing."""
    n_ok = 0
    for i in range(qs.shape[0]):
        ok, xp, yp, xm, ym, _ = fk_both(params, qs[i, 0], qs[i, 1])
        if not ok:
            out[i, 0] = math.nan
            out[i, 1] = math.nan
        elif sa > 0.0:
            out[i, 0] = xp
            out[i, 1] = yp
            n_ok += 1
        else:
            out[i, 0] = xm
            out[i, 1] = ym
            n_ok += 1
    return n_ok


@jit
def track(params, q1, q2, state):
    """One tracking step: the handle point of motor angles (q1, q2) that continues the motion.

    ``state`` (3,) holds (x, y, sa): the previous handle point and its assembly mode (the sign
    of det A). Of the two assembly modes, the one nearer the previous point is taken (a real
    handle moves continuously): ``TRACK_OK`` when it is in mode ``sa``; ``TRACK_MODE_CHANGE``
    when it is in the other (the handle crossed a type-2 singularity: ``sa`` flips);
    ``TRACK_SINGULAR`` at a type-2 singularity (both modes coincide: the point is taken, ``sa``
    kept). ``TRACK_UNREACHABLE`` (the legs cannot be assembled) and ``TRACK_INVALID_ANGLES``
    (an angle not finite) leave ``state`` unchanged. Allocates nothing.
    """
    if not (math.isfinite(q1) and math.isfinite(q2)):
        return TRACK_INVALID_ANGLES
    ok, xp, yp, xm, ym, h = fk_both(params, q1, q2)
    if not ok:
        return TRACK_UNREACHABLE
    x0 = state[0]
    y0 = state[1]
    if h <= SINGULAR_CHORD * params[3]:
        state[0] = xp
        state[1] = yp
        return TRACK_SINGULAR
    dp = (xp - x0) * (xp - x0) + (yp - y0) * (yp - y0)
    dm = (xm - x0) * (xm - x0) + (ym - y0) * (ym - y0)
    # the nearer mode; a tie keeps the current one
    sa = (-1.0 if dm < dp else 1.0) if state[2] > 0.0 else (1.0 if dp < dm else -1.0)
    if sa > 0.0:
        state[0] = xp
        state[1] = yp
    else:
        state[0] = xm
        state[1] = ym
    if sa != state[2]:
        state[2] = sa
        return TRACK_MODE_CHANGE
    return TRACK_OK


@jit
def track_batch(params, qs, state, out, status):
    """:func:`track` over a sequence of motor angles ``qs`` (n, 2) (one haptic-loop sample
    per row, in order): the handle points into ``out`` (n, 2) and each step's status into
    ``status`` (n,); ``state`` (x, y, sa) ends at the last step. Allocates nothing."""
    for i in range(qs.shape[0]):
        status[i] = track(params, qs[i, 0], qs[i, 1], state)
        out[i, 0] = state[0]
        out[i, 1] = state[1]


@jit
def track_update(params, q, state):
    """:func:`track` with the motor angles as an array ``q`` (2,) (the Tracker's call)."""
    return track(params, q[0], q[1], state)


@jit
def layer_force_all(params, table, consts, n, x, y, out):
    """:func:`layer_force` into ``out[:n]``: it does not depend on phi, so computed once."""
    v = layer_force(params, table, consts, n - 1, x, y, 0.0)  # not a literal 0: see above
    for k in range(n):
        out[k] = v


@jit
def layer_wrench_prepare(params, args, consts):
    """The ``wrench`` layer's constants (:func:`samm.mechanisms._limits.wrench_consts2`)."""
    return wrench_consts2(args, consts)


@jit
def layer_wrench(params, table, consts, k, x, y, phi):
    """The wrench margin at (x, y): the largest s such that every force of magnitude at most
    s F is held with actuator i within +-c_i, ``min_i c_i / (F ||column i of J||)``; the
    required force is feasible where it is >= 1. NaN where not usable; inf when F = 0."""
    ok, u1x, u1y, u2x, u2y, b1, b2, det_a = _pose(params, x, y)
    if not ok:
        return math.nan
    n1 = abs(b1) * math.sqrt(u2x * u2x + u2y * u2y)  # |det A| times column norms of J
    n2 = abs(b2) * math.sqrt(u1x * u1x + u1y * u1y)
    den = abs(det_a)
    f = consts[4]
    best = math.inf
    if f * n1 > 0.0:
        best = min(best, consts[0] * den / (f * n1))
    if f * n2 > 0.0:
        best = min(best, consts[1] * den / (f * n2))
    return best
