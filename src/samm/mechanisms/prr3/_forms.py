"""The 3-PRR's two forms: the symmetric shortcut keys and the general geometry they expand to.

The kernels read the general geometry only (:mod:`samm.mechanisms.prr3._params`): the rails'
origins A_i, their absolute angles theta_i, the plate joints c_i and the links l_i. The
symmetric keys expand exactly, here and in :meth:`~samm.mechanisms.base.MechanismBase.pack`
(through the design variables' ``links``), by the same floating-point operations::

    A_i = (cos a_i R_b + 0, sin a_i R_b + 0)     c_i = (cos a_i R_p + 0, sin a_i R_p + 0)
    theta_i = 1 gamma + a_i                       l_i = 1 l + 0

with ``a = (210, 330, 90)`` degrees (``cos a_i``, ``sin a_i`` the exact constants of
:mod:`samm.mechanisms._planar.circle`), so a symmetric design and the general design with the
expanded numbers have the same ``params`` bit for bit.

This module holds the expansion, the checks of the general keys (each error names its key),
and both forms' design variables, table keys and key groups.
"""

from __future__ import annotations

import math

import numpy as np

from ..._checks import finite_number, positive_number
from ...errors import ConfigError
from .._planar.shortcut import circle_links
from ..base import ANGLE, LENGTH, DesignVariable, TableKey, VariableGroup
from . import _params as _p

__all__ = ["ANGLES", "GENERAL_GROUPS", "GENERAL_VARIABLES", "KEYS", "SYMMETRIC_GROUPS",
           "SYMMETRIC_VARIABLES", "TABLE_KEYS", "check_points", "expand_rails",
           "legs_of", "plate_rho"]

ANGLES = (math.radians(210.0), math.radians(330.0), math.radians(90.0))
KEYS = ("type", "base_radius", "plate_radius", "l", "rail_angle", "base_joints", "rail_angles",
        "plate_joints", "rho_min", "rho_max", "working_mode", "assembly_mode",
        "min_transmission")


def expand_rails(gamma: float) -> tuple[float, float, float]:
    """The absolute rail angles ``theta_i = a_i + gamma`` (radians), as ``pack``'s links."""
    return tuple(1.0 * gamma + ANGLES[i] for i in range(3))


def check_points(key: str, value) -> tuple[tuple[float, float], ...]:
    """Three points ``[[x, y], [x, y], [x, y]]`` as a tuple of float pairs; ConfigError naming
    ``key`` otherwise."""
    try:
        rows = [list(p) for p in value]
        ok = len(rows) == 3 and all(len(r) == 2 for r in rows)
    except TypeError:
        ok = False
    if not ok:
        raise ConfigError(key, value, "must be three points [[x, y], [x, y], [x, y]]")
    return tuple((finite_number(f"{key}[{i}][0]", r[0]), finite_number(f"{key}[{i}][1]", r[1]))
                 for i, r in enumerate(rows))


def check_three(key: str, value, positive: bool) -> tuple[float, float, float]:
    """Three numbers (a list) as floats; ConfigError naming ``key`` otherwise."""
    try:
        items = list(value)
    except TypeError:
        items = None
    if items is None or len(items) != 3:
        raise ConfigError(key, value, "must be one number or three numbers [a, b, c]")
    check = positive_number if positive else finite_number
    return tuple(check(f"{key}[{i}]", v) for i, v in enumerate(items))


def legs_of(value) -> tuple[float, float, float]:
    """``l`` as three positive lengths: one number for every leg, or three."""
    if value is None:
        raise ConfigError("l", None, "is required (one length, or three [l1, l2, l3])")
    if isinstance(value, list | tuple | np.ndarray):
        return check_three("l", value, True)
    v = positive_number("l", value)
    return (v, v, v)


def plate_rho(c) -> float:
    """max_i |c_i| (the kernels' ``plate_rho``, the same operations)."""
    return max(math.sqrt(x * x + y * y) for x, y in c)


def check_plate(c) -> None:
    """A plate whose three joints are collinear (or two coincide) is refused."""
    (x1, y1), (x2, y2), (x3, y3) = c
    cross = (x2 - x1) * (y3 - y1) - (y2 - y1) * (x3 - x1)
    size = max(abs(v) for p in c for v in p)
    if not abs(cross) > 1e-12 * size * size:
        raise ConfigError("plate_joints", [list(p) for p in c],
                          "must be a triangle (the three joints are collinear)")


