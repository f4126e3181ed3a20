"""Selection of candidate workspaces: thresholds, Pareto front, reduced fronts, trade-off scores.

The selection stage of a study (method, §2.5) is a chain of pure functions on ndarrays, one
module each:

1. :func:`apply_thresholds` screens candidates on their characteristics;
2. :func:`objective_matrix` turns characteristics into objectives, all to be minimized
   (the thesis's (−λ, ζ, −ω̄, σ) is :data:`DEFAULT_OBJECTIVES`);
3. :func:`pareto_front` keeps the non-dominated candidates;
4. :func:`smart_pareto` (the thesis's choice), :func:`epsilon_box` or :func:`farthest_point`,
   all reachable through :func:`reduce_front`, reduce the front to a few representatives;
5. :func:`tradeoff_scores` ranks the final designs for the designer.

:class:`SelectionSettings` (:mod:`.settings`) is the study's ``[selection]`` table, validated,
with its defaults; :func:`select_sets` (:mod:`.sets`) runs steps 1 to 4 as a study sets them.
The Numba kernels are in :mod:`._kernels`, their plain NumPy references in :mod:`._reference`;
the names that reach them are imported on first use, the settings without them.

A *characteristic table* (``columns``) is a mapping from a characteristic's name to a 1-D array,
one element per candidate, such as the columns of :data:`samm.workspaces.COLUMNS`.

References
----------
.. [1] W. K. Harris, "Optimal Design of a Planar 3-RPR Haptic Interface Based on
   Manipulability", MSc thesis, Brigham Young University, 2010.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._lazy import lazy_exports
from ._methods import METHODS
from .objectives import DEFAULT_OBJECTIVES, Objective, objective_matrix
from .settings import DEFAULT_SELECTION, SelectionSettings, Threshold, characteristic_names
from .thresholds import apply_thresholds
from .tradeoff import tradeoff_scores

if TYPE_CHECKING:  # the same names for type checkers and the API reference (never run)
    from ._reference import _pareto_brute as _pareto_brute
    from ._reference import _smart_reference as _smart_reference
    from .pareto import _front_indices as _front_indices
    from .pareto import pareto_front
    from .reduce import epsilon_box, farthest_point, reduce_front, smart_pareto
    from .sets import candidate_mask, select_sets

# The names that need the Pareto kernels (and so Numba) are imported on first use (PEP 562,
# :mod:`samm._lazy`): the settings, objectives, thresholds and scores need none of them, so a
# study loads without the kernels. The NumPy references and the Pareto kernel's knobs are
# reached here by the tests and benchmarks.
_WHERE = {
    "_pareto_brute": "._reference",
    "_smart_reference": "._reference",
    "_front_indices": ".pareto",
    "pareto_front": ".pareto",
    "epsilon_box": ".reduce",
    "farthest_point": ".reduce",
    "reduce_front": ".reduce",
    "smart_pareto": ".reduce",
    "candidate_mask": ".sets",
    "select_sets": ".sets",
}
__getattr__, __dir__ = lazy_exports(__name__, _WHERE)

__all__ = [
    "DEFAULT_OBJECTIVES",
    "DEFAULT_SELECTION",
    "METHODS",
    "Objective",
    "SelectionSettings",
    "Threshold",
    "apply_thresholds",
    "candidate_mask",
    "characteristic_names",
    "epsilon_box",
    "farthest_point",
    "objective_matrix",
    "pareto_front",
    "reduce_front",
    "select_sets",
    "smart_pareto",
    "tradeoff_scores",
]
