"""Forward-kinematics throughput of the 3-RPR kernels against the NumPy/SciPy reference.

Run from the repository root::

    .venv/bin/python benchmarks/bench_kinematics.py [--quick] [--no-jit-cache]

On the harris2010 preset geometry, on one machine in one run, it times

* all-solutions forward kinematics: ``forward_kinematics_batch`` (per length triple),
  ``forward_kinematics`` called once per triple from Python, and ``fk_reference``;
* tracking forward kinematics: ``_rpr3_kernels.track_path`` (per step), ``Tracker.update`` called
  from Python (per call), and ``track_reference`` (per call), along a smooth closed path that stays
  away from singularities,

and prints them in a table with PASS/MISS against the targets (<= 20 us per batched FK call,
<= 1 us per tracking call, the latter also as a fraction of a 1 kHz loop's 1 ms budget). Times are
the best of a few repeats of ``time.perf_counter``; compilation is excluded and reported apart.

It is a report, not a test: the exit code is 0 whether targets are met or not, and 1 on a
correctness failure (a round trip that misses its pose, a kernel/reference disagreement away from
singularities, a tracking step that fails or leaves the path).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time

import numpy as np

FK_TARGET_US = 20.0
TRACK_TARGET_US = 1.0
LOOP_BUDGET_US = 1000.0  # a 1 kHz haptic loop


def _best(fn, repeats):
    """Best wall time (seconds) of ``repeats`` calls of fn(), and the last result."""
    best, out = float("inf"), None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def _cache_on():
    return os.environ.get("SAMM_JIT_CACHE", "1").strip().lower() not in {"0", "false", "no", "off"}


def _machine_lines():
    import numba
    import scipy

    lines = [
        f"platform   {platform.platform()}",
        f"processor  {platform.processor() or platform.machine()}",
        f"cpus       {os.cpu_count()}",
        f"python     {platform.python_version()}",
        f"numpy      {np.__version__}   scipy {scipy.__version__}   numba {numba.__version__}",
        f"numba      threads={numba.config.NUMBA_NUM_THREADS}"
        f"  jit cache={'on' if _cache_on() else 'off'}",
    ]
    try:
        from threadpoolctl import threadpool_info
    except ImportError:
        pass
    else:
        for info in threadpool_info():
            lines.append(
                f"threadpool {info.get('internal_api')} {info.get('version')}"
                f" threads={info.get('num_threads')} ({info.get('user_api')})"
            )
    return lines


_COMPILE_SCRIPT = """
import json, time
import numpy as np
from samm.study import load_study
from samm.mechanisms.rpr3 import _kernels as K
from samm.mechanisms.rpr3 import forward_kinematics_batch, inverse_kinematics
mech = load_study(preset="harris2010").mechanism
d = np.ascontiguousarray(inverse_kinematics(mech, np.array([[4.4, 4.0, 1.2]])))
t0 = time.perf_counter()
forward_kinematics_batch(mech, d)
t1 = time.perf_counter()
K.track_path(mech.params, np.vstack([d, d]), np.array([4.4, 4.0, 1.2]), np.empty((2, 3)),
             np.empty(2, dtype=np.int64), 20)
