"""Benchmark: ``samm export`` of one design (issue 29: <= 1 s warm).

For a couple of presets (a small run of each, made once into the system's temporary folder),
the top-ranked design is exported: the whole process ``python -m samm export RUN --design ID``
(best of the rounds after one warm-up run, so the Numba cache is compiled and the files are in
the page cache), and in one process :func:`samm.exports.export_files` (best of the rounds after
a first call), split into its parts (the design sheet with its re-mapping and statics, the
layout, the SVG, the DXF). The whole process also counts Python's start and samm's imports
(NumPy, Numba, ezdxf) and loading the compiled kernels from the cache, which the in-process
figure does not.

Run: ``python benchmarks/bench_export.py [--rounds N]``.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _common import machine, verdict

ROOT = Path(__file__).resolve().parent.parent
TARGET_S = 1.0
PRESETS = {
    "harris2010": ["workspace.h_step=1.76", "workspace.final_h_step=0.3", "design.q_step=2.2",
                   "design.r_step=4.4"],
    "haply-2diy": [],
    "rrr3-demo": [],
}


def _run(name: str, base: Path) -> Path:
    from samm.runs import run_study
    from samm.study import load_study

    out = base / name
    # a run made before the runs stored their kept designs' final maps (RUN/final/) would time
    # the export's re-mapping of the design (and its kernels), not the export: made again
    if not (out / "summary.json").exists() or not (out / "final").is_dir():
        shutil.rmtree(out, ignore_errors=True)
        run_study(load_study(preset=name, overrides=PRESETS[name]), out, progress=False)
    return out


def _top(run: Path) -> int:
    import numpy as np
    import pyarrow.parquet as pq

    t = pq.read_table(run / "smart.parquet").to_pydict()
    return int(t["design_id"][int(np.argmin(t["rank"]))])


def _process(run: Path, design: int, out: Path) -> float:
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    t = time.perf_counter()
    subprocess.run([sys.executable, "-m", "samm", "export", str(run), "--design", str(design),
                    "--out", str(out), "--force"], check=True, env=env,
                   stdout=subprocess.DEVNULL)
    return time.perf_counter() - t


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    sys.path.insert(0, str(ROOT / "src"))
    from samm.exports import drawing_views, dxf_bytes, export_files, layout_drawing, svg_drawing
    from samm.exports.sheet import design_sheet

    base = Path(tempfile.gettempdir()) / "samm-bench-export"
    print(machine())
    for name in PRESETS:
        run = _run(name, base)
        design = _top(run)
        out = base / f"{name}-out"
        _process(run, design, out)  # warm-up
        whole = min(_process(run, design, out) for _ in range(args.rounds))
        export_files(run, design)
        inproc, parts = float("inf"), {}
        for _ in range(args.rounds):
            t0 = time.perf_counter()
            sheet, mech, pose = design_sheet(run, design)
            t1 = time.perf_counter()
            drw = layout_drawing(sheet, drawing_views(sheet, mech, pose))
            t2 = time.perf_counter()
            svg_drawing(sheet, drw)
            t3 = time.perf_counter()
            dxf_bytes(sheet, drw)
            t4 = time.perf_counter()
            t = time.perf_counter()
            export_files(run, design)
            total = time.perf_counter() - t
            if total < inproc:
                inproc = total
                parts = {"sheet": t1 - t0, "layout": t2 - t1, "svg": t3 - t2, "dxf": t4 - t3}
        split = ", ".join(f"{k} {v:.3f}" for k, v in parts.items())
        print(f"{name} design {design}: whole process {whole:.2f} s"
              f" [{verdict(whole, TARGET_S)} <= {TARGET_S:g} s]; in process {inproc:.3f} s"
              f" [{verdict(inproc, TARGET_S)}] ({split})")


if __name__ == "__main__":
    main()
