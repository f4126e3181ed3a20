"""The continuous search (design.strategy = "nsga2", samm.optimizers) and the designer's
constraints: settings errors, the constraint and objective functions against brute force, the
hypervolume against an exact 2-D formula, the search run (bounds, determinism, resume, the
SIGKILL resume in a real subprocess), the grid's constraint stage and the CLI."""

from __future__ import annotations

import itertools
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from samm.cli import main
from samm.errors import ConfigError, SammError
from samm.mechanisms import mechanism_from_table
from samm.optimizers import (
    base_violations,
    design_objectives,
    hypervolume,
)
from samm.runs import run_study, search_goals
from samm.selection import apply_thresholds, objective_matrix
from samm.selection.objectives import Objective
from samm.study import load_study, study_from_tables

SRC = str(Path(__file__).resolve().parents[1] / "src")
SMALL = ['design.strategy="nsga2"', "design.population=20", "design.evaluations=60"]


def small_study(*more: str):
    return load_study(preset="harris2010", overrides=[*SMALL, *more])


def table_of(run_dir: Path):
    return pq.read_table(run_dir / "candidates.parquet")


# -- settings ------------------------------------------------------------------------------
def test_default_search_space_is_the_thesis_space_made_continuous():
    study = load_study(preset="harris2010-nsga2")
    s = study.search
    m = study.mechanism
    assert (s.strategy, s.evaluations, s.population, s.seed) == ("nsga2", 3000, 100, 1)
    half = 2 * m.d_max + m.h1
    assert s.bounds == {"base_q_x": (0.0, 2 * m.d_max + m.h2), "base_r_x": (-half, half),
                        "base_r_y": (-half, half)}
    assert s.space_constraint
    assert s.constraint_names() == ("space", "thresholds")
    g = m.search_space().constraint(np.array([[1.0, half, 0.0], [1.0, half, 1.0]]))
    assert g[0] == pytest.approx(0.0)
    assert g[1] > 0
    assert load_study(preset="harris2010").search.strategy == "grid"


@pytest.mark.parametrize(("override", "key", "reason"), [
    ('design.strategy="anneal"', "design.strategy", "must be 'grid' or 'nsga2'"),
    ("design.population=3", "design.population", "at least 4"),
    ("design.population=2.5", "design.population", "must be an integer"),
    ("design.evaluations=50", "design.evaluations", "multiple of design.population (20)"),
    ("design.seed=-1", "design.seed", "at least 0"),
    ("design.bounds={h9=[0, 1]}", "design.bounds.h9", "unknown design variable"),
    ("design.bounds={base_q_x=[3, 1]}", "design.bounds.base_q_x", "lo < hi"),
    ("design.bounds={base_q_x=[3]}", "design.bounds.base_q_x", "must be [lo, hi]"),
    ("design.vary={h1=[1, 1]}", "design.vary.h1", "lo < hi"),
    ("design.vary={base_r_x=[1, 2]}", "design.vary.base_r_x", 'set by space = "thesis"'),
    ("design.constraints={gap=1}", "design.constraints.gap", "unknown constraint"),
    ("design.constraints={min_base_spacing=-1}", "design.constraints.min_base_spacing",
     "positive"),
    ("design.constraints={min_base_spacing=5, max_base_span=2}",
     "design.constraints.min_base_spacing", "exceeds design.constraints.max_base_span"),
])
def test_search_keys_are_validated_naming_the_key(override, key, reason):
    with pytest.raises(ConfigError) as err:
        small_study(override)
    assert err.value.key == key
    assert reason in str(err.value)


