"""Map layers: the layer registry, the per-pose layer kernels, maps and workspaces with extra
layers, the sweep's layer columns, and the validation of ``[workspace] layers``.

Oracles: NumPy's SVD of the analytic Jacobian and of a central-finite-difference Jacobian of the
inverse kinematics (the 3-RPR), the closed-form isotropic 2R arm (Salisbury & Craig), brute-force
NumPy reductions over the phi samples and over each labelled workspace, and an independent
per-design evaluation for the sweep.
"""

from __future__ import annotations

import math

import numba
import numpy as np
import pytest

from _designs import random_design
from samm import maps
from samm.analysis.evaluation import evaluate
from samm.designs import design_space
from samm.errors import ConfigError
from samm.maps import layers as registry
from samm.mechanisms import MECHANISM_TYPES, _dispatch, mechanism_class
from samm.mechanisms import _layer_ids as ids
from samm.mechanisms.fivebar import FiveBar
from samm.mechanisms.prr3 import Prr3
from samm.mechanisms.rpr3 import (
    Rpr3,
    characteristic_length,
    inverse_condition_number,
    inverse_kinematics,
    jacobian,
    plate_joints,
)
from samm.mechanisms.rrr3 import Rrr3
from samm.mechanisms.serial2r import Serial2R
from samm.mechanisms.serial2r import forward_kinematics as fk2r
from samm.mechanisms.serial2r import inverse_condition_number as icn2r
from samm.mechanisms.serial2r import jacobian as jacobian2r
from samm.study import WorkspaceSettings, load_study, study_from_tables, study_to_toml
from samm.sweep import candidate_columns, sweep_designs
from samm.workspaces import characterize, label
from samm.workspaces.characteristics import Dimension
from samm.workspaces.layers import (
    LAYER_STATISTICS,
    _characterize_layers_reference,
    characterize_layers,
    layer_characteristics,
    layer_columns,
)

THESIS_PHI = {"phi_min": math.radians(0.1), "phi_max": math.radians(90.1),
              "phi_step": math.radians(1.0)}


@numba.njit
def _layer_at(kind, layer, params, args, poses):
    """The dispatch's per-pose layer kernel at each pose (n, 3), and whether it was prepared."""
    out = np.empty(poses.shape[0])
    consts = np.zeros(ids.N_LAYER_ARGS)
    ok = _dispatch.layer_prepare(kind, layer, params, args, consts)
    table = _dispatch.prepare(kind, params, poses[:, 2].copy())
    for i in range(poses.shape[0]):
        out[i] = _dispatch.layer_point(kind, layer, params, table, consts, i, poses[i, 0],
                                       poses[i, 1], poses[i, 2])
    return out, ok


def layer_at(mech, name, poses, length=0.0):
    args = np.array([length, 0.0])
    return _layer_at(mech.kernel_id, registry.LAYERS[name].layer_id, mech.params, args,
                     np.ascontiguousarray(poses, dtype=np.float64))


def reachable_poses(mech, rng, n):
    """n random poses of ``mech`` with every leg within its limits."""
    out = []
    while len(out) < n:
        pose = np.array([*rng.uniform(-8, 8, 2), rng.uniform(-np.pi, np.pi)])
        ok, w = mech.reachable_manipulability(pose)
        if ok and abs(w) > 1e-3:
            out.append(pose)
    return np.array(out)


def one_arm():
    return Serial2R(a1=2.0, a2=1.5)


def one_rpr3():
    return Rpr3(base_q=(2.2, 0.0), base_r=(2.2, 2.2))


# --------------------------------------------------------------------------------------------
# The registry and the dispatch
# --------------------------------------------------------------------------------------------


def test_registry_has_the_primary_layer_first_and_conditioning():
    assert next(iter(registry.LAYERS)) == registry.PRIMARY == "det_j"
    assert registry.extra_layers() == ("conditioning", "force", "dexterity")  # force:
    # test_force.py; dexterity: test_dexterity.py
    det_j, cond = registry.LAYERS["det_j"], registry.LAYERS["conditioning"]
    assert (det_j.layer_id, det_j.reduce, det_j.dimension) == (ids.DET_J, "mean", None)
    assert (cond.layer_id, cond.reduce, cond.dimension) == (ids.CONDITIONING, "min", 0)
    assert cond.options == ("characteristic_length",)
    assert len({layer.layer_id for layer in registry.LAYERS.values()}) == len(registry.LAYERS)
    for layer in registry.LAYERS.values():
        assert layer.symbol
        assert layer.label
        assert layer.doc


