"""Benchmark: NSGA-II and NSGA-III (design.strategy) against the thesis's grid, harris2010 study.

The grid: the preset harris2010 (6,657 designs, sweep step 1.76). The search: the same study
with ``design.strategy = "nsga2"`` over the same space made continuous (Q_x in
[0, 2 d_max + h2], R in the disc |R| <= 2 d_max + h1), population 100, three seeds, run for as
many evaluations as the grid has designs (rounded down to whole generations) so that the
evaluations it needs to reach the grid front's hypervolume can be counted even past 3,000.

Printed in one run: the grid's sweep; per seed the evaluations NSGA-II needs to reach the grid
front's hypervolume (target <= 20 % of 6,657 = 1,331), its hypervolume at 3,000 evaluations
relative to the grid's (target >= 1.05), the best area (points at the sweep step, and in²)
among its candidates passing the thresholds against the grid's best (and the best final area
of the kept set, re-mapped at the final step 0.30, against the grid's kept set: the check that a
gain is not an artefact of the coarse sweep step), and wall times.
The hypervolume is that of samm.optimizers.quality: the objectives (minimize form) normalized
by the grid's candidates passing the thresholds, reference point (1, 1, 1, 1).

The same figures for NSGA-III (``design.strategy = "nsga3"``, samm.optimizers.nsga3) on the same
4-objective study, seeds and budget, side by side with NSGA-II's: whether the reference-direction
niching serves this study better than the crowding distance.

With ``--rect W H`` (default 2.0 1.2, in; ``--rect 0 0``: skip), the cost of the prescribed
rectangle ``design.constraints.workspace_rect``: the grid's sweep of harris2010 without it and
with the scale computed in the sweep (best of 3 each), and the scale computed after the sweep
from re-made maps (samm.optimizers.rectangle_scales, as before it was a sweep column) for the
same rows, which also checks the two ways agree bit for bit; per design and in all.
Run: ``python benchmarks/bench_search.py [--seeds 1 2 3] [--population 100] [--rect W H]``.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from _common import best_of, machine
from samm.runs import run_study, search_goals
from samm.selection import select_sets
from samm.study import load_study


def _best_area(run_dir: Path, study) -> tuple[float, float]:
    import pyarrow.parquet as pq

    t = pq.read_table(run_dir / "candidates.parquet")
    cols = {n: t.column(n).to_numpy() for n in t.column_names}
    post, *_ = select_sets(cols, study.selection_settings)
    if not len(post):
        return float("nan"), float("nan")
    return float(cols["area_points"][post].max()), float(cols["area"][post].max())


def _rect_cost(rect) -> None:
    """The sweep's cost of the rectangle scale, in the sweep and after it (see the docstring)."""
    import dataclasses

    from samm.designs import design_space
    from samm.optimizers import RECT_SCALE, rectangle_scales
    from samm.sweep import sweep_designs

    study = load_study(preset="harris2010", overrides=[
        f"design.constraints={{workspace_rect=[{rect[0]}, {rect[1]}]}}"])
    space = design_space(study)
    n = len(space)
    plain_ws = dataclasses.replace(study.workspace, rectangle=None)
    sweep_designs(space, 0, 2, plain_ws)  # compile / load the cache
    sweep_designs(space, 0, 2, study.workspace)
    t_plain = best_of(lambda: sweep_designs(space, 0, n, plain_ws), 7)
    t_rect = best_of(lambda: sweep_designs(space, 0, n, study.workspace), 7)
    rows = sweep_designs(space, 0, n, study.workspace)
    t = time.perf_counter()
    post = rectangle_scales(space, study.workspace, rows, rect)
    t_post = time.perf_counter() - t
    same = bool(np.array_equal(post, rows[RECT_SCALE]))
    n_ws = len(rows["design_id"])
    n_fit = int(np.count_nonzero(rows[RECT_SCALE] >= 1.0))
    print(f"workspace_rect = [{rect[0]:g}, {rect[1]:g}] in, harris2010 grid ({n} designs,"
          f" {n_ws} workspaces, {n_fit} hold it), best of 7:")
    print(f"  sweep without it {t_plain:.3f} s; with the scale in the sweep {t_rect:.3f} s"
          f" (x{t_rect / t_plain:.2f}; {(t_rect - t_plain) * 1e6 / n:+.1f} µs per design, at"
          f" the timing noise); before, the sweep then the scale from re-made maps:"
          f" {t_plain:.3f} + {t_post:.3f} s ({t_post * 1e3 / n:.3f} ms per design), x"
          f"{(t_plain + t_post) / t_rect:.0f} the in-sweep run; same scales bit for bit:"
          f" {same}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--population", type=int, default=100)
    ap.add_argument("--rect", type=float, nargs=2, default=[2.0, 1.2], metavar=("W", "H"))
    ap.add_argument("--strategies", nargs="+", default=["nsga2", "nsga3"],
                    choices=["nsga2", "nsga3"])
    args = ap.parse_args(argv)
    print(f"machine: {machine()}")
    grid = load_study(preset="harris2010")
    pop = args.population
    budget = 6657 // pop * pop
    if args.rect[0] > 0 and args.rect[1] > 0:
        _rect_cost(tuple(args.rect))
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        run_study(grid, tmp / "warm", progress=False)  # compile / load the kernel cache
        t = time.perf_counter()
        g = run_study(grid, tmp / "grid", progress=False)
        grid_wall = time.perf_counter() - t
        c = g.summary.to_json()["counts"]
        g_pts, g_area = _best_area(tmp / "grid", grid)
        g_final = max(r["final_area"] for r in g.summary.to_json()["smart"])
        print(f"grid (harris2010): {c['designs']} designs -> {c['workspaces']} workspaces ->"
              f" {c['post_threshold']} after thresholds -> {c['pareto']} Pareto;"
              f" wall {grid_wall:.2f} s (sweep {g.summary.to_json()['timings']['sweep_s']:.2f} s);"
              f" best area {g_pts:.0f} points = {g_area:.2f} in²; best final area of the kept"
              f" set (re-mapped at {grid.workspace.final_h_step:g}) {g_final:.2f} in²")
        goals = search_goals(grid)
        print(f"objectives ({len(goals.objectives)}):"
              f" {', '.join(f'{n}:{d}' for n, d in goals.objectives)};"
              f" thresholds {goals.thresholds}")
        verdicts = []
        for strategy in args.strategies:
            name = {"nsga2": "NSGA-II", "nsga3": "NSGA-III"}[strategy]
            print(f"{name}: population {pop}, {budget} evaluations per seed"
                  f" ({budget // pop} generations)")
            print(f"{'seed':>4} {'evals to grid HV':>17} {'target':>7} {'HV@3000/grid':>13}"
                  f" {'target':>7} {'best area pts (in²)':>20} {'grid':>6} {'wall s':>7}"
                  f" {'search s':>8} {'HV end/grid':>11} {'kept final area in²':>19}")
            reached_all, ratio_all, end_all = [], [], []
            for seed in args.seeds:
                study = load_study(preset="harris2010", overrides=[
                    f'design.strategy="{strategy}"', f"design.population={pop}",
                    f"design.evaluations={budget}", f"design.seed={seed}"])
                out = tmp / f"{strategy}-{seed}"
                t = time.perf_counter()
                r = run_study(study, out, progress=False, baseline=tmp / "grid")
                wall = time.perf_counter() - t
                b = r.summary.to_json()["search"]["baseline"]
                at = 3000 // pop - 1
                ratio = b["ratio"][at] if at < len(b["ratio"]) else float("nan")
                reached = b["evaluations_to_reach"]
                reached_all.append(reached)
                ratio_all.append(ratio)
                end_all.append(b["ratio"][-1])
                pts, area = _best_area(out, study)
                shown = "never" if reached is None else f"{reached}"
                print(f"{seed:>4} {shown:>17} {'<=1331':>7} {ratio:13.3f} {'>=1.05':>7}"
                      f" {pts:>8.0f} ({area:7.2f}) {g_pts:>6.0f} {wall:7.2f}"
                      f" {r.summary.to_json()['timings']['sweep_s']:8.2f} {b['ratio'][-1]:11.3f}"
                      f" {max(x['final_area'] for x in r.summary.to_json()['smart']):10.2f}"
                      f" (grid {g_final:.2f})")
            ok_reach = all(v is not None and v <= 0.2 * 6657 for v in reached_all)
            ok_ratio = all(np.isfinite(v) and v >= 1.05 for v in ratio_all)
            print(f"{name}: target evaluations <= 20 % of the grid's:"
                  f" {'MET' if ok_reach else 'NOT MET'} ({reached_all}); target HV at 3000"
                  f" >= 1.05 x grid: {'MET' if ok_ratio else 'NOT MET'}"
                  f" ({[round(v, 3) for v in ratio_all]})")
            verdicts.append((name, ratio_all, end_all, reached_all))
        if len(verdicts) == 2:
            (n1, r1, e1, _), (n2, r2, e2, _) = verdicts
            print(f"{n2} / {n1} hypervolume (mean over seeds): at 3000 evaluations"
                  f" {np.mean(r2) / np.mean(r1):.3f}, at the end {np.mean(e2) / np.mean(e1):.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
