"""Benchmark: buildability (issue 28): the sweep with a ``[build]`` table against the same sweep
without it.

Target: the ``[build]`` sweep (the ``clearance`` layer at every usable pose, plus the pivot
spacing of every design) <= 1.2x the plain sweep (interleaved runs on the same machine, best
of each), its other columns identical to the plain sweep's and its ``clearance_min`` identical,
bit for bit, to the brute-force reference (``flags`` bit 4: every link pair measured at every
usable pose, no bound; the pruned sweep measures a pair only where a bound does not prove it
farther than the workspace's least distance so far).

Run: ``python benchmarks/bench_build.py [--quick]``: the thesis's study (preset harris2010, no
``[build]``) at the 0.30 step, and the same with ``[build]`` joint_diameter = 0.87 in and
link_width = 0.5 in (harris2010-refined's); --quick: at the thesis's 1.76 step.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from _common import best_of, machine, verdict
from samm.designs import design_space
from samm.designs.buildability import CLEARANCE_COLUMN, pivot_spacing
from samm.study import load_study
from samm.sweep import sweep_designs

RATIO_TARGET = 1.2
BUILD = ["build.joint_diameter=0.87", "build.link_width=0.5"]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    print(f"machine: {machine()}")
    step = [f"workspace.h_step={1.76 if args.quick else 0.3}"]
    plain = load_study(preset="harris2010", overrides=step)
    built = load_study(preset="harris2010", overrides=[*step, *BUILD])
    space = design_space(plain)
    n = len(space)
    sweep_designs(space, 0, 1, plain.workspace)  # compile
    sweep_designs(space, 0, 1, built.workspace)

    def with_build():
        sweep_designs(space, 0, n, built.workspace)
        pivot_spacing(space)

    t_plain = t_build = float("inf")
    for _ in range(3):  # interleaved, on the same (noisy) machine
        t_plain = min(t_plain, best_of(lambda: sweep_designs(space, 0, n, plain.workspace), 3))
        t_build = min(t_build, best_of(with_build, 3))
    a = sweep_designs(space, 0, n, plain.workspace)
    b = sweep_designs(space, 0, n, built.workspace)
    same = all(np.array_equal(a[k], b[k], equal_nan=True) for k in a)
    # the brute-force reference: every link pair measured at every usable pose, no bound
    ref = sweep_designs(space, 0, n, built.workspace, flags=31)
    same_c = np.array_equal(b[CLEARANCE_COLUMN], ref[CLEARANCE_COLUMN])
    c = b[CLEARANCE_COLUMN]
    ratio = t_build / t_plain
    print(f"harris2010, {n} designs, step {plain.workspace.h_step:g}: plain {t_plain:.3f} s,"
          f" with [build] {t_build:.3f} s, ratio {ratio:.2f} (target <= {RATIO_TARGET})"
          f"  {verdict(ratio, RATIO_TARGET)}; other columns identical: {same};"
          f" {CLEARANCE_COLUMN} identical to the unpruned reference: {same_c}"
          f" ({len(c)} workspaces, {np.count_nonzero(c == 0)} at 0,"
          f" {np.count_nonzero(c < 0.5)} below 0.5)")
    return 0 if same and same_c else 1


if __name__ == "__main__":
    sys.exit(main())
