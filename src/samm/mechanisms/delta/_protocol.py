"""The Delta behind the mechanism protocol (samm.mechanisms.base): its table keys, pose,
actuators and wrench, and the kinematics of :mod:`.ik`, :mod:`.fk` and :mod:`.jacobian` as the
protocol's methods, in the design's working modes.

The pose is the handle's position ``(x, y, z)`` (the Delta only translates), the actuators the
motor angles ``theta1, theta2, theta3`` (Stamper's theta_1i, radians; degrees on the command
line), the wrench the handle force ``(fx, fy, fz)``. The Jacobian is the forward one,
``p_dot = J theta_dot`` with ``J = A^-1 B`` (Stamper Eq. 4.11-4.13, :mod:`.jacobian`), so
``det J = det B / det A``; the manipulability the maps use is ``omega = det A det B`` (method.md
§2.11: A's rows are the unit parallelogram directions, B's entries a length times two sines; a
length³, zero at both singularity types).

The kinematics modules import the class (for their annotations), so this mixin reaches them
on its first call rather than at import time.
"""

from __future__ import annotations

import math
from functools import cached_property
from typing import ClassVar

import numpy as np

from ...errors import SingularPoseError, UnreachablePoseError
from ..base import (
    ANGLE,
    LENGTH,
    Actuator,
    Coordinate,
    DesignVariable,
    Solutions,
    TableKey,
    VariableGroup,
)
from ..statics import transposed_columns

__all__ = ["TRACK_NO_CONVERGENCE", "TRACK_OK", "DeltaKinematics"]

TRACK_OK = 0
TRACK_NO_CONVERGENCE = 1
_TYPE2_TOL = 1e-12  # |det A| (A: unit rows) at or below this: a type-2 singularity


def _point(pose) -> np.ndarray:
    p = np.asarray(pose, dtype=np.float64)
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise ValueError(f"pose must be three finite values (x, y, z); got {p.tolist()}")
    return p


def _angles(values) -> np.ndarray:
    t = np.asarray(values, dtype=np.float64)
    if t.shape != (3,) or not np.all(np.isfinite(t)):
        raise ValueError(f"motor angles must be three finite values (theta1, theta2, theta3);"
                         f" got {t.tolist()}")
    return t


