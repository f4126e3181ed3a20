"""Grid convergence in summary.json: the ``convergence`` entry (the kept designs at the sweep
step against the final step, :func:`samm.selection.convergence.grid_convergence`), and the
second sweep of ``convergence_step`` (the overlap of two sweeps' kept sets)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..io.layout import TABLES
from ..io.summary import ConvergenceDesign, ConvergenceSummary, SecondSweep, Spread
from ..selection.convergence import jaccard
from .options import StudyResult

__all__ = ["at_sweep_step", "convergence_summary", "second_sweep"]


def at_sweep_step(study, step: float):
    """The same study with its sweep at ``step``."""
    return dataclasses.replace(study, workspace=dataclasses.replace(study.workspace,
                                                                    h_step=float(step)))


def second_sweep(first: StudyResult, second: StudyResult) -> SecondSweep:
    """How the kept set of a sweep at a second step compares with the first's."""
    from ..io._arrow import read_parquet

    def ids(path):
        return set(read_parquet(path, columns=["design_id"]).column(0).to_pylist())

    kept_a = {int(d) for d in first.smart["design_id"]}
    kept_b = {int(d) for d in second.smart["design_id"]}
    front_a = ids(first.path / TABLES["pareto"])
    front_b = ids(second.path / TABLES["pareto"])
    return SecondSweep(
        step=second.summary.sweep_step,
        run=second.path.name,
        counts=second.summary.counts,
        stability=second.summary.convergence.stability,
        kept_jaccard=jaccard(kept_a, kept_b),
        pareto_jaccard=jaccard(front_a, front_b),
        kept_both=tuple(sorted(kept_a & kept_b)),
        kept_only_first=tuple(sorted(kept_a - kept_b)),
        kept_only_second=tuple(sorted(kept_b - kept_a)),
    )


def _finite(value) -> float | None:
    """A float for JSON: None for NaN or infinity."""
    v = float(value)
    return v if math.isfinite(v) else None


def convergence_summary(conv: dict, columns: dict, kept, order, objectives,
                        study, *, buildable=None) -> ConvergenceSummary:
    """The ``convergence`` entry of summary.json (designs, and who dominates them, in rank
    order); ``buildable`` (one bool per kept candidate, or None without a build rule): which
    keep ``build.link_width`` at the final step."""
    designs = []
    ids = columns["design_id"][kept]
    position = np.empty(len(order), dtype=np.int64)
    position[order] = np.arange(len(order))
    for i in order:
        designs.append(ConvergenceDesign(
            design_id=int(ids[i]),
            workspace=int(columns["workspace"][kept[i]]),
            pareto_at_final=bool(conv["pareto"][i]),
            vanished_at_final=bool(conv["vanished"][i]),
            dominated_by=tuple(int(ids[j]) for j in sorted(conv["dominated_by"][i],
                                                           key=lambda j: position[j])),
            passes_thresholds_at_final=bool(conv["passes_thresholds"][i]),
            change={o.name: _finite(conv["change"][o.name][i]) for o in objectives},
            unbuildable_at_final=(buildable is not None and not bool(buildable[i])
                                  and not bool(conv["vanished"][i])),
        ))
    change = {}
    for o in objectives:
        v = np.abs(conv["change"][o.name])
        v = v[np.isfinite(v)]
        change[o.name] = (Spread(float(np.median(v)), float(v.max())) if len(v)
                          else Spread(None, None))
    return ConvergenceSummary(
        sweep_step=study.workspace.h_step,
        final_step=study.workspace.final_h_step,
        kept=len(kept),
        still_pareto=int(np.count_nonzero(conv["pareto"])),
        stability=conv["stability"],
        vanished=int(np.count_nonzero(conv["vanished"])),
        failing_thresholds=int(np.count_nonzero(~conv["passes_thresholds"])),
        abs_relative_change=change,
        designs=tuple(designs),
        unbuildable=sum(d.unbuildable_at_final for d in designs),
    )
