"""Aspects of one design: the connected singularity-free regions of its poses within the joint
limits (docs/method.md §3.2).

The poses ``(x, y, phi)`` are sampled on a grid: the handle locations of a box holding every
reachable location (the mechanism's ``box`` kernel), at ``step``, and the orientations
``phi_min + k·phi_step`` (by default the whole circle, -180° to 180°, where the grid is
periodic in phi). A cell is *usable* when every leg is within its limits and
``|det J| > threshold``; its sign is that of det J. An *aspect* is a connected component, in
6-connectivity (neighbours along x, y or phi, phi wrapping round on the whole circle), of the
usable cells of one sign. Each is characterized (cells, volume, bounding box, centroid, phi
extent, whether it turns fully round in phi).

For a mechanism whose pose is ``(x, y)`` only, the grid has one orientation.

:func:`aspects` runs compiled kernels (the mechanism's own ``point`` kernel through
:mod:`samm.mechanisms._dispatch`, a flood-fill labelling); :func:`_aspects_reference` is the
plain NumPy/SciPy version (the mechanism's NumPy pointwise reference,
:func:`scipy.ndimage.label` and a union of the labels across the phi seam), for the tests.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import prange

from .._checks import check_memory
from .._jit import jit
from ..errors import ConfigError
from ..maps._grid import check_step
from ..mechanisms import _dispatch as _mech

__all__ = ["DEFAULT_PHI_RANGE_DEGREES", "DEFAULT_PHI_STEP_DEGREES", "Aspects", "aspects",
           "check_options"]

_FULL = 2.0 * math.pi
DEFAULT_PHI_STEP_DEGREES = 5.0
"""The orientation step of :func:`aspects`' pose grid by default, degrees."""
DEFAULT_PHI_RANGE_DEGREES = (-180.0, 180.0)
"""The orientation range of :func:`aspects`' pose grid by default, degrees: the whole circle."""
_PHI_STEP = math.radians(DEFAULT_PHI_STEP_DEGREES)


@dataclass(frozen=True, eq=False)
class Aspects:
    """The aspects of one design, on a pose grid.

    Attributes
    ----------
    labels : ndarray of shape (n_phi, ny, nx), int32
        0 on unusable cells, else the aspect's label 1..k (numbered in the order of each
        aspect's first cell, phi slowest).
    signs : ndarray of shape (k,), int8
        The sign of det J of each aspect.
    xs, ys, phis : ndarray
        The grid (phis in radians).
    step : float
    phi_step : float
        Radians.
    periodic : bool
        Whether the grid covers the whole circle in phi (neighbours wrap round).
    threshold : float
    """

    labels: np.ndarray
    signs: np.ndarray
    xs: np.ndarray
    ys: np.ndarray
    phis: np.ndarray
    step: float
    phi_step: float
    periodic: bool
    threshold: float

    def __len__(self) -> int:
        return int(self.signs.size)

    def cell(self, pose) -> tuple[int, int, int] | None:
        """The nearest grid cell ``(k, iy, ix)`` of a pose (None outside the grid)."""
        p = np.asarray(pose, dtype=np.float64)
        ix = math.floor((p[0] - self.xs[0]) / self.step + 0.5)
        iy = math.floor((p[1] - self.ys[0]) / self.step + 0.5)
        k = 0
        if self.phis.size > 1 and p.size > 2:
            d = float(p[2] - self.phis[0])
            if self.periodic:
                d %= _FULL
            k = math.floor(d / self.phi_step + 0.5)
            if self.periodic:
                k %= self.phis.size
        if not (0 <= ix < self.xs.size and 0 <= iy < self.ys.size and 0 <= k < self.phis.size):
            return None
        return k, iy, ix

    def cells(self, poses) -> tuple[np.ndarray, np.ndarray]:
        """The nearest cells of many poses (m, n_pose): ``(index (m, 3) as (k, iy, ix),
        inside (m,))``, the index clipped into the grid where ``inside`` is False."""
        p = np.asarray(poses, dtype=np.float64).reshape(-1, np.shape(poses)[-1])
        ix = np.floor((p[:, 0] - self.xs[0]) / self.step + 0.5).astype(np.int64)
        iy = np.floor((p[:, 1] - self.ys[0]) / self.step + 0.5).astype(np.int64)
        k = np.zeros(p.shape[0], dtype=np.int64)
        if self.phis.size > 1 and p.shape[1] > 2:
            d = p[:, 2] - self.phis[0]
            if self.periodic:
                d = np.mod(d, _FULL)
            k = np.floor(d / self.phi_step + 0.5).astype(np.int64)
            if self.periodic:
                k %= self.phis.size
        inside = ((ix >= 0) & (ix < self.xs.size) & (iy >= 0) & (iy < self.ys.size)
                  & (k >= 0) & (k < self.phis.size))
        idx = np.stack([np.clip(k, 0, self.phis.size - 1), np.clip(iy, 0, self.ys.size - 1),
                        np.clip(ix, 0, self.xs.size - 1)], axis=-1)
        return idx, inside

    def label_of(self, pose) -> int:
        """The aspect label of a pose's nearest cell (0: unusable or outside the grid)."""
        c = self.cell(pose)
        return 0 if c is None else int(self.labels[c])

    def rows(self) -> list[dict[str, object]]:
        """One JSON-ready dict per aspect (angles in degrees), largest first."""
        lab = self.labels
        k = len(self)
        if k == 0:
            return []
        cells = np.bincount(lab.ravel(), minlength=k + 1)[1:]
        kk, iy, ix = np.nonzero(lab)
        ll = lab[kk, iy, ix] - 1
        out = []
        for j in np.argsort(-cells, kind="stable"):
            sel = ll == j
            xs, ys = self.xs[ix[sel]], self.ys[iy[sel]]
            ks = np.unique(kk[sel])
            phis = np.degrees(self.phis[ks])
            full = self.periodic and ks.size == self.phis.size
            out.append({
                "label": int(j + 1),
                "sign": int(self.signs[j]),
                "cells": int(cells[j]),
                "volume": float(cells[j] * self.step ** 2 * math.degrees(self.phi_step)),
                "x_min": float(xs.min()), "x_max": float(xs.max()),
                "y_min": float(ys.min()), "y_max": float(ys.max()),
                "centroid_x": float(xs.mean()), "centroid_y": float(ys.mean()),
                "phi_min": float(phis.min()), "phi_max": float(phis.max()),
                "phi_slices": int(ks.size),
                "full_turn": bool(full),
            })
        return out


