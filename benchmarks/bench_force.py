"""Benchmark: the ``force`` map layer (issue 15: isotropic force from the actuator limits).

Targets: the per-pose force kernel <= 100 ns compiled, with the NumPy reference's time per pose
and the ratio (and the batched per-location kernel the maps and the sweep call, ``layer_all``);
a sweep with the force layer <= 1.5x the same sweep without it (interleaved runs on the same
machine, best of each), its det J columns identical to the plain sweep's.

Run: ``python benchmarks/bench_force.py [--quick]`` (--quick: a coarser sweep grid).
"""

from __future__ import annotations

import argparse
import sys

import numba
import numpy as np

from _common import best_of, machine, verdict
from samm.designs import design_space
from samm.maps import layers as registry
from samm.mechanisms import _dispatch
from samm.mechanisms import _layer_ids as ids
from samm.study import load_study
from samm.sweep import sweep_designs

POSE_TARGET_S = 100e-9
SWEEP_RATIO_TARGET = 1.5


@numba.njit(cache=False)
def _layer_loop(kind, layer, params, consts, table, xy, nphi, out):
    for i in range(xy.shape[0]):
        k = i % nphi
        out[i] = _dispatch.layer_point(kind, layer, params, table, consts, k, xy[i, 0],
                                       xy[i, 1], 0.0)


@numba.njit(cache=False)
def _layer_all_loop(kind, layer, params, consts, table, xy, phis, out):
    """layer_all at each location over every phi: what the maps and the sweep call."""
    n = phis.shape[0]
    acc = 0.0
    for i in range(xy.shape[0]):
        _dispatch.layer_all(kind, layer, params, table, consts, n, xy[i, 0], xy[i, 1], phis,
                            out)
        acc += out[n - 1]
    return acc


def per_location(mech, name, xy, phis, limit):
    """Seconds per pose of the batched kernel (one call per location, every phi)."""
    args = np.zeros(ids.N_LAYER_ARGS)
    args[0] = limit if name in ("force", "torque") else 0.0
    consts = np.zeros(ids.N_LAYER_ARGS)
    layer = registry.ALL_LAYERS[name].layer_id
    assert _dispatch.layer_prepare(mech.kernel_id, layer, mech.params, args, consts)
    table = _dispatch.prepare(mech.kernel_id, mech.params, phis)
    out = np.empty(phis.size)
    m = xy.shape[0] // phis.size

    def run():
        _layer_all_loop(mech.kernel_id, layer, mech.params, consts, table, xy[:m], phis, out)

    run()
    return best_of(run, 5) / (m * phis.size)


