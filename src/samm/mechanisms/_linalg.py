"""Small dense linear algebra for the per-pose kernels: singular values of 2x2 and 3x3 matrices.

Allocation-free Numba kernels (they run once per pose inside the map loops), accurate to about
1e-12 relative, checked against ``numpy.linalg.svd`` in the tests.
"""

from __future__ import annotations

import math

from .._jit import jit

_EPS = 2.220446049250313e-16
_MAX_SWEEPS = 30
_GAP = 1e-4  # relative gap below which the closed form hands over to Jacobi
_ILL = 1e7  # sigma_1^4 / (sigma_2 sigma_3)^2 beyond which it hands over too


@jit(inline="always")
def inverse_condition_2x2(a, b, c, d):
    """sigma_min / sigma_max of ``[[a, b], [c, d]]`` (0 for the zero matrix).

    Closed form: with E = (a + d)/2, F = (a - d)/2, G = (c + b)/2, H = (c - b)/2 the singular
    values are sqrt(E^2 + H^2) +- sqrt(F^2 + G^2); the smaller one is taken as |det| / sigma_max,
    which stays accurate near a singularity (where the difference would cancel).
    """
    q = math.hypot(0.5 * (a + d), 0.5 * (c - b))
    r = math.hypot(0.5 * (a - d), 0.5 * (c + b))
    s1 = q + r
    if s1 == 0.0:
        return 0.0
    return min(1.0, abs(a * d - b * c) / (s1 * s1))


@jit(inline="always")
def _rotate(x0, x1, x2, y0, y1, y2):
    """One Jacobi rotation making columns x and y orthogonal; returns them and whether it turned."""
    alpha = x0 * x0 + x1 * x1 + x2 * x2
    beta = y0 * y0 + y1 * y1 + y2 * y2
    gamma = x0 * y0 + x1 * y1 + x2 * y2
    if not (abs(gamma) > _EPS * math.sqrt(alpha * beta)):
        return x0, x1, x2, y0, y1, y2, False
    zeta = (beta - alpha) / (2.0 * gamma)
    t = math.copysign(1.0, zeta) / (abs(zeta) + math.sqrt(1.0 + zeta * zeta))
    c = 1.0 / math.sqrt(1.0 + t * t)
    s = c * t
    return (c * x0 - s * y0, c * x1 - s * y1, c * x2 - s * y2,
            s * x0 + c * y0, s * x1 + c * y1, s * x2 + c * y2, True)


@jit(inline="always")
def _inverse_condition_3x3_jacobi(a00, a01, a02, a10, a11, a12, a20, a21, a22):
    """sigma_min / sigma_max of a 3x3 matrix by one-sided Jacobi (0 if it is zero).

    Plane rotations (Hestenes) orthogonalize the columns, whose norms are then the singular
    values, to high relative accuracy; three or four sweeps converge for 3x3. Robust but about
    six times slower than the closed form of :func:`inverse_condition_3x3`, which falls back to
    it where that form loses digits.
    """
    # Columns u, v, w.
    u0, u1, u2 = a00, a10, a20
    v0, v1, v2 = a01, a11, a21
    w0, w1, w2 = a02, a12, a22
    for _ in range(_MAX_SWEEPS):
        u0, u1, u2, v0, v1, v2, t1 = _rotate(u0, u1, u2, v0, v1, v2)
        u0, u1, u2, w0, w1, w2, t2 = _rotate(u0, u1, u2, w0, w1, w2)
        v0, v1, v2, w0, w1, w2, t3 = _rotate(v0, v1, v2, w0, w1, w2)
        if not (t1 or t2 or t3):
            break
    su = math.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
    sv = math.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
    sw = math.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
    hi = max(su, sv, sw)
    if hi == 0.0:
        return 0.0
    return min(su, sv, sw) / hi


