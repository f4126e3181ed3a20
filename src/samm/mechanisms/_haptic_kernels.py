"""Numba kernels of the haptic figures at a pose, for every mechanism (issue 28; method.md §2.12).

These kernels are the haptic layers' own: no map or sweep kernel imports this module, so a study
that does not name ``resolution``, ``force_resolution`` or ``inertia`` never compiles (nor loads)
them. :mod:`samm.workspaces.haptic` calls them, over the usable locations of the workspaces,
through the per-kind entry points at the end (``haptic_locations(kind, ...)``,
:func:`samm._jit.per_kind`: a 3-RPR study compiles the 3-RPR's branch only).

At one pose, a mechanism's branch computes its joint-rate Jacobian ``Jq`` (``qdot = Jq xdot``,
3 x 3, a 2-DOF device embedded as ``[[Jq2, 0], [0, 1]]``: a third "actuator" of zero step and
zero inertia, no phi column) and, for the apparent mass, the velocity Jacobians ``G`` of its
links' end points (``v = G xdot``, 2 x 3); the shared code does the rest, with no allocation: a
Jacobian is a 9-tuple (row-major), a G a 6-tuple (row x, then row y), the apparent mass
``Lambda`` (symmetric 3 x 3) a 6-tuple ``(l00, l01, l02, l11, l12, l22)``. Their NumPy
reference is :mod:`samm.mechanisms.haptics` (tests/test_haptic_layers.py compares them).

The constants ``consts`` (:data:`N_CONSTS`, from :func:`samm.workspaces.haptic.haptic_constants`):
``[0:3]`` the joint count steps ``2 pi / (cpr r)`` (or ``1 / (cpr r)``), ``[3:6]`` the effort
steps ``k di r``, ``[6:9]`` the joint-side rotor inertias ``I r^2``, ``[9]`` the links' mass per
length, ``[10]`` the handle mass (0 where not given: no step, no mass).
"""

from __future__ import annotations

import math

from .._jit import jit, per_kind
from ._dispatch import prepare
from ._ids import FIVEBAR, PRR3, RPR3, RRR3, SERIAL2R
from .fivebar import _kernels as _fivebar
from .prr3 import _kernels as _prr3
from .rrr3 import _kernels as _rrr3

__all__ = ["N_CONSTS", "N_FIGURES", "haptic_locations", "haptic_poses", "location_figures",
           "pose_figures"]

N_CONSTS = 11
"""Length of the constants vector (see the module's docstring)."""
N_FIGURES = 5
"""Per-location figures, worst over the orientations: the position resolution (max), the force
resolution (max), the apparent mass's smallest eigenvalue (min), largest (max) and their ratio
(max)."""


# ---- the shared part ---------------------------------------------------------------------------
@jit(inline="always")
def _worst3(ax, ay, bx, by, cx, cy):
    """``max_{s in {-1, 1}^3} ||s_a a + s_b b + s_c c||`` with s_a = +1 (a pattern and its
    negative give the same norm: 4 of the 8), as :func:`samm.mechanisms.haptics.worst_sum`."""
    px = ax + bx
    py = ay + by
    qx = ax - bx
    qy = ay - by
    v1x = px + cx
    v1y = py + cy
    v2x = px - cx
    v2y = py - cy
    v3x = qx + cx
    v3y = qy + cy
    v4x = qx - cx
    v4y = qy - cy
    return math.sqrt(max(max(v1x * v1x + v1y * v1y, v2x * v2x + v2y * v2y),
                         max(v3x * v3x + v3y * v3y, v4x * v4x + v4y * v4y)))


@jit(inline="always")
def _position_resolution(j, s0, s1, s2):
    """``max_s ||Jx[:2] diag(s0, s1, s2) s||`` with ``Jx = Jq^-1``: column i of Jq^-1 is the
    cross product of Jq's other two rows (cyclic) over det Jq; inf where det Jq is 0."""
    r0x, r0y, r0z = j[0], j[1], j[2]
    r1x, r1y, r1z = j[3], j[4], j[5]
    r2x, r2y, r2z = j[6], j[7], j[8]
    c0x = r1y * r2z - r1z * r2y
    c0y = r1z * r2x - r1x * r2z
    det = r0x * c0x + r0y * c0y + r0z * (r1x * r2y - r1y * r2x)
    if det == 0.0 or det != det:
        return math.inf
    k0 = s0 / det
    k1 = s1 / det
    k2 = s2 / det
    return _worst3(c0x * k0, c0y * k0,
                   (r2y * r0z - r2z * r0y) * k1, (r2z * r0x - r2x * r0z) * k1,
                   (r0y * r1z - r0z * r1y) * k2, (r0z * r1x - r0x * r1z) * k2)


