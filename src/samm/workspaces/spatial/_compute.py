"""Labelling and characterizing the workspaces of a 3-D map through the kernels:
:func:`label3d`, :func:`characterize3d` and :func:`box_scale3d` (re-exported by
:mod:`samm.workspaces.spatial`, which imports this module, and so Numba, on first use)."""

from __future__ import annotations

import numpy as np

from ..._checks import positive_number
from .._inputs import _check_labels
from ._inputs import _check_grid3d, _check_values3d
from ._kernels import _box_kernel, _characterize3d_kernel, _label3d_kernel
from ._result import SpatialWorkspaces, _empty3d, _from_rows

__all__ = ["box_scale3d", "characterize3d", "label3d"]


def label3d(values) -> tuple[np.ndarray, np.ndarray]:
    """Label the workspaces of a 3-D map.

    Workspaces are the connected components, in **6-connectivity** (two points are neighbours
    when they differ by one step along one axis: face neighbours), of the positive points and,
    separately, of the negative points; 0 and NaN are unusable.

    Parameters
    ----------
    values : array_like of shape (nz, ny, nx)
        The map, real, finite or NaN; ``values[iz, iy, ix]`` is the map at grid point
        ``(ix, iy, iz)`` (C order, x fastest).

    Returns
    -------
    labels : ndarray of shape (nz, ny, nx), int32
        0 on unusable points, else the workspace's label 1 to k, numbered in C (z, y, x) scan
        order of each workspace's first point.
    signs : ndarray of shape (k,), int8
        ``signs[j - 1]`` is the sign (+1 or -1) of the workspace labelled ``j``.

    Raises
    ------
    ValueError
        If ``values`` is not 3-D, not real, or holds ±inf.

    Examples
    --------
    >>> import numpy as np
    >>> from samm.workspaces.spatial import label3d
    >>> values = np.zeros((2, 2, 3))
    >>> values[0, 0, 0] = values[1, 0, 0] = 0.5   # face neighbours along z: one workspace
    >>> values[1, 1, 1] = 0.2                      # an edge neighbour only: its own
    >>> values[0, 0, 2] = -0.3
    >>> labels, signs = label3d(values)
    >>> labels
    array([[[1, 0, 2],
            [0, 0, 0]],
    <BLANKLINE>
           [[1, 0, 0],
            [0, 3, 0]]], dtype=int32)
    >>> signs
    array([ 1, -1,  1], dtype=int8)
    """
    return _label3d_kernel(_check_values3d(values))


