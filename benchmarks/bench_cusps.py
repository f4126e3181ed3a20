"""Benchmark: cusp check of one design, uniqueness of the kept designs in a study (issue 19).

Targets: the cusp check of one design (``samm.analysis.cusps.cusp_check``: the same-sign test over
10^3 leg-length samples, the aspects grid, the path confirmation) <= 50 ms; checking every kept
design of the harris2010 study (``final_uniqueness``, poses at the sweep's spacing on the final
map) adds <= 20 % to the study's total time. Also printed: the parts of the cusp check, and the
uniqueness of the kept designs at every pose of the final map (stride 1) against the strided
check the study runs, with the ratio.

Run: ``python benchmarks/bench_cusps.py [--quick]`` (--quick: fewer designs).
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
from pathlib import Path

import numpy as np

from _common import best_of, machine, verdict
from samm.analysis.aspects import aspects
from samm.analysis.cusps import cusp_check
from samm.analysis.evaluation import evaluate
from samm.analysis.uniqueness import workspace_uniqueness
from samm.designs import design_space
from samm.runs import run_study, uniqueness_stride
from samm.study import load_study

CUSP_TARGET_S = 0.050
STUDY_OVERHEAD_TARGET = 0.20


def _designs(n: int):
    """The harris2010 default design, then designs of the thesis's space that have a workspace
    (every 97th of the space, in order)."""
    study = load_study()
    space = design_space(study)
    out = [study.mechanism]
    for i in range(0, len(space), 97):
        if len(out) >= n:
            break
        m = space.mechanism(i)
        if len(evaluate(m, study.workspace).workspaces):
            out.append(m)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer designs")
    args = ap.parse_args(argv)
    print(f"machine: {machine()}")

    designs = _designs(4 if args.quick else 12)
    cusp_check(designs[0])  # compile
    times, found = [], 0
    for m in designs:
        t = best_of(lambda m=m: cusp_check(m), repeats=3)
        c = cusp_check(m)
        times.append(t)
        found += c.cuspidal
        print(f"  {m.describe('in'):<48} cusp check {t * 1e3:6.1f} ms  cuspidal {c.cuspidal!s:5}"
              f"  candidates {c.candidates:3d}/{c.samples}  aspects {c.n_aspects}")
    m = designs[0]
    t_asp = best_of(lambda: aspects(m), repeats=3)
    g = np.linspace(m.d_min, m.d_max, 10)
    d = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    d = d[m.assembly_possible(d)]
    t_fk = best_of(lambda: m.fk_batch(d), repeats=3)
    med = float(np.median(times))
    print(f"cusp check per design: median {med * 1e3:.1f} ms, max {max(times) * 1e3:.1f} ms"
          f" over {len(times)} designs ({found} cuspidal); target <= {CUSP_TARGET_S * 1e3:.0f} ms:"
          f" {verdict(med, CUSP_TARGET_S)}")
    print(f"  parts (default design): aspects grid {t_asp * 1e3:.1f} ms, FK of {len(d)}"
          f" assemblable samples of 1000 {t_fk * 1e3:.1f} ms")

    # The study: run it twice (the first compiles and fills the caches), report the second.
    study = load_study()
    with tempfile.TemporaryDirectory() as tmp:
        run_study(study, Path(tmp) / "a", progress=False)
        res = run_study(study, Path(tmp) / "b", progress=False)
    summary = res.summary.to_json()
    tm = summary["timings"]
    overhead = tm["uniqueness_s"] / (tm["total_s"] - tm["uniqueness_s"])
    print(f"harris2010 study: counts {summary['counts']}; total {tm['total_s']:.2f} s, of"
          f" which the uniqueness of the {summary['uniqueness']['checked']} kept designs"
          f" {tm['uniqueness_s']:.2f} s: +{overhead:.1%} on the study without it; target <="
          f" {STUDY_OVERHEAD_TARGET:.0%}: {verdict(overhead, STUDY_OVERHEAD_TARGET)}")
    print(f"  kept designs not uniqueness domains: {summary['uniqueness']['not_domains']}")

    # Full resolution (every pose of the final map) against the study's stride, same designs.
    stride = uniqueness_stride(study)
    full = strided = 0.0
    agree = 0
    space = design_space(study)
    for i in range(len(res.smart["design_id"])):
        ev = evaluate(space.mechanism(int(res.smart["design_id"][i])), study.workspace,
                      step=study.workspace.final_h_step)
        ws = ev.workspaces
        j = np.flatnonzero((ws.centroid_x == res.smart["final_centroid_x"][i])
                           & (ws.centroid_y == res.smart["final_centroid_y"][i]))
        if j.size == 0:
            continue
        lab = [int(ws.label[j[0]])]
        t = best_of(lambda ev=ev, lab=lab: workspace_uniqueness(
            ev.mechanism, ev.map, ev.labels, which=lab, stride=stride), repeats=1)
        strided += t
        if not args.quick:
            u_full = workspace_uniqueness(ev.mechanism, ev.map, ev.labels, which=lab)
            full += best_of(lambda ev=ev, lab=lab: workspace_uniqueness(
                ev.mechanism, ev.map, ev.labels, which=lab), repeats=1)
            agree += bool(u_full.is_domain[0]) == bool(res.smart["final_uniqueness"][i] >= 1)
    if not args.quick:
        print(f"  every pose (stride 1): {full:.2f} s against the study's stride {stride}:"
              f" {strided:.2f} s (x{full / max(strided, 1e-9):.0f}); same verdict for"
              f" {agree} of {len(res.smart['design_id'])} kept designs")
    ok = med <= CUSP_TARGET_S and overhead <= STUDY_OVERHEAD_TARGET and not math.isnan(overhead)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
