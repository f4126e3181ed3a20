"""NSGA-III (design.strategy = "nsga3", samm.optimizers.nsga3): its reference directions, the
seeded tie-break that replaces pymoo 0.6.2's unseeded one, determinism and constraint handling.
Its exact resume (after an interruption, and after SIGKILL in a real subprocess) is tested with
NSGA-II's, in test_search.py."""

from __future__ import annotations

from math import comb
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from samm.errors import ConfigError
from samm.optimizers import base_violations
from samm.optimizers.nsga3 import comp_by_cv_then_seeded_random, reference_directions
from samm.runs import run_design_space, run_study, search_goals
from samm.study import load_study

SMALL = ['design.strategy="nsga3"', "design.population=20", "design.evaluations=60"]


def small_study(*more: str):
    return load_study(preset="harris2010", overrides=[*SMALL, *more])


def table_of(run_dir: Path):
    return pq.read_table(run_dir / "candidates.parquet")


def columns_of(run_dir: Path) -> dict:
    t = table_of(run_dir)
    return {n: t.column(n).to_numpy() for n in t.column_names}


@pytest.mark.parametrize(("n_obj", "population"), [(2, 20), (3, 20), (4, 100), (4, 20), (5, 6)])
def test_the_reference_directions_are_the_largest_das_dennis_lattice_within_the_population(
        n_obj, population):
    d = reference_directions(n_obj, population)
    # p partitions: C(p + m - 1, m - 1) points of the simplex with coordinates in {0, 1/p, ...}
    p = max(q for q in range(1, population + 1) if comb(q + n_obj - 1, n_obj - 1) <= population)
    assert d.shape == (comb(p + n_obj - 1, n_obj - 1), n_obj)
    assert comb(p + n_obj, n_obj - 1) > population
    assert np.allclose(d.sum(axis=1), 1.0)
    assert np.allclose(d * p, np.rint(d * p))
    assert len(np.unique(np.rint(d * p), axis=0)) == len(d)
    assert np.array_equal(d, reference_directions(n_obj, population))  # no randomness


def test_a_population_below_the_objectives_is_refused_naming_it(tmp_path):
    with pytest.raises(ConfigError, match=r"design\.population"):
        reference_directions(5, 4)
    study = load_study(preset="harris2010", overrides=[
        'design.strategy="nsga3"', "design.population=4", "design.evaluations=8",
        'selection.objectives=["area:max", "mean:max", "std:min", "compactness:max",'
        ' "inscribed_radius:max"]'])
    with pytest.raises(ConfigError, match=r"design\.population = 4"):
        run_study(study, tmp_path / "run", progress=False)
    assert not (tmp_path / "run").exists()


class _Ind:
    def __init__(self, cv):
        self.CV = cv


def test_the_tournament_breaks_ties_with_the_seeded_generator_pymoo_does_not_pass():
    from pymoo.algorithms.moo.nsga3 import comp_by_cv_then_random

    # every pair ties (equal violation, infeasible): the winner is drawn at random
    pop = [_Ind(2.0) for _ in range(6)] + [_Ind(0.5), _Ind(0.0)]
    P = np.random.default_rng(3).integers(0, 6, (400, 2))
    P = P[P[:, 0] != P[:, 1]]
    a = comp_by_cv_then_seeded_random(pop, P, random_state=np.random.default_rng(11))
    b = comp_by_cv_then_seeded_random(pop, P, random_state=np.random.default_rng(11))
    assert np.array_equal(a, b)
    assert set(np.unique(a)) <= set(range(6))
    assert 0.35 < np.mean(a[:, 0] == P[:, 0]) < 0.65
    # pymoo 0.6.2's own draws from fresh entropy whatever generator it is given
    c = comp_by_cv_then_random(pop, P, random_state=np.random.default_rng(11))
    d = comp_by_cv_then_random(pop, P, random_state=np.random.default_rng(11))
    assert not np.array_equal(c, d)
    # the rule itself: the smaller violation wins; two feasible ones: a draw
    Q = np.array([[0, 6], [6, 7], [7, 0], [7, 7]])
    s = comp_by_cv_then_seeded_random(pop, Q, random_state=np.random.default_rng(1))[:, 0]
    assert s.tolist() == [6, 7, 7, 7]


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("nsga3") / "run"
    return run_study(small_study(), out, progress=False)


def test_the_same_seed_gives_the_same_table_and_another_seed_another(small_run, tmp_path):
    assert small_run.summary.to_json()["search"]["strategy"] == "nsga3"
    again = run_study(small_study(), tmp_path / "again", progress=False)
    assert table_of(again.path).equals(table_of(small_run.path))
    other = run_study(small_study("design.seed=2"), tmp_path / "other", progress=False)
    assert not table_of(other.path).equals(table_of(small_run.path))
    nsga2 = run_study(load_study(preset="harris2010", overrides=[
        'design.strategy="nsga2"', *SMALL[1:]]), tmp_path / "nsga2", progress=False)
    assert not table_of(nsga2.path).equals(table_of(small_run.path))  # another algorithm
    # generation 0 is the same seeded random sampling in both
    first = columns_of(small_run.path)["design_id"] < 20
    assert np.array_equal(columns_of(small_run.path)["base_q_x"][first],
                          columns_of(nsga2.path)["base_q_x"][
                              columns_of(nsga2.path)["design_id"] < 20])


def _feasible_per_generation(study, cols, population, generations, extra=None):
    """Independent count: designs with a candidate passing every threshold (and ``extra``)."""
    goals = search_goals(study)
    ok = np.isfinite(cols["area"])
    for name, (lo, hi) in goals.thresholds.items():
        v = cols[name]
        ok &= (v >= lo if lo is not None else True) & (v <= hi if hi is not None else True)
    if extra is not None:
        ok &= extra
    ids = cols["design_id"]
    return [len(np.unique(ids[ok & (ids // population == g)])) for g in range(generations)]


def test_nsga3_maps_only_designs_within_the_constraints_and_counts_the_feasible(tmp_path):
    study = small_study("design.constraints={min_base_spacing=1.0, workspace_rect=[2.0, 2.0]}",
                        "selection.thresholds={area={min=5.0}}")
    run = run_study(study, tmp_path / "run", progress=False)
    cols = columns_of(run.path)
    space = run_design_space(study, cols)
    used = np.unique(cols["design_id"])
    cls = space.mechanism_class
    g = base_violations(cls, cls.pack(space.base, space.names, space.values[used]),
                        {"min_base_spacing": 1.0})["min_base_spacing"]
    assert np.all(g <= 0)  # a design breaking the spacing is not mapped
    assert len(used) < 60  # and some were not
    s = run.summary.to_json()["search"]
    assert s["constraint_names"] == ["space", "min_base_spacing", "thresholds"]
    assert s["feasible_per_generation"] == _feasible_per_generation(
        study, cols, 20, 3, cols["workspace_rect_scale"] >= 1.0)
    assert sum(s["feasible_per_generation"]) > 0
    # the rectangle bites: some candidates pass the thresholds without holding it
    assert np.any((cols["area"] >= 5.0) & (cols["workspace_rect_scale"] < 1.0))
    assert len(run.smart["design_id"]) > 0
    assert np.all(run.smart["workspace_rect_scale"] >= 1.0)
