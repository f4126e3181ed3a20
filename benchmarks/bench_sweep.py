"""Benchmark: the whole design sweep of harris2010 at the final handle step.

Target (issue: the design sweep): ``harris2010`` with ``workspace.h_step = 0.30`` — 6,657
designs x 147^2 handle points x 91 orientations — swept (maps, workspaces, characteristics,
written to disk) in <= 0.5 s wall after compilation, peak RSS <= 300 MB.

On one machine, in one run, it prints:

* the wall time of ``run_sweep`` into a fresh temporary directory (after a warm-up run, so
  compilation or cache loading is excluded; best of N fresh directories), the run's own
  ``timings.sweep_s``, and the peak RSS of a fresh child process doing the same sweep;
* designs/s and "nominal evaluations/s" (designs x grid points x orientations / wall);
* the scaling from one Numba thread to all of them;
* the ratio to the plain NumPy/SciPy reference (``_phi_range_map_reference`` +
  ``_characterize_reference``, per design) on a random subsample, scaled to every design;
* what each pruning idea buys (``sweep_designs(..., flags=F, natural_phi_order=B)``; flag 8:
  vectorized rest of the orientation loop), each as
  wall time and speed-up over all ideas off, with a check that every variant gives the same rows;
* the floor (issue 20), per study (harris2010 at the 0.30 step and at its default 1.76, and,
  unless ``--quick``, the thesis space with Q and R steps halved at a 0.15 handle step): the
  poses each path evaluates (``count_evaluations``: counting copies of the sweep's loops, so
  the sweep carries no counters), the unavoidable count (usable (design, location) pairs x
  orientations, checked against the rows' areas), evaluations/s, their ratio to the floor, and
  the time the unavoidable poses take at the per-pose kernel's own speed (timed on usable
  locations, on every thread); the shared-legs path (default) against the per-design one
  (``share=False``), checked bit for bit;
* with ``--layers``, the cost of the extra ``conditioning`` map layer (``sweep_designs`` with
  ``workspace.layers = ["conditioning"]`` against without), and a check that its other columns
  are those of the plain sweep, bit for bit.

It is a report, not a test: the exit code is 0 whether the targets are met or not, and 1 when a
correctness check fails (a variant's rows, the reference's rows or the run's file disagree).

Run: ``python benchmarks/bench_sweep.py [--quick] [--layers] [--floor-only]``.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from _common import machine, verdict

WALL_TARGET_S = 0.5
FLOOR_TARGETS = {"h_step 0.30": 0.15, "fine": 10.0}  # issue 20: seconds of sweep_designs
RSS_TARGET_MB = 300.0
STEP = 0.30
OVERRIDES = [f"workspace.h_step={STEP}"]
INT_COLUMNS = ("design_id", "workspace", "sign", "area_points", "perimeter_points")

RSS_CHILD = """
import json, resource, sys, tempfile, time
from samm.study import load_study
from samm.designs import design_space
from samm.sweep import run_sweep, sweep_designs
study = load_study(overrides=json.loads(sys.argv[1]))
if sys.argv[2] == "sweep":
    with tempfile.TemporaryDirectory() as d:
        t = time.perf_counter()
        r = run_sweep(study, d + "/run", progress=False)
        wall = time.perf_counter() - t
        n, compile_s = r.n_workspaces, r.timings["compile_s"]
else:  # only what every process has: the interpreter, the libraries, the kernels loaded
    space = design_space(study)
    t = time.perf_counter()
    sweep_designs(space, 0, 1, study.workspace)
    wall, n, compile_s = 0.0, 0, time.perf_counter() - t
try:  # the child's own high-water mark: Linux's ru_maxrss keeps the forked parent's if larger
    with open("/proc/self/status") as f:
        peak = int(next(line for line in f if line.startswith("VmHWM:")).split()[1])
except OSError:
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(json.dumps({"peak": peak, "wall": wall, "rows": n, "compile_s": compile_s}))
"""


def _best(fn, repeats: int):
    """Best wall time (s) of ``repeats`` calls of ``fn()``, and that call's result."""
    best, out = float("inf"), None
    for _ in range(repeats):
        t0 = time.perf_counter()
        value = fn()
        t = time.perf_counter() - t0
        if t < best:
            best, out = t, value
    return best, out


