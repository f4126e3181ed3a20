"""The certified conditions of each mechanism, written once for point, interval and gradient
evaluation.

A mechanism's entry in :data:`EXPRESSIONS` takes the design, the pose coordinates (floats or
arrays, :class:`~samm.certify.interval.Interval` or :class:`~samm.certify.interval.Dual`), the
workspace's sign and the threshold T, and returns the conditions that the maps apply to a pose,
each as ``(name, g)`` with the condition ``g >= 0``:

- ``manipulability``: ``sign * omega - T`` (|omega| >= T with the workspace's sign: the maps'
  rule of method.md §2.2 with omega of §2.11);
- the actuator limits, as squared lengths where the actuator is a length (no square root);
- the type-2 margin (``min_transmission``) where the mechanism has one.

The same function evaluated on NumPy floats is compared in the tests with the mechanism's own
``reachable_manipulability`` (the maps' NumPy reference), so the formulas here cannot drift from
the mechanism's meaning unnoticed.
"""

from __future__ import annotations

import math

from ..errors import NotAvailableError
from .interval import cos, maximum, sin, sqr, sqrt

__all__ = ["EXPRESSIONS", "conditions", "supported"]


def _det3(a, b, c):
    """det of the 3 x 3 matrix with rows a, b, c (each a 3-tuple), by the first column."""
    return (a[0] * (b[1] * c[2] - b[2] * c[1]) - b[0] * (a[1] * c[2] - a[2] * c[1])
            + c[0] * (a[1] * b[2] - a[2] * b[1]))


def _manipulability(signed_omega, threshold: float) -> tuple:
    """sign·ω − T >= 0, strict where T is 0 (the maps also require ω != 0)."""
    return ("manipulability", signed_omega - threshold, threshold <= 0.0)


def _cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


def rpr3(mech, pose, sign: float, threshold: float) -> list[tuple[str, object]]:
    """The 3-RPR's conditions (method.md §1, §2.2).

    With r_i the vector from the handle H to plate joint i (a function of phi only) and
    L_i = H + r_i - B_i leg i (B_i its base joint), the Jacobian's row i is
    (L_i, r_i x L_i) / d_i with d_i = |L_i|, and r_i x L_i = r_i x (H - B_i); so
    omega = det J = det M / (d_1 d_2 d_3), M's rows (L_i, r_i x (H - B_i)).
    The leg limits read d_min² <= |L_i|² <= d_max².
    """
    x, y, phi = pose
    ca, sa = cos(phi + mech.alpha), sin(phi + mech.alpha)
    c0, s0 = cos(phi), sin(phi)
    cb, sb = cos(phi + mech.beta), sin(phi + mech.beta)
    r1 = (-mech.e * ca, -mech.e * sa)
    r2 = (r1[0] + mech.h2 * c0, r1[1] + mech.h2 * s0)
    r3 = (r1[0] + mech.h1 * cb, r1[1] + mech.h1 * sb)
    rows, squares = [], []
    for r, b in zip((r1, r2, r3), (mech.base_p, mech.base_q, mech.base_r), strict=True):
        hx, hy = x - b[0], y - b[1]
        lx, ly = hx + r[0], hy + r[1]
        rows.append((lx, ly, r[0] * hy - r[1] * hx))
        squares.append(sqr(lx) + sqr(ly))
    omega = _det3(*rows) / (sqrt(squares[0]) * sqrt(squares[1]) * sqrt(squares[2]))
    out = [_manipulability(sign * omega, threshold)]
    lo2, hi2 = mech.d_min * mech.d_min, mech.d_max * mech.d_max
    for i, dd in enumerate(squares, start=1):
        out.append((f"d{i} >= d_min", dd - lo2))
        out.append((f"d{i} <= d_max", hi2 - dd))
    return out


