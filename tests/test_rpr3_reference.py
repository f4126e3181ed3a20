"""The Numba kernels against the plain NumPy/SciPy reference (``_rpr3_reference``).

Forward kinematics: the same number of assembly modes and the same poses, on random designs and
random reachable poses kept away from singularities (|det J| > 0.05, where no root of the scan
is nearly double), and on random length triples that may or may not assemble. Tracking: the
kernel and ``scipy.optimize.root`` step by step along a smooth path.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from _designs import random_design
from samm.mechanisms.rpr3 import (
    TRACK_OK,
    Rpr3,
    Tracker,
    forward_kinematics,
    inverse_kinematics,
    manipulability,
    track,
)
from samm.mechanisms.rpr3 import _reference as ref
from samm.study import load_study

ATOL = 1e-8
MIN_ABS_DET = 0.05


def _angle_diff(a, b):
    return np.abs(np.remainder(np.asarray(a) - np.asarray(b) + np.pi, 2.0 * np.pi) - np.pi)


def _pose_distance(p, q):
    """Distance between every pose of p (n, 3) and of q (m, 3): position plus wrapped angle."""
    dxy = np.abs(p[:, None, :2] - q[None, :, :2]).max(-1)
    return dxy + _angle_diff(p[:, None, 2], q[None, :, 2])


def _assert_same_poses(kernel_poses, kernel_det, ref_poses, ref_det, context):
    assert len(kernel_poses) == len(ref_poses), (context, kernel_poses, ref_poses)
    if len(ref_poses) == 0:
        return
    # Both are sorted by phi, but a mode at phi = +-pi may sit at either end: match by distance.
    dist = _pose_distance(ref_poses, kernel_poses)
    order = np.argmin(dist, axis=1)
    assert len(set(order.tolist())) == len(order), (context, kernel_poses, ref_poses)
    k = kernel_poses[order]
    np.testing.assert_allclose(k[:, :2], ref_poses[:, :2], rtol=0, atol=ATOL, err_msg=context)
    np.testing.assert_allclose(_angle_diff(k[:, 2], ref_poses[:, 2]), 0.0, rtol=0, atol=ATOL,
                               err_msg=context)
    np.testing.assert_allclose(kernel_det[order], ref_det, rtol=1e-7, atol=1e-9, err_msg=context)


def _check_reference_output(mech, lengths, poses, det_j):
    assert poses.shape == (len(det_j), 3)
    assert len(poses) <= 6
    if len(poses):
        assert np.all(np.diff(poses[:, 2]) >= 0)
        assert np.all((poses[:, 2] > -math.pi) & (poses[:, 2] <= math.pi))
        rel = np.abs(inverse_kinematics(mech, poses) - lengths).max(-1) / np.max(lengths)
        assert rel.max() <= ref.FK_RESIDUAL
        np.testing.assert_allclose(det_j, manipulability(mech, poses))


def _reachable_poses(rng, mech, n):
    """n random poses of mech with |det J| > MIN_ABS_DET and no leg shorter than 0.5."""
    centre = (np.array(mech.base_p) + np.array(mech.base_q) + np.array(mech.base_r)) / 3.0
    out = []
    while len(out) < n:
        pose = np.array([*(centre + rng.uniform(-8, 8, 2)), rng.uniform(-np.pi, np.pi)])
        if (abs(manipulability(mech, pose)) > MIN_ABS_DET
                and inverse_kinematics(mech, pose).min() > 0.5):
            out.append(pose)
    return out


@pytest.mark.parametrize("seed", range(4))
def test_fk_matches_reference_on_reachable_poses(seed):
    rng = np.random.default_rng(31000 + seed)
    cases = 0
    for _ in range(6):
        mech = random_design(rng)
        for pose in _reachable_poses(rng, mech, 5):
            d = inverse_kinematics(mech, pose)
            sol = forward_kinematics(mech, d)
            poses, det_j = ref.fk_reference(mech, d)
            _check_reference_output(mech, d, poses, det_j)
            # Compare only where no mode is near a singularity (a nearly double root).
            if np.all(np.abs(det_j) > MIN_ABS_DET) and np.all(np.abs(sol.det_j) > MIN_ABS_DET):
                _assert_same_poses(sol.poses, sol.det_j, poses, det_j, (mech, d.tolist()))
                cases += 1
            # Either way, the pose that made the lengths is among both sets of solutions.
            assert _pose_distance(pose[None], poses).min() < 1e-7
            assert _pose_distance(pose[None], sol.poses).min() < 1e-7
    assert cases >= 15


def test_fk_matches_reference_on_harris2010():
    mech = load_study(preset="harris2010").mechanism
    rng = np.random.default_rng(2010)
    poses_in = _reachable_poses(rng, mech, 40)
    for pose in poses_in:
        d = inverse_kinematics(mech, pose)
        sol = forward_kinematics(mech, d)
        poses, det_j = ref.fk_reference(mech, d)
        _check_reference_output(mech, d, poses, det_j)
        assert _pose_distance(pose[None], poses).min() < 1e-7
        if np.all(np.abs(det_j) > MIN_ABS_DET) and np.all(np.abs(sol.det_j) > MIN_ABS_DET):
            _assert_same_poses(sol.poses, sol.det_j, poses, det_j, d.tolist())


@pytest.mark.parametrize("seed", range(2))
def test_fk_matches_reference_on_random_lengths(seed):
    """Random triples, most of which cannot be assembled or have few modes."""
    rng = np.random.default_rng(32000 + seed)
    assembled = 0
    for _ in range(5):
        mech = random_design(rng)
        spread = np.linalg.norm(np.subtract(mech.base_q, mech.base_r)) + mech.h1 + mech.h2
        for _ in range(8):
            d = rng.uniform(0.5, spread, 3)
            sol = forward_kinematics(mech, d)
            poses, det_j = ref.fk_reference(mech, d)
            _check_reference_output(mech, d, poses, det_j)
            if np.all(np.abs(det_j) > MIN_ABS_DET) and np.all(np.abs(sol.det_j) > MIN_ABS_DET):
                _assert_same_poses(sol.poses, sol.det_j, poses, det_j, (mech, d.tolist()))
                assembled += len(poses) > 0
            else:
                # Near a singularity the counts may differ, but every well-conditioned mode of
                # one must be a mode of the other.
                for a, b in ((poses[np.abs(det_j) > MIN_ABS_DET], sol.poses),
                             (sol.poses[np.abs(sol.det_j) > MIN_ABS_DET], poses)):
                    if len(a):
                        assert len(b)
                        assert _pose_distance(a, b).min(1).max() < ATOL
    assert assembled >= 3


def test_fk_reference_phi_near_pi():
    mech = Rpr3(base_q=(10.0, 0.0), base_r=(5.0, 8.0))
    for phi in (math.pi, -math.pi, math.nextafter(math.pi, 0.0)):
        pose = np.array([7.0, 3.0, phi])
        d = inverse_kinematics(mech, pose)
        poses, det_j = ref.fk_reference(mech, d)
        _check_reference_output(mech, d, poses, det_j)
        assert _pose_distance(pose[None], poses).min() < 1e-9
        sol = forward_kinematics(mech, d)
        _assert_same_poses(sol.poses, sol.det_j, poses, det_j, phi)


def test_fk_reference_rejects_bad_input_and_continuum():
    mech = Rpr3(base_q=(10.0, 0.0), base_r=(5.0, 8.0))
    with pytest.raises(ValueError, match="shape"):
        ref.fk_reference(mech, [1.0, 2.0])
    with pytest.raises(ValueError, match="positive"):
        ref.fk_reference(mech, [1.0, -2.0, 3.0])
    # Base congruent to the plate, equal legs: the plate translates on a circle at phi = 0.
    congruent = Rpr3(base_q=(2.0, 0.0), base_r=(1.0, math.sqrt(3.0)))
    with pytest.raises(ValueError, match="continuum"):
        ref.fk_reference(congruent, [5.0, 5.0, 5.0])


def _smooth_path(mech, n):
    """A smooth closed path of poses, well inside the workspace of TRACK_DESIGN."""
    t = np.linspace(0.0, 2.0 * np.pi, n)
    poses = np.column_stack([
        4.4 + 2.0 * np.cos(t),
        4.0 + 1.2 * np.sin(2.0 * t),
        1.2 + 0.5 * np.sin(3.0 * t),
    ])
    return poses, inverse_kinematics(mech, poses)


# A thesis-grid design (the thesis's plate and legs), fixed here so that the path below stays
# valid whatever the presets become.
TRACK_DESIGN = Rpr3(base_q=(8.8, 0.0), base_r=(4.4, 8.8))


def test_track_matches_track_reference_along_a_path():
    mech = TRACK_DESIGN
    poses, lengths = _smooth_path(mech, 200)
    assert np.abs(manipulability(mech, poses)).min() > 0.1
    tracker = Tracker(mech, poses[0])
    prev = poses[0].copy()
    for k in range(1, len(poses)):
        d = np.ascontiguousarray(lengths[k])
        assert tracker.update(d) == TRACK_OK
        one, status = track(mech, d, prev)
        assert status == TRACK_OK
        mine, ok = ref.track_reference(mech, d, prev)
        assert ok
        np.testing.assert_allclose(tracker.pose, mine, rtol=0, atol=1e-9)
        np.testing.assert_allclose(one, mine, rtol=0, atol=1e-9)
        np.testing.assert_allclose(mine, poses[k], rtol=0, atol=1e-9)
        prev = mine


def test_track_reference_reports_failure():
    mech = Rpr3(base_q=(10.0, 0.0), base_r=(5.0, 8.0))
    prev = np.array([5.0, 3.0, 0.6])
    # Lengths that cannot be assembled: no convergence, previous pose returned.
    pose, ok = ref.track_reference(mech, [3.0, 3.0, 9.0], prev)
    assert not ok
    np.testing.assert_array_equal(pose, prev)
    # Started next to another mode of the same lengths: converges to that mode.
    d = inverse_kinematics(mech, prev)
    poses, _ = ref.fk_reference(mech, d)
    other = poses[_pose_distance(prev[None], poses)[0] > 1e-3][0]
    pose, ok = ref.track_reference(mech, d, other + np.array([1e-3, -1e-3, 1e-3]))
    assert ok
    np.testing.assert_allclose(pose, other, atol=1e-9)


def _two_modes_one_phi():
    """A design and lengths with two regular modes at the same phi (the three handle circles'
    centres collinear there, so the two linear equations are parallel), and those two poses."""
    from scipy import optimize

    mech = Rpr3(base_q=(3.0, 0.0), base_r=(1.0, 2.0), h1=3.0, h2=3.0)

    def collinear(phi):
        v1, v2, v3 = ref._virtual_bases(mech, phi)
        return float(ref._cross(v3 - v1, v3 - v2))

    phi = optimize.brentq(collinear, 0.1, 0.3, xtol=1e-16)
    v1, _, v3 = ref._virtual_bases(mech, phi)
    r = np.array(mech.base_r)
    t = (v3 - v1) / np.linalg.norm(v3 - v1)
    n = np.array([-t[1], t[0]])
    base = v1 + r + 2.0 * t
    pa = np.array([*(base + 3.0 * n), phi])
    pb = np.array([*(base - 3.0 * n), phi])
    return mech, inverse_kinematics(mech, pa), pa, pb


@pytest.mark.parametrize("solver", ["reference", "kernel"])
def test_fk_finds_two_modes_sharing_phi(solver):
    mech, d, pa, pb = _two_modes_one_phi()
    assert np.abs(inverse_kinematics(mech, pb) - d).max() < 1e-12
    assert min(abs(manipulability(mech, pa)), abs(manipulability(mech, pb))) > 0.1
    if solver == "reference":
        poses, det_j = ref.fk_reference(mech, d)
        _check_reference_output(mech, d, poses, det_j)
    else:
        poses = forward_kinematics(mech, d).poses
    assert len(poses) == 4
    assert _pose_distance(np.array([pa, pb]), poses).min(1).max() < 1e-9


# |Q - P| = h2: at phi = 0 joint B sits over Q exactly when A sits over P, so the first linear
# equation vanishes (d1 = d2) and two regular modes (det J 0.074 and -0.072) share phi = 0.
_VOID_ROW = Rpr3(base_q=(3.0, 0.0), base_r=(1.0, 2.0), h1=3.0, h2=3.0)
_VOID_ROW_POSE = np.array([-2.5, 1.0, 0.0])


def test_fk_reference_finds_modes_where_a_linear_equation_vanishes():
    d = inverse_kinematics(_VOID_ROW, _VOID_ROW_POSE)
    poses, det_j = ref.fk_reference(_VOID_ROW, d)
    _check_reference_output(_VOID_ROW, d, poses, det_j)
    assert len(poses) == 4
    assert np.sum(np.abs(poses[:, 2]) < 1e-12) == 2
    assert _pose_distance(_VOID_ROW_POSE[None], poses).min() < 1e-9


def test_fk_kernel_finds_modes_where_a_linear_equation_vanishes():
    d = inverse_kinematics(_VOID_ROW, _VOID_ROW_POSE)
    sol = forward_kinematics(_VOID_ROW, d)
    assert len(sol) == 4
    assert _pose_distance(_VOID_ROW_POSE[None], sol.poses).min() < 1e-9


def test_fk_kernel_reports_the_continuum_of_a_congruent_design():
    congruent = Rpr3(base_q=(2.0, 0.0), base_r=(1.0, math.sqrt(3.0)))
    with pytest.raises(ValueError, match="continuum"):
        forward_kinematics(congruent, [5.0, 5.0, 5.0])
