"""The final re-mapping of the kept designs: each re-mapped at ``workspace.final_h_step``, the
workspace of the final map matched to the candidate's, and whether it is a uniqueness domain.

The re-mapped workspace of a kept candidate is the workspace of the design's final map, of the
same sign, whose centroid is nearest the candidate's (the finer grid shifts boundaries, not
workspaces). A candidate whose workspace vanishes at the finer step keeps NaN final values.
"""

from __future__ import annotations

import math
import time

import numpy as np

from .._jit import compile_seconds
from ..analysis.evaluation import evaluate
from ..analysis.uniqueness import workspace_uniqueness
from ..errors import NotAvailableError
from ..sweep import CHARACTERISTICS
from ..workspaces.characteristics import KEPT_NAMES
from ..workspaces.layers import layer_columns

__all__ = ["final_characteristics", "uniqueness_stride"]


def uniqueness_stride(study) -> int:
    """The stride of the poses whose uniqueness a study checks on a kept design's final map:
    every ``round(h_step / final_h_step)``-th grid point along x and y (about the sweep's
    spacing; every point when the steps are equal) and every as many orientations (and the
    last). Membership of the other assembly modes is tested on the full final map."""
    return max(1, round(study.workspace.h_step / study.workspace.final_h_step))


def _uniqueness(ev, label: int, stride: int) -> float:
    """``uniqueness`` of workspace ``label`` of an evaluation (NaN without an FK)."""
    try:
        u = workspace_uniqueness(ev.mechanism, ev.map, ev.labels, which=[label],
                                 max_witnesses=1, stride=stride)
    except NotAvailableError:
        return math.nan
    return float(u.uniqueness[0])


def final_characteristics(space, study, rows: dict, kept: np.ndarray, *,
                          evaluations: dict | None = None, progress=None) -> dict:
    """Re-map each kept design at the final step; pick the matching workspace; check whether
    it is a uniqueness domain (``final_uniqueness``). Returns the final columns and the
    seconds the uniqueness checks took (kernels compiled or loaded meanwhile left out);
    ``evaluations``, when given, receives each kept design's final evaluation by design id (the
    run stores them, :mod:`samm.analysis.stored`). ``progress``, when given, is a
    :class:`samm.sweep.progress.Progress` told of each candidate re-mapped."""
    extra = layer_columns(study.workspace.layers)
    final = {f"final_{c}": np.full(len(kept), np.nan)
             for c in (*CHARACTERISTICS, *extra, *KEPT_NAMES)}
    stride = uniqueness_stride(study)
    seconds = 0.0
    cache: dict[int, object] = {} if evaluations is None else evaluations
    for i, r in enumerate(kept):
        d = int(rows["design_id"][r])
        if d not in cache:
            cache[d] = evaluate(space.mechanism(d), study.workspace,
                                step=study.workspace.final_h_step)
        ws = cache[d].workspaces
        same = np.flatnonzero(ws.sign == rows["sign"][r])
        if len(same) == 0:
            if progress is not None:
                progress.update(i + 1)
            continue
        dist = np.hypot(ws.centroid_x[same] - rows["centroid_x"][r],
                        ws.centroid_y[same] - rows["centroid_y"][r])
        j = same[int(np.argmin(dist))]
        for c in CHARACTERISTICS:
            final[f"final_{c}"][i] = getattr(ws, c)[j]
        for c in extra:
            final[f"final_{c}"][i] = cache[d].layer_characteristics[c][j]
        t0, c0 = time.perf_counter(), compile_seconds()
        final["final_uniqueness"][i] = _uniqueness(cache[d], int(ws.label[j]), stride)
        seconds += time.perf_counter() - t0 - (compile_seconds() - c0)
        if progress is not None:
            progress.update(i + 1)
    if progress is not None:
        progress.update(len(kept), force=True)
    return final, seconds
