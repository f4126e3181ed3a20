"""Benchmark: the five-bar pantograph (issue: the five-bar pantograph).

Targets: one design's map at a 150 x 150 handle grid <= 1 ms after compilation; forward
kinematics <= 2 us per call batched (the compiled ``fk_modes`` and the tracking FK
``track_sequence``; ``Tracker.update``, one Python call per sample, is printed beside them);
a 10,000-design sweep <= 2 s; each beside its NumPy reference (the ratio printed). The
design is the preset ``haply-2diy``'s.

Run: ``python benchmarks/bench_fivebar.py``.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from _common import best_of, machine, verdict
from samm.designs import design_space
from samm.maps import _phi_range_map_reference, phi_range_map
from samm.mechanisms.fivebar import forward_kinematics, inverse_kinematics
from samm.mechanisms.fivebar.tracking import Tracker, fk_modes, track_reference, track_sequence
from samm.study import load_study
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
    t_ref = best_of(lambda: forward_kinematics(bar, q), 5) / len(q)
    fk_modes(bar, q[:10])  # compile / load
    t_fk = best_of(lambda: fk_modes(bar, q), 5) / len(q)
    print(f"  FK batched, compiled (fk_modes)   : {t_fk * 1e9:8.1f} ns/call   target <= 2 us"
          f"  {verdict(t_fk, 2e-6)}")
    print(f"  FK batched, NumPy ref (both modes): {t_ref * 1e9:8.1f} ns/call   ratio ref/kernel"
          f" {t_ref / t_fk:5.1f}x")
    ok &= t_fk <= 2e-6
    # tracking: a smooth handle path (a haptic loop's samples), solved in sequence
    t = np.linspace(0.0, 2 * np.pi, 100_000)
    path = np.column_stack([0.01 + 0.02 * np.cos(t), 0.09 + 0.015 * np.sin(2 * t)])
    qp = np.ascontiguousarray(inverse_kinematics(bar, path))
    track_sequence(bar, qp[:10], path[0])
    t_seq = best_of(lambda: track_sequence(bar, qp, path[0]), 5) / len(qp)
    t_tref = best_of(lambda: track_reference(bar, qp[:5000], path[0]), 1) / 5000
    tr = Tracker(bar, path[0])
    tr.update(qp[0])
    rows = list(qp[:20_000])

    def loop():
        for v in rows:
            tr.update(v)

    t_upd = best_of(loop, 5) / len(rows)
    print(f"  tracking FK, batched (track_sequence): {t_seq * 1e9:8.1f} ns/sample"
          f"   target <= 2 us  {verdict(t_seq, 2e-6)}")
    print(f"  tracking FK, one call (Tracker.update): {t_upd * 1e9:8.1f} ns/call")
    print(f"  tracking FK, NumPy ref (loop)         : {t_tref * 1e9:8.1f} ns/sample   ratio"
          f" ref/batched {t_tref / t_seq:5.0f}x, ref/update {t_tref / t_upd:5.0f}x")
    ok &= t_seq <= 2e-6
    one = q[:2000]
    t_one = best_of(lambda: [bar.fk(v) for v in one], 1) / len(one)
    print(f"  FK one call (FiveBar.fk, validated, both modes + det J): {t_one * 1e6:8.1f} us/call")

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
