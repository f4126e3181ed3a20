"""The prescribed W x H rectangle (``design.constraints.workspace_rect``): the rectangle-scale
kernel against brute force, the settings' errors, and the constraint on real runs (the grid's
funnel stage and a tiny NSGA-II run) against an independent re-check on re-mapped
workspaces (a sliding-window test of the W x H block of cells)."""

from __future__ import annotations

import math

import numpy as np
import pyarrow.parquet as pq
import pytest

from samm.analysis.evaluation import evaluate
from samm.errors import ConfigError
from samm.optimizers import RECT_SCALE, rectangle_scales
from samm.runs import run_design_space, run_study, search_goals
from samm.study import load_study, study_from_tables
from samm.workspaces._reference import _rectangle_scale_reference
from samm.workspaces.rectangle import rectangle_scale

COARSE = ["design.q_step=4.4", "design.r_step=4.4"]
RECT = (2.0, 1.2)


def test_the_rectangle_scale_kernel_matches_brute_force_on_random_masks():
    rng = np.random.default_rng(7)
    for _ in range(400):
        ny, nx = rng.integers(1, 10, 2)
        mask = rng.random((ny, nx)) < rng.uniform(0.3, 1.0)
        w, h = rng.uniform(0.05, 3.0, 2)
        step = float(rng.choice([0.1, 0.2, 0.25, 0.3]))
        assert rectangle_scale(mask, width=w, height=h, step=step) == \
            _rectangle_scale_reference(mask, width=w, height=h, step=step)
    assert rectangle_scale(np.zeros((3, 3), bool), width=1, height=1, step=0.1) == 0.0
    full = np.ones((4, 10), bool)  # 10 x 4 cells of 0.1: a 1.0 x 0.4 rectangle
    assert rectangle_scale(full, width=2.0, height=0.4, step=0.1) == pytest.approx(0.5)
    assert rectangle_scale(full.T, width=2.0, height=0.4, step=0.1) == pytest.approx(0.2)


def test_the_rectangle_scale_refuses_bad_inputs_naming_them():
    with pytest.raises(ValueError, match="mask"):
        rectangle_scale(np.ones((3, 3)), width=1, height=1, step=0.1)
    with pytest.raises(ConfigError, match="height"):
        rectangle_scale(np.ones((3, 3), bool), width=1, height=0, step=0.1)


@pytest.mark.parametrize(("value", "key"), [
    ("1.0", "workspace_rect"), ("[1.0]", "workspace_rect"), ("[1, 2, 3]", "workspace_rect"),
    ('"ab"', "workspace_rect"), ("[1.0, -2]", r"workspace_rect\[1\]"),
    ("[0, 2]", r"workspace_rect\[0\]"), ('[1, "x"]', r"workspace_rect\[1\]")])
def test_a_bad_workspace_rect_is_refused_naming_it(value, key):
    with pytest.raises(ConfigError, match=f"design.constraints.{key}"):
        load_study(preset="harris2010",
                   overrides=[f"design.constraints={{workspace_rect={value}}}"])


def test_a_workspace_rect_study_round_trips_and_names_its_constraints():
    from samm.study import study_to_toml

    study = load_study(preset="harris2010", overrides=[
        'design.strategy="nsga2"', "design.population=20", "design.evaluations=60",
        "design.constraints={workspace_rect=[2.0, 1.5], min_base_spacing=1.0}"])
    assert study.search.constraints["workspace_rect"] == (2.0, 1.5)
    assert study.search.constraint_names() == ("space", "min_base_spacing", "thresholds")
    assert search_goals(study).thresholds[RECT_SCALE] == (1.0, None)
    again = study_from_tables(__import__("tomllib").loads(study_to_toml(study)))
    assert again.search == study.search
    # any mechanism has a workspace: the serial arm takes it too
    assert load_study(preset="serial2r-demo", overrides=[
        "design.constraints={workspace_rect=[0.5, 0.5]}"]).search.constraints == {
        "workspace_rect": (0.5, 0.5)}


