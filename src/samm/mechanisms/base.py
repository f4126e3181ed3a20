"""The mechanism protocol: everything the pipeline asks of a mechanism, owned by the mechanism.

A mechanism is a frozen dataclass (its geometry) deriving from :class:`MechanismBase`, registered
by its ``type`` in :mod:`samm.mechanisms`. Nothing outside ``mechanisms/<name>/`` names its
variables: the design spaces, the sweep's columns, the command line, the report and the explorer
read them from here.

What a mechanism class provides (class attributes unless marked *method*):

Study file and design variables
    ``type`` (str) and ``from_table()`` / ``to_table()``: its ``[mechanism]`` table (angles in
    degrees); ``table_keys``: the keys of that table (:class:`TableKey`); ``variables``: its
    scalar design variables (:class:`DesignVariable`, the candidate table's columns, in order);
    ``key_groups``: the variables that name a design in titles and summaries
    (:class:`VariableGroup`); ``spaces`` and ``default_space``: its named design spaces beyond
    the generic ``"grid"`` (:class:`NamedSpace`); *methods* ``pack()`` (variable values of many
    designs to kernel parameters), ``with_variables()`` (one design's ``[mechanism]`` table),
    ``invalid()`` (a vectorized validity check of packed designs), ``describe()`` (a one-line
    header) and ``describe_row()`` (a design from its candidate-table row).
Kinematics (*methods*; each raises :class:`~samm.errors.NotAvailableError` unless overridden)
    ``pose`` and ``actuators`` name the coordinates (:class:`Coordinate`, :class:`Actuator`;
    each actuator declares its ``domain``, which ``check_actuators()`` applies; the pose has an
    orientation when one coordinate is an angle: ``orientation_index()``, ``has_orientation``,
    ``orientation()``, ``pose_label()``); ``capabilities`` declares what a mechanism offers
    (:data:`CAPABILITIES`: an undeclared one raises NotAvailableError),
    ``wrench`` the handle wrench's components, ``jacobian_doc`` and ``jacobian_units`` the
    Jacobian's convention and the units of its columns;
    ``ik()`` and ``ik_batch()`` (many poses; by default a loop over ``ik()``),
    ``actuators_within_limits()``, ``fk()`` (every solution, with its det J),
    ``fk_batch()`` (the same for many rows; by default a loop over ``fk()``),
    ``track_pose()``, ``jacobian_at()``, ``det_j_at()`` (det J in the mechanism's own
    Jacobian convention), ``manipulability_at()`` (the manipulability omega the maps use, see
    below), ``wrench_from_forces()`` and ``forces_for_wrench()`` (statics both ways).
The map stage
    ``params``: a read-only float64 vector its kernels read; ``kernel_id``: the index of its
    Numba map kernels in :mod:`samm.mechanisms._dispatch`; ``grid_center()`` and
    ``grid_half_width()``: the square of handle locations worth mapping;
    ``reachable_manipulability(poses)``: a plain NumPy version of the pointwise kernel (the
    reference the tests and benchmarks compare the kernels with); *method*
    ``pose_layer(name, poses, options)``: a plain NumPy version of each map layer's per-pose
    kernel (:mod:`samm.maps.layers`), the reference of the layer kernels; ``drawing(pose)``:
    points and segments to draw the device at a pose; ``manipulability_doc``: what the
    mapped per-pose quantity, the manipulability omega (the primary layer ``det_j``), is for
    this mechanism; ``det_j_length_power``: omega is a length^this in the study's unit (1 for
    the 3-RPR, the 3-RRR and the 3-PRR, 2 for the serial 2R and the five-bar), for the units of
    the det J characteristics and labels.

The manipulability omega (method.md §2.11). Every mechanism writes its velocity constraints as
``A xdot = B qdot`` (type-1 singularity: det B = 0; type-2: det A = 0), scales each row so that
the translational part of A's row i is the unit direction of its distal link or leg, and maps
``omega = det Â det B̂``: it vanishes at every singularity type the mechanism has and grows
away from all of them (the 3-RPR's is the thesis's det J, the serial 2R's its det J), and its
sign splits the workspaces (the aspects). ``det_j_at`` keeps each mechanism's own det J (the
five-bar's and the 3-RRR's det B / det A, the 3-PRR's det A / det B), which is not omega where
it is infinite at a singularity.

The maps (:mod:`samm.maps`) and workspaces (:mod:`samm.workspaces`) never name a mechanism.
Python API values are radians; tables, files, the command line and JSON use degrees.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import ClassVar, Protocol, runtime_checkable

import numpy as np

from ..errors import NotAvailableError
from ._checks import CAPABILITY_METHODS, KINEMATICS, protocol_problems
from ._protocol_types import (
    ACTUATOR_DOMAINS,
    ANGLE,
    CAPABILITIES,
    DIMENSIONLESS,
    DIMENSIONS,
    LENGTH,
    Actuator,
    BatchSolutions,
    Coordinate,
    DesignVariable,
    Drawing,
    NamedSpace,
    SearchSpace,
    Solutions,
    SpaceOption,
    TableKey,
    VariableGroup,
    clean_grid,
    grid_length,
    require_instance,
)

__all__ = [
    "ACTUATOR_DOMAINS",
    "ANGLE",
    "CAPABILITIES",
    "CAPABILITY_METHODS",
    "DIMENSIONLESS",
    "DIMENSIONS",
    "KINEMATICS",
    "LENGTH",
    "Actuator",
    "BatchSolutions",
    "Coordinate",
    "DesignVariable",
    "Drawing",
    "Mechanism",
    "MechanismBase",
    "NamedSpace",
    "SearchSpace",
    "Solutions",
    "SpaceOption",
    "TableKey",
    "VariableGroup",
    "clean_grid",
    "grid_length",
    "protocol_problems",
    "require_instance",
]

def _path(index) -> tuple[int, ...]:
    """A design variable's ``index`` as a path into its table value (() for a scalar key)."""
    if index is None:
        return ()
    return tuple(index) if isinstance(index, tuple) else (index,)


