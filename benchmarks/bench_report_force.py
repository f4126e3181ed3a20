"""Benchmark: what the force layer's figures add to the study report.

The harris2010 default study is run twice, as it is and with the force layer
(``workspace.layers = ["force"]``, ``actuators.limit = 5``; the selection does not use it, so
both keep the same designs), and each report written with every figure drawn in this process
(``workers=0``, a second call: fonts and figure machinery warm). The force layer's report also
re-maps the kept designs with the layer and draws one force figure per kept design. Printed:
both reports' wall and CPU times and their ratio, and the time to draw and save one force figure
against one design figure (best of 3, the top design).

Target (issue 15: "keep it cheap"): a force figure costs no more than the design figure beside
it (ratio <= 1).

Run: ``python benchmarks/bench_report_force.py``.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

from _common import best_of, machine, verdict
from samm.analysis.evaluation import evaluate
from samm.plotting import design_figure, force_figure
from samm.report import _matching_workspace, load_run, write_report
from samm.report._render import save_figure_files
from samm.report.figures import style
from samm.runs import run_design_space, run_study
from samm.study import actuator_bounds, load_study

FORCE = ['workspace.layers=["force"]', "actuators.limit=5"]
TARGET_RATIO = 1.0


def _timed(fn):
    t0, c0 = time.perf_counter(), time.process_time()
    out = fn()
    return out, (time.perf_counter() - t0, time.process_time() - c0)


def main() -> int:
    print(f"machine: {machine()}")
    with tempfile.TemporaryDirectory(prefix="samm-bench-report-force-") as tmp:
        times = {}
        for name, overrides in (("plain", []), ("force", FORCE)):
            run = Path(tmp) / name
            result = run_study(load_study(overrides=overrides), run, progress=False)
            c = result.summary.to_json()["counts"]
            write_report(run, workers=0)  # first call: warm up
            _, times[name] = _timed(lambda run=run: write_report(run, workers=0))
            n_figs = len(list((run / "figures").glob("*.png")))
            print(f"{name:5}: {c['designs']:,} designs -> {c['smart']} kept; report"
                  f" (workers=0, second call) {times[name][0]:6.2f} s wall,"
                  f" {times[name][1]:5.2f} s CPU, {n_figs} figures")
        print(f"report with the force layer / without: {times['force'][0] / times['plain'][0]:.2f}"
              " (wall)")

        run = load_run(Path(tmp) / "force")
        space = run_design_space(run.study, run.smart)
        row = {k: run.smart[k][0] for k in run.smart}
        d = int(row["design_id"])
        ev = evaluate(space.mechanism(d), run.study.workspace,
                      step=run.study.workspace.final_h_step)
        j = _matching_workspace(ev.workspaces, row)
        limit = actuator_bounds(run.study)
        folder = Path(tmp) / "one"
        folder.mkdir()
        with style():
            t_force = best_of(lambda: save_figure_files(
                force_figure(ev, j, limit, units=run.units, title="t"), folder, "f"), 3)
            t_design = best_of(lambda: save_figure_files(
                design_figure(ev, j, units=run.units, title="t"), folder, "d"), 3)
        ratio = t_force / t_design
        print(f"one figure, drawn and saved (PNG + SVG), design {d}: force {t_force * 1e3:.0f} ms,"
              f" design {t_design * 1e3:.0f} ms; ratio {ratio:.2f}   target <= {TARGET_RATIO:g}"
              f"  {verdict(ratio, TARGET_RATIO)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
