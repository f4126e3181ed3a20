"""The five-bar's named design spaces: ``symmetric`` (l1 = l2, L1 = L2) and ``bounded``
(asymmetric pantographs with a bounded total link length, mirror images once).
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from ..base import LENGTH, NamedSpace, SpaceOption, clean_grid, grid_length

__all__ = ["BOUNDED_SPACE", "SYMMETRIC_SPACE"]


def _axis(lo: float, hi: float, step: float) -> np.ndarray:
    return clean_grid(lo + step * np.arange(grid_length(lo, hi, step)), step)


def _axis_ranges(options: Mapping[str, float]) -> list[tuple[float, float, float]]:
    """The (lo, hi, step) of d, l and L."""
    return [(0.0, options["d_max"], options["d_step"]),
            (options["l_min"], options["l_max"], options["l_step"]),
            (options["L_min"], options["L_max"], options["L_step"])]


_AXIS_OPTIONS = (
    SpaceOption("d_max", 0.04, LENGTH, "largest motor distance (d starts at 0)"),
    SpaceOption("d_step", 0.01, LENGTH, "motor distance step"),
    SpaceOption("l_min", 0.04, LENGTH, "shortest proximal link"),
    SpaceOption("l_max", 0.07, LENGTH, "longest proximal link"),
    SpaceOption("l_step", 0.01, LENGTH, "proximal link step"),
    SpaceOption("L_min", 0.06, LENGTH, "shortest distal link"),
    SpaceOption("L_max", 0.09, LENGTH, "longest distal link"),
    SpaceOption("L_step", 0.01, LENGTH, "distal link step"),
)
"""The options of the axes d, l and L (:func:`_axis_ranges`), shared by both spaces."""


def _symmetric_axes(mech, options: Mapping[str, float]) -> list[np.ndarray]:
    return [_axis(*r) for r in _axis_ranges(options)]


def _symmetric_count(mech, options: Mapping[str, float]) -> tuple[int, int]:
    """Counted from the axes' lengths: nothing allocated (a step of 1e-6 over a metre is a
    count, not 15 GB of axes)."""
    n = math.prod(grid_length(*r) for r in _axis_ranges(options))
    return n, n


def _symmetric(mech, options: Mapping[str, float]) -> tuple[tuple[str, ...], list[np.ndarray]]:
    """d from 0 to d_max, l1 = l2 = l and L1 = L2 = L on their grids (d outer, L inner)."""
    d, lp, ld = (g.ravel() for g in np.meshgrid(*_symmetric_axes(mech, options), indexing="ij"))
    return ("d", "l1", "l2", "L1", "L2"), [d, lp, lp.copy(), ld, ld.copy()]


SYMMETRIC_SPACE = NamedSpace(
    name="symmetric",
    doc="symmetric pantographs: d in [0, d_max], l1 = l2 = l and L1 = L2 = L on grids",
    options=_AXIS_OPTIONS,
    sets=("d", "l1", "l2", "L1", "L2"),
    enumerate=_symmetric,
    count=_symmetric_count,
)


def _mirror_symmetric(mech) -> bool:
    """Whether the reflection about x = d/2 (the legs swapped) maps the design's settings onto
    themselves: working mode "-+" or "+-" (a reflection flips both signs and swaps them: "++"
    becomes "--"), and motor limits mirrored (q2's range = pi minus q1's)."""
    if mech.working_mode not in ("-+", "+-"):
        return False
    a, b = mech.q1_limits, mech.q2_limits
    if a is None or b is None:
        return a is None and b is None
    return bool(np.allclose([np.pi - a[1], np.pi - a[0]], b, rtol=0, atol=1e-12))


def _bounded_axes(mech, options: Mapping[str, float]) -> list[np.ndarray]:
    d, lp, ld = _symmetric_axes(mech, options)
    return [d, lp, lp, ld, ld]


def _bounded_count(mech, options: Mapping[str, float]) -> tuple[int, int]:
    """(the number of designs, the grid product: its upper bound), without enumerating the
    five-variable product: for each (l1, l2), the (L1, L2) pairs within the rest of the total
    are counted on the sorted sums of the L pairs."""
    n_d, n_l, n_ld = (grid_length(*r) for r in _axis_ranges(options))
    at_most = n_d * n_l * n_l * n_ld * n_ld
    if n_ld ** 2 > 4_000_000 or n_l ** 2 > 4_000_000:  # too large to count: halve
        return at_most // 2, at_most
    axes = _bounded_axes(mech, options)
    lp, ld = axes[1], axes[3]
    a, b = np.meshgrid(ld, ld, indexing="ij")
    every = np.sort((a + b).ravel())
    ordered = np.sort((a + b)[a <= b])
    l1, l2 = (g.ravel() for g in np.meshgrid(lp, lp, indexing="ij"))
    rest = options["total_max"] * (1 + 1e-12) - (l1 + l2)
    n_every = np.searchsorted(every, rest, side="right")
    if _mirror_symmetric(mech):
        n_ordered = np.searchsorted(ordered, rest, side="right")
        n = int(np.sum(np.where(l1 < l2, n_every, 0)) + np.sum(np.where(l1 == l2, n_ordered, 0)))
    else:
        n = int(np.sum(n_every))
    return n * len(axes[0]), at_most


def _bounded(mech, options: Mapping[str, float]) -> tuple[tuple[str, ...], list[np.ndarray]]:
    """d, l1, l2, L1, L2 each on its grid (asymmetric designs, d outer, L2 inner), keeping those
    with l1 + l2 + L1 + L2 <= total_max and, of a design and its mirror image (the legs
    swapped: the same workspace reflected about x = d/2), the one with (l1, L1) <= (l2, L2)
    -- when the reflection keeps the design's modes and limits (:func:`_mirror_symmetric`)."""
    cols = [g.ravel() for g in np.meshgrid(*_bounded_axes(mech, options), indexing="ij")]
    _, l1, l2, L1, L2 = cols
    total = l1 + l2 + L1 + L2
    keep = total <= options["total_max"] * (1 + 1e-12)
    if _mirror_symmetric(mech):
        keep &= (l1 < l2) | ((l1 == l2) & (L1 <= L2))
    return ("d", "l1", "l2", "L1", "L2"), [c[keep] for c in cols]


BOUNDED_SPACE = NamedSpace(
    name="bounded",
    doc="asymmetric pantographs with bounded total link length: d in [0, d_max], l1, l2 and"
        " L1, L2 on grids, l1 + l2 + L1 + L2 <= total_max, mirror images once (when the"
        " modes and limits are mirror-symmetric)",
    options=(*_AXIS_OPTIONS,
             SpaceOption("total_max", 0.26, LENGTH,
                         "largest total link length l1 + l2 + L1 + L2")),
    sets=("d", "l1", "l2", "L1", "L2"),
    enumerate=_bounded,
    count=_bounded_count,
)
