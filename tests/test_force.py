"""Force capability (issue 15): the ``force`` layer's kernels, their NumPy references, the
statics module, and the layer's summaries.

Oracles: a linear program (scipy.optimize.linprog) over the actuator efforts, built from the
forward statics ``w = wrench_from_forces(tau)`` (no J^-T anywhere) for many directions; the
isotropic serial 2R arm (a1 = sqrt(2) a2, theta2 = 135 deg: |column i of J| = a2 for both
joints, so the isotropic force is limit / a2 exactly); virtual work with central finite
differences of the inverse kinematics (tau . qdot = w . xdot); brute-force minima over the phi
samples.
"""

from __future__ import annotations

import json
import math

import numba
import numpy as np
import pytest
from scipy.optimize import linprog

from _tools import singular_pose
from samm import maps
from samm.analysis.evaluation import evaluate
from samm.errors import ConfigError
from samm.maps import layers as registry
from samm.mechanisms import _dispatch, statics
from samm.mechanisms import _layer_ids as ids
from samm.mechanisms.fivebar import FiveBar
from samm.mechanisms.rpr3 import Rpr3, plate_joints
from samm.mechanisms.serial2r import Serial2R
from samm.mechanisms.serial2r import forward_kinematics as fk2r
from samm.study import WorkspaceSettings, load_study, study_from_tables, study_to_toml
from samm.workspaces.characteristics import Units, by_name


@numba.njit
def _force_at(kind, params, limit, poses):
    out = np.empty(poses.shape[0])
    consts = np.zeros(ids.N_LAYER_ARGS)
    args = np.zeros(ids.N_LAYER_ARGS)
    args[0] = limit
    ok = _dispatch.layer_prepare(kind, ids.FORCE, params, args, consts)
    table = _dispatch.prepare(kind, params, poses[:, 2].copy())
    for i in range(poses.shape[0]):
        out[i] = _dispatch.layer_point(kind, ids.FORCE, params, table, consts, i, poses[i, 0],
                                       poses[i, 1], poses[i, 2])
    return out, ok


def force_kernel(mech, poses, limit=0.0):
    got, ok = _force_at(mech.kernel_id, mech.params, float(limit),
                        np.ascontiguousarray(poses, dtype=np.float64))
    assert ok
    return got


def pt(mech, pose):
    """The mechanism's own pose (x, y, phi or x, y) of a row of poses_of."""
    return pose[:len(mech.pose)]


def rpr3():
    return Rpr3(base_q=(2.2, 0.0), base_r=(2.2, 2.2))


def poses_of(mech, rng, n):
    """n random usable poses (legs within limits, |det J| > 1e-2)."""
    out = []
    while len(out) < n:
        if isinstance(mech, Serial2R):
            theta = [rng.uniform(-np.pi, np.pi), rng.uniform(0.2, np.pi - 0.2)]
            out.append([*fk2r(mech, np.array(theta)), 0.0])
            continue
        if isinstance(mech, FiveBar):  # usable in its modes (det J finite there)
            xy = rng.uniform([-0.06, -0.02], [0.08, 0.13])
            if np.isfinite(mech.pose_layer("det_j", xy[None])[0]):
                out.append([*xy, 0.0])
            continue
        pose = np.array([*rng.uniform(-4, 6, 2), rng.uniform(-np.pi, np.pi)])
        ok, w = mech.reachable_manipulability(pose)
        if ok and abs(w) > 1e-2:
            out.append(pose)
    return np.array(out)


def mechanisms():
    return [rpr3(), Rpr3(base_q=(7.0, 1.0), base_r=(3.0, 6.0), h1=1.5, h2=2.5, beta=1.1,
                         d_min=1.0, d_max=12.0),
            Serial2R(a1=2.0, a2=1.5), Serial2R(a1=1.0, a2=1.0, elbow="down"),
            load_study(preset="haply-2diy").mechanism]  # the five-bar of the Haply 2DIY


def wrench_matrix(mech, pose):
    """A with w = A tau, from the forward statics only."""
    n = len(mech.actuators)
    return np.stack([mech.wrench_from_forces(pose, e) for e in np.eye(n)], axis=-1)


