"""The best characteristic length (issue 18): Angeles's L, the one minimizing the condition
number of the Jacobian with its rotation part scaled by L, at a pose and over a workspace (the
L maximizing the global conditioning index), for the 3-RPR, 3-RRR and 3-PRR; its API
(``samm.analysis.dexterity``) against a brute-force search over L and the closed-form isotropic
length of the symmetric designs, and the ``samm conditioning`` command."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from _isotropy import isotropic_length
from samm.analysis.dexterity import (
    best_characteristic_length,
    default_characteristic_length,
    global_conditioning_index,
    workspace_poses,
)
from samm.analysis.evaluation import evaluate
from samm.cli import main
from samm.mechanisms.fivebar import FiveBar
from samm.mechanisms.prr3 import Prr3
from samm.mechanisms.rpr3 import Rpr3
from samm.mechanisms.rrr3 import Rrr3
from samm.mechanisms.serial2r import Serial2R
from samm.study import load_study

PLATE = 2.0 / math.sqrt(3.0)
MECHS = {
    "rpr3": Rpr3(base_q=(2.2, 0.0), base_r=(2.2, 2.2)),
    "rrr3": Rrr3(base_radius=6.0, plate_radius=PLATE, l1=4.0, l2=4.0),
    "prr3": Prr3(base_radius=5.0, plate_radius=PLATE, l=6.0),
}
GRID = np.geomspace(0.02, 40.0, 400)  # the brute-force oracle's lengths


def _usable_poses(mech, n, seed):
    """n usable poses, drawn at random over the design's handle box and +-20 degrees."""
    rng = np.random.default_rng(seed)
    half = mech.grid_half_width()
    cx, cy = mech.grid_center()
    pts = np.column_stack([cx + rng.uniform(-half, half, 20000),
                           cy + rng.uniform(-half, half, 20000),
                           rng.uniform(-0.35, 0.35, 20000)])
    ok = np.isfinite(mech.pose_layer("conditioning", pts, None))
    assert ok.sum() >= n
    return pts[ok][:n]


def _brute(mech, poses, grid=GRID):
    values = [global_conditioning_index(mech, poses, float(length)) for length in grid]
    k = int(np.argmax(values))
    return float(grid[k]), float(values[k])


@pytest.mark.parametrize("name", list(MECHS))
def test_at_a_pose_the_best_length_beats_a_brute_force_search(name):
    mech = MECHS[name]
    for pose in _usable_poses(mech, 4, seed=7):
        best = best_characteristic_length(mech, pose)
        top = global_conditioning_index(mech, pose[None, :], best)
        length, value = _brute(mech, pose[None, :])
        assert top >= value - 1e-9
        assert abs(math.log(best / length)) < 0.03  # within the grid's resolution (~1.9 %)


@pytest.mark.parametrize("name", list(MECHS))
def test_the_default_length_is_the_layers_default(name):
    mech = MECHS[name]
    pts = _usable_poses(mech, 20, seed=3)
    default = default_characteristic_length(mech)
    assert default > 0
    np.testing.assert_array_equal(
        mech.pose_layer("conditioning", pts, None),
        mech.pose_layer("conditioning", pts, {"characteristic_length": default}))


def test_the_default_lengths_by_hand():
    assert default_characteristic_length(MECHS["rpr3"]) == pytest.approx(PLATE, rel=1e-12)
    assert default_characteristic_length(MECHS["rrr3"]) == PLATE
    assert default_characteristic_length(MECHS["prr3"]) == PLATE


@pytest.mark.parametrize("mech", [Serial2R(a1=1.0, a2=1.0),
                                  FiveBar(d=1.0, l1=2.0, l2=2.0, L1=2.0, L2=2.0)],
                         ids=["serial2r", "fivebar"])
def test_a_jacobian_of_one_unit_has_no_characteristic_length(mech):
    with pytest.raises(ValueError, match="one unit"):
        default_characteristic_length(mech)
    with pytest.raises(ValueError, match="one unit"):
        best_characteristic_length(mech, [[0.0, 0.0]])


def test_bad_bounds_and_unusable_poses_are_refused():
    mech = MECHS["rrr3"]
    pose = [0.0, 0.0, 0.0]
    for bounds in [(2.0, 1.0), (0.0, 1.0), (1.0, math.inf)]:
        with pytest.raises(ValueError, match="bounds"):
            best_characteristic_length(mech, pose, bounds)
    with pytest.raises(ValueError, match="usable"):
        best_characteristic_length(mech, [pose, [100.0, 0.0, 0.0]])


def test_workspace_poses_are_every_location_at_every_orientation():
    mech = MECHS["rrr3"]
    study = load_study(preset="rrr3-demo")
    ev = evaluate(mech, study.workspace, step=0.9)
    mask = ev.labels == ev.workspaces.label[0]
    poses = workspace_poses(ev.map, mask)
    n_phi = ev.map.phis.size
    assert poses.shape == (int(mask.sum()) * n_phi, 3)
    # each location once per orientation, each orientation once per location
    locs = {(x, y) for x, y in poses[:, :2]}
    assert len(locs) == int(mask.sum())
    np.testing.assert_array_equal(poses[:n_phi, 2], ev.map.phis)
    assert np.all(np.isfinite(mech.pose_layer("conditioning", poses, None)))


