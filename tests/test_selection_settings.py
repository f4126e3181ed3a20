"""The [selection] table's one source of truth (samm.selection.SelectionSettings) and the chain
that runs it (select_sets), against a brute-force oracle."""

from __future__ import annotations

import ast
import pickle
import tomllib
from dataclasses import FrozenInstanceError, replace
from pathlib import Path

import numpy as np
import pytest

from samm.errors import ConfigError
from samm.selection import (
    DEFAULT_OBJECTIVES,
    METHODS,
    Objective,
    SelectionSettings,
    Threshold,
    _pareto_brute,
    _smart_reference,
    candidate_mask,
    characteristic_names,
    epsilon_box,
    farthest_point,
    select_sets,
)
from samm.selection.settings import KEYS
from samm.study import load_study, preset_text, study_from_tables
from samm.workspaces import COLUMNS

SRC = Path(__file__).resolve().parents[1] / "src" / "samm"
PRESET = tomllib.loads(preset_text("harris2010"))


# ---------------------------------------------------------------------------------- defaults
def test_defaults_are_the_thesis_settings():
    s = SelectionSettings()
    assert s == SelectionSettings.from_table({}) == SelectionSettings.from_table(None)
    assert s.candidates == "all"
    assert s.thresholds == ()
    assert s.objectives == DEFAULT_OBJECTIVES
    assert [(o.name, o.direction) for o in s.objectives] == [
        ("area", "max"), ("compactness", "min"), ("mean", "max"), ("std", "min")]
    assert (s.method, s.delta_t, s.delta_r, s.normalize, s.eps, s.k) == (
        "smart", 0.0245, 10.0, True, 0.05, 8)
    assert s.weights == ()
    assert METHODS == ("smart", "epsilon_box", "farthest_point")
    table = s.to_table()
    assert tuple(table) == KEYS
    assert table == {"candidates": "all", "thresholds": {},
                     "objectives": ["area:max", "compactness:min", "mean:max", "std:min"],
                     "method": "smart", "delta_t": 0.0245, "delta_r": 10.0, "normalize": True,
                     "eps": 0.05, "k": 8, "weights": {}}


def test_the_preset_selection_is_the_thesis_run():
    # the defaults but for the thesis's run (method.md §2.5): area in points, raw objectives,
    # and its area threshold
    study = load_study()
    objectives = (Objective("area_points", "max"), *SelectionSettings().objectives[1:])
    assert study.selection_settings == replace(SelectionSettings(), objectives=objectives,
                                               normalize=False,
                                               thresholds=(Threshold("area", 17.28, None),))


def test_names_come_from_the_workspace_characteristics():
    assert characteristic_names() == tuple(c for c in COLUMNS if c != "label")
    for name in characteristic_names():
        SelectionSettings.from_table({"objectives": [f"{name}:min"],
                                      "thresholds": {name: {"max": 1.0}}})


def test_settings_are_frozen_hashable_and_pickle():
    s = SelectionSettings.from_table({"delta_t": [0.1, 0.0, 0.2, 0.03], "weights": {"std": 3},
                                      "thresholds": {"area": {"min": 2, "max": 9.5}}})
    with pytest.raises(FrozenInstanceError):
        s.k = 3
    assert pickle.loads(pickle.dumps(s)) == s
    assert hash(s) == hash(SelectionSettings.from_table(s.to_table()))
    assert s.delta_t == (0.1, 0.0, 0.2, 0.03)
    assert s.weights == (("std", 3.0),)
    assert isinstance(s.weights[0][1], float)


# ------------------------------------------------------------------------------ round trips
ROUND_TRIPS = [
    {},
    {"candidates": "best_per_design"},
    {"thresholds": {"area": {"min": 17.28}, "mean": {"min": 0.1, "max": 0.9},
                    "std": {"max": 0.3}}},
    {"objectives": ["area:max", "y_min:min"], "delta_t": [0.1, 0.2], "delta_r": 3.0},
    {"method": "epsilon_box", "eps": [0.1, 0.2, 0.3, 0.4], "normalize": False},
    {"method": "farthest_point", "k": 3, "weights": {"area": 2.0, "std": 0.0}},
    {"objectives": ["mean:max"], "weights": {"mean": 1.5}, "delta_t": 0.0},
]


@pytest.mark.parametrize("table", ROUND_TRIPS)
def test_to_table_round_trips(table):
    s = SelectionSettings.from_table(table)
    full = s.to_table()
    assert tuple(full) == KEYS
    assert SelectionSettings.from_table(full) == s
    assert SelectionSettings.from_table(full).to_table() == full
    for key, value in table.items():  # what the table gave is what the full table says
        assert full[key] == value, key
    assert replace(s) == s  # the direct constructor validates and normalizes the same way


def test_direct_construction_is_validated_too():
    with pytest.raises(ConfigError, match=r"^selection\.method = 'kmeans'"):
        SelectionSettings(method="kmeans")
    with pytest.raises(ConfigError, match=r"^selection\.k = 0"):
        replace(SelectionSettings(), k=0)
    s = SelectionSettings(objectives=(Objective("area", "max"),), delta_t=[0.5],
                          weights={"area": 2})
    assert s.delta_t == (0.5,)
    assert s.weights == (("area", 2.0),)


