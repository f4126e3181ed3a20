"""Benchmark: the haptic map layers (issue 28: ``resolution``, ``force_resolution``, ``inertia``).

Target: a sweep with the three layers together <= 2x the same sweep without them, on
harris2010 at the 0.30 step (workspace.h_step = 0.3), in one run (interleaved runs on the same
machine, best of each), its other columns identical to the plain sweep's. The layers' inputs are
illustrative (encoders of 4000 counts, a rotor of 1e-4 kg in², links of 0.01 kg/in, a 0.05 kg
handle, 0.03 N in/A with a 1 mA step): the cost does not depend on them.

Run: ``python benchmarks/bench_haptics.py [--quick]`` (--quick: a coarser sweep grid).
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from _common import best_of, machine, verdict
from samm.designs import design_space
from samm.study import load_study
from samm.sweep import sweep_designs

SWEEP_RATIO_TARGET = 2.0
HAPTIC = ["actuators.encoder_cpr=4000", "actuators.rotor_inertia=1e-4",
          "actuators.torque_constant=0.03", "actuators.current_step=0.001",
          "links.mass_per_length=0.01", "links.handle_mass=0.05"]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a coarser sweep grid")
    args = parser.parse_args()
    print(f"machine: {machine()}")
    step = 0.6 if args.quick else 0.30
    base = [f"workspace.h_step={step}"]
    plain = load_study(overrides=base)
    studies = {"plain": plain}
    for name in ("resolution", "force_resolution", "inertia"):
        studies[name] = load_study(overrides=[*base, *HAPTIC, f'workspace.layers=["{name}"]'])
    studies["all three"] = load_study(overrides=[
        *base, *HAPTIC, 'workspace.layers=["resolution", "force_resolution", "inertia"]'])
    space = design_space(plain)
    n = len(space)
    for st in studies.values():  # compile (or load) every kernel first
        sweep_designs(space, 0, 1, st.workspace)
    best = dict.fromkeys(studies, float("inf"))
    for _ in range(3):  # interleaved, on the same (noisy) machine
        for key, st in studies.items():
            best[key] = min(best[key], best_of(lambda st=st: sweep_designs(space, 0, n,
                                                                           st.workspace), 1))
    rows_plain = sweep_designs(space, 0, n, plain.workspace)
    rows_all = sweep_designs(space, 0, n, studies["all three"].workspace)
    same = all(np.array_equal(rows_all[k], v) for k, v in rows_plain.items())
    ratio = best["all three"] / best["plain"]
    print(f"sweep of {n} designs at h_step {step}: {best['plain']:.3f} s -> "
          f"{best['all three']:.3f} s with the three haptic layers ({ratio:.2f}x)   target <="
          f" {SWEEP_RATIO_TARGET}x  {verdict(ratio, SWEEP_RATIO_TARGET)}; other columns"
          f" identical: {same}")
    for key in ("resolution", "force_resolution", "inertia"):
        print(f"  {key:17s} alone: {best[key]:.3f} s ({best[key] / best['plain']:.2f}x)")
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
