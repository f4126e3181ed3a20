"""Benchmark: the study report of the full harris2010 default study.

Target (issue 17: the report): ``write_report`` for the default study (6,657 designs; its
reduced set re-mapped and drawn, every figure as PNG and SVG) in <= 1.5 s, measured as
``samm optimize`` meets it: the first call in a fresh process, right after the study ran in
it (the Numba kernels loaded, matplotlib not yet imported), into a run directory with no
figure drawn before (no reuse of earlier figures). Each measurement is a fresh child process
with ``PYTHONPATH`` at a tree's ``src``; with ``--against REV`` the same is measured for
``REV`` (extracted with ``git archive`` into a directory of the system's temporary folder named
by the revision's commit, kept so that its Numba cache is compiled once), the two trees
alternating so that a change of the machine's load hits both alike.

Each line gives the wall time (``time.perf_counter``) and the CPU time of the process and of
its pool's workers together (``time.process_time`` plus ``resource.getrusage(RUSAGE_CHILDREN)``,
the workers being reaped when the pool shuts down, before ``write_report`` returns), with the
1-minute load average before it. The machine is shared: its wall time also counts the time
other processes held the CPUs (a load above the number of CPUs stretches it), the CPU time
much less so; ``CPU / CPUs`` is the least wall time the CPU work allows. The best of the rounds
is compared with the target and with ``REV``. A second call (every figure reused), a call
drawing everything in one process (``workers=0``) and one with a pool of two follow, for this
tree.

``--breakdown`` (issue 32): where the report's time goes, for this tree, in one fresh process
after the study ran (``--preset NAME``: that preset's study instead of harris2010), drawing
everything in this process (``workers=0``, so that each part's CPU time is its own): importing
matplotlib, reading the run, the kept designs' final maps (read from what the run stored, else
mapped again), building each figure and rendering it
(PNG and SVG, one draw), the page's sections (the datasheet's design sheet and statics apart),
each with its wall and CPU time and how many calls; then the whole report with the default
pool, and the process's peak RSS.

Run: ``python benchmarks/bench_report.py [--against REV] [--rounds N]``, or
``python benchmarks/bench_report.py --breakdown [--preset rrr3-demo]``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from _common import machine, verdict

ROOT = Path(__file__).resolve().parent.parent
TARGET_S = 1.5

CHILD = r"""
import json, os, resource, shutil, sys, tempfile, time
from pathlib import Path
try:
    from samm.study import load_study
    from samm.runs import run_study
except ImportError:  # a revision before samm.study and samm.runs
    from samm.config import load_study  # 0.1.0's path
    from samm.pipeline import run_study  # 0.1.0's path
from samm.report import write_report

def children_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime

def timed(fn):
    load = os.getloadavg()[0]
    t0, c0, k0 = time.perf_counter(), time.process_time(), children_cpu()
    fn()
    return {"wall": time.perf_counter() - t0,
            "cpu": time.process_time() - c0 + children_cpu() - k0, "load": load}

extra = sys.argv[1] == "1"
with tempfile.TemporaryDirectory(prefix="samm-bench-report-") as tmp:
    run = Path(tmp) / "harris2010"
    result = run_study(load_study(), run, progress=False)
    summary = result.summary  # a RunSummary (a dict before it was typed)
    summary = summary.to_json() if hasattr(summary, "to_json") else summary
    out = {"counts": summary["counts"], "first": timed(lambda: write_report(run))}
    if extra:
        from samm.report._render import default_workers
        out["workers"] = default_workers(summary["counts"]["smart"])
        out["second"] = timed(lambda: write_report(run))
        figs = sorted((run / "figures").iterdir())
        out["files"] = [len(figs), sum(p.stat().st_size for p in figs),
                        (run / "report.html").stat().st_size]
        for w in (0, 2):
            copy = Path(tmp) / f"w{w}"
            shutil.copytree(run, copy, ignore=shutil.ignore_patterns("figures", "report.html"))
            out[f"workers={w}"] = timed(lambda: write_report(copy, workers=w))