def test_derived_views():
    s = SelectionSettings.from_table({
        "objectives": ["area:max", "std:min", "mean:max"], "delta_t": [0.1, 0.2, 0.3],
        "thresholds": {"area": {"min": 4.0}, "std": {"max": 0.5}}, "weights": {"std": 2.0}})
    assert s.objective_names == ("area", "std", "mean")
    assert s.per_objective("delta_t") == (0.1, 0.2, 0.3)
    assert s.per_objective("delta_r") == (10.0, 10.0, 10.0)
    assert s.per_objective("eps") == (0.05, 0.05, 0.05)
    with pytest.raises(ValueError, match="per-objective"):
        s.per_objective("k")
    assert s.bounds() == {"area": (4.0, None), "std": (None, 0.5)}
    assert s.weight("std") == 2.0
    assert s.weight("area") == 1.0
    assert s.weights_by_name == {"std": 2.0}
    assert s.reduce_options() == {"delta_r": 10.0, "delta_t": [0.1, 0.2, 0.3],
                                  "normalize": True}
    assert replace(s, method="epsilon_box").reduce_options() == {"eps": 0.05,
                                                                 "normalize": True}
    assert replace(s, method="farthest_point").reduce_options() == {"k": 8, "normalize": True}


# ---------------------------------------------------------------------------------- errors
# (table, the key the error must name, a fragment of its reason)
BAD = [
    ({"colour": 1}, "selection.colour", "unknown key (known keys: candidates, thresholds"),
    ({"candidates": "some"}, "selection.candidates", 'must be "all" or "best_per_design"'),
    ({"candidates": 3}, "selection.candidates", 'must be "all"'),
    ({"thresholds": []}, "selection.thresholds", "must be a table"),
    ({"thresholds": {"volume": {"min": 1}}}, "selection.thresholds.volume",
     "unknown characteristic"),
    ({"thresholds": {"area": 5}}, "selection.thresholds.area", "must be {min = ...}"),
    ({"thresholds": {"area": {}}}, "selection.thresholds.area", "must be {min = ...}"),
    ({"thresholds": {"area": {"least": 5}}}, "selection.thresholds.area", "must be {min"),
    ({"thresholds": {"area": {"min": "5"}}}, "selection.thresholds.area.min",
     "must be a number"),
    ({"thresholds": {"area": {"max": float("inf")}}}, "selection.thresholds.area.max",
     "must be finite"),
    ({"thresholds": {"area": {"min": 5, "max": 1}}}, "selection.thresholds.area.min",
     "exceeds max (min 5 > max 1: no candidate can pass)"),
    ({"objectives": []}, "selection.objectives", "non-empty list"),
    ({"objectives": "area:max"}, "selection.objectives", "non-empty list"),
    ({"objectives": ["area:up"]}, "selection.objectives", 'must be "NAME:max" or "NAME:min"'),
    ({"objectives": ["volume:max"]}, "selection.objectives", "NAME one of sign, area_points"),
    ({"objectives": [3]}, "selection.objectives", 'must be "NAME:max"'),
    ({"objectives": ["area:max", "area:min"]}, "selection.objectives",
     "names an objective twice"),
    ({"method": "kmeans"}, "selection.method",
     "must be one of smart, epsilon_box, farthest_point"),
    ({"delta_t": -0.1}, "selection.delta_t", "must not be negative"),
    ({"delta_t": [0.1, 0.2]}, "selection.delta_t", "needs one value per objective (4)"),
    ({"delta_r": [0.1, 0.2, 0.3, -1]}, "selection.delta_r", "must not be negative"),
    ({"delta_r": "wide"}, "selection.delta_r", "must be a number"),
    ({"eps": 0}, "selection.eps", "must be positive"),
    ({"eps": [0.1]}, "selection.eps", "needs one value per objective (4)"),
    ({"normalize": 1}, "selection.normalize", "must be true or false"),
    ({"k": 0}, "selection.k", "must be a positive integer"),
    ({"k": 2.5}, "selection.k", "must be a positive integer"),
    ({"k": True}, "selection.k", "must be a positive integer"),
    ({"weights": [1, 2]}, "selection.weights", "must be a table of NAME = weight"),
    ({"weights": {"median": 1}}, "selection.weights.median", "is not one of the objectives"),
    ({"weights": {"area": "heavy"}}, "selection.weights.area", "must be a number"),
    ({"weights": {"area": -1}}, "selection.weights.area", "must not be negative"),
    ({"weights": {"area": 0, "compactness": 0, "mean": 0, "std": 0}}, "selection.weights",
     "at least one weight must be positive"),
]


@pytest.mark.parametrize(("table", "key", "fragment"), BAD,
                         ids=[f"bad{i}" for i in range(len(BAD))])
