"""The ``[selection]`` table: its schema, defaults and validation, in one frozen class.

:class:`SelectionSettings` is the one place that knows the keys of a study's ``[selection]``
table, their defaults and their rules. The study loader (:mod:`samm.study`), the study runner
(:mod:`samm.runs`), the report (which reads the settings back from ``summary.json``) and the
explorer (which validates every ``/api/select`` request with it) all go through it, so the same
bad value gives the same message everywhere.

Examples
--------
>>> s = SelectionSettings.from_table({"thresholds": {"area": {"min": 17.28}}, "k": 5})
>>> s.method, s.delta_t, s.k
('smart', 0.0245, 5)
>>> s.bounds()
{'area': (17.28, None)}
>>> s.to_table()["objectives"]
['area:max', 'compactness:min', 'mean:max', 'std:min']
>>> SelectionSettings.from_table(s.to_table()) == s
True
>>> SelectionSettings.from_table({"k": 0})
Traceback (most recent call last):
...
samm.errors.ConfigError: selection.k = 0: must be a positive integer
"""

from __future__ import annotations

import copy
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, fields
from typing import Any

from .._checks import finite_number
from ..errors import ConfigError
from ..maps.layers import check_layer_names, extra_layers
from ..workspaces.characteristics import COLUMNS as _WORKSPACE_COLUMNS
from ..workspaces.characteristics import KEPT_NAMES, LAYER_CHARACTERISTICS, layer_columns
from ._methods import METHOD_OPTIONS, METHODS
from .objectives import DEFAULT_OBJECTIVES, DEFAULT_SPATIAL_OBJECTIVES, Objective

__all__ = ["CANDIDATES", "DEFAULT_SELECTION", "KEYS", "SelectionSettings", "Threshold",
           "characteristic_names"]

KEYS: tuple[str, ...] = ("candidates", "thresholds", "objectives", "method", "delta_t",
                         "delta_r", "normalize", "eps", "k", "weights")
"""The keys of a ``[selection]`` table, in the order :meth:`SelectionSettings.to_table` writes."""

CANDIDATES: tuple[str, ...] = ("all", "best_per_design")
"""Which candidate workspaces enter the selection: all, or each design's largest only."""

_PER_OBJECTIVE = ("delta_t", "delta_r", "eps")
_LAYER_CHARACTERISTICS = {c.name: c for c in LAYER_CHARACTERISTICS}
_MIN_EPS = 1e-300  # normalized objectives lie in [0, 1]: 1 / eps stays finite


def characteristic_names(layers: Iterable[str] = (), *, spatial: bool = False
                         ) -> tuple[str, ...]:
    """The characteristics a threshold or an objective may name (the candidate table's).

    Parameters
    ----------
    layers : iterable of str, optional
        The study's extra map layers (``workspace.layers``): their summaries
        (``conditioning_min``, ...) follow the workspace characteristics.

    Examples
    --------
    >>> characteristic_names()[:4]
    ('sign', 'area_points', 'area', 'perimeter_points')
    >>> characteristic_names(["conditioning"])[-2:]
    ('conditioning_min', 'conditioning_mean')
    >>> characteristic_names(spatial=True)[:3]
    ('sign', 'volume_points', 'volume')

    With ``spatial``, the characteristics of 3-D workspaces
    (:mod:`samm.workspaces.spatial.characteristics`; no layers).
    """
    if spatial:
        from ..workspaces.spatial.characteristics import (
            SPATIAL_TABLE_CHARACTERISTICS,
            spatial_layer_columns,
        )

        return (*(c.name for c in SPATIAL_TABLE_CHARACTERISTICS),
                *spatial_layer_columns(layers))
    return (*(c for c in _WORKSPACE_COLUMNS if c != "label"), *layer_columns(layers))


def _check_name(key: str, value: object, name: object, layers: tuple[str, ...] | None) -> None:
    """Refuse a threshold's or an objective's ``name`` that summarizes a layer not in the
    study's ``layers`` (None: every registered layer is allowed)."""
    c = _LAYER_CHARACTERISTICS.get(name) if isinstance(name, str) else None
    if c is not None and layers is not None and c.layer not in layers:
        raise ConfigError(key, value, f"{name!r} summarizes the map layer {c.layer!r}, which"
                          f" the study does not compute: add {c.layer!r} to workspace.layers"
                          f" (now {list(layers)})")


@dataclass(frozen=True)
class Threshold:
    """Inclusive bounds on one characteristic: keep the candidates with ``lo <= value <= hi``.

    Attributes
    ----------
    name : str
        The characteristic.
    lo, hi : float or None
        The bounds; None leaves that side open (the table's ``min`` and ``max``).
    """

    name: str
    lo: float | None = None
    hi: float | None = None

    def to_table(self) -> dict[str, float]:
        """The bounds as the table's ``{min = ..., max = ...}`` (open sides left out)."""
        out = {}
        if self.lo is not None:
            out["min"] = self.lo
        if self.hi is not None:
            out["max"] = self.hi
        return out


