"""The thesis's design space over three base joints, for the planar 3-DOF mechanisms in
general geometry (the 3-RRR's motor axes, the 3-PRR's rails' origins).

``space = "placement"`` (method.md §2.1, the 3-RPR's ``"thesis"`` space,
:mod:`samm.mechanisms.rpr3.space`, over a mechanism's base joints): A1 at the base frame's
origin, A2 on the x-axis from 0 to ``2 reach + h2`` in steps of ``q_step``, A3 on the square
grid ``-L + k r_step`` over ``[-L, L]^2`` with ``L = 2 reach + h1``, keeping ``|A3| <= L``.
Each mechanism says what its reach and the plate's sides are (its ``sizes``); the plate, the
links and anything else come from the study's design. The symmetry reductions and where they
do not hold exactly are in each mechanism's space module.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping

import numpy as np

from ..base import LENGTH, NamedSpace, SpaceOption, grid_length
from ..base import clean_grid as _clean

__all__ = ["SETS", "placement_space"]

SETS = ("a1_x", "a1_y", "a2_x", "a2_y", "a3_x", "a3_y")
"""The design variables the space sets: the three base joints."""

Sizes = Callable[[object], tuple[float, float, float]]


def placement_space(sizes: Sizes, doc: str, q_step: float, r_step: float) -> NamedSpace:
    """The ``"placement"`` space of a mechanism whose ``sizes(design)`` is (reach, h1, h2):
    the farthest a plate joint gets from its base joint, and the plate's sides |c_3 - c_1|,
    |c_2 - c_1|. ``q_step``, ``r_step``: the options' defaults."""

    def axes(mech, options: Mapping[str, float]) -> tuple[int, int]:
        reach, h1, h2 = sizes(mech)
        half = 2 * reach + h1
        return (grid_length(0.0, 2 * reach + h2, options["q_step"]),
                grid_length(-half, half, options["r_step"]))

    def count(mech, options: Mapping[str, float]) -> tuple[int, int]:
        """(about, at most) designs: A3 is kept within the disc inscribed in its square."""
        n_q, n_r = axes(mech, options)
        return max(1, round(n_q * math.pi / 4 * n_r * n_r)), n_q * n_r * n_r

    def enumerate_(mech, options: Mapping[str, float]) -> tuple[tuple[str, ...],
                                                               list[np.ndarray]]:
        """A1 at the origin, A2 on the x-axis, A3 on a square grid within reach."""
        n_q, n_r = axes(mech, options)
        reach, h1, _ = sizes(mech)
        half = 2 * reach + h1
        qs = _clean(np.arange(n_q) * options["q_step"], options["q_step"])
        rs = _clean(-half + options["r_step"] * np.arange(n_r), options["r_step"])
        rx, ry = np.meshgrid(rs, rs, indexing="xy")  # A3 row by row: y outer, x inner
        keep = np.hypot(rx, ry) <= half + 1e-9
        pts = np.column_stack([rx[keep], ry[keep]])
        q_col = np.repeat(qs, len(pts))
        r_cols = np.tile(pts, (len(qs), 1))
        zero = np.zeros(len(q_col))
        return SETS, [zero, zero.copy(), q_col, zero.copy(), r_cols[:, 0], r_cols[:, 1]]

    return NamedSpace(
        name="placement", doc=doc,
        options=(SpaceOption("q_step", q_step, LENGTH, "A2 step (on the x-axis)"),
                 SpaceOption("r_step", r_step, LENGTH, "A3 step (square grid)")),
        sets=SETS, enumerate=enumerate_, count=count)