def mechanism_examples():
    return {"rpr3": one_rpr3(), "serial2r": one_arm(),
            "fivebar": FiveBar(d=2.0, l1=3.0, l2=3.0, L1=4.0, L2=4.0),
            "rrr3": Rrr3(base_radius=6.0, plate_radius=1.2, l1=4.0, l2=4.0),
            "prr3": Prr3(base_radius=6.0, plate_radius=1.2, l=6.0, rho_min=-6.0, rho_max=6.0)}


def test_every_mechanism_has_every_layer_kernel_and_reference():
    """Walk both registries: no (mechanism, layer) pair falls through the dispatch."""
    examples = mechanism_examples()
    # every mechanism with the planar map stage (the spatial Delta has no layers yet)
    assert set(examples) == {t for t in MECHANISM_TYPES if not mechanism_class(t).spatial}
    rng = np.random.default_rng(7)
    for mtype, mech in examples.items():
        poses = reachable_poses(mech, rng, 5)
        for name in registry.LAYERS:
            got, ok = layer_at(mech, name, poses)
            assert ok, (mtype, name)
            assert np.all(np.isfinite(got)), (mtype, name)
            # (a layer reducing another's per-pose values is that one's, pose by pose)
            ref = mech.pose_layer(registry.LAYERS[name].pose_name, poses, {})
            np.testing.assert_allclose(got, ref, rtol=1e-10, atol=1e-12,
                                       err_msg=f"{mtype}: {name}")


def test_an_unknown_layer_or_mechanism_never_falls_through():
    mech = one_rpr3()
    poses = reachable_poses(mech, np.random.default_rng(1), 3)
    got, ok = _layer_at(mech.kernel_id, 99, mech.params, np.zeros(2), poses)
    assert not ok
    assert np.all(np.isnan(got))
    got, ok = _layer_at(99, ids.CONDITIONING, mech.params, np.zeros(2), poses)
    assert not ok
    assert np.all(np.isnan(got))
    with pytest.raises(ValueError, match="no kernel"):
        maps.check_layers(mech.kernel_id, mech.params, np.array([99]), np.zeros((1, 2)))
    with pytest.raises(ValueError, match="no such layer"):
        mech.pose_layer("nope", poses)
    with pytest.raises(ValueError, match="no such layer"):
        one_arm().pose_layer("nope", poses)


# --------------------------------------------------------------------------------------------
# The conditioning layer, pose by pose
# --------------------------------------------------------------------------------------------


def random_matrices(rng, n, size, log_min):
    """Random matrices with singular values spread over 10^log_min..1, a quarter of them with
    two (or, in 3x3, all) singular values nearly equal."""
    out = []
    for i in range(n):
        u, _ = np.linalg.qr(rng.normal(size=(size, size)))
        v, _ = np.linalg.qr(rng.normal(size=(size, size)))
        s = np.sort(10 ** rng.uniform(log_min, 0, size))[::-1]
        if i % 4 == 0:
            s[1] = s[0] * (1 + 10 ** rng.uniform(-12, -1))
        elif i % 4 == 1:
            s[-1] = s[-2] * (1 + 10 ** rng.uniform(-12, -1))
        elif i % 4 == 2:
            s[:] = s[0] * (1 + 10 ** rng.uniform(-12, -1, size))
        out.append(u @ np.diag(s) @ v.T * 10 ** rng.uniform(-3, 3))
    return np.array(out)


@pytest.mark.parametrize("log_min", [-2, -5])
def test_small_svd_kernels_match_numpy(log_min):
    from samm.mechanisms._linalg import (
        _inverse_condition_3x3_jacobi,
        inverse_condition_2x2,
        inverse_condition_3x3,
    )

    rng = np.random.default_rng(11)
    for a in random_matrices(rng, 3000, 3, log_min):
        s = np.linalg.svd(a, compute_uv=False)
        want = s[-1] / s[0]
        # LAPACK's own error on sigma_min is about eps * sigma_max.
        tol = 1e-12 + 4e-16 / want
        assert inverse_condition_3x3(*a.ravel()) == pytest.approx(want, rel=tol)
        assert _inverse_condition_3x3_jacobi(*a.ravel()) == pytest.approx(want, rel=tol)
    for a in random_matrices(rng, 3000, 2, log_min):
        s = np.linalg.svd(a, compute_uv=False)
        want = s[-1] / s[0]
        assert inverse_condition_2x2(*a.ravel()) == pytest.approx(want, rel=1e-12 + 4e-16 / want)
    assert inverse_condition_3x3(*np.zeros(9)) == 0.0
    assert inverse_condition_3x3(*(2 * np.eye(3)).ravel()) == 1.0
    assert inverse_condition_3x3(*np.diag([1.0, 1.0, 0.0]).ravel()) == 0.0
    assert inverse_condition_2x2(0.0, 0.0, 0.0, 0.0) == 0.0
    assert inverse_condition_2x2(0.0, -3.0, 3.0, 0.0) == 1.0


