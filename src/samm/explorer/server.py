"""The explorer's server: a finished run directory served as a JSON API and a local web app.

:class:`ExplorerRun` reads a finished run (:class:`samm.io.run.FinishedRun`: ``manifest.json``,
``candidates.parquet``, ``pareto.parquet``, ``smart.parquet``, ``summary.json``) and answers
the app's questions without any web framework: :meth:`~ExplorerRun.parse_selection` validates a
selection request (into :class:`samm.selection.SelectionSettings`, the class that validates a
study's ``[selection]`` table), :meth:`~ExplorerRun.select` recomputes the sets with the same
chain as ``samm optimize`` (:func:`samm.selection.select_sets`), and
:meth:`~ExplorerRun.design`, :meth:`~ExplorerRun.figure_png` and :meth:`~ExplorerRun.study_toml`
describe, draw and export one design.

:func:`create_app` wraps it in a FastAPI application:

=====================================  ===========================================================
``GET /``                              the app (``static/index.html``)
``GET /static/{name}``                 ``app.js``, ``app.css`` (a fixed set, held in memory)
``GET /api/run``                       summary, study, settings, names, the characteristics'
                                       labels and units (the page has none of its own), the
                                       run's ranked result
``GET /api/candidates``                the candidate columns the plots need (column-wise)
``POST /api/select``                   body: thresholds, objectives, deltas, method, weights;
                                       answer: rows of the post/Pareto/reduced sets, ranking
``GET /api/design/{id}``               the design's title, ``[mechanism]`` table, workspaces (sweep
                                       step from the run, final step re-mapped)
``GET /api/design/{id}/figure.png``    :func:`samm.plotting.plot_evaluation` at the final step
``GET /api/design/{id}/study.toml``    a study file of this design (download)
=====================================  ===========================================================

Every error is JSON ``{"error": message}`` with a 4xx status for anything the client sent.
The ranking of ``/api/select`` uses the candidates' characteristics at the sweep step (fast);
the run's own ranking (``smart.parquet``, re-mapped at the final step) is in ``/api/run``.
"""

import io
import ipaddress
import json
import logging
import re
import socket
import sys
import threading
import time
from collections import OrderedDict
from collections.abc import Callable, Mapping, Sequence
from dataclasses import replace
from importlib import resources
from typing import Any

import numpy as np

from .._checks import finite_number
from ..errors import ConfigError, SammError
from ..io.jsonio import dumps_bytes
from ..io.layout import CANDIDATES
from ..io.names import safe_name
from ..io.run import FinishedRun
from ..io.store import RunDirectoryError
from ..selection import DEFAULT_SELECTION, METHODS, SelectionSettings
from ..sweep import CHARACTERISTICS
from ..workspaces.characteristics import Units, by_name, layer_columns

__all__ = ["BackgroundServer", "ClientError", "ExplorerRun", "allowed_hosts_for", "create_app",
           "serve", "serve_background"]

DEFAULT_PORT = 8765
DEFAULT_HOST = "127.0.0.1"  # this machine only
_log = logging.getLogger("samm.explorer")
_ASSETS = {"index.html": "text/html; charset=utf-8",
           "app.js": "text/javascript; charset=utf-8",
           "app.css": "text/css; charset=utf-8"}
_OBJECTIVE_KEYS = ("name", "direction", "delta_t", "delta_r", "weight")
_MAX_BODY = 1 << 20
_MAX_K = 100_000
_DESIGN_ID = re.compile(r"[0-9]{1,15}")
_CACHE_EVALUATIONS = 32
_CACHE_FIGURES = 128
_FIGURE_DPI = 110
_LOOPBACK_NAMES = ("localhost", "127.0.0.1", "::1")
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


class ClientError(SammError):
    """A request the explorer cannot answer: bad input (4xx), with a message for the user.

    Parameters
    ----------
    status : int
        The HTTP status (400 malformed, 404 no such thing, 413 too large, 422 invalid value).
    message : str
    """

    def __init__(self, status: int, message: str):
        self.status = status
        self.message = message
        super().__init__(message)


