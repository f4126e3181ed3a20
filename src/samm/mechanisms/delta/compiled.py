"""The Delta's compiled kernels from Python: the 3-D manipulability map, IK, tracking, FK.

Each function validates its arguments (errors name the bad one), packs the design
(:func:`._params.pack`) and calls its kernel in :mod:`samm.mechanisms.delta._kernels`. The
NumPy functions of the package (:func:`~samm.mechanisms.delta.ik_all`,
:func:`~samm.mechanisms.delta.jacobian`, :func:`~samm.mechanisms.delta.track`,
:func:`~samm.mechanisms.delta.fk`) are their references.

Examples
--------
>>> import numpy as np
>>> len(fk_compiled(Delta.stamper_table31(), np.radians([10.0, 45.0, 35.0])))
16
"""

from __future__ import annotations

import math

import numpy as np

from ..._checks import check_memory
from . import _kernels
from ._geometry import Delta
from ._params import MAX_POSES, pack
from .fk import FKResult
from .ik import FALCON_MODES, _check_modes

__all__ = ["cond_compiled", "cond_map", "fk_compiled", "ik_compiled", "omega_compiled", "omega_map",
           "track_compiled"]

_MAP_BYTES_PER_POINT = 8   # the float64 map; the per-column table is 121 bytes a column


def _check_delta(delta) -> None:
    if not isinstance(delta, Delta):
        raise ValueError(f"delta must be a Delta, got {type(delta).__name__}")


