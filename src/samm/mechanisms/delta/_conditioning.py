"""Numba kernels of the Delta's conditioning layer: 1/kappa = sigma_min / sigma_max of Stamper's
``J = J_I^-1 J_F`` (Eq. 4.13, :attr:`~samm.mechanisms.delta.jacobian.JacobianParts.inverse`,
``B^-1 A`` here), 2-norm, at a point and over a 3-D map's usable points (issue 35).

The matrix is dimensionally uniform (each entry 1/length), so no characteristic length enters;
kappa is the same for ``J`` and its inverse ``A^-1 B``. Its rows come from the map's own algebra
(:mod:`._kernels`: ``_row`` gives row i of A times ``rho_i q2_i`` and ``b_i rho_i``), so row i of
``B^-1 A`` is that row over ``q2_i (b_i rho_i)`` (``q2_i = d_i / rho_i^2``; a row's sign changes
no singular value).

No LAPACK: with ``M`` scaled by its largest entry and ``S = M^T M``, the largest eigenvalue
``lambda_1`` of S is the closed form of a symmetric 3x3 (the trigonometric solution of the
characteristic cubic; its absolute error is a few ulps of ``lambda_1``, so it is accurate to
the last digits). The two others come from the invariants instead of the trace, so that they
keep their relative accuracy near both singularities (a row of M large: type 1, ``b_i -> 0``;
``det M -> 0``: type 2): ``e3 = lambda_1 lambda_2 lambda_3 = det(M)^2`` and ``e2 = lambda_1
lambda_2 + lambda_1 lambda_3 + lambda_2 lambda_3`` = the sum of the squared 2x2 minors of M
(its cofactors), each a sum of products with one factor from each of two rows, so a row scale
factors out of it. Then ``lambda_2 lambda_3 = e3 / lambda_1``, ``lambda_2 + lambda_3 = (e2 -
lambda_2 lambda_3) / lambda_1`` (no cancellation: ``lambda_2 lambda_3 <= e2 / 3``),
``lambda_2`` the larger root of that quadratic, ``lambda_3 = (lambda_2 lambda_3) / lambda_2``,
and ``1/kappa = sqrt(lambda_3 / lambda_1)``. Its NumPy reference is ``1 /
numpy.linalg.cond(jacobian(...).inverse, 2)`` (``tests/test_delta_conditioning.py``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from ..._jit import jit
from ._kernels import _column, _det3, _omega, _row
from ._params import P_A, P_COS1, P_SIN1

__all__ = ["cond_map", "cond_map_into", "cond_point", "inv_cond3"]


@jit(inline="always")
def _inv_cond(m00, m01, m02, m10, m11, m12, m20, m21, m22):
    """1/kappa (2-norm) of the 3x3 matrix ``m`` (row major): 0.0 for a singular or zero
    matrix, NaN where an entry is not finite (the module docstring's method)."""
    big = max(max(max(abs(m00), abs(m01)), max(abs(m02), abs(m10))),
              max(max(abs(m11), abs(m12)), max(max(abs(m20), abs(m21)), abs(m22))))
    if not math.isfinite(big):
        return np.nan
    if big == 0.0:
        return 0.0
    inv = 1.0 / big
    m00, m01, m02 = m00 * inv, m01 * inv, m02 * inv
    m10, m11, m12 = m10 * inv, m11 * inv, m12 * inv
    m20, m21, m22 = m20 * inv, m21 * inv, m22 * inv
    s00 = m00 * m00 + m10 * m10 + m20 * m20
    s11 = m01 * m01 + m11 * m11 + m21 * m21
    s22 = m02 * m02 + m12 * m12 + m22 * m22
    s01 = m00 * m01 + m10 * m11 + m20 * m21
    s02 = m00 * m02 + m10 * m12 + m20 * m22
    s12 = m01 * m02 + m11 * m12 + m21 * m22
    q = (s00 + s11 + s22) / 3.0
    p1 = s01 * s01 + s02 * s02 + s12 * s12
    d0, d1, d2 = s00 - q, s11 - q, s22 - q
    p2 = d0 * d0 + d1 * d1 + d2 * d2 + 2.0 * p1
    if p2 > 0.0:
        p = math.sqrt(p2 / 6.0)
        ip = 1.0 / p
        r = 0.5 * _det3(d0 * ip, s01 * ip, s02 * ip, s01 * ip, d1 * ip, s12 * ip,
                        s02 * ip, s12 * ip, d2 * ip)
        r = min(max(r, -1.0), 1.0)
        lam1 = q + 2.0 * p * math.cos(math.acos(r) / 3.0)
    else:  # S = q I
        lam1 = q
    # the cofactors of m: e2 their squares' sum, det m from the first row's
    c00 = m11 * m22 - m12 * m21
    c01 = m12 * m20 - m10 * m22
    c02 = m10 * m21 - m11 * m20
    c10 = m02 * m21 - m01 * m22
    c11 = m00 * m22 - m02 * m20
    c12 = m01 * m20 - m00 * m21
    c20 = m01 * m12 - m02 * m11
    c21 = m02 * m10 - m00 * m12
    c22 = m00 * m11 - m01 * m10
    e2 = (c00 * c00 + c01 * c01 + c02 * c02 + c10 * c10 + c11 * c11 + c12 * c12
          + c20 * c20 + c21 * c21 + c22 * c22)
    det = _det3(m00, m01, m02, m10, m11, m12, m20, m21, m22)
    prod = det * det / lam1                 # lambda_2 lambda_3
    total = (e2 - prod) / lam1              # lambda_2 + lambda_3
    lam2 = 0.5 * (total + math.sqrt(max(total * total - 4.0 * prod, 0.0)))
    if not (lam2 > 0.0):
        return 0.0
    lam3 = prod / lam2
    return min(math.sqrt(max(lam3, 0.0) / lam1), 1.0)


@jit
def inv_cond3(m):
    """1/kappa (2-norm) of a 3x3 array ``m`` (:func:`_inv_cond`), for the tests."""
    return _inv_cond(m[0, 0], m[0, 1], m[0, 2], m[1, 0], m[1, 1], m[1, 2],
                     m[2, 0], m[2, 1], m[2, 2])


@jit(inline="always")
def _cond_rows(a, inv2a, s10, s11, s12, c0, c1, c2, n0, n1, n2, z, zz, tab, j):
    """1/kappa of ``B^-1 A`` at height z over column j of the per-column table ``tab`` (the
    map's: five numbers a leg, :func:`._kernels.omega_map_into`)."""
    _, a00, a01, a02, b0, d0 = _row(a, inv2a, s10, c0, n0, z, zz, tab[0, j], tab[1, j],
                                    tab[2, j], tab[3, j], tab[4, j])
    _, a10, a11, a12, b1, d1 = _row(a, inv2a, s11, c1, n1, z, zz, tab[5, j], tab[6, j],
                                    tab[7, j], tab[8, j], tab[9, j])
    _, a20, a21, a22, b2, d2 = _row(a, inv2a, s12, c2, n2, z, zz, tab[10, j], tab[11, j],
                                    tab[12, j], tab[13, j], tab[14, j])
    # row i of A times rho q2, over q2 (b rho) = rho^2 q2 (b rho) / rho^2 = d (b rho) / rho^2
    f0 = tab[3, j] / (d0 * b0)
    f1 = tab[8, j] / (d1 * b1)
    f2 = tab[13, j] / (d2 * b2)
    return _inv_cond(a00 * f0, a01 * f0, a02 * f0, a10 * f1, a11 * f1, a12 * f1,
                     a20 * f2, a21 * f2, a22 * f2)


@jit
def cond_point(params, x, y, z, m0, m1, m2):
    """1/kappa of ``J = B^-1 A`` at (x, y, z) in the modes (NaN where a leg does not reach)."""
    modes = (m0, m1, m2)
    tab = np.empty((15, 1))
    every = True
    for i in range(3):
        ok, qu, st3, ctr, rho2, kk = _column(params, i, x, y, modes[i])
        tab[5 * i, 0], tab[5 * i + 1, 0], tab[5 * i + 2, 0] = qu, st3, ctr
        tab[5 * i + 3, 0], tab[5 * i + 4, 0] = rho2, kk
        every = every and ok
    if not every or math.isnan(_omega(params, modes, x, y, z)):   # the map's reach test
        return np.nan
    a = params[P_A]
    inv2a = 0.5 / a
    zz = z * z
    return _cond_rows(a, inv2a, -1.0 if m0 % 2 == 0 else 1.0, -1.0 if m1 % 2 == 0 else 1.0,
                      -1.0 if m2 % 2 == 0 else 1.0, params[P_COS1], params[P_COS1 + 1],
                      params[P_COS1 + 2], params[P_SIN1], params[P_SIN1 + 1],
                      params[P_SIN1 + 2], z, zz, tab, 0)


@jit(inline="always")
def _cond_slices(params, m0, m1, m2, z0, step, nx, ny, iz, omega, tab, out):
    """1/kappa on slice iz at the usable points of ``omega`` (nonzero), NaN elsewhere."""
    a = params[P_A]
    inv2a = 0.5 / a
    s10 = -1.0 if m0 % 2 == 0 else 1.0
    s11 = -1.0 if m1 % 2 == 0 else 1.0
    s12 = -1.0 if m2 % 2 == 0 else 1.0
    c0, c1, c2 = params[P_COS1], params[P_COS1 + 1], params[P_COS1 + 2]
    n0, n1, n2 = params[P_SIN1], params[P_SIN1 + 1], params[P_SIN1 + 2]
    z = z0 + iz * step
    zz = z * z
    for iy in range(ny):
        base = iy * nx
        for ix in range(nx):
            if omega[iz, iy, ix] != 0.0:
                out[iz, iy, ix] = _cond_rows(a, inv2a, s10, s11, s12, c0, c1, c2, n0, n1, n2,
                                             z, zz, tab, base + ix)
            else:
                out[iz, iy, ix] = np.nan


@jit
def cond_map_into(params, m0, m1, m2, z0, step, nx, ny, nz, omega, tab, out):
    """1/kappa at every usable point of the map ``omega`` (nz, ny, nx) that
    :func:`._kernels.omega_map_into` has just written with the per-column table ``tab`` (the
    same design, modes and grid), NaN elsewhere, into ``out``; one thread."""
    for iz in range(nz):
        _cond_slices(params, m0, m1, m2, z0, step, nx, ny, iz, omega, tab, out)


@jit(parallel=True)
def cond_map(params, m0, m1, m2, x0, y0, z0, step, nx, ny, nz, omega, out):
    """1/kappa at every usable point of the map ``omega`` (:func:`._kernels.omega_map` of the
    same design, modes and grid), NaN elsewhere, into ``out``; the z-slices in parallel. The
    per-column table is rebuilt as the map builds it, so the values are
    :func:`cond_map_into`'s bit for bit."""
    modes = (m0, m1, m2)
    ncol = nx * ny
    tab = np.empty((15, ncol))
    for j in prange(ncol):
        iy = j // nx
        x = x0 + (j - iy * nx) * step
        y = y0 + iy * step
        for i in range(3):
            _, qu, st3, ctr, rho2, kk = _column(params, i, x, y, modes[i])
            tab[5 * i, j], tab[5 * i + 1, j], tab[5 * i + 2, j] = qu, st3, ctr
            tab[5 * i + 3, j], tab[5 * i + 4, j] = rho2, kk
    for iz in prange(nz):
        _cond_slices(params, m0, m1, m2, z0, step, nx, ny, iz, omega, tab, out)
