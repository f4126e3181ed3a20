"""The 3-PRR in general geometry (issue 31): the symmetric keys and the general keys never
disagree, random general designs against independent oracles (the NumPy hanging-plate
reference, finite differences, virtual work, the maps' NumPy reference), the published 3-RPR
forward-kinematics examples reproduced through the 3-PRR, the placement space through the
command line, NSGA-II over the general variables, unit conversion, pickling, bad input."""

from __future__ import annotations

import dataclasses
import json
import math
import pickle

import numpy as np
import pytest

from samm import maps
from samm.errors import ConfigError
from samm.mechanisms import _dispatch, mechanism_from_table
from samm.mechanisms.prr3 import (
    Prr3,
    SymmetricPrr3,
    _forward_kinematics_reference,
    _kernels,
    forward_kinematics,
    inverse_kinematics,
)
from samm.mechanisms.rpr3 import Rpr3
from samm.mechanisms.rpr3 import forward_kinematics as rpr3_fk


def _general(rng, **kw) -> Prr3:
    """A random general 3-PRR built around its home pose (0, 0, 0): a random plate triangle
    whose handle is off its centroid (so the plate frame's angle differs from the 3-RPR's,
    delta != 0), three different links in a pinwheel (far from concurrent), each rail at a
    random angle within 50 degrees of its link, its origin a random stroke away from the
    slider; the assembly mode is the home pose's."""
    pang = np.radians([210.0, 330.0, 90.0]) + rng.uniform(-0.3, 0.3, 3) + rng.uniform(-1, 1)
    c = rng.uniform(0.2, 0.4, 3)[:, None] * np.column_stack([np.cos(pang), np.sin(pang)])
    c += rng.uniform(-0.05, 0.05, 2)
    legs = rng.uniform(0.8, 1.2, 3)
    psi = np.arctan2(c[:, 1], c[:, 0]) + np.pi + 0.9 + rng.uniform(-0.3, 0.3, 3)
    b = c - legs[:, None] * np.column_stack([np.cos(psi), np.sin(psi)])
    theta = psi + rng.uniform(-0.9, 0.9, 3)
    a = b - rng.uniform(-0.3, 0.3, 3)[:, None] * np.column_stack([np.cos(theta), np.sin(theta)])
    table = {"base_joints": a.tolist(), "rail_angles": theta.tolist(),
             "plate_joints": c.tolist(), "l": legs.tolist(), "rho_min": -1.0, "rho_max": 1.0}
    table.update(kw)
    mech = Prr3(**table)
    modes = mech.solution_modes(mech.ik(np.zeros(3)), np.zeros(3))
    assert modes["working_mode"] == "+++"
    return dataclasses.replace(mech, assembly_mode=modes["assembly_mode"])


GENERAL = [_general(np.random.default_rng(seed)) for seed in (31, 32, 33)]


def _expanded(sym: Prr3, **kw) -> Prr3:
    """The general form of a symmetric design, from its expanded numbers."""
    return Prr3(base_joints=sym._a, rail_angles=sym._theta, plate_joints=sym._c,
                l=sym.l, rho_min=sym.rho_min, rho_max=sym.rho_max,
                working_mode=sym.working_mode, assembly_mode=sym.assembly_mode,
                min_transmission=sym.min_transmission, **kw)