def serial2r(mech, pose, sign: float, threshold: float) -> list[tuple]:
    """The 2R arm's conditions: reach, and omega = det J = a1 a2 sin(theta2) on its elbow
    branch, i.e. ``e·sqrt(D)/2`` with ``D = (2 a1 a2)² - (r² - a1² - a2²)²`` (>= 0 exactly
    where the tip is within reach) and e = +1 for the elbow "up", -1 "down"."""
    x, y = pose[0], pose[1]
    a1, a2 = mech.a1, mech.a2
    m = sqr(x) + sqr(y) - (a1 * a1 + a2 * a2)
    reach = (2.0 * a1 * a2) ** 2 - sqr(m)
    elbow = 1.0 if mech.elbow == "up" else -1.0
    return [_manipulability(sign * elbow * 0.5 * sqrt(reach), threshold),
            ("reach", reach)]


def _rr_leg(vx, vy, lp: float, ld: float, s: float):
    """One RR leg (the five-bar's, the 3-RRR's) written once for points and intervals: with
    v = C - A (the distal link's far joint C from the motor axis A), proximal lp, distal ld and
    working mode s = +-1, returns its reach condition 4 lp^2 r^2 - m^2 (>= 0), the distal link
    w = C - E = v - (m v - s g v_perp) / (2 r^2) (E the elbow, method.md §3.5), b = s g / 2
    and r^2 = |v|^2."""
    r2 = sqr(vx) + sqr(vy)
    m = lp * lp + r2 - ld * ld
    reach = 4.0 * lp * lp * r2 - sqr(m)
    g = sqrt(reach)
    k = 2.0 * r2 - m
    inv = 1.0 / (2.0 * r2)
    proximal = (m * vx + s * g * vy, m * vy - s * g * vx)  # (E - A) 2 r^2: the motor's direction
    return (reach, ((k * vx - s * g * vy) * inv, (k * vy + s * g * vx) * inv), s * 0.5 * g, r2,
            proximal)


def _motor_limits(name: str, p, limits) -> list[tuple]:
    """A motor angle range ``limits = (lo, hi)`` (read modulo a turn, as
    :func:`samm.mechanisms._planar.limits.in_angle_range` reads it) as conditions on the
    direction ``p`` of the proximal link (any positive multiple of it), free of angles: with
    g_lo = u(lo) x p and g_hi = p x u(hi), the angle lies in a range of width w <= pi exactly
    where both are >= 0, and in a wider one (w < 2 pi) where either is (its complement is the
    arc (hi, lo + 2 pi) narrower than pi); no condition for a full turn."""
    if limits is None:
        return []
    lo, hi = limits
    if hi - lo >= 2.0 * math.pi:
        return []
    g_lo = math.cos(lo) * p[1] - math.sin(lo) * p[0]
    g_hi = p[0] * math.sin(hi) - p[1] * math.cos(hi)
    if hi - lo <= math.pi:
        return [(f"{name} >= {name}_limits[0]", g_lo), (f"{name} <= {name}_limits[1]", g_hi)]
    return [(f"{name} in {name}_limits", maximum(g_lo, g_hi))]


