"""Benchmark: the haptic layers (issue 28: ``resolution``, ``force_resolution``, ``inertia``).

Target: a sweep with the three layers together <= 2x the same sweep without them, on
harris2010 at the 0.30 step (workspace.h_step = 0.3), in one run (interleaved runs on the same
machine, best of each, wall and CPU time), its other columns identical to the plain sweep's.
The layers are their own pass after the sweep's kernels (samm.workspaces.haptic: the designs
mapped again, labelled, the figures at every usable pose); the pass's own time is printed too.
The layers' inputs are illustrative (encoders of 4000 counts, a rotor of 1e-4 kg in², links of
0.01 kg/in, a 0.05 kg handle, 0.03 N in/A with a 1 mA step): the cost does not depend on them.

Run: ``python benchmarks/bench_haptics.py [--quick] [--rounds N]`` (--quick: a coarser grid).
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from _common import machine, verdict
from samm.designs import design_space
from samm.study import load_study
from samm.sweep import sweep_designs
from samm.sweep.engine import count_evaluations

SWEEP_RATIO_TARGET = 2.0
HAPTIC = ["actuators.encoder_cpr=4000", "actuators.rotor_inertia=1e-4",
          "actuators.torque_constant=0.03", "actuators.current_step=0.001",
          "links.mass_per_length=0.01", "links.handle_mass=0.05",
          'workspace.layers=["resolution", "force_resolution", "inertia"]']


def _timed(fn):
    """(wall, CPU seconds of this process) of one call."""
    w, c = time.perf_counter(), time.process_time()
    fn()
    return time.perf_counter() - w, time.process_time() - c


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a coarser sweep grid")
    parser.add_argument("--rounds", type=int, default=3, help="interleaved rounds (default 3)")
    args = parser.parse_args()
    print(f"machine: {machine()}")
    step = 0.6 if args.quick else 0.30
    base = [f"workspace.h_step={step}"]
    plain = load_study(overrides=base)
    haptic = load_study(overrides=[*base, *HAPTIC])
    space = design_space(plain)
    n = len(space)
    for st in (plain, haptic):  # compile (or load) every kernel first
        sweep_designs(space, 0, 2, st.workspace)
    best = {"plain": (np.inf, np.inf), "haptic": (np.inf, np.inf)}
    for _ in range(args.rounds):  # interleaved, on the same (noisy) machine
        for key, st in (("plain", plain), ("haptic", haptic)):
            w, c = _timed(lambda st=st: sweep_designs(space, 0, n, st.workspace))
            best[key] = (min(best[key][0], w), min(best[key][1], c))
    rows_plain = sweep_designs(space, 0, n, plain.workspace)
    rows_all = sweep_designs(space, 0, n, haptic.workspace)
    same = all(np.array_equal(rows_all[k], v) for k, v in rows_plain.items())
    ratio = best["haptic"][0] / best["plain"][0]
    cpu_ratio = best["haptic"][1] / best["plain"][1]
    counts = count_evaluations(space, 0, n, plain.workspace)
    print(f"sweep of {n} designs at h_step {step} ({counts['usable']} usable locations x"
          f" {counts['orientations']} orientations = {counts['unavoidable']} poses):")
    print(f"  plain {best['plain'][0]:.3f} s wall ({best['plain'][1]:.3f} s CPU) -> with the"
          f" three haptic layers {best['haptic'][0]:.3f} s wall ({best['haptic'][1]:.3f} s CPU):"
          f" {ratio:.2f}x wall, {cpu_ratio:.2f}x CPU   target <= {SWEEP_RATIO_TARGET}x"
          f"  {verdict(ratio, SWEEP_RATIO_TARGET)}; other columns identical: {same}")
    per_pose = (best["haptic"][1] - best["plain"][1]) / max(1, counts["unavoidable"])
    print(f"  the pass: {best['haptic'][0] - best['plain'][0]:.3f} s wall,"
          f" {per_pose * 1e9:.1f} ns CPU per usable pose (re-mapping included)")
    for col in ("resolution_max", "force_resolution_max", "inertia_min", "inertia_max",
                "inertia_ratio_max"):
        v = rows_all[col]
        print(f"  {col:21s} over the workspaces: {np.nanmin(v):.4g} .. {np.nanmax(v):.4g}")
    if not same:
        print("CORRECTNESS FAILURE: the layered sweep's other columns differ from the plain's")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
