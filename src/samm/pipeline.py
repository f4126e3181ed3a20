"""Deprecated: the whole study moved to :mod:`samm.runs`; this module re-exports its public
names so that older imports (``from samm.pipeline import run_study``) keep working.

Use :mod:`samm.runs` (:func:`~samm.runs.run_study`, :class:`~samm.runs.StudyResult`, ...).
Patching a name here (``monkeypatch.setattr``) does not reach the code that runs: patch the
module of :mod:`samm.runs` that uses it.
"""

from __future__ import annotations

from .runs import (
    StudyResult,
    check_run_options,
    idle_thresholds,
    run_design_space,
    run_study,
    search_goals,
    search_summary,
    selection_settings,
    threshold_warnings,
    uniqueness_stride,
)
from .selection import select_sets

__all__ = ["StudyResult", "check_run_options", "idle_thresholds", "run_design_space",
           "run_study", "search_goals", "search_summary", "select_sets", "selection_settings",
           "threshold_warnings", "uniqueness_stride"]
