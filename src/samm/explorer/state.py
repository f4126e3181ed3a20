"""The explorer's run: a finished run directory, read once, and the answers computed on it.

:class:`ExplorerRun` reads a finished run (:class:`samm.io.run.FinishedRun`: ``manifest.json``,
``candidates.parquet``, ``pareto.parquet``, ``smart.parquet``, ``summary.json``) and answers
the app's questions without any web framework: :meth:`~ExplorerRun.parse_selection` validates a
selection request (:mod:`samm.explorer.request`), :meth:`~ExplorerRun.select` recomputes the
sets with the same chain as ``samm optimize`` (:func:`samm.selection.select_sets`), and
:meth:`~ExplorerRun.design`, :meth:`~ExplorerRun.figure_png` and :meth:`~ExplorerRun.study_toml`
(:mod:`samm.explorer.exports`) describe, draw and export one design, and
:meth:`~ExplorerRun.pose_scene` and :meth:`~ExplorerRun.pose_at` (:mod:`samm.explorer.pose`)
move it. Re-mapped designs and
their figures are kept in small least-recently-used caches.
"""

import io
import re
import threading
import time
from collections import OrderedDict
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from ..errors import ConfigError
from ..io.errors import RunDirectoryError
from ..io.layout import CANDIDATES
from ..io.run import FinishedRun
from ..selection import METHODS, SelectionSettings
from ..sweep import CHARACTERISTICS
from ..workspaces.characteristics import Units, by_name, layer_columns
from . import request
from .exports import DesignExports
from .guard import ClientError, dumps, invalid
from .pose import DesignPoses

__all__ = ["ExplorerRun"]

_DESIGN_ID = re.compile(r"[0-9]{1,15}")
_CACHE_EVALUATIONS = 32
_CACHE_FIGURES = 128
_FIGURE_DPI = 110
# Which characteristics the page shows where (their labels and units come from the registry):
# a candidate's tooltip and the comparison of two, a design card's tables, and the order in
# which "add objective" offers them.
_VIEWS = {
    "main": ("sign", "area_points", "area", "perimeter_points", "compactness", "mean", "std",
             "median", "inscribed_radius"),
    "card": ("sign", "area_points", "area", "compactness", "mean", "std", "inscribed_radius"),
    "add_order": ("area", "compactness", "mean", "std", "median", "inscribed_radius",
                  "area_points", "perimeter_points"),
}
for _names in _VIEWS.values():
    for _name in _names:
        by_name(_name)  # KeyError at import for a name the registry does not know


class _LRU:
    """A small thread-safe least-recently-used cache."""

    def __init__(self, size: int):
        self.size = size
        self._data: OrderedDict = OrderedDict()
        self._lock = threading.Lock()
        self._key_locks: dict = {}

    def get(self, key, make: Callable[[], Any]):
        with self._lock:
            if key in self._data:
                self._data.move_to_end(key)
                return self._data[key]
            key_lock = self._key_locks.setdefault(key, threading.Lock())
        with key_lock:  # one computation per key, others wait for it
            with self._lock:
                if key in self._data:
                    return self._data[key]
            value = make()
            with self._lock:
                self._data[key] = value
                while len(self._data) > self.size:
                    self._data.popitem(last=False)
                self._key_locks.pop(key, None)
            return value