def _bad(message: str) -> ClientError:
    return ClientError(422, message)


def dumps(obj: Any) -> bytes:
    """Compact strict JSON of ``obj`` (:func:`samm.io.jsonio.dumps`: NaN as null), as UTF-8."""
    return dumps_bytes(obj, compact=True)


# ----------------------------------------------------------------------------------------------
# Request validation
# ----------------------------------------------------------------------------------------------
def _item_number(value: object, key: str) -> float:
    """A number >= 0 given in an objective object (the explorer's own form of the settings)."""
    v = finite_number(key, value)
    if v < 0:
        raise ConfigError(key, value, "must be >= 0")
    return v


def parse_body(raw: bytes, content_type: str | None = None) -> dict:
    """The JSON object of a request body (ClientError 400/413/415 when it is not one).

    A body that is not empty must be sent as ``application/json`` (``content_type``, the
    request's Content-Type header; None: not checked); else 415.
    """
    if len(raw) > _MAX_BODY:
        raise ClientError(413, f"request body is larger than {_MAX_BODY} bytes")
    if not raw.strip():
        return {}
    if content_type is not None:
        media = content_type.split(";", 1)[0].strip().lower()
        if media != "application/json":
            raise ClientError(415, f"request body must be application/json, got Content-Type"
                                   f" {content_type[:100]!r}")
    try:
        body = json.loads(raw.decode("utf-8"))  # JSON on the wire is UTF-8 (RFC 8259)
    except (UnicodeDecodeError, ValueError, RecursionError) as exc:
        raise ClientError(400, f"request body is not valid JSON: {exc}") from None
    if not isinstance(body, dict):
        raise _bad(f"request body must be a JSON object, got {type(body).__name__}")
    return body


# ----------------------------------------------------------------------------------------------
# The run
# ----------------------------------------------------------------------------------------------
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


