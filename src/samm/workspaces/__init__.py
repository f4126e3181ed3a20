"""Workspaces of a manipulability map and their characterization.

A manipulability map is a 2-D float array ``values`` of shape ``(ny, nx)``: ``values[iy, ix]`` is
the map at the grid point ``(x0 + ix*step, y0 + iy*step)``. A point is usable when its value is
non-zero (0 and NaN mean unusable); a usable point has a sign. A *workspace* is a connected
component, in 4-connectivity, of the map's positive points or, separately, of its negative points:
a positive and a negative point that touch belong to different workspaces.

:func:`label` numbers the workspaces; :func:`characterize` measures each of them (area,
perimeter, compactness, statistics of ``|values|``, centroid, bounding box, largest inscribed
disc) with the exact definitions of the thesis [1]_.

The package: :mod:`.characteristics` (the registry of characteristics), :mod:`._result`
(:class:`Workspaces`), :mod:`._kernels` (Numba), :mod:`._reference` (NumPy/SciPy references),
:mod:`._inputs` (validation), :mod:`.layers` (summaries of extra map layers), and the public
functions :func:`label` and :func:`characterize` (:mod:`._compute`, imported with the kernels
on first use).

References
----------
.. [1] W. K. Harris, "Optimal Design of a Planar 3-RPR Haptic Interface Based on
   Manipulability", MSc thesis, Brigham Young University, 2010.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._lazy import lazy_exports
from ._reference import _characterize_reference as _characterize_reference  # the tests'
from ._reference import _label_reference as _label_reference
from ._result import Workspaces
from .characteristics import CHARACTERISTICS, COLUMNS, N_COLUMNS

if TYPE_CHECKING:  # the same names for type checkers and the API reference (never run)
    from ._compute import characterize, label
    from ._kernels import _characterize_kernel as _characterize_kernel
    from ._kernels import _label_kernel as _label_kernel

# The names that need the kernels (and so Numba) are imported on first use (PEP 562,
# :mod:`samm._lazy`): the registry of characteristics and the result type need none of them,
# so a study loads without the kernels.
_WHERE = {
    "_characterize_kernel": "._kernels",  # the sweep's, re-exported
    "_label_kernel": "._kernels",
    "characterize": "._compute",
    "label": "._compute",
}
__getattr__, __dir__ = lazy_exports(__name__, _WHERE)

__all__ = ["CHARACTERISTICS", "COLUMNS", "N_COLUMNS", "Workspaces", "characterize", "label"]