def test_search_keys_need_the_search_strategy_and_base_joints():
    with pytest.raises(ConfigError, match=r"design.population = 20: .*strategy = \"nsga2\""):
        load_study(preset="harris2010", overrides=["design.population=20"])
    with pytest.raises(ConfigError, match=r"design.constraints.min_base_spacing = 1.0: mechanism"
                                          r" serial2r has no pair of base joints"):
        load_study(preset="serial2r-demo", overrides=["design.constraints={min_base_spacing=1.0}"])
    with pytest.raises(ConfigError, match=r"design.bounds = None: mechanism serial2r has no"
                                          r" default search space"):
        study_from_tables({"mechanism": {"type": "serial2r", "a1": 2.0, "a2": 1.0},
                           "design": {"strategy": "nsga2", "population": 4,
                                      "evaluations": 8}})
    # the grid's ranges are the search's bounds (serial2r-demo: a1, a2 from 1 to 2 in 0.5)
    implied = load_study(preset="serial2r-demo", overrides=[
        'design.strategy="nsga2"', "design.population=4", "design.evaluations=8"]).search
    assert implied.bounds == {"a1": (1.0, 2.0), "a2": (0.5, 1.5)}
    with_h1 = small_study("design.vary={h1=[1.5, 2.5, 2.0]}").search
    assert list(with_h1.bounds) == ["base_q_x", "base_r_x", "base_r_y", "h1"]
    assert with_h1.bounds["h1"] == (1.5, 2.5)
    assert with_h1.space_constraint
    s = load_study(preset="serial2r-demo", overrides=[
        'design.strategy="nsga2"', "design.population=4", "design.evaluations=8",
        "design.bounds={a1=[1, 2], a2=[0.5, 1.5]}"]).search
    assert s.bounds == {"a1": (1.0, 2.0), "a2": (0.5, 1.5)}
    assert not s.space_constraint


# -- constraints and objectives against brute force -----------------------------------------
def test_base_violations_match_pairwise_distances(rng):
    base = mechanism_from_table({"type": "rpr3", "base_q": [2.2, 0], "base_r": [2.2, 2.2]})
    cls = type(base)
    values = rng.uniform(-5, 5, size=(50, 5))
    names = ("base_p_x", "base_q_x", "base_q_y", "base_r_x", "base_r_y")
    values[0] = [0, 0, 0, 3, 4]  # Q on P: spacing 0
    g = base_violations(cls, cls.pack(base, names, values),
                        {"min_base_spacing": 1.5, "max_base_span": 6.0})
    for i, v in enumerate(values):
        pts = [(v[0], 0.0), (v[1], v[2]), (v[3], v[4])]
        d = [math.dist(a, b) for a, b in itertools.combinations(pts, 2)]
        assert g["min_base_spacing"][i] == pytest.approx(1.5 - min(d))
        assert g["max_base_span"][i] == pytest.approx(max(d) - 6.0)
    assert g["min_base_spacing"][0] == pytest.approx(1.5)


def test_design_objectives_match_a_loop_over_the_selection_functions(rng):
    n_designs, start = 30, 100
    ids = np.sort(rng.integers(start, start + n_designs, size=120))
    ws = np.zeros(len(ids), dtype=np.int64)
    for d in np.unique(ids):
        ws[ids == d] = np.arange(np.count_nonzero(ids == d))
    rows = {"design_id": ids, "workspace": ws, "area": rng.uniform(0, 10, len(ids)),
            "std": rng.uniform(0, 1, len(ids)), "mean": rng.uniform(0, 1, len(ids))}
    objectives = [("area", "max"), ("std", "min")]
    thresholds = {"area": (4.0, None), "mean": (None, 0.8)}
    for best in (False, True):
        F, G = design_objectives(rows, start, n_designs, objectives, thresholds, best)
        obj = [Objective(n, d) for n, d in objectives]
        Fall = objective_matrix(rows, obj)
        passes = apply_thresholds(rows, thresholds)
        for k in range(n_designs):
            mine = np.flatnonzero(ids == start + k)
            cand = [r for r in mine if not best or ws[r] == 0]
            ok = [r for r in cand if passes[r]]
            if ok:
                assert G[k] == 0
                assert F[k].tolist() == Fall[ok[0]].tolist()
                continue
            assert G[k] > 0
            assert F[k].tolist() == [0.0, 0.0]
            if not cand:
                assert G[k] == 3.0  # one plus the number of thresholds
            else:
                v = [max(0, 4 - rows["area"][r]) / 4 + max(0, rows["mean"][r] - 0.8) / 0.8
                     for r in cand]
                assert G[k] == pytest.approx(min(v))