def fd_jacobian(mech, pose, h=1e-6):
    """Central finite differences of the inverse kinematics: J = dq/dx (3, 3)."""
    cols = []
    for k in range(3):
        dx = np.zeros(3)
        dx[k] = h
        cols.append((inverse_kinematics(mech, pose + dx) - inverse_kinematics(mech, pose - dx))
                    / (2 * h))
    return np.stack(cols, axis=-1)


@pytest.mark.parametrize("seed", range(4))
def test_rpr3_conditioning_kernel_matches_svd_of_finite_differences(seed):
    rng = np.random.default_rng(900 + seed)
    mech = random_design(rng)
    poses = reachable_poses(mech, rng, 40)
    for length in (None, float(rng.uniform(0.3, 5.0))):
        ell = characteristic_length(mech) if length is None else length
        got, ok = layer_at(mech, "conditioning", poses, 0.0 if length is None else length)
        assert ok
        want = []
        for pose in poses:
            j = fd_jacobian(mech, pose) @ np.diag([1.0, 1.0, 1.0 / ell])
            s = np.linalg.svd(j, compute_uv=False)
            want.append(s[-1] / s[0])
        np.testing.assert_allclose(got, want, rtol=1e-6)
        # The public NumPy function uses the analytic J: agrees to rounding.
        ref = inverse_condition_number(mech, poses, length=length)
        np.testing.assert_allclose(got, ref, rtol=1e-10)
        assert np.all((got > 0) & (got <= 1))


def test_rpr3_default_characteristic_length_is_the_rms_joint_radius():
    mech = Rpr3(base_q=(10.0, 0.0), base_r=(5.0, 8.0), e=0.5, alpha=0.3, h1=1.5, h2=2.5,
                beta=1.0)
    pose = np.array([3.0, 2.0, 0.7])
    radii = np.linalg.norm(plate_joints(mech, pose) - pose[:2], axis=-1)
    assert characteristic_length(mech) == pytest.approx(math.sqrt(np.mean(radii**2)), rel=1e-14)
    # The thesis's plate: handle at the centroid of an equilateral plate of side 2.
    assert characteristic_length(one_rpr3()) == pytest.approx(2 / math.sqrt(3), rel=1e-14)


def test_rpr3_conditioning_depends_on_the_characteristic_length():
    mech = one_rpr3()
    poses = reachable_poses(mech, np.random.default_rng(3), 20)
    a, _ = layer_at(mech, "conditioning", poses, 0.5)
    b, _ = layer_at(mech, "conditioning", poses, 5.0)
    assert np.max(np.abs(a - b)) > 1e-3
    # Scaling the device and L together leaves kappa unchanged (units cancel).
    scaled = Rpr3(base_q=(22.0, 0.0), base_r=(22.0, 22.0), h1=20.0, h2=20.0, e=mech.e * 10,
                  beta=mech.beta, alpha=mech.alpha, d_min=30.0, d_max=100.0)
    big_poses = poses * np.array([10.0, 10.0, 1.0])
    c, _ = layer_at(scaled, "conditioning", big_poses, 5.0)
    np.testing.assert_allclose(c, a, rtol=1e-12)


