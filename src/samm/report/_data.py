"""Reading a finished study's run directory into what the report shows.

The run directory is the one :func:`samm.pipeline.run_study` writes: ``manifest.json`` (the
resolved study), ``summary.json`` (counts, timings, selection settings, ranked rows),
``candidates.parquet``, ``pareto.parquet`` and ``smart.parquet``.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..io.store import RunDirectoryError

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
    manifest, summary : dict
    study : Study
        Rebuilt from the manifest (:func:`samm.config.study_from_tables`).
    candidates, pareto, smart : dict of str to ndarray
        Columns of the tables (``candidates`` holds only the columns the report needs).
    """

    path: Path
    manifest: dict
    summary: dict
    study: object
    candidates: dict
    pareto: dict
    smart: dict

    @property
    def counts(self) -> dict:
        return self.summary.get("counts", {})

    @property
    def selection(self) -> dict:
        return self.summary.get("selection", {})

    @property
    def objectives(self) -> list[tuple[str, str]]:
        objs = self.selection.get("objectives",
                                  ["area:max", "compactness:min", "mean:max", "std:min"])
        return [tuple(o.split(":", 1)) for o in objs]

    @property
    def n_smart(self) -> int:
        return len(self.smart.get("design_id", ()))

    def usable_smart(self) -> np.ndarray:
        """Rows of the smart table whose workspace survived the final re-mapping."""
        if not self.n_smart:
            return np.empty(0, dtype=np.int64)
        return np.flatnonzero(np.isfinite(np.asarray(self.smart["final_area"], dtype=float)))


def _read_json(path: Path, run_dir: Path) -> dict:
    try:
        return json.loads(path.read_text("utf-8"))
    except FileNotFoundError:
        raise RunDirectoryError(run_dir, f"holds no finished study (no {path.name}); run"
                                         " 'samm optimize' into it first") from None
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise RunDirectoryError(run_dir, f"{path.name} is not valid JSON ({exc})") from None


def _read_table(path: Path, run_dir: Path, columns=None) -> dict:
    import pyarrow.parquet as pq

    if not path.exists():
        raise RunDirectoryError(run_dir, f"holds no finished study (no {path.name}); run"
                                         " 'samm optimize' into it first")
    schema = pq.read_schema(path)
    names = [c for c in columns if c in schema.names] if columns is not None else None
    table = pq.read_table(path, columns=names)
    return {n: table.column(n).to_numpy() for n in table.column_names}


def load_run(run_dir) -> RunData:
    """Read a finished study's run directory.

    Raises
    ------
    RunDirectoryError
        If ``run_dir`` is not a directory or lacks a file of a finished study.
    """
    from ..config import study_from_tables

    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        what = "is not a directory" if run_dir.exists() else "does not exist"
        raise RunDirectoryError(run_dir, f"{what}; give the run directory of 'samm optimize'")
    manifest = _read_json(run_dir / "manifest.json", run_dir)
    summary = _read_json(run_dir / "summary.json", run_dir)
    if "pareto" not in summary.get("counts", {}):
        raise RunDirectoryError(run_dir, "holds a sweep but no selection (summary.json has no"
                                         " Pareto count); run 'samm optimize' into it")
    study = study_from_tables(manifest["study"])
    objectives = [o.split(":", 1)[0] for o in summary.get("selection", {}).get("objectives", [])]
    thresholds = list(summary.get("selection", {}).get("thresholds", {}))
    wanted = list(dict.fromkeys([*_PLOT_COLUMNS, *objectives, *thresholds]))
    candidates = _read_table(run_dir / "candidates.parquet", run_dir, wanted)
    pareto = _read_table(run_dir / "pareto.parquet", run_dir, wanted)
    smart = _read_table(run_dir / "smart.parquet", run_dir)
    return RunData(run_dir, manifest, summary, study, candidates, pareto, smart)


