"""Benchmark: certified workspaces (issue 34; method.md §3.5).

Target: certifying each of harris2010's kept designs at its final step <= 2 s (the
branch-and-bound over its workspace's region, after the design's final map, which is timed
apart). Both regions are certified, interleaved, best of ``--rounds`` rounds; the status, the
boxes, the undecided fraction and the wall and CPU seconds are printed per design.

Run: ``python benchmarks/bench_certify.py [RUN_DIR]`` (without RUN_DIR, harris2010 is first
optimized into a temporary directory, a few minutes).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from _common import machine, verdict
from samm.certify import certify_workspace
from samm.exports.sheet import design_context
from samm.io.run import FinishedRun

TARGET_S = 2.0


def _run_dir(arg: str | None, tmp: str) -> Path:
    if arg:
        return Path(arg)
    from samm.runs import run_study
    from samm.study import load_study

    out = Path(tmp) / "harris2010"
    t0 = time.perf_counter()
    run_study(load_study(preset="harris2010"), out, progress=False)
    print(f"optimized harris2010 in {time.perf_counter() - t0:.1f} s")
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir", nargs="?", help="a finished harris2010 run (samm optimize)")
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    print(f"machine: {machine()}")
    with tempfile.TemporaryDirectory() as tmp:
        run_dir = _run_dir(args.run_dir, tmp)
        smart = FinishedRun(run_dir).table("smart")
        ids = list(dict.fromkeys(int(d) for d in np.asarray(smart["design_id"])))
        ok = True
        print(f"{len(ids)} kept designs of {run_dir}; target <= {TARGET_S:g} s each")
        print(f"{'design':>7} {'map s':>6} {'region':>6} {'status':>15} {'boxes':>7}"
              f" {'undecided':>10} {'wall s':>7} {'cpu s':>6}  verdict")
        for d in ids:
            t0 = time.perf_counter()
            ctx = design_context(run_dir, d)
            mapped = time.perf_counter() - t0
            best = {}
            for _ in range(args.rounds):
                for region in ("cells", "inner"):
                    w0, c0 = time.perf_counter(), time.process_time()
                    cert = certify_workspace(ctx.mech, ctx.ev, ctx.j, region=region)
                    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
                    if region not in best or wall < best[region][1]:
                        best[region] = (cert, wall, cpu)
            for region, (cert, wall, cpu) in best.items():
                v = verdict(wall, TARGET_S)
                ok &= v == "PASS"
                print(f"{d:>7} {mapped:>6.2f} {region:>6} {cert['status']:>15}"
                      f" {cert['boxes']:>7} {cert['undecided_fraction']:>10.3g} {wall:>7.2f}"
                      f" {cpu:>6.2f}  {v}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