@jit(inline="always")
def _force_resolution(j, s0, s1, s2):
    """``max_s ||(Jq^T diag(s0, s1, s2) s)[:2]||``: the force part of the wrench ``Jq^T tau``."""
    return _worst3(j[0] * s0, j[1] * s0, j[3] * s1, j[4] * s1, j[6] * s2, j[7] * s2)


@jit(inline="always")
def _g_fixed():
    """The G of a point at rest."""
    return (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


@jit(inline="always")
def _g_handle(ox, oy):
    """The G of a point rigid with the handle frame at offset (ox, oy) from H:
    ``v = (xdot, ydot) + phidot (-oy, ox)``."""
    return (1.0, 0.0, -oy, 0.0, 1.0, ox)


@jit(inline="always")
def _g_revolute(rx, ry, j, i):
    """The G of a point at (rx, ry) from the axis of a link turned by actuator i:
    ``v = qdot_i (-ry, rx)``, ``qdot_i = Jq[i] . xdot``."""
    a = j[3 * i]
    b = j[3 * i + 1]
    c = j[3 * i + 2]
    return (-ry * a, -ry * b, -ry * c, rx * a, rx * b, rx * c)


@jit(inline="always")
def _g_prismatic(dx, dy, j, i):
    """The G of a point carried by actuator i along the unit direction (dx, dy)."""
    a = j[3 * i]
    b = j[3 * i + 1]
    c = j[3 * i + 2]
    return (dx * a, dx * b, dx * c, dy * a, dy * b, dy * c)


@jit(inline="always")
def _sym(g, h, p, q):
    """Entry (p, q) of ``(G^T H + H^T G) / 2``."""
    return 0.5 * (g[p] * h[q] + g[3 + p] * h[3 + q] + h[p] * g[q] + h[3 + p] * g[3 + q])


@jit(inline="always")
def _gtg(g, h):
    """The symmetric part of ``G^T H`` (3 x 3) as a 6-tuple."""
    return (_sym(g, h, 0, 0), _sym(g, h, 0, 1), _sym(g, h, 0, 2), _sym(g, h, 1, 1),
            _sym(g, h, 1, 2), _sym(g, h, 2, 2))


@jit(inline="always")
def _lam_bar(lam, m, ga, gb):
    """``lam`` plus a uniform bar of mass m whose ends move with ``ga``, ``gb``:
    ``T = m/6 (|va|^2 + va . vb + |vb|^2)``, i.e. ``m/3 (Ga^T Ga + Gb^T Gb + sym(Ga^T Gb))``."""
    aa = _gtg(ga, ga)
    bb = _gtg(gb, gb)
    ab = _gtg(ga, gb)
    k = m / 3.0
    return (lam[0] + k * (aa[0] + bb[0] + ab[0]), lam[1] + k * (aa[1] + bb[1] + ab[1]),
            lam[2] + k * (aa[2] + bb[2] + ab[2]), lam[3] + k * (aa[3] + bb[3] + ab[3]),
            lam[4] + k * (aa[4] + bb[4] + ab[4]), lam[5] + k * (aa[5] + bb[5] + ab[5]))


@jit(inline="always")
def _lam_start(j, consts, n):
    """The rotors' and the handle's part of Lambda: ``sum_i I_i r_i^2 Jq[i]^T Jq[i]`` over the
    first ``n`` actuators (``consts[6:9]``) plus the handle mass (``consts[10]``) on the
    translational diagonal."""
    l00 = consts[10]
    l01 = 0.0
    l02 = 0.0
    l11 = consts[10]
    l12 = 0.0
    l22 = 0.0
    for i in range(n):
        w = consts[6 + i]
        a = j[3 * i]
        b = j[3 * i + 1]
        c = j[3 * i + 2]
        l00 += w * a * a
        l01 += w * a * b
        l02 += w * a * c
        l11 += w * b * b
        l12 += w * b * c
        l22 += w * c * c
    return (l00, l01, l02, l11, l12, l22)


@jit(inline="always")
def _eigen2(a, b, d):
    """The eigenvalues (lo, hi) of the symmetric ``[[a, b], [b, d]]`` in closed form (lo as
    det / hi: no cancellation)."""
    hi = 0.5 * (a + d) + math.hypot(0.5 * (a - d), b)
    lo = (a * d - b * b) / hi if hi > 0.0 else 0.0
    return lo, hi


# ---- each mechanism's pose: (ok, Jq) and its links' bars -----------------------------------
@jit
def _rpr3_pose(params, table, k, x, y):
    """3-RPR: rows ``(l_i, a_i x l_i) / n_i`` of Jq (leg vector l_i of length n_i, plate offset
    a_i), and the leg lengths."""
    a0 = table[0, k]
    a1 = table[1, k]
    b0 = table[2, k]
    b1 = table[3, k]
    c0 = table[4, k]
    c1 = table[5, k]
    l1x = x + a0 - params[0]
    l1y = y + a1 - params[1]
    l2x = x + b0 - params[2]
    l2y = y + b1 - params[3]
    l3x = x + c0 - params[4]
    l3y = y + c1 - params[5]
    n1 = math.sqrt(l1x * l1x + l1y * l1y)
    n2 = math.sqrt(l2x * l2x + l2y * l2y)
    n3 = math.sqrt(l3x * l3x + l3y * l3y)
    ok = n1 > 0.0 and n2 > 0.0 and n3 > 0.0
    if not ok:
        n1 = n2 = n3 = 1.0
    j = (l1x / n1, l1y / n1, (a0 * l1y - a1 * l1x) / n1,
         l2x / n2, l2y / n2, (b0 * l2y - b1 * l2x) / n2,
         l3x / n3, l3y / n3, (c0 * l3y - c1 * l3x) / n3)
    return ok, j, n1, n2, n3


@jit
def _rpr3_lam(params, table, consts, k, j, n1, n2, n3):
    """The rotors, the handle mass and each leg a uniform bar from its base pivot (at rest) to
    its plate joint (rigid with the plate), of mass ``consts[9]`` times its length."""
    lam = _lam_start(j, consts, 3)
    mu = consts[9]
    if mu > 0.0:
        rest = _g_fixed()
        lam = _lam_bar(lam, mu * n1, rest, _g_handle(table[0, k], table[1, k]))
        lam = _lam_bar(lam, mu * n2, rest, _g_handle(table[2, k], table[3, k]))
        lam = _lam_bar(lam, mu * n3, rest, _g_handle(table[4, k], table[5, k]))
    return lam


@jit
def _rrr3_pose(params, table, k, x, y):
    """3-RRR: rows ``(w_i, o_i x w_i) / b_i`` of Jq (``_pose``'s result r)."""
    r = _rrr3._pose(params, x, y, table[0, k], table[1, k], table[2, k], table[3, k],
                    table[4, k], table[5, k])
    b1 = r[12]
    b2 = r[13]
    b3 = r[14]
    ok = r[0] and b1 != 0.0 and b2 != 0.0 and b3 != 0.0
    if not ok:
        b1 = b2 = b3 = 1.0
    j = (r[3] / b1, r[4] / b1, r[5] / b1, r[6] / b2, r[7] / b2, r[8] / b2,
         r[9] / b3, r[10] / b3, r[11] / b3)
    return ok, j, r


@jit
def _rrr3_lam(params, table, consts, k, x, y, j, r):
    """The rotors, the handle mass, and per leg the proximal link A_i B_i (turned by motor i
    about A_i) and the distal link B_i C_i (C_i rigid with the plate)."""
    lam = _lam_start(j, consts, 3)
    mu = consts[9]
    if mu > 0.0:
        rest = _g_fixed()
        w = (r[3], r[4], r[6], r[7], r[9], r[10])  # the distal links w_i = C_i - B_i
        for i in range(3):
            ox = table[2 * i, k]
            oy = table[2 * i + 1, k]
            # B_i - A_i = (C_i - A_i) - w_i
            ex = x + ox - params[_rrr3.A1X + 2 * i] - w[2 * i]
            ey = y + oy - params[_rrr3.A1X + 2 * i + 1] - w[2 * i + 1]
            gb = _g_revolute(ex, ey, j, i)
            lam = _lam_bar(lam, mu * params[_rrr3.L1A + i], rest, gb)
            lam = _lam_bar(lam, mu * params[_rrr3.L2A + i], gb, _g_handle(ox, oy))
    return lam


@jit
def _prr3_pose(params, table, k, x, y):
    """3-PRR: rows ``(w_i, o_i x w_i) / b_i`` of Jq (b_i = w_i . d_i)."""
    r = _prr3._pose(params, table, x, y, table[0, k], table[1, k], table[2, k], table[3, k],
                    table[4, k], table[5, k])
    b1 = r[12]
    b2 = r[13]
    b3 = r[14]
    ok = r[0] and b1 != 0.0 and b2 != 0.0 and b3 != 0.0
    if not ok:
        b1 = b2 = b3 = 1.0
    j = (r[3] / b1, r[4] / b1, r[5] / b1, r[6] / b2, r[7] / b2, r[8] / b2,
         r[9] / b3, r[10] / b3, r[11] / b3)
    return ok, j


@jit
def _prr3_lam(params, table, consts, k, j):
    """Each slider's moving mass (``consts[6:9]``), the handle mass, and per leg the distal
    link B_i C_i (B_i carried along rail i, C_i rigid with the plate), a bar of mass
    ``consts[9] l_i``."""
    lam = _lam_start(j, consts, 3)
    mu = consts[9]
    if mu > 0.0:
        for i in range(3):
            m = mu * params[_prr3.L1 + i]
            _, _, dx, dy = _prr3._table_rail(table, i)
            lam = _lam_bar(lam, m, _g_prismatic(dx, dy, j, i),
                           _g_handle(table[2 * i, k], table[2 * i + 1, k]))
    return lam


@jit
def _fivebar_pose(params, x, y):
    """Five-bar: rows ``u_i / b_i`` of Jq (u_i = P - A_i, b_i = (A_i - O_i) x u_i)."""
    ok, u1x, u1y, u2x, u2y, b1, b2, _ = _fivebar._pose(params, x, y)
    ok = ok and b1 != 0.0 and b2 != 0.0
    if not ok:
        b1 = b2 = 1.0
    j = (u1x / b1, u1y / b1, 0.0, u2x / b2, u2y / b2, 0.0, 0.0, 0.0, 1.0)
    return ok, j, u1x, u1y, u2x, u2y


@jit
def _fivebar_lam(params, consts, x, y, j, u1x, u1y, u2x, u2y):
    """The rotors, the handle mass and per leg the proximal link O_i A_i (turned by motor i
    about O_i) and the distal link A_i P."""
    lam = _lam_start(j, consts, 2)
    mu = consts[9]
    if mu > 0.0:
        rest = _g_fixed()
        hand = _g_handle(0.0, 0.0)
        g1 = _g_revolute(x - u1x, y - u1y, j, 0)  # A_1 - O_1, O_1 = (0, 0)
        g2 = _g_revolute(x - u2x - params[0], y - u2y, j, 1)  # A_2 - O_2, O_2 = (d, 0)
        lam = _lam_bar(lam, mu * params[1], rest, g1)
        lam = _lam_bar(lam, mu * params[3], g1, hand)
        lam = _lam_bar(lam, mu * params[2], rest, g2)
        lam = _lam_bar(lam, mu * params[4], g2, hand)
    return lam


@jit
def _serial2r_pose(params, x, y):
    """Serial 2R: ``Jq = J^-1``, J = d(x, y)/d(theta) = ``[[-y, -(y - ey)], [x, x - ex]]``
    (E = (ex, ey) the elbow)."""
    a1 = params[0]
    a2 = params[1]
    c = (x * x + y * y - a1 * a1 - a2 * a2) / (2.0 * a1 * a2)
    none = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)
    if c < -1.0 or c > 1.0:
        return False, none, 0.0, 0.0
    s = params[2] * math.sqrt(1.0 - c * c)
    t1 = math.atan2(y, x) - math.atan2(a2 * s, a1 + a2 * c)
    ex = a1 * math.cos(t1)
    ey = a1 * math.sin(t1)
    det = -y * (x - ex) + (y - ey) * x
    if det == 0.0:
        return False, none, ex, ey
    j = ((x - ex) / det, (y - ey) / det, 0.0, -x / det, -y / det, 0.0, 0.0, 0.0, 1.0)
    return True, j, ex, ey


