"""Numba kernels of the planar 3-RPR mechanism.

Kernels take a packed parameter vector (its layout: :mod:`samm.mechanisms.rpr3._params`) and
plain scalars or arrays, validate nothing and allocate as little as they can;
:mod:`samm.mechanisms.rpr3` validates and documents.
Angles are radians. Plate joints: A = H - e*u(phi+alpha), B = A + h2*u(phi), C = A + h1*u(phi+beta).
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from ..._jit import jit
from .._limits import limit_weights3
from .._linalg import inverse_condition_3x3
from .._planar._kernels import det3, wrench_prepare3
from .._roots import poly_roots
from ._params import (  # the layout and codes, also read without the kernels
    ALPHA,
    BETA,
    D_MAX,
    D_MIN,
    FK_RESIDUAL,
    H1,
    H2,
    MAX_SOLUTIONS,
    P_X,
    P_Y,
    Q_X,
    Q_Y,
    R_X,
    R_Y,
    TRACK_INVALID_LENGTHS,
    TRACK_MODE_CHANGE,
    TRACK_NO_CONVERGENCE,
    TRACK_OK,
    TRACK_SINGULAR,
    E,
)


@jit
def plate_point(params, x, y, phi):
    """Absolute plate joints (ax, ay, bx, by, cx, cy) of pose (x, y, phi)."""
    ax = x - params[E] * math.cos(phi + params[ALPHA])
    ay = y - params[E] * math.sin(phi + params[ALPHA])
    bx = ax + params[H2] * math.cos(phi)
    by = ay + params[H2] * math.sin(phi)
    cx = ax + params[H1] * math.cos(phi + params[BETA])
    cy = ay + params[H1] * math.sin(phi + params[BETA])
    return ax, ay, bx, by, cx, cy


@jit
def ik_point(params, x, y, phi):
    """Leg lengths (d1, d2, d3) of pose (x, y, phi)."""
    ax, ay, bx, by, cx, cy = plate_point(params, x, y, phi)
    d1 = math.hypot(ax - params[P_X], ay - params[P_Y])
    d2 = math.hypot(bx - params[Q_X], by - params[Q_Y])
    d3 = math.hypot(cx - params[R_X], cy - params[R_Y])
    return d1, d2, d3


@jit
def det_j_point(params, x, y, phi):
    """det J at pose (x, y, phi); NaN where a leg has zero length (its direction is undefined)."""
    ax, ay, bx, by, cx, cy = plate_point(params, x, y, phi)
    u1x = ax - params[P_X]
    u1y = ay - params[P_Y]
    u2x = bx - params[Q_X]
    u2y = by - params[Q_Y]
    u3x = cx - params[R_X]
    u3y = cy - params[R_Y]
    n1 = math.hypot(u1x, u1y)
    n2 = math.hypot(u2x, u2y)
    n3 = math.hypot(u3x, u3y)
    if n1 == 0.0 or n2 == 0.0 or n3 == 0.0:
        return math.nan
    # Third column: r_i x u_i with r_i = joint_i - H. Unnormalized rows, then divide once.
    m1 = (ax - x) * u1y - (ay - y) * u1x
    m2 = (bx - x) * u2y - (by - y) * u2x
    m3 = (cx - x) * u3y - (cy - y) * u3x
    return det3(u1x, u1y, m1, u2x, u2y, m2, u3x, u3y, m3) / (n1 * n2 * n3)


@jit
def ik_batch(params, poses, out):
    """Leg lengths of every pose: ``poses`` (n, 3) -> ``out`` (n, 3)."""
    for i in range(poses.shape[0]):
        d1, d2, d3 = ik_point(params, poses[i, 0], poses[i, 1], poses[i, 2])
        out[i, 0] = d1
        out[i, 1] = d2
        out[i, 2] = d3


@jit
def det_j_batch(params, poses, out):
    """det J of every pose: ``poses`` (n, 3) -> ``out`` (n,)."""
    for i in range(poses.shape[0]):
        out[i] = det_j_point(params, poses[i, 0], poses[i, 1], poses[i, 2])


# --------------------------------------------------------------------------------------------
# Forward kinematics.
#
# Unknowns: a = A - P and phi. Subtracting leg 1's closure |a|^2 = d1^2 from legs 2 and 3 gives
# two equations linear in a:  a . m_k(phi) = r_k(phi),  m_2 = h2 u(phi) - (Q - P),
# m_3 = h1 u(phi + beta) - (R - P),  r_k = (d_k^2 - d1^2 - |m_k|^2) / 2.  Solving them by Cramer's
# rule, a = n(phi) / det(phi), and putting a back into leg 1 leaves
#     f(phi) = |n(phi)|^2 - d1^2 det(phi)^2 = 0,
# a real trigonometric polynomial of degree 3 (the degree-4 terms cancel; det is of degree 1
# because u(phi) x u(phi + beta) is constant). With z = exp(i phi), z^3 f is a degree-6 polynomial
# whose roots on the unit circle are the real assembly modes: no tan(phi/2) substitution, so
# phi = +-pi needs no special care. Its coefficients are the exact DFT of 7 samples of f.
# --------------------------------------------------------------------------------------------

_N_SAMPLES = 7


@jit
def _fk_linear(params, d1s, d2s, d3s, phi):
    """Numerator (nx, ny) and determinant of a = A - P at angle phi, and f(phi)."""
    m1x, m1y, m2x, m2y, r1, r2 = _fk_rows(params, d1s, d2s, d3s, phi)
    det = m1x * m2y - m1y * m2x
    nx = m2y * r1 - m1y * r2
    ny = -m2x * r1 + m1x * r2
    return nx, ny, det, nx * nx + ny * ny - d1s * det * det


@jit
def _closure(params, d1, d2, d3, ax, ay, phi):
    """Residuals g (3) and their Jacobian (3x3) w.r.t. (ax, ay, phi) of the squared closures."""
    qx = params[Q_X] - params[P_X]
    qy = params[Q_Y] - params[P_Y]
    rx = params[R_X] - params[P_X]
    ry = params[R_Y] - params[P_Y]
    c = math.cos(phi)
    s = math.sin(phi)
    cb = math.cos(phi + params[BETA])
    sb = math.sin(phi + params[BETA])
    w2x = ax + params[H2] * c - qx
    w2y = ay + params[H2] * s - qy
    w3x = ax + params[H1] * cb - rx
    w3y = ay + params[H1] * sb - ry
    g1 = ax * ax + ay * ay - d1 * d1
    g2 = w2x * w2x + w2y * w2y - d2 * d2
    g3 = w3x * w3x + w3y * w3y - d3 * d3
    # d g / d phi: 2 w . v', v' = d v / d phi.
    p2 = 2.0 * params[H2] * (-w2x * s + w2y * c)
    p3 = 2.0 * params[H1] * (-w3x * sb + w3y * cb)
    return (
        g1, g2, g3,
        2.0 * ax, 2.0 * ay, 0.0,
        2.0 * w2x, 2.0 * w2y, p2,
        2.0 * w3x, 2.0 * w3y, p3,
    )


@jit
def _newton(params, d1, d2, d3, ax, ay, phi, max_iter, scale):
    """Newton's method on the closure equations.

    Returns (ax, ay, phi, ok); ok is False only if the iteration broke down (singular or
    non-finite system). Stops when the squared-closure residuals reach rounding level or the step
    does; callers judge the result by its inverse-kinematics residual.
    """
    tiny = 1e-15 * scale * scale
    for _ in range(max_iter):
        g1, g2, g3, j00, j01, j02, j10, j11, j12, j20, j21, j22 = _closure(
            params, d1, d2, d3, ax, ay, phi
        )
        if abs(g1) <= tiny and abs(g2) <= tiny and abs(g3) <= tiny:
            return ax, ay, phi, True
        det = det3(j00, j01, j02, j10, j11, j12, j20, j21, j22)
        if det == 0.0 or not math.isfinite(det):
            return ax, ay, phi, False
        # Cramer's rule for J * delta = g.
        dx = det3(g1, j01, j02, g2, j11, j12, g3, j21, j22) / det
        dy = det3(j00, g1, j02, j10, g2, j12, j20, g3, j22) / det
        dp = det3(j00, j01, g1, j10, j11, g2, j20, j21, g3) / det
        ax -= dx
        ay -= dy
        phi -= dp
        if abs(dx) + abs(dy) <= 1e-15 * scale and abs(dp) <= 1e-15:
            return ax, ay, phi, True
    return ax, ay, phi, math.isfinite(ax + ay + phi)


@jit
def _relative_residual(params, d1, d2, d3, x, y, phi):
    e1, e2, e3 = ik_point(params, x, y, phi)
    worst = max(abs(e1 - d1), abs(e2 - d2), abs(e3 - d3))
    return worst / max(d1, d2, d3)


@jit
def _wrap(phi):
    return math.atan2(math.sin(phi), math.cos(phi))


@jit
def fk_all(params, d1, d2, d3, out_poses, out_det):
    """Every real assembly mode for leg lengths (d1, d2, d3).

    Writes up to six poses (x_H, y_H, phi) into ``out_poses`` (6, 3), sorted by phi, and their
    det J into ``out_det`` (6,). Returns how many were found; -1 if f vanishes identically
    (a continuum of poses: an architecture singularity).
    """
    d1s = d1 * d1
    d2s = d2 * d2
    d3s = d3 * d3
    # Length scale of the problem, for tolerances.
    scale = (
        d1 + d2 + d3 + params[H1] + params[H2]
        + math.hypot(params[Q_X] - params[P_X], params[Q_Y] - params[P_Y])
        + math.hypot(params[R_X] - params[P_X], params[R_Y] - params[P_Y])
    )
    # Exact DFT of the degree-3 trigonometric polynomial from 7 samples.
    coef = np.zeros(4, dtype=np.complex128)
    fmag = 0.0
    for k in range(_N_SAMPLES):
        ph = 2.0 * math.pi * k / _N_SAMPLES
        nx, ny, det, f = _fk_linear(params, d1s, d2s, d3s, ph)
        fmag = max(fmag, nx * nx + ny * ny + d1s * det * det)
        for m in range(4):
            coef[m] += f * complex(math.cos(m * ph), -math.sin(m * ph))
    cmax = 0.0
    for m in range(4):
        coef[m] /= _N_SAMPLES
        cmax = max(cmax, abs(coef[m]))
    if cmax <= 1e-11 * fmag:
        return -1
    n = 3
    while n > 0 and abs(coef[n]) <= 1e-13 * cmax:
        n -= 1
    if n == 0:
        return 0
    # z^n f(z) = sum_k p_k z^k with p_k = c_{k-n}, c_{-m} = conj(c_m): its roots by Aberth's
    # iteration (samm.mechanisms._roots; the companion matrix's eigvals cost ~30 us a call).
    deg = 2 * n
    poly = np.empty(deg + 1, dtype=np.complex128)
    for k in range(deg + 1):
        m = k - n
        poly[k] = coef[m] if m >= 0 else np.conj(coef[-m])
    roots = np.empty(deg, dtype=np.complex128)
    poly_roots(poly, deg, roots)

    count = np.int64(0)  # not a literal 0: _fk_accept would compile for it, then for int64
    for j in range(deg):
        z = roots[j]
        if not (abs(abs(z) - 1.0) < 1e-3):
            continue
        phi = math.atan2(z.imag, z.real)
        m1x, m1y, m2x, m2y, r1, r2 = _fk_rows(params, d1s, d2s, d3s, phi)
        det = m1x * m2y - m1y * m2x
        n1 = math.hypot(m1x, m1y)
        n2 = math.hypot(m2x, m2y)
        if n1 <= 1e-2 * scale and n2 <= 1e-2 * scale and _congruent(params, d1s, d2s, d3s, scale):
            return -1
        nmax2 = max(n1, n2) ** 2
        if abs(det) > 1e-9 * nmax2:
            count = _fk_accept(params, d1, d2, d3, (m2y * r1 - m1y * r2) / det,
                               (-m2x * r1 + m1x * r2) / det, phi, scale, out_poses, out_det, count)
            if abs(det) > 1e-5 * nmax2:
                continue
        # (Nearly) degenerate angle: the two linear equations are (nearly) parallel, or one
        # (nearly) vanishes, so a = n/det is ill-conditioned and two modes may share this phi.
        # Their solution set is close to a line that leg 1's circle cuts in at most two points:
        # try both; Newton polishes them and duplicates merge.
        if n1 == 0.0 and n2 == 0.0:
            continue
        if n1 >= n2:
            mx, my, rr, nn = m1x, m1y, r1, n1
        else:
            mx, my, rr, nn = m2x, m2y, r2, n2
        ux = mx / nn
        uy = my / nn
        c = rr / nn  # the line a . u = c
        t2 = d1s - c * c
        if t2 < 0.0:
            continue
        t = math.sqrt(t2)
        count = _fk_accept(params, d1, d2, d3, c * ux - t * uy, c * uy + t * ux, phi, scale,
                           out_poses, out_det, count)
        count = _fk_accept(params, d1, d2, d3, c * ux + t * uy, c * uy - t * ux, phi, scale,
                           out_poses, out_det, count)
    return count


@jit
def _congruent(params, d1s, d2s, d3s, scale):
    """Whether base and plate are congruent at some angle with d1 = d2 = d3 (a circle of poses).

    Both rows m_2(phi), m_3(phi) vanish together only at the angle minimizing
    |m_2|^2 + |m_3|^2, which is the direction of h2 (Q - P) + h1 rot(-beta) (R - P); check there
    (the roots near such a multiple root are only good to ~eps^(1/4), so they cannot be used).
    """
    qx = params[Q_X] - params[P_X]
    qy = params[Q_Y] - params[P_Y]
    rx = params[R_X] - params[P_X]
    ry = params[R_Y] - params[P_Y]
    cb = math.cos(params[BETA])
    sb = math.sin(params[BETA])
    sx = params[H2] * qx + params[H1] * (cb * rx + sb * ry)
    sy = params[H2] * qy + params[H1] * (-sb * rx + cb * ry)
    phi = math.atan2(sy, sx)
    m1x, m1y, m2x, m2y, r1, r2 = _fk_rows(params, d1s, d2s, d3s, phi)
    tol = 1e-9 * scale
    return (math.hypot(m1x, m1y) <= tol and math.hypot(m2x, m2y) <= tol
            and abs(r1) <= tol * scale and abs(r2) <= tol * scale)


@jit
def _fk_rows(params, d1s, d2s, d3s, phi):
    """Rows m_2, m_3 and right-hand sides r_2, r_3 of the linear equations a . m_k = r_k."""
    qx = params[Q_X] - params[P_X]
    qy = params[Q_Y] - params[P_Y]
    rx = params[R_X] - params[P_X]
    ry = params[R_Y] - params[P_Y]
    m1x = params[H2] * math.cos(phi) - qx
    m1y = params[H2] * math.sin(phi) - qy
    m2x = params[H1] * math.cos(phi + params[BETA]) - rx
    m2y = params[H1] * math.sin(phi + params[BETA]) - ry
    r1 = 0.5 * (d2s - d1s - (m1x * m1x + m1y * m1y))
    r2 = 0.5 * (d3s - d1s - (m2x * m2x + m2y * m2y))
    return m1x, m1y, m2x, m2y, r1, r2


@jit
def _fk_accept(params, d1, d2, d3, ax, ay, phi, scale, out_poses, out_det, count):
    """Polish a candidate (a = A - P, phi), verify it, and insert it sorted by phi if new."""
    ax, ay, phi, ok = _newton(params, d1, d2, d3, ax, ay, phi, 12, scale)
    if not ok:
        return count
    phi = _wrap(phi)
    x = params[P_X] + ax + params[E] * math.cos(phi + params[ALPHA])
    y = params[P_Y] + ay + params[E] * math.sin(phi + params[ALPHA])
    if not (_relative_residual(params, d1, d2, d3, x, y, phi) <= FK_RESIDUAL):
        return count
    # Two roots closer than this are one mode: at a singular pose a double root splits, in
    # floating point, into two verified copies a few 1e-8 apart.
    for i in range(count):
        if (
            abs(_wrap(phi - out_poses[i, 2])) <= 1e-6
            and abs(x - out_poses[i, 0]) + abs(y - out_poses[i, 1]) <= 1e-6 * scale
        ):
            return count
    if count == MAX_SOLUTIONS:
        return count
    i = count
    while i > 0 and out_poses[i - 1, 2] > phi:
        out_poses[i, 0] = out_poses[i - 1, 0]
        out_poses[i, 1] = out_poses[i - 1, 1]
        out_poses[i, 2] = out_poses[i - 1, 2]
        out_det[i] = out_det[i - 1]
        i -= 1
    out_poses[i, 0] = x
    out_poses[i, 1] = y
    out_poses[i, 2] = phi
    out_det[i] = det_j_point(params, x, y, phi)
    return count + 1


@jit
def fk_all_batch(params, lengths, out_poses, out_det, out_count):
    """:func:`fk_all` for every row of ``lengths`` (m, 3); outputs (m, 6, 3), (m, 6), (m,)."""
    for i in range(lengths.shape[0]):
        out_count[i] = fk_all(
            params, lengths[i, 0], lengths[i, 1], lengths[i, 2], out_poses[i], out_det[i]
        )


@jit
def track(params, lengths, previous, out, max_iter):
    """Tracking forward kinematics: the pose of the previous pose's assembly mode.

    Newton's method from ``previous`` (x, y, phi) for leg lengths ``lengths`` (3,). On success
    writes the pose into ``out`` (3,) and returns ``TRACK_OK``; otherwise copies ``previous`` into
    ``out`` and returns a failure code (no convergence, assembly mode changed, singular pose).
    Lengths that are not finite and positive (NaN, infinite, zero or negative) are refused with
    ``TRACK_INVALID_LENGTHS`` before any solve. Allocates nothing; ``out`` may be ``previous``.
    """
    x0 = previous[0]
    y0 = previous[1]
    phi0 = previous[2]
    d1 = lengths[0]
    d2 = lengths[1]
    d3 = lengths[2]
    # "not (0 < d < inf)" is also true for NaN.
    if not (0.0 < d1 < math.inf and 0.0 < d2 < math.inf and 0.0 < d3 < math.inf):
        out[0] = x0
        out[1] = y0
        out[2] = phi0
        return TRACK_INVALID_LENGTHS
    scale = d1 + d2 + d3 + params[H1] + params[H2]
    ax = x0 - params[E] * math.cos(phi0 + params[ALPHA]) - params[P_X]
    ay = y0 - params[E] * math.sin(phi0 + params[ALPHA]) - params[P_Y]
    ax, ay, phi, ok = _newton(params, d1, d2, d3, ax, ay, phi0, max_iter, scale)
    x = params[P_X] + ax + params[E] * math.cos(phi + params[ALPHA])
    y = params[P_Y] + ay + params[E] * math.sin(phi + params[ALPHA])
    status = TRACK_OK
    if not ok or not (_relative_residual(params, d1, d2, d3, x, y, phi) <= FK_RESIDUAL):
        status = TRACK_NO_CONVERGENCE
    else:
        w_new = det_j_point(params, x, y, phi)
        w_old = det_j_point(params, x0, y0, phi0)
        if not (abs(w_new) > 1e-12 * scale):
            status = TRACK_SINGULAR
        elif w_new * w_old < 0.0:
            status = TRACK_MODE_CHANGE
    if status == TRACK_OK:
        out[0] = x
        out[1] = y
        out[2] = phi
    else:
        out[0] = x0
        out[1] = y0
        out[2] = phi0
    return status


@jit
def track_path(params, lengths, start, out_poses, out_status, max_iter):
    """Run :func:`track` along a path of lengths (n, 3) from ``start``; stops at the first failure.

    Returns the number of steps that succeeded.
    """
    px = start[0]
    py = start[1]
    pp = start[2]
    for i in range(lengths.shape[0]):
        out_poses[i, 0] = px
        out_poses[i, 1] = py
        out_poses[i, 2] = pp
        s = track(params, lengths[i], out_poses[i], out_poses[i], max_iter)
        out_status[i] = s
        if s != TRACK_OK:
            return i
        px = out_poses[i, 0]
        py = out_poses[i, 1]
        pp = out_poses[i, 2]
    return lengths.shape[0]


# --------------------------------------------------------------------------------------------
# Map kernels (the contract is in samm.mechanisms._dispatch).
# --------------------------------------------------------------------------------------------
@jit
def _plate_radii(params):
    """Distances r_A = e, r_B, r_C from H to the plate joints (fixed: the plate is rigid)."""
    e = params[E]
    oax = -e * math.cos(params[ALPHA])
    oay = -e * math.sin(params[ALPHA])
    rb = math.hypot(oax + params[H2], oay)
    rc = math.hypot(oax + params[H1] * math.cos(params[BETA]),
                    oay + params[H1] * math.sin(params[BETA]))
    return e, rb, rc


@jit
def map_prepare(params, phis):
    """Per-design table, shape (7, max(n_phi, 6)): rows 0-5 hold, for each phi (column j), the
    plate joints relative to H, (A - H, B - H, C - H) as x, y pairs (one row per component,
    so the orientation loop reads memory in order); row 6 holds the squared reach bounds of
    the three legs, ((d_max + r_i)^2, max(d_min - r_i, 0)^2) for i = P, Q, R."""
    n = phis.shape[0]
    table = np.zeros((7, max(n, 6)))
    for k in range(n):
        phi = phis[k]
        oax = -params[E] * math.cos(phi + params[ALPHA])
        oay = -params[E] * math.sin(phi + params[ALPHA])
        table[0, k] = oax
        table[1, k] = oay
        table[2, k] = oax + params[H2] * math.cos(phi)
        table[3, k] = oay + params[H2] * math.sin(phi)
        table[4, k] = oax + params[H1] * math.cos(phi + params[BETA])
        table[5, k] = oay + params[H1] * math.sin(phi + params[BETA])
    ra, rb, rc = _plate_radii(params)
    for i, r in enumerate((ra, rb, rc)):
        table[6, 2 * i] = (params[D_MAX] + r) ** 2
        table[6, 2 * i + 1] = max(params[D_MIN] - r, 0.0) ** 2
    return table


@jit
def map_reject(params, table, x, y):
    """True if handle location (x, y) is out of the legs' reach for every plate angle.

    The plate is rigid, so each plate joint stays at a fixed distance r_i from H; leg i's length
    lies in [|H - base_i| - r_i, |H - base_i| + r_i] whatever phi is.
    """
    b = table[6]
    dp = (x - params[P_X]) ** 2 + (y - params[P_Y]) ** 2
    if dp > b[0] or dp < b[1]:
        return True
    dq = (x - params[Q_X]) ** 2 + (y - params[Q_Y]) ** 2
    if dq > b[2] or dq < b[3]:
        return True
    dr = (x - params[R_X]) ** 2 + (y - params[R_Y]) ** 2
    return dr > b[4] or dr < b[5]


@jit
def map_span(params, table, y):
    """(x_lo, x_hi): on the row at height y, usable locations lie within these bounds (the
    chords of the three reach discs of radius d_max + r_i); empty when x_lo > x_hi."""
    b = table[6]
    lo = -math.inf
    hi = math.inf
    for i in range(3):
        bx = params[2 * i]
        dy = y - params[2 * i + 1]
        h2 = b[2 * i] - dy * dy
        if h2 < 0.0:
            return 1.0, 0.0
        h = math.sqrt(h2)
        lo = max(lo, bx - h)
        hi = min(hi, bx + h)
    return lo, hi


@jit
def map_grid(params):
    """(cx, cy, L): the handle grid is centred on P, L = 2 d_max + max(h1, h2) (method §2.2)."""
    return params[P_X], params[P_Y], 2.0 * params[D_MAX] + max(params[H1], params[H2])


@jit
def map_box(params):
    """(x_min, x_max, y_min, y_max) bounding every usable handle location: the intersection of
    the bounding boxes of the three reach discs (empty when x_min > x_max or y_min > y_max)."""
    ra, rb, rc = _plate_radii(params)
    dmax = params[D_MAX]
    x0 = max(params[P_X] - dmax - ra, params[Q_X] - dmax - rb, params[R_X] - dmax - rc)
    x1 = min(params[P_X] + dmax + ra, params[Q_X] + dmax + rb, params[R_X] + dmax + rc)
    y0 = max(params[P_Y] - dmax - ra, params[Q_Y] - dmax - rb, params[R_Y] - dmax - rc)
    y1 = min(params[P_Y] + dmax + ra, params[Q_Y] + dmax + rb, params[R_Y] + dmax + rc)
    return x0, x1, y0, y1


@jit
def map_point(params, table, k, x, y, phi):
    """(legs within limits, det J) at pose (x, y, phi = phis[k]), from column k of
    :func:`map_prepare`'s table."""
    dmin2 = params[D_MIN] * params[D_MIN]
    dmax2 = params[D_MAX] * params[D_MAX]
    a0 = table[0, k]
    a1 = table[1, k]
    l1x = x + a0 - params[P_X]
    l1y = y + a1 - params[P_Y]
    s1 = l1x * l1x + l1y * l1y
    if s1 < dmin2 or s1 > dmax2:
        return False, 0.0
    b0 = table[2, k]
    b1 = table[3, k]
    l2x = x + b0 - params[Q_X]
    l2y = y + b1 - params[Q_Y]
    s2 = l2x * l2x + l2y * l2y
    if s2 < dmin2 or s2 > dmax2:
        return False, 0.0
    c0 = table[4, k]
    c1 = table[5, k]
    l3x = x + c0 - params[R_X]
    l3y = y + c1 - params[R_Y]
    s3 = l3x * l3x + l3y * l3y
    if s3 < dmin2 or s3 > dmax2:
        return False, 0.0
    m1 = a0 * l1y - a1 * l1x
    m2 = b0 * l2y - b1 * l2x
    m3 = c0 * l3y - c1 * l3x
    return True, det3(l1x, l1y, m1, l2x, l2y, m2, l3x, l3y, m3) / math.sqrt(s1 * s2 * s3)


