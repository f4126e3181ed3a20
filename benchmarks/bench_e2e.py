"""Benchmark: every command of issue 32's table, end to end, in fresh processes.

Each command runs as its own ``python -m samm ...`` child process, as a user types it. Warm:
after one warm-up run (the Numba kernels compiled and cached next to the sources, the files in
the page cache), the best of ``--rounds`` runs. Cold (``--cold``): one run with a fresh, empty
Numba cache directory (``NUMBA_CACHE_DIR``), as the first run after ``pip install``; this
compiles every kernel the command uses, so it is slow (tens of seconds per command) and off by
default. For each run it records the wall time (``time.perf_counter`` around the child), the
child's CPU time and peak RSS (``os.wait4``'s resource usage of that one child), and for
``optimize`` the work (designs swept, designs kept) and the in-process totals the command
prints (summary.json's timings: sweep, selection, final stage, total, compile/load), so the
table shows what the start-up, the report and the first-call costs add to the computation.

It prints a table beside issue 32's targets; it asserts nothing (the exit status is 0 whatever
the times). On a machine shared with other work, compare the CPU column, and rerun.

Run: ``python benchmarks/bench_e2e.py [--rounds N] [--cold] [--only NAME ...] [--list]``,
e.g. ``python benchmarks/bench_e2e.py --only version export`` or
``python benchmarks/bench_e2e.py --cold --only first-run``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SRC = ROOT / "src"
TIME = "/usr/bin/time"  # GNU time: the child's CPU time and peak RSS


@dataclass(frozen=True)
class Command:
    """One row of the table: ``samm ARGS`` (``{out}``: a fresh run directory; ``{run}`` and
    ``{design}``: the top design of a finished harris2010 run), what it does and its targets
    (seconds, warm and cold; MB of peak RSS)."""

    name: str
    args: tuple[str, ...]
    work: str
    warm_s: float | None = None
    cold_s: float | None = None
    rss_mb: float | None = None
    cold_only: bool = False
    needs_run: bool = False


COMMANDS = (
    Command("version", ("--version",), "none", warm_s=0.15),
    Command("help", ("--help",), "none"),
    Command("preset-list", ("preset", "list"), "none"),
    Command("optimize", ("optimize", "--out", "{out}", "--json"),
            "harris2010, 6,657 designs, with the report", warm_s=2.0, rss_mb=300.0),
    Command("haply-2diy", ("optimize", "--preset", "haply-2diy", "--out", "{out}", "--json"),
            "27 designs, with the report", warm_s=1.5),
    Command("rrr3-demo", ("optimize", "--preset", "rrr3-demo", "--out", "{out}", "--json"),
            "27 designs, with the report", warm_s=1.5),
    Command("h-step-0.3", ("optimize", "--set", "workspace.h_step=0.3", "--out", "{out}",
                           "--json"),
            "harris2010 at the 0.3 step, with the report"),
    Command("export", ("export", "{run}", "--design", "{design}", "--out", "{out}", "--force"),
            "one design (sheet, SVG, DXF, parts, datasheet)", warm_s=1.0, needs_run=True),
    Command("first-run", ("optimize", "--out", "{out}", "--json"),
            "harris2010 with an empty Numba cache (first run after install)", cold_s=20.0,
            cold_only=True),
)


def _child(args: list[str], cwd: Path, cache: Path | None, *, code: str | None = None) -> dict:
    """Run ``python -m samm ARGS`` (or ``python -c CODE``); its wall and CPU seconds, peak RSS
    (MB) and stdout.

    The child runs under ``/usr/bin/time`` (a small process): a child forked straight from this
    one would count this process's memory in its peak RSS (Linux keeps the high-water mark
    across ``exec``).
    """
    env = dict(os.environ, PYTHONPATH=str(SRC))
    env.pop("SAMM_JIT_CACHE", None)
    if cache is not None:
        env["NUMBA_CACHE_DIR"] = str(cache)
    else:
        env.pop("NUMBA_CACHE_DIR", None)
    python = [sys.executable, "-c", code] if code is not None else [sys.executable, "-m", "samm"]
    with tempfile.NamedTemporaryFile("r", suffix=".time") as usage:
        t = time.perf_counter()
        done = subprocess.run([TIME, "-f", "%U %S %M", "-o", usage.name, *python, *args],
                              capture_output=True, text=True, env=env, cwd=cwd, check=False)
        wall = time.perf_counter() - t
        user, system, rss_kb = usage.read().split()[-3:]
    if done.returncode != 0:
        raise RuntimeError(f"samm {' '.join(args)} failed ({done.returncode}):"
                           f" {done.stderr[-1500:]}")
    return {"wall": wall, "cpu": float(user) + float(system), "rss_mb": int(rss_kb) / 1024,
            "stdout": done.stdout}


def _in_process(stdout: str) -> dict | None:
    """An ``optimize --json`` summary's work and timings."""
    try:
        s = json.loads(stdout)
    except ValueError:
        return None
    if not isinstance(s, dict) or "timings" not in s:
        return None
    return {"designs": s["counts"]["designs"], "kept": s["counts"]["smart"], **s["timings"]}


