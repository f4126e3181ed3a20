"""The two built-in studies of the thesis's device, end to end: harris2010 (the thesis's study as
it ran it, the default) and harris2010-refined (samm's improved study). Their counts at every
stage and their ranked designs are pinned here; the report and the explorer read their runs."""

from __future__ import annotations

import json
import re
import warnings

import numpy as np
import pytest

from samm import selection as sel
from samm.report import write_report
from samm.runs import run_study
from samm.study import load_study, preset_names, study_to_toml

pq = pytest.importorskip("pyarrow.parquet")

# The default study's ranked final designs: (rank, design id, workspace, Q, R, final λ at 0.30).
DEFAULT_RANKED = [
    (1, 4061, 0, (13.2, 0.0), (8.8, 11.0), 240),
    (2, 235, 0, (0.0, 0.0), (0.0, 8.8), 347),
    (3, 2063, 1, (6.6, 0.0), (6.6, 0.0), 284),
    (4, 498, 0, (1.1, 0.0), (6.6, 2.2), 347),
    (5, 1448, 0, (4.4, 0.0), (4.4, 2.2), 425),
    (6, 1131, 0, (3.3, 0.0), (4.4, 2.2), 536),
    (7, 832, 0, (2.2, 0.0), (2.2, 4.4), 435),
]
DEFAULT_SCORES = [1.0, 0.98424, 0.92914, 0.91263, 0.87888, 0.84392, 0.77917]
REFINED_RANKED = [869, 235, 1429, 252, 3034, 137, 813, 118, 1130, 155, 1131, 833]


def _columns(path, columns=None):
    t = pq.read_table(path, columns=columns)
    return {n: t.column(n).to_numpy() for n in t.column_names}


@pytest.fixture(scope="module")
def default_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("default") / "run"
    run_study(load_study(), out, progress=False)
    write_report(out)
    return out


@pytest.fixture(scope="module")
def refined_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("refined") / "run"
    run_study(load_study(preset="harris2010-refined"), out, progress=False)
    write_report(out)
    return out


def _summary(run):
    return json.loads((run / "summary.json").read_text())


# ------------------------------------------------------------------------------ the presets
def test_the_default_preset_is_the_thesis_study_as_it_ran_it():
    study = load_study()
    assert study.name == "harris2010"
    assert study.reference == "harris2010"
    assert study.workspace.h_step == 1.76
    assert study.workspace.final_h_step == 0.3
    s = study.selection.given_table()  # the preset's [selection] table, as written
    assert s["objectives"] == ["area_points:max", "compactness:min", "mean:max", "std:min"]
    assert s["normalize"] is False
    assert (s["delta_t"], s["delta_r"]) == (0.0245, 10.0)
    assert s["thresholds"] == {"area": {"min": 17.28}}
    assert round(17.28 / 0.3**2, 9) == 192  # method.md §2.5: 192 points at 0.30


def test_the_refined_preset_differs_where_it_says_and_declares_no_reference(tmp_path):
    assert {"harris2010", "harris2010-refined"} <= set(preset_names())
    thesis, refined = load_study(), load_study(preset="harris2010-refined")
    assert refined.reference is None
    assert refined.mechanism == thesis.mechanism
    assert refined.design == thesis.design
    assert refined.workspace.h_step == refined.workspace.final_h_step == 0.3
    s = refined.selection.given_table()  # the preset's [selection] table, as written
    assert s["normalize"] is True
    assert s["objectives"] == ["area:max", "compactness:min", "mean:max", "std:min"]
    assert s["delta_t"] == [0.0245, 0.1, 0.0245, 0.0245]
    assert s["delta_r"] == 0.5
    assert s["thresholds"] == thesis.selection.given_table()["thresholds"]
    assert refined.selection.thresholds == thesis.selection.thresholds
    for words in ("0.30", "normalized", "Δr = 0.5", "harris2010"):
        assert words in refined.description
    for study in (thesis, refined):  # both round-trip through a study file
        path = tmp_path / f"{study.name}.toml"
        path.write_text(study_to_toml(study))
        assert load_study(path) == study


# ------------------------------------------------------------------------- the default run
def test_default_counts_at_every_stage(default_run):
    assert _summary(default_run)["counts"] == {
        "designs": 6657, "workspaces": 3171, "post_threshold": 587, "pareto": 72, "smart": 7}


def test_default_threshold_is_a_physical_area_at_the_sweep_step(default_run):
    cand = _columns(default_run / "candidates.parquet", ["area", "area_points"])
    # 17.28 in² at the step 1.76 (3.0976 in² a point) is λ >= 6 points.
    np.testing.assert_allclose(cand["area"], cand["area_points"] * 1.76**2)
    assert np.count_nonzero(cand["area_points"] >= 6) == 587
    assert np.count_nonzero(cand["area_points"] == 5) > 0  # 15.49 in²: just below


def test_default_ranked_final_designs(default_run):
    smart = _columns(default_run / "smart.parquet")
    got = [(int(smart["rank"][i]), int(smart["design_id"][i]), int(smart["workspace"][i]),
            (float(smart["base_q_x"][i]), float(smart["base_q_y"][i])),
            (float(smart["base_r_x"][i]), float(smart["base_r_y"][i])),
            int(smart["final_area_points"][i])) for i in range(len(smart["rank"]))]
    assert got == DEFAULT_RANKED
    np.testing.assert_allclose(smart["score"], DEFAULT_SCORES, atol=5e-6)
    # a kept design's second-largest workspace, as in the thesis's own results
    assert 1 in smart["workspace"].tolist()