@jit
def map_omega_all(params, table, k0, n, x, y, out):
    """det J at (x, y, phis[k]) into ``out[k]`` for k0 <= k < n, without early exit (the loop
    vectorizes); returns whether every leg stayed within its limits."""
    dmin2 = params[D_MIN] * params[D_MIN]
    dmax2 = params[D_MAX] * params[D_MAX]
    px = params[P_X]
    py = params[P_Y]
    qx = params[Q_X]
    qy = params[Q_Y]
    rx = params[R_X]
    ry = params[R_Y]
    bad = 0
    for k in range(k0, n):
        a0 = table[0, k]
        a1 = table[1, k]
        b0 = table[2, k]
        b1 = table[3, k]
        c0 = table[4, k]
        c1 = table[5, k]
        # Same operation order as map_point, so both give the same bits.
        l1x = x + a0 - px
        l1y = y + a1 - py
        l2x = x + b0 - qx
        l2y = y + b1 - qy
        l3x = x + c0 - rx
        l3y = y + c1 - ry
        s1 = l1x * l1x + l1y * l1y
        s2 = l2x * l2x + l2y * l2y
        s3 = l3x * l3x + l3y * l3y
        bad += ((s1 < dmin2) | (s1 > dmax2) | (s2 < dmin2) | (s2 > dmax2)
                | (s3 < dmin2) | (s3 > dmax2))
        m1 = a0 * l1y - a1 * l1x
        m2 = b0 * l2y - b1 * l2x
        m3 = c0 * l3y - c1 * l3x
        out[k] = det3(l1x, l1y, m1, l2x, l2y, m2, l3x, l3y, m3) / math.sqrt(s1 * s2 * s3)
    return bad == 0


