"""Thresholds that remove no candidate (``summary.json``'s ``warnings``), and the thresholds the
sweep's selection applies."""

from __future__ import annotations

import dataclasses

import numpy as np

from .._units import UNIT_NAMES
from ..selection import SelectionSettings
from ..workspaces.characteristics import KEPT_NAMES, Units, layers_in

__all__ = ["idle_thresholds", "sweep_settings", "threshold_warnings"]


def idle_thresholds(columns: dict, settings: SelectionSettings | dict) -> list[str]:
    """The thresholds that remove no candidate, each applied alone.

    Parameters
    ----------
    columns : dict of str to ndarray
        The candidate table's columns.
    settings : SelectionSettings or dict
        As :func:`selection_settings` returns, or a ``[selection]`` table;
        ``candidates = "best_per_design"`` limits the candidates to the best workspace of each
        design.

    Returns
    -------
    list of str
        The names of the thresholds that keep every candidate (none when there is no candidate).

    Examples
    --------
    >>> import numpy as np
    >>> cols = {"design_id": np.arange(3), "workspace": np.zeros(3, dtype=int),
    ...         "area": np.array([1.0, 2.0, 3.0]), "mean": np.array([0.1, 0.2, 0.3])}
    >>> settings = SelectionSettings.from_table(
    ...     {"thresholds": {"area": {"min": 0.0}, "mean": {"min": 0.15}}})
    >>> idle_thresholds(cols, settings)
    ['area']
    """
    from .. import selection as sel

    if not isinstance(settings, SelectionSettings):
        settings = SelectionSettings.from_table(settings, layers=layers_in(columns))
    pool = np.ones(len(columns["design_id"]), dtype=bool)
    if settings.candidates == "best_per_design":
        pool &= columns["workspace"] == 0
    if not pool.any():
        return []
    idle = []
    for name, bounds in settings.bounds().items():
        keep = sel.apply_thresholds(columns, {name: bounds})
        if keep[pool].all():
            idle.append(name)
    return idle


def threshold_warnings(columns: dict, settings: SelectionSettings,
                       units: Units) -> dict[str, str]:
    """``{name: sentence}`` for each threshold that removes no candidate (see
    :func:`idle_thresholds`), the sentence naming its bounds and the candidates' range."""
    n = len(columns["design_id"])
    if settings.candidates == "best_per_design":
        n = int(np.count_nonzero(columns["workspace"] == 0))
    out = {}
    all_bounds = settings.bounds()
    for name in idle_thresholds(columns, settings):
        u = units.of(name)
        shown = ", ".join(f"{side} = {value:g}{' ' + u if u else ''}"
                          for side, value in zip(("min", "max"), all_bounds[name], strict=True)
                          if value is not None)
        v = np.asarray(columns[name], dtype=float)
        v = v[np.isfinite(v)]
        span = (f"; the candidates' {name} ranges from {v.min():.4g} to {v.max():.4g}"
                f"{' ' + u if u else ''}") if v.size else ""
        out[name] = (f"the threshold selection.thresholds.{name} ({shown}) keeps every one of"
                     f" the {n:,} candidates: it removes none{span} (the study's lengths are in"
                     f" {UNIT_NAMES.get(units.length, units.length)})")
    return out


def sweep_settings(settings: SelectionSettings) -> SelectionSettings:
    """The settings without the thresholds on characteristics of the kept designs only
    (``uniqueness``): those are checked after selection, on the final workspaces."""
    return dataclasses.replace(settings, thresholds=tuple(
        t for t in settings.thresholds if t.name not in KEPT_NAMES))
