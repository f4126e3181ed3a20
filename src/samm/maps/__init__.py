"""Manipulability maps of one design (method.md §2.2), for any mechanism.

Two maps over the square grid of handle locations ``x = cx - L + k s`` (k = 0, 1, ... while
x <= cx + L; the same for y), with (cx, cy) and L from the mechanism:

- the **fixed-phi map**: signed omega = det J at one plate angle, NaN where unreachable;
- the **phi-range map**: at each location, every sampled phi from phi_min to phi_max must be
  reachable, have |omega| >= T and keep one sign (a sign change means a singularity was
  crossed); the value is then the mean of omega over the samples, else 0 (unusable).

Arrays are indexed ``values[iy, ix]`` (rows are y), as images are.

References
----------
.. [1] W. K. Harris, "Optimal Design of a Planar 3-RPR Haptic Interface Based on
   Manipulability", MSc thesis, Brigham Young University, 2010, §2.2 and Figures 2-5, 2-7.

Examples
--------
>>> from samm.mechanisms.rpr3 import Rpr3
>>> mech = Rpr3(base_q=(2.2, 0.0), base_r=(2.2, 2.2))
>>> m = phi_range_map(mech, step=0.3)
>>> m.values.shape, len(m.phis)
((147, 147), 91)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import prange

from .._jit import jit
from ..mechanisms import _dispatch as _kernels

__all__ = ["ManipulabilityMap", "check_step", "fixed_phi_map", "grid_axis", "phi_range_map",
           "phi_samples"]


def grid_axis(center: float, half_width: float, step: float) -> np.ndarray:
    """Grid coordinates ``center - L + k step`` for k = 0, 1, ... while <= center + L.

    A tolerance of 1e-9 steps keeps the last point when rounding would drop it.
    """
    check_step("step", step)
    n = math.floor(2.0 * half_width / step + 1e-9) + 1
    return center - half_width + step * np.arange(n)


def phi_samples(phi_min: float, phi_max: float, phi_step: float) -> np.ndarray:
    """Orientations ``phi_min + k phi_step`` while <= phi_max (radians; 1e-9-step tolerance)."""
    check_step("phi_step", phi_step)
    if phi_max < phi_min:
        raise ValueError(f"phi_min ({phi_min}) must not exceed phi_max ({phi_max})")
    n = math.floor((phi_max - phi_min) / phi_step + 1e-9) + 1
    return phi_min + phi_step * np.arange(n)


def check_step(name: str, step: float) -> None:
    """ValueError unless ``step`` is a positive finite number."""
    if not (isinstance(step, int | float) and math.isfinite(step) and step > 0):
        raise ValueError(f"{name} must be a positive finite number, got {step!r}")


@dataclass(frozen=True, eq=False)
class ManipulabilityMap:
    """A map over the handle grid.

    Attributes
    ----------
    values : ndarray of shape (ny, nx)
        ``values[iy, ix]`` at (xs[ix], ys[iy]); meaning depends on the map (see module doc).
    xs : ndarray of shape (nx,)
    ys : ndarray of shape (ny,)
    step : float
        Grid step.
    phis : ndarray of shape (n_phi,)
        The plate angles sampled (radians); one element for a fixed-phi map.
    threshold : float
        The ill-conditioning threshold T used (0 for a fixed-phi map).
    """

    values: np.ndarray
    xs: np.ndarray
    ys: np.ndarray
    step: float
    phis: np.ndarray
    threshold: float

    @property
    def origin(self) -> tuple[float, float]:
        """Physical coordinates of ``values[0, 0]``."""
        return (float(self.xs[0]), float(self.ys[0]))

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) of the cells, for ``imshow(extent=...)``."""
        h = self.step / 2
        return (self.xs[0] - h, self.xs[-1] + h, self.ys[0] - h, self.ys[-1] + h)


def _grid(mech, step: float) -> tuple[np.ndarray, np.ndarray]:
    cx, cy = mech.grid_center()
    half = mech.grid_half_width()
    return grid_axis(cx, half, step), grid_axis(cy, half, step)


# ----------------------------------------------------------------------------------------------
# Kernels: generic over the mechanism, whose kernels are reached through mechanisms._dispatch.
# ----------------------------------------------------------------------------------------------
EARLY_CHECKS = 8  # orientations checked one by one (with early exit) before the vectorized rest


@jit(inline="always")
def location_value(kind, params, table, x, y, phis, threshold, scratch, use_reject=True,
                   early=EARLY_CHECKS):
    """The phi-range map's value at one handle location (0 if unusable); see the module doc.

    The first few orientations (in checking order) are tried one at a time, since most
    locations fail there; a location that passes them has the rest computed in one
    vectorizable loop into ``scratch`` (length >= len(phis)). ``use_reject=False`` skips the
    mechanism's cheap reach bound and ``early=len(phis)`` checks every orientation one by one
    (same result, for benchmarks).
    """
    if use_reject and _kernels.reject(kind, params, table, x, y):
        return 0.0
    n = phis.shape[0]
    m = min(n, early)
    total = 0.0
    sign = 0.0
    for k in range(m):
        ok, w = _kernels.point(kind, params, table, k, x, y, phis[k])
        # |w| >= T and one sign over the range; w == 0 (T = 0) has no sign: unusable.
        if not ok or not (abs(w) >= threshold) or w == 0.0:
            return 0.0
        s = 1.0 if w > 0.0 else -1.0
        if k == 0:
            sign = s
        elif s != sign:
            return 0.0
        total += w
    if n > m:
        if not _kernels.omega_all(kind, params, table, m, n, x, y, scratch):
            return 0.0
        for k in range(m, n):
            w = scratch[k]
            if not (abs(w) >= threshold) or w == 0.0 or (w > 0.0) != (sign > 0.0):
                return 0.0
            total += w
    return total / n


