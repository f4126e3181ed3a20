"""A whole study through the Python API: the desktop device in mm of docs/design-your-own.md.

Loads ``examples/desktop-mm.toml``, evaluates its default design, runs the study into a run
directory (the first argument, default ``runs/desktop-mm``), and prints the ranked designs.

Run: ``python examples/desktop_study.py [RUN_DIR]``.
"""

import sys
from pathlib import Path

from samm.study import load_study
from samm.analysis.evaluation import evaluate
from samm.runs import run_study

study = load_study(Path(__file__).with_name("desktop-mm.toml"))
print(f"{study.name}: unit {study.unit}")

ev = evaluate(study.mechanism, study.workspace)
print(f"default design: {len(ev.workspaces)} workspace(s), largest"
      f" {ev.workspaces.area[0]:.0f} {study.unit}²")

out = Path(sys.argv[1] if len(sys.argv) > 1 else "runs/desktop-mm")
result = run_study(study, out, progress=False)
counts = result.summary.counts  # a samm.io.summary.RunSummary: summary.json, typed
print(f"{counts.designs} designs -> {counts.workspaces} workspaces ->"
      f" {counts.post_threshold} after thresholds -> {counts.pareto} Pareto-optimal ->"
      f" {counts.smart} kept")
for row in result.summary.smart[:5]:
    print(f"  rank {row['rank']}: design {row['design_id']}, area {row['final_area']:.0f}"
          f" {study.unit}², score {row['score']:.3f}")
