"""The 3-RRR in general geometry (issue 31): base joints, plate joints and per-leg lengths.

Oracles: the symmetric form against the general form with the expanded numbers (bit for bit:
the packed parameters and the maps); the NumPy references (the hanging-plate FK by another
elimination, the pointwise maps and layers) on random general designs; IK∘FK round trips;
finite differences of the inverse kinematics against J^-1; the published 3-RPR forward
kinematics examples mapped onto the 3-RRR (the elbows at the 3-RPR's base joints); pickling,
unit conversion, the placement space through ``samm optimize`` and a tiny NSGA-II run.
"""

from __future__ import annotations

import dataclasses
import json
import math
import pickle

import numpy as np
import pytest

from samm.errors import ConfigError
from samm.maps import _phi_range_map_reference, phi_range_map
from samm.mechanisms import mechanism_from_table
from samm.mechanisms.rpr3 import Rpr3
from samm.mechanisms.rpr3 import forward_kinematics as rpr3_fk
from samm.mechanisms.rrr3 import (
    Rrr3,
    _forward_kinematics_reference,
    forward_kinematics,
    inverse_kinematics,
    solution_modes,
)

SYM = Rrr3(base_radius=1.0, plate_radius=0.3, l1=0.6, l2=0.6)


def _expanded(mech, **changes):
    """The general form of a symmetric design, its expanded numbers given explicitly."""
    kw = {"base_joints": [list(p) for p in mech.base_xy],
          "plate_joints": [list(p) for p in mech.plate_xy], "l1": mech.l1, "l2": mech.l2,
          "working_mode": mech.working_mode, "assembly_mode": mech.assembly_mode,
          "min_transmission": mech.min_transmission}
    kw.update(changes)
    return Rrr3(**kw)


def random_design(rng, mode="+++", assembly=None):
    """A random general 3-RRR: base joints about a triangle, a random (not flat) plate
    triangle about the handle, per-leg lengths; the assembly mode of the pose (0, 0, 0)
    when it is reachable."""
    while True:
        base = np.array([[-1.0, -0.6], [1.0, -0.6], [0.0, 1.1]]) + rng.uniform(-0.3, 0.3, (3, 2))
        plate = np.array([[-0.25, -0.15], [0.25, -0.15], [0.0, 0.3]]) \
            + rng.uniform(-0.08, 0.08, (3, 2))
        l1 = rng.uniform(0.5, 0.8, 3)
        l2 = rng.uniform(0.5, 0.8, 3)
        mech = Rrr3(base_joints=base.tolist(), plate_joints=plate.tolist(), l1=l1.tolist(),
                    l2=l2.tolist(), working_mode=mode, min_transmission=0.05)
        q = inverse_kinematics(mech, [0.0, 0.0, 0.0])
        if not np.all(np.isfinite(q)):
            continue
        if assembly is None:
            assembly = solution_modes(mech, q, [0.0, 0.0, 0.0])["assembly_mode"]
        return dataclasses.replace(mech, assembly_mode=assembly)


# -- the two forms ---------------------------------------------------------------------------
def test_symmetric_call_is_the_symmetric_form_and_both_are_rrr3():
    general = _expanded(SYM)
    assert isinstance(SYM, Rrr3)
    assert isinstance(general, Rrr3)
    assert type(general) is Rrr3
    assert type(SYM) is not Rrr3
    assert [v.name for v in type(SYM).variables] == ["base_radius", "plate_radius", "l1", "l2"]
    assert [v.name for v in type(general).variables] == [
        "a1_x", "a1_y", "a2_x", "a2_y", "a3_x", "a3_y", "c1_x", "c1_y", "c2_x", "c2_y",
        "c3_x", "c3_y", "l1", "l2"]
    assert SYM.to_table() == {"type": "rrr3", "base_radius": 1.0, "plate_radius": 0.3,
                              "l1": 0.6, "l2": 0.6, "working_mode": "+++",
                              "assembly_mode": "-", "min_transmission": 0.1}
    assert type(SYM).spaces == ()
    assert [s.name for s in Rrr3.spaces] == ["placement"]
    assert SYM.describe("m") == "R_b=1, R_p=0.3, l=(0.6, 0.6) m, modes +++/-"


