"""The explorer's server: a finished run directory served as a JSON API and a local web app.

:class:`ExplorerRun` reads a finished run (``manifest.json``, ``candidates.parquet``,
``pareto.parquet``, ``smart.parquet``, ``summary.json``; fixed names, nothing else) and answers
the app's questions without any web framework: :meth:`~ExplorerRun.parse_selection` validates a
selection request, :meth:`~ExplorerRun.select` recomputes the sets with the same chain as
``samm optimize`` (:func:`samm.pipeline.select_sets`, i.e. :mod:`samm.selection`), and
:meth:`~ExplorerRun.design`, :meth:`~ExplorerRun.figure_png` and :meth:`~ExplorerRun.study_toml`
describe, draw and export one design.

:func:`create_app` wraps it in a FastAPI application:

=====================================  ===========================================================
``GET /``                              the app (``static/index.html``)
``GET /static/{name}``                 ``app.js``, ``app.css`` (a fixed set, held in memory)
``GET /api/run``                       summary, study, settings, names, the run's ranked result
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
import math
import re
import socket
import sys
import threading
import time
from collections import OrderedDict
from collections.abc import Callable, Mapping
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import SammError
from ..io.store import FORMAT, RunDirectoryError, study_hash
from ..sweep import CHARACTERISTICS

__all__ = ["BackgroundServer", "ClientError", "ExplorerRun", "create_app", "serve",
           "serve_background"]

DEFAULT_PORT = 8765
METHODS = ("smart", "epsilon_box", "farthest_point")
_RUN_FILES = ("manifest.json", "candidates.parquet", "pareto.parquet", "smart.parquet",
              "summary.json")
_ASSETS = {"index.html": "text/html; charset=utf-8",
           "app.js": "text/javascript; charset=utf-8",
           "app.css": "text/css; charset=utf-8"}
_BODY_KEYS = ("candidates", "thresholds", "objectives", "method", "normalize", "delta_t",
              "delta_r", "eps", "k", "weights")
_OBJECTIVE_KEYS = ("name", "direction", "delta_t", "delta_r", "weight")
_MAX_BODY = 1 << 20
_MAX_K = 100_000
_DESIGN_ID = re.compile(r"[0-9]{1,15}")
_CACHE_EVALUATIONS = 32
_CACHE_FIGURES = 128
_FIGURE_DPI = 110
_LOOPBACK_NAMES = ("localhost", "127.0.0.1", "::1")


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


def _jsonable(obj: Any) -> Any:
    """``obj`` with NumPy values as Python ones and non-finite floats as None."""
    if isinstance(obj, Mapping):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _column_list(obj)
    if isinstance(obj, np.generic):
        return _jsonable(obj.item())
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def _column_list(values: np.ndarray) -> list:
    """A 1-D column as a JSON-ready list (NaN and ±inf as None)."""
    values = np.asarray(values)
    if values.dtype.kind == "f":
        bad = ~np.isfinite(values)
        if bad.any():
            out = values.astype(object)
            out[bad] = None
            return out.tolist()
    return values.tolist()


def dumps(obj: Any) -> bytes:
    """Compact JSON of ``obj`` (see :func:`_jsonable`), as UTF-8 bytes."""
    return json.dumps(_jsonable(obj), allow_nan=False, separators=(",", ":")).encode("utf-8")


# ----------------------------------------------------------------------------------------------
# Request validation
# ----------------------------------------------------------------------------------------------
def _number(value: object, what: str, *, minimum: float | None = None,
            positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise _bad(f"{what} must be a number, got {json.dumps(value)[:80]}")
    try:
        v = float(value)
    except OverflowError:
        raise _bad(f"{what} is too large") from None
    if not math.isfinite(v):
        raise _bad(f"{what} must be finite, got {value!r}")
    if positive and v <= 0:
        raise _bad(f"{what} must be > 0, got {value!r}")
    if minimum is not None and v < minimum:
        raise _bad(f"{what} must be >= {minimum:g}, got {value!r}")
    return v


def _per_objective(value: object, n: int, what: str, *, positive: bool = False) -> list[float]:
    if isinstance(value, list):
        if len(value) != n:
            raise _bad(f"{what} must be a number or a list of {n} numbers (one per objective),"
                       f" got a list of {len(value)}")
        return [_number(v, f"{what}[{i}]", minimum=0.0, positive=positive)
                for i, v in enumerate(value)]
    return [_number(value, what, minimum=0.0, positive=positive)] * n


def parse_body(raw: bytes) -> dict:
    """The JSON object of a request body (ClientError 400/413 when it is not one)."""
    if len(raw) > _MAX_BODY:
        raise ClientError(413, f"request body is larger than {_MAX_BODY} bytes")
    if not raw.strip():
        return {}
    try:
        body = json.loads(raw)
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
        from ..config import study_from_tables
        from ..designs import design_space
        from ..errors import ConfigError
        from ..pipeline import selection_settings

        self.path = Path(path)
        if not self.path.is_dir():
            what = "is not a directory" if self.path.exists() else "does not exist"
            raise RunDirectoryError(self.path, f"{what}; give the run directory of a finished"
                                               " 'samm optimize'")
        missing = [name for name in _RUN_FILES if not (self.path / name).is_file()]
        if missing:
            raise RunDirectoryError(self.path, f"is not a finished samm run (missing:"
                                               f" {', '.join(missing)}); run 'samm optimize"
                                               " --out DIR' to the end first")
        manifest = self._read_json("manifest.json")
        if not isinstance(manifest, dict) or manifest.get("format") != FORMAT:
            raise RunDirectoryError(self.path, f"manifest.json is not a {FORMAT} manifest")
        study_table = manifest.get("study")
        if not isinstance(study_table, dict) or study_hash(study_table) != manifest.get(
                "study_hash"):
            raise RunDirectoryError(self.path, "manifest.json: its study does not match its"
                                               " study_hash")
        finished, n_chunks = manifest.get("finished"), manifest.get("n_chunks")
        if not isinstance(finished, list) or len(set(finished)) != n_chunks:
            raise RunDirectoryError(self.path, "the sweep is not finished (manifest.json lists"
                                               " unfinished chunks); resume it with 'samm"
                                               " optimize --resume --out DIR'")
        self.summary = self._read_json("summary.json")
        if not isinstance(self.summary, dict) or "counts" not in self.summary:
            raise RunDirectoryError(self.path, "summary.json is not a run summary")
        try:
            self.study = study_from_tables(study_table)
            self.space = design_space(self.study)
        except ConfigError as exc:
            raise RunDirectoryError(self.path, f"the run's study does not load: {exc}") from None
        self.defaults = selection_settings(self.study)
        self.manifest = manifest

        self.columns = self._read_table("candidates.parquet")
        for name in ("design_id", "workspace", *CHARACTERISTICS):
            if name not in self.columns:
                raise RunDirectoryError(self.path, f"candidates.parquet has no column {name!r}")
        self.n = len(self.columns["design_id"])
        ids = self.columns["design_id"]
        if self.n and (ids.min() < 0 or ids.max() >= len(self.space)):
            raise RunDirectoryError(self.path, "candidates.parquet holds design ids outside the"
                                               " run's design space")
        self._by_design = np.argsort(ids, kind="stable")
        self._sorted_ids = ids[self._by_design]
        self.pareto = self._read_table("pareto.parquet")
        self.smart = self._read_table("smart.parquet")
        self.characteristics = tuple(CHARACTERISTICS)
        self.design_variables = tuple(
            name for name in self.space.names if name in self.columns) or tuple(self.space.names)
        self._evaluations = _LRU(_CACHE_EVALUATIONS)
        self._figures = _LRU(_CACHE_FIGURES)
        self._figure_lock = threading.Lock()
        self._candidates_json: bytes | None = None
        for method in METHODS:  # load the compiled kernels now, not on the first click
            self.select(self.parse_selection({"method": method}))
        self.select(self.parse_selection({"thresholds": {}}))  # every candidate: the prefilter

    # -- reading -------------------------------------------------------------------------------
    def _read_json(self, name: str):
        try:
            return json.loads((self.path / name).read_bytes())
        except (OSError, ValueError) as exc:
            raise RunDirectoryError(self.path, f"{name} does not read: {exc}") from None

    def _read_table(self, name: str) -> dict[str, np.ndarray]:
        import pyarrow.parquet as pq

        try:
            table = pq.read_table(self.path / name)
        except (OSError, ValueError) as exc:  # pyarrow's errors derive from these
            raise RunDirectoryError(self.path, f"{name} does not read: {exc}") from None
        return {c: table.column(c).to_numpy() for c in table.column_names}

    # -- settings ------------------------------------------------------------------------------
    def default_request(self) -> dict:
        """The run's ``[selection]`` settings in the form of a ``/api/select`` body."""
        d = self.defaults
        n = len(d["objectives"])
        dt = _per_objective(d["delta_t"], n, "delta_t")
        dr = _per_objective(d["delta_r"], n, "delta_r")
        return {
            "candidates": d["candidates"],
            "thresholds": {k: {"min": v.get("min"), "max": v.get("max")}
                           for k, v in d["thresholds"].items()},
            "objectives": [{"name": name, "direction": direction, "delta_t": dt[j],
                            "delta_r": dr[j], "weight": float(d["weights"].get(name, 1.0))}
                           for j, (name, direction) in enumerate(d["objectives"])],
            "method": d["method"],
            "normalize": bool(d["normalize"]),
            "eps": d["eps"],
            "k": d["k"],
        }

    def parse_selection(self, body: Mapping[str, Any]) -> dict:
        """Validate a ``/api/select`` body into the settings of :func:`samm.pipeline.select_sets`.

        Every key is optional; a key left out takes the run's value. ``thresholds`` (when
        given) is the whole set: ``{name: {"min": x, "max": y}}``, either side null or absent.
        ``objectives`` is a list of ``"name:max"`` strings or objects ``{"name", "direction",
        "delta_t", "delta_r", "weight"}``; ``delta_t``/``delta_r`` at the top level (a number
        or one per objective) fill what the objects leave out; ``weights`` is ``{name: w}``.

        Raises
        ------
        ClientError
            422 naming the first problem (unknown key or characteristic, wrong type, negative
            delta, empty threshold, ...).
        """
        if not isinstance(body, Mapping):
            raise _bad("request body must be a JSON object")
        unknown = sorted(set(body) - set(_BODY_KEYS))
        if unknown:
            raise _bad(f"unknown field(s) {', '.join(map(repr, unknown))}; known fields:"
                       f" {', '.join(_BODY_KEYS)}")
        d = self.defaults
        names = self.characteristics

        candidates = body.get("candidates", d["candidates"])
        if candidates not in ("all", "best_per_design"):
            raise _bad(f'candidates must be "all" or "best_per_design", got'
                       f" {json.dumps(candidates)[:80]}")

        thresholds = {}
        raw = body["thresholds"] if "thresholds" in body else d["thresholds"]
        if not isinstance(raw, Mapping):
            raise _bad("thresholds must be an object {name: {min, max}}")
        for name, bounds in raw.items():
            if name not in names:
                raise _bad(f"thresholds: unknown characteristic {name!r}; characteristics:"
                           f" {', '.join(names)}")
            if not isinstance(bounds, Mapping) or set(bounds) - {"min", "max"}:
                raise _bad(f"thresholds.{name} must be an object with min and/or max")
            entry = {}
            for side in ("min", "max"):
                if bounds.get(side) is not None:
                    entry[side] = _number(bounds[side], f"thresholds.{name}.{side}")
            if "min" in entry and "max" in entry and entry["min"] > entry["max"]:
                raise _bad(f"thresholds.{name}: min {entry['min']:g} > max {entry['max']:g}"
                           " (no candidate can pass)")
            if entry:
                thresholds[name] = entry

        default_dt = dict(zip((n for n, _ in d["objectives"]),
                              _per_objective(d["delta_t"], len(d["objectives"]), "delta_t"),
                              strict=True))
        default_dr = dict(zip((n for n, _ in d["objectives"]),
                              _per_objective(d["delta_r"], len(d["objectives"]), "delta_r"),
                              strict=True))
        raw_obj = body.get("objectives", [f"{n}:{r}" for n, r in d["objectives"]])
        if not isinstance(raw_obj, list) or not raw_obj:
            raise _bad('objectives must be a non-empty list like ["area:max", "std:min"]')
        objectives: list[tuple[str, str]] = []
        item_dt: list[float | None] = []
        item_dr: list[float | None] = []
        weights: dict[str, float] = {}
        for i, item in enumerate(raw_obj):
            what = f"objectives[{i}]"
            if isinstance(item, str):
                name, _, direction = item.partition(":")
                item = {"name": name, "direction": direction}
            if not isinstance(item, Mapping):
                raise _bad(f'{what} must be "name:max", "name:min" or an object {{name,'
                           " direction, delta_t, delta_r, weight}}")
            extra = sorted(set(item) - set(_OBJECTIVE_KEYS))
            if extra:
                raise _bad(f"{what}: unknown field(s) {', '.join(map(repr, extra))}; known:"
                           f" {', '.join(_OBJECTIVE_KEYS)}")
            name, direction = item.get("name"), item.get("direction", "max")
            if not isinstance(name, str) or name not in names:
                raise _bad(f"{what}: unknown characteristic {json.dumps(name)[:80]};"
                           f" characteristics: {', '.join(names)}")
            if direction not in ("max", "min"):
                raise _bad(f'{what}: direction must be "max" or "min", got'
                           f" {json.dumps(direction)[:80]}")
            if any(name == n for n, _ in objectives):
                raise _bad(f"{what}: objective {name!r} is given twice")
            objectives.append((name, direction))
            item_dt.append(None if item.get("delta_t") is None
                           else _number(item["delta_t"], f"{what}.delta_t", minimum=0.0))
            item_dr.append(None if item.get("delta_r") is None
                           else _number(item["delta_r"], f"{what}.delta_r", minimum=0.0))
            if item.get("weight") is not None:
                weights[name] = _number(item["weight"], f"{what}.weight", minimum=0.0)
        m = len(objectives)
        top_dt = (_per_objective(body["delta_t"], m, "delta_t")
                  if body.get("delta_t") is not None else None)
        top_dr = (_per_objective(body["delta_r"], m, "delta_r")
                  if body.get("delta_r") is not None else None)
        fallback_dt = d["delta_t"] if not isinstance(d["delta_t"], list) else 0.0245
        fallback_dr = d["delta_r"] if not isinstance(d["delta_r"], list) else 10.0
        delta_t = [item_dt[j] if item_dt[j] is not None else
                   top_dt[j] if top_dt is not None else
                   default_dt.get(objectives[j][0], float(fallback_dt)) for j in range(m)]
        delta_r = [item_dr[j] if item_dr[j] is not None else
                   top_dr[j] if top_dr is not None else
                   default_dr.get(objectives[j][0], float(fallback_dr)) for j in range(m)]

        raw_w = body.get("weights", {})
        if not isinstance(raw_w, Mapping):
            raise _bad("weights must be an object {objective name: weight}")
        for name, w in raw_w.items():
            if name not in (n for n, _ in objectives):
                raise _bad(f"weights: {name!r} is not one of the objectives"
                           f" ({', '.join(n for n, _ in objectives)})")
            weights[name] = _number(w, f"weights.{name}", minimum=0.0)
        if "weights" not in body and not any(isinstance(o, Mapping) for o in raw_obj):
            weights = {k: v for k, v in d["weights"].items() if k in dict(objectives)}
        if weights and len(weights) == m and not any(w > 0 for w in weights.values()):
            raise _bad("weights: at least one weight must be positive")

        method = body.get("method", d["method"])
        if method not in METHODS:
            raise _bad(f"method must be one of {', '.join(METHODS)}, got"
                       f" {json.dumps(method)[:80]}")
        normalize = body.get("normalize", d["normalize"])
        if not isinstance(normalize, bool):
            raise _bad("normalize must be true or false")
        eps_raw = body.get("eps", d["eps"])
        if "eps" not in body and isinstance(eps_raw, list) and len(eps_raw) != m:
            eps_raw = 0.05  # the run's per-objective eps does not fit these objectives
        eps = _per_objective(eps_raw, m, "eps", positive=True)
        k = body.get("k", d["k"])
        if isinstance(k, bool) or not isinstance(k, int) or not 1 <= k <= _MAX_K:
            raise _bad(f"k must be an integer from 1 to {_MAX_K}, got {json.dumps(k)[:80]}")
        return {"candidates": candidates, "thresholds": thresholds, "objectives": objectives,
                "method": method, "delta_t": delta_t, "delta_r": delta_r,
                "normalize": normalize, "eps": eps if isinstance(eps_raw, list) else eps[0],
                "k": k, "weights": weights}

    # -- selection -----------------------------------------------------------------------------
    def select(self, settings: Mapping[str, Any]) -> dict:
        """The sets and the ranking for validated settings (see :meth:`parse_selection`).

        Returns
        -------
        dict
            ``post``, ``pareto``, ``smart``: candidate rows (indices into
            ``/api/candidates``); ``ranking``: the reduced set ranked by
            :func:`samm.selection.tradeoff_scores` on the candidates' (sweep-step)
            characteristics, best first; ``counts``; ``elapsed_ms``.
        """
        from .. import selection as sel
        from ..pipeline import select_sets

        t0 = time.perf_counter()
        needed = {"design_id", "workspace", *settings["thresholds"],
                  *(name for name, _ in settings["objectives"])}
        columns = {name: self.columns[name] for name in needed}
        post, front, kept, objectives = select_sets(columns, settings)
        ranking: list[dict] = []
        note = None
        if len(kept):
            values = {o.name: self.columns[o.name][kept] for o in objectives}
            try:
                ratios, score, rank = sel.tradeoff_scores(
                    values, objectives, weights=settings["weights"] or None)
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
            "settings": {**settings,
                         "objectives": [f"{n}:{r}" for n, r in settings["objectives"]]},
            "elapsed_ms": elapsed,
        }

    # -- the run -------------------------------------------------------------------------------
    def run_info(self) -> dict:
        """What ``/api/run`` answers."""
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
            "summary": {k: v for k, v in self.summary.items() if k != "smart"},
            "study": self.study.to_dict(),
            "defaults": self.default_request(),
            "characteristics": list(self.characteristics),
            "design_variables": list(self.design_variables),
            "ranges": ranges,
            "methods": list(METHODS),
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
            "final_workspaces": ev.workspaces.rows(),
            "figure": f"/api/design/{i}/figure.png",
            "study_file": f"/api/design/{i}/study.toml",
        }

    def figure_png(self, i: int) -> bytes:
        """The design's :func:`samm.plotting.plot_evaluation` figure as PNG bytes (cached)."""

        def render() -> bytes:
            from ..plotting import plot_evaluation

            ev = self.evaluation(i)
            with self._figure_lock:
                fig = plot_evaluation(ev)
                fig.suptitle(f"design {i} at step {self.study.workspace.final_h_step:g}",
                             fontsize=10)
                buf = io.BytesIO()
                fig.savefig(buf, format="png", dpi=_FIGURE_DPI)
            return buf.getvalue()

        return self._figures.get(i, render)

    def study_tables(self, i: int) -> dict:
        """The run's study with ``[mechanism]`` = design ``i`` and no ``[design]`` table."""
        tables = self.study.to_dict()
        tables.pop("design", None)
        tables["name"] = f"{self.study.name}-design-{i}"
        tables["description"] = (f"design {i} of the run {self.path.name} (study"
                                 f" {self.study.name}), exported by samm explore")
        tables["mechanism"] = self.space.table(i)
        return tables

    def study_toml(self, i: int) -> str:
        """Design ``i`` as a study file (TOML) that ``samm evaluate FILE`` reads."""
        from ..config import study_from_tables, study_to_toml

        tables = self.study_tables(i)
        study_from_tables(tables)  # it must read back
        header = (f"# Design {i} exported by 'samm explore' from {self.path.name}.\n"
                  f"# samm evaluate FILE --step {self.study.workspace.final_h_step:g}"
                  " re-maps it at the run's final step.\n")
        return header + study_to_toml(tables)

    def study_filename(self, i: int) -> str:
        stem = re.sub(r"[^A-Za-z0-9_.-]+", "_", self.study.name).strip("._") or "study"
        return f"{stem}-design-{i}.toml"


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
        Host names the server answers to (a guard against DNS rebinding); any by default.
        :func:`serve` gives the loopback names when it binds to loopback.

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

    @app.post("/api/select")
    async def api_select(request: Request):
        body = parse_body(await request.body())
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
    def api_study(design_id: str):
        i = run.design_id(design_id)
        text = run.study_toml(i)
        return Response(content=text.encode("utf-8"), media_type="application/toml",
                        headers={**_SECURITY_HEADERS, "Content-Disposition":
                                 f'attachment; filename="{run.study_filename(i)}"'})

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


def _server(run_dir, host: str, port: int):
    import uvicorn

    loopback = _is_loopback(host)
    app = create_app(run_dir, allowed_hosts=(
        [*_LOOPBACK_NAMES, "[::1]"] if loopback else None))
    sock = _bind(host, port)
    config = uvicorn.Config(app, log_level="warning", access_log=False, lifespan="off",
                            server_header=False)
    return uvicorn.Server(config), sock, loopback


def serve(run_dir, host: str = "127.0.0.1", port: int = DEFAULT_PORT,
          open_browser: bool = False) -> None:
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

    Raises
    ------
    RunDirectoryError
        If ``run_dir`` is not a finished run (before anything listens).
    OSError
        If the address cannot be bound (port in use, unknown host).
    """
    server, sock, loopback = _server(run_dir, host, port)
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

    def __init__(self, run_dir, host: str = "127.0.0.1", port: int = 0):
        self._server, self._sock, _ = _server(run_dir, host, port)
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


def serve_background(run_dir, host: str = "127.0.0.1", port: int = 0) -> BackgroundServer:
    """Start :class:`BackgroundServer` (port 0: a free one); ``.url`` says where."""
    return BackgroundServer(run_dir, host, port)