def lp_max_force(mech, pose, u, lo, hi):
    """max t s.t. A tau = (t u, 0 moment), lo <= tau <= hi, by linear programming."""
    a = wrench_matrix(mech, pose)
    nw, n = a.shape
    target = np.zeros(nw)
    target[:2] = u
    # variables (tau_1..tau_n, t): A tau - t target = 0
    a_eq = np.hstack([a, -target[:, None]])
    res = linprog(np.r_[np.zeros(n), -1.0], A_eq=a_eq, b_eq=np.zeros(nw),
                  bounds=[*zip(lo, hi, strict=True), (0, None)], method="highs")
    assert res.status == 0, res.message
    return res.x[-1]


# --------------------------------------------------------------------------------------------
# Per pose: kernels, references, the LP
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("mi", range(5))
def test_force_kernel_matches_both_numpy_references(mi):
    mech = mechanisms()[mi]
    rng = np.random.default_rng(40 + mi)
    poses = poses_of(mech, rng, 25)
    for limit in (0.0, 3.5):
        got = force_kernel(mech, poses, limit)
        ref = mech.pose_layer("force", poses, {"actuator_limit": limit or None})
        np.testing.assert_allclose(got, ref, rtol=1e-11)
        generic = [statics.isotropic_force(mech, pt(mech, p), limit or 1.0) for p in poses]
        np.testing.assert_allclose(got, generic, rtol=1e-9)
        assert np.all(got > 0)


@pytest.mark.parametrize("mi", range(5))
def test_isotropic_force_and_per_direction_maximum_agree_with_an_lp(mi):
    mech = mechanisms()[mi]
    rng = np.random.default_rng(80 + mi)
    n = len(mech.actuators)
    for pose in poses_of(mech, rng, 3)[:, :len(mech.pose)]:
        # symmetric limits, then asymmetric [min, max] pairs
        for limit in (2.0, [[-rng.uniform(0.5, 3), rng.uniform(0.5, 3)] for _ in range(n)]):
            lo, hi = statics.actuator_limits(limit, n)
            angles = np.linspace(0, 2 * np.pi, 721)[:-1]
            lp = np.array([lp_max_force(mech, pose, (math.cos(a), math.sin(a)), lo, hi)
                           for a in angles])
            closed = np.array([statics.max_force_along(mech, pose, (math.cos(a), math.sin(a)),
                                                       limit) for a in angles])
            np.testing.assert_allclose(closed, lp, rtol=1e-7)
            iso = statics.isotropic_force(mech, pose, limit)
            # the disc of radius iso lies in the polytope; sampled directions approach it
            assert np.all(lp >= iso * (1 - 1e-9))
            assert lp.min() == pytest.approx(iso, rel=2e-5)
            # the polygon: its edges' distance from 0 is the isotropic force, its vertices feasible
            poly = statics.force_polygon(mech, pose, limit)
            assert 3 <= len(poly) <= 2 * n
            edges = np.roll(poly, -1, axis=0) - poly
            cross = poly[:, 0] * edges[:, 1] - poly[:, 1] * edges[:, 0]
            assert np.all(cross > 0)  # counter-clockwise and convex about 0
            dist = cross / np.linalg.norm(edges, axis=1)
            assert dist.min() == pytest.approx(iso, rel=1e-9)
            m = statics.effort_matrix(mech, pose)
            tau = (m[:, :2] @ poly.T).T
            assert np.all(tau <= hi + 1e-9)
            assert np.all(tau >= lo - 1e-9)
            assert np.all(np.sum(np.isclose(tau, hi) | np.isclose(tau, lo), axis=1) >= 2)


def test_isotropic_torque_agrees_with_an_lp():
    mech = rpr3()
    for pose in poses_of(mech, np.random.default_rng(5), 5):
        a = wrench_matrix(mech, pose)
        best = []
        for sense in (1.0, -1.0):
            a_eq = np.hstack([a, -np.array([[0.0], [0.0], [sense]])])
            res = linprog(np.r_[0, 0, 0, -1.0], A_eq=a_eq, b_eq=np.zeros(3),
                          bounds=[(-1.5, 1.5)] * 3 + [(0, None)], method="highs")
            best.append(res.x[-1])
        assert statics.isotropic_torque(mech, pose, 1.5) == pytest.approx(min(best), rel=1e-8)
    with pytest.raises(ValueError, match="no moment"):
        statics.isotropic_torque(Serial2R(a1=1.0, a2=1.0), [1.0, 1.0], 1.0)


