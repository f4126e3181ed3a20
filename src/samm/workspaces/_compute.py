"""Labelling and characterizing the workspaces of a map through the kernels: :func:`label` and
:func:`characterize` (re-exported by :mod:`samm.workspaces`, which imports this module, and so
Numba, on first use)."""

from __future__ import annotations

import numpy as np

from ._inputs import _check_grid, _check_labels, _check_values
from ._kernels import _characterize_kernel, _label_kernel
from ._result import Workspaces, _empty
from .characteristics import COLUMNS

__all__ = ["characterize", "label"]


def label(values) -> tuple[np.ndarray, np.ndarray]:
    """Label the workspaces of a manipulability map.

    Workspaces are the connected components, in 4-connectivity, of the positive points and,
    separately, of the negative points [1]_; 0 and NaN are unusable.

    Parameters
    ----------
    values : array_like of shape (ny, nx)
        The map, real, finite or NaN; ``values[iy, ix]`` is the map at grid point ``(ix, iy)``.

    Returns
    -------
    labels : ndarray of shape (ny, nx), int32
        0 on unusable points, else the workspace's label 1 to k; labels are numbered in
        row-major order of each workspace's first point.
    signs : ndarray of shape (k,), int8
        ``signs[j - 1]`` is the sign (+1 or -1) of the workspace labelled ``j``.

    Raises
    ------
    ValueError
        If ``values`` is not 2-D, not real, or holds ±inf.

    References
    ----------
    .. [1] W. K. Harris, "Optimal Design of a Planar 3-RPR Haptic Interface Based on
       Manipulability", MSc thesis, Brigham Young University, 2010.

    Examples
    --------
    >>> import numpy as np
    >>> from samm.workspaces import label
    >>> values = np.array([[0.5, 0.4, 0.0, -0.2],
    ...                    [0.6, 0.0, 0.0, -0.3],
    ...                    [0.0, 0.0, 0.7, np.nan]])
    >>> labels, signs = label(values)
    >>> labels
    array([[1, 1, 0, 2],
           [1, 0, 0, 2],
           [0, 0, 3, 0]], dtype=int32)
    >>> signs
    array([ 1, -1,  1], dtype=int8)
    """
    arr = _check_values(values)
    return _label_kernel(arr)


def characterize(values, labels=None, signs=None, *, step, origin=(0.0, 0.0)) -> Workspaces:
    """Characterize every workspace of a manipulability map.

    Parameters
    ----------
    values : array_like of shape (ny, nx)
        The map, real, finite or NaN (0 and NaN are unusable); ``values[iy, ix]`` is the map at
        the physical point ``(x0 + ix*step, y0 + iy*step)``.
    labels : ndarray of shape (ny, nx), optional
        Workspace labels as returned by :func:`label`; computed when omitted.
    signs : ndarray of shape (k,), optional
        Workspace signs as returned by :func:`label`; pass it with ``labels``.
    step : float
        Grid step (> 0), in physical units.
    origin : tuple of float, optional
        Physical coordinates ``(x0, y0)`` of grid point ``values[0, 0]``.

    Returns
    -------
    Workspaces
        One entry per workspace, sorted by ``area_points`` descending (ties by label); empty when
        the map has no usable point. See :class:`Workspaces` for the definitions [1]_: area λ
        (points), perimeter ρ (points with a 4-neighbour outside the workspace, the grid's edge
        included), compactness ζ = ρ²/λ, mean, population std and median of ``|values|``,
        centroid, bounding box, and the largest inscribed disc: the largest disc centred on a
        grid point that stays inside the union of the workspace's cells (squares of side
        ``step``), to the grid's resolution; a one-point workspace has radius ``0.5·step``.

    Raises
    ------
    ValueError
        If ``values`` is not 2-D, not real or holds ±inf; if ``step`` is not positive and
        finite; if ``origin`` is not two finite numbers; or if ``labels``/``signs`` are not both
        given or do not match ``values``.

    References
    ----------
    .. [1] W. K. Harris, "Optimal Design of a Planar 3-RPR Haptic Interface Based on
       Manipulability", MSc thesis, Brigham Young University, 2010.

    Examples
    --------
    >>> import numpy as np
    >>> from samm.workspaces import characterize
    >>> values = np.zeros((5, 6))
    >>> values[1:4, 1:4] = 0.5   # a 3 x 3 positive block
    >>> values[2, 5] = -0.2      # a one-point negative workspace
    >>> ws = characterize(values, step=0.3, origin=(-1.0, 0.0))
    >>> ws.area_points, ws.perimeter_points, ws.sign
    (array([9, 1]), array([8, 1]), array([ 1, -1], dtype=int8))
    >>> ws.compactness
    array([7.11111111, 1.        ])
    >>> ws.centroid_x, ws.inscribed_radius
    (array([-0.4,  0.5]), array([0.45, 0.15]))
    """
    arr = _check_values(values)
    s, x0, y0 = _check_grid(step, origin)
    if labels is None and signs is None:
        lab, sgn = _label_kernel(arr)
    else:
        lab, sgn = _check_labels(arr, labels, signs)
    if sgn.shape[0] == 0:
        return _empty()
    if labels is not None:
        count = np.bincount(lab.ravel(), minlength=sgn.shape[0] + 1)[1:]
        if (count == 0).any():
            missing = int(np.flatnonzero(count == 0)[0]) + 1
            raise ValueError(f"labels: label {missing} has no point; use label(values)")
    rows = _characterize_kernel(arr, lab, sgn, s, x0, y0)
    return Workspaces(**{name: rows[:, j] for j, name in enumerate(COLUMNS)})
