"""The 3-RRR through the commands, on the preset ``rrr3-demo``: ik, fk (every assembly mode
with its modes), jacobian (motor torques), optimize, report and the explorer."""

from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pytest

from samm.analysis.evaluation import evaluate
from samm.cli import main
from samm.designs import design_space
from samm.mechanisms.rrr3 import Rrr3, forward_kinematics, inverse_kinematics, jacobian
from samm.study import load_study
from samm.sweep import candidate_columns

pq = pytest.importorskip("pyarrow.parquet")

PRESET = ["--preset", "rrr3-demo"]
MECH = Rrr3(base_radius=6.0, plate_radius=1.1547005383792515, l1=4.0, l2=4.0)  # 2/sqrt(3)
POSE = [0.5, -0.3, math.radians(5.0)]


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_the_preset():
    study = load_study(preset="rrr3-demo")
    assert study.mechanism == MECH
    assert study.unit == "in"
    assert len(design_space(study)) == 45


def test_ik_and_fk_through_the_commands(capsys):
    code, out, err = run(capsys, "ik", *PRESET, "--pose", "0.5", "-0.3", "5", "--json")
    assert code == 0, err
    data = json.loads(out)
    assert data["actuators"] == ["q1", "q2", "q3"]
    q = np.radians(data["angles"])
    np.testing.assert_allclose(q, inverse_kinematics(MECH, POSE), rtol=1e-12)
    code, out, err = run(capsys, "fk", *PRESET, "--actuators",
                         *map(repr, np.degrees(q).tolist()), "--json")
    assert code == 0, err
    sols = json.loads(out)["solutions"]
    assert len(sols) == len(forward_kinematics(MECH, q))
    hit = [s for s in sols if abs(s["x"] - 0.5) + abs(s["y"] + 0.3) < 1e-9]
    assert len(hit) == 1
    assert hit[0]["working_mode"] == "+++"
    assert hit[0]["assembly_mode"] == "-"
    for s in sols:  # each verified by IK in its own working mode
        back = inverse_kinematics(MECH, [s["x"], s["y"], math.radians(s["phi"])],
                                  s["working_mode"])
        np.testing.assert_allclose(back, q, atol=1e-9)


def test_jacobian_gives_the_motor_torques(capsys):
    code, out, err = run(capsys, "jacobian", *PRESET, "--pose", "0.5", "-0.3", "5", "--wrench",
                         "1.5", "-2", "0.3", "--json")
    assert code == 0, err
    data = json.loads(out)
    j = jacobian(MECH, POSE, inverse_kinematics(MECH, POSE))
    np.testing.assert_allclose(data["jacobian"], j, rtol=1e-9)
    np.testing.assert_allclose(data["forces"], j.T @ [1.5, -2.0, 0.3], rtol=1e-9)


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("rrr3") / "run"
    code = main(["optimize", *PRESET, "--out", str(out), "--json", "--no-progress",
                 "--no-report"])
    assert code == 0
    assert main(["report", str(out), "--no-figures"]) == 0
    return out


def test_optimize_sweeps_the_3rrr(run_dir):
    table = pq.read_table(run_dir / "candidates.parquet")
    cand = {name: table.column(name).to_numpy() for name in table.column_names}
    # the preset's [build] link_width maps the clearance layer (issue 28)
    # the study's design (the symmetric form) names the columns; the type name alone is
    # the general form's (issue 31)
    study = load_study(preset="rrr3-demo")
    assert list(cand) == candidate_columns(study.mechanism, layers=("clearance",))
    assert list(cand)[:4] == ["base_radius", "plate_radius", "l1", "l2"]
    space = design_space(study)
    for d in (0, 22, 44):  # a design's rows are those of evaluating it alone
        rows = np.flatnonzero(cand["design_id"] == d)
        ws = evaluate(space.mechanism(d), study.workspace).workspaces
        assert len(rows) == len(ws)
        np.testing.assert_array_equal(cand["area_points"][rows], ws.area_points)
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["counts"]["designs"] == 45
    assert summary["smart"], "no design kept"
    page = (run_dir / "report.html").read_text("utf-8")
    assert page.startswith("<!DOCTYPE html>")
    assert "proximal links, l1" in page
    assert "base joint Q" not in page


def test_explore_the_3rrr_run(run_dir):
    pytest.importorskip("fastapi", reason="the explorer needs fastapi (pip install samm[explore])")
    pytest.importorskip("httpx", reason="the API tests need httpx")
    from samm.explorer import create_app

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*httpx")
        from fastapi.testclient import TestClient
    client = TestClient(create_app(run_dir))
    info = client.get("/api/run").json()
    assert info["design_variables"] == ["base_radius", "l1", "l2"]
    res = client.post("/api/select", json={}).json()
    d = res["ranking"][0]["design_id"]
    design = client.get(f"/api/design/{d}").json()
    assert design["mechanism"]["type"] == "rrr3"
    png = client.get(f"/api/design/{d}/figure.png")
    assert png.status_code == 200
    assert png.content.startswith(b"\x89PNG")


@pytest.mark.slow
def test_the_report_draws_the_3rrr(tmp_path):
    out = tmp_path / "run"
    assert main(["optimize", *PRESET, "--out", str(out), "--no-progress"]) == 0
    page = (out / "report.html").read_text("utf-8")
    assert "<img" in page or "<svg" in page


@pytest.mark.slow
def test_the_dask_path_gives_the_serial_rows(tmp_path):
    pytest.importorskip("distributed")
    from samm.sweep import run_sweep

    study = load_study(preset="rrr3-demo")
    serial = run_sweep(study, tmp_path / "serial", chunk_size=8, progress=False)
    dask = run_sweep(study, tmp_path / "dask", chunk_size=8, progress=False, workers=2)
    table = pq.read_table(dask.candidates)
    assert table.num_rows == pq.read_table(serial.candidates).num_rows
    assert table.equals(pq.read_table(serial.candidates))