class ExplorerRun:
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
        from ..optimizers.runs import run_design_space
        from ..study import study_from_tables

        run = FinishedRun(path)
        self.path = run.path
        self.manifest = run.manifest
        self.summary = run.summary
        self.study = run.study(study_from_tables)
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
        self.smart = run.table("smart")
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

    # -- settings ------------------------------------------------------------------------------
    def default_request(self) -> dict:
        """The run's ``[selection]`` settings in the form of a ``/api/select`` body."""
        d = self.defaults
        dt, dr = d.per_objective("delta_t"), d.per_objective("delta_r")
        table = d.to_table()
        return {
            "candidates": d.candidates,
            "thresholds": {t.name: {"min": t.lo, "max": t.hi} for t in d.thresholds},
            "objectives": [{"name": o.name, "direction": o.direction, "delta_t": dt[j],
                            "delta_r": dr[j], "weight": d.weight(o.name)}
                           for j, o in enumerate(d.objectives)],
            "method": d.method,
            "normalize": d.normalize,
            "eps": table["eps"],
            "k": d.k,
        }

    @staticmethod
    def objective_defaults() -> dict:
        """Δt, Δr and weight of an objective the designer adds (the ``[selection]`` defaults)."""
        default = DEFAULT_SELECTION
        return {"delta_t": default.delta_t, "delta_r": default.delta_r, "weight": 1.0}

    def parse_selection(self, body: Mapping[str, Any]) -> SelectionSettings:
        """Validate a ``/api/select`` body into :class:`samm.selection.SelectionSettings`.

        The body is a ``[selection]`` table as JSON (the same keys, values and rules, checked by
        :meth:`SelectionSettings.from_table <samm.selection.SelectionSettings.from_table>`, so
        that a bad value gets the message ``samm optimize`` would give), with three
        conveniences of the explorer's own:

        - every key is optional, and a key left out takes the run's value; ``thresholds``
          (when given) is the whole set, and a ``null`` bound is an open side;
        - an objective may also be an object ``{"name", "direction", "delta_t", "delta_r",
          "weight"}`` (``direction`` "max" unless given), whose values win over the top-level
          ``delta_t``, ``delta_r`` and ``weights``;
        - an objective's Δt and Δr not given in the body are the run's for that objective
          (the defaults for an objective the run did not have), so the answer's ``delta_t``
          and ``delta_r`` always have one value per objective.

        Raises
        ------
        ClientError
            422 naming the first problem (unknown key or characteristic, wrong type, negative
            delta, empty threshold, ...).
        """
        try:
            return self._parse_selection(body)
        except ConfigError as exc:
            raise _bad(str(exc)) from None

    def _parse_selection(self, body: Mapping[str, Any]) -> SelectionSettings:
        if not isinstance(body, Mapping):
            raise _bad("request body must be a JSON object")
        d = self.defaults
        table = {**d.to_table(), **body}
        names = set(self.characteristics)

        if isinstance(table["thresholds"], Mapping):  # a null bound is an open side
            thresholds = {}
            for name, bounds in table["thresholds"].items():
                if isinstance(bounds, Mapping):
                    bounds = {side: v for side, v in bounds.items() if v is not None}
                    if not bounds and name in names:
                        continue
                thresholds[name] = bounds
            table["thresholds"] = thresholds

        item_dt: dict[int, float] = {}
        item_dr: dict[int, float] = {}
        item_w: dict[str, float] = {}
        if isinstance(table["objectives"], list):
            objectives = []
            for i, item in enumerate(table["objectives"]):
                if isinstance(item, Mapping):
                    key = f"selection.objectives[{i}]"
                    extra = sorted(set(item) - set(_OBJECTIVE_KEYS))
                    if extra:
                        raise ConfigError(key, dict(item), f"unknown field(s)"
                                          f" {', '.join(map(repr, extra))}; known:"
                                          f" {', '.join(_OBJECTIVE_KEYS)}")
                    name, direction = item.get("name"), item.get("direction", "max")
                    for field, into in (("delta_t", item_dt), ("delta_r", item_dr)):
                        if item.get(field) is not None:
                            into[i] = _item_number(item[field], f"{key}.{field}")
                    if item.get("weight") is not None and isinstance(name, str):
                        item_w[name] = _item_number(item["weight"], f"{key}.weight")
                    if isinstance(name, str) and isinstance(direction, str):
                        item = f"{name}:{direction}"
                    else:  # not an objective: SelectionSettings names the problem
                        item = dict(item)
                objectives.append(item)
            table["objectives"] = objectives
        m = len(table["objectives"]) if isinstance(table["objectives"], list) else 0

        # The run's per-objective values may not fit other objectives: they are matched by
        # name below; what the body gives is validated as it is.
        default = DEFAULT_SELECTION
        for key in ("delta_t", "delta_r"):
            if body.get(key) is None:
                table[key] = getattr(default, key)
        if "eps" not in body and isinstance(table["eps"], list) and len(table["eps"]) != m:
            table["eps"] = default.eps
        if "weights" not in body:
            table["weights"] = {}
        settings = SelectionSettings.from_table(table, layers=self.layers)

        objective_names = settings.objective_names
        deltas = {}
        for key, items in (("delta_t", item_dt), ("delta_r", item_dr)):
            given = settings.per_objective(key) if body.get(key) is not None else None
            run = dict(zip(d.objective_names, d.per_objective(key), strict=True))
            fallback = getattr(d, key) if not isinstance(getattr(d, key), tuple) \
                else getattr(default, key)
            deltas[key] = tuple(
                items[j] if j in items else given[j] if given is not None
                else run.get(name, fallback) for j, name in enumerate(objective_names))
        weights = {**item_w, **settings.weights_by_name}
        if "weights" not in body and not any(isinstance(o, Mapping) for o in body.get(
                "objectives", ())):
            weights = {k: v for k, v in d.weights_by_name.items() if k in objective_names}
        settings = replace(settings, **deltas, weights=tuple(weights.items()))
        if settings.k > _MAX_K:
            raise ConfigError("selection.k", settings.k, f"must be at most {_MAX_K} in the"
                              " explorer")
        return settings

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
            raise _bad(f"design id must be a non-negative integer, got {text[:40]!r}")
        i = int(text)
        if i >= len(self.space):
            raise ClientError(404, f"no design {i}: this run's designs are 0 to"
                                   f" {len(self.space) - 1}")
        return i

    def evaluation(self, i: int):
        """The design re-mapped at the final step (cached)."""
        from ..evaluation import evaluate

        return self._evaluations.get(i, lambda: evaluate(
            self.space.mechanism(i), self.study.workspace,
            step=self.study.workspace.final_h_step))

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
        }

    def figure_png(self, i: int) -> bytes:
        """The design's :func:`samm.plotting.plot_evaluation` figure as PNG bytes (cached)."""

        def render() -> bytes:
            from ..plotting import plot_evaluation

            ev = self.evaluation(i)
            with self._figure_lock:
                fig = plot_evaluation(ev, unit=self.study.unit)
                fig.suptitle(f"design {i} at step {self.study.workspace.final_h_step:g}"
                             f" {self.study.unit}", fontsize=10)
                buf = io.BytesIO()
                fig.savefig(buf, format="png", dpi=_FIGURE_DPI)
            return buf.getvalue()

        return self._figures.get(i, render)

    def study_tables(self, i: int, selection: SelectionSettings | None = None) -> dict:
        """The run's study with ``[mechanism]`` = design ``i`` and no ``[design]`` table;
        with ``selection`` (the settings the user tuned), its ``[selection]`` table."""
        tables = self.study.to_dict()
        tables.pop("design", None)
        if selection is not None:
            tables["selection"] = selection.to_table()
        tables["name"] = f"{self.study.name}-design-{i}"
        tables["description"] = (f"design {i} of the run {self.path.name} (study"
                                 f" {self.study.name}), exported by samm explore")
        tables["mechanism"] = self.space.table(i)
        return tables

    def study_toml(self, i: int, selection: SelectionSettings | None = None) -> str:
        """Design ``i`` as a study file (TOML) that ``samm evaluate FILE`` reads; with
        ``selection``, carrying those selection settings (the explorer's, as tuned)."""
        from ..study import study_from_tables, study_to_toml

        tables = self.study_tables(i, selection)
        study_from_tables(tables)  # it must read back
        tuned = ("" if selection is None else
                 "# [selection] is the one set in the explorer when it was exported.\n")
        header = (f"# Design {i} exported by 'samm explore' from {self.path.name}.\n{tuned}"
                  f"# samm evaluate FILE --step {self.study.workspace.final_h_step:g}"
                  " re-maps it at the run's final step.\n")
        return header + study_to_toml(tables)

    def study_filename(self, i: int) -> str:
        return f"{safe_name(self.study.name)}-design-{i}.toml"

    def export_zip(self, i: int) -> bytes:
        """Design ``i``'s engineering export (:func:`samm.exports.export_files`: the design
        sheet as JSON and CSV, the drawing as SVG and, with ezdxf installed, DXF) as one zip,
        built in memory: the browser saves it where the user says."""
        import importlib.util
        import zipfile

        from ..exports import ExportError, export_files

        try:
            _, files = export_files(self.path, i,
                                    dxf=importlib.util.find_spec("ezdxf") is not None)
        except ExportError as exc:
            raise ClientError(422, str(exc)) from None
        buf = io.BytesIO()
        with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
            for name, data in files.values():
                z.writestr(name, data)
        return buf.getvalue()

    def export_filename(self, i: int) -> str:
        return f"{safe_name(self.study.name)}-design-{i}-export.zip"


