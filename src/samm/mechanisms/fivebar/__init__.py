"""The five-bar pantograph: two base motors, two legs meeting at the handle (2 DOF).

Frame (the one of Haply's pantograph software, so numbers compare directly [1]_): the motors'
axes are at ``O1 = (0, 0)`` and ``O2 = (d, 0)``; the motor angles ``q1``, ``q2`` are measured
counterclockwise from +x; the proximal links ``l1``, ``l2`` end at the elbows
``A_i = O_i + l_i (cos q_i, sin q_i)``; the distal links ``L1``, ``L2`` join the elbows to the
handle ``P = (x, y)``, so ``|P - A_i| = L_i``.

Implicit model. Differentiating the two loop constraints ``|P - A_i|^2 = L_i^2`` gives
``A xdot = B qdot`` with ``u_i = P - A_i`` and::

    A = [[u1x, u1y], [u2x, u2y]]                          det A = u1 x u2
    B = diag(b1, b2),  b_i = (A_i - O_i) x (P - A_i)       det B = b1 b2

(``x`` the planar cross product). ``b_i = 0`` when leg i is straight or folded: a type-1
(serial) singularity, where the handle loses a direction of motion. ``det A = 0`` when the
distal links are aligned: a type-2 (parallel) singularity, where the motors lose control of a
direction of the handle. Away from both, ``J = dx/dq = A^-1 B`` and ``det J = det B / det A``
(:meth:`FiveBar.det_j_at`, the handle area swept per unit area of motor angles): 0 at a type-1
singularity, infinite at a type-2 one.

The maps use the manipulability (method.md §2.11, :func:`omega`)::

    omega = det Â det B̂ = det A b1 b2 / (L1 L2)^2 = det J tau^2,   tau = det A / (L1 L2)

(each constraint row divided by L_i, so that Â's rows are the unit distal directions; tau in
[-1, 1] the transmission, the sine of the angle between the distal links): a length², 0 at
both singularity types, bounded by l1 l2, with the sign of det J. Statics: ``tau = J^T f``
for a handle force ``f``.

Modes. Each leg reaches a handle location with its elbow on either side of the line ``O_i P``:
the *working mode* is the pair of signs ``(sign b1, sign b2)``, written ``"-+"`` (the default:
the left elbow out to the left, the right one out to the right, for a handle above the base),
``"+-"``, ``"++"`` or ``"--"``. For given motor angles the handle lies on either side of the
line ``A1 A2``: the *assembly mode* is ``sign det A`` (``"+"``, the default, is the handle
above the elbows in the default working mode). A design uses one working and one assembly
mode; the maps count a location usable only where that pair reaches it, with
``sign(det A) |det A| >= min_transmission L1 L2`` (the sine of the angle between the distal
links, dimensionless: the type-2 margin); the workspace threshold T on ``|omega|`` then keeps
the map away from both singularity types, where ``omega -> 0``.

Joint limits (optional, all off by default): each motor's angle range ``q1_limits``,
``q2_limits`` (read modulo a full turn, so a range may cross +-180 degrees), and the passive
elbow joints' angle range ``elbow_limits`` (the angle at each elbow between the proximal and
the distal link, 0 folded, 180 degrees straight: a mechanical stop keeps the legs from
folding onto themselves or going straight). The maps count a location usable only where both
motors and both elbows are within their limits.

The haptic loop's compiled forward kinematics and tracking (:class:`~samm.mechanisms.fivebar.
tracking.Tracker`, which follows the current assembly mode) are in
:mod:`samm.mechanisms.fivebar.tracking`.

Design variables ``d``, ``l1``, ``l2``, ``L1``, ``L2``: design space ``"grid"`` (any of them
varied independently: asymmetric designs), ``"symmetric"`` (``l1 = l2``, ``L1 = L2``) or
``"bounded"`` (all five on grids, asymmetric, with the total link length
``l1 + l2 + L1 + L2 <= total_max`` and each mirror-image pair once). The
functions below check that they are given a :class:`FiveBar`
(:class:`~samm.errors.MechanismTypeError` otherwise).

References
----------
.. [1] Haply Robotics, ``UnityHAPI``, ``Assets/Plugins/Haptics/Mechanisms/Pantagraph.cs``
   (github.com/HaplyHaptics/UnityHAPI, commit aba052b): bases at (0, 0) and (d, 0), angles
   counterclockwise from +x, the handle taken as the upper circle intersection.
.. [2] G. Campion, Q. Wang and V. Hayward, "The Pantograph Mk-II: a haptic instrument",
   IROS 2005 (the implicit model of the five-bar).

Examples
--------
>>> bar = FiveBar(d=0.038, l1=0.07, l2=0.07, L1=0.09, L2=0.09)
>>> q = bar.ik([0.019, 0.1])
>>> np.allclose(bar.fk(q).poses[0], [0.019, 0.1])
True
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from typing import ClassVar

import numpy as np

from ..._checks import finite_number, positive_number
from ...errors import ConfigError, SingularPoseError, UnreachablePoseError
from .._ids import FIVEBAR
from .._planar.arrays import pairs
from .._planar.limits import angle_pair, in_angle_range, motor_limits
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
from ..statics import effort_matrices_by_pose, transposed_columns
from .space import BOUNDED_SPACE, SYMMETRIC_SPACE

__all__ = ["ASSEMBLY_MODES", "BOUNDED_SPACE", "SYMMETRIC_SPACE", "WORKING_MODES", "FiveBar",
           "elbow_angles", "forward_kinematics", "implicit_jacobians", "in_angle_range",
           "inverse_kinematics", "jacobian", "manipulability", "omega"]

WORKING_MODES = ("-+", "+-", "++", "--")
ASSEMBLY_MODES = ("+", "-")
_KEYS = ("type", "d", "l1", "l2", "L1", "L2", "working_mode", "assembly_mode",
         "min_transmission", "q1_limits", "q2_limits", "elbow_limits", "handle_y_min")
_LIMIT_KEYS = ("q1_limits", "q2_limits", "elbow_limits")
#: kernel parameter indices of the joint limits (see :attr:`FiveBar.params`)
Q1_LO, Q1_WIDTH, Q2_LO, Q2_WIDTH, ELBOW_LIMITED, ELBOW_COS_LO, ELBOW_COS_HI = range(9, 16)
Y_LIMITED, HANDLE_Y_MIN = 16, 17
_LENGTHS = ("d", "l1", "l2", "L1", "L2")


def _elbow_limits(value) -> tuple[float, float] | None:
    if value is None:
        return None
    lo, hi = angle_pair("elbow_limits", value)
    if lo < 0.0 or hi > np.pi + 1e-12:
        raise ConfigError("elbow_limits", [math.degrees(lo), math.degrees(hi)],
                          "must lie within [0, 180] degrees (0: folded, 180: straight)")
    return lo, min(hi, np.pi)


def elbow_angles(bar: FiveBar, point, q) -> np.ndarray:
    """The passive joints' angles (..., 2): at each elbow, the angle between the proximal link
    (elbow to motor) and the distal link (elbow to handle), in [0, pi] (0 folded, pi straight)."""
    _require(bar, "elbow_angles")
    p = pairs("point", point)
    e = _elbows(bar, q)
    o = np.array([[0.0, 0.0], [bar.d, 0.0]])
    back, fore = o - e, p[..., None, :] - e
    return np.abs(np.arctan2(_cross(back, fore), np.sum(back * fore, axis=-1)))


def _require(bar, what: str) -> None:
    require_instance(bar, FiveBar, what, "a five-bar pantograph (samm.mechanisms.fivebar.FiveBar)")


def _signs(mode: str) -> tuple[float, float]:
    return (1.0 if mode[0] == "+" else -1.0, 1.0 if mode[1] == "+" else -1.0)


def _as_point(pose) -> np.ndarray:
    p = np.asarray(pose, dtype=np.float64)
    if p.shape != (2,):
        raise ValueError(f"pose must have shape (2,) as (x, y); got shape {p.shape}")
    return p


def _cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


@dataclass(frozen=True, kw_only=True, repr=False)  # MechanismBase.__repr__: degrees
class FiveBar(MechanismBase):
    """Geometry of a five-bar pantograph (frame and modes: see the module docstring).

    Parameters
    ----------
    d : float
        Distance between the motors' axes (>= 0; 0 puts both motors on one axis).
    l1, l2 : float
        Proximal links (> 0), motor to elbow.
    L1, L2 : float
        Distal links (> 0), elbow to handle.
    working_mode : {"-+", "+-", "++", "--"}, default "-+"
        The signs of (b1, b2), each leg's elbow side.
    assembly_mode : {"+", "-"}, default "+"
        The sign of det A.
    min_transmission : float, default 0.1
        The least ``|sin|`` of the angle between the distal links where the maps count a
        location usable (the type-2 margin), in [0, 1).
    q1_limits, q2_limits : (float, float) or None, default None
        Motor angle ranges ``(lo, hi)``, **radians** (degrees in the ``[mechanism]`` table),
        ``lo < hi``, at most a full turn wide, read modulo 2 pi (``(-pi/6, 7 pi/6)`` is the
        upper half-turn with 30 degrees to spare on each side); None: the motor turns freely.
    elbow_limits : (float, float) or None, default None
        The range of the passive elbow joints' angle between the proximal and the distal link
        (:func:`elbow_angles`; 0 folded, pi straight), **radians**, within [0, pi], the same for
        both elbows; None: no limit.
    handle_y_min : float or None, default None
        The handle region starts at ``y = handle_y_min`` (a length): the maps count only
        locations with ``y >= handle_y_min`` (0: the half-plane above the motors, where a
        desktop device's user works, the motors' housing below); None: the whole plane.
    """

    d: float
    l1: float
    l2: float
    L1: float
    L2: float
    working_mode: str = "-+"
    assembly_mode: str = "+"
    min_transmission: float = 0.1
    q1_limits: tuple[float, float] | None = None
    q2_limits: tuple[float, float] | None = None
    elbow_limits: tuple[float, float] | None = None
    handle_y_min: float | None = None
    type: str = field(default="fivebar", init=False, repr=False)
    det_j_length_power: ClassVar[int] = 2
    """omega = det A b1 b2 / (L1 L2)^2 is a length² (per rad²), as det J = det B / det A."""
    manipulability_doc: ClassVar[str] = (
        "omega = det Â det B̂ = det A b1 b2 / (L1 L2)^2 = det J (det A / (L1 L2))^2"
        " (length²): det J times the squared transmission, 0 at both singularity types;"
        " its sign is det J's")
    capabilities: ClassVar[frozenset[str]] = frozenset({
        "ik", "limits", "fk", "tracking", "jacobian", "statics", "modes"})

    variables = (DesignVariable("d", LENGTH, "d", "distance between the motors", "d", None, 0),
                 DesignVariable("l1", LENGTH, "l1", "proximal link 1", "l1", None, 1),
                 DesignVariable("l2", LENGTH, "l2", "proximal link 2", "l2", None, 2),
                 DesignVariable("L1", LENGTH, "L1", "distal link 1", "L1", None, 3),
                 DesignVariable("L2", LENGTH, "L2", "distal link 2", "L2", None, 4))
    table_keys = (TableKey("type", "choice", "type"),
                  TableKey("d", LENGTH, "distance between the motors, d"),
                  TableKey("l1", LENGTH, "proximal link 1, l1"),
                  TableKey("l2", LENGTH, "proximal link 2, l2"),
                  TableKey("L1", LENGTH, "distal link 1, L1"),
                  TableKey("L2", LENGTH, "distal link 2, L2"),
                  TableKey("working_mode", "choice", "working mode (signs of b1, b2)"),
                  TableKey("assembly_mode", "choice", "assembly mode (sign of det A)"),
                  TableKey("min_transmission", "dimensionless",
                           "type-2 margin, least |sin| between the distal links"),
                  TableKey("q1_limits", "angle", "motor 1 angle range [lo, hi]"),
                  TableKey("q2_limits", "angle", "motor 2 angle range [lo, hi]"),
                  TableKey("elbow_limits", "angle",
                           "elbow angle range [lo, hi] (proximal to distal link, 180 straight)"),
                  TableKey("handle_y_min", LENGTH, "handle region: y >= handle_y_min"))
    key_groups = (VariableGroup("d", ("d",), "distance between the motors"),
                  VariableGroup("l", ("l1", "l2"), "proximal links"),
                  VariableGroup("L", ("L1", "L2"), "distal links"))
    spaces = (SYMMETRIC_SPACE, BOUNDED_SPACE)
    default_space = "grid"
    pose = (Coordinate("x", LENGTH), Coordinate("y", LENGTH))
    actuators = (Actuator("q1", "revolute"), Actuator("q2", "revolute"))
    wrench = (Coordinate("fx", "force"), Coordinate("fy", "force"))
    jacobian_doc = "xdot = J qdot, J = A^-1 B; columns per radian"
    jacobian_units = "columns: d(x, y)/dq1, d(x, y)/dq2 per radian"

    def __post_init__(self):
        for key in ("l1", "l2", "L1", "L2"):
            object.__setattr__(self, key, positive_number(key, getattr(self, key)))
        d = finite_number("d", self.d)
        if d < 0:
            raise ConfigError("d", self.d, "must be >= 0")
        object.__setattr__(self, "d", d)
        if self.working_mode not in WORKING_MODES:
            raise ConfigError("working_mode", self.working_mode,
                              f"must be one of {', '.join(map(repr, WORKING_MODES))}")
        if self.assembly_mode not in ASSEMBLY_MODES:
            raise ConfigError("assembly_mode", self.assembly_mode, 'must be "+" or "-"')
        t = finite_number("min_transmission", self.min_transmission)
        if not 0.0 <= t < 1.0:
            raise ConfigError("min_transmission", self.min_transmission, "must lie in [0, 1)")
        object.__setattr__(self, "min_transmission", t)
        for key in ("q1_limits", "q2_limits"):
            object.__setattr__(self, key, motor_limits(key, getattr(self, key)))
        object.__setattr__(self, "elbow_limits", _elbow_limits(self.elbow_limits))
        if self.handle_y_min is not None:
            object.__setattr__(self, "handle_y_min",
                               finite_number("handle_y_min", self.handle_y_min))

    @classmethod
    def from_table(cls, table: Mapping[str, object]) -> FiveBar:
        """Build a pantograph from a ``[mechanism]`` table with ``type = "fivebar"``."""
        for key in table:
            if key not in _KEYS:
                raise ConfigError(key, table[key], f"unknown key (known keys: {', '.join(_KEYS)})")
        for key in _LENGTHS:
            if key not in table:
                raise ConfigError(key, None, "is required")
        kwargs = {k: v for k, v in table.items() if k != "type"}
        for key in _LIMIT_KEYS:  # degrees in the table
            if key in kwargs:
                value = angle_pair(key, kwargs[key])
                kwargs[key] = (math.radians(value[0]), math.radians(value[1]))
        return cls(**kwargs)

    def to_table(self) -> dict[str, object]:
        """The pantograph as a ``[mechanism]`` table."""
        table = {"type": "fivebar", "d": self.d, "l1": self.l1, "l2": self.l2, "L1": self.L1,
                 "L2": self.L2, "working_mode": self.working_mode,
                 "assembly_mode": self.assembly_mode, "min_transmission": self.min_transmission}
        for key in _LIMIT_KEYS:  # only the limits that are set (a table has no None)
            value = getattr(self, key)
            if value is not None:
                table[key] = [_degrees(value[0]), _degrees(value[1])]
        if self.handle_y_min is not None:
            table["handle_y_min"] = self.handle_y_min
        return table

    @cached_property
    def params(self) -> np.ndarray:
        """Kernel parameters: (d, l1, l2, L1, L2, s1, s2, sa, min_transmission, q1_lo,
        q1_width, q2_lo, q2_width, elbow_limited, cos elbow_lo, cos elbow_hi, y_limited,
        handle_y_min); a free motor has width 8 (> 2 pi: never checked), no elbow limit has
        elbow_limited 0, no handle region y_limited 0."""
        s1, s2 = _signs(self.working_mode)
        sa = 1.0 if self.assembly_mode == "+" else -1.0
        motors = []
        for lim in (self.q1_limits, self.q2_limits):
            motors += [0.0, 8.0] if lim is None else [lim[0], lim[1] - lim[0]]
        el = self.elbow_limits
        elbow = [0.0, 1.0, -1.0] if el is None else [1.0, math.cos(el[0]), math.cos(el[1])]
        region = [0.0, 0.0] if self.handle_y_min is None else [1.0, self.handle_y_min]
        p = np.array([self.d, self.l1, self.l2, self.L1, self.L2, s1, s2, sa,
                      self.min_transmission, *motors, *elbow, *region])
        p.flags.writeable = False
        return p

    def _box(self) -> tuple[float, float, float, float]:
        ra, rb = self.l1 + self.L1, self.l2 + self.L2
        h = min(ra, rb)
        y0 = -h if self.handle_y_min is None else max(-h, self.handle_y_min)
        return max(-ra, self.d - rb), min(ra, self.d + rb), y0, h

    def grid_center(self) -> tuple[float, float]:
        """The middle of the region both legs reach (above ``handle_y_min``, when set)."""
        x0, x1, y0, y1 = self._box()
        if x1 < x0 or y1 < y0:
            return 0.5 * self.d, 0.0
        return 0.5 * (x0 + x1), (0.0 if self.handle_y_min is None else 0.5 * (y0 + y1))

    def grid_half_width(self) -> float:
        """Half the larger side of the box both legs reach (above ``handle_y_min``, when set)."""
        x0, x1, y0, y1 = self._box()
        if x1 < x0 or y1 < y0:
            return 0.0
        return max(0.5 * (x1 - x0), y1 if self.handle_y_min is None else 0.5 * (y1 - y0))

    @property
    def kernel_id(self) -> int:
        """Index of this mechanism's map kernels in :mod:`samm.mechanisms._dispatch`."""
        return FIVEBAR

    def _usable(self, points) -> tuple[np.ndarray, np.ndarray]:
        """(usable, q) at handle points (..., 2) in the design's modes (NumPy)."""
        q = inverse_kinematics(self, points, self.working_mode)
        ok = np.all(np.isfinite(q), axis=-1)
        q0 = np.where(ok[..., None], q, 0.0)
        a, _ = implicit_jacobians(self, np.where(ok[..., None], points, 0.0), q0)
        det_a = np.linalg.det(a)
        sa = 1.0 if self.assembly_mode == "+" else -1.0
        ok &= (sa * det_a > 0) & (sa * det_a >= self.min_transmission * self.L1 * self.L2)
        ok &= self.joints_within_limits(np.where(ok[..., None], points, 0.0), q0)
        if self.handle_y_min is not None:
            ok &= points[..., 1] >= self.handle_y_min
        return ok, q0

    def joints_within_limits(self, point, q) -> np.ndarray:
        """Whether both motors (``q``, radians) and both elbows (at handle ``point``) are within
        the design's joint limits: bool ndarray of shape ``q.shape[:-1]``."""
        q = np.asarray(q, dtype=np.float64)
        ok = in_angle_range(q[..., 0], self.q1_limits) & in_angle_range(q[..., 1], self.q2_limits)
        if self.elbow_limits is not None:
            lo, hi = self.elbow_limits
            a = elbow_angles(self, point, q)
            ok &= np.all((a >= lo) & (a <= hi), axis=-1)
        return ok

    def reachable_manipulability(self, poses) -> tuple[np.ndarray, np.ndarray]:
        """Plain NumPy pointwise kernel: (usable, omega) at poses (..., >= 2) (:func:`omega`);
        phi ignored."""
        pts = np.asarray(poses, dtype=np.float64)[..., :2]
        ok, q = self._usable(pts)
        w = omega(self, np.where(ok[..., None], pts, 0.0), q)
        return ok, np.where(ok, w, 0.0)

    def pose_layer(self, name: str, poses, options: Mapping[str, object] | None = None
                   ) -> np.ndarray:
        """Plain NumPy per-pose value of map layer ``name`` at the handle locations
        ``poses[..., :2]`` (NaN where not usable): the reference of the layer kernels."""
        pts = np.asarray(poses, dtype=np.float64)[..., :2]
        ok, q = self._usable(pts)
        p0 = np.where(ok[..., None], pts, 0.0)
        j = jacobian(self, p0, np.where(ok[..., None], q, 0.3))
        if name == "det_j":  # omega = det Â det B̂, each row of A and B divided by L_i
            a, b = implicit_jacobians(self, p0, np.where(ok[..., None], q, 0.3))
            scale = np.array([self.L1, self.L2])[:, None]
            value = np.linalg.det(a / scale) * np.linalg.det(b / scale)
        elif name == "conditioning":
            s = np.linalg.svd(j, compute_uv=False)
            value = s[..., -1] / s[..., 0]
        elif name == "force":  # tau = J^T f: limit / max_i ||column i of J||
            limit = np.asarray((options or {}).get("actuator_limit") or 1.0, dtype=np.float64)
            col = np.linalg.norm(j, axis=-2)
            with np.errstate(divide="ignore"):
                value = np.min(limit / col, axis=-1)  # motor i within +-limit_i
        elif name == "wrench":  # issue 15: the generic statics, pose by pose
            value = _wrench_reference(self, poses, options, ok)
        else:
            raise ValueError(f"layer {name!r}: the five-bar pantograph has no such layer")
        return np.where(ok, value, np.nan)

    def drawing(self, pose) -> Drawing:
        """Motors, legs and handle at the point ``pose[:2]`` (the design's working mode)."""
        p = np.asarray(pose, dtype=np.float64)[:2]
        q = inverse_kinematics(self, p, self.working_mode)
        e = _elbows(self, q)
        o = np.array([[0.0, 0.0], [self.d, 0.0]])
        return Drawing(bases=o, links=[np.array([o[0], e[0]]), np.array([e[0], p]),
                                       np.array([o[1], e[1]]), np.array([e[1], p])],
                       body=np.zeros((0, 2)), handle=p.copy(), label="legs",
                       base_labels=("O1", "O2"))

    @classmethod
    def invalid(cls, params: np.ndarray) -> np.ndarray:
        """Packed designs that are not a valid pantograph (a link not positive, d < 0)."""
        p = np.asarray(params, dtype=np.float64)
        with np.errstate(invalid="ignore"):
            return super().invalid(p) | (p[:, 0] < 0) | np.any(p[:, 1:5] <= 0, axis=1)

    def describe(self, unit: str = "") -> str:
        """``d=0.038, l=(0.07, 0.07), L=(0.09, 0.09) m, modes -+/+``."""
        u = f" {unit}" if unit else ""
        return (f"d={self.d:g}, l=({self.l1:g}, {self.l2:g}), L=({self.L1:g}, {self.L2:g}){u},"
                f" modes {self.working_mode}/{self.assembly_mode}")

    # -- kinematics ------------------------------------------------------------------------
    def _q(self, pose) -> np.ndarray:
        p = _as_point(pose)
        q = inverse_kinematics(self, p, self.working_mode)
        if not np.all(np.isfinite(q)):
            raise UnreachablePoseError(
                f"point ({p[0]:g}, {p[1]:g}) is out of the pantograph's reach (leg i reaches"
                " distances from its motor in [|l_i - L_i|, l_i + L_i])")
        return q

    def ik(self, pose) -> np.ndarray:
        """Motor angles (q1, q2) reaching (x, y) in the design's working mode; NaN if out of
        reach."""
        return inverse_kinematics(self, _as_point(pose), self.working_mode)

    def actuators_within_limits(self, values) -> np.ndarray:
        """Whether each motor angle (radians) lies in its range (``q1_limits``,
        ``q2_limits``; a free motor: every finite angle); bool ndarray (2,)."""
        q = np.asarray(values, dtype=np.float64)
        return np.array([bool(in_angle_range(q[0], self.q1_limits)),
                         bool(in_angle_range(q[1], self.q2_limits))])

    def fk(self, values) -> Solutions:
        """Both assembly modes of motor angles (q1, q2) (0, 1 or 2 handle points), each with
        its det J; the design's assembly mode first."""
        q = np.asarray(values, dtype=np.float64)
        if q.shape != (2,) or not np.all(np.isfinite(q)):
            raise ValueError(f"motor angles must be 2 finite values; got {q.tolist()}")
        pts = forward_kinematics(self, q)
        keep = np.all(np.isfinite(pts), axis=-1)
        pts = pts[keep]
        if self.assembly_mode == "-":
            pts = pts[::-1]
        det = np.array([manipulability(self, p, q) for p in pts]).reshape(-1)
        return Solutions(pts.reshape(-1, 2), det)

    def ik_batch(self, poses) -> np.ndarray:
        """:meth:`ik` of many points (m, 2) at once (the same function, vectorized)."""
        p = np.asarray(poses, dtype=np.float64).reshape(-1, 2)
        return inverse_kinematics(self, p, self.working_mode)

    def fk_batch(self, values) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`fk` of many rows of motor angles (m, 2), vectorized (the same values to
        rounding): ``(points (m, 2, 2), det_j (m, 2), count (m,))``, the design's assembly
        mode first, NaN beyond ``count``."""
        q = np.asarray(values, dtype=np.float64).reshape(-1, 2)
        if not np.all(np.isfinite(q)):
            bad = q[int(np.argmax(~np.all(np.isfinite(q), axis=1)))]
            raise ValueError(f"motor angles must be 2 finite values; got {bad.tolist()}")
        pts = forward_kinematics(self, q)
        if self.assembly_mode == "-":
            pts = pts[:, ::-1]
        keep = np.all(np.isfinite(pts), axis=-1)
        order = np.argsort(~keep, axis=1, kind="stable")  # the assembled points first
        pts = np.take_along_axis(pts, order[..., None], axis=1)
        count = keep.sum(axis=1).astype(np.int64)
        with np.errstate(invalid="ignore", divide="ignore"):
            det = manipulability(self, pts, q[:, None, :])
        beyond = np.arange(2)[None, :] >= count[:, None]
        pts[beyond] = np.nan
        det[beyond] = np.nan
        return pts, det, count

    def solution_modes(self, values, pose) -> dict[str, str]:
        """The working and assembly modes of the handle point ``pose`` at motor angles
        ``values`` (for the command line's FK output)."""
        p = _as_point(np.asarray(pose, dtype=np.float64)[:2])
        a, b = implicit_jacobians(self, p, np.asarray(values, dtype=np.float64))
        w = "".join("+" if b[i, i] > 0 else "-" for i in range(2))
        return {"working_mode": w, "assembly_mode": "+" if np.linalg.det(a) > 0 else "-"}

    def track_pose(self, values, previous_pose) -> tuple[np.ndarray, int]:
        """The handle point of motor angles nearest ``previous_pose``; status 1 (and the
        previous pose) where the legs cannot be assembled."""
        sol = self.fk(values)
        prev = _as_point(np.asarray(previous_pose, dtype=np.float64)[:2])
        if len(sol) == 0:
            return prev.copy(), 1
        k = int(np.argmin(np.linalg.norm(sol.poses - prev, axis=1)))
        return sol.poses[k], 0

    def jacobian_at(self, pose) -> np.ndarray:
        """J = dx/dq = A^-1 B at the point (x, y), in the design's working mode."""
        p = _as_point(pose)
        return jacobian(self, p, self._q(p))

    def det_j_at(self, pose) -> float:
        """det J = det B / det A at the point (x, y), in the design's working mode."""
        p = _as_point(pose)
        return float(manipulability(self, p, self._q(p)))

    def manipulability_at(self, pose) -> float:
        """The mapped manipulability omega = det A b1 b2 / (L1 L2)^2 (:func:`omega`) at the
        point (x, y), in the design's working mode."""
        p = _as_point(pose)
        return float(omega(self, p, self._q(p)))

    def _checked_jacobian(self, pose) -> np.ndarray:
        p = _as_point(pose)
        q = self._q(p)
        a, b = implicit_jacobians(self, p, q)
        det_a, det_b = float(np.linalg.det(a)), float(np.linalg.det(b))
        scale = (self.L1 * self.L2) * max(self.l1, self.l2, self.L1, self.L2) ** 2
        if not abs(det_b) > 1e-12 * scale:
            raise SingularPoseError(
                f"point ({p[0]:g}, {p[1]:g}) is a type-1 singularity (det B = {det_b:.3g}: a leg"
                " is straight or folded): the torques cannot balance every handle force there")
        if not abs(det_a) > 1e-12 * self.L1 * self.L2:
            raise SingularPoseError(
                f"point ({p[0]:g}, {p[1]:g}) is a type-2 singularity (det A = {det_a:.3g}: the"
                " distal links are aligned)")
        return np.linalg.solve(a, b)

    def wrench_from_forces(self, pose, forces) -> np.ndarray:
        """The handle force ``f = J^-T tau`` that motor torques ``tau`` hold in balance."""
        j = self._checked_jacobian(pose)
        tau = np.asarray(forces, dtype=np.float64)
        if tau.shape != (2,):
            raise ValueError(f"torques must have shape (2,); got shape {tau.shape}")
        return np.linalg.solve(j.T, tau)

    def forces_for_wrench(self, pose, wrench) -> np.ndarray:
        """The motor torques ``tau = J^T f`` that render the handle force ``f = (fx, fy)``."""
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

    def effort_matrices_at(self, poses) -> np.ndarray:
        """:meth:`effort_matrix_at` at each point (N, 2), vectorized: (N, 2, 2), NaN out of
        reach, bit for bit as pose by pose (where a batch holds an exactly singular A, which
        ``jacobian_at`` refuses, pose by pose)."""
        p = np.asarray(poses, dtype=np.float64).reshape(-1, 2)
        q = inverse_kinematics(self, p, self.working_mode)
        ok = np.all(np.isfinite(q), axis=-1)  # _q's test of reach
        out = np.full((len(p), 2, 2), np.nan)
        try:
            out[ok] = transposed_columns(jacobian(self, p[ok], q[ok]))
        except np.linalg.LinAlgError:
            return effort_matrices_by_pose(self, p)
        return out


def _degrees(a: float) -> float:
    """Radians to degrees, rounded to 12 digits (30.0, not 29.999999999999996)."""
    return round(math.degrees(a), 12)


def _elbows(bar: FiveBar, q) -> np.ndarray:
    """Elbows A1, A2 of motor angles q (..., 2) -> (..., 2, 2)."""
    q = pairs("q", q, "(q1, q2)")
    a1 = np.stack([bar.l1 * np.cos(q[..., 0]), bar.l1 * np.sin(q[..., 0])], axis=-1)
    a2 = np.stack([bar.d + bar.l2 * np.cos(q[..., 1]), bar.l2 * np.sin(q[..., 1])], axis=-1)
    return np.stack([a1, a2], axis=-2)


def inverse_kinematics(bar: FiveBar, point, working_mode: str | None = None) -> np.ndarray:
    """Motor angles (..., 2) placing the handle at ``point`` (..., 2) in ``working_mode``
    (default: the design's); NaN where a leg cannot reach. Angles in (-pi, pi]."""
    _require(bar, "inverse_kinematics")
    mode = bar.working_mode if working_mode is None else working_mode
    if mode not in WORKING_MODES:
        raise ConfigError("working_mode", mode,
                          f"must be one of {', '.join(map(repr, WORKING_MODES))}")
    s = _signs(mode)
    p = pairs("point", point)
    out = []
    for ox, lp, ld, si in ((0.0, bar.l1, bar.L1, s[0]), (bar.d, bar.l2, bar.L2, s[1])):
        px, py = p[..., 0] - ox, p[..., 1]
        r = np.hypot(px, py)
        with np.errstate(invalid="ignore", divide="ignore"):
            c = (lp * lp + r * r - ld * ld) / (2.0 * lp * r)
            gamma = np.arccos(c)  # NaN out of reach
        # b_i = l r sin(beta - q): working mode s puts the elbow at q = beta - s gamma
        q = np.arctan2(py, px) - si * gamma
        out.append(np.arctan2(np.sin(q), np.cos(q)))
    return np.stack(out, axis=-1)


def forward_kinematics(bar: FiveBar, q) -> np.ndarray:
    """Both handle points of motor angles ``q`` (..., 2) -> (..., 2, 2): index 0 with det A > 0
    (assembly mode "+"), 1 with det A < 0; NaN where the legs cannot be assembled."""
    _require(bar, "forward_kinematics")
    e = _elbows(bar, q)
    a1, a2 = e[..., 0, :], e[..., 1, :]
    v = a2 - a1
    dist = np.hypot(v[..., 0], v[..., 1])
    with np.errstate(invalid="ignore", divide="ignore"):
        along = (bar.L1**2 - bar.L2**2 + dist**2) / (2.0 * dist)
        h = np.sqrt(bar.L1**2 - along**2)  # NaN where the circles do not meet
        ux, uy = v[..., 0] / dist, v[..., 1] / dist
    mid = a1 + along[..., None] * np.stack([ux, uy], axis=-1)
    normal = np.stack([-uy, ux], axis=-1)
    # det A = (P - A1) x (P - A2) = (A2 - A1) x (P - A1) ... > 0 with P on the left of A1->A2
    plus = mid + h[..., None] * normal
    minus = mid - h[..., None] * normal
    return np.stack([plus, minus], axis=-2)


def implicit_jacobians(bar: FiveBar, point, q) -> tuple[np.ndarray, np.ndarray]:
    """A and B of the implicit model ``A xdot = B qdot`` at handle ``point`` (..., 2) and motor
    angles ``q`` (..., 2): each ndarray of shape (..., 2, 2), B diagonal."""
    _require(bar, "implicit_jacobians")
    p = pairs("point", point)
    e = _elbows(bar, q)
    o = np.array([[0.0, 0.0], [bar.d, 0.0]])
    u = p[..., None, :] - e  # u_i = P - A_i
    b = _cross(e - o, u)  # b_i = (A_i - O_i) x (P - A_i)
    bm = np.zeros((*b.shape[:-1], 2, 2))
    bm[..., 0, 0] = b[..., 0]
    bm[..., 1, 1] = b[..., 1]
    return u, bm


def jacobian(bar: FiveBar, point, q) -> np.ndarray:
    """J = dx/dq = A^-1 B (..., 2, 2) at handle ``point`` and motor angles ``q``."""
    _require(bar, "jacobian")
    a, b = implicit_jacobians(bar, point, q)
    return np.linalg.solve(a, b)


def manipulability(bar: FiveBar, point, q) -> np.ndarray:
    """det J = det B / det A at handle ``point`` (..., 2) and motor angles ``q`` (..., 2):
    infinite at a type-2 singularity (not what the maps use: :func:`omega`)."""
    _require(bar, "manipulability")
    a, b = implicit_jacobians(bar, point, q)
    with np.errstate(divide="ignore", invalid="ignore"):
        return b[..., 0, 0] * b[..., 1, 1] / _cross(a[..., 0, :], a[..., 1, :])


def omega(bar: FiveBar, point, q) -> np.ndarray:
    """The mapped manipulability ``omega = det A b1 b2 / (L1 L2)^2`` at handle ``point``
    (..., 2) and motor angles ``q`` (..., 2): det J times the squared transmission
    ``(det A / (L1 L2))^2``, 0 at both singularity types (method.md §2.11)."""
    _require(bar, "omega")
    a, b = implicit_jacobians(bar, point, q)
    return (_cross(a[..., 0, :], a[..., 1, :]) * b[..., 0, 0] * b[..., 1, 1]
            / (bar.L1 * bar.L2) ** 2)


def _wrench_reference(mech, poses, options, usable=None):
    """The ``wrench`` layer's NumPy reference: the generic
    :func:`samm.mechanisms.statics.wrench_layer_reference`."""
    from ..statics import wrench_layer_reference

    return wrench_layer_reference(mech, poses, options, usable)
