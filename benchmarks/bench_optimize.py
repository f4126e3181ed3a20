"""Benchmark: the whole harris2010 study end to end (sweep, selection, final re-mapping, ranks).

Targets (issue: selection and samm optimize): as the thesis set it (preset harris2010: sweep step
1.76, final 0.30) in <= 1 s wall after compilation; with the sweep at 0.30 (preset
harris2010-refined) in <= 1.5 s. The thesis took
8 hours in Mathematica on a 2.4 GHz Core 2 Duo. Run: ``python benchmarks/bench_optimize.py``.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

from _common import machine, verdict
from samm.runs import run_study
from samm.study import load_study


def _best_run(study, repeats: int = 3):
    best, summary = float("inf"), None
    with tempfile.TemporaryDirectory() as tmp:
        run_study(study, Path(tmp) / "warm", progress=False)  # compilation / cache load
        for r in range(repeats):
            t = time.perf_counter()
            result = run_study(study, Path(tmp) / f"run{r}", progress=False)
            wall = time.perf_counter() - t
            if wall < best:
                best, summary = wall, result.summary
    return best, summary


def main() -> int:
    print(f"machine: {machine()}")
    rows = []
    for label, preset, target in (
        ("harris2010 (sweep 1.76, final 0.30)", "harris2010", 1.0),
        ("harris2010-refined (sweep 0.30, final 0.30)", "harris2010-refined", 1.5),
    ):
        wall, s = _best_run(load_study(preset=preset))
        rows.append((label, wall, target, s))
    print(f"{'study':<44}{'wall s':>8}{'target':>8}  verdict  counts"
          " (designs > workspaces > thresholded > Pareto > smart)")
    for label, wall, target, s in rows:
        c = s["counts"]
        print(f"{label:<44}{wall:8.3f}{target:8.1f}  {verdict(wall, target):<7}  {c['designs']} >"
              f" {c['workspaces']} > {c['post_threshold']} > {c['pareto']} > {c['smart']}")
        t = s["timings"]
        print(f"{'':<44}sweep {t['sweep_s']:.3f} s, selection {t['selection_s']:.3f} s,"
              f" final {t['final_s']:.3f} s")
    print("thesis (method.md §2.6): 6657 > 21520 > 601 > 72 > 8 in 8 h (28,800 s):"
          f" {28800 / rows[0][1]:,.0f}x faster here")
    return 0


if __name__ == "__main__":
    sys.exit(main())