# --------------------------------------------------------------------------------------------
# Layer kernels (the contract is in samm.mechanisms._dispatch; the layers in samm.maps.layers).
# --------------------------------------------------------------------------------------------
@jit
def characteristic_length(params):
    """The default characteristic length: the root-mean-square distance from the handle H to
    the plate joints, sqrt((r_A^2 + r_B^2 + r_C^2) / 3) (the rms speed of the plate joints per
    unit rotation rate about H)."""
    ra, rb, rc = _plate_radii(params)
    return math.sqrt((ra * ra + rb * rb + rc * rc) / 3.0)


@jit
def layer_conditioning_prepare(params, args, consts):
    """``consts[0] = 1 / L``: L is ``args[0]`` when positive, else :func:`characteristic_length`."""
    length = args[0] if args[0] > 0.0 else characteristic_length(params)
    consts[0] = 1.0 / length
    return True


@jit
def layer_conditioning(params, table, consts, k, x, y, phi):
    """1/kappa of J at (x, y, phis[k]), its phi column divided by L (``1/L = consts[0]``).

    Row i of J is (u_ix, u_iy, (r_i x u_i) / L): leg i's unit vector and its moment arm about H
    in units of L, so that the three columns share one unit. NaN where a leg has zero length.
    """
    inv_l = consts[0]
    a0 = table[0, k]
    a1 = table[1, k]
    b0 = table[2, k]
    b1 = table[3, k]
    c0 = table[4, k]
    c1 = table[5, k]
    # The same leg vectors as map_point.
    l1x = x + a0 - params[P_X]
    l1y = y + a1 - params[P_Y]
    l2x = x + b0 - params[Q_X]
    l2y = y + b1 - params[Q_Y]
    l3x = x + c0 - params[R_X]
    l3y = y + c1 - params[R_Y]
    n1 = math.sqrt(l1x * l1x + l1y * l1y)
    n2 = math.sqrt(l2x * l2x + l2y * l2y)
    n3 = math.sqrt(l3x * l3x + l3y * l3y)
    if n1 == 0.0 or n2 == 0.0 or n3 == 0.0:
        return math.nan
    m1 = (a0 * l1y - a1 * l1x) * inv_l / n1
    m2 = (b0 * l2y - b1 * l2x) * inv_l / n2
    m3 = (c0 * l3y - c1 * l3x) * inv_l / n3
    return inverse_condition_3x3(l1x / n1, l1y / n1, m1, l2x / n2, l2y / n2, m2,
                                 l3x / n3, l3y / n3, m3)


