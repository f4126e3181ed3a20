"""The mechanism protocol's value types: dimensions, actuator domains, capabilities, design
variables, study-table keys, design spaces, coordinates, actuators, FK solutions and drawings.

Private: import them from :mod:`samm.mechanisms.base`, which re-exports every name (the
protocol itself, :class:`~samm.mechanisms.base.MechanismBase`, is documented there).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ActuatorValueError, MechanismTypeError

LENGTH = "length"
ANGLE = "angle"
DIMENSIONLESS = "dimensionless"
DIMENSIONS = (LENGTH, ANGLE, DIMENSIONLESS)
_ACTUATOR_KINDS = {"prismatic": LENGTH, "revolute": ANGLE}
# The values an actuator takes: "positive" (a leg length: > 0), "signed" (a slider position
# along its rail: any finite real), "angle" (a joint angle: any finite real, radians in the
# Python API, degrees on the command line).
ACTUATOR_DOMAINS = {"prismatic": ("positive", "signed"), "revolute": ("angle",)}
# What a mechanism may offer beyond its maps (``capabilities``): inverse kinematics ("ik"),
# actuator limits ("limits"), every forward-kinematics solution ("fk"), tracking FK
# ("tracking"), the Jacobian and det J ("jacobian"), statics both ways ("statics", which the
# force layers and `samm force` need), a name for each FK solution's mode ("modes":
# solution_modes()), a characteristic length for the conditioning layer
# ("characteristic_length": default_characteristic_length()), a test of which actuator values
# can be assembled ("assembly_check": assembly_possible()) and the cusp check over the actuator
# range ("cusps": samm.analysis.cusps).
CAPABILITIES = frozenset({"ik", "limits", "fk", "tracking", "jacobian", "statics", "modes",
                          "characteristic_length", "assembly_check", "cusps"})


def _check_dimension(owner: str, dimension: str) -> None:
    if dimension not in DIMENSIONS:
        raise ValueError(f"{owner}: dimension {dimension!r} is not one of {', '.join(DIMENSIONS)}")


def grid_length(lo: float, hi: float, step: float) -> int:
    """The number of grid values ``lo, lo + step, ...`` up to ``hi``, counted (nothing
    allocated); at least 1. A span of more steps than a float holds (a step of 1e-300) counts
    10**30: beyond any budget, still an integer to compare and to print."""
    span = (hi - lo) / step
    if not math.isfinite(span) or span > 1e30:
        return 10**30
    return max(0, math.floor(span + 1e-9)) + 1


def clean_grid(values: np.ndarray, step: float) -> np.ndarray:
    """Round grid values to 12 significant digits of the step (2.2, not 2.199999999999992)."""
    digits = max(0, 12 - math.floor(math.log10(step)))
    return np.round(values, min(digits, 15))


@dataclass(frozen=True)
class DesignVariable:
    """One scalar design variable: a column of the candidate table.

    Attributes
    ----------
    name : str
        The column name, also the key of ``[design.vary]`` (e.g. ``"base_x"``).
    dimension : str
        ``"length"``, ``"angle"`` (degrees in tables and files, radians in the kernels) or
        ``"dimensionless"``.
    symbol : str
        A short label (``"B_x"``).
    doc : str
        What it is, in a few words (``"x of the base joint"``).
    key : str
        The ``[mechanism]`` table key it sets (``"base"``).
    index : int, tuple of int or None
        Which component of a point-valued key it is (0: x, 1: y), or of a list of points
        (``(1, 0)``: the second point's x); None for a scalar key.
    param : int
        Its index in the mechanism's kernel parameter vector ``params`` (-1 when ``links``
        gives its parameters).
    links : tuple of (int, float, float)
        A variable that sets several kernel parameters (a symmetric shortcut: a base radius
        sets every base joint's coordinates): ``(index, scale, offset)`` each, the parameter
        ``params[index] = scale * value + offset`` (value in radians for an angle); empty:
        ``params[param] = value``.
    """

    name: str
    dimension: str
    symbol: str
    doc: str
    key: str
    index: int | tuple[int, ...] | None = None
    param: int = -1
    links: tuple[tuple[int, float, float], ...] = ()

    def __post_init__(self):
        _check_dimension(f"design variable {self.name}", self.dimension)

    @property
    def degrees(self) -> bool:
        """Whether tables hold it in degrees (an angle)."""
        return self.dimension == ANGLE


@dataclass(frozen=True)
class TableKey:
    """One key of a mechanism's ``[mechanism]`` table.

    Attributes
    ----------
    name : str
    dimension : str
        One of :data:`DIMENSIONS`, or ``"choice"`` for a string (``type``, ``elbow``); a
        point-valued key (``[x, y]``) has the dimension of its coordinates.
    label : str
        What it is, for a reader (``"first link, a1"``).
    """

    name: str
    dimension: str
    label: str


@dataclass(frozen=True)
class VariableGroup:
    """Design variables shown together, e.g. a base joint B = (base_x, base_y).

    Attributes
    ----------
    symbol : str
        Its label (``"Q"``).
    names : tuple of str
        Its design variables, in order.
    doc : str
        What it is (``"base joint Q"``).
    axes : str
        The components' names for a table header (``"x, y"``), empty for one variable.
    """

    symbol: str
    names: tuple[str, ...]
    doc: str = ""
    axes: str = ""

    def format(self, row: Mapping[str, object], fmt: Callable[[float], str] | None = None) -> str:
        """The group's values in ``row``: ``2.2`` for one variable, ``(2.2, 0)`` for several."""
        fmt = _g if fmt is None else fmt
        values = [fmt(float(row[n])) for n in self.names]
        return values[0] if len(values) == 1 else f"({', '.join(values)})"

    @property
    def header(self) -> str:
        """A table header: ``Q (x, y)``, or the symbol alone."""
        return f"{self.symbol} ({self.axes})" if self.axes else self.symbol


@dataclass(frozen=True)
class SpaceOption:
    """A positive number of a named design space's ``[design]`` table (e.g. ``q_step``)."""

    name: str
    default: float
    dimension: str
    doc: str


@dataclass(frozen=True)
class NamedSpace:
    """A mechanism's own design space (``[design] space = NAME``), beyond the generic grid.

    Attributes
    ----------
    name : str
    doc : str
    options : tuple of SpaceOption
        Its keys in the ``[design]`` table, each a positive number with a default.
    sets : tuple of str
        The design variables it sets (they cannot also be in ``[design.vary]``).
    enumerate : callable
        ``enumerate(mechanism, options) -> (names, columns)``: the variables it sets, in order,
        and one ndarray of values (table units) per variable, one entry per design.
    count : callable or None
        ``count(mechanism, options) -> (about, at_most)``: the number of designs (an estimate)
        and an upper bound of it, computed without enumerating, so that a space too large is
        refused before it is built; None: the space is small by construction (it is
        enumerated to count it).
    """

    name: str
    doc: str
    options: tuple[SpaceOption, ...]
    sets: tuple[str, ...]
    enumerate: Callable[[Any, Mapping[str, float]], tuple[tuple[str, ...], list[np.ndarray]]]
    count: Callable[[Any, Mapping[str, float]], tuple[int, int]] | None = None


@dataclass(frozen=True)
class SearchSpace:
    """A mechanism's default space for a continuous search (``[design] strategy = "nsga2"``).

    Attributes
    ----------
    bounds : mapping of str to (float, float)
        The searched design variables and their bounds (table units), in order.
    constraint : callable or None
        ``constraint(values) -> ndarray of shape (n,)``: a violation of the space's own shape
        for each row of ``values`` (columns in the order of ``bounds``), feasible where <= 0
        (pymoo's convention); None: the box is the whole space.
    doc : str
        What the space is (for the summary and the docs).
    """

    bounds: Mapping[str, tuple[float, float]]
    constraint: Callable[[np.ndarray], np.ndarray] | None = None
    doc: str = ""


_SYMBOLS = {"phi": "φ", "theta": "θ"}


@dataclass(frozen=True)
class Coordinate:
    """A named coordinate of a pose or a wrench, with its dimension (``"force"``, ...)."""

    name: str
    dimension: str

    @property
    def symbol(self) -> str:
        """Its label in figures: ``φ`` for ``phi``, the name otherwise."""
        return _SYMBOLS.get(self.name, self.name)


@dataclass(frozen=True)
class Actuator:
    """An actuated joint: its name (``"d1"``), kind (``"prismatic"`` or ``"revolute"``) and
    domain, the values it takes (:data:`ACTUATOR_DOMAINS`): ``"positive"`` (a leg length, the
    default of a prismatic actuator), ``"signed"`` (a slider position, any finite real) or
    ``"angle"`` (a revolute joint's, any finite angle)."""

    name: str
    kind: str
    domain: str = ""

    def __post_init__(self):
        if self.kind not in _ACTUATOR_KINDS:
            raise ValueError(f"actuator {self.name}: kind {self.kind!r} is not prismatic or"
                             " revolute")
        if not self.domain:
            object.__setattr__(self, "domain", ACTUATOR_DOMAINS[self.kind][0])
        if self.domain not in ACTUATOR_DOMAINS[self.kind]:
            raise ValueError(f"actuator {self.name}: domain {self.domain!r} is not one of"
                             f" {', '.join(ACTUATOR_DOMAINS[self.kind])} (a {self.kind}"
                             " actuator)")

    @property
    def dimension(self) -> str:
        """``"length"`` for a prismatic actuator, ``"angle"`` for a revolute one."""
        return _ACTUATOR_KINDS[self.kind]

    def check(self, value: object) -> float:
        """``value`` as a float when it lies in the domain.

        Raises
        ------
        ActuatorValueError
            Naming the actuator and the value: not a finite number, or a leg length that is
            not positive.
        """
        try:
            v = float(value)  # type: ignore[arg-type]
        except (TypeError, ValueError):
            raise ActuatorValueError(self.name, value, "must be a number") from None
        if not math.isfinite(v):
            raise ActuatorValueError(self.name, v, "must be finite")
        if self.domain == "positive" and v <= 0.0:
            raise ActuatorValueError(self.name, v, "must be positive (a leg length)")
        return v


@dataclass(frozen=True)
class Solutions:
    """Every pose (assembly mode) of one set of actuator values.

    Attributes
    ----------
    poses : ndarray of shape (n, n_pose)
        Poses (angles in radians, in (-pi, pi]); ``n`` may be 0 (cannot be assembled).
    det_j : ndarray of shape (n,)
        det J of each pose (its sign tells the assembly mode or elbow branch).
    """

    poses: np.ndarray
    det_j: np.ndarray

    def __len__(self) -> int:
        return len(self.poses)


@dataclass(frozen=True)
class BatchSolutions:
    """Forward kinematics of many rows of actuator values (a compiled ``fk_batch``).

    Attributes
    ----------
    poses : ndarray of shape (m, k, n_pose)
        Row i holds ``count[i]`` poses, sorted by phi, then NaN.
    det_j : ndarray of shape (m, k)
    count : ndarray of shape (m,)
        Number of real assembly modes (0 when the values cannot be assembled).
    modes : ndarray of shape (m, k, n_signs) or None
        The mode signs of each pose where the mechanism names them (the 3-RRR's and the
        3-PRR's (sign det A, sign b_1, sign b_2, sign b_3)); None for the 3-RPR.
    """

    poses: np.ndarray
    det_j: np.ndarray
    count: np.ndarray
    modes: np.ndarray | None = None

    def __getitem__(self, i: int) -> Solutions:
        n = int(self.count[i])
        return Solutions(self.poses[i, :n].copy(), self.det_j[i, :n].copy())


@dataclass(frozen=True)
class Drawing:
    """What to draw of a device at one pose (physical coordinates).

    Attributes
    ----------
    bases : ndarray of shape (n, 2)
        Fixed joints (drawn as ground symbols).
    links : list of ndarray of shape (2, 2)
        Segments: legs or arm links.
    body : ndarray of shape (m, 2)
        A closed polygon for the moving body (the plate), possibly empty.
    handle : ndarray of shape (2,)
        The point the user holds.
    label : str
        What the links and body are, for a legend (``"legs and plate"``).
    base_labels : tuple of str
        A name per base joint (``("P", "Q", "R")``); empty: numbered.
    body_labels : tuple of str
        A name per vertex of ``body`` (``("A", "B", "C")``); empty: numbered.
    """

    bases: np.ndarray
    links: list
    body: np.ndarray
    handle: np.ndarray
    label: str = "links"
    base_labels: tuple[str, ...] = ()
    body_labels: tuple[str, ...] = ()


def _g(v: float) -> str:
    return f"{v:g}"


def require_instance(obj, cls: type, what: str, expected: str) -> None:
    """MechanismTypeError unless ``obj`` is a ``cls``: a mechanism's public functions call it
    first, so another mechanism's parameters are never read by its kernels.

    ``what`` names the function, ``expected`` the design it needs (``"a 3-RPR design
    (samm.mechanisms.rpr3.Rpr3)"``).
    """
    if not isinstance(obj, cls):
        kind = getattr(obj, "type", None)
        got = f"a {type(obj).__name__}" + (f" (mechanism {kind})" if isinstance(kind, str)
                                           else "")
        raise MechanismTypeError(f"{what} needs {expected}, got {got}")
