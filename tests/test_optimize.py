"""`samm optimize` end to end: counts, tables and ranks checked against brute force."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pyarrow.parquet as pq
import pytest

from samm.analysis.evaluation import evaluate
from samm.cli import main
from samm.designs import design_space
from samm.study import load_study

# The objectives and normalization these tests check are pinned here, not taken from the preset.
SMALL = ["--set", "workspace.h_step=0.8", "--set", "workspace.final_h_step=0.4",
         "--set", "design.q_step=2.2", "--set", "design.r_step=4.4",
         "--set", "selection.thresholds={area={min=4.0}}",
         "--set", 'selection.objectives=["area:max", "compactness:min", "mean:max", "std:min"]',
         "--set", "selection.normalize=true"]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("run") / "study"
    code = main(["optimize", *SMALL, "--out", str(out), "--json", "--no-progress", "--no-report"])
    assert code == 0
    return out


def _columns(path):
    t = pq.read_table(path)
    return {n: t.column(n).to_numpy() for n in t.column_names}


def _brute_front(F):
    keep = []
    for i in range(len(F)):
        dominated = np.any(np.all(F[i] >= F, axis=1) & np.any(F[i] > F, axis=1))
        duplicate_before = np.any(np.all(F[:i] == F[i], axis=1))
        if not dominated and not duplicate_before:
            keep.append(i)
    return np.array(keep, dtype=int)


def test_outputs_and_counts(run):
    summary = json.loads((run / "summary.json").read_text())
    c = summary["counts"]
    assert set(c) == {"designs", "workspaces", "post_threshold", "pareto", "smart"}
    assert set(summary["timings"]) >= {"sweep_s", "selection_s", "final_s", "total_s"}
    cand = _columns(run / "candidates.parquet")
    pareto = _columns(run / "pareto.parquet")
    smart = _columns(run / "smart.parquet")
    assert c["workspaces"] == len(cand["design_id"])
    assert c["pareto"] == len(pareto["design_id"])
    assert c["smart"] == len(smart["design_id"])
    assert 0 < c["smart"] <= c["pareto"] <= c["post_threshold"] <= c["workspaces"]
    assert list(pareto) == list(cand)  # same columns
    for col in ("final_area", "final_compactness", "ratio_area", "score", "rank"):
        assert col in smart


def test_pareto_set_is_the_brute_force_front_of_the_thresholded_candidates(run):
    cand = _columns(run / "candidates.parquet")
    post = np.flatnonzero(cand["area"] >= 4.0)
    F = np.column_stack([-cand["area"][post], cand["compactness"][post],
                         -cand["mean"][post], cand["std"][post]])
    expected = post[_brute_front(F)]
    pareto = _columns(run / "pareto.parquet")
    got = set(zip(pareto["design_id"].tolist(), pareto["workspace"].tolist(), strict=True))
    want = set(zip(cand["design_id"][expected].tolist(), cand["workspace"][expected].tolist(),
                   strict=True))
    assert got == want


def test_smart_set_is_re_mapped_and_ranked(run):
    smart = _columns(run / "smart.parquet")
    pareto = _columns(run / "pareto.parquet")
    pareto_keys = set(zip(pareto["design_id"].tolist(), pareto["workspace"].tolist(),
                          strict=True))
    study = load_study(overrides=SMALL[1::2])
    space = design_space(study)
    for i, d in enumerate(smart["design_id"]):
        assert (int(d), int(smart["workspace"][i])) in pareto_keys
        ws = evaluate(space.mechanism(int(d)), study.workspace, step=0.4).workspaces
        j = np.flatnonzero((ws.area_points == smart["final_area_points"][i])
                           & (ws.sign == smart["sign"][i]))
        assert len(j) >= 1
        np.testing.assert_allclose(ws.compactness[j[0]], smart["final_compactness"][i])
    np.testing.assert_array_equal(smart["rank"], np.arange(1, len(smart["rank"]) + 1))
    assert smart["score"][0] == pytest.approx(1.0)
    assert np.all(np.diff(smart["score"]) <= 1e-12)
    # ratio to the best: the best final area has ratio 1
    best = np.argmax(smart["final_area"])
    assert smart["ratio_area"][best] == pytest.approx(1.0)


def test_weights_change_the_ranking(tmp_path):
    out_a, out_b = tmp_path / "a", tmp_path / "b"
    assert main(["optimize", *SMALL, "--out", str(out_a), "--no-progress", "--no-report"]) == 0
    assert main(["optimize", *SMALL, "--set", "selection.weights={compactness=20}",
                 "--out", str(out_b), "--no-progress", "--no-report"]) == 0
    a = _columns(out_a / "smart.parquet")
    b = _columns(out_b / "smart.parquet")
    assert sorted(a["design_id"].tolist()) == sorted(b["design_id"].tolist())
    top_b = int(np.argmax(b["score"]))
    # with shape weighted 20x, the top design has the best (lowest) compactness
    assert b["final_compactness"][top_b] == pytest.approx(np.min(b["final_compactness"]))


@pytest.mark.slow
def test_table_output(capsys, tmp_path):
    assert main(["optimize", *SMALL, "--out", str(tmp_path / "r"), "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert "report:" in out
    assert (tmp_path / "r" / "report.html").exists()
    assert "Pareto-optimal" in out
    assert "rank" in out
    assert "results in" in out


@pytest.mark.slow
def test_no_arguments_runs_the_default_study_into_results(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "samm", "optimize"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    runs = list((tmp_path / "results").glob("harris2010-*"))
    assert len(runs) == 1
    assert str(runs[0].relative_to(tmp_path)) in proc.stdout
    summary = json.loads((runs[0] / "summary.json").read_text())
    assert summary["counts"]["designs"] == 6657
    assert summary["counts"]["smart"] >= 1


def test_stage_timings_leave_out_kernel_compilation(tmp_path, monkeypatch):
    """Seconds spent compiling or loading kernels during the selection and the final stage
    (the compile clock, here a fake one that jumps by 1000 s and 2000 s) are taken out of those
    stages' timings and added to compile_s, not counted as their work."""
    from samm.runs import finish

    ticks = iter([0.0, 1000.0, 3000.0])
    monkeypatch.setattr(finish, "compile_seconds", lambda: next(ticks))
    out = tmp_path / "study"
    assert main(["optimize", *SMALL, "--out", str(out), "--json", "--no-progress",
                 "--no-report"]) == 0
    t = json.loads((out / "summary.json").read_text())["timings"]
    assert -1000.0 < t["selection_s"] < -1000.0 + t["total_s"]
    assert -2000.0 < t["final_s"] < -2000.0 + t["total_s"]
    assert t["compile_s"] >= 3000.0