@dataclass(frozen=True, kw_only=True)
class SelectionSettings:
    """The validated ``[selection]`` table of a study: every field with its default.

    Build one with :meth:`from_table` (a table as read from TOML or JSON) or directly; either
    way it is validated, and an invalid value raises :class:`samm.errors.ConfigError` naming
    ``selection.KEY`` and the value.

    Attributes
    ----------
    candidates : {"all", "best_per_design"}
        Which workspaces are candidates: every one, or the largest of each design.
    thresholds : tuple of Threshold
        Bounds on characteristics (method, §2.5); default none.
    objectives : tuple of Objective
        Default the thesis's (area max, compactness min, mean max, std min).
    method : {"smart", "epsilon_box", "farthest_point"}
        How the Pareto front is reduced (:func:`samm.selection.reduce_front`).
    delta_t, delta_r : float or tuple of float
        The smart filter's Δt and Δr, one for all objectives or one per objective, >= 0
        (thesis: 0.0245 and 10).
    normalize : bool
        Normalize the objectives to [0, 1] over the front before reducing it.
    eps : float or tuple of float
        The ε-box sides, > 0 (default 0.05).
    k : int
        How many designs farthest-point sampling keeps, >= 1 (default 8).
    weights : tuple of (str, float)
        Trade-off weights of some objectives, >= 0; the others weigh 1.
    given : dict or None
        The table :meth:`from_table` read (None when built directly): what
        :meth:`given_table` writes back, so that a study file and its hash round trip. Not
        compared, and not copied by :func:`dataclasses.replace`.
    layers : tuple of str or None
        The layers :meth:`from_table` checked the names against (None: any); not compared.
    """

    candidates: str = "all"
    thresholds: tuple[Threshold, ...] = ()
    objectives: tuple[Objective, ...] = DEFAULT_OBJECTIVES
    method: str = "smart"
    delta_t: float | tuple[float, ...] = 0.0245
    delta_r: float | tuple[float, ...] = 10.0
    normalize: bool = True
    eps: float | tuple[float, ...] = 0.05
    k: int = 8
    weights: tuple[tuple[str, float], ...] = ()
    given: dict | None = field(default=None, init=False, compare=False, repr=False)
    layers: tuple[str, ...] | None = field(default=None, init=False, compare=False, repr=False)
    spatial: bool = False

    def __post_init__(self) -> None:
        for name, value in _parse(self.to_table(), spatial=self.spatial).items():
            object.__setattr__(self, name, value)

    @classmethod
    def from_table(cls, table: Mapping[str, Any] | None, *,
                   layers: Iterable[str] | None = (), spatial: bool = False
                   ) -> SelectionSettings:
        """Validate a ``[selection]`` table; keys left out take their defaults.

        Parameters
        ----------
        table : mapping or None
            The table as read from TOML (or JSON); None is the empty table.
        layers : iterable of str or None, optional
            The study's extra map layers (``workspace.layers``; none by default): a threshold
            or an objective may name their summaries (``conditioning_min``, ...), and only
            theirs. None accepts the summaries of every registered layer, as settings built
            directly (or by :func:`dataclasses.replace`) do: the study's check is this one.
        spatial : bool, optional
            The settings of a spatial study (the Delta's): thresholds and objectives name the
            characteristics of 3-D workspaces (``volume``, ``compactness`` = σ³/V², ...), and
            the default objectives are :data:`~.objectives.DEFAULT_SPATIAL_OBJECTIVES`.

        Returns
        -------
        SelectionSettings

        Raises
        ------
        ConfigError
            Naming ``selection.KEY`` (``selection.thresholds.NAME.min``, ...) and the value of
            the first problem found; for a layer's summary when ``layers`` lacks the layer,
            saying to add it to ``workspace.layers``.
        """
        out = object.__new__(cls)  # the fields are validated: no second pass through __post_init__
        layers = None if layers is None else tuple(check_layer_names(layers, "workspace.layers"))
        for name, value in _parse({} if table is None else table, layers,
                                  spatial=bool(spatial)).items():
            object.__setattr__(out, name, value)
        object.__setattr__(out, "spatial", bool(spatial))
        object.__setattr__(out, "given", copy.deepcopy(dict(table or {})))
        object.__setattr__(out, "layers", layers)
        return out

    def given_table(self) -> dict[str, Any]:
        """The table as given to :meth:`from_table` (a copy), else the full :meth:`to_table`."""
        return copy.deepcopy(self.given) if self.given is not None else self.to_table()

    def to_table(self) -> dict[str, Any]:
        """The settings as a full ``[selection]`` table (every key; lists, not tuples).

        :meth:`from_table` reads it back to equal settings; it is what ``summary.json`` holds.
        """
        thresholds, objectives, weights = self.thresholds, self.objectives, self.weights
        # Before __post_init__ has normalized them, the fields may also hold table forms.
        if _all_of(thresholds, Threshold):
            thresholds = {t.name: t.to_table() for t in thresholds}
        if isinstance(objectives, tuple | list):
            objectives = [f"{o.name}:{o.direction}" if isinstance(o, Objective) else o
                          for o in objectives]
        if _all_of(weights, tuple) and all(len(pair) == 2 for pair in weights):
            weights = dict(weights)
        return {
            "candidates": self.candidates,
            "thresholds": thresholds,
            "objectives": objectives,
            "method": self.method,
            "delta_t": _listed(self.delta_t),
            "delta_r": _listed(self.delta_r),
            "normalize": self.normalize,
            "eps": _listed(self.eps),
            "k": self.k,
            "weights": weights,
        }

    # -- derived views -----------------------------------------------------------------------
    @property
    def objective_names(self) -> tuple[str, ...]:
        """The objectives' characteristics, in order."""
        return tuple(o.name for o in self.objectives)

    @property
    def weights_by_name(self) -> dict[str, float]:
        """The weights given, ``{objective: weight}`` (objectives not named weigh 1)."""
        return dict(self.weights)

    def weight(self, name: str) -> float:
        """The trade-off weight of objective ``name`` (1 unless given)."""
        return self.weights_by_name.get(name, 1.0)

    def per_objective(self, key: str) -> tuple[float, ...]:
        """``delta_t``, ``delta_r`` or ``eps`` with one value per objective.

        Examples
        --------
        >>> SelectionSettings(delta_t=0.1).per_objective("delta_t")
        (0.1, 0.1, 0.1, 0.1)
        """
        if key not in _PER_OBJECTIVE:
            raise ValueError(f"{key!r} is not a per-objective setting (one of"
                             f" {', '.join(_PER_OBJECTIVE)})")
        value = getattr(self, key)
        return value if isinstance(value, tuple) else (value,) * len(self.objectives)

    def bounds(self) -> dict[str, tuple[float | None, float | None]]:
        """The thresholds as :func:`samm.selection.apply_thresholds` takes them."""
        return {t.name: (t.lo, t.hi) for t in self.thresholds}

    def reduce_options(self) -> dict[str, Any]:
        """The options of :func:`samm.selection.reduce_front` for :attr:`method`."""
        required, optional = METHOD_OPTIONS[self.method]
        return {name: _listed(getattr(self, name)) for name in (*required, *optional)}