_LEGS = tuple((_p.L1 + i, 1.0, 0.0) for i in range(3))
_STROKE = (DesignVariable("rho_min", LENGTH, "ρ_min", "stroke start", "rho_min", None,
                          _p.RHO_MIN),
           DesignVariable("rho_max", LENGTH, "ρ_max", "stroke end", "rho_max", None, _p.RHO_MAX))

SYMMETRIC_VARIABLES = (
    DesignVariable("base_radius", LENGTH, "R_b", "radius of the rails' base points",
                   "base_radius", None, -1, circle_links(_p.A1_X)),
    DesignVariable("plate_radius", LENGTH, "R_p", "radius of the plate joints' circle",
                   "plate_radius", None, -1, circle_links(_p.C1_X)),
    DesignVariable("l", LENGTH, "l", "distal links", "l", None, -1, _LEGS),
    DesignVariable("rail_angle", ANGLE, "γ", "rail direction from the radial one",
                   "rail_angle", None, -1, tuple((_p.TH1 + i, 1.0, ANGLES[i])
                                                 for i in range(3))),
    *_STROKE,
)


def _point(key: str, letter: str, i: int, what: str, first: int):
    return (DesignVariable(f"{letter.lower()}{i + 1}_x", LENGTH, f"{letter}{i + 1}_x",
                           f"x of {what} {i + 1}", key, (i, 0), first + 2 * i),
            DesignVariable(f"{letter.lower()}{i + 1}_y", LENGTH, f"{letter}{i + 1}_y",
                           f"y of {what} {i + 1}", key, (i, 1), first + 2 * i + 1))


GENERAL_VARIABLES = (
    *(v for i in range(3) for v in _point("base_joints", "A", i, "rail origin", _p.A1_X)),
    *(DesignVariable(f"theta{i + 1}", ANGLE, f"θ{i + 1}", f"rail {i + 1}'s angle from +x",
                     "rail_angles", i, _p.TH1 + i) for i in range(3)),
    *(v for i in range(3) for v in _point("plate_joints", "C", i, "plate joint", _p.C1_X)),
    DesignVariable("l", LENGTH, "l", "distal links (every leg; NaN where they differ)", "l",
                   None, -1, _LEGS),
    *_STROKE,
)

TABLE_KEYS = (
    TableKey("type", "choice", "type"),
    TableKey("base_radius", LENGTH, "radius of the rails' base points, R_b"),
    TableKey("plate_radius", LENGTH, "radius of the plate joints' circle, R_p"),
    TableKey("l", LENGTH, "distal links, l (one, or three: l1, l2, l3)"),
    TableKey("rail_angle", ANGLE, "rail direction from the radial one, γ"),
    TableKey("base_joints", LENGTH, "the rails' origins A1, A2, A3 [[x, y], ...]"),
    TableKey("rail_angles", ANGLE, "the rails' directions θ1, θ2, θ3 from +x"),
    TableKey("plate_joints", LENGTH, "the plate joints c1, c2, c3 in the plate frame"),
    TableKey("rho_min", LENGTH, "stroke start, ρ_min"),
    TableKey("rho_max", LENGTH, "stroke end, ρ_max"),
    TableKey("working_mode", "choice", "working mode (signs of b1, b2, b3)"),
    TableKey("assembly_mode", "choice", "assembly mode (sign of det A)"),
    TableKey("min_transmission", "dimensionless",
             "type-1 margin, least |cos| between distal link and rail"))

SYMMETRIC_GROUPS = (VariableGroup("R_b", ("base_radius",), "radius of the rails' base points"),
                    VariableGroup("R_p", ("plate_radius",), "radius of the plate"),
                    VariableGroup("l", ("l",), "distal links"),
                    VariableGroup("γ", ("rail_angle",), "rail angle"),
                    VariableGroup("ρ", ("rho_min", "rho_max"), "stroke", "min, max"))
GENERAL_GROUPS = (
    *(VariableGroup(f"A{i + 1}", (f"a{i + 1}_x", f"a{i + 1}_y"), f"rail origin {i + 1}", "x, y")
      for i in range(3)),
    VariableGroup("θ", ("theta1", "theta2", "theta3"), "rail angles", "1, 2, 3"),
    VariableGroup("c", tuple(f"c{i + 1}_{a}" for i in range(3) for a in "xy"), "plate joints"),
    VariableGroup("l", ("l",), "distal links"),
    VariableGroup("ρ", ("rho_min", "rho_max"), "stroke", "min, max"))
