"""3-RPR kinematics against independent oracles: finite differences, brute force, a published
forward-kinematics example, round trips and statics identities."""

from __future__ import annotations

import math

import numpy as np
import pytest

from _designs import random_design
from samm.errors import SingularPoseError
from samm.mechanisms.rpr3 import (
    TRACK_MODE_CHANGE,
    TRACK_NO_CONVERGENCE,
    TRACK_OK,
    Rpr3,
    Tracker,
    actuator_forces,
    forward_kinematics,
    forward_kinematics_batch,
    handle_wrench,
    inverse_kinematics,
    jacobian,
    manipulability,
    plate_joints,
    track,
    within_limits,
)
from samm.mechanisms.rpr3 import _kernels as K  # noqa: N812


def _random_poses(rng, n, center=(5.0, 4.0), spread=4.0):
    return np.column_stack([
        rng.uniform(center[0] - spread, center[0] + spread, n),
        rng.uniform(center[1] - spread, center[1] + spread, n),
        rng.uniform(-np.pi, np.pi, n),
    ])


def _angle_diff(a, b):
    return np.abs(np.angle(np.exp(1j * (np.asarray(a) - np.asarray(b)))))


# ---------------------------------------------------------------------------- inverse kinematics
def test_ik_matches_plate_geometry(mech):
    pose = np.array([4.0, 3.0, 0.4])
    a, b, c = plate_joints(mech, pose)
    np.testing.assert_allclose(np.linalg.norm(b - a), mech.h2)
    np.testing.assert_allclose(np.linalg.norm(c - a), mech.h1)
    ab, ac = b - a, c - a
    np.testing.assert_allclose(math.atan2(ab[1], ab[0]), 0.4)
    np.testing.assert_allclose(np.arccos(ab @ ac / (mech.h1 * mech.h2)), mech.beta)
    np.testing.assert_allclose(np.linalg.norm(pose[:2] - a), mech.e)
    d = inverse_kinematics(mech, pose)
    np.testing.assert_allclose(d, [np.linalg.norm(a), np.linalg.norm(b - (10, 0)),
                                   np.linalg.norm(c - (5, 8))])


def test_ik_vectorized_shapes_and_kernel_agree(mech, rng):
    poses = _random_poses(rng, 60).reshape(3, 4, 5, 3)
    d = inverse_kinematics(mech, poses)
    assert d.shape == (3, 4, 5, 3)
    flat = poses.reshape(-1, 3)
    out = np.empty_like(flat)
    K.ik_batch(mech.params, flat, out)
    np.testing.assert_allclose(out.reshape(d.shape), d, rtol=1e-14)
    with pytest.raises(ValueError, match=r"shape \(\.\.\., 3\)"):
        inverse_kinematics(mech, [1.0, 2.0])


def test_within_limits(mech):
    assert within_limits(mech, [3.0, 10.0, 5.0])
    assert not within_limits(mech, [2.99, 5.0, 5.0])
    np.testing.assert_array_equal(within_limits(mech, [[4, 4, 4], [4, 4, 11]]), [True, False])


# ---------------------------------------------------------------------------- Jacobian
@pytest.mark.parametrize("seed", range(5))
def test_jacobian_matches_central_differences_of_ik(seed):
    rng = np.random.default_rng(seed)
    mech = random_design(rng)
    for pose in _random_poses(rng, 20, center=(0, 0), spread=8):
        j = jacobian(mech, pose)
        h = 1e-6
        fd = np.empty((3, 3))
        for k in range(3):
            dp = np.zeros(3)
            dp[k] = h
            plus, minus = inverse_kinematics(mech, pose + dp), inverse_kinematics(mech, pose - dp)
            fd[:, k] = (plus - minus) / (2 * h)
        np.testing.assert_allclose(j, fd, atol=1e-7, rtol=1e-7)


def test_det_j_kernel_matches_numpy(rng):
    mech = random_design(rng)
    poses = _random_poses(rng, 500, center=(0, 0), spread=8)
    out = np.empty(len(poses))
    K.det_j_batch(mech.params, poses, out)
    np.testing.assert_allclose(out, manipulability(mech, poses), rtol=1e-10, atol=1e-13)


