"""The planar 3-PRR parallel mechanism: three sliders on rails, three distal links, one moving
triangular plate (3 DOF), in general geometry.

Frame and conventions. Rail i passes through its origin A_i (``base_joints``) with direction
``d_i = u(theta_i)`` (``u(t) = (cos t, sin t)``, ``rail_angles`` theta_i from +x). The actuated
slider is at ``B_i = A_i + rho_i d_i`` with the stroke ``rho_min <= rho_i <= rho_max`` (the
joint limits); a distal link l_i joins it to the plate joint ``C_i = P + R(phi) c_i``, c_i the
``plate_joints`` in the plate frame (the handle P at its origin). The symmetric form
(:class:`SymmetricPrr3`, the keys ``base_radius``, ``plate_radius``, ``rail_angle``, one ``l``)
is the shortcut ``A_i = R_b u(a_i)``, ``c_i = R_p u(a_i)``, ``theta_i = a_i + gamma`` with
``a = (210, 330, 90)`` degrees (gamma = 90 degrees: rails tangent to the base circle,
counterclockwise; the 3-RRR's plate, the thesis's: side sqrt(3) R_p, the handle P at its
centroid), expanded exactly (:mod:`samm.mechanisms.prr3._forms`). The pose is ``(x, y, phi)``,
radians in the Python API, degrees in files.

Implicit model. Differentiating ``|C_i - B_i|^2 = l_i^2`` gives ``A xdot = B qdot`` with
``w_i = C_i - B_i``, ``o_i = C_i - P``::

    row i of A = (w_ix, w_iy, o_i x w_i)          B = diag(b_i),  b_i = w_i . d_i

``det B = 0`` (a distal link perpendicular to its rail) is a type-1 singularity, ``det A = 0``
(the distal links' lines concurrent or parallel) a type-2 one. samm takes the 3-RPR's
convention for this mechanism with prismatic actuators: ``qdot = J xdot``, ``J = B^-1 A``, so
``det J = det A / det B`` (:meth:`Prr3.det_j_at`) is a length: 0 at a type-2 singularity,
infinite at a type-1 one. The maps use the manipulability (method.md §2.11, :func:`omega`)::

    omega = det Â det B̂ = det A b_1 b_2 b_3 / (l_1 l_2 l_3)^2

(row i of A and B divided by l_i: Â's rows ``(ŵ_i, o_i x ŵ_i)`` with unit distal
directions ŵ_i, ``B̂_ii = ŵ_i . d_i`` the cosine of the distal link to its rail): a length,
the thesis's det J of the 3-RPR the sliders leave when they are held, times the product of
those cosines; 0 at both singularity types (the workspace threshold T keeps the maps away from
both), with the sign of det J. The maps also keep the type-1 margin ``|b_i| >=
min_transmission l_i`` (the distal link at least acos(min_transmission) from perpendicular to
its rail). Statics: ``w = J^T tau`` (the 3-RPR's), ``tau = J^-T w`` for a handle wrench
``w = (f_x, f_y, m)``.

Modes. Each slider reaches its plate joint on either side along its rail: the *working mode*
is the signs of ``(b_1, b_2, b_3)`` (8 of them, ``"+++"`` the default: every plate joint ahead
of its slider along the rail); the *assembly mode* is ``sign det A``; with the sliders given
the plate hangs from them like a 3-RPR with legs l, so forward kinematics has up to six
solutions (the 3-RPR's polynomial).

Isotropy: as for the 3-RRR (:mod:`samm.mechanisms.rrr3`), at the symmetric pose (P at the
base's centre, one working mode for every leg) kappa = 1 at ``L = sqrt(2) d``, d the distance
from P to a distal link's line.

Design variables: the symmetric form's ``base_radius``, ``plate_radius``, ``l``,
``rail_angle``, ``rho_min``, ``rho_max`` (the generic ``"grid"`` space); the general form's
``a1_x`` .. ``a3_y``, ``theta1`` .. ``theta3``, ``c1_x`` .. ``c3_y``, ``l`` (every leg; NaN for
a design whose legs differ), ``rho_min``, ``rho_max`` (also ``space = "placement"``,
:mod:`samm.mechanisms.prr3.space`). No published 3-PRR dimensions are reproduced here; the
published 3-RPR forward-kinematics examples are 3-PRR examples exactly (rails through the
3-RPR's base joints, sliders at rho = 0: tests/test_prr3_general.py).

Examples
--------
>>> mech = Prr3(base_radius=1.0, plate_radius=0.3, l=0.8)
>>> rho = mech.ik([0.05, 0.02, 0.1])
>>> sol = mech.fk(rho)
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
from .._ids import PRR3
from .._planar.efforts import effort_layer
from .._planar.shortcut import circle_points
from ..base import (
    ANGLE,
    LENGTH,
    Actuator,
    BatchSolutions,
    Coordinate,
    Drawing,
    MechanismBase,
    Solutions,
    require_instance,
)
from ..statics import unit_columns
from . import _forms as _f
from . import _params as _p
from .space import PLACEMENT_SPACE

_k = lazy_module("._kernels", __package__)  # the compiled kernels, imported on first call

__all__ = ["ASSEMBLY_MODES", "WORKING_MODES", "BatchSolutions", "Prr3", "SymmetricPrr3",
           "forward_kinematics",
           "forward_kinematics_batch", "implicit_jacobians", "inverse_condition_number",
           "inverse_kinematics", "jacobian", "manipulability", "omega", "plate_joints", "rails",
           "sliders", "solution_modes", "track"]

WORKING_MODES = tuple("".join(s) for s in product("+-", repeat=3))
ASSEMBLY_MODES = ("+", "-")
ANGLES = _f.ANGLES
_KEYS = ("type", "base_radius", "plate_radius", "l", "rail_angle", "rho_min", "rho_max",
         "working_mode", "assembly_mode", "min_transmission")


def _require(mech, what: str) -> None:
    require_instance(mech, Prr3, what, "a 3-PRR design (samm.mechanisms.prr3.Prr3)")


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


def _filled(j, ok):
    """J where ``ok``, the identity elsewhere (the unusable poses' placeholder, whose J may be
    singular: their values are masked out)."""
    return np.where(ok[..., None, None], j, np.eye(3))


def _cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _symmetric_call(kw) -> bool:
    """Whether a call names the symmetric keys only (the :class:`SymmetricPrr3` form)."""
    return (kw.get("base_radius") is not None and kw.get("plate_radius") is not None
            and all(kw.get(k) is None for k in ("base_joints", "rail_angles", "plate_joints"))
            and not isinstance(kw.get("l"), list | tuple | np.ndarray))


@dataclass(frozen=True, kw_only=True, repr=False)  # MechanismBase.__repr__: degrees
class Prr3(MechanismBase):
    """Geometry of one planar 3-PRR (frame and modes: see the module docstring).

    Two forms. The symmetric keys (``base_radius``, ``plate_radius``, ``rail_angle``, ``l``
    one number) give a :class:`SymmetricPrr3` (a subclass: its design variables are those
    keys); the general keys (``base_joints``, ``rail_angles``, ``plate_joints``, ``l`` one
    number or three) the general form. Mixed input is the general form with the shortcut
    expanded (:mod:`samm.mechanisms.prr3._forms`); a part given both ways (``base_radius`` and
    ``base_joints``) must agree exactly.

    Parameters
    ----------
    l : float or sequence of 3 floats
        The distal links l_i (> 0): one number for every leg, or three.
    base_radius : float, optional
        R_b: the rails' origins ``A_i = R_b u(a_i)``.
    plate_radius : float, optional
        R_p: the plate joints ``c_i = R_p u(a_i)``.
    rail_angle : float, optional
        gamma, radians: rail i's angle ``theta_i = a_i + gamma`` (default pi/2 when
        ``rail_angles`` is not given either).
    base_joints : 3 x 2 floats, optional
        The rails' origins A_i (slider position rho_i = 0 there).
    rail_angles : 3 floats, optional
        The rails' absolute directions theta_i, radians from +x (degrees in tables).
    plate_joints : 3 x 2 floats, optional
        The plate joints c_i in the plate frame (the handle P at its origin, phi the plate
        frame's angle: ``C_i = P + R(phi) c_i``); not collinear.
    rho_min, rho_max : float, optional
        The sliders' stroke along each rail from A_i, ``rho_min < rho_max``; default
        ``-R, R`` with R = ``base_radius``, or the largest distance of a rail's origin from
        their centroid.
    working_mode : str, default "+++"
    assembly_mode : {"+", "-"}, default "+"
    min_transmission : float, default 0.1
        The type-1 margin, in [0, 1): every ``|b_i| >= min_transmission l_i``.
    """

    l: float | tuple[float, float, float] | None = None  # noqa: E741
    base_radius: float | None = None
    plate_radius: float | None = None
    rail_angle: float | None = None
    base_joints: tuple | None = None
    rail_angles: tuple | None = None
    plate_joints: tuple | None = None
    rho_min: float | None = None
    rho_max: float | None = None
    working_mode: str = "+++"
    assembly_mode: str = "+"
    min_transmission: float = 0.1
    type: str = field(default="prr3", init=False, repr=False)
    _a: tuple = field(default=(), init=False, repr=False, compare=False)
    _theta: tuple = field(default=(), init=False, repr=False, compare=False)
    _c: tuple = field(default=(), init=False, repr=False, compare=False)
    _legs: tuple = field(default=(), init=False, repr=False, compare=False)
    det_j_length_power: ClassVar[int] = 1
    """omega = det A b_1 b_2 b_3 / (l_1 l_2 l_3)^2 is a length, like the 3-RPR's (as is det J
    = det A / det B)."""
    manipulability_doc: ClassVar[str] = (
        "omega = det Â det B̂ = det A b1 b2 b3 / (l1 l2 l3)^2 (length): the det J of the 3-RPR"
        " left when the sliders are held, times the product of the cosines of the distal links"
        " to their rails; 0 at both singularity types, its sign det J's")
    capabilities: ClassVar[frozenset[str]] = frozenset({
        "ik", "limits", "fk", "tracking", "jacobian", "statics", "modes", "characteristic_length"})

    variables = _f.GENERAL_VARIABLES
    table_keys = _f.TABLE_KEYS
    key_groups = _f.GENERAL_GROUPS
    spaces = (PLACEMENT_SPACE,)
    default_space = "grid"
    pose = (Coordinate("x", LENGTH), Coordinate("y", LENGTH), Coordinate("phi", ANGLE))
    # signed slider positions along the rails (any finite real), not leg lengths
    actuators = (Actuator("rho1", "prismatic", "signed"), Actuator("rho2", "prismatic", "signed"),
                 Actuator("rho3", "prismatic", "signed"))
    wrench = (Coordinate("fx", "force"), Coordinate("fy", "force"), Coordinate("m", "moment"))
    jacobian_doc = "qdot = J xdot, J = B^-1 A; third column per radian"
    jacobian_units = "columns: d(rho_i)/dx, d(rho_i)/dy, d(rho_i)/dphi per radian"

    def __new__(cls, *args, **kw):
        # the symmetric keys only: the symmetric form (also what pickle and replace rebuild)
        if cls is Prr3 and _symmetric_call(kw):
            cls = SymmetricPrr3
        return object.__new__(cls)

    def __post_init__(self):
        put = object.__setattr__
        legs = _f.legs_of(self.l)
        put(self, "l", legs[0] if not isinstance(self.l, list | tuple | np.ndarray)
            else legs)
        symmetric = isinstance(self, SymmetricPrr3)
        if symmetric and not _symmetric_call(self.__dict__):
            put(self, "__class__", Prr3)  # dataclasses.replace of a symmetric design
            symmetric = False
        a = self._part("base_radius", "base_joints")
        c = self._part("plate_radius", "plate_joints")
        _f.check_plate(c)
        theta = None
        if self.rail_angle is not None:
            put(self, "rail_angle", finite_number("rail_angle", self.rail_angle))
            theta = _f.expand_rails(self.rail_angle)
        if self.rail_angles is not None:
            given = _f.check_three("rail_angles", self.rail_angles, False)
            if theta is not None and given != theta:
                raise ConfigError("rail_angles", [math.degrees(t) for t in given],
                                  "disagrees with rail_angle (give one of them)")
            put(self, "rail_angles", given)
            theta = given
        if theta is None:
            if self.base_joints is not None:
                raise ConfigError("rail_angles", None,
                                  "is required with base_joints (or rail_angle)")
            if symmetric:
                put(self, "rail_angle", math.pi / 2.0)
            theta = _f.expand_rails(math.pi / 2.0)
        if self.base_radius is not None:
            reach = self.base_radius
        else:
            mid = np.mean(np.array(a), axis=0)
            reach = float(np.max(np.hypot(*(np.array(a) - mid).T)))
        lo = -reach if self.rho_min is None else self.rho_min
        hi = reach if self.rho_max is None else self.rho_max
        put(self, "rho_min", finite_number("rho_min", lo))
        put(self, "rho_max", finite_number("rho_max", hi))
        if not self.rho_min < self.rho_max:
            raise ConfigError("rho_min", self.rho_min,
                              f"must be smaller than rho_max ({self.rho_max})")
        _check_mode(self.working_mode)
        if self.assembly_mode not in ASSEMBLY_MODES:
            raise ConfigError("assembly_mode", self.assembly_mode, 'must be "+" or "-"')
        t = finite_number("min_transmission", self.min_transmission)
        if not 0.0 <= t < 1.0:
            raise ConfigError("min_transmission", self.min_transmission, "must lie in [0, 1)")
        put(self, "min_transmission", t)
        put(self, "_a", a)
        put(self, "_theta", theta)
        put(self, "_c", c)
        put(self, "_legs", legs)

    def _part(self, radius_key: str, points_key: str) -> tuple:
        """The three points of one part (the base or the plate) from its radius shortcut and
        its points; both given must agree exactly."""
        radius = getattr(self, radius_key)
        points = getattr(self, points_key)
        expanded = None
        if radius is not None:
            object.__setattr__(self, radius_key, positive_number(radius_key, radius))
            expanded = circle_points(getattr(self, radius_key))
        if points is None:
            if expanded is None:
                raise ConfigError(points_key, None, f"is required (or {radius_key})")
            return expanded
        pts = _f.check_points(points_key, points)
        if expanded is not None and pts != expanded:
            raise ConfigError(points_key, [list(p) for p in pts],
                              f"disagrees with {radius_key} = {radius!r} (give one of them)")
        object.__setattr__(self, points_key, pts)
        return pts

    @property
    def legs(self) -> tuple[float, float, float]:
        """The distal links (l_1, l_2, l_3)."""
        return self._legs

    @property
    def plate_points(self) -> np.ndarray:
        """The plate joints c_i in the plate frame, (3, 2) (the expanded geometry)."""
        return np.array(self._c)

    @property
    def rail_thetas(self) -> np.ndarray:
        """The rails' absolute angles theta_i, radians (the expanded geometry)."""
        return np.array(self._theta)

    @property
    def plate_rho(self) -> float:
        """max_i |c_i| (R_p for the symmetric plate, to rounding)."""
        return _f.plate_rho(self._c)

    @classmethod
    def from_table(cls, table: Mapping[str, object]) -> Prr3:
        """Build a design from a ``[mechanism]`` table with ``type = "prr3"`` (angles in
        degrees); the symmetric keys give a :class:`SymmetricPrr3`."""
        for key in table:
            if key not in _f.KEYS:
                raise ConfigError(key, table[key],
                                  f"unknown key (known keys: {', '.join(_f.KEYS)})")
        if table.get("type", "prr3") != "prr3":
            raise ConfigError("type", table["type"], 'must be "prr3"')
        if "l" not in table:
            raise ConfigError("l", None, "is required")
        kw = {k: v for k, v in table.items() if k != "type"}
        if "rail_angle" in kw:
            kw["rail_angle"] = math.radians(finite_number("rail_angle", kw["rail_angle"]))
        if "rail_angles" in kw:
            kw["rail_angles"] = [math.radians(v) for v in
                                 _f.check_three("rail_angles", kw["rail_angles"], False)]
        return Prr3(**kw)

    def to_table(self) -> dict[str, object]:
        """The design as a ``[mechanism]`` table in the general keys (angles in degrees; ``l``
        one number when the three legs are equal)."""
        legs = self._legs
        return {"type": "prr3", "base_joints": [list(p) for p in self._a],
                "rail_angles": [tidy_degrees(t) for t in self._theta],
                "plate_joints": [list(p) for p in self._c],
                "l": legs[0] if legs[0] == legs[1] == legs[2] else list(legs),
                "rho_min": self.rho_min, "rho_max": self.rho_max,
                "working_mode": self.working_mode, "assembly_mode": self.assembly_mode,
                "min_transmission": self.min_transmission}

    def variable_values(self) -> dict[str, float]:
        """This design's value of every design variable (table units); ``l`` is NaN where the
        legs differ."""
        table = self.to_table()
        out = {}
        for v in self.variables:
            value = table[v.key]
            for i in (() if v.index is None else
                      (v.index if isinstance(v.index, tuple) else (v.index,))):
                value = value[i]
            out[v.name] = math.nan if isinstance(value, list) else float(value)
        return out

    @cached_property
    def params(self) -> np.ndarray:
        """Kernel parameters (layout :data:`samm.mechanisms.prr3._params.PARAMS`): A_i,
        theta_i, c_i, l_i, the stroke, the modes' signs and the type-1 margin."""
        p = np.array([*(v for pt in self._a for v in pt), *self._theta,
                      *(v for pt in self._c for v in pt), *self._legs,
                      self.rho_min, self.rho_max, *_signs(self.working_mode),
                      1.0 if self.assembly_mode == "+" else -1.0, self.min_transmission])
        p.flags.writeable = False
        return p

    @property
    def kernel_id(self) -> int:
        """Index of this mechanism's map kernels in :mod:`samm.mechanisms._dispatch`."""
        return PRR3

    def grid_center(self) -> tuple[float, float]:
        """The base frame's origin: the square of :meth:`grid_half_width` about it holds the
        reach box of any geometry (the symmetric base's centre)."""
        return (0.0, 0.0)

    def grid_half_width(self) -> float:
        """The farthest side of the box every leg reaches (``_kernels.map_grid``)."""
        return float(_k.map_grid(self.params)[2])

    def _usable(self, poses) -> tuple[np.ndarray, np.ndarray]:
        x = _as_poses(poses)
        rho = inverse_kinematics(self, x, self.working_mode)
        ok = np.all(np.isfinite(rho), axis=-1)
        ok &= np.all((rho >= self.rho_min) & (rho <= self.rho_max), axis=-1)
        r0 = np.where(ok[..., None], rho, 0.0)
        a, b = implicit_jacobians(self, np.where(ok[..., None], x, 0.0), r0)
        det_a = np.linalg.det(a)
        sa = 1.0 if self.assembly_mode == "+" else -1.0
        bd = np.diagonal(b, axis1=-2, axis2=-1)
        legs = np.array(self._legs)
        ok &= (sa * det_a > 0) & np.all(np.abs(bd) >= self.min_transmission * legs, axis=-1)
        ok &= np.prod(bd, axis=-1) != 0
        return ok, r0

    def reachable_manipulability(self, poses) -> tuple[np.ndarray, np.ndarray]:
        """Plain NumPy pointwise kernel: (usable, omega) at poses (..., 3) (:func:`omega`)."""
        x = _as_poses(poses)
        ok, rho = self._usable(x)
        w = omega(self, np.where(ok[..., None], x, 0.0), rho)
        return ok, np.where(ok, w, 0.0)

    def pose_layer(self, name: str, poses, options: Mapping[str, object] | None = None
                   ) -> np.ndarray:
        """Plain NumPy per-pose value of map layer ``name`` (NaN where not usable)."""
        x = _as_poses(poses)
        ok, rho = self._usable(x)
        x0 = np.where(ok[..., None], x, 0.0)
        r0 = np.where(ok[..., None], rho, 0.0)
        if name == "det_j":  # omega = det Â det B̂, row i of A and B divided by l_i
            a, b = implicit_jacobians(self, x0, r0)
            legs = np.array(self._legs)[:, None]
            value = np.linalg.det(a / legs) * np.linalg.det(b / legs)
        elif name == "conditioning":
            length = (options or {}).get("characteristic_length")
            value = np.full(ok.shape, np.nan)  # only where usable: elsewhere b_i may be 0
            value[ok] = inverse_condition_number(self, x[ok], rho[ok], length=length)
        elif name == "force":  # tau = J^-T w: limit / max_i ||(J^-T)[i, :2]||
            limit = (options or {}).get("actuator_limit") or 1.0
            with np.errstate(divide="ignore", invalid="ignore"):
                jit_ = np.linalg.inv(np.swapaxes(_filled(jacobian(self, x0, r0), ok), -1, -2))
                value = limit / np.max(np.linalg.norm(jit_[..., :2], axis=-1), axis=-1)
        elif name in ("torque", "wrench"):  # issue 15: tau = J^-T w, efforts M = J^-T
            with np.errstate(divide="ignore", invalid="ignore"):
                jit_ = np.linalg.inv(np.swapaxes(_filled(jacobian(self, x0, r0), ok), -1, -2))
            value = effort_layer(jit_, name, options)
        else:
            raise ValueError(f"layer {name!r}: the 3-PRR has no such layer")
        return np.where(ok, value, np.nan)

    def drawing(self, pose) -> Drawing:
        """Rails' base points, sliders, distal links, plate and handle at ``pose``."""
        x = _as_poses(pose).reshape(3)
        rho = inverse_kinematics(self, x, self.working_mode)
        a, d = rails(self)
        b = sliders(self, rho)
        c = plate_joints(self, x)
        links = ([np.array([a[i] + self.rho_min * d[i], a[i] + self.rho_max * d[i]])
                  for i in range(3)] + [np.array([b[i], c[i]]) for i in range(3)])
        return Drawing(bases=a, links=links, body=c, handle=x[:2].copy(),
                       label="rails, links and plate", base_labels=("A1", "A2", "A3"))

    @classmethod
    def invalid(cls, params: np.ndarray) -> np.ndarray:
        """Packed designs that are not a valid geometry."""
        p = np.asarray(params, dtype=np.float64)
        c = p[:, _p.C1_X:_p.C1_X + 6]
        cross = ((c[:, 2] - c[:, 0]) * (c[:, 5] - c[:, 1])
                 - (c[:, 3] - c[:, 1]) * (c[:, 4] - c[:, 0]))
        size = np.max(np.abs(c), axis=1)
        with np.errstate(invalid="ignore"):
            return (super().invalid(p) | np.any(p[:, _p.L1:_p.L1 + 3] <= 0, axis=1)
                    | (p[:, _p.RHO_MIN] >= p[:, _p.RHO_MAX])
                    | ~(np.abs(cross) > 1e-12 * size * size))

    @classmethod
    def base_points(cls, params: np.ndarray) -> np.ndarray:
        """The rails' origins A_i of packed designs, shape (n, 3, 2)."""
        p = np.asarray(params, dtype=np.float64)
        return p[:, _p.A1_X:_p.A1_X + 6].reshape(-1, 3, 2).copy()

    def describe(self, unit: str = "") -> str:
        """``A1=(0, 0) A2=(2, 0) A3=(1, 1.5), θ=(0°, 120°, 240°), l=0.8, ρ in -1..1 m, modes
        +++/+`` (the plate is not described)."""
        u = f" {unit}" if unit else ""
        pts = " ".join(f"A{i + 1}=({x:g}, {y:g})" for i, (x, y) in enumerate(self._a))
        th = ", ".join(f"{tidy_degrees(t):g}°" for t in self._theta)
        legs = self._legs
        ls = (f"{legs[0]:g}" if legs[0] == legs[1] == legs[2]
              else "(" + ", ".join(f"{v:g}" for v in legs) + ")")
        return (f"{pts}, θ=({th}), l={ls}, ρ in {self.rho_min:g}..{self.rho_max:g}{u}, modes"
                f" {self.working_mode}/{self.assembly_mode}")

    # -- kinematics ------------------------------------------------------------------------
    def _rho(self, pose) -> np.ndarray:
        x = _as_poses(pose).reshape(3)
        rho = inverse_kinematics(self, x, self.working_mode)
        if not np.all(np.isfinite(rho)):
            raise UnreachablePoseError(
                f"pose ({x[0]:g}, {x[1]:g}, {math.degrees(x[2]):g} deg) is out of the 3-PRR's"
                " reach (a plate joint farther than l from its rail)")
        return rho

    def ik(self, pose) -> np.ndarray:
        """Slider positions (rho1, rho2, rho3) of a pose in the design's working mode. Poses
        (..., 3) give positions (..., 3), each pose's as alone (the sheet's batch)."""
        return inverse_kinematics(self, _as_poses(pose), self.working_mode)

    def actuators_within_limits(self, values) -> np.ndarray:
        """Whether each slider lies within ``[rho_min, rho_max]``."""
        r = np.asarray(values, dtype=np.float64)
        return (r >= self.rho_min) & (r <= self.rho_max)

    def ik_batch(self, poses) -> np.ndarray:
        """:meth:`ik` of many poses (m, 3) at once (the same function, vectorized)."""
        return inverse_kinematics(self, _as_poses(poses).reshape(-1, 3), self.working_mode)

    def fk(self, values) -> Solutions:
        """Every assembly mode of slider positions; see :func:`forward_kinematics`."""
        return forward_kinematics(self, values)

    def fk_batch(self, values) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`fk` of many rows of slider positions (m, 3) in one compiled call; see
        :func:`forward_kinematics_batch`."""
        b = forward_kinematics_batch(self, values)
        return b.poses, b.det_j, b.count

    def solution_modes(self, values, pose) -> dict[str, str]:
        """The working and assembly modes of ``pose`` at slider positions ``values``."""
        return solution_modes(self, values, pose)

    def track_pose(self, values, previous_pose) -> tuple[np.ndarray, int]:
        """The pose nearest ``previous_pose`` in its assembly mode; see :func:`track`."""
        return track(self, values, previous_pose)

    def _checked(self, pose):
        x = _as_poses(pose).reshape(3)
        a, b = implicit_jacobians(self, x, self._rho(x))
        bd = np.diag(b)
        if not np.all(np.abs(bd) > 1e-12 * np.array(self._legs)):
            raise SingularPoseError(
                f"pose ({x[0]:g}, {x[1]:g}, {math.degrees(x[2]):g} deg) is a type-1 singularity"
                " (det B = 0: a distal link is perpendicular to its rail)")
        return x, a, bd

    def default_characteristic_length(self) -> float:
        """The characteristic length the ``conditioning`` layer uses when none is given: R_p,
        the distance from the handle to the plate joints (the 3-RPR's rms definition)."""
        return self.plate_rho

    def jacobian_at(self, pose) -> np.ndarray:
        """J = B^-1 A (``qdot = J xdot``) at a pose, in the design's working mode."""
        _, a, bd = self._checked(pose)
        return a / bd[:, None]

    def det_j_at(self, pose) -> float:
        """det J = det A / det B at a pose, in the design's working mode."""
        x = _as_poses(pose).reshape(3)
        return float(manipulability(self, x, self._rho(x)))

    def manipulability_at(self, pose) -> float:
        """The mapped manipulability omega = det A b_1 b_2 b_3 / l^6 (:func:`omega`) at a
        pose, in the design's working mode."""
        x = _as_poses(pose).reshape(3)
        return float(omega(self, x, self._rho(x)))

    def wrench_from_forces(self, pose, forces) -> np.ndarray:
        """The handle wrench ``w = J^T tau`` of slider forces ``tau``."""
        j = self.jacobian_at(pose)
        tau = np.asarray(forces, dtype=np.float64)
        if tau.shape != (3,):
            raise ValueError(f"forces must have shape (3,); got shape {tau.shape}")
        return j.T @ tau

    def forces_for_wrench(self, pose, wrench) -> np.ndarray:
        """The slider forces ``tau = J^-T w`` rendering the handle wrench ``w``."""
        x, a, bd = self._checked(pose)
        w = np.asarray(wrench, dtype=np.float64)
        if w.shape != (3,):
            raise ValueError(f"wrench must have shape (3,); got shape {w.shape}")
        self._check_type2(x, a)
        return bd * np.linalg.solve(a.T, w)

    def effort_matrix_at(self, pose) -> np.ndarray:
        """``M = J^-T`` (``tau = M w``) at a pose from one ``A`` and ``B``: column k is
        ``forces_for_wrench(pose, e_k)`` bit for bit (used by
        :func:`samm.mechanisms.statics.effort_matrix`)."""
        x, a, bd = self._checked(pose)
        self._check_type2(x, a)
        return unit_columns(lambda e: bd * np.linalg.solve(a.T, e), 3)

    def _check_type2(self, x, a) -> None:
        det_a = float(np.linalg.det(a))
        if not abs(det_a) > 1e-12 * math.prod(self._legs) * self.plate_rho:
            raise SingularPoseError(
                f"pose ({x[0]:g}, {x[1]:g}, {math.degrees(x[2]):g} deg) is a type-2 singularity"
                f" (det A = {det_a:.3g}: the distal links' lines meet in one point)")


@dataclass(frozen=True, kw_only=True, repr=False)
class SymmetricPrr3(Prr3):
    """The symmetric 3-PRR (``Prr3(base_radius=..., plate_radius=..., l=...)`` builds one):
    the general geometry with ``A_i = R_b u(a_i)``, ``c_i = R_p u(a_i)``, ``theta_i = a_i +
    gamma``, every leg l. Its design variables, table and description are the symmetric
    keys'; everything else is :class:`Prr3`'s (the same kernels, the same ``params``)."""

    variables = _f.SYMMETRIC_VARIABLES
    key_groups = _f.SYMMETRIC_GROUPS
    spaces = ()

    def to_table(self) -> dict[str, object]:
        """The design as a ``[mechanism]`` table of the symmetric keys (angles in degrees)."""
        return {"type": "prr3", "base_radius": self.base_radius,
                "plate_radius": self.plate_radius, "l": self.l,
                "rail_angle": tidy_degrees(self.rail_angle), "rho_min": self.rho_min,
                "rho_max": self.rho_max, "working_mode": self.working_mode,
                "assembly_mode": self.assembly_mode, "min_transmission": self.min_transmission}

    def describe(self, unit: str = "") -> str:
        """``R_b=1, R_p=0.3, l=0.8, γ=90°, ρ in -1..1 m, modes +++/+``."""
        u = f" {unit}" if unit else ""
        return (f"R_b={self.base_radius:g}, R_p={self.plate_radius:g}, l={self.l:g},"
                f" γ={tidy_degrees(self.rail_angle):g}°, ρ in {self.rho_min:g}..{self.rho_max:g}"
                f"{u}, modes {self.working_mode}/{self.assembly_mode}")


from .kinematics import (  # noqa: E402
    _forward_kinematics_reference,  # noqa: F401 (the tests and benchmarks use the reference)
    forward_kinematics,
    forward_kinematics_batch,
    implicit_jacobians,
    inverse_condition_number,
    inverse_kinematics,
    jacobian,
    manipulability,
    omega,
    plate_joints,
    rails,
    sliders,
    solution_modes,
    track,
)
