"""Benchmark: the cold and the warm start of a samm command, this tree against another revision.

A first run compiles samm's Numba kernels and caches them on disk; later runs load them. This
script times a command (``samm optimize --no-report`` on the default study by default) in a
child process twice with a fresh, empty Numba cache directory (``NUMBA_CACHE_DIR``): the first
run is the cold start, the second the warm one. With ``--against REV`` it does the same for
revision ``REV`` (extracted with ``git archive`` into a temporary directory; the repository is
untouched), alternating the two trees so a change of the machine's load hits both alike, and
prints the ratios. It prints wall time and the child's CPU time (user + system), which a loaded
machine disturbs less than wall time, and the load average before each round.

It also checks that both trees give the same ``summary.json`` counts and the same ranked designs
(the results must not change). It is a report, not a test: the exit code is 0 whatever the
times, 1 when the trees disagree.

With ``--kernels`` it runs the command once more, cold, with a listener on Numba's compile
events (``numba.core.event``), and prints where the compilation's CPU time goes: each compiled
function's thread CPU seconds, exclusive of the functions compiled inside it (its callees),
summed per module, the first calls (each top-level compilation with its callees), the functions
compiled for more than one signature, and the share of the compilation that the sweep kernels
(``samm.sweep._kernels``, with every callee they pull in) take.

Run: ``python benchmarks/bench_coldstart.py [--against REV] [--rounds N] [--kernels]
[-- CMD ARGS...]``, e.g. ``python benchmarks/bench_coldstart.py --against HEAD~3 -- ik --pose 4
3 30``.
"""

from __future__ import annotations

import argparse
import io
import json
import os
import resource
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

from _common import machine

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_COMMAND = ["optimize", "--no-report", "--json"]
TARGET_RATIO = 0.5  # the target: the cold start at least halved


def extract(rev: str, into: Path) -> Path:
    """The ``src`` tree of revision ``rev`` under ``into``."""
    data = subprocess.run(["git", "-C", str(ROOT), "archive", "--format=tar", rev, "src"],
                          check=True, capture_output=True).stdout
    with tarfile.open(fileobj=io.BytesIO(data)) as tar:
        tar.extractall(into, filter="data")
    return into / "src"


