"""The symmetric planar 3-PRR: inverse kinematics in every working mode, forward kinematics
against a brute-force sweep on phi, both implicit Jacobians against finite differences, both
singularity types, statics, tracking, and the map and layer kernels against their NumPy
references."""

from __future__ import annotations

import math

import numpy as np
import pytest

from samm import maps
from samm.errors import ConfigError, MechanismTypeError, SingularPoseError
from samm.mechanisms import _dispatch, mechanism_from_table
from samm.mechanisms import statics as st
from samm.mechanisms._layer_ids import CONDITIONING, N_LAYER_ARGS
from samm.mechanisms.prr3 import (
    WORKING_MODES,
    Prr3,
    _kernels,
    forward_kinematics,
    forward_kinematics_batch,
    implicit_jacobians,
    inverse_kinematics,
    jacobian,
    plate_joints,
    rails,
    sliders,
    solution_modes,
)
from samm.mechanisms.rrr3 import Rrr3


def _mech(**kw) -> Prr3:
    args = {"base_radius": 1.0, "plate_radius": 0.3, "l": 1.0}
    args.update(kw)
    return Prr3(**args)


def _poses(rng, n, spread=0.1, phi=0.3):
    return np.column_stack([rng.uniform(-spread, spread, n), rng.uniform(-spread, spread, n),
                            rng.uniform(-phi, phi, n)])


def test_the_constructor_and_the_table_name_the_bad_field():
    mech = _mech(rail_angle=math.radians(80.0), rho_min=-0.5)
    assert mechanism_from_table(mech.to_table()) == mech
    assert mech.to_table()["rail_angle"] == 80.0
    for kw, key in (({"l": 0.0}, "l"), ({"rho_min": 2.0}, "rho_min"),
                    ({"working_mode": "+"}, "working_mode"),
                    ({"min_transmission": -0.1}, "min_transmission")):
        with pytest.raises(ConfigError) as err:
            _mech(**kw)
        assert err.value.key == key
    with pytest.raises(ConfigError, match="unknown key"):
        Prr3.from_table({**mech.to_table(), "l1": 3.0})


def test_functions_refuse_another_mechanism():
    with pytest.raises(MechanismTypeError, match="3-PRR"):
        inverse_kinematics(Rrr3(base_radius=1.0, plate_radius=0.3, l1=0.5, l2=0.5), [0, 0, 0])


@pytest.mark.parametrize("mode", WORKING_MODES)
def test_ik_puts_every_link_at_its_length_in_the_asked_working_mode(mode, rng):
    mech = _mech()
    x = _poses(rng, 50)
    rho = inverse_kinematics(mech, x, mode)
    assert np.all(np.isfinite(rho))
    np.testing.assert_allclose(np.linalg.norm(plate_joints(mech, x) - sliders(mech, rho),
                                              axis=-1), mech.l, rtol=1e-12)
    _, b = implicit_jacobians(mech, x, rho)
    signs = np.sign(np.diagonal(b, axis1=-2, axis2=-1))
    np.testing.assert_array_equal(signs, np.broadcast_to(
        [1 if c == "+" else -1 for c in mode], signs.shape))


@pytest.mark.parametrize("mode", WORKING_MODES)
def test_fk_of_ik_returns_the_pose_in_every_working_mode(mode, rng):
    mech = _mech()
    for x in _poses(rng, 10):
        rho = inverse_kinematics(mech, x, mode)
        sol = forward_kinematics(mech, rho)
        err = np.abs(sol.poses - x).max(axis=1)
        k = int(np.argmin(err))
        assert err[k] < 1e-9
        assert solution_modes(mech, rho, sol.poses[k])["working_mode"] == mode
        for pose, det in zip(sol.poses, sol.det_j, strict=True):
            modes = solution_modes(mech, rho, pose)
            np.testing.assert_allclose(inverse_kinematics(mech, pose, modes["working_mode"]),
                                       rho, atol=1e-9)
            a, b = implicit_jacobians(mech, pose, rho)
            assert det == pytest.approx(np.linalg.det(a) / np.prod(np.diag(b)), rel=1e-9)