def _top_design(run: Path) -> int:
    import pyarrow.parquet as pq

    t = pq.read_table(run / "smart.parquet", columns=["design_id", "rank"]).to_pydict()
    return int(min(zip(t["rank"], t["design_id"], strict=True))[1])


def _argv(cmd: Command, work: Path, n: int, run: Path | None, design: int | None) -> list[str]:
    out = work / f"{cmd.name}-{n}"
    return [a.format(out=out, run=run, design=design) for a in cmd.args]


def measure(cmd: Command, work: Path, rounds: int, cold: bool, run, design) -> dict:
    """The command's cold run (with ``cold``) and best warm run (unless cold-only)."""
    result: dict = {}
    n = 0
    if cold or cmd.cold_only:
        cache = Path(tempfile.mkdtemp(prefix="numba-cold-", dir=work))
        result["cold"] = _child(_argv(cmd, work, n, run, design), work, cache)
        n += 1
    if not cmd.cold_only:
        _child(_argv(cmd, work, n, run, design), work, None)  # warm-up
        n += 1
        runs = []
        for _ in range(rounds):
            runs.append(_child(_argv(cmd, work, n, run, design), work, None))
            n += 1
        result["warm"] = min(runs, key=lambda r: r["wall"])
    return result


def _fmt(x, spec=".2f", unit=" s") -> str:
    return "-" if x is None else f"{x:{spec}}{unit}"


def _verdict(value, target) -> str:
    if target is None or value is None:
        return ""
    return "PASS" if value <= target else "MISS"


def report(rows: list[tuple[Command, dict]]) -> None:
    head = (f"{'command':<12} {'work':<46} {'run':<5} {'wall':>8} {'cpu':>8} {'RSS':>8}"
            f" {'in-process (sweep/sel/final/total/compile)':>44} {'target':>14}")
    print(head)
    print("-" * len(head))
    for cmd, res in rows:
        for kind in ("cold", "warm"):
            r = res.get(kind)
            if r is None:
                continue
            ip = _in_process(r["stdout"])
            inproc = ("" if ip is None else
                      f"{ip['designs']} -> {ip['kept']} kept: {ip['sweep_s']:.2f}/"
                      f"{ip['selection_s']:.2f}/{ip['final_s']:.2f}/{ip['total_s']:.2f}/"
                      f"{ip['compile_s']:.2f}")
            target_s = cmd.cold_s if kind == "cold" else cmd.warm_s
            target = []
            if target_s is not None:
                target.append(f"<={target_s:g} s {_verdict(r['wall'], target_s)}")
            if cmd.rss_mb is not None and kind == "warm":
                target.append(f"<={cmd.rss_mb:g} MB {_verdict(r['rss_mb'], cmd.rss_mb)}")
            print(f"{cmd.name:<12} {cmd.work[:46]:<46} {kind:<5} {_fmt(r['wall']):>8}"
                  f" {_fmt(r['cpu']):>8} {_fmt(r['rss_mb'], '.0f', ' MB'):>8} {inproc:>44}"
                  f" {', '.join(target):>14}")
    print("\nwall: the whole process (Python's start, imports, the command, the report);"
          " in-process: the timings the command prints (summary.json), seconds;"
          " targets: issue 32's (warm unless 'cold'); import samm <= 80 MB:"
          f" {_import_rss():.0f} MB here.")


def _import_rss() -> float:
    """Peak RSS of ``python -c "import samm"``, MB."""
    return _child([], ROOT, None, code="import samm")["rss_mb"]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3, help="warm runs per command (best)")
    parser.add_argument("--cold", action="store_true",
                        help="also run each command once with an empty Numba cache (slow)")
    parser.add_argument("--only", nargs="+", metavar="NAME", help="run only these commands")
    parser.add_argument("--list", action="store_true", help="name the commands and exit")
    args = parser.parse_args(argv)
    if args.list:
        for c in COMMANDS:
            print(f"{c.name:<12} samm {' '.join(c.args)}   ({c.work})")
        return 0
    known = {c.name for c in COMMANDS}
    chosen = [c for c in COMMANDS if args.only is None or c.name in args.only]
    unknown = sorted(set(args.only or ()) - known)
    if unknown:
        parser.error(f"unknown command(s) {', '.join(unknown)} (known: {', '.join(known)})")
    sys.path.insert(0, str(SRC))
    from _common import machine

    print(machine(), f"load average {os.getloadavg()[0]:.2f}")
    with tempfile.TemporaryDirectory(prefix="samm-bench-e2e-") as tmp:
        work = Path(tmp)
        run = design = None
        if any(c.needs_run for c in chosen):
            run = work / "harris2010-run"
            _child(["optimize", "--out", str(run), "--no-report"], work, None)
            design = _top_design(run)
        rows = [(c, measure(c, work, args.rounds, args.cold, run, design)) for c in chosen]
    report(rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
