"""Per-call cost of the Delta's plain-NumPy kinematics (issue 35, first step).

Run from the repository root::

    PYTHONPATH=src .venv/bin/python benchmarks/bench_delta.py [--quick]

On Stamper's Table 3.1 design (general case, 16 poses) and the Novint Falcon it times, per call
from Python: ``fk`` (every real pose), ``ik`` (one working mode, one point, and per point of a
1000-point batch), ``ik_all`` (every branch of every leg), ``jacobian`` and ``track`` (tracking
FK along a smooth path, one Newton solve per step to 1e-12 rad). Times are the best of a few
repeats of ``time.perf_counter`` with CPU time beside; the issue's targets (FK <= 50 us,
tracking <= 2 us) are for the compiled step that comes later and are printed for reference.

It is a report, not a test: exit code 0 whether targets are met or not, 1 on a correctness
failure (an FK that misses Stamper's 16 poses, a tracking step that fails).
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from _common import machine
from samm.mechanisms.delta import Delta, falcon_encoder_to_theta, fk, ik, ik_all, jacobian, track

FK_TARGET_US = 50.0
TRACK_TARGET_US = 2.0


def per_call(fn, calls: int, repeats: int) -> tuple[float, float]:
    """Best (wall, cpu) microseconds per call of ``fn()`` over ``repeats`` rounds."""
    best_wall = best_cpu = float("inf")
    for _ in range(repeats):
        w, c = time.perf_counter(), time.process_time()
        for _ in range(calls):
            fn()
        best_wall = min(best_wall, (time.perf_counter() - w) / calls * 1e6)
        best_cpu = min(best_cpu, (time.process_time() - c) / calls * 1e6)
    return best_wall, best_cpu


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="fewer calls and repeats")
    args = parser.parse_args()
    calls, repeats = (20, 2) if args.quick else (200, 5)
    print(machine())
    stamper, falcon = Delta.stamper_table31(), Delta.novint_falcon()
    theta_s = np.radians([10.0, 45.0, 35.0])
    theta_f = falcon_encoder_to_theta([300, -200, 100])
    if len(fk(stamper, theta_s)) != 16:
        print("FAIL: Stamper's example does not give 16 poses")
        return 1
    p_f = np.array([0.01, -0.02, 0.12])
    batch = p_f + np.random.default_rng(0).normal(0.0, 0.01, (1000, 3))
    s = np.linspace(0.0, 2 * np.pi, 1001)
    path = np.stack([0.03 * np.cos(s), 0.03 * np.sin(2 * s), 0.12 + 0.02 * np.sin(3 * s)], 1)
    thetas = ik(falcon, path)
    state = {"k": 0, "p": path[0].copy()}

    def track_step():
        k = state["k"] % 1000 + 1
        p, ok = track(falcon, thetas[k], state["p"] if k > 1 else path[0])
        if not ok:
            raise RuntimeError(f"tracking failed at step {k}")
        state["k"], state["p"] = k, p

    rows = [
        ("fk, Stamper Table 3.1 (16 poses)", lambda: fk(stamper, theta_s), calls, FK_TARGET_US),
        ("fk, Novint Falcon", lambda: fk(falcon, theta_f), calls, FK_TARGET_US),
        ("ik, one point, one mode", lambda: ik(falcon, p_f), calls * 10, None),
        ("ik, 1000-point batch (per point)", lambda: ik(falcon, batch), max(calls // 10, 2),
         None),
        ("ik_all, one point (12 branches)", lambda: ik_all(falcon, p_f), calls * 10, None),
        ("jacobian, one point", lambda: jacobian(falcon, p_f), calls * 10, None),
        ("track, one step along a path", track_step, calls * 5, TRACK_TARGET_US),
    ]
    print(f"{'call':40s} {'wall us':>10s} {'cpu us':>10s}  target")
    for name, fn, n, target in rows:
        try:
            wall, cpu = per_call(fn, n, repeats)
        except RuntimeError as exc:
            print(f"FAIL: {exc}")
            return 1
        if "batch" in name:
            wall, cpu = wall / len(batch), cpu / len(batch)
        note = "" if target is None else f"<= {target:g} us (compiled step, later)"
        print(f"{name:40s} {wall:10.1f} {cpu:10.1f}  {note}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