def test_isotropic_serial_arm_gives_limit_over_a2():
    """a1 = sqrt(2) a2, theta2 = 135 deg: the tip is at distance a2 from the base, so both
    columns of J (norms |p| and a2) have length a2: f_iso = limit / a2, in every direction
    (the polytope is a square)."""
    for a2, elbow, limit in ((1.0, "up", 5.0), (0.37, "up", 2.0), (2.5, "down", 7.5)):
        arm = Serial2R(a1=math.sqrt(2) * a2, a2=a2, elbow=elbow)
        sign = 1 if elbow == "up" else -1
        for t1 in (0.0, 0.9, -2.4):
            tip = fk2r(arm, np.array([t1, sign * math.radians(135)]))
            got = force_kernel(arm, np.array([[*tip, 0.0]]), limit)[0]
            assert got == pytest.approx(limit / a2, rel=1e-12)
            assert statics.isotropic_force(arm, tip, limit) == pytest.approx(limit / a2,
                                                                            rel=1e-12)
            poly = statics.force_polygon(arm, tip, limit)
            assert np.linalg.norm(poly, axis=1) == pytest.approx(
                np.full(4, math.sqrt(2) * limit / a2), rel=1e-12)


@pytest.mark.parametrize("mi", range(5))
def test_statics_obey_virtual_work(mi):
    """tau . qdot = w . xdot, qdot by central differences of the inverse kinematics."""
    mech = mechanisms()[mi]
    rng = np.random.default_rng(120 + mi)
    n = len(mech.actuators)
    for pose in poses_of(mech, rng, 5)[:, :len(mech.pose)]:
        tau = rng.uniform(-1, 1, n)
        w = mech.wrench_from_forces(pose, tau)
        np.testing.assert_allclose(mech.forces_for_wrench(pose, w), tau, rtol=1e-9, atol=1e-12)
        for _ in range(3):
            xdot = rng.normal(size=len(mech.wrench))
            h = 1e-6 * min(1.0, mech.grid_half_width())  # a step small against the device
            qdot = (np.asarray(mech.ik(pose + h * xdot))
                    - np.asarray(mech.ik(pose - h * xdot))) / (2 * h)
            assert tau @ qdot == pytest.approx(w @ xdot, rel=1e-6, abs=1e-8)


def test_force_is_zero_at_a_parallel_singularity_and_nan_with_a_zero_leg():
    mech = rpr3()
    lo = singular_pose(mech)  # a pose where det J = 0
    assert force_kernel(mech, lo[None])[0] == pytest.approx(0.0, abs=1e-9)
    # plate joint A on base P (at the origin): leg 1 has zero length
    a = plate_joints(mech, [0.0, 0.0, 0.0])[0]
    assert np.isnan(force_kernel(mech, np.array([[-a[0], -a[1], 0.0]]))[0])


def test_actuator_limits_are_validated_with_the_key():
    assert [a.tolist() for a in statics.actuator_limits([1, 2, 3], 3)] == [[-1, -2, -3],
                                                                           [1, 2, 3]]
    for bad, match in ((0.0, "> 0"), ([1, 2], "3 limits"), ([[1, 2]] * 3, "min < 0 < max"),
                       ("big", "must be a number"), ([[-1, 2, 3]] * 3, "pairs"),
                       (math.inf, "> 0")):
        with pytest.raises(ConfigError, match=r"actuators\.limit = .*" + match):
            statics.actuator_limits(bad, 3)
    with pytest.raises(ValueError, match="direction"):
        statics.max_force_along(rpr3(), [3.0, 2.0, 0.1], [0.0, 0.0])


# --------------------------------------------------------------------------------------------
# Maps, characteristics, studies
# --------------------------------------------------------------------------------------------
def test_force_layer_is_registered_in_newtons():
    layer = registry.LAYERS["force"]
    assert (layer.layer_id, layer.reduce, layer.dimension, layer.force) == (ids.FORCE, "min",
                                                                            0, 1)
    assert layer.options == ("actuator_limit",)
    units = Units(length="mm", det_j_length_power=1)
    assert units.of("force_min") == units.of("force_mean") == "N"
    assert by_name("force_min").dimension.describe() == "force"
    assert units.label("force_min", "max") == "min isotropic force (N; higher is better)"