@jit(parallel=True)
def _sign_grid(kind, params, table, xs, ys, phis, threshold, out):
    """out[k, iy, ix]: sign of det J at the pose (xs[ix], ys[iy], phis[k]) where it is
    reachable and |det J| > threshold, else 0."""
    for k in prange(phis.size):
        for iy in range(ys.size):
            for ix in range(xs.size):
                ok, w = _mech.point(kind, params, table, k, xs[ix], ys[iy], phis[k])
                if ok and abs(w) > threshold:
                    out[k, iy, ix] = 1 if w > 0 else -1
                else:
                    out[k, iy, ix] = 0


@jit
def _poses_ok(kind, params, table, poses, sign, threshold):
    """Whether every pose (x, y, phis[j] = poses[j, 2]) is reachable with det J of ``sign``
    and ``|det J| > threshold`` (``table`` prepared for ``poses[:, 2]``)."""
    for j in range(poses.shape[0]):
        phi = poses[j, 2] if poses.shape[1] > 2 else 0.0
        ok, w = _mech.point(kind, params, table, j, poses[j, 0], poses[j, 1], phi)
        if not ok or not (w * sign > threshold):
            return False
    return True


def poses_ok(mech, poses, sign: int, threshold: float) -> bool:
    """Whether every pose (rows of ``poses``) is within the joint limits with det J of
    ``sign`` above ``threshold`` in magnitude (compiled; the mechanism's point kernel)."""
    poses = np.ascontiguousarray(poses, dtype=np.float64)
    k = mech.orientation_index()  # the kernels read it as column 2 of (x, y, phi)
    phis = poses[:, k].copy() if k is not None else np.zeros(poses.shape[0])
    table = _mech.prepare(mech.kernel_id, mech.params, phis)
    return bool(_poses_ok(mech.kernel_id, mech.params, table, poses, float(sign),
                          float(threshold)))