def test_the_two_forms_never_disagree_bit_for_bit():
    """The symmetric keys expand to the general layout exactly, in the constructor and in
    pack (the design variables' links), and the maps of both are the same bits."""
    for rb, rp, l1, l2 in [(1.0, 0.3, 0.6, 0.6), (6.0, 1.1547005383792515, 4.0, 3.0),
                           (0.7, 0.23, 0.45, 0.8)]:
        sym = Rrr3(base_radius=rb, plate_radius=rp, l1=l1, l2=l2)
        general = _expanded(sym)
        assert sym.params.tobytes() == general.params.tobytes()
        # mixed input (the shortcut with the general key) and both keys agreeing
        mixed = Rrr3(base_radius=rb, plate_joints=general.to_table()["plate_joints"], l1=l1,
                     l2=[l2, l2, l2])
        assert mixed.params.tobytes() == sym.params.tobytes()
        both = Rrr3(base_radius=rb, base_joints=general.to_table()["base_joints"],
                    plate_radius=rp, l1=l1, l2=l2)
        assert both.params.tobytes() == sym.params.tobytes()
    values = np.array([[1.0, 0.3, 0.6, 0.6], [6.0, 1.1547005383792515, 4.0, 3.0],
                       [0.7, 0.23, 0.45, 0.8]])
    packed = type(SYM).pack(SYM, ["base_radius", "plate_radius", "l1", "l2"], values)
    for row, v in zip(packed, values, strict=True):
        built = Rrr3(base_radius=v[0], plate_radius=v[1], l1=v[2], l2=v[3])
        assert row.tobytes() == built.params.tobytes()
    general = _expanded(SYM)
    kw = {"step": 0.05, "phi_min": -0.2, "phi_max": 0.2, "phi_step": 0.1, "threshold": 0.01}
    layers = ("conditioning", "force", "torque")
    a = phi_range_map(SYM, layers=layers, **kw)
    b = phi_range_map(general, layers=layers, **kw)
    assert np.count_nonzero(a.values) > 20
    assert a.values.tobytes() == b.values.tobytes()
    for name in layers:
        assert a.layers[name].tobytes() == b.layers[name].tobytes(), name


def test_pickle_replace_and_table_round_trips():
    general = random_design(np.random.default_rng(3))
    for m in (SYM, general):
        assert pickle.loads(pickle.dumps(m)) == m
        assert type(pickle.loads(pickle.dumps(m))) is type(m)
        again = mechanism_from_table(m.to_table())
        assert type(again) is type(m)
        assert again == m
        assert again.params.tobytes() == m.params.tobytes()
    assert type(dataclasses.replace(SYM, l1=0.7)) is type(SYM)
    per_leg = dataclasses.replace(SYM, l1=[0.6, 0.7, 0.65])
    assert type(per_leg) is Rrr3
    assert per_leg.l1_legs == (0.6, 0.7, 0.65)
    assert per_leg.to_table()["l1"] == [0.6, 0.7, 0.65]
    values = per_leg.variable_values()
    assert math.isnan(values["l1"])
    assert values["l2"] == 0.6
    assert _expanded(SYM).to_table()["l1"] == 0.6  # three equal legs: one number
    table = general.with_variables({"a2_x": 1.5, "l2": 0.7})
    moved = mechanism_from_table(table)
    assert moved.base_xy[1][0] == 1.5
    assert moved.l2_legs == (0.7, 0.7, 0.7)