@jit
def _serial2r_lam(params, consts, j, ex, ey):
    """The rotors, the tip mass, the upper arm O E (turned by joint 1) and the forearm E H."""
    lam = _lam_start(j, consts, 2)
    mu = consts[9]
    if mu > 0.0:
        ge = _g_revolute(ex, ey, j, 0)
        lam = _lam_bar(lam, mu * params[0], _g_fixed(), ge)
        lam = _lam_bar(lam, mu * params[1], ge, _g_handle(0.0, 0.0))
    return lam


# ---- one pose, every figure ----------------------------------------------------------------
@jit(inline="always")
def _figures(j, lam, consts):
    """(resolution, force resolution, lightest, heaviest) from Jq and Lambda."""
    res = _position_resolution(j, consts[0], consts[1], consts[2])
    fres = _force_resolution(j, consts[3], consts[4], consts[5])
    lo, hi = _eigen2(lam[0], lam[1], lam[3])
    return res, fres, lo, hi


@jit(inline="always")
def pose_figures(kind, params, table, consts, k, x, y):
    """(ok, resolution, force resolution, lightest and heaviest apparent mass) of mechanism
    ``kind`` at (x, y, phis[k]) (``table``: :func:`samm.mechanisms._dispatch.prepare`'s for
    the orientations ``phis``); ok False where the pose is singular or out of reach."""
    if kind == RPR3:
        ok, j, n1, n2, n3 = _rpr3_pose(params, table, k, x, y)
        if not ok:
            return False, 0.0, 0.0, 0.0, 0.0
        res, fres, lo, hi = _figures(j, _rpr3_lam(params, table, consts, k, j, n1, n2, n3),
                                     consts)
        return True, res, fres, lo, hi
    if kind == RRR3:
        ok, j, r = _rrr3_pose(params, table, k, x, y)
        if not ok:
            return False, 0.0, 0.0, 0.0, 0.0
        res, fres, lo, hi = _figures(j, _rrr3_lam(params, table, consts, k, x, y, j, r), consts)
        return True, res, fres, lo, hi
    if kind == PRR3:
        ok, j = _prr3_pose(params, table, k, x, y)
        if not ok:
            return False, 0.0, 0.0, 0.0, 0.0
        res, fres, lo, hi = _figures(j, _prr3_lam(params, table, consts, k, j), consts)
        return True, res, fres, lo, hi
    if kind == FIVEBAR:
        ok, j, u1x, u1y, u2x, u2y = _fivebar_pose(params, x, y)
        if not ok:
            return False, 0.0, 0.0, 0.0, 0.0
        res, fres, lo, hi = _figures(
            j, _fivebar_lam(params, consts, x, y, j, u1x, u1y, u2x, u2y), consts)
        return True, res, fres, lo, hi
    if kind == SERIAL2R:
        ok, j, ex, ey = _serial2r_pose(params, x, y)
        if not ok:
            return False, 0.0, 0.0, 0.0, 0.0
        res, fres, lo, hi = _figures(j, _serial2r_lam(params, consts, j, ex, ey), consts)
        return True, res, fres, lo, hi
    return False, 0.0, 0.0, 0.0, 0.0


