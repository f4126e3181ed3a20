"""Comparison study (issue 18): the three planar 3-DOF parallel mechanisms at the same scale.

The 3-RPR of the thesis (preset ``harris2010``'s design), the 3-RRR (``rrr3-demo``) and the
3-PRR (``prr3-demo``) share the thesis's plate (an equilateral plate of side 2 in, the handle at
its centroid) and one set of workspace rules: the same handle step, the same 30-degree
orientation range, every orientation usable. Each design is mapped with the ``conditioning``
and ``dexterity`` layers (the characteristic length is each mechanism's default, the rms
distance from the handle to the plate joints, 2/sqrt(3) in for all three: the same L), and its
largest workspace is reported side by side: area, the worst 1/kappa over it, and the global
conditioning index (``dexterity_mean``). The designs are the presets' defaults, not each
family's optimum (the presets' own studies find those).

det J has a different dimension per mechanism (3-RPR and 3-PRR: a length; 3-RRR: a length²),
so each threshold T is its preset's; area and the dexterity figures are comparable across them.

The table is :func:`samm.analysis.compare.compare`'s (``samm compare harris2010 rrr3-demo prr3-demo
--set workspace.phi_min=-14.9 --set workspace.phi_max=15.1 --step 0.3`` prints the same);
this script adds the time it took.

Run: ``python benchmarks/compare_planar3.py``.
"""

from __future__ import annotations

import sys
import time

from samm.analysis.compare import compare, resolve_study

PRESETS = {"3-RPR": "harris2010", "3-RRR": "rrr3-demo", "3-PRR": "prr3-demo"}
# one orientation range for all three (the 3-RRR and 3-PRR presets' own; harris2010's is 0-90)
OVERRIDES = ("workspace.phi_min=-14.9", "workspace.phi_max=15.1")


def main() -> int:
    step = 0.3
    print(f"the three planar 3-DOF mechanisms at one scale (inches), handle step {step} in,"
          " orientations -14.9 to 15.1 deg by 1 deg, every one usable")
    t = time.perf_counter()
    cmp = compare([resolve_study(p, OVERRIDES) for p in PRESETS.values()], step=step)
    dt = time.perf_counter() - t
    header = (f"{'mechanism':9s} {'design':52s} {'area in²':>9s} {'1/κ min':>8s}"
              f" {'GCI':>6s} {'T':>7s}")
    print(header)
    print("-" * len(header))
    for name, r in zip(PRESETS, cmp.rows(), strict=True):
        if r["area"] is None:
            print(f"{name:9s} {r['design'][:52]:52s} {'(no workspace)':>9s}")
            continue
        print(f"{name:9s} {r['design'][:52]:52s} {r['area']:9.2f} {r['conditioning_min']:8.3f}"
              f" {r['dexterity_mean']:6.3f} {r['threshold']:g} {r['threshold_unit']}")
    for note in cmp.notes():
        print(f"note: {note}")
    print(f"{dt:.2f} s for the three maps (characteristic length L = "
          f"{cmp.rows()[0]['characteristic_length']:.6g} in for each)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
