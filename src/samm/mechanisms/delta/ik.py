"""The Delta's inverse kinematics, every branch of every leg (Stamper 1997, Section 3.2).

For a handle position p, leg i's parallelogram angle comes from Stamper's Eq. 3.5,
``theta_3i = +- arccos(p_v / b)`` (here ``(p_v + f) / b``), and for each of those the arm angle
from Eq. 3.9, a quadratic with two roots. Instead of the half-angle quadratic the two roots are
written as the two solutions of the planar two-link problem it is: in the (u, w) plane the arm
``a`` and the "forearm" ``rho = d + e + b sin(theta_3i)`` reach ``Q = (p_u + c, p_w)``, so
``theta_1i = psi -+ arccos(kappa / |Q|)`` with ``psi = atan2(Q_w, Q_u)`` and
``kappa = (|Q|^2 + a^2 - rho^2) / (2 a)``; theta_2i follows by back-substitution (Eqs. 3.2,
3.4). These are the same four solutions (Stamper: "four possible configurations for each leg").

Working modes of one leg, index ``2 k3 + k1``:

- ``k3 = 0``: theta_3 = +arccos (sin theta_3 >= 0); ``k3 = 1``: theta_3 = -arccos;
- ``k1 = 0``: theta_1 = psi - arccos(...), the point Q lies counter-clockwise of the arm in the
  (u_i, w_i) plane (``rho sin(theta_2 - theta_1) > 0``); ``k1 = 1``: theta_1 = psi + arccos.

In the special case d = e = 0 (Stamper 3.2.2) mode ``2 + k1`` is the same posture as ``k1``.
The Novint Falcon works in mode 0 on every leg (libnifalcon's ``IK`` takes ``+acos`` and the
``-sqrt`` root), see :data:`FALCON_MODES`.
"""

from __future__ import annotations

import numpy as np

from ._geometry import Delta

__all__ = ["FALCON_MODES", "LEG_MODE_LABELS", "ik", "ik_all", "leg_frames", "leg_point"]

LEG_MODE_LABELS = ("t3+/t1-", "t3+/t1+", "t3-/t1-", "t3-/t1+")
FALCON_MODES = (0, 0, 0)


def _acos(x):
    """arccos, with arguments within 1e-12 beyond +-1 (rounding at a boundary) clipped; NaN
    further out."""
    x = np.where(np.abs(x) <= 1.0 + 1e-12, np.clip(x, -1.0, 1.0), np.nan)
    return np.arccos(x)


def _wrap(angle):
    """Angles wrapped to (-pi, pi]."""
    return np.pi - np.mod(np.pi - angle, 2.0 * np.pi)


def leg_frames(delta: Delta, p) -> np.ndarray:
    """The handle position in each leg's (u, v, w) frame, Stamper's Eq. 3.1.

    Parameters
    ----------
    delta : Delta
        The design.
    p : array_like, shape (..., 3)
        Handle positions (x, y, z) in the base frame.

    Returns
    -------
    numpy.ndarray, shape (..., 3, 3)
        ``out[..., i, :]`` is (p_u, p_v, p_w) of leg i.
    """
    p = np.asarray(p, dtype=float)
    out = np.einsum("ijk,...k->...ij", delta.rotations(), p)
    out[..., 0] -= delta.r
    out[..., 1] -= delta.s
    return out


def ik_all(delta: Delta, p):
    """Every inverse-kinematic solution of every leg.

    Parameters
    ----------
    delta : Delta
        The design.
    p : array_like, shape (..., 3)
        Handle positions.

    Returns
    -------
    theta1, theta2, theta3 : numpy.ndarray, shape (..., 3, 4)
        ``[..., i, m]``: leg i in working mode m (see the module docstring), radians in
        (-pi, pi]; NaN where that mode does not reach p.
    """
    puvw = leg_frames(delta, p)
    pu, pv, pw = puvw[..., 0], puvw[..., 1], puvw[..., 2]
    a, b = delta.a, delta.b
    shape = (*pu.shape, 4)
    t1 = np.full(shape, np.nan)
    t2 = np.full(shape, np.nan)
    t3 = np.full(shape, np.nan)
    with np.errstate(invalid="ignore", divide="ignore"):
        acos3 = _acos((pv + delta.f) / b)          # NaN where |p_v + f| > b
        qu, qw = pu + delta.c, pw
        q = np.hypot(qu, qw)
        psi = np.arctan2(qw, qu)
        for k3, sign3 in ((0, 1.0), (1, -1.0)):
            th3 = sign3 * acos3
            rho = delta.offset + b * np.sin(th3)
            alpha = _acos((q * q + a * a - rho * rho) / (2.0 * a * q))
            for k1, sign1 in ((0, -1.0), (1, 1.0)):
                m = 2 * k3 + k1
                th1 = psi + sign1 * alpha
                du, dw = qu - a * np.cos(th1), qw - a * np.sin(th1)
                th2 = np.arctan2(np.sign(rho) * dw, np.sign(rho) * du)
                ok = np.isfinite(th1) & np.isfinite(th3)
                t1[..., m] = np.where(ok, _wrap(th1), np.nan)
                t2[..., m] = np.where(ok, th2, np.nan)
                t3[..., m] = np.where(ok, th3, np.nan)
    return t1, t2, t3


def ik(delta: Delta, p, modes=FALCON_MODES):
    """The motor angles theta_1i reaching p in the given working mode of each leg.

    Parameters
    ----------
    delta : Delta
        The design.
    p : array_like, shape (..., 3)
        Handle positions.
    modes : sequence of 3 int
        Each leg's working mode, 0..3 (module docstring).

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        theta_11, theta_12, theta_13 in radians; NaN where unreachable.
    """
    modes = _check_modes(modes)
    t1, _, _ = ik_all(delta, p)
    return t1[..., np.arange(3), modes]


def _check_modes(modes) -> np.ndarray:
    m = np.asarray(modes)
    if m.shape != (3,) or not np.all((m >= 0) & (m <= 3)) or m.dtype.kind not in "iu":
        raise ValueError(f"Delta: modes must be three integers in 0..3, got {modes!r}")
    return m.astype(np.intp)


def leg_point(delta: Delta, leg: int, theta1, theta2, theta3) -> np.ndarray:
    """The handle position that leg ``leg`` puts P at, from its three joint angles.

    Stamper's Eqs. 3.2-3.4 and the inverse of Eq. 3.1: the leg's serial chain, used as the
    forward chain of the brute-force FK and in the tests.

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        (x, y, z) in the base frame.
    """
    theta1, theta2, theta3 = np.broadcast_arrays(*(np.asarray(t, dtype=float)
                                                   for t in (theta1, theta2, theta3)))
    rho = delta.offset + delta.b * np.sin(theta3)
    pu = delta.a * np.cos(theta1) - delta.c + rho * np.cos(theta2) + delta.r
    pv = delta.b * np.cos(theta3) - delta.f + delta.s
    pw = delta.a * np.sin(theta1) + rho * np.sin(theta2)
    rot = delta.rotations()[leg]
    return np.stack([pu, pv, pw], axis=-1) @ rot   # R^T (u, v, w): row vector times R