def _brute_force_count(mech, rho, n=40000):
    """The number of poses of slider positions rho by a sweep on phi (two distal circles
    intersected, the third closure's sign changes counted)."""
    b = sliders(mech, rho)
    phis = np.linspace(-math.pi, math.pi, n, endpoint=False)
    t = phis[:, None] + np.radians([210.0, 330.0, 90.0])
    c = b[None] - mech.plate_radius * np.stack([np.cos(t), np.sin(t)], axis=-1)
    d = c[:, 1] - c[:, 0]
    dist = np.linalg.norm(d, axis=-1)
    with np.errstate(invalid="ignore"):
        h = np.sqrt(mech.l ** 2 - (dist / 2.0) ** 2)
    u = d / dist[:, None]
    mid = c[:, 0] + 0.5 * d
    count = 0
    for sgn in (1.0, -1.0):
        p = mid + sgn * h[:, None] * np.stack([-u[:, 1], u[:, 0]], axis=-1)
        g = np.linalg.norm(p - c[:, 2], axis=-1) ** 2 - mech.l ** 2
        gn = np.roll(g, -1)
        with np.errstate(invalid="ignore"):
            count += int(np.count_nonzero(np.isfinite(g) & np.isfinite(gn) & (g * gn < 0)))
    return count


def test_assembly_modes_match_a_brute_force_sweep_on_phi(rng):
    mech = _mech(plate_radius=0.8, l=1.0)  # 2, 4 or 6 modes, by the slider positions
    counts = []
    for rho in rng.uniform(-1.0, 1.0, (16, 3)):
        sol = forward_kinematics(mech, rho)
        assert len(sol) == _brute_force_count(mech, rho), rho
        counts.append(len(sol))
    assert {2, 4, 6} <= set(counts)
    batch = forward_kinematics_batch(mech, rng.uniform(-1.0, 1.0, (5, 3)))
    assert batch.poses.shape == (5, 6, 3)


def test_both_implicit_jacobians_match_finite_differences(rng):
    mech = _mech()
    h = 1e-6
    for mode in ("+++", "-+-"):
        for x in _poses(rng, 5):
            rho = inverse_kinematics(mech, x, mode)
            a, b = implicit_jacobians(mech, x, rho)
            dq = np.column_stack([(inverse_kinematics(mech, x + e, mode)
                                   - inverse_kinematics(mech, x - e, mode)) / (2 * h)
                                  for e in h * np.eye(3)])
            np.testing.assert_allclose(b @ dq, a, atol=1e-7)
            np.testing.assert_allclose(dq, jacobian(mech, x, rho), atol=1e-6)
            cols = []
            for e in h * np.eye(3):
                xp, sp = mech.track_pose(rho + e, x)
                xm, sm = mech.track_pose(rho - e, x)
                assert sp == sm == 0
                cols.append((xp - xm) / (2 * h))
            np.testing.assert_allclose(np.column_stack(cols) @ jacobian(mech, x, rho),
                                       np.eye(3), atol=1e-5)


def test_singularities_of_both_types_are_reported():
    # type 1: l = R_b - R_p puts every distal link perpendicular to its rail at home
    perp = _mech(l=0.7)
    x = np.zeros(3)
    rho = perp.ik(x)
    _, b = implicit_jacobians(perp, x, rho)
    assert np.allclose(np.diag(b), 0.0, atol=1e-7)
    with pytest.raises(SingularPoseError, match="type-1"):
        perp.jacobian_at(x)
    assert not perp.reachable_manipulability(x[None])[0][0]  # beyond the type-1 margin
    # type 2: the plate turned until every distal link points at the centre:
    # (R_p + l) cos phi = R_b, the slider on the tangent rail: det A = 0, every b_i != 0
    mech = _mech()
    phi = math.acos(mech.base_radius / (mech.plate_radius + mech.l))
    x = np.array([0.0, 0.0, phi])
    for mode in WORKING_MODES:
        rho = inverse_kinematics(mech, x, mode)
        a, b = implicit_jacobians(mech, x, rho)
        w = a[:, :2]
        if np.allclose(w / np.linalg.norm(w, axis=1)[:, None],
                       -plate_joints(mech, x) / mech.plate_radius, atol=1e-9):
            break
    else:
        raise AssertionError("no working mode puts the distal links radial")
    assert abs(np.linalg.det(a)) < 1e-12
    assert np.all(np.abs(np.diag(b)) > 0.05)
    singular = _mech(working_mode=mode, rho_min=-2.0, rho_max=2.0)
    assert singular.det_j_at(x) == pytest.approx(0.0, abs=1e-10)
    with pytest.raises(SingularPoseError, match="type-2"):
        singular.forces_for_wrench(x, [1.0, 0.0, 0.0])