def test_every_error_names_its_key_and_value(table, key, fragment):
    with pytest.raises(ConfigError) as info:
        SelectionSettings.from_table(table)
    err = info.value
    assert err.key == key
    assert str(err).startswith(f"{key} = ")
    assert fragment in err.reason
    # the study loader gives the very same error for the same [selection] table
    with pytest.raises(ConfigError) as from_config:
        study_from_tables({**PRESET, "selection": table})
    assert str(from_config.value) == str(err)


def test_a_selection_that_is_not_a_table():
    with pytest.raises(ConfigError, match=r"^selection = 3: must be a table"):
        SelectionSettings.from_table(3)


# ------------------------------------------------------------------------------- the chain
@pytest.fixture
def columns(rng):
    n = 600
    return {
        "design_id": np.repeat(np.arange(n // 3), 3),
        "workspace": np.tile(np.arange(3), n // 3),
        "area": rng.uniform(0.0, 30.0, n).round(1),
        "compactness": rng.uniform(10.0, 20.0, n),
        "mean": rng.uniform(0.0, 1.0, n),
        "std": rng.uniform(0.0, 0.5, n),
    }


def _oracle(columns, settings):
    """The sets computed plainly: a mask by hand, the O(N²) front, the NumPy smart filter."""
    keep = np.ones(len(columns["area"]), dtype=bool)
    if settings.candidates == "best_per_design":
        keep &= columns["workspace"] == 0
    for t in settings.thresholds:
        if t.lo is not None:
            keep &= columns[t.name] >= t.lo
        if t.hi is not None:
            keep &= columns[t.name] <= t.hi
    post = np.flatnonzero(keep)
    F = np.column_stack([-columns[o.name][post] if o.direction == "max" else columns[o.name][post]
                         for o in settings.objectives])
    front = post[_pareto_brute(F)]
    Ff = F[np.searchsorted(post, front)]
    if settings.method == "smart":
        kept = _smart_reference(Ff, delta_t=settings.delta_t, delta_r=settings.delta_r,
                                normalize=settings.normalize)
    elif settings.method == "epsilon_box":
        kept = epsilon_box(Ff, settings.eps, normalize=settings.normalize)
    else:
        kept = farthest_point(Ff, settings.k, normalize=settings.normalize)
    return post, front, front[kept]


@pytest.mark.parametrize("table", [
    {"thresholds": {"area": {"min": 12.0}}},
    {"candidates": "best_per_design", "delta_t": [0.05, 0.0, 0.1, 0.02], "delta_r": 0.5},
    {"thresholds": {"area": {"min": 5.0, "max": 25.0}, "std": {"max": 0.4}},
     "objectives": ["area:max", "std:min"], "method": "epsilon_box", "eps": 0.1},
    {"method": "farthest_point", "k": 4, "normalize": False},
])
def test_select_sets_matches_the_oracle(columns, table):
    settings = SelectionSettings.from_table(table)
    post, front, kept, objectives = select_sets(columns, settings)
    o_post, o_front, o_kept = _oracle(columns, settings)
    np.testing.assert_array_equal(post, o_post)
    np.testing.assert_array_equal(front, o_front)
    np.testing.assert_array_equal(kept, o_kept)
    assert objectives == list(settings.objectives)
    assert len(kept) > 0
    np.testing.assert_array_equal(candidate_mask(columns, settings),
                                  np.isin(np.arange(len(columns["area"])), o_post))


def test_select_sets_with_nothing_left(columns):
    settings = SelectionSettings.from_table({"thresholds": {"area": {"min": 1e6}}})
    post, front, kept, _ = select_sets(columns, settings)
    assert len(post) == len(front) == len(kept) == 0


# -------------------------------------------------------------------- the config <-> sweep cycle
def _imported_modules(path: Path) -> set[str]:
    """Every module a file imports, at any level (relative imports resolved under samm)."""
    tree = ast.parse(path.read_text("utf-8"))
    package = ["samm", *path.relative_to(SRC).parent.parts]
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = package[:len(package) - node.level + 1] if node.level else []
            module = ".".join([*base, *(node.module.split(".") if node.module else [])])
            out.add(module)
            out.update(f"{module}.{a.name}" for a in node.names)
    return out


def test_config_and_the_sweep_do_not_import_each_other():
    study = set().union(*(_imported_modules(p) for p in sorted((SRC / "study").glob("*.py"))),
                        _imported_modules(SRC / "config.py"))
    assert not any(m == "samm.sweep" or m.startswith("samm.sweep.") for m in study), study
    model = _imported_modules(SRC / "study" / "model.py")
    assert "samm.selection.SelectionSettings" in model  # the study validates with selection
    for path in sorted((SRC / "sweep").glob("*.py")):
        imports = _imported_modules(path)
        assert not any(m.startswith(("samm.study", "samm.study")) for m in imports), \
            (path.name, imports)
    for path in sorted((SRC / "selection").glob("*.py")):  # selection sits below config
        imports = _imported_modules(path)
        assert not any(m.startswith(("samm.study", "samm.study", "samm.sweep", "samm.runs"))
                       for m in imports), (path.name, imports)