def _compare(got: dict, want: dict) -> tuple[bool, bool, float]:
    """(same rows up to rounding, bit for bit identical, largest float difference)."""
    if list(got) != list(want) or got["design_id"].shape != want["design_id"].shape:
        return False, False, float("inf")
    ok, identical, worst = True, True, 0.0
    for name, a in want.items():
        b = got[name]
        if name in INT_COLUMNS:
            ok &= bool(np.array_equal(a, b))
            identical &= bool(np.array_equal(a, b))
        else:
            identical &= bool(np.array_equal(a, b))
            ok &= bool(np.allclose(b, a, rtol=1e-12, atol=1e-12))
            if a.size:
                worst = max(worst, float(np.max(np.abs(a - b))))
    return ok, identical, worst


def _child_peak_mb(mode: str) -> dict:
    proc = subprocess.run([sys.executable, "-c", RSS_CHILD, json.dumps(OVERRIDES), mode],
                          capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        raise RuntimeError(f"child failed: {proc.stderr}")
    data = json.loads(proc.stdout)
    scale = 1024 * 1024 if sys.platform == "darwin" else 1024  # bytes on macOS, kB on Linux
    data["peak_mb"] = data["peak"] / scale
    return data


def _pose_cost_s(space, settings, step: float, n_threads: int) -> float:
    """Seconds per pose of the per-pose kernel (``omega_all`` over every orientation) at the
    usable locations of a few designs, on ``n_threads`` threads (best of 5)."""
    import numba

    from samm.maps import phi_range_map, phi_samples
    from samm.mechanisms import _dispatch

    @numba.njit(parallel=True)
    def poses(kind, params, table, xs, ys, n, reps, out):  # pragma: no cover - compiled
        for r in numba.prange(reps):
            scratch = np.empty(n)
            acc = 0.0
            for i in range(xs.size):
                _dispatch.omega_all(kind, params, table, 0, n, xs[i], ys[i], scratch)
                acc += scratch[n - 1]
            out[r] = acc

    phis = phi_samples(settings.phi_min, settings.phi_max, settings.phi_step)
    mech = space.base
    m = phi_range_map(mech, step=step, phi_min=settings.phi_min, phi_max=settings.phi_max,
                      phi_step=settings.phi_step, threshold=settings.threshold)
    iy, ix = np.nonzero(m.values)
    xs, ys = m.xs[ix], m.ys[iy]
    table = _dispatch.prepare(mech.kernel_id, mech.params, phis)
    reps = 8 * n_threads
    out = np.empty(reps)
    numba.set_num_threads(n_threads)
    poses(mech.kernel_id, mech.params, table, xs, ys, phis.size, reps, out)
    best = _best(lambda: poses(mech.kernel_id, mech.params, table, xs, ys, phis.size, reps,
                               out), 5)[0]
    return best / (reps * xs.size * phis.size)


def floor_section(quick: bool, failures: list[str]) -> None:
    """The floor figures of issue 20 (see the module docstring)."""
    import numba

    from samm.designs import design_space
    from samm.study import load_study
    from samm.sweep import sweep_designs
    from samm.sweep.engine import count_evaluations

    threads = numba.config.NUMBA_NUM_THREADS
    studies = [("h_step 0.30", ["workspace.h_step=0.3"]),
               ("h_step 1.76", ["workspace.h_step=1.76"])]
    if not quick:
        studies.append(("fine", ["workspace.h_step=0.15", "design.q_step=0.55",
                                 "design.r_step=1.1"]))
    print(f"\nfloor (issue 20): sweep_designs over every design, compute only, {threads}"
          " threads; best of repeats (the machine is shared: minima are the figure)")
    cost = None
    for name, overrides in studies:
        study = load_study(overrides=overrides)
        space = design_space(study)
        w = study.workspace
        if cost is None:
            cost = _pose_cost_s(space, w, w.h_step, threads)
            numba.set_num_threads(threads)
            print(f"  per-pose kernel at usable locations: {cost * 1e9:.2f} ns/pose on"
                  f" {threads} threads together")
        sweep_designs(space, 0, min(len(space), 400), w)  # compile or load, both paths
        sweep_designs(space, 0, 2, w, share=False)
        reps = 1 if name == "fine" or quick else 3
        times, rows = {}, {}
        for _ in range(reps):  # interleaved: both paths see the same (noisy) machine
            for share in (True, False):
                t, r = _best(lambda s=share, sp=space, w=w: sweep_designs(
                    sp, 0, len(sp), w, share=s), 1)
                times[share] = min(times.get(share, float("inf")), t)
                rows[share] = r
        _, identical, worst = _compare(rows[True], rows[False])
        if not identical:
            failures.append(f"{name}: the shared-legs rows differ from the per-design rows"
                            f" (largest difference {worst:.1e})")
        usable_rows = int(rows[True]["area_points"].sum())
        print(f"  {name}: {len(space):,} designs, {rows[True]['design_id'].size:,} workspaces;"
              f" shared-legs rows bit-identical to per-design: {identical}")
        for share in (True, False):
            c = count_evaluations(space, 0, len(space), w, share=share)
            if c["usable"] != usable_rows:
                failures.append(f"{name}: the counters find {c['usable']} usable locations,"
                                f" the rows' areas {usable_rows}")
            t = times[share]
            floor_t = c["unavoidable"] * cost
            label = "shared legs " if c["shared"] else "per design  "
            extra = (f" + {c['shared_evaluations']:.3e} shared-leg poses (once per group)"
                     if c["shared"] else "")
            print(f"    {label}: {t:8.3f} s; poses evaluated {c['evaluations']:.3e}{extra};"
                  f" unavoidable {c['unavoidable']:.3e} ({c['usable']:,} usable pairs x"
                  f" {c['orientations']}); ratio {c['evaluations'] / c['unavoidable']:.3f};"
                  f" {c['unavoidable'] / t:.3e} unavoidable poses/s;"
                  f" floor time {floor_t:.3f} s, ratio to it {t / floor_t:.1f}x")
        target = FLOOR_TARGETS.get(name)
        print(f"    shared / per design: {times[True] / times[False]:.2f}x"
              + (f"; target <= {target} s: {verdict(times[True], target)}" if target else ""))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true",
                        help="fewer repeats, fewer reference designs")
    parser.add_argument("--layers", action="store_true",
                        help="also time the sweep with the conditioning map layer")
    parser.add_argument("--floor-only", action="store_true",
                        help="only the floor figures (issue 20)")
    args = parser.parse_args()
    if args.floor_only:
        failures: list[str] = []
        print(f"machine: {machine()}")
        floor_section(args.quick, failures)
        for f in failures:
            print(f"CORRECTNESS FAILURE: {f}")
        return 1 if failures else 0
    repeats = 1 if args.quick else 3
    n_ref = 2 if args.quick else 5

    import numba
    import pyarrow.parquet as pq

    from samm.designs import design_space
    from samm.maps import _phi_range_map_reference, grid_axis, phi_samples
    from samm.study import load_study
    from samm.sweep import candidate_columns, run_sweep, sweep_designs
    from samm.workspaces import _characterize_reference

    failures: list[str] = []
    all_threads = numba.config.NUMBA_NUM_THREADS
    numba.set_num_threads(all_threads)
    study = load_study(overrides=OVERRIDES)
    w = study.workspace
    space = design_space(study)
    mech = space.base
    n_grid = grid_axis(mech.grid_center()[0], mech.grid_half_width(), STEP).size
    n_phi = phi_samples(w.phi_min, w.phi_max, w.phi_step).size
    n_designs = len(space)
    nominal = n_designs * n_grid**2 * n_phi
    print(f"machine: {machine()}")
    print(f"study: harris2010, h_step {STEP}: {n_designs:,} designs x {n_grid}^2 handle points x"
          f" {n_phi} orientations = {nominal:.3e} nominal evaluations")
    if (n_designs, n_grid, n_phi) != (6657, 147, 91):
        failures.append(f"study size {(n_designs, n_grid, n_phi)} is not 6657 x 147 x 91")

    with tempfile.TemporaryDirectory(prefix="bench-sweep-") as tmp:
        root = Path(tmp)
        counter = iter(range(10**6))

        def fresh_run(**kw):
            return run_sweep(study, root / f"run{next(counter)}", progress=False, **kw)

        # ---- the whole sweep, as `samm optimize` runs it -------------------------------------
        t0 = time.perf_counter()
        warm = fresh_run()
        first = time.perf_counter() - t0
        wall, res = _best(fresh_run, repeats)
        summary = json.loads((res.path / "summary.json").read_text())
        print(f"\nrun_sweep (chunk size default, {numba.get_num_threads()} threads,"
              f" best of {repeats} fresh directories; first run incl. compile/load"
              f" {first:.2f} s, compile_s {warm.timings['compile_s']:.3f} s)")
        print(f"  wall                  : {wall:8.3f} s   target <= {WALL_TARGET_S} s"
              f"  {verdict(wall, WALL_TARGET_S)}")
        print(f"  summary timings.sweep_s: {summary['timings']['sweep_s']:7.3f} s"
              f"   ({summary['counts']['workspaces']:,} candidate workspaces,"
              f" {summary['chunks']} chunks)")
        print(f"  designs/s             : {n_designs / wall:12,.0f}")
        print(f"  nominal evaluations/s : {nominal / wall:12.3e}"
              f"   (designs x grid points x phi / wall)")

        rss = _child_peak_mb("sweep")
        floor = _child_peak_mb("import")
        print(f"  peak RSS, fresh child : {rss['peak_mb']:8.1f} MB   target <= {RSS_TARGET_MB:g} MB"
              f"  {verdict(rss['peak_mb'], RSS_TARGET_MB)}   (its cache load"
              f" {rss['compile_s']:.2f} s, sweep {rss['wall'] - rss['compile_s']:.2f} s)")
        print(f"  peak RSS of a child that only loads the kernels: {floor['peak_mb']:.1f} MB"
              f" (cache load {floor['compile_s']:.2f} s)")
        if max(rss["compile_s"], floor["compile_s"]) > 5:
            print("  note: a child compiled the kernels (the on-disk cache was stale), which"
                  " raises its peak RSS; rerun for the steady-state figure")
        if rss["rows"] != res.n_workspaces:
            failures.append(f"child's sweep has {rss['rows']} rows, this one {res.n_workspaces}")

        # ---- threads -----------------------------------------------------------------------
        if all_threads > 1:
            # Interleaved, so that both counts see the same (noisy) machine.
            best_t = {1: float("inf"), all_threads: float("inf")}
            for _ in range(repeats + 1):
                for n_threads in best_t:
                    t, _ = _best(lambda n=n_threads: fresh_run(threads=n), 1)
                    best_t[n_threads] = min(best_t[n_threads], t)
            t1, tn = best_t[1], best_t[all_threads]
            speedup = t1 / tn
            print(f"\nthreads (run_sweep, interleaved, best of {repeats + 1}): 1 ->"
                  f" {all_threads}: {t1:.3f} s -> {tn:.3f} s, speed-up {speedup:.2f}x,"
                  f" efficiency {speedup / all_threads:.0%}")
        else:
            print("\nthreads: one core only; no scaling to report")
        numba.set_num_threads(all_threads)

        # The rows on disk are those of one sweep_designs call over every design.
        table = pq.read_table(res.candidates)
        on_disk = {name: table.column(name).to_numpy() for name in table.column_names}
        t_compute, ref_rows = _best(
            lambda: sweep_designs(space, 0, n_designs, w), repeats)
        ok, identical, worst = _compare(on_disk, ref_rows)
        if list(on_disk) != candidate_columns() or not ok:
            failures.append("candidates.parquet differs from sweep_designs over every design")
        print(f"  compute only (sweep_designs over all designs, one call): {t_compute:.3f} s;"
              f" files, chunking and the rest: {wall - t_compute:+.3f} s")

        # ---- what each idea buys -----------------------------------------------------------
        variants = [
            ("all ideas off (whole grid, natural phi order)", 0, True),
            ("+ box (map only the design's reach box)", 1, True),
            ("+ span (skip locations outside each row's span)", 3, True),
            ("+ reject (cheap reach bound per location)", 7, True),
            ("+ ends-first phi order", 7, False),
            ("+ vectorized rest of the phi loop (= default)", 15, False),
            ("all on but box", 14, False),
            ("all on but span", 13, False),
            ("all on but reject", 11, False),
            ("all on but ends-first order", 15, True),
        ]
        rounds = 1 if args.quick else 2
        print(f"\nideas: sweep_designs over all {n_designs:,} designs, in {rounds} interleaved"
              " round(s), best of each")
        print(f"  {'variant':<50} {'wall':>8} {'vs off':>7}  rows")
        times = [float("inf")] * len(variants)
        results: list = [None] * len(variants)
        for _ in range(rounds):
            for k, (_, flags, natural) in enumerate(variants):
                t, rows = _best(lambda f=flags, n=natural: sweep_designs(
                    space, 0, n_designs, w, flags=f, natural_phi_order=n), 1)
                times[k] = min(times[k], t)
                results[k] = rows
        base_t = times[0]
        for (name, flags, natural), t, rows in zip(variants, times, results, strict=True):
            ok, identical, worst = _compare(rows, ref_rows)
            same = "identical" if identical else (
                f"same (floats within {worst:.1e})" if ok else "DIFFERENT")
            if not ok:
                failures.append(f"variant {name!r} (flags={flags}, natural={natural}) gives "
                                "other rows")
            print(f"  {name:<50} {t:8.3f} {base_t / t:6.2f}x  {same}")

        # ---- the plain NumPy reference -----------------------------------------------------
        rng = np.random.default_rng(20101213)
        picks = sorted(rng.choice(n_designs, size=n_ref, replace=False).tolist())
        ids = ref_rows["design_id"]
        t_ref = 0.0
        for d in picks:
            m = space.mechanism(d)
            t0 = time.perf_counter()
            ref_map = _phi_range_map_reference(m, step=STEP, phi_min=w.phi_min,
                                               phi_max=w.phi_max, phi_step=w.phi_step,
                                               threshold=w.threshold)
            ws = _characterize_reference(ref_map.values, step=STEP, origin=ref_map.origin)
            t_ref += time.perf_counter() - t0
            sel = ids == d
            want = {name: getattr(ws, name) for name in ("sign", "area_points",
                                                         "perimeter_points")}
            agree = sel.sum() == len(ws) and all(
                np.array_equal(ref_rows[k][sel], v) for k, v in want.items()) and all(
                np.allclose(ref_rows[k][sel], getattr(ws, k), rtol=1e-9, atol=1e-9)
                for k in ("mean", "std", "median", "centroid_x", "centroid_y",
                          "inscribed_radius"))
            if not agree:
                failures.append(f"design {d}: the sweep's rows differ from the NumPy reference")
        per_design = t_ref / len(picks)
        scaled = per_design * n_designs
        print(f"\nNumPy reference: {len(picks)} random designs ({', '.join(map(str, picks))}),"
              f" {per_design:.2f} s per design -> {scaled:,.0f} s ({scaled / 3600:.2f} h) for"
              f" all {n_designs:,}; ratio to run_sweep {scaled / wall:,.0f}x")

        # ---- an extra map layer -------------------------------------------------------------
        if args.layers:
            layered = load_study(overrides=[*OVERRIDES, 'workspace.layers=["conditioning"]'])
            sweep_designs(space, 0, 1, layered.workspace)
            t_plain = t_layers = float("inf")
            for _ in range(repeats):  # interleaved, on the same (noisy) machine
                t_plain = min(t_plain, _best(lambda: sweep_designs(space, 0, n_designs, w), 1)[0])
                t, lay_rows = _best(lambda: sweep_designs(space, 0, n_designs,
                                                          layered.workspace), 1)
                t_layers = min(t_layers, t)
            same = all(np.array_equal(lay_rows[k], v) for k, v in ref_rows.items())
            if not same:
                failures.append("the layered sweep's det J columns differ from the plain sweep's")
            print(f"\nconditioning layer (sweep_designs, best of {repeats}, interleaved):"
                  f" {t_plain:.3f} s -> {t_layers:.3f} s ({t_layers / t_plain:.1f}x);"
                  f" other columns identical: {same}")

    floor_section(args.quick, failures)

    if failures:
        print("\nCORRECTNESS FAILURES:")
        for f in failures:
            print(f"  - {f}")
        return 1
    print("\ncorrectness: every variant, the file and the reference agree")
    return 0


if __name__ == "__main__":
    sys.exit(main())