@pytest.mark.parametrize(("changes", "key", "match"), [
    ({"plate_joints": [[0, 0], [1, 0], [2, 0]]}, "plate_joints", "collinear"),
    ({"base_joints": [[0, 0], [1, 0]]}, "base_joints", "three points"),
    ({"base_joints": [[0, 0, 0], [1, 0, 0], [0, 1, 0]]}, "base_joints", "three points"),
    ({"l1": [0.6, -0.1, 0.6]}, "l1", "positive"),
    ({"l2": [0.6, 0.6]}, "l2", "three"),
    ({"base_radius": 2.0}, "base_joints", "disagrees with base_radius"),
])
def test_bad_input_names_the_key_and_value(changes, key, match):
    kw = {"base_joints": [list(p) for p in SYM.base_xy], "plate_joints": [[-0.2, -0.1],
          [0.2, -0.1], [0.0, 0.25]], "l1": 0.6, "l2": 0.6}
    kw.update(changes)
    with pytest.raises(ConfigError, match=match) as err:
        Rrr3(**kw)
    assert err.value.key == key


def test_missing_keys_and_invalid_packed_designs():
    with pytest.raises(ConfigError, match="is required") as err:
        Rrr3(plate_radius=0.3, l1=0.6, l2=0.6)
    assert err.value.key == "base_joints"
    with pytest.raises(ConfigError, match="is required") as err:
        Rrr3(base_radius=1.0, plate_radius=0.3, l2=0.6)
    assert err.value.key == "l1"
    # pack's invalid rows: a flat plate, a length not positive (then from_table names them)
    rows = Rrr3.pack(_expanded(SYM), ["c3_y", "l1"],
                     np.array([[-0.15, 0.6], [0.3, -1.0], [0.3, 0.6]]))
    assert Rrr3.invalid(rows).tolist() == [True, True, False]
    sym = type(SYM)
    rows = sym.pack(SYM, ["base_radius", "plate_radius"],
                    np.array([[-1.0, 0.3], [1.0, 0.0], [1.0, 0.3]]))
    assert sym.invalid(rows).tolist() == [True, True, False]


# -- kinematics against the references ----------------------------------------------------
@pytest.mark.parametrize("seed", range(4))
def test_general_forward_kinematics_matches_the_numpy_reference(seed):
    rng = np.random.default_rng(100 + seed)
    mech = random_design(rng)
    compared = 0
    for i in range(40):
        pose = np.array([rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(-0.8, 0.8)])
        q = inverse_kinematics(mech, pose, ("+++", "-+-", "+-+", "--+")[i % 4])
        if not np.all(np.isfinite(q)):
            continue
        got = forward_kinematics(mech, q).poses
        ref = _forward_kinematics_reference(mech, q)
        assert got.shape == ref.shape, (seed, q)
        np.testing.assert_allclose(got, ref, atol=1e-9, rtol=0)
        assert np.any(np.all(np.abs(got - pose) < 1e-9, axis=1))  # IK∘FK: the pose found
        assert np.all(np.diff(got[:, 2]) >= 0)
        assert np.all(np.abs(got[:, 2]) <= math.pi)
        # every pose closes every leg
        for p in got:
            qq = inverse_kinematics(mech, p, solution_modes(mech, q, p)["working_mode"])
            np.testing.assert_allclose(np.angle(np.exp(1j * (qq - q))), 0.0, atol=1e-8)
        compared += 1
    assert compared >= 15


@pytest.mark.parametrize("seed", range(3))
def test_general_jacobian_tracking_and_statics(seed):
    rng = np.random.default_rng(200 + seed)
    mech = random_design(rng)
    pose = np.array([0.02, -0.03, 0.1])
    q = mech.ik(pose)
    j = mech.jacobian_at(pose)
    h = 1e-6
    fd = np.column_stack([(mech.ik(pose + h * e) - mech.ik(pose - h * e)) / (2 * h)
                          for e in np.eye(3)])  # dq/dx = J^-1
    np.testing.assert_allclose(fd @ j, np.eye(3), atol=1e-6)
    # tracking from a nearby pose (the plate's angle is turned by delta inside)
    out, status = mech.track_pose(q, pose + np.array([0.01, -0.01, 0.02]))
    assert status == 0
    np.testing.assert_allclose(out, pose, atol=1e-10)
    w = np.array([0.3, -0.7, 0.05])
    tau = mech.forces_for_wrench(pose, w)
    np.testing.assert_allclose(mech.wrench_from_forces(pose, tau), w, rtol=1e-9, atol=1e-12)
    # virtual work: tau . dq = w . dx along every direction of dx
    for e in np.eye(3):
        dq = fd @ e
        assert tau @ dq == pytest.approx(w @ e, rel=1e-6, abs=1e-9)


