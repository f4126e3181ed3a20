"""The serial two-bar (2R) arm: the thesis's illustration of manipulability.

Links a1, a2 from a base at the origin, joint angles theta1, theta2 (radians)::

    x = a1 cos(theta1) + a2 cos(theta1 + theta2)
    y = a1 sin(theta1) + a2 sin(theta1 + theta2)
    det J = a1 a2 sin(theta2)

det J does not depend on theta1, is largest at theta2 = +-pi/2 and vanishes when the arm is
straight or folded. Over the plane the arm reaches, the chosen elbow branch (``"up"``:
theta2 > 0) fixes the sign. The arm has no orientation: in the maps phi is ignored.

Its design variables are the link lengths ``a1`` and ``a2`` (design space ``"grid"`` only, e.g.
``[design.vary] a1 = {start = 1, stop = 2, step = 0.5}``); its pose is the tip ``(x, y)``, its
actuators the joint angles ``theta1``, ``theta2`` (revolute). Forward kinematics is unique;
inverse kinematics follows the chosen elbow; ``J = d(x, y)/d(theta)`` and the joint torques of a
tip force ``f`` are ``tau = J^T f``. The functions below check that they are given a
:class:`Serial2R` (:class:`~samm.errors.MechanismTypeError` otherwise).

References
----------
.. [1] W. K. Harris, "Optimal Design of a Planar 3-RPR Haptic Interface Based on
   Manipulability", MSc thesis, Brigham Young University, 2010, §2.

Examples
--------
>>> import numpy as np
>>> arm = Serial2R(a1=2.0, a2=1.0)
>>> float(manipulability(arm, [0.3, np.pi / 2]))
2.0
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from typing import ClassVar

import numpy as np

from ..._checks import positive_number
from ...errors import ConfigError, SingularPoseError, UnreachablePoseError
from .._ids import SERIAL2R
from .._planar.arrays import pairs
from ..base import (
    LENGTH,
    Actuator,
    Coordinate,
    DesignVariable,
    Drawing,
    MechanismBase,
    Solutions,
    TableKey,
    VariableGroup,
    require_instance,
)
from ..statics import transposed_columns

__all__ = ["Serial2R", "forward_kinematics", "inverse_condition_number", "inverse_kinematics",
           "jacobian", "manipulability"]

_KEYS = ("type", "a1", "a2", "elbow")


def _require(arm, what: str) -> None:
    """MechanismTypeError unless ``arm`` is a serial 2R arm."""
    require_instance(arm, Serial2R, what, "a serial 2R arm (samm.mechanisms.serial2r.Serial2R)")


def _as_point(pose) -> np.ndarray:
    p = np.asarray(pose, dtype=np.float64)
    if p.shape != (2,):
        raise ValueError(f"pose must have shape (2,) as (x, y); got shape {p.shape}")
    return p


@dataclass(frozen=True, kw_only=True, repr=False)  # MechanismBase.__repr__: degrees
class Serial2R(MechanismBase):
    """Geometry of a serial two-bar arm.

    Parameters
    ----------
    a1, a2 : float
        Link lengths (> 0).
    elbow : {"up", "down"}, default "up"
        The inverse-kinematics branch used over the plane: "up" has theta2 > 0.
    """

    a1: float
    a2: float
    elbow: str = "up"
    type: str = field(default="serial2r", init=False, repr=False)
    det_j_length_power: ClassVar[int] = 2
    """det J = a1·a2·sin(theta2) is a length²."""
    manipulability_doc: ClassVar[str] = (
        "omega = det J = a1 a2 sin(theta2) (length²; A = I, B = J): 0 at the arm's only"
        " singularity, the arm straight or folded; its sign the elbow branch")
    capabilities: ClassVar[frozenset[str]] = frozenset({
        "ik", "limits", "fk", "tracking", "jacobian", "statics"})

    # -- the mechanism protocol's data (samm.mechanisms.base) ------------------------------
    variables = (DesignVariable("a1", LENGTH, "a1", "first link", "a1", None, 0),
                 DesignVariable("a2", LENGTH, "a2", "second link", "a2", None, 1))
    table_keys = (TableKey("type", "choice", "type"),
                  TableKey("a1", LENGTH, "first link, a1"),
                  TableKey("a2", LENGTH, "second link, a2"),
                  TableKey("elbow", "choice", "elbow branch"))
    key_groups = (VariableGroup("a1", ("a1",), "first link"),
                  VariableGroup("a2", ("a2",), "second link"))
    default_space = "grid"
    pose = (Coordinate("x", LENGTH), Coordinate("y", LENGTH))
    actuators = (Actuator("theta1", "revolute"), Actuator("theta2", "revolute"))
    wrench = (Coordinate("fx", "force"), Coordinate("fy", "force"))
    jacobian_doc = "xdot = J thetadot; columns per radian"
    jacobian_units = "columns: d(x, y)/dtheta1, d(x, y)/dtheta2 per radian"

    def __post_init__(self):
        for key in ("a1", "a2"):
            object.__setattr__(self, key, positive_number(key, getattr(self, key)))
        if self.elbow not in ("up", "down"):
            raise ConfigError("elbow", self.elbow, 'must be "up" or "down"')

    @classmethod
    def from_table(cls, table: Mapping[str, object]) -> Serial2R:
        """Build an arm from a ``[mechanism]`` table with ``type = "serial2r"``."""
        for key in table:
            if key not in _KEYS:
                raise ConfigError(key, table[key], f"unknown key (known keys: {', '.join(_KEYS)})")
        for key in ("a1", "a2"):
            if key not in table:
                raise ConfigError(key, None, "is required")
        return cls(**{k: v for k, v in table.items() if k != "type"})

    def to_table(self) -> dict[str, object]:
        """The arm as a ``[mechanism]`` table."""
        return {"type": "serial2r", "a1": self.a1, "a2": self.a2, "elbow": self.elbow}

    @cached_property
    def params(self) -> np.ndarray:
        """Kernel parameters: (a1, a2, +1 for elbow up / -1 for down)."""
        p = np.array([self.a1, self.a2, 1.0 if self.elbow == "up" else -1.0])
        p.flags.writeable = False
        return p

    def grid_center(self) -> tuple[float, float]:
        """The base, at the origin."""
        return (0.0, 0.0)

    def grid_half_width(self) -> float:
        """The arm's reach a1 + a2."""
        return self.a1 + self.a2

    @property
    def kernel_id(self) -> int:
        """Index of this mechanism's map kernels in :mod:`samm.mechanisms._dispatch`."""
        return SERIAL2R

    def reachable_manipulability(self, poses) -> tuple[np.ndarray, np.ndarray]:
        """Plain NumPy pointwise kernel: (reachable, det J) for poses (..., 3); phi ignored."""
        theta = inverse_kinematics(self, np.asarray(poses, dtype=np.float64)[..., :2])
        ok = np.all(np.isfinite(theta), axis=-1)
        w = np.where(ok, manipulability(self, np.where(ok[..., None], theta, 0.0)), 0.0)
        return ok, w

    def pose_layer(self, name: str, poses, options: Mapping[str, object] | None = None
                   ) -> np.ndarray:
        """Plain NumPy per-pose value of map layer ``name`` (:mod:`samm.maps.layers`) at the
        tip positions ``poses[..., :2]`` (phi ignored; NaN out of reach): the reference of the
        layer kernels. ``force`` reads ``actuator_limit`` (the joint torque limit; None: 1):
        with ``tau = J^T f`` it is ``limit / max_i ||column i of J||``."""
        theta = inverse_kinematics(self, np.asarray(poses, dtype=np.float64)[..., :2])
        ok = np.all(np.isfinite(theta), axis=-1)
        theta = np.where(ok[..., None], theta, 0.0)
        if name == "det_j":
            value = manipulability(self, theta)
        elif name == "conditioning":
            value = inverse_condition_number(self, theta)
        elif name == "force":
            limit = np.asarray((options or {}).get("actuator_limit") or 1.0, dtype=np.float64)
            col = np.linalg.norm(jacobian(self, theta), axis=-2)
            value = np.min(limit / col, axis=-1)  # joint i within +-limit_i
        elif name == "wrench":  # issue 15: the generic statics, pose by pose
            value = _wrench_reference(self, poses, options, ok)
        else:
            raise ValueError(f"layer {name!r}: the serial 2R arm has no such layer")
        return np.where(ok, value, np.nan)

    def drawing(self, pose) -> Drawing:
        """Base, links and tip at the point ``pose[:2]`` (elbow branch of the geometry)."""
        p = np.asarray(pose, dtype=np.float64)[:2]
        t1 = inverse_kinematics(self, p)[0]
        elbow = self.a1 * np.array([math.cos(t1), math.sin(t1)])
        return Drawing(bases=np.zeros((1, 2)), links=[np.array([[0.0, 0.0], elbow]),
                                                        np.array([elbow, p])],
                       body=np.zeros((0, 2)), handle=p.copy(), label="links",
                       base_labels=("O",))

    # -- design variables and descriptions ---------------------------------------------------
    @classmethod
    def invalid(cls, params: np.ndarray) -> np.ndarray:
        """Packed designs that are not a valid arm (a link not positive)."""
        p = np.asarray(params, dtype=np.float64)
        with np.errstate(invalid="ignore"):
            return super().invalid(p) | (p[:, 0] <= 0) | (p[:, 1] <= 0)

    def describe(self, unit: str = "") -> str:
        """``links a1=2, a2=1 in, elbow up`` (lengths in ``unit`` when given)."""
        u = f" {unit}" if unit else ""
        return f"links a1={self.a1:g}, a2={self.a2:g}{u}, elbow {self.elbow}"

    # -- kinematics (samm.mechanisms.base.MechanismBase) -------------------------------------
    def _theta(self, pose) -> np.ndarray:
        p = _as_point(pose)
        theta = inverse_kinematics(self, p)
        if not np.all(np.isfinite(theta)):
            raise UnreachablePoseError(
                f"point ({p[0]:g}, {p[1]:g}) is out of the arm's reach (its distance from the"
                f" base must lie in [{abs(self.a1 - self.a2):g}, {self.a1 + self.a2:g}])")
        return theta

    def ik(self, pose) -> np.ndarray:
        """Joint angles (theta1, theta2) reaching the point (x, y); NaN if out of reach."""
        return inverse_kinematics(self, _as_point(pose))

    def actuators_within_limits(self, values) -> np.ndarray:
        """The joints have no limits: True for every finite angle."""
        return np.isfinite(np.asarray(values, dtype=np.float64))

    def fk(self, values) -> Solutions:
        """The tip (unique) of joint angles (theta1, theta2), with det J = a1 a2 sin(theta2)."""
        t = np.asarray(values, dtype=np.float64)
        if t.shape != (2,) or not np.all(np.isfinite(t)):
            raise ValueError(f"joint angles must be 2 finite values; got {t.tolist()}")
        return Solutions(forward_kinematics(self, t)[None], manipulability(self, t)[None])

    def ik_batch(self, poses) -> np.ndarray:
        """:meth:`ik` of many points (m, 2) at once (the same function, vectorized)."""
        return inverse_kinematics(self, np.asarray(poses, dtype=np.float64).reshape(-1, 2))

    def fk_batch(self, values) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`fk` of many rows of joint angles (m, 2), vectorized (the same values): the
        tip of each, ``(points (m, 1, 2), det_j (m, 1), count (m,) of ones)``."""
        t = np.asarray(values, dtype=np.float64).reshape(-1, 2)
        if not np.all(np.isfinite(t)):
            bad = t[int(np.argmax(~np.all(np.isfinite(t), axis=1)))]
            raise ValueError(f"joint angles must be 2 finite values; got {bad.tolist()}")
        return (forward_kinematics(self, t)[:, None, :], manipulability(self, t)[:, None],
                np.ones(t.shape[0], dtype=np.int64))

    def track_pose(self, values, previous_pose) -> tuple[np.ndarray, int]:
        """The tip of the joint angles (forward kinematics is unique); status 0."""
        return self.fk(values).poses[0], 0

    def jacobian_at(self, pose) -> np.ndarray:
        """J = d(x, y)/d(theta) at the point (x, y), on the arm's elbow branch."""
        return jacobian(self, self._theta(pose))

    def det_j_at(self, pose) -> float:
        """det J = a1 a2 sin(theta2) at the point (x, y), on the arm's elbow branch."""
        return float(manipulability(self, self._theta(pose)))

    def manipulability_at(self, pose) -> float:
        """The mapped manipulability omega: det J (:meth:`det_j_at`) itself."""
        return self.det_j_at(pose)

    def wrench_from_forces(self, pose, forces) -> np.ndarray:
        """The tip force ``f = J^-T tau`` that joint torques ``tau`` hold in balance."""
        j = self.jacobian_at(pose)
        tau = np.asarray(forces, dtype=np.float64)
        if tau.shape != (2,):
            raise ValueError(f"torques must have shape (2,); got shape {tau.shape}")
        det = float(np.linalg.det(j))
        if not abs(det) > 1e-12 * max(1.0, float(np.abs(j).max())) ** 2:
            p = _as_point(pose)
            raise SingularPoseError(
                f"point ({p[0]:g}, {p[1]:g}) is singular (det J = {det:.3g}: the arm is straight"
                " or folded): the torques cannot balance every tip force there")
        return np.linalg.solve(j.T, tau)

    def forces_for_wrench(self, pose, wrench) -> np.ndarray:
        """The joint torques ``tau = J^T f`` that render the tip force ``f = (fx, fy)``."""
        j = self.jacobian_at(pose)
        f = np.asarray(wrench, dtype=np.float64)
        if f.shape != (2,):
            raise ValueError(f"force must have shape (2,); got shape {f.shape}")
        return j.T @ f

    def effort_matrix_at(self, pose) -> np.ndarray:
        """``M = J^T`` (``tau = M w``) at a pose from one Jacobian: column k is
        ``forces_for_wrench(pose, e_k)`` bit for bit (used by
        :func:`samm.mechanisms.statics.effort_matrix`)."""
        return transposed_columns(self.jacobian_at(pose))