def test_hypervolume_matches_the_exact_two_dimensional_sweep(rng):
    for _ in range(20):
        F = rng.uniform(0, 2.5, size=(rng.integers(1, 15), 2))
        ideal, nadir = np.zeros(2), np.full(2, 2.0)
        Z = F / 2.0
        Z = Z[np.all(Z < 1, axis=1)]
        # exact: sweep the points by the first objective, keep the running best second one
        area, best = 0.0, 1.0
        for x, y in sorted(map(tuple, Z)):
            if y < best:
                area += (1 - x) * (best - y)
                best = y
        assert hypervolume(F, ideal, nadir) == pytest.approx(area, abs=1e-12)


def test_a_missing_pymoo_is_a_clear_error(monkeypatch):
    from samm.optimizers.nsga2 import import_pymoo

    monkeypatch.setitem(sys.modules, "pymoo.algorithms.moo.nsga2", None)
    with pytest.raises(SammError, match=r"needs pymoo: pip install 'samm\[search\]'"):
        import_pymoo()


# -- the search run ---------------------------------------------------------------------------
@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("search") / "run"
    return run_study(small_study(), out, progress=False)


def test_every_evaluated_design_is_in_the_space_and_the_table(small_run):
    study = small_study()
    m = study.mechanism
    t = table_of(small_run.path)
    cols = {n: t.column(n).to_numpy() for n in t.column_names}
    assert t.column_names[:13] == list(type(m).variable_names())
    assert cols["design_id"].min() >= 0
    assert cols["design_id"].max() < 60
    assert np.all(cols["base_q_y"] == 0)
    assert np.all(cols["base_p_x"] == 0)
    assert np.all((cols["base_q_x"] >= 0) & (cols["base_q_x"] <= 2 * m.d_max + m.h2))
    assert np.all(np.hypot(cols["base_r_x"], cols["base_r_y"]) <= 2 * m.d_max + m.h1)
    manifest = json.loads((small_run.path / "manifest.json").read_text())
    assert (manifest["n_designs"], manifest["chunk_size"], manifest["finished"]) == \
        (60, 20, [0, 1, 2])
    s = small_run.summary.to_json()["search"]
    assert s["generations"] == 3
    assert len(s["hypervolume"]) == 3
    assert np.all(np.diff(s["hypervolume"]) >= 0)  # the front only grows
    assert small_run.summary.to_json()["counts"]["designs"] == 60
    # the selection ran on the search's table as on a sweep's
    assert small_run.summary.to_json()["counts"]["workspaces"] == t.num_rows
    assert len(small_run.smart["design_id"]) == small_run.summary.to_json()["counts"]["smart"] > 0


def test_the_same_seed_gives_the_same_table_and_another_seed_another(small_run, tmp_path):
    again = run_study(small_study(), tmp_path / "again", progress=False)
    assert table_of(again.path).equals(table_of(small_run.path))
    other = run_study(small_study("design.seed=2"), tmp_path / "other", progress=False)
    assert not table_of(other.path).equals(table_of(small_run.path))


@pytest.mark.parametrize("strategy", ["nsga2", "nsga3"])
def test_a_search_interrupted_after_a_generation_resumes_to_the_same_table(small_run, strategy,
                                                                          tmp_path, monkeypatch):
    from samm.optimizers import nsga2

    study = small_study(f'design.strategy="{strategy}"')
    if strategy != "nsga2":  # the uninterrupted run to compare with
        small_run = run_study(study, tmp_path / "whole", progress=False)

    real = nsga2.search_into

    class StopError(Exception):
        pass

    def stop_after_first(g):
        if g == 1:
            raise StopError

    def interrupted(*args, **kwargs):
        return real(*args, **kwargs, on_generation=stop_after_first)

    monkeypatch.setattr("samm.optimizers.search_into", interrupted)
    with pytest.raises(StopError):
        run_study(study, tmp_path / "run", progress=False)
    monkeypatch.undo()
    manifest = json.loads((tmp_path / "run" / "manifest.json").read_text())
    assert manifest["finished"] == [0, 1]
    resumed = run_study(study, tmp_path / "run", resume=True, progress=False)
    assert resumed.summary.to_json()["resumed_chunks"] == 2
    assert table_of(resumed.path).equals(table_of(small_run.path))
    assert resumed.summary.search.hypervolume == small_run.summary.search.hypervolume


