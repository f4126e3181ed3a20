"""The geometry of one planar 3-RPR design, and the mechanism protocol it implements.

Three prismatic (actuated) legs join fixed base joints P, Q, R to the plate joints A, B, C of a
moving triangular plate; the user holds the handle H, fixed to the plate. With plate angle phi and
``u(t) = (cos t, sin t)``::

    A = H - e u(phi + alpha),   B = A + h2 u(phi),   C = A + h1 u(phi + beta)
    d1 = |A - P|,  d2 = |B - Q|,  d3 = |C - R|

A pose is ``(x_H, y_H, phi)``. The Python API uses radians throughout; study files, the command
line and JSON use degrees (see :meth:`Rpr3.from_table`). The kinematics are in
:mod:`samm.mechanisms.rpr3.kinematics`, the design variables and the thesis's design space in
:mod:`samm.mechanisms.rpr3.space`.

References
----------
.. [1] W. K. Harris, "Optimal Design of a Planar 3-RPR Haptic Interface Based on
   Manipulability", MSc thesis, Brigham Young University, 2010.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..._checks import finite_number
from ..._lazy import lazy_module
from ..._units import tidy_degrees
from ...errors import ConfigError, SammWarning
from .._ids import RPR3
from ..base import ANGLE, LENGTH, Actuator, Coordinate, Drawing, MechanismBase, Solutions
from . import _params as _p
from .space import KEY_GROUPS, TABLE_KEYS, THESIS_SPACE, VARIABLES, thesis_search_space

_k = lazy_module("._kernels", __package__)  # the compiled kernels, imported on first call

__all__ = ["AngleUnitWarning", "Rpr3"]

_THESIS_E = 2.0 / math.sqrt(3.0)
_TABLE_KEYS = tuple(k.name for k in TABLE_KEYS)


def _point(key: str, value: object) -> tuple[float, float]:
    if isinstance(value, str) or not hasattr(value, "__len__") or len(value) != 2:
        raise ConfigError(key, value, "must be a point [x, y]")
    return (finite_number(key, value[0]), finite_number(key, value[1]))


def _kinematics():
    # The kinematics check their argument's type against this module's Rpr3: import them late.
    from . import kinematics

    return kinematics


class AngleUnitWarning(SammWarning):
    """An angle given to :class:`Rpr3` beyond 2 pi radians: probably meant in degrees."""


@dataclass(frozen=True, kw_only=True, repr=False)  # MechanismBase.__repr__: degrees
class Rpr3(MechanismBase):
    """Geometry of one planar 3-RPR design.

    Defaults are the thesis's plate and legs [1]_ (Table 4-1): an equilateral plate of side 2,
    the handle at its centroid, legs from 3 to 10 (inches).

    Parameters
    ----------
    base_q, base_r : (float, float)
        Base joints Q (leg 2) and R (leg 3).
    base_p : (float, float), default (0, 0)
        Base joint P (leg 1). The thesis fixes it at the origin.
    h1 : float, default 2
        Plate side AC (> 0).
    h2 : float, default 2
        Plate side AB (> 0).
    beta : float, default pi/3
        Plate angle at A between AB and AC, **radians** (sin beta != 0). ``Rpr3(beta=60)`` is
        60 radians, not 60 degrees: an angle beyond 2 pi warns (:class:`AngleUnitWarning`);
        build from degrees with :meth:`from_degrees`.
    e : float, default 2/sqrt(3)
        Distance from A to the handle H (>= 0; 0 puts the handle on joint A).
    alpha : float, default pi/6
        Direction of AH relative to AB, **radians** (as ``beta``).
    d_min, d_max : float, default 3, 10
        Leg stroke limits, ``0 < d_min < d_max``.

    Raises
    ------
    ConfigError
        Naming the key and value, for a non-finite value, a non-positive length, an empty stroke
        or a degenerate (flat) plate.

    Examples
    --------
    >>> import math
    >>> from samm.mechanisms.rpr3 import Rpr3
    >>> mech = Rpr3(base_q=(10.0, 0.0), base_r=(5.0, 8.0))
    >>> round(math.degrees(mech.beta), 6)
    60.0
    >>> Rpr3(base_q=(10.0, 0.0), base_r=(5.0, 8.0), d_min=12.0)
    Traceback (most recent call last):
    ...
    samm.errors.ConfigError: d_min = 12.0: must be smaller than d_max (10.0)
    """

    base_q: tuple[float, float]
    base_r: tuple[float, float]
    base_p: tuple[float, float] = (0.0, 0.0)
    h1: float = 2.0
    h2: float = 2.0
    beta: float = math.pi / 3.0
    e: float = _THESIS_E
    alpha: float = math.pi / 6.0
    d_min: float = 3.0
    d_max: float = 10.0
    type: str = field(default="rpr3", init=False, repr=False)

    # -- the mechanism protocol's data (samm.mechanisms.base) ------------------------------
    det_j_length_power = 1  # det J is a length: its rows are (u_i, r_i x u_i) (method.md §1)
    manipulability_doc = ("omega = det J, the thesis's (qdot = J xdot, rows (u_i, (r_i x u_i)_z)"
                          " with unit leg directions u_i; B = I): a length, 0 at the type-2"
                          " singularities (the only ones with prismatic legs and no stroke"
                          " end); its sign the assembly mode")
    # Only leg 3 reads R: the thesis's 317 designs per Q share legs 1 and 2 in the sweep.
    late_variables = ("base_r_x", "base_r_y")
    capabilities = frozenset({"ik", "limits", "fk", "tracking", "jacobian", "statics",
                              "characteristic_length", "assembly_check", "cusps"})
    variables = VARIABLES
    table_keys = TABLE_KEYS
    key_groups = KEY_GROUPS
    spaces = (THESIS_SPACE,)
    default_space = "thesis"
    pose = (Coordinate("x", LENGTH), Coordinate("y", LENGTH), Coordinate("phi", ANGLE))
    actuators = (Actuator("d1", "prismatic"), Actuator("d2", "prismatic"),
                 Actuator("d3", "prismatic"))
    wrench = (Coordinate("fx", "force"), Coordinate("fy", "force"), Coordinate("m", "moment"))
    jacobian_doc = "qdot = J xdot; third column per radian"
    jacobian_units = "columns: d(d_i)/dx, d(d_i)/dy, d(d_i)/dphi per radian"

    def __post_init__(self):
        for key in ("base_p", "base_q", "base_r"):
            object.__setattr__(self, key, _point(key, getattr(self, key)))
        for key in ("h1", "h2", "beta", "e", "alpha", "d_min", "d_max"):
            object.__setattr__(self, key, finite_number(key, getattr(self, key)))
        for key in ("h1", "h2", "d_min"):
            if getattr(self, key) <= 0.0:
                raise ConfigError(key, getattr(self, key), "must be positive")
        if self.e < 0.0:
            raise ConfigError("e", self.e, "must be zero or positive")
        if self.d_max <= self.d_min:
            raise ConfigError("d_min", self.d_min, f"must be smaller than d_max ({self.d_max})")
        for key in ("beta", "alpha"):
            angle = getattr(self, key)
            if abs(angle) > 2.0 * math.pi:
                warnings.warn(
                    f"Rpr3 {key} = {angle!r} radians ({math.degrees(angle):g} degrees): angles"
                    " are in radians; for degrees use Rpr3.from_degrees(...)",
                    AngleUnitWarning, stacklevel=3)
        if abs(math.sin(self.beta)) < 1e-6:
            raise ConfigError(
                "beta", math.degrees(self.beta),
                "makes a degenerate plate (A, B, C on one line); use an angle away from 0 and 180",
            )

    @classmethod
    def from_degrees(cls, **kwargs) -> Rpr3:
        """Build a design with ``beta`` and ``alpha`` given in degrees (the rest as in Rpr3).

        Examples
        --------
        >>> m = Rpr3.from_degrees(base_q=(10.0, 0.0), base_r=(5.0, 8.0), beta=90, alpha=45)
        >>> round(math.degrees(m.beta), 9), round(math.degrees(m.alpha), 9)
        (90.0, 45.0)
        """
        for key in ("beta", "alpha"):
            if key in kwargs:
                kwargs[key] = math.radians(finite_number(key, kwargs[key]))
        return cls(**kwargs)

    # -- study-file form ------------------------------------------------------------------
    @classmethod
    def from_table(cls, table: Mapping[str, object]) -> Rpr3:
        """Build a design from a study file's ``[mechanism]`` table (angles in degrees).

        Keys: ``type = "rpr3"``, ``base_p``, ``base_q``, ``base_r``, ``h1``, ``h2``, ``beta``,
        ``e``, ``alpha``, ``d_min``, ``d_max``. Keys left out take the defaults of :class:`Rpr3`.

        Raises
        ------
        ConfigError
            For an unknown key, a wrong ``type``, a missing base point or a bad value; the key
            is given without a section prefix (the caller adds it).

        Examples
        --------
        >>> m = Rpr3.from_table({"type": "rpr3", "base_q": [10, 0], "base_r": [5, 8], "beta": 90})
        >>> round(m.beta, 12) == round(math.pi / 2, 12)
        True
        """
        unknown = sorted(set(table) - set(_TABLE_KEYS))
        if unknown:
            raise ConfigError(
                unknown[0], table[unknown[0]],
                f"unknown key (known keys: {', '.join(_TABLE_KEYS)})",
            )
        kind = table.get("type", "rpr3")
        if kind != "rpr3":
            raise ConfigError("type", kind, 'must be "rpr3"')
        for key in ("base_q", "base_r"):
            if key not in table:
                raise ConfigError(key, None, "is required")
        kwargs = {k: v for k, v in table.items() if k != "type"}
        turns = []
        for key in ("beta", "alpha"):
            if key in kwargs:
                degrees = finite_number(key, kwargs[key])
                if abs(degrees) > 360.0:
                    turns.append(f"{key} = {degrees:g} degrees is more than a full turn (the"
                                 f" same as {math.fmod(degrees, 360.0):g} degrees)")
                kwargs[key] = math.radians(degrees)
        with warnings.catch_warnings():
            if turns:  # said here in the table's degrees, not as the API's radians
                warnings.simplefilter("ignore", AngleUnitWarning)
            mech = cls(**kwargs)
        for text in turns:
            warnings.warn(AngleUnitWarning(text), stacklevel=2)
        return mech

    def to_table(self) -> dict[str, object]:
        """The design as a ``[mechanism]`` table (angles in degrees); inverse of from_table."""
        return {
            "type": "rpr3",
            "base_p": list(self.base_p),
            "base_q": list(self.base_q),
            "base_r": list(self.base_r),
            "h1": self.h1,
            "h2": self.h2,
            "beta": tidy_degrees(self.beta),
            "e": self.e,
            "alpha": tidy_degrees(self.alpha),
            "d_min": self.d_min,
            "d_max": self.d_max,
        }

    # -- kernel form ----------------------------------------------------------------------
    @cached_property
    def params(self) -> np.ndarray:
        """Packed float64 parameter vector for the kernels (layout: ``_params.PARAMS``)."""
        p = np.array(
            [*self.base_p, *self.base_q, *self.base_r, self.h1, self.h2, self.beta, self.e,
             self.alpha, self.d_min, self.d_max],
            dtype=np.float64,
        )
        p.flags.writeable = False
        return p

    @property
    def bases(self) -> np.ndarray:
        """Base joints P, Q, R as an ndarray of shape (3, 2)."""
        return np.array([self.base_p, self.base_q, self.base_r], dtype=np.float64)

    # -- the map stage's interface (samm.mechanisms.base.Mechanism) -------------------------
    def grid_center(self) -> tuple[float, float]:
        """Centre of the handle grid: base joint P (the origin in the thesis)."""
        return self.base_p

    def grid_half_width(self) -> float:
        """Half-width L = 2 d_max + max(h1, h2) of the handle grid (method.md §2.2)."""
        return _k.map_grid(self.params)[2]

    @property
    def kernel_id(self) -> int:
        """Index of this mechanism's map kernels in :mod:`samm.mechanisms._dispatch`."""
        return RPR3

    def reachable_manipulability(self, poses) -> tuple[np.ndarray, np.ndarray]:
        """Plain NumPy pointwise kernel: (legs within limits, det J) for poses (..., 3)."""
        k = _kinematics()
        return (k.within_limits(self, k.inverse_kinematics(self, poses)),
                k.manipulability(self, poses))

    def pose_layer(self, name: str, poses, options: Mapping[str, object] | None = None
                   ) -> np.ndarray:
        """Plain NumPy per-pose value of map layer ``name`` (:mod:`samm.maps.layers`) at
        poses (..., 3): the reference of the layer kernels. ``options`` holds the layer's
        options (``characteristic_length`` for ``conditioning``, ``actuator_limit`` for
        ``force`` and ``torque``: one number or one per leg; None: the default)."""
        k = _kinematics()
        if name == "det_j":
            return k.manipulability(self, poses)
        if name == "conditioning":
            length = (options or {}).get("characteristic_length")
            return k.inverse_condition_number(self, poses, length=length)
        if name in ("force", "torque"):
            limit = (options or {}).get("actuator_limit") or 1.0
            return k.isotropic_capability(self, poses, name, limit)
        if name == "wrench":  # issue 15: the generic statics, pose by pose
            return _wrench_reference(self, poses, options)
        raise ValueError(f"layer {name!r}: the 3-RPR has no such layer")

    def drawing(self, pose) -> Drawing:
        """Bases, legs, plate and handle at ``pose`` (x, y, phi) for plots."""
        joints = _kinematics().plate_joints(self, pose)
        bases = self.bases
        links = [np.array([bases[i], joints[i]]) for i in range(3)]
        return Drawing(bases=bases, links=links, body=joints,
                       handle=np.asarray(pose, dtype=np.float64)[:2].copy(),
                       label="legs and plate", base_labels=("P", "Q", "R"),
                       body_labels=("A", "B", "C"))

    # -- design variables and descriptions ---------------------------------------------------
    @classmethod
    def invalid(cls, params: np.ndarray) -> np.ndarray:
        """Packed designs that are not a valid geometry (the rules of :class:`Rpr3`)."""
        p = np.asarray(params, dtype=np.float64)
        with np.errstate(invalid="ignore"):
            return (super().invalid(p) | (p[:, _p.H1] <= 0) | (p[:, _p.H2] <= 0)
                    | (p[:, _p.D_MIN] <= 0) | (p[:, _p.E] < 0)
                    | (p[:, _p.D_MIN] >= p[:, _p.D_MAX])
                    | (np.abs(np.sin(p[:, _p.BETA])) < 1e-6))

    def search_space(self):
        """The thesis's space, continuous (method.md §2.1): Q on the x-axis in
        ``[0, 2 d_max + h2]``, R in the disc ``|R| <= 2 d_max + h1`` (a box and a constraint)."""
        return thesis_search_space(self)

    @classmethod
    def base_points(cls, params: np.ndarray) -> np.ndarray:
        """P, Q and R of packed designs, shape (n, 3, 2)."""
        p = np.asarray(params, dtype=np.float64)
        return np.stack([p[:, [_p.P_X, _p.P_Y]], p[:, [_p.Q_X, _p.Q_Y]],
                         p[:, [_p.R_X, _p.R_Y]]], axis=1)

    def describe(self, unit: str = "") -> str:
        """``P=(0, 0) Q=(10, 0) R=(5, 8), legs 3..10 in``: the bases and the leg stroke (lengths
        in ``unit``, stated once at the end when given)."""
        p, q, r = self.base_p, self.base_q, self.base_r
        return (f"P=({p[0]:g}, {p[1]:g}) Q=({q[0]:g}, {q[1]:g}) R=({r[0]:g}, {r[1]:g}),"
                f" legs {self.d_min:g}..{self.d_max:g}" + (f" {unit}" if unit else ""))

    # -- kinematics (samm.mechanisms.base.MechanismBase) -------------------------------------
    def ik(self, pose) -> np.ndarray:
        """Leg lengths (d1, d2, d3) of a pose (x, y, phi); see :func:`inverse_kinematics`."""
        return _kinematics().inverse_kinematics(self, pose)

    def actuators_within_limits(self, values) -> np.ndarray:
        """Whether each leg length lies in ``[d_min, d_max]``."""
        d = np.asarray(values, dtype=np.float64)
        return (d >= self.d_min) & (d <= self.d_max)

    def actuator_range(self) -> tuple[np.ndarray, np.ndarray]:
        """Every leg's stroke ``[d_min, d_max]``: ``(lo, hi)``, each of shape (3,)."""
        return np.full(3, self.d_min), np.full(3, self.d_max)

    def ik_batch(self, poses) -> np.ndarray:
        """Leg lengths of many poses (m, 3) at once; see :func:`inverse_kinematics`."""
        return _kinematics().inverse_kinematics(
            self, np.asarray(poses, dtype=np.float64).reshape(-1, 3))

    def fk(self, values) -> Solutions:
        """Every assembly mode of leg lengths; see :func:`forward_kinematics`."""
        return _kinematics().forward_kinematics(self, values)

    def fk_batch(self, values) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Every assembly mode of many rows of leg lengths (compiled; threaded from 512
        rows); see
        :func:`~samm.mechanisms.rpr3.kinematics.forward_kinematics_batch`."""
        values = np.asarray(values, dtype=np.float64)
        b = _kinematics().forward_kinematics_batch(self, values, parallel=values.size >= 1536)
        return b.poses, b.det_j, b.count

    def assembly_possible(self, values) -> np.ndarray:
        """A necessary condition for leg lengths (..., 3) to be assembled (False: no pose).

        For each pair of legs i, j the quadrilateral base_i, plate joint i, plate joint j,
        base_j closes only if its longest side is at most the sum of the other three
        (sides d_i, d_j, the plate side and the base side). Cheap; used to skip forward
        kinematics that cannot have a solution.
        """
        d = np.asarray(values, dtype=np.float64)
        bases = self.bases
        joints = _kinematics().plate_joints(self, [0.0, 0.0, 0.0])
        ok = np.ones(d.shape[:-1], dtype=bool)
        for i, j in ((0, 1), (0, 2), (1, 2)):
            plate = float(np.linalg.norm(joints[i] - joints[j]))
            base = float(np.linalg.norm(bases[i] - bases[j]))
            total = d[..., i] + d[..., j] + plate + base
            longest = np.maximum(np.maximum(d[..., i], d[..., j]), max(plate, base))
            ok &= 2.0 * longest <= total * (1.0 + 1e-12)
        return ok

    def track_pose(self, values, previous_pose) -> tuple[np.ndarray, int]:
        """The pose in the previous pose's assembly mode; see :func:`track`."""
        return _kinematics().track(self, values, previous_pose)

    def default_characteristic_length(self) -> float:
        """The characteristic length the ``conditioning`` layer uses when none is given (the
        rms distance from H to the plate joints); see :func:`characteristic_length`."""
        return _kinematics().characteristic_length(self)

    def jacobian_at(self, pose) -> np.ndarray:
        """J with qdot = J xdot at a pose; see :func:`jacobian`."""
        return _kinematics().jacobian(self, pose)

    def det_j_at(self, pose) -> float:
        """det J at a pose; see :func:`manipulability`."""
        return float(_kinematics().manipulability(self, pose))

    def manipulability_at(self, pose) -> float:
        """The mapped manipulability omega: the thesis's det J (:meth:`det_j_at`) itself."""
        return self.det_j_at(pose)

    def wrench_from_forces(self, pose, forces) -> np.ndarray:
        """The handle wrench J^T tau of leg forces; see :func:`handle_wrench`."""
        return _kinematics().handle_wrench(self, pose, forces)

    def forces_for_wrench(self, pose, wrench) -> np.ndarray:
        """The leg forces J^-T F rendering a wrench; see :func:`actuator_forces`."""
        return _kinematics().actuator_forces(self, pose, wrench)

    def effort_matrix_at(self, pose) -> np.ndarray:
        """J^-T at a pose, from one Jacobian; see :func:`effort_matrix`."""
        return _kinematics().effort_matrix(self, pose)

    def effort_matrices_at(self, poses) -> np.ndarray:
        """J^-T at each pose, NaN where singular; see :func:`effort_matrices`."""
        return _kinematics().effort_matrices(self, poses)


def _wrench_reference(mech, poses, options, usable=None):
    """The ``wrench`` layer's NumPy reference: the generic
    :func:`samm.mechanisms.statics.wrench_layer_reference`."""
    from ..statics import wrench_layer_reference

    return wrench_layer_reference(mech, poses, options, usable)
