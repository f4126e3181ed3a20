"""Per-call cost of the Delta's kinematics: the plain NumPy model and its compiled kernels.

Run from the repository root::

    PYTHONPATH=src .venv/bin/python benchmarks/bench_delta.py [--quick] [--no-cold]

On Stamper's Table 3.1 design (general case, 16 poses) and the Novint Falcon it times, per call
from Python: ``fk`` (every real pose), ``ik`` (one working mode, one point, and per point of a
1000-point batch), ``ik_all`` (every branch of every leg), ``jacobian`` and ``track`` (tracking
FK along a smooth path, one Newton solve per step to 1e-12 rad), each beside its compiled
kernel (:mod:`samm.mechanisms.delta._kernels`, called as a loop would: packed parameters,
preallocated outputs) with the ratio, in one run (the rounds interleaved); and the compiled
3-D manipulability map of Stamper's design at 40^3 and 100^3 points (the NumPy reference, one
``jacobian`` a point, timed on 2,000 points for the ratio). Times are the best of a few repeats
of ``time.perf_counter`` with CPU time beside; the issue's targets (100^3 map <= 20 ms, FK <= 50
us, tracking <= 2 us) are printed. First, unless ``--no-cold``, a child process with a fresh,
empty ``NUMBA_CACHE_DIR`` compiles the kernels (one call of each) and its compile time is
printed.

It is a report, not a test: exit code 0 whether targets are met or not, 1 on a correctness
failure (an FK that misses Stamper's 16 poses, a tracking step that fails).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from _common import machine
from samm.mechanisms.delta import Delta, falcon_encoder_to_theta, fk, ik, ik_all, jacobian, track

FK_TARGET_US = 50.0
TRACK_TARGET_US = 2.0
MAP_TARGET_MS = 20.0

_COLD_CHILD = r"""
import time
import numpy as np
t0 = time.process_time()
from samm.mechanisms.delta import Delta
from samm.mechanisms.delta import _kernels as k
from samm.mechanisms.delta._params import pack
d = Delta.stamper_table31()
v = pack(d)
rows = []
def timed(name, fn):
    t = time.perf_counter(); c = time.process_time()
    fn()
    rows.append((name, time.perf_counter() - t, time.process_time() - c))
timed("import", lambda: None)
timed("ik_point", lambda: k.ik_point(v, 0.0, 0.0, 5.0, 0, 0, 0, np.empty((3, 3))))
timed("omega_point", lambda: k.omega_point(v, 0.0, 0.0, 5.0, 0, 0, 0))
timed("omega_map", lambda: k.omega_map(v, 0, 0, 0, -1.0, -1.0, 4.0, 0.1, 4, 4, 4, 0.0,
                                      np.empty((4, 4, 4))))
timed("track", lambda: k.track(v, np.radians([10.0, 45.0, 35.0]), np.array([2.28, -0.29, 6.0]),
                               0, 0, 0, 1e-12, 20, np.empty(3)))
timed("fk_all", lambda: k.fk_all(v, np.radians([10.0, 45.0, 35.0]), np.empty((32, 3)),
                                 np.empty((32, 3), dtype=np.int64)))
for name, wall, cpu in rows:
    print(f"{name} {wall:.2f} {cpu:.2f}")
