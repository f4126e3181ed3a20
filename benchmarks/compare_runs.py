"""Check that two trees give bit-identical run results: tables and summary.json.

Runs ``samm optimize --no-report`` of each preset (with optional ``--set`` overrides) into a
directory (``run``), or compares two such directories (``compare``): every Parquet table
(``candidates``, ``pareto``, ``smart``) column by column, bitwise (NaN equal to NaN), and
``summary.json`` with its timings left out (they differ run to run).

Run: ``python benchmarks/compare_runs.py run OUTDIR`` (the tree on ``PYTHONPATH``), then
``python benchmarks/compare_runs.py compare DIR_A DIR_B``; exit 1 when they differ.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

CASES = {
    "harris2010": [],
    "harris2010-h03": ["--set", "workspace.h_step=0.3"],
    "rrr3-demo": ["--preset", "rrr3-demo"],
    "haply-2diy": ["--preset", "haply-2diy"],
    "prr3-demo": ["--preset", "prr3-demo"],
    "serial2r-demo": ["--preset", "serial2r-demo"],
    "desktop-pantograph": ["--preset", "desktop-pantograph"],
}
TABLES = ("candidates.parquet", "pareto.parquet", "smart.parquet")
TIMINGS = "timings"


def run(out: Path, names: list[str]) -> None:
    out.mkdir(parents=True, exist_ok=True)
    for name in names:
        args = [sys.executable, "-m", "samm", "optimize", "--no-report", *CASES[name],
                "--out", str(out / name)]
        print("$", " ".join(args[1:]), flush=True)
        done = subprocess.run(args, capture_output=True, text=True, env=dict(os.environ))
        if done.returncode != 0:
            raise SystemExit(done.stderr[-3000:])
        print("\n".join(line for line in done.stdout.splitlines() if line.startswith("time")))


def _strip(obj):
    if isinstance(obj, dict):
        return {k: _strip(v) for k, v in obj.items() if k != TIMINGS}
    if isinstance(obj, list):
        return [_strip(v) for v in obj]
    return obj


def _same_column(a, b) -> bool:
    a, b = a.to_numpy(zero_copy_only=False), b.to_numpy(zero_copy_only=False)
    if a.dtype != b.dtype or a.shape != b.shape:
        return False
    if a.dtype.kind == "f":
        return bool(np.array_equal(a.view(np.uint64), b.view(np.uint64)))
    return bool(np.array_equal(a, b))


def compare(a: Path, b: Path) -> int:
    import pyarrow.parquet as pq

    bad = 0
    for case in sorted(p.name for p in a.iterdir() if p.is_dir()):
        if not (b / case).is_dir():
            print(f"{case}: missing in {b}")
            bad += 1
            continue
        diffs = []
        for t in TABLES:
            ta, tb = pq.read_table(a / case / t), pq.read_table(b / case / t)
            if ta.column_names != tb.column_names:
                diffs.append(f"{t}: columns {ta.column_names} != {tb.column_names}")
                continue
            diffs += [f"{t}:{c}" for c in ta.column_names
                      if not _same_column(ta.column(c), tb.column(c))]
        sa = _strip(json.loads((a / case / "summary.json").read_text()))
        sb = _strip(json.loads((b / case / "summary.json").read_text()))
        for k in sorted(set(sa) | set(sb)):
            if sa.get(k) != sb.get(k) and k not in {"run", "created", "samm_version"}:
                diffs.append(f"summary.json:{k}")
        print(f"{case}: {'identical' if not diffs else 'DIFFERENT ' + ', '.join(diffs)}")
        bad += bool(diffs)
    return 1 if bad else 0


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("out", type=Path)
    r.add_argument("cases", nargs="*", default=list(CASES))
    c = sub.add_parser("compare")
    c.add_argument("a", type=Path)
    c.add_argument("b", type=Path)
    args = p.parse_args()
    if args.cmd == "run":
        run(args.out, args.cases)
        return 0
    return compare(args.a, args.b)


if __name__ == "__main__":
    sys.exit(main())
