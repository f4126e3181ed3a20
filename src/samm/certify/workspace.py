"""Certify one workspace of a design's map, or the workspace a finished run chose for a design.

The region (method.md §3.5): the workspace's grid cells as boxes, each a square of side
``step`` centred at its grid point (the convention of the workspace's area, one cell per grid
point), crossed with the study's orientation range ``[phi_min, phi_max]`` for a mechanism with
an orientation; or, with ``region="inner"``, the squares between four neighbouring grid points
all in the workspace (the region the samples enclose, inside the cells' union).
"""

from __future__ import annotations

import math
import time

import numpy as np

from ..errors import ConfigError
from .expressions import conditions
from .search import (
    DEFAULT_BATCH,
    DEFAULT_MAX_BOXES,
    DEFAULT_MAX_DEPTH,
    SearchResult,
    branch_and_bound,
    is_strict,
)

__all__ = ["REGIONS", "certify_design", "certify_workspace", "region_boxes"]

REGIONS = ("cells", "inner")
"""The regions :func:`region_boxes` makes (see the module docstring)."""


def region_boxes(ev, label: int, region: str = "inner") -> tuple[np.ndarray, np.ndarray]:
    """The boxes (lo, hi), each (n, d), of workspace ``label`` of an evaluation.

    d is 3 (x, y, phi) for a mechanism with an orientation, else 2.
    """
    if region not in REGIONS:
        raise ConfigError("region", region, f"must be one of {', '.join(REGIONS)}")
    m = ev.map
    mask = np.asarray(ev.labels) == int(label)
    h = float(m.step)
    if region == "cells":
        iy, ix = np.nonzero(mask)
        xlo, xhi = m.xs[ix] - 0.5 * h, m.xs[ix] + 0.5 * h
        ylo, yhi = m.ys[iy] - 0.5 * h, m.ys[iy] + 0.5 * h
    else:
        inner = mask[:-1, :-1] & mask[1:, :-1] & mask[:-1, 1:] & mask[1:, 1:]
        iy, ix = np.nonzero(inner)
        xlo, xhi = m.xs[ix], m.xs[ix + 1]
        ylo, yhi = m.ys[iy], m.ys[iy + 1]
    lo = [xlo, ylo]
    hi = [xhi, yhi]
    if ev.mechanism.has_orientation:
        s = ev.settings
        lo.append(np.full(len(xlo), s.phi_min))
        hi.append(np.full(len(xlo), s.phi_max))
    return np.stack(lo, axis=1), np.stack(hi, axis=1)


def _api_poses(mech, points: np.ndarray) -> np.ndarray:
    if points.shape[1] == 3:
        return points
    return np.concatenate([points, np.zeros((len(points), 1))], axis=1)


def _pose_dict(mech, pose, unit: str) -> dict:
    return {c.name: (math.degrees(float(v)) if c.dimension == "angle" else float(v))
            for c, v in zip(mech.pose, pose, strict=False)}


def certify_workspace(mech, ev, j: int, *, region: str = "inner",
                      threshold: float | None = None, max_depth: int = DEFAULT_MAX_DEPTH,
                      max_boxes: int = DEFAULT_MAX_BOXES, batch: int = DEFAULT_BATCH) -> dict:
    """Certify workspace row ``j`` of ``ev.workspaces`` of design ``mech``.

    Parameters
    ----------
    mech : Mechanism
        The design (``ev.mechanism``).
    ev : samm.analysis.evaluation.Evaluation
        Its map and workspaces (at the final step, for a run's design).
    j : int
        The row of ``ev.workspaces``.
    region : {"inner", "cells"}
        The region certified (see the module docstring): by default the region between the
        grid points; ``"cells"`` reaches half a step past the outermost points.
    threshold : float, optional
        The threshold T on |omega|; ``ev.settings.threshold`` (the map's) by default.
    max_depth, max_boxes, batch : int
        The branch-and-bound's limits (:func:`samm.certify.search.branch_and_bound`).

    Returns
    -------
    dict
        ``status`` (``certified``, ``counterexample`` or ``undecided``), ``counterexample``
        (None, or the violating ``pose`` (angles in degrees), the ``box`` it is the centre of,
        ``lo`` and ``hi``, the conditions it ``violates`` and the mechanism's own point
        evaluation there: ``usable`` and ``manipulability``), ``undecided_fraction`` (the
        volume fraction of boxes left at the limits), ``boxes`` (evaluated), ``seconds``.

    Raises
    ------
    NotAvailableError
        For a mechanism that cannot be certified (:func:`samm.certify.expressions.supported`).
    """
    t0 = time.perf_counter()
    ws = ev.workspaces
    sign = float(ws.sign[j])
    threshold = float(ev.settings.threshold if threshold is None else threshold)
    lo, hi = region_boxes(ev, int(ws.label[j]), region)

    def conds(coords):
        return conditions(mech, coords, sign, threshold)

    with np.errstate(all="ignore"):
        conds([np.zeros(1)] * lo.shape[1])  # NotAvailableError before any work

    def violates(points):
        ok, w = mech.reachable_manipulability(_api_poses(mech, points))
        w = np.asarray(w, dtype=np.float64)
        return ~np.asarray(ok, dtype=bool) | ~(sign * w >= threshold) | (w == 0.0)

    if len(lo) == 0:
        res = SearchResult("certified", None, None, 0.0, 0, 0.0, 0)
    else:
        res = branch_and_bound(conds, violates, lo, hi, max_depth=max_depth,
                               max_boxes=max_boxes, batch=batch)
    counter = None
    if res.status == "counterexample":
        pose = res.pose
        ok, w = mech.reachable_manipulability(_api_poses(mech, pose[None, :]))
        broken = []
        with np.errstate(all="ignore"):  # a point out of a formula's domain: NaN, broken
            at_pose = conds([np.array([v]) for v in pose])
        for cond in at_pose:
            g = float(np.asarray(cond[1]).reshape(-1)[0])
            if not (g > 0.0 if is_strict(cond) else g >= 0.0):
                broken.append(cond[0])
        counter = {"pose": _pose_dict(mech, pose, ""),
                   "box": {"lo": _pose_dict(mech, res.box[0], ""),
                           "hi": _pose_dict(mech, res.box[1], "")},
                   "violates": broken, "usable": bool(np.asarray(ok).reshape(-1)[0]),
                   "manipulability": float(np.asarray(w).reshape(-1)[0])}
    return {"status": res.status, "counterexample": counter,
            "undecided_fraction": float(res.undecided_fraction), "boxes": int(res.boxes),
            "seconds": time.perf_counter() - t0}


def certify_design(run_dir, design_id: int, **options) -> dict:
    """Certify the workspace a finished run chose for design ``design_id`` (the design
    sheet's: :func:`samm.exports.sheet.design_context`, re-mapped at the final step).

    ``options`` are :func:`certify_workspace`'s. Raises what ``design_context`` raises
    (RunDirectoryError, ExportError) and NotAvailableError.
    """
    from ..exports.sheet import design_context

    ctx = design_context(run_dir, design_id)
    return certify_workspace(ctx.mech, ctx.ev, ctx.j, **options)