def test_force_map_is_the_minimum_over_phi_and_matches_the_reference():
    mech = rpr3()
    kw = {"step": 0.7, "threshold": 0.1, "phi_min": 0.0, "phi_max": 1.0, "phi_step": 0.1}
    opts = {"actuator_limit": 4.0}
    fast = maps.phi_range_map(mech, **kw, layers=["force"], layer_options=opts)
    ref = maps._phi_range_map_reference(mech, **kw, layers=["force"], layer_options=opts)
    f = fast.layer("force")
    usable = fast.values != 0
    assert usable.sum() > 20
    np.testing.assert_array_equal(np.isnan(f), ~usable)
    np.testing.assert_allclose(f[usable], ref.layer("force")[usable], rtol=1e-10)
    for iy, ix in np.argwhere(usable)[::5]:
        poses = np.column_stack([np.full(fast.phis.size, fast.xs[ix]),
                                 np.full(fast.phis.size, fast.ys[iy]), fast.phis])
        brute = min(statics.isotropic_force(mech, p, 4.0) for p in poses)
        assert f[iy, ix] == pytest.approx(brute, rel=1e-9)


def test_study_actuator_limit_round_trips_and_stays_out_of_plain_studies(tmp_path):
    small = ["workspace.h_step=1.0", "design.q_step=5.5", "design.r_step=5.5"]
    plain = load_study(overrides=small)
    assert "actuator_limit" not in plain.workspace.to_table()
    study = load_study(overrides=[*small, 'workspace.layers=["force"]',
                                  "workspace.actuator_limit=12.5",
                                  'selection.thresholds={force_min={min=5}}',
                                  'selection.objectives=["area:max", "force_min:max"]'])
    assert study.workspace.layer_options() == {"actuator_limit": 12.5}
    assert study_from_tables(study.to_dict()).workspace == study.workspace
    path = tmp_path / "study.toml"
    path.write_text(study_to_toml(study))
    assert load_study(path) == study
    with pytest.raises(ConfigError, match=r"workspace\.actuator_limit = -1: must be positive"):
        load_study(overrides=[*small, "workspace.actuator_limit=-1"])
    with pytest.raises(ConfigError, match=r"workspace\.actuator_limit"):
        WorkspaceSettings(actuator_limit=0.0)


def test_evaluate_with_the_force_layer_scales_with_the_limit():
    base = ["workspace.h_step=1.0", "mechanism.base_q=[2.2,0]", "mechanism.base_r=[2.2,2.2]",
            'workspace.layers=["force"]']
    one = evaluate(load_study(overrides=base).mechanism, load_study(overrides=base).workspace,
                   step=0.6)
    five = load_study(overrides=[*base, "workspace.actuator_limit=5"])
    ev = evaluate(five.mechanism, five.workspace, step=0.6)
    f1, f5 = one.layer_characteristics, ev.layer_characteristics
    assert len(f1["force_min"]) > 0
    assert np.all(f1["force_min"] > 0)
    np.testing.assert_allclose(f5["force_min"], 5 * f1["force_min"], rtol=1e-12)
    np.testing.assert_allclose(f5["force_mean"], 5 * f1["force_mean"], rtol=1e-12)
    assert np.all(f1["force_mean"] >= f1["force_min"])
    # the worst guaranteed force over the workspaces is the smallest value of the map
    assert f5["force_min"].min() == np.nanmin(ev.map.layer("force"))


# --------------------------------------------------------------------------------------------
# The command line
# --------------------------------------------------------------------------------------------
RPR3_SET = ["--set", "mechanism.base_q=[2.2,0]", "--set", "mechanism.base_r=[2.2,2.2]"]


