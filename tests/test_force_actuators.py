"""Force capability, issue 15 second part: the ``[actuators]`` table (per-actuator limits,
[min, max] pairs, transmissions), the batched layer kernels (bit for bit the per-pose ones), the
``torque`` layer and the ``<layer>_p05`` statistic.

Oracles: linear programs over the actuator efforts built from the forward statics only
(``test_force.lp_max_force``), the plain NumPy references of every kernel, ``numpy.quantile``,
brute-force minima over the phi samples and per-design evaluation for the sweep's columns.
"""

from __future__ import annotations

import json
import math

import numba
import numpy as np
import pytest
from scipy.optimize import linprog

from samm import maps
from samm.errors import ConfigError
from samm.maps import layers as registry
from samm.mechanisms import _dispatch, statics
from samm.mechanisms import _layer_ids as ids
from samm.study import (
    ActuatorSettings,
    actuator_bounds,
    load_study,
    study_from_tables,
    study_to_toml,
)
from samm.workspaces import characterize, label
from samm.workspaces import layers as wl
from samm.workspaces.characteristics import Units, by_name
from test_force import lp_max_force, mechanisms, poses_of, pt, rpr3, wrench_matrix


@numba.njit
def _layer_both(kind, layer, params, args, xy, phis):
    """(per pose through layer_point, per location through layer_all, prepare's ok)."""
    consts = np.zeros(ids.N_LAYER_ARGS)
    ok = _dispatch.layer_prepare(kind, layer, params, args, consts)
    table = _dispatch.prepare(kind, params, phis)
    n = phis.shape[0]
    one = np.empty((xy.shape[0], n))
    every = np.empty((xy.shape[0], n))
    for i in range(xy.shape[0]):
        for k in range(n):
            one[i, k] = _dispatch.layer_point(kind, layer, params, table, consts, k, xy[i, 0],
                                              xy[i, 1], phis[k])
        _dispatch.layer_all(kind, layer, params, table, consts, n, xy[i, 0], xy[i, 1], phis,
                            every[i])
    return one, every, ok


def kernel_values(mech, layer, poses, limits):
    """The layer's kernel at ``poses`` (each its own phi) with per-actuator ``limits``."""
    args = np.zeros(ids.N_LAYER_ARGS)
    args[:len(limits)] = limits
    poses = np.ascontiguousarray(poses, dtype=np.float64)
    one, every, ok = _layer_both(mech.kernel_id, registry.ALL_LAYERS[layer].layer_id, mech.params,
                                 args, poses[:, :2].copy(), poses[:, 2].copy())
    assert ok
    np.testing.assert_array_equal(one, every)
    return np.diagonal(one).copy()  # pose i at its own phi (phis[i])


# --------------------------------------------------------------------------------------------
# [actuators]
# --------------------------------------------------------------------------------------------
def test_actuators_table_forms_and_defaults():
    one = ActuatorSettings(limit=4.0, n=3)
    assert (one.lo, one.hi, one.symmetric()) == ((-4.0,) * 3, (4.0,) * 3, (4.0,) * 3)
    per = ActuatorSettings(limit=[1.0, 2.0], transmission=[3.0, 0.5], n=2)
    assert (per.lo, per.hi) == ((-3.0, -1.0), (3.0, 1.0))
    pairs = ActuatorSettings(limit=[[-1, 5], [-4, 2], [-3, 3]], transmission=2, n=3)
    assert pairs.pairs() == [[-2, 10], [-8, 4], [-6, 6]]
    assert pairs.symmetric() == (2, 4, 6)
    assert ActuatorSettings(n=2).hi == (1.0, 1.0)  # default: per unit actuator effort
    study = load_study(overrides=["actuators.limit=[[-1, 5], [-4, 2], [-3, 3]]",
                                  "actuators.transmission=2"])
    assert study.workspace.actuator_limit == (2.0, 4.0, 6.0)
    assert actuator_bounds(study) == [[-2, 10], [-8, 4], [-6, 6]]
    shared = load_study(overrides=["actuators.limit=3", "actuators.transmission=[1,1,1]"])
    assert shared.workspace.actuator_limit == 3.0  # one shared limit stays one number
    # the deprecated alias still works, alone
    alias = load_study(overrides=["workspace.actuator_limit=3"])
    assert alias.workspace.actuator_limit == 3.0
    assert alias.actuators is None
    assert actuator_bounds(alias) == 3.0
    assert actuator_bounds(load_study()) == 1.0