@pytest.mark.parametrize("seed", range(3))
def test_general_maps_match_the_numpy_reference(seed):
    mech = random_design(np.random.default_rng(300 + seed))
    half = mech.grid_half_width()
    assert half > 0
    kw = {"step": half / 12, "phi_min": -0.2, "phi_max": 0.2, "phi_step": 0.2,
          "threshold": 0.002}
    layers = ("conditioning", "force", "torque")
    got = phi_range_map(mech, layers=layers, **kw)
    ref = _phi_range_map_reference(mech, layers=layers, **kw)
    assert np.array_equal(got.values != 0, ref.values != 0)
    assert np.count_nonzero(got.values) > 5
    np.testing.assert_allclose(got.values, ref.values, rtol=1e-9, atol=0)
    for name in layers:
        np.testing.assert_allclose(got.layers[name], ref.layers[name], rtol=1e-8, atol=0)
    # the grid covers every usable pose: a dense scan of poses outside the square is unusable
    rng = np.random.default_rng(seed)
    pts = rng.uniform(-3 * half, 3 * half, (4000, 2))
    out = np.max(np.abs(pts), axis=1) > half
    poses = np.column_stack([pts[out], rng.uniform(-0.2, 0.2, out.sum())])
    ok, _ = mech.reachable_manipulability(poses)
    assert not ok.any()


# -- the published anchor ------------------------------------------------------------------
def _rrr3_of_rpr3(bases, plate, lengths, q, l1):
    """The 3-RRR whose held motors leave the 3-RPR of base joints ``bases``, plate joints
    ``plate`` (plate frame) and legs ``lengths``: elbows at the 3-RPR's base joints, motor
    axes A_i = B_i - l1 u(q_i), distal links l2_i = the legs."""
    b = np.asarray(bases, dtype=np.float64)
    a = b - l1 * np.column_stack([np.cos(q), np.sin(q)])
    return Rrr3(base_joints=a.tolist(), plate_joints=plate, l1=l1, l2=list(lengths))


def _same_pose_sets(got, want, tol):
    assert len(got) == len(want), (got, want)
    for p in want:
        assert np.min(np.max(np.abs(got - p), axis=1)) < tol, (p, got)


