"""`samm evaluate` and `samm map`: one design mapped, split and characterized; figures drawn."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from samm.analysis.evaluation import evaluate
from samm.cli import main
from samm.maps import _phi_range_map_reference
from samm.mechanisms.serial2r import Serial2R
from samm.study import load_study
from samm.workspaces import characterize

ISSUE_ARGS = ["--preset", "harris2010", "--set", "mechanism.base_q=[2.2,0]",
              "--set", "mechanism.base_r=[2.2,2.2]", "--set", "workspace.h_step=0.3"]


@pytest.mark.slow
def test_evaluate_json_as_the_issue_shows(capsys):
    assert main(["evaluate", *ISSUE_ARGS, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["design"]["base_q"] == [2.2, 0.0]
    assert data["map"]["nx"] == data["map"]["ny"] == 147
    assert data["map"]["phi_samples"] == 91
    ws = data["workspaces"]
    assert len(ws) >= 1
    for key in ("sign", "area_points", "area", "perimeter_points", "compactness", "mean", "std",
                "median", "inscribed_radius"):
        assert key in ws[0]
    areas = [w["area_points"] for w in ws]
    assert areas == sorted(areas, reverse=True)
    # Same numbers as the library, computed independently through the NumPy reference map.
    study = load_study(overrides=ISSUE_ARGS[3::2])
    w = study.workspace
    ref = _phi_range_map_reference(study.mechanism, step=0.3, phi_min=w.phi_min,
                                   phi_max=w.phi_max, phi_step=w.phi_step, threshold=w.threshold)
    chars = characterize(ref.values, step=0.3, origin=ref.origin)
    assert areas == chars.area_points.tolist()
    np.testing.assert_allclose([w["compactness"] for w in ws], chars.compactness)
    for w in ws:
        assert w["area"] == pytest.approx(w["area_points"] * 0.09)
        assert w["compactness"] == pytest.approx(w["perimeter_points"] ** 2 / w["area_points"])


def test_evaluate_table_and_plot(capsys, tmp_path):
    out_png = tmp_path / "ev.png"
    assert main(["evaluate", *ISSUE_ARGS, "--plot", str(out_png)]) == 0
    text = capsys.readouterr().out
    assert "workspace(s), largest first" in text
    assert "compact" in text
    _assert_png_has_content(out_png)
    svg = tmp_path / "ev.svg"
    assert main(["evaluate", *ISSUE_ARGS, "--plot", str(svg)]) == 0
    assert svg.read_text().lstrip().startswith("<?xml")


def test_map_command_draws_a_fixed_phi_map(capsys, tmp_path):
    out_png = tmp_path / "map.png"
    assert main(["map", "--phi", "30", "--step", "0.4", "--plot", str(out_png), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["reachable_points"] > 0
    assert data["positive_points"] + data["negative_points"] <= data["reachable_points"]
    _assert_png_has_content(out_png)


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["evaluate", "--step", "0"], "--step must be positive"),
        (["evaluate", "--plot", "x.jpg"], "use a .png, .svg or .pdf"),
        (["evaluate", "--plot", "/nonexistent-dir/x.png"], "does not exist"),
        (["map"], "required: --plot"),
        (["evaluate", "--set", "workspace.phi_step=0"], "workspace.phi_step = 0: must be positive"),
        (["evaluate", "--set", "workspace.phi_min=95"], "must not exceed workspace.phi_max"),
        (["evaluate", "--set", "workspace.threshold=-1"], "must not be negative"),
        (["evaluate", "--set", "design.q_step=-1"], "design.q_step = -1: must be positive"),
    ],
)
def test_evaluate_usage_errors(capsys, argv, fragment):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert fragment in err[0]


def test_evaluate_any_mechanism_serial_arm():
    arm = Serial2R(a1=2.0, a2=1.0)
    study = load_study(overrides=["workspace.threshold=0.5"])
    ev = evaluate(arm, study.workspace, step=0.1)
    # One annular workspace of det J > 0 (elbow up) between the radii where |det J| = 0.5.
    assert len(ev.workspaces) == 1
    assert ev.workspaces.sign[0] == 1
    c_lim = math.sqrt(1 - (0.5 / 2.0) ** 2)  # |sin theta2| >= 0.25
    r_in = math.sqrt(5 - 4 * c_lim)
    r_out = math.sqrt(5 + 4 * c_lim)
    area = math.pi * (r_out**2 - r_in**2)
    assert ev.workspaces.area[0] == pytest.approx(area, rel=0.05)
    assert ev.to_dict()["design"] == {"type": "serial2r", "a1": 2.0, "a2": 1.0, "elbow": "up"}


def test_plot_of_a_design_without_workspace(tmp_path):
    from samm.plotting import plot_evaluation

    study = load_study(overrides=["mechanism.base_q=[22,0]", "mechanism.base_r=[-22,0]"])
    ev = evaluate(study.mechanism, study.workspace)
    assert len(ev.workspaces) == 0
    assert ev.pose_inside_largest() is None
    plot_evaluation(ev, tmp_path / "empty.png")
    _assert_png_has_content(tmp_path / "empty.png")


def _assert_png_has_content(path):
    import matplotlib.image as mpimg

    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    img = mpimg.imread(path)
    assert img.shape[0] > 200
    assert img.shape[1] > 200
    # Not blank: many distinct colours.
    assert len(np.unique(img.reshape(-1, img.shape[-1]), axis=0)) > 50