@jit
def layer_force_prepare(params, args, consts):
    """Per-design constants of the ``force`` and ``torque`` layers from the legs' force limits
    ``args[:3]`` (``args[0]`` 0: 1, the capability per unit leg force; ``args[i]`` 0:
    ``args[0]``'s, so one number in slot 0 is a limit shared by every leg): ``consts[0]`` = the
    largest limit c_max and ``consts[1:4]`` = (c_max / c_i)^2, so that
    ``c_max / sqrt(max_i g_i (c_max / c_i)^2) = min_i c_i / sqrt(g_i)`` (one square root per
    pose; with one shared limit every weight is exactly 1)."""
    return limit_weights3(args, consts)


@jit(inline="always")
def _force_at(table, k, x, y, px, py, qx, qy, rx, ry, c_max, w1, w2, w3):
    """The isotropic force at (x, y, phis[k]), without branches (so that a loop over k
    vectorizes): see :func:`layer_force`. The base joints (px, ..., ry) and the constants
    (c_max = consts[0], w_i = consts[i]) come as scalars: read from the arrays inside the
    loop, they would be re-read at every k (the stores into ``out`` might alias them) and
    the loop would not vectorize."""
    a0 = table[0, k]
    a1 = table[1, k]
    b0 = table[2, k]
    b1 = table[3, k]
    c0 = table[4, k]
    c1 = table[5, k]
    l1x = x + a0 - px
    l1y = y + a1 - py
    l2x = x + b0 - qx
    l2y = y + b1 - qy
    l3x = x + c0 - rx
    l3y = y + c1 - ry
    s1 = l1x * l1x + l1y * l1y
    s2 = l2x * l2x + l2y * l2y
    s3 = l3x * l3x + l3y * l3y
    m1 = a0 * l1y - a1 * l1x
    m2 = b0 * l2y - b1 * l2x
    m3 = c0 * l3y - c1 * l3x
    det = abs(det3(l1x, l1y, m1, l2x, l2y, m2, l3x, l3y, m3))
    return _force_of_rows(l1x, l1y, m1, l2x, l2y, m2, l3x, l3y, m3, s1, s2, s3, det, c_max,
                          w1, w2, w3)


