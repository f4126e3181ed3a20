"""The five-bar pantograph through the commands, on the preset ``haply-2diy``: ik, fk
(``--actuators``, both assembly modes with their modes), jacobian (motor torques), optimize,
report and the explorer."""

from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pytest

from samm.analysis.evaluation import evaluate
from samm.cli import main
from samm.designs import design_space
from samm.mechanisms.fivebar import FiveBar, forward_kinematics, inverse_kinematics, jacobian
from samm.study import load_study
from samm.sweep import candidate_columns

pq = pytest.importorskip("pyarrow.parquet")

PRESET = ["--preset", "haply-2diy"]
BAR = FiveBar(d=0.038, l1=0.07, l2=0.07, L1=0.09, L2=0.09, handle_y_min=0.0)  # Gen 3
BAR_2018 = FiveBar(d=0.02, l1=0.05, l2=0.05, L1=0.07, L2=0.07)  # preset haply-2diy-2018


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_the_preset_is_haply_geometry():
    study = load_study(preset="haply-2diy")
    assert study.mechanism == BAR
    assert study.unit == "m"
    assert len(design_space(study)) == 27


def test_the_2018_preset_keeps_the_2018_geometry():
    study = load_study(preset="haply-2diy-2018")
    assert study.mechanism == BAR_2018
    assert study.unit == "m"
    assert len(design_space(study)) == 27


def test_ik_gives_the_motor_angles_in_degrees(capsys):
    code, out, err = run(capsys, "ik", *PRESET, "--pose", "0.01", "0.08", "--json")
    assert code == 0, err
    data = json.loads(out)
    assert data["actuators"] == ["q1", "q2"]
    np.testing.assert_allclose(data["angles"], np.degrees(inverse_kinematics(BAR, [0.01, 0.08])),
                               rtol=1e-12)


@pytest.mark.parametrize("flag", ["--actuators", "--joints"])
def test_fk_gives_both_assembly_modes_with_their_modes(capsys, flag):
    q = np.degrees(inverse_kinematics(BAR, [0.01, 0.08]))
    code, out, err = run(capsys, "fk", *PRESET, flag, *map(repr, q.tolist()), "--json")
    assert code == 0, err
    sols = json.loads(out)["solutions"]
    assert len(sols) == 2
    both = forward_kinematics(BAR, np.radians(q))
    assert sols[0]["assembly_mode"] == "+"
    assert sols[1]["assembly_mode"] == "-"
    np.testing.assert_allclose([sols[0]["x"], sols[0]["y"]], both[0], rtol=1e-12)
    np.testing.assert_allclose([sols[0]["x"], sols[0]["y"]], [0.01, 0.08], atol=1e-12)
    np.testing.assert_allclose([sols[1]["x"], sols[1]["y"]], both[1], rtol=1e-12)
    assert sols[0]["working_mode"] == "-+"
    for s in sols:  # each verified by IK in its own working mode
        back = inverse_kinematics(BAR, [s["x"], s["y"]], s["working_mode"])
        np.testing.assert_allclose(np.degrees(back), q, atol=1e-9)
    code, out, err = run(capsys, "fk", *PRESET, "--actuators", *map(repr, q.tolist()))
    assert code == 0, err
    assert "2 assembly modes" in out
    assert "working_mode=-+" in out


def test_jacobian_gives_the_motor_torques(capsys):
    code, out, err = run(capsys, "jacobian", *PRESET, "--pose", "0.01", "0.08", "--wrench",
                         "1.5", "-2", "--json")
    assert code == 0, err
    data = json.loads(out)
    j = jacobian(BAR, [0.01, 0.08], inverse_kinematics(BAR, [0.01, 0.08]))
    np.testing.assert_allclose(data["jacobian"], j, rtol=1e-12)
    np.testing.assert_allclose(data["forces"], j.T @ [1.5, -2.0], rtol=1e-12)
    assert data["det_j"] == pytest.approx(float(np.linalg.det(j)), rel=1e-12)


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("fivebar") / "run"
    # the report's figures are drawn apart (matplotlib's 3-D projection warned of an overflow on
    # one of these designs under warnings-as-errors, depending on what was drawn before)
    code = main(["optimize", *PRESET, "--out", str(out), "--json", "--no-progress",
                 "--no-report"])
    assert code == 0
    assert main(["report", str(out), "--no-figures"]) == 0
    return out


def test_optimize_sweeps_the_pantograph(run_dir):
    table = pq.read_table(run_dir / "candidates.parquet")
    cand = {name: table.column(name).to_numpy() for name in table.column_names}
    # the preset maps force and the haptic layers, and its [build] link_width the clearance
    # layer (issue 28)
    layers = ("force", "resolution", "force_resolution", "inertia", "clearance")
    assert load_study(preset="haply-2diy").workspace.layers == layers
    assert list(cand) == candidate_columns("fivebar", layers=layers)
    assert list(cand)[:5] == ["d", "l1", "l2", "L1", "L2"]
    study = load_study(preset="haply-2diy")
    space = design_space(study)
    for d in (0, 13, 26):  # a design's rows are those of evaluating it alone
        rows = np.flatnonzero(cand["design_id"] == d)
        ws = evaluate(space.mechanism(d), study.workspace).workspaces
        assert len(rows) == len(ws)
        np.testing.assert_array_equal(cand["area_points"][rows], ws.area_points)
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["counts"]["designs"] == 27
    assert summary["smart"], "no design kept"
    page = (run_dir / "report.html").read_text("utf-8")
    assert page.startswith("<!DOCTYPE html>")
    assert "distal link 1, L1" in page
    assert "base joint Q" not in page


def test_explore_the_pantograph_run(run_dir):
    pytest.importorskip("fastapi", reason="the explorer needs fastapi (pip install samm[explore])")
    pytest.importorskip("httpx", reason="the API tests need httpx")
    from samm.explorer import create_app

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*httpx")
        from fastapi.testclient import TestClient
    client = TestClient(create_app(run_dir))
    info = client.get("/api/run").json()
    assert info["design_variables"] == ["d", "L1", "L2"]
    res = client.post("/api/select", json={}).json()
    d = res["ranking"][0]["design_id"]
    design = client.get(f"/api/design/{d}").json()
    assert design["mechanism"]["type"] == "fivebar"
    png = client.get(f"/api/design/{d}/figure.png")
    assert png.status_code == 200
    assert png.content.startswith(b"\x89PNG")
    assert math.isfinite(design["variables"]["d"])


@pytest.mark.slow
def test_the_dask_path_gives_the_serial_rows(tmp_path):
    pytest.importorskip("distributed")
    from samm.sweep import run_sweep

    study = load_study(preset="haply-2diy")
    serial = run_sweep(study, tmp_path / "serial", chunk_size=8, progress=False)
    dask = run_sweep(study, tmp_path / "dask", chunk_size=8, progress=False, workers=2)
    table = pq.read_table(dask.candidates)
    assert table.num_rows == 27
    assert table.equals(pq.read_table(serial.candidates))
