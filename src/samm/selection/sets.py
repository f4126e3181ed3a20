"""The selection as a study sets it: candidates → thresholds → Pareto front → reduced set.

:func:`select_sets` is the one chain that ``samm optimize`` (:mod:`samm.runs`) and the
explorer (:mod:`samm.explorer`) both run, from a :class:`~.settings.SelectionSettings`.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ._columns import _table_length
from .objectives import Objective, objective_matrix
from .pareto import pareto_front
from .reduce import reduce_front
from .settings import SelectionSettings
from .thresholds import apply_thresholds

__all__ = ["candidate_mask", "select_sets"]


def candidate_mask(columns: Mapping[str, np.ndarray], settings: SelectionSettings) -> np.ndarray:
    """Which rows are candidates (:attr:`~SelectionSettings.candidates`) and pass the thresholds.

    Parameters
    ----------
    columns : mapping of str to ndarray of shape (n,)
        The candidate table; it needs ``workspace`` for ``candidates = "best_per_design"`` and
        the columns the thresholds name.
    settings : SelectionSettings

    Returns
    -------
    ndarray of shape (n,), bool

    Examples
    --------
    >>> import numpy as np
    >>> cols = {"workspace": np.array([0, 1, 0]), "area": np.array([3.0, 9.0, 1.0])}
    >>> s = SelectionSettings.from_table({"candidates": "best_per_design",
    ...                                   "thresholds": {"area": {"min": 2.0}}})
    >>> candidate_mask(cols, s)
    array([ True, False, False])
    """
    mask = np.ones(_table_length(columns), dtype=bool)
    if settings.candidates == "best_per_design":
        mask &= np.asarray(columns["workspace"]) == 0
    if settings.thresholds:
        mask &= apply_thresholds(columns, settings.bounds())
    return mask


def select_sets(columns: Mapping[str, np.ndarray], settings: SelectionSettings):
    """Row indices after the thresholds, on the Pareto front, and in the reduced set.

    Parameters
    ----------
    columns : mapping of str to ndarray of shape (n,)
        The candidate table's columns (at least ``design_id``, ``workspace`` and the columns
        the thresholds and objectives name).
    settings : SelectionSettings

    Returns
    -------
    post, front, kept : ndarray of int
        Rows passing the thresholds, Pareto-optimal among them, kept by the reduction.
    objectives : list of Objective
        The settings' objectives.
    """
    post = np.flatnonzero(candidate_mask(columns, settings))
    objectives: list[Objective] = list(settings.objectives)
    F = objective_matrix({k: v[post] for k, v in columns.items()}, objectives)
    front = post[pareto_front(F)] if len(post) else post
    if len(front) == 0:
        return post, front, front, objectives
    F_front = objective_matrix({k: v[front] for k, v in columns.items()}, objectives)
    kept = front[reduce_front(F_front, settings.method, **settings.reduce_options())]
    return post, front, kept, objectives