# ------------------------------------------------------------------------ the two forms agree
@pytest.mark.parametrize("seed", range(6))
def test_the_symmetric_keys_and_the_general_keys_never_disagree(seed):
    rng = np.random.default_rng(seed)
    sym = Prr3(base_radius=rng.uniform(0.5, 2), plate_radius=rng.uniform(0.1, 0.5),
               l=rng.uniform(0.5, 2), rail_angle=rng.uniform(0.5, 2.5),
               rho_min=-rng.uniform(0.5, 2), rho_max=rng.uniform(0.5, 2))
    assert type(sym) is SymmetricPrr3
    assert isinstance(sym, Prr3)
    gen = _expanded(sym)
    assert type(gen) is Prr3
    np.testing.assert_array_equal(gen.params, sym.params)  # bit for bit
    # mixed input expands the shortcut the same way; both given for one part must agree
    np.testing.assert_array_equal(Prr3(base_radius=sym.base_radius, plate_joints=sym._c,
                                       rail_angle=sym.rail_angle, l=[sym.l] * 3,
                                       rho_min=sym.rho_min, rho_max=sym.rho_max).params,
                                  sym.params)
    np.testing.assert_array_equal(
        _expanded(sym, base_radius=sym.base_radius, plate_radius=sym.plate_radius).params,
        sym.params)
    # pack's links compute the expansion with the same operations as the constructor
    names = ["base_radius", "plate_radius", "l", "rail_angle"]
    values = np.array([[1.3, 0.27, 0.9, 77.0], [0.7, 0.4, 1.6, 101.5]])
    packed = type(sym).pack(sym, names, values)
    for row, v in zip(packed, values, strict=True):
        built = mechanism_from_table(sym.with_variables(dict(zip(names, v, strict=True))))
        np.testing.assert_array_equal(row, built.params)
        np.testing.assert_array_equal(row, _expanded(built).params)
    # and the general form's variables pack as its constructor builds
    gnames = ["a2_x", "a3_y", "theta2", "c3_x", "l", "rho_max"]
    gvalues = np.array([[0.9, 1.1, 400.0, 0.05, 0.95, 1.4]])
    row = Prr3.pack(gen, gnames, gvalues)[0]
    built = mechanism_from_table(gen.with_variables(dict(zip(gnames, gvalues[0], strict=True))))
    np.testing.assert_array_equal(row, built.params)


def test_the_two_forms_give_the_same_maps():
    sym = Prr3(base_radius=1.0, plate_radius=0.3, l=0.8, rho_min=-0.9, rho_max=0.8)
    gen = _expanded(sym)
    kw = {"step": 0.03, "phi_min": -0.2, "phi_max": 0.2, "phi_step": 0.1, "threshold": 0.01,
          "layers": ["conditioning", "force", "dexterity"]}
    a, b = maps.phi_range_map(sym, **kw), maps.phi_range_map(gen, **kw)
    assert np.count_nonzero(a.values) > 30
    np.testing.assert_array_equal(a.values, b.values)
    for name in kw["layers"]:
        np.testing.assert_array_equal(a.layers[name], b.layers[name])
    assert sym.grid_half_width() == gen.grid_half_width()


def test_tables_pickling_and_replace_keep_each_form():
    sym = Prr3(base_radius=1.0, plate_radius=0.3, l=0.8)
    gen = GENERAL[0]
    for m in (sym, gen):
        back = pickle.loads(pickle.dumps(m))
        assert back == m
        assert type(back) is type(m)
        np.testing.assert_array_equal(back.params, m.params)
        again = mechanism_from_table(m.to_table())
        assert type(again) is type(m)
        np.testing.assert_allclose(again.params, m.params, rtol=1e-15, atol=1e-15)
    assert list(sym.to_table())[1:4] == ["base_radius", "plate_radius", "l"]
    assert sorted(gen.variable_values())[:3] == ["a1_x", "a1_y", "a2_x"]
    assert math.isnan(gen.variable_values()["l"])  # its legs differ
    assert type(dataclasses.replace(sym, l=0.9)) is SymmetricPrr3
    mixed = dataclasses.replace(sym, l=[0.8, 0.9, 0.85])
    assert type(mixed) is Prr3
    assert mixed.legs == (0.8, 0.9, 0.85)
    assert mixed.to_table()["l"] == [0.8, 0.9, 0.85]
    assert mechanism_from_table({**gen.to_table(), "l": 0.7}).to_table()["l"] == 0.7
    assert sym.spaces == ()
    assert [s.name for s in gen.spaces] == ["placement"]