@jit(inline="always")
def _force_of_rows(l1x, l1y, m1, l2x, l2y, m2, l3x, l3y, m3, s1, s2, s3, det, c_max, w1, w2,
                   w3):
    """The isotropic force from the rows L_i = (l_ix, l_iy, m_i) of J (unnormalized), their
    squared leg lengths s_i and |det L| (see :func:`layer_force`), without branches."""
    # (x, y) components of L2 x L3, L3 x L1, L1 x L2, squared, times n_i^2.
    e1 = l2y * m3 - m2 * l3y
    f1 = m2 * l3x - l2x * m3
    e2 = l3y * m1 - m3 * l1y
    f2 = m3 * l1x - l3x * m1
    e3 = l1y * m2 - m1 * l2y
    f3 = m1 * l2x - l1x * m2
    g = max(s1 * (e1 * e1 + f1 * f1) * w1,
            max(s2 * (e2 * e2 + f2 * f2) * w2, s3 * (e3 * e3 + f3 * f3) * w3))
    v = c_max * det / math.sqrt(g)
    bad = (s1 == 0.0) | (s2 == 0.0) | (s3 == 0.0) | (g == 0.0)
    return math.nan if bad else v


@jit
def layer_force(params, table, consts, k, x, y, phi):
    """The isotropic force at (x, y, phis[k]): the largest |f| the legs (each within +-c_i,
    from ``consts``, see :func:`layer_force_prepare`) render in every direction with zero
    moment about H.

    Leg forces tau = J^-T (f, 0) (``qdot = J xdot``). Row i of J is ``L_i / n_i`` with
    ``L_i = (l_ix, l_iy, a_i x l_i)`` (leg vector l_i of length n_i, plate joint offset a_i),
    and row i of J^-T is the cross product of the other two rows of J over det J, so the
    isotropic force is ``min_i c_i |det J| / ||(r_j x r_k)_xy||
    = |det L| min_i c_i / (n_i ||(L_j x L_k)_xy||)``: one square root per pose. 0 at a
    singularity; NaN where a leg has zero length.
    """
    return _force_at(table, k, x, y, params[P_X], params[P_Y], params[Q_X], params[Q_Y],
                     params[R_X], params[R_Y], consts[0], consts[1], consts[2], consts[3])