@pytest.mark.parametrize(("overrides", "match"), [
    (["actuators.limit=[1, 2]"], r"actuators\.limit = \[1, 2\]: must give 3 limits"),
    (["actuators.limit=[[-1, 1], [-1, 1]]"], r"actuators\.limit .*must give 3 \[min, max\]"),
    (["actuators.limit=[[1, 2], [-1, 1], [-1, 1]]"], r"must have min < 0 < max"),
    (["actuators.limit=[[-1, 2, 3], [-1, 1], [-1, 1]]"], r"is not a \[min, max\] pair"),
    (["actuators.limit=[[-1, 2], 3, 4]"], r"not a mix"),
    (["actuators.limit=0"], r"actuators\.limit = 0: must be positive"),
    (["actuators.limit='big'"], r"actuators\.limit = 'big'"),
    (["actuators.transmission=[1, 2]"], r"actuators\.transmission = \[1, 2\]: must give 3"),
    (["actuators.transmission=-2"], r"actuators\.transmission = -2: must be positive"),
    (["actuators.gear=2"], r"actuators\.gear = 2: unknown key"),
    (["actuators.limit=3", "workspace.actuator_limit=2"], r"deprecated alias"),
])
def test_actuators_table_errors_name_the_key(overrides, match):
    with pytest.raises(ConfigError, match=match):
        load_study(overrides=overrides)


def test_actuators_table_round_trips_and_stays_out_of_plain_studies(tmp_path):
    from samm.study import Study

    plain = load_study()
    assert "actuators" not in plain.to_dict()
    study = load_study(overrides=['workspace.layers=["force", "torque"]',
                                  "actuators.limit=[[-1, 5], [-4, 2], [-3, 3]]",
                                  "actuators.transmission=[2, 1, 1]"])
    table = study.to_dict()
    assert table["actuators"] == {"limit": [[-1, 5], [-4, 2], [-3, 3]],
                                  "transmission": [2, 1, 1]}
    assert "actuator_limit" not in table["workspace"]  # the table's, not the alias
    assert study_from_tables(table) == study
    path = tmp_path / "s.toml"
    path.write_text(study_to_toml(study))
    assert load_study(path) == study
    # a Study built in Python checks its actuators against its mechanism
    with pytest.raises(ConfigError, match=r"actuators\.limit .*is for 2 actuators; the rpr3"):
        Study(name="x", mechanism=plain.mechanism, actuators=ActuatorSettings(limit=2, n=2))


def test_torque_layer_needs_a_moment():
    with pytest.raises(ConfigError, match=r"workspace\.layers .*the torque layer needs a moment"):
        load_study(preset="serial2r-demo", overrides=['workspace.layers=["torque"]'])
    with pytest.raises(ConfigError, match="torque layer needs a moment"):
        load_study(preset="haply-2diy", overrides=['workspace.layers=["torque"]'])
    # and the dispatch has no such kernel for them (the map raises before its loops)
    arm = mechanisms()[2]
    with pytest.raises(ValueError, match="has no kernel"):
        maps.phi_range_map(arm, step=0.5, threshold=0.1, phi_min=0.0, phi_max=0.0,
                           phi_step=1.0, layers=["torque"])


# --------------------------------------------------------------------------------------------
# Kernels: per-actuator limits, the torque layer, the batched kernels
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("mi", range(5))
def test_per_actuator_limits_kernel_reference_statics_and_lp(mi):
    mech = mechanisms()[mi]
    n = len(mech.actuators)
    rng = np.random.default_rng(300 + mi)
    poses = poses_of(mech, rng, 12)
    pairs = [[-rng.uniform(0.5, 4), rng.uniform(0.5, 4)] for _ in range(n)]
    act = ActuatorSettings(limit=pairs, transmission=list(rng.uniform(0.5, 2, n)), n=n)
    sym = act.symmetric()
    got = kernel_values(mech, "force", poses, sym)
    ref = mech.pose_layer("force", poses, {"actuator_limit": sym})
    np.testing.assert_allclose(got, ref, rtol=1e-11)
    for pose, g in zip(poses[:3], got[:3], strict=True):
        p = pt(mech, pose)
        assert g == pytest.approx(statics.isotropic_force(mech, p, act.pairs()), rel=1e-9)
        # the LP over the joint-side [min, max] ranges: no direction has less than g, and
        # along the normal of the nearest constraint line (one of the +-rows of the effort
        # matrix, normalized) the LP's maximum is g itself
        rows = statics.effort_matrix(mech, p)[:, :2]
        normals = np.concatenate([rows, -rows]) / np.tile(np.linalg.norm(rows, axis=1),
                                                          2)[:, None]
        angles = np.linspace(0, 2 * np.pi, 25)[:-1]
        dirs = np.concatenate([normals, np.column_stack([np.cos(angles), np.sin(angles)])])
        lp = np.array([lp_max_force(mech, p, u, act.lo, act.hi) for u in dirs])
        assert lp.min() >= g * (1 - 1e-9)
        assert lp.min() == pytest.approx(g, rel=1e-8)
    # one shared limit: the same bits as the single-number form
    shared = kernel_values(mech, "force", poses, [2.5] * n)
    np.testing.assert_array_equal(shared, kernel_values(mech, "force", poses, [2.5]))