def test_default_selection_is_the_raw_smart_filter(default_run):
    """The kept set is the smart filter on the raw objectives of the Pareto set (independent of
    the pipeline: brute-force front, filter called directly)."""
    cand = _columns(default_run / "candidates.parquet")
    post = np.flatnonzero(cand["area"] >= 17.28)
    F = np.column_stack([-cand["area_points"][post], cand["compactness"][post],
                         -cand["mean"][post], cand["std"][post]]).astype(float)
    dominated = [np.any(np.all(F[i] >= F, axis=1) & np.any(F[i] > F, axis=1))
                 for i in range(len(F))]
    front = post[~np.array(dominated)]
    pareto = _columns(default_run / "pareto.parquet")
    assert sorted(pareto["design_id"].tolist()) == sorted(cand["design_id"][front].tolist())
    Ff = np.column_stack([-pareto["area_points"], pareto["compactness"], -pareto["mean"],
                          pareto["std"]]).astype(float)
    kept = sel.smart_pareto(Ff, delta_t=0.0245, delta_r=10.0, normalize=False)
    smart = _columns(default_run / "smart.parquet")
    assert sorted(pareto["design_id"][kept].tolist()) == sorted(smart["design_id"].tolist())


def test_default_convergence_is_reported(default_run):
    conv = _summary(default_run)["convergence"]
    assert (conv["sweep_step"], conv["final_step"], conv["kept"]) == (1.76, 0.3, 7)
    assert (conv["still_pareto"], conv["stability"]) == (7, 1.0)
    assert (conv["failing_thresholds"], conv["vanished"]) == (0, 0)
    assert [d["design_id"] for d in conv["designs"]] == [r[1] for r in DEFAULT_RANKED]
    # the count-based compactness moves most between 1.76 and 0.30
    change = conv["abs_relative_change"]
    assert change["compactness"]["median"] > change["area_points"]["median"]
    assert change["compactness"]["median"] > change["mean"]["median"]


# ------------------------------------------------------------------------- the refined run
def test_refined_counts_and_ranked_designs(refined_run):
    s = _summary(refined_run)
    assert s["counts"] == {"designs": 6657, "workspaces": 4885, "post_threshold": 580,
                           "pareto": 123, "smart": 12}
    assert [r["design_id"] for r in s["smart"]] == REFINED_RANKED
    assert s["reference"] is None
    assert s["convergence"]["stability"] == 1.0  # swept at the final step: nothing moved


# ------------------------------------------------------------------------ report, explorer
def _page(run):
    page = (run / "report.html").read_text("utf-8")
    return re.sub(r"data:image/png;base64,[A-Za-z0-9+/=]+", "", page)


def test_the_default_report_compares_with_the_thesis_and_cites_its_tables(default_run):
    page = _page(default_run)
    for figure in ("21,520", "601", "72", "thesis (Harris 2010)", "8 h"):
        assert figure in page
    for where in ("Table 4-5", "Table 4-6", "Table 4-7", "inconsistently"):
        assert where in page
    assert re.search(r"At the final step \(cf\. the thesis's Table 4-5\)", page)
    assert re.search(r"trade-off score and rank \(cf\. the thesis's Table 4-6\)", page)
    assert "This study is the reference's own study (preset harris2010)" in page
    assert _summary(default_run)["reference"]["study_differs_in"] == []
    assert '<section id="convergence">' in page
    assert "7 of 7</b> kept designs are still Pareto-optimal" in page


def test_the_refined_report_compares_with_nothing(refined_run):
    page = _page(refined_run)
    for figure in ("21,520", "thesis (Harris 2010)", "Table 4-", "Figure 4-"):
        assert figure not in page  # the thesis's results are cited for its own study only
    assert "declares no reference" in page
    assert '<section id="convergence">' in page
    assert "The sweep ran at the final step" in page


@pytest.mark.parametrize("which", ["default_run", "refined_run"])
def test_the_explorer_loads_the_run_and_reproduces_its_sets(which, request):
    pytest.importorskip("fastapi", reason="the explorer needs fastapi (pip install samm[explore])")
    pytest.importorskip("httpx", reason="the API tests need httpx")
    from samm.explorer import create_app

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*httpx")
        from fastapi.testclient import TestClient
    run = request.getfixturevalue(which)
    client = TestClient(create_app(run))
    info = client.get("/api/run").json()
    assert info["summary"]["counts"] == _summary(run)["counts"]
    res = client.post("/api/select", json={}).json()
    smart = _columns(run / "smart.parquet", ["design_id", "workspace"])
    cand = _columns(run / "candidates.parquet", ["design_id", "workspace"])
    got = {(int(cand["design_id"][i]), int(cand["workspace"][i])) for i in res["smart"]}
    assert got == set(zip(smart["design_id"].tolist(), smart["workspace"].tolist(),
                          strict=True))
    assert res["counts"]["pareto"] == _summary(run)["counts"]["pareto"]
