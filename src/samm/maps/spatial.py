"""The manipulability map of a spatial mechanism over an (x, y, z) grid (issue 35).

A spatial mechanism (``spatial = True``: the Delta) gives the box its handle can reach
(``spatial_box()``) and its compiled map over a regular grid (``omega_grid()``); this module
lays the grid over the box and bounds the work before anything is allocated. The grid's points
are the multiples of the step that cover the box (``x = k·step``, so the origin is a grid point
and two maps at one step share their points): ``k`` from ``floor(lo / step)`` to
``ceil(hi / step)`` on each axis. The map holds omega where every leg reaches the point in the
design's working modes and ``|omega| >= threshold``, and 0 elsewhere, the planar maps' rule
(method.md §2.2), so that the 3-D workspaces (:mod:`samm.workspaces.spatial`) are its
connected regions of one sign.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._checks import check_memory
from ..errors import ConfigError, NotAvailableError

__all__ = ["SPATIAL_BYTES_PER_POINT", "SpatialMap", "spatial_axes", "spatial_map"]

SPATIAL_BYTES_PER_POINT = 13
"""Bytes one grid point of a 3-D map and its workspaces costs: its float64 value, its int32
label and the labelling's int8 scratch (beside them, the kernels' per-column tables)."""


@dataclass(frozen=True, eq=False)
class SpatialMap:
    """A map over an (x, y, z) grid of handle positions.

    Attributes
    ----------
    values : ndarray of shape (nz, ny, nx)
        ``values[iz, iy, ix]`` at ``(xs[ix], ys[iy], zs[iz])``: omega where usable, else 0.
    xs, ys, zs : ndarray
        The grid's axes (the study's length unit).
    step : float
        The grid step, the same along the three axes.
    threshold : float
        The ill-conditioning threshold T on |omega| used.
    """

    values: np.ndarray
    xs: np.ndarray
    ys: np.ndarray
    zs: np.ndarray
    step: float
    threshold: float

    @property
    def origin(self) -> tuple[float, float, float]:
        """The grid point of index (0, 0, 0)."""
        return (float(self.xs[0]), float(self.ys[0]), float(self.zs[0]))

    @property
    def shape(self) -> tuple[int, int, int]:
        """``(nz, ny, nx)``."""
        return self.values.shape

    @property
    def usable_fraction(self) -> float:
        """The fraction of the grid's points that are usable (omega != 0)."""
        return float(np.count_nonzero(self.values)) / max(1, self.values.size)


def _check_step(key: str, step) -> float:
    if isinstance(step, bool) or not isinstance(step, int | float) \
            or not (math.isfinite(step) and step > 0.0):
        raise ConfigError(key, step, "must be a finite length > 0")
    return float(step)


def spatial_axes(mech, step: float, *, key: str = "workspace.h_step"):
    """The grid axes ``(xs, ys, zs)`` over ``mech``'s reach box at ``step`` (module
    docstring), counted and checked against the memory limit (a ConfigError naming ``key``)
    before they are built."""
    if not getattr(mech, "spatial", False):
        raise NotAvailableError(f"a map over (x, y, z) is not available for mechanism"
                                f" {mech.type}: it is planar (samm.maps maps it)")
    step = _check_step(key, step)
    lo, hi = (np.asarray(v, dtype=np.float64) for v in mech.spatial_box())
    if not np.all(lo <= hi):
        raise ConfigError("mechanism", mech.to_table(), "its legs reach no common point")
    k0 = [math.floor(v / step) for v in lo]
    k1 = [math.ceil(v / step) for v in hi]
    counts = [b - a + 1 for a, b in zip(k0, k1, strict=True)]
    total = float(counts[0]) * counts[1] * counts[2]
    check_memory(key, step, total * SPATIAL_BYTES_PER_POINT,
                 f"the map of {counts[0]:,} x {counts[1]:,} x {counts[2]:,} grid points x"
                 f" {SPATIAL_BYTES_PER_POINT} bytes needs")
    # x0 + step * i, as the kernels compute each point (x0 = k0 step)
    return tuple(a * step + step * np.arange(n, dtype=np.float64)
                 for a, n in zip(k0, counts, strict=True))


def spatial_map(mech, step: float, threshold: float = 0.0, *,
                key: str = "workspace.h_step") -> SpatialMap:
    """The manipulability map of a spatial mechanism over its reach box.

    Parameters
    ----------
    mech : MechanismBase
        A spatial mechanism (``spatial = True``).
    step : float
        The grid step (the study's length unit), the same along x, y and z.
    threshold : float, optional
        The ill-conditioning threshold T: points with ``|omega| < T`` are unusable (0).
    key : str, optional
        The study key ``step`` came from, named in errors.

    Returns
    -------
    SpatialMap

    Raises
    ------
    NotAvailableError
        For a planar mechanism.
    ConfigError
        For a step that is not a positive finite length, a negative threshold, or a map beyond
        the memory limit (before anything is allocated).

    Examples
    --------
    >>> from samm.mechanisms.delta import Delta
    >>> m = spatial_map(Delta.novint_falcon(), 0.01, 1e-5)
    >>> m.shape
    (39, 25, 25)
    """
    if isinstance(threshold, bool) or not isinstance(threshold, int | float) \
            or not (math.isfinite(threshold) and threshold >= 0.0):
        raise ConfigError("workspace.threshold", threshold, "must be a finite number >= 0")
    xs, ys, zs = spatial_axes(mech, step, key=key)
    values = mech.omega_grid((xs[0], ys[0], zs[0]), float(step), (xs.size, ys.size, zs.size),
                             float(threshold))
    for axis in (xs, ys, zs):
        axis.flags.writeable = False
    return SpatialMap(values, xs, ys, zs, float(step), float(threshold))