def test_det_j_does_not_depend_on_where_the_handle_sits(rng):
    base = random_design(rng)
    poses_a = _random_poses(rng, 50, center=(0, 0), spread=6)
    # The same plate poses (same A, phi) seen from another handle point.
    other = Rpr3(**{**base.__dict__, "e": 2.5, "alpha": 1.1} | {"base_p": base.base_p})
    phi = poses_a[:, 2]
    a = poses_a[:, :2] - base.e * np.column_stack([np.cos(phi + base.alpha),
                                                    np.sin(phi + base.alpha)])
    h_other = a + other.e * np.column_stack([np.cos(phi + other.alpha), np.sin(phi + other.alpha)])
    poses_b = np.column_stack([h_other, phi])
    np.testing.assert_allclose(inverse_kinematics(other, poses_b),
                               inverse_kinematics(base, poses_a), rtol=1e-12)
    np.testing.assert_allclose(manipulability(other, poses_b), manipulability(base, poses_a),
                               rtol=1e-9, atol=1e-12)


def test_singularity_when_leg_lines_meet_in_one_point():
    # Legs all pointing at the plate centroid H (e.g. base joints on rays through H): singular.
    mech = Rpr3(base_p=(0.0, 0.0), base_q=(0.0, 0.0), base_r=(0.0, 0.0), h1=2, h2=2,
                e=2 / math.sqrt(3))
    # H at (5, 5) with P = Q = R at the origin: all leg lines pass through the origin.
    assert abs(manipulability(mech, [5.0, 5.0, 0.3])) < 1e-12


# ---------------------------------------------------------------------------- statics
def test_statics_both_ways_and_virtual_work(mech, rng):
    pose = np.array([5.0, 3.0, 0.6])
    tau = rng.normal(size=3)
    wrench = handle_wrench(mech, pose, tau)
    np.testing.assert_allclose(actuator_forces(mech, pose, wrench), tau, rtol=1e-12)
    # Virtual work: tau . qdot == F . xdot for any small motion.
    xdot = rng.normal(size=3)
    np.testing.assert_allclose(tau @ (jacobian(mech, pose) @ xdot), wrench @ xdot)


def test_actuator_forces_at_singular_pose_is_a_clear_error():
    mech = Rpr3(base_p=(0.0, 0.0), base_q=(0.0, 0.0), base_r=(0.0, 0.0))
    with pytest.raises(SingularPoseError, match="singular"):
        actuator_forces(mech, [5.0, 5.0, 0.3], [1.0, 0.0, 0.0])


def test_statics_shape_errors(mech):
    with pytest.raises(ValueError, match="forces"):
        handle_wrench(mech, [5, 3, 0.6], [1, 2])
    with pytest.raises(ValueError, match="wrench"):
        actuator_forces(mech, [5, 3, 0.6], [1, 2, 3, 4])


# ---------------------------------------------------------------------------- forward kinematics
def test_published_example_merlet_alias():
    """J.-P. Merlet, ALIAS library documentation, "Example 2" (2012): a planar 3-RPR with base
    joints (0,0), (10,0), (3,10), platform joints (0,0), (4,0), (2,2) in the platform frame and
    squared leg lengths 50, 26, 25. Published solutions for (x, y, theta) of platform joint B1:
    (5, 5, 0) and (3.369707132, 6.216516219, -0.8067834380)."""
    mech = Rpr3(base_q=(10.0, 0.0), base_r=(3.0, 10.0), h2=4.0, h1=2 * math.sqrt(2),
                beta=math.pi / 4, e=0.0, alpha=0.0, d_min=1.0, d_max=20.0)
    sol = forward_kinematics(mech, np.sqrt([50.0, 26.0, 25.0]))
    published = np.array([[5.0, 5.0, 0.0], [3.369707132, 6.216516219, -0.8067834380]])
    for p in published:
        dist = np.abs(sol.poses - p).max(axis=1)
        assert dist.min() < 5e-9, (p, sol.poses)
    # Every solution we return satisfies the inverse kinematics.
    np.testing.assert_allclose(inverse_kinematics(mech, sol.poses) ** 2, [[50, 26, 25]] * len(sol),
                               rtol=1e-12)


def _brute_force_modes(mech, lengths, samples=200_000):
    """Count sign changes of the eliminated residual along phi: an oracle for the mode count."""
    d1, d2, d3 = lengths
    p = mech.params
    phi = np.linspace(-np.pi, np.pi, samples, endpoint=False)
    q = np.array(mech.base_q) - mech.base_p
    r = np.array(mech.base_r) - mech.base_p
    m1 = mech.h2 * np.column_stack([np.cos(phi), np.sin(phi)]) - q
    m2 = mech.h1 * np.column_stack([np.cos(phi + p[K.BETA]), np.sin(phi + p[K.BETA])]) - r
    r1 = 0.5 * (d2**2 - d1**2 - (m1**2).sum(1))
    r2 = 0.5 * (d3**2 - d1**2 - (m2**2).sum(1))
    det = m1[:, 0] * m2[:, 1] - m1[:, 1] * m2[:, 0]
    ax = (m2[:, 1] * r1 - m1[:, 1] * r2) / det
    ay = (-m2[:, 0] * r1 + m1[:, 0] * r2) / det
    g = np.hypot(ax, ay) - d1
    return int(np.count_nonzero(np.sign(g) != np.sign(np.roll(g, 1))))


