"""The 3-RRR's kinematics in plain NumPy, vectorized over leading dimensions: joints, inverse
kinematics, the implicit Jacobians A and B, J, det J, omega, 1/kappa and the modes of a pose.

Importable from :mod:`samm.mechanisms.rrr3`, which imports this module after defining
:class:`~samm.mechanisms.rrr3.Rrr3`.
"""

from __future__ import annotations

import math

import numpy as np

from . import Rrr3, _as_poses, _check_mode, _cross, _mode_text, _require, _signs

__all__ = ["base_joints", "elbows", "implicit_jacobians", "inverse_condition_number",
           "inverse_kinematics", "jacobian", "manipulability", "omega", "plate_joints",
           "solution_modes"]


# ----------------------------------------------------------------------------------------------
# Kinematics (NumPy, vectorized over leading dimensions).
# ----------------------------------------------------------------------------------------------
def base_joints(mech: Rrr3) -> np.ndarray:
    """The motors' axes A_1, A_2, A_3, shape (3, 2)."""
    _require(mech, "base_joints")
    return np.array(mech.base_xy, dtype=np.float64)


def plate_joints(mech: Rrr3, pose) -> np.ndarray:
    """The plate joints ``C_i = P + R(phi) c_i`` at poses (..., 3) -> (..., 3, 2)."""
    _require(mech, "plate_joints")
    x = _as_poses(pose)
    c = np.array(mech.plate_xy, dtype=np.float64)
    cs, sn = np.cos(x[..., 2:3]), np.sin(x[..., 2:3])
    o = np.stack([cs * c[:, 0] - sn * c[:, 1], sn * c[:, 0] + cs * c[:, 1]], axis=-1)
    return x[..., None, :2] + o


def elbows(mech: Rrr3, q) -> np.ndarray:
    """The elbows B_i of motor angles q (..., 3) -> (..., 3, 2)."""
    _require(mech, "elbows")
    q = np.asarray(q, dtype=np.float64)
    return base_joints(mech) + np.array(mech.l1_legs)[:, None] * np.stack([np.cos(q),
                                                                            np.sin(q)], axis=-1)


def inverse_kinematics(mech: Rrr3, pose, working_mode: str | None = None) -> np.ndarray:
    """Motor angles (..., 3) of poses (..., 3) in ``working_mode`` (default: the design's);
    NaN where a leg cannot reach. Angles in (-pi, pi].

    Leg i: with ``v = C_i - A_i`` at distance r, the elbow turns by ``gamma`` from the direction
    of v, ``cos gamma = (l1_i^2 + r^2 - l2_i^2) / (2 l1_i r)``; the working mode's sign s_i puts
    it at ``q_i = atan2(v) - s_i gamma``, where ``b_i = l1_i r sin(s_i gamma)`` has the sign s_i.
    """
    _require(mech, "inverse_kinematics")
    s = _signs(_check_mode(mech.working_mode if working_mode is None else working_mode))
    v = plate_joints(mech, pose) - base_joints(mech)
    r = np.hypot(v[..., 0], v[..., 1])
    with np.errstate(invalid="ignore", divide="ignore"):
        l1, l2 = np.array(mech.l1_legs), np.array(mech.l2_legs)
        c = (l1 ** 2 + r * r - l2 ** 2) / (2.0 * l1 * r)
        # a leg straight or folded to within rounding reaches (gamma = 0 or pi)
        c = np.where(np.abs(c) - 1.0 <= 1e-12, np.clip(c, -1.0, 1.0), c)
        gamma = np.arccos(c)
    q = np.arctan2(v[..., 1], v[..., 0]) - s * gamma
    return np.arctan2(np.sin(q), np.cos(q))


def implicit_jacobians(mech: Rrr3, pose, q) -> tuple[np.ndarray, np.ndarray]:
    """A and B of ``A xdot = B qdot`` at poses (..., 3) and motor angles (..., 3): each
    (..., 3, 3), B diagonal (module docstring)."""
    _require(mech, "implicit_jacobians")
    x = _as_poses(pose)
    c = plate_joints(mech, x)
    e = elbows(mech, q)
    w = c - e
    o = c - x[..., None, :2]
    a = np.concatenate([w, _cross(o, w)[..., None]], axis=-1)
    b = _cross(e - base_joints(mech), w)
    bm = np.zeros((*b.shape, 3))
    for i in range(3):
        bm[..., i, i] = b[..., i]
    return a, bm


def jacobian(mech: Rrr3, pose, q) -> np.ndarray:
    """J = dx/dq = A^-1 B (..., 3, 3)."""
    _require(mech, "jacobian")
    a, b = implicit_jacobians(mech, pose, q)
    return np.linalg.solve(a, b)


def manipulability(mech: Rrr3, pose, q) -> np.ndarray:
    """det J = det B / det A at poses (..., 3) with motor angles (..., 3): infinite at a
    type-2 singularity (not what the maps use: :func:`omega`)."""
    _require(mech, "manipulability")
    a, b = implicit_jacobians(mech, pose, q)
    with np.errstate(divide="ignore", invalid="ignore"):
        return b[..., 0, 0] * b[..., 1, 1] * b[..., 2, 2] / np.linalg.det(a)


def omega(mech: Rrr3, pose, q) -> np.ndarray:
    """The mapped manipulability ``omega = det A b_1 b_2 b_3 / (l1_1 l1_2 l1_3 (l2_1 l2_2
    l2_3)^2)`` (a length; ``l1^3 l2^6`` with equal legs) at poses (..., 3) with motor angles
    (..., 3): 0 at both singularity types (module docstring, method.md §2.11)."""
    _require(mech, "omega")
    a, b = implicit_jacobians(mech, pose, q)
    return (np.linalg.det(a) * b[..., 0, 0] * b[..., 1, 1] * b[..., 2, 2]
            / mech._omega_scale)


def inverse_condition_number(mech: Rrr3, pose, q, *, length: float | None = None
                             ) -> np.ndarray:
    """1/kappa of ``diag(1, 1, L) J`` (the phi rate times L, a length per radian, like the
    handle's), in [0, 1], at poses (..., 3) with motor angles (..., 3).

    ``length`` L (> 0) is the characteristic length, in the mechanism's length unit; default
    the rms distance from the handle to the plate joints (R_p for the symmetric plate; the
    3-RPR's default, :meth:`Rrr3.default_characteristic_length`).
    """
    _require(mech, "inverse_condition_number")
    if length is None:
        length = mech.default_characteristic_length()
    elif isinstance(length, bool) or not (isinstance(length, int | float | np.floating)
                                          and math.isfinite(length) and length > 0):
        raise ValueError(f"length must be a positive finite number, got {length!r}")
    j = jacobian(mech, pose, q) * np.array([1.0, 1.0, float(length)])[:, None]
    s = np.linalg.svd(j, compute_uv=False)
    return s[..., -1] / s[..., 0]


def solution_modes(mech: Rrr3, values, pose) -> dict[str, str]:
    """The working mode (signs of b_i) and assembly mode (sign of det A) of ``pose`` (3,) at
    motor angles ``values`` (3,)."""
    _require(mech, "solution_modes")
    a, b = implicit_jacobians(mech, _as_poses(pose).reshape(3),
                              np.asarray(values, dtype=np.float64))
    return {"working_mode": _mode_text(np.diag(b)),
            "assembly_mode": "+" if np.linalg.det(a) > 0 else "-"}
