"""The serial 2R arm through every command: evaluate, map, ik, fk, jacobian, optimize, report,
explore — the proof that a second mechanism needs nothing outside its own folder.

The study is the built-in preset ``serial2r-demo``: 9 designs (a1, a2 on a grid), one
orientation (the arm ignores phi), a coarse handle step.
"""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
import warnings

import numpy as np
import pytest

from samm import selection as sel
from samm.analysis.evaluation import evaluate
from samm.cli import main
from samm.designs import design_space
from samm.maps import fixed_phi_map
from samm.mechanisms.serial2r import (
    Serial2R,
    forward_kinematics,
    inverse_kinematics,
    jacobian,
    manipulability,
)
from samm.study import load_study
from samm.sweep import candidate_columns

pq = pytest.importorskip("pyarrow.parquet")

PRESET = ["--preset", "serial2r-demo"]
ARM = Serial2R(a1=2.0, a2=1.0)  # the preset's [mechanism]


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def _one_line_error(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    return lines[0]


# ------------------------------------------------------------------------------ kinematics
def test_ik_gives_the_elbow_up_angles_in_degrees(capsys):
    code, out, err = run(capsys, "ik", *PRESET, "--pose", "1.5", "1.0", "--json")
    assert code == 0, err
    data = json.loads(out)
    theta = inverse_kinematics(ARM, [1.5, 1.0])
    np.testing.assert_allclose(data["angles"], np.degrees(theta), rtol=1e-12)
    assert data["actuators"] == ["theta1", "theta2"]
    assert data["pose"] == {"x": 1.5, "y": 1.0}
    assert data["reachable"]
    assert data["within_limits"]
    assert data["angles"][1] > 0  # elbow up
    np.testing.assert_allclose(forward_kinematics(ARM, np.radians(data["angles"])), [1.5, 1.0],
                               atol=1e-12)
    code, out, _ = run(capsys, "ik", *PRESET, "--pose", "1.5", "1.0")
    assert code == 0
    assert "theta2 = " in out
    assert " deg" in out
    assert "serial2r-demo (serial2r): links a1=2, a2=1 in, elbow up" in out


def test_ik_out_of_reach_is_an_answer_not_an_error(capsys):
    code, out, _ = run(capsys, "ik", *PRESET, "--pose", "5", "0", "--json")
    assert code == 0
    data = json.loads(out)  # strict JSON: null, not NaN
    assert data["angles"] == [None, None]
    assert data["reachable"] is False
    code, out, _ = run(capsys, "ik", *PRESET, "--pose", "5", "0")
    assert "out of reach" in out


def test_fk_is_unique_with_its_det_j(capsys):
    code, out, err = run(capsys, "fk", *PRESET, "--joints", "30", "60", "--json")
    assert code == 0, err
    data = json.loads(out)
    theta = np.radians([30.0, 60.0])
    (s,) = data["solutions"]
    assert set(s) == {"x", "y", "det_j"}
    np.testing.assert_allclose([s["x"], s["y"]], forward_kinematics(ARM, theta), rtol=1e-12)
    assert s["det_j"] == pytest.approx(2.0 * 1.0 * math.sin(math.radians(60)), rel=1e-12)
    assert data["angles"] == [30.0, 60.0]
    # --lengths is the same option (the name of the 3-RPR's actuators)
    code, out2, _ = run(capsys, "fk", *PRESET, "--lengths", "30", "60", "--json")
    assert json.loads(out2) == data
    code, out, _ = run(capsys, "fk", *PRESET, "--joints", "-30", "-60")
    assert code == 0
    assert "1 assembly mode" in out


def test_jacobian_and_statics(capsys):
    code, out, err = run(capsys, "jacobian", *PRESET, "--pose", "1.5", "1.0", "--json",
                         "--wrench", "1", "-2")
    assert code == 0, err
    data = json.loads(out)
    theta = inverse_kinematics(ARM, [1.5, 1.0])
    j = jacobian(ARM, theta)
    np.testing.assert_allclose(data["jacobian"], j, rtol=1e-12)
    assert data["det_j"] == pytest.approx(float(manipulability(ARM, theta)), rel=1e-12)
    # central differences of the tip over the joint angles: an independent J
    h = 1e-6
    fd = np.column_stack([(forward_kinematics(ARM, theta + e) - forward_kinematics(ARM, theta - e))
                          / (2 * h) for e in (np.array([h, 0.0]), np.array([0.0, h]))])
    np.testing.assert_allclose(data["jacobian"], fd, atol=1e-8)
    tau = data["forces"]
    np.testing.assert_allclose(tau, j.T @ [1.0, -2.0], rtol=1e-12)  # tau = J^T f
    # ... and back: the torques hold that tip force in balance
    code, out, _ = run(capsys, "jacobian", *PRESET, "--pose", "1.5", "1.0", "--json",
                       "--forces", *map(str, tau))
    assert code == 0
    back = json.loads(out)["wrench"]
    np.testing.assert_allclose([back["fx"], back["fy"]], [1.0, -2.0], atol=1e-9)
    code, out, _ = run(capsys, "jacobian", *PRESET, "--pose", "1.5", "1.0")
    assert "J (xdot = J thetadot" in out


@pytest.mark.parametrize(
    ("argv", "code", "fragment"),
    [
        (["fk", *PRESET, "--joints", "1", "2", "3"], 2, "expected 2 arguments"),
        (["ik", *PRESET, "--pose", "1", "2", "3"], 2, "expected 2 arguments"),
        (["ik", *PRESET, "--pose", "1", "inf"], 2, "--pose values must be finite"),
        (["fk", *PRESET, "--joints", "1", "nan"], 2, "--joints must be finite"),
        (["jacobian", *PRESET, "--pose", "1", "1", "--forces", "1"], 2, "expected 2 arguments"),
        (["jacobian", *PRESET, "--pose", "5", "0"], 1, "out of the arm's reach"),
        (["jacobian", *PRESET, "--pose", "3", "0", "--forces", "1", "1"], 1, "singular"),
        (["evaluate", *PRESET, "--set", "mechanism.a1=0"], 2,
         "mechanism.a1 = 0: must be positive"),
        (["optimize", *PRESET, "--set", "design.vary={a3=[1.0]}"], 2,
         "design.vary.a3 = [1.0]: unknown design variable of serial2r (known: a1, a2)"),
        (["optimize", *PRESET, "--set", "design.space='thesis'"], 2,
         'design.space = \'thesis\': must be "grid"'),
    ],
)
def test_errors_are_one_line(capsys, argv, code, fragment):
    got, out, err = run(capsys, *argv)
    assert got == code
    assert out == ""
    assert fragment in _one_line_error(err)


def test_a_missing_kinematic_function_is_a_clean_error(capsys, monkeypatch):
    from samm.mechanisms.base import MechanismBase

    monkeypatch.setattr(Serial2R, "fk", MechanismBase.fk)
    code, out, err = run(capsys, "fk", *PRESET, "--joints", "30", "60")
    assert code == 2
    assert out == ""
    assert _one_line_error(err) == ("samm: error: forward kinematics is not available for"
                                    " mechanism serial2r")


def test_console_script_runs_the_arm():
    proc = subprocess.run([sys.executable, "-m", "samm", "fk", *PRESET, "--joints", "90", "90",
                           "--json"], capture_output=True, text=True, check=True)
    (s,) = json.loads(proc.stdout)["solutions"]
    np.testing.assert_allclose([s["x"], s["y"]], [-1.0, 2.0], atol=1e-12)  # up 2, then left 1


# ------------------------------------------------------------------------- one design's maps
def test_evaluate_matches_the_library(capsys, tmp_path):
    plot = tmp_path / "arm.png"
    code, out, err = run(capsys, "evaluate", *PRESET, "--json", "--plot", str(plot))
    assert code == 0, err
    data = json.loads(out)
    study = load_study(preset="serial2r-demo")
    ev = evaluate(study.mechanism, study.workspace)
    assert data["design"] == {"type": "serial2r", "a1": 2.0, "a2": 1.0, "elbow": "up"}
    assert len(data["workspaces"]) == len(ev.workspaces) == 1  # a ring of |det J| >= T
    assert data["workspaces"][0]["area_points"] == int(ev.workspaces.area_points[0])
    assert plot.stat().st_size > 1000
    code, out, _ = run(capsys, "evaluate", *PRESET)
    assert out.startswith("serial2r-demo (serial2r): links a1=2, a2=1 in, elbow up\n")


def test_map_counts_match_the_library(capsys, tmp_path):
    plot = tmp_path / "map.svg"
    code, out, err = run(capsys, "map", *PRESET, "--plot", str(plot), "--json", "--step", "0.2")
    assert code == 0, err
    data = json.loads(out)
    fmap = fixed_phi_map(ARM, 0.0, step=0.2)
    v = fmap.values
    assert data["points"] == v.size
    assert data["reachable_points"] == int(np.isfinite(v).sum())
    assert data["negative_points"] == 0  # elbow up: det J = a1 a2 sin(theta2) >= 0
    assert data["positive_points"] == int((v > 0).sum()) > 0
    # reachable exactly on the ring |a1 - a2| <= r <= a1 + a2
    gy, gx = np.meshgrid(fmap.ys, fmap.xs, indexing="ij")
    r = np.hypot(gx, gy)
    clear = (np.abs(r - 1.0) > 1e-9) & (np.abs(r - 3.0) > 1e-9)
    np.testing.assert_array_equal(np.isfinite(v)[clear], ((r >= 1.0) & (r <= 3.0))[clear])
    assert plot.read_text().lstrip().startswith(("<?xml", "<svg"))


# ---------------------------------------------------------------------------- a whole study
@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial2r") / "run"
    code = main(["optimize", *PRESET, "--out", str(out), "--json", "--no-progress"])
    assert code == 0
    return out


@pytest.fixture(scope="module")
def candidates(run_dir):
    table = pq.read_table(run_dir / "candidates.parquet")
    return {name: table.column(name).to_numpy() for name in table.column_names}


def test_optimize_sweeps_the_link_lengths(run_dir, candidates):
    space = design_space(load_study(preset="serial2r-demo"))
    assert len(space) == 9
    assert space.names == ("a1", "a2")
    assert list(candidates) == candidate_columns("serial2r")
    assert list(candidates)[:4] == ["a1", "a2", "design_id", "workspace"]
    assert not any(name.startswith("base_") for name in candidates)
    # every design's rows are those of evaluating it alone
    study = load_study(preset="serial2r-demo")
    for d in range(len(space)):
        rows = np.flatnonzero(candidates["design_id"] == d)
        ws = evaluate(space.mechanism(d), study.workspace).workspaces
        assert len(rows) == len(ws)
        np.testing.assert_array_equal(candidates["area_points"][rows], ws.area_points)
        a1, a2 = space.values[d]
        assert np.all(candidates["a1"][rows] == a1)
        assert np.all(candidates["a2"][rows] == a2)
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["counts"]["designs"] == 9
    assert summary["smart"], "no design kept"
    for row in summary["smart"]:
        assert {"a1", "a2", "rank", "final_area"} <= set(row)
        assert not any(k.startswith("base_") for k in row)


def test_optimize_prints_the_ranked_arms(tmp_path, capsys):
    code, out, err = run(capsys, "optimize", *PRESET, "--out", str(tmp_path / "r"),
                         "--no-progress", "--no-report")
    assert code == 0, err
    assert re.search(r"^\s+1\s+1\.000\s+\d+ .* a1 = [\d.]+, a2 = [\d.]+ in$", out, re.M), out
    assert "Q" not in out.split("ranked designs")[1]


def test_report_names_the_arm_not_the_3rpr(run_dir, capsys):
    page = (run_dir / "report.html").read_text("utf-8")  # written by optimize
    assert page.startswith("<!DOCTYPE html>")
    smart = pq.read_table(run_dir / "smart.parquet").to_pydict()
    top = smart["rank"].index(1)
    a1, a2 = smart["a1"][top], smart["a2"][top]
    assert f"a1 = {a1:g}, a2 = {a2:g} in" in page  # the top design's title
    assert "first link, a1" in page  # the [mechanism] table's labels
    for three_rpr in ("Q =", "R =", "base joint Q", "legs", "plate side", "Q step", "d<sub>min"):
        assert three_rpr not in page, three_rpr
    figures = run_dir / "figures"
    for rank, d in zip(smart["rank"], smart["design_id"], strict=True):
        if np.isfinite(smart["final_area"][smart["rank"].index(rank)]):
            assert (figures / f"design-{rank:02d}-{d}.png").exists()
    assert (figures / f"fixed-phi-{smart['design_id'][top]}.png").exists()
    # the command rewrites it
    code, out, err = run(capsys, "report", str(run_dir), "--no-figures")
    assert code == 0, err
    assert out.strip() == str(run_dir / "report.html")


# ------------------------------------------------------------------------------ the explorer
@pytest.fixture(scope="module")
def client(run_dir):
    pytest.importorskip("fastapi", reason="the explorer needs fastapi (pip install samm[explore])")
    pytest.importorskip("httpx", reason="the API tests need httpx")
    from samm.explorer import create_app

    with warnings.catch_warnings():  # starlette 1.x asks for httpx2 over httpx; either works
        warnings.filterwarnings("ignore", message=".*httpx")
        from fastapi.testclient import TestClient
    return TestClient(create_app(run_dir))


def test_explore_the_arm_run(client, run_dir, candidates, tmp_path, capsys):
    info = client.get("/api/run").json()
    assert info["name"] == "serial2r-demo"
    assert info["design_variables"] == ["a1", "a2"]
    assert info["n_designs"] == 9
    cand = client.get("/api/candidates").json()
    assert cand["columns"]["a1"] == candidates["a1"].tolist()

    # /api/select with the run's settings gives the run's own sets ...
    r = client.post("/api/select", json={})
    assert r.status_code == 200, r.text
    res = r.json()
    smart = pq.read_table(run_dir / "smart.parquet").to_pydict()
    pairs = {(int(candidates["design_id"][i]), int(candidates["workspace"][i]))
             for i in res["smart"]}
    assert pairs == set(zip(smart["design_id"], smart["workspace"], strict=True))
    # ... and the library's, for other objectives
    r = client.post("/api/select", json={"objectives": [{"name": "area", "direction": "max"},
                                                        {"name": "std", "direction": "min"}],
                                         "thresholds": {}})
    assert r.status_code == 200, r.text
    objectives = [sel.Objective("area", "max"), sel.Objective("std", "min")]
    F = sel.objective_matrix(candidates, objectives)
    assert sorted(r.json()["pareto"]) == sorted(sel.pareto_front(F).tolist())

    d = res["ranking"][0]["design_id"]
    design = client.get(f"/api/design/{d}").json()
    space = design_space(load_study(preset="serial2r-demo"))
    a1, a2 = space.values[d]
    assert design["title"] == f"a1 = {a1:g}, a2 = {a2:g}"
    assert design["mechanism"] == {"type": "serial2r", "a1": a1, "a2": a2, "elbow": "up"}
    assert design["variables"] == {"a1": a1, "a2": a2}
    png = client.get(f"/api/design/{d}/figure.png")
    assert png.status_code == 200
    assert png.content.startswith(b"\x89PNG")

    # the export is a study of that one arm, which the commands accept
    r = client.get(f"/api/design/{d}/study.toml")
    assert r.status_code == 200
    path = tmp_path / "arm.toml"
    path.write_bytes(r.content)
    study = load_study(path)
    assert study.mechanism == Serial2R(a1=a1, a2=a2)
    assert len(design_space(study)) == 1  # no [design] table: the study's own design
    capsys.readouterr()
    assert main(["evaluate", str(path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    ws = evaluate(Serial2R(a1=a1, a2=a2), study.workspace).workspaces
    assert [w["area_points"] for w in out["workspaces"]] == ws.area_points.tolist()
    assert main(["fk", str(path), "--joints", "0", "90", "--json"]) == 0
    (s,) = json.loads(capsys.readouterr().out)["solutions"]
    np.testing.assert_allclose([s["x"], s["y"]], [a1, a2], atol=1e-12)