def fivebar(mech, pose, sign: float, threshold: float) -> list[tuple]:
    """The five-bar's conditions (method.md §4), free of angles: with v_i = P − O_i,
    r_i² = |v_i|², m_i = l_i² + r_i² − L_i² and g_i = sqrt(4 l_i² r_i² − m_i²) (real exactly
    where leg i reaches), the elbow in working mode s_i is
    E_i − O_i = (m_i v_i − s_i g_i v_i⊥) / (2 r_i²), so b_i = (E_i − O_i) × (P − E_i)
    = s_i g_i / 2 and the distal link P − E_i = ((2 r_i² − m_i) v_i + s_i g_i v_i⊥) / (2 r_i²);
    det A is the cross product of the two distal links and omega = det A b_1 b_2 / (L1 L2)².
    The elbow angle's law of cosines, cos α_i = (l_i² + L_i² − r_i²) / (2 l_i L_i), gives its
    limits, and the motor limits (angles modulo a turn) are conditions on the proximal link's
    direction E_i − O_i (:func:`_motor_limits`).
    """
    x, y = pose[0], pose[1]
    s = [1.0 if c == "+" else -1.0 for c in mech.working_mode]
    sa = 1.0 if mech.assembly_mode == "+" else -1.0
    out, distal, b = [], [], []
    for i, (ox, lp, ld) in enumerate(((0.0, mech.l1, mech.L1), (mech.d, mech.l2, mech.L2))):
        reach, w, bi, r2, p = _rr_leg(x - ox, y, lp, ld, s[i])
        out.append((f"leg {i + 1} reaches", reach))
        out.extend(_motor_limits(f"q{i + 1}", p, (mech.q1_limits, mech.q2_limits)[i]))
        distal.append(w)
        b.append(bi)
        if mech.elbow_limits is not None:
            lo, hi = mech.elbow_limits
            base = lp * lp + ld * ld - r2  # 2 l L cos(alpha)
            out.append((f"elbow {i + 1} >= elbow_limits[0]", 2.0 * lp * ld * math.cos(lo) - base))
            out.append((f"elbow {i + 1} <= elbow_limits[1]", base - 2.0 * lp * ld * math.cos(hi)))
    det_a = _cross(distal[0], distal[1])
    omega = det_a * b[0] * b[1] / (mech.L1 * mech.L2) ** 2
    out.insert(0, _manipulability(sign * omega, threshold))
    margin = sa * det_a - mech.min_transmission * mech.L1 * mech.L2
    out.append(("min_transmission", margin, True))  # and det A != 0 with the assembly's sign
    if mech.handle_y_min is not None:
        out.append(("y >= handle_y_min", y - mech.handle_y_min))
    return out


def _plate(mech, pose, angles):
    """Plate joints C_i = H + R_p u(phi + angle_i) and o_i = C_i − H, for i = 1, 2, 3."""
    x, y, phi = pose
    out = []
    for a in angles:
        ox, oy = mech.plate_radius * cos(phi + a), mech.plate_radius * sin(phi + a)
        out.append(((x + ox, y + oy), (ox, oy)))
    return out


def _det_rows(rows):
    """det A with rows (w_i, o_i × w_i) from (w_i, o_i) pairs."""
    return _det3(*[(w[0], w[1], _cross(o, w)) for w, o in rows])


def rrr3(mech, pose, sign: float, threshold: float) -> list[tuple]:
    """The 3-RRR's conditions (method.md §2.10, §2.11), free of angles as the five-bar's: with
    C_i = H + R(phi) c_i, v_i = C_i − A_i, r_i² = |v_i|², m_i = l1_i² + r_i² − l2_i²,
    g_i = sqrt(4 l1_i² r_i² − m_i²), the distal link is w_i = ((2 r_i² − m_i) v_i + s_i g_i
    v_i⊥) / (2 r_i²) and b_i = s_i g_i / 2; omega = det A b_1 b_2 b_3 / (l1_1 l1_2 l1_3 (l2_1
    l2_2 l2_3)²), A's rows (w_i, o_i × w_i); the type-2 margin s_A det A >= min_transmission ·
    l2_1 l2_2 l2_3 · rho (rho = max_i |c_i|); the motor limits as the five-bar's."""
    s = [1.0 if c == "+" else -1.0 for c in mech.working_mode]
    sa = 1.0 if mech.assembly_mode == "+" else -1.0
    x, y, phi = pose
    cp, sp = cos(phi), sin(phi)
    out, rows, b = [], [], []
    for i, ((cx, cy), (ax, ay), l1, l2) in enumerate(zip(mech.plate_xy, mech.base_xy,
                                                         mech.l1_legs, mech.l2_legs,
                                                         strict=True)):
        o = (cp * cx - sp * cy, sp * cx + cp * cy)
        reach, w, bi, _, p = _rr_leg(x + o[0] - float(ax), y + o[1] - float(ay), l1, l2, s[i])
        out.append((f"leg {i + 1} reaches", reach))
        out.extend(_motor_limits(f"q{i + 1}", p, getattr(mech, f"q{i + 1}_limits")))
        rows.append((w, o))
        b.append(bi)
    det_a = _det_rows(rows)
    omega = det_a * b[0] * b[1] * b[2] / mech._omega_scale
    out.insert(0, _manipulability(sign * omega, threshold))
    out.append(("min_transmission",
                sa * det_a - mech.min_transmission * mech._l2_product * mech.plate_rho, True))
    return out