@jit
def layer_force_all(params, table, consts, n, x, y, out):
    """:func:`layer_force` at (x, y, phis[k]) into ``out[k]`` for 0 <= k < n, in one
    vectorizable loop (the same arithmetic, so the same bits)."""
    px, py, qx, qy, rx, ry = (params[P_X], params[P_Y], params[Q_X], params[Q_Y],
                              params[R_X], params[R_Y])
    c_max, w1, w2, w3 = consts[0], consts[1], consts[2], consts[3]
    for k in range(n):
        out[k] = _force_at(table, k, x, y, px, py, qx, qy, rx, ry, c_max, w1, w2, w3)


@jit(inline="always")
def _torque_at(table, k, x, y, px, py, qx, qy, rx, ry, c_max, w1, w2, w3):
    """The isotropic torque at (x, y, phis[k]), without branches: see :func:`layer_torque`
    (arguments as :func:`_force_at`'s)."""
    a0 = table[0, k]
    a1 = table[1, k]
    b0 = table[2, k]
    b1 = table[3, k]
    c0 = table[4, k]
    c1 = table[5, k]
    l1x = x + a0 - px
    l1y = y + a1 - py
    l2x = x + b0 - qx
    l2y = y + b1 - qy
    l3x = x + c0 - rx
    l3y = y + c1 - ry
    s1 = l1x * l1x + l1y * l1y
    s2 = l2x * l2x + l2y * l2y
    s3 = l3x * l3x + l3y * l3y
    m1 = a0 * l1y - a1 * l1x
    m2 = b0 * l2y - b1 * l2x
    m3 = c0 * l3y - c1 * l3x
    det = abs(det3(l1x, l1y, m1, l2x, l2y, m2, l3x, l3y, m3))
    # z components of L2 x L3, L3 x L1, L1 x L2.
    z1 = l2x * l3y - l2y * l3x
    z2 = l3x * l1y - l3y * l1x
    z3 = l1x * l2y - l1y * l2x
    g = max(s1 * (z1 * z1) * w1, max(s2 * (z2 * z2) * w2, s3 * (z3 * z3) * w3))
    v = c_max * det / math.sqrt(g)
    bad = (s1 == 0.0) | (s2 == 0.0) | (s3 == 0.0) | (g == 0.0)
    return math.nan if bad else v


@jit
def layer_torque(params, table, consts, k, x, y, phi):
    """The isotropic torque at (x, y, phis[k]): the largest |m| about H the legs (each within
    +-c_i, constants as for :func:`layer_force_prepare`) render in either sense with zero
    force: ``min_i c_i / |(J^-T)[i, 2]| = |det L| min_i c_i / (n_i |(L_j x L_k)_z|)``, in N
    times the length unit. 0 at a singularity; NaN where a leg has zero length or every leg
    passes through H (no leg force makes a moment)."""
    return _torque_at(table, k, x, y, params[P_X], params[P_Y], params[Q_X], params[Q_Y],
                      params[R_X], params[R_Y], consts[0], consts[1], consts[2], consts[3])


