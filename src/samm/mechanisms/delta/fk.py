"""The Delta's forward kinematics with every real pose (Stamper 1997, Section 3.3).

Stamper eliminates the handle position and theta_2i to two equations in the half-angle tangents
of two legs' parallelogram angles theta_3 (his Eqs. 3.28 and 3.29), and Sylvester's dialytic
elimination of one of them (Eq. 3.32) to a polynomial of degree 32 whose 16 extraneous roots are
t = +-i (multiplicity 8 each). The same elimination is done here numerically, without his
103 constants:

1. Leg i, its motor angle given, confines P to a torus: with ``C_i`` the centre of the circle
   that B_i's offset point traces, ``S_i = |p - C_i|^2 - b^2 - (d+e)^2 = 2 (d+e) b sin(theta_3i)``
   and ``n_i . p - (s - f) = b cos(theta_3i)`` (Stamper's Eqs. 3.18 and 3.22).
2. Two legs alpha, beta (the pair whose circle centres differ most in height dh) give (x, y)
   from the two cosines (Eqs. 3.20, 3.21), and ``S_beta - S_alpha`` is linear in z (Eqs. 3.23,
   3.25): ``2 dh z = K``. Stamper divides by dh; here F1 is the resultant in z of that line and
   leg alpha's ``S_alpha = 2 (d+e) b sin(theta_3alpha)``, i.e. his Eq. 3.28 times ``4 dh^2``,
   which stays well scaled when the B points lie at (nearly) one height, e.g. equal motor
   angles. With the third leg's sine from ``S_gamma - S_alpha`` and its cosine from step 1,
   ``F2 = sin^2 + cos^2 - 1`` (Eq. 3.29). Both are quadratic in the four trigonometric unknowns.
3. With the half-angle tangents (each shifted by a fixed angle so that no root sits at
   t = infinity) F1 and F2 are quartics in t_beta; their 8x8 Sylvester determinant, times
   ``(1 + t_alpha^2)^8``, is a polynomial of degree 16 in t_alpha: it is sampled at 40 points of
   the unit circle and interpolated by FFT (coefficients 17 to 39 must vanish, else the full
   degree-32 determinant is interpolated from 64 points), and its roots found as
   companion-matrix eigenvalues (``numpy.roots``).
4. Each root within 0.05 of the real axis (near-double real roots, two poses with almost the
   same theta_3's, come out as close complex pairs) seeds t_beta from the near-real roots of
   both quartics, and z from ``2 dh z = K`` and from both roots of leg alpha's quadratic; every
   seed is refined by Newton's method on the three torus equations, kept only if the inverse
   kinematics reproduces all three motor angles to 1e-7 rad (which also labels its working
   modes), and duplicates are merged.

For ``d + e = 0`` (Stamper 3.3.2) the tori are spheres of radius b and the FK is his closed
form: two planes, a line, a quadratic (Eq. 3.35).
The brute-force oracle is :func:`samm.mechanisms.delta.reference.fk_brute_force`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._geometry import Delta
from .ik import ik_all

__all__ = ["FKResult", "fk", "leg_centres", "torus_residuals"]

_SHIFT = (0.6180339887, 1.2360679775)   # half-angle shifts of theta_3alpha and theta_3beta
_NA = 40                                 # samples of the degree-16 eliminant (17..39: check)
_ANGLE_TOL = 1e-7                         # IK must reproduce the motor angles to this (rad)
_SEED_IMAG = 0.05                         # roots this close to the real axis seed a pose
_DEGREE16_TOL = 1e-6                      # the eliminant's coefficients 17.. below this: degree 16


@dataclass(frozen=True)
class FKResult:
    """Every real pose of one FK problem.

    Attributes
    ----------
    positions : numpy.ndarray, shape (n, 3)
        The handle positions, sorted by z then x then y.
    modes : numpy.ndarray, shape (n, 3)
        Each pose's working mode per leg (see :mod:`samm.mechanisms.delta.ik`); where two modes
        give the same posture (d = e = 0, or a leg at a branch point) the lower one.
    """

    positions: np.ndarray
    modes: np.ndarray

    def __len__(self) -> int:
        return len(self.positions)


def leg_centres(delta: Delta, theta) -> np.ndarray:
    """The centres C_i of the three tori (base frame), shape (3, 3).

    In leg i's frame the vector from C_i to P is ``(p_u + c - a cos t1, p_v + f, p_w - a sin t1)``.
    """
    theta = np.asarray(theta, dtype=float)
    k = np.zeros((3, 3))
    k[:, 0] = delta.r - delta.c + delta.a * np.cos(theta)
    k[:, 1] = delta.s - delta.f
    k[:, 2] = delta.a * np.sin(theta)
    return np.einsum("ikj,ik->ij", delta.rotations(), k)


def _axes(delta: Delta) -> np.ndarray:
    """The legs' motor-axis directions n_i (rows), shape (3, 3)."""
    return delta.rotations()[:, 1, :]


