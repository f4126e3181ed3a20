"""The 3-PRR's design space over the rails' placement: the thesis's own kind of sweep.

``space = "placement"`` (the general form's; method.md §2.1, as the 3-RPR's ``"thesis"``
space, :mod:`samm.mechanisms.rpr3.space`): rail 1's origin A1 at the base frame's origin,
A2 on the x-axis from 0 to ``2 reach + h2`` in steps of ``q_step``, A3 on the square grid
``-L + k r_step`` over ``[-L, L]^2`` with ``L = 2 reach + h1``, keeping ``|A3| <= L``. Here
``reach = max_i l_i + max(|rho_min|, |rho_max|)`` is the farthest a plate joint gets from its
rail's origin, and ``h1 = |c_3 - c_1|``, ``h2 = |c_2 - c_1|`` are the plate's sides (the
3-RPR's names). The plate, the links, the stroke and the rails' angles theta_i come from the
study's design.

Symmetry reductions, as the thesis makes them: a translation of the whole base moves the
workspace with it (A1 fixed at the origin loses nothing), and a rotation of the base about A1
(A2 on the x-axis) does too *if the plate's orientation range and the rails' angles turned with
it*. They do not: the orientation range [phi_min, phi_max] and the rails' absolute angles
theta_i are fixed in the base frame, so the rotation reduction is exact only when the study's
orientation range is the full turn and the rails are given relative to the base's own
directions; otherwise it is the thesis's approximation (its 3-RPR space makes the same one,
with the leg directions free, so there only the orientation range matters). Mirror images are
not removed (a mirrored 3-PRR has mirrored rails and working modes).
"""

from __future__ import annotations

import math

import numpy as np

from .._planar.placement import placement_space

__all__ = ["PLACEMENT_SPACE", "placement_sizes"]


def placement_sizes(mech) -> tuple[float, float, float]:
    """(reach, h1, h2) of a design (module docstring)."""
    c = np.asarray(mech.plate_points)
    reach = max(mech.legs) + max(abs(mech.rho_min), abs(mech.rho_max))
    return (reach, float(math.hypot(*(c[2] - c[0]))), float(math.hypot(*(c[1] - c[0]))))


PLACEMENT_SPACE = placement_space(
    placement_sizes, "the rails' placement (method.md §2.1, the thesis's kind): A1 at the"
    " origin, A2 on the x-axis, A3 on a square grid within reach; plate, links, stroke and"
    " rail angles from the design", q_step=1.1, r_step=2.2)
