"""docs/tutorial.md runs as written, and says what its runs print.

Its code blocks run in the page's order in one temporary directory, as in tests/test_readme.py:
every ``samm`` line of a shell block (a ``samm`` on the PATH that is this tree's
``python -m samm``) but the explorer's, and every Python block. The funnels the page quotes
(```text blocks) are the ones the runs print, and the designs it picks are the ones each run
ranks first.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from test_readme import blocks, commands, shim  # noqa: F401 - shim is a fixture

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "tutorial.md"
SRC = str(ROOT / "src")
NOT_RUN = {r"^samm explore\b": "a web server that runs until stopped"}
# the designs the page picks, per run directory
PICKED = {"runs/pantograph": 85, "runs/3rpr": 827}


def _blocks():
    return blocks(PAGE.read_text(encoding="utf-8"))


def test_the_tutorial_has_the_steps_of_a_design_to_a_drawing():
    cmds = [c for lang, body in _blocks() if lang == "sh" for c in commands(body)]
    assert all(c.split()[0] == "samm" for c in cmds), cmds
    verbs = [c.split()[1] for c in cmds]
    for verb in ("preset", "optimize", "datasheet", "certify", "export", "explore"):
        assert verb in verbs, verb
    for run, design in PICKED.items():  # each run's design goes through the last three steps
        for verb in ("datasheet", "certify", "export"):
            assert any(c.startswith(f"samm {verb} {run} --design {design}") for c in cmds), (
                verb, run)
    assert sum(c.startswith("samm export") and "--code c" in c for c in cmds) == 2
    assert "is being added" not in (ROOT / "docs" / "design-your-own.md").read_text("utf-8")


@pytest.mark.slow
def test_the_tutorial_runs_as_written(tmp_path, shim):  # noqa: F811 - the fixture
    work = tmp_path / "work"
    work.mkdir()
    env = {**os.environ, "PYTHONPATH": SRC, "PATH": f"{shim}{os.pathsep}{os.environ['PATH']}",
           "MPLBACKEND": "Agg"}
    printed, quoted = [], []
    for lang, body in _blocks():
        if lang == "text":
            quoted.append(body.strip())
            continue
        if lang == "python":
            done = subprocess.run([sys.executable, "-c", body], cwd=work, env=env,
                                  capture_output=True, text=True, timeout=600, check=False)
            assert done.returncode == 0, f"{body}\n{done.stderr[-3000:]}"
            printed.append(done.stdout)
            continue
        assert lang == "sh", lang
        for cmd in commands(body):
            if any(re.match(p, cmd) for p in NOT_RUN):
                continue
            done = subprocess.run(["bash", "-c", f"set -o pipefail; {cmd}"], cwd=work, env=env,
                                  capture_output=True, text=True, timeout=900, check=False)
            assert done.returncode == 0, f"{cmd}\n{done.stdout[-2000:]}\n{done.stderr[-2000:]}"
            printed.append(done.stdout)
    out = "\n".join(printed)
    assert len(quoted) == 2, quoted
    for q in quoted:  # the funnels as printed
        assert q in out, q
    assert (work / "my-pantograph.toml").read_text("utf-8").startswith("#")
    assert (work / "pantograph-base.png").stat().st_size > 0

    from samm import FinishedRun

    for run, design in PICKED.items():
        assert (work / run / "report.html").is_file()
        top = FinishedRun(work / run).to_pandas("smart")
        assert int(top.loc[top["rank"] == 1, "design_id"].iloc[0]) == design, run
        export = work / run / f"export-design-{design}"
        for name in (f"design-{design}.svg", f"design-{design}.dxf", f"design-{design}.json",
                     f"design-{design}.csv", f"design-{design}-parts.csv",
                     f"design-{design}-holes.csv", f"design-{design}-datasheet.md",
                     "samm_design.h", "samm_design.c"):
            assert (export / name).stat().st_size > 0, name
        holes = (export / f"design-{design}-holes.csv").read_text("utf-8")
        assert ",0.01,m," in holes or ",0.875,in," in holes  # drilled at [build] joint_diameter
    assert f"design {PICKED['runs/pantograph']} (inner): certified" in out
    assert f"design {PICKED['runs/3rpr']} (inner): certified" in out
    assert (work / "runs/3rpr/export-design-827/design-827.pdf").stat().st_size > 0
    # the numbers the page quotes from the datasheets
    text = PAGE.read_text("utf-8")
    for quote in ("usable area: 0.02329 m²", "least over the workspace: 1.548 N",
                  "mean: 1.844 N", "0.1 to 90.1 deg at every location",
                  "usable area: 20.07 in²",
                  # the largest workspace is not buildable at the final step: ranked last
                  "design 3744 (workspace 0): its links come closer than build.link_width at"
                  " the final step"):
        assert quote in out, quote
    for quote in ("0.02329 m²", "1.548 N", "20.07 in²", "24.66 in²"):
        assert quote in text, quote