def torus_residuals(delta: Delta, theta, p):
    """Each leg's closure residual at p and its gradient (the oracle's and the refiner's).

    ``g_i = S_i^2 - 4 D^2 (b^2 - v_i^2)`` with D = d + e and ``v_i = n_i . p - (s - f)`` (both
    theta_3 branches at once), divided by b^4; for D = 0 the sphere ``S_i / b^2``.

    Returns
    -------
    g : numpy.ndarray, shape (..., 3)
    grad : numpy.ndarray, shape (..., 3, 3)
        ``grad[..., i, :]`` = d g_i / d p.
    """
    p = np.asarray(p, dtype=float)
    cen = leg_centres(delta, theta)
    n = _axes(delta)
    b, big_d = delta.b, delta.offset
    dp = p[..., None, :] - cen
    s_val = np.sum(dp * dp, axis=-1) - b * b - big_d * big_d
    if big_d == 0.0:
        return s_val / b**2, 2.0 * dp / b**2
    v = p @ n.T - (delta.s - delta.f)
    g = (s_val**2 - 4.0 * big_d**2 * (b * b - v * v)) / b**4
    grad = (4.0 * s_val[..., None] * dp + 8.0 * big_d**2 * v[..., None] * n) / b**4
    return g, grad


def _refine(delta: Delta, theta, p, iters: int = 40):
    """Newton's method on the three torus equations, from each row of p (n, 3).

    Returns the refined points and whether each converged (step below 1e-13 of the size);
    converged rows leave the iteration.
    """
    p = np.array(p, dtype=float)
    scale = delta.a + delta.b + abs(delta.c) + abs(delta.r) + abs(delta.offset)
    done = np.zeros(len(p), dtype=bool)
    active = np.arange(len(p))
    for _ in range(iters):
        if len(active) == 0:
            break
        q = p[active]
        g, grad = torus_residuals(delta, theta, q)
        ok = np.abs(np.linalg.det(grad)) > 1e-300
        step = np.zeros_like(q)
        step[ok] = np.linalg.solve(grad[ok], g[ok][..., None])[..., 0]
        finite = np.all(np.isfinite(step), axis=1)
        step[~finite] = 0.0
        p[active] = q - step
        fine = ok & finite & (np.max(np.abs(step), axis=-1) <= 1e-13 * scale)
        done[active[fine]] = True
        active = active[ok & finite & ~fine]
    return p, done


def _trig(t, shift):
    """cos and sin of ``2 atan(t) + shift`` as rational functions of t (complex t allowed)."""
    den = 1.0 + t * t
    c0, s0 = (1.0 - t * t) / den, 2.0 * t / den
    return c0 * np.cos(shift) - s0 * np.sin(shift), s0 * np.cos(shift) + c0 * np.sin(shift)


class _Eliminant:
    """F1, F2 of the chosen legs as functions of (cos, sin) of theta_3alpha, theta_3beta.

    With ``K = |C_b|^2 - |C_a|^2 - 2 (C_b - C_a)_xy . (x, y) - 2 D b (sin_b - sin_a)`` leg
    beta's equation minus leg alpha's reads ``2 dh z = K`` (dh the height difference of their
    centres) and leg alpha's own ``z^2 - 2 h_a z + M = 0``; F1 is their resultant in z,
    ``K^2 - 4 dh h_a K + 4 dh^2 M`` (Stamper's Eq. 3.28 times ``4 dh^2``), which stays well
    scaled as dh -> 0 and is ``K^2`` when all centres lie at one height. The third leg's sine
    needs ``dh_g z = K dh_g / (2 dh)``, with ``|dh_g| <= |dh|`` by the choice of the pair.
    """

    def __init__(self, delta: Delta, theta, order):
        self.delta = delta
        al, be, ga = order
        cen = leg_centres(delta, theta)
        n = _axes(delta)
        self.ca, self.cb, self.cg = cen[al], cen[be], cen[ga]
        self.ng = n[ga]
        self.minv = np.linalg.inv(np.array([n[al, :2], n[be, :2]]))
        self.sf = delta.s - delta.f
        self.dh = self.cb[2] - self.ca[2]
        dhg = self.cg[2] - self.ca[2]
        self.ratio = dhg / self.dh if self.dh != 0.0 else 0.0

    def pose(self, ca, sa, cb, sb):
        """(x, y) from the two cosines, and K (module docstring)."""
        b, big_d = self.delta.b, self.delta.offset
        ca, sa, cb, sb = np.broadcast_arrays(ca, sa, cb, sb)
        rhs = np.stack([b * ca + self.sf, b * cb + self.sf], axis=-1)
        xy = rhs @ self.minv.T
        dc = self.cb - self.ca
        k = self.cb @ self.cb - self.ca @ self.ca - 2.0 * (xy @ dc[:2]) \
            - 2.0 * big_d * b * (sb - sa)
        return xy, k

    def values(self, ca, sa, cb, sb):
        b, big_d = self.delta.b, self.delta.offset
        xy, k = self.pose(ca, sa, cb, sb)
        dxy = xy - self.ca[:2]
        m = np.sum(dxy * dxy, axis=-1) + self.ca[2] ** 2 - b * b - big_d**2 \
            - 2.0 * big_d * b * np.broadcast_to(sa, k.shape)
        f1 = k * k - 4.0 * self.dh * self.ca[2] * k + 4.0 * self.dh**2 * m
        dg = self.cg - self.ca
        lin = self.cg @ self.cg - self.ca @ self.ca - 2.0 * (xy @ dg[:2]) - self.ratio * k
        sg = sa + lin / (2.0 * big_d * b)
        cg = (xy @ self.ng[:2] - self.sf) / b
        return f1, sg * sg + cg * cg - 1.0


