"""Objectives: characteristics to maximize or minimize, as a matrix to minimize (method, §2.5)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from ._columns import _real_column, _table_length

__all__ = ["DEFAULT_OBJECTIVES", "DEFAULT_SPATIAL_OBJECTIVES", "Objective", "objective_matrix"]


@dataclass(frozen=True)
class Objective:
    """One objective of the selection: a characteristic to maximize or minimize.

    Attributes
    ----------
    name : str
        The characteristic's column name (e.g. ``"area"``).
    direction : {"max", "min"}
        Whether larger or smaller values are better.

    Examples
    --------
    >>> Objective("area", "max")
    Objective(name='area', direction='max')
    """

    name: str
    direction: Literal["max", "min"]

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"objective name must be a non-empty string, got {self.name!r}")
        if self.direction not in ("max", "min"):
            raise ValueError(f"objective {self.name!r}: direction must be 'max' or 'min',"
                             f" got {self.direction!r}")


DEFAULT_OBJECTIVES: tuple[Objective, ...] = (
    Objective("area", "max"),
    Objective("compactness", "min"),
    Objective("mean", "max"),
    Objective("std", "min"),
)
"""The thesis's objectives: area λ and mean manipulability ω̄ maximized, compactness ζ and the
standard deviation σ minimized, i.e. (−λ, ζ, −ω̄, σ) minimized."""

DEFAULT_SPATIAL_OBJECTIVES: tuple[Objective, ...] = (
    Objective("volume", "max"),
    Objective("compactness", "min"),
    Objective("mean", "max"),
    Objective("std", "min"),
)
"""The thesis's objectives in three dimensions (a spatial study's default): the volume and the
mean manipulability maximized, the compactness σ³/V² and the standard deviation minimized."""


def _objectives(objectives: Sequence[Objective] | None) -> tuple[Objective, ...]:
    if objectives is None:
        return DEFAULT_OBJECTIVES
    objectives = tuple(objectives)
    if not objectives:
        raise ValueError("objectives is empty")
    for obj in objectives:
        if not isinstance(obj, Objective):
            raise ValueError(f"objectives must be Objective instances, got {obj!r}")
    names = [obj.name for obj in objectives]
    if len(set(names)) != len(names):
        raise ValueError(f"objectives name a characteristic twice: {names}")
    return objectives


def objective_matrix(
    columns: Mapping[str, np.ndarray], objectives: Sequence[Objective] | None = None
) -> np.ndarray:
    """The objective values of every candidate, in "minimize" form.

    Parameters
    ----------
    columns : mapping of str to ndarray of shape (n,)
        The characteristic table.
    objectives : sequence of Objective, optional
        The objectives, in column order; default :data:`DEFAULT_OBJECTIVES`.

    Returns
    -------
    ndarray of shape (n, m), float64
        ``F[:, j]`` is the characteristic of objective ``j``, negated when it is maximized, so that
        every column is to be minimized (the input of :func:`pareto_front`). NaN stays NaN.

    Examples
    --------
    >>> import numpy as np
    >>> cols = {"area": np.array([3.0, 5.0]), "compactness": np.array([12.0, 10.5]),
    ...         "mean": np.array([0.4, 0.2]), "std": np.array([0.05, 0.1])}
    >>> objective_matrix(cols)
    array([[-3.  , 12.  , -0.4 ,  0.05],
           [-5.  , 10.5 , -0.2 ,  0.1 ]])
    """
    objectives = _objectives(objectives)
    n = _table_length(columns)
    F = np.empty((n, len(objectives)), dtype=np.float64)
    for j, obj in enumerate(objectives):
        values = _real_column(columns, obj.name)
        F[:, j] = -values if obj.direction == "max" else values
    return F
