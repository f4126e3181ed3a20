"""The 3-PRR's kinematics as functions of a design (general geometry): the rails, the plate
joints, the sliders, inverse kinematics, the implicit Jacobians A and B, J, det J, omega, the
inverse condition number, the modes, forward kinematics (the 3-RPR's hanging-plate solver on the
sliders), tracking, and a plain NumPy reference of the forward kinematics.

Importable from :mod:`samm.mechanisms.prr3`, which imports this module after defining
:class:`~samm.mechanisms.prr3.Prr3`.
"""

from __future__ import annotations

import math

import numpy as np

from ..._lazy import lazy_module
from .._planar.hanging import hanging_plate_reference
from ..base import BatchSolutions, Solutions
from . import Prr3, _as_poses, _check_mode, _cross, _require, _signs
from . import _params as _p

_k = lazy_module("._kernels", __package__)  # the compiled kernels, imported on first call

__all__ = ["forward_kinematics", "forward_kinematics_batch", "implicit_jacobians",
           "inverse_condition_number", "inverse_kinematics", "jacobian", "manipulability",
           "omega", "plate_joints", "rails", "sliders", "solution_modes", "track"]


def rails(mech: Prr3) -> tuple[np.ndarray, np.ndarray]:
    """The rails' base points A_i (3, 2) and unit directions d_i (3, 2)."""
    _require(mech, "rails")
    t = np.array(mech._theta)
    a = np.array(mech._a)
    d = np.column_stack([np.cos(t), np.sin(t)])
    return a, d


def plate_joints(mech: Prr3, pose) -> np.ndarray:
    """The plate joints C_i at poses (..., 3) -> (..., 3, 2)."""
    _require(mech, "plate_joints")
    x = _as_poses(pose)
    c = np.cos(x[..., 2:3])
    s = np.sin(x[..., 2:3])
    p = np.array(mech._c)
    return x[..., None, :2] + np.stack([c * p[:, 0] - s * p[:, 1], s * p[:, 0] + c * p[:, 1]],
                                       axis=-1)


def sliders(mech: Prr3, rho) -> np.ndarray:
    """The sliders B_i of positions rho (..., 3) -> (..., 3, 2)."""
    _require(mech, "sliders")
    a, d = rails(mech)
    return a + np.asarray(rho, dtype=np.float64)[..., None] * d


def inverse_kinematics(mech: Prr3, pose, working_mode: str | None = None) -> np.ndarray:
    """Slider positions (..., 3) of poses (..., 3) in ``working_mode`` (default: the design's);
    NaN where a plate joint is farther than l from its rail (the stroke is not applied).

    With ``v = C_i - A_i``, ``t = v . d_i`` and ``n = v x d_i``:
    ``rho_i = t - s_i sqrt(l^2 - n^2)``, where ``b_i = w_i . d_i = s_i sqrt(l^2 - n^2)``.
    """
    _require(mech, "inverse_kinematics")
    s = _signs(_check_mode(mech.working_mode if working_mode is None else working_mode))
    a, d = rails(mech)
    v = plate_joints(mech, pose) - a
    t = np.sum(v * d, axis=-1)
    n = _cross(v, d)
    sq = np.array(mech._legs) ** 2
    h2 = sq - n * n
    # a distal link perpendicular to its rail to within rounding reaches (h = 0)
    h2 = np.where((h2 < 0) & (h2 >= -1e-12 * sq), 0.0, h2)
    with np.errstate(invalid="ignore"):
        return t - s * np.sqrt(h2)


def implicit_jacobians(mech: Prr3, pose, rho) -> tuple[np.ndarray, np.ndarray]:
    """A and B of ``A xdot = B qdot`` at poses (..., 3) and slider positions (..., 3)."""
    _require(mech, "implicit_jacobians")
    x = _as_poses(pose)
    c = plate_joints(mech, x)
    w = c - sliders(mech, rho)
    o = c - x[..., None, :2]
    a = np.concatenate([w, _cross(o, w)[..., None]], axis=-1)
    b = np.sum(w * rails(mech)[1], axis=-1)
    bm = np.zeros((*b.shape, 3))
    for i in range(3):
        bm[..., i, i] = b[..., i]
    return a, bm


def jacobian(mech: Prr3, pose, rho) -> np.ndarray:
    """J = B^-1 A (..., 3, 3), ``qdot = J xdot``."""
    _require(mech, "jacobian")
    a, b = implicit_jacobians(mech, pose, rho)
    with np.errstate(divide="ignore", invalid="ignore"):
        return a / np.diagonal(b, axis1=-2, axis2=-1)[..., None]


def manipulability(mech: Prr3, pose, rho) -> np.ndarray:
    """det J = det A / det B: infinite at a type-1 singularity (not what the maps use:
    :func:`omega`)."""
    _require(mech, "manipulability")
    a, b = implicit_jacobians(mech, pose, rho)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.linalg.det(a) / (b[..., 0, 0] * b[..., 1, 1] * b[..., 2, 2])


