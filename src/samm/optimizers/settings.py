"""The search keys of a study's ``[design]`` table: strategy, budget, seed, bounds, constraints.

:class:`SearchSettings` and its constants live with the design stage
(:class:`samm.designs.DesignSettings` validates every key of ``[design]`` once); this module
re-exports them for the searches. The keys (every error names ``design.KEY`` and the value):

``strategy``
    ``"grid"`` (the default: every design of the design space, :mod:`samm.designs`),
    ``"nsga2"`` (a continuous multi-objective search with pymoo's NSGA-II,
    :mod:`samm.optimizers.nsga2`) or ``"nsga3"`` (the same search with pymoo's NSGA-III,
    made for more than 3 objectives, seeded throughout: :mod:`samm.optimizers.nsga3`; never
    chosen automatically). The keys below are those of both searches.
``evaluations``, ``population``, ``seed``
    NSGA-II only: the budget (designs evaluated in all, a multiple of ``population``; default
    3000), the population (designs per generation; default 100) and the seed of its random
    generator (default 1). The same seed gives the same run.
``bounds``
    NSGA-II only: ``{variable = [lo, hi], ...}`` over the mechanism's design variables (table
    units, angles in degrees). Without it: the mechanism's own search space when the study's
    ``space`` is a named one (:meth:`samm.mechanisms.base.MechanismBase.search_space`; the
    3-RPR's: the thesis's space, continuous), and the span of each ``[design.vary]`` range, so
    that ``--set design.strategy="nsga2"`` turns a grid study into a search of the same space.
``[design.constraints]``
    Constraints a designer sets, with either strategy: ``min_base_spacing`` (no two base
    joints closer than this length), ``max_base_span`` (no two base joints farther apart
    than this length: a bound on the base's footprint) and ``workspace_disc`` (a prescribed
    workspace: the candidate workspace, usable over the whole phi range, holds a disc of this
    radius — its ``inscribed_radius``, to the sweep step's resolution, is at least it) and
    ``workspace_rect = [W, H]`` (a prescribed workspace: the candidate workspace holds an
    axis-aligned W x H rectangle, W along the base frame's x; its rectangle scale, computed by
    the sweep: :mod:`samm.workspaces.rectangle`). With
    the grid they filter the candidates (a stage of the funnel, before the thresholds); with
    NSGA-II they are constraint violations (G <= 0 feasible, as pymoo handles them).

Examples
--------
>>> from samm.mechanisms import mechanism_from_table
>>> mech = mechanism_from_table({"type": "rpr3", "base_q": [2.2, 0], "base_r": [2.2, 2.2]})
>>> s = SearchSettings.from_table({"strategy": "nsga2", "evaluations": 60, "population": 20},
...                               mech)
>>> s.generations, s.variables
(3, ('base_q_x', 'base_r_x', 'base_r_y'))
>>> SearchSettings.from_table({"strategy": "nsga2", "evaluations": 50, "population": 20}, mech)
Traceback (most recent call last):
...
samm.errors.ConfigError: design.evaluations = 50: must be a multiple of design.population (20)
"""

from __future__ import annotations

from .._checks import rectangle_pair
from ..designs import (
    CONSTRAINT_KEYS,
    SEARCH_KEYS,
    SEARCHES,
    STRATEGIES,
    STRATEGY_NAMES,
    SearchSettings,
    strategy_name,
)

__all__ = ["CONSTRAINT_KEYS", "SEARCHES", "SEARCH_KEYS", "STRATEGIES", "STRATEGY_NAMES",
           "SearchSettings", "rectangle_pair", "strategy_name"]