def test_serial2r_isotropic_arm_has_kappa_one():
    """a1 = sqrt(2) a2 and theta2 = 135 deg: J is a scaled rotation (Salisbury & Craig 1982)."""
    for a2, elbow in ((1.0, "up"), (0.37, "up"), (2.5, "down")):
        arm = Serial2R(a1=math.sqrt(2) * a2, a2=a2, elbow=elbow)
        sign = 1 if elbow == "up" else -1
        for t1 in (0.0, 0.9, -2.4):
            theta = np.array([t1, sign * math.radians(135)])
            assert icn2r(arm, theta) == pytest.approx(1.0, abs=1e-12)
            tip = fk2r(arm, theta)
            got, ok = layer_at(arm, "conditioning", np.array([[*tip, 0.0]]))
            assert ok
            assert got[0] == pytest.approx(1.0, abs=1e-12)
        # Anywhere else it is below 1, and 0 on the straight arm.
        for t2 in (0.3, 1.2, 2.0, 2.9):
            tip = fk2r(arm, np.array([0.2, sign * t2]))
            got, _ = layer_at(arm, "conditioning", np.array([[*tip, 0.0]]))
            assert got[0] < 1 - 1e-3
    arm = Serial2R(a1=2.0, a2=1.0)
    assert icn2r(arm, np.array([0.3, 0.0])) == pytest.approx(0.0, abs=1e-15)


@pytest.mark.parametrize("seed", range(3))
def test_serial2r_conditioning_kernel_matches_numpy_svd(seed):
    rng = np.random.default_rng(50 + seed)
    arm = Serial2R(a1=float(rng.uniform(0.5, 3)), a2=float(rng.uniform(0.5, 3)),
                   elbow=str(rng.choice(["up", "down"])))
    theta = np.column_stack([rng.uniform(-np.pi, np.pi, 50),
                             (1 if arm.elbow == "up" else -1) * rng.uniform(0.05, 3.1, 50)])
    tips = fk2r(arm, theta)
    got, _ = layer_at(arm, "conditioning", np.column_stack([tips, np.zeros(50)]))
    s = np.linalg.svd(jacobian2r(arm, theta), compute_uv=False)
    np.testing.assert_allclose(got, s[:, -1] / s[:, 0], rtol=1e-10)
    out, _ = layer_at(arm, "conditioning", np.array([[10.0, 10.0, 0.0]]))
    assert np.isnan(out[0])  # out of reach


# --------------------------------------------------------------------------------------------
# Maps with layers
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("seed", range(4))
def test_phi_range_map_layers_match_the_numpy_reference(seed):
    rng = np.random.default_rng(700 + seed)
    mech = random_design(rng)
    mech = Rpr3(**{**mech.__dict__, "d_min": float(rng.uniform(1, 4)),
                   "d_max": float(rng.uniform(6, 12))} | {"base_p": mech.base_p})
    kw = {"step": float(rng.uniform(0.5, 1.2)), "phi_min": float(rng.uniform(-1, 1)),
          "phi_step": float(rng.uniform(0.05, 0.3)), "threshold": float(rng.uniform(0, 0.5))}
    kw["phi_max"] = kw["phi_min"] + float(rng.uniform(0.2, 1.5))
    opts = {"characteristic_length": float(rng.uniform(0.5, 3))} if seed % 2 else None
    plain = maps.phi_range_map(mech, **kw)
    fast = maps.phi_range_map(mech, **kw, layers=["conditioning"], layer_options=opts)
    ref = maps._phi_range_map_reference(mech, **kw, layers=["conditioning"], layer_options=opts)
    np.testing.assert_array_equal(fast.values, plain.values)  # layers never change det J
    assert plain.layers == {}
    c, r = fast.layer("conditioning"), ref.layer("conditioning")
    usable = fast.values != 0
    np.testing.assert_array_equal(np.isnan(c), ~usable)
    np.testing.assert_array_equal(np.isnan(r), ~usable)
    np.testing.assert_allclose(c[usable], r[usable], rtol=1e-10)


