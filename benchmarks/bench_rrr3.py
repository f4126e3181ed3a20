"""Benchmark: the 3-RRR and the 3-PRR (issue 18) beside the 3-RPR.

Targets: one design's map within 2x of the 3-RPR's at the same grid (the same number of handle
points and of orientations); forward kinematics <= 20 us per call batched (every assembly
mode), beside the plain NumPy reference (``_forward_kinematics_reference``); a thesis-sized
sweep (about 6,700 designs at h_step 0.30) <= 2 s per mechanism, beside
the thesis's 3-RPR sweep at 0.30. The 3-RRR is the preset
``rrr3-demo``'s design, the 3-RPR ``harris2010``'s; each figure is printed beside its
reference (the 3-RPR's, or the NumPy reference's).

Run: ``python benchmarks/bench_rrr3.py [--quick]`` (``--quick``: 1,000-design sweeps at 0.6).
"""

from __future__ import annotations

import sys
import time

import numpy as np

from _common import best_of, machine, verdict
from samm.designs import design_space
from samm.maps import _phi_range_map_reference, phi_range_map
from samm.mechanisms.prr3 import _forward_kinematics_reference as fk_prr3_reference
from samm.mechanisms.prr3 import forward_kinematics_batch as fk_prr3
from samm.mechanisms.prr3 import inverse_kinematics as ik_prr3
from samm.mechanisms.rpr3 import forward_kinematics_batch as fk_rpr3
from samm.mechanisms.rpr3 import inverse_kinematics as ik_rpr3
from samm.mechanisms.rrr3 import _forward_kinematics_reference as fk_rrr3_reference
from samm.mechanisms.rrr3 import forward_kinematics_batch as fk_rrr3
from samm.mechanisms.rrr3 import inverse_kinematics as ik_rrr3
from samm.study import load_study
from samm.sweep import sweep_designs


def _map_kw(mech, w, n_grid, n_phi, layers=()):
    return {"step": 2 * mech.grid_half_width() / (n_grid - 1), "phi_min": w.phi_min,
            "phi_max": w.phi_min + (n_phi - 1) * w.phi_step, "phi_step": w.phi_step,
            "threshold": w.threshold, "layers": layers}


