"""The planar 3-RRR parallel mechanism: three motors on the base, three RR legs, one moving
triangular plate (3 DOF), in general geometry, with the symmetric design as a shortcut.

Frame and conventions. The base joints (the motors' axes) are ``A_1, A_2, A_3`` (key
``base_joints = [[x, y], [x, y], [x, y]]``); the plate joints are ``c_1, c_2, c_3`` in the
plate frame (key ``plate_joints``; not collinear), whose origin is the handle P: the pose is
``(x, y, phi)`` of P and the plate frame's angle phi (counterclockwise, radians in the Python
API, degrees in files), and ``C_i = P + R(phi) c_i``. The motor angles ``q_i`` are measured
counterclockwise from +x; the proximal links ``l1_i`` end at the elbows
``B_i = A_i + l1_i u(q_i)`` (``u(t) = (cos t, sin t)``), the distal links join them to the plate
joints, ``|C_i - B_i| = l2_i``; ``l1`` and ``l2`` are one number (every leg) or three (one per
leg). The symmetric design is the shortcut ``base_radius = R_b``, ``plate_radius = R_p``:
``A_i = R_b u(a_i)``, ``c_i = R_p u(a_i)`` with ``a = (210, 330, 90)`` degrees (A_1 lower left,
A_2 lower right, A_3 on top; the plate equilateral of circumradius R_p with the handle at its
centroid, the 3-RPR's plate of the thesis [1]_); a design given by these keys only is the
symmetric form of :class:`Rrr3` (design variables ``base_radius``, ``plate_radius``, ``l1``,
``l2``), any other the general form (design variables ``a1_x ... a3_y``, ``c1_x ... c3_y``,
``l1``, ``l2`` and the ``"placement"`` design space, :mod:`samm.mechanisms.rrr3.space`). Both
give the kernels the same general parameters (bit for bit for the same geometry).

Implicit model. Differentiating the closures ``|C_i - B_i|^2 = l2^2`` gives ``A xdot = B qdot``
with ``w_i = C_i - B_i``, ``o_i = C_i - P`` and the planar cross product ``x``::

    row i of A = (w_ix, w_iy, o_i x w_i)          B = diag(b_i),  b_i = (B_i - A_i) x w_i

``det B = 0`` (a leg straight or folded) is a type-1 (serial) singularity, where the plate
loses a direction of motion; ``det A = 0`` (the three distal links' lines concurrent or
parallel) a type-2 (parallel) singularity, where the motors lose control of the plate [2]_.
Away from both, ``J = dx/dq = A^-1 B`` (columns per radian; its phi row is dimensionless) and
``det J = det B / det A`` (a length², per rad³; :meth:`Rrr3.det_j_at`): 0 at a type-1
singularity, infinite at a type-2 one. The maps use the manipulability (method.md §2.11,
:func:`omega`)::

    omega = det Â det B̂ = det A b_1 b_2 b_3 / (l1_1 l1_2 l1_3 (l2_1 l2_2 l2_3)^2)

(``l1^3 l2^6`` with equal legs; row i of A and B divided by l2_i, so that Â's rows are
``(ŵ_i, o_i x ŵ_i)`` with unit distal directions ŵ_i, and B̂'s by l1_i too,
``B̂_ii = b_i / (l1_i l2_i) = sin`` of the elbow angle between the proximal and the distal
link): a length, the thesis's det J of the 3-RPR the
motors leave when they are held (legs l2 from the elbows) times the product of the elbow
sines, 0 at both singularity types, with the sign of det J. Statics: ``tau = J^T w`` for a
handle wrench ``w = (f_x, f_y, m)``, m about P.

Modes. Each leg reaches its plate joint with the elbow on either side of the line A_i C_i: the
*working mode* is the triple of signs of ``(b_1, b_2, b_3)``, written ``"+++"`` (the default),
``"+-+"``, ... (2³ = 8 of them). For given motor angles the plate can be assembled in up to six
ways (the elbows fixed, it is a 3-RPR with legs l2 [3]_); the *assembly mode* the maps use is
``sign det A`` (default ``"-"``: the home pose's in working mode ``"+++"``; the mirror image
``"---"`` / ``"+"`` is the same device reflected). A design uses one working and one assembly
mode: the maps count a pose usable only where its legs reach in that working mode, with
``sa det A >= min_transmission l2_1 l2_2 l2_3 rho`` (the type-2 margin, dimensionless: det A
with unit distal directions and the moment column in units of ``rho = max_i |c_i|``, R_p for
the symmetric plate, at most 2 sqrt(2) by Hadamard's bound), and the workspace threshold T
on ``|omega|`` keeps them away from both singularity types. Motor limits (optional, off by
default): each motor's angle range ``q1_limits``, ``q2_limits``, ``q3_limits`` (radians here,
degrees in a study file; read modulo a full turn, so a range may cross +-180 degrees, as the
five-bar's); the maps then count a pose only where every motor angle lies in its range.

Isotropy (a closed form, samm's own derivation; tests/test_planar3_isotropy.py). For the
symmetric design, with the plate's centre at the base's centre and every leg in one working
mode the design is symmetric under a turn of 120 degrees, and ``1/kappa`` of the Jacobian
with its rotation part scaled by L is ``min(rho, 1/rho)``, ``rho = L / (sqrt(2) d)``, d the
distance from P to a distal link's line: kappa = 1 at ``L = sqrt(2) d``, the best
characteristic length of that pose
(:func:`samm.analysis.dexterity.best_characteristic_length`, ``samm conditioning``).

Forward kinematics: with the motors held the plate hangs from the elbows by the distal links,
a 3-RPR with base joints B_i and legs l2_i (:mod:`samm.mechanisms.rpr3.hanging`); its plate is
this plate (its angle turned by delta, the angle of c_2 - c_1: :mod:`._kernels`). So every
published 3-RPR forward-kinematics example is a 3-RRR example (tests/test_rrr3_general.py).

Design variables: the symmetric form's ``base_radius``, ``plate_radius``, ``l1``, ``l2`` (the
generic ``"grid"`` design space), the general form's base and plate joints and common lengths
(a design whose legs differ has NaN in the ``l1`` or ``l2`` column; ``"grid"`` or
``"placement"``). The functions below check that they are given an :class:`Rrr3`
(:class:`~samm.errors.MechanismTypeError` otherwise).

References
----------
.. [1] W. K. Harris, "Optimal Design of a Planar 3-RPR Haptic Interface Based on
   Manipulability", MSc thesis, Brigham Young University, 2010.
.. [2] C. Gosselin and J. Angeles, "Singularity analysis of closed-loop kinematic chains",
   IEEE Transactions on Robotics and Automation 6(3), 281-290, 1990.
.. [3] C. Gosselin, J. Sefrioui and M. J. Richard, "Solutions polynomiales au problème de la
   cinématique directe des manipulateurs parallèles plans à trois degrés de liberté",
   Mechanism and Machine Theory 27(2), 107-119, 1992.

Examples
--------
>>> mech = Rrr3(base_radius=1.0, plate_radius=0.3, l1=0.6, l2=0.6)
>>> general = Rrr3(base_joints=mech.base_xy, plate_joints=mech.plate_xy, l1=0.6, l2=0.6)
>>> bool(np.array_equal(general.params, mech.params))
True
>>> q = mech.ik([0.05, 0.02, 0.1])
>>> sol = mech.fk(q)
>>> bool(np.any(np.all(np.abs(sol.poses - [0.05, 0.02, 0.1]) < 1e-9, axis=1)))
True
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from itertools import product
from typing import ClassVar

import numpy as np

from ..._checks import finite_number, positive_number
from ..._lazy import lazy_module
from ..._units import tidy_degrees
from ...errors import ConfigError, SingularPoseError, UnreachablePoseError
from .._ids import RRR3
from .._planar.efforts import effort_layer
from .._planar.limits import angle_pair, in_angle_range, motor_limits
from ..base import (
    ANGLE,
    LENGTH,
    Actuator,
    Coordinate,
    Drawing,
    MechanismBase,
    Solutions,
    _path,  # the design variables' path into a table value
    require_instance,
)
from ..statics import effort_matrices_by_pose, transposed_columns
from . import _params as _p
from . import space as _space
from ._inputs import circle_points, flat, leg_lengths, symmetric_call, three_points

_k = lazy_module("._kernels", __package__)  # the compiled kernels, imported on first call

__all__ = ["ASSEMBLY_MODES", "WORKING_MODES", "BatchSolutions", "Rrr3", "base_joints",
           "elbows", "forward_kinematics", "forward_kinematics_batch", "implicit_jacobians",
           "inverse_condition_number", "inverse_kinematics", "jacobian", "manipulability",
           "omega", "plate_joints", "solution_modes", "track"]

WORKING_MODES = tuple("".join(s) for s in product("+-", repeat=3))
ASSEMBLY_MODES = ("+", "-")
ANGLES = (math.radians(210.0), math.radians(330.0), math.radians(90.0))
_LIMIT_KEYS = ("q1_limits", "q2_limits", "q3_limits")
_GEOMETRY_KEYS = ("base_radius", "plate_radius", "base_joints", "plate_joints")
_KEYS = ("type", "base_radius", "plate_radius", "base_joints", "plate_joints", "l1", "l2",
         "working_mode", "assembly_mode", "min_transmission", *_LIMIT_KEYS)


def _require(mech, what: str) -> None:
    require_instance(mech, Rrr3, what, "a 3-RRR design (samm.mechanisms.rrr3.Rrr3)")


def _signs(mode: str) -> np.ndarray:
    return np.array([1.0 if c == "+" else -1.0 for c in mode])


def _check_mode(mode: str) -> str:
    if mode not in WORKING_MODES:
        raise ConfigError("working_mode", mode,
                          f"must be one of {', '.join(map(repr, WORKING_MODES))}")
    return mode


def _as_poses(pose, name="pose") -> np.ndarray:
    arr = np.asarray(pose, dtype=np.float64)
    if arr.ndim == 0 or arr.shape[-1] != 3:
        raise ValueError(f"{name} must have shape (..., 3) as (x, y, phi); got shape {arr.shape}")
    return arr


def _cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _mode_text(signs) -> str:
    return "".join("+" if s > 0 else "-" for s in signs)


@dataclass(frozen=True, kw_only=True, repr=False)  # MechanismBase.__repr__: degrees
class Rrr3(MechanismBase):
    """Geometry of one planar 3-RRR (frame and modes: see the module docstring).

    Two forms of one class: ``Rrr3(base_radius=..., plate_radius=..., l1=..., l2=...)`` with
    numbers only is the symmetric design (the call returns the symmetric form, whose design
    variables are ``base_radius``, ``plate_radius``, ``l1``, ``l2``); a call with
    ``base_joints`` or ``plate_joints``, or a length given per leg, is the general form (design
    variables ``a1_x ... a3_y``, ``c1_x ... c3_y``, ``l1``, ``l2``: :mod:`.space`). Both are
    :class:`Rrr3`; the kernels see the general geometry only, the symmetric keys expanded
    (``A_i = R_b u(a_i)``, ``c_i = R_p u(a_i)``).

    Parameters
    ----------
    base_joints : [[x, y], [x, y], [x, y]], optional
        The motors' axes A_1, A_2, A_3.
    plate_joints : [[x, y], [x, y], [x, y]], optional
        The plate joints c_1, c_2, c_3 in the plate frame (the handle P at its origin; not
        collinear).
    base_radius : float, optional
        R_b (> 0): the shortcut ``A_i = R_b u(a_i)``; with ``base_joints`` too, the two must
        agree exactly.
    plate_radius : float, optional
        R_p (> 0): the shortcut ``c_i = R_p u(a_i)``; with ``plate_joints``, as above.
    l1, l2 : float or three floats
        Proximal (motor to elbow) and distal (elbow to plate) links (> 0), one for every leg or
        one per leg.
    working_mode : str, default "+++"
        The signs of (b_1, b_2, b_3), each leg's elbow side (one of :data:`WORKING_MODES`).
    assembly_mode : {"+", "-"}, default "-"
        The sign of det A ("-" is the symmetric plate's home pose, (0, 0, 0), in working mode
        "+++").
    min_transmission : float, default 0.1
        The type-2 margin (module docstring), in [0, 1).
    q1_limits, q2_limits, q3_limits : (float, float) or None, default None
        Each motor's angle range [lo, hi] in radians (lo < hi, at most a full turn), read modulo
        a full turn; None: the motor is free.

    Raises
    ------
    ConfigError
        Naming the key and value.
    """

    base_radius: float | None = None
    plate_radius: float | None = None
    l1: float | tuple[float, float, float] | None = None
    l2: float | tuple[float, float, float] | None = None
    base_joints: tuple[tuple[float, float], ...] | None = None
    plate_joints: tuple[tuple[float, float], ...] | None = None
    working_mode: str = "+++"
    assembly_mode: str = "-"
    min_transmission: float = 0.1
    q1_limits: tuple[float, float] | None = None
    q2_limits: tuple[float, float] | None = None
    q3_limits: tuple[float, float] | None = None
    type: str = field(default="rrr3", init=False, repr=False)
    det_j_length_power: ClassVar[int] = 1
    """omega = det A b_1 b_2 b_3 / (l1_1 l1_2 l1_3 (l2_1 l2_2 l2_3)^2) is a length, like the
    3-RPR's (det J = det B / det A, :meth:`det_j_at`, is a length² per rad³)."""
    manipulability_doc: ClassVar[str] = (
        "omega = det Â det B̂ = det A b1 b2 b3 / (l1^3 l2^6) (length; per-leg products l1_1 l1_2"
        " l1_3 (l2_1 l2_2 l2_3)^2 in general): the det J of the 3-RPR left when the motors are"
        " held, times the product of the elbow sines; 0 at both singularity types, its sign"
        " det J's")
    capabilities: ClassVar[frozenset[str]] = frozenset({
        "ik", "limits", "fk", "tracking", "jacobian", "statics", "modes", "characteristic_length"})

    variables = _space.GENERAL_VARIABLES
    table_keys = _space.TABLE_KEYS
    key_groups = _space.GENERAL_GROUPS
    spaces = (_space.PLACEMENT_SPACE,)
    default_space = "grid"
    pose = (Coordinate("x", LENGTH), Coordinate("y", LENGTH), Coordinate("phi", ANGLE))
    actuators = (Actuator("q1", "revolute"), Actuator("q2", "revolute"),
                 Actuator("q3", "revolute"))
    wrench = (Coordinate("fx", "force"), Coordinate("fy", "force"), Coordinate("m", "moment"))
    jacobian_doc = "xdot = J qdot, J = A^-1 B; columns per radian"
    jacobian_units = "columns: d(x, y, phi)/dq_i per radian (x, y: length; phi: radian)"
    # the repr: Rrr3(...) for either form, the geometry keys the design was not given left out
    repr_omit_none = _GEOMETRY_KEYS
    repr_name = "Rrr3"

    def __new__(cls, *args, **kwargs):
        """The symmetric form for a call with the symmetric keys only (class docstring), the
        general form otherwise; no keywords (pickle, copy): the class asked for."""
        if kwargs and cls is Rrr3 and symmetric_call(kwargs):
            cls = _SymmetricRrr3
        elif kwargs and cls is _SymmetricRrr3 and not symmetric_call(kwargs):
            obj = object.__new__(Rrr3)  # not an instance of cls: __init__ by hand
            obj.__init__(*args, **kwargs)
            return obj
        return object.__new__(cls)

    def __post_init__(self):
        for key in ("base_radius", "plate_radius"):
            if getattr(self, key) is not None:
                object.__setattr__(self, key, positive_number(key, getattr(self, key)))
        for key in ("l1", "l2"):
            object.__setattr__(self, key, leg_lengths(key, getattr(self, key)))
        geometry = {}
        for key, radius in (("base_joints", "base_radius"), ("plate_joints", "plate_radius")):
            pts = getattr(self, key)
            r = getattr(self, radius)
            if pts is not None:
                pts = three_points(key, pts)
                object.__setattr__(self, key, pts)
                if r is not None and pts != circle_points(r):
                    raise ConfigError(key, [list(p) for p in pts],
                                      f"disagrees with {radius} = {r:g} (give one of the two)")
            elif r is not None:
                pts = circle_points(r)
            else:
                raise ConfigError(key, None, f"is required (or its shortcut {radius})")
            geometry[key] = pts
        if flat(geometry["plate_joints"]):
            raise ConfigError("plate_joints", [list(p) for p in geometry["plate_joints"]],
                              "must not be collinear (a flat plate)")
        object.__setattr__(self, "_base_xy", geometry["base_joints"])
        object.__setattr__(self, "_plate_xy", geometry["plate_joints"])
        _check_mode(self.working_mode)
        if self.assembly_mode not in ASSEMBLY_MODES:
            raise ConfigError("assembly_mode", self.assembly_mode, 'must be "+" or "-"')
        t = finite_number("min_transmission", self.min_transmission)
        if not 0.0 <= t < 1.0:
            raise ConfigError("min_transmission", self.min_transmission, "must lie in [0, 1)")
        object.__setattr__(self, "min_transmission", t)
        for key in _LIMIT_KEYS:
            object.__setattr__(self, key, motor_limits(key, getattr(self, key)))

    # -- the general geometry -------------------------------------------------------------
    @property
    def base_xy(self) -> tuple[tuple[float, float], ...]:
        """The base joints A_i (the motors' axes), expanded from ``base_radius`` if need be."""
        return self._base_xy

    @property
    def plate_xy(self) -> tuple[tuple[float, float], ...]:
        """The plate joints c_i in the plate frame, expanded from ``plate_radius`` if need be."""
        return self._plate_xy

    @property
    def l1_legs(self) -> tuple[float, float, float]:
        """Each leg's proximal length l1_i."""
        return self.l1 if isinstance(self.l1, tuple) else (self.l1,) * 3

    @property
    def l2_legs(self) -> tuple[float, float, float]:
        """Each leg's distal length l2_i."""
        return self.l2 if isinstance(self.l2, tuple) else (self.l2,) * 3

    @property
    def plate_rho(self) -> float:
        """rho = max_i |c_i| (R_p for the symmetric plate; the kernels' ``plate_rho``)."""
        return max(math.hypot(x, y) for x, y in self.plate_xy)

    @property
    def _l2_product(self) -> float:
        a, b, c = self.l2_legs
        return a * b * c

    @property
    def _omega_scale(self) -> float:
        """l1_1 l1_2 l1_3 (l2_1 l2_2 l2_3)^2 (l1^3 l2^6 with equal legs)."""
        a, b, c = self.l1_legs
        p2 = self._l2_product
        return (a * b * c) * (p2 * p2)

    # -- study-file form ------------------------------------------------------------------
    @classmethod
    def from_table(cls, table: Mapping[str, object]) -> Rrr3:
        """Build a design from a ``[mechanism]`` table with ``type = "rrr3"`` (either form)."""
        for key in table:
            if key not in _KEYS:
                raise ConfigError(key, table[key], f"unknown key (known keys: {', '.join(_KEYS)})")
        if table.get("type", "rrr3") != "rrr3":
            raise ConfigError("type", table["type"], 'must be "rrr3"')
        kwargs = {k: v for k, v in table.items() if k != "type"}
        for key in _LIMIT_KEYS:  # degrees in the table
            if key in kwargs:
                lo, hi = angle_pair(key, kwargs[key])
                kwargs[key] = (math.radians(lo), math.radians(hi))
        return Rrr3(**kwargs)

    def _table_tail(self) -> dict[str, object]:
        table = {"working_mode": self.working_mode, "assembly_mode": self.assembly_mode,
                 "min_transmission": self.min_transmission}
        for key in _LIMIT_KEYS:  # only the limits that are set (a table has no None)
            value = getattr(self, key)
            if value is not None:
                table[key] = [tidy_degrees(value[0]), tidy_degrees(value[1])]
        return table

    def to_table(self) -> dict[str, object]:
        """The design as a ``[mechanism]`` table; inverse of :meth:`from_table`. The general
        form writes ``base_joints``, ``plate_joints`` and each length as one number when the
        three legs agree."""
        lengths = {}
        for key in ("l1", "l2"):
            legs = getattr(self, f"{key}_legs")
            lengths[key] = legs[0] if legs[0] == legs[1] == legs[2] else list(legs)
        return {"type": "rrr3", "base_joints": [list(p) for p in self.base_xy],
                "plate_joints": [list(p) for p in self.plate_xy], **lengths,
                **self._table_tail()}

    def variable_values(self) -> dict[str, float]:
        """This design's value of every design variable; NaN for a common length (``l1``,
        ``l2``) whose legs differ."""
        table = self.to_table()
        out = {}
        for v in self.variables:
            value = table[v.key]
            for i in _path(v.index):
                value = value[i]
            out[v.name] = math.nan if isinstance(value, list) else float(value)
        return out

    # -- kernel form ----------------------------------------------------------------------
    @cached_property
    def params(self) -> np.ndarray:
        """Kernel parameters (layout :data:`samm.mechanisms.rrr3._params.PARAMS`): the base
        joints, the plate joints, l1_i, l2_i, the modes and the margin, the motor limits (a
        free motor has (lo, width) = (0, 8): a width > 2 pi is never checked),
        ``motor_limited`` (1 when some motor has limits)."""
        s = _signs(self.working_mode)
        motors = []
        for key in _LIMIT_KEYS:
            lim = getattr(self, key)
            motors += [0.0, 8.0] if lim is None else [lim[0], lim[1] - lim[0]]
        limited = any(getattr(self, key) is not None for key in _LIMIT_KEYS)
        p = np.array([*(v for pt in self.base_xy for v in pt),
                      *(v for pt in self.plate_xy for v in pt), *self.l1_legs, *self.l2_legs,
                      *s, 1.0 if self.assembly_mode == "+" else -1.0, self.min_transmission,
                      *motors, 1.0 if limited else 0.0])
        p.flags.writeable = False
        return p

    @property
    def kernel_id(self) -> int:
        """Index of this mechanism's map kernels in :mod:`samm.mechanisms._dispatch`."""
        return RRR3

    def grid_center(self) -> tuple[float, float]:
        """The base frame's origin (``_kernels.map_grid``: the half-width covers every
        reachable handle position from there)."""
        return (0.0, 0.0)

    def grid_half_width(self) -> float:
        """The farthest side, from the origin, of the box every leg reaches
        (``_kernels.map_grid``: the intersection of the boxes of the discs about A_i of radius
        l1_i + l2_i + |c_i|)."""
        return float(_k.map_grid(self.params)[2])

    @classmethod
    def base_points(cls, params: np.ndarray) -> np.ndarray:
        """The base joints A_i of packed designs, (n, 3, 2)."""
        p = np.asarray(params, dtype=np.float64)
        return p[:, _p.A1X:_p.A1X + 6].reshape(-1, 3, 2).copy()

    # -- NumPy references of the map kernels ----------------------------------------------
    def _usable(self, poses) -> tuple[np.ndarray, np.ndarray]:
        """(usable, q) at poses (..., 3) in the design's modes (NumPy)."""
        x = _as_poses(poses)
        q = inverse_kinematics(self, x, self.working_mode)
        ok = np.all(np.isfinite(q), axis=-1)
        q0 = np.where(ok[..., None], q, 0.3)
        a, _ = implicit_jacobians(self, np.where(ok[..., None], x, 0.0), q0)
        det_a = np.linalg.det(a)
        sa = 1.0 if self.assembly_mode == "+" else -1.0
        ok &= (sa * det_a > 0) & (sa * det_a >= self.min_transmission * self._l2_product
                                  * self.plate_rho)
        ok &= np.all(self.actuators_within_limits(q0), axis=-1)
        return ok, q0

    def reachable_manipulability(self, poses) -> tuple[np.ndarray, np.ndarray]:
        """Plain NumPy pointwise kernel: (usable, omega) at poses (..., 3) (:func:`omega`)."""
        x = _as_poses(poses)
        ok, q = self._usable(x)
        w = omega(self, np.where(ok[..., None], x, 0.0), q)
        return ok, np.where(ok, w, 0.0)

    def pose_layer(self, name: str, poses, options: Mapping[str, object] | None = None
                   ) -> np.ndarray:
        """Plain NumPy per-pose value of map layer ``name`` at poses (..., 3) (NaN where not
        usable): the reference of the layer kernels. ``options``: ``characteristic_length``
        (``conditioning``), ``actuator_limit`` (``force``, ``torque``, ``wrench``; one number or one
        per motor), ``required_force`` and ``required_torque`` (``wrench``); None: the
        defaults."""
        x = _as_poses(poses)
        ok, q_all = self._usable(x)
        out = np.full(ok.shape, np.nan)
        x0, q = x[ok], q_all[ok]  # the usable poses only (no solve on a placeholder)
        if name == "det_j":  # omega = det Â det B̂: rows divided by l2_i, B̂'s by l1_i too
            a, b = implicit_jacobians(self, x0, q)
            l1, l2 = np.array(self.l1_legs), np.array(self.l2_legs)
            value = (np.linalg.det(a / l2[:, None])
                     * np.linalg.det(b / (l1 * l2)[:, None]))
        elif name == "conditioning":
            length = (options or {}).get("characteristic_length")
            value = inverse_condition_number(self, x0, q, length=length)
        elif name == "force":  # tau = J^T f: limit / max_i ||J[:2, i]||
            limit = (options or {}).get("actuator_limit") or 1.0
            j = jacobian(self, x0, q)
            with np.errstate(divide="ignore"):
                value = limit / np.max(np.linalg.norm(j[..., :2, :], axis=-2), axis=-1)
        elif name in ("torque", "wrench"):  # issue 15: tau = J^T w, efforts M = J^T
            value = effort_layer(np.swapaxes(jacobian(self, x0, q), -1, -2), name, options)
        else:
            raise ValueError(f"layer {name!r}: the 3-RRR has no such layer")
        out[ok] = value
        return out

    def drawing(self, pose) -> Drawing:
        """Motors, legs, plate and handle at ``pose`` (the design's working mode)."""
        x = _as_poses(pose).reshape(3)
        q = inverse_kinematics(self, x, self.working_mode)
        a = base_joints(self)
        b = elbows(self, q)
        c = plate_joints(self, x)
        links = [np.array([a[i], b[i]]) for i in range(3)] + [np.array([b[i], c[i]])
                                                               for i in range(3)]
        return Drawing(bases=a, links=links, body=c, handle=x[:2].copy(), label="legs and plate",
                       base_labels=("A1", "A2", "A3"))

    # -- design variables and descriptions ----------------------------------------------------
    @classmethod
    def invalid(cls, params: np.ndarray) -> np.ndarray:
        """Packed designs that are not a valid geometry (a length not positive, a flat
        plate)."""
        p = np.asarray(params, dtype=np.float64)
        c = p[:, _p.C1X:_p.C1X + 6]
        ux, uy = c[:, 2] - c[:, 0], c[:, 3] - c[:, 1]
        vx, vy = c[:, 4] - c[:, 0], c[:, 5] - c[:, 1]
        scale = np.maximum(np.max(np.abs(c), axis=1, initial=0.0), 1e-300)
        with np.errstate(invalid="ignore"):
            flat = ~(np.abs(ux * vy - uy * vx) > 1e-12 * scale * scale)
            return (super().invalid(p) | np.any(p[:, _p.L1A:_p.L2A + 3] <= 0, axis=1)
                    | flat)

    def describe(self, unit: str = "") -> str:
        """``A=((0, 0), (3, 0), (1, 2)), c=((...)), l=(0.6, 0.6) m, modes +++/+``."""
        u = f" {unit}" if unit else ""

        def pts(points):
            return "(" + ", ".join(f"({x:g}, {y:g})" for x, y in points) + ")"

        def legs(value):
            return f"{value:g}" if not isinstance(value, tuple) else \
                "[" + ", ".join(f"{v:g}" for v in value) + "]"

        return (f"A={pts(self.base_xy)}, c={pts(self.plate_xy)},"
                f" l=({legs(self.l1)}, {legs(self.l2)}){u}, modes {self.working_mode}/"
                f"{self.assembly_mode}")

    # -- kinematics ------------------------------------------------------------------------
    def _q(self, pose) -> np.ndarray:
        x = _as_poses(pose).reshape(3)
        q = inverse_kinematics(self, x, self.working_mode)
        if not np.all(np.isfinite(q)):
            raise UnreachablePoseError(
                f"pose ({x[0]:g}, {x[1]:g}, {math.degrees(x[2]):g} deg) is out of the 3-RRR's"
                " reach (leg i reaches |C_i - A_i| in [|l1_i - l2_i|, l1_i + l2_i])")
        return q

    def ik(self, pose) -> np.ndarray:
        """Motor angles (q1, q2, q3) of a pose in the design's working mode; NaN out of reach.
        Poses (..., 3) give angles (..., 3), each pose's as alone (the sheet's batch)."""
        return inverse_kinematics(self, _as_poses(pose), self.working_mode)

    def actuators_within_limits(self, values) -> np.ndarray:
        """Whether each motor angle of ``values`` (..., 3) lies in its range (modulo a full
        turn; every finite angle of a free motor): bool ndarray of the same shape."""
        q = np.asarray(values, dtype=np.float64)
        if q.ndim == 0 or q.shape[-1] != 3:
            raise ValueError(f"motor angles must have shape (..., 3); got shape {q.shape}")
        return np.stack([in_angle_range(q[..., i], getattr(self, key))
                         for i, key in enumerate(_LIMIT_KEYS)], axis=-1)

    def ik_batch(self, poses) -> np.ndarray:
        """:meth:`ik` of many poses (m, 3) at once (the same function, vectorized)."""
        return inverse_kinematics(self, _as_poses(poses).reshape(-1, 3), self.working_mode)

    def fk(self, values) -> Solutions:
        """Every assembly mode of motor angles (q1, q2, q3), sorted by phi, each with its
        det J; see :func:`forward_kinematics`."""
        return forward_kinematics(self, values)

    def fk_batch(self, values) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`fk` of many rows of motor angles (m, 3) in one compiled call; see
        :func:`forward_kinematics_batch`."""
        b = forward_kinematics_batch(self, values)
        return b.poses, b.det_j, b.count

    def solution_modes(self, values, pose) -> dict[str, str]:
        """The working and assembly modes of ``pose`` at motor angles ``values``."""
        return solution_modes(self, values, pose)

    def track_pose(self, values, previous_pose) -> tuple[np.ndarray, int]:
        """The pose of motor angles nearest ``previous_pose`` in its assembly mode; see
        :func:`track`."""
        return track(self, values, previous_pose)

    def default_characteristic_length(self) -> float:
        """The characteristic length the ``conditioning`` layer uses when none is given: the
        rms distance ``sqrt(mean_i |c_i|^2)`` from the handle to the plate joints (the 3-RPR's
        definition; R_p for the symmetric plate, to rounding), as the kernels compute it."""
        (ax, ay), (bx, by), (cx, cy) = self.plate_xy
        return math.sqrt((ax * ax + ay * ay + bx * bx + by * by + cx * cx + cy * cy) / 3.0)

    def jacobian_at(self, pose) -> np.ndarray:
        """J = dx/dq = A^-1 B at a pose, in the design's working mode."""
        x = _as_poses(pose).reshape(3)
        a, b = implicit_jacobians(self, x, self._q(x))
        self._check_type2(x, a)
        return np.linalg.solve(a, b)

    def det_j_at(self, pose) -> float:
        """det J = det B / det A at a pose, in the design's working mode."""
        x = _as_poses(pose).reshape(3)
        return float(manipulability(self, x, self._q(x)))

    def manipulability_at(self, pose) -> float:
        """The mapped manipulability omega = det A b_1 b_2 b_3 / (l1^3 l2^6) (per-leg products
        in general, :func:`omega`)
        at a pose, in the design's working mode."""
        x = _as_poses(pose).reshape(3)
        return float(omega(self, x, self._q(x)))

    @property
    def _type2_tolerance(self) -> float:
        """|det A| at or below this is a type-2 singularity (:meth:`_check_type2`)."""
        return 1e-12 * self._l2_product * self.plate_rho

    def _check_type2(self, x, a) -> None:
        det_a = float(np.linalg.det(a))
        if not abs(det_a) > self._type2_tolerance:
            raise SingularPoseError(
                f"pose ({x[0]:g}, {x[1]:g}, {math.degrees(x[2]):g} deg) is a type-2 singularity"
                f" (det A = {det_a:.3g}: the distal links' lines meet in one point)")

    def wrench_from_forces(self, pose, forces) -> np.ndarray:
        """The handle wrench ``w = J^-T tau = A^T B^-1 tau`` that motor torques ``tau`` hold
        in balance."""
        x = _as_poses(pose).reshape(3)
        a, b = implicit_jacobians(self, x, self._q(x))
        tau = np.asarray(forces, dtype=np.float64)
        if tau.shape != (3,):
            raise ValueError(f"torques must have shape (3,); got shape {tau.shape}")
        bd = np.diag(b)
        if not np.all(np.abs(bd) > 1e-12 * np.array(self.l1_legs) * np.array(self.l2_legs)):
            raise SingularPoseError(
                f"pose ({x[0]:g}, {x[1]:g}, {math.degrees(x[2]):g} deg) is a type-1 singularity"
                " (det B = 0: a leg is straight or folded)")
        return a.T @ (tau / bd)

    def forces_for_wrench(self, pose, wrench) -> np.ndarray:
        """The motor torques ``tau = J^T w`` that render the handle wrench ``w = (fx, fy, m)``."""
        j = self.jacobian_at(pose)
        w = np.asarray(wrench, dtype=np.float64)
        if w.shape != (3,):
            raise ValueError(f"wrench must have shape (3,); got shape {w.shape}")
        return j.T @ w

    def effort_matrix_at(self, pose) -> np.ndarray:
        """``M = J^T`` (``tau = M w``) at a pose from one Jacobian: column k is
        ``forces_for_wrench(pose, e_k)`` bit for bit (used by
        :func:`samm.mechanisms.statics.effort_matrix`)."""
        return transposed_columns(self.jacobian_at(pose))

    def effort_matrices_at(self, poses) -> np.ndarray:
        """:meth:`effort_matrix_at` at each pose (N, 3), vectorized: (N, 3, 3), NaN out of
        reach or at a type-2 singularity (:meth:`jacobian_at`'s tests), bit for bit as pose by
        pose."""
        x = _as_poses(poses).reshape(-1, 3)
        q = inverse_kinematics(self, x, self.working_mode)
        ok = np.all(np.isfinite(q), axis=-1)  # _q's test of reach
        a, b = implicit_jacobians(self, x[ok], q[ok])
        regular = np.abs(np.linalg.det(a)) > self._type2_tolerance
        ok[ok] = regular  # _check_type2's test
        out = np.full((len(x), 3, 3), np.nan)
        try:
            out[ok] = transposed_columns(np.linalg.solve(a[regular], b[regular]))
        except np.linalg.LinAlgError:  # not met where det A passed its test; as jacobian_at
            return effort_matrices_by_pose(self, x)
        return out


# the symmetric form, the NumPy kinematics and the forward kinematics (every assembly mode,
# tracking, the NumPy reference) use Rrr3 above
from ._symmetric import _SymmetricRrr3  # noqa: E402
from .forward import (  # noqa: E402
    BatchSolutions,
    _forward_kinematics_reference,  # noqa: F401 (the tests use the reference)
    forward_kinematics,
    forward_kinematics_batch,
    track,
)
from .kinematics import (  # noqa: E402
    base_joints,
    elbows,
    implicit_jacobians,
    inverse_condition_number,
    inverse_kinematics,
    jacobian,
    manipulability,
    omega,
    plate_joints,
    solution_modes,
)