@jit
def layer_torque_all(params, table, consts, n, x, y, out):
    """:func:`layer_torque` at (x, y, phis[k]) into ``out[k]`` for 0 <= k < n (vectorizable;
    the scalars hoisted as in :func:`layer_force_all`)."""
    px, py, qx, qy, rx, ry = (params[P_X], params[P_Y], params[Q_X], params[Q_Y],
                              params[R_X], params[R_Y])
    c_max, w1, w2, w3 = consts[0], consts[1], consts[2], consts[3]
    for k in range(n):
        out[k] = _torque_at(table, k, x, y, px, py, qx, qy, rx, ry, c_max, w1, w2, w3)


@jit
def layer_wrench_prepare(params, args, consts):
    """Constants of the ``wrench`` layer: the legs' limits ``args[:3]`` (as
    :func:`layer_force_prepare` reads them) into ``consts[:3]``, the required force F and
    torque M (``args[4]``, ``args[5]``, >= 0) into ``consts[4]``, ``consts[5]``
    (:func:`samm.mechanisms._planar._kernels.wrench_prepare3`)."""
    return wrench_prepare3(params, args, consts)


@jit
def layer_wrench(params, table, consts, k, x, y, phi):
    """The wrench margin at (x, y, phis[k]): the largest s such that every wrench of
    ``s {(f, m) : |f| <= F, |m| <= M}`` is rendered with leg i within +-c_i,
    ``min_i c_i / (F ||(J^-T)[i, :2]|| + M |(J^-T)[i, 2]|)``; the required wrench is feasible
    where it is >= 1. Row i of J^-T is ``n_i (L_j x L_k) / det L``. 0 at a singularity; NaN
    where a leg has zero length; inf when F = M = 0."""
    a0 = table[0, k]
    a1 = table[1, k]
    b0 = table[2, k]
    b1 = table[3, k]
    c0 = table[4, k]
    c1 = table[5, k]
    l1x = x + a0 - params[P_X]
    l1y = y + a1 - params[P_Y]
    l2x = x + b0 - params[Q_X]
    l2y = y + b1 - params[Q_Y]
    l3x = x + c0 - params[R_X]
    l3y = y + c1 - params[R_Y]
    s1 = l1x * l1x + l1y * l1y
    s2 = l2x * l2x + l2y * l2y
    s3 = l3x * l3x + l3y * l3y
    if s1 == 0.0 or s2 == 0.0 or s3 == 0.0:
        return math.nan
    m1 = a0 * l1y - a1 * l1x
    m2 = b0 * l2y - b1 * l2x
    m3 = c0 * l3y - c1 * l3x
    det = abs(det3(l1x, l1y, m1, l2x, l2y, m2, l3x, l3y, m3))
    f = consts[4]
    t = consts[5]
    # leg i: n_i (F ||(L_j x L_k)_xy|| + M |(L_j x L_k)_z|)
    e1 = l2y * m3 - m2 * l3y
    f1 = m2 * l3x - l2x * m3
    z1 = l2x * l3y - l2y * l3x
    e2 = l3y * m1 - m3 * l1y
    f2 = m3 * l1x - l3x * m1
    z2 = l3x * l1y - l3y * l1x
    e3 = l1y * m2 - m1 * l2y
    f3 = m1 * l2x - l1x * m2
    z3 = l1x * l2y - l1y * l2x
    d1 = math.sqrt(s1) * (f * math.sqrt(e1 * e1 + f1 * f1) + t * abs(z1))
    d2 = math.sqrt(s2) * (f * math.sqrt(e2 * e2 + f2 * f2) + t * abs(z2))
    d3 = math.sqrt(s3) * (f * math.sqrt(e3 * e3 + f3 * f3) + t * abs(z3))
    best = math.inf
    if d1 > 0.0:
        best = min(best, consts[0] / d1)
    if d2 > 0.0:
        best = min(best, consts[1] / d2)
    if d3 > 0.0:
        best = min(best, consts[2] / d3)
    return det * best if best < math.inf else math.inf


@jit(parallel=True)
def fk_all_batch_parallel(params, lengths, out_poses, out_det, out_count):
    """:func:`fk_all_batch` with the rows shared among Numba's threads (the same results)."""
    for i in prange(lengths.shape[0]):
        out_count[i] = fk_all(
            params, lengths[i, 0], lengths[i, 1], lengths[i, 2], out_poses[i], out_det[i]
        )


# --------------------------------------------------------------------------------------------
# Shared-leg map kernels (the contract is in samm.mechanisms._dispatch, "shared legs"): designs
# that differ only in R (the late variables) share legs 1 and 2 (P, Q) and the plate's table, so
# the sweep evaluates those once per group of designs and only leg 3 per design. Each quantity is
# computed with the operations, in the order, of map_point, so a usable location gets the same
# det J, bit for bit.
# --------------------------------------------------------------------------------------------
N_SHARED = 7  # rows of the shared buffer: l1x, l1y, m1, l2x, l2y, m2, s1 * s2


@jit
def map_shared_reject(params, table, x, y):
    """True if (x, y) is out of the reach of leg 1 or leg 2 for every plate angle (the P and Q
    half of :func:`map_reject`)."""
    b = table[6]
    dp = (x - params[P_X]) ** 2 + (y - params[P_Y]) ** 2
    if dp > b[0] or dp < b[1]:
        return True
    dq = (x - params[Q_X]) ** 2 + (y - params[Q_Y]) ** 2
    return dq > b[2] or dq < b[3]


