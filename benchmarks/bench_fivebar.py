"""Benchmark: the five-bar pantograph (issue: the five-bar pantograph).

Targets: one design's map at a 150 x 150 handle grid <= 1 ms after compilation; forward
kinematics <= 2 us per call batched; a 10,000-design sweep <= 2 s; each beside its NumPy
reference (the ratio printed). The design is the preset ``haply-2diy``'s.

Run: ``python benchmarks/bench_fivebar.py``.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from _common import best_of, machine, verdict
from samm.config import load_study
from samm.designs import design_space
from samm.maps import _phi_range_map_reference, phi_range_map
from samm.mechanisms.fivebar import forward_kinematics
from samm.sweep import sweep_designs


def main() -> int:
    study = load_study(preset="haply-2diy")
    bar, w = study.mechanism, study.workspace
    step = 2 * bar.grid_half_width() / 149.0  # 150 x 150 handle points
    kw = {"step": step, "phi_min": 0.0, "phi_max": 0.0, "phi_step": 1.0,
          "threshold": w.threshold}
    print(f"machine: {machine()}")
    print(f"design: haply-2diy ({bar.describe('m')})")
    ok = True

    t0 = time.perf_counter()
    m = phi_range_map(bar, **kw)
    first = time.perf_counter() - t0
    t_map = best_of(lambda: phi_range_map(bar, **kw), 50)
    t_ref = best_of(lambda: _phi_range_map_reference(bar, **kw), 3)
    print(f"map {m.values.shape[1]} x {m.values.shape[0]}, {np.count_nonzero(m.values)} usable;"
          f" first call {first * 1e3:.1f} ms")
    print(f"  map, Numba     : {t_map * 1e3:8.3f} ms   target <= 1 ms  {verdict(t_map, 1e-3)}")
    print(f"  map, NumPy ref : {t_ref * 1e3:8.3f} ms   ratio ref/kernel {t_ref / t_map:6.0f}x")
    ok &= t_map <= 1e-3

    rng = np.random.default_rng(0)
    q = rng.uniform(0.0, np.pi, (100_000, 2))
    t_fk = best_of(lambda: forward_kinematics(bar, q), 5) / len(q)
    one = q[:2000]
    t_one = best_of(lambda: [bar.fk(v) for v in one], 1) / len(one)
    print(f"  FK batched (both modes, NumPy): {t_fk * 1e6:8.3f} us/call   target <= 2 us"
          f"  {verdict(t_fk, 2e-6)}")
    print(f"  FK one call (FiveBar.fk)      : {t_one * 1e6:8.1f} us/call   ratio"
          f" {t_one / t_fk:5.0f}x")
    ok &= t_fk <= 2e-6

    vary = ("design.vary={d={start=0.0,stop=0.045,step=0.005},"
            "l1={start=0.04,stop=0.058,step=0.002},L1={start=0.06,stop=0.078,step=0.002},"
            "L2={start=0.06,stop=0.078,step=0.002}}")
    sweep_study = load_study(preset="haply-2diy", overrides=[vary])
    space = design_space(sweep_study)
    sweep_designs(space, 0, 10, sweep_study.workspace)  # compile / load
    t = time.perf_counter()
    rows = sweep_designs(space, 0, len(space), sweep_study.workspace)
    t_sweep = time.perf_counter() - t
    print(f"  sweep of {len(space)} designs ({len(rows['design_id'])} workspaces, step"
          f" {sweep_study.workspace.h_step} m): {t_sweep:.3f} s   target <= 2 s"
          f"  {verdict(t_sweep, 2.0)}")
    ok &= t_sweep <= 2.0
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