print(json.dumps(out))
"""


BREAKDOWN = r"""
import collections, functools, json, resource, sys, tempfile, time
from pathlib import Path
from samm.study import load_study
from samm.runs import run_study

T = collections.defaultdict(lambda: [0.0, 0.0, 0])

def timed(label, fn, *a, **k):
    t0, c0 = time.perf_counter(), time.process_time()
    try:
        return fn(*a, **k)
    finally:
        e = T[label]
        e[0] += time.perf_counter() - t0
        e[1] += time.process_time() - c0
        e[2] += 1

def wrap(mod, name, label):
    f = getattr(mod, name)
    setattr(mod, name, functools.wraps(f)(lambda *a, **k: timed(label, f, *a, **k)))

preset = sys.argv[1] or None
with tempfile.TemporaryDirectory(prefix="samm-bench-report-") as tmp:
    run = Path(tmp) / "run"
    study = load_study(preset=preset) if preset else load_study()
    result = run_study(study, run, progress=False)
    counts = result.summary.counts
    timed("import matplotlib (figure, Agg, SVG, 3-D)", lambda: __import__(
        "mpl_toolkits.mplot3d", fromlist=["x"]) and __import__(
        "matplotlib.backends.backend_svg", fromlist=["x"]))
    import samm.analysis.evaluation as ev
    import samm.exports.datasheet as ds
    import samm.plotting.design as pd
    import samm.plotting.force as pf
    import samm.plotting.maps as pm
    import samm.report as rp
    import samm.report._render as rr
    import samm.report.datasheet as rds
    import samm.report.figures as fg
    import samm.report.html as html
    wrap(rp, "load_run", "read the run (load_run)")
    import samm.analysis.stored as st
    wrap(st, "final_evaluation", "the kept designs' final maps (stored, else mapped)")
    wrap(ev, "evaluate", "  of which mapped again (evaluate)")
    for n in ("counts_figure", "search_figure", "pareto_figure", "ranking_figure"):
        wrap(fg, n, f"build {n}")
    wrap(pm, "fixed_phi_figure", "build fixed_phi_figure")
    wrap(pd, "design_figure", "build design_figure")
    wrap(pf, "force_figure", "build force_figure")
    save = rr.save_figure_files
    rr.save_figure_files = lambda fig, folder, name: timed(
        f"render {name.split('-')[0]} (PNG+SVG)", save, fig, folder, name)
    for n in ("top_callout", "settings_section", "counts_section", "pareto_section",
              "designs_section", "characteristics_section", "fixed_phi_section",
              "convergence_section", "uniqueness_section"):
        wrap(html, n, f"page: {n}")
    wrap(ds, "design_sheet", "page: datasheet: design sheet (IK)")
    wrap(ds, "_figures", "page: datasheet: statics figures")
    wrap(rds, "datasheet_section", "page: datasheet_section (all)")
    wrap(html, "render", "page: render (all sections)")
    timed("report, workers=0 (all of the above)", rp.write_report, run, workers=0)
    parts = {k: list(v) for k, v in T.items()}
    import shutil
    copy = Path(tmp) / "again"
    shutil.copytree(run, copy, ignore=shutil.ignore_patterns("figures", "report.html"))
    T.clear()
    timed("report, default pool", rp.write_report, copy)
    parts["report, default pool"] = T["report, default pool"]
    print(json.dumps({"counts": counts.to_json(), "parts": parts,
                      "maxrss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
"""


def breakdown(preset: str | None) -> int:
    """Print where the report's time goes (``--breakdown``)."""
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    proc = subprocess.run([sys.executable, "-c", BREAKDOWN, preset or ""], check=True,
                          capture_output=True, text=True, env=env, cwd=ROOT)
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    c = out["counts"]
    print(f"machine: {machine()}")
    print(f"study {preset or 'harris2010'}: {c['designs']:,} designs -> {c['smart']} kept;"
          f" load {os.getloadavg()[0]:.2f}")
    print(f"  {'part':<46} {'wall s':>7} {'CPU s':>7} {'calls':>5}")
    for label, (wall, cpu, n) in out["parts"].items():
        print(f"  {label:<46} {wall:7.3f} {cpu:7.3f} {n:5d}")
    print(f"  peak RSS of the process: {out['maxrss_mb']:.0f} MB")
    return 0


def tree_of(rev: str) -> Path:
    """``src`` of revision ``rev``, extracted once into the temporary folder (by commit)."""
    from bench_against import extract

    sha = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--verify", f"{rev}^{{commit}}"],
                         check=True, capture_output=True, text=True).stdout.strip()
    into = Path(tempfile.gettempdir()) / f"samm-bench-report-{sha[:12]}"
    if not (into / "src" / "samm" / "__init__.py").exists():
        extract(rev, into)
    return into / "src"


def measure(src: Path, extra: bool = False) -> dict:
    env = dict(os.environ, PYTHONPATH=str(src))
    proc = subprocess.run([sys.executable, "-c", CHILD, "1" if extra else "0"], check=True,
                          capture_output=True, text=True, env=env, cwd=src.parent)
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--against", metavar="REV", help="a revision to compare with, e.g. main")
    p.add_argument("--rounds", type=int, default=3, help="alternating rounds (default 3)")
    p.add_argument("--breakdown", action="store_true",
                   help="where the report's time goes, per figure and section (this tree)")
    p.add_argument("--preset", help="with --breakdown: this preset's study (default harris2010)")
    args = p.parse_args()
    if args.breakdown:
        return breakdown(args.preset)
    cpus = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    print(f"machine: {machine()}")
    trees = {"this tree": ROOT / "src"}
    if args.against:
        trees[args.against] = tree_of(args.against)
    for src in trees.values():  # compile or load each tree's kernels; not timed
        measure(src)
    firsts: dict[str, list[dict]] = {name: [] for name in trees}
    extra = None
    for r in range(max(1, args.rounds)):
        for name, src in trees.items():
            out = measure(src, extra=(r == 0 and name == "this tree"))
            firsts[name].append(out["first"])
            if r == 0 and name == "this tree":
                extra = out
    c = extra["counts"]
    print(f"study harris2010: {c['designs']:,} designs -> {c['workspaces']:,} workspaces ->"
          f" {c['post_threshold']:,} -> {c['pareto']:,} Pareto -> {c['smart']} kept;"
          f" design figures: {c['smart']}, worker processes: {extra['workers']}")
    n, size, page = extra["files"]
    print(f"report: {page / 1e6:.2f} MB page, {n} figure files ({size / 1e6:.2f} MB)")

    def line(what, t, note=""):
        print(f"  {what:<26}: {t['wall']:6.2f} s wall, {t['cpu']:5.2f} s CPU"
              f" (CPU/{cpus} = {t['cpu'] / cpus:4.2f} s), load {t['load']:4.2f}{note}")

    best = {}
    for name, runs in firsts.items():
        for k, t in enumerate(runs):
            line(f"first call, {name} #{k + 1}", t)
        best[name] = min(runs, key=lambda t: t["wall"])
        cpu = statistics.median(t["cpu"] for t in runs)
        print(f"  => {name}: best {best[name]['wall']:.2f} s wall; median CPU {cpu:.2f} s")
    ours = best["this tree"]
    print(f"target <= {TARGET_S:g} s: best wall / target = {ours['wall'] / TARGET_S:.2f}"
          f"  {verdict(ours['wall'], TARGET_S)}; best CPU/{cpus} / target ="
          f" {min(t['cpu'] for t in firsts['this tree']) / cpus / TARGET_S:.2f}")
    if args.against:
        ref = best[args.against]
        cpu_ours = statistics.median(t["cpu"] for t in firsts["this tree"])
        cpu_ref = statistics.median(t["cpu"] for t in firsts[args.against])
        print(f"this tree / {args.against}: wall {ours['wall'] / ref['wall']:.2f}"
              f" (best of each), CPU {cpu_ours / cpu_ref:.2f} (medians)")
    line("second call (reused)", extra["second"])
    line("workers=0", extra["workers=0"], "   (everything in one process)")
    line("workers=2", extra["workers=2"], "   (a concurrent.futures pool of two)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