"""


def cold_compile() -> None:
    """Compile the Delta kernels in a child with an empty Numba cache; print the seconds."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        env.pop("SAMM_JIT_CACHE", None)
        t = time.perf_counter()
        out = subprocess.run([sys.executable, "-c", _COLD_CHILD], capture_output=True,
                             text=True, env=env, check=False)
        wall = time.perf_counter() - t
    if out.returncode != 0:
        print(f"cold compile failed: {out.stderr[-2000:]}")
        return
    print(f"cold compile of the Delta kernels (fresh NUMBA_CACHE_DIR): {wall:.1f} s wall for "
          "the child process, of which per first call (wall s, cpu s):")
    for line in out.stdout.splitlines():
        name, w, c = line.split()
        print(f"    {name:12s} {float(w):7.2f} {float(c):7.2f}")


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
    parser.add_argument("--no-cold", action="store_true", help="skip the cold compile")
    args = parser.parse_args()
    calls, repeats = (20, 2) if args.quick else (200, 5)
    print(machine())
    if not args.no_cold:
        cold_compile()
    from samm.mechanisms.delta import _kernels as kern
    from samm.mechanisms.delta._params import MAX_POSES, pack

    stamper, falcon = Delta.stamper_table31(), Delta.novint_falcon()
    ps, pf = pack(stamper), pack(falcon)
    theta_s = np.radians([10.0, 45.0, 35.0])
    theta_f = falcon_encoder_to_theta([300, -200, 100])
    out_fk = np.empty((MAX_POSES, 3))
    modes_fk = np.empty((MAX_POSES, 3), dtype=np.int64)
    if len(fk(stamper, theta_s)) != 16 or kern.fk_all(ps, theta_s, out_fk, modes_fk) != 16:
        print("FAIL: Stamper's example does not give 16 poses")
        return 1
    p_f = np.array([0.01, -0.02, 0.12])
    batch = p_f + np.random.default_rng(0).normal(0.0, 0.01, (1000, 3))
    s = np.linspace(0.0, 2 * np.pi, 1001)
    path = np.stack([0.03 * np.cos(s), 0.03 * np.sin(2 * s), 0.12 + 0.02 * np.sin(3 * s)], 1)
    thetas = ik(falcon, path)
    state = {"k": 0, "p": path[0].copy()}
    cstate = {"k": 0, "p": path[0].copy()}
    out3 = np.empty(3)
    out33 = np.empty((3, 3))

    def track_step():
        k = state["k"] % 1000 + 1
        p, ok = track(falcon, thetas[k], state["p"] if k > 1 else path[0])
        if not ok:
            raise RuntimeError(f"tracking failed at step {k}")
        state["k"], state["p"] = k, p

    def track_kernel():
        k = cstate["k"] % 1000 + 1
        code = kern.track(pf, thetas[k], cstate["p"] if k > 1 else path[0], 0, 0, 0, 1e-12, 20,
                          out3)
        if code < 0:
            raise RuntimeError(f"compiled tracking failed at step {k} ({code})")
        cstate["k"], cstate["p"] = k, out3.copy()

    def ik_batch_kernel():
        for q in batch:
            kern.ik_point(pf, q[0], q[1], q[2], 0, 0, 0, out33)

    rows = [
        ("fk, Stamper Table 3.1 (16 poses)", lambda: fk(stamper, theta_s),
         lambda: kern.fk_all(ps, theta_s, out_fk, modes_fk), calls, FK_TARGET_US),
        ("fk, Novint Falcon", lambda: fk(falcon, theta_f),
         lambda: kern.fk_all(pf, theta_f, out_fk, modes_fk), calls, FK_TARGET_US),
        ("ik, one point, one mode", lambda: ik(falcon, p_f),
         lambda: kern.ik_point(pf, p_f[0], p_f[1], p_f[2], 0, 0, 0, out33), calls * 10, None),
        ("ik, 1000-point batch (per point)", lambda: ik(falcon, batch), ik_batch_kernel,
         max(calls // 10, 2), None),
        ("ik_all, one point (12 branches)", lambda: ik_all(falcon, p_f), None, calls * 10, None),
        ("jacobian / omega_point, one point", lambda: jacobian(falcon, p_f),
         lambda: kern.omega_point(pf, p_f[0], p_f[1], p_f[2], 0, 0, 0), calls * 10, None),
        ("track, one step along a path", track_step, track_kernel, calls * 5, TRACK_TARGET_US),
    ]
    print(f"{'call':36s} {'numpy us':>10s} {'cpu':>8s} {'kernel us':>10s} {'cpu':>8s} "
          f"{'ratio':>7s}  target (kernel)")
    for name, fn, kfn, n, target in rows:
        try:
            wall, cpu = per_call(fn, n, repeats)
            kwall, kcpu = per_call(kfn, n * 5, repeats) if kfn is not None else (np.nan,) * 2
        except RuntimeError as exc:
            print(f"FAIL: {exc}")
            return 1
        if "batch" in name:
            wall, cpu, kwall, kcpu = (v / len(batch) for v in (wall, cpu, kwall, kcpu))
        note = "" if target is None else f"<= {target:g} us: " + ("met" if kwall <= target
                                                                    else "NOT met")
        print(f"{name:36s} {wall:10.2f} {cpu:8.2f} {kwall:10.2f} {kcpu:8.2f} "
              f"{wall / kwall:7.0f}  {note}")

    # the 3-D map of Stamper's design, its box about the workspace
    rng = np.random.default_rng(1)
    sample = np.array([-6.0, -6.0, -2.0]) + rng.uniform(0.0, 12.0, (2000, 3))
    t = time.perf_counter()
    for q in sample:
        parts = jacobian(stamper, q, (0, 0, 0))
        _ = parts.type1 * parts.type2
    numpy_per_point = (time.perf_counter() - t) / len(sample)
    for n in (40, 100):
        step = 12.0 / (n - 1)
        out = np.empty((n, n, n))

        def one_map(out=out, n=n, step=step):
            kern.omega_map(ps, 0, 0, 0, -6.0, -6.0, -2.0, step, n, n, n, 0.0, out)
        one_map()
        wall, cpu = per_call(one_map, 1, 30 if n == 100 else 100)   # best single map: the
        # parallel slices wait for a thread the other jobs of a shared machine delay
        target = f"<= {MAP_TARGET_MS:g} ms: " + ("met" if wall / 1e3 <= MAP_TARGET_MS
                                                else "NOT met") if n == 100 else ""
        print(f"omega_map {n}^3 ({np.mean(out != 0):.0%} usable): {wall / 1e3:8.2f} ms wall, "
              f"{cpu / 1e3:8.2f} ms cpu; NumPy jacobian a point x {n}^3 = "
              f"{numpy_per_point * n**3:8.2f} s, ratio {numpy_per_point * n**3 / (wall / 1e6):,.0f}"
              f"  {target}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
