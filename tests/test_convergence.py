"""Grid convergence of the kept set: the functions against brute force, and a study whose kept
set is unstable between its sweep step and its final step, reported in summary.json, the
smart table, the CLI and the report; ``--convergence`` and the overlap of two kept sets."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from samm import selection as sel
from samm.analysis.evaluation import evaluate
from samm.cli import main
from samm.designs import design_space
from samm.report import write_report
from samm.runs import run_study
from samm.selection.convergence import (
    grid_convergence,
    jaccard,
    non_dominated,
    relative_change,
    step_scaled,
)
from samm.study import differing_keys, load_study

pq = pytest.importorskip("pyarrow.parquet")

OBJECTIVES = ["area", "compactness", "mean", "std"]
# 891 designs swept at the coarse 1.76 and re-mapped at 0.4: several kept designs are dominated
# by other kept designs once re-mapped (the kept set is unstable).
UNSTABLE = ["design.q_step=2.2", "design.r_step=4.4", "workspace.h_step=1.76",
            "workspace.final_h_step=0.4",
            'selection.objectives=["area:max", "compactness:min", "mean:max", "std:min"]',
            "selection.normalize=true", "selection.delta_t=0.0245", "selection.delta_r=0.5",
            "selection.thresholds={area={min=4.0}}"]


def _columns(path, columns=None):
    t = pq.read_table(path, columns=columns)
    return {n: t.column(n).to_numpy() for n in t.column_names}


def _brute_dominated_by(F):
    """For each row, the rows that dominate it (plain loops)."""
    out = []
    for i in range(len(F)):
        out.append([j for j in range(len(F)) if j != i
                    and all(F[j][k] <= F[i][k] for k in range(len(F[i])))
                    and any(F[j][k] < F[i][k] for k in range(len(F[i])))])
    return out


# ------------------------------------------------------------------------------ functions
def test_non_dominated_matches_brute_force_with_ties_and_duplicates():
    rng = np.random.default_rng(3)
    for _ in range(30):
        F = rng.integers(0, 4, size=(rng.integers(1, 25), 3)).astype(float)
        brute = np.array([not d for d in _brute_dominated_by(F)])
        np.testing.assert_array_equal(non_dominated(F), brute)


def test_non_dominated_nan_rows_neither_count_nor_dominate():
    F = np.array([[0.0, 0.0], [np.nan, -1.0], [1.0, 1.0]])
    np.testing.assert_array_equal(non_dominated(F), [True, False, False])
    F = np.array([[np.nan, -5.0], [1.0, 1.0]])
    np.testing.assert_array_equal(non_dominated(F), [False, True])
    with pytest.raises(ValueError, match="2-D"):
        non_dominated([1.0, 2.0])


def test_relative_change_step_scaling_and_jaccard():
    np.testing.assert_allclose(relative_change([4.0, -2.0], [5.0, -3.0]), [0.25, -0.5])
    # a count compares as a physical quantity: 6 points at 1.76 vs 210 points at 0.30
    before = step_scaled("area_points", [6], 1.76)
    after = step_scaled("area_points", [210], 0.3)
    np.testing.assert_allclose(relative_change(before, after), [210 * 0.09 / (6 * 3.0976) - 1])
    np.testing.assert_allclose(step_scaled("perimeter_points", [10], 0.5), [5.0])
    assert jaccard([], []) == 1.0
    assert jaccard([1, 2], [3]) == 0.0
    assert jaccard({1, 2, 3, 4}, [3, 4, 5]) == pytest.approx(2 / 5)


def test_grid_convergence_on_a_hand_made_set():
    objs = [sel.Objective("area_points", "max"), sel.Objective("std", "min")]
    sweep = {"area_points": np.array([10, 12, 8, 9]), "std": np.array([0.1, 0.2, 0.05, 0.3])}
    # at half the step a count is 4x: the second design shrinks, the fourth vanishes
    final = {"area_points": np.array([40.0, 36.0, 33.0, np.nan]),
             "std": np.array([0.1, 0.2, 0.05, np.nan])}
    g = grid_convergence(sweep, final, objs, sweep_step=1.0, final_step=0.5,
                         thresholds={"area_points": (9, None)})
    np.testing.assert_array_equal(g["pareto"], [True, False, True, False])
    assert g["dominated_by"] == [[], [0], [], []]
    np.testing.assert_array_equal(g["vanished"], [False, False, False, True])
    assert g["stability"] == 0.5
    np.testing.assert_allclose(g["change"]["area_points"], [0.0, -0.25, 33 / 32 - 1, np.nan])
    # λ >= 9 at step 1 is λ >= 36 at 0.5: the third (33) fails there, the vanished one too
    np.testing.assert_array_equal(g["passes_thresholds"], [True, True, False, False])
    empty = grid_convergence({"std": np.array([])}, {"std": np.array([])},
                             [sel.Objective("std", "min")], sweep_step=1.0, final_step=0.5)
    assert empty["stability"] == 1.0


# ------------------------------------------------------------------- an unstable kept set
@pytest.fixture(scope="module")
def unstable(tmp_path_factory):
    out = tmp_path_factory.mktemp("unstable") / "run"
    run_study(load_study(overrides=UNSTABLE), out, progress=False)
    return out


def test_an_unstable_kept_set_is_reported(unstable):
    """Independently: each kept design re-mapped with evaluate(), its workspace found by its
    final λ and sign, dominance among the kept checked by plain loops."""
    summary = json.loads((unstable / "summary.json").read_text())
    conv = summary["convergence"]
    smart = _columns(unstable / "smart.parquet")
    study = load_study(overrides=UNSTABLE)
    space = design_space(study)
    F = []
    for i, d in enumerate(smart["design_id"]):
        ws = evaluate(space.mechanism(int(d)), study.workspace, step=0.4).workspaces
        j = np.flatnonzero((ws.area_points == smart["final_area_points"][i])
                           & (ws.sign == smart["sign"][i]))[0]
        F.append([-ws.area[j], ws.compactness[j], -ws.mean[j], ws.std[j]])
        for k, name in enumerate(OBJECTIVES):
            sweep_value = smart[name][i]
            final_value = abs(F[-1][k])
            assert smart[f"change_{name}"][i] == pytest.approx(
                (final_value - sweep_value) / abs(sweep_value))
    dominated_by = _brute_dominated_by(F)
    expected = np.array([not d for d in dominated_by])
    np.testing.assert_array_equal(smart["pareto_at_final"], expected)
    assert not expected.all()  # the case is unstable
    assert conv["kept"] == len(expected) == summary["counts"]["smart"]
    assert conv["still_pareto"] == int(expected.sum())
    assert conv["stability"] == pytest.approx(expected.mean())
    assert conv["stability"] < 1
    for row, by, d in zip(conv["designs"], dominated_by, smart["design_id"], strict=True):
        assert row["design_id"] == int(d)  # rank order
        assert row["dominated_by"] == [int(smart["design_id"][j]) for j in by]
        assert row["pareto_at_final"] is (not by)
    med = np.median(np.abs(smart["change_compactness"]))
    assert conv["abs_relative_change"]["compactness"]["median"] == pytest.approx(med)


def test_the_report_shows_the_unstable_designs(unstable):
    page = write_report(unstable, figures=False).read_text("utf-8")
    assert "This study differs from the harris2010 preset" in page
    assert "<code>workspace.final_h_step</code>" in page
    conv = json.loads((unstable / "summary.json").read_text())["convergence"]
    section = re.search(r'<section id="convergence">(.*?)</section>', page, re.S).group(1)
    assert f"{conv['still_pareto']} of {conv['kept']}</b> kept designs" in section
    assert f"stability <b>{conv['stability']:.2f}</b>" in section
    unstable_rows = [d for d in conv["designs"] if not d["pareto_at_final"]]
    assert section.count('class="unstable"') == len(unstable_rows) > 0
    for d in unstable_rows:
        assert "no: dominated by design " + ", ".join(map(str, d["dominated_by"])) in section


def test_the_cli_prints_the_convergence_and_the_reference(capsys, tmp_path):
    argv = ["optimize", *[a for o in UNSTABLE for a in ("--set", o)], "--no-progress",
            "--no-report"]
    assert main([*argv, "--out", str(tmp_path / "a")]) == 0
    out = capsys.readouterr().out
    conv = json.loads((tmp_path / "a" / "summary.json").read_text())["convergence"]
    assert (f"{conv['still_pareto']} of {conv['kept']} kept designs still Pareto-optimal"
            f" among the kept at the final step (stability {conv['stability']:.2f})") in out
    for d in conv["designs"]:
        if not d["pareto_at_final"]:
            assert f"design {d['design_id']} (workspace {d['workspace']}): dominated" in out
    assert "thesis (Harris 2010), as published: 6657 designs -> 21520" in out
    # ... and says that this is not the thesis's own study
    differs = json.loads((tmp_path / "a" / "summary.json").read_text())["reference"][
        "study_differs_in"]
    assert differs == differing_keys(load_study(overrides=UNSTABLE), load_study())
    assert "workspace.final_h_step" in differs
    assert ("this study differs from the harris2010 preset, the reference's own study, in: "
            + ", ".join(differs)) in out
    # a study that declares no reference is compared with nothing
    assert main([*argv, "--set", 'reference=""', "--out", str(tmp_path / "b")]) == 0
    out = capsys.readouterr().out
    assert "21520" not in out
    assert "thesis" not in out
    assert json.loads((tmp_path / "b" / "summary.json").read_text())["reference"] is None


# ----------------------------------------------------------------------- a second sweep
def test_a_second_sweep_reports_the_overlap_of_the_kept_sets(tmp_path):
    study = load_study(overrides=UNSTABLE)
    result = run_study(study, tmp_path / "run", progress=False, convergence_step=0.8)
    second = result.summary.to_json()["convergence"]["second_sweep"]
    assert second["step"] == 0.8
    assert second["run"] == "convergence"
    # the same study swept at 0.8 on its own: the same kept and Pareto sets
    alone = run_study(load_study(overrides=[*UNSTABLE, "workspace.h_step=0.8"]),
                      tmp_path / "alone", progress=False)
    assert second["counts"] == alone.summary.to_json()["counts"]
    kept_b = set(_columns(tmp_path / "alone" / "smart.parquet")["design_id"].tolist())
    assert set(_columns(tmp_path / "run" / "convergence" / "smart.parquet")["design_id"]
               .tolist()) == kept_b
    kept_a = set(_columns(tmp_path / "run" / "smart.parquet")["design_id"].tolist())
    union, both = kept_a | kept_b, kept_a & kept_b
    assert second["kept_jaccard"] == pytest.approx(len(both) / len(union))
    assert second["kept_both"] == sorted(both)
    assert second["kept_only_first"] == sorted(kept_a - kept_b)
    assert second["kept_only_second"] == sorted(kept_b - kept_a)
    front_a = set(_columns(tmp_path / "run" / "pareto.parquet")["design_id"].tolist())
    front_b = set(_columns(tmp_path / "alone" / "pareto.parquet")["design_id"].tolist())
    assert second["pareto_jaccard"] == pytest.approx(len(front_a & front_b)
                                                     / len(front_a | front_b))
    on_disk = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert on_disk["convergence"]["second_sweep"] == second
    assert on_disk["timings"]["convergence_s"] > 0
    page = write_report(tmp_path / "run", figures=False).read_text("utf-8")
    assert f"kept sets <b>{second['kept_jaccard']:.2f}</b>" in page
    # resuming the finished run with the second sweep reuses both sweeps
    again = run_study(study, tmp_path / "run", resume=True, progress=False,
                      convergence_step=0.8)
    assert list(again.summary.convergence.second_sweep.kept_both) == second["kept_both"]
    assert again.summary.to_json()["resumed_chunks"] > 0


def test_the_second_step_must_differ_and_be_positive(tmp_path, capsys):
    study = load_study(overrides=UNSTABLE)
    for bad, words in ((1.76, "equals the sweep step"), (0.0, "positive"), (-1, "positive")):
        with pytest.raises(ValueError, match=words):
            run_study(study, tmp_path / "x", progress=False, convergence_step=bad)
    for value, words in (("1.76", "equals the sweep step"), ("abc", "positive handle step"),
                         ("-0.3", "positive handle step")):
        argv = ["optimize", *[a for o in UNSTABLE for a in ("--set", o)], "--no-report",
                "--out", str(tmp_path / "y"), "--convergence", value]
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert f"--convergence {value}: " in err
        assert words in err
    assert not (tmp_path / "y").exists()


def test_convergence_without_a_step_takes_the_final_step_or_half_the_sweep_step(tmp_path):
    argv = ["optimize", *[a for o in UNSTABLE for a in ("--set", o)], "--no-progress",
            "--no-report", "--json", "--convergence"]
    assert main([*argv, "--out", str(tmp_path / "a")]) == 0
    s = json.loads((tmp_path / "a" / "summary.json").read_text())
    assert s["convergence"]["second_sweep"]["step"] == 0.4  # the final step
    assert main([*argv, "--set", "workspace.final_h_step=1.76", "--out",
                 str(tmp_path / "b")]) == 0
    s = json.loads((tmp_path / "b" / "summary.json").read_text())
    assert s["convergence"]["second_sweep"]["step"] == 0.88  # half the sweep step