def _listed(value):
    return list(value) if isinstance(value, tuple | list) else value


def _all_of(value, kind) -> bool:
    """Whether ``value`` is a tuple of ``kind`` (the form of a normalized field)."""
    return isinstance(value, tuple) and all(isinstance(v, kind) for v in value)


# ------------------------------------------------------------------------------------------------
# Validation
# ------------------------------------------------------------------------------------------------
def _parse(table: Mapping[str, Any], layers: tuple[str, ...] | None = None, *,
           spatial: bool = False) -> dict[str, Any]:
    """The fields of :class:`SelectionSettings` from a ``[selection]`` table, validated; the
    summaries of extra layers ``layers`` (of every registered one when None) may be named;
    ``spatial``: the names and default objectives of a spatial study."""
    if not isinstance(table, Mapping):
        raise ConfigError("selection", table, "must be a table")
    for key in table:
        if key not in KEYS:
            raise ConfigError(f"selection.{key}", table[key],
                              f"unknown key (known keys: {', '.join(KEYS)})")
    default = {f.name: f.default for f in fields(SelectionSettings) if f.init}
    names = characteristic_names(extra_layers() if layers is None else layers, spatial=spatial)
    out: dict[str, Any] = {}

    candidates = table.get("candidates", default["candidates"])
    if not isinstance(candidates, str) or candidates not in CANDIDATES:
        raise ConfigError("selection.candidates", candidates, 'must be "all" or "best_per_design"')
    out["candidates"] = candidates

    thresholds = table.get("thresholds", {})
    if not isinstance(thresholds, Mapping):
        raise ConfigError("selection.thresholds", thresholds, "must be a table")
    parsed_thresholds = []
    for name, bounds in thresholds.items():
        key = f"selection.thresholds.{name}"
        _check_name(key, bounds, name, layers)
        if name not in names and name not in KEPT_NAMES:
            known = ", ".join((*names, *KEPT_NAMES))
            raise ConfigError(key, bounds, f"unknown characteristic (known: {known})")
        if not isinstance(bounds, Mapping) or not bounds or set(bounds) - {"min", "max"}:
            raise ConfigError(key, bounds, "must be {min = ...}, {max = ...} or both")
        side = {s: finite_number(f"{key}.{s}", bounds[s]) for s in ("min", "max") if s in bounds}
        if "min" in side and "max" in side and side["min"] > side["max"]:
            raise ConfigError(f"{key}.min", bounds["min"],
                              f"exceeds max (min {side['min']:g} > max {side['max']:g}: no"
                              " candidate can pass)")
        parsed_thresholds.append(Threshold(name, side.get("min"), side.get("max")))
    out["thresholds"] = tuple(parsed_thresholds)

    defaults = DEFAULT_SPATIAL_OBJECTIVES if spatial else DEFAULT_OBJECTIVES
    objectives = table.get("objectives", [f"{o.name}:{o.direction}" for o in defaults])
    if not isinstance(objectives, list | tuple) or not objectives:
        raise ConfigError("selection.objectives", objectives,
                          'must be a non-empty list like ["area:max", "compactness:min"]')
    parsed_objectives: list[Objective] = []
    for item in objectives:
        if isinstance(item, Objective):
            item = f"{item.name}:{item.direction}"
        name, _, direction = item.partition(":") if isinstance(item, str) else ("", "", "")
        _check_name("selection.objectives", item, name, layers)
        if name not in names or direction not in ("max", "min"):
            raise ConfigError("selection.objectives", item,
                              f'must be "NAME:max" or "NAME:min", NAME one of {", ".join(names)}')
        if any(o.name == name for o in parsed_objectives):
            raise ConfigError("selection.objectives", item, "names an objective twice")
        parsed_objectives.append(Objective(name, direction))
    out["objectives"] = tuple(parsed_objectives)
    m = len(parsed_objectives)

    method = table.get("method", default["method"])
    if not isinstance(method, str) or method not in METHODS:
        raise ConfigError("selection.method", method, f"must be one of {', '.join(METHODS)}")
    out["method"] = method

    for key in _PER_OBJECTIVE:
        value = table.get(key, default[key])
        out[key] = _per_objective(f"selection.{key}", value, m, positive=key == "eps")

    normalize = table.get("normalize", default["normalize"])
    if not isinstance(normalize, bool):
        raise ConfigError("selection.normalize", normalize, "must be true or false")
    eps = out["eps"] if isinstance(out["eps"], tuple) else (out["eps"],)
    if any(e < _MIN_EPS for e in eps):  # else the ε-box numbers overflow after the sweep
        raise ConfigError("selection.eps", _listed(table.get("eps", default["eps"])),
                          f"must be at least {_MIN_EPS:g} (smaller boxes overflow the box"
                          " numbers)")
    out["normalize"] = normalize

    k = table.get("k", default["k"])
    if isinstance(k, bool) or not isinstance(k, int) or k < 1:
        raise ConfigError("selection.k", k, "must be a positive integer")
    out["k"] = int(k)

    weights = table.get("weights", {})
    if not isinstance(weights, Mapping):
        raise ConfigError("selection.weights", weights, "must be a table of NAME = weight")
    objective_names = [o.name for o in parsed_objectives]
    parsed_weights = []
    for name, w in weights.items():
        if name not in objective_names:
            raise ConfigError(f"selection.weights.{name}", w, "is not one of the objectives")
        if finite_number(f"selection.weights.{name}", w, limit=None) < 0:  # relative
            raise ConfigError(f"selection.weights.{name}", w, "must not be negative")
        parsed_weights.append((name, float(w)))
    if len(parsed_weights) == m and not any(w > 0 for _, w in parsed_weights):
        raise ConfigError("selection.weights", dict(weights),
                          "at least one weight must be positive")
    out["weights"] = tuple(parsed_weights)
    return out


def _per_objective(key: str, value: object, m: int, *, positive: bool = False
                   ) -> float | tuple[float, ...]:
    """A number, or a list of one number per objective, >= 0 (> 0 when ``positive``)."""
    many = isinstance(value, list | tuple)
    if many and len(value) != m:
        raise ConfigError(key, _listed(value), f"needs one value per objective ({m})")
    values = [finite_number(key, v) for v in (value if many else [value])]
    if positive and any(v <= 0 for v in values):
        raise ConfigError(key, _listed(value), "must be positive")
    if any(v < 0 for v in values):
        raise ConfigError(key, _listed(value), "must not be negative")
    return tuple(values) if many else values[0]


DEFAULT_SELECTION = SelectionSettings()
"""Every setting at its default (the thesis's, with no threshold)."""