def main(argv) -> int:
    quick = "--quick" in argv
    rrr = load_study(preset="rrr3-demo")
    rpr = load_study(preset="harris2010")
    prr = load_study(preset="prr3-demo")
    print(f"machine: {machine()}")
    print(f"3-RRR: rrr3-demo ({rrr.mechanism.describe('in')})")
    print(f"3-RPR: harris2010 ({rpr.mechanism.describe('in')})")
    ok = True

    n_grid, n_phi = 150, 31
    print(f"one design's map, {n_grid} x {n_grid} handle points x {n_phi} orientations:")
    times = {}
    for name, study in (("3-RPR", rpr), ("3-RRR", rrr), ("3-PRR", prr)):
        for layers in ((), ("dexterity",)):
            kw = _map_kw(study.mechanism, study.workspace, n_grid, n_phi, layers)
            m = phi_range_map(study.mechanism, **kw)  # compile / load
            t = best_of(lambda: phi_range_map(study.mechanism, **kw), 20)  # noqa: B023
            times[name, layers] = t
            label = "det J" if not layers else "det J + dexterity"
            nu = max(1, np.count_nonzero(m.values))
            print(f"  {name} {label:18s}: {t * 1e3:8.3f} ms  ({nu} usable locations,"
                  f" {t / nu * 1e6:.3f} us per usable location)")
    ratio = times["3-RRR", ()] / times["3-RPR", ()]
    print(f"  ratio 3-RRR / 3-RPR (det J): {ratio:5.2f}x   target <= 2x  {verdict(ratio, 2.0)}")
    ok &= ratio <= 2.0
    ratio_p = times["3-PRR", ()] / times["3-RPR", ()]
    print(f"  ratio 3-PRR / 3-RPR (det J): {ratio_p:5.2f}x   target <= 2x  {verdict(ratio_p, 2.0)}")
    ok &= ratio_p <= 2.0
    small = _map_kw(rrr.mechanism, rrr.workspace, 40, 11)
    t_fast = best_of(lambda: phi_range_map(rrr.mechanism, **small), 20)
    t_ref = best_of(lambda: _phi_range_map_reference(rrr.mechanism, **small), 2)
    print(f"  3-RRR at 40 x 40 x 11: kernel {t_fast * 1e3:.3f} ms, NumPy reference"
          f" {t_ref * 1e3:.1f} ms (ratio {t_ref / t_fast:.0f}x)")

    rng = np.random.default_rng(0)
    n = 20_000
    poses = np.column_stack([rng.uniform(-1.0, 1.0, n), rng.uniform(-1.0, 1.0, n),
                             rng.uniform(-0.3, 0.3, n)])
    q = ik_rrr3(rrr.mechanism, poses)
    q = q[np.all(np.isfinite(q), axis=1)]
    fk_rrr3(rrr.mechanism, q[:10])
    t_fk = best_of(lambda: fk_rrr3(rrr.mechanism, q), 3) / len(q)
    d = ik_rpr3(rpr.mechanism, poses + np.array([3.0, 3.0, 0.5]))
    fk_rpr3(rpr.mechanism, d[:10])
    t_fk_rpr = best_of(lambda: fk_rpr3(rpr.mechanism, d), 3) / len(d)
    count = np.bincount(fk_rrr3(rrr.mechanism, q).count, minlength=7)
    print(f"FK batched, every assembly mode ({len(q)} motor-angle triples, modes found"
          f" {dict(enumerate(count.tolist()))}):")
    t_ref = best_of(lambda: [fk_rrr3_reference(rrr.mechanism, qi) for qi in q[:200]], 2) / 200
    print(f"  3-RRR: {t_fk * 1e6:7.2f} us/call   target <= 20 us  {verdict(t_fk, 20e-6)};"
          f" NumPy reference {t_ref * 1e6:.0f} us/call (ratio {t_ref / t_fk:.0f}x)")
    print(f"  3-RPR: {t_fk_rpr * 1e6:7.2f} us/call   ratio 3-RRR / 3-RPR {t_fk / t_fk_rpr:.2f}x")
    ok &= t_fk <= 20e-6
    rho = ik_prr3(prr.mechanism, poses)
    rho = rho[np.all(np.isfinite(rho), axis=1)]
    fk_prr3(prr.mechanism, rho[:10])
    t_fk_prr = best_of(lambda: fk_prr3(prr.mechanism, rho), 3) / len(rho)
    t_ref_p = best_of(lambda: [fk_prr3_reference(prr.mechanism, r) for r in rho[:200]], 2) / 200
    print(f"  3-PRR: {t_fk_prr * 1e6:7.2f} us/call   target <= 20 us  {verdict(t_fk_prr, 20e-6)};"
          f" NumPy reference {t_ref_p * 1e6:.0f} us/call (ratio {t_ref_p / t_fk_prr:.0f}x)")
    ok &= t_fk_prr <= 20e-6

    # thesis-sized sweeps (about 6,700 designs) at h_step 0.30, each mechanism at its preset's
    # scale, the 3-RPR's (the thesis's 6,657 designs at 0.30) for reference
    sweeps = {"3-RRR": ("rrr3-demo", "base_radius={start=4.0,stop=8.0,step=0.25},"
                                     "l1={start=2.0,stop=6.0,step=0.25},"
                                     "l2={start=2.5,stop=8.0,step=0.25}"),
              "3-PRR": ("prr3-demo", "base_radius={start=4.0,stop=7.0,step=0.25},"
                                     "l={start=4.0,stop=8.0,step=0.25},"
                                     "rail_angle={start=60.0,stop=120.0,step=2.0}")}
    h = "workspace.h_step=0.6" if quick else "workspace.h_step=0.30"
    t_sweep = {}
    for name, (preset, vary) in sweeps.items():
        sweep_study = load_study(preset=preset, overrides=[f"design.vary={{{vary}}}", h])
        space = design_space(sweep_study)
        n = 1000 if quick else len(space)
        sweep_designs(space, 0, 10, sweep_study.workspace)  # compile / load
        t = time.perf_counter()
        rows = sweep_designs(space, 0, n, sweep_study.workspace)
        t_sweep[name] = time.perf_counter() - t
        w = sweep_study.workspace
        n_or = round((w.phi_max - w.phi_min) / w.phi_step) + 1
        print(f"sweep of {n} {name} designs ({len(rows['design_id'])} workspaces, step"
              f" {w.h_step} in, {n_or} orientations): {t_sweep[name]:.3f} s"
              f"   target <= 2 s  {verdict(t_sweep[name], 2.0)}")
        ok &= t_sweep[name] <= 2.0 or quick
    rpr_study = load_study(overrides=[h])
    rpr_space = design_space(rpr_study)
    n = 1000 if quick else len(rpr_space)
    sweep_designs(rpr_space, 0, 10, rpr_study.workspace)
    t = time.perf_counter()
    sweep_designs(rpr_space, 0, n, rpr_study.workspace)
    t_rpr = time.perf_counter() - t
    print(f"sweep of {n} of the thesis's 3-RPR designs (step {rpr_study.workspace.h_step} in,"
          f" 91 orientations), for reference: {t_rpr:.3f} s; ratios 3-RRR"
          f" {t_sweep['3-RRR'] / t_rpr:.2f}x, 3-PRR {t_sweep['3-PRR'] / t_rpr:.2f}x")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
