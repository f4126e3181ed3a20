"""Forward kinematics of the 3-RRR: every assembly mode of motor angles (the equivalent 3-RPR's
polynomial, :mod:`samm.mechanisms.rpr3.hanging`), tracking, and a plain NumPy reference.

Importable from :mod:`samm.mechanisms.rrr3`, which imports this module after defining
:class:`~samm.mechanisms.rrr3.Rrr3`.
"""

from __future__ import annotations

import math

import numpy as np

from ..._lazy import lazy_module
from .._planar.hanging import hanging_plate_reference
from ..base import BatchSolutions, Solutions
from . import Rrr3, _as_poses, _require
from . import _params as _p
from .kinematics import elbows

_k = lazy_module("._kernels", __package__)  # the compiled kernels, imported on first call

__all__ = ["BatchSolutions", "forward_kinematics", "forward_kinematics_batch", "track"]


def _as_angles(q) -> np.ndarray:
    q = np.asarray(q, dtype=np.float64)
    if q.ndim == 0 or q.shape[-1] != 3:
        raise ValueError(f"motor angles must have shape (..., 3); got shape {q.shape}")
    if not np.all(np.isfinite(q)):
        raise ValueError("motor angles must be finite")
    return q


def forward_kinematics_batch(mech: Rrr3, q) -> BatchSolutions:
    """Every assembly mode of each row of motor angles ``q`` (m, 3) (compiled)."""
    _require(mech, "forward_kinematics_batch")
    q = np.ascontiguousarray(_as_angles(q).reshape(-1, 3))
    m = q.shape[0]
    poses = np.full((m, _p.MAX_SOLUTIONS, 3), np.nan)
    det = np.full((m, _p.MAX_SOLUTIONS), np.nan)
    modes = np.zeros((m, _p.MAX_SOLUTIONS, 4))
    count = np.zeros(m, dtype=np.int64)
    _k.fk_all_batch(np.ascontiguousarray(mech.params), q, poses, det, modes, count)
    (c1x, c1y), (c2x, c2y), _ = mech.plate_xy
    if math.atan2(c2y - c1y, c2x - c1x) != 0.0:  # delta: the kernel's phi' order, turned
        order = np.argsort(poses[:, :, 2], axis=1, kind="stable")  # unfilled rows (NaN) last
        poses = np.take_along_axis(poses, order[:, :, None], axis=1)
        det = np.take_along_axis(det, order, axis=1)
        modes = np.take_along_axis(modes, order[:, :, None], axis=1)
    if np.any(count < 0):
        raise ValueError("these motor angles leave the plate a continuum of poses (an"
                         " architecture singularity)")
    return BatchSolutions(poses, det, count, modes)


def forward_kinematics(mech: Rrr3, q) -> Solutions:
    """Every real assembly mode of motor angles ``q`` (3,): up to six poses, sorted by phi,
    each verified by inverse kinematics, with its det J (any working mode: each pose's is
    :func:`solution_modes`)."""
    _require(mech, "forward_kinematics")
    q = _as_angles(q)
    if q.shape != (3,):
        raise ValueError(f"motor angles must have shape (3,); got shape {q.shape}")
    return forward_kinematics_batch(mech, q[None])[0]


def track(mech: Rrr3, q, previous_pose, max_iter: int = 30) -> tuple[np.ndarray, int]:
    """The pose of motor angles ``q`` (3,) reached by Newton's method from ``previous_pose``
    without changing the assembly mode (sign det A): (pose, status), status 0 on success
    (:data:`samm.mechanisms.rpr3.TRACK_OK`; the 3-RPR's codes otherwise), the previous pose
    on failure."""
    _require(mech, "track")
    qa = np.ascontiguousarray(np.asarray(q, dtype=np.float64).reshape(3))
    prev = np.ascontiguousarray(_as_poses(previous_pose).reshape(3))
    out = np.empty(3)
    status = int(_k.track(np.ascontiguousarray(mech.params), qa, prev, out, int(max_iter)))
    return out, status


def _forward_kinematics_reference(mech: Rrr3, q) -> np.ndarray:
    """Plain NumPy reference of :func:`forward_kinematics`: every pose of motor angles ``q``
    (3,), rows (x, y, phi) sorted by phi
    (:func:`samm.mechanisms._planar.hanging.hanging_plate_reference` on the elbows)."""
    _require(mech, "_forward_kinematics_reference")
    return hanging_plate_reference(elbows(mech, np.asarray(q, dtype=np.float64)),
                                    np.array(mech.plate_xy), np.array(mech.l2_legs))