def test_published_example_merlet_alias_through_the_3rrr():
    """J.-P. Merlet, ALIAS library documentation, "Example 2" (2012): a planar 3-RPR with base
    joints (0,0), (10,0), (3,10), platform joints (0,0), (4,0), (2,2) in the platform frame and
    squared leg lengths 50, 26, 25. Published solutions for (x, y, theta) of platform joint B1:
    (5, 5, 0) and (3.369707132, 6.216516219, -0.8067834380).

    Mapping onto the 3-RRR: its elbows at the 3-RPR's base joints (motor axes one proximal
    length l1 = 3 away, A_i = B_i - l1 u(q_i) for the chosen motor angles q_i), its distal
    links the legs (l2_i = sqrt(50), sqrt(26), 5), its plate joints the platform's, the
    handle at platform joint B1 (the plate frame's origin). With the motors held at q the
    3-RRR's forward kinematics is the 3-RPR's: every published pose, and the 3-RPR's own
    solution set, mode count included."""
    lengths = np.sqrt([50.0, 26.0, 25.0])
    rpr = Rpr3(base_q=(10.0, 0.0), base_r=(3.0, 10.0), h2=4.0, h1=2 * math.sqrt(2),
               beta=math.pi / 4, e=0.0, alpha=0.0, d_min=1.0, d_max=20.0)
    want = rpr3_fk(rpr, lengths).poses
    published = np.array([[5.0, 5.0, 0.0], [3.369707132, 6.216516219, -0.8067834380]])
    for q in ([0.3, 1.9, -2.0], [-1.0, 2.5, 0.7]):
        mech = _rrr3_of_rpr3([[0, 0], [10, 0], [3, 10]], [[0, 0], [4, 0], [2, 2]], lengths,
                             np.array(q), 3.0)
        sol = mech.fk(q)
        _same_pose_sets(sol.poses, want, 1e-9)
        for p in published:
            assert np.min(np.max(np.abs(sol.poses - p), axis=1)) < 5e-9, (p, sol.poses)
    # the same plate turned in its own frame (delta != 0): the poses' angles turn by -delta
    turn = 0.4
    rot = np.array([[math.cos(turn), -math.sin(turn)], [math.sin(turn), math.cos(turn)]])
    plate = (np.array([[0, 0], [4, 0], [2, 2]], float) @ rot.T).tolist()
    mech = _rrr3_of_rpr3([[0, 0], [10, 0], [3, 10]], plate, lengths, np.array([0.3, 1.9, -2.0]),
                         3.0)
    got = mech.fk([0.3, 1.9, -2.0]).poses
    shifted = want.copy()
    shifted[:, 2] = np.angle(np.exp(1j * (want[:, 2] - turn)))
    shifted = shifted[np.argsort(shifted[:, 2])]
    np.testing.assert_allclose(got, shifted, atol=1e-9)


def test_innocenti_parenti_castelli_six_solutions_through_the_3rrr():
    """The 3-RPR of Innocenti & Parenti-Castelli (bases (0, 0), (15.91, 0), (0, 10); plate
    sides 17.04, 20.84, 16.54; leg lengths 14.98, 15.38, 12), as used by Zein, Wenger &
    Chablat (MMT 2008), has six real assembly modes (quoted as tests/test_aspects.py quotes
    them: from memory, the papers not checked in this session).

    Mapping onto the 3-RRR: elbows at the 3-RPR's base joints (A_i = B_i - l1 u(q_i), l1 = 5),
    distal links l2_i = the legs, plate joints (0, 0), (17.04, 0), 20.84 u(beta) (beta the
    plate's angle at its first joint, the handle there): the six poses of the 3-RPR, no
    other, with six distinct (assembly, working) mode labels of the 3-RRR."""
    ab, ac, bc = 17.04, 20.84, 16.54
    beta = math.acos((ab * ab + ac * ac - bc * bc) / (2 * ab * ac))
    rpr = Rpr3(base_q=(15.91, 0.0), base_r=(0.0, 10.0), h2=ab, h1=ac, beta=beta, e=0.0,
               alpha=0.0, d_min=0.1, d_max=40.0)
    d = [14.98, 15.38, 12.0]
    want = rpr3_fk(rpr, d).poses
    assert len(want) == 6
    q = np.array([2.0, -0.4, 1.1])
    mech = _rrr3_of_rpr3([[0, 0], [15.91, 0], [0, 10]],
                         [[0, 0], [ab, 0], [ac * math.cos(beta), ac * math.sin(beta)]], d, q,
                         5.0)
    sol = mech.fk(q)
    _same_pose_sets(sol.poses, want, 1e-8)
    assert len(sol) == 6
    np.testing.assert_allclose(_forward_kinematics_reference(mech, q), sol.poses, atol=1e-8)


