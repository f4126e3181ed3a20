"""Numba kernels of the Delta (Stamper 1997): IK, manipulability, its 3-D map, tracking, FK.

The compiled counterparts of the NumPy model (:mod:`samm.mechanisms.delta.ik`,
:mod:`~samm.mechanisms.delta.jacobian`, :mod:`~samm.mechanisms.delta.fk`), which are their
references in ``tests/test_delta_kernels.py``. ``params`` is :func:`._params.pack`'s vector;
working modes are three ints 0..3 (``2 k3 + k1``). No BLAS or LAPACK: 3x3 solves are written
out (Cramer), the eliminant's roots come from :func:`samm.mechanisms._roots.poly_roots`
(Aberth's iteration) and its interpolation is a direct DFT. Kernels validate nothing.

Manipulability without trigonometry. In leg i's (u, w) plane the arm a and the forearm
``rho = d + e + b sin(theta_3)`` reach ``Q = (q_u, z)``, ``q_u = p_u + c``; with ``q2 = |Q|^2``,
``m = (q2 + a^2 - rho^2) / (2 a)`` and ``h = sqrt(q2 - m^2)`` the elbow is
``a e(theta_1) = (a / q2) (m Q + s1 h perp(Q))`` (``s1 = -1`` in mode k1 = 0, +1 in k1 = 1,
``perp(Q) = (-Q_w, Q_u)``), the forearm ``rho e(theta_2) = Q - a e(theta_1)``, so
``q2 rho e(theta_2) = (q_u G + s1 a h z, z G - s1 a h q_u)`` with ``G = q2 - a m`` and
``b_i = a sin(theta_3) sin(theta_2 - theta_1) = -s1 a h sin(theta_3) / rho``. The row
``l_i = R_i^T (sin t3 cos t2, cos t3, sin t3 sin t2)`` times ``rho q2`` is then polynomial in
these, and ``omega = det A prod b_i`` needs one division a point. ``theta_3``'s cosine and sine
depend on (x, y) only: the map computes them once per grid column.
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from ..._jit import jit
from .._roots import poly_roots
from ._params import (
    P_A,
    P_B,
    P_C,
    P_COS1,
    P_D,
    P_F,
    P_R,
    P_S,
    P_SIN1,
    TRACK_NO_CONVERGENCE,
    TRACK_SINGULAR,
    TRACK_UNREACHABLE,
)

_REACH = 1.0 + 1e-12          # ik.py's arccos clip: arguments up to this are at a boundary
_REACH2 = _REACH * _REACH
_SHIFT_A = 0.6180339887       # fk.py's _SHIFT
_SHIFT_B = 1.2360679775
_NA = 40                      # fk.py's _NA
_ANGLE_TOL = 1e-7
_SEED_IMAG = 0.05
_DEGREE16_TOL = 1e-6
_NEWTON_ITERS = 40
_SEED_RESIDUAL = 1e-2         # seeds refined: torus residuals (fk.py's g, over b^4) below this


# ----------------------------------------------------------------------------------------------
# Inverse kinematics (ik.py)
# ----------------------------------------------------------------------------------------------
@jit(inline="always")
def _frame(params, i, x, y, z):
    """(p_u, p_v, p_w) of leg i (Stamper's Eq. 3.1)."""
    c, s = params[P_COS1 + i], params[P_SIN1 + i]
    return c * x + s * y - params[P_R], -s * x + c * y - params[P_S], z


@jit(inline="always")
def _wrap(angle):
    return np.pi - np.mod(np.pi - angle, 2.0 * np.pi)


@jit(inline="always")
def _acos(v):
    """ik.py's ``_acos``: NaN beyond 1 + 1e-12, clipped within."""
    if not (abs(v) <= _REACH):
        return np.nan
    return math.acos(min(max(v, -1.0), 1.0))


@jit(inline="always")
def _sign(v):
    return 1.0 if v > 0.0 else (-1.0 if v < 0.0 else 0.0)


@jit
def _leg_ik(params, i, x, y, z, mode):
    """Leg i in working mode ``mode``: (ok, theta_1 in (-pi, pi], theta_2, theta_3)."""
    a, b = params[P_A], params[P_B]
    pu, pv, pw = _frame(params, i, x, y, z)
    acos3 = _acos((pv + params[P_F]) / b)
    qu, qw = pu + params[P_C], pw
    q = math.hypot(qu, qw)
    psi = math.atan2(qw, qu)
    th3 = acos3 if mode < 2 else -acos3
    rho = params[P_D] + b * math.sin(th3)
    alpha = _acos((q * q + a * a - rho * rho) / (2.0 * a * q))
    th1 = psi - alpha if mode % 2 == 0 else psi + alpha
    if not (math.isfinite(th1) and math.isfinite(th3)):
        return False, np.nan, np.nan, np.nan
    du, dw = qu - a * math.cos(th1), qw - a * math.sin(th1)
    sg = _sign(rho)
    th2 = math.atan2(sg * dw, sg * du)
    return True, _wrap(th1), th2, th3


@jit
def ik_point(params, x, y, z, m0, m1, m2, out):
    """theta_1, theta_2, theta_3 of each leg in its mode into ``out[leg, 0..2]`` (shape (3, 3);
    NaN where unreachable); returns whether every leg reaches (x, y, z)."""
    modes = (m0, m1, m2)
    every = True
    for i in range(3):
        ok, t1, t2, t3 = _leg_ik(params, i, x, y, z, modes[i])
        out[i, 0], out[i, 1], out[i, 2] = t1, t2, t3
        every = every and ok
    return every


# ----------------------------------------------------------------------------------------------
# Manipulability (jacobian.py's JacobianParts: omega = type2 * type1)
# ----------------------------------------------------------------------------------------------
@jit(inline="always")
def _column(params, i, x, y, mode):
    """The (x, y)-only part of leg i: (ok, q_u, sin t3, rho cos t3, rho^2, a^2 - rho^2)."""
    a, b = params[P_A], params[P_B]
    pu, pv, _ = _frame(params, i, x, y, 0.0)
    ct3 = (pv + params[P_F]) / b
    ok = abs(ct3) <= _REACH
    ct3 = min(max(ct3, -1.0), 1.0)
    st3 = math.sqrt(1.0 - ct3 * ct3)
    if mode >= 2:
        st3 = -st3
    rho = params[P_D] + b * st3
    return ok, pu + params[P_C], st3, rho * ct3, rho * rho, a * a - rho * rho


@jit(inline="always")
def _row(a, inv2a, s1, cs, sn, z, zz, qu, st3, ctr, rho2, kk):
    """One leg at height z from its column part: (ok, row of A times rho q2, b_i rho,
    rho^2 q2)."""
    q2 = qu * qu + zz
    m = (q2 + kk) * inv2a
    mm = m * m
    ok = (q2 > 0.0) & (mm <= q2 * _REACH2)
    h = math.sqrt(max(q2 - mm, 0.0))
    g = q2 - a * m
    ah = s1 * a * h
    lu = st3 * (qu * g + ah * z)
    lw = st3 * (z * g - ah * qu)
    lv = ctr * q2
    return ok, cs * lu - sn * lv, sn * lu + cs * lv, lw, -ah * st3, rho2 * q2


@jit(inline="always")
def _det3(a00, a01, a02, a10, a11, a12, a20, a21, a22):
    return (a00 * (a11 * a22 - a12 * a21) - a01 * (a10 * a22 - a12 * a20)
            + a02 * (a10 * a21 - a11 * a20))


@jit(inline="always")
def _omega(params, modes, x, y, z):
    a = params[P_A]
    inv2a = 0.5 / a
    zz = z * z
    ok0, qu0, st0, cr0, r0, k0 = _column(params, 0, x, y, modes[0])
    ok1, qu1, st1, cr1, r1, k1 = _column(params, 1, x, y, modes[1])
    ok2, qu2, st2, cr2, r2, k2 = _column(params, 2, x, y, modes[2])
    v0, a00, a01, a02, b0, d0 = _row(a, inv2a, -1.0 if modes[0] % 2 == 0 else 1.0,
                                     params[P_COS1], params[P_SIN1], z, zz, qu0, st0, cr0, r0, k0)
    v1, a10, a11, a12, b1, d1 = _row(a, inv2a, -1.0 if modes[1] % 2 == 0 else 1.0,
                                     params[P_COS1 + 1], params[P_SIN1 + 1], z, zz, qu1, st1, cr1,
                                     r1, k1)
    v2, a20, a21, a22, b2, d2 = _row(a, inv2a, -1.0 if modes[2] % 2 == 0 else 1.0,
                                     params[P_COS1 + 2], params[P_SIN1 + 2], z, zz, qu2, st2, cr2,
                                     r2, k2)
    if not (ok0 and ok1 and ok2 and v0 and v1 and v2):
        return np.nan
    return _det3(a00, a01, a02, a10, a11, a12, a20, a21, a22) * (b0 * b1 * b2) / (d0 * d1 * d2)


@jit(inline="always")
def _table_column(params, modes, x0, y0, step, nx, j, tab, good):
    """Column ``j`` (``ix + nx iy``) of the maps' per-column table: each leg's (x, y)-only part
    (:func:`_column`) into ``tab[5 i : 5 i + 5, j]``, and whether every leg can reach some z
    there into ``good[j]``."""
    iy = j // nx
    x = x0 + (j - iy * nx) * step
    y = y0 + iy * step
    every = True
    for i in range(3):
        ok, qu, st3, ctr, rho2, kk = _column(params, i, x, y, modes[i])
        tab[5 * i, j], tab[5 * i + 1, j], tab[5 * i + 2, j] = qu, st3, ctr
        tab[5 * i + 3, j], tab[5 * i + 4, j] = rho2, kk
        every = every and ok
    good[j] = every


@jit(inline="always")
def _table_point(a, inv2a, s10, s11, s12, c0, c1, c2, n0, n1, n2, z, zz, tab, j):
    """``(omega, every leg reaches)`` at height ``z`` of table column ``j`` (:func:`_row` of
    each leg, one division)."""
    v0, a00, a01, a02, b0, d0 = _row(a, inv2a, s10, c0, n0, z, zz, tab[0, j],
                                     tab[1, j], tab[2, j], tab[3, j], tab[4, j])
    v1, a10, a11, a12, b1, d1 = _row(a, inv2a, s11, c1, n1, z, zz, tab[5, j],
                                     tab[6, j], tab[7, j], tab[8, j], tab[9, j])
    v2, a20, a21, a22, b2, d2 = _row(a, inv2a, s12, c2, n2, z, zz, tab[10, j],
                                     tab[11, j], tab[12, j], tab[13, j], tab[14, j])
    w = (_det3(a00, a01, a02, a10, a11, a12, a20, a21, a22) * (b0 * b1 * b2)
         / (d0 * d1 * d2))
    return w, v0 & v1 & v2


@jit
def omega_point(params, x, y, z, m0, m1, m2):
    """The manipulability omega = det A prod b_i at (x, y, z) in the modes (NaN where a leg
    does not reach)."""
    return _omega(params, (m0, m1, m2), x, y, z)


@jit(parallel=True)
def omega_map(params, m0, m1, m2, x0, y0, z0, step, nx, ny, nz, threshold, out):
    """``out[iz, iy, ix]`` = omega at (x0 + ix step, y0 + iy step, z0 + iz step) where every
    leg reaches and ``|omega| >= threshold``, else 0.0 (the planar maps' rule: 0 = unusable).

    The (x, y)-only part of each leg (theta_3, the forearm) is computed once per column into a
    table; the z-slices then run in parallel, one division a point."""
    modes = (m0, m1, m2)
    a = params[P_A]
    inv2a = 0.5 / a
    ncol = nx * ny
    tab = np.empty((15, ncol))
    good = np.empty(ncol, dtype=np.bool_)
    for j in prange(ncol):
        _table_column(params, modes, x0, y0, step, nx, j, tab, good)
    s10 = -1.0 if m0 % 2 == 0 else 1.0
    s11 = -1.0 if m1 % 2 == 0 else 1.0
    s12 = -1.0 if m2 % 2 == 0 else 1.0
    c0, c1, c2 = params[P_COS1], params[P_COS1 + 1], params[P_COS1 + 2]
    n0, n1, n2 = params[P_SIN1], params[P_SIN1 + 1], params[P_SIN1 + 2]
    for iz in prange(nz):
        z = z0 + iz * step
        zz = z * z
        for iy in range(ny):
            base = iy * nx
            for ix in range(nx):
                j = base + ix
                w, v = _table_point(a, inv2a, s10, s11, s12, c0, c1, c2, n0, n1, n2, z, zz,
                                    tab, j)
                usable = good[j] & v & (abs(w) >= threshold)
                out[iz, iy, ix] = w if usable else 0.0


@jit
def omega_map_into(params, m0, m1, m2, x0, y0, z0, step, nx, ny, nz, threshold, tab, good,
                   out):
    """:func:`omega_map` in one thread, into the caller's buffers: ``tab`` (15, >= nx ny) and
    ``good`` (>= nx ny) for the per-column table, ``out`` (nz, ny, nx) for the map. The same
    operations in the same order, so the same values bit for bit; for a loop that is itself
    parallel over designs (:mod:`samm.sweep._spatial_kernels`), where a parallel map would
    nest."""
    modes = (m0, m1, m2)
    a = params[P_A]
    inv2a = 0.5 / a
    for j in range(nx * ny):
        _table_column(params, modes, x0, y0, step, nx, j, tab, good)
    s10 = -1.0 if m0 % 2 == 0 else 1.0
    s11 = -1.0 if m1 % 2 == 0 else 1.0
    s12 = -1.0 if m2 % 2 == 0 else 1.0
    c0, c1, c2 = params[P_COS1], params[P_COS1 + 1], params[P_COS1 + 2]
    n0, n1, n2 = params[P_SIN1], params[P_SIN1 + 1], params[P_SIN1 + 2]
    for iz in range(nz):
        z = z0 + iz * step
        zz = z * z
        for iy in range(ny):
            base = iy * nx
            for ix in range(nx):
                j = base + ix
                w, v = _table_point(a, inv2a, s10, s11, s12, c0, c1, c2, n0, n1, n2, z, zz,
                                    tab, j)
                usable = good[j] & v & (abs(w) >= threshold)
                out[iz, iy, ix] = w if usable else 0.0


# ----------------------------------------------------------------------------------------------
# Tracking FK (jacobian.py's track)
# ----------------------------------------------------------------------------------------------
@jit(inline="always")
def _parts(params, modes, x, y, z, ctheta, stheta, rows, rhs):
    """The rows of A times ``rho_i q2_i`` into ``rows`` and the matching right-hand side
    ``q2_i rho_i b_i wrap(theta_i - theta_IK,i)`` into ``rhs`` (the module docstring's algebra:
    the arm's direction ``e(theta_1) q2 = (m q_u - s1 h z, m z + s1 h q_u)``, the angle error
    one atan2 against (cos theta_i, sin theta_i)); returns (every leg reaches, max |error|)."""
    a = params[P_A]
    inv2a = 0.5 / a
    zz = z * z
    worst = 0.0
    every = True
    for i in range(3):
        s1 = -1.0 if modes[i] % 2 == 0 else 1.0
        ok3, qu, st3, ctr, _, kk = _column(params, i, x, y, modes[i])
        q2 = qu * qu + zz
        m = (q2 + kk) * inv2a
        mm = m * m
        ok = ok3 and q2 > 0.0 and mm <= q2 * _REACH2
        h = math.sqrt(max(q2 - mm, 0.0))
        g = q2 - a * m
        ah = s1 * a * h
        lu = st3 * (qu * g + ah * z)
        lw = st3 * (z * g - ah * qu)
        lv = ctr * q2
        c, s = params[P_COS1 + i], params[P_SIN1 + i]
        rows[i, 0], rows[i, 1], rows[i, 2] = c * lu - s * lv, s * lu + c * lv, lw
        eu, ew = m * qu - s1 * h * z, m * z + s1 * h * qu
        err = math.atan2(stheta[i] * eu - ctheta[i] * ew, ctheta[i] * eu + stheta[i] * ew)
        worst = max(worst, abs(err))
        rhs[i] = -ah * st3 * q2 * err
        every = every and ok
    return every, worst


@jit(inline="always")
def _solve3(m, r, out):
    """``m out = r`` by Cramer's rule; False where det m is 0 or not finite."""
    det = _det3(m[0, 0], m[0, 1], m[0, 2], m[1, 0], m[1, 1], m[1, 2], m[2, 0], m[2, 1], m[2, 2])
    if det == 0.0 or not math.isfinite(det):
        return False
    out[0] = _det3(r[0], m[0, 1], m[0, 2], r[1], m[1, 1], m[1, 2], r[2], m[2, 1], m[2, 2]) / det
    out[1] = _det3(m[0, 0], r[0], m[0, 2], m[1, 0], r[1], m[1, 2], m[2, 0], r[2], m[2, 2]) / det
    out[2] = _det3(m[0, 0], m[0, 1], r[0], m[1, 0], m[1, 1], r[1], m[2, 0], m[2, 1], r[2]) / det
    return True


@jit
def track(params, theta, p_prev, m0, m1, m2, tol, max_iter, out):
    """Newton's method from ``p_prev`` to the pose of motor angles ``theta`` in the modes:
    ``p <- p + A^-1 (b * wrap(theta - theta_IK(p)))`` (jacobian.py's track, without
    trigonometry but one atan2 a leg a step); the pose into ``out`` (3,).

    Returns the number of Newton steps taken when the angle error fell to ``tol`` (>= 0), else
    a negative code: ``TRACK_NO_CONVERGENCE`` (``max_iter`` steps), ``TRACK_UNREACHABLE``
    (a leg left its reach), ``TRACK_SINGULAR`` (det A = 0).
    """
    modes = (m0, m1, m2)
    rows = np.empty((3, 3))
    berr = np.empty(3)
    step = np.empty(3)
    ctheta = np.empty(3)
    stheta = np.empty(3)
    for i in range(3):
        ctheta[i], stheta[i] = math.cos(theta[i]), math.sin(theta[i])
    x, y, z = p_prev[0], p_prev[1], p_prev[2]
    code = TRACK_NO_CONVERGENCE
    for it in range(max_iter + 1):
        ok, worst = _parts(params, modes, x, y, z, ctheta, stheta, rows, berr)
        if not ok:
            code = TRACK_UNREACHABLE
            break
        if worst <= tol:
            code = it
            break
        if it == max_iter:
            break
        if not _solve3(rows, berr, step):
            code = TRACK_SINGULAR
            break
        x, y, z = x + step[0], y + step[1], z + step[2]
    out[0], out[1], out[2] = x, y, z
    return code


# ----------------------------------------------------------------------------------------------
# Forward kinematics with every real pose (fk.py)
# ----------------------------------------------------------------------------------------------
@jit(inline="always")
def _trig(t, cs, sn):
    """cos and sin of ``2 atan(t) + shift`` (``cs``, ``sn`` its cosine and sine)."""
    inv = 1.0 / (1.0 + t * t)
    c0, s0 = (1.0 - t * t) * inv, 2.0 * t * inv
    return c0 * cs - s0 * sn, s0 * cs + c0 * sn


@jit
def _centres(params, theta, cen):
    """fk.py's leg_centres into ``cen`` (3, 3)."""
    a = params[P_A]
    for i in range(3):
        c, s = params[P_COS1 + i], params[P_SIN1 + i]
        k0 = params[P_R] - params[P_C] + a * math.cos(theta[i])
        k1 = params[P_S] - params[P_F]
        cen[i, 0] = c * k0 - s * k1
        cen[i, 1] = s * k0 + c * k1
        cen[i, 2] = a * math.sin(theta[i])


# the eliminant's constants (fk.py's _Eliminant) in one vector
_E_CA, _E_CB, _E_CG = 0, 3, 6
_E_NG, _E_MINV = 9, 11
_E_SF, _E_DH, _E_RATIO, _E_KB, _E_KG, _E_DC, _E_DG = 15, 16, 17, 18, 19, 20, 22
_E_N = 24


@jit
def _eliminant_constants(params, cen, al, be, ga, el):
    for k in range(3):
        el[_E_CA + k], el[_E_CB + k], el[_E_CG + k] = cen[al, k], cen[be, k], cen[ga, k]
    el[_E_NG], el[_E_NG + 1] = -params[P_SIN1 + ga], params[P_COS1 + ga]
    n00, n01 = -params[P_SIN1 + al], params[P_COS1 + al]
    n10, n11 = -params[P_SIN1 + be], params[P_COS1 + be]
    det = n00 * n11 - n01 * n10
    el[_E_MINV], el[_E_MINV + 1] = n11 / det, -n01 / det
    el[_E_MINV + 2], el[_E_MINV + 3] = -n10 / det, n00 / det
    el[_E_SF] = params[P_S] - params[P_F]
    dh = cen[be, 2] - cen[al, 2]
    el[_E_DH] = dh
    el[_E_RATIO] = (cen[ga, 2] - cen[al, 2]) / dh if dh != 0.0 else 0.0
    ca2 = cen[al, 0] ** 2 + cen[al, 1] ** 2 + cen[al, 2] ** 2
    el[_E_KB] = cen[be, 0] ** 2 + cen[be, 1] ** 2 + cen[be, 2] ** 2 - ca2
    el[_E_KG] = cen[ga, 0] ** 2 + cen[ga, 1] ** 2 + cen[ga, 2] ** 2 - ca2
    for k in range(2):
        el[_E_DC + k] = cen[be, k] - cen[al, k]
        el[_E_DG + k] = cen[ga, k] - cen[al, k]


@jit(inline="always")
def _pose(params, el, ca, sa, cb, sb):
    """(x, y, K) from the two legs' theta_3 (fk.py's _Eliminant.pose); real or complex."""
    b, big_d = params[P_B], params[P_D]
    r0, r1 = b * ca + el[_E_SF], b * cb + el[_E_SF]
    x = el[_E_MINV] * r0 + el[_E_MINV + 1] * r1
    y = el[_E_MINV + 2] * r0 + el[_E_MINV + 3] * r1
    k = el[_E_KB] - 2.0 * (x * el[_E_DC] + y * el[_E_DC + 1]) - 2.0 * big_d * b * (sb - sa)
    return x, y, k


@jit(inline="always")
def _values(params, el, ca, sa, cb, sb):
    """F1, F2 (fk.py's _Eliminant.values)."""
    b, big_d = params[P_B], params[P_D]
    x, y, k = _pose(params, el, ca, sa, cb, sb)
    dx, dy = x - el[_E_CA], y - el[_E_CA + 1]
    m = dx * dx + dy * dy + el[_E_CA + 2] ** 2 - b * b - big_d * big_d - 2.0 * big_d * b * sa
    dh = el[_E_DH]
    f1 = k * k - 4.0 * dh * el[_E_CA + 2] * k + 4.0 * dh * dh * m
    lin = el[_E_KG] - 2.0 * (x * el[_E_DG] + y * el[_E_DG + 1]) - el[_E_RATIO] * k
    sg = sa + lin / (2.0 * big_d * b)
    cg = (x * el[_E_NG] + y * el[_E_NG + 1] - el[_E_SF]) / b
    return f1, sg * sg + cg * cg - 1.0


@jit
def _quartics(params, el, ta, nodes, q1, q2, v1, v2):
    """Coefficients (ascending) in t_beta of F1, F2 times (1 + t_beta^2)^2 at t_alpha = ta
    (complex), by the 5-point DFT on ``nodes`` (rows: cos, sin of theta_3beta, weight, node,
    its conjugate); ``v1``, ``v2`` (5,) are scratch."""
    ca, sa = _trig(ta, math.cos(_SHIFT_A), math.sin(_SHIFT_A))
    for j in range(5):
        f1, f2 = _values(params, el, ca, sa, nodes[0, j], nodes[1, j])
        v1[j], v2[j] = f1 * nodes[2, j], f2 * nodes[2, j]
    for k in range(5):
        s1 = 0j
        s2 = 0j
        for j in range(5):
            tw = nodes[4, (j * k) % 5]
            s1 += v1[j] * tw
            s2 += v2[j] * tw
        q1[k], q2[k] = s1 / 5.0, s2 / 5.0


@jit
def _quartic_nodes():
    nodes = np.empty((5, 5), dtype=np.complex128)
    cs, sn = math.cos(_SHIFT_B), math.sin(_SHIFT_B)
    for j in range(5):
        u = complex(math.cos(2.0 * math.pi * j / 5.0), math.sin(2.0 * math.pi * j / 5.0))
        cb, sb = _trig(u, cs, sn)
        w = 1.0 + u * u
        nodes[0, j], nodes[1, j], nodes[2, j], nodes[3, j] = cb, sb, w * w, u
        nodes[4, j] = u.conjugate()
    return nodes


@jit(inline="always")
def _cabs1(z):
    return abs(z.real) + abs(z.imag)


@jit
def _sylvester_det(p1, p2, mat):
    """The resultant of two quartics (ascending coefficients): the determinant of their 4x4
    Bezout matrix, which equals that of the 8x8 Sylvester matrix fk.py takes (Gaussian
    elimination with partial pivoting)."""
    mat[:, :] = 0j
    for p in range(5):
        for q in range(p):
            mpq = p1[p] * p2[q] - p1[q] * p2[p]
            for k in range(p - q):
                mat[q + k, p - 1 - k] += mpq
    det = 1.0 + 0j
    for c in range(4):
        piv = c
        best = _cabs1(mat[c, c])
        for r in range(c + 1, 4):
            v = _cabs1(mat[r, c])
            if v > best:
                best, piv = v, r
        if best == 0.0:
            return 0j
        if piv != c:
            for j in range(c, 4):
                mat[c, j], mat[piv, j] = mat[piv, j], mat[c, j]
            det = -det
        d = mat[c, c]
        det *= d
        inv = 1.0 / d
        for r in range(c + 1, 4):
            f = mat[r, c] * inv
            for j in range(c + 1, 4):
                mat[r, j] -= f * mat[c, j]
    return det


@jit
def _eliminant(params, el, nodes, n, power, coef):
    """Coefficients (ascending, real) of ``det Sylvester(t) (1 + t^2)^power`` into
    ``coef[:n]``, from n samples half a step off the n-th roots of unity (fk.py's _eliminant).
    """
    tw = np.empty(2 * n, dtype=np.complex128)   # exp(-i pi m / n)
    for m in range(2 * n):
        tw[m] = complex(math.cos(math.pi * m / n), -math.sin(math.pi * m / n))
    vals = np.empty(n, dtype=np.complex128)
    q1 = np.empty(5, dtype=np.complex128)
    q2 = np.empty(5, dtype=np.complex128)
    v1 = np.empty(5, dtype=np.complex128)
    v2 = np.empty(5, dtype=np.complex128)
    mat = np.empty((4, 4), dtype=np.complex128)
    for j in range(n):
        node = tw[(2 * j + 1) % (2 * n)].conjugate()
        _quartics(params, el, node, nodes, q1, q2, v1, v2)
        w = 1.0 + node * node
        wp = 1.0 + 0j
        for _ in range(power):
            wp *= w
        vals[j] = _sylvester_det(q1, q2, mat) * wp
    for k in range(n):
        s = 0j
        for j in range(n):
            s += vals[j] * tw[((2 * j + 1) * k) % (2 * n)]
        coef[k] = s.real / n


@jit
def _real_roots(p, deg, tol, roots, out, start):
    """fk.py's _seeds: real parts of the roots of ``sum_k p[k] t^k`` (real ``p[:deg + 1]``)
    within ``tol (1 + |re|)`` of the real axis, appended to ``out`` from ``start``; returns the
    new end."""
    hi = deg
    while hi >= 0 and p[hi] == 0.0:
        hi -= 1
    if hi < 1:
        return start
    for k in range(hi + 1):
        if not math.isfinite(p[k]):
            return start
    lo = 0
    while p[lo] == 0.0:
        lo += 1
    n = start
    for _ in range(lo):   # zero roots (numpy.roots strips them)
        out[n] = 0.0
        n += 1
    pc = np.empty(hi - lo + 1, dtype=np.complex128)
    for k in range(lo, hi + 1):
        pc[k - lo] = p[k]
    poly_roots(pc, hi - lo, roots)
    for k in range(hi - lo):
        r = roots[k]
        if abs(r.imag) <= tol * (1.0 + abs(r.real)):
            out[n] = r.real
            n += 1
    return n


@jit(inline="always")
def _torus(params, cen, px, py, pz, g, jac):
    """fk.py's torus_residuals at p: g (3,) and its gradient jac (3, 3)."""
    b, big_d = params[P_B], params[P_D]
    b2 = b * b
    sf = params[P_S] - params[P_F]
    for i in range(3):
        dx, dy, dz = px - cen[i, 0], py - cen[i, 1], pz - cen[i, 2]
        s_val = dx * dx + dy * dy + dz * dz - b2 - big_d * big_d
        if big_d == 0.0:
            g[i] = s_val / b2
            jac[i, 0], jac[i, 1], jac[i, 2] = 2.0 * dx / b2, 2.0 * dy / b2, 2.0 * dz / b2
        else:
            nx, ny = -params[P_SIN1 + i], params[P_COS1 + i]
            v = px * nx + py * ny - sf
            b4 = b2 * b2
            g[i] = (s_val * s_val - 4.0 * big_d * big_d * (b2 - v * v)) / b4
            e = 8.0 * big_d * big_d * v
            jac[i, 0] = (4.0 * s_val * dx + e * nx) / b4
            jac[i, 1] = (4.0 * s_val * dy + e * ny) / b4
            jac[i, 2] = 4.0 * s_val * dz / b4


@jit
def _refine(params, cen, p, scale, g, jac, step):
    """Newton's method on the torus equations from ``p`` (3,), in place; whether it converged
    (fk.py's _refine: a step below 1e-13 scale)."""
    for _ in range(_NEWTON_ITERS):
        _torus(params, cen, p[0], p[1], p[2], g, jac)
        det = _det3(jac[0, 0], jac[0, 1], jac[0, 2], jac[1, 0], jac[1, 1], jac[1, 2],
                    jac[2, 0], jac[2, 1], jac[2, 2])
        if not (abs(det) > 1e-300) or not _solve3(jac, g, step):
            return False
        if not (math.isfinite(step[0]) and math.isfinite(step[1]) and math.isfinite(step[2])):
            return False
        p[0] -= step[0]
        p[1] -= step[1]
        p[2] -= step[2]
        if max(abs(step[0]), abs(step[1]), abs(step[2])) <= 1e-13 * scale:
            return True
    return False


@jit
def _confirm(params, theta, p, modes):
    """The IK check of fk.py's _finish: every leg has a mode whose theta_1 is theta_i to
    1e-7 rad; the first such mode of each leg into ``modes`` (3,)."""
    for i in range(3):
        found = -1
        for m in range(4):
            ok, t1, _, _ = _leg_ik(params, i, p[0], p[1], p[2], m)
            if ok and abs(_wrap(t1 - theta[i])) <= _ANGLE_TOL:
                found = m
                break
        if found < 0:
            return False
        modes[i] = found
    return True


@jit
def _general_candidates(params, theta, cen, cands):
    """Seeds of the general case (fk.py's _general) into ``cands`` (n, 3); returns n."""
    a, b, big_d = params[P_A], params[P_B], params[P_D]
    h0, h1, h2 = a * math.sin(theta[0]), a * math.sin(theta[1]), a * math.sin(theta[2])
    al, be, ga = 0, 1, 2
    best = abs(h1 - h0)
    if abs(h2 - h0) > best:
        al, be, ga, best = 0, 2, 1, abs(h2 - h0)
    if abs(h2 - h1) > best:
        al, be, ga = 1, 2, 0
    el = np.empty(_E_N)
    _eliminant_constants(params, cen, al, be, ga, el)
    nodes = _quartic_nodes()
    coef = np.empty(2 * _NA)
    _eliminant(params, el, nodes, _NA, 8, coef)
    scale = 0.0
    tail = 0.0
    for k in range(_NA):
        scale = max(scale, abs(coef[k]))
        if k >= 17:
            tail = max(tail, abs(coef[k]))
    if scale == 0.0 or not math.isfinite(scale):
        return 0
    deg = 16
    if not (tail <= _DEGREE16_TOL * scale):   # the full degree-32 eliminant
        _eliminant(params, el, nodes, 2 * _NA, 16, coef)
        deg = 32
        scale = 0.0
        for k in range(deg + 1):
            scale = max(scale, abs(coef[k]))
    poly = np.empty(deg + 1)
    for k in range(deg + 1):
        poly[k] = coef[k] / scale
    roots = np.empty(deg, dtype=np.complex128)
    ta = np.empty(deg)
    nta = _real_roots(poly, deg, _SEED_IMAG, roots, ta, 0)
    q1 = np.empty(5, dtype=np.complex128)
    q2 = np.empty(5, dtype=np.complex128)
    v1 = np.empty(5, dtype=np.complex128)
    v2 = np.empty(5, dtype=np.complex128)
    r1 = np.empty(5)
    r2 = np.empty(5)
    ub = np.empty(8)
    cas, sas = math.cos(_SHIFT_A), math.sin(_SHIFT_A)
    cbs, sbs = math.cos(_SHIFT_B), math.sin(_SHIFT_B)
    far = abs(el[_E_DH]) > 1e-6 * a
    n = 0
    for it in range(nta):
        t = ta[it]
        _quartics(params, el, complex(t, 0.0), nodes, q1, q2, v1, v2)
        for k in range(5):
            r1[k], r2[k] = q1[k].real, q2[k].real
        nu = _real_roots(r1, 4, _SEED_IMAG, roots, ub, 0)
        nu = _real_roots(r2, 4, _SEED_IMAG, roots, ub, nu)
        ca, sa = _trig(t, cas, sas)
        for iu in range(nu):
            cb, sb = _trig(ub[iu], cbs, sbs)
            x, y, k = _pose(params, el, ca, sa, cb, sb)
            dx, dy = x - el[_E_CA], y - el[_E_CA + 1]
            rad = b * b + big_d * big_d + 2.0 * big_d * b * sa - (dx * dx + dy * dy)
            root = math.sqrt(max(rad, 0.0))
            zs = (el[_E_CA + 2] + root, el[_E_CA + 2] - root, k / (2.0 * el[_E_DH]))
            for iz in range(3 if far else 2):
                z = zs[iz]
                if math.isfinite(x) and math.isfinite(y) and math.isfinite(z):
                    cands[n, 0], cands[n, 1], cands[n, 2] = x, y, z
                    n += 1
    return n


@jit
def _sphere_candidates(params, cen, cands):
    """d + e = 0: the two points of three spheres of radius b (fk.py's _spheres)."""
    b = params[P_B]
    r00, r01, r02 = 2.0 * (cen[1, 0] - cen[0, 0]), 2.0 * (cen[1, 1] - cen[0, 1]), \
        2.0 * (cen[1, 2] - cen[0, 2])
    r10, r11, r12 = 2.0 * (cen[2, 0] - cen[0, 0]), 2.0 * (cen[2, 1] - cen[0, 1]), \
        2.0 * (cen[2, 2] - cen[0, 2])
    n0 = cen[0, 0] ** 2 + cen[0, 1] ** 2 + cen[0, 2] ** 2
    h0 = cen[1, 0] ** 2 + cen[1, 1] ** 2 + cen[1, 2] ** 2 - n0
    h1 = cen[2, 0] ** 2 + cen[2, 1] ** 2 + cen[2, 2] ** 2 - n0
    dx, dy, dz = r01 * r12 - r02 * r11, r02 * r10 - r00 * r12, r00 * r11 - r01 * r10
    norm = math.sqrt(dx * dx + dy * dy + dz * dz)
    if norm < 1e-12 * b * b:
        return 0
    dx, dy, dz = dx / norm, dy / norm, dz / norm
    # the least-norm solution of the two plane equations: rows^T (rows rows^T)^-1 rhs
    g00 = r00 * r00 + r01 * r01 + r02 * r02
    g01 = r00 * r10 + r01 * r11 + r02 * r12
    g11 = r10 * r10 + r11 * r11 + r12 * r12
    gd = g00 * g11 - g01 * g01
    w0 = (g11 * h0 - g01 * h1) / gd
    w1 = (g00 * h1 - g01 * h0) / gd
    bx, by, bz = w0 * r00 + w1 * r10, w0 * r01 + w1 * r11, w0 * r02 + w1 * r12
    ox, oy, oz = bx - cen[0, 0], by - cen[0, 1], bz - cen[0, 2]
    bq = dx * ox + dy * oy + dz * oz
    disc = bq * bq - (ox * ox + oy * oy + oz * oz - b * b)
    if disc < -1e-12 * b * b:
        return 0
    root = math.sqrt(max(disc, 0.0))
    for k in range(2):
        t = -bq + (root if k == 0 else -root)
        cands[k, 0], cands[k, 1], cands[k, 2] = bx + t * dx, by + t * dy, bz + t * dz
    return 2


@jit
def fk_all(params, theta, out, modes_out):
    """Every real pose for the motor angles theta (fk.py's fk): the poses into ``out`` (n, 3),
    sorted by z then x then y, their working modes into ``modes_out`` (n, 3); returns n (at
    most ``out.shape[0]``)."""
    cen = np.empty((3, 3))
    _centres(params, theta, cen)
    if params[P_D] == 0.0:
        cands = np.empty((2, 3))
        nc = _sphere_candidates(params, cen, cands)
    else:
        cands = np.empty((16 * 8 * 3 + 32 * 8 * 3, 3))
        nc = _general_candidates(params, theta, cen, cands)
    scale = params[P_A] + params[P_B] + abs(params[P_C]) + abs(params[P_R]) + abs(params[P_D])
    g = np.empty(3)
    jac = np.empty((3, 3))
    step = np.empty(3)
    p = np.empty(3)
    modes = np.empty(3, dtype=np.int64)
    seen = np.empty((nc, 3))   # converged points that failed the IK check
    nseen = 0
    cap = out.shape[0]
    n = 0
    kept = np.empty(nc, dtype=np.int64)
    nk = 0
    for c in range(nc):
        # a seed far from all three tori (a t_beta root of one quartic only, z's other branch)
        # is not refined: fk.py refines it too, and it converges to a pose a good seed gives
        _torus(params, cen, cands[c, 0], cands[c, 1], cands[c, 2], g, jac)
        if not (max(abs(g[0]), abs(g[1]), abs(g[2])) <= _SEED_RESIDUAL):
            continue
        same = False   # a seed met before (a t_beta root of both quartics) refines the same
        for kk in range(nk):
            k = kept[kk]
            if max(abs(cands[k, 0] - cands[c, 0]), abs(cands[k, 1] - cands[c, 1]),
                   abs(cands[k, 2] - cands[c, 2])) <= 1e-12 * scale:
                same = True
                break
        if same:
            continue
        kept[nk] = c
        nk += 1
        p[0], p[1], p[2] = cands[c, 0], cands[c, 1], cands[c, 2]
        if not _refine(params, cen, p, scale, g, jac, step):
            continue
        dup = False   # one pose per 1e-8 scale (fk.py merges after its IK check)
        for k in range(n):
            if max(abs(out[k, 0] - p[0]), abs(out[k, 1] - p[1]),
                   abs(out[k, 2] - p[2])) <= 1e-8 * scale:
                dup = True
                break
        if not dup:
            for k in range(nseen):
                if max(abs(seen[k, 0] - p[0]), abs(seen[k, 1] - p[1]),
                       abs(seen[k, 2] - p[2])) <= 1e-8 * scale:
                    dup = True
                    break
        if dup:
            continue
        if not _confirm(params, theta, p, modes):
            seen[nseen, 0], seen[nseen, 1], seen[nseen, 2] = p[0], p[1], p[2]
            nseen += 1
            continue
        if n < cap:
            out[n, 0], out[n, 1], out[n, 2] = p[0], p[1], p[2]
            modes_out[n, 0], modes_out[n, 1], modes_out[n, 2] = modes[0], modes[1], modes[2]
            n += 1
    for i in range(1, n):   # insertion sort by (z, x, y)
        k = i
        while k > 0 and (out[k - 1, 2], out[k - 1, 0], out[k - 1, 1]) > \
                (out[k, 2], out[k, 0], out[k, 1]):
            for j in range(3):
                out[k - 1, j], out[k, j] = out[k, j], out[k - 1, j]
                modes_out[k - 1, j], modes_out[k, j] = modes_out[k, j], modes_out[k - 1, j]
            k -= 1
    return n
