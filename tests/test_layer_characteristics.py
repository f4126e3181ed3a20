"""Layer summaries as first-class characteristics: the registry's entries (from the layer
registry), selection on them (accepted only when the study computes the layer), their units and
labels in the tables, the command line, the report and the explorer; end to end on a small
study against a brute-force Pareto front of its candidate table."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from samm.cli import main
from samm.designs import design_space
from samm.errors import ConfigError
from samm.maps.layers import LAYERS, extra_layers
from samm.selection import Objective, SelectionSettings, Threshold, characteristic_names
from samm.study import load_study
from samm.sweep import candidate_columns
from samm.workspaces import COLUMNS
from samm.workspaces import layers as ws_layers
from samm.workspaces.characteristics import (
    LAYER_CHARACTERISTICS,
    LAYER_STATISTICS,
    Dimension,
    Units,
    by_name,
    layer_characteristics,
    layer_columns,
    layers_in,
)

pq = pytest.importorskip("pyarrow.parquet")

SMALL = ["workspace.h_step=1.0", "design.q_step=5.5", "design.r_step=5.5",
         "workspace.final_h_step=0.6"]
LAYERED = [*SMALL, 'workspace.layers=["conditioning"]']
OBJECTIVES = ["area:max", "compactness:min", "conditioning_min:max"]
THRESHOLD = 0.05
SELECT = [f"selection.objectives={json.dumps(OBJECTIVES)}",
          f"selection.thresholds={{conditioning_min={{min={THRESHOLD}}}}}"]


def _sets(overrides):
    return [a for o in overrides for a in ("--set", o)]


def _columns(path):
    t = pq.read_table(path)
    return {n: t.column(n).to_numpy() for n in t.column_names}


# --------------------------------------------------------------------------------------------
# The registry
# --------------------------------------------------------------------------------------------
def test_layer_entries_come_from_the_layer_registry():
    assert [c.name for c in LAYER_CHARACTERISTICS] == [
        f"{n}_{s}" for n in extra_layers() for s in LAYER_STATISTICS]
    for c in LAYER_CHARACTERISTICS:
        layer = LAYERS[c.layer]
        assert c.name == f"{c.layer}_{c.statistic}"
        assert c.dtype == c.table_dtype == "float64"
        assert c.dimension == Dimension(length=layer.dimension, force=layer.force)
        assert layer.label in c.label
        assert c.label.startswith(c.statistic)
        assert layer.symbol in c.symbol
        assert layer.symbol in c.short
        assert layer.doc in c.doc
        assert by_name(c.name) is c
        assert c.in_table
    # workspaces.layers has no table of its own: it hands out the registry's entries
    assert ws_layers.layer_characteristics is layer_characteristics
    assert ws_layers.layer_columns is layer_columns
    assert layer_characteristics(["conditioning"]) == LAYER_CHARACTERISTICS[:2]
    assert layer_columns([]) == ()
    # the layer summaries are not Workspaces fields nor kernel rows
    assert not set(layer_columns(extra_layers())) & set(COLUMNS)
    with pytest.raises(ConfigError, match="unknown layer"):
        layer_columns(["stiffness"])


def test_layers_in_a_table_are_those_with_every_summary_column():
    assert layers_in(candidate_columns(layers=["conditioning"])) == ("conditioning",)
    assert layers_in(candidate_columns()) == ()
    assert layers_in(["conditioning_min"]) == ()  # half a layer is none


def test_a_layer_dimension_is_a_length_power():
    assert Dimension.of_layer(2) == Dimension(length=2)
    assert Dimension.of_layer(0) == Dimension()
    assert Dimension(length=1) != Dimension(det_j=1)
    assert Dimension(length=1) == Dimension(length=1)
    assert Dimension(count=True) != Dimension()
    assert len({Dimension(), Dimension(count=True), Dimension(det_j=1)}) == 3


def test_units_labels_and_headers_of_layer_summaries():
    units = Units("mm", det_j_length_power=1)
    assert units.of("conditioning_min") == ""
    assert units.label("conditioning_min", "max") == \
        "min inverse condition number (1/κ) (higher is better)"
    assert units.header("conditioning_mean") == "1/κ mean"
    assert units.column_units(["area", "conditioning_min", "final_conditioning_mean", "q_x"]) \
        == {"area": "mm²", "conditioning_min": "", "final_conditioning_mean": ""}
    assert list(units.table()) == list(COLUMNS)
    table = units.table(["conditioning"])
    assert list(table) == [*COLUMNS, "conditioning_min", "conditioning_mean"]
    assert table["conditioning_min"]["layer"] == "conditioning"
    assert table["conditioning_min"]["statistic"] == "min"
    assert table["conditioning_min"]["axis_label"] == units.label("conditioning_min")
    assert "layer" not in table["area"]


# --------------------------------------------------------------------------------------------
# Selection settings
# --------------------------------------------------------------------------------------------
TABLE = {"objectives": ["area:max", "conditioning_min:max"],
         "thresholds": {"conditioning_min": {"min": 0.2}}}


def test_settings_accept_the_study_layers_summaries():
    s = SelectionSettings.from_table(TABLE, layers=["conditioning"])
    assert s.objectives[1] == Objective("conditioning_min", "max")
    assert s.thresholds == (Threshold("conditioning_min", 0.2, None),)
    assert SelectionSettings.from_table(s.to_table(), layers=("conditioning",)) == s
    # by default a table is a plain study's: no layer summaries
    with pytest.raises(ConfigError, match=r"add 'conditioning' to workspace\.layers"):
        SelectionSettings.from_table(TABLE)
    # None accepts every registered layer's, as settings built directly do
    assert SelectionSettings.from_table(TABLE, layers=None) == s
    assert SelectionSettings(objectives=s.objectives, thresholds=s.thresholds) == s
    assert characteristic_names(["conditioning"]) == (
        *characteristic_names(), "conditioning_min", "conditioning_mean")


@pytest.mark.parametrize(("table", "key", "override"), [
    ({"objectives": ["area:max", "conditioning_mean:min"]}, "selection.objectives",
     'selection.objectives=["area:max", "conditioning_mean:min"]'),
    ({"thresholds": {"conditioning_min": {"min": 0.2}}}, "selection.thresholds.conditioning_min",
     "selection.thresholds={conditioning_min={min=0.2}}"),
])
def test_settings_refuse_summaries_of_layers_the_study_lacks(table, key, override):
    with pytest.raises(ConfigError) as info:
        SelectionSettings.from_table(table, layers=())
    assert info.value.key == key
    assert "add 'conditioning' to workspace.layers" in str(info.value)
    with pytest.raises(ConfigError) as study:
        load_study(overrides=[*SMALL, override])
    assert str(study.value) == str(info.value)
    with pytest.raises(ConfigError, match="unknown layer"):
        SelectionSettings.from_table(table, layers=["stiffness"])
    load_study(overrides=[*LAYERED, override])  # with the layer, the same table loads


def test_unknown_names_list_the_layer_summaries_the_study_has():
    with pytest.raises(ConfigError, match="conditioning_mean") as info:
        SelectionSettings.from_table({"objectives": ["nope:max"]}, layers=["conditioning"])
    assert info.value.key == "selection.objectives"
    with pytest.raises(ConfigError) as plain:
        SelectionSettings.from_table({"thresholds": {"nope": {"min": 1}}}, layers=())
    assert "conditioning" not in str(plain.value)


def test_a_layered_study_loads_its_selection_on_layers():
    study = load_study(overrides=[*LAYERED, *SELECT])
    s = study.selection_settings
    assert s.objective_names == ("area", "compactness", "conditioning_min")
    assert s.bounds() == {"conditioning_min": (THRESHOLD, None)}


# --------------------------------------------------------------------------------------------
# End to end: samm optimize selecting on conditioning_min
# --------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("layered") / "run"
    assert main(["optimize", *_sets([*LAYERED, *SELECT]), "--out", str(out), "--no-progress",
                 "--no-report"]) == 0
    return out


def _brute_front(F):
    """Rows of F (minimized) that no other row dominates, first of equal rows."""
    keep = []
    for i in range(len(F)):
        dominated = np.any(np.all(F[i] >= F, axis=1) & np.any(F[i] > F, axis=1))
        if not dominated and not np.any(np.all(F[:i] == F[i], axis=1)):
            keep.append(i)
    return np.array(keep, dtype=int)


def _pairs(cols, rows=slice(None)):
    return set(zip(np.asarray(cols["design_id"])[rows].tolist(),
                   np.asarray(cols["workspace"])[rows].tolist(), strict=True))


def test_pareto_set_is_the_brute_force_front_on_conditioning_min(run):
    cand = _columns(run / "candidates.parquet")
    assert list(cand) == candidate_columns(layers=["conditioning"])
    c = cand["conditioning_min"]
    post = np.flatnonzero(c >= THRESHOLD)  # NaN fails
    assert 0 < len(post) < len(c)  # the threshold bites
    F = np.column_stack([-cand["area"][post], cand["compactness"][post], -c[post]])
    want = _pairs(cand, post[_brute_front(F)])
    pareto = _columns(run / "pareto.parquet")
    assert _pairs(pareto) == want
    # without conditioning_min as an objective, the front differs: it is really used
    F2 = F[:, :2]
    assert _pairs(cand, post[_brute_front(F2)]) != want
    summary = json.loads((run / "summary.json").read_text())
    assert summary["counts"]["post_threshold"] == len(post)
    assert summary["selection"]["objectives"] == OBJECTIVES


def test_smart_set_ranks_on_the_final_conditioning_min(run):
    pareto = _columns(run / "pareto.parquet")
    smart = _columns(run / "smart.parquet")
    assert len(smart["design_id"]) > 0
    assert _pairs(smart) <= _pairs(pareto)
    fin = smart["final_conditioning_min"]
    usable = np.isfinite(smart["final_area"])
    # value/best over the usable kept designs (a maximized objective)
    np.testing.assert_allclose(smart["ratio_conditioning_min"][usable],
                               fin[usable] / fin[usable].max(), rtol=1e-12)
    ratios = np.column_stack([smart["ratio_area"], smart["ratio_compactness"],
                              smart["ratio_conditioning_min"]])[usable]
    np.testing.assert_allclose(smart["score"][usable], ratios.mean(axis=1)
                               / ratios.mean(axis=1).max(), rtol=1e-12)
    assert "change_conditioning_min" in smart
    summary = json.loads((run / "summary.json").read_text())
    assert [r["final_conditioning_min"] for r in summary["smart"]] == fin.tolist()
    units = json.loads(pq.read_schema(run / "smart.parquet").metadata[b"samm.units"])
    assert units["conditioning_min"] == units["final_conditioning_mean"] == ""
    cand_units = json.loads(pq.read_schema(run / "candidates.parquet").metadata[b"samm.units"])
    assert cand_units["conditioning_mean"] == ""


def test_optimize_table_shows_the_layer_summaries(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["optimize", *_sets([*LAYERED, *SELECT]), "--out", str(out), "--no-progress",
                 "--no-report"]) == 0
    text = capsys.readouterr().out
    head = next(line for line in text.splitlines() if line.split()[:2] == ["rank", "score"])
    assert "1/κ min" in head
    assert "1/κ mean" in head
    plain = tmp_path / "plain"
    assert main(["optimize", *_sets(SMALL), "--out", str(plain), "--no-progress",
                 "--no-report"]) == 0
    assert "1/κ" not in capsys.readouterr().out
    assert not any(k.startswith("final_conditioning")
                   for k in json.loads((plain / "summary.json").read_text())["smart"][0])


def test_evaluate_table_has_the_layer_headers(capsys):
    mech = ["mechanism.base_q=[2.2,0]", "mechanism.base_r=[2.2,2.2]"]
    assert main(["evaluate", *_sets([*LAYERED, *mech])]) == 0
    text = capsys.readouterr().out
    head = next(line for line in text.splitlines() if line.strip().startswith("#"))
    assert head.split()[-4:] == ["1/κ", "min", "1/κ", "mean"]
    assert main(["evaluate", *_sets([*LAYERED, *mech]), "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert payload["units"]["conditioning_min"] == ""
    row = text.splitlines()[text.splitlines().index(head) + 1].split()
    assert float(row[-2]) == pytest.approx(payload["workspaces"][0]["conditioning_min"],
                                           rel=1e-3)
    assert main(["evaluate", *_sets([*SMALL, *mech])]) == 0
    assert "1/κ" not in capsys.readouterr().out


def test_report_tabulates_the_layer_summaries(run, tmp_path):
    import shutil

    from samm.report import write_report

    copy = tmp_path / "run"
    shutil.copytree(run, copy)
    html = write_report(copy, figures=False).read_text()
    label = by_name("conditioning_min").label
    assert html.count(f">{label}</th>") == 2  # sweep-step and final-step tables
    assert f"{label} <b>" in html  # each design's facts
    assert "conditioning_min value/best" in html  # the ranking's ratio column


def test_report_of_a_plain_run_has_no_layer_columns(tmp_path):
    from samm.report import write_report
    from samm.runs import run_study

    out = tmp_path / "plain"
    run_study(load_study(overrides=SMALL), out, progress=False)
    html = write_report(out, figures=False).read_text()
    assert "inverse condition number" not in html


# --------------------------------------------------------------------------------------------
# The explorer
# --------------------------------------------------------------------------------------------
def _client(run_dir):
    import warnings

    pytest.importorskip("fastapi")
    pytest.importorskip("httpx")
    from samm.explorer import create_app

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*httpx")
        from fastapi.testclient import TestClient
    return TestClient(create_app(run_dir), raise_server_exceptions=False)


def test_explorer_lists_and_selects_on_layer_summaries(run):

    client = _client(run)
    info = client.get("/api/run").json()
    assert info["characteristics"][-2:] == ["conditioning_min", "conditioning_mean"]
    ci = info["characteristic_info"]["conditioning_min"]
    assert ci["axis_label"] == Units().label("conditioning_min")
    assert ci["layer"] == "conditioning"
    assert "conditioning_min" in info["views"]["add_order"]
    assert info["defaults"]["thresholds"] == {"conditioning_min": {"min": THRESHOLD,
                                                                   "max": None}}
    cand = _columns(run / "candidates.parquet")
    body = {"objectives": ["area:max", "conditioning_mean:max"],
            "thresholds": {"conditioning_min": {"min": 0.1}}}
    r = client.post("/api/select", json=body)
    assert r.status_code == 200, r.text
    got = r.json()
    post = np.flatnonzero(cand["conditioning_min"] >= 0.1)
    F = np.column_stack([-cand["area"][post], -cand["conditioning_mean"][post]])
    assert sorted(got["pareto"]) == sorted(post[_brute_front(F)].tolist())
    assert all(set(item["ratios"]) == {"area", "conditioning_mean"} for item in got["ranking"])
    assert np.isclose(max(item["ratios"]["conditioning_mean"] for item in got["ranking"]), 1.0)
    # the candidate rows carry the layer columns too
    cols = client.get("/api/candidates").json()
    assert cols["characteristics"][-2:] == ["conditioning_min", "conditioning_mean"]
    finite = np.isfinite(cand["conditioning_mean"])
    np.testing.assert_array_equal(np.array(cols["columns"]["conditioning_mean"],
                                           dtype=float)[finite], cand["conditioning_mean"][finite])


def test_explorer_refuses_layer_summaries_a_plain_run_lacks(tmp_path):
    from samm.runs import run_study

    out = tmp_path / "plain"
    run_study(load_study(overrides=SMALL), out, progress=False)
    client = _client(out)
    info = client.get("/api/run").json()
    assert not any(n.startswith("conditioning") for n in info["characteristics"])
    assert not any(n.startswith("conditioning") for n in info["characteristic_info"])
    r = client.post("/api/select", json={"objectives": ["area:max", "conditioning_min:max"]})
    assert r.status_code == 422, r.text
    assert "add 'conditioning' to workspace.layers" in r.json()["error"]
    assert r.json()["error"].startswith("selection.objectives")
    assert math.isfinite(info["n_candidates"])


# --------------------------------------------------------------------------------------------
# samm map --layer
# --------------------------------------------------------------------------------------------
def test_map_command_draws_a_layer_and_reports_its_range(tmp_path, capsys):
    from samm.maps import _fixed_phi_map_reference

    plot = tmp_path / "cond.png"
    assert main(["map", "--layer", "conditioning", "--phi", "30", "--step", "0.8", "--plot",
                 str(plot), "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert plot.stat().st_size > 0
    study = load_study()
    ref = _fixed_phi_map_reference(study.mechanism, math.radians(30.0), step=0.8,
                                   layers=["conditioning"])
    lv = ref.layers["conditioning"]
    defined = np.isfinite(lv)
    assert payload["layer"]["name"] == "conditioning"
    assert payload["layer"]["usable_points"] == int(defined.sum()) == payload["reachable_points"]
    assert payload["layer"]["min"] == pytest.approx(lv[defined].min(), rel=1e-9)
    assert payload["layer"]["max"] == pytest.approx(lv[defined].max(), rel=1e-9)
    assert 0 < payload["layer"]["min"] < payload["layer"]["max"] <= 1
    assert main(["map", "--layer", "conditioning", "--phi", "30", "--step", "0.8", "--plot",
                 str(plot)]) == 0
    assert capsys.readouterr().out.startswith("conditioning at phi = 30 deg: defined at")
    # without --layer, the payload is as before
    assert main(["map", "--phi", "30", "--step", "0.8", "--plot", str(plot), "--json"]) == 0
    assert "layer" not in json.loads(capsys.readouterr().out)


def test_map_command_refuses_an_unknown_layer(tmp_path, capsys):
    assert main(["map", "--layer", "det_j", "--plot", str(tmp_path / "x.png")]) == 2
    # the library's check of a layer list (maps.layers.check_mechanism_layers), not a copy
    assert ("--layer det_j: 'det_j' is the primary layer, always computed"
            in capsys.readouterr().err)
    assert main(["map", "--layer", "stiffness", "--plot", str(tmp_path / "x.png")]) == 2
    assert "--layer stiffness: unknown layer 'stiffness' (known: conditioning, force" in (
        capsys.readouterr().err)
    assert main(["map", "--preset", "haply-2diy", "--layer", "torque",
                 "--plot", str(tmp_path / "x.png")]) == 2
    assert ("--layer torque: the torque layer needs a moment at the handle; the fivebar's"
            " wrench is (fx, fy)") in capsys.readouterr().err


def test_plot_fixed_phi_map_refuses_a_layer_the_map_lacks():
    pytest.importorskip("matplotlib")
    from samm.maps import fixed_phi_map
    from samm.plotting import plot_fixed_phi_map

    mech = load_study().mechanism
    fmap = fixed_phi_map(mech, 0.0, step=1.5)
    with pytest.raises(ValueError, match="'conditioning' is not a layer of this map"):
        plot_fixed_phi_map(fmap, mech, layer="conditioning")


def test_explorer_design_cards_carry_the_layer_summaries(run):
    from samm.analysis.evaluation import evaluate

    client = _client(run)
    smart = _columns(run / "smart.parquet")
    d = int(smart["design_id"][0])
    got = client.get(f"/api/design/{d}").json()
    assert all("conditioning_min" in w for w in got["workspaces"])
    study = load_study(overrides=[*LAYERED, *SELECT])
    ev = evaluate(design_space(study).mechanism(d), study.workspace,
                  step=study.workspace.final_h_step)
    assert [w["conditioning_mean"] for w in got["final_workspaces"]] == \
        ev.layer_characteristics["conditioning_mean"].tolist()
