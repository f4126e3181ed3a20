"""Benchmark: a study 20x larger than harris2010 on 1 and 2 local Dask workers vs in-process.

The larger study refines the thesis's design steps (Q step 1.1 -> 0.55, R step 2.2 -> 0.7:
about 20 x 6,657 designs) at the thesis's sweep step. Prints wall times, speed-ups and
efficiency. Run: ``python benchmarks/bench_cluster.py [--quick]``.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import pyarrow.parquet as pq

from _common import machine
from samm.designs import design_space
from samm.study import load_study
from samm.sweep import run_sweep


def main() -> int:
    quick = "--quick" in sys.argv
    steps = ["design.q_step=1.1", "design.r_step=2.2"] if quick else \
        ["design.q_step=0.55", "design.r_step=0.7"]
    study = load_study(overrides=steps)
    n = len(design_space(study))
    base = len(design_space(load_study()))
    print(f"machine: {machine()}")
    print(f"study: harris2010 with {', '.join(steps)}: {n} designs ({n / base:.1f} x harris2010),"
          f" handle step {study.workspace.h_step:.4f}")
    results = {}
    tables = {}
    with tempfile.TemporaryDirectory() as tmp:
        run_sweep(study, Path(tmp) / "warm", chunk_size=4096, progress=False)  # compile
        for label, kw in (("in-process (2 threads)", {}), ("dask, 1 worker", {"workers": 1}),
                          ("dask, 2 workers", {"workers": 2})):
            out = Path(tmp) / label.replace(" ", "_").replace(",", "")
            t = time.perf_counter()
            r = run_sweep(study, out, chunk_size=4096, progress=False, **kw)
            results[label] = (time.perf_counter() - t, r.timings["sweep_s"])
            tables[label] = pq.read_table(r.candidates)
    ref = tables["in-process (2 threads)"]
    same = all(t.equals(ref) for t in tables.values())
    print(f"{'run':<26}{'wall s':>9}{'sweep s':>9}{'designs/s':>11}")
    for label, (wall, sweep) in results.items():
        print(f"{label:<26}{wall:9.2f}{sweep:9.2f}{n / sweep:11.0f}")
    one = results["dask, 1 worker"][1]
    two = results["dask, 2 workers"][1]
    inproc = results["in-process (2 threads)"][1]
    print(f"speed-up 2 vs 1 worker: {one / two:.2f}x (parallel efficiency {one / two / 2:.0%})")
    print(f"dask 2 workers vs in-process: {inproc / two:.2f}x"
          " (start-up of the cluster and the workers' cache loads are in the wall column)")
    print(f"identical candidate tables: {same}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