def test_force_command_json_matches_the_statics(capsys):
    from samm.cli import main

    assert main(["force", "--pose", "2", "1", "30", *RPR3_SET, "--set",
                 "workspace.actuator_limit=10", "--direction", "1", "0", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    mech, pose = rpr3(), [2.0, 1.0, math.radians(30)]
    assert out["actuator_limit"] == 10
    assert out["isotropic_force"] == pytest.approx(statics.isotropic_force(mech, pose, 10.0),
                                                   rel=1e-12)
    assert out["isotropic_torque"] == pytest.approx(statics.isotropic_torque(mech, pose, 10.0),
                                                    rel=1e-12)
    assert out["max_force"] == pytest.approx(
        lp_max_force(mech, pose, (1.0, 0.0), np.full(3, -10.0), np.full(3, 10.0)), rel=1e-7)
    np.testing.assert_allclose(out["polytope_vertices"],
                               statics.force_polygon(mech, pose, 10.0), rtol=1e-12)
    # the kernel of the force layer gives the same number
    assert force_kernel(mech, np.array([pose]), 10.0)[0] == pytest.approx(
        out["isotropic_force"], rel=1e-12)


def test_force_command_for_the_serial_arm_and_its_errors(capsys):
    from samm.cli import main

    a2 = 1.0
    tip = fk2r(Serial2R(a1=math.sqrt(2), a2=a2), np.array([0.4, math.radians(135)]))
    arm = ["--preset", "serial2r-demo", "--set", f"mechanism.a1={math.sqrt(2)!r}", "--set",
           "mechanism.a2=1.0", "--set", "workspace.actuator_limit=3"]
    assert main(["force", *arm, "--pose", repr(float(tip[0])), repr(float(tip[1])), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["isotropic_force"] == pytest.approx(3.0 / a2, rel=1e-12)
    assert "isotropic_torque" not in out  # the arm's wrench has no moment
    assert len(out["polytope_vertices"]) == 4
    assert main(["force", *arm, "--pose", "1", "1"]) == 0
    assert capsys.readouterr().out.splitlines()[3].startswith("isotropic force")
    assert main(["force", *arm, "--pose", "1", "1", "--direction", "0", "0"]) == 2
    assert "--direction must be a nonzero" in capsys.readouterr().err
    assert main(["force", *arm, "--pose", "9", "9"]) == 1
    assert "out of the arm's reach" in capsys.readouterr().err


def test_map_command_draws_the_force_layer(tmp_path, capsys):
    from samm.cli import main

    plot = tmp_path / "force.png"
    assert main(["map", "--layer", "force", "--phi", "30", "--step", "0.8", *RPR3_SET, "--set",
                 "workspace.actuator_limit=5", "--plot", str(plot), "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert plot.stat().st_size > 0
    ref = maps._fixed_phi_map_reference(rpr3(), math.radians(30.0), step=0.8, layers=["force"],
                                        layer_options={"actuator_limit": 5.0})
    lv = ref.layers["force"]
    defined = np.isfinite(lv)
    assert payload["layer"]["name"] == "force"
    assert payload["layer"]["usable_points"] == int(defined.sum())
    assert payload["layer"]["max"] == pytest.approx(lv[defined].max(), rel=1e-9)


def test_sweep_with_the_force_layer_equals_per_design_evaluation():
    from samm.designs import design_space
    from samm.sweep import candidate_columns, sweep_designs

    small = ["workspace.h_step=1.0", "design.q_step=5.5", "design.r_step=5.5"]
    study = load_study(overrides=[*small, 'workspace.layers=["conditioning", "force"]',
                                  "workspace.actuator_limit=7"])
    plain = load_study(overrides=small)
    space = design_space(study)
    rows = sweep_designs(space, 0, len(space), study.workspace)
    base = sweep_designs(space, 0, len(space), plain.workspace)
    assert list(rows) == candidate_columns(layers=["conditioning", "force"])
    for name, col in base.items():  # the det J characteristics stay bit for bit the same
        np.testing.assert_array_equal(rows[name], col, err_msg=name)
    checked = 0
    for d in range(len(space)):
        ev = evaluate(space.mechanism(d), study.workspace, step=study.workspace.h_step)
        sel = rows["design_id"] == d
        for name in ("force_min", "force_mean"):
            np.testing.assert_array_equal(rows[name][sel], ev.layer_characteristics[name],
                                          err_msg=f"design {d}: {name}")
        checked += sel.sum()
    assert checked == len(rows["design_id"]) > 50
    assert np.all(rows["force_min"] > 0)
    assert np.all(rows["force_min"] <= rows["force_mean"])