t2 = time.perf_counter()
print(json.dumps({"fk": t1 - t0, "track": t2 - t1}))
"""


def _compile_times():
    """Seconds to compile the FK and tracking kernels, in a fresh process with the cache off."""
    env = dict(os.environ, SAMM_JIT_CACHE="0")
    try:
        done = subprocess.run([sys.executable, "-c", _COMPILE_SCRIPT], env=env, check=True,
                              capture_output=True, text=True, timeout=600)
        out = json.loads(done.stdout.strip().splitlines()[-1])
        return float(out["fk"]), float(out["track"])
    except (subprocess.SubprocessError, OSError, ValueError, KeyError, IndexError):
        return float("nan"), float("nan")


def _reachable_poses(mech, rng, n):
    """n random poses with every leg within [d_min, d_max] (the device can reach them)."""
    from samm.mechanisms.rpr3 import inverse_kinematics, within_limits

    reach = mech.d_max + max(mech.e, mech.h1, mech.h2) + mech.e
    lo, ylo = mech.bases.min(0) - reach
    hi, yhi = mech.bases.max(0) + reach
    out = np.empty((0, 3))
    while len(out) < n:
        m = 4 * n
        poses = np.column_stack([rng.uniform(lo, hi, m), rng.uniform(ylo, yhi, m),
                                 rng.uniform(-np.pi, np.pi, m)])
        out = np.vstack([out, poses[within_limits(mech, inverse_kinematics(mech, poses))]])
    return out[:n]


def _path_family(mech, t):
    """Candidate closed paths: ellipse-like loops x = cx + ax cos t, y = cy + ay sin 2t,
    phi = p0 + pa sin 3t, over a coarse grid of centres, sizes and angles."""
    bases = mech.bases
    lo, hi = bases.min(0), bases.max(0)
    span = float(np.max(hi - lo)) + mech.d_min
    for cx in np.linspace(lo[0] - 0.5 * span, hi[0] + 0.5 * span, 9):
        for cy in np.linspace(lo[1] - 0.5 * span, hi[1] + 0.5 * span, 9):
            for p0 in np.linspace(-np.pi, np.pi, 12, endpoint=False):
                for ax, ay, pa in ((2.0, 1.2, 0.5), (1.5, 1.0, 0.4), (1.0, 0.6, 0.3),
                                   (0.5, 0.3, 0.2)):
                    yield (float(cx), float(cy), ax, ay, float(p0), pa), np.column_stack([
                        cx + ax * np.cos(t), cy + ay * np.sin(2.0 * t), p0 + pa * np.sin(3.0 * t)
                    ])


def _smooth_path(mech, n):
    """The largest path of :func:`_path_family` with every leg within its limits and
    |det J| > 0.15 of one sign (checked coarsely; the caller checks the n samples)."""
    from samm.mechanisms.rpr3 import inverse_kinematics, manipulability, within_limits

    coarse = np.linspace(0.0, 2.0 * np.pi, 721)
    best = None
    for key, poses in _path_family(mech, coarse):
        size = key[2] * key[3] * key[5]
        if best is not None and size < best[0]:
            continue
        if not np.all(within_limits(mech, inverse_kinematics(mech, poses))):
            continue
        w = manipulability(mech, poses)
        if np.abs(w).min() > 0.15 and np.all(np.sign(w) == np.sign(w[0])):
            margin = float(np.abs(w).min())
            if best is None or (size, margin) > (best[0], best[1]):
                best = (size, margin, key)
    if best is None:
        raise SystemExit("no singularity-free path found in this design's workspace")
    cx, cy, ax, ay, p0, pa = best[2]
    t = np.linspace(0.0, 2.0 * np.pi, n + 1)[:-1]
    path = np.column_stack([cx + ax * np.cos(t), cy + ay * np.sin(2.0 * t),
                            p0 + pa * np.sin(3.0 * t)])
    shape = (f"x = {cx:.3g} + {ax:g} cos t, y = {cy:.3g} + {ay:g} sin 2t, "
             f"phi = {p0:.3g} + {pa:g} sin 3t (rad), {n} samples")
    return path, shape


def _angle_diff(a, b):
    return np.abs(np.remainder(np.asarray(a) - np.asarray(b) + np.pi, 2.0 * np.pi) - np.pi)


class Report:
    def __init__(self):
        self.rows = []
        self.failures = []

    def row(self, name, value, unit, target=None, note=""):
        verdict = ""
        if target is not None:
            verdict = "PASS" if value <= target else "MISS"
        self.rows.append((name, value, unit, target, verdict, note))

    def fail(self, message):
        self.failures.append(message)
        print(f"  CORRECTNESS FAILURE: {message}")

    def table(self):
        head = f"{'measure':<48} {'value':>12} {'unit':<10} {'target':>8} {'':<5} note"
        print(head)
        print("-" * len(head))
        for name, value, unit, target, verdict, note in self.rows:
            t = f"<= {target:g}" if target is not None else ""
            v = f"{value:12.3f}" if abs(value) < 1e6 else f"{value:12.4g}"
            print(f"{name:<48} {v} {unit:<10} {t:>8} {verdict:<5} {note}")


def bench_fk(mech, rep, *, n_batch, n_single, n_ref, repeats):
    from samm.mechanisms.rpr3 import _reference as ref
    from samm.mechanisms.rpr3 import (
        forward_kinematics,
        forward_kinematics_batch,
        inverse_kinematics,
        manipulability,
    )

    rng = np.random.default_rng(2010)
    poses = _reachable_poses(mech, rng, n_batch)
    lengths = np.ascontiguousarray(inverse_kinematics(mech, poses))

    t0 = time.perf_counter()
    forward_kinematics_batch(mech, lengths[:1])
    first = time.perf_counter() - t0
    t0 = time.perf_counter()
    forward_kinematics(mech, lengths[0])
    first_single = time.perf_counter() - t0

    t_batch, batch = _best(lambda: forward_kinematics_batch(mech, lengths), repeats)
    singles = list(lengths[:n_single])
    t_single, _ = _best(lambda: [forward_kinematics(mech, d) for d in singles], repeats)
    ref_rows = lengths[:n_ref]
    t_ref, ref_out = _best(lambda: [ref.fk_reference(mech, d) for d in ref_rows], 1)

    # Correctness: every pose is among the solutions of its lengths, every solution verified.
    det_true = manipulability(mech, poses)
    dxy = np.abs(batch.poses[..., :2] - poses[:, None, :2]).max(-1)
    dphi = _angle_diff(batch.poses[..., 2], poses[:, None, 2])
    err = np.nanmin(np.where(np.isnan(dxy), np.inf, dxy + dphi), axis=1)
    regular = np.abs(det_true) > 1e-3
    missed = int(np.sum(err[regular] > 1e-7))
    if missed:
        k = int(np.flatnonzero(regular & (err > 1e-7))[0])
        rep.fail(f"FK round trip missed {missed} of {int(regular.sum())} regular poses, e.g. pose "
                 f"{poses[k].tolist()} (error {err[k]:.3g})")
    for k in range(6):
        has = batch.count > k
        if np.any(has):
            d = inverse_kinematics(mech, batch.poses[has, k])
            rel = np.abs(d - lengths[has]).max(1) / lengths[has].max(1)
            if rel.max() > 1e-9:
                rep.fail(f"FK solution with IK residual {rel.max():.3g} > 1e-9")
    # Kernel vs reference on the reference's subset, where every mode is well conditioned.
    compared = disagree = 0
    max_diff = 0.0
    for i, (p, w) in enumerate(ref_out):
        n = int(batch.count[i])
        kp, kw = batch.poses[i, :n], batch.det_j[i, :n]
        if np.any(np.abs(w) <= 0.05) or np.any(np.abs(kw) <= 0.05):
            continue
        compared += 1
        if n != len(p):
            disagree += 1
            continue
        if n:
            dist = np.abs(p[:, None, :2] - kp[None, :, :2]).max(-1) + _angle_diff(
                p[:, None, 2], kp[None, :, 2])
            max_diff = max(max_diff, float(dist.min(1).max()))
    if disagree or max_diff > 1e-8:
        rep.fail(f"kernel and reference disagree on {disagree} of {compared} triples "
                 f"(max pose difference {max_diff:.3g})")

    us_batch = t_batch / n_batch * 1e6
    us_single = t_single / n_single * 1e6
    us_ref = t_ref / n_ref * 1e6
    counts = np.bincount(batch.count, minlength=7)
    rep.row("FK all modes: forward_kinematics_batch", us_batch, "us/call", FK_TARGET_US,
            f"{n_batch} triples, best of {repeats}")
    rep.row("FK all modes: forward_kinematics (1 call)", us_single, "us/call", None,
            f"{n_single} calls from Python")
    rep.row("FK all modes: fk_reference (NumPy/SciPy)", us_ref, "us/call", None,
            f"{n_ref} triples")
    rep.row("  ratio reference / batched kernel", us_ref / us_batch, "x")
    rep.row("  ratio reference / single-call kernel", us_ref / us_single, "x")
    rep.row("  first batched call in this process", first, "s", None,
            "excluded above (JIT cache on: a load)" if _cache_on() else "excluded above")
    rep.row("  first single call after it", first_single * 1e3, "ms")
    modes = ", ".join(f"{k}:{int(c)}" for k, c in enumerate(counts) if c)
    print(f"  FK: modes per triple {{{modes}}}; round trip checked on {int(regular.sum())} "
          f"regular poses; kernel = reference on {compared - disagree}/{compared} "
          f"well-conditioned triples (max pose difference {max_diff:.2g})")


def bench_track(mech, rep, *, n_path, n_update, n_ref, repeats):
    from samm.mechanisms.rpr3 import TRACK_OK, Tracker, inverse_kinematics, manipulability
    from samm.mechanisms.rpr3 import _kernels as K  # noqa: N812
    from samm.mechanisms.rpr3 import _reference as ref

    # A smooth closed path inside the workspace, well away from singularities: with 100,000
    # samples, one lap is 100 s of a 1 kHz loop.
    path, shape = _smooth_path(mech, n_path)
    lengths = np.ascontiguousarray(inverse_kinematics(mech, path))
    w = manipulability(mech, path)
    min_w = float(np.abs(w).min())
    if not (min_w > 0.1 and np.all(np.sign(w) == np.sign(w[0]))):
        rep.fail(f"benchmark path comes near a singularity (min |det J| = {min_w:.3g})")
    print(f"  tracking path: {shape}")
    start = path[0].copy()
    out_poses = np.empty_like(path)
    out_status = np.empty(n_path, dtype=np.int64)

    t0 = time.perf_counter()
    K.track_path(mech.params, lengths[:2], start, out_poses[:2], out_status[:2], 20)
    first = time.perf_counter() - t0

    def run_path():
        return K.track_path(mech.params, lengths, start, out_poses, out_status, 20)

    t_path, done = _best(run_path, repeats)
    dev = np.abs(out_poses - path)
    dev[:, 2] = _angle_diff(out_poses[:, 2], path[:, 2])
    max_dev = float(dev.max())
    if done != n_path or np.any(out_status != TRACK_OK):
        rep.fail(f"track_path: {done} of {n_path} steps succeeded")
    if max_dev > 1e-9:
        rep.fail(f"track_path deviates from the true path by {max_dev:.3g}")

    rows = [np.ascontiguousarray(lengths[k]) for k in range(n_update)]
    tracker = Tracker(mech, start)
    tracker.update(rows[0])  # compile (or load) outside the timing

    def run_updates():
        tracker.pose = start
        update = tracker.update
        bad = 0
        for d in rows:
            bad += update(d) != TRACK_OK
        return bad

    t_upd, bad = _best(run_updates, repeats)
    upd_dev = float(np.abs(tracker.pose - path[n_update - 1]).max())
    if bad or upd_dev > 1e-9:
        rep.fail(f"Tracker.update: {bad} failed steps, final deviation {upd_dev:.3g}")

    def run_ref():
        prev = start.copy()
        worst, fails = 0.0, 0
        for k in range(n_ref):
            prev, ok = ref.track_reference(mech, lengths[k], prev)
            fails += not ok
            worst = max(worst, float(np.abs(prev - path[k]).max()))
        return fails, worst, prev

    t_ref, (ref_fails, ref_dev, ref_last) = _best(run_ref, 1)
    if ref_fails or ref_dev > 1e-9:
        rep.fail(f"track_reference: {ref_fails} failed steps, max deviation {ref_dev:.3g}")
    ref_vs_kernel = float(np.abs(out_poses[n_ref - 1] - ref_last).max())

    us_path = t_path / n_path * 1e6
    us_upd = t_upd / n_update * 1e6
    us_ref = t_ref / n_ref * 1e6
    rep.row("tracking: _rpr3_kernels.track_path", us_path, "us/step", TRACK_TARGET_US,
            f"{n_path} steps, best of {repeats}")
    rep.row("tracking: Tracker.update (from Python)", us_upd, "us/call", TRACK_TARGET_US,
            f"{n_update} calls, best of {repeats}")
    rep.row("tracking: track_reference (scipy root)", us_ref, "us/call", None,
            f"{n_ref} calls")
    rep.row("  ratio reference / track_path", us_ref / us_path, "x")
    rep.row("  ratio reference / Tracker.update", us_ref / us_upd, "x")
    rep.row("  track_path share of a 1 kHz loop (1 ms)", 100 * us_path / LOOP_BUDGET_US, "%")
    rep.row("  Tracker.update share of a 1 kHz loop", 100 * us_upd / LOOP_BUDGET_US, "%")
    rep.row("  first track_path call in this process", first, "s", None,
            "excluded above (JIT cache on: a load)" if _cache_on() else "excluded above")
    print(f"  tracking: path min |det J| = {min_w:.3f} (> 0.1); track_path {done}/{n_path} steps "
          f"ok, max deviation from the true path {max_dev:.2g}; Tracker.update {n_update - bad}/"
          f"{n_update} ok; track_reference {n_ref - ref_fails}/{n_ref} ok, max deviation "
          f"{ref_dev:.2g}, kernel vs reference after {n_ref} steps {ref_vs_kernel:.2g}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="fewer cases (a smoke run)")
    parser.add_argument("--no-jit-cache", action="store_true",
                        help="compile the kernels afresh (SAMM_JIT_CACHE=0) to time compilation")
    args = parser.parse_args(argv)
    if args.no_jit_cache:
        os.environ["SAMM_JIT_CACHE"] = "0"

    from samm.study import load_study

    print("samm kinematics benchmark")
    for line in _machine_lines():
        print(f"  {line}")
    mech = load_study(preset="harris2010").mechanism
    print(f"  geometry   harris2010: Q={mech.base_q}, R={mech.base_r}, h1={mech.h1}, "
          f"h2={mech.h2}, legs [{mech.d_min}, {mech.d_max}]")
    print()
    rep = Report()
    fk_compile, track_compile = _compile_times()
    rep.row("compile fk_all_batch (fresh process, no cache)", fk_compile, "s")
    rep.row("compile track_path (fresh process, no cache)", track_compile, "s")
    if args.quick:
        bench_fk(mech, rep, n_batch=2000, n_single=500, n_ref=50, repeats=3)
        bench_track(mech, rep, n_path=100_000, n_update=20_000, n_ref=100, repeats=3)
    else:
        bench_fk(mech, rep, n_batch=20_000, n_single=5000, n_ref=300, repeats=5)
        bench_track(mech, rep, n_path=100_000, n_update=100_000, n_ref=500, repeats=5)
    print()
    rep.table()
    print()
    if rep.failures:
        print(f"{len(rep.failures)} correctness failure(s):")
        for f in rep.failures:
            print(f"  - {f}")
        return 1
    print("correctness: all checks passed (targets are reported, not enforced)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
