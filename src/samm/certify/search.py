"""Branch-and-bound over boxes of poses: every condition proved, a violating pose found, or the
boxes left undecided at the depth or box budget.

Each round takes up to ``batch`` boxes at once (breadth first, so that a violation anywhere
is found at a shallow depth), and for each box:

1. checks its centre with the mechanism's own point evaluation (``violates``): a violating
   centre is a counterexample, and the search stops;
2. encloses every condition ``g >= 0`` over the box, by the centred form intersected with the
   natural one (:func:`samm.certify.interval.mean_value`): a box where every lower bound is
   >= 0 is proved;
3. bisects an unproved box across the coordinate with the largest smear ``|G_k| w_k`` of its
   unproved conditions (each normalized by its enclosure's width), unless it is at the depth
   limit or the box budget is spent: then it is left undecided.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from .interval import mean_value, variables

__all__ = ["DEFAULT_BATCH", "DEFAULT_MAX_BOXES", "DEFAULT_MAX_DEPTH", "SearchResult",
           "branch_and_bound", "is_strict"]

DEFAULT_MAX_DEPTH = 32
"""Bisections of one initial box at most (about 10 along each of three coordinates: a 0.3 in
cell to 3e-4 in, a 90° orientation range to 0.1°). A violation confined to a corner piece
1e-3 across (a threshold 1e-3 above the region's least |ω|) needed 28 in the tests."""
DEFAULT_MAX_BOXES = 200_000
"""Boxes evaluated at most by one search."""
DEFAULT_BATCH = 8192
"""Boxes evaluated together (one vectorized interval evaluation)."""


@dataclass(frozen=True)
class SearchResult:
    """The outcome of :func:`branch_and_bound`.

    Attributes
    ----------
    status : str
        ``"certified"``, ``"counterexample"`` or ``"undecided"``.
    pose : ndarray of shape (d,) or None
        The violating pose (a counterexample).
    box : ndarray of shape (2, d) or None
        The box (lo, hi) whose centre it is.
    undecided_fraction : float
        The volume fraction of the region left undecided (0 when certified; for a
        counterexample, the fraction still open when the search stopped).
    boxes : int
        The boxes evaluated.
    seconds : float
        Wall time of the search.
    depth : int
        The deepest bisection reached.
    """

    status: str
    pose: np.ndarray | None
    box: np.ndarray | None
    undecided_fraction: float
    boxes: int
    seconds: float
    depth: int


def is_strict(condition) -> bool:
    """Whether a condition ``(name, g)`` or ``(name, g, strict)`` needs ``g > 0``."""
    return len(condition) > 2 and bool(condition[2])


def _split_axis(grads, widths, enclosures, open_) -> np.ndarray:
    """The coordinate to bisect each box across (largest normalized smear; widest on ties or
    non-finite smears)."""
    n, d = widths.shape
    score = np.zeros((n, d))
    for (g, (lo, hi)), unproved in zip(zip(grads, enclosures, strict=True), open_.T,
                                       strict=True):
        span = np.where(unproved, hi - lo, np.inf)
        for k in range(d):
            if g[k] is None:
                continue
            with np.errstate(invalid="ignore", divide="ignore"):
                s = g[k].mag() * widths[:, k] / span
            score[:, k] += np.where(np.isfinite(s), s, 0.0)
    fallback = ~(score.max(axis=1) > 0.0)
    axis = np.argmax(score, axis=1)
    axis[fallback] = np.argmax(widths[fallback], axis=1)
    return axis


def branch_and_bound(conditions, violates, lo, hi, *, max_depth: int = DEFAULT_MAX_DEPTH,
                     max_boxes: int = DEFAULT_MAX_BOXES, batch: int = DEFAULT_BATCH,
                     ) -> SearchResult:
    """Prove ``g >= 0`` for every condition over the union of boxes ``[lo, hi]``.

    Parameters
    ----------
    conditions : callable
        ``conditions(coords)`` -> list of ``(name, g)`` (the condition ``g >= 0``) or
        ``(name, g, strict)`` (with ``strict``, ``g > 0``), for coords a list of d
        :class:`~samm.certify.interval.Dual` or :class:`~samm.certify.interval.Interval`.
    violates : callable
        ``violates(points)`` for points (n, d) -> bool (n,): whether each pose breaks a
        condition by the mechanism's own point evaluation.
    lo, hi : ndarray of shape (n, d)
        The initial boxes (their union is the region).
    max_depth, max_boxes, batch : int
        The bisection depth limit, the box budget and the batch size.

    Returns
    -------
    SearchResult
    """
    t0 = time.perf_counter()
    lo = np.array(lo, dtype=np.float64, ndmin=2)
    hi = np.array(hi, dtype=np.float64, ndmin=2)
    depth = np.zeros(len(lo), dtype=np.int64)
    total = float(np.prod(hi - lo, axis=1).sum())
    left = 0.0
    boxes = deepest = 0
    while len(lo):
        take = min(batch, len(lo))
        if boxes >= max_boxes:
            left += float(np.prod(hi - lo, axis=1).sum())
            break
        take = min(take, max_boxes - boxes)
        blo, bhi, bdep = lo[:take], hi[:take], depth[:take]
        lo, hi, depth = lo[take:], hi[take:], depth[take:]
        boxes += take
        deepest = max(deepest, int(bdep.max()))
        duals, centres = variables(blo, bhi)
        mid = np.stack([c.lo for c in centres], axis=1)
        bad = np.asarray(violates(mid), dtype=bool)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            left += float(np.prod(bhi - blo, axis=1).sum() + np.prod(hi - lo, axis=1).sum())
            return SearchResult("counterexample", mid[i].copy(), np.stack([blo[i], bhi[i]]),
                                left / total if total > 0 else 0.0, boxes,
                                time.perf_counter() - t0, deepest)
        natural = conditions(duals)
        at_centre = conditions(centres)
        enclosures, grads, proved = [], [], []
        for cond, cond_c in zip(natural, at_centre, strict=True):
            e = mean_value(cond[1], cond_c[1], duals)
            lo_e = np.broadcast_to(e.lo, (take,))
            enclosures.append((lo_e, np.broadcast_to(e.hi, (take,))))
            grads.append(cond[1].grad)
            proved.append(lo_e > 0.0 if is_strict(cond) else lo_e >= 0.0)
        open_ = ~np.stack(proved, axis=1)
        unproved = open_.any(axis=1)
        if not unproved.any():
            continue
        stop = unproved & (bdep >= max_depth)
        left += float(np.prod(bhi[stop] - blo[stop], axis=1).sum())
        go = unproved & ~stop
        if not go.any():
            continue
        idx = np.flatnonzero(go)
        axis = _split_axis([tuple(None if x is None else x[idx] for x in g) for g in grads],
                           (bhi - blo)[idx], [(a[idx], b[idx]) for a, b in enclosures],
                           open_[idx])
        plo, phi_ = blo[idx], bhi[idx]
        cut = plo[np.arange(len(idx)), axis] + 0.5 * (phi_ - plo)[np.arange(len(idx)), axis]
        left_hi = phi_.copy()
        left_hi[np.arange(len(idx)), axis] = cut
        right_lo = plo.copy()
        right_lo[np.arange(len(idx)), axis] = cut
        lo = np.concatenate([lo, plo, right_lo])
        hi = np.concatenate([hi, left_hi, phi_])
        depth = np.concatenate([depth, bdep[idx] + 1, bdep[idx] + 1])
    fraction = left / total if total > 0 else 0.0
    status = "certified" if left == 0.0 else "undecided"
    return SearchResult(status, None, None, fraction, boxes, time.perf_counter() - t0, deepest)