def run_once(src: Path, cache: Path, command: list[str], work: Path) -> dict:
    """One child run of ``samm COMMAND`` with ``src`` on the path and ``cache`` as Numba's
    cache: its wall and CPU seconds and, for ``optimize``, its counts and ranked designs."""
    env = dict(os.environ, PYTHONPATH=str(src), NUMBA_CACHE_DIR=str(cache))
    env.pop("SAMM_JIT_CACHE", None)
    cmd = list(command)
    if cmd and cmd[0] == "optimize":
        cmd += ["--out", str(work / f"run-{time.monotonic_ns()}")]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    out = subprocess.run([sys.executable, "-m", "samm", *cmd], capture_output=True, text=True,
                         env=env, cwd=work, check=False)
    wall = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if out.returncode != 0:
        raise SystemExit(f"samm {' '.join(cmd)} failed ({out.returncode}): {out.stderr[-2000:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    result: dict = {"wall": wall, "cpu": cpu, "key": None}
    if "--json" in cmd and cmd[0] == "optimize":
        summary = json.loads(out.stdout)
        result["key"] = json.dumps([summary["counts"],
                                    [(r["design_id"], r["rank"], r["final_area"])
                                     for r in summary["smart"]]])
    return result


# The child of --kernels: the command under a listener on Numba's compile events.
_KERNELS_CHILD = r"""
import json, sys, time
from numba.core import event

rows, stack = [], []

class Listener(event.Listener):
    def on_start(self, e):
        stack.append([time.thread_time(), 0.0, len(rows)])

    def on_end(self, e):
        t0, child, first = stack.pop()
        inclusive = time.thread_time() - t0
        if stack:
            stack[-1][1] += inclusive
        f = e.data["dispatcher"].py_func
        rows.append({"name": f"{f.__module__}.{f.__qualname__}", "args": str(e.data["args"]),
                     "exclusive": inclusive - child, "inclusive": inclusive,
                     "callees": len(rows) - first, "top": not stack})

event.register("numba:compile", Listener())
from samm.cli import main
rc = main(sys.argv[2:])
with open(sys.argv[1], "w") as f:
    json.dump(rows, f)
sys.exit(rc)
"""

SWEEP_MODULE = "samm.sweep._kernels"


def kernel_breakdown(src: Path, command: list[str], work: Path) -> None:
    """Run ``samm COMMAND`` cold under a compile listener; print where the compile time goes."""
    env = dict(os.environ, PYTHONPATH=str(src), NUMBA_CACHE_DIR=str(work / "cache-kernels"))
    env.pop("SAMM_JIT_CACHE", None)
    cmd = list(command)
    if cmd and cmd[0] == "optimize":
        cmd += ["--out", str(work / "run-kernels")]
    data = work / "compiles.json"
    t = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", _KERNELS_CHILD, str(data), *cmd],
                         capture_output=True, text=True, env=env, cwd=work, check=False)
    wall = time.perf_counter() - t
    if out.returncode != 0:
        raise SystemExit(f"samm {' '.join(cmd)} failed ({out.returncode}): {out.stderr[-2000:]}")
    rows = json.loads(data.read_text())
    total = sum(r["exclusive"] for r in rows)
    print(f"compilations: {len(rows)}, {total:.1f} s CPU compiling (cold run {wall:.1f} s wall)")
    by_module: dict[str, float] = {}
    for r in rows:
        mod = r["name"].rsplit(".", 1)[0] if r["name"].startswith("samm.") else "numba (library)"
        by_module[mod] = by_module.get(mod, 0.0) + r["exclusive"]
    print("  compile CPU by module (exclusive of callees):")
    for mod, sec in sorted(by_module.items(), key=lambda kv: -kv[1]):
        print(f"    {sec:7.2f} s {100 * sec / total:5.1f} %  {mod}")
    # a top-level compilation's inclusive time covers everything compiled for it
    sweep = sum(r["inclusive"] for r in rows if r["top"] and r["name"].startswith(SWEEP_MODULE))
    print(f"  the sweep kernels ({SWEEP_MODULE}, with their callees): {sweep:.1f} s,"
          f" {100 * sweep / max(total, 1e-9):.1f} % of the compile CPU")
    counts: dict[str, int] = {}
    for r in rows:
        if r["name"].startswith("samm."):
            counts[r["name"]] = counts.get(r["name"], 0) + 1
    twice = {n: k for n, k in counts.items() if k > 1}
    print("  samm functions compiled for more than one signature:"
          + ("".join(f"\n    {k}x {n}" for n, k in sorted(twice.items())) if twice else " none"))
    tops: dict[str, float] = {}
    for r in rows:
        if r["top"]:
            tops[r["name"]] = tops.get(r["name"], 0.0) + r["inclusive"]
    print("  first calls (top-level compilations, with everything compiled for them; the"
          " figures of samm._jit.FIRST_CALLS):")
    for name, sec in sorted(tops.items(), key=lambda kv: -kv[1])[:20]:
        print(f"    {sec:7.2f} s  {name}")
    print("  top compilations (exclusive / inclusive s):")
    for r in sorted(rows, key=lambda r: -r["exclusive"])[:15]:
        print(f"    {r['exclusive']:7.2f} / {r['inclusive']:7.2f}  {r['name']}")


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--against", metavar="REV", help="a revision to compare with (git archive)")
    p.add_argument("--rounds", type=int, default=1, help="alternating rounds (default 1)")
    p.add_argument("--kernels", action="store_true",
                   help="also a cold run under a compile listener: compile time per kernel")
    p.add_argument("command", nargs="*", help="the samm command and its arguments (after --;"
                   f" default: {' '.join(DEFAULT_COMMAND)})")
    args = p.parse_args()
    command = args.command or DEFAULT_COMMAND
    print(f"machine: {machine()}")
    print(f"command: samm {' '.join(command)}; {args.rounds} round(s)")
    with tempfile.TemporaryDirectory(prefix="samm-bench-cold-") as tmp:
        tmp = Path(tmp)
        trees = {"this tree": ROOT / "src"}
        if args.against:
            trees[args.against] = extract(args.against, tmp / "rev")
        times = {k: {"cold": [], "warm": [], "cold_cpu": [], "warm_cpu": []} for k in trees}
        keys = {}
        for r in range(args.rounds):
            for name, src in trees.items():
                print(f"  round {r + 1}, {name}: load average {os.getloadavg()[0]:.2f}",
                      flush=True)
                cache = tmp / f"cache-{len(keys)}-{r}-{name.replace(' ', '_')}"
                work = tmp / f"work-{r}-{name.replace(' ', '_')}"
                work.mkdir()
                cold = run_once(src, cache, command, work)
                warm = run_once(src, cache, command, work)
                times[name]["cold"].append(cold["wall"])
                times[name]["warm"].append(warm["wall"])
                times[name]["cold_cpu"].append(cold["cpu"])
                times[name]["warm_cpu"].append(warm["cpu"])
                keys.setdefault(name, set()).update({cold["key"], warm["key"]})
    for name, t in times.items():
        print(f"{name:>12}: cold {min(t['cold']):7.2f} s wall ({min(t['cold_cpu']):7.2f} s CPU),"
              f" warm {min(t['warm']):6.2f} s wall ({min(t['warm_cpu']):6.2f} s CPU)")
    if args.against:
        this, other = times["this tree"], times[args.against]
        for what in ("cold", "cold_cpu", "warm", "warm_cpu"):
            ratio = min(this[what]) / min(other[what])
            note = ""
            if what.startswith("cold"):
                note = f"  target <= {TARGET_RATIO}  {'PASS' if ratio <= TARGET_RATIO else 'MISS'}"
            print(f"ratio this tree / {args.against} ({what}, best): {ratio:.3f}{note}")
    if args.kernels:
        with tempfile.TemporaryDirectory(prefix="samm-bench-kernels-") as tmp:
            kernel_breakdown(ROOT / "src", command, Path(tmp))
    results = {frozenset(v) for v in keys.values()}
    if len(results) != 1 or len(next(iter(results))) != 1:
        print(f"ERROR: the runs disagree on the results: {keys}")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
