"""The explorer's selection request: a ``POST /api/select`` body, validated into settings.

The page sends the designer's thresholds, objectives, reduction method, deltas and weights as a
``[selection]`` table in JSON; :func:`parse_selection` validates it, with the rules of a study
file (:meth:`samm.selection.SelectionSettings.from_table`, so a bad value gets the message
``samm optimize`` would give) and a few conveniences of the explorer's own, into
:class:`samm.selection.SelectionSettings`. :func:`default_request` is the other way: a run's
settings as such a body (what the page starts from).
"""

from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import Any

from .._checks import MAX_MAGNITUDE, finite_number
from ..errors import ConfigError
from ..selection import DEFAULT_SELECTION, SelectionSettings
from .guard import invalid

__all__ = ["MAX_K", "default_request", "objective_defaults", "parse_selection"]

_OBJECTIVE_KEYS = ("name", "direction", "delta_t", "delta_r", "weight")
MAX_K = 100_000
"""The largest ``k`` (designs kept by the ``top_k`` reduction) the explorer computes."""


def _item_number(value: object, key: str) -> float:
    """A number >= 0 given in an objective object (the explorer's own form of the settings)."""
    v = finite_number(key, value, limit=None if key.endswith(".weight") else MAX_MAGNITUDE)
    if v < 0:
        raise ConfigError(key, value, "must be >= 0")
    return v


def default_request(defaults: SelectionSettings) -> dict:
    """A run's ``[selection]`` settings (``defaults``) in the form of a ``/api/select`` body."""
    d = defaults
    dt, dr = d.per_objective("delta_t"), d.per_objective("delta_r")
    table = d.to_table()
    return {
        "candidates": d.candidates,
        "thresholds": {t.name: {"min": t.lo, "max": t.hi} for t in d.thresholds},
        "objectives": [{"name": o.name, "direction": o.direction, "delta_t": dt[j],
                        "delta_r": dr[j], "weight": d.weight(o.name)}
                       for j, o in enumerate(d.objectives)],
        "method": d.method,
        "normalize": d.normalize,
        "eps": table["eps"],
        "k": d.k,
    }


def objective_defaults() -> dict:
    """Δt, Δr and weight of an objective the designer adds (the ``[selection]`` defaults)."""
    default = DEFAULT_SELECTION
    return {"delta_t": default.delta_t, "delta_r": default.delta_r, "weight": 1.0}


def parse_selection(body: Mapping[str, Any], defaults: SelectionSettings, *,
                    characteristics: Sequence[str], layers: tuple = ()) -> SelectionSettings:
    """Validate a ``/api/select`` body into :class:`samm.selection.SelectionSettings`.

    The body is a ``[selection]`` table as JSON (the same keys, values and rules, checked by
    :meth:`SelectionSettings.from_table <samm.selection.SelectionSettings.from_table>`, so
    that a bad value gets the message ``samm optimize`` would give), with three
    conveniences of the explorer's own:

    - every key is optional, and a key left out takes the run's value; ``thresholds``
      (when given) is the whole set, and a ``null`` bound is an open side;
    - an objective may also be an object ``{"name", "direction", "delta_t", "delta_r",
      "weight"}`` (``direction`` "max" unless given), whose values win over the top-level
      ``delta_t``, ``delta_r`` and ``weights``;
    - an objective's Δt and Δr not given in the body are the run's for that objective
      (the defaults for an objective the run did not have), so the answer's ``delta_t``
      and ``delta_r`` always have one value per objective.

    Parameters
    ----------
    body : mapping
        The request's JSON object.
    defaults : SelectionSettings
        The run's settings (its study's ``[selection]`` table).
    characteristics : sequence of str
        The characteristics of the run's candidates (a threshold on one of them with no bound
        is dropped).
    layers : tuple
        The study's extra map layers (their summaries are characteristics too).

    Raises
    ------
    ClientError
        422 naming the first problem (unknown key or characteristic, wrong type, negative
        delta, empty threshold, ...).
    """
    try:
        return _parse_selection(body, defaults, characteristics, layers)
    except ConfigError as exc:
        raise invalid(str(exc)) from None


def _parse_selection(body: Mapping[str, Any], defaults: SelectionSettings,
                     characteristics: Sequence[str], layers: tuple) -> SelectionSettings:
    if not isinstance(body, Mapping):
        raise invalid("request body must be a JSON object")
    d = defaults
    table = {**d.to_table(), **body}
    names = set(characteristics)

    if isinstance(table["thresholds"], Mapping):  # a null bound is an open side
        thresholds = {}
        for name, bounds in table["thresholds"].items():
            if isinstance(bounds, Mapping):
                bounds = {side: v for side, v in bounds.items() if v is not None}
                if not bounds and name in names:
                    continue
            thresholds[name] = bounds
        table["thresholds"] = thresholds

    item_dt: dict[int, float] = {}
    item_dr: dict[int, float] = {}
    item_w: dict[str, float] = {}
    if isinstance(table["objectives"], list):
        objectives = []
        for i, item in enumerate(table["objectives"]):
            if isinstance(item, Mapping):
                key = f"selection.objectives[{i}]"
                extra = sorted(set(item) - set(_OBJECTIVE_KEYS))
                if extra:
                    raise ConfigError(key, dict(item), f"unknown field(s)"
                                      f" {', '.join(map(repr, extra))}; known:"
                                      f" {', '.join(_OBJECTIVE_KEYS)}")
                name, direction = item.get("name"), item.get("direction", "max")
                for field, into in (("delta_t", item_dt), ("delta_r", item_dr)):
                    if item.get(field) is not None:
                        into[i] = _item_number(item[field], f"{key}.{field}")
                if item.get("weight") is not None and isinstance(name, str):
                    item_w[name] = _item_number(item["weight"], f"{key}.weight")
                if isinstance(name, str) and isinstance(direction, str):
                    item = f"{name}:{direction}"
                else:  # not an objective: SelectionSettings names the problem
                    item = dict(item)
            objectives.append(item)
        table["objectives"] = objectives
    m = len(table["objectives"]) if isinstance(table["objectives"], list) else 0

    # The run's per-objective values may not fit other objectives: they are matched by
    # name below; what the body gives is validated as it is.
    default = DEFAULT_SELECTION
    for key in ("delta_t", "delta_r"):
        if body.get(key) is None:
            table[key] = getattr(default, key)
    if "eps" not in body and isinstance(table["eps"], list) and len(table["eps"]) != m:
        table["eps"] = default.eps
    if "weights" not in body:
        table["weights"] = {}
    settings = SelectionSettings.from_table(table, layers=layers)

    objective_names = settings.objective_names
    deltas = {}
    for key, items in (("delta_t", item_dt), ("delta_r", item_dr)):
        given = settings.per_objective(key) if body.get(key) is not None else None
        run = dict(zip(d.objective_names, d.per_objective(key), strict=True))
        fallback = getattr(d, key) if not isinstance(getattr(d, key), tuple) \
            else getattr(default, key)
        deltas[key] = tuple(
            items[j] if j in items else given[j] if given is not None
            else run.get(name, fallback) for j, name in enumerate(objective_names))
    weights = {**item_w, **settings.weights_by_name}
    if "weights" not in body and not any(isinstance(o, Mapping) for o in body.get(
            "objectives", ())):
        weights = {k: v for k, v in d.weights_by_name.items() if k in objective_names}
    settings = replace(settings, **deltas, weights=tuple(weights.items()))
    if settings.k > MAX_K:
        raise ConfigError("selection.k", settings.k, f"must be at most {MAX_K} in the"
                          " explorer")
    return settings