def test_phi_range_map_conditioning_is_the_minimum_over_phi():
    mech = one_rpr3()
    m = maps.phi_range_map(mech, step=0.9, threshold=0.1, **THESIS_PHI, layers=["conditioning"])
    usable = np.argwhere(m.values != 0)
    assert len(usable) > 20
    for iy, ix in usable[:: max(1, len(usable) // 15)]:
        poses = np.column_stack([np.full(m.phis.size, m.xs[ix]), np.full(m.phis.size, m.ys[iy]),
                                 m.phis])
        j = jacobian(mech, poses) * np.array([1.0, 1.0, 1.0 / characteristic_length(mech)])
        s = np.linalg.svd(j, compute_uv=False)
        assert m.layers["conditioning"][iy, ix] == pytest.approx(np.min(s[:, -1] / s[:, 0]),
                                                                 rel=1e-10)


def test_serial_arm_conditioning_map():
    arm = Serial2R(a1=math.sqrt(2), a2=1.0)
    m = maps.phi_range_map(arm, step=0.05, threshold=0.0, phi_min=0.0, phi_max=0.5,
                           phi_step=0.25, layers=["conditioning"])
    ref = maps._phi_range_map_reference(arm, step=0.05, threshold=0.0, phi_min=0.0,
                                        phi_max=0.5, phi_step=0.25, layers=["conditioning"])
    c = m.layer("conditioning")
    np.testing.assert_array_equal(np.isnan(c), m.values == 0)
    np.testing.assert_allclose(c[m.values != 0], ref.layer("conditioning")[m.values != 0],
                               rtol=1e-10)
    # Best on the circle where theta2 = 135 deg: r^2 = a1^2 + a2^2 + 2 a1 a2 cos(135 deg) = 1.
    iy, ix = np.unravel_index(np.nanargmax(c), c.shape)
    assert abs(math.hypot(m.xs[ix], m.ys[iy]) - 1.0) < 0.05
    assert np.nanmax(c) > 0.99


def test_fixed_phi_map_layers_match_the_reference():
    for mech in (Rpr3(base_q=(8.8, 0.0), base_r=(4.4, 8.8)), one_arm()):
        f = maps.fixed_phi_map(mech, math.radians(30), step=0.5, layers=["conditioning"])
        r = maps._fixed_phi_map_reference(mech, math.radians(30), step=0.5,
                                          layers=["conditioning"])
        plain = maps.fixed_phi_map(mech, math.radians(30), step=0.5)
        np.testing.assert_array_equal(f.values, plain.values)
        c, rc = f.layer("conditioning"), r.layer("conditioning")
        np.testing.assert_array_equal(np.isnan(c), np.isnan(f.values))
        np.testing.assert_array_equal(np.isnan(rc), np.isnan(f.values))
        ok = ~np.isnan(c)
        np.testing.assert_allclose(c[ok], rc[ok], rtol=1e-10, atol=1e-14)


def test_map_layers_are_read_only_and_named():
    m = maps.phi_range_map(one_rpr3(), step=1.0, layers=["conditioning"])
    assert list(m.layers) == ["conditioning"]
    assert m.layer("det_j") is m.values
    with pytest.raises(ValueError, match="read-only"):
        m.layers["conditioning"][0, 0] = 1.0
    with pytest.raises(TypeError):
        m.layers["other"] = m.values
    import pickle

    back = pickle.loads(pickle.dumps(m))  # the report draws evaluations in another process
    np.testing.assert_array_equal(back.layers["conditioning"], m.layers["conditioning"])
    assert list(back.layers) == ["conditioning"]
    with pytest.raises(KeyError, match="carries: det_j, conditioning"):
        m.layer("stiffness")
    with pytest.raises(ValueError, match="shape"):
        maps.ManipulabilityMap(m.values, m.xs, m.ys, m.step, m.phis, m.threshold,
                               {"conditioning": m.values[:-1]})


def test_map_layer_arguments_are_validated():
    mech = one_rpr3()
    with pytest.raises(ConfigError, match="unknown layer 'stiffness'"):
        maps.phi_range_map(mech, step=1.0, layers=["stiffness"])
    with pytest.raises(ConfigError, match="primary layer"):
        maps.phi_range_map(mech, step=1.0, layers=["det_j"])
    with pytest.raises(ConfigError, match="twice"):
        maps.fixed_phi_map(mech, 0.1, step=1.0, layers=["conditioning", "conditioning"])
    with pytest.raises(ConfigError, match="must be a list"):
        maps.phi_range_map(mech, step=1.0, layers="conditioning")
    with pytest.raises(ConfigError, match=r"characteristic_length = -1\.0: must be positive"):
        maps.phi_range_map(mech, step=1.0, layers=["conditioning"],
                           layer_options={"characteristic_length": -1.0})
    with pytest.raises(ConfigError, match="unknown layer option"):
        maps.phi_range_map(mech, step=1.0, layers=["conditioning"], layer_options={"L": 1.0})


# --------------------------------------------------------------------------------------------
# Workspaces: per-layer characteristics
# --------------------------------------------------------------------------------------------


def brute_force_summary(layer, labels, ws):
    """min and mean of ``layer`` over the points of each workspace, by explicit loops."""
    out = {"min": [], "mean": []}
    for lab in ws.label:
        vals = [layer[iy, ix] for iy in range(labels.shape[0]) for ix in range(labels.shape[1])
                if labels[iy, ix] == lab]
        out["min"].append(min(vals))
        out["mean"].append(math.fsum(vals) / len(vals))
    return out


@pytest.mark.parametrize("seed", range(5))
def test_characterize_layers_matches_a_brute_force_summary(seed):
    rng = np.random.default_rng(40 + seed)
    values = rng.choice([-1.0, 0.0, 1.0], size=(23, 31), p=[0.3, 0.3, 0.4]) \
        * rng.uniform(0.1, 2, (23, 31))
    labels, signs = label(values)
    ws = characterize(values, labels, signs, step=0.5)
    assert len(ws) > 5
    layer = np.where(values != 0, rng.uniform(0, 1, values.shape), np.nan)
    other = np.where(values != 0, rng.normal(size=values.shape) * 1e3, np.nan)
    got = characterize_layers({"conditioning": layer}, labels, ws)
    assert list(got) == ["conditioning_min", "conditioning_mean"] == list(
        layer_columns(["conditioning"]))
    want = brute_force_summary(layer, labels, ws)
    np.testing.assert_array_equal(got["conditioning_min"], want["min"])
    np.testing.assert_allclose(got["conditioning_mean"], want["mean"], rtol=1e-14)
    ref = _characterize_layers_reference({"conditioning": layer}, labels, ws)
    np.testing.assert_allclose(got["conditioning_mean"], ref["conditioning_mean"], rtol=1e-13)
    np.testing.assert_array_equal(got["conditioning_min"], ref["conditioning_min"])
    # The compensated mean stays exact-ish on values of mixed sign and magnitude.
    got2 = characterize_layers({"conditioning": other}, labels, ws)
    want2 = brute_force_summary(other, labels, ws)
    np.testing.assert_allclose(got2["conditioning_mean"], want2["mean"], rtol=1e-12)


def test_characterize_layers_of_a_real_map_and_nan_propagation():
    m = maps.phi_range_map(one_rpr3(), step=0.6, layers=["conditioning"])
    labels, signs = label(m.values)
    ws = characterize(m.values, labels, signs, step=m.step, origin=m.origin)
    got = characterize_layers(m.layers, labels, ws)
    want = brute_force_summary(m.layers["conditioning"], labels, ws)
    np.testing.assert_array_equal(got["conditioning_min"], want["min"])
    np.testing.assert_allclose(got["conditioning_mean"], want["mean"], rtol=1e-13)
    assert np.all((got["conditioning_min"] > 0) & (got["conditioning_min"]
                                                   <= got["conditioning_mean"]))
    layer = np.array(m.layers["conditioning"])
    iy, ix = np.argwhere(labels == ws.label[0])[3]
    layer[iy, ix] = np.nan
    bad = characterize_layers({"conditioning": layer}, labels, ws)
    assert np.isnan(bad["conditioning_min"][0])
    assert np.isnan(bad["conditioning_mean"][0])
    np.testing.assert_array_equal(bad["conditioning_min"][1:], got["conditioning_min"][1:])


def test_characterize_layers_validates_its_input():
    values = np.array([[0.5, 0.4, 0.0, -0.2]])
    labels, signs = label(values)
    ws = characterize(values, labels, signs, step=1.0)
    with pytest.raises(ValueError, match="shape"):
        characterize_layers({"conditioning": np.ones((2, 4))}, labels, ws)
    with pytest.raises(ConfigError, match="unknown layer"):
        characterize_layers({"stiffness": np.ones((1, 4))}, labels, ws)
    with pytest.raises(ValueError, match="labels"):
        characterize_layers({"conditioning": np.ones((1, 4))}, labels.astype(float), ws)
    empty = characterize(np.zeros((3, 3)), step=1.0)
    out = characterize_layers({"conditioning": np.ones((3, 3))}, np.zeros((3, 3), int), empty)
    assert out["conditioning_min"].shape == (0,)


def test_layer_characteristics_for_a_registry():
    chars = layer_characteristics()
    assert [c.name for c in chars] == list(layer_columns(registry.extra_layers()))
    assert LAYER_STATISTICS == ("min", "mean")
    for c in chars:
        assert c.dtype == "float64"
        assert c.dimension == Dimension.of_layer(registry.LAYERS[c.layer].dimension,
                                                 registry.LAYERS[c.layer].force)
        assert registry.LAYERS[c.layer].dimension == 0
        assert c.name.endswith(f"_{c.statistic}")
        assert c.symbol
        assert c.label
        assert c.doc
    assert layer_characteristics([]) == ()


# --------------------------------------------------------------------------------------------
# Studies, evaluation and the sweep
# --------------------------------------------------------------------------------------------

SMALL = ["workspace.h_step=1.0", "design.q_step=5.5", "design.r_step=5.5"]
LAYERED = [*SMALL, 'workspace.layers=["conditioning"]']


def test_study_layers_round_trip_and_stay_out_of_plain_studies(tmp_path):
    plain = load_study(overrides=SMALL)
    assert plain.workspace.layers == ()
    assert plain.workspace.characteristic_length is None
    assert "layers" not in plain.workspace.to_table()
    assert "characteristic_length" not in plain.workspace.to_table()
    study = load_study(overrides=[*LAYERED, "workspace.characteristic_length=1.5"])
    assert study.workspace.layers == ("conditioning",)
    assert study.workspace.characteristic_length == 1.5
    assert study.workspace.layer_options() == {"characteristic_length": 1.5}
    again = study_from_tables(study.to_dict())
    assert again.workspace == study.workspace
    assert study.to_dict()["workspace"]["layers"] == ["conditioning"]
    path = tmp_path / "study.toml"
    path.write_text(study_to_toml(study))
    assert load_study(path).workspace == study.workspace


@pytest.mark.parametrize(("override", "match"), [
    ('workspace.layers=["stiffness"]', r"workspace\.layers = \['stiffness'\]: unknown layer"
                                       " 'stiffness'"),
    ('workspace.layers=["det_j"]', r"workspace\.layers = .*primary layer"),
    ('workspace.layers=["conditioning", "conditioning"]', r"workspace\.layers = .*twice"),
    ('workspace.layers="conditioning"', r"workspace\.layers = 'conditioning': must be a list"),
    ("workspace.layers=[1]", r"workspace\.layers = \[1\]: unknown layer 1"),
    ("workspace.characteristic_length=-2", r"workspace\.characteristic_length = -2: must be"
                                           " positive"),
    ('workspace.characteristic_length="big"', r"workspace\.characteristic_length = 'big': must"
                                              " be a number"),
])
def test_bad_workspace_layers_name_the_key(override, match):
    with pytest.raises(ConfigError, match=match):
        load_study(overrides=[*SMALL, override])


def test_settings_built_in_python_are_validated_too():
    with pytest.raises(ConfigError, match=r"workspace\.layers"):
        WorkspaceSettings(layers=("stiffness",))
    with pytest.raises(ConfigError, match=r"workspace\.characteristic_length"):
        WorkspaceSettings(characteristic_length=0.0)
    assert WorkspaceSettings(layers=["conditioning"]).layers == ("conditioning",)


def test_evaluate_with_layers():
    study = load_study(overrides=[*SMALL, 'workspace.layers=["conditioning"]',
                                  "mechanism.base_q=[2.2,0]", "mechanism.base_r=[2.2,2.2]"])
    ev = evaluate(study.mechanism, study.workspace, step=0.6)
    plain = evaluate(study.mechanism, load_study(overrides=SMALL).workspace, step=0.6)
    assert ev.workspaces.rows() == plain.workspaces.rows()
    assert plain.layer_characteristics == {}
    assert "layers" not in plain.to_dict()["map"]
    cols = ev.layer_characteristics
    want = brute_force_summary(ev.map.layers["conditioning"], ev.labels, ev.workspaces)
    np.testing.assert_array_equal(cols["conditioning_min"], want["min"])
    payload = ev.to_dict()
    assert payload["map"]["layers"] == ["conditioning"]
    assert payload["workspaces"][0]["conditioning_min"] == cols["conditioning_min"][0]
    assert payload["workspaces"][0]["area_points"] == plain.to_dict()["workspaces"][0][
        "area_points"]


def test_sweep_with_layers_equals_per_design_evaluation_and_keeps_the_other_columns():
    study = load_study(overrides=LAYERED)
    plain_study = load_study(overrides=SMALL)
    space = design_space(study)
    rows = sweep_designs(space, 0, len(space), study.workspace)
    plain = sweep_designs(space, 0, len(space), plain_study.workspace)
    assert list(rows) == candidate_columns(layers=["conditioning"])
    assert list(rows)[: len(plain)] == list(plain) == candidate_columns()
    for name, col in plain.items():  # the det J characteristics are bit for bit the same
        np.testing.assert_array_equal(rows[name], col, err_msg=name)
    ids_ = rows["design_id"]
    checked = 0
    for d in range(len(space)):
        ev = evaluate(space.mechanism(d), study.workspace, step=study.workspace.h_step)
        sel = ids_ == d
        for name in layer_columns(["conditioning"]):
            np.testing.assert_array_equal(rows[name][sel], ev.layer_characteristics[name],
                                          err_msg=f"design {d}: {name}")
        checked += sel.sum()
    assert checked == len(ids_) > 50
    assert np.all((rows["conditioning_min"] > 0) & (rows["conditioning_min"] <= 1))
    assert np.all(rows["conditioning_min"] <= rows["conditioning_mean"])


def test_evaluate_the_serial_arm_with_layers():
    tables = {"name": "arm", "mechanism": {"type": "serial2r", "a1": 2.0, "a2": 1.0},
              "workspace": {"h_step": 0.2, "threshold": 0.05, "layers": ["conditioning"]}}
    study = study_from_tables(tables)
    ev = evaluate(study.mechanism, study.workspace)
    assert len(ev.workspaces) == 1
    want = brute_force_summary(ev.map.layers["conditioning"], ev.labels, ev.workspaces)
    np.testing.assert_array_equal(ev.layer_characteristics["conditioning_min"], want["min"])
    # Isotropy needs a1 = sqrt(2) a2: this arm's best is below 1; its worst near the rim.
    assert 0 < want["min"][0] < want["mean"][0] < 1


def test_optimize_with_layers_writes_layer_columns_end_to_end(tmp_path, capsys):
    pq = pytest.importorskip("pyarrow.parquet")
    from samm.cli import main

    out = tmp_path / "run"
    sets = [a for o in [*LAYERED, "workspace.final_h_step=0.6",
                        "selection.thresholds={area={min=20.0}}"] for a in ("--set", o)]
    assert main(["optimize", *sets, "--out", str(out), "--json", "--no-progress",
                 "--no-report"]) == 0
    capsys.readouterr()
    manifest = (out / "manifest.json").read_text()
    assert '"conditioning_min"' in manifest
    table = pq.read_table(out / "candidates.parquet")
    cand = {n: table.column(n).to_numpy() for n in table.column_names}
    assert table.column_names == candidate_columns(layers=["conditioning"])
    study = load_study(overrides=LAYERED)
    space = design_space(study)
    rows = sweep_designs(space, 0, len(space), study.workspace)
    for name in layer_columns(["conditioning"]):
        np.testing.assert_array_equal(cand[name], rows[name])
    smart_t = pq.read_table(out / "smart.parquet")
    smart = {n: smart_t.column(n).to_numpy() for n in smart_t.column_names}
    assert len(smart["design_id"]) > 0
    final_study = load_study(overrides=[*LAYERED, "workspace.final_h_step=0.6"])
    for i, d in enumerate(smart["design_id"]):
        ev = evaluate(space.mechanism(int(d)), final_study.workspace, step=0.6)
        ws = ev.workspaces
        j = int(np.flatnonzero((ws.centroid_x == smart["final_centroid_x"][i])
                               & (ws.centroid_y == smart["final_centroid_y"][i]))[0])
        for name in layer_columns(["conditioning"]):
            assert smart[f"final_{name}"][i] == ev.layer_characteristics[name][j]


def test_evaluate_command_reports_layers(capsys):
    import json

    from samm.cli import main

    sets = [a for o in [*LAYERED, "mechanism.base_q=[2.2,0]", "mechanism.base_r=[2.2,2.2]"]
            for a in ("--set", o)]
    assert main(["evaluate", *sets, "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert payload["map"]["layers"] == ["conditioning"]
    study = load_study(overrides=[*LAYERED, "mechanism.base_q=[2.2,0]",
                                  "mechanism.base_r=[2.2,2.2]"])
    ev = evaluate(study.mechanism, study.workspace)
    assert [w["conditioning_min"] for w in payload["workspaces"]] == \
        ev.layer_characteristics["conditioning_min"].tolist()