@jit(inline="always")
def location_figures(kind, params, table, consts, n, x, y, out, i):
    """The :data:`N_FIGURES` figures at location (x, y), each the worst over the ``n``
    orientations of ``table`` (a 2-DOF mechanism has one: its figures do not depend on phi),
    into ``out[i]``; NaN where some orientation is singular or out of reach."""
    if kind == FIVEBAR or kind == SERIAL2R:  # noqa: SIM109 (Numba prunes == on the kind)
        n = 1
    res = 0.0
    fres = 0.0
    light = math.inf
    heavy = 0.0
    ratio = 0.0
    for k in range(n):
        ok, r, f, lo, hi = pose_figures(kind, params, table, consts, k, x, y)
        if not ok:
            for c in range(N_FIGURES):
                out[i, c] = math.nan
            return
        res = max(res, r)
        fres = max(fres, f)
        light = min(light, lo)
        heavy = max(heavy, hi)
        ratio = max(ratio, hi / lo if lo > 0.0 else math.inf)
    out[i, 0] = res
    out[i, 1] = fres
    out[i, 2] = light
    out[i, 3] = heavy
    out[i, 4] = ratio


@per_kind
def haptic_locations(kind):
    """The figures (:data:`N_FIGURES` columns) at locations ``(xs[i], ys[i])`` of one design
    over orientations ``phis``: ``haptic_locations(kind, params, phis, consts, xs, ys, out)``."""
    @jit
    def haptic_locations(params, phis, consts, xs, ys, out):
        table = prepare(kind, params, phis)
        for i in range(xs.shape[0]):
            location_figures(kind, params, table, consts, phis.shape[0], xs[i], ys[i], out, i)
    return haptic_locations


@per_kind
def haptic_poses(kind):
    """The four per-pose figures (resolution, force resolution, lightest, heaviest; NaN where
    not ok) at poses ``(xs[i], ys[i], phis[i])``, for tests:
    ``haptic_poses(kind, params, phis, consts, xs, ys, out)``."""
    @jit
    def haptic_poses(params, phis, consts, xs, ys, out):
        table = prepare(kind, params, phis)
        for i in range(xs.shape[0]):
            ok, r, f, lo, hi = pose_figures(kind, params, table, consts, i, xs[i], ys[i])
            out[i, 0] = r if ok else math.nan
            out[i, 1] = f if ok else math.nan
            out[i, 2] = lo if ok else math.nan
            out[i, 3] = hi if ok else math.nan
    return haptic_poses