def test_statics_and_tracking(rng):
    mech = _mech()
    for x in _poses(rng, 5):
        tau = rng.normal(size=3)
        w = mech.wrench_from_forces(x, tau)
        np.testing.assert_allclose(mech.forces_for_wrench(x, w), tau, rtol=1e-9, atol=1e-12)
    path = np.column_stack([np.linspace(-0.05, 0.05, 21), np.linspace(0.03, -0.03, 21),
                            np.linspace(-0.2, 0.2, 21)])
    rho = inverse_kinematics(mech, path)
    pose = path[0].copy()
    for i in range(1, len(path)):
        pose, status = mech.track_pose(rho[i], pose)
        assert status == 0
        np.testing.assert_allclose(pose, path[i], atol=1e-9)
    assert mech.track_pose([np.nan, 0, 0], path[0])[1] == _kernels.TRACK_INVALID_LENGTHS


@pytest.mark.parametrize(("mode", "assembly"), [("+++", "+"), ("---", "-"), ("+-+", "+")])
def test_map_and_layer_kernels_match_the_numpy_reference(mode, assembly):
    mech = _mech(working_mode=mode, assembly_mode=assembly, rho_min=-0.9, rho_max=0.8)
    p = np.ascontiguousarray(mech.params)
    phis = np.array([-0.2, 0.05, 0.25])
    table = _kernels.map_prepare(p, phis)
    xs = np.linspace(-0.6, 0.6, 41)
    k = 1
    pts = np.array([[x, y, phis[k]] for y in xs for x in xs])
    ok, w = mech.reachable_manipulability(pts)
    cond = mech.pose_layer("conditioning", pts)
    force = mech.pose_layer("force", pts, {"actuator_limit": 2.0})
    assert 0 < ok.sum() < len(pts)
    x0, x1, y0, y1 = _kernels.map_box(p)
    c1, c3 = np.zeros(N_LAYER_ARGS), np.zeros(N_LAYER_ARGS)  # as wide as the sweep's
    assert _kernels.layer_conditioning_prepare(p, np.zeros(2), c1)
    assert _kernels.layer_force_prepare(p, np.array([2.0, 0.0]), c3)
    for (x, y, _), o, wi, ci, fi in zip(pts, ok, w, cond, force, strict=True):
        got = _dispatch.point(mech.kernel_id, p, table, k, x, y, phis[k])
        assert bool(got[0]) == bool(o), (x, y)
        if not o:
            continue
        assert got[1] == pytest.approx(wi, rel=1e-9)
        got_c = _dispatch.layer_point(mech.kernel_id, CONDITIONING, p, table, c1, k, x, y,
                                      phis[k])
        assert got_c == pytest.approx(ci, rel=1e-8, abs=1e-10)
        assert _kernels.layer_force(p, table, c3, k, x, y, phis[k]) == pytest.approx(fi,
                                                                                     rel=1e-8)
        assert not _kernels.map_reject(p, table, x, y)
        lo, hi = _kernels.map_span(p, table, y)
        assert lo <= x <= hi
        assert x0 <= x <= x1
        assert y0 <= y <= y1
    for pose in pts[ok][:: max(1, ok.sum() // 8)]:
        assert _kernels.layer_force(p, table, c3, k, pose[0], pose[1], phis[k]) == (
            pytest.approx(st.isotropic_force(mech, pose, 2.0), rel=1e-9))
    # one limit per actuator (slots 0-2 of the layer's arguments), against the generic statics
    limits = [2.0, 0.5, 3.0]
    c4 = np.zeros(N_LAYER_ARGS)
    assert _kernels.layer_force_prepare(p, np.array([*limits, 0.0]), c4)
    for pose in pts[ok][:: max(1, ok.sum() // 8)]:
        assert _kernels.layer_force(p, table, c4, k, pose[0], pose[1], phis[k]) == (
            pytest.approx(st.isotropic_force(mech, pose, limits), rel=1e-9))


def test_phi_range_map_matches_the_reference():
    mech = _mech()
    kw = {"step": 0.02, "phi_min": -0.2, "phi_max": 0.2, "phi_step": 0.1, "threshold": 0.01,
          "layers": ["conditioning", "force", "dexterity"]}
    fast = maps.phi_range_map(mech, **kw)
    ref = maps._phi_range_map_reference(mech, **kw)
    assert np.count_nonzero(fast.values) > 30
    np.testing.assert_array_equal(fast.values != 0, ref.values != 0)
    np.testing.assert_allclose(fast.values, ref.values, rtol=1e-9, atol=1e-12)
    for name in kw["layers"]:
        np.testing.assert_allclose(fast.layers[name], ref.layers[name], rtol=1e-8, atol=1e-10)


def test_the_row_span_holds_every_location_the_reach_bound_keeps_and_little_else():
    """Brute force: on rows across (and beyond) each design's box, every x that map_reject keeps
    lies in map_span's chord, which is no wider than the kept x's extent plus the sampling's
    spacing (the span is the capsules' exact chord, widened by 1e-9); rails of any angle,
    axis-parallel ones included, and strokes on either side of the base point."""
    rng = np.random.default_rng(11)
    for trial in range(120):
        gamma = (rng.uniform(0.0, 2.0 * math.pi) if trial % 3
                 else [0.0, 0.5 * math.pi, math.pi, 1.5 * math.pi][trial // 3 % 4])
        rb = rng.uniform(0.5, 2.0)
        lo, hi = np.sort(rng.uniform(-2.0, 2.0, 2) * rb)
        mech = _mech(base_radius=rb, plate_radius=rng.uniform(0.1, 0.6), l=rng.uniform(0.5, 2.0),
                     rail_angle=gamma, rho_min=lo, rho_max=hi + 1e-3)
        p = mech.params
        table = _kernels.map_prepare(p, np.zeros(3))
        x0, x1, y0, y1 = _kernels.map_box(p)
        xs = np.linspace(x0 - 1.0, x1 + 1.0, 601)
        spacing = xs[1] - xs[0]
        for y in np.linspace(y0 - 0.5, y1 + 0.5, 15):
            s_lo, s_hi = _kernels.map_span(p, table, y)
            keep = np.array([not _kernels.map_reject(p, table, x, y) for x in xs])
            if not keep.any():
                continue
            assert s_lo <= xs[keep].min(), (trial, y)
            assert xs[keep].max() <= s_hi, (trial, y)
            assert (s_hi - s_lo) <= xs[keep].max() - xs[keep].min() + 2.0 * spacing


def test_the_rails_are_where_the_docstring_says():
    mech = _mech(rail_angle=math.radians(90.0))
    a, d = rails(mech)
    np.testing.assert_allclose(np.linalg.norm(a, axis=1), 1.0)
    np.testing.assert_allclose(np.sum(a * d, axis=1), 0.0, atol=1e-15)  # tangent rails
    np.testing.assert_allclose(a[2], [0.0, 1.0], atol=1e-15)


@pytest.mark.slow
def test_optimize_the_prr3_preset_end_to_end(tmp_path):
    """The preset through the pipeline: optimize (without the report), then the report without
    figures; a design's rows are those of evaluating it alone."""
    pq = pytest.importorskip("pyarrow.parquet")
    from samm.analysis.evaluation import evaluate
    from samm.cli import main
    from samm.designs import design_space
    from samm.study import load_study

    study = load_study(preset="prr3-demo")
    assert study.mechanism == Prr3(base_radius=5.0, plate_radius=1.1547005383792515, l=6.0,
                                   rho_min=-6.0, rho_max=6.0)
    out = tmp_path / "run"
    assert main(["optimize", "--preset", "prr3-demo", "--out", str(out), "--json",
                 "--no-progress", "--no-report"]) == 0
    assert main(["report", str(out), "--no-figures"]) == 0
    table = pq.read_table(out / "candidates.parquet")
    cand = {name: table.column(name).to_numpy() for name in table.column_names}
    assert list(cand)[:6] == ["base_radius", "plate_radius", "l", "rail_angle", "rho_min",
                              "rho_max"]
    space = design_space(study)
    assert len(space) == 60
    for d in (0, 31, 59):
        rows = np.flatnonzero(cand["design_id"] == d)
        ws = evaluate(space.mechanism(d), study.workspace).workspaces
        assert len(rows) == len(ws)
        np.testing.assert_array_equal(cand["area_points"][rows], ws.area_points)
    assert "distal links, l" in (out / "report.html").read_text("utf-8")