@jit
def map_shared_all(params, table, n, x, y, buf):
    """Legs 1 and 2 at (x, y, phis[k]) for every k < n into ``buf`` (N_SHARED, n): their leg
    vectors, third-column entries and the product of their squared lengths; returns whether
    both stayed within their limits at every orientation (no early exit: the loop vectorizes)."""
    dmin2 = params[D_MIN] * params[D_MIN]
    dmax2 = params[D_MAX] * params[D_MAX]
    px = params[P_X]
    py = params[P_Y]
    qx = params[Q_X]
    qy = params[Q_Y]
    bad = 0
    for k in range(n):
        a0 = table[0, k]
        a1 = table[1, k]
        b0 = table[2, k]
        b1 = table[3, k]
        l1x = x + a0 - px
        l1y = y + a1 - py
        l2x = x + b0 - qx
        l2y = y + b1 - qy
        s1 = l1x * l1x + l1y * l1y
        s2 = l2x * l2x + l2y * l2y
        bad += (s1 < dmin2) | (s1 > dmax2) | (s2 < dmin2) | (s2 > dmax2)
        buf[0, k] = l1x
        buf[1, k] = l1y
        buf[2, k] = a0 * l1y - a1 * l1x
        buf[3, k] = l2x
        buf[4, k] = l2y
        buf[5, k] = b0 * l2y - b1 * l2x
        buf[6, k] = s1 * s2
    return bad == 0


@jit
def map_late_reject(params, table, x, y):
    """True if (x, y) is out of leg 3's reach for every plate angle (the R third of
    :func:`map_reject`)."""
    b = table[6]
    dr = (x - params[R_X]) ** 2 + (y - params[R_Y]) ** 2
    return dr > b[4] or dr < b[5]


_MARGIN = 1e-12  # relative: |det^2 - T^2 S| beyond this decides |det / sqrt(S)| >= T exactly


@jit
def map_late_sign(params, table, buf, k, x, y, threshold):
    """Whether pose (x, y, phis[k]) passes the map's test, legs 1 and 2 read from ``buf``
    (:func:`map_shared_all`, known within limits): 0 if leg 3 is out of its limits or
    ``not (|w| >= threshold and w != 0)`` for w = :func:`map_point`'s det J, else the sign of w.

    Decided without the square root and the division where det^2 and T^2 S (S the product of
    the squared leg lengths) differ by more than 1e-12 relative (the rounding of w moves it by
    a few 1e-16; sign(w) = sign(det)); otherwise from w itself, computed as map_point does, so
    the decision is map_point's, always.
    """
    dmin2 = params[D_MIN] * params[D_MIN]
    dmax2 = params[D_MAX] * params[D_MAX]
    c0 = table[4, k]
    c1 = table[5, k]
    l3x = x + c0 - params[R_X]
    l3y = y + c1 - params[R_Y]
    s3 = l3x * l3x + l3y * l3y
    if s3 < dmin2 or s3 > dmax2:
        return 0
    m3 = c0 * l3y - c1 * l3x
    det = det3(buf[0, k], buf[1, k], buf[2, k], buf[3, k], buf[4, k], buf[5, k], l3x, l3y, m3)
    prod = buf[6, k] * s3
    d2 = det * det
    t2s = threshold * threshold * prod
    if 1e-280 < prod < 1e280 and 1e-280 < d2 < 1e280:  # no underflow nor overflow
        if d2 < t2s * (1.0 - _MARGIN):
            return 0
        if d2 > t2s * (1.0 + _MARGIN):
            return 1 if det > 0.0 else -1
    w = det / math.sqrt(prod)
    if not (abs(w) >= threshold) or w == 0.0:
        return 0
    return 1 if w > 0.0 else -1


@jit
def map_late_omega_all(params, table, buf, k0, n, x, y, out):
    """det J at (x, y, phis[k]) into ``out[k]`` for k0 <= k < n, legs 1 and 2 read from ``buf``
    (:func:`map_shared_all`): :func:`map_point`'s value, bit for bit, with no early exit (the
    loop vectorizes); returns whether leg 3 stayed within its limits."""
    dmin2 = params[D_MIN] * params[D_MIN]
    dmax2 = params[D_MAX] * params[D_MAX]
    rx = params[R_X]
    ry = params[R_Y]
    bad = 0
    for k in range(k0, n):
        l3x, l3y, s3, m3 = _late_leg(table, k, x, y, rx, ry)
        bad += (s3 < dmin2) | (s3 > dmax2)
        out[k] = det3(buf[0, k], buf[1, k], buf[2, k], buf[3, k], buf[4, k], buf[5, k],
                      l3x, l3y, m3) / math.sqrt(buf[6, k] * s3)
    return bad == 0


@jit(inline="always")
def _late_leg(table, k, x, y, rx, ry):
    """Leg 3 at (x, y, phis[k]) as :func:`map_point` computes it: its vector, squared length
    and third-column entry (l3x, l3y, s3, m3)."""
    c0 = table[4, k]
    c1 = table[5, k]
    l3x = x + c0 - rx
    l3y = y + c1 - ry
    return l3x, l3y, l3x * l3x + l3y * l3y, c0 * l3y - c1 * l3x


@jit
def map_late_omega_force_all(params, table, buf, n, x, y, consts, out, force):
    """:func:`map_late_omega_all` from k = 0 and, in the same loop, the ``force`` layer at
    (x, y, phis[k]) into ``force[k]`` with the constants ``consts`` (:func:`layer_force`'s
    value, bit for bit: the same leg vectors, det3 and operations as :func:`_force_at`, legs
    1 and 2 read from ``buf``). The sweep's shared-legs path calls it where a location passed
    the first orientations: det3 and the leg vectors, the larger part of the force's work, are
    then computed once for both."""
    dmin2 = params[D_MIN] * params[D_MIN]
    dmax2 = params[D_MAX] * params[D_MAX]
    rx = params[R_X]
    ry = params[R_Y]
    c_max, w1, w2, w3 = consts[0], consts[1], consts[2], consts[3]
    bad = 0
    for k in range(n):
        l1x = buf[0, k]
        l1y = buf[1, k]
        m1 = buf[2, k]
        l2x = buf[3, k]
        l2y = buf[4, k]
        m2 = buf[5, k]
        l3x, l3y, s3, m3 = _late_leg(table, k, x, y, rx, ry)
        bad += (s3 < dmin2) | (s3 > dmax2)
        d = det3(l1x, l1y, m1, l2x, l2y, m2, l3x, l3y, m3)
        out[k] = d / math.sqrt(buf[6, k] * s3)
        s1 = l1x * l1x + l1y * l1y  # as _force_at computes them
        s2 = l2x * l2x + l2y * l2y
        force[k] = _force_of_rows(l1x, l1y, m1, l2x, l2y, m2, l3x, l3y, m3, s1, s2, s3,
                                  abs(d), c_max, w1, w2, w3)
    return bad == 0
