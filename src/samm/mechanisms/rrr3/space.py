"""The 3-RRR's design variables (both forms), table keys and the placement design space.

Two forms of one mechanism (:class:`samm.mechanisms.rrr3.Rrr3`):

- the **symmetric** form (``base_radius``, ``plate_radius``, ``l1``, ``l2`` numbers): design
  variables ``base_radius``, ``plate_radius``, ``l1``, ``l2``, each setting several kernel
  parameters through :attr:`~samm.mechanisms.base.DesignVariable.links` (a base radius R_b sets
  the six coordinates ``A_i = R_b u(a_i)``, a = 210, 330, 90 degrees; l1 sets the three legs'
  l1_i); no named space (the generic ``"grid"``);
- the **general** form (``base_joints``, ``plate_joints``, ``l1``/``l2`` one number or three):
  design variables ``a1_x, a1_y, a2_x, a2_y, a3_x, a3_y`` (the base joints, key
  ``base_joints``), ``c1_x ... c3_y`` (the plate joints in the plate frame, key
  ``plate_joints``) and the common lengths ``l1``, ``l2`` (each sets the three legs; a design
  whose legs differ reports NaN in that column).

``space = "placement"`` (the general form's; the thesis's own, method.md §2.1, as the 3-RPR's
``"thesis"``): A1 at the origin, A2 on the x-axis from 0 to ``2 reach + h2`` in steps of
``q_step``, A3 on the square grid ``-L + k r_step`` over ``[-L, L]^2``, ``L = 2 reach + h1``,
keeping ``|A3| <= L``; reach = max_i (l1_i + l2_i), the longest leg span; h1 = |c_3 - c_1|,
h2 = |c_2 - c_1|, the plate's sides; plate and links from the study's design.

Symmetry reductions, as the thesis makes them: a translation of the base moves the workspace
with it (A1 at the origin loses nothing), and a rotation of the base turns the workspace with
it, so A2 is put on the x-axis -- exactly so only if the plate's orientation range turns with
the base; samm's orientation range is fixed in the base frame, so a rotated design sees its
orientation range shifted by the rotation, and the reduction to A2 on the +x axis holds
exactly only for a full-turn (or symmetric about the rotation) range. The thesis makes the
same reduction. The mirror image (A3 below the x-axis) is kept: with the working mode fixed
it is a different design.
"""

from __future__ import annotations

import numpy as np

from .._planar.placement import placement_space
from .._planar.shortcut import circle_links
from ..base import LENGTH, DesignVariable, TableKey, VariableGroup
from . import _params as _p

__all__ = ["GENERAL_GROUPS", "GENERAL_VARIABLES", "PLACEMENT_SPACE", "SYMMETRIC_GROUPS",
           "SYMMETRIC_VARIABLES", "TABLE_KEYS"]

_LEGS1 = tuple((_p.L1A + i, 1.0, 0.0) for i in range(3))
_LEGS2 = tuple((_p.L2A + i, 1.0, 0.0) for i in range(3))


SYMMETRIC_VARIABLES = (
    DesignVariable("base_radius", LENGTH, "R_b", "radius of the motors' circle", "base_radius",
                   None, -1, circle_links(_p.A1X)),
    DesignVariable("plate_radius", LENGTH, "R_p", "radius of the plate joints' circle",
                   "plate_radius", None, -1, circle_links(_p.C1X)),
    DesignVariable("l1", LENGTH, "l1", "proximal links", "l1", None, -1, _LEGS1),
    DesignVariable("l2", LENGTH, "l2", "distal links", "l2", None, -1, _LEGS2),
)


def _points(prefix: str, key: str, what: str, first: int) -> tuple[DesignVariable, ...]:
    out = []
    for i in range(3):
        for c, axis in enumerate("xy"):
            out.append(DesignVariable(f"{prefix}{i + 1}_{axis}", LENGTH,
                                      f"{prefix.upper()}{i + 1}_{axis}",
                                      f"{axis} of {what} {i + 1}", key, (i, c),
                                      first + 2 * i + c))
    return tuple(out)


GENERAL_VARIABLES = (
    *_points("a", "base_joints", "base joint (motor axis)", _p.A1X),
    *_points("c", "plate_joints", "plate joint (plate frame)", _p.C1X),
    DesignVariable("l1", LENGTH, "l1", "proximal links (every leg; NaN where they differ)",
                   "l1", None, -1, _LEGS1),
    DesignVariable("l2", LENGTH, "l2", "distal links (every leg; NaN where they differ)",
                   "l2", None, -1, _LEGS2),
)

TABLE_KEYS = (TableKey("type", "choice", "type"),
              TableKey("base_radius", LENGTH, "radius of the motors' circle, R_b"),
              TableKey("plate_radius", LENGTH, "radius of the plate joints' circle, R_p"),
              TableKey("base_joints", LENGTH, "base joints A1, A2, A3 (the motors' axes)"),
              TableKey("plate_joints", LENGTH, "plate joints c1, c2, c3 (plate frame)"),
              TableKey("l1", LENGTH, "proximal links, l1 (one or one per leg)"),
              TableKey("l2", LENGTH, "distal links, l2 (one or one per leg)"),
              TableKey("working_mode", "choice", "working mode (signs of b1, b2, b3)"),
              TableKey("assembly_mode", "choice", "assembly mode (sign of det A)"),
              TableKey("min_transmission", "dimensionless",
                       "type-2 margin, least normalized |det A|"),
              TableKey("q1_limits", "angle", "motor 1 angle range [lo, hi]"),
              TableKey("q2_limits", "angle", "motor 2 angle range [lo, hi]"),
              TableKey("q3_limits", "angle", "motor 3 angle range [lo, hi]"))

SYMMETRIC_GROUPS = (VariableGroup("R_b", ("base_radius",), "radius of the motors' circle"),
                    VariableGroup("R_p", ("plate_radius",), "radius of the plate"),
                    VariableGroup("l", ("l1", "l2"), "proximal and distal links"))
GENERAL_GROUPS = (VariableGroup("A1", ("a1_x", "a1_y"), "base joint A1", "x, y"),
                  VariableGroup("A2", ("a2_x", "a2_y"), "base joint A2", "x, y"),
                  VariableGroup("A3", ("a3_x", "a3_y"), "base joint A3", "x, y"),
                  VariableGroup("l", ("l1", "l2"), "proximal and distal links"))


def _sizes(mech) -> tuple[float, float, float]:
    """(reach, h1, h2): the longest leg span max_i (l1_i + l2_i) and the plate's sides."""
    c = np.asarray(mech.plate_xy)
    reach = max(a + b for a, b in zip(mech.l1_legs, mech.l2_legs, strict=True))
    return (float(reach), float(np.hypot(*(c[2] - c[0]))), float(np.hypot(*(c[1] - c[0]))))


PLACEMENT_SPACE = placement_space(
    _sizes, "the thesis's placement space (method.md §2.1): A1 at the origin, A2 on the x-axis,"
    " A3 on a square grid within reach", q_step=1.0, r_step=2.0)