def lp_max_torque(mech, pose, lo, hi):
    """min over both senses of max |m| with zero force, lo <= tau <= hi (an LP)."""
    a = wrench_matrix(mech, pose)
    best = []
    for sense in (1.0, -1.0):
        a_eq = np.hstack([a, -np.array([[0.0], [0.0], [sense]])])
        res = linprog(np.r_[0, 0, 0, -1.0], A_eq=a_eq, b_eq=np.zeros(3),
                      bounds=[*zip(lo, hi, strict=True), (0, None)], method="highs")
        assert res.status == 0, res.message
        best.append(res.x[-1])
    return min(best)


@pytest.mark.parametrize("mi", range(2))
def test_torque_kernel_reference_and_lp(mi):
    mech = mechanisms()[mi]
    rng = np.random.default_rng(500 + mi)
    poses = poses_of(mech, rng, 12)
    pairs = [[-rng.uniform(0.5, 4), rng.uniform(0.5, 4)] for _ in range(3)]
    act = ActuatorSettings(limit=pairs, n=3)
    for limits in ([1.0], act.symmetric()):
        got = kernel_values(mech, "torque", poses, limits)
        ref = mech.pose_layer("torque", poses, {"actuator_limit": limits})
        np.testing.assert_allclose(got, ref, rtol=1e-11)
        assert np.all(got > 0)
    for pose, g in zip(poses[:5], got[:5], strict=True):
        assert g == pytest.approx(statics.isotropic_torque(mech, pose, act.pairs()), rel=1e-9)
        assert g == pytest.approx(lp_max_torque(mech, pose, act.lo, act.hi), rel=1e-8)


def test_torque_map_is_the_minimum_over_phi_and_matches_the_reference():
    mech = rpr3()
    kw = {"step": 0.7, "threshold": 0.1, "phi_min": 0.0, "phi_max": 1.0, "phi_step": 0.1}
    opts = {"actuator_limit": (1.0, 2.0, 3.0)}
    fast = maps.phi_range_map(mech, **kw, layers=["force", "torque"], layer_options=opts)
    ref = maps._phi_range_map_reference(mech, **kw, layers=["force", "torque"],
                                        layer_options=opts)
    usable = fast.values != 0
    assert usable.sum() > 20
    for name in ("force", "torque"):
        np.testing.assert_allclose(fast.layer(name)[usable], ref.layer(name)[usable],
                                   rtol=1e-10)
    t = fast.layer("torque")
    for iy, ix in np.argwhere(usable)[::7]:
        poses = np.column_stack([np.full(fast.phis.size, fast.xs[ix]),
                                 np.full(fast.phis.size, fast.ys[iy]), fast.phis])
        brute = min(statics.isotropic_torque(mech, p, [1.0, 2.0, 3.0]) for p in poses)
        assert t[iy, ix] == pytest.approx(brute, rel=1e-9)


def test_torque_layer_is_registered_in_newton_lengths():
    layer = registry.ALL_LAYERS["torque"]
    assert (layer.layer_id, layer.reduce, layer.dimension, layer.force) == (ids.TORQUE, "min",
                                                                            1, 1)
    units = Units(length="mm")
    assert units.of("torque_min") == "N·mm"
    assert by_name("torque_p05").dimension.describe() == "force·length"


