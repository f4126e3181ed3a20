"""The rectangle scale computed in the sweep (``workspace.rectangle``, set from
``design.constraints.workspace_rect``): the per-workspace kernel against brute force, the sweep's
column against the post-sweep re-mapping (:func:`samm.optimizers.rectangle_scales`) on the same
designs, bit for bit, on every sweep path, and the default sweep's rows unchanged."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from samm.designs import design_space
from samm.errors import ConfigError
from samm.optimizers import RECT_SCALE, rectangle_scales
from samm.study import WorkspaceSettings, load_study
from samm.sweep import candidate_columns, sweep_designs
from samm.workspaces import label
from samm.workspaces._reference import _rectangle_scale_reference
from samm.workspaces.rectangle import workspace_rectangle_scales

RECT = (2.0, 1.2)
COARSE = ["design.q_step=4.4", "design.r_step=4.4"]


def _expected(labels, width, height, step):
    """Brute force: each workspace's exact scale (every block tested), where the bound of its
    bounding box and area allows the rectangle (else that bound), 1.0 within 1e-9 of 1."""
    from samm.optimizers.constraints import _scale_bound  # the post-sweep code's bound

    out = []
    for lab in range(1, int(labels.max()) + 1):
        iy, ix = np.nonzero(labels == lab)
        box = {"x_min": ix.min() * step, "x_max": ix.max() * step, "y_min": iy.min() * step,
               "y_max": iy.max() * step, "area_points": iy.size}
        bound = float(_scale_bound({k: np.array([v]) for k, v in box.items()}, (width, height),
                                   step)[0])
        s = bound
        if bound >= 1.0 - 1e-9:
            s = _rectangle_scale_reference(labels == lab, width=width, height=height, step=step)
            assert s <= bound * (1 + 1e-12)  # the bound is one
        out.append(1.0 if abs(s - 1.0) <= 1e-9 else s)
    return np.array(out)


def test_the_workspace_scales_match_brute_force_on_random_labelled_maps(rng):
    for _ in range(150):
        ny, nx = rng.integers(1, 12, 2)
        values = np.where(rng.random((ny, nx)) < rng.uniform(0.3, 0.95), 1.0, 0.0)
        values *= np.where(rng.random((ny, nx)) < 0.8, 1.0, -1.0)  # signs split workspaces
        labels, _ = label(values)
        if labels.max() == 0:
            continue
        step = float(rng.choice([0.1, 0.2, 0.25, 0.3]))
        w, h = (float(v) for v in rng.uniform(0.05, 1.5, 2))
        got = workspace_rectangle_scales(labels, width=w, height=h, step=step)
        assert np.array_equal(got, _expected(labels, w, h, step))
    # a side that is a whole number of steps fits exactly: 1.0, not 1 - 1e-16
    labels = np.ones((3, 7), dtype=np.int32)
    assert workspace_rectangle_scales(labels, width=0.7, height=0.3, step=0.1).tolist() == [1.0]


def test_the_workspace_scales_refuse_bad_inputs_naming_them():
    with pytest.raises(ValueError, match="labels"):
        workspace_rectangle_scales(np.ones((2, 2)), width=1, height=1, step=0.1)
    with pytest.raises(ConfigError, match="width"):
        workspace_rectangle_scales(np.ones((2, 2), int), width=-1, height=1, step=0.1)
    with pytest.raises(ConfigError, match=r"workspace.rectangle\[1\]"):
        WorkspaceSettings(rectangle=(1.0, 0.0))


def test_the_study_sets_the_sweep_rectangle_from_its_constraint():
    study = load_study(preset="harris2010", overrides=[
        f"design.constraints={{workspace_rect=[{RECT[0]}, {RECT[1]}]}}"])
    assert study.workspace.rectangle == RECT
    assert "rectangle" not in study.to_dict()["workspace"]  # not a [workspace] key
    plain = load_study(preset="harris2010")
    assert plain.workspace.rectangle is None
    # a Study built in Python gets it from its design too, and loses it with the constraint
    again = dataclasses.replace(study, design={**study.design.to_table(), "constraints": {}})
    assert again.workspace.rectangle is None
    assert dataclasses.replace(plain, design=study.design).workspace.rectangle == RECT
    assert candidate_columns(study.mechanism, (), study.workspace.rectangle)[-1] == RECT_SCALE
    assert RECT_SCALE not in candidate_columns(plain.mechanism)


@pytest.fixture(scope="module")
def coarse():
    study = load_study(preset="harris2010", overrides=[
        *COARSE, f"design.constraints={{workspace_rect=[{RECT[0]}, {RECT[1]}]}}"])
    space = design_space(study)
    return study, space


@pytest.mark.parametrize("path", ["shared", "alone", "layers"])
def test_the_sweep_column_is_the_post_sweep_scale_bit_for_bit(coarse, path):
    study, space = coarse
    ws = study.workspace
    if path == "layers":  # the per-design path with an extra layer's columns before it
        ws = dataclasses.replace(ws, layers=("conditioning",))
    rows = sweep_designs(space, 0, len(space), ws, share=path == "shared")
    assert list(rows) == candidate_columns(study.mechanism, ws.layers, RECT)
    post = rectangle_scales(space, ws, rows, RECT)
    assert np.array_equal(rows[RECT_SCALE], post)
    fits = rows[RECT_SCALE] >= 1.0
    assert 0 < fits.sum() < fits.size  # the constraint bites and some workspaces hold it
    # the other columns are those of the sweep without the rectangle
    plain = sweep_designs(space, 0, len(space), dataclasses.replace(ws, rectangle=None),
                          share=path == "shared")
    assert list(plain) == [c for c in rows if c != RECT_SCALE]
    for name, col in plain.items():
        assert np.array_equal(col, rows[name], equal_nan=True), name


def _table(path):
    import pyarrow.parquet as pq

    t = pq.read_table(path / "candidates.parquet")
    return {n: t.column(n).to_numpy() for n in t.column_names}


@pytest.mark.slow
def test_a_search_with_the_rectangle_is_measured_against_a_grid_baseline(tmp_path):
    from samm.optimizers import hypervolume
    from samm.optimizers.quality import candidate_objectives, normalizer
    from samm.runs import run_study, search_goals

    rect = "design.constraints={workspace_rect=[5.0, 3.0]}"  # bites after the thresholds
    plain = run_study(load_study(preset="harris2010", overrides=COARSE), tmp_path / "plain",
                      progress=False)
    swept = run_study(load_study(preset="harris2010", overrides=[*COARSE, rect]),
                      tmp_path / "swept", progress=False)
    assert RECT_SCALE not in _table(plain.path)
    assert RECT_SCALE in _table(swept.path)
    study = load_study(preset="harris2010", overrides=[
        'design.strategy="nsga2"', "design.population=20", "design.evaluations=40", rect])
    a = run_study(study, tmp_path / "a", progress=False, baseline=plain.path)
    b = run_study(study, tmp_path / "b", progress=False, baseline=swept.path)
    sa, sb = a.summary.to_json()["search"], b.summary.to_json()["search"]
    # a baseline swept without the rectangle gets its scales by re-mapping: the same summary
    assert sa["baseline"]["hypervolume"] == sb["baseline"]["hypervolume"]
    assert sa["reference"] == sb["reference"]
    assert sa["hypervolume"] == sb["hypervolume"]
    assert sa["baseline"]["ratio"] == sb["baseline"]["ratio"]
    # the reference set is the grid's candidates passing the thresholds and holding the
    # rectangle: measured the same way, exactly the baseline's value, and below the value
    # without the rectangle (the constraint removes part of the grid's front)
    goals = search_goals(study)
    F = candidate_objectives(_table(swept.path), goals)
    assert hypervolume(F, *normalizer(F)) == pytest.approx(sb["baseline"]["hypervolume"])
    free = candidate_objectives(_table(plain.path), search_goals(load_study(
        preset="harris2010", overrides=['design.strategy="nsga2"', "design.population=20",
                                        "design.evaluations=40"])))
    assert 0 < len(F) < len(free)
    assert sb["reference"]["set"] == "baseline"