def test_six_real_assembly_modes():
    # A general geometry with six real modes (sizes in the style of Gosselin & Sefrioui's
    # examples); the count is confirmed by a brute-force scan of the residual.
    mech = Rpr3(base_q=(15.91, 0.0), base_r=(0.0, 10.0), h2=17.04, h1=20.84, beta=0.882603,
                e=0.0, alpha=0.0, d_min=1.0, d_max=40.0)
    lengths = [14.98, 15.38, 12.0]
    sol = forward_kinematics(mech, lengths)
    assert len(sol) == 6 == _brute_force_modes(mech, lengths)
    np.testing.assert_allclose(inverse_kinematics(mech, sol.poses), [lengths] * 6, rtol=1e-10)
    assert np.all(np.diff(sol.poses[:, 2]) > 0)  # sorted by phi
    np.testing.assert_allclose(sol.det_j, manipulability(mech, sol.poses), rtol=1e-9)


@pytest.mark.parametrize("seed", range(8))
def test_mode_count_matches_brute_force_on_random_lengths(seed):
    rng = np.random.default_rng(100 + seed)
    mech = random_design(rng)
    for _ in range(5):
        lengths = rng.uniform(2, 15, 3)
        sol = forward_kinematics(mech, lengths)
        assert len(sol) == _brute_force_modes(mech, lengths, samples=50_000)


def test_unassemblable_lengths_give_empty_result(mech):
    sol = forward_kinematics(mech, [3.0, 3.0, 30.0])
    assert len(sol) == 0
    assert sol.poses.shape == (0, 3)
    assert sol.det_j.shape == (0,)


@pytest.mark.parametrize("phi", [math.pi, -math.pi, math.pi - 1e-12, -math.pi + 1e-9, 0.0])
def test_fk_at_plus_minus_180_degrees(phi):
    mech = Rpr3(base_q=(10.0, 0.0), base_r=(2.0, 9.0), beta=math.radians(80), h1=3.0, e=0.5,
                alpha=0.3)
    pose = np.array([5.0, 5.0, phi])
    assert abs(manipulability(mech, pose)) > 0.1
    sol = forward_kinematics(mech, inverse_kinematics(mech, pose))
    best = np.min(np.abs(sol.poses[:, :2] - pose[:2]).max(1) + _angle_diff(sol.poses[:, 2], phi))
    assert best < 1e-8
    assert np.all(sol.poses[:, 2] <= math.pi)
    assert np.all(sol.poses[:, 2] > -math.pi)


def test_fk_near_singular_poses(mech):
    # Walk across the singular curve along x (x = 5 is singular at y = 3, phi = 0 by symmetry):
    # FK still recovers the pose.
    hits = 0
    for x in np.linspace(4.99, 5.01, 81):
        pose = np.array([x, 3.0, 0.0])
        w = manipulability(mech, pose)
        if abs(w) > 1e-3:
            continue
        hits += 1
        sol = forward_kinematics(mech, inverse_kinematics(mech, pose))
        err = np.abs(sol.poses[:, :2] - pose[:2]).max(1) + _angle_diff(sol.poses[:, 2], 0.0)
        # Near a double root, accuracy is limited to sqrt(eps)-ish: still a verified solution.
        assert err.min() < 1e-5, (x, w, sol)
    assert hits > 0  # the walk did pass close to the singularity


def test_batch_layout(mech, rng):
    poses = _random_poses(rng, 50)
    b = forward_kinematics_batch(mech, inverse_kinematics(mech, poses))
    assert b.poses.shape == (50, 6, 3)
    assert b.det_j.shape == (50, 6)
    for i in range(50):
        n = b.count[i]
        assert np.all(np.isfinite(b.poses[i, :n]))
        assert np.all(np.isnan(b.poses[i, n:]))
        np.testing.assert_array_equal(b[i].poses, b.poses[i, :n])


def test_bad_lengths(mech):
    with pytest.raises(ValueError, match="positive"):
        forward_kinematics(mech, [1.0, -2.0, 3.0])
    with pytest.raises(ValueError, match="positive"):
        forward_kinematics(mech, [1.0, np.nan, 3.0])
    with pytest.raises(ValueError, match="shape"):
        forward_kinematics(mech, [[1.0, 2.0, 3.0]])