class ExplorerRun(DesignExports, DesignPoses):
    """A finished run directory, read once, and the explorer's computations on it.

    Parameters
    ----------
    path : path-like
        The run directory of a finished ``samm optimize``.

    Raises
    ------
    RunDirectoryError
        If ``path`` is not a finished run (a file missing, an unfinished sweep, a manifest or
        table that does not read).
    """

    def __init__(self, path):
        from ..runs import run_design_space
        from ..study import study_from_tables

        run = FinishedRun(path)
        self.path = run.path
        self.manifest = run.manifest
        self.summary = run.summary
        self.study = run.study(study_from_tables)
        run.require_planar(self.study, "the explorer")
        self.defaults: SelectionSettings = self.study.selection

        # The study's extra map layers: their summaries are characteristics of this run too.
        self.layers = tuple(self.study.workspace.layers)
        layered = layer_columns(self.layers)
        self.columns = run.table("candidates",
                                 required=("design_id", "workspace", *CHARACTERISTICS, *layered))
        try:  # a search's designs come from its candidate table
            self.space = run_design_space(self.study, self.columns)
        except ConfigError as exc:
            raise RunDirectoryError(self.path, f"the run's study does not load: {exc}") from None
        self.n = len(self.columns["design_id"])
        ids = self.columns["design_id"]
        if self.n and (ids.min() < 0 or ids.max() >= len(self.space)):
            raise RunDirectoryError(self.path, f"{CANDIDATES} holds design ids outside the"
                                               " run's design space")
        from ..optimizers import rows_within_constraints

        constraints = self.study.search.constraints
        self.within_constraints = (np.flatnonzero(rows_within_constraints(
            self.space, self.columns, constraints, workspace=self.study.workspace))
            if constraints else None)
        self._by_design = np.argsort(ids, kind="stable")
        self._sorted_ids = ids[self._by_design]
        self.pareto = run.table("pareto")
        self.smart = run.smart_table(self.defaults.objective_names)  # as the report's
        self._run = run  # its files' stamps: check_unchanged() before each answer
        self.characteristics = (*CHARACTERISTICS, *layered)
        self.units = Units.of_study(self.study)
        self.design_variables = tuple(
            name for name in self.space.names if name in self.columns) or tuple(self.space.names)
        self._evaluations = _LRU(_CACHE_EVALUATIONS)
        self._figures = _LRU(_CACHE_FIGURES)
        self._figure_lock = threading.Lock()
        self._candidates_json: bytes | None = None
        for method in METHODS:  # load the compiled kernels now, not on the first click
            self.select(self.parse_selection({"method": method}))
        self.select(self.parse_selection({"thresholds": {}}))  # every candidate: the prefilter

    def check_unchanged(self) -> None:
        """Refuse (:class:`RunDirectoryError`) once the run's files changed since they were
        read, as ``samm report`` would refuse the run now
        (:meth:`samm.io.run.FinishedRun.check_unchanged`; a few ``stat`` calls when nothing
        changed)."""
        self._run.check_unchanged()

    # -- settings ------------------------------------------------------------------------------
    def default_request(self) -> dict:
        """The run's ``[selection]`` settings in the form of a ``/api/select`` body."""
        return request.default_request(self.defaults)

    @staticmethod
    def objective_defaults() -> dict:
        """Δt, Δr and weight of an objective the designer adds (the ``[selection]`` defaults)."""
        return request.objective_defaults()

    def parse_selection(self, body: Mapping[str, Any]) -> SelectionSettings:
        """Validate a ``/api/select`` body into :class:`samm.selection.SelectionSettings`
        (:func:`samm.explorer.request.parse_selection`, with this run's settings as the
        defaults).

        Raises
        ------
        ClientError
            422 naming the first problem (unknown key or characteristic, wrong type, negative
            delta, empty threshold, ...).
        """
        return request.parse_selection(body, self.defaults, characteristics=self.characteristics,
                                       layers=self.layers)

    # -- selection -----------------------------------------------------------------------------
    def select(self, settings: SelectionSettings) -> dict:
        """The sets and the ranking for validated settings (see :meth:`parse_selection`).

        Returns
        -------
        dict
            ``post``, ``pareto``, ``smart``: candidate rows (indices into
            ``/api/candidates``); ``ranking``: the reduced set ranked by
            :func:`samm.selection.tradeoff_scores` on the candidates' (sweep-step)
            characteristics, best first; ``counts``; ``elapsed_ms``.
        """
        from ..selection import select_sets, tradeoff_scores

        t0 = time.perf_counter()
        needed = {"design_id", "workspace", *(t.name for t in settings.thresholds),
                  *settings.objective_names}
        # the designer's constraints ([design.constraints]) come first, as in samm optimize
        allowed = self.within_constraints
        columns = {name: (self.columns[name] if allowed is None else
                          self.columns[name][allowed]) for name in needed}
        post, front, kept, objectives = select_sets(columns, settings)
        if allowed is not None:
            post, front, kept = allowed[post], allowed[front], allowed[kept]
        ranking: list[dict] = []
        note = None
        if len(kept):
            values = {o.name: self.columns[o.name][kept] for o in objectives}
            try:
                ratios, score, rank = tradeoff_scores(
                    values, objectives, weights=settings.weights_by_name or None)
            except ValueError as exc:
                note = f"no trade-off ranking for these objectives: {exc}"
            else:
                for j in np.argsort(rank, kind="stable"):
                    r = int(kept[j])
                    ranking.append({
                        "row": r,
                        "design_id": int(self.columns["design_id"][r]),
                        "workspace": int(self.columns["workspace"][r]),
                        "rank": int(rank[j]),
                        "score": float(score[j]),
                        "ratios": {o.name: float(ratios[o.name][j]) for o in objectives},
                    })
        elapsed = (time.perf_counter() - t0) * 1e3
        return {
            "n": self.n,
            "counts": {"candidates": self.n, "post_threshold": len(post), "pareto": len(front),
                       "smart": len(kept)},
            "post": post.tolist(),
            "pareto": front.tolist(),
            "smart": kept.tolist(),
            "ranking": ranking,
            "ranking_note": note,
            "objectives": [{"name": o.name, "direction": o.direction} for o in objectives],
            "settings": settings.to_table(),
            "elapsed_ms": elapsed,
        }

    # -- the run -------------------------------------------------------------------------------
    def run_info(self) -> dict:
        """What ``/api/run`` answers."""
        layered = layer_columns(self.layers)
        result_keys = [k for k in self.smart if k in ("rank", "score", "design_id", "workspace")
                       or k.startswith(("final_", "ratio_")) or k in self.design_variables]
        result = [{k: self.smart[k][i] for k in result_keys}
                  for i in range(len(self.smart.get("design_id", [])))]
        ranges = {}
        for name in self.characteristics:
            v = self.columns[name]
            v = v[np.isfinite(v)] if v.dtype.kind == "f" else v
            ranges[name] = [v.min(), v.max()] if v.size else [None, None]
        return {
            "name": self.study.name,
            "description": self.study.description,
            "run_directory": str(self.path),
            "summary": {k: v for k, v in self.summary.to_json().items() if k != "smart"},
            "study": self.study.to_dict(),
            "defaults": self.default_request(),
            "unit": self.study.unit,
            "det_j_unit": self.units.det_j,
            "characteristics": list(self.characteristics),
            "characteristic_info": {name: info for name, info
                                    in self.units.table(self.layers).items()
                                    if name in self.characteristics},
            "views": {k: [*(n for n in v if n in self.characteristics), *layered]
                      for k, v in _VIEWS.items()},
            # the summaries of the run's extra map layers (force_min, ...): shown in the
            # ranked tables beside the objectives, with their units (characteristic_info)
            "layer_columns": [n for n in layered if n in self.characteristics],
            "design_variables": list(self.design_variables),
            "ranges": ranges,
            "methods": list(METHODS),
            "objective_defaults": self.objective_defaults(),
            "n_candidates": self.n,
            "n_designs": len(self.space),
            "sweep_step": self.study.workspace.h_step,
            "final_step": self.study.workspace.final_h_step,
            "run_result": result,
            "run_pareto": {"design_id": self.pareto.get("design_id", np.empty(0)),
                           "workspace": self.pareto.get("workspace", np.empty(0))},
        }

    def candidates_json(self) -> bytes:
        """``/api/candidates``: ids, design variables and characteristics, column by column."""
        if self._candidates_json is None:
            names = ["design_id", "workspace", *self.design_variables, *self.characteristics]
            self._candidates_json = dumps({
                "n": self.n,
                "design_variables": list(self.design_variables),
                "characteristics": list(self.characteristics),
                "columns": {name: self.columns[name] for name in names},
            })
        return self._candidates_json

    # -- one design ----------------------------------------------------------------------------
    def design_id(self, text: str) -> int:
        """Parse a design id from a URL (ClientError 422 if not an integer, 404 if unknown)."""
        if not isinstance(text, str) or not _DESIGN_ID.fullmatch(text):
            raise invalid(f"design id must be a non-negative integer, got {text[:40]!r}")
        i = int(text)
        if i >= len(self.space):
            raise ClientError(404, f"no design {i}: this run's designs are 0 to"
                                   f" {len(self.space) - 1}")
        return i

    def evaluation(self, i: int):
        """The design at the final step (cached): the run's stored final map of a kept design
        (``final/design-ID.npz``, :mod:`samm.analysis.stored`), else the design re-mapped."""
        from ..analysis.stored import final_evaluation

        def make():
            return final_evaluation(self.path, i, self.space.mechanism(i), self.study.workspace)

        return self._evaluations.get(i, make)

    def design(self, i: int) -> dict:
        """What ``/api/design/{i}`` answers."""
        lo, hi = np.searchsorted(self._sorted_ids, [i, i + 1])
        rows = np.sort(self._by_design[lo:hi])
        sweep = [{"row": int(r), "workspace": int(self.columns["workspace"][r]),
                  **{c: self.columns[c][r] for c in self.characteristics}} for r in rows]
        ev = self.evaluation(i)
        return {
            "design_id": i,
            "title": self.space.mechanism_class.describe_row(self.space.variables(i)),
            "mechanism": self.space.table(i),
            "variables": dict(zip(self.space.names, self.space.values[i].tolist(),
                                  strict=True)),
            "sweep_step": self.study.workspace.h_step,
            "final_step": self.study.workspace.final_h_step,
            "workspaces": sweep,
            "final_workspaces": ev.workspace_rows(),
            "figure": f"/api/design/{i}/figure.png",
            "study_file": f"/api/design/{i}/study.toml",
            # samm optimize --certify: the certificates of the design's kept rows
            **({"certificates": self.certificates(i)} if self.summary.certify is not None
               else {}),
        }

    def certificates(self, i: int) -> list[dict]:
        """The certificates of design ``i``'s kept rows (``summary.json``'s ``certify``, in
        rank order; empty for a design not kept, or a run without ``--certify``)."""
        cert = self.summary.certify
        if cert is None:
            return []
        return [dict(d) for d in cert.designs if int(d["design_id"]) == i]

    def _counterexample(self, i: int) -> dict | None:
        """The pose of design ``i``'s best-ranked counterexample, if it has one."""
        for d in self.certificates(i):
            if d.get("counterexample"):
                return d["counterexample"]["pose"]
        return None

    def figure_png(self, i: int) -> bytes:
        """The design's :func:`samm.plotting.plot_evaluation` figure as PNG bytes (cached)."""

        def render() -> bytes:
            from ..plotting import plot_evaluation

            ev = self.evaluation(i)
            with self._figure_lock:
                counter = self._counterexample(i)
                fig = plot_evaluation(ev, unit=self.study.unit,
                                      **({} if counter is None
                                         else {"counterexample": counter}))
                fig.suptitle(f"design {i} at step {self.study.workspace.final_h_step:g}"
                             f" {self.study.unit}", fontsize=10)
                buf = io.BytesIO()
                fig.savefig(buf, format="png", dpi=_FIGURE_DPI)
            return buf.getvalue()

        return self._figures.get(i, render)

