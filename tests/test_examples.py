"""The scripts under examples/ run as a user would run them, and print what they say."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
SRC = str(ROOT / "src")


def _run(script: str, *args: str, cwd: Path) -> str:
    done = subprocess.run([sys.executable, str(EXAMPLES / script), *args], cwd=cwd,
                          env={**os.environ, "PYTHONPATH": SRC}, capture_output=True,
                          text=True, timeout=900, check=False)
    assert done.returncode == 0, done.stderr[-3000:]
    return done.stdout


def test_every_example_is_tested():
    assert {p.name for p in EXAMPLES.glob("*.py")} == {"kinematics.py", "desktop_study.py"}


@pytest.mark.slow
def test_kinematics_example(tmp_path):
    out = _run("kinematics.py", cwd=tmp_path)
    assert "assembly modes" in out
    assert out.splitlines()[-1].startswith("tracked pose: [5.05  2.9   0.625]")
    assert list(tmp_path.iterdir()) == []  # writes nothing


@pytest.mark.slow
def test_desktop_study_example_matches_the_cli(tmp_path):
    from samm.runs import run_study
    from samm.study import load_study

    out = _run("desktop_study.py", str(tmp_path / "run"), cwd=tmp_path)
    assert out.splitlines()[0] == "desktop-mm: unit mm"
    # the same study run here directly gives the same funnel and ranking
    result = run_study(load_study(EXAMPLES / "desktop-mm.toml"), tmp_path / "direct",
                       progress=False)
    c = result.summary.to_json()["counts"]
    assert (f"{c['designs']} designs -> {c['workspaces']} workspaces -> {c['post_threshold']}"
            f" after thresholds -> {c['pareto']} Pareto-optimal -> {c['smart']} kept") in out
    top = result.summary.to_json()["smart"][0]
    assert f"rank 1: design {top['design_id']}, area {top['final_area']:.0f} mm²" in out
    # the thesis's device scaled to mm keeps the thesis study's counts up to the workspaces;
    # its [build] sizes (issue 28) then keep the buildable ones only
    assert (c["designs"], c["workspaces"]) == (6657, 3171)
    assert c["post_threshold"] < 587
    # without [build], the thesis study's counts up to the Pareto front
    import tomllib

    from samm.study import study_from_tables

    tables = tomllib.loads((EXAMPLES / "desktop-mm.toml").read_text("utf-8"))
    assert tables.pop("build")
    exact = run_study(study_from_tables(tables), tmp_path / "exact", progress=False)
    e = exact.summary.to_json()["counts"]
    assert (e["designs"], e["workspaces"], e["post_threshold"], e["pareto"]) == (
        6657, 3171, 587, 72)
