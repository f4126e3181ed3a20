"""Statics of the 3-RPR: the handle wrench of leg forces, the leg forces of a wrench, and the
isotropic force / torque capability. Importable from :mod:`samm.mechanisms.rpr3` and
:mod:`samm.mechanisms.rpr3.kinematics` (which imports this module at its end).
"""

from __future__ import annotations

import math

import numpy as np

from ...errors import SingularPoseError
from ..statics import unit_columns
from .geometry import Rpr3
from .kinematics import _as_poses, _require, jacobian

__all__ = ["actuator_forces", "effort_matrices", "effort_matrix", "handle_wrench",
           "isotropic_capability"]


def isotropic_capability(mech: Rpr3, pose, which: str = "force", limit=1.0) -> np.ndarray:
    """The isotropic force or torque per unit leg force at each pose (NumPy reference of the
    ``force`` and ``torque`` layer kernels), or for leg limits ``limit``.

    With leg forces ``tau = J^-T w`` and every leg within +-1: ``force``, the largest |f|
    available in every direction with zero moment, ``1 / max_i ||(J^-T)[i, :2]||``; ``torque``,
    the largest |m| with zero force, ``1 / max_i |(J^-T)[i, 2]|``. Row i of J^-T is the cross
    product of the other two rows of J over det J, so both are 0 at a singularity.

    Parameters
    ----------
    mech : Rpr3
    pose : array_like of shape (..., 3)
    which : {"force", "torque"}
    limit : float or sequence of 3 floats, optional
        The legs' force limits (leg i within +-limit_i); 1: the capability per unit leg force.

    Returns
    -------
    ndarray of shape (...)
        NaN where a leg has zero length.

    Examples
    --------
    >>> mech = Rpr3(base_q=(10.0, 0.0), base_r=(5.0, 8.0))
    >>> isotropic_capability(mech, [5.0, 3.0, 0.6]).round(4)
    np.float64(1.4788)
    """
    _require(mech, "isotropic_capability")
    if which not in ("force", "torque"):
        raise ValueError(f'which must be "force" or "torque", got {which!r}')
    j = jacobian(mech, pose)
    adj = np.stack([np.cross(j[..., 1, :], j[..., 2, :]), np.cross(j[..., 2, :], j[..., 0, :]),
                    np.cross(j[..., 0, :], j[..., 1, :])], axis=-2)  # (J^-T) det J
    det = np.abs(np.linalg.det(np.where(np.isfinite(j), j, 0.0)))
    c = np.broadcast_to(np.asarray(limit, dtype=np.float64), (3,))
    g = np.linalg.norm(adj[..., :2], axis=-1) if which == "force" else np.abs(adj[..., 2])
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = (c / g).min(axis=-1)  # min_i c_i / ||row i of J^-T|| (det J factored out)
        return np.where(g.max(axis=-1) > 0, det * ratio, np.nan)


def _singular_tolerance(j: np.ndarray) -> float:
    return 1e-12 * max(1.0, float(np.abs(j).max())) ** 3


def handle_wrench(mech: Rpr3, pose, forces) -> np.ndarray:
    """The wrench ``F = (f_x, f_y, m) = J^T tau`` on the handle from actuator forces ``tau``.

    Parameters
    ----------
    mech : Rpr3
    pose : array_like of shape (3,)
    forces : array_like of shape (3,)
        Actuator forces, positive pushing a leg longer.

    Returns
    -------
    ndarray of shape (3,)
        Force on the handle and moment about H.
    """
    _require(mech, "handle_wrench")
    j = jacobian(mech, _as_poses(pose).reshape(3))
    tau = np.asarray(forces, dtype=np.float64)
    if tau.shape != (3,):
        raise ValueError(f"forces must have shape (3,); got shape {tau.shape}")
    return j.T @ tau


def actuator_forces(mech: Rpr3, pose, wrench) -> np.ndarray:
    """The actuator forces ``tau = J^-T F`` that render the handle wrench ``F``.

    Parameters
    ----------
    mech : Rpr3
    pose : array_like of shape (3,)
    wrench : array_like of shape (3,)
        Wanted ``(f_x, f_y, m)``, moment about H.

    Returns
    -------
    ndarray of shape (3,)

    Raises
    ------
    SingularPoseError
        When J is singular at the pose (no finite forces render every wrench there).
    """
    _require(mech, "actuator_forces")
    x = _as_poses(pose).reshape(3)
    j = jacobian(mech, x)
    f = np.asarray(wrench, dtype=np.float64)
    if f.shape != (3,):
        raise ValueError(f"wrench must have shape (3,); got shape {f.shape}")
    _check_regular(x, j)
    return np.linalg.solve(j.T, f)


def effort_matrix(mech: Rpr3, pose) -> np.ndarray:
    """``M = J^-T`` at a pose, column k being ``actuator_forces(mech, pose, e_k)`` bit for bit,
    from one Jacobian (:func:`samm.mechanisms.statics.effort_matrix`).

    Raises
    ------
    SingularPoseError
        When J is singular at the pose.
    """
    _require(mech, "effort_matrix")
    x = _as_poses(pose).reshape(3)
    j = jacobian(mech, x)
    _check_regular(x, j)
    return unit_columns(lambda e: np.linalg.solve(j.T, e), 3)


def effort_matrices(mech: Rpr3, poses) -> np.ndarray:
    """:func:`effort_matrix` at each of ``poses`` (N, 3), vectorized: shape (N, 3, 3), NaN where
    J is singular (the same test as :func:`actuator_forces`) and equal bit for bit to
    :func:`effort_matrix` elsewhere (the same LAPACK solve of each pose's ``J^T``)."""
    _require(mech, "effort_matrices")
    x = _as_poses(poses).reshape(-1, 3)
    j = jacobian(mech, x)
    finite = np.all(np.isfinite(j), axis=(-2, -1))
    det = np.linalg.det(np.where(finite[:, None, None], j, 0.0))
    with np.errstate(invalid="ignore"):
        tol = 1e-12 * np.maximum(1.0, np.abs(j).max(axis=(-2, -1))) ** 3
        ok = finite & (np.abs(det) > tol)
    out = np.full((len(x), 3, 3), np.nan)
    jt = np.swapaxes(j[ok], -1, -2)
    for k, e in enumerate(np.eye(3)):
        out[ok, :, k] = np.linalg.solve(jt, e)
    return out


def _check_regular(x: np.ndarray, j: np.ndarray) -> None:
    """Raise :class:`SingularPoseError` where ``J`` at pose ``x`` is singular (or not finite)."""
    det = np.linalg.det(j) if np.all(np.isfinite(j)) else 0.0
    if not abs(det) > _singular_tolerance(j):
        raise SingularPoseError(
            f"pose ({x[0]:g}, {x[1]:g}, {math.degrees(x[2]):g} deg) is singular"
            f" (det J = {det:.3g}): the actuators cannot render every wrench there"
        )
