"""The search keys of a study's ``[design]`` table: strategy, budget, seed, bounds, constraints.

``[design]`` keys read here (every error names ``design.KEY`` and the value):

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

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from .._checks import finite_number, positive_number
from ..errors import ConfigError

__all__ = ["CONSTRAINT_KEYS", "SEARCHES", "SEARCH_KEYS", "STRATEGIES", "STRATEGY_NAMES",
           "SearchSettings", "strategy_name"]

STRATEGY_NAMES = MappingProxyType({"grid": "grid", "nsga2": "NSGA-II", "nsga3": "NSGA-III"})
"""Every strategy of ``design.strategy``, by key: its name in the CLI's lines, the report and
the figures. The one place that names them."""
STRATEGIES = tuple(STRATEGY_NAMES)
SEARCHES = STRATEGIES[1:]
"""The strategies that search (all but the grid)."""
SEARCH_KEYS = ("strategy", "evaluations", "population", "seed", "bounds", "constraints")
"""The keys of ``[design]`` this module reads (:func:`samm.designs.validate_design_table`
leaves them to it)."""
CONSTRAINT_KEYS = ("min_base_spacing", "max_base_span", "workspace_disc", "workspace_rect")
_BASE_KEYS = ("min_base_spacing", "max_base_span")
_NSGA2_ONLY = ("evaluations", "population", "seed", "bounds")
_DEFAULTS = {"evaluations": 3000, "population": 100, "seed": 1}


def strategy_name(key: str) -> str:
    """The name of strategy ``key`` (``"nsga3"`` -> ``"NSGA-III"``); an unknown key (a run of
    another samm) as it is.

    Examples
    --------
    >>> strategy_name("nsga2"), strategy_name("nsga3"), strategy_name("grid")
    ('NSGA-II', 'NSGA-III', 'grid')
    """
    return STRATEGY_NAMES.get(key, str(key))


def _integer(key: str, value: object, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise ConfigError(key, value, "must be an integer")
    if value < minimum:
        raise ConfigError(key, value, f"must be at least {minimum}")
    return int(value)


@dataclass(frozen=True)
class SearchSettings:
    """The search settings of a study (see the module docstring).

    Attributes
    ----------
    strategy : {"grid", "nsga2", "nsga3"}
    evaluations, population, seed : int
    bounds : dict of str to (float, float)
        The searched variables and their bounds, in order (NSGA-II; empty for the grid).
    space_constraint : bool
        Whether the mechanism's own search space adds its shape constraint (the 3-RPR's disc
        for R); False when ``design.bounds`` is given.
    constraints : dict of str to float or (float, float)
        The designer's constraints that are set (``workspace_rect``: a ``(W, H)`` pair).
    """

    strategy: str = "grid"
    evaluations: int = _DEFAULTS["evaluations"]
    population: int = _DEFAULTS["population"]
    seed: int = _DEFAULTS["seed"]
    bounds: dict = field(default_factory=dict)
    space_constraint: bool = False
    constraints: dict = field(default_factory=dict)

    @property
    def generations(self) -> int:
        """Generations of NSGA-II: ``evaluations / population``."""
        return self.evaluations // self.population

    @property
    def variables(self) -> tuple[str, ...]:
        """The searched design variables, in order."""
        return tuple(self.bounds)

    @classmethod
    def from_table(cls, table: Mapping[str, object], mechanism) -> SearchSettings:
        """Validate the search keys of a ``[design]`` table for ``mechanism`` (a design).

        Raises
        ------
        ConfigError
            Naming ``design.KEY`` and the value.
        """
        strategy = table.get("strategy", "grid")
        if strategy not in STRATEGIES:
            raise ConfigError("design.strategy", strategy,
                              f"must be {' or '.join(repr(s) for s in STRATEGIES)}")
        constraints = _constraints(table.get("constraints", {}), mechanism)
        if strategy == "grid":
            for key in _NSGA2_ONLY:
                if key in table:
                    raise ConfigError(f"design.{key}", table[key],
                                      'is a key of the search: set design.strategy = "nsga2"'
                                      ' (or "nsga3")')
            return cls(constraints=constraints)
        population = _integer("design.population", table.get("population",
                                                              _DEFAULTS["population"]), 4)
        evaluations = _integer("design.evaluations", table.get("evaluations",
                                                               _DEFAULTS["evaluations"]),
                               population)
        if evaluations % population:
            raise ConfigError("design.evaluations", evaluations,
                              f"must be a multiple of design.population ({population})")
        seed = _integer("design.seed", table.get("seed", _DEFAULTS["seed"]), 0)
        if "bounds" in table:
            bounds, shaped = _bounds(table["bounds"], mechanism), False
        else:
            bounds, shaped = _implied_bounds(table, mechanism)
        return cls(strategy=strategy, evaluations=evaluations, population=population,
                   seed=seed, bounds=bounds, space_constraint=shaped, constraints=constraints)

    def constraint_names(self) -> tuple[str, ...]:
        """The design-level constraints of a search, in the order of its G columns: the
        search space's shape (``space``), then the designer's on the base joints, then
        ``thresholds`` (which ``workspace_disc`` and ``workspace_rect`` join: they are bounds
        on a candidate's ``inscribed_radius`` and rectangle scale)."""
        return (*(("space",) if self.space_constraint else ()),
                *(k for k in self.constraints if k in _BASE_KEYS), "thresholds")


def _implied_bounds(table: Mapping[str, object], mechanism) -> tuple[dict, bool]:
    """The bounds a search takes without ``design.bounds``: the mechanism's own search space
    when the study's space is one of its named spaces, and the span of each ``[design.vary]``
    range (``start``..``stop``, or a list's least and greatest value)."""
    bounds: dict[str, tuple[float, float]] = {}
    shaped = False
    if table.get("space", mechanism.default_space) != "grid":
        space = mechanism.search_space()
        if space is not None:
            bounds = {k: (float(lo), float(hi)) for k, (lo, hi) in space.bounds.items()}
            shaped = space.constraint is not None
    vary = table.get("vary", {})
    for name, spec in (vary.items() if isinstance(vary, Mapping) else ()):
        key = f"design.vary.{name}"
        if isinstance(spec, list):
            lo, hi = (min(finite_number(key, v) for v in spec),
                      max(finite_number(key, v) for v in spec))
        elif isinstance(spec, Mapping) and {"start", "stop"} <= set(spec):
            lo, hi = finite_number(f"{key}.start", spec["start"]), \
                finite_number(f"{key}.stop", spec["stop"])
        else:
            raise ConfigError(key, spec, "must be a range or a list of values")
        if not lo < hi:
            raise ConfigError(key, spec, "a search needs a range with lo < hi")
        bounds[name] = (lo, hi)
    if not bounds:
        raise ConfigError("design.bounds", None,
                          f"mechanism {mechanism.type} has no default search space and"
                          " [design.vary] has no range: give design.bounds ="
                          " {variable = [lo, hi], ...}")
    return bounds, shaped


def _bounds(spec: object, mechanism) -> dict[str, tuple[float, float]]:
    if not isinstance(spec, Mapping) or not spec:
        raise ConfigError("design.bounds", spec,
                          "must be a table of variable = [lo, hi] (at least one)")
    names = mechanism.variable_names()
    out = {}
    for name, pair in spec.items():
        key = f"design.bounds.{name}"
        if name not in names:
            raise ConfigError(key, pair, f"unknown design variable of {mechanism.type}"
                                         f" (known: {', '.join(names)})")
        if not isinstance(pair, list | tuple) or len(pair) != 2:
            raise ConfigError(key, pair, "must be [lo, hi]")
        lo, hi = finite_number(key, pair[0]), finite_number(key, pair[1])
        if not lo < hi:
            raise ConfigError(key, list(pair), "must have lo < hi")
        out[name] = (lo, hi)
    return out


def _constraints(spec: object, mechanism) -> dict[str, float]:
    if not isinstance(spec, Mapping):
        raise ConfigError("design.constraints", spec, "must be a table")
    out = {}
    for key, value in spec.items():
        if key not in CONSTRAINT_KEYS:
            raise ConfigError(f"design.constraints.{key}", value,
                              f"unknown constraint (known: {', '.join(CONSTRAINT_KEYS)})")
        if key == "workspace_rect":
            out[key] = _rectangle(value)
            continue
        v = positive_number(f"design.constraints.{key}", value)
        points = type(mechanism).base_points(np.asarray(mechanism.params)[None, :])
        if key in _BASE_KEYS and (points is None or points.shape[1] < 2):
            raise ConfigError(f"design.constraints.{key}", value,
                              f"mechanism {mechanism.type} has no pair of base joints to"
                              " constrain")
        out[key] = v
    if ("min_base_spacing" in out and "max_base_span" in out
            and out["min_base_spacing"] > out["max_base_span"]):
        raise ConfigError("design.constraints.min_base_spacing", out["min_base_spacing"],
                          f"exceeds design.constraints.max_base_span ({out['max_base_span']:g}):"
                          " no design can satisfy both")
    return out



def _rectangle(value: object) -> tuple[float, float]:
    """``workspace_rect = [W, H]``: two positive lengths."""
    return rectangle_pair(value, "design.constraints.workspace_rect")


def rectangle_pair(value: object, key: str) -> tuple[float, float]:
    """``[W, H]``: two positive lengths (errors name ``key``)."""
    if isinstance(value, str) or not isinstance(value, list | tuple) or len(value) != 2:
        raise ConfigError(key, value, "must be [W, H]: the rectangle's sides along x and y")
    return (positive_number(f"{key}[0]", value[0]), positive_number(f"{key}[1]", value[1]))
