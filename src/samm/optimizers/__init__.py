"""Continuous design search over the sweep's evaluator (the grid sweep is in :mod:`samm.sweep`).

An optimizer proposes batches of designs, has them evaluated by the same compiled kernels as
the grid sweep (:func:`samm.sweep.sweep_designs`) and writes every evaluated design as rows of
the candidate table, so selection, the report and the explorer work unchanged.

- :mod:`.settings`: the search keys of ``[design]`` (``strategy``, ``evaluations``,
  ``population``, ``seed``, ``bounds``, ``[design.constraints]``);
- :mod:`.constraints`: the designer's constraints and a design's objectives and threshold
  violation (pymoo's G <= 0);
- :mod:`.nsga2`: NSGA-II (pymoo), generation by generation into the run store, resumable;
- :mod:`.quality`: hypervolume of the front per generation.

pymoo is an optional dependency (``pip install 'samm[search]'``), imported only in functions.
"""

from .constraints import (
    RECT_COLUMNS,
    RECT_SCALE,
    base_violations,
    design_objectives,
    designer_mask,
    rectangle_scales,
    rows_within_constraints,
)
from .nsga2 import Goals, SearchRun, search_into
from .quality import hypervolume, hypervolume_by_generation
from .settings import (
    CONSTRAINT_KEYS,
    SEARCH_KEYS,
    STRATEGIES,
    STRATEGY_NAMES,
    SearchSettings,
    strategy_name,
)

__all__ = ["CONSTRAINT_KEYS", "RECT_COLUMNS", "RECT_SCALE", "SEARCH_KEYS", "STRATEGIES",
           "STRATEGY_NAMES", "Goals", "SearchRun",
           "SearchSettings", "base_violations", "design_objectives", "designer_mask",
           "hypervolume", "hypervolume_by_generation", "rectangle_scales",
           "rows_within_constraints", "search_into", "strategy_name"]

