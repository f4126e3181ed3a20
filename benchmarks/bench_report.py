"""Benchmark: the study report of the full harris2010 default study.

Target (issue: the report): ``write_report`` for the default study (6,657 designs; its reduced
set re-mapped and drawn, every figure as PNG and SVG) in <= 5 s, measured as ``samm optimize``
meets it: first call in the process, right after the study ran. A second call (fonts and
figure machinery warm) and a call drawing everything in this one process (``workers=0``) are
shown beside it.

Run: ``python benchmarks/bench_report.py``.
"""

from __future__ import annotations

import shutil
import sys
import tempfile
import time
from pathlib import Path

from _common import machine, verdict
from samm.config import load_study
from samm.pipeline import run_study
from samm.report import write_report
from samm.report._render import default_workers

TARGET_S = 5.0


def _timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0


def main() -> int:
    print(f"machine: {machine()}")
    with tempfile.TemporaryDirectory(prefix="samm-bench-report-") as tmp:
        run = Path(tmp) / "harris2010"
        result, t_study = _timed(lambda: run_study(load_study(), run, progress=False))
        c = result.summary["counts"]
        n = c["smart"]
        print(f"study harris2010: {c['designs']:,} designs -> {c['workspaces']:,} workspaces ->"
              f" {c['post_threshold']:,} -> {c['pareto']:,} Pareto -> {n} kept"
              f" (run_study {t_study:.2f} s)")
        print(f"design figures: {n}; worker processes: {default_workers(n)}")
        path, t_first = _timed(lambda: write_report(run))
        _, t_warm = _timed(lambda: write_report(run))
        serial = Path(tmp) / "serial"
        shutil.copytree(run, serial, ignore=shutil.ignore_patterns("figures", "report.html"))
        _, t_serial = _timed(lambda: write_report(serial, workers=0))
        figs = sorted((run / "figures").iterdir())
        size = sum(p.stat().st_size for p in figs)
        print(f"report: {path.stat().st_size / 1e6:.2f} MB page, {len(figs)} figure files"
              f" ({size / 1e6:.2f} MB)")
        print(f"  write_report, first call : {t_first:6.2f} s   target <= {TARGET_S:g} s"
              f"  {verdict(t_first, TARGET_S)}")
        print(f"  write_report, second call: {t_warm:6.2f} s")
        print(f"  write_report, workers=0  : {t_serial:6.2f} s   (everything in this process)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
