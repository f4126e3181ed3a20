"""The ``uniqueness`` characteristic in a study: computed for the kept designs on their final
workspaces, usable as a threshold there, flagged by the report."""

from __future__ import annotations

import json

import numpy as np
import pytest

from samm.analysis.evaluation import evaluate
from samm.analysis.uniqueness import workspace_uniqueness
from samm.designs import design_space
from samm.errors import ConfigError
from samm.report.stability import uniqueness_section as _uniqueness_section
from samm.runs import run_study, uniqueness_stride
from samm.study import load_study
from samm.workspaces.characteristics import Units, by_name

SMALL = ["workspace.h_step=0.8", "workspace.final_h_step=0.4", "design.q_step=2.2",
         "design.r_step=4.4", "selection.thresholds={area={min=4.0}}"]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("uniq")
    plain = run_study(load_study(overrides=SMALL), base / "plain", progress=False)
    study = load_study(overrides=[*SMALL[:-1],
                                  "selection.thresholds={area={min=4.0}, uniqueness={min=1.0}}"])
    gated = run_study(study, base / "gated", progress=False)
    return plain, gated, study


@pytest.mark.slow
def test_kept_designs_get_their_final_uniqueness(runs):
    plain, _, study = runs
    u = plain.smart["final_uniqueness"]
    assert len(u) == plain.summary.to_json()["counts"]["smart"] > 0
    space = design_space(study)
    stride = uniqueness_stride(study)
    assert stride == 2
    for i in range(len(u)):
        ev = evaluate(space.mechanism(int(plain.smart["design_id"][i])), study.workspace,
                      step=study.workspace.final_h_step)
        ws, sm = ev.workspaces, plain.smart
        j = int(np.flatnonzero((ws.centroid_x == sm["final_centroid_x"][i])
                               & (ws.centroid_y == sm["final_centroid_y"][i]))[0])
        ref = workspace_uniqueness(ev.mechanism, ev.map, ev.labels,
                                   which=[int(ev.workspaces.label[j])], stride=stride)
        assert u[i] == ref.uniqueness[0]
    summary = json.loads((plain.path / "summary.json").read_text())
    assert summary["uniqueness"]["checked"] == int(np.isfinite(u).sum())
    assert summary["uniqueness"]["not_domains"] == [
        int(d) for d, v in zip(plain.smart["design_id"], u, strict=True) if v < 1]
    assert [r["final_uniqueness"] for r in summary["smart"]] == u.tolist()
    assert "uniqueness_s" in summary["timings"]


@pytest.mark.slow
def test_a_uniqueness_threshold_is_checked_on_the_final_workspaces(runs):
    plain, gated, _ = runs
    # the sweep's selection does not see it: the same counts and kept designs
    assert gated.summary.to_json()["counts"] == plain.summary.to_json()["counts"]
    np.testing.assert_array_equal(np.sort(gated.smart["design_id"]),
                                  np.sort(plain.smart["design_id"]))
    expect = (plain.smart["passes_thresholds_at_final"]
              & (plain.smart["final_uniqueness"] >= 1.0))
    order = {int(d): k for k, d in enumerate(gated.smart["design_id"])}
    got = np.array([gated.smart["passes_thresholds_at_final"][order[int(d)]]
                    for d in plain.smart["design_id"]])
    np.testing.assert_array_equal(got, expect)
    assert gated.summary.to_json()["selection"]["thresholds"]["uniqueness"] == {"min": 1.0}


def test_uniqueness_is_a_threshold_not_an_objective():
    from samm.runs import selection_settings

    with pytest.raises(ConfigError, match="unknown characteristic"):
        selection_settings(load_study(overrides=["selection.thresholds={unique={min=1.0}}"]))
    assert selection_settings(load_study(
        overrides=["selection.thresholds={uniqueness={min=1.0}}"])).bounds() == {
            "uniqueness": (1.0, None)}
    with pytest.raises(ConfigError, match="uniqueness"):
        selection_settings(load_study(overrides=['selection.objectives=["uniqueness:max"]']))
    c = by_name("uniqueness")
    assert Units("mm").of("uniqueness") == ""
    assert not c.in_table


def test_report_flags_designs_that_are_not_uniqueness_domains():
    class Run:
        def __init__(self, smart):
            self.smart = smart

    html = _uniqueness_section(Run({"design_id": np.array([12, 7]), "rank": np.array([1, 2]),
                                    "final_uniqueness": np.array([1.0, 0.97])}))
    assert 'id="not-unique"' in html
    assert "design 7 (rank 2)" in html
    html = _uniqueness_section(Run({"design_id": np.array([12]), "rank": np.array([1]),
                                    "final_uniqueness": np.array([1.0])}))
    assert 'id="all-unique"' in html
    assert 'id="not-unique"' not in html