def forward_kinematics(arm: Serial2R, theta) -> np.ndarray:
    """Tip position of joint angles ``theta`` (..., 2) -> ndarray of shape (..., 2)."""
    _require(arm, "forward_kinematics")
    t = pairs("theta", theta, "(theta1, theta2)")
    t1, t12 = t[..., 0], t[..., 0] + t[..., 1]
    return np.stack([arm.a1 * np.cos(t1) + arm.a2 * np.cos(t12),
                     arm.a1 * np.sin(t1) + arm.a2 * np.sin(t12)], axis=-1)


def inverse_kinematics(arm: Serial2R, point) -> np.ndarray:
    """Joint angles (..., 2) reaching ``point`` (..., 2) on the arm's elbow branch; NaN if out of
    reach."""
    _require(arm, "inverse_kinematics")
    p = pairs("point", point)
    x, y = p[..., 0], p[..., 1]
    c = (x * x + y * y - arm.a1**2 - arm.a2**2) / (2 * arm.a1 * arm.a2)
    sign = 1.0 if arm.elbow == "up" else -1.0
    with np.errstate(invalid="ignore"):
        s = sign * np.sqrt(1.0 - c * c)
    t2 = np.arctan2(s, c)
    t1 = np.arctan2(y, x) - np.arctan2(arm.a2 * s, arm.a1 + arm.a2 * c)
    out = np.stack([t1, t2], axis=-1)
    out[~((c >= -1.0) & (c <= 1.0))] = np.nan
    return out


