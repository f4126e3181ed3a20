"""Benchmark: the 3-D workspace stage (samm.workspaces.spatial) on 40³ and 100³ maps.

The maps are realistic in shape: a positive and a negative blob (ellipsoids) of a smooth
magnitude, with holes where a smooth random field is high, the rest unusable. For each size:
label3d, characterize3d with the box and without it (labels given), beside the NumPy/SciPy
reference (``scipy.ndimage.label`` and one label at a time with ``distance_transform_edt``; the
reference box is a brute force over every block, not timed here). The variants are interleaved
in rounds and the best round is kept; wall and CPU time are printed.

Budget (issue 35): a sweep of 10,000 designs at 40³ in <= 30 s is ~3 ms per design *including
the map*; the workspace stage's share is what this prints.

Run: ``python benchmarks/bench_spatial_workspaces.py [--rounds N]``.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np
from scipy import ndimage

from _common import machine
from samm.workspaces.spatial import characterize3d, label3d
from samm.workspaces.spatial._reference import _characterize3d_reference, _label3d_reference


def blob_map(n: int, seed: int = 35) -> np.ndarray:
    """A positive and a negative ellipsoid with holes (a smooth field's high places)."""
    rng = np.random.default_rng(seed)
    t = (np.arange(n) + 0.5) / n
    z, y, x = np.meshgrid(t, t, t, indexing="ij")
    a = 1.0 - ((x - 0.38) / 0.32) ** 2 - ((y - 0.5) / 0.42) ** 2 - ((z - 0.45) / 0.38) ** 2
    b = 1.0 - ((x - 0.8) / 0.16) ** 2 - ((y - 0.45) / 0.3) ** 2 - ((z - 0.55) / 0.3) ** 2
    field = ndimage.gaussian_filter(rng.standard_normal((n, n, n)), n / 12, mode="wrap")
    holes = field > 1.3 * field.std()
    values = np.where(a > 0, 0.2 + a, np.where(b > 0, -(0.1 + b), 0.0))
    values[holes] = 0.0
    return values


def timed(fn):
    """(wall, cpu) seconds of one call."""
    w, c = time.perf_counter(), time.process_time()
    fn()
    return time.perf_counter() - w, time.process_time() - c


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=7)
    args = parser.parse_args()
    print(f"machine: {machine()}")
    step, origin = 0.005, (-0.1, -0.1, -0.1)
    for n in (40, 100):
        values = blob_map(n)
        labels, signs = label3d(values)
        ws = characterize3d(values, labels, signs, step=step, origin=origin)  # compile/warm
        ref = _characterize3d_reference(values, labels, signs, step=step, origin=origin,
                                        box=False)
        same = (np.array_equal(labels, _label3d_reference(values)[0])
                and np.array_equal(ws.volume_points, ref.volume_points)
                and np.array_equal(ws.inscribed_radius, ref.inscribed_radius))
        print(f"\n{n}³ map: {np.count_nonzero(values)} usable points, {len(ws)} workspaces"
              f" (volume points {ws.volume_points[:3].tolist()}...), largest box"
              f" {ws.box_nx[0]} x {ws.box_ny[0]} x {ws.box_nz[0]}; kernel == reference: {same}")
        cases = {
            "label3d": lambda v=values: label3d(v),
            "characterize3d, box": lambda v=values, la=labels, s=signs: characterize3d(
                v, la, s, step=step, origin=origin),
            "characterize3d, box=False": lambda v=values, la=labels, s=signs: characterize3d(
                v, la, s, step=step, origin=origin, box=False),
            "label3d + characterize3d, box=False": lambda v=values: characterize3d(
                v, step=step, origin=origin, box=False),
            "reference label (scipy)": lambda v=values: _label3d_reference(v),
            "reference characterize, box=False": lambda v=values, la=labels, s=signs:
                _characterize3d_reference(v, la, s, step=step, origin=origin, box=False),
        }
        rounds = args.rounds if n == 40 else max(2, args.rounds // 3)
        best = dict.fromkeys(cases, (np.inf, np.inf))
        for _ in range(rounds):
            for name, fn in cases.items():
                w, c = timed(fn)
                if w < best[name][0]:
                    best[name] = (w, c)
        base = best["label3d + characterize3d, box=False"][0]
        for name, (w, c) in best.items():
            print(f"  {name:38s} wall {w * 1e3:9.2f} ms   cpu {c * 1e3:9.2f} ms"
                  f"   {w / base:7.2f}x stage without box")
    return 0


if __name__ == "__main__":
    sys.exit(main())
