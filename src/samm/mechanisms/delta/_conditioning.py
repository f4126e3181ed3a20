"""Numba kernels of the Delta's conditioning layer: 1/kappa = sigma_min / sigma_max of Stamper's
``J = J_I^-1 J_F`` (Eq. 4.13, :attr:`~samm.mechanisms.delta.jacobian.JacobianParts.inverse`,
``B^-1 A`` here), 2-norm, at a point and over a 3-D map's usable points (issue 35).

The matrix is dimensionally uniform (each entry 1/length), so no characteristic length enters;
kappa is the same for ``J`` and its inverse ``A^-1 B``. Its rows come from the map's own algebra
(:mod:`._kernels`: ``_row`` gives row i of A times ``rho_i q2_i`` and ``b_i rho_i``), so row i of
``B^-1 A`` is that row over ``q2_i (b_i rho_i)`` (``q2_i = d_i / rho_i^2``; a row's sign changes
no singular value).

No LAPACK: 1/kappa is the mechanisms' one closed form for a 3x3 matrix
(:func:`samm.mechanisms._linalg.inverse_condition_3x3`: the largest eigenvalue of ``M^T M``
from the trigonometric solution of its characteristic cubic, the other two from ``det M`` and
the squared cofactors of M, so that they keep their relative accuracy near both singularities,
and one-sided Jacobi where that loses digits), NaN where an entry is not finite. Its NumPy
reference is ``1 / numpy.linalg.cond(jacobian(...).inverse, 2)``
(``tests/test_delta_conditioning.py``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from ..._jit import jit
from .._linalg import inverse_condition_3x3
from ._kernels import _column, _omega, _row
from ._params import P_A, P_COS1, P_SIN1

__all__ = ["cond_map", "cond_map_into", "cond_point", "inv_cond3"]


@jit(inline="always")
def _inv_cond(m00, m01, m02, m10, m11, m12, m20, m21, m22):
    """1/kappa (2-norm) of the 3x3 matrix ``m`` (row major): 0.0 for a singular or zero
    matrix, NaN where an entry is not finite; the mechanisms' one closed form
    (:func:`samm.mechanisms._linalg.inverse_condition_3x3`, with its Jacobi fallback)."""
    if not (math.isfinite(m00) and math.isfinite(m01) and math.isfinite(m02)
            and math.isfinite(m10) and math.isfinite(m11) and math.isfinite(m12)
            and math.isfinite(m20) and math.isfinite(m21) and math.isfinite(m22)):
        return math.nan
    return inverse_condition_3x3(m00, m01, m02, m10, m11, m12, m20, m21, m22)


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