# -- studies: unit conversion, the placement space, NSGA-II ---------------------------------
GENERAL_STUDY = """
name = "rrr3-general"
unit = "in"

[mechanism]
type = "rrr3"
base_joints = [[0.0, 0.0], [8.0, 0.0], [4.0, 7.0]]
plate_joints = [[-1.0, -0.57735026919], [1.0, -0.57735026919], [0.0, 1.15470053838]]
l1 = [4.0, 4.0, 4.5]
l2 = 4.0
working_mode = "+++"
assembly_mode = "-"

[workspace]
h_step = 1.0
phi_min = -5.0
phi_max = 5.0
phi_step = 5.0
threshold = 0.1

[design]
space = "placement"
q_step = 6.0
r_step = 7.0

[selection]
candidates = "all"
objectives = ["area:max", "mean:max"]
"""


def test_unit_conversion_of_a_general_study(tmp_path):
    from samm.study import load_study

    path = tmp_path / "general.toml"
    path.write_text(GENERAL_STUDY)
    study = load_study(path)
    mm = study.to_unit("mm")
    m = mm.mechanism
    assert type(m) is Rrr3
    assert m.base_xy[1] == (203.2, 0.0)
    assert m.l1_legs == (101.6, 101.6, 114.3)
    assert m.plate_xy[0][0] == -25.4
    back = mm.to_unit("in").mechanism
    np.testing.assert_allclose(back.params, study.mechanism.params, rtol=1e-15)
    assert mm.design.options["q_step"] == pytest.approx(152.4)