def _prr3_plate(mech, pose):
    """The 3-PRR's plate joints C_i = H + R(phi) c_i and o_i = C_i − H (its general plate)."""
    x, y, phi = pose
    c, s = cos(phi), sin(phi)
    out = []
    for px, py in mech.plate_points.tolist():
        ox, oy = c * px - s * py, s * px + c * py
        out.append(((x + ox, y + oy), (ox, oy)))
    return out


def prr3(mech, pose, sign: float, threshold: float) -> list[tuple]:
    """The 3-PRR's conditions (method.md §2.10), in its general geometry: with
    v_i = C_i − A_i, n_i = v_i × d_i and h_i = sqrt(l_i² − n_i²), the slider is at
    rho_i = v_i · d_i − s_i h_i (its stroke [rho_min, rho_max] where set), the distal link
    w_i = v_i − rho_i d_i, b_i = s_i h_i; omega = det A b_1 b_2 b_3 / (l_1 l_2 l_3)²; the
    type-1 margin |b_i| = h_i >= min_transmission · l_i (> 0), the assembly's sign
    s_A det A > 0."""
    from ..mechanisms.prr3 import rails

    s = [1.0 if c == "+" else -1.0 for c in mech.working_mode]
    sa = 1.0 if mech.assembly_mode == "+" else -1.0
    a_pts, dirs = rails(mech)
    legs = [float(v) for v in mech.legs]
    out, rows, b = [], [], []
    for i, ((c, o), a, d) in enumerate(zip(_prr3_plate(mech, pose), a_pts, dirs,
                                           strict=True)):
        ll = legs[i]
        dx, dy = float(d[0]), float(d[1])
        vx, vy = c[0] - float(a[0]), c[1] - float(a[1])
        n = vx * dy - vy * dx
        reach = ll * ll - sqr(n)
        out.append((f"leg {i + 1} reaches", reach))
        h = sqrt(reach)
        rho = vx * dx + vy * dy - s[i] * h
        if mech.rho_min is not None:
            out.append((f"rho{i + 1} >= rho_min", rho - mech.rho_min))
        if mech.rho_max is not None:
            out.append((f"rho{i + 1} <= rho_max", mech.rho_max - rho))
        out.append((f"leg {i + 1} min_transmission", h - mech.min_transmission * ll, True))
        rows.append(((vx - rho * dx, vy - rho * dy), o))
        b.append(s[i] * h)
    det_a = _det_rows(rows)
    p = legs[0] * legs[1] * legs[2]
    omega = det_a * b[0] * b[1] * b[2] / p ** 2
    out.insert(0, _manipulability(sign * omega, threshold))
    out.append(("assembly mode", sa * det_a, True))
    return out


EXPRESSIONS = {"rpr3": rpr3, "serial2r": serial2r, "fivebar": fivebar, "rrr3": rrr3,
               "prr3": prr3}
"""Mechanism type -> its conditions (see the module docstring)."""


def supported() -> tuple[str, ...]:
    """The mechanism types that can be certified."""
    return tuple(EXPRESSIONS)


def conditions(mech, pose, sign: float, threshold: float) -> list[tuple[str, object]]:
    """The conditions of ``mech`` at ``pose`` (see the module docstring).

    Raises
    ------
    NotAvailableError
        For a mechanism without an entry in :data:`EXPRESSIONS`.
    """
    fn = EXPRESSIONS.get(mech.type)
    if fn is None:
        raise NotAvailableError(f"certification is not available for mechanism {mech.type}"
                                f" (available: {', '.join(supported())})")
    return fn(mech, pose, sign, threshold)
