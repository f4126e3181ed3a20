"""Workspaces of a 3-D map and their characterization (the 3-D counterpart of
:mod:`samm.workspaces`, mechanism-neutral; docs/method.md §6.1).

A 3-D map is a float array ``values`` of shape ``(nz, ny, nx)`` (C order, x fastest):
``values[iz, iy, ix]`` is the map at ``(x0 + ix·s, y0 + iy·s, z0 + iz·s)``, one step ``s`` for
the three axes. 0 and NaN are unusable; a *workspace* is a connected component, in
**6-connectivity** (face neighbours), of the positive points or, separately, of the negative
points.

:func:`label3d` numbers the workspaces; :func:`characterize3d` measures each of them
(:class:`SpatialWorkspaces`: volume, surface points, compactness σ³/V², statistics of
``|values|``, centroid, bounding box, the largest inscribed sphere and the largest inscribed
axis-aligned box); :func:`box_scale3d` says how large a prescribed box fits ("the box the hand
needs").

The package: :mod:`._columns` (the columns and their kernel indices), :mod:`._result`
(:class:`SpatialWorkspaces`), :mod:`._kernels` (Numba), :mod:`._reference` (NumPy/SciPy
references), and the public functions (:mod:`._compute`, imported with the kernels on first use).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..._lazy import lazy_exports
from ._columns import BOX_COLUMNS, COLUMNS3D
from ._result import SpatialWorkspaces

if TYPE_CHECKING:  # the same names for type checkers and the API reference (never run)
    from ._compute import box_scale3d, characterize3d, label3d
    from ._kernels import _box_kernel as _box_kernel
    from ._kernels import _characterize3d_kernel as _characterize3d_kernel
    from ._kernels import _label3d_kernel as _label3d_kernel

_WHERE = {
    "_box_kernel": "._kernels",
    "_characterize3d_kernel": "._kernels",
    "_label3d_kernel": "._kernels",
    "box_scale3d": "._compute",
    "characterize3d": "._compute",
    "label3d": "._compute",
}
__getattr__, __dir__ = lazy_exports(__name__, _WHERE)

__all__ = ["BOX_COLUMNS", "COLUMNS3D", "SpatialWorkspaces", "box_scale3d", "characterize3d",
           "label3d"]