def test_placement_space_and_optimize_cli(tmp_path, capsys):
    from samm.cli import main
    from samm.designs import design_space
    from samm.study import load_study

    path = tmp_path / "general.toml"
    path.write_text(GENERAL_STUDY)
    study = load_study(path)
    space = design_space(study)
    reach, h1, h2 = 8.5, 2.0, 2.0
    half = 2 * reach + h1
    n_q = len(np.arange(0.0, 2 * reach + h2 + 1e-9, 6.0))
    grid = -half + 7.0 * np.arange(math.floor(2 * half / 7.0 + 1e-9) + 1)
    rx, ry = np.meshgrid(grid, grid)
    n_r = int(np.count_nonzero(np.hypot(rx, ry) <= half + 1e-9))
    assert len(space) == n_q * n_r
    for k in (0, len(space) // 2, len(space) - 1):
        m = space.mechanism(k)
        assert m.base_xy[0] == (0.0, 0.0)
        assert m.base_xy[1][1] == 0.0
        assert math.hypot(*m.base_xy[2]) <= half + 1e-9
        assert m.plate_xy == study.mechanism.plate_xy
        assert m.l1_legs == (4.0, 4.0, 4.5)
    run = tmp_path / "run"
    assert main(["optimize", str(path), "--out", str(run), "--json"]) == 0
    summary = json.loads((run / "summary.json").read_text())
    assert summary["counts"]["designs"] == len(space)
    import pyarrow.parquet as pq

    cols = pq.read_table(run / "candidates.parquet").column_names
    assert cols[:6] == ["a1_x", "a1_y", "a2_x", "a2_y", "a3_x", "a3_y"]
    assert "l1" in cols
    assert "c1_x" in cols


def test_nsga2_over_the_general_variables(tmp_path):
    from samm.cli import main

    text = GENERAL_STUDY.replace('space = "placement"\nq_step = 6.0\nr_step = 7.0', """\
strategy = "nsga2"
population = 6
evaluations = 12
seed = 3

[design.bounds]
a2_x = [5.0, 10.0]
a3_x = [2.0, 6.0]
a3_y = [5.0, 9.0]
l2 = [3.5, 4.5]""")
    path = tmp_path / "nsga.toml"
    path.write_text(text)
    run = tmp_path / "run"
    assert main(["optimize", str(path), "--out", str(run), "--json"]) == 0
    import pyarrow.parquet as pq

    table = pq.read_table(run / "candidates.parquet")
    a2 = table.column("a2_x").to_numpy()
    assert len(a2) > 0
    assert np.all((a2 >= 5.0) & (a2 <= 10.0))
    assert np.all(table.column("l1").to_numpy() != table.column("l1").to_numpy())  # NaN


# -- the C export of a general design (the real C compiler) --------------------------------
def test_c_export_of_a_general_design_follows_samm(tmp_path):
    """A general design (the plate turned in its frame, delta != 0; legs of their own
    lengths; motor limits): the compiled C's IK, Jacobian, efforts and tracking FK against
    samm's to 1e-9, and its codes where samm refuses."""
    from test_ccode import LIMITS, OK, RTOL, UNREACHABLE, build, c_compiler, rel_err

    cc = c_compiler()
    if cc is None:
        pytest.skip("no C compiler (cc) found")
    rng = np.random.default_rng(41)
    mech = random_design(rng)
    turn = 0.6
    rot = np.array([[math.cos(turn), -math.sin(turn)], [math.sin(turn), math.cos(turn)]])
    plate = (np.array(mech.plate_xy) @ rot.T).tolist()
    mech = dataclasses.replace(mech, plate_joints=plate, q1_limits=(-3.0, 2.0))
    lib = build(cc, mech, tmp_path / "c")
    seen = set()
    checked = usable = 0
    for _ in range(400):
        pose = np.array([rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(-1, 1)])
        rc, q = lib.ik(pose)
        q_py = mech.ik(pose)
        if not np.all(np.isfinite(q_py)):
            assert rc == UNREACHABLE
            seen.add(rc)
            continue
        want = OK if np.all(mech.actuators_within_limits(q_py)) else LIMITS
        assert rc == want, (pose, rc, want)
        seen.add(rc)
        assert rel_err(np.angle(np.exp(1j * (q - q_py))) + q_py, q_py) <= RTOL
        guess = pose + np.r_[rng.normal(0, 0.01, 2), rng.normal(0, 2e-3)]
        frc, out = lib.fk(q_py, guess)
        ref, status = mech.track_pose(q_py, guess)
        if status == 0:
            assert frc == want
            assert rel_err(out, ref) <= RTOL
            if mech.reachable_manipulability(pose)[0]:  # usable: away from type 2
                assert rel_err(out, pose) <= 1e-8
                usable += 1
        try:
            j = mech.jacobian_at(pose)
        except Exception:
            continue
        jrc, jc = lib.jacobian(pose)
        assert jrc == OK
        assert rel_err(jc, j) <= RTOL
        w = rng.normal(size=3)
        erc, e = lib.efforts(pose, w)
        assert erc == OK
        assert rel_err(e, mech.forces_for_wrench(pose, w)) <= RTOL
        checked += 1
    assert seen == {OK, UNREACHABLE, LIMITS}
    assert checked > 50
    assert usable > 10


# -- outside the package: certify's conditions, buildability, parts ------------------------
def test_certify_conditions_of_a_general_design_follow_the_numpy_model():
    """The interval conditions (samm.certify.expressions.rrr3), evaluated at points: omega
    equals the NumPy model's, and every other condition holds exactly where the pose is
    usable (the workspace's sign of omega, the manipulability condition, is the caller's)."""
    from samm.certify.expressions import rrr3 as conditions

    mech = random_design(np.random.default_rng(11))
    q2 = float(mech.ik([0.0, 0.0, 0.0])[1])
    mech = dataclasses.replace(mech, q2_limits=(q2 - 0.3, q2 + 0.4))  # some poses beyond
    rng = np.random.default_rng(12)
    poses = np.column_stack([rng.uniform(-0.4, 0.4, (600, 2)), rng.uniform(-0.6, 0.6, 600)])
    ok, w = mech.reachable_manipulability(poses)
    assert 50 < ok.sum() < 590
    for pose, good, wi in zip(poses, ok, w, strict=True):
        conds = conditions(mech, tuple(pose), 1.0, 0.0)
        values = {c[0]: float(c[1]) for c in conds}
        holds = all((float(c[1]) > 0) if (len(c) > 2 and c[2]) else (float(c[1]) >= 0)
                    for c in conds if c[0] != "manipulability")  # the sign: the workspace's
        assert holds == bool(good), (pose, values)
        if good:
            assert values["manipulability"] == pytest.approx(wi, rel=1e-9)


def test_buildability_and_parts_of_a_general_design():
    from samm.designs.buildability import design_pivot_spacing, pose_clearance
    from samm.exports.parts import design_parts

    mech = Rrr3(base_joints=[[0, 0], [3, 0], [1, 2.5]],
                plate_joints=[[-0.4, -0.2], [0.5, -0.3], [0.1, 0.45]], l1=[1.5, 1.6, 1.7],
                l2=[1.4, 1.5, 1.45])
    pts = [np.array(p) for p in (*mech.base_xy, *mech.plate_xy)]
    want = min(min(np.hypot(*(pts[i] - pts[j])) for i in range(3) for j in range(i + 1, 3)),
               min(np.hypot(*(pts[i] - pts[j])) for i in range(3, 6) for j in range(i + 1, 6)))
    assert design_pivot_spacing(mech) == pytest.approx(want, rel=1e-12)
    pose = np.array([1.3, 0.9, 0.1])
    assert np.all(np.isfinite(mech.ik(pose)))
    assert np.isfinite(pose_clearance(mech, pose))
    d = mech.drawing(pose)
    sheet = {"unit": "in", "mechanism": mech.to_table(), "actuators": [],
             "base_joints": [{"name": n, "x": float(x), "y": float(y)}
                             for n, (x, y) in zip(("A1", "A2", "A3"), d.bases, strict=True)],
             "plate_joints": [{"name": f"C{i + 1}", "x": float(x), "y": float(y)}
                              for i, (x, y) in enumerate(mech.plate_xy)]}
    parts = design_parts(sheet, mech)
    lengths = sorted(round(p.length, 9) for p in parts if getattr(p, "length", None)
                     for _ in range(p.quantity))
    assert lengths == sorted([1.5, 1.6, 1.7, 1.4, 1.5, 1.45])


def test_base_points_feed_the_designers_base_constraints():
    """``Rrr3.base_points`` of packed general designs: the base-joint constraints of a search
    (min_base_spacing, max_base_span) against the pairwise distances of the motor axes."""
    import itertools

    from samm.optimizers import base_violations

    base = random_design(np.random.default_rng(5))
    names = ("a2_x", "a2_y", "a3_x", "a3_y")
    values = np.random.default_rng(6).uniform(-3, 3, size=(40, 4))
    params = Rrr3.pack(base, names, values)
    assert np.array_equal(Rrr3.base_points(params)[:, 0], np.tile(base.base_xy[0], (40, 1)))
    g = base_violations(Rrr3, params, {"min_base_spacing": 1.5, "max_base_span": 4.0})
    for i, v in enumerate(values):
        pts = [base.base_xy[0], (v[0], v[1]), (v[2], v[3])]
        d = [math.dist(a, b) for a, b in itertools.combinations(pts, 2)]
        assert g["min_base_spacing"][i] == pytest.approx(1.5 - min(d))
        assert g["max_base_span"][i] == pytest.approx(max(d) - 4.0)


def test_general_effort_matrices_batch_and_ik_batch_follow_the_pose_by_pose_values():
    mech = random_design(np.random.default_rng(21))
    rng = np.random.default_rng(22)
    poses = np.column_stack([rng.uniform(-0.4, 0.4, (80, 2)), rng.uniform(-0.5, 0.5, 80)])
    batch = mech.effort_matrices_at(poses)
    q = mech.ik_batch(poses)
    some = 0
    for pose, m, qi in zip(poses, batch, q, strict=True):
        np.testing.assert_array_equal(qi, mech.ik(pose))
        if np.all(np.isnan(m)):
            continue
        np.testing.assert_array_equal(m, mech.effort_matrix_at(pose))
        w = rng.normal(size=3)
        np.testing.assert_allclose(m @ w, mech.forces_for_wrench(pose, w), rtol=1e-12)
        some += 1
    assert some > 20
