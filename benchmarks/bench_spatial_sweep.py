"""Benchmark: the 3-D design sweep (samm.sweep.spatial) of 10,000 Delta designs at ~40³.

The designs: a grid over the arm a, the parallelogram side b and leg 1's angle phi1 around the
Novint Falcon (``Delta.novint_falcon()``; 25 x 20 x 20 = 10,000), each mapped over its own
reach box at a step of 7.3 mm, which gives the designs about 60,000 grid points on average
(39³; the Falcon 33 x 33 x 53), threshold 1e-5 m³, no inscribed box (the issue's target:
<= 30 s on this machine). The reference is the one-design Python path,
:func:`samm.analysis.spatial.evaluate_spatial` in a loop over a subset of the same designs
(whose rows it must equal). The two are interleaved in rounds and the best round of each is
kept; wall and CPU time are printed, and the per-design times.

``--cold`` first runs a small sweep in a child process with a fresh, empty Numba cache
(``NUMBA_CACHE_DIR``), and prints its compile time (``samm._jit.compile_seconds``) and wall.

Run: ``python benchmarks/bench_spatial_sweep.py [--rounds N] [--subset M] [--cold]``.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from _common import machine, verdict
from samm.analysis.spatial import evaluate_spatial
from samm.mechanisms.delta import Delta
from samm.sweep.spatial import sweep_spatial
from samm.workspaces.settings import WorkspaceSettings

NAMES = ["a", "b", "phi1"]
STEP = 0.0073
THRESHOLD = 1e-5
TARGET_S = 30.0

_COLD = """
import time, numpy as np
t = time.perf_counter()
from samm._jit import compile_seconds
from samm.mechanisms.delta import Delta
from samm.sweep.spatial import sweep_spatial
sweep_spatial(Delta.novint_falcon(), ["a"], np.array([[0.06], [0.07]]), 0.01, 1e-5)
print(f"{compile_seconds():.1f} {time.perf_counter() - t:.1f}")
"""


def designs() -> np.ndarray:
    """The 10,000 designs (table units: phi1 in degrees)."""
    a = np.linspace(0.045, 0.075, 25)
    b = np.linspace(0.085, 0.12, 20)
    phi1 = np.linspace(95.0, 115.0, 20)
    grid = np.meshgrid(a, b, phi1, indexing="ij")
    return np.column_stack([g.ravel() for g in grid])


def timed(fn):
    """(result, wall, cpu) of one call."""
    w, c = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.perf_counter() - w, time.process_time() - c


def cold() -> None:
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        env.pop("SAMM_JIT_CACHE", None)
        w, c0 = time.perf_counter(), os.times()
        out = subprocess.run([sys.executable, "-c", _COLD], capture_output=True, text=True,
                             env=env, check=True)
        c1 = os.times()
        cpu = (c1.children_user - c0.children_user) + (c1.children_system - c0.children_system)
        comp, wall = out.stdout.split()
        print(f"cold start (fresh NUMBA_CACHE_DIR, a 2-design sweep): {comp} s compiling,"
              f" {wall} s to the result in the child; the child {time.perf_counter() - w:.1f} s"
              f" wall, {cpu:.1f} s CPU")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--subset", type=int, default=100, help="designs of the Python reference")
    ap.add_argument("--cold", action="store_true", help="measure the cold compile first")
    args = ap.parse_args(argv)
    print(machine())
    if args.cold:
        cold()
    base = Delta.novint_falcon()
    values = designs()
    settings = WorkspaceSettings(h_step=STEP, threshold=THRESHOLD)
    rng = np.random.default_rng(35)
    subset = np.sort(rng.choice(values.shape[0], args.subset, replace=False))
    sweep_spatial(base, NAMES, values[:4], STEP, THRESHOLD)   # load the kernels
    evaluate_spatial(base, settings, box=False)

    def reference():
        out = []
        for d in subset:
            delta = Delta.from_table(base.with_variables(dict(zip(NAMES, values[d],
                                                                  strict=True))))
            out.append(evaluate_spatial(delta, settings, box=False))
        return out

    best_s = best_r = (np.inf, np.inf)
    table = evs = None
    for k in range(args.rounds):
        table, w, c = timed(lambda: sweep_spatial(base, NAMES, values, STEP, THRESHOLD))
        best_s = min(best_s, (w, c))
        evs, wr, cr = timed(reference)
        best_r = min(best_r, (wr, cr))
        print(f"round {k + 1}: sweep {w:.2f} s wall, {c:.2f} s CPU; reference ({subset.size}"
              f" designs) {wr:.2f} s wall, {cr:.2f} s CPU")
    # the reference's rows are the sweep's
    for d, ev in zip(subset, evs, strict=True):
        mine = table["design_id"] == d
        got = table["volume_points"][mine]
        want = ev.workspaces.volume_points[:got.size]
        assert np.array_equal(got, want), d
        assert np.array_equal(table["mean"][mine], ev.workspaces.mean[:got.size]), d
    n = values.shape[0]
    from samm.mechanisms._spatial_dispatch import sweep_inputs
    from samm.sweep.spatial import _grids

    packed = Delta.pack(base, NAMES, values)
    (_, _, _, lo, hi), wp, _ = timed(lambda: sweep_inputs("delta", packed))
    _, shapes = _grids(lo, hi, STEP)
    pts = shapes.prod(axis=1)
    print(f"{n:,} designs, grids {shapes.min(axis=0).tolist()} to {shapes.max(axis=0).tolist()}"
          f" (nx, ny, nz), mean {pts.mean():,.0f} points ({pts.mean() ** (1 / 3):.1f}³),"
          f" {table['design_id'].size:,} workspace rows, {np.unique(table['design_id']).size:,}"
          f" designs with a workspace")
    print(f"sweep: {best_s[0]:.2f} s wall, {best_s[1]:.2f} s CPU ({1e3 * best_s[0] / n:.2f} ms a"
          f" design wall, {1e3 * best_s[1] / n:.2f} ms CPU); of it the Python inputs (designs"
          f" built, packed, reach boxes) {wp:.2f} s")
    per_ref = best_r[0] / subset.size
    print(f"reference evaluate_spatial loop: {1e3 * per_ref:.2f} ms a design wall"
          f" ({1e3 * best_r[1] / subset.size:.2f} ms CPU) -> {per_ref * n:.1f} s for {n:,};"
          f" the sweep is {per_ref * n / best_s[0]:.1f}x faster (wall)")
    print(f"target <= {TARGET_S:.0f} s: {verdict(best_s[0], TARGET_S)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