def jacobian(arm: Serial2R, theta) -> np.ndarray:
    """J = d(x, y)/d(theta1, theta2), ndarray of shape (..., 2, 2)."""
    _require(arm, "jacobian")
    t = pairs("theta", theta, "(theta1, theta2)")
    t1, t12 = t[..., 0], t[..., 0] + t[..., 1]
    s1, c1, s12, c12 = np.sin(t1), np.cos(t1), np.sin(t12), np.cos(t12)
    return np.stack([
        np.stack([-arm.a1 * s1 - arm.a2 * s12, -arm.a2 * s12], axis=-1),
        np.stack([arm.a1 * c1 + arm.a2 * c12, arm.a2 * c12], axis=-1),
    ], axis=-2)


def manipulability(arm: Serial2R, theta) -> np.ndarray:
    """det J = a1 a2 sin(theta2) for joint angles (..., 2); shape (...)."""
    _require(arm, "manipulability")
    t = pairs("theta", theta, "(theta1, theta2)")
    return arm.a1 * arm.a2 * np.sin(t[..., 1])


def inverse_condition_number(arm: Serial2R, theta) -> np.ndarray:
    """The inverse condition number 1/kappa = sigma_min / sigma_max of J, in [0, 1]; shape (...).

    J = d(x, y)/d(theta) is unit-consistent (both columns are lengths), so kappa needs no
    characteristic length. It does not depend on theta1; the arm is isotropic (kappa = 1) when
    a1 = sqrt(2) a2 and theta2 = +-135 deg [1]_.

    References
    ----------
    .. [1] J. K. Salisbury and J. J. Craig, "Articulated hands: force control and kinematic
       issues", The International Journal of Robotics Research 1(1), 4-17, 1982.

    Examples
    --------
    >>> arm = Serial2R(a1=math.sqrt(2.0), a2=1.0)
    >>> round(float(inverse_condition_number(arm, [0.4, math.radians(135)])), 12)
    1.0
    """
    s = np.linalg.svd(jacobian(arm, theta), compute_uv=False)
    return s[..., -1] / s[..., 0]


def _wrench_reference(mech, poses, options, usable=None):
    """The ``wrench`` layer's NumPy reference: the generic
    :func:`samm.mechanisms.statics.wrench_layer_reference`."""
    from ..statics import wrench_layer_reference

    return wrench_layer_reference(mech, poses, options, usable)