# ----------------------------------------------------------------------------------------------
# The web application
# ----------------------------------------------------------------------------------------------
def _assets() -> dict[str, bytes]:
    folder = resources.files("samm.explorer").joinpath("static")
    return {name: folder.joinpath(name).read_bytes() for name in _ASSETS}


_SECURITY_HEADERS = {
    "Content-Security-Policy": ("default-src 'self'; img-src 'self' data: blob:;"
                                " style-src 'self'; script-src 'self'; connect-src 'self';"
                                " object-src 'none'; base-uri 'none'; frame-ancestors 'none'"),
    "X-Content-Type-Options": "nosniff",
    "Referrer-Policy": "no-referrer",
    "Cache-Control": "no-store",
}


def create_app(run_dir, *, allowed_hosts: list[str] | None = None):
    """The explorer's FastAPI application for one finished run directory.

    Parameters
    ----------
    run_dir : path-like
        A finished run (see :class:`ExplorerRun`).
    allowed_hosts : list of str, optional
        Host names the server answers to (a guard against DNS rebinding; a request with
        another Host header gets 400); any by default. :func:`serve` gives them from the
        address it binds to (:func:`allowed_hosts_for`).

    Returns
    -------
    fastapi.FastAPI

    Raises
    ------
    RunDirectoryError
        If ``run_dir`` is not a finished run.
    """
    from fastapi import FastAPI, Request
    from fastapi.exceptions import RequestValidationError
    from starlette.concurrency import run_in_threadpool
    from starlette.exceptions import HTTPException as StarletteHTTPException
    from starlette.middleware.gzip import GZipMiddleware
    from starlette.requests import ClientDisconnect
    from starlette.responses import Response

    run = ExplorerRun(run_dir)
    assets = _assets()
    app = FastAPI(title="samm explorer", docs_url=None, redoc_url=None, openapi_url=None)
    app.state.run = run
    app.add_middleware(GZipMiddleware, minimum_size=2048)
    if allowed_hosts is not None:
        from starlette.middleware.trustedhost import TrustedHostMiddleware

        app.add_middleware(TrustedHostMiddleware, allowed_hosts=list(allowed_hosts))

    def json_response(obj, status: int = 200, *, raw: bytes | None = None) -> Response:
        return Response(content=raw if raw is not None else dumps(obj), status_code=status,
                        media_type="application/json", headers=_SECURITY_HEADERS)

    def error(status: int, message: str) -> Response:
        return json_response({"error": message, "status": status}, status)

    @app.exception_handler(ClientError)
    async def _client_error(request, exc: ClientError):
        return error(exc.status, exc.message)

    @app.exception_handler(StarletteHTTPException)
    async def _http_error(request, exc):
        if exc.status_code == 404:
            return error(404, f"not found: {request.url.path[:200]}")
        return error(exc.status_code, str(exc.detail))

    @app.exception_handler(RequestValidationError)
    async def _validation_error(request, exc):
        parts = []
        for e in exc.errors()[:5]:
            where = ".".join(str(x) for x in e.get("loc", ()))
            parts.append(f"{where}: {e.get('msg', 'invalid')}")
        return error(422, "invalid request: " + "; ".join(parts))

    @app.exception_handler(ValueError)
    async def _value_error(request, exc):  # the library's checks (ConfigError included)
        return error(422, str(exc))

    @app.exception_handler(Exception)
    async def _unexpected(request, exc):  # a bug, not the client's input: say so
        return error(500, f"internal error ({type(exc).__name__}): {exc}")

    def asset(name: str) -> Response:
        data = assets.get(name)
        if data is None:
            raise ClientError(404, f"not found: /static/{name[:100]}")
        return Response(content=data, media_type=_ASSETS[name], headers=_SECURITY_HEADERS)

    @app.get("/", include_in_schema=False)
    def index():
        return asset("index.html")

    @app.get("/static/{name}", include_in_schema=False)
    def static(name: str):
        return asset(name)

    @app.get("/api/run")
    def api_run():
        return json_response(run.run_info())

    @app.get("/api/candidates")
    def api_candidates():
        return json_response(None, raw=run.candidates_json())

    @app.exception_handler(ClientDisconnect)
    async def _disconnected(request, exc):  # the client went away mid-request: one line
        _log.warning("samm explore: client disconnected during %s %s", request.method,
                  request.url.path[:200])
        return Response(status_code=499)

    @app.post("/api/select")
    async def api_select(request: Request):
        body = parse_body(await request.body(), request.headers.get("content-type", ""))
        settings = run.parse_selection(body)
        result = await run_in_threadpool(run.select, settings)
        return json_response(result)

    @app.get("/api/design/{design_id}")
    def api_design(design_id: str):
        return json_response(run.design(run.design_id(design_id)))

    @app.get("/api/design/{design_id}/figure.png")
    def api_figure(design_id: str):
        png = run.figure_png(run.design_id(design_id))
        return Response(content=png, media_type="image/png",
                        headers={**_SECURITY_HEADERS, "Cache-Control": "max-age=3600"})

    @app.get("/api/design/{design_id}/study.toml")
    def api_study(design_id: str, selection: str | None = None):
        i = run.design_id(design_id)
        settings = None
        if selection is not None:  # the explorer's tuned settings, as /api/select takes them
            settings = run.parse_selection(parse_body(selection.encode("utf-8"),
                                                      "application/json"))
        text = run.study_toml(i, settings)
        return Response(content=text.encode("utf-8"), media_type="application/toml",
                        headers={**_SECURITY_HEADERS, "Content-Disposition":
                                 f'attachment; filename="{run.study_filename(i)}"'})

    @app.get("/api/design/{design_id}/export.zip")
    async def api_export(design_id: str):
        i = run.design_id(design_id)
        data = await run_in_threadpool(run.export_zip, i)
        return Response(content=data, media_type="application/zip",
                        headers={**_SECURITY_HEADERS, "Content-Disposition":
                                 f'attachment; filename="{run.export_filename(i)}"'})

    return app