@jit(parallel=True)
def _phi_range_kernel(kind, params, table, xs, ys, phis, threshold, out):
    for iy in prange(ys.shape[0]):
        y = ys[iy]
        scratch = np.empty(phis.shape[0])
        lo, hi = _kernels.span(kind, params, table, y)
        for ix in range(xs.shape[0]):
            x = xs[ix]
            if x < lo or x > hi:
                out[iy, ix] = 0.0
            else:
                out[iy, ix] = location_value(kind, params, table, x, y, phis, threshold,
                                             scratch)


def check_order(n: int) -> np.ndarray:
    """The order in which the phi samples are checked: both ends, then ever finer midpoints.

    A location usually fails at the ends of the range first; every order gives the same map
    (all samples must pass), so this only makes the failures cheaper.
    """
    order = [0] if n == 1 else [0, n - 1]
    seen = set(order)
    level = [(0, n - 1)]
    while level:
        nxt = []
        for lo, hi in level:
            if hi - lo < 2:
                continue
            mid = (lo + hi) // 2
            if mid not in seen:
                seen.add(mid)
                order.append(mid)
            nxt += [(lo, mid), (mid, hi)]
        level = nxt
    return np.array(order, dtype=np.int64)


@jit(parallel=True)
def _fixed_phi_kernel(kind, params, table, xs, ys, phi, out):
    for iy in prange(ys.shape[0]):
        for ix in range(xs.shape[0]):
            ok, w = _kernels.point(kind, params, table, 0, xs[ix], ys[iy], phi)
            out[iy, ix] = w if ok else np.nan


def phi_range_map(
    mech,
    *,
    step: float,
    phi_min: float = math.radians(0.1),
    phi_max: float = math.radians(90.1),
    phi_step: float = math.radians(1.0),
    threshold: float = 0.1,
) -> ManipulabilityMap:
    """The phi-range manipulability map of one design (method.md §2.2).

    Parameters
    ----------
    mech : Mechanism
        Any geometry implementing :class:`samm.mechanisms.base.Mechanism`.
    step : float
        Handle grid step.
    phi_min, phi_max, phi_step : float
        Orientation samples, radians (defaults: the thesis's 0.1 deg to 90.1 deg by 1 deg).
    threshold : float
        Ill-conditioning threshold T >= 0 on |omega| (thesis: 0.1).

    Returns
    -------
    ManipulabilityMap
        ``values`` holds the mean omega where usable, 0 elsewhere.
    """
    if not (math.isfinite(threshold) and threshold >= 0):
        raise ValueError(f"threshold must be finite and >= 0, got {threshold!r}")
    xs, ys = _grid(mech, step)
    phis = phi_samples(phi_min, phi_max, phi_step)
    checked = phis[check_order(phis.size)]
    table = _kernels.prepare(mech.kernel_id, mech.params, checked)
    out = np.empty((ys.size, xs.size))
    _phi_range_kernel(mech.kernel_id, mech.params, table, xs, ys, checked, float(threshold), out)
    return ManipulabilityMap(out, xs, ys, float(step), phis, float(threshold))


def fixed_phi_map(mech, phi: float, *, step: float) -> ManipulabilityMap:
    """Signed omega = det J over the handle grid at plate angle ``phi`` (radians).

    Unreachable locations (a joint beyond its limits) hold NaN. The thesis draws these maps as
    contours of det J with the singular curve (omega = 0) and the unreachable region (Figures 2-5
    and 2-7 [1]_).
    """
    if not math.isfinite(phi):
        raise ValueError(f"phi must be finite, got {phi!r}")
    xs, ys = _grid(mech, step)
    phis = np.array([float(phi)])
    table = _kernels.prepare(mech.kernel_id, mech.params, phis)
    out = np.empty((ys.size, xs.size))
    _fixed_phi_kernel(mech.kernel_id, mech.params, table, xs, ys, float(phi), out)
    return ManipulabilityMap(out, xs, ys, float(step), phis, 0.0)


# ----------------------------------------------------------------------------------------------
# Plain NumPy references (tests compare the kernels with these; benchmarks report the ratio).
# ----------------------------------------------------------------------------------------------
def _phi_range_map_reference(mech, *, step, phi_min, phi_max, phi_step, threshold):
    xs, ys = _grid(mech, step)
    phis = phi_samples(phi_min, phi_max, phi_step)
    gy, gx, gp = np.meshgrid(ys, xs, phis, indexing="ij")
    ok, w = mech.reachable_manipulability(np.stack([gx, gy, gp], axis=-1))
    good = ok & (np.abs(w) >= threshold) & (w != 0)
    one_sign = np.all(w > 0, axis=-1) | np.all(w < 0, axis=-1)
    usable = np.all(good, axis=-1) & one_sign
    values = np.where(usable, np.where(usable[..., None], w, 0.0).mean(axis=-1), 0.0)
    return ManipulabilityMap(values, xs, ys, float(step), phis, float(threshold))


def _fixed_phi_map_reference(mech, phi, *, step):
    xs, ys = _grid(mech, step)
    gy, gx = np.meshgrid(ys, xs, indexing="ij")
    ok, w = mech.reachable_manipulability(np.stack([gx, gy, np.full_like(gx, phi)], axis=-1))
    return ManipulabilityMap(np.where(ok, w, np.nan), xs, ys, float(step), np.array([phi]), 0.0)
