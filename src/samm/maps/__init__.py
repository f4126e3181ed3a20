"""Manipulability maps of one design (method.md §2.2), for any mechanism, with named layers.

Two maps over the square grid of handle locations ``x = cx - L + k s`` (k = 0, 1, ... while
x <= cx + L; the same for y), with (cx, cy) and L from the mechanism:

- the **fixed-phi map**: signed omega = det J at one plate angle, NaN where unreachable;
- the **phi-range map**: at each location, every sampled phi from phi_min to phi_max must be
  reachable, have |omega| >= T and keep one sign (a sign change means a singularity was
  crossed); the value is then the mean of omega over the samples, else 0 (unusable).

Arrays are indexed ``values[iy, ix]`` (rows are y), as images are.

det J is the maps' primary layer. Either map can also carry extra layers
(:mod:`samm.maps.layers`, e.g. ``layers=["conditioning"]``): per-pose quantities evaluated
where the location is usable (phi-range map) or reachable (fixed-phi map), reduced over the
orientations as each layer says, NaN elsewhere; they never change ``values``.

The package holds the public API (here; the maps themselves in :mod:`samm.maps._compute`,
imported with the kernels on first use), the Numba kernels (:mod:`samm.maps._kernels`), their
plain NumPy references (:mod:`samm.maps._reference`), the grid helpers (:mod:`samm.maps._grid`)
and the layer registry (:mod:`samm.maps.layers`, which needs no kernel).

References
----------
.. [1] W. K. Harris, "Optimal Design of a Planar 3-RPR Haptic Interface Based on
   Manipulability", MSc thesis, Brigham Young University, 2010, §2.2 and Figures 2-5, 2-7.

Examples
--------
>>> from samm.maps import phi_range_map
>>> from samm.study import load_study
>>> mech = load_study().mechanism  # the default preset's design (any mechanism will do)
>>> m = phi_range_map(mech, step=0.3)
>>> m.values.shape, len(m.phis)
((147, 147), 91)
>>> m = phi_range_map(mech, step=0.6, layers=["conditioning"])
>>> bool(((m.layer("conditioning") > 0) == (m.values != 0)).all())
True
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._lazy import lazy_exports
from . import layers
from ._grid import (
    check_map_size,
    check_order,
    check_step,
    grid_axis,
    handle_grid,
    phi_count,
    phi_samples,
)
from ._reference import _fixed_phi_map_reference, _phi_range_map_reference  # noqa: F401
from ._result import ManipulabilityMap

if TYPE_CHECKING:  # the same names for type checkers and the API reference (never run)
    from ._compute import fixed_phi_map, phi_range_map
    from ._kernels import EARLY_CHECKS, location_layers, location_value
    from ._kernels import check_layers as check_layers

# The names that need the kernels (and so Numba) are imported on first use (PEP 562,
# :mod:`samm._lazy`): the layer registry, the grid and the result type need none of them, so a
# study loads without the kernels.
_WHERE = {
    "EARLY_CHECKS": "._kernels",
    "check_layers": "._kernels",  # generic over the kind, for tests
    "location_layers": "._kernels",
    "location_value": "._kernels",
    "fixed_phi_map": "._compute",
    "phi_range_map": "._compute",
}
__getattr__, __dir__ = lazy_exports(__name__, _WHERE)

__all__ = [
    "EARLY_CHECKS",
    "ManipulabilityMap",
    "check_map_size",
    "check_order",
    "check_step",
    "fixed_phi_map",
    "grid_axis",
    "handle_grid",
    "layers",
    "location_layers",
    "location_value",
    "phi_count",
    "phi_range_map",
    "phi_samples",
]