class DeltaKinematics:
    """The protocol's data and kinematics of :class:`samm.mechanisms.delta.Delta` (a mixin:
    the class derives from it and from ``MechanismBase``)."""

    det_j_length_power: ClassVar[int] = 3
    """omega = det A det B: A's rows are unit vectors, B = diag(a sin t3 sin(t2 - t1))."""
    manipulability_doc: ClassVar[str] = (
        "omega = det A det B, A's rows the unit parallelogram directions, B_ii = a sin(theta3i)"
        " sin(theta2i - theta1i) (length³): 0 at both singularity types (a leg's arm and"
        " parallelogram in one plane, or the parallelograms' directions coplanar)")
    capabilities: ClassVar[frozenset[str]] = frozenset({
        "ik", "limits", "fk", "tracking", "jacobian", "statics", "modes"})
    spatial: ClassVar[bool] = True

    # The packed parameters (``params``): the table's values as they are, angles in radians,
    # then the working modes (P_* below); the compiled kernels derive d + e and the legs'
    # cosines and sines per design (:mod:`._params`).
    variables = tuple(
        DesignVariable(k, LENGTH, k, doc, k, None, i) for i, (k, doc) in enumerate((
            ("a", "arm"), ("b", "parallelogram side"), ("c", "platform offset along u"),
            ("d", "arm-parallelogram offset"), ("e", "parallelogram-platform offset"),
            ("f", "platform offset along v"), ("r", "leg-base offset along u"),
            ("s", "leg-base offset along v")))) + tuple(
        DesignVariable(f"phi{i + 1}", ANGLE, f"φ{i + 1}", f"leg {i + 1}'s angle about z", "phi",
                       i, 8 + i) for i in range(3))
    key_groups = (VariableGroup("a", ("a",), "arm"),
                  VariableGroup("b", ("b",), "parallelogram side"),
                  VariableGroup("c", ("c",), "platform offset"),
                  VariableGroup("d", ("d",), "arm-parallelogram offset"),
                  VariableGroup("e", ("e",), "parallelogram-platform offset"),
                  VariableGroup("f", ("f",), "platform offset along v"),
                  VariableGroup("r", ("r",), "leg-base offset"),
                  VariableGroup("s", ("s",), "leg-base offset along v"),
                  VariableGroup("φ", ("phi1", "phi2", "phi3"), "leg angles"))
    table_keys = (TableKey("type", "choice", "type"),
                  TableKey("a", LENGTH, "arm, a (A_i to B_i)"),
                  TableKey("b", LENGTH, "parallelogram side, b (C_i to D_i)"),
                  TableKey("c", LENGTH, "platform offset along u_i, c"),
                  TableKey("d", LENGTH, "offset from the arm to the parallelogram, d"),
                  TableKey("e", LENGTH, "offset from the parallelogram to the platform, e"),
                  TableKey("f", LENGTH, "platform offset along v_i, f"),
                  TableKey("r", LENGTH, "leg-base offset along u_i, r"),
                  TableKey("s", LENGTH, "leg-base offset along v_i, s"),
                  TableKey("phi", ANGLE, "the legs' angles φ1, φ2, φ3 about z"),
                  TableKey("working_mode", "choice", "each leg's branch, 0..3"))
    pose = (Coordinate("x", LENGTH), Coordinate("y", LENGTH), Coordinate("z", LENGTH))
    actuators = (Actuator("theta1", "revolute"), Actuator("theta2", "revolute"),
                 Actuator("theta3", "revolute"))
    wrench = (Coordinate("fx", "force"), Coordinate("fy", "force"), Coordinate("fz", "force"))
    jacobian_doc = "pdot = J thetadot, J = A^-1 B (Stamper Eq. 4.11-4.13); columns per radian"
    jacobian_units = "columns: d(x, y, z)/dtheta_i per radian"

    @cached_property
    def params(self) -> np.ndarray:
        """The packed parameters: (a, b, c, d, e, f, r, s, phi1, phi2, phi3 in radians, the
        three working modes)."""
        p = np.array([self.a, self.b, self.c, self.d, self.e, self.f, self.r, self.s,
                      *self.phi, *(float(m) for m in self.working_mode)], dtype=np.float64)
        p.flags.writeable = False
        return p

    @classmethod
    def invalid(cls, params: np.ndarray) -> np.ndarray:
        """Packed designs that are not a valid Delta (a or b not positive, two legs
        parallel; :class:`Delta`'s checks)."""
        p = np.asarray(params, dtype=np.float64)
        bad = super().invalid(p) | ~(p[:, 0] > 0) | ~(p[:, 1] > 0)
        for i, j in ((8, 9), (8, 10), (9, 10)):
            with np.errstate(invalid="ignore"):
                bad |= ~(np.abs(np.sin(p[:, i] - p[:, j])) >= 1e-6)
        return bad

    def drawing(self, pose):
        """Not available: the planar drawing (the Delta is spatial)."""
        self._planar_only("a drawing of the device")

    # -- the parts at a pose ----------------------------------------------------------------
    def _parts(self, pose):
        from .jacobian import jacobian

        p = _point(pose)
        parts = jacobian(self, p, self.working_mode)
        if not np.all(np.isfinite(parts.theta)):
            raise UnreachablePoseError(
                f"point ({p[0]:g}, {p[1]:g}, {p[2]:g}) is out of reach of leg"
                f" {int(np.argmax(~np.isfinite(parts.theta))) + 1} in working mode"
                f" {list(self.working_mode)}")
        return p, parts

    def _check_type2(self, p, parts) -> float:
        det_a = float(np.linalg.det(parts.a_matrix))
        if not abs(det_a) > _TYPE2_TOL:
            raise SingularPoseError(
                f"point ({p[0]:g}, {p[1]:g}, {p[2]:g}) is a type-2 singularity (det A ="
                f" {det_a:.3g}: the parallelograms' directions are coplanar)")
        return det_a

    # -- kinematics (samm.mechanisms.base.MechanismBase) -------------------------------------
    def ik(self, pose) -> np.ndarray:
        """Motor angles (theta1, theta2, theta3) reaching the point (x, y, z) in the design's
        working modes; NaN where a leg does not reach it."""
        from .ik import ik

        return ik(self, _point(pose), self.working_mode)

    def ik_batch(self, poses) -> np.ndarray:
        """:meth:`ik` of many points (m, 3) at once (the same function, vectorized)."""
        from .ik import ik

        return ik(self, np.asarray(poses, dtype=np.float64).reshape(-1, 3), self.working_mode)

    def actuators_within_limits(self, values) -> np.ndarray:
        """The motors have no limits: True for every finite angle."""
        return np.isfinite(np.asarray(values, dtype=np.float64))

    def fk(self, values) -> Solutions:
        """Every handle position of the motor angles (Stamper's FK: up to 16 real poses in
        the general case), each with ``det J = det B / det A`` in its own working modes
        (:meth:`solution_modes` names them); sorted by z, then x, then y."""
        from .fk import fk

        res = fk(self, _angles(values))
        poses = np.asarray(res.positions, dtype=np.float64).reshape(-1, 3)
        modes = np.asarray(res.modes, dtype=np.int64).reshape(-1, 3)
        det_j = np.array([self._det_j(p, m) for p, m in zip(poses, modes, strict=True)],
                         dtype=np.float64)
        return Solutions(poses, det_j)

    def _det_j(self, p, modes) -> float:
        from .jacobian import jacobian

        parts = jacobian(self, p, modes)
        det_a = parts.type2
        return parts.type1 / det_a if det_a != 0.0 else math.copysign(math.inf, parts.type1)

    def solution_modes(self, values, pose) -> dict[str, str]:
        """The working mode of each leg (0..3) of one FK solution: ``{"working_mode":
        "0 0 0"}``."""
        from .ik import ik_all

        p, t = _point(pose), _angles(values)
        t1, _, _ = ik_all(self, p)
        modes = []
        for i in range(3):
            err = np.abs(np.angle(np.exp(1j * (t1[i] - t[i]))))
            err = np.where(np.isfinite(err), err, np.inf)
            modes.append(int(np.argmin(err)))
        return {"working_mode": " ".join(str(m) for m in modes)}

    def track_pose(self, values, previous_pose) -> tuple[np.ndarray, int]:
        """The pose of the motor angles reached from ``previous_pose`` by Newton's method in
        the design's working modes (:func:`samm.mechanisms.delta.track`); status 0 if it
        converged, 1 if not."""
        from .jacobian import track

        p, ok = track(self, _angles(values), _point(previous_pose), self.working_mode)
        return p, TRACK_OK if ok else TRACK_NO_CONVERGENCE

    def jacobian_at(self, pose) -> np.ndarray:
        """J = A^-1 B at the point (x, y, z), in the design's working modes."""
        p, parts = self._parts(pose)
        self._check_type2(p, parts)
        return parts.forward

    def det_j_at(self, pose) -> float:
        """det J = det B / det A at the point (x, y, z), in the design's working modes."""
        p, parts = self._parts(pose)
        return parts.type1 / self._check_type2(p, parts)

    def manipulability_at(self, pose) -> float:
        """The mapped manipulability omega = det A det B (length³; :mod:`._protocol`)."""
        _, parts = self._parts(pose)
        return parts.type2 * parts.type1

    def wrench_from_forces(self, pose, forces) -> np.ndarray:
        """The handle force ``f = J^-T tau`` that motor torques ``tau`` hold in balance."""
        p, parts = self._parts(pose)
        self._check_type2(p, parts)
        tau = np.asarray(forces, dtype=np.float64)
        if tau.shape != (3,):
            raise ValueError(f"torques must have shape (3,); got shape {tau.shape}")
        if not np.all(np.abs(parts.b_diag) > 0.0):
            raise SingularPoseError(
                f"point ({p[0]:g}, {p[1]:g}, {p[2]:g}) is a type-1 singularity (det B ="
                f" {parts.type1:.3g}): the torques cannot balance every handle force there")
        return np.linalg.solve(parts.forward.T, tau)

    def forces_for_wrench(self, pose, wrench) -> np.ndarray:
        """The motor torques ``tau = J^T f`` that render the handle force ``f``."""
        j = self.jacobian_at(pose)
        f = np.asarray(wrench, dtype=np.float64)
        if f.shape != (3,):
            raise ValueError(f"force must have shape (3,); got shape {f.shape}")
        return j.T @ f

    def effort_matrix_at(self, pose) -> np.ndarray:
        """``M = J^T`` (``tau = M f``) from one Jacobian: column k is
        ``forces_for_wrench(pose, e_k)`` bit for bit."""
        return transposed_columns(self.jacobian_at(pose))

    # -- the 3-D map stage (samm.maps.spatial) -----------------------------------------------
    def spatial_box(self) -> tuple[np.ndarray, np.ndarray]:
        """The box ``(lo, hi)`` holding every handle position the design reaches
        (:func:`samm.mechanisms.delta.reach.reach_box`): the 3-D maps cover it."""
        from .reach import reach_box

        return reach_box(self)

    def omega_grid(self, origin, step: float, shape, threshold: float) -> np.ndarray:
        """The compiled map of omega over the grid ``origin + step (ix, iy, iz)``, shape
        ``(nz, ny, nx)`` for ``shape = (nx, ny, nz)``, in the design's working modes: omega
        where every leg reaches and ``|omega| >= threshold``, else 0
        (:func:`samm.mechanisms.delta.compiled.omega_map`; its reference
        :meth:`reachable_manipulability`)."""
        from .compiled import omega_map

        return omega_map(self, self.working_mode, origin, step, shape, threshold)

    def conditioning_grid(self, origin, step: float, omega) -> np.ndarray:
        """The ``conditioning`` layer of :meth:`omega_grid`'s map ``omega`` (same origin and
        step): 1/kappa of Stamper's ``J = J_I^-1 J_F`` (2-norm) at its usable points, NaN
        elsewhere (:func:`samm.mechanisms.delta.compiled.cond_map`)."""
        from .compiled import cond_map

        return cond_map(self, self.working_mode, origin, step, omega)

    def reachable_manipulability(self, poses) -> tuple[np.ndarray, np.ndarray]:
        """Plain NumPy pointwise reference: (reachable, omega) at handle points (..., 3) in the
        design's working modes (omega 0 where unreachable)."""
        from .jacobian import omega_reference

        return omega_reference(self, poses, self.working_mode)
