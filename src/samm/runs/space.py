"""The design space of a finished run, whichever strategy made it."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ..designs import DesignSpace, design_space

__all__ = ["run_design_space"]


def run_design_space(study, columns: Mapping[str, np.ndarray] | None = None) -> DesignSpace:
    """The designs of a run of ``study``, by design id.

    Parameters
    ----------
    study : Study
    columns : mapping of str to ndarray, optional
        Rows of the run's candidate table (``design_id`` and the searched variables; any
        subset of its rows, e.g. the kept set's) — needed for a search.

    Returns
    -------
    DesignSpace
        The grid's design space (:func:`samm.designs.design_space`), or for a search
        (``design.strategy = "nsga2"``) its ``evaluations`` designs over the searched
        variables, rebuilt from ``columns``: a design with no row there is NaN (it has no
        workspace to show).
    """
    search = study.search
    if search.strategy == "grid":
        return design_space(study)
    names = search.variables
    values = np.full((search.evaluations, len(names)), np.nan)
    if columns is not None and len(columns["design_id"]):
        ids = np.asarray(columns["design_id"], dtype=np.int64)
        for j, name in enumerate(names):
            values[ids, j] = np.asarray(columns[name], dtype=np.float64)
    return DesignSpace(names, values, study.mechanism)
