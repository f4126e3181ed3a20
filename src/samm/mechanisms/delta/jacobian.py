"""The Delta's Jacobian, its two singularity types, statics and tracking FK (Stamper Ch. 4).

Stamper's Section 4.2: differentiating leg i's loop closure (Eq. 4.5-4.7) and eliminating the
passive rates gives ``a sin(t2 - t1) sin(t3) theta_1i_dot = l_i . p_dot`` (Eq. 4.9) with

    l_i = R(phi_i)^T (sin t3 cos t2, cos t3, sin t3 sin t2),

the unit vector along the parallelogram side CD (his n_CD,i, Eq. 4.20). Stacked (Eq. 4.11),

    J_I theta_dot = J_F p_dot,   J_F = [l_1; l_2; l_3],   J_I = diag(a sin(t2i - t1i) sin t3i),

(Eq. 4.12); here ``A = J_F`` and ``B = J_I``, so the forward Jacobian is ``J = A^-1 B``
(p_dot = J theta_dot) and Stamper's ``J = J_I^-1 J_F`` (Eq. 4.13) is :attr:`inverse`.
``det J_I = 0`` is the inverse-kinematic (type-1, serial) singularity (Eqs. 4.14-4.16: a leg's
arm and parallelogram in one plane, or its parallelogram's links in line), ``det J_F = 0`` the
forward-kinematic (type-2, parallel) one (Eq. 4.17: e.g. all parallelograms in the platform's
plane, Eq. 4.19, or two of them parallel). Statics from virtual work: ``tau = J^T f``.
(libnifalcon's ``FalconKinematicStamper::jacobian`` builds the rows l_i / jI_i up to sign, but
with ``sin^2 t2`` for the z entry where Stamper's Eq. 4.12 has ``sin t2 sin t3``.)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._geometry import Delta
from .ik import FALCON_MODES, _check_modes, ik_all

__all__ = ["JacobianParts", "jacobian", "omega_reference", "torques", "track"]


@dataclass(frozen=True)
class JacobianParts:
    """The velocity relation ``A p_dot = B theta_dot`` at one pose in one working mode.

    Attributes
    ----------
    a_matrix : numpy.ndarray, shape (3, 3)
        Rows: the unit CD directions l_i (base frame). ``det`` = 0: type-2 singularity.
    b_diag : numpy.ndarray, shape (3,)
        ``a sin(theta_3i) sin(theta_2i - theta_1i)``. A zero: type-1 singularity.
    theta : numpy.ndarray, shape (3,)
        The motor angles of that pose and mode.
    """

    a_matrix: np.ndarray
    b_diag: np.ndarray
    theta: np.ndarray

    @property
    def forward(self) -> np.ndarray:
        """``J = A^-1 B``: handle velocity per motor rate (NaN/inf at a type-2 singularity)."""
        return np.linalg.solve(self.a_matrix, np.diag(self.b_diag))

    @property
    def inverse(self) -> np.ndarray:
        """``J^-1 = B^-1 A``: motor rates per handle velocity (inf at a type-1 singularity)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return self.a_matrix / self.b_diag[:, None]

    @property
    def type1(self) -> float:
        """``det B``, zero at a type-1 (serial) singularity."""
        return float(np.prod(self.b_diag))

    @property
    def type2(self) -> float:
        """``det A``, zero at a type-2 (parallel) singularity (NaN where a leg is unreachable)."""
        if not np.all(np.isfinite(self.a_matrix)):
            return math.nan
        return float(np.linalg.det(self.a_matrix))


def jacobian(delta: Delta, p, modes=FALCON_MODES) -> JacobianParts:
    """The Jacobian parts at handle position p in the given working modes.

    Parameters
    ----------
    delta : Delta
        The design.
    p : array_like, shape (3,)
        Handle position.
    modes : sequence of 3 int
        Each leg's working mode (:mod:`samm.mechanisms.delta.ik`).

    Returns
    -------
    JacobianParts
        NaN entries where a leg does not reach p in its mode.
    """
    modes = _check_modes(modes)
    t1, t2, t3 = (t[np.arange(3), modes] for t in ik_all(delta, np.asarray(p, dtype=float)))
    local = np.stack([np.sin(t3) * np.cos(t2), np.cos(t3), np.sin(t3) * np.sin(t2)], axis=-1)
    rows = np.einsum("ikj,ik->ij", delta.rotations(), local)   # R_i^T l_i
    bdiag = delta.a * np.sin(t3) * np.sin(t2 - t1)
    return JacobianParts(rows, bdiag, t1)


