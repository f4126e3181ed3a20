"""Polynomial roots without LAPACK: the Aberth-Ehrlich iteration for the small polynomials of
the planar forward kinematics (degree <= 6).

``np.linalg.eigvals`` of the companion matrix costs about 30 us a call from a Numba kernel (the
LAPACK call, its workspace and the matrix's allocation), more than the rest of a forward
kinematics solve. Aberth's method finds all the roots at once in scalar complex arithmetic
(cubic convergence for simple roots, linear near a multiple one); callers polish the roots they
keep on the original equations, so an iteration stopped at a few 1e-8 near a double root is
enough. Kernels validate nothing.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import jit

__all__ = ["ABERTH_MAX_ITER", "poly_roots"]

ABERTH_MAX_ITER = 200
# Starting points on two circles about the roots' geometric-mean modulus (radius times and over
# _START_SPREAD, alternately), turned off the real axis so that no start sits on a symmetry line
# of a real or self-reciprocal polynomial. For the forward kinematics' self-reciprocal sextic
# (roots in pairs z, 1/conj(z)) one circle through the real modes takes ~27 sweeps, two ~9.
_START_TURN = 0.4
_START_SPREAD = 2.0
_EPS = 2.220446049250313e-16


@jit
def _horner(p, a, deg, z, r):
    """(p(z), p'(z), b) of ``p(z) = sum_k p[k] z^k`` with ``a[k] = |p[k]|`` and ``r = |z|``:
    b = ``sum_k |p[k]| |z|^k``, the scale of p(z)'s rounding error."""
    v = p[deg]
    d = 0j
    b = a[deg]
    for k in range(deg - 1, -1, -1):
        d = d * z + v
        v = v * z + p[k]
        b = b * r + a[k]
    return v, d, b


@jit
def _abs2(z):
    return z.real * z.real + z.imag * z.imag


@jit
def poly_roots(p, deg, roots):
    """All ``deg`` roots of ``sum_k p[k] z^k`` (complex ``p[:deg + 1]``, ``p[deg] != 0``,
    ``deg <= 8``) into ``roots[:deg]``; returns the number of sweeps used
    (``ABERTH_MAX_ITER`` if some root had not converged by then).

    The starting points are evenly spaced in angle, alternately on the circles of radius
    ``2 rho`` and ``rho / 2``, ``rho = |p[0] / p[deg]|^(1/deg)`` (the geometric mean of the
    roots' moduli). Each sweep updates the roots in place
    (Gauss-Seidel): ``z_i -= w / (1 - w sum_{j != i} 1 / (z_i - z_j))`` with
    ``w = p(z_i) / p'(z_i)``. A root is final once ``|p(z_i)|`` is at rounding level
    (``<= 8 eps sum_k |p_k| |z_i|^k``, so a double root stops at about sqrt(eps)) or its
    correction is below ``1e-15 |z_i|``.
    """
    if deg <= 0:
        return 0
    if deg == 1:
        roots[0] = -p[0] / p[1]
        return 0
    a = np.empty(deg + 1)
    for k in range(deg + 1):
        a[k] = abs(p[k])
    radius = (a[0] / a[deg]) ** (1.0 / deg) if a[0] > 0.0 else 1.0
    if not (radius > 0.0 and math.isfinite(radius)):
        radius = 1.0
    for i in range(deg):
        t = 2.0 * math.pi * i / deg + _START_TURN
        rr = radius * _START_SPREAD if i % 2 == 0 else radius / _START_SPREAD
        roots[i] = complex(rr * math.cos(t), rr * math.sin(t))
    tol = (8.0 * _EPS) ** 2
    final = 0  # bit i: root i is final
    every = (1 << deg) - 1
    for it in range(ABERTH_MAX_ITER):
        for i in range(deg):
            if final & (1 << i):
                continue
            z = roots[i]
            z2 = _abs2(z)
            v, d, b = _horner(p, a, deg, z, math.sqrt(z2))
            if _abs2(v) <= tol * b * b:
                final |= 1 << i
                continue
            s = 0j
            for j in range(deg):
                if j != i:
                    diff = z - roots[j]
                    if diff != 0j:
                        s += 1.0 / diff
            if d == 0j:  # a critical point of p: step along the other roots' repulsion only
                corr = 1.0 / s if s != 0j else complex(1e-8 * (math.sqrt(z2) + 1.0), 0.0)
            else:
                w = v / d
                corr = w / (1.0 - w * s)
            roots[i] = z - corr
            if _abs2(corr) <= 1e-30 * z2:
                final |= 1 << i
        if final == every:
            return it + 1
    return ABERTH_MAX_ITER