def _quartic_coefficients(elim, ta, shift_b):
    """Coefficients (ascending) in t_beta of F1, F2 times (1 + t_beta^2)^2, for each t_alpha."""
    ca, sa = _trig(np.asarray(ta)[..., None], _SHIFT[0])
    roots5 = np.exp(2j * np.pi * np.arange(5) / 5)
    cb, sb = _trig(roots5, shift_b)
    f1, f2 = elim.values(ca, sa, cb, sb)
    w = (1.0 + roots5**2) ** 2
    return np.fft.fft(f1 * w, axis=-1) / 5, np.fft.fft(f2 * w, axis=-1) / 5


def _sylvester_det(p1, p2):
    """det of the 8x8 Sylvester matrix of two quartics (ascending coefficients, (..., 5))."""
    shape = p1.shape[:-1]
    mat = np.zeros((*shape, 8, 8), dtype=complex)
    for k in range(4):
        mat[..., k, k:k + 5] = p1
        mat[..., 4 + k, k:k + 5] = p2
    return np.linalg.det(mat)


def _seeds(coefficients, tol: float = _SEED_IMAG) -> np.ndarray:
    """Real parts of the roots (descending coefficients) within ``tol`` of the real axis.

    Near-double real roots (two poses with almost the same theta_3's, as when the B points lie
    at almost one height) come out of the eigenvalue solver as close complex pairs: their real
    parts are still good seeds, and every seed is refined and confirmed afterwards.
    """
    c = np.trim_zeros(np.asarray(coefficients), "f")
    if len(c) < 2 or not np.all(np.isfinite(c)):
        return np.zeros(0)
    roots = np.roots(c)
    return roots.real[np.abs(roots.imag) <= tol * (1.0 + np.abs(roots.real))]


def _eliminant(elim, n: int, power: int) -> np.ndarray:
    """Coefficients (ascending) of ``det Sylvester(t) (1 + t^2)^power``, n samples by FFT.

    The n nodes lie on the unit circle, half a step off the roots of unity (so never at +-i).
    """
    nodes = np.exp(2j * np.pi * (np.arange(n) + 0.5) / n)
    q1, q2 = _quartic_coefficients(elim, nodes, _SHIFT[1])
    vals = _sylvester_det(q1, q2) * (1.0 + nodes**2) ** power
    coef = np.fft.fft(vals) / n * np.exp(-1j * np.pi * np.arange(n) / n)   # the half step
    return coef.real


def _general(delta: Delta, theta, order) -> list:
    elim = _Eliminant(delta, theta, order)
    poly = _eliminant(elim, _NA, 8)
    scale = np.max(np.abs(poly))
    if scale == 0.0 or not np.isfinite(scale):
        return []
    if np.max(np.abs(poly[17:])) <= _DEGREE16_TOL * scale:
        poly = poly[:17]
    else:   # not of degree 16 (not met in tests): the full degree-32 eliminant
        poly = _eliminant(elim, 2 * _NA, 16)[:33]
        scale = np.max(np.abs(poly))
    ta = _seeds(poly[::-1] / scale)
    if len(ta) == 0:
        return []
    c1, c2 = _quartic_coefficients(elim, ta, _SHIFT[1])
    pairs = [(t, u) for t, p1, p2 in zip(ta, c1.real, c2.real, strict=True)
             for u in np.concatenate([_seeds(p1[::-1]), _seeds(p2[::-1])])]
    if not pairs:
        return []
    t, u = np.array(pairs).T
    ca, sa = _trig(t, _SHIFT[0])
    cb, sb = _trig(u, _SHIFT[1])
    xy, k = elim.pose(ca, sa, cb, sb)
    # z from 2 dh z = K where dh is not tiny, and from leg alpha's quadratic (both roots):
    # exact when the centres lie at one height, a seed otherwise
    dxy = xy - elim.ca[:2]
    rad = delta.b**2 + delta.offset**2 + 2 * delta.offset * delta.b * sa \
        - np.sum(dxy * dxy, axis=-1)
    root = np.sqrt(np.maximum(rad, 0.0))
    zs = [elim.ca[2] + root, elim.ca[2] - root]
    if abs(elim.dh) > 1e-6 * delta.a:
        zs.append(k / (2.0 * elim.dh))
    cands = np.concatenate([np.column_stack([xy, z]) for z in zs])
    return list(cands[np.all(np.isfinite(cands), axis=1)])