# ----------------------------------------------------------------------------------------------
# Serving
# ----------------------------------------------------------------------------------------------
def _is_loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def _bind(host: str, port: int) -> socket.socket:
    """A socket bound to ``host:port`` (port 0: any free one)."""
    if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
        raise ValueError(f"port must be an integer from 0 to 65535, got {port!r}")
    infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE)
    infos.sort(key=lambda info: info[0] != socket.AF_INET)  # IPv4 first for "localhost"
    last: OSError | None = None
    for family, kind, proto, _, address in infos:
        sock = socket.socket(family, kind, proto)
        try:
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            sock.bind(address)
        except OSError as exc:
            sock.close()
            last = exc
            continue
        sock.set_inheritable(True)
        return sock
    raise last or OSError(f"cannot bind to {host}:{port}")


def _url(sock: socket.socket) -> str:
    host, port = sock.getsockname()[:2]
    if host in ("0.0.0.0", "::"):
        host = "127.0.0.1" if sock.family == socket.AF_INET else "::1"
    if ":" in host:
        host = f"[{host}]"
    return f"http://{host}:{port}/"


def allowed_hosts_for(host: str, extra: Sequence[str] = ()) -> list[str]:
    """The Host names the explorer answers to when it listens on ``host``.

    Always the loopback names and ``host`` itself (so that the printed URL works, e.g. on
    127.0.0.2); on a non-loopback address also this machine's name and fully qualified name
    and its addresses; then ``extra`` (``samm explore --allow-host``; ``"*"``: any host, no
    check).
    """
    names = [*_LOOPBACK_NAMES, "[::1]"]
    if host not in ("0.0.0.0", "::", ""):
        names.append(host.strip("[]"))
    if not _is_loopback(host):
        try:
            me = socket.gethostname()
            names += [me, socket.getfqdn()]
            names += socket.gethostbyname_ex(me)[2]
        except OSError:
            pass
    names += [str(h) for h in extra]
    return list(dict.fromkeys(n for n in names if n))


