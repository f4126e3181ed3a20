"""Small dense linear algebra for the per-pose kernels: singular values of 2x2 and 3x3 matrices.

Allocation-free Numba kernels (they run once per pose inside the map loops), accurate to a few
units in the last place, and a plain NumPy check in the tests (``numpy.linalg.svd``).
"""

from __future__ import annotations

import math

from .._jit import jit

_EPS = 2.220446049250313e-16
_MAX_SWEEPS = 30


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
def inverse_condition_3x3(a00, a01, a02, a10, a11, a12, a20, a21, a22):
    """sigma_min / sigma_max of the 3x3 matrix ``[[a00, a01, a02], ...]`` (0 if it is zero).

    One-sided Jacobi (Hestenes): plane rotations orthogonalize the columns, whose norms are then
    the singular values, to high relative accuracy; a handful of sweeps converge for 3x3.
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