@jit(inline="always")
def inverse_condition_3x3(a00, a01, a02, a10, a11, a12, a20, a21, a22):
    """sigma_min / sigma_max of the 3x3 matrix ``[[a00, a01, a02], ...]`` (0 if it is zero).

    Closed form, from invariants computed from the matrix J itself: the largest eigenvalue
    lambda_1 of J^T J by the trigonometric solution of its characteristic cubic (Smith 1961),
    then, with ``P = det(J)^2 / lambda_1 = lambda_2 lambda_3`` and
    ``S = (||adj J||_F^2 - P) / lambda_1 = lambda_2 + lambda_3`` (no cancellation: the
    subtraction removes at most a third), ``lambda_2 = (S + sqrt(S^2 - 4P)) / 2`` and
    ``sigma_3 / sigma_1 = sqrt(P / (lambda_1 lambda_2))``. Where this loses digits (nearly equal
    singular values, or sigma_1^2 / (sigma_2 sigma_3) beyond about 3000), the one-sided Jacobi
    method decides instead; either way the result agrees with a full SVD to about 1e-12.
    """
    g00 = a00 * a00 + a10 * a10 + a20 * a20
    g11 = a01 * a01 + a11 * a11 + a21 * a21
    g22 = a02 * a02 + a12 * a12 + a22 * a22
    g01 = a00 * a01 + a10 * a11 + a20 * a21
    g02 = a00 * a02 + a10 * a12 + a20 * a22
    g12 = a01 * a02 + a11 * a12 + a21 * a22
    m = (g00 + g11 + g22) / 3.0
    d0 = g00 - m
    d1 = g11 - m
    d2 = g22 - m
    p2 = (d0 * d0 + d1 * d1 + d2 * d2 + 2.0 * (g01 * g01 + g02 * g02 + g12 * g12)) / 6.0
    if not (p2 > _GAP * m * m):  # nearly isotropic (or zero, or NaN)
        return _inverse_condition_3x3_jacobi(a00, a01, a02, a10, a11, a12, a20, a21, a22)
    p = math.sqrt(p2)
    det_b = (d0 * (d1 * d2 - g12 * g12) - g01 * (g01 * d2 - g12 * g02)
             + g02 * (g01 * g12 - d1 * g02))
    r = det_b / (2.0 * p2 * p)
    if r <= -1.0 + _GAP:  # the two largest singular values nearly equal
        return _inverse_condition_3x3_jacobi(a00, a01, a02, a10, a11, a12, a20, a21, a22)
    lam1 = m + 2.0 * p * math.cos(math.acos(min(r, 1.0)) / 3.0)
    # Cofactors of J: ||adj J||_F^2 = sum of the products of pairs of eigenvalues; det J.
    k00 = a11 * a22 - a12 * a21
    k01 = a12 * a20 - a10 * a22
    k02 = a10 * a21 - a11 * a20
    k10 = a02 * a21 - a01 * a22
    k11 = a00 * a22 - a02 * a20
    k12 = a01 * a20 - a00 * a21
    k20 = a01 * a12 - a02 * a11
    k21 = a02 * a10 - a00 * a12
    k22 = a00 * a11 - a01 * a10
    c1 = (k00 * k00 + k01 * k01 + k02 * k02 + k10 * k10 + k11 * k11 + k12 * k12
          + k20 * k20 + k21 * k21 + k22 * k22)
    det = a00 * k00 + a01 * k01 + a02 * k02
    prod = det * det / lam1
    s = (c1 - prod) / lam1
    disc = s * s - 4.0 * prod
    # Nearly equal smaller singular values, or det J too small for its digits.
    if not (disc > _GAP * s * s) or not (lam1 * lam1 < _ILL * prod):
        return _inverse_condition_3x3_jacobi(a00, a01, a02, a10, a11, a12, a20, a21, a22)
    lam2 = 0.5 * (s + math.sqrt(disc))
    return min(1.0, math.sqrt(prod / (lam2 * lam1)))