def _server(run_dir, host: str, port: int, allowed_hosts: Sequence[str] = ()):
    import uvicorn

    loopback = _is_loopback(host)
    app = create_app(run_dir, allowed_hosts=allowed_hosts_for(host, allowed_hosts))
    sock = _bind(host, port)
    config = uvicorn.Config(app, log_level="warning", access_log=False, lifespan="off",
                            server_header=False)
    return uvicorn.Server(config), sock, loopback


def serve(run_dir, host: str = DEFAULT_HOST, port: int = DEFAULT_PORT,
          open_browser: bool = False, allowed_hosts: Sequence[str] = ()) -> None:
    """Serve the explorer of ``run_dir`` until interrupted (what ``samm explore`` runs).

    Parameters
    ----------
    run_dir : path-like
        A finished run directory.
    host : str
        Address to listen on; loopback by default. Any other address is served with a warning
        on stderr (anyone who can reach it can use the explorer).
    port : int
        Port; 0 picks a free one. The URL is printed either way.
    open_browser : bool
        Open the URL in the default browser (:mod:`webbrowser`) once the server listens.
    allowed_hosts : sequence of str
        More Host names to answer to than :func:`allowed_hosts_for` gives (``"*"``: any).

    Raises
    ------
    RunDirectoryError
        If ``run_dir`` is not a finished run (before anything listens).
    OSError
        If the address cannot be bound (port in use, unknown host).
    """
    server, sock, loopback = _server(run_dir, host, port, allowed_hosts)
    url = _url(sock)
    if not loopback:
        print(f"samm explore: warning: listening on {host}, not on loopback: anyone who can"
              f" reach this machine on port {sock.getsockname()[1]} can use the explorer",
              file=sys.stderr, flush=True)
    print(f"samm explore: serving {run_dir} at {url} (Ctrl-C to stop)", flush=True)
    if open_browser:
        def opener():
            for _ in range(200):
                if server.started:
                    break
                time.sleep(0.05)
            import webbrowser

            webbrowser.open(url)

        threading.Thread(target=opener, daemon=True).start()
    try:
        server.run(sockets=[sock])
    finally:
        sock.close()