@pytest.mark.parametrize("mi", range(5))
def test_batched_layer_kernels_give_the_per_pose_bits(mi):
    """layer_all over every phi of a location == layer_point per phi, bit for bit (the
    sweep and the maps use the first; the references check the second)."""
    mech = mechanisms()[mi]
    rng = np.random.default_rng(700 + mi)
    xy = poses_of(mech, rng, 6)[:, :2].copy()
    phis = np.linspace(-1.0, 1.5, 37)
    names = ["conditioning", "force"] + (["torque"] if len(mech.wrench) == 3 else [])
    for name in names:
        for limits in ([0.0], [1.5, 3.0, 2.0][:len(mech.actuators)]):
            args = np.zeros(ids.N_LAYER_ARGS)
            args[:len(limits)] = limits
            one, every, ok = _layer_both(mech.kernel_id, registry.ALL_LAYERS[name].layer_id,
                                         mech.params, args, xy, phis)
            assert ok
            np.testing.assert_array_equal(one, every, err_msg=name)


# --------------------------------------------------------------------------------------------
# The 5th percentile
# --------------------------------------------------------------------------------------------
def test_p05_is_numpys_quantile_bit_for_bit():
    rng = np.random.default_rng(9)
    for _ in range(60):
        n = int(rng.integers(1, 40))
        v = rng.uniform(-1, 3, (6, n))
        v[np.abs(v) < 0.5] = 0.0
        labels, signs = label(v)
        ws = characterize(v, labels, signs, step=1.0)
        lay = {"conditioning": rng.uniform(0, 1, v.shape), "force": rng.uniform(0, 10, v.shape),
               "torque": rng.uniform(0, 3, v.shape)}
        lay["force"][rng.uniform(size=v.shape) < 0.01] = np.nan
        got = wl.characterize_layers(lay, labels, ws)
        ref = wl._characterize_layers_reference(lay, labels, ws)
        assert "conditioning_p05" not in got  # the force layers' statistic only
        for name in ("force_p05", "torque_p05", "force_min", "conditioning_min"):
            np.testing.assert_array_equal(got[name], ref[name], err_msg=name)
        for j, lab in enumerate(ws.label):
            f = lay["force"][labels == lab]
            want = np.nan if np.isnan(f).any() else np.quantile(f, 0.05)
            np.testing.assert_equal(got["force_p05"][j], want)
            assert not got["force_min"][j] > got["force_p05"][j]


SMALL = ["workspace.h_step=1.0", "design.q_step=5.5", "design.r_step=5.5"]
P05_STUDY = [*SMALL, 'workspace.layers=["force", "torque", "wrench"]',
             "actuators.limit=[[-3, 5], [-2, 2], [-4, 1]]", "workspace.required_force=0.2",
             'selection.thresholds={force_p05={min=0.1}}',
             'selection.objectives=["area:max", "force_p05:max"]']


def test_p05_is_a_threshold_and_an_objective():
    from samm.selection import SelectionSettings

    settings = load_study(overrides=P05_STUDY).selection_settings
    assert [(t.name, t.lo) for t in settings.thresholds] == [("force_p05", 0.1)]
    assert [(o.name, o.direction) for o in settings.objectives][1] == ("force_p05", "max")
    with pytest.raises(ConfigError, match="force_p05"):
        SelectionSettings.from_table({"objectives": ["force_p05:max"]}, layers=())


@pytest.mark.slow
def test_p05_in_the_sweep_equals_per_design_evaluation():
    from samm.analysis.evaluation import evaluate
    from samm.designs import design_space
    from samm.sweep import candidate_columns, sweep_designs

    study = load_study(overrides=P05_STUDY)
    space = design_space(study)
    rows = sweep_designs(space, 0, len(space), study.workspace)
    assert list(rows) == candidate_columns(layers=["force", "torque", "wrench"])
    checked = 0
    for d in range(len(space)):
        ev = evaluate(space.mechanism(d), study.workspace, step=study.workspace.h_step)
        sel = rows["design_id"] == d
        for name in ("force_min", "force_p05", "torque_min", "torque_p05", "wrench_area"):
            np.testing.assert_array_equal(rows[name][sel], ev.layer_characteristics[name],
                                          err_msg=f"design {d}: {name}")
        checked += sel.sum()
    assert checked == len(rows["design_id"]) > 50
    assert np.all(rows["force_min"] <= rows["force_p05"])
    assert np.all(rows["force_p05"] <= rows["force_mean"] * (1 + 1e-12))
    assert np.all(rows["wrench_area"] <= rows["area"])
    assert np.any(rows["wrench_area"] > 0)
    assert np.any(rows["wrench_area"] < rows["area"])