def _replaced(value, path: tuple[int, ...], new: float):
    """``value`` (a number, a point or a list of points) with the item at ``path`` set to
    ``new``; the lists are copied, not changed."""
    if not path:
        return new
    items = list(value)
    items[path[0]] = _replaced(items[path[0]], path[1:], new)
    return items


class MechanismBase:
    """What every mechanism shares; a mechanism class derives from it (see module docstring).

    The class attributes below are the protocol's data; subclasses set them (unannotated, so a
    dataclass does not take them for fields). The kinematics methods raise
    :class:`~samm.errors.NotAvailableError` until a mechanism overrides them.
    """

    variables: ClassVar[tuple[DesignVariable, ...]] = ()
    table_keys: ClassVar[tuple[TableKey, ...]] = ()
    key_groups: ClassVar[tuple[VariableGroup, ...]] = ()
    spaces: ClassVar[tuple[NamedSpace, ...]] = ()
    default_space: ClassVar[str] = "grid"
    pose: ClassVar[tuple[Coordinate, ...]] = ()
    actuators: ClassVar[tuple[Actuator, ...]] = ()
    wrench: ClassVar[tuple[Coordinate, ...]] = ()
    jacobian_doc: ClassVar[str] = ""
    jacobian_units: ClassVar[str] = ""
    manipulability_doc: ClassVar[str] = ""  # what omega, the mapped quantity, is (one line)
    det_j_length_power: ClassVar[int]  # every mechanism sets it: omega is a length^this
    # Design variables only the last leg's kernels read (the 3-RPR's R): designs differing only
    # in these share the other legs' work in the sweep (the "shared legs" kernels of
    # samm.mechanisms._dispatch); empty: each design is mapped alone.
    late_variables: ClassVar[tuple[str, ...]] = ()
    # What it offers (a subset of CAPABILITIES); a kinematics method of a capability it does
    # not declare raises NotAvailableError. The base declares nothing.
    capabilities: ClassVar[frozenset[str]] = frozenset()
    # The notebook repr (samm._display.mechanism_repr): fields left out where they are None
    # (a form's unused keys), and the class name it shows (None: the class's own).
    repr_omit_none: ClassVar[tuple[str, ...]] = ()
    repr_name: ClassVar[str | None] = None
    # A spatial mechanism (the Delta: a pose (x, y, z)) has no planar map stage yet: its
    # kernel_id, grid_center, grid_half_width and drawing raise NotAvailableError, which the
    # maps, sweeps and runs pass on (issue 35).
    spatial: ClassVar[bool] = False

    # -- design variables ------------------------------------------------------------------
    @classmethod
    def variable_names(cls) -> tuple[str, ...]:
        """The design variables' names: the candidate table's first columns, in order."""
        return tuple(v.name for v in cls.variables)

    @classmethod
    def variable(cls, name: str) -> DesignVariable:
        """The design variable called ``name`` (KeyError if there is none)."""
        for v in cls.variables:
            if v.name == name:
                return v
        raise KeyError(name)

    @classmethod
    def named_space(cls, name: str) -> NamedSpace | None:
        """The named design space ``name``, or None (the generic grid, or unknown)."""
        return next((s for s in cls.spaces if s.name == name), None)

    @classmethod
    def space_names(cls) -> tuple[str, ...]:
        """Every value ``[design] space`` may take: the named spaces, then ``"grid"``."""
        return (*(s.name for s in cls.spaces), "grid")

    @classmethod
    def key_variables(cls) -> tuple[str, ...]:
        """The variables that name a design (those of ``key_groups``; all, without groups)."""
        if not cls.key_groups:
            return cls.variable_names()
        return tuple(n for g in cls.key_groups for n in g.names)

    def variable_values(self) -> dict[str, float]:
        """This design's value of every design variable (table units: angles in degrees)."""
        table = self.to_table()
        out = {}
        for v in self.variables:
            value = table[v.key]
            for i in _path(v.index):
                value = value[i]
            out[v.name] = float(value)
        return out

    def with_variables(self, values: Mapping[str, float]) -> dict[str, object]:
        """The ``[mechanism]`` table of this design with some design variables replaced.

        ``values`` maps variable names to values in table units (angles in degrees).
        """
        table = self.to_table()
        for name, value in values.items():
            v = self.variable(name)
            table[v.key] = _replaced(table[v.key], _path(v.index), float(value))
        return table

    @classmethod
    def pack(cls, base, names: Sequence[str], values: np.ndarray) -> np.ndarray:
        """Kernel parameters of many designs: ``base.params`` with the ``names`` columns set.

        Parameters
        ----------
        base : MechanismBase
            The design every variable not in ``names`` comes from.
        names : sequence of str
            Design variables, one per column of ``values``.
        values : ndarray of shape (n, len(names))
            Their values (table units: angles in degrees).

        Returns
        -------
        ndarray of shape (n, len(base.params))
        """
        values = np.asarray(values, dtype=np.float64)
        if values.ndim != 2 or values.shape[1] != len(names):
            raise ValueError(f"values must have shape (n, {len(names)}); got {values.shape}")
        out = np.empty((values.shape[0], base.params.size))
        out[:] = base.params
        for j, name in enumerate(names):
            v = cls.variable(name)
            col = values[:, j]
            col = np.radians(col) if v.degrees else col
            if not v.links:
                out[:, v.param] = col
            for index, scale, offset in v.links:
                out[:, index] = scale * col + offset
        return out

    @classmethod
    def invalid(cls, params: np.ndarray) -> np.ndarray:
        """Which packed designs (rows of ``params``) are not a valid geometry; shape (n,).

        The base check is finiteness; a mechanism adds its own rules. A flagged design is built
        with ``from_table`` to raise the error that names the key.
        """
        return ~np.all(np.isfinite(params), axis=1)

    # -- continuous search (samm.optimizers) -------------------------------------------------
    def search_space(self) -> SearchSpace | None:
        """The default space of a continuous search around this design (:class:`SearchSpace`),
        or None: a search must give ``[design.bounds]``."""
        return None

    @classmethod
    def base_points(cls, params: np.ndarray) -> np.ndarray | None:
        """The fixed base joints of packed designs, ndarray of shape (n, k, 2), or None when
        the mechanism does not say (the designer's base-joint constraints need them)."""
        return None

    # -- descriptions ----------------------------------------------------------------------
    def describe(self, unit: str = "") -> str:
        """A one-line description of the design for headers (without its type); lengths in
        ``unit`` when it is given."""
        return ", ".join(f"{k}={v}" for k, v in self.to_table().items() if k != "type")

    @classmethod
    def describe_row(cls, row: Mapping[str, object], unit: str = "",
                     fmt: Callable[[float], str] | None = None) -> str:
        """A design named by its key variables, from a candidate-table row (or a mapping).

        Examples: ``Q = (2.2, 0), R = (2.2, 2.2) in`` (3-RPR), ``a1 = 2, a2 = 1 in`` (2R arm).
        Lengths take ``unit`` (once at the end when every one is a length), angles ``°``.
        """
        groups = cls.key_groups or tuple(VariableGroup(v.symbol, (v.name,))
                                         for v in cls.variables)
        dims = [{cls.variable(n).dimension for n in g.names} for g in groups]
        all_lengths = all(d == {LENGTH} for d in dims)
        parts = []
        for g, d in zip(groups, dims, strict=True):
            text = f"{g.symbol} = {g.format(row, fmt)}"
            if not all_lengths:
                text += "°" if d == {ANGLE} else (f" {unit}" if d == {LENGTH} and unit else "")
            parts.append(text)
        text = ", ".join(parts)
        return f"{text} {unit}" if all_lengths and unit else text

    # -- notebooks (samm._display) -----------------------------------------------------------
    def __repr__(self) -> str:
        """The fields, angles in degrees as the study files write them (``beta=60°``).

        A mechanism class's ``@dataclass`` takes ``repr=False`` to keep this one.
        """
        from .._display import mechanism_repr

        return mechanism_repr(self)

    def default_pose(self) -> np.ndarray:
        """A pose inside the reach: of a 41 x 41 grid over the square the maps cover (at
        orientation 0), the usable location of largest |ω| (what :meth:`plot` draws)."""
        from .._display import default_pose

        return default_pose(self)

    def plot(self, ax=None, pose=None, *, unit: str | None = None):
        """Draw the device at ``pose`` (default :meth:`default_pose`): bases, links, body and
        handle, to scale.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Where to draw; new axes by default (pyplot's in a notebook, shown inline).
        pose : array_like, optional
            The pose (radians for the orientation).
        unit : str, optional
            The study's length unit, for the axis labels.

        Returns
        -------
        matplotlib.axes.Axes
        """
        from .._display import plot_mechanism

        return plot_mechanism(self, ax, pose, unit=unit)

    def animate(self, poses=None, *, unit: str | None = None, frames: int = 24,
                interval: int = 120):
        """The device moved along a path of poses, shown in a notebook as an animation.

        Parameters
        ----------
        poses : array_like of shape (n, d), optional
            The path (radians for the orientation). Default: a closed loop of ``frames`` poses
            about :meth:`default_pose`, every one usable.
        unit : str, optional
            The study's length unit, for the labels.
        frames : int
            Poses of the default loop.
        interval : int
            Milliseconds between frames.

        Returns
        -------
        samm._display.Motion
            Displays itself (matplotlib's JavaScript player, the frames embedded: no widget
            library, offline); ``.poses`` and ``.manipulability`` hold the path and ω.
        """
        from .._display import Motion, loop_path

        path = loop_path(self, frames) if poses is None else poses
        return Motion(self, path, unit=unit, interval=interval)

    def _repr_html_(self) -> str:
        """A notebook's display: the ``[mechanism]`` table (angles in degrees) and the device
        drawn at :meth:`default_pose`. A study's display states the lengths' unit."""
        from .._display import mechanism_html

        return mechanism_html(self)

    # -- pose and actuator values ----------------------------------------------------------
    @classmethod
    def orientation_index(cls) -> int | None:
        """The index of the pose's orientation (its angle coordinate: the 3-RPR's phi), or
        None for a pose of position only (the five-bar's and the 2R arm's ``(x, y)``)."""
        return next((i for i, c in enumerate(cls.pose) if c.dimension == ANGLE), None)

    @property
    def has_orientation(self) -> bool:
        """Whether the pose has an orientation coordinate (see :meth:`orientation_index`)."""
        return self.orientation_index() is not None

    def orientation(self, pose) -> float | None:
        """The orientation (radians) of ``pose``, or None for a mechanism without one."""
        i = self.orientation_index()
        return None if i is None else float(pose[i])

    def pose_label(self, pose, *, digits: int = 3, unit: str = "") -> str:
        """A pose for a label: ``(1.2, 3.4), φ = 30°``, or ``(1.2, 3.4)`` without an
        orientation (position in ``unit`` when given; angles in degrees).

        Extra entries of ``pose`` beyond the mechanism's coordinates are ignored, so a
        generic ``(x, y, angle)`` triple labels any mechanism.
        """
        coords = list(zip(self.pose, pose, strict=False))
        where = [f"{float(v):.{digits}g}" for c, v in coords if c.dimension != ANGLE]
        text = f"({', '.join(where)})" + (f" {unit}" if unit else "")
        for c, v in coords:
            if c.dimension == ANGLE:
                text += f", {c.symbol} = {math.degrees(float(v)):.{digits}g}°"
        return text

    def check_actuators(self, values) -> np.ndarray:
        """Actuator values as float64 when each lies in its actuator's domain.

        Parameters
        ----------
        values : sequence of float
            One per actuator (``actuators``), angles in radians or degrees (an angle's domain
            is every finite value, so the unit does not matter here).

        Raises
        ------
        ActuatorValueError
            Naming the first actuator whose value is outside its domain, and the value.
        ValueError
            For a count other than one per actuator.
        """
        values = list(np.ravel(np.asarray(values, dtype=object)))
        if len(values) != len(self.actuators):
            names = " ".join(a.name for a in self.actuators)
            raise ValueError(f"mechanism {self.type} takes {len(self.actuators)} actuator"
                             f" values ({names}), got {len(values)}")
        return np.array([a.check(v) for a, v in zip(self.actuators, values, strict=True)],
                        dtype=np.float64)

    @classmethod
    def offers(cls, capability: str) -> bool:
        """Whether the mechanism declares ``capability`` (one of :data:`CAPABILITIES`)."""
        if capability not in CAPABILITIES:
            raise ValueError(f"unknown capability {capability!r} (known: "
                             f"{', '.join(sorted(CAPABILITIES))})")
        return capability in cls.capabilities

    def require(self, capability: str, what: str) -> None:
        """NotAvailableError (``what is not available for mechanism T``) unless the
        mechanism declares ``capability``."""
        if not self.offers(capability):
            self._not_available(what)

    # -- kinematics: not available unless a mechanism says otherwise --------------------------
    def _not_available(self, what: str):
        raise NotAvailableError(f"{what} is not available for mechanism {self.type}")

    def solution_modes(self, values, pose) -> dict[str, str]:
        """Names of the mode of one FK solution (``{"elbows": "+-+"}``); capability
        ``"modes"``."""
        self._not_available("solution modes")

    def default_characteristic_length(self) -> float:
        """The conditioning layer's characteristic length when none is given; capability
        ``"characteristic_length"``."""
        self._not_available("a characteristic length (its Jacobian has one unit)")

    def assembly_possible(self, values) -> np.ndarray:
        """Which rows of actuator values (m, n_actuators) can be assembled, bool (m,);
        capability ``"assembly_check"``."""
        self._not_available("an assembly check")

    def ik(self, pose) -> np.ndarray:
        """Actuator values (radians for revolute ones) of a pose ``(len(pose),)``."""
        self._not_available("inverse kinematics")

    def ik_batch(self, poses) -> np.ndarray:
        """Actuator values of many poses (m, n_pose): ndarray (m, n_actuators).

        The default calls :meth:`ik` row by row; a mechanism whose inverse kinematics is
        vectorized overrides it with the same function on every row at once (the same values).
        """
        poses = np.asarray(poses, dtype=np.float64).reshape(-1, len(self.pose))
        return np.array([np.asarray(self.ik(p), dtype=np.float64) for p in poses],
                        dtype=np.float64).reshape(-1, len(self.actuators))

    def actuators_within_limits(self, values) -> np.ndarray:
        """Whether each actuator value lies within its limits; bool ndarray (n_actuators,)."""
        self._not_available("actuator limits")

    def actuator_range(self) -> tuple[np.ndarray, np.ndarray] | None:
        """The limits ``(lo, hi)`` of the actuator values (each of shape (n_actuators,),
        radians for revolute ones), or None where the actuators have no limits (the
        engineering export states the range it uses against them)."""
        return None

    def fk(self, values) -> Solutions:
        """Every pose of the actuator values, each with its det J."""
        self._not_available("forward kinematics")

    def fk_batch(self, values) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Every pose of each row of actuator values (m, n_actuators): ``(poses, det_j, count)``
        with poses (m, k, n_pose) and det_j (m, k) padded with NaN beyond ``count`` (m,).

        The default calls :meth:`fk` row by row (so every mechanism with an FK has it; a
        mechanism overrides it with a compiled batch); a NotAvailableError without an FK.
        """
        values = np.asarray(values, dtype=np.float64)
        sols = [self.fk(row) for row in values.reshape(-1, values.shape[-1])]
        k = max([len(s) for s in sols] + [1])
        n_pose = len(self.pose)
        poses = np.full((len(sols), k, n_pose), np.nan)
        det_j = np.full((len(sols), k), np.nan)
        count = np.zeros(len(sols), dtype=np.int64)
        for i, s in enumerate(sols):
            count[i] = len(s)
            poses[i, :len(s)] = s.poses
            det_j[i, :len(s)] = s.det_j
        return poses, det_j, count

    def track_pose(self, values, previous_pose) -> tuple[np.ndarray, int]:
        """The pose of the actuator values nearest ``previous_pose``'s mode; (pose, status 0 if
        ok)."""
        self._not_available("tracking forward kinematics")

    def jacobian_at(self, pose) -> np.ndarray:
        """The Jacobian at a pose (its convention: ``jacobian_doc``)."""
        self._not_available("the Jacobian")

    def det_j_at(self, pose) -> float:
        """det J at a pose, in the mechanism's Jacobian convention (``jacobian_doc``)."""
        self._not_available("the Jacobian")

    def manipulability_at(self, pose) -> float:
        """The manipulability omega the maps use at a pose (``manipulability_doc``): zero at
        every singularity, its sign the aspect (module docstring)."""
        self._not_available("the manipulability")

    def wrench_from_forces(self, pose, forces) -> np.ndarray:
        """The handle wrench (``wrench`` components) that actuator forces/torques produce."""
        self._not_available("statics")

    def forces_for_wrench(self, pose, wrench) -> np.ndarray:
        """The actuator forces/torques that render a handle wrench."""
        self._not_available("statics")


@runtime_checkable
class Mechanism(Protocol):
    """The interface a mechanism's geometry offers to the map stage (see module docstring)."""

    type: str
    params: np.ndarray
    det_j_length_power: int

    def to_table(self) -> dict: ...

    def grid_center(self) -> tuple[float, float]: ...

    def grid_half_width(self) -> float: ...

    @property
    def kernel_id(self) -> int: ...

    def reachable_manipulability(self, poses) -> tuple[np.ndarray, np.ndarray]: ...

    def pose_layer(self, name: str, poses, options=None) -> np.ndarray: ...

    def drawing(self, pose) -> Drawing: ...