@pytest.mark.parametrize(("kw", "key"), [
    ({"plate_joints": [[0, 0], [1, 1], [2, 2]]}, "plate_joints"),  # a flat plate
    ({"plate_joints": [[0, 0], [0, 0], [1, 0]]}, "plate_joints"),
    ({"base_joints": [[0, 0], [1, 0]]}, "base_joints"),  # a wrong shape
    ({"base_joints": [[0, 0, 0], [1, 0, 0], [0, 1, 0]]}, "base_joints"),
    ({"base_joints": [[0, 0], [1, "a"], [0, 1]]}, "base_joints[1][1]"),
    ({"l": [0.8, -0.9, 1.0]}, "l[1]"),  # one negative length
    ({"l": [0.8, 0.9]}, "l"),
    ({"rail_angles": [0.0, 1.0]}, "rail_angles"),
    ({"base_radius": 1.0}, "base_joints"),  # both given, disagreeing
    ({"rail_angle": 0.3}, "rail_angles"),
    ({"rail_angles": None}, "rail_angles"),  # required with base_joints
])
def test_bad_general_input_names_the_key(kw, key):
    table = {**GENERAL[0].to_table(), **kw}
    table = {k: v for k, v in table.items() if v is not None and k != "type"}
    if "rail_angles" in table and "rail_angles" not in kw:
        table["rail_angles"] = [math.radians(v) for v in table["rail_angles"]]
    with pytest.raises(ConfigError) as err:
        Prr3(**table)
    assert err.value.key == key, err.value


# --------------------------------------------------------- random general designs vs oracles
@pytest.mark.parametrize("mech", GENERAL)
def test_general_fk_matches_the_numpy_reference_and_ik(mech):
    rng = np.random.default_rng(7)
    compared = 0
    for i in range(60):
        pose = [rng.uniform(-0.25, 0.25), rng.uniform(-0.25, 0.25), rng.uniform(-0.8, 0.8)]
        rho = inverse_kinematics(mech, pose, ("+++", "---", "+-+", "-++")[i % 4])
        if not np.all(np.isfinite(rho)):
            continue
        got = forward_kinematics(mech, rho)
        ref = _forward_kinematics_reference(mech, rho)
        assert got.poses.shape == ref.shape, rho
        np.testing.assert_allclose(got.poses, ref, atol=1e-9, rtol=0)
        assert np.any(np.all(np.abs(got.poses - pose) < 1e-9, axis=1))
        for p in got.poses:  # every pose puts each distal link at its own length
            modes = mech.solution_modes(rho, p)
            np.testing.assert_allclose(inverse_kinematics(mech, p, modes["working_mode"]), rho,
                                       atol=1e-9)
        compared += 1
    assert compared >= 30


