"""Certify the kept designs of a finished run (``samm optimize --certify``, method.md §3.5).

After the final stage, each row of the run's ``smart.parquet`` (a kept design and its
workspace, re-mapped at the final step) is certified over its region
(:func:`samm.certify.certify_workspace`, on the final map the run stored in
``final/design-ID.npz``); the table gets two columns, ``certified`` (one of
:data:`samm.io.summary.CERTIFY_STATUSES`) and ``certify_undecided_fraction``, and
``summary.json`` a ``certify`` entry (:class:`samm.io.summary.CertifySummary`: each row's
certificate, its counterexample's pose included) and the tables' new checksums.

This is a stage after the run, not of it: the certificates live in the layer above the run's
(docs/architecture.md), a run without ``--certify`` is the one samm has always written, and a
``samm optimize --resume`` re-selects and so writes the table again, without the columns unless
``--certify`` is given again.
"""

from __future__ import annotations

import math
import os
import time

import numpy as np

from ..errors import NotAvailableError
from .search import DEFAULT_MAX_BOXES, DEFAULT_MAX_DEPTH
from .workspace import certify_workspace

__all__ = ["CERTIFY_COLUMNS", "certify_run"]

CERTIFY_COLUMNS = ("certified", "certify_undecided_fraction")
"""The columns ``samm optimize --certify`` adds to ``smart.parquet``."""


def _row_certificate(ctx_of, row: dict, **options) -> dict:
    """The certificate of one smart row (its design's chosen workspace), or ``unavailable``."""
    from ..exports.sheet import _chosen_workspace

    base = {"rank": int(row["rank"]), "design_id": int(row["design_id"]),
            "workspace": int(row["workspace"])}
    unavailable = {"status": "unavailable", "undecided_fraction": None, "boxes": 0,
                   "seconds": 0.0, "counterexample": None}
    if not math.isfinite(float(row["final_area"])):
        return base | unavailable | {"reason": "its workspace vanished at the final step"}
    mech, ev = ctx_of(int(row["design_id"]))
    if len(ev.workspaces) == 0:
        return base | unavailable | {"reason": "no workspace at the final step"}
    j = _chosen_workspace(ev, row)
    try:
        cert = certify_workspace(mech, ev, j, **options)
    except NotAvailableError as exc:
        return base | unavailable | {"reason": str(exc)}
    return base | cert | {"reason": None}


def certify_run(run_dir: str | os.PathLike, *, region: str = "inner",
                max_depth: int = DEFAULT_MAX_DEPTH, max_boxes: int = DEFAULT_MAX_BOXES,
                progress=None):
    """Certify every kept design of the finished run ``run_dir`` and record the results.

    Parameters
    ----------
    run_dir : path-like
        A finished run (``samm optimize``).
    region : {"inner", "cells"}
        The region certified (:func:`samm.certify.region_boxes`).
    max_depth, max_boxes : int
        The branch-and-bound's limits, per workspace.
    progress : callable, optional
        ``progress(done, total, entry)`` after each row.

    Returns
    -------
    samm.io.summary.RunSummary
        The run's summary, as now written (with ``certify`` and the new ``tables``).

    Raises
    ------
    RunDirectoryError
        ``run_dir`` is not a finished run (:class:`samm.io.run.FinishedRun`).
    ConfigError
        An unknown ``region``.
    """
    from ..analysis.stored import final_evaluation
    from ..io._arrow import arrow_array, read_parquet
    from ..io.jsonio import atomic_write_json
    from ..io.layout import SUMMARY, TABLES
    from ..io.run import FinishedRun, table_digests
    from ..io.summary import CertifySummary
    from ..runs import run_design_space
    from ..runs.tables import write_table
    from ..study import study_from_tables
    from ..workspaces.characteristics import Units
    from .workspace import REGIONS, region_boxes

    if region not in REGIONS:
        region_boxes(None, 0, region)  # the one ConfigError naming region
    t0 = time.perf_counter()
    run = FinishedRun(run_dir)
    study = run.study(study_from_tables)
    run.require_planar(study, "certify")
    if study.search.strategy == "grid":
        from ..designs import design_space

        space = design_space(study)
    else:
        space = run_design_space(study, run.table(
            "candidates", ["design_id", *study.search.variables]))
    cache: dict[int, tuple] = {}

    def ctx_of(d: int):
        if d not in cache:
            mech = space.mechanism(d)
            cache[d] = (mech, final_evaluation(run.path, d, mech, study.workspace))
        return cache[d]

    path = run.path / TABLES["smart"]
    table = read_parquet(path)
    for name in CERTIFY_COLUMNS:  # certified again: the new columns replace the old
        if name in table.column_names:
            table = table.drop_columns([name])
    smart = run.table("smart")
    n = table.num_rows
    entries = []
    for i in range(n):
        row = {k: (v[i].item() if hasattr(v[i], "item") else v[i]) for k, v in smart.items()}
        entry = _row_certificate(ctx_of, row, region=region, max_depth=max_depth,
                                 max_boxes=max_boxes)
        entries.append(entry)
        if progress is not None:
            progress(i + 1, n, entry)
    status = np.array([e["status"] for e in entries], dtype=object)
    fraction = np.array([math.nan if e["undecided_fraction"] is None
                         else float(e["undecided_fraction"]) for e in entries])
    import pyarrow as pa

    table = table.append_column(CERTIFY_COLUMNS[0], pa.array(list(status), pa.string()))
    table = table.append_column(CERTIFY_COLUMNS[1], arrow_array(fraction, np.float64))
    write_table(path, table, Units.of_study(study))
    summary = run.summary.replace(
        certify=CertifySummary(region=region, max_depth=int(max_depth),
                               max_boxes=int(max_boxes), seconds=time.perf_counter() - t0,
                               designs=tuple(entries)),
        tables=table_digests(run.path))
    atomic_write_json(run.path / SUMMARY, summary.to_json())
    return summary