def torques(delta: Delta, p, force, modes=FALCON_MODES) -> np.ndarray:
    """Motor torques balancing a handle force f: ``tau = J^T f`` (virtual work).

    Parameters
    ----------
    delta : Delta
        The design.
    p : array_like, shape (3,)
        Handle position.
    force : array_like, shape (3,)
        The force the handle applies (base frame); the torques are in force x length units.
    modes : sequence of 3 int
        Working modes.

    Returns
    -------
    numpy.ndarray, shape (3,)
    """
    return jacobian(delta, p, modes).forward.T @ np.asarray(force, dtype=float)


def track(delta: Delta, theta, p_prev, modes=FALCON_MODES, tol: float = 1e-12,
          max_iter: int = 20):
    """Tracking FK for a haptic loop: Newton's method from the previous pose.

    Each step solves ``theta_IK(p) = theta`` in the given working modes with the forward
    Jacobian: ``p <- p + J (theta - theta_IK(p))`` (libnifalcon's ``FK`` takes half steps of
    the same iteration and stops at 0.01 rad).

    Parameters
    ----------
    delta : Delta
        The design.
    theta : array_like, shape (3,)
        The new motor angles, radians.
    p_prev : array_like, shape (3,)
        The previous pose (the start).
    modes : sequence of 3 int
        The working modes to stay in.
    tol : float, optional
        Stop when the motor-angle error is below this (radians).
    max_iter : int, optional
        Most Newton steps.

    Returns
    -------
    p : numpy.ndarray, shape (3,)
        The pose.
    converged : bool
        Whether the angle error fell below ``tol``.
    """
    theta = np.asarray(theta, dtype=float)
    p = np.array(p_prev, dtype=float)
    for _ in range(max_iter):
        parts = jacobian(delta, p, modes)
        err = np.angle(np.exp(1j * (theta - parts.theta)))
        if not np.all(np.isfinite(err)):
            return p, False
        if np.max(np.abs(err)) <= tol:
            return p, True
        try:
            step = np.linalg.solve(parts.a_matrix, parts.b_diag * err)
        except np.linalg.LinAlgError:
            return p, False
        p = p + step
    parts = jacobian(delta, p, modes)
    err = np.angle(np.exp(1j * (theta - parts.theta)))
    return p, bool(np.all(np.isfinite(err)) and np.max(np.abs(err)) <= tol)


def omega_reference(delta: Delta, p, modes=FALCON_MODES) -> tuple[np.ndarray, np.ndarray]:
    """The manipulability omega = det A det B at handle points, plain NumPy (the reference of
    the map kernels).

    Parameters
    ----------
    delta : Delta
        The design.
    p : array_like, shape (..., 3)
        Handle positions.
    modes : sequence of 3 int
        Working modes.

    Returns
    -------
    reachable : numpy.ndarray of bool, shape (...)
        Every leg reaches the point in its mode.
    omega : numpy.ndarray, shape (...)
        ``det A * prod_i b_i`` (:class:`JacobianParts`), 0 where not reachable.
    """
    modes = _check_modes(modes)
    p = np.asarray(p, dtype=float)
    t1, t2, t3 = (t[..., np.arange(3), modes] for t in ik_all(delta, p))
    ok = np.all(np.isfinite(t1), axis=-1)
    t1, t2, t3 = (np.where(ok[..., None], t, 0.0) for t in (t1, t2, t3))
    local = np.stack([np.sin(t3) * np.cos(t2), np.cos(t3), np.sin(t3) * np.sin(t2)], axis=-1)
    rows = np.einsum("ikj,...ik->...ij", delta.rotations(), local)
    bprod = np.prod(delta.a * np.sin(t3) * np.sin(t2 - t1), axis=-1)
    return ok, np.where(ok, np.linalg.det(rows) * bprod, 0.0)
