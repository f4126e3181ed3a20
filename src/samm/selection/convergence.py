"""Grid convergence of a selection: does the kept set survive a finer handle grid?

A study chooses its designs on characteristics measured at the sweep's handle step and ranks them
on the same designs re-mapped at the final step (method.md §2.5). When the two steps differ the
characteristics move, and a design chosen at the sweep step may no longer be what the selection
would choose at the final step. The functions here measure that, on plain arrays:

- :func:`non_dominated`: which of a set of designs no other design of the set dominates;
- :func:`relative_change`: how much each characteristic moved between the steps;
- :func:`grid_convergence`: both, for the kept set of a study, with the study-level stability
  (the fraction of kept designs still non-dominated among the kept at the final step);
- :func:`jaccard`: the overlap of two kept sets (of two sweeps at different steps).

Characteristics counted in grid points (``area_points``, ``perimeter_points``) are compared in
physical terms: λ·s² and ρ·s, so that a count at 1.76 and one at 0.30 measure the same thing.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence

import numpy as np

from . import Objective, apply_thresholds, objective_matrix

__all__ = ["STEP_POWER", "grid_convergence", "jaccard", "non_dominated", "relative_change",
           "step_scaled"]

STEP_POWER = {"area_points": 2, "perimeter_points": 1}
"""Characteristics counted in grid points, and the power of the step that makes them physical
(λ·s² is an area, ρ·s a length)."""


def step_scaled(name: str, values, step: float) -> np.ndarray:
    """A characteristic in physical terms: counts times ``step**power``, others unchanged.

    Examples
    --------
    >>> step_scaled("area_points", [6, 192], 0.3)
    array([ 0.54, 17.28])
    >>> step_scaled("mean", [1.5], 0.3)
    array([1.5])
    """
    v = np.asarray(values, dtype=np.float64)
    power = STEP_POWER.get(name, 0)
    return v * step**power if power else v.copy()


def non_dominated(F) -> np.ndarray:
    """Which rows of ``F`` (objectives, all minimized) no other row dominates.

    Row ``j`` dominates row ``i`` when it is ``<=`` in every objective and ``<`` in at least one.
    Unlike :func:`samm.selection.pareto_front`, duplicates are all non-dominated (a copy
    dominates nothing). A row with a NaN is neither non-dominated nor dominates another.

    Parameters
    ----------
    F : array_like of shape (n, m)

    Returns
    -------
    ndarray of shape (n,), bool

    Examples
    --------
    >>> non_dominated([[0.0, 1.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [np.nan, 0.0]])
    array([ True,  True, False,  True, False])
    """
    F = np.asarray(F, dtype=np.float64)
    if F.ndim != 2:
        raise ValueError(f"F must be 2-D, got shape {F.shape}")
    finite = np.all(np.isfinite(F), axis=1)
    G = F[finite]
    # le[i, j]: row j is <= row i everywhere; lt[i, j]: row j < row i somewhere.
    le = np.all(G[None, :, :] <= G[:, None, :], axis=2)
    lt = np.any(G[None, :, :] < G[:, None, :], axis=2)
    out = np.zeros(len(F), dtype=bool)
    out[finite] = ~np.any(le & lt, axis=1)
    return out


def relative_change(before, after) -> np.ndarray:
    """``(after - before) / |before|``, element-wise; 0 where both are 0, NaN where undefined.

    Examples
    --------
    >>> relative_change([2.0, 0.0, 0.0, 1.0], [3.0, 0.0, 1.0, np.nan])
    array([0.5, 0. , inf, nan])
    """
    b = np.asarray(before, dtype=np.float64)
    a = np.asarray(after, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = (a - b) / np.abs(b)
    out[(a == b) & np.isfinite(a)] = 0.0
    return out


def jaccard(a: Iterable, b: Iterable) -> float:
    """The Jaccard index ``|a ∩ b| / |a ∪ b|`` of two sets (1 when both are empty).

    Examples
    --------
    >>> jaccard([1, 2, 3], [2, 3, 4])
    0.5
    """
    a, b = set(a), set(b)
    union = a | b
    return len(a & b) / len(union) if union else 1.0


def grid_convergence(
    sweep: Mapping[str, np.ndarray],
    final: Mapping[str, np.ndarray],
    objectives: Sequence[Objective],
    *,
    sweep_step: float,
    final_step: float,
    thresholds: Mapping[str, tuple[float | None, float | None]] | None = None,
) -> dict:
    """How the kept designs fare at the final step.

    Parameters
    ----------
    sweep : mapping of str to ndarray of shape (n,)
        The kept designs' characteristics at the sweep step (at least the objectives' and the
        thresholds' columns).
    final : mapping of str to ndarray of shape (n,)
        The same characteristics of the same designs at the final step, NaN for a design whose
        workspace vanished there.
    objectives : sequence of Objective
    sweep_step, final_step : float
        The two handle steps (for the characteristics counted in points, see
        :data:`STEP_POWER`).
    thresholds : mapping of str to (lo, hi), optional
        The study's thresholds, as :func:`samm.selection.apply_thresholds` takes them, in the
        sweep step's terms; a bound on a point count is scaled to the final step.

    Returns
    -------
    dict
        ``pareto`` (ndarray of bool, shape (n,)): still non-dominated among the kept designs at
        the final step (a vanished design is not); ``dominated_by`` (list of n lists of row
        indices: the kept designs that dominate it there); ``passes_thresholds`` (ndarray of
        bool): its final characteristics pass the thresholds; ``change`` (dict of objective name
        to ndarray): the relative change of each objective's characteristic, final against
        sweep, counts compared as physical quantities; ``vanished`` (ndarray of bool): its
        workspace vanished at the final step (NaN final values); ``stability`` (float): the
        fraction of kept designs with ``pareto`` true (1.0 for an empty set).

    Examples
    --------
    Two designs; at the final step the second loses area and becomes dominated:

    >>> from samm.selection import Objective
    >>> objs = [Objective("area", "max"), Objective("std", "min")]
    >>> sweep = {"area": np.array([10.0, 12.0]), "std": np.array([0.1, 0.2])}
    >>> final = {"area": np.array([10.0, 9.0]), "std": np.array([0.1, 0.2])}
    >>> g = grid_convergence(sweep, final, objs, sweep_step=1.0, final_step=0.5)
    >>> g["pareto"], g["stability"], g["change"]["area"]
    (array([ True, False]), 0.5, array([ 0.  , -0.25]))
    """
    objectives = tuple(objectives)
    n = len(next(iter(final.values()))) if final else 0
    F = objective_matrix(final, objectives) if n else np.empty((0, len(objectives)))
    pareto = non_dominated(F) if n else np.zeros(0, dtype=bool)
    dominated_by: list[list[int]] = []
    for i in range(n):
        if pareto[i] or not np.all(np.isfinite(F[i])):
            dominated_by.append([])
            continue
        le = np.all(F[i] >= F, axis=1) & np.any(F[i] > F, axis=1)
        dominated_by.append(np.flatnonzero(le).tolist())
    change = {}
    for obj in objectives:
        before = step_scaled(obj.name, sweep[obj.name], sweep_step)
        after = step_scaled(obj.name, final[obj.name], final_step)
        change[obj.name] = relative_change(before, after)
    passes = np.ones(n, dtype=bool)
    if thresholds and n:
        scaled = {}
        for name, (lo, hi) in thresholds.items():
            k = (sweep_step / final_step) ** STEP_POWER.get(name, 0)
            scaled[name] = (None if lo is None else lo * k, None if hi is None else hi * k)
        passes = apply_thresholds({name: np.asarray(final[name], dtype=np.float64)
                                   for name in thresholds}, scaled)
    vanished = ~np.all(np.isfinite(F), axis=1)
    return {
        "pareto": pareto,
        "dominated_by": dominated_by,
        "passes_thresholds": passes,
        "change": change,
        "stability": float(pareto.mean()) if n else 1.0,
        "vanished": vanished,
    }