def _fits(study, design, row, rect) -> bool:
    """Independent re-check: re-map the design, take the row's workspace, and look for an
    all-member block of ceil(W/step) x ceil(H/step) cells by sliding windows."""
    ev = evaluate(design, study.workspace)
    ws = ev.workspaces
    same = np.flatnonzero((ws.sign == row["sign"]) & (ws.area_points == row["area_points"]))
    j = same[np.argmin(np.hypot(ws.centroid_x[same] - row["centroid_x"],
                                ws.centroid_y[same] - row["centroid_y"]))]
    mask = ev.labels == ws.label[j]
    step = study.workspace.h_step
    a, b = (math.ceil(rect[0] / step - 1e-9), math.ceil(rect[1] / step - 1e-9))
    if mask.shape[0] < b or mask.shape[1] < a:
        return False
    win = np.lib.stride_tricks.sliding_window_view(mask, (b, a))
    return bool(win.all(axis=(2, 3)).any())


def _rows(path):
    t = pq.read_table(path)
    return {n: t.column(n).to_numpy() for n in t.column_names}


@pytest.mark.slow
def test_the_grid_keeps_exactly_the_candidates_holding_the_rectangle(tmp_path):
    study = load_study(preset="harris2010", overrides=[
        *COARSE, f"design.constraints={{workspace_rect=[{RECT[0]}, {RECT[1]}]}}"])
    run = run_study(study, tmp_path / "rect", progress=False)
    cols = _rows(run.path / "candidates.parquet")
    space = run_design_space(study, cols)
    want = np.array([_fits(study, space.mechanism(int(d)), {k: v[i] for k, v in cols.items()},
                           RECT) for i, d in enumerate(cols["design_id"])])
    assert 0 < want.sum() < len(want)  # the constraint bites, and some candidates pass it
    assert run.summary.to_json()["counts"]["within_constraints"] == int(want.sum())
    scales = rectangle_scales(space, study.workspace, cols, RECT)
    assert np.array_equal(scales >= 1.0, want)
    smart = _rows(run.path / "smart.parquet")
    assert len(smart["design_id"]) > 0
    kept = set(zip(smart["design_id"].tolist(), smart["workspace"].tolist(), strict=True))
    ok = {(int(d), int(w)) for d, w, f in zip(cols["design_id"], cols["workspace"], want,
                                              strict=True) if f}
    assert kept <= ok
    # the explorer applies the rectangle as optimize does
    from samm.explorer.server import ExplorerRun

    explorer = ExplorerRun(run.path)
    assert np.array_equal(np.sort(explorer.within_constraints), np.flatnonzero(want))


@pytest.mark.slow
def test_a_search_treats_the_rectangle_as_a_constraint(tmp_path):
    study = load_study(preset="harris2010", overrides=[
        'design.strategy="nsga2"', "design.population=20", "design.evaluations=40",
        f"design.constraints={{workspace_rect=[{RECT[0]}, {RECT[1]}]}}"])
    run = run_study(study, tmp_path / "search", progress=False)
    cols = _rows(run.path / "candidates.parquet")
    space = run_design_space(study, cols)
    smart = _rows(run.path / "smart.parquet")
    assert len(smart["design_id"]) > 0
    for i in range(len(smart["design_id"])):
        row = {k: v[i] for k, v in smart.items()}
        assert _fits(study, space.mechanism(int(row["design_id"])), row, RECT)
    # pymoo saw a design as feasible exactly when one of its candidates holds the rectangle
    # and passes the thresholds (the per-generation feasible counts)
    fits = np.array([_fits(study, space.mechanism(int(d)), {k: v[i] for k, v in cols.items()},
                           RECT) for i, d in enumerate(cols["design_id"])])
    goals = search_goals(study)
    passing = np.ones(len(fits), bool)
    for name, (lo, hi) in goals.thresholds.items():
        if name == RECT_SCALE:
            continue
        v = cols[name]
        passing &= (v >= lo if lo is not None else True) & (v <= hi if hi is not None else True)
    ok = fits & passing & np.isfinite(cols["area"])
    per_gen = [len(np.unique(cols["design_id"][ok & (cols["design_id"] // 20 == g)]))
               for g in range(2)]
    assert run.summary.to_json()["search"]["feasible_per_generation"] == per_gen
    assert tuple(run.summary.to_json()["search"]["constraints"]["workspace_rect"]) == RECT
