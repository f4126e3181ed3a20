"""Benchmark: samm's NumPy intervals against Arb (python-flint) on the same boxes (issue 34,
item 2; method.md §3.5).

For each mechanism, the same batch of random boxes over its handle grid is enclosed (every
certified condition) by samm as its branch-and-bound does (natural form with interval gradients,
centred form, intersected: :mod:`samm.certify.interval`, vectorized over the batch), and by Arb
(the natural form of the same expressions on Arb balls at 53 bits, box by box: python-flint has
no vectorized balls). Printed: microseconds a box, wall and CPU, best of ``--rounds``
interleaved rounds; the ratio Arb / samm; and the median width ratio of the enclosures (samm's
centred ∩ natural over Arb's natural; below 1: samm's is tighter). Needs python-flint.

Run: ``python benchmarks/bench_intervals.py [--boxes N] [--size S] [--rounds R]``
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from _common import machine
from samm.certify import interval as iv
from samm.certify.expressions import conditions
from samm.study import load_study

PRESETS = ["harris2010", "serial2r-demo", "haply-2diy", "rrr3-demo", "kotlarski2012-3rrr",
           "prr3-demo"]


def _boxes(mech, rng, n, size):
    (cx, cy), h = mech.grid_center(), mech.grid_half_width()
    d = len(mech.pose)
    scale = np.array([h, h, 1.0][:d])
    centre = np.array([cx, cy, 0.0][:d]) + (2 * rng.random((n, d)) - 1) * scale
    width = size * scale * (0.1 + rng.random((n, d)))
    return centre - width, centre + width


def _samm(mech, lo, hi):
    duals, centres = iv.variables(lo, hi)
    natural = conditions(mech, duals, 1.0, 0.1)
    at_c = conditions(mech, centres, 1.0, 0.1)
    return [iv.mean_value(a[1], b[1], duals) for a, b in zip(natural, at_c, strict=True)]


def _arb(flint, mech, lo, hi):
    out = []
    with flint.ctx.workprec(53):
        for a, b in zip(lo, hi, strict=True):
            box = [flint.arb(float(u)).union(flint.arb(float(v))) for u, v in zip(a, b,
                                                                                strict=True)]
            out.append([c[1] for c in conditions(mech, box, 1.0, 0.1)])
    return out


def _timed(fn):
    w0, c0 = time.perf_counter(), time.process_time()
    result = fn()
    return result, time.perf_counter() - w0, time.process_time() - c0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--boxes", type=int, default=4096)
    ap.add_argument("--size", type=float, default=1e-2,
                    help="box half-width, a fraction of the grid's half-width (and of 1 rad)")
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    try:
        import flint
    except ImportError:
        print("python-flint is not installed (pip install 'python-flint>=0.7,<1'): skipped")
        return 0
    print(f"machine: {machine()}; python-flint {flint.__version__}; {args.boxes} boxes,"
          f" half-width {args.size:g} of the grid")
    print(f"{'mechanism':>20} {'conds':>5} {'samm us/box':>12} {'cpu':>6} {'arb us/box':>11}"
          f" {'cpu':>6} {'arb/samm':>9} {'width samm/arb':>15}")
    rng = np.random.default_rng(34)
    for preset in PRESETS:
        mech = load_study(preset=preset).mechanism
        lo, hi = _boxes(mech, rng, args.boxes, args.size)
        best_s = best_a = None
        with np.errstate(all="ignore"):
            for _ in range(args.rounds):
                s, w, c = _timed(lambda: _samm(mech, lo, hi))  # noqa: B023
                best_s = (s, w, c) if best_s is None or w < best_s[1] else best_s
                a, w, c = _timed(lambda: _arb(flint, mech, lo, hi))  # noqa: B023
                best_a = (a, w, c) if best_a is None or w < best_a[1] else best_a
        s, sw, sc = best_s
        a, aw, ac = best_a
        ratios = []
        for k, e in enumerate(s):
            ws = np.broadcast_to(e.hi - e.lo, (len(lo),))
            wa = np.array([float(2 * box[k].rad()) if box[k].is_finite() else np.nan
                           for box in a])
            with np.errstate(all="ignore"):
                r = ws / wa
            ratios.append(r[np.isfinite(r) & (wa > 0)])
        ratio = float(np.median(np.concatenate(ratios))) if ratios else float("nan")
        n = len(lo)
        print(f"{preset:>20} {len(s):>5} {1e6 * sw / n:>12.2f} {1e6 * sc / n:>6.1f}"
              f" {1e6 * aw / n:>11.1f} {1e6 * ac / n:>6.0f} {aw / sw:>9.0f} {ratio:>15.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
