"""A whole study, end to end: sweep → thresholds → Pareto → reduced set → final re-mapping → ranks.

:func:`run_study` is what ``samm optimize`` runs (method.md §2.5). It writes, in the run
directory beside the sweep's ``candidates.parquet``:

- ``pareto.parquet``: the Pareto-optimal candidates (the candidate table's columns);
- ``smart.parquet``: the reduced set (smart Pareto filter by default), re-mapped at
  ``workspace.final_h_step``: the candidate columns, then ``final_<characteristic>`` for each
  characteristic of the re-mapped workspace (with the per-layer ones of ``workspace.layers``),
  ``ratio_<objective>``, ``score`` and ``rank``,
  the grid-convergence columns ``pareto_at_final``, ``passes_thresholds_at_final`` and
  ``change_<objective>`` (see below), sorted by rank;
- ``summary.json``: the study's length ``unit``, counts at each stage, timings, the selection
  settings used, ``warnings`` (a threshold that removes no candidate is named there: it is
  probably in the wrong unit or too loose), the ranked set, the study's declared reference
  (:mod:`samm.references`, or null) and ``convergence``;
- with ``convergence_step``, ``convergence/``: the same study swept at that second step, a run
  directory of its own.

The Parquet tables carry the study's unit in their key-value metadata (``samm.unit``, and
``samm.units``: the unit of each characteristic column as JSON).

Grid convergence, in every run (:mod:`samm.selection.convergence`): for each kept design,
whether it is still non-dominated among the kept designs at the final step (``pareto_at_final``),
whether its final characteristics still pass the thresholds, and the relative change of each
objective between the sweep step and the final step (counts of points compared as physical
quantities); for the study, the stability: the fraction of kept designs still non-dominated at
the final step. With ``convergence_step`` the whole selection is run again on a sweep at that
step, and summary.json gives the overlap of the two kept sets (Jaccard index of design ids).

The re-mapped workspace of a kept candidate is the workspace of the design's final map, of the
same sign, whose centroid is nearest the candidate's (the finer grid shifts boundaries, not
workspaces). A candidate whose workspace vanishes at the finer step keeps NaN final values and
is ranked last.

The package follows the pipe, one module a stage:

- :mod:`.run`: :func:`run_study`, the entry (its options checked by :func:`check_run_options`,
  :mod:`.options`, with :class:`StudyResult`);
- :mod:`.grid`: a grid study, its sweep into the run store (and the second sweep);
- :mod:`.search`: a search (NSGA-II or NSGA-III) into the run store, its goals and its grid
  baseline;
- :mod:`.space`: the design space of a finished run, whichever strategy made it;
- :mod:`.finish`: selection → final re-mapping (:mod:`.remap`) → trade-off ranks → tables;
- :mod:`.thresholds`: the thresholds that remove no candidate (summary.json's ``warnings``);
- :mod:`.convergence`: the ``convergence`` entry and the second sweep's comparison;
- :mod:`.summary`: the :class:`~samm.io.summary.RunSummary` assembled from the stages (the
  type, and summary.json's keys, are :mod:`samm.io.summary`'s);
- :mod:`.tables`: the Parquet tables written with the study's units.
"""

from .options import StudyResult, check_run_options, selection_settings
from .remap import uniqueness_stride
from .run import run_study
from .search import search_goals
from .space import run_design_space
from .summary import search_summary
from .thresholds import idle_thresholds, threshold_warnings

__all__ = ["StudyResult", "check_run_options", "idle_thresholds", "run_design_space",
           "run_study", "search_goals", "search_summary", "selection_settings",
           "threshold_warnings", "uniqueness_stride"]