# -- the command ---------------------------------------------------------------------------------
def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def _strict(text):
    def refuse(name):
        raise ValueError(f"not strict JSON: {name}")
    return json.loads(text, parse_constant=refuse)


@pytest.mark.parametrize("preset", ["rrr3-demo", "prr3-demo"])
def test_the_command_at_the_symmetric_pose_gives_the_isotropic_length(capsys, preset):
    """The presets' designs are symmetric: at P = 0 the closed form gives L* with kappa = 1."""
    mech = load_study(preset=preset).mechanism
    expected = isotropic_length(mech, [0.0, 0.0, 0.0])
    code, out, err = run(capsys, "conditioning", "--preset", preset, "--pose", "0", "0", "0",
                         "--json")
    assert code == 0, err
    data = _strict(out)
    assert data["scope"] == "pose"
    assert data["unit"] == "in"
    assert data["characteristic_length"]["best"] == pytest.approx(expected, rel=1e-5)
    assert data["characteristic_length"]["default"] == mech.plate_radius
    assert data["characteristic_length"]["study"] is None
    # the search stops within xtol = 1e-6 of log L*, and 1/kappa has a kink at L*
    assert data["inverse_condition"]["best"] == pytest.approx(1.0, abs=1e-5)
    rho = mech.plate_radius / expected
    assert data["inverse_condition"]["default"] == pytest.approx(min(rho, 1 / rho), rel=1e-9)
    assert data["inverse_condition"]["study"] is None


def test_the_command_over_the_largest_workspace(capsys):
    """The L maximizing the global conditioning index of the largest workspace, against a
    brute-force search over the same poses; the study's own L reported beside it."""
    args = ["conditioning", "--preset", "rrr3-demo", "--step", "0.9",
            "--set", "workspace.characteristic_length=0.9"]
    code, out, err = run(capsys, *args, "--json")
    assert code == 0, err
    data = _strict(out)
    assert data["scope"] == "workspace"
    study = load_study(preset="rrr3-demo")
    ev = evaluate(study.mechanism, study.workspace, step=0.9)
    poses = workspace_poses(ev.map, ev.labels == ev.workspaces.label[0])
    assert data["workspace"] == {"step": 0.9, "locations": poses.shape[0] // ev.map.phis.size,
                                 "orientations": int(ev.map.phis.size),
                                 "poses": poses.shape[0]}
    length, value = _brute(study.mechanism, poses, np.geomspace(0.1, 10.0, 200))  # 2.3 % apart
    lengths, gci = data["characteristic_length"], data["conditioning_index"]
    assert gci["best"] >= value - 1e-9
    assert abs(math.log(lengths["best"] / length)) < 0.03
    assert lengths["study"] == 0.9
    assert gci["study"] == pytest.approx(global_conditioning_index(study.mechanism, poses, 0.9),
                                         rel=1e-12)
    assert gci["default"] == pytest.approx(global_conditioning_index(study.mechanism, poses),
                                           rel=1e-12)
    assert gci["best"] >= max(gci["default"], gci["study"])
    # the text form says the same
    code, out, err = run(capsys, *args)
    assert code == 0, err
    assert f"{lengths['best']:12.6g} in" in out
    assert "workspace.characteristic_length" in out


def test_the_command_with_bounds(capsys):
    code, out, err = run(capsys, "conditioning", "--preset", "rrr3-demo", "--pose", "0", "0",
                         "0", "--bounds", "3", "5", "--json")
    assert code == 0, err
    data = _strict(out)
    assert data["bounds"] == [3.0, 5.0]
    assert data["characteristic_length"]["best"] == pytest.approx(3.0, rel=1e-5)


@pytest.mark.parametrize(("argv", "needle"), [
    (["--preset", "serial2r-demo", "--pose", "1", "1"], "has no characteristic length"),
    (["--preset", "rrr3-demo", "--pose", "100", "0", "0"], "--pose x=100 y=0 phi=0 deg is not"),
    (["--preset", "rrr3-demo", "--pose", "0", "0"], "--pose: expected 3"),
    (["--preset", "rrr3-demo", "--pose", "0", "0", "0", "--bounds", "2", "1"], "--bounds"),
    (["--preset", "rrr3-demo", "--pose", "0", "0", "0", "--bounds", "0", "1"], "--bounds"),
    (["--preset", "rrr3-demo", "--step", "-1"], "--step"),
])
def test_the_command_names_the_bad_argument(capsys, argv, needle):
    code, out, err = run(capsys, "conditioning", *argv)
    assert code == 2
    assert out == ""
    assert needle in err


def test_the_prr3_conditioning_layer_is_nan_where_not_usable():
    """Over the whole handle box, not usable poses give NaN and usable ones their value (the
    stand-in pose of a not usable one has b_i = 0, where the SVD of B^-1 A failed)."""
    mech = MECHS["prr3"]
    rng = np.random.default_rng(11)
    half = mech.grid_half_width()
    pts = np.column_stack([rng.uniform(-half, half, 5000), rng.uniform(-half, half, 5000),
                           rng.uniform(-0.35, 0.35, 5000)])
    got = mech.pose_layer("conditioning", pts, None)
    ok, _ = mech.reachable_manipulability(pts)
    assert 0 < ok.sum() < ok.size
    np.testing.assert_array_equal(np.isfinite(got), ok)
    assert np.all((got[ok] > 0) & (got[ok] <= 1))
