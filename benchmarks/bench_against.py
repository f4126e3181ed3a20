"""Benchmark: the sweep of this tree against another revision, on the same machine, in one run.

A refactoring must not slow the sweep down (target: within 5 % of the revision before it). This
script extracts ``REV`` (``git archive``, into a temporary directory; the repository is not
touched) and times the same study in both trees, alternating the two (so a change of the
machine's load hits both alike), each in a fresh child process with ``PYTHONPATH`` pointing at
its tree's ``src``:

* ``run_sweep`` of harris2010 at the final handle step (0.30), into a fresh directory each time,
  after a warm-up run (compilation or cache loading excluded): the wall time and the run's own
  ``timings.sweep_s``;
* the number of candidate workspaces, which must agree.

It prints the best time of each tree over the rounds and their ratio (this tree / REV). It is a
report, not a test: the exit code is 0 whatever the ratio, 1 when the two trees disagree on the
candidates.

With ``--preset NAME`` the study is that preset's (the default overrides then none).

Run: ``python benchmarks/bench_against.py REV [--rounds N] [--preset NAME]
[--set section.key=VALUE ...]``.
"""

from __future__ import annotations

import argparse
import io
import json
import os
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

from _common import machine

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_OVERRIDES = ["workspace.h_step=0.3"]
TARGET_RATIO = 1.05

CHILD = r"""
import json, sys, tempfile, time
try:
    from samm.study import load_study
except ImportError:  # a revision before samm.study
    from samm.config import load_study  # 0.1.0's path
from samm.sweep import run_sweep
preset = sys.argv[3] or None
study = (load_study(preset=preset, overrides=json.loads(sys.argv[1])) if preset
         else load_study(overrides=json.loads(sys.argv[1])))
repeats = int(sys.argv[2])
with tempfile.TemporaryDirectory() as d:
    run_sweep(study, d + "/warm", progress=False)  # compile or load the cache
    walls, sweeps, n = [], [], None
    for i in range(repeats):
        t = time.perf_counter()
        r = run_sweep(study, f"{d}/run{i}", progress=False)
        walls.append(time.perf_counter() - t)
        sweeps.append(r.timings["sweep_s"])
        n = r.n_workspaces
print(json.dumps({"wall": walls, "sweep_s": sweeps, "n_workspaces": n}))
"""


def extract(rev: str, into: Path) -> Path:
    """The ``src`` tree of revision ``rev`` under ``into``."""
    data = subprocess.run(["git", "-C", str(ROOT), "archive", "--format=tar", rev, "src"],
                          check=True, capture_output=True).stdout
    with tarfile.open(fileobj=io.BytesIO(data)) as tar:
        tar.extractall(into, filter="data")
    return into / "src"


def measure(src: Path, overrides: list[str], repeats: int, preset: str | None = None) -> dict:
    env = dict(os.environ, PYTHONPATH=str(src))
    out = subprocess.run([sys.executable, "-c", CHILD, json.dumps(overrides), str(repeats),
                          preset or ""],
                         check=True, capture_output=True, text=True, env=env, cwd=src.parent)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("rev", help="the revision to compare with, e.g. HEAD~1 or a commit hash")
    p.add_argument("--rounds", type=int, default=4, help="alternating rounds (default 4)")
    p.add_argument("--repeats", type=int, default=3, help="timed sweeps per round (default 3)")
    p.add_argument("--set", dest="overrides", action="append", default=None,
                   metavar="SECTION.KEY=VALUE", help="study overrides (default: h_step=0.3)")
    p.add_argument("--preset", metavar="NAME", help="a built-in study instead of harris2010")
    args = p.parse_args()
    overrides = args.overrides or ([] if args.preset else DEFAULT_OVERRIDES)
    print(f"machine: {machine()}")
    print(f"study: {args.preset or 'harris2010'} with {overrides};"
          f" {args.rounds} rounds x {args.repeats} sweeps")
    with tempfile.TemporaryDirectory(prefix="samm-bench-rev-") as tmp:
        trees = {"this tree": ROOT / "src", args.rev: extract(args.rev, Path(tmp))}
        results: dict[str, dict[str, list]] = {k: {"wall": [], "sweep_s": []} for k in trees}
        counts = {}
        for _ in range(args.rounds):
            for name, src in trees.items():
                r = measure(src, overrides, args.repeats, args.preset)
                results[name]["wall"] += r["wall"]
                results[name]["sweep_s"] += r["sweep_s"]
                counts[name] = r["n_workspaces"]
    for name in trees:
        w, s = min(results[name]["wall"]), min(results[name]["sweep_s"])
        print(f"{name:>12}: wall best {w:.3f} s, sweep_s best {s:.3f} s,"
              f" {counts[name]} workspaces")
    this, other = (min(results[k]["wall"]) for k in trees)
    ratio = this / other
    verdict = "PASS" if ratio <= TARGET_RATIO else "MISS"
    print(f"ratio this tree / {args.rev} (wall, best): {ratio:.3f}"
          f"  target <= {TARGET_RATIO}  {verdict}")
    this_s, other_s = (min(results[k]["sweep_s"]) for k in trees)
    print(f"ratio this tree / {args.rev} (sweep_s, best): {this_s / other_s:.3f}")
    if len(set(counts.values())) != 1:
        print(f"ERROR: the trees disagree on the candidates: {counts}")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