def omega(mech: Prr3, pose, rho) -> np.ndarray:
    """The mapped manipulability ``omega = det A b_1 b_2 b_3 / l^6`` (a length) at poses
    (..., 3) with slider positions (..., 3): 0 at both singularity types (module docstring,
    method.md §2.11)."""
    _require(mech, "omega")
    a, b = implicit_jacobians(mech, pose, rho)
    p = math.prod(mech._legs)
    return np.linalg.det(a) * b[..., 0, 0] * b[..., 1, 1] * b[..., 2, 2] / (p * p)


def inverse_condition_number(mech: Prr3, pose, rho, *, length: float | None = None
                             ) -> np.ndarray:
    """1/kappa of J with its phi column divided by L (default R_p), in [0, 1]."""
    _require(mech, "inverse_condition_number")
    if length is None:
        length = mech.plate_rho
    elif isinstance(length, bool) or not (isinstance(length, int | float | np.floating)
                                          and math.isfinite(length) and length > 0):
        raise ValueError(f"length must be a positive finite number, got {length!r}")
    j = jacobian(mech, pose, rho) * np.array([1.0, 1.0, 1.0 / float(length)])
    s = np.linalg.svd(j, compute_uv=False)
    return s[..., -1] / s[..., 0]


def solution_modes(mech: Prr3, values, pose) -> dict[str, str]:
    """The working mode (signs of b_i) and assembly mode (sign of det A) of ``pose``."""
    _require(mech, "solution_modes")
    a, b = implicit_jacobians(mech, _as_poses(pose).reshape(3),
                              np.asarray(values, dtype=np.float64))
    return {"working_mode": "".join("+" if v > 0 else "-" for v in np.diag(b)),
            "assembly_mode": "+" if np.linalg.det(a) > 0 else "-"}


def forward_kinematics_batch(mech: Prr3, rho) -> BatchSolutions:
    """Every assembly mode of each row of slider positions ``rho`` (m, 3) (compiled)."""
    _require(mech, "forward_kinematics_batch")
    r = np.asarray(rho, dtype=np.float64)
    if r.ndim == 0 or r.shape[-1] != 3 or not np.all(np.isfinite(r)):
        raise ValueError(f"slider positions must be finite, shape (..., 3); got {r.shape}")
    r = np.ascontiguousarray(r.reshape(-1, 3))
    m = r.shape[0]
    poses = np.full((m, _p.MAX_SOLUTIONS, 3), np.nan)
    det = np.full((m, _p.MAX_SOLUTIONS), np.nan)
    modes = np.zeros((m, _p.MAX_SOLUTIONS, 4))
    count = np.zeros(m, dtype=np.int64)
    _k.fk_all_batch(np.ascontiguousarray(mech.params), r, poses, det, modes, count)
    if np.any(count < 0):
        raise ValueError("these slider positions leave the plate a continuum of poses")
    return BatchSolutions(poses, det, count, modes)


def forward_kinematics(mech: Prr3, rho) -> Solutions:
    """Every real assembly mode of slider positions ``rho`` (3,), sorted by phi, each verified
    by inverse kinematics, with its det J (the stroke is not applied)."""
    _require(mech, "forward_kinematics")
    r = np.asarray(rho, dtype=np.float64)
    if r.shape != (3,):
        raise ValueError(f"slider positions must have shape (3,); got shape {r.shape}")
    return forward_kinematics_batch(mech, r[None])[0]


def track(mech: Prr3, rho, previous_pose, max_iter: int = 30) -> tuple[np.ndarray, int]:
    """The pose of slider positions ``rho`` by Newton's method from ``previous_pose``, keeping
    the assembly mode: (pose, status 0 on success, the 3-RPR's codes otherwise)."""
    _require(mech, "track")
    r = np.ascontiguousarray(np.asarray(rho, dtype=np.float64).reshape(3))
    prev = np.ascontiguousarray(_as_poses(previous_pose).reshape(3))
    out = np.empty(3)
    return out, int(_k.track(np.ascontiguousarray(mech.params), r, prev, out, int(max_iter)))


def _forward_kinematics_reference(mech: Prr3, rho) -> np.ndarray:
    """Plain NumPy reference of :func:`forward_kinematics`: every pose of slider positions
    ``rho`` (3,), rows (x, y, phi) sorted by phi (the 3-RRR's
    :func:`samm.mechanisms._planar.hanging.hanging_plate_reference` on the sliders)."""
    _require(mech, "_forward_kinematics_reference")
    return hanging_plate_reference(sliders(mech, np.asarray(rho, dtype=np.float64)),
                                    mech.plate_points, np.array(mech._legs))