def test_a_search_run_is_not_resumed_with_another_selection(small_run, tmp_path):
    import shutil

    from samm.io.store import RunDirectoryError

    shutil.copytree(small_run.path, tmp_path / "run")
    with pytest.raises(RunDirectoryError):
        run_study(small_study("selection.thresholds={area={min=30.0}}"), tmp_path / "run",
                  resume=True, progress=False)


_KILLABLE = """
import sys, time
from samm.io.store import RunStore
from samm.study import load_study, study_from_tables
from samm.runs import run_study
real = RunStore.write_chunk
def slow(self, i, table):
    real(self, i, table)
    time.sleep(2.0)
RunStore.write_chunk = slow
run_study(load_study(preset="harris2010", overrides=sys.argv[2:]), sys.argv[1], progress=False)
"""


@pytest.mark.slow
@pytest.mark.parametrize("strategy", ["nsga2", "nsga3"])
def test_a_search_killed_by_sigkill_resumes_to_the_table_of_an_uninterrupted_run(tmp_path,
                                                                                 strategy):
    overrides = [f'design.strategy="{strategy}"', SMALL[1], "design.evaluations=100",
                 "design.seed=7"]
    out = tmp_path / "killed"
    env = {**os.environ, "PYTHONPATH": SRC}
    proc = subprocess.Popen([sys.executable, "-c", _KILLABLE, str(out), *overrides], env=env)
    try:
        deadline = time.monotonic() + 240
        while time.monotonic() < deadline:
            m = out / "manifest.json"
            if m.exists() and len(json.loads(m.read_text())["finished"]) >= 2:
                break
            assert proc.poll() is None, "the search ended before it could be killed"
            time.sleep(0.05)
        proc.send_signal(signal.SIGKILL)
        proc.wait(30)
    finally:
        if proc.poll() is None:
            proc.kill()
    finished = json.loads((out / "manifest.json").read_text())["finished"]
    assert 2 <= len(finished) < 5
    assert not (out / "candidates.parquet").exists()
    study = load_study(preset="harris2010", overrides=overrides)
    resumed = run_study(study, out, resume=True, progress=False)
    assert resumed.summary.to_json()["resumed_chunks"] == len(finished)
    whole = run_study(study, tmp_path / "whole", progress=False)
    assert table_of(out).equals(table_of(whole.path))
    assert pq.read_table(out / "smart.parquet").equals(pq.read_table(whole.path / "smart.parquet"))


def test_the_hypervolume_is_measured_against_a_grid_baseline(small_run, tmp_path):
    grid = load_study(preset="harris2010", overrides=["design.q_step=4.4", "design.r_step=8.8"])
    g = run_study(grid, tmp_path / "grid", progress=False)
    r = run_study(small_study(), tmp_path / "search", progress=False, baseline=g.path)
    b = r.summary.to_json()["search"]["baseline"]
    assert r.summary.to_json()["search"]["reference"]["set"] == "baseline"
    assert b["hypervolume"] > 0
    assert len(b["ratio"]) == 3
    assert b["ratio"] == pytest.approx([v / b["hypervolume"]
                                        for v in r.summary.to_json()["search"]["hypervolume"]])
    reached = [i for i, v in enumerate(b["ratio"]) if v >= 1]
    assert b["evaluations_to_reach"] == ((reached[0] + 1) * 20 if reached else None)
    # the grid's own front measured the same way is exactly the baseline's value
    goals = search_goals(grid)
    from samm.optimizers.quality import candidate_objectives, normalizer

    t = table_of(g.path)
    F = candidate_objectives({n: t.column(n).to_numpy() for n in t.column_names}, goals)
    assert hypervolume(F, *normalizer(F)) == pytest.approx(b["hypervolume"])
    with pytest.raises(ValueError, match="baseline"):
        run_study(grid, tmp_path / "no", progress=False, baseline=g.path)