def reference_of(run: RunData) -> dict | None:
    """The published study the run's study declares as its reference (as
    :meth:`samm.references.Reference.to_dict` gives it), or None: compare with nothing."""
    from ..references import REFERENCES

    ref = run.summary.get("reference")
    if isinstance(ref, dict) and "counts" in ref:
        return ref
    name = getattr(run.study, "reference", None)
    return REFERENCES[name].to_dict() if name in REFERENCES else None


def threshold_mask(columns: dict, selection: dict) -> np.ndarray:
    """Which rows pass the study's candidate rule and thresholds (bounds inclusive)."""
    n = len(columns.get("design_id", ()))
    mask = np.ones(n, dtype=bool)
    if selection.get("candidates") == "best_per_design" and "workspace" in columns:
        mask &= columns["workspace"] == 0
    for name, bounds in selection.get("thresholds", {}).items():
        if name not in columns:
            continue
        v = np.asarray(columns[name], dtype=float)
        if bounds.get("min") is not None:
            mask &= v >= bounds["min"]
        if bounds.get("max") is not None:
            mask &= v <= bounds["max"]
    return mask


def describe_thresholds(selection: dict, unit: str) -> str:
    """The thresholds in words, e.g. ``area ≥ 17.28 in²``."""
    from ._format import UNITS, fmt

    parts = []
    for name, bounds in selection.get("thresholds", {}).items():
        u = UNITS.get(name, "").format(unit=unit)
        u = f" {u}" if u else ""
        lo, hi = bounds.get("min"), bounds.get("max")
        if lo is not None and hi is not None:
            parts.append(f"{fmt(lo)}{u} ≤ {name} ≤ {fmt(hi)}{u}")
        elif lo is not None:
            parts.append(f"{name} ≥ {fmt(lo)}{u}")
        elif hi is not None:
            parts.append(f"{name} ≤ {fmt(hi)}{u}")
    return ", ".join(parts)


def empty_reason(run: RunData, unit: str = "in") -> str | None:
    """Why the study has no design to show, naming the stage that emptied the set; else None."""
    c = run.counts
    sel = run.selection
    if run.n_smart and len(run.usable_smart()):
        return None
    n_designs, n_ws = c.get("designs", 0), c.get("workspaces", 0)
    if n_designs == 0:
        return "The design space is empty: there was no design to try."
    if n_ws == 0:
        return (f"The sweep emptied the set: none of the {n_designs:,} designs has a usable"
                f" workspace at the sweep step ({fmt_step(run.summary.get('sweep_step'))}"
                f" {unit}). Every handle location failed the leg limits, the ill-conditioning"
                " threshold |det J| ≥ T or the one-sign condition over the orientation range.")
    if c.get("post_threshold", 0) == 0:
        rule = describe_thresholds(sel, unit) or "no threshold"
        extra = (" (only the best workspace of each design is a candidate)"
                 if sel.get("candidates") == "best_per_design" else "")
        best = ""
        names = list(sel.get("thresholds", {}))
        if names and names[0] in run.candidates and len(run.candidates[names[0]]):
            v = np.asarray(run.candidates[names[0]], dtype=float)
            best = (f" The candidates' {names[0]} ranges from {np.nanmin(v):.4g} to"
                    f" {np.nanmax(v):.4g}.")
        return (f"The thresholds emptied the set: none of the {n_ws:,} candidate workspaces"
                f"{extra} passed {rule}.{best}")
    if c.get("pareto", 0) == 0:
        return "The Pareto filter emptied the set (no non-dominated candidate)."
    if c.get("smart", 0) == 0:
        return (f"The reduction ({sel.get('method', 'smart')}) emptied the set: it kept none of"
                f" the {c['pareto']:,} Pareto-optimal candidates.")
    return (f"The final re-mapping emptied the set: the workspaces of all {c['smart']} kept"
            f" designs vanished at the final step ({fmt_step(run.summary.get('final_step'))}"
            f" {unit}).")


def fmt_step(step) -> str:
    if step is None or not isinstance(step, int | float) or not math.isfinite(step):
        return "?"
    return f"{step:.4g}"