def characterize3d(values, labels=None, signs=None, *, step, origin=(0.0, 0.0, 0.0),
                   box: bool = True) -> SpatialWorkspaces:
    """Characterize every workspace of a 3-D map.

    Parameters
    ----------
    values : array_like of shape (nz, ny, nx)
        The map (0 and NaN unusable); ``values[iz, iy, ix]`` is the map at the point
        ``(x0 + ix·step, y0 + iy·step, z0 + iz·step)``.
    labels, signs : ndarray, optional
        As :func:`label3d` returns them (both or neither); computed when omitted.
    step : float
        The grid step s (> 0), the same along the three axes.
    origin : tuple of float, optional
        ``(x0, y0, z0)``, the point of index (0, 0, 0).
    box : bool, optional
        Compute the largest inscribed box (the costliest part, O(nz²·ny·nx) per workspace's
        bounding box); False leaves the ``box_*`` attributes None.

    Returns
    -------
    SpatialWorkspaces
        One entry per workspace, sorted by ``volume_points`` descending (ties by label); see it
        for the definitions (volume, surface points σ, compactness ζ = σ³/V², statistics of
        ``|values|``, centroid, bounding box, inscribed sphere, inscribed box).

    Raises
    ------
    ValueError
        If ``values`` is not 3-D, not real or holds ±inf; if ``step`` is not positive and finite;
        if ``origin`` is not three finite numbers; or if ``labels``/``signs`` are not both given
        or do not match ``values``.

    Examples
    --------
    >>> import numpy as np
    >>> from samm.workspaces.spatial import characterize3d
    >>> values = np.zeros((5, 5, 6))
    >>> values[1:4, 1:4, 1:4] = 0.5     # a 3 x 3 x 3 positive cube
    >>> values[2, 2, 5] = -0.2          # a one-point negative workspace
    >>> ws = characterize3d(values, step=0.5, origin=(-1.0, 0.0, 2.0))
    >>> ws.volume_points, ws.surface_points, ws.sign
    (array([27,  1]), array([26,  1]), array([ 1, -1], dtype=int8))
    >>> ws.compactness                  # 26**3 / 27**2 and 1
    array([24.10973937,  1.        ])
    >>> ws.inscribed_radius, ws.inscribed_z
    (array([0.75, 0.25]), array([3., 3.]))
    >>> ws.box_nx, ws.box_volume, ws.box_x
    (array([3, 1]), array([3.375, 0.125]), array([0. , 1.5]))
    """
    arr = _check_values3d(values)
    s, x0, y0, z0 = _check_grid3d(step, origin)
    if labels is None and signs is None:
        lab, sgn = _label3d_kernel(arr)
    else:
        lab, sgn = _check_labels(arr, labels, signs)
    if sgn.shape[0] == 0:
        return _empty3d(bool(box))
    if labels is not None:
        count = np.bincount(lab.ravel(), minlength=sgn.shape[0] + 1)[1:]
        if (count == 0).any():
            missing = int(np.flatnonzero(count == 0)[0]) + 1
            raise ValueError(f"labels: label {missing} has no point; use label3d(values)")
    rows = _characterize3d_kernel(arr, lab, sgn, s, x0, y0, z0, bool(box))
    return _from_rows(rows, bool(box))


def box_scale3d(mask, *, width: float, height: float, depth: float, step: float) -> float:
    """The largest ``t`` such that a ``t·width x t·height x t·depth`` axis-aligned box lies in
    the union of the cells (cubes of side ``step`` centred on the points) of ``mask``'s true
    points: the largest ``min(a·step/width, b·step/height, c·step/depth)`` over its all-true
    blocks of ``a x b x c`` points (along x, y, z). ``t >= 1``: the box fits (the 3-D
    :func:`~samm.workspaces.rectangle.rectangle_scale`).

    Parameters
    ----------
    mask : array_like of bool, shape (nz, ny, nx)
        A workspace's points (``labels == label``).
    width, height, depth : float
        The box's sides along x, y and z (> 0), in the grid's unit.
    step : float
        The grid step (> 0).

    Returns
    -------
    float
        0.0 when ``mask`` has no true point.

    Raises
    ------
    ValueError
        If ``mask`` is not 3-D bool.
    ConfigError
        If a length is not a positive finite number (naming it).

    Examples
    --------
    >>> import numpy as np
    >>> from samm.workspaces.spatial import box_scale3d
    >>> mask = np.zeros((3, 4, 6), dtype=bool)
    >>> mask[0:2, 1:4, 0:5] = True      # 5 x 3 x 2 cells of 0.2: 1.0 x 0.6 x 0.4
    >>> box_scale3d(mask, width=1.0, height=0.5, depth=0.4, step=0.2)
    1.0
    >>> box_scale3d(mask, width=1.0, height=0.5, depth=0.8, step=0.2)   # half as deep
    0.5
    """
    arr = np.asarray(mask)
    if arr.ndim != 3 or arr.dtype != np.bool_:
        raise ValueError(f"mask: must be a 3-D bool array, got {arr.dtype} of shape {arr.shape}")
    w = positive_number("width", width)
    h = positive_number("height", height)
    d = positive_number("depth", depth)
    s = positive_number("step", step)
    if arr.size == 0:
        return 0.0
    return float(_box_kernel(np.ascontiguousarray(arr), s, w, h, d, 2)[7])
