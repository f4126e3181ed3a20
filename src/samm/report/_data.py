"""Reading a finished study's run directory into what the report shows.

The run directory is the one :func:`samm.runs.run_study` writes: ``manifest.json`` (the
resolved study), ``summary.json`` (counts, timings, selection settings, ranked rows),
``candidates.parquet``, ``pareto.parquet`` and ``smart.parquet``; it is read with
:class:`samm.io.run.FinishedRun`, and its selection settings with
:class:`samm.selection.SelectionSettings`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from .._units import DEFAULT_UNIT
from ..errors import ConfigError
from ..io.layout import SUMMARY
from ..io.run import FinishedRun
from ..io.store import RunDirectoryError
from ..io.summary import Counts, ReferenceSummary, RunSummary
from ..selection import SelectionSettings, candidate_mask
from ..workspaces.characteristics import Units, layers_in

__all__ = ["RunData", "empty_reason", "load_run", "reference_of", "threshold_mask"]

STAGES = (
    ("designs", "designs tried"),
    ("workspaces", "candidate workspaces"),
    ("post_threshold", "after the thresholds"),
    ("pareto", "Pareto-optimal"),
    ("smart", "reduced (smart) set"),
)

# Columns the report reads from the candidate table (the Pareto plots need no more).
_PLOT_COLUMNS = ("design_id", "workspace", "area", "area_points", "compactness", "mean", "std",
                 "median", "perimeter_points", "inscribed_radius")


@dataclass(frozen=True, eq=False)
class RunData:
    """A finished study, as read from its run directory.

    Attributes
    ----------
    path : Path
    manifest : dict
    summary : RunSummary
    study : Study
        Rebuilt from the manifest (:func:`samm.study.study_from_tables`).
    candidates, pareto, smart : dict of str to ndarray
        Columns of the tables (``candidates`` holds only the columns the report needs).
    """

    path: Path
    manifest: dict
    summary: RunSummary
    study: object
    candidates: dict
    pareto: dict
    smart: dict

    @property
    def counts(self) -> Counts:
        return self.summary.counts

    @cached_property
    def settings(self) -> SelectionSettings:
        """The selection settings the run used (``summary.json``'s, validated)."""
        return SelectionSettings.from_table(self.summary.selection, layers=self.layers)

    @property
    def layers(self) -> tuple[str, ...]:
        """The study's extra map layers (``workspace.layers``); none without a study."""
        return tuple(getattr(getattr(self.study, "workspace", None), "layers", ()))

    @property
    def selection(self) -> dict:
        """The selection settings as a full ``[selection]`` table (every default filled in)."""
        return self.settings.to_table()

    @property
    def objectives(self) -> list[tuple[str, str]]:
        return [(o.name, o.direction) for o in self.settings.objectives]

    @property
    def unit(self) -> str:
        """The study's length unit, as the run stored it (inches for a run that states none)."""
        unit = self.summary.unit or getattr(self.study, "unit", None)
        return unit if isinstance(unit, str) else DEFAULT_UNIT

    @property
    def units(self) -> Units:
        """The run's units: its length unit and its mechanism's det J dimension."""
        mech = getattr(self.study, "mechanism", None)
        return Units(self.unit, getattr(mech, "det_j_length_power", 1))

    @property
    def warnings(self) -> list[str]:
        """What the run warned about (a threshold that removes no candidate, ...)."""
        return list(self.summary.warnings)

    @property
    def n_smart(self) -> int:
        return len(self.smart.get("design_id", ()))

    def usable_smart(self) -> np.ndarray:
        """Rows of the smart table whose workspace survived the final re-mapping (and, with
        ``[build] link_width``, kept the link clearance there: ``buildable_at_final``)."""
        if not self.n_smart:
            return np.empty(0, dtype=np.int64)
        ok = np.isfinite(np.asarray(self.smart["final_area"], dtype=float))
        if "buildable_at_final" in self.smart:
            ok &= np.asarray(self.smart["buildable_at_final"], dtype=bool)
        return np.flatnonzero(ok)


def load_run(run_dir) -> RunData:
    """Read a finished study's run directory.

    Raises
    ------
    RunDirectoryError
        If ``run_dir`` is not a directory, lacks a file of a finished study, or holds a file
        that does not read (:class:`samm.io.run.FinishedRun`), or its study or selection
        settings do not load.
    """
    from ..study import study_from_tables

    run = FinishedRun(run_dir)
    study = run.study(study_from_tables)
    run.require_planar(study, "the report")
    try:
        settings = SelectionSettings.from_table(run.summary.selection,
                                                layers=study.workspace.layers)
    except ConfigError as exc:
        raise RunDirectoryError(run.path, f"{SUMMARY}: its selection settings do not load:"
                                          f" {exc}") from None
    wanted = [*_PLOT_COLUMNS, *settings.objective_names, *(t.name for t in settings.thresholds)]
    candidates = run.table("candidates", wanted)
    pareto = run.table("pareto", wanted)
    smart = run.smart_table(settings.objective_names)  # the explorer's check too
    return RunData(run.path, run.manifest, run.summary, study, candidates, pareto, smart)


def reference_of(run: RunData) -> ReferenceSummary | None:
    """The published study the run's study declares as its reference (the summary's, or for a
    run of an older samm :meth:`samm.references.Reference.to_dict`), or None: compare with
    nothing."""
    from ..references import REFERENCES

    if run.summary.reference is not None:
        return run.summary.reference
    name = getattr(run.study, "reference", None)
    return ReferenceSummary.from_json(REFERENCES[name].to_dict()) if name in REFERENCES else None


def threshold_mask(columns: dict, selection: SelectionSettings | dict) -> np.ndarray:
    """Which rows pass the study's candidate rule and thresholds (bounds inclusive).

    ``selection`` is the settings or a ``[selection]`` table (see
    :func:`samm.selection.candidate_mask`), which may name the summaries of the layers
    whose columns ``columns`` holds.
    """
    if not isinstance(selection, SelectionSettings):
        selection = SelectionSettings.from_table(selection, layers=layers_in(columns))
    return candidate_mask(columns, selection)


def describe_thresholds(selection: dict, units: Units) -> str:
    """The thresholds in words, e.g. ``area ≥ 17.28 in²``."""
    from ._format import fmt

    parts = []
    for name, bounds in selection.get("thresholds", {}).items():
        u = units.of(name)
        u = f" {u}" if u else ""
        lo, hi = bounds.get("min"), bounds.get("max")
        if lo is not None and hi is not None:
            parts.append(f"{fmt(lo)}{u} ≤ {name} ≤ {fmt(hi)}{u}")
        elif lo is not None:
            parts.append(f"{name} ≥ {fmt(lo)}{u}")
        elif hi is not None:
            parts.append(f"{name} ≤ {fmt(hi)}{u}")
    return ", ".join(parts)


def empty_reason(run: RunData) -> str | None:
    """Why the study has no design to show, naming the stage that emptied the set; else None."""
    c = run.counts
    sel = run.selection
    unit = run.unit
    if run.n_smart and len(run.usable_smart()):
        return None
    n_designs, n_ws = c.designs, c.workspaces
    if n_designs == 0:
        return "The design space is empty: there was no design to try."
    if n_ws == 0:
        return (f"The sweep emptied the set: none of the {n_designs:,} designs has a usable"
                f" workspace at the sweep step ({fmt_step(run.summary.sweep_step)}"
                f" {unit}). Every handle location failed the leg limits, the ill-conditioning"
                " threshold |ω| ≥ T or the one-sign condition over the orientation range.")
    if c.post_threshold == 0:
        rule = describe_thresholds(sel, run.units) or "no threshold"
        extra = (" (only the best workspace of each design is a candidate)"
                 if sel["candidates"] == "best_per_design" else "")
        best = ""
        names = list(sel["thresholds"])
        if names and names[0] in run.candidates and len(run.candidates[names[0]]):
            v = np.asarray(run.candidates[names[0]], dtype=float)
            u = run.units.of(names[0])
            u = f" {u}" if u else ""
            best = (f" The candidates' {names[0]} ranges from {np.nanmin(v):.4g} to"
                    f" {np.nanmax(v):.4g}{u}.")
        return (f"The thresholds emptied the set: none of the {n_ws:,} candidate workspaces"
                f"{extra} passed {rule}.{best}")
    if c.pareto == 0:
        return "The Pareto filter emptied the set (no non-dominated candidate)."
    if c.smart == 0:
        return (f"The reduction ({sel['method']}) emptied the set: it kept none of"
                f" the {c.pareto:,} Pareto-optimal candidates.")
    return (f"The final re-mapping emptied the set: the workspaces of all {c.smart} kept"
            f" designs vanished at the final step ({fmt_step(run.summary.final_step)}"
            f" {unit}).")


def fmt_step(step) -> str:
    if step is None or not isinstance(step, int | float) or not math.isfinite(step):
        return "?"
    return f"{step:.4g}"
