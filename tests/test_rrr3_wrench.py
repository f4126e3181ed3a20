"""The ``torque`` and ``wrench`` layers of the 3-RRR and the 3-PRR (issue 15): their kernels
against the generic statics (:func:`samm.mechanisms.statics.isotropic_torque` and
:func:`~samm.mechanisms.statics.wrench_margin`, built on each mechanism's own
``forces_for_wrench``) with unequal limits, against the mechanisms' NumPy ``pose_layer``, through
``samm map`` and through a sweep (per-design evaluation as the oracle)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from samm.cli import main
from samm.maps import layers as registry
from samm.mechanisms import _dispatch
from samm.mechanisms import statics as st
from samm.mechanisms._layer_ids import N_LAYER_ARGS, TORQUE, WRENCH
from samm.mechanisms.prr3 import Prr3
from samm.mechanisms.rrr3 import Rrr3
from samm.study import load_study

LIMITS = [2.0, 0.5, 3.0]
FORCE, MOMENT = 1.5, 0.4


def _rrr3():
    return Rrr3(base_radius=1.0, plate_radius=0.3, l1=0.6, l2=0.6)


def _prr3():
    return Prr3(base_radius=1.0, plate_radius=0.3, l=1.0, rho_min=-0.9, rho_max=0.8)


def _usable_poses(mech, phi, span):
    xs = np.linspace(-span, span, 25)
    pts = np.array([[x, y, phi] for y in xs for x in xs])
    ok, _ = mech.reachable_manipulability(pts)
    assert ok.sum() > 30
    return pts, ok


def _args(limits, force=0.0, torque=0.0):
    args = np.zeros(N_LAYER_ARGS)
    args[:len(limits)] = limits
    args[4] = force
    args[5] = torque
    return args


@pytest.mark.parametrize(("make", "span"), [(_rrr3, 0.9), (_prr3, 0.4)])
@pytest.mark.parametrize("phi", [-0.25, 0.1])
def test_kernels_match_the_statics_and_the_numpy_reference(make, span, phi):
    mech = make()
    p = np.ascontiguousarray(mech.params)
    phis = np.array([phi])
    table = _dispatch.prepare(mech.kernel_id, p, phis)
    pts, ok = _usable_poses(mech, phi, span)
    ct, cw, cw1 = (np.zeros(N_LAYER_ARGS) for _ in range(3))
    assert _dispatch.layer_prepare(mech.kernel_id, TORQUE, p, _args(LIMITS), ct)
    assert _dispatch.layer_prepare(mech.kernel_id, WRENCH, p, _args(LIMITS, FORCE, MOMENT), cw)
    assert _dispatch.layer_prepare(mech.kernel_id, WRENCH, p, _args([2.0], FORCE, 0.0), cw1)
    opts = {"actuator_limit": LIMITS, "required_force": FORCE, "required_torque": MOMENT}
    ref_t = mech.pose_layer("torque", pts, {"actuator_limit": LIMITS})
    ref_w = mech.pose_layer("wrench", pts, opts)
    assert np.all(np.isnan(ref_t[~ok]))
    assert np.all(np.isnan(ref_w[~ok]))
    checked = 0
    for pose, o, rt, rw in zip(pts, ok, ref_t, ref_w, strict=True):
        if not o:
            continue
        x, y = pose[0], pose[1]
        t = _dispatch.layer_point(mech.kernel_id, TORQUE, p, table, ct, 0, x, y, phi)
        w = _dispatch.layer_point(mech.kernel_id, WRENCH, p, table, cw, 0, x, y, phi)
        w1 = _dispatch.layer_point(mech.kernel_id, WRENCH, p, table, cw1, 0, x, y, phi)
        assert t == pytest.approx(st.isotropic_torque(mech, pose, LIMITS), rel=1e-9)
        assert w == pytest.approx(st.wrench_margin(mech, pose, FORCE, MOMENT, LIMITS), rel=1e-9)
        # no required torque: the margin is the isotropic force over the required force
        assert w1 == pytest.approx(st.wrench_margin(mech, pose, FORCE, 0.0, 2.0), rel=1e-9)
        assert w1 == pytest.approx(st.isotropic_force(mech, pose, 2.0) / FORCE, rel=1e-9)
        assert t == pytest.approx(rt, rel=1e-9)
        assert w == pytest.approx(rw, rel=1e-9)
        assert 0 < w < min(t / MOMENT, st.isotropic_force(mech, pose, LIMITS) / FORCE)
        checked += 1
    assert checked == ok.sum()
    # more required wrench, less margin: exactly inversely proportional
    c2 = np.zeros(N_LAYER_ARGS)
    assert _dispatch.layer_prepare(mech.kernel_id, WRENCH, p, _args(LIMITS, 2 * FORCE,
                                                                    2 * MOMENT), c2)
    pose = pts[ok][0]
    assert _dispatch.layer_point(mech.kernel_id, WRENCH, p, table, c2, 0, pose[0], pose[1],
                                 phi) == pytest.approx(ref_w[ok][0] / 2, rel=1e-12)
    # one limit for every motor scales the torque linearly
    c3 = np.zeros(N_LAYER_ARGS)
    assert _dispatch.layer_prepare(mech.kernel_id, TORQUE, p, _args([4.0]), c3)
    one = mech.pose_layer("torque", pose[None], {"actuator_limit": 1.0})[0]
    assert _dispatch.layer_point(mech.kernel_id, TORQUE, p, table, c3, 0, pose[0], pose[1],
                                 phi) == pytest.approx(4.0 * one, rel=1e-12)


@pytest.mark.parametrize("make", [_rrr3, _prr3])
def test_the_study_allows_torque_and_wrench(make):
    mech = make()
    assert len(mech.wrench) == 3  # a moment at the handle
    assert registry.ALL_LAYERS["torque"].needs_moment
    study = load_study(preset="rrr3-demo", overrides=[
        'workspace.layers=["torque", "wrench"]', "workspace.required_force=0.5",
        "workspace.required_torque=0.2"])
    # and the clearance layer, which the preset's [build] link_width asks for (issue 28)
    assert study.workspace.layers == ("torque", "wrench", "clearance")


def test_map_command_draws_the_torque_layer(capsys, tmp_path):
    from samm.maps import _fixed_phi_map_reference

    saved = tmp_path / "torque.npy"
    code = main(["map", "--preset", "rrr3-demo", "--layer", "torque", "--step", "0.6",
                 "--save", str(saved), "--json"])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    payload = json.loads(captured.out)
    study = load_study(preset="rrr3-demo")
    ref = _fixed_phi_map_reference(study.mechanism, 0.0, step=0.6, layers=["torque"])
    lv = ref.layers["torque"]
    defined = np.isfinite(lv)
    assert payload["layer"]["name"] == "torque"
    assert payload["layer"]["usable_points"] == int(defined.sum()) == payload["reachable_points"]
    assert payload["layer"]["usable_points"] > 50
    assert payload["layer"]["min"] == pytest.approx(lv[defined].min(), rel=1e-9)
    assert payload["layer"]["max"] == pytest.approx(lv[defined].max(), rel=1e-9)
    assert 0 < payload["layer"]["min"] < payload["layer"]["max"]
    assert saved.stat().st_size > 0


@pytest.mark.slow
def test_a_sweep_with_torque_and_wrench_equals_per_design_evaluation(tmp_path):
    pq = pytest.importorskip("pyarrow.parquet")
    from samm.analysis.evaluation import evaluate
    from samm.designs import design_space

    sets = ['workspace.layers=["torque", "wrench"]', "workspace.required_force=0.2",
            "workspace.required_torque=0.05", "actuators.limit=[2, 1, 3]",
            "workspace.h_step=1.0", "workspace.phi_step=5.0",
            "design.vary={base_radius={start=5.0, stop=7.0, step=1.0},"
            " l2={start=3.0, stop=4.0, step=1.0}}"]
    run = tmp_path / "run"
    argv = ["optimize", "--preset", "rrr3-demo", "--out", str(run), "--no-progress",
            "--no-report"]
    for s in sets:
        argv += ["--set", s]
    assert main(argv) == 0
    table = pq.read_table(run / "candidates.parquet")
    cand = {name: table.column(name).to_numpy() for name in table.column_names}
    study = load_study(preset="rrr3-demo", overrides=sets)
    space = design_space(study)
    assert len(space) == 6
    checked = 0
    for d in range(len(space)):
        ev = evaluate(space.mechanism(d), study.workspace, step=study.workspace.h_step)
        rows = cand["design_id"] == d
        for name in ("torque_min", "wrench_area"):
            np.testing.assert_array_equal(cand[name][rows], ev.layer_characteristics[name],
                                          err_msg=f"design {d}: {name}")
        checked += rows.sum()
    assert checked == len(cand["design_id"]) > 0
    assert np.all(cand["torque_min"] > 0)
    assert np.all(cand["wrench_area"] <= cand["area"])
    assert np.any(cand["wrench_area"] > 0)  # some, not all, of the area is wrench-feasible
    assert np.any(cand["wrench_area"] < cand["area"])


@pytest.mark.parametrize(("make", "span"), [(_rrr3, 0.9), (_prr3, 0.4)])
@pytest.mark.parametrize("layer", ["torque", "wrench"])
def test_layer_all_gives_the_per_pose_bits(make, span, layer):
    from test_force_actuators import _layer_both

    mech = make()
    pts, ok = _usable_poses(mech, 0.1, span)
    xy = np.ascontiguousarray(pts[ok][::3, :2])
    phis = np.array([0.0, 0.05, 0.1])
    one, every, prepared = _layer_both(mech.kernel_id, registry.ALL_LAYERS[layer].layer_id,
                                       np.ascontiguousarray(mech.params),
                                       _args(LIMITS, FORCE, MOMENT), xy, phis)
    assert prepared
    np.testing.assert_array_equal(one, every)
    assert np.isfinite(one[:, 2]).all()


def test_map_refuses_the_wrench_layer_without_a_required_wrench(capsys, tmp_path):
    """Issue 30, item 6: without workspace.required_force (or torque) the wrench layer is
    defined nowhere; `samm map --layer wrench` said "defined at 0 of N points" (now a plot
    traceback), and is refused like a study naming the layer."""
    from samm.cli import main

    plot = tmp_path / "w.png"
    assert main(["map", "--preset", "rrr3-demo", "--layer", "wrench", "--plot", str(plot)]) == 2
    err = capsys.readouterr().err
    assert err.strip() == ("samm map: error: --layer wrench: the wrench layer needs"
                           " workspace.required_force and/or workspace.required_torque")
    assert not plot.exists()