def _vector3(value, name: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be three finite numbers, got {value!r}")
    return np.ascontiguousarray(arr)


def _modes(modes) -> tuple[int, int, int]:
    m = _check_modes(modes)
    return int(m[0]), int(m[1]), int(m[2])


def ik_compiled(delta: Delta, p, modes=FALCON_MODES) -> np.ndarray:
    """Every leg's joint angles at handle position p in its working mode.

    Parameters
    ----------
    delta : Delta
        The design.
    p : array_like, shape (3,)
        The handle position.
    modes : sequence of 3 int
        Each leg's working mode, 0..3 (:mod:`samm.mechanisms.delta.ik`).

    Returns
    -------
    numpy.ndarray, shape (3, 3)
        ``[leg, k]``: theta_1, theta_2, theta_3 of that leg (radians); NaN where it does not
        reach p (:func:`~samm.mechanisms.delta.ik_all`'s values in that mode).
    """
    _check_delta(delta)
    p = _vector3(p, "p")
    out = np.empty((3, 3))
    _kernels.ik_point(pack(delta), p[0], p[1], p[2], *_modes(modes), out)
    return out


def omega_compiled(delta: Delta, p, modes=FALCON_MODES) -> float:
    """The manipulability omega = det A prod b_i at p (NaN where a leg does not reach).

    :func:`~samm.mechanisms.delta.jacobian`'s ``type2 * type1``, a length cubed.
    """
    _check_delta(delta)
    p = _vector3(p, "p")
    return float(_kernels.omega_point(pack(delta), p[0], p[1], p[2], *_modes(modes)))


def omega_map(delta: Delta, modes, origin, step: float, shape,
              threshold: float = 0.0) -> np.ndarray:
    """The manipulability map over a regular (x, y, z) grid.

    Parameters
    ----------
    delta : Delta
        The design.
    modes : sequence of 3 int
        Each leg's working mode.
    origin : array_like, shape (3,)
        The grid's first point (x0, y0, z0).
    step : float
        The grid spacing (> 0), the same along x, y and z.
    shape : sequence of 3 int
        Points along x, y, z (each >= 1).
    threshold : float, optional
        The smallest usable ``|omega|`` (>= 0).

    Returns
    -------
    numpy.ndarray, shape (nz, ny, nx)
        ``[iz, iy, ix]``: omega at ``origin + step (ix, iy, iz)`` where every leg reaches and
        ``|omega| >= threshold``, else 0.0.

    Raises
    ------
    ValueError
        A bad argument (named), or a map larger than the memory limit
        (:func:`samm._checks.check_memory`; a ConfigError, a ValueError).
    """
    _check_delta(delta)
    m = _modes(modes)
    o = _vector3(origin, "origin")
    if isinstance(step, bool) or not isinstance(step, int | float) \
            or not (math.isfinite(step) and step > 0.0):
        raise ValueError(f"step must be a finite number > 0, got {step!r}")
    if isinstance(shape, str) or not hasattr(shape, "__len__") or len(shape) != 3 or not all(
            isinstance(n, int | np.integer) and not isinstance(n, bool) and n >= 1
            for n in shape):
        raise ValueError(f"shape must be three integers >= 1 (nx, ny, nz), got {shape!r}")
    if isinstance(threshold, bool) or not isinstance(threshold, int | float) \
            or not (math.isfinite(threshold) and threshold >= 0.0):
        raise ValueError(f"threshold must be a finite number >= 0, got {threshold!r}")
    nx, ny, nz = (int(n) for n in shape)
    check_memory("shape", list(shape), float(nx) * ny * nz * _MAP_BYTES_PER_POINT
                 + float(nx) * ny * 121,
                 f"the Delta's map of {nx} x {ny} x {nz} points x {_MAP_BYTES_PER_POINT} bytes"
                 " needs")
    out = np.empty((nz, ny, nx))
    _kernels.omega_map(pack(delta), *m, o[0], o[1], o[2], float(step), nx, ny, nz,
                       float(threshold), out)
    return out


def cond_compiled(delta: Delta, p, modes=FALCON_MODES) -> float:
    """1/kappa (2-norm) of Stamper's ``J = J_I^-1 J_F`` at p (NaN where a leg does not reach).

    :func:`~samm.mechanisms.delta.jacobian`'s ``1 / numpy.linalg.cond(parts.inverse, 2)``
    (:mod:`._conditioning`).
    """
    from . import _conditioning

    _check_delta(delta)
    p = _vector3(p, "p")
    return float(_conditioning.cond_point(pack(delta), p[0], p[1], p[2], *_modes(modes)))


def cond_map(delta: Delta, modes, origin, step: float, omega) -> np.ndarray:
    """The ``conditioning`` layer of a map: 1/kappa at its usable points.

    Parameters
    ----------
    delta, modes, origin, step
        As the map's (:func:`omega_map`).
    omega : numpy.ndarray, shape (nz, ny, nx)
        :func:`omega_map`'s map of that design, modes and grid (0: unusable).

    Returns
    -------
    numpy.ndarray, shape (nz, ny, nx)
        1/kappa of ``J = B^-1 A`` in [0, 1] where ``omega`` is nonzero, NaN elsewhere.
    """
    from . import _conditioning

    _check_delta(delta)
    m = _modes(modes)
    o = _vector3(origin, "origin")
    if isinstance(step, bool) or not isinstance(step, int | float) \
            or not (math.isfinite(step) and step > 0.0):
        raise ValueError(f"step must be a finite number > 0, got {step!r}")
    omega = np.asarray(omega)
    if omega.ndim != 3 or omega.dtype != np.float64:
        raise ValueError(f"omega must be a 3-D float64 map, got {omega.dtype} of shape"
                         f" {omega.shape}")
    nz, ny, nx = omega.shape
    check_memory("omega", list(omega.shape), float(omega.size) * 8 + float(nx) * ny * 120,
                 f"the Delta's conditioning layer of {nx} x {ny} x {nz} points x 8 bytes needs")
    out = np.empty(omega.shape)
    _conditioning.cond_map(pack(delta), *m, o[0], o[1], o[2], float(step), nx, ny, nz,
                           np.ascontiguousarray(omega), out)
    return out


def track_compiled(delta: Delta, theta, p_prev, modes=FALCON_MODES, tol: float = 1e-12,
                   max_iter: int = 20) -> tuple[np.ndarray, bool]:
    """Tracking FK (compiled :func:`~samm.mechanisms.delta.track`): Newton from ``p_prev``.

    Returns
    -------
    p : numpy.ndarray, shape (3,)
        The pose.
    converged : bool
        Whether the motor-angle error fell below ``tol``.
    """
    _check_delta(delta)
    theta = _vector3(theta, "theta")
    p_prev = _vector3(p_prev, "p_prev")
    if isinstance(tol, bool) or not isinstance(tol, int | float) or not tol >= 0.0:
        raise ValueError(f"tol must be a number >= 0, got {tol!r}")
    if isinstance(max_iter, bool) or not isinstance(max_iter, int | np.integer) or max_iter < 0:
        raise ValueError(f"max_iter must be an integer >= 0, got {max_iter!r}")
    out = np.empty(3)
    code = _kernels.track(pack(delta), theta, p_prev, *_modes(modes), float(tol),
                          int(max_iter), out)
    return out, bool(code >= 0)


def fk_compiled(delta: Delta, theta) -> FKResult:
    """Every real pose (compiled :func:`~samm.mechanisms.delta.fk`), sorted by z, x, y."""
    _check_delta(delta)
    theta = np.asarray(theta, dtype=float)
    if theta.shape != (3,) or not np.all(np.isfinite(theta)):
        raise ValueError(f"theta must be three finite angles (radians), got {theta!r}")
    out = np.empty((MAX_POSES, 3))
    modes = np.empty((MAX_POSES, 3), dtype=np.int64)
    n = _kernels.fk_all(pack(delta), np.ascontiguousarray(theta), out, modes)
    return FKResult(out[:n].copy(), modes[:n].astype(np.intp))
