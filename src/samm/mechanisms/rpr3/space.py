"""The design variables of the planar 3-RPR mechanism and the thesis's design space.

Design variables (the candidate table's first columns, in this order; angles in degrees in
tables): ``base_p_x``, ``base_p_y``, ``base_q_x``, ``base_q_y``, ``base_r_x``, ``base_r_y``,
``h1``, ``h2``, ``beta``, ``e``, ``alpha``, ``d_min``, ``d_max``.

``space = "thesis"`` (3-RPR's default design space), method.md §2.1: P at the origin, Q on the
x-axis from 0 to ``2 d_max + h2`` in steps of ``q_step``; R on the square grid ``-L + k r_step``
over ``[-L, L]^2``, ``L = 2 d_max + h1``, keeping ``|R| <= d_max + h1 + d_max``. With the
thesis's steps (1.1, 2.2) this is 21 x 317 = 6,657 designs.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from ..base import (
    ANGLE,
    LENGTH,
    DesignVariable,
    NamedSpace,
    SearchSpace,
    SpaceOption,
    TableKey,
    VariableGroup,
    grid_length,
)
from ..base import clean_grid as _clean
from . import _params as _p

__all__ = ["KEY_GROUPS", "RPR3_VARIABLES", "TABLE_KEYS", "THESIS_SPACE", "VARIABLES",
           "thesis_search_space"]


def _point(key: str, what: str, px: int) -> tuple[DesignVariable, DesignVariable]:
    letter = key[-1].upper()
    return (DesignVariable(f"{key}_x", LENGTH, f"{letter}_x", f"x of {what}", key, 0, px),
            DesignVariable(f"{key}_y", LENGTH, f"{letter}_y", f"y of {what}", key, 1, px + 1))


VARIABLES = (
    *_point("base_p", "base joint P", _p.P_X),
    *_point("base_q", "base joint Q", _p.Q_X),
    *_point("base_r", "base joint R", _p.R_X),
    DesignVariable("h1", LENGTH, "h1", "plate side AC", "h1", None, _p.H1),
    DesignVariable("h2", LENGTH, "h2", "plate side AB", "h2", None, _p.H2),
    DesignVariable("beta", ANGLE, "β", "plate angle at A", "beta", None, _p.BETA),
    DesignVariable("e", LENGTH, "e", "handle offset from A", "e", None, _p.E),
    DesignVariable("alpha", ANGLE, "α", "handle angle from AB", "alpha", None, _p.ALPHA),
    DesignVariable("d_min", LENGTH, "d_min", "shortest leg", "d_min", None, _p.D_MIN),
    DesignVariable("d_max", LENGTH, "d_max", "longest leg", "d_max", None, _p.D_MAX),
)
RPR3_VARIABLES = tuple(v.name for v in VARIABLES)

TABLE_KEYS = (
    TableKey("type", "choice", "type"),
    TableKey("base_p", LENGTH, "base joint P"),
    TableKey("base_q", LENGTH, "base joint Q"),
    TableKey("base_r", LENGTH, "base joint R"),
    TableKey("h1", LENGTH, "plate side AC, h1"),
    TableKey("h2", LENGTH, "plate side AB, h2"),
    TableKey("beta", ANGLE, "plate angle at A, β"),
    TableKey("e", LENGTH, "handle offset, e"),
    TableKey("alpha", ANGLE, "handle angle, α"),
    TableKey("d_min", LENGTH, "shortest leg, d_min"),
    TableKey("d_max", LENGTH, "longest leg, d_max"),
)

KEY_GROUPS = (
    VariableGroup("Q", ("base_q_x", "base_q_y"), "base joint Q", "x, y"),
    VariableGroup("R", ("base_r_x", "base_r_y"), "base joint R", "x, y"),
)


def _thesis_axes(mech, options: Mapping[str, float]) -> tuple[int, int]:
    """The number of Q positions and of R grid points per axis of the thesis's space."""
    q_step, r_step = options["q_step"], options["r_step"]
    half = 2 * mech.d_max + mech.h1
    return (grid_length(0.0, 2 * mech.d_max + mech.h2, q_step),
            grid_length(-half, half, r_step))


def _thesis_count(mech, options: Mapping[str, float]) -> tuple[int, int]:
    """(about, at most) designs: R is kept within a disc inscribed in its square grid."""
    n_q, n_r = _thesis_axes(mech, options)
    return max(1, round(n_q * math.pi / 4 * n_r * n_r)), n_q * n_r * n_r


def _thesis(mech, options: Mapping[str, float]) -> tuple[tuple[str, ...], list[np.ndarray]]:
    """Q on the x-axis, R on a square grid within reach (method.md §2.1)."""
    q_step, r_step = options["q_step"], options["r_step"]
    n_q, n_r = _thesis_axes(mech, options)
    qs = _clean(np.arange(n_q) * q_step, q_step)
    half = 2 * mech.d_max + mech.h1
    rs = _clean(-half + r_step * np.arange(n_r), r_step)
    rx, ry = np.meshgrid(rs, rs, indexing="xy")  # R row by row: y outer, x inner
    keep = np.hypot(rx, ry) <= 2 * mech.d_max + mech.h1 + 1e-9
    r_pts = np.column_stack([rx[keep], ry[keep]])
    q_col = np.repeat(qs, len(r_pts))
    r_cols = np.tile(r_pts, (len(qs), 1))
    return ("base_q_x", "base_r_x", "base_r_y"), [q_col, r_cols[:, 0], r_cols[:, 1]]


THESIS_SPACE = NamedSpace(
    name="thesis",
    doc="the thesis's space (method.md §2.1): Q on the x-axis, R on a square grid within reach",
    options=(SpaceOption("q_step", 1.1, LENGTH, "Q step (on the x-axis)"),
             SpaceOption("r_step", 2.2, LENGTH, "R step (square grid)")),
    sets=("base_q_x", "base_q_y", "base_r_x", "base_r_y"),
    enumerate=_thesis,
    count=_thesis_count,
)


def thesis_search_space(mech) -> SearchSpace:
    """The thesis's space without its grid: ``base_q_x`` in ``[0, 2 d_max + h2]``, R in the disc
    ``|R| <= 2 d_max + h1`` that the grid keeps (a box ``[-L, L]^2`` and the constraint
    ``|R| - L <= 0``); Q stays on the x-axis (``base_q_y`` of the study, 0 in the thesis)."""
    half = 2 * mech.d_max + mech.h1

    def outside_disc(values: np.ndarray) -> np.ndarray:
        v = np.asarray(values, dtype=np.float64)
        return np.hypot(v[:, 1], v[:, 2]) - half

    return SearchSpace(
        bounds={"base_q_x": (0.0, 2 * mech.d_max + mech.h2), "base_r_x": (-half, half),
                "base_r_y": (-half, half)},
        constraint=outside_disc,
        doc="the thesis's space (method.md §2.1), continuous: Q on the x-axis in"
            " [0, 2 d_max + h2], R in the disc |R| <= 2 d_max + h1",
    )