@jit
def _label3(signs, periodic, labels, queue):
    """Flood-fill labelling of the same-sign 6-connected components of ``signs``; returns k."""
    nk, ny, nx = signs.shape
    for k in range(nk):
        for iy in range(ny):
            for ix in range(nx):
                labels[k, iy, ix] = 0
    n = 0
    for k0 in range(nk):
        for iy0 in range(ny):
            for ix0 in range(nx):
                s = signs[k0, iy0, ix0]
                if s == 0 or labels[k0, iy0, ix0] != 0:
                    continue
                n += 1
                labels[k0, iy0, ix0] = n
                head = 0
                tail = 0
                queue[tail] = (k0 * ny + iy0) * nx + ix0
                tail += 1
                while head < tail:
                    c = queue[head]
                    head += 1
                    k = c // (ny * nx)
                    iy = (c // nx) % ny
                    ix = c % nx
                    for d in range(6):
                        kk, yy, xx = k, iy, ix
                        if d == 0:
                            xx = ix - 1
                        elif d == 1:
                            xx = ix + 1
                        elif d == 2:
                            yy = iy - 1
                        elif d == 3:
                            yy = iy + 1
                        elif d == 4:
                            kk = k - 1
                        else:
                            kk = k + 1
                        if periodic and nk > 1:
                            kk = (kk + nk) % nk
                        if kk < 0 or kk >= nk or yy < 0 or yy >= ny or xx < 0 or xx >= nx:
                            continue
                        if signs[kk, yy, xx] != s or labels[kk, yy, xx] != 0:
                            continue
                        labels[kk, yy, xx] = n
                        queue[tail] = (kk * ny + yy) * nx + xx
                        tail += 1
    return n


@jit
def _bfs_path(labels, periodic, start, goal, prev, path):
    """Shortest 6-connected path of cells of one label from ``start`` to ``goal`` (flat
    indices); writes it into ``path`` (start first) and returns its length (0: none)."""
    nk, ny, nx = labels.shape
    flat = labels.ravel()
    lab = flat[start]
    if lab == 0 or flat[goal] != lab:
        return 0
    for i in range(prev.size):
        prev[i] = -2
    queue = path  # the queue's cells are reused for the path afterwards
    head = 0
    tail = 1
    queue[0] = start
    prev[start] = -1
    found = start == goal
    while head < tail and not found:
        c = queue[head]
        head += 1
        k = c // (ny * nx)
        iy = (c // nx) % ny
        ix = c % nx
        for d in range(6):
            kk, yy, xx = k, iy, ix
            if d == 0:
                xx = ix - 1
            elif d == 1:
                xx = ix + 1
            elif d == 2:
                yy = iy - 1
            elif d == 3:
                yy = iy + 1
            elif d == 4:
                kk = k - 1
            else:
                kk = k + 1
            if periodic and nk > 1:
                kk = (kk + nk) % nk
            if kk < 0 or kk >= nk or yy < 0 or yy >= ny or xx < 0 or xx >= nx:
                continue
            cc = (kk * ny + yy) * nx + xx
            if flat[cc] != lab or prev[cc] != -2:
                continue
            prev[cc] = c
            queue[tail] = cc
            tail += 1
            if cc == goal:
                found = True
                break
    if not found:
        return 0
    n = 0
    c = goal
    while c != -1:
        path[n] = c
        n += 1
        c = prev[c]
    for i in range(n // 2):
        t = path[i]
        path[i] = path[n - 1 - i]
        path[n - 1 - i] = t
    return n


def check_options(phi_step: float, phi_range, lengths_per_leg: int | None = None, *,
                  keys=("phi_step", "phi_range", "lengths_per_leg")) -> tuple[float, float, float]:
    """The options of ``samm aspects`` in degrees, checked once: ``(phi_min, phi_max,
    phi_step)`` in radians for :func:`aspects` (and ``lengths_per_leg`` for
    :func:`samm.analysis.cusps.cusp_check`, at least 2).

    Raises
    ------
    ConfigError
        Naming ``keys`` (the command line passes its flags): a step that is not positive, a
        range not finite, not ordered or wider than 360 degrees, fewer than 2 lengths per leg.

    Examples
    --------
    >>> [round(v, 4) for v in check_options(5.0, (-180.0, 180.0), 10)]
    [-3.1416, 3.1416, 0.0873]
    >>> check_options(0.0, (0.0, 90.0))
    Traceback (most recent call last):
    ...
    samm.errors.ConfigError: phi_step = 0.0: must be a positive step in degrees
    """
    if not (isinstance(phi_step, int | float) and math.isfinite(phi_step) and phi_step > 0):
        raise ConfigError(keys[0], phi_step, "must be a positive step in degrees")
    lo, hi = phi_range
    if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi and hi - lo <= 360.0):
        raise ConfigError(keys[1], [lo, hi], "must be finite, ordered and at most 360 degrees"
                          " wide")
    if lengths_per_leg is not None and lengths_per_leg < 2:
        raise ConfigError(keys[2], lengths_per_leg, "must be at least 2")
    return math.radians(lo), math.radians(hi), math.radians(phi_step)


def _check_range(phi_min, phi_max, phi_step):
    check_step("phi_step", phi_step)
    if not (math.isfinite(phi_min) and math.isfinite(phi_max)) or phi_max < phi_min:
        raise ValueError(f"phi range [{phi_min!r}, {phi_max!r}] must be finite and ordered")
    periodic = phi_max - phi_min >= _FULL - 1e-9
    n = (round(_FULL / phi_step) if periodic
         else math.floor((phi_max - phi_min) / phi_step + 1e-9) + 1)
    if periodic and abs(n * phi_step - _FULL) > 1e-9:
        raise ValueError(f"phi_step = {math.degrees(phi_step):g} deg must divide 360 deg for"
                         " a whole-circle grid")
    return periodic, phi_min + phi_step * np.arange(n)


def pose_grid(mech, *, step=None, phi_min=-math.pi, phi_max=math.pi,
              phi_step=_PHI_STEP):
    """The pose grid of :func:`aspects`: ``(xs, ys, phis, step, periodic)``."""
    x0, x1, y0, y1 = _mech.box(mech.kernel_id, mech.params)
    if not (x1 >= x0 and y1 >= y0):
        return np.empty(0), np.empty(0), np.empty(0), 1.0, False
    if step is None:
        step = max(x1 - x0, y1 - y0) / 40.0 or 1.0
    check_step("step", step)
    oriented = len(mech.pose) >= 3
    if oriented:
        check_step("phi_step", phi_step)
    # the grid's size bounded before anything is allocated (a float: 1e-300 steps overflow)
    n_phi = 1.0
    if oriented and math.isfinite(phi_min) and math.isfinite(phi_max):
        n_phi = (_FULL if phi_max - phi_min >= _FULL - 1e-9 else phi_max - phi_min) \
            / phi_step + 1
    cells = ((x1 - x0) / step + 1) * ((y1 - y0) / step + 1)
    check_memory("step", step, cells * ASPECT_BYTES_PER_CELL, "the aspects' pose grid needs")
    check_memory("phi_step", phi_step, cells * n_phi * ASPECT_BYTES_PER_CELL,
                 f"the aspects' pose grid of {cells:.3g} points at {n_phi:.3g} orientations"
                 " needs")
    xs = x0 + step * np.arange(math.floor((x1 - x0) / step + 1e-9) + 1)
    ys = y0 + step * np.arange(math.floor((y1 - y0) / step + 1e-9) + 1)
    if not oriented:
        return xs, ys, np.zeros(1), float(step), False
    periodic, phis = _check_range(phi_min, phi_max, phi_step)
    return xs, ys, phis, float(step), periodic


ASPECT_BYTES_PER_CELL = 40
"""Bytes the aspects (and the cusp check's paths) hold per cell of the pose grid: its sign,
label, the labelling's and the path search's scratch."""


def _threshold(mech, threshold):
    if threshold is None:
        return 1e-9 * float(mech.grid_half_width()) ** mech.det_j_length_power
    if not (isinstance(threshold, int | float) and math.isfinite(threshold) and threshold >= 0):
        raise ValueError(f"threshold must be finite and >= 0, got {threshold!r}")
    return float(threshold)


def aspects(mech, *, step: float | None = None, phi_min: float = -math.pi,
            phi_max: float = math.pi, phi_step: float = _PHI_STEP,
            threshold: float | None = None) -> Aspects:
    """The aspects of one design within its joint limits (module docstring).

    Parameters
    ----------
    mech : Mechanism
        The design (a registered mechanism with map kernels).
    step : float, optional
        Handle step of the pose grid; the larger side of the reachable box over 40 by default.
    phi_min, phi_max, phi_step : float
        Orientation samples, radians; the whole circle at 5° by default (periodic).
    threshold : float, optional
        Cells with ``|det J| <= threshold`` are singular (not in any aspect); by default
        ``1e-9 L^p`` (L the grid half-width, p the mechanism's ``det_j_length_power``): the
        poses where det J is zero to rounding only.

    Returns
    -------
    Aspects

    Examples
    --------
    >>> from samm.mechanisms.rpr3 import Rpr3
    >>> a = aspects(Rpr3(base_q=(2.2, 0.0), base_r=(2.2, 2.2)))
    >>> len(a) >= 2, sorted(set(a.signs.tolist()))
    (True, [-1, 1])
    """
    threshold = _threshold(mech, threshold)
    xs, ys, phis, step, periodic = pose_grid(mech, step=step, phi_min=phi_min,
                                             phi_max=phi_max, phi_step=phi_step)
    signs = np.zeros((phis.size, ys.size, xs.size), dtype=np.int8)
    labels = np.zeros(signs.shape, dtype=np.int32)
    k = 0
    if signs.size:
        table = _mech.prepare(mech.kernel_id, mech.params, phis)
        _sign_grid(mech.kernel_id, mech.params, table, xs, ys, phis, float(threshold), signs)
        k = _label3(signs, periodic, labels, np.empty(signs.size, dtype=np.int64))
    sign_of = np.zeros(k, dtype=np.int8)
    if k:
        flat_l, flat_s = labels.ravel(), signs.ravel()
        idx = np.flatnonzero(flat_l)
        first = np.full(k + 1, -1, dtype=np.int64)
        first[flat_l[idx[::-1]]] = idx[::-1]
        sign_of = flat_s[first[1:]].astype(np.int8)
    dphi = float(phi_step) if phis.size > 1 else 0.0
    return Aspects(labels, sign_of, xs, ys, phis, step, dphi, periodic, float(threshold))


def shortest_path(asp: Aspects, a, b) -> np.ndarray | None:
    """Cells (m, 3) as ``(k, iy, ix)`` of a shortest path of one aspect from cell ``a`` to
    cell ``b`` (None when they are not in one aspect)."""
    lab = asp.labels
    shape = lab.shape
    sa = int(np.ravel_multi_index(a, shape))
    sb = int(np.ravel_multi_index(b, shape))
    prev = np.empty(lab.size, dtype=np.int64)
    path = np.empty(lab.size, dtype=np.int64)
    n = _bfs_path(lab, asp.periodic, sa, sb, prev, path)
    if n == 0:
        return None
    return np.stack(np.unravel_index(path[:n], shape), axis=-1)


def _aspects_reference(mech, *, step=None, phi_min=-math.pi, phi_max=math.pi,
                       phi_step=_PHI_STEP, threshold=None):
    """Plain NumPy/SciPy :func:`aspects`: ``(labels, signs)`` (same numbering)."""
    from scipy import ndimage

    threshold = _threshold(mech, threshold)
    xs, ys, phis, step, periodic = pose_grid(mech, step=step, phi_min=phi_min,
                                             phi_max=phi_max, phi_step=phi_step)
    grid = np.stack(np.meshgrid(phis, ys, xs, indexing="ij"), axis=-1)[..., ::-1]
    poses = grid if len(mech.pose) > 2 else grid[..., :2]
    ok, w = mech.reachable_manipulability(poses)
    sign = np.where(ok & (np.abs(w) > threshold), np.sign(w), 0).astype(np.int8)
    structure = ndimage.generate_binary_structure(3, 1)
    labels = np.zeros(sign.shape, dtype=np.int64)
    n = 0
    for s in (1, -1):
        lab, k = ndimage.label(sign == s, structure)
        labels[lab > 0] = lab[lab > 0] + n
        n += k
    if periodic and sign.shape[0] > 1:  # join the labels across the phi seam
        parent = np.arange(n + 1)

        def find(i):
            while parent[i] != i:
                parent[i] = parent[parent[i]]
                i = parent[i]
            return i

        first, last = labels[0], labels[-1]
        for a, b in zip(first[(first > 0) & (sign[0] == sign[-1])],
                        last[(first > 0) & (sign[0] == sign[-1])], strict=True):
            ra, rb = find(a), find(b)
            if ra != rb:
                parent[max(ra, rb)] = min(ra, rb)
        roots = np.array([find(i) for i in range(n + 1)])
        labels = roots[labels]
    # Renumber in the order of each component's first cell (the kernel's numbering).
    flat = labels.ravel()
    idx = np.flatnonzero(flat)
    _, first = np.unique(flat[idx], return_index=True)
    order = np.argsort(first)
    old = np.unique(flat[idx])[order]
    new = np.zeros(n + 1, dtype=np.int32)
    new[old] = np.arange(1, old.size + 1)
    out = new[labels]
    signs = sign.ravel()[idx[np.sort(first)]].astype(np.int8)
    return out.astype(np.int32), signs