def per_pose(mech, name, xy, phis, limit):
    """Seconds per pose of the layer's kernel (the design's table and constants prepared once,
    as in a map) and of its NumPy reference, and whether they agree at usable poses."""
    out = np.empty(xy.shape[0])
    args = np.zeros(ids.N_LAYER_ARGS)
    args[0] = limit if name in ("force", "torque") else 0.0
    consts = np.zeros(ids.N_LAYER_ARGS)
    layer = registry.ALL_LAYERS[name].layer_id
    assert _dispatch.layer_prepare(mech.kernel_id, layer, mech.params, args, consts)
    table = _dispatch.prepare(mech.kernel_id, mech.params, phis)

    def run():
        _layer_loop(mech.kernel_id, layer, mech.params, consts, table, xy, phis.size, out)

    run()
    t = best_of(run, 5) / xy.shape[0]
    poses = np.column_stack([xy, phis[np.arange(xy.shape[0]) % phis.size]])
    opts = {"actuator_limit": limit} if name in ("force", "torque") else {}
    t_ref = best_of(lambda: mech.pose_layer(name, poses, opts), 3) / xy.shape[0]
    ref = mech.pose_layer(name, poses, opts)
    # compared where a map evaluates layers: |det J| >= 0.1 (the thesis's threshold T)
    ok = np.isfinite(ref) & np.isfinite(out) & (np.abs(mech.pose_layer("det_j", poses)) >= 0.1)
    same = np.allclose(out[ok], ref[ok], rtol=1e-9, atol=1e-12 * np.nanmax(np.abs(ref)))
    return t, t_ref, same


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a coarser sweep grid")
    args = parser.parse_args()
    print(f"machine: {machine()}")
    failures = []

    # ---- per pose ------------------------------------------------------------------------
    rng = np.random.default_rng(0)
    for preset, overrides in (("harris2010", ["mechanism.base_q=[2.2,0]",
                                              "mechanism.base_r=[2.2,2.2]"]),
                              ("serial2r-demo", [])):
        mech = load_study(preset=preset, overrides=overrides).mechanism
        n = 1_000_000
        xy = np.column_stack([rng.uniform(-2, 4, n), rng.uniform(-2, 4, n)])
        phis = np.linspace(0.0, 1.6, 91)
        names = ("conditioning", "force", *(("torque",) if len(mech.wrench) == 3 else ()))
        for name in names:
            t, t_ref, same = per_pose(mech, name, xy, phis, 5.0)
            t_all = per_location(mech, name, xy, phis, 5.0)
            line = (f"  {mech.type:8s} {name:12s}: {t * 1e9:6.1f} ns/pose kernel"
                    f" ({t_all * 1e9:5.1f} batched per location), NumPy ref"
                    f" {t_ref * 1e9:7.1f} ns/pose (ratio {t_ref / t:5.1f}x); kernel =="
                    f" reference: {same}")
            if name == "force":
                line += f"   target <= 100 ns  {verdict(t, POSE_TARGET_S)}"
            print(line)
            if not same:
                failures.append(f"{mech.type} {name}: kernel != reference")

    # ---- the sweep with and without the layer ---------------------------------------------
    step = 0.6 if args.quick else 0.30
    base = [f"workspace.h_step={step}"]
    plain = load_study(overrides=base)
    forced = load_study(overrides=[*base, 'workspace.layers=["force"]',
                                   "workspace.actuator_limit=10"])
    cond = load_study(overrides=[*base, 'workspace.layers=["conditioning"]'])
    space = design_space(plain)
    n_designs = len(space)
    sweep_designs(space, 0, 1, plain.workspace)
    sweep_designs(space, 0, 1, forced.workspace)
    sweep_designs(space, 0, 1, cond.workspace)
    t_plain = t_force = t_cond = float("inf")
    rows_plain = rows_force = None
    for _ in range(3):  # interleaved, on the same (noisy) machine
        t_plain = min(t_plain, best_of(lambda: sweep_designs(space, 0, n_designs,
                                                             plain.workspace), 1))
        t_force = min(t_force, best_of(lambda: sweep_designs(space, 0, n_designs,
                                                             forced.workspace), 1))
        t_cond = min(t_cond, best_of(lambda: sweep_designs(space, 0, n_designs,
                                                           cond.workspace), 1))
    rows_plain = sweep_designs(space, 0, n_designs, plain.workspace)
    rows_force = sweep_designs(space, 0, n_designs, forced.workspace)
    same = all(np.array_equal(rows_force[k], v) for k, v in rows_plain.items())
    if not same:
        failures.append("the force sweep's other columns differ from the plain sweep's")
    ratio = t_force / t_plain
    print(f"sweep of {n_designs} designs at h_step {step}: {t_plain:.3f} s -> {t_force:.3f} s"
          f" with the force layer ({ratio:.2f}x)   target <= {SWEEP_RATIO_TARGET}x"
          f"  {verdict(ratio, SWEEP_RATIO_TARGET)}; other columns identical: {same}")
    print(f"  (for comparison, the conditioning layer: {t_cond:.3f} s,"
          f" {t_cond / t_plain:.2f}x)")
    fm = rows_force["force_min"]
    print(f"  force_min over the workspaces: {np.nanmin(fm):.4g} .. {np.nanmax(fm):.4g} N"
          f" (actuator limit 10 N)")
    if failures:
        print("CORRECTNESS FAILURES:", *failures, sep="\n  - ")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