class BackgroundServer:
    """A uvicorn server of the explorer in a daemon thread (for tests and benchmarks).

    Attributes
    ----------
    url : str
        The base URL, ending in ``/``.
    """

    def __init__(self, run_dir, host: str = "127.0.0.1", port: int = 0,
                 allowed_hosts: Sequence[str] = ()):
        self._server, self._sock, _ = _server(run_dir, host, port, allowed_hosts)
        self.url = _url(self._sock)
        self._thread = threading.Thread(target=self._server.run,
                                        kwargs={"sockets": [self._sock]}, daemon=True)
        self._thread.start()
        deadline = time.monotonic() + 30
        while not self._server.started:
            if not self._thread.is_alive() or time.monotonic() > deadline:
                self.close()
                raise RuntimeError("the explorer's server did not start")
            time.sleep(0.02)

    def close(self) -> None:
        """Stop the server and wait for its thread."""
        self._server.should_exit = True
        self._thread.join(timeout=10)
        self._sock.close()

    def __enter__(self) -> "BackgroundServer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def serve_background(run_dir, host: str = "127.0.0.1", port: int = 0,
                     allowed_hosts: Sequence[str] = ()) -> BackgroundServer:
    """Start :class:`BackgroundServer` (port 0: a free one); ``.url`` says where."""
    return BackgroundServer(run_dir, host, port, allowed_hosts)