# --------------------------------------------------------------------------------------------
# The command line with [actuators]
# --------------------------------------------------------------------------------------------
def test_force_command_uses_the_actuator_pairs(capsys):
    from samm.cli import main

    pairs = [[-1.0, 5.0], [-4.0, 2.0], [-3.0, 3.0]]
    assert main(["force", "--pose", "2", "1", "30", "--set", "mechanism.base_q=[2.2,0]",
                 "--set", "mechanism.base_r=[2.2,2.2]", "--set",
                 f"actuators.limit={pairs}", "--set", "actuators.transmission=2",
                 "--direction", "0", "1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    mech, pose = rpr3(), [2.0, 1.0, math.radians(30)]
    joint = [[2 * lo, 2 * hi] for lo, hi in pairs]
    assert out["actuator_limit"] == joint
    lo, hi = np.array(joint).T
    assert out["isotropic_force"] == pytest.approx(statics.isotropic_force(mech, pose, joint),
                                                   rel=1e-12)
    assert out["max_force"] == pytest.approx(lp_max_force(mech, pose, (0.0, 1.0), lo, hi),
                                             rel=1e-7)
    assert out["isotropic_torque"] == pytest.approx(lp_max_torque(mech, pose, lo, hi),
                                                    rel=1e-8)
    np.testing.assert_allclose(out["polytope_vertices"], statics.force_polygon(mech, pose, joint),
                               rtol=1e-12)


def test_map_command_draws_the_torque_layer_and_refuses_it_for_the_arm(tmp_path, capsys):
    from samm.cli import main

    plot = tmp_path / "torque.png"
    assert main(["map", "--layer", "torque", "--phi", "30", "--step", "0.8", "--set",
                 "mechanism.base_q=[2.2,0]", "--set", "mechanism.base_r=[2.2,2.2]", "--set",
                 "actuators.limit=[2, 3, 4]", "--plot", str(plot), "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert plot.stat().st_size > 0
    ref = maps._fixed_phi_map_reference(rpr3(), math.radians(30.0), step=0.8, layers=["torque"],
                                        layer_options={"actuator_limit": (2.0, 3.0, 4.0)})
    lv = ref.layers["torque"]
    defined = np.isfinite(lv)
    assert payload["layer"]["name"] == "torque"
    assert payload["layer"]["usable_points"] == int(defined.sum()) > 0
    assert payload["layer"]["max"] == pytest.approx(lv[defined].max(), rel=1e-9)
    assert main(["map", "--layer", "torque", "--preset", "serial2r-demo",
                 "--plot", str(tmp_path / "x.png")]) == 2
    assert "needs a moment at the handle" in capsys.readouterr().err


# --------------------------------------------------------------------------------------------
# The wrench margin and the wrench-feasible area
# --------------------------------------------------------------------------------------------
def wrench_kernel(mech, poses, limits, force, torque):
    args = np.zeros(ids.N_LAYER_ARGS)
    args[:len(limits)] = limits
    args[ids.MAX_ACTUATORS] = force
    args[ids.MAX_ACTUATORS + 1] = torque
    poses = np.ascontiguousarray(poses, dtype=np.float64)
    one, every, ok = _layer_both(mech.kernel_id, ids.WRENCH, mech.params, args,
                                 poses[:, :2].copy(), poses[:, 2].copy())
    assert ok
    np.testing.assert_array_equal(one, every)
    return np.diagonal(one).copy()


def lp_max_scale(mech, pose, f, m, lo, hi):
    """max t s.t. the wrench t (f, m) is rendered with lo <= tau <= hi (an LP)."""
    a = wrench_matrix(mech, pose)
    nw, n = a.shape
    w = np.array([*f, m][:nw])
    res = linprog(np.r_[np.zeros(n), -1.0], A_eq=np.hstack([a, -w[:, None]]),
                  b_eq=np.zeros(nw), bounds=[*zip(lo, hi, strict=True), (0, None)],
                  method="highs")
    assert res.status == 0, res.message
    return res.x[-1]


@pytest.mark.parametrize("mi", range(5))
def test_wrench_margin_kernel_reference_and_lp(mi):
    mech = mechanisms()[mi]
    n = len(mech.actuators)
    moment = len(mech.wrench) == 3
    rng = np.random.default_rng(900 + mi)
    poses = poses_of(mech, rng, 10)
    act = ActuatorSettings(limit=[[-rng.uniform(0.5, 4), rng.uniform(0.5, 4)] for _ in range(n)],
                           n=n)
    force, torque = 0.7, (0.4 if moment else 0.0)
    got = wrench_kernel(mech, poses, act.symmetric(), force, torque)
    opts = {"actuator_limit": act.symmetric(), "required_force": force,
            "required_torque": torque or None}
    np.testing.assert_allclose(got, mech.pose_layer("wrench", poses, opts), rtol=1e-11)
    assert np.all(got > 0)
    for pose, g in zip(poses[:3], got[:3], strict=True):
        p = pt(mech, pose)
        assert g == pytest.approx(statics.wrench_margin(mech, p, force, torque, act.pairs()),
                                  rel=1e-9)
        # the LP: no wrench of the required set scaled by g is out of reach, and the worst
        # one (force along a row of the effort matrix, moment of that row's sign) needs g
        rows = statics.effort_matrix(mech, p)
        cases = []
        for r in (*rows, *-rows):
            u = r[:2] / np.linalg.norm(r[:2])
            cases.append((u, math.copysign(torque, r[2]) if moment else 0.0))
        for a in np.linspace(0, 2 * np.pi, 13)[:-1]:
            for sign in (1.0, -1.0):
                cases.append((np.array([math.cos(a), math.sin(a)]), sign * torque))
        lp = np.array([lp_max_scale(mech, p, force * u, m, act.lo, act.hi) for u, m in cases])
        assert lp.min() >= g * (1 - 1e-9)
        assert lp.min() == pytest.approx(g, rel=1e-8)
    # no moment required: the margin is the isotropic force over the required force
    only_f = wrench_kernel(mech, poses, act.symmetric(), 2.0, 0.0)
    np.testing.assert_allclose(only_f, kernel_values(mech, "force", poses, act.symmetric()) / 2,
                               rtol=1e-12)


def test_wrench_area_is_the_feasible_part_of_each_workspace():
    from samm.analysis.evaluation import evaluate

    base = ["mechanism.base_q=[2.2,0]", "mechanism.base_r=[2.2,2.2]", "actuators.limit=10",
            'workspace.layers=["force", "wrench"]', "workspace.required_force=1.5",
            "workspace.required_torque=0.5"]
    study = load_study(overrides=base)
    ev = evaluate(study.mechanism, study.workspace, step=0.5)
    w = ev.map.layer("wrench")
    area = ev.layer_characteristics["wrench_area"]
    assert 0 < area.sum() < ev.workspaces.area.sum()  # some, not all, is wrench-feasible
    for j, lab in enumerate(ev.workspaces.label):
        inside = ev.labels == lab
        assert area[j] == np.sum(w[inside] >= 1.0) * 0.25
    assert by_name("wrench_area").dimension == by_name("area").dimension
    assert Units(length="mm").of("wrench_area") == "mm²"
    ref = wl._characterize_layers_reference(ev.map.layers, ev.labels, ev.workspaces, step=0.5)
    np.testing.assert_array_equal(ref["wrench_area"], area)
    # a larger required wrench never gives more feasible area
    more = load_study(overrides=[*base, "workspace.required_force=3"])
    ev2 = evaluate(more.mechanism, more.workspace, step=0.5)
    assert ev2.layer_characteristics["wrench_area"].sum() < area.sum()
    # as a threshold and an objective
    sel = load_study(overrides=[*base, 'selection.thresholds={wrench_area={min=1}}',
                                'selection.objectives=["area:max", "wrench_area:max"]'])
    assert [t.name for t in sel.selection_settings.thresholds] == ["wrench_area"]


def test_wrench_settings_are_validated_and_round_trip(tmp_path):
    with pytest.raises(ConfigError, match=r"wrench layer needs workspace\.required_force"):
        load_study(overrides=['workspace.layers=["wrench"]'])
    with pytest.raises(ConfigError, match=r"workspace\.required_force = -1: must be positive"):
        load_study(overrides=["workspace.required_force=-1"])
    with pytest.raises(ConfigError, match=r"workspace\.required_torque = 1.0: the serial2r has"
                       " no moment"):
        load_study(preset="serial2r-demo", overrides=['workspace.layers=["wrench"]',
                                                      "workspace.required_torque=1"])
    arm = load_study(preset="serial2r-demo", overrides=['workspace.layers=["wrench"]',
                                                        "workspace.required_force=2"])
    assert arm.workspace.layer_options() == {"required_force": 2.0}
    study = load_study(overrides=['workspace.layers=["wrench"]', "workspace.required_force=2",
                                  "workspace.required_torque=0.5", "actuators.limit=[1, 2, 3]"])
    path = tmp_path / "w.toml"
    path.write_text(study_to_toml(study))
    assert load_study(path) == study
    assert "required_force" not in load_study().workspace.to_table()