def _spheres(delta: Delta, theta) -> list:
    """d + e = 0: three spheres of radius b (Stamper 3.3.2, Eqs. 3.33-3.35)."""
    cen = leg_centres(delta, theta)
    rows = 2.0 * (cen[1:] - cen[0])
    rhs = np.sum(cen[1:] ** 2, axis=1) - np.sum(cen[0] ** 2)
    direction = np.cross(rows[0], rows[1])
    norm = np.linalg.norm(direction)
    if norm < 1e-12 * delta.b**2:
        return []
    direction /= norm
    base = np.linalg.lstsq(rows, rhs, rcond=None)[0]
    off = base - cen[0]
    bq = float(direction @ off)
    disc = bq * bq - (float(off @ off) - delta.b**2)
    if disc < -1e-12 * delta.b**2:
        return []
    root = np.sqrt(max(disc, 0.0))
    return [tuple(base + (-bq + sgn * root) * direction) for sgn in (1.0, -1.0)]


def fk(delta: Delta, theta) -> FKResult:
    """Every real handle position for the motor angles theta (Stamper Section 3.3).

    Parameters
    ----------
    delta : Delta
        The design.
    theta : array_like, shape (3,)
        theta_11, theta_12, theta_13 in radians.

    Returns
    -------
    FKResult
        The poses (at most 16; Stamper's Table 3.3 has 16) and their working modes.
    """
    theta = np.asarray(theta, dtype=float)
    if theta.shape != (3,) or not np.all(np.isfinite(theta)):
        raise ValueError(f"Delta.fk: theta must be three finite angles (radians), got {theta!r}")
    if delta.offset == 0.0:
        cands = _spheres(delta, theta)
    else:
        heights = delta.a * np.sin(theta)
        pairs = [(0, 1, 2), (0, 2, 1), (1, 2, 0)]
        order = max(pairs, key=lambda o: abs(heights[o[1]] - heights[o[0]]))
        cands = _general(delta, theta, order)
    return _finish(delta, theta, cands)


def _finish(delta: Delta, theta, cands, refine: bool = True) -> FKResult:
    """Refine (optionally), keep the candidates the IK confirms, label, merge and sort."""
    if not cands:
        return FKResult(np.zeros((0, 3)), np.zeros((0, 3), dtype=np.intp))
    pts = np.array(cands, dtype=float)
    if refine:
        pts, done = _refine(delta, theta, pts)
        pts = pts[done]
    t1, _, _ = ik_all(delta, pts)
    err = np.abs(np.angle(np.exp(1j * (t1 - theta[None, :, None]))))
    err = np.where(np.isfinite(err), err, np.inf)
    ok = np.all(np.min(err, axis=-1) <= _ANGLE_TOL, axis=-1)
    pts, err = pts[ok], err[ok]
    modes = np.argmax(err <= _ANGLE_TOL, axis=-1)
    scale = delta.a + delta.b + abs(delta.c) + abs(delta.r) + abs(delta.offset)
    # many seeds refine to one pose: one representative per 1e-7 cell first, then the
    # survivors merged pairwise
    _, first = np.unique(np.round(pts / (1e-7 * scale)), axis=0, return_index=True)
    first = np.sort(first)
    pts, modes = pts[first], modes[first]
    close = np.max(np.abs(pts[:, None, :] - pts[None, :, :]), axis=-1) <= 1e-8 * scale
    keep: list[int] = []
    gone = np.zeros(len(pts), dtype=bool)
    for k in range(len(pts)):
        if not gone[k]:
            keep.append(k)
            gone |= close[k]
    pts, modes = pts[keep], modes[keep]
    order = np.lexsort((pts[:, 1], pts[:, 0], pts[:, 2]))
    return FKResult(pts[order], modes[order].astype(np.intp))
