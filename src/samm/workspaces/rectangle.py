"""Whether a workspace holds a prescribed axis-aligned W x H rectangle: the largest scale ``s``
such that an ``s·W x s·H`` rectangle (sides parallel to the base frame's axes) lies inside the
union of the workspace's cells (squares of side ``step`` centred on its points, as for the
inscribed disc).

A rectangle of ``a x b`` cells is ``a·step x b·step``; an ``s·W x s·H`` rectangle fits, at the
grid's resolution, where some all-member block of ``a x b`` cells has ``a·step >= s·W`` and
``b·step >= s·H``. The scale is thus the largest ``min(a·step/W, b·step/H)`` over the
member blocks, found over the maximal blocks only (the largest-rectangle-in-a-histogram stack
method, one histogram per row: O(n) for n grid points); ``s >= 1`` is "the W x H rectangle
fits". :func:`samm.workspaces._reference._rectangle_scale_reference` is its brute force.

In the sweep (a study with ``design.constraints.workspace_rect``), :func:`_rect_scales_into`
gives every workspace of a design its scale while the design's labels are in memory (the
candidate column :data:`SCALE_COLUMN`): the exact scale where the cheap bound of the workspace's
bounding box and area (a block of ``a x b`` cells needs a box of at least ``a x b`` cells and
``a·b <= area_points``) allows the rectangle at all, that bound (< 1) elsewhere, and 1.0 for a
scale within 1e-9 of 1 (a side that is a whole number of steps): the values of the post-sweep
:func:`samm.optimizers.constraints.rectangle_scales`, bit for bit.
:func:`workspace_rectangle_scales` is its Python entry point, for tests.

Examples
--------
>>> import numpy as np
>>> mask = np.zeros((4, 6), dtype=bool)
>>> mask[1:4, 0:5] = True          # a block of 5 x 3 cells
>>> rectangle_scale(mask, width=1.0, height=0.5, step=0.2)   # 1.0 x 0.6: fits a 1.0 x 0.5
1.0
>>> rectangle_scale(mask, width=2.0, height=0.5, step=0.2)   # a half-size one fits
0.5
"""

from __future__ import annotations

import math

import numpy as np

from .._checks import positive_number, rectangle_pair
from .._jit import jit

__all__ = ["RECT_RTOL", "SCALE_COLUMN", "rectangle_pair", "rectangle_scale",
           "workspace_rectangle_scales"]

SCALE_COLUMN = "workspace_rect_scale"
"""The candidate column of the rectangle scale (a study with ``workspace_rect`` only)."""
RECT_RTOL = 1e-9
"""A scale this close to 1 is 1 (a side that is a whole number of steps)."""


@jit
def _rectangle_scale_kernel(mask, step, width, height):
    """The largest ``min(a·step/width, b·step/height)`` over the all-true ``a x b`` blocks of
    the 2-D bool ``mask`` (0 for none): the stack method on each row's histogram of the
    all-true run lengths ending at it. Validates nothing."""
    ny, nx = mask.shape
    h = np.zeros(nx, dtype=np.int64)
    stack = np.empty(nx + 1, dtype=np.int64)
    best = 0.0
    for iy in range(ny):
        for ix in range(nx):
            h[ix] = h[ix] + 1 if mask[iy, ix] else 0
        top = 0
        for ix in range(nx + 1):
            cur = h[ix] if ix < nx else 0
            while top > 0 and h[stack[top - 1]] >= cur:
                b = h[stack[top - 1]]
                top -= 1
                left = stack[top - 1] + 1 if top > 0 else 0
                a = ix - left
                if a > 0 and b > 0:
                    s = min(a * step / width, b * step / height)
                    if s > best:
                        best = s
            stack[top] = ix
            top += 1
    return best


def rectangle_scale(mask, *, width: float, height: float, step: float) -> float:
    """The largest ``s`` such that an ``s·width x s·height`` axis-aligned rectangle lies in the
    union of the cells of ``mask``'s true points (see the module docstring).

    Parameters
    ----------
    mask : array_like of bool, shape (ny, nx)
        A workspace's points (``labels == label``); rows are y, columns x.
    width, height : float
        The rectangle's sides along x and y (> 0), in the grid's unit.
    step : float
        The grid step (> 0).

    Returns
    -------
    float
        0.0 when ``mask`` has no true point; ``>= 1`` when the ``width x height`` rectangle fits.

    Raises
    ------
    ValueError
        If ``mask`` is not 2-D bool.
    ConfigError
        If a length is not a positive finite number (naming it).
    """
    arr = np.asarray(mask)
    if arr.ndim != 2 or arr.dtype != np.bool_:
        raise ValueError(f"mask: must be a 2-D bool array, got {arr.dtype} of shape {arr.shape}")
    w = positive_number("width", width)
    h = positive_number("height", height)
    s = positive_number("step", step)
    if arr.size == 0:
        return 0.0
    return float(_rectangle_scale_kernel(np.ascontiguousarray(arr), s, w, h))