# -- the designer's constraints with the grid and the search ----------------------------------
def test_the_grid_filters_designs_that_break_a_designer_constraint(tmp_path):
    coarse = ["design.q_step=4.4", "design.r_step=4.4"]
    free = run_study(load_study(preset="harris2010", overrides=coarse), tmp_path / "free",
                     progress=False)
    spaced = run_study(load_study(preset="harris2010", overrides=[
        *coarse, "design.constraints={min_base_spacing=3.0}"]), tmp_path / "spaced",
        progress=False)
    t = table_of(free.path)
    cols = {n: t.column(n).to_numpy() for n in t.column_names}
    pts = np.stack([np.column_stack([cols[f"base_{k}_x"], cols[f"base_{k}_y"]])
                    for k in "pqr"], axis=1)
    d = np.min([np.hypot(*(pts[:, i] - pts[:, j]).T) for i, j in ((0, 1), (0, 2), (1, 2))],
               axis=0)
    c = spaced.summary.to_json()["counts"]
    assert c["designs"] == free.summary.to_json()["counts"]["designs"]
    assert c["workspaces"] == free.summary.to_json()["counts"]["workspaces"]
    assert c["within_constraints"] == int(np.count_nonzero(d >= 3.0)) < c["workspaces"]
    assert "within_constraints" not in free.summary.to_json()["counts"]
    for r in spaced.summary.to_json()["smart"]:
        p = [(0.0, 0.0), (r["base_q_x"], r["base_q_y"]), (r["base_r_x"], r["base_r_y"])]
        assert min(math.dist(a, b) for a, b in itertools.combinations(p, 2)) >= 3.0


def test_the_search_maps_only_designs_within_the_designer_constraints(tmp_path):
    r = run_study(small_study("design.constraints={min_base_spacing=4.0, max_base_span=20.0}"),
                  tmp_path / "run", progress=False)
    t = table_of(r.path)
    q = np.column_stack([t.column("base_q_x").to_numpy(), t.column("base_q_y").to_numpy()])
    rr = np.column_stack([t.column("base_r_x").to_numpy(), t.column("base_r_y").to_numpy()])
    d = np.stack([np.hypot(*q.T), np.hypot(*rr.T), np.hypot(*(q - rr).T)])
    assert t.num_rows > 0
    assert d.min() >= 4.0
    assert d.max() <= 20.0
    assert r.summary.to_json()["search"]["constraint_names"] == ["space", "min_base_spacing",
                                                       "max_base_span", "thresholds"]