def test_architecture_singular_design_is_reported():
    # Base similar to the plate: the triangle PQR equals ABC, so with equal lengths the plate can
    # translate on a circle with every leg of the same length (a continuum of poses).
    mech = Rpr3(base_p=(0.0, 0.0), base_q=(2.0, 0.0), base_r=(1.0, math.sqrt(3.0)),
                e=0.0, alpha=0.0)
    with pytest.raises(ValueError, match="continuum"):
        forward_kinematics(mech, [4.0, 4.0, 4.0])


# ---------------------------------------------------------------------------- tracking
def _circle_path(n, center=(5.0, 4.0), radius=0.8):
    t = np.linspace(0, 2 * np.pi, n)
    return np.column_stack([center[0] + radius * np.cos(t), center[1] + radius * np.sin(t),
                            0.6 + 0.2 * np.sin(2 * t)])


def test_tracking_follows_a_continuous_path_without_switching_mode(mech):
    path = _circle_path(5000)
    w = manipulability(mech, path)
    assert np.all(np.abs(w) > 0.1)
    assert np.all(np.sign(w) == np.sign(w[0]))
    lengths = inverse_kinematics(mech, path)
    tracker = Tracker(mech, path[0])
    for i in range(1, len(path)):
        status = tracker.update(lengths[i])
        assert status == TRACK_OK, (i, Tracker.describe(status))
        np.testing.assert_allclose(tracker.pose, path[i], atol=1e-9)
    # The compiled loop gives the same poses.
    out = np.empty_like(path)
    status = np.empty(len(path), np.int64)
    done = K.track_path(mech.params, lengths, path[0], out, status, 20)
    assert done == len(path)
    np.testing.assert_allclose(out, path, atol=1e-9)


def test_tracking_stays_in_its_assembly_mode(mech):
    # Two modes share these lengths; starting from each, tracking keeps that one.
    lengths = np.array([6.0, 6.0, 6.0])
    sol = forward_kinematics(mech, lengths)
    assert len(sol) == 2
    for pose in sol.poses:
        start = pose + np.array([0.01, -0.01, 0.005])
        new, status = track(mech, lengths, start)
        assert status == TRACK_OK
        np.testing.assert_allclose(new, pose, atol=1e-9)


def test_tracking_failure_flags(mech):
    start = np.array([5.0, 3.0, 0.6])
    # Unreachable lengths: no convergence, the previous pose is kept.
    pose, status = track(mech, [3.0, 3.0, 30.0], start)
    assert status == TRACK_NO_CONVERGENCE
    np.testing.assert_array_equal(pose, start)
    # Just off the singular line x = 5 (y = 3, phi = 0), lengths from across it: Newton lands in
    # the other aspect, which is flagged, not returned.
    before = np.array([5.0 - 1e-3, 3.0, 0.0])
    across = np.array([5.1, 3.0, 0.0])
    assert manipulability(mech, before) * manipulability(mech, across) < 0
    tracker = Tracker(mech, before)
    assert tracker.update(inverse_kinematics(mech, across)) == TRACK_MODE_CHANGE
    np.testing.assert_array_equal(tracker.pose, before)
    assert "assembly mode changed" in Tracker.describe(TRACK_MODE_CHANGE)


def test_tracking_never_silently_crosses_a_singularity(mech):
    # The true path crosses det J = 0 at x = 5; the tracker must keep its aspect (or fail).
    xs = np.linspace(4.9, 5.1, 2001)
    path = np.column_stack([xs, np.full_like(xs, 3.0), np.zeros_like(xs)])
    sign0 = np.sign(manipulability(mech, path[0]))
    tracker = Tracker(mech, path[0])
    for p in path[1:]:
        status = tracker.update(inverse_kinematics(mech, p))
        if status == TRACK_OK:
            assert np.sign(manipulability(mech, tracker.pose)) == sign0
            np.testing.assert_allclose(inverse_kinematics(mech, tracker.pose),
                                       inverse_kinematics(mech, p), rtol=1e-9)


def test_tracker_accepts_lists_and_float32(mech):
    target = np.array([5.0, 3.1, 0.61])
    d = inverse_kinematics(mech, target)
    for lengths in (d.tolist(), d.astype(np.float32).astype(np.float64), d[::1]):
        tracker = Tracker(mech, [5.0, 3.0, 0.6])
        assert tracker.update(lengths) == TRACK_OK
        np.testing.assert_allclose(tracker.pose, target, atol=1e-6)
    tracker = Tracker(mech, [5.0, 3.0, 0.6])
    assert tracker.update(np.array([d[0], 0.0, d[1], 0.0, d[2]])[::2]) == TRACK_OK  # strided
