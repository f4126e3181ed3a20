"""The ``[design]`` table, validated once: :class:`DesignSettings` (which designs: a named
space or the grid, ``[design.vary]``, and the search keys, :class:`SearchSettings`).

Every key of ``[design]`` is checked by one function here; errors name ``design.KEY`` and the
value (:class:`samm.errors.ConfigError`). The strategies' names (``"nsga3"`` ->
``"NSGA-III"``) are named once, in :data:`STRATEGY_NAMES`.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from .._checks import finite_number, positive_number, rectangle_pair
from ..errors import ConfigError
from ..mechanisms.base import clean_grid as _clean

__all__ = ["CONSTRAINT_KEYS", "SEARCHES", "SEARCH_KEYS", "STRATEGIES", "STRATEGY_NAMES",
           "DesignSettings", "SearchSettings", "strategy_name"]

_MAX_DESIGNS = 50_000_000
_CHECK_BLOCK = 1 << 16
_RANGE_FORM = "must be {start = ..., stop = ..., step = ...} or a list of values"


def _range_length(key: str, spec: object) -> int:
    """The number of values of a ``[design.vary]`` range, computed (nothing allocated)."""
    if isinstance(spec, list):
        if not spec:
            raise ConfigError(key, spec, "is an empty list of values")
        for v in spec:
            finite_number(key, v)
        return len(spec)
    if isinstance(spec, Mapping):
        unknown = set(spec) - {"start", "stop", "step"}
        if unknown or set(spec) != {"start", "stop", "step"}:
            raise ConfigError(key, dict(spec), _RANGE_FORM)
        start = finite_number(f"{key}.start", spec["start"])
        stop = finite_number(f"{key}.stop", spec["stop"])
        step = positive_number(f"{key}.step", spec["step"])
        if stop < start:
            raise ConfigError(f"{key}.stop", stop, f"is below start ({start}): an empty range")
        span = (stop - start) / step  # beyond a float (a step of 1e-300): inf
        n = math.floor(span + 1e-9) + 1 if math.isfinite(span) else math.inf
        if n > _MAX_DESIGNS:
            count = (f"{n:,}" if n < 1e18 else f"about {span:.3g}" if math.isfinite(n)
                     else "more than 1e+308")
            raise ConfigError(f"{key}.step", step, f"gives {count} values from {start:g} to "
                              f"{stop:g} (a design space holds at most {_MAX_DESIGNS:,} designs)")
        return n
    raise ConfigError(key, spec, _RANGE_FORM)


def _range_values(key: str, spec: object) -> np.ndarray:
    n = _range_length(key, spec)
    if isinstance(spec, list):
        return np.array([finite_number(key, v) for v in spec])
    start, step = float(spec["start"]), float(spec["step"])
    return _clean(start + step * np.arange(n), step)


def _choices(names: tuple[str, ...]) -> str:
    quoted = [f'"{n}"' for n in names]
    if len(quoted) == 1:
        return f"must be {quoted[0]}"
    if len(quoted) == 2:
        return f"must be {quoted[0]} or {quoted[1]}"
    return f"must be one of {', '.join(quoted)}"


def _grid_part(table: Mapping[str, object], cls) -> tuple[str, dict, dict]:
    """The design space's keys of a ``[design]`` table: ``space``, the named space's options
    (defaults filled in; any other space's options given are validated, unused) and ``vary``."""
    option_keys = [o.name for s in cls.spaces for o in s.options]
    space = table.get("space", cls.default_space)
    if not isinstance(space, str) or space not in cls.space_names():
        raise ConfigError("design.space", space, _choices(cls.space_names()))
    named = cls.named_space(space)
    options: dict = {}
    if named is not None:
        for o in named.options:
            options[o.name] = positive_number(f"design.{o.name}", table.get(o.name, o.default))
        for key, lo in options.items():  # a range of the space: X_min <= X_max
            hi = options.get(key[:-len("_min")] + "_max") if key.endswith("_min") else None
            if hi is not None and lo > hi:
                raise ConfigError(f"design.{key}", lo, f"is above design.{key[:-4]}_max"
                                  f" ({hi:g}): an empty range")
    for key in option_keys:  # another space's options: checked, then ignored
        if key in table and key not in options:
            options[key] = positive_number(f"design.{key}", table[key])
    vary = table.get("vary", {})
    if not isinstance(vary, Mapping):
        raise ConfigError("design.vary", vary, "must be a table of variable = range")
    names = cls.variable_names()
    for key, spec in vary.items():
        if key not in names:
            raise ConfigError(f"design.vary.{key}", spec,
                              f"unknown design variable of {cls.type} (known: {', '.join(names)})")
        if named is not None and key in named.sets:
            raise ConfigError(f"design.vary.{key}", spec,
                              f'is set by space = "{space}"; use space = "grid" to vary it')
        _range_length(f"design.vary.{key}", spec)
    if named is None and not vary and "space" in table and table.get("strategy") in (None, "grid"):
        raise ConfigError("design.vary", {}, 'space = "grid" needs at least one variable')
    return space, options, {k: (list(v) if isinstance(v, list) else dict(v))
                            for k, v in vary.items()}


@dataclass(frozen=True)
class DesignSettings:
    """The validated ``[design]`` table of a study: its design space and its search.

    The one place that knows the keys of ``[design]``: :meth:`from_table` checks each of them
    once (errors name ``design.KEY`` and the value), the design space's keys (``space``, the
    named spaces' options, ``[design.vary]``: the module docstring) and the search's
    (:class:`SearchSettings`).

    Attributes
    ----------
    table : dict
        The table as given (what :meth:`to_table` writes back, so that a study file and its
        hash round trip).
    space : str
        The design space's name (a mechanism's named space, or ``"grid"``).
    options : dict of str to float
        The named space's options (defaults filled in), and any other space's options given.
    vary : dict
        ``[design.vary]``: variable -> range table or list of values, as given.
    search : SearchSettings
        The search keys (``strategy`` ``"grid"`` unless the table asks for a search).
    mechanism : object
        The mechanism (a design) the table was validated for; not compared.

    Examples
    --------
    >>> from samm.mechanisms import mechanism_from_table
    >>> arm = mechanism_from_table({"type": "serial2r", "a1": 1.0, "a2": 1.0})
    >>> d = DesignSettings.from_table({"vary": {"a1": [1.0, 2.0]}}, arm)
    >>> d.space, d.vary, d.search.strategy
    ('grid', {'a1': [1.0, 2.0]}, 'grid')
    >>> DesignSettings.from_table({"vary": {"a1": []}}, arm)
    Traceback (most recent call last):
    ...
    samm.errors.ConfigError: design.vary.a1 = []: is an empty list of values
    """

    table: dict
    space: str
    options: dict
    vary: dict
    search: SearchSettings
    mechanism: object = field(default=None, compare=False, repr=False)

    @classmethod
    def from_table(cls, table: Mapping[str, object], mechanism) -> DesignSettings:
        """Validate a ``[design]`` table for ``mechanism`` (a design: its class's spaces and
        variables, its own search space and base joints).

        Raises
        ------
        ConfigError
            Naming ``design.KEY`` and the value of the first problem found.
        """
        if not isinstance(table, Mapping):
            raise ConfigError("design", table, "must be a table (a dict)")
        mech_cls = type(mechanism)
        option_keys = [o.name for s in mech_cls.spaces for o in s.options]
        known = ("space", *option_keys, "vary")
        for key in table:
            if key not in known and key not in SEARCH_KEYS:
                raise ConfigError(f"design.{key}", table[key],
                                  f"unknown key (known keys: {', '.join(known)}); the keys of"
                                  f" a search: {', '.join(SEARCH_KEYS)}")
        space, options, vary = _grid_part(table, mech_cls)
        search = _search_part(table, mechanism, space, vary)
        return cls(table=copy.deepcopy(dict(table)), space=space, options=options, vary=vary,
                   search=search, mechanism=mechanism)

    def to_table(self) -> dict:
        """The table as given (a copy)."""
        return copy.deepcopy(self.table)

    def space_options(self) -> dict[str, float]:
        """The options of the named space (``{}`` for the grid), by name."""
        named = type(self.mechanism).named_space(self.space)
        return {} if named is None else {o.name: self.options[o.name] for o in named.options}


# ----------------------------------------------------------------------------------------------
# The search keys of [design] (samm.optimizers runs the search)
# ----------------------------------------------------------------------------------------------
STRATEGY_NAMES = MappingProxyType({"grid": "grid", "nsga2": "NSGA-II", "nsga3": "NSGA-III"})
"""Every strategy of ``design.strategy``, by key: its name in the CLI's lines, the report and
the figures. The one place that names them."""
STRATEGIES = tuple(STRATEGY_NAMES)
SEARCHES = STRATEGIES[1:]
"""The strategies that search (all but the grid)."""


def strategy_name(key: str) -> str:
    """The name of strategy ``key`` (``"nsga3"`` -> ``"NSGA-III"``); an unknown key (a run of
    another samm) as it is.

    Examples
    --------
    >>> strategy_name("nsga2"), strategy_name("nsga3"), strategy_name("grid")
    ('NSGA-II', 'NSGA-III', 'grid')
    """
    return STRATEGY_NAMES.get(key, str(key))
"""The strategies that search (all but the grid)."""
SEARCH_KEYS = ("strategy", "evaluations", "population", "seed", "bounds", "constraints")
"""The keys of ``[design]`` that set the search (:class:`SearchSettings`)."""
CONSTRAINT_KEYS = ("min_base_spacing", "max_base_span", "workspace_disc", "workspace_rect")
_BASE_KEYS = ("min_base_spacing", "max_base_span")
_NSGA2_ONLY = ("evaluations", "population", "seed", "bounds")
_DEFAULTS = {"evaluations": 3000, "population": 100, "seed": 1}


def _integer(key: str, value: object, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise ConfigError(key, value, "must be an integer")
    if value < minimum:
        raise ConfigError(key, value, f"must be at least {minimum}")
    return int(value)


@dataclass(frozen=True)
class SearchSettings:
    """The search settings of a study (:mod:`samm.optimizers.settings` describes the keys).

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
        """The search of a ``[design]`` table for ``mechanism`` (a design):
        :meth:`DesignSettings.from_table`'s ``search``, the whole table validated.

        Raises
        ------
        ConfigError
            Naming ``design.KEY`` and the value.
        """
        return DesignSettings.from_table(table, mechanism).search

    def constraint_names(self) -> tuple[str, ...]:
        """The design-level constraints of a search, in the order of its G columns: the
        search space's shape (``space``), then the designer's on the base joints, then
        ``thresholds`` (which ``workspace_disc`` and ``workspace_rect`` join: they are bounds
        on a candidate's ``inscribed_radius`` and rectangle scale)."""
        return (*(("space",) if self.space_constraint else ()),
                *(k for k in self.constraints if k in _BASE_KEYS), "thresholds")


def _search_part(table: Mapping[str, object], mechanism, space: str,
                 vary: Mapping[str, object]) -> SearchSettings:
    """The search keys of a ``[design]`` table whose design space (``space``, ``vary``) is
    validated."""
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
        return SearchSettings(constraints=constraints)
    population = _integer("design.population", table.get("population",
                                                          _DEFAULTS["population"]), 4)
    evaluations = _integer("design.evaluations", table.get("evaluations",
                                                           _DEFAULTS["evaluations"]),
                           population)
    if evaluations % population:
        raise ConfigError("design.evaluations", evaluations,
                          f"must be a multiple of design.population ({population})")
    if evaluations > _MAX_DESIGNS:
        raise ConfigError("design.evaluations", evaluations,
                          f"a search evaluates at most {_MAX_DESIGNS:,} designs (as a design"
                          " space holds)")
    seed = _integer("design.seed", table.get("seed", _DEFAULTS["seed"]), 0)
    if "bounds" in table:
        bounds, shaped = _bounds(table["bounds"], mechanism), False
    else:
        bounds, shaped = _implied_bounds(space, vary, mechanism)
    return SearchSettings(strategy=strategy, evaluations=evaluations, population=population,
                          seed=seed, bounds=bounds, space_constraint=shaped,
                          constraints=constraints)


def _implied_bounds(space: str, vary: Mapping[str, object], mechanism) -> tuple[dict, bool]:
    """The bounds a search takes without ``design.bounds``: the mechanism's own search space
    when the study's space is one of its named spaces, and the span of each ``[design.vary]``
    range (``start``..``stop``, or a list's least and greatest value; validated already)."""
    bounds: dict[str, tuple[float, float]] = {}
    shaped = False
    if space != "grid":
        search_space = mechanism.search_space()
        if search_space is not None:
            bounds = {k: (float(lo), float(hi)) for k, (lo, hi) in search_space.bounds.items()}
            shaped = search_space.constraint is not None
    for name, spec in vary.items():
        if isinstance(spec, list):
            lo, hi = float(min(spec)), float(max(spec))
        else:
            lo, hi = float(spec["start"]), float(spec["stop"])
        if not lo < hi:
            raise ConfigError(f"design.vary.{name}", spec, "a search needs a range with lo < hi")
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
        _check_bound_ends(key, name, (lo, hi), mechanism)
        out[name] = (lo, hi)
    return out


def _check_bound_ends(key: str, name: str, pair: tuple[float, float], mechanism) -> None:
    """Each end of a search bound, the study's design otherwise, is a design the mechanism
    accepts (``h1 = [-5, -1]`` would search negative plates: refused, as ``mechanism.h1 = -1``
    is)."""
    from .space import DesignSpace

    for end in pair:
        try:
            DesignSpace((name,), np.array([[end]]), mechanism).mechanism(0)
        except ConfigError as exc:
            inner = exc.key.split("(", 1)[-1].rstrip(")")
            raise ConfigError(key, list(pair), f"its end {end:g} is not a design: {inner} ="
                              f" {exc.value!r}: {exc.reason}") from None


def _constraints(spec: object, mechanism) -> dict[str, float]:
    if not isinstance(spec, Mapping):
        raise ConfigError("design.constraints", spec, "must be a table")
    out = {}
    for key, value in spec.items():
        if key not in CONSTRAINT_KEYS:
            raise ConfigError(f"design.constraints.{key}", value,
                              f"unknown constraint (known: {', '.join(CONSTRAINT_KEYS)})")
        if key == "workspace_rect":
            out[key] = rectangle_pair(value, "design.constraints.workspace_rect")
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


