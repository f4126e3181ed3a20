"""Grid convergence of the thesis's device: the evidence behind the harris2010-refined preset.

Not a timing benchmark: it measures how the selection depends on the handle step
(docs/method.md §2.7) and prints

1. each preset run with ``--convergence``: the in-run convergence figures (stability, median
   |relative change| of each objective) and the overlap with a second sweep;
2. the grid noise of each objective: the Pareto set of a sweep at 0.30 re-mapped at 0.15, the
   change as a fraction of the objective's range over the Pareto set (what Δt is compared with
   on normalized objectives);
3. how stable the reduced set is, for several reductions and settings, between sweeps at 0.30,
   0.20 and 0.15 (Jaccard index of the kept designs' ids).

Run: ``python benchmarks/bench_convergence.py`` (about a minute).
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np

from _common import machine
from samm.analysis.evaluation import evaluate
from samm.designs import design_space
from samm.runs import run_study, select_sets, selection_settings
from samm.selection.convergence import jaccard
from samm.study import load_study

OBJECTIVES = ("area", "compactness", "mean", "std")


def _columns(path):
    import pyarrow.parquet as pq

    t = pq.read_table(path)
    return {n: t.column(n).to_numpy() for n in t.column_names}


def _presets(tmp: Path) -> None:
    print("1. the presets with a second sweep")
    for preset, second in (("harris2010", 0.3), ("harris2010-refined", 0.15)):
        s = run_study(load_study(preset=preset), tmp / preset, progress=False,
                      convergence_step=second).summary
        c, conv = s["counts"], s["convergence"]
        moves = ", ".join(f"{n} {v['median']:.3f}" for n, v in conv["abs_relative_change"].items())
        print(f"  {preset}: {c['designs']} > {c['workspaces']} > {c['post_threshold']} >"
              f" {c['pareto']} > {c['smart']}; sweep {conv['sweep_step']:g} -> final"
              f" {conv['final_step']:g}: {conv['still_pareto']}/{conv['kept']} still"
              f" Pareto-optimal (stability {conv['stability']:.2f}); median |change|: {moves}")
        sec = conv["second_sweep"]
        sc = sec["counts"]
        print(f"    second sweep at {sec['step']:g}: {sc['workspaces']} > {sc['post_threshold']}"
              f" > {sc['pareto']} > {sc['smart']}; Jaccard kept {sec['kept_jaccard']:.2f},"
              f" Pareto {sec['pareto_jaccard']:.2f}; kept by both: {sec['kept_both']}")


def _grid_noise(tmp: Path, coarse: float = 0.3, fine: float = 0.15) -> None:
    print(f"2. grid noise: the Pareto set of a sweep at {coarse:g} re-mapped at {fine:g}, |change|"
          " / Pareto range (percentiles 50, 75, 90)")
    study = load_study(preset="harris2010-refined", overrides=[f"workspace.h_step={coarse}"])
    run_study(study, tmp / "noise", progress=False)
    front = _columns(tmp / "noise" / "pareto.parquet")
    space = design_space(study)
    moved = {n: [] for n in OBJECTIVES}
    for r in range(len(front["design_id"])):
        ws = evaluate(space.mechanism(int(front["design_id"][r])), study.workspace,
                      step=fine).workspaces
        same = np.flatnonzero(ws.sign == front["sign"][r])
        j = same[np.argmin(np.hypot(ws.centroid_x[same] - front["centroid_x"][r],
                                    ws.centroid_y[same] - front["centroid_y"][r]))]
        for n in OBJECTIVES:
            moved[n].append(abs(getattr(ws, n)[j] - front[n][r]) / np.ptp(front[n]))
    for n in OBJECTIVES:
        p = np.percentile(moved[n], [50, 75, 90])
        print(f"  {n:<12} {p[0]:.4f} {p[1]:.4f} {p[2]:.4f}")


def _reduction_stability(tmp: Path) -> None:
    steps = (0.3, 0.2, 0.15)
    print("3. the reduced set between sweeps at " + ", ".join(f"{s:g}" for s in steps)
          + " (normalized objectives): sizes; Jaccard 0.30/0.15, 0.30/0.20, 0.20/0.15")
    base = load_study(preset="harris2010-refined")
    cols = {}
    for s in steps:
        run_study(load_study(preset="harris2010-refined", overrides=[f"workspace.h_step={s}"]),
                  tmp / f"s{s}", progress=False)
        cols[s] = _columns(tmp / f"s{s}" / "candidates.parquet")
    settings = selection_settings(base)
    cases = [("smart", {"delta_t": dt, "delta_r": dr}) for dt in (0.0245, 0.05, 0.1)
             for dr in (0.1, 0.3, 0.5, 10.0)]
    cases += [("smart", {"delta_t": [0.0245, 0.1, 0.0245, 0.0245], "delta_r": dr})
              for dr in (0.3, 0.5, 1.0)]
    cases += [("epsilon_box", {"eps": e}) for e in (0.05, 0.1, 0.2)]
    cases += [("farthest_point", {"k": k}) for k in (8, 12)]
    for method, options in cases:
        st = {**settings, "method": method, **options}
        kept = {s: set(c["design_id"][select_sets(c, st)[2]].tolist()) for s, c in cols.items()}
        a, b, c = steps
        print(f"  {method:<14} {options!s:<52} n={[len(k) for k in kept.values()]}"
              f" J={jaccard(kept[a], kept[c]):.2f} {jaccard(kept[a], kept[b]):.2f}"
              f" {jaccard(kept[b], kept[c]):.2f}")


def main() -> int:
    print(f"machine: {machine()}")
    with tempfile.TemporaryDirectory(prefix="samm-bench-convergence-") as d:
        tmp = Path(d)
        _presets(tmp)
        _grid_noise(tmp)
        _reduction_stability(tmp)
    return 0


if __name__ == "__main__":
    sys.exit(main())