@pytest.mark.parametrize("mech", GENERAL)
def test_general_jacobian_efforts_and_tracking_against_finite_differences(mech):
    rng = np.random.default_rng(5)
    pose = np.array([0.03, -0.02, 0.1])
    rho = mech.ik(pose)
    assert np.all(np.isfinite(rho))
    h = 1e-6
    fd = np.column_stack([(mech.ik(pose + h * e) - mech.ik(pose - h * e)) / (2 * h)
                          for e in np.eye(3)])
    j = mech.jacobian_at(pose)
    np.testing.assert_allclose(j, fd, rtol=1e-6, atol=1e-7)
    w = rng.normal(size=3)
    tau = mech.forces_for_wrench(pose, w)  # virtual work: tau . qdot = w . xdot
    for _ in range(3):
        xdot = rng.normal(size=3)
        assert tau @ (fd @ xdot) == pytest.approx(w @ xdot, rel=1e-6, abs=1e-8)
    np.testing.assert_allclose(mech.effort_matrix_at(pose) @ w, tau, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(mech.wrench_from_forces(pose, tau), w, rtol=1e-9, atol=1e-12)
    step = np.array([0.01, 0.005, 0.02])
    got, status = mech.track_pose(mech.ik(pose + step), pose)
    assert status == 0
    np.testing.assert_allclose(got, pose + step, atol=1e-9)
    bad = np.array([0.0, 0.0, 0.0])
    out, status = mech.track_pose([np.nan, 0, 0], bad)
    assert status != 0
    assert np.array_equal(out, bad)


@pytest.mark.parametrize("mech", GENERAL)
def test_general_map_kernels_match_the_numpy_reference_and_the_grid_holds_them(mech):
    p = np.ascontiguousarray(mech.params)
    phis = np.array([-0.2, 0.05, 0.25])
    table = _kernels.map_prepare(p, phis)
    half = mech.grid_half_width()
    cx, cy = mech.grid_center()
    xs = np.linspace(-1.0, 1.0, 61)
    k = 1
    pts = np.array([[x, y, phis[k]] for y in xs for x in xs])
    ok, w = mech.reachable_manipulability(pts)
    cond = mech.pose_layer("conditioning", pts)
    assert 0 < ok.sum() < len(pts)
    for (x, y, _), o, wi, ci in zip(pts, ok, w, cond, strict=True):
        got = _dispatch.point(mech.kernel_id, p, table, k, x, y, phis[k])
        assert bool(got[0]) == bool(o), (x, y)
        if not o:
            continue
        assert got[1] == pytest.approx(wi, rel=1e-9)
        assert got[1] == pytest.approx(mech.manipulability_at([x, y, phis[k]]), rel=1e-9)
        assert mech.pose_layer("det_j", np.array([[x, y, phis[k]]]))[0] == pytest.approx(
            wi, rel=1e-9)
        assert not _kernels.map_reject(p, table, x, y)
        lo, hi = _kernels.map_span(p, table, y)
        assert lo <= x <= hi
        assert abs(x - cx) <= half
        assert abs(y - cy) <= half
        assert np.isfinite(ci)
    fast = maps.phi_range_map(mech, step=0.05, phi_min=-0.1, phi_max=0.1, phi_step=0.1,
                              threshold=0.001, layers=["conditioning"])
    ref = maps._phi_range_map_reference(mech, step=0.05, phi_min=-0.1, phi_max=0.1,
                                        phi_step=0.1, threshold=0.001, layers=["conditioning"])
    np.testing.assert_array_equal(fast.values != 0, ref.values != 0)
    np.testing.assert_allclose(fast.values, ref.values, rtol=1e-9, atol=1e-12)


def test_a_far_away_base_keeps_its_workspace_in_the_grid():
    """The grid box of a design away from the origin: every reachable handle position lies in
    the square of ``grid_half_width`` about ``grid_center``."""
    base = GENERAL[1]
    shift = np.array([7.0, -3.0])
    moved = dataclasses.replace(base, base_joints=(np.array(base._a) + shift).tolist())
    rng = np.random.default_rng(3)
    half, (cx, cy) = moved.grid_half_width(), moved.grid_center()
    found = 0
    for _ in range(200):
        rho = rng.uniform(moved.rho_min, moved.rho_max, 3)
        for x, y, _ in forward_kinematics(moved, rho).poses:
            assert abs(x - cx) <= half
            assert abs(y - cy) <= half
            found += 1
    assert found > 20


# ----------------------------------------------------------------- the published 3-RPR anchors
def _frame(joints, handle, turn):
    """Plate joints in a plate frame whose origin is ``handle`` and whose axes are turned by
    ``turn`` from the 3-RPR's (c' = R(-turn) (c - handle)); the pose map
    P = H + R(phi') handle, phi = phi' + turn."""
    c = np.asarray(joints, dtype=np.float64) - handle
    r = np.array([[math.cos(turn), math.sin(turn)], [-math.sin(turn), math.cos(turn)]])
    return c @ r.T


def _to_frame(poses, handle, turn):
    out = np.array(poses, dtype=np.float64).reshape(-1, 3).copy()
    cs, sn = np.cos(out[:, 2]), np.sin(out[:, 2])
    out[:, 0] += cs * handle[0] - sn * handle[1]
    out[:, 1] += sn * handle[0] + cs * handle[1]
    out[:, 2] = np.angle(np.exp(1j * (out[:, 2] + turn)))
    return out[np.argsort(out[:, 2])]


def _same_set(a, b, tol):
    assert a.shape == b.shape, (a, b)
    for p in b:
        dist = np.abs(a - p)
        dist[:, 2] = np.abs(np.angle(np.exp(1j * (a[:, 2] - p[2]))))
        assert dist.max(axis=1).min() < tol, (p, a)


@pytest.mark.parametrize(("handle", "turn"), [((0.0, 0.0), 0.0), ((2.0, 0.5), 0.7),
                                              ((-1.0, 3.0), -2.5)])
def test_merlet_alias_example_2_through_the_3prr(handle, turn):
    """J.-P. Merlet, ALIAS library documentation, "Example 2" (2012): a planar 3-RPR with base
    joints (0,0), (10,0), (3,10), platform joints (0,0), (4,0), (2,2) in the platform frame and
    squared leg lengths 50, 26, 25. Published solutions for (x, y, theta) of platform joint B1:
    (5, 5, 0) and (3.369707132, 6.216516219, -0.8067834380).

    The mapping: a 3-PRR whose rails pass through the 3-RPR's base joints (rail origins A_i
    there, any rail angles), sliders at rho_i = 0 (the stroke around 0), distal links l_i =
    the leg lengths, plate joints = the platform joints relative to the handle (here also in a
    shifted and turned plate frame: the published poses mapped by P = B1 + R(theta) handle,
    phi = theta + turn). Through ``mech.fk``: every published pose, and the 3-RPR's own pose
    set, mode count included."""
    joints = [[0.0, 0.0], [4.0, 0.0], [2.0, 2.0]]
    legs = np.sqrt([50.0, 26.0, 25.0])
    mech = Prr3(base_joints=[[0.0, 0.0], [10.0, 0.0], [3.0, 10.0]],
                rail_angles=[0.3, 2.0, -1.2], plate_joints=_frame(joints, handle, turn).tolist(),
                l=legs.tolist(), rho_min=-5.0, rho_max=5.0)
    sol = mech.fk([0.0, 0.0, 0.0])
    published = np.array([[5.0, 5.0, 0.0], [3.369707132, 6.216516219, -0.8067834380]])
    for p in _to_frame(published, handle, turn):
        dist = np.abs(sol.poses - p)
        dist[:, 2] = np.abs(np.angle(np.exp(1j * (sol.poses[:, 2] - p[2]))))
        assert dist.max(axis=1).min() < 5e-9, (p, sol.poses)
    rpr = Rpr3(base_q=(10.0, 0.0), base_r=(3.0, 10.0), h2=4.0, h1=2 * math.sqrt(2),
               beta=math.pi / 4, e=0.0, alpha=0.0, d_min=1.0, d_max=20.0)
    own = rpr3_fk(rpr, legs).poses
    _same_set(sol.poses, _to_frame(own, handle, turn), 1e-9)
    assert np.all(np.diff(sol.poses[:, 2]) > 0)  # sorted by phi


@pytest.mark.parametrize(("handle", "turn"), [((0.0, 0.0), 0.0), ((8.0, 4.0), 1.1)])
def test_innocenti_parenti_castelli_six_solutions_through_the_3prr(handle, turn):
    """The 3-RPR of Innocenti & Parenti-Castelli (bases (0, 0), (15.91, 0), (0, 10); plate
    sides 17.04, 20.84, 16.54; leg lengths 14.98, 15.38, 12), as used by Zein, Wenger &
    Chablat (MMT 2008), has six real assembly modes (as tests/test_aspects.py cites it: the
    numbers are quoted from memory there, and both of samm's 3-RPR FKs find six).

    The mapping as for Merlet's example: rails through the base joints, sliders at rho = 0,
    l_i the leg lengths, the plate's joints A = (0, 0), B = (17.04, 0), C = 20.84 u(beta)
    relative to the handle (also in a shifted, turned frame). Through ``mech.fk``: the six
    poses of the 3-RPR's own FK, nothing else."""
    ab, ac, bc = 17.04, 20.84, 16.54
    beta = math.acos((ab * ab + ac * ac - bc * bc) / (2 * ab * ac))
    joints = [[0.0, 0.0], [ab, 0.0], [ac * math.cos(beta), ac * math.sin(beta)]]
    legs = [14.98, 15.38, 12.0]
    mech = Prr3(base_joints=[[0.0, 0.0], [15.91, 0.0], [0.0, 10.0]],
                rail_angles=[1.0, -0.4, 2.9], plate_joints=_frame(joints, handle, turn).tolist(),
                l=legs, rho_min=-5.0, rho_max=5.0, working_mode="+-+")
    sol = mech.fk([0.0, 0.0, 0.0])
    rpr = Rpr3(base_q=(15.91, 0.0), base_r=(0.0, 10.0), h2=ab, h1=ac, beta=beta, e=0.0,
               alpha=0.0, d_min=0.1, d_max=40.0)
    own = rpr3_fk(rpr, legs).poses
    assert len(own) == 6
    _same_set(sol.poses, _to_frame(own, handle, turn), 1e-8)
    np.testing.assert_allclose(_forward_kinematics_reference(mech, [0.0, 0.0, 0.0]),
                               sol.poses, atol=1e-8)


# ------------------------------------------------------------- the placement space, the pipeline
_STUDY = """\
name = "prr3-general"
unit = "in"

[mechanism]
type = "prr3"
base_joints = [[0.0, 0.0], [6.0, 0.0], [3.0, 5.196152422706632]]
rail_angles = [300.0, 420.0, 180.0]
plate_joints = [[-1.0, -0.5773502691896258], [1.0, -0.5773502691896258], [0.0, 1.1547005383792515]]
l = [4.0, 4.2, 4.0]
rho_min = -4.0
rho_max = 4.0

[workspace]
h_step = 0.6
final_h_step = 0.6
phi_min = -5.0
phi_max = 5.0
phi_step = 5.0
threshold = 0.1

[design]
space = "placement"
q_step = 6.5
r_step = 6.5

[selection]
candidates = "all"
objectives = ["area:max", "mean:max"]
method = "smart"
delta_t = 0.0245
delta_r = 10.0
normalize = true
"""


def test_the_placement_space_enumerates_the_thesis_grid():
    from samm.mechanisms.prr3.space import PLACEMENT_SPACE, placement_sizes

    mech = mechanism_from_table({"type": "prr3", "base_joints": [[0, 0], [6, 0], [3, 5]],
                                 "rail_angles": [120, 240, 0], "l": [4.0, 4.5, 4.0],
                                 "plate_joints": [[-1, -0.5], [1, -0.5], [0, 1.2]],
                                 "rho_min": -3.0, "rho_max": 3.0})
    reach, h1, h2 = placement_sizes(mech)
    assert (reach, h2) == (7.5, 2.0)
    assert h1 == pytest.approx(math.hypot(1, 1.7))
    names, cols = PLACEMENT_SPACE.enumerate(mech, {"q_step": 4.0, "r_step": 6.0})
    assert names == ("a1_x", "a1_y", "a2_x", "a2_y", "a3_x", "a3_y")
    cols = np.array(cols)
    assert np.all(cols[[0, 1, 3]] == 0)
    assert sorted(set(cols[2])) == [0.0, 4.0, 8.0, 12.0, 16.0]  # 0 .. 2 reach + h2 = 17
    half = 2 * reach + h1
    assert np.all(np.hypot(cols[4], cols[5]) <= half + 1e-9)
    assert len(cols[2]) <= PLACEMENT_SPACE.count(mech, {"q_step": 4.0, "r_step": 6.0})[1]
    # a brute-force count of the A3 grid within the disc
    grid = -half + 6.0 * np.arange(int(2 * half / 6.0 + 1e-9) + 1)
    inside = sum(math.hypot(x, y) <= half + 1e-9 for x in grid for y in grid)
    assert len(cols[2]) == 5 * inside


def test_a_general_study_runs_through_samm_optimize_on_a_tiny_placement_grid(tmp_path):
    pq = pytest.importorskip("pyarrow.parquet")
    from samm.cli import main

    path = tmp_path / "study.toml"
    path.write_text(_STUDY, "utf-8")
    out = tmp_path / "run"
    assert main(["optimize", str(path), "--out", str(out), "--json", "--no-progress",
                 "--no-report"]) == 0
    table = pq.read_table(out / "candidates.parquet")
    names = table.column_names
    assert names[:6] == ["a1_x", "a1_y", "a2_x", "a2_y", "a3_x", "a3_y"]
    assert "theta1" in names
    assert "c3_y" in names
    l_col = table.column("l").to_numpy()
    assert np.all(np.isnan(l_col))  # the legs differ: NaN, as documented
    assert set(table.column("a2_x").to_numpy()) <= {0.0, 6.5, 13.0}
    assert len(table) > 0
    summary = json.loads((out / "summary.json").read_text("utf-8"))
    assert summary


def test_unit_conversion_of_a_general_study():
    import tomllib

    from samm.study import convert_study, study_from_tables

    study = study_from_tables(tomllib.loads(_STUDY))
    mm = convert_study(study, "mm").to_dict()["mechanism"]
    k = 25.4
    np.testing.assert_allclose(mm["base_joints"],
                               np.array([[0, 0], [6, 0], [3, 5.196152422706632]]) * k)
    np.testing.assert_allclose(mm["plate_joints"], np.array(
        [[-1.0, -0.5773502691896258], [1.0, -0.5773502691896258], [0.0, 1.1547005383792515]]) * k)
    np.testing.assert_allclose(mm["l"], np.array([4.0, 4.2, 4.0]) * k)
    assert mm["rail_angles"] == [300.0, 420.0, 180.0]  # angles untouched
    assert (mm["rho_min"], mm["rho_max"]) == pytest.approx((-4 * k, 4 * k))
    assert convert_study(study, "mm").mechanism.describe().startswith("A1=(0, 0) A2=(152.4, 0)")


@pytest.mark.slow
def test_nsga2_over_the_general_variables(tmp_path):
    pytest.importorskip("pymoo")
    import tomllib

    from samm.runs import run_study
    from samm.study import study_from_tables

    tables = tomllib.loads(_STUDY)
    tables["design"] = {"strategy": "nsga2", "population": 6, "evaluations": 12, "seed": 1,
                        "bounds": {"a2_x": [5.0, 7.0], "a3_x": [2.0, 4.0], "a3_y": [4.0, 6.0],
                                   "theta1": [100.0, 140.0], "l": [3.5, 4.5]}}
    result = run_study(study_from_tables(tables), tmp_path / "run", progress=False)
    search = result.summary.to_json()["search"]
    assert search["evaluations"] == 12


@pytest.mark.parametrize("mech", GENERAL)
def test_certified_conditions_of_a_general_design_match_the_mechanism(mech):
    """The certify expressions (general plate, per-leg links) hold exactly where the
    mechanism's reachable_manipulability counts a pose usable, with the same omega."""
    from samm.certify.expressions import conditions
    from samm.certify.search import is_strict

    rng = np.random.default_rng(11)
    (cx, cy), h = mech.grid_center(), mech.grid_half_width()
    n = 20_000
    poses = np.c_[rng.uniform(cx - h, cx + h, n), rng.uniform(cy - h, cy + h, n),
                  rng.uniform(-1.0, 1.0, n)]
    ok, w = mech.reachable_manipulability(poses)
    assert 0.001 < ok.mean() < 0.99
    with np.errstate(all="ignore"):
        conds = conditions(mech, tuple(poses.T), 1.0, 0.0)
    holds = np.ones(n, dtype=bool)
    for cond in conds[1:]:
        g = np.asarray(cond[1])
        holds &= (g > 0) if is_strict(cond) else (g >= 0)
    assert np.array_equal(holds, ok)
    np.testing.assert_allclose(np.asarray(conds[0][1])[ok], w[ok], rtol=0,
                               atol=1e-12 * max(1.0, float(np.abs(w).max())))


@pytest.mark.parametrize("mech", GENERAL[:2])
def test_the_c_code_of_a_general_design_matches_samm(mech, tmp_path):
    """The generated C (per-leg constants, the general plate, the tracker's plate constants and
    delta), compiled with the system's C compiler: ik, J, efforts and fk as samm's."""
    from types import SimpleNamespace

    import test_ccode as tc

    cc = tc.c_compiler()
    if cc is None:
        pytest.skip("no C compiler (cc) found")
    lib = tc.build(cc, mech, tmp_path / "c")
    study = SimpleNamespace(mechanism=mech, workspace=SimpleNamespace(phi_min=-0.3,
                                                                     phi_max=0.3))
    rng = np.random.default_rng(41)
    step = 2e-3 * mech.grid_half_width()
    for pose in tc.usable_poses(study, rng, 40):
        rc, q = lib.ik(pose)
        assert rc == tc.OK
        assert tc.rel_err(q, mech.ik(pose)) <= tc.RTOL
        rc, j = lib.jacobian(pose)
        assert rc == tc.OK
        assert tc.rel_err(j, mech.jacobian_at(pose)) <= tc.RTOL
        w = rng.normal(size=3)
        rc, e = lib.efforts(pose, w)
        assert rc == tc.OK
        assert tc.rel_err(e, mech.forces_for_wrench(pose, w)) <= tc.RTOL
        guess = pose + np.concatenate([rng.normal(0, step, 2), rng.normal(0, 2e-3, 1)])
        rc, out = lib.fk(q, guess)
        ref, status = mech.track_pose(q, guess)
        assert rc == tc.OK
        assert status == 0
        assert tc.rel_err(out, pose) <= tc.RTOL
        assert tc.rel_err(out, ref) <= tc.RTOL