@jit
def _scale_bound(nx, ny, area_points, step, width, height):
    """The upper bound of a workspace's scale from its bounding box (``nx x ny`` cells) and its
    ``area_points``: ``min(nx·step/W, ny·step/H, sqrt(area / (W·H)))``."""
    area = area_points * (step * step)
    return min(min(nx * step / width, ny * step / height), math.sqrt(area / (width * height)))


@jit
def _workspace_scales_kernel(labels, k, step, width, height):
    """The scale of workspaces 1..k of ``labels`` (index ``label - 1``; see the module
    docstring). Validates nothing."""
    ny, nx = labels.shape
    x0 = np.full(k, nx, dtype=np.int64)
    x1 = np.full(k, -1, dtype=np.int64)
    y0 = np.full(k, ny, dtype=np.int64)
    y1 = np.full(k, -1, dtype=np.int64)
    count = np.zeros(k, dtype=np.int64)
    for iy in range(ny):
        for ix in range(nx):
            j = labels[iy, ix] - 1
            if j >= 0:
                x0[j] = min(x0[j], ix)
                x1[j] = max(x1[j], ix)
                y0[j] = min(y0[j], iy)
                y1[j] = max(y1[j], iy)
                count[j] += 1
    out = np.zeros(k)
    for j in range(k):
        if count[j] == 0:
            continue
        s = _scale_bound(float(x1[j] - x0[j] + 1), float(y1[j] - y0[j] + 1), count[j], step,
                         width, height)
        if s >= 1.0 - RECT_RTOL:
            mask = labels[y0[j]:y1[j] + 1, x0[j]:x1[j] + 1] == j + 1
            s = _rectangle_scale_kernel(mask, step, width, height)
        out[j] = 1.0 if abs(s - 1.0) <= RECT_RTOL else s
    return out


@jit
def _rect_scales_into(rows, d, r, labels, k, step, width, height):
    """Write the scale of each of design ``d``'s ``k`` workspaces (characteristics rows ``r``,
    whose column 0 is the label) into the last column of ``rows[d, :k]`` (the sweep's)."""
    scales = _workspace_scales_kernel(labels, k, step, width, height)
    col = rows.shape[2] - 1
    for i in range(k):
        rows[d, i, col] = scales[int(r[i, 0]) - 1]


def workspace_rectangle_scales(labels, *, width: float, height: float,
                               step: float) -> np.ndarray:
    """The rectangle scale the sweep gives each workspace of a labelled map (see the module
    docstring).

    Parameters
    ----------
    labels : array_like of int, shape (ny, nx)
        Workspace labels 1..k (0: no workspace), as :func:`samm.workspaces.label` gives them.
    width, height, step : float
        As :func:`rectangle_scale`'s.

    Returns
    -------
    ndarray of shape (k,)
        The scale of workspace ``label`` at index ``label - 1``.

    Examples
    --------
    >>> import numpy as np
    >>> labels = np.zeros((4, 8), dtype=np.int64)
    >>> labels[1:4, 0:5] = 1           # 5 x 3 cells: a 1.0 x 0.6 block of 0.2 cells
    >>> labels[0, 6:8] = 2             # 2 x 1 cells: too small for any half-size rectangle
    >>> workspace_rectangle_scales(labels, width=1.0, height=0.5, step=0.2).tolist()
    [1.0, 0.4]
    """
    arr = np.asarray(labels)
    if arr.ndim != 2 or not np.issubdtype(arr.dtype, np.integer):
        raise ValueError(f"labels: must be a 2-D integer array, got {arr.dtype} of shape"
                         f" {arr.shape}")
    w = positive_number("width", width)
    h = positive_number("height", height)
    s = positive_number("step", step)
    k = int(arr.max()) if arr.size else 0
    return _workspace_scales_kernel(np.ascontiguousarray(arr, dtype=np.int32), k, s, w, h)
