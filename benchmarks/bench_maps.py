"""Benchmark: one design's phi-range map and its segmentation + characterization.

Targets (issue: maps and workspaces): the map at h_step 0.30 (147 x 147 handle points x 91
orientations) in <= 5 ms after compilation, with the NumPy reference's time in the same run;
segmentation + characterization of that map in <= 2 ms. Then the same map with the extra
``conditioning`` layer (1/kappa at the usable locations only; no target: it is asked for) and its
per-workspace summaries, each beside its NumPy reference. Last, issue 18: one design's map of
the 3-RRR and the 3-PRR (their presets) at the 3-RPR's grid -- the same number of handle points
and of orientations -- beside the 3-RPR's time, with the ratio (target <= 2x), and the same
ratio per usable location: a usable location costs every orientation, a rejected one a few
checks, so a design whose workspace covers more of its grid costs more per design (the
3-RRR presets' cover 4-5x the 3-RPR design's share) at the same cost per location.

Run: ``python benchmarks/bench_maps.py``.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from _common import best_of, machine, verdict
from samm.maps import _phi_range_map_reference, phi_range_map
from samm.study import load_study
from samm.workspaces import characterize, label


def main() -> int:
    study = load_study(overrides=["mechanism.base_q=[2.2,0]", "mechanism.base_r=[2.2,2.2]"])
    mech, w = study.mechanism, study.workspace
    kw = {"step": 0.30, "phi_min": w.phi_min, "phi_max": w.phi_max, "phi_step": w.phi_step,
          "threshold": w.threshold}
    print(f"machine: {machine()}")
    print("design: harris2010 with Q = (2.2, 0), R = (2.2, 2.2); step 0.30; 91 orientations")

    t0 = time.perf_counter()
    m = phi_range_map(mech, **kw)
    first = time.perf_counter() - t0
    t_map = best_of(lambda: phi_range_map(mech, **kw), 20)
    t_ref = best_of(lambda: _phi_range_map_reference(mech, **kw), 1)
    ref = _phi_range_map_reference(mech, **kw)
    same = np.array_equal(m.values != 0, ref.values != 0) and np.allclose(
        m.values, ref.values, rtol=1e-12, atol=1e-12)
    print(f"grid {m.values.shape[1]} x {m.values.shape[0]} x {m.phis.size} phi,"
          f" {np.count_nonzero(m.values)} usable points; kernel == reference: {same}")
    print(f"  first call (compilation or cache load): {first * 1e3:9.1f} ms")
    print(f"  phi-range map, Numba     : {t_map * 1e3:9.2f} ms   target <= 5 ms"
          f"  {verdict(t_map, 5e-3)}")
    print(f"  phi-range map, NumPy ref : {t_ref * 1e3:9.1f} ms   ratio ref/kernel"
          f" {t_ref / t_map:8.0f}x")

    characterize(m.values, step=m.step, origin=m.origin)

    def seg():
        labels, signs = label(m.values)
        return characterize(m.values, labels, signs, step=m.step, origin=m.origin)

    t_seg = best_of(seg, 50)
    ws = seg()
    print(f"  segmentation + characterization ({len(ws)} workspaces):"
          f" {t_seg * 1e3:7.3f} ms   target <= 2 ms  {verdict(t_seg, 2e-3)}")
    from samm.workspaces import _characterize_reference

    t_seg_ref = best_of(lambda: _characterize_reference(m.values, step=m.step,
                                                        origin=m.origin), 3)
    print(f"  segmentation + characterization, SciPy ref: {t_seg_ref * 1e3:7.2f} ms"
          f"   ratio {t_seg_ref / t_seg:6.1f}x")

    # ---- an extra layer: conditioning (1/kappa), at the usable locations only --------------
    from samm.workspaces.layers import _characterize_layers_reference, characterize_layers

    lkw = {**kw, "layers": ["conditioning"]}
    ml = phi_range_map(mech, **lkw)
    t_lay = best_of(lambda: phi_range_map(mech, **lkw), 10)
    t_lay_ref = best_of(lambda: _phi_range_map_reference(mech, **lkw), 1)
    ref_l = _phi_range_map_reference(mech, **lkw)
    c, rc = ml.layer("conditioning"), ref_l.layer("conditioning")
    ok = ~np.isnan(c)
    same_l = (np.array_equal(ml.values, m.values) and np.array_equal(ok, ~np.isnan(rc))
              and np.allclose(c[ok], rc[ok], rtol=1e-10, atol=0))
    extra_ms = (t_lay - t_map) * 1e3
    print(f"  phi-range map + conditioning layer: {t_lay * 1e3:7.2f} ms (+{extra_ms:.2f}"
          f" ms for {int(ok.sum())} usable points x {m.phis.size} phi); NumPy ref"
          f" {t_lay_ref * 1e3:.1f} ms, ratio {t_lay_ref / t_lay:5.0f}x; kernel == reference:"
          f" {same_l}")
    labels, signs = label(m.values)
    ws = characterize(m.values, labels, signs, step=m.step, origin=m.origin)
    t_sum = best_of(lambda: characterize_layers(ml.layers, labels, ws), 50)
    t_sum_ref = best_of(lambda: _characterize_layers_reference(ml.layers, labels, ws), 3)
    print(f"  per-workspace layer summaries (min, mean): {t_sum * 1e3:7.3f} ms; NumPy ref"
          f" {t_sum_ref * 1e3:.2f} ms, ratio {t_sum_ref / t_sum:5.1f}x")
    ok_planar3 = _planar3_beside_the_rpr3(m, t_map)
    return 0 if same and same_l and ok_planar3 else 1


def _planar3_beside_the_rpr3(m_rpr, t_rpr) -> bool:
    """Issue 18: each 3-RRR / 3-PRR preset's map on a grid of as many handle points and
    orientations as the 3-RPR's map ``m_rpr`` (its square spanning the design's reach, its 91
    orientations spread over the preset's own 30-degree range), timed beside ``t_rpr``."""
    ny, nx = m_rpr.values.shape
    n_phi = m_rpr.phis.size
    n_rpr = np.count_nonzero(m_rpr.values)
    print(f"3-RRR and 3-PRR at the 3-RPR's grid ({nx} x {ny} handle points x {n_phi} phi;"
          f" 3-RPR {t_rpr * 1e3:.2f} ms, {n_rpr} usable points,"
          f" {t_rpr / n_rpr * 1e6:.3f} us per usable point):")
    ok = True
    for preset in ("rrr3-demo", "kotlarski2012-3rrr", "prr3-demo"):
        study = load_study(preset=preset)
        mech, w = study.mechanism, study.workspace
        phi_step = (w.phi_max - w.phi_min) / (n_phi - 1)
        pkw = {"step": 2 * mech.grid_half_width() / (nx - 1), "phi_min": w.phi_min,
               "phi_max": w.phi_max, "phi_step": phi_step, "threshold": w.threshold}
        mp = phi_range_map(mech, **pkw)  # compile / load
        t = best_of(lambda: phi_range_map(mech, **pkw), 20)  # noqa: B023
        ratio = t / t_rpr
        usable = np.count_nonzero(mp.values)
        per_point = (t / max(usable, 1)) / (t_rpr / n_rpr)
        name = {"rrr3": "3-RRR", "prr3": "3-PRR"}[mech.type]
        print(f"  {name} {preset:20s}: {t * 1e3:8.2f} ms  ({mp.values.shape[1]} x"
              f" {mp.values.shape[0]} x {mp.phis.size}, {usable} usable"
              f" points)  ratio to the 3-RPR {ratio:5.2f}x   target <= 2x  {verdict(ratio, 2.0)}")
        print(f"  {'':26s}  per usable point {t / max(usable, 1) * 1e6:.3f} us: ratio"
              f" {per_point:5.2f}x")
        ok &= ratio <= 2.0
    return ok


if __name__ == "__main__":
    sys.exit(main())