# -- command line -------------------------------------------------------------------------------
def test_optimize_runs_a_search_from_the_command_line(capsys, tmp_path):
    sets = [x for o in SMALL for x in ("--set", o)]
    code = main(["optimize", "--preset", "harris2010", *sets, "--out", str(tmp_path / "r"),
                 "--no-report", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0
    assert out["search"]["evaluations"] == 60
    code = main(["optimize", "--preset", "harris2010", *sets, "--out", str(tmp_path / "t"),
                 "--no-report"])
    text = capsys.readouterr().out
    assert code == 0
    assert "search: NSGA-II, 60 evaluations in 3 generations of 20" in text
    code = main(["optimize", "--preset", "harris2010", "--baseline", str(tmp_path / "r"),
                 "--out", str(tmp_path / "u"), "--no-report"])
    assert code == 2
    assert 'needs design.strategy = "nsga2"' in capsys.readouterr().err


# -- the report and the explorer read a search's run -----------------------------------------
def test_the_report_and_the_explorer_show_the_search_designs(small_run):
    from samm.explorer.server import ExplorerRun
    from samm.report import write_report

    t = table_of(small_run.path)
    cols = {n: t.column(n).to_numpy() for n in t.column_names}
    explorer = ExplorerRun(small_run.path)
    for r in (0, t.num_rows // 2, t.num_rows - 1):
        d = int(cols["design_id"][r])
        table = explorer.design(d)["mechanism"]
        assert table["base_q"] == [cols["base_q_x"][r], cols["base_q_y"][r]]
        assert table["base_r"] == [cols["base_r_x"][r], cols["base_r_y"][r]]
    html = write_report(small_run.path, figures=False).read_text()
    top = small_run.summary.to_json()["smart"][0]
    # the top design as the search evaluated it, not the grid's design of the same id
    assert (f"Design {top['design_id']}: Q = ({top['base_q_x']:.4g}, 0),"
            f" R = ({top['base_r_x']:.4g}, {top['base_r_y']:.4g}) in") in html


@pytest.mark.slow
def test_the_report_draws_the_search_convergence(small_run, tmp_path):
    import shutil

    from samm.report import write_report

    shutil.copytree(small_run.path, tmp_path / "run")
    html = write_report(tmp_path / "run").read_text()
    assert 'id="search"' in html
    assert "NSGA-II (pymoo) evaluated 60 designs in 3 generations of 20" in html
    assert "<tr><th>strategy</th><td>NSGA-II (pymoo)</td></tr>" in html
    assert "<tr><th>bounds of base_q_x</th><td>[0, 22]</td></tr>" in html
    assert (tmp_path / "run" / "figures" / "search.png").is_file()
    assert (tmp_path / "run" / "figures" / "search.svg").is_file()


@pytest.mark.slow
def test_a_search_on_a_local_dask_cluster_gives_the_same_table(small_run, tmp_path):
    r = run_study(small_study(), tmp_path / "dask", progress=False, workers=2)
    assert table_of(r.path).equals(table_of(small_run.path))


@pytest.mark.slow
def test_a_prescribed_workspace_disc_bounds_the_inscribed_radius(tmp_path):
    coarse = ["design.q_step=4.4", "design.r_step=4.4"]
    free = run_study(load_study(preset="harris2010", overrides=coarse), tmp_path / "free",
                     progress=False)
    disc = run_study(load_study(preset="harris2010", overrides=[
        *coarse, "design.constraints={workspace_disc=1.5, min_base_spacing=1.0}"]),
        tmp_path / "disc", progress=False)
    t = table_of(free.path)
    cols = {n: t.column(n).to_numpy() for n in t.column_names}
    q = np.hypot(cols["base_q_x"], cols["base_q_y"])
    r = np.hypot(cols["base_r_x"], cols["base_r_y"])
    qr = np.hypot(cols["base_q_x"] - cols["base_r_x"], cols["base_q_y"] - cols["base_r_y"])
    want = (cols["inscribed_radius"] >= 1.5) & (np.minimum(np.minimum(q, r), qr) >= 1.0)
    assert disc.summary.to_json()["counts"]["within_constraints"] == int(np.count_nonzero(want))
    assert all(row["final_area"] > 0 for row in disc.summary.to_json()["smart"])
    kept = pq.read_table(disc.path / "smart.parquet").column("inscribed_radius").to_numpy()
    assert len(kept) > 0
    assert np.all(kept >= 1.5)
    # the search: the representative candidate of a feasible design holds the disc
    s = small_study("design.constraints={workspace_disc=1.5}")
    assert search_goals(s).thresholds["inscribed_radius"] == (1.5, None)
    assert s.search.constraint_names() == ("space", "thresholds")
    run = run_study(s, tmp_path / "search", progress=False)
    kept = pq.read_table(run.path / "smart.parquet").column("inscribed_radius").to_numpy()
    assert len(kept) > 0
    assert np.all(kept >= 1.5)
    # a serial arm has no base pair, but a workspace disc is any mechanism's
    assert load_study(preset="serial2r-demo", overrides=[
        "design.constraints={workspace_disc=0.5}"]).search.constraints == {"workspace_disc": 0.5}


@pytest.mark.slow
def test_a_generation_pymoo_cannot_fill_is_topped_up_the_same_way_every_run(tmp_path):
    # a one-variable box two floats wide: NSGA-II runs out of distinct offspring at once
    study = load_study(preset="serial2r-demo", overrides=[
        'design.strategy="nsga2"', "design.population=4", "design.evaluations=12",
        "design.vary={}", "design.bounds={a1=[1.5, 1.5000000000000002]}"])
    a = run_study(study, tmp_path / "a", progress=False)
    b = run_study(study, tmp_path / "b", progress=False)
    ids = table_of(a.path).column("design_id").to_numpy()
    assert np.array_equal(np.unique(ids), np.arange(12))  # every generation is full
    assert table_of(a.path).equals(table_of(b.path))


def test_a_search_study_round_trips_through_toml():
    from samm.study import study_to_toml

    study = small_study("design.bounds={base_q_x=[0, 10], base_r_y=[-5, 5]}",
                        "design.constraints={min_base_spacing=1.0, workspace_disc=2.0}")
    again = study_from_tables(__import__("tomllib").loads(study_to_toml(study)))
    assert again.to_dict() == study.to_dict()
    assert again.search == study.search


def test_the_explorer_applies_the_designer_constraints_as_optimize_does(tmp_path):
    from samm.explorer.server import ExplorerRun

    study = load_study(preset="harris2010", overrides=[
        "design.q_step=4.4", "design.r_step=4.4", "design.constraints={min_base_spacing=3.0}"])
    r = run_study(study, tmp_path / "run", progress=False)
    explorer = ExplorerRun(r.path)
    sets = explorer.select(study.selection_settings)
    cols = explorer.columns
    assert len(sets["post"]) == r.summary.to_json()["counts"]["post_threshold"]
    assert len(sets["pareto"]) == r.summary.to_json()["counts"]["pareto"]
    assert sorted(int(cols["design_id"][i]) for i in sets["smart"]) == \
        sorted(row["design_id"] for row in r.summary.to_json()["smart"])


def test_a_baseline_of_another_mechanism_unit_or_step_is_refused_before_anything(tmp_path,
                                                                                 capsys):
    # issue 30 item 6: the hypervolume ratio against a 3-RRR front, or in other units, or at
    # another step (areas in points), measured nothing; now refused naming the baseline
    from samm.cli import main

    arm = run_study(load_study(preset="serial2r-demo"), tmp_path / "arm", progress=False)
    grid = run_study(load_study(preset="harris2010", overrides=["design.q_step=4.4",
                                                                  "design.r_step=8.8"]),
                     tmp_path / "grid", progress=False)
    study = small_study()
    with pytest.raises(ConfigError, match="is a run of the serial2r; this study's mechanism is"
                                          " the rpr3"):
        run_study(study, tmp_path / "a", progress=False, baseline=arm.path)
    with pytest.raises(ConfigError, match=r"was swept at workspace.h_step = 1.76; this study at"
                                          r" 0.88"):
        run_study(small_study("workspace.h_step=0.88"), tmp_path / "b", progress=False,
                  baseline=grid.path)
    mm = small_study('unit="mm"', "workspace.h_step=1.76")
    with pytest.raises(ConfigError, match="is in in; this study is in mm"):
        run_study(mm, tmp_path / "c", progress=False, baseline=grid.path)
    assert not any((tmp_path / d).exists() for d in "abc")  # refused before anything is made
    sets = [x for o in SMALL for x in ("--set", o)]
    assert main(["optimize", "--preset", "harris2010", *sets, "--baseline", str(arm.path),
                 "--out", str(tmp_path / "d"), "--no-report"]) == 2
    err = capsys.readouterr().err
    assert "--baseline" in err
    assert "is a run of the serial2r" in err
    assert not (tmp_path / "d").exists()


def test_a_bound_whose_end_is_not_a_design_is_refused():
    """Issue 30, item 6: ``h1 = [-5, -1]`` searched negative plates without a word, while
    ``mechanism.h1 = -1`` is refused."""
    from samm.errors import ConfigError
    from samm.study import load_study

    with pytest.raises(ConfigError, match=r"^design\.bounds\.h1 = \[-5\.0, -1\.0\]: its end -5"
                                          r" is not a design: h1 = -5\.0: must be positive"):
        load_study(overrides=['design.strategy="nsga2"', "design.bounds={h1=[-5, -1]}"])
    with pytest.raises(ConfigError, match=r"its end 0 is not a design"):
        load_study(overrides=['design.strategy="nsga2"', "design.bounds={h1=[0, 3]}"])
    assert load_study(overrides=['design.strategy="nsga2"', "design.bounds={h1=[0.5, 3]}"]
                      ).search.bounds["h1"] == (0.5, 3.0)
