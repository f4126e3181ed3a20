"""Tracker safety (issue 13, item 1): its pose cannot be swapped for a wrong buffer, bad leg
lengths are flagged with a status, and an update stays allocation-free."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest

from samm.mechanisms.rpr3 import (
    TRACK_INVALID_LENGTHS,
    TRACK_OK,
    Rpr3,
    Tracker,
    inverse_kinematics,
    track,
)
from samm.mechanisms.rpr3 import _kernels as K  # noqa: N812

MECH = Rpr3(base_q=(10.0, 0.0), base_r=(5.0, 8.0))
START = np.array([5.0, 3.0, 0.6])
TARGET = np.array([5.0, 3.1, 0.61])


def test_pose_is_a_read_only_view_of_the_trackers_own_buffer():
    tr = Tracker(MECH, START)
    view = tr.pose
    assert view.dtype == np.float64
    assert view.shape == (3,)
    assert not view.flags.writeable
    with pytest.raises(ValueError, match="read-only"):
        tr.pose[0] = 1.0
    with pytest.raises(ValueError, match="read-only"):
        tr.pose[:] = [1.0, 2.0, 3.0]
    np.testing.assert_array_equal(tr.pose, START)
    # The view follows the tracker: it is the live pose, not a copy.
    assert tr.update(inverse_kinematics(MECH, TARGET)) == TRACK_OK
    np.testing.assert_allclose(view, TARGET, atol=1e-9)


@pytest.mark.parametrize("bad", [np.zeros(2), np.zeros(1), np.zeros(0), np.zeros(4),
                                 np.zeros((1, 3)), 5.0, [1.0, 2.0]])
def test_a_pose_of_the_wrong_shape_is_refused(bad):
    tr = Tracker(MECH, START)
    with pytest.raises(ValueError, match="pose must have shape"):
        tr.pose = bad
    np.testing.assert_array_equal(tr.pose, START)  # nothing written
    with pytest.raises(ValueError, match="pose must have shape"):
        Tracker(MECH, bad)
    # The buffer the kernel writes is still the tracker's own, three float64 long.
    assert tr.update(inverse_kinematics(MECH, TARGET)) == TRACK_OK
    np.testing.assert_allclose(tr.pose, TARGET, atol=1e-9)


@pytest.mark.parametrize("bad", [[np.nan, 3.0, 0.6], [5.0, np.inf, 0.6], [5.0, 3.0, -np.inf]])
def test_a_non_finite_pose_is_refused(bad):
    with pytest.raises(ValueError, match="pose must be finite"):
        Tracker(MECH, bad)
    tr = Tracker(MECH, START)
    with pytest.raises(ValueError, match="pose must be finite"):
        tr.pose = bad
    np.testing.assert_array_equal(tr.pose, START)


@pytest.mark.parametrize("dtype", [np.float32, np.float16, np.int64])
def test_a_pose_of_another_dtype_is_converted_and_updates_work(dtype):
    # Before: a float32 pose array made every update fail silently.
    tr = Tracker(MECH, [0.0, 0.0, 0.0])
    tr.pose = np.array([4, 3, 1], dtype=dtype) if dtype is np.int64 else START.astype(dtype)
    assert tr.pose.dtype == np.float64
    start = tr.pose.copy()
    target = start + np.array([0.0, 0.1, 0.01])
    assert tr.update(inverse_kinematics(MECH, target)) == TRACK_OK
    np.testing.assert_allclose(tr.pose, target, atol=1e-9)


@pytest.mark.parametrize("lengths", [
    [-1.0, 3.0, 4.0], [4.0, 0.0, 4.0], [4.0, 3.0, -0.0], [np.nan, 3.0, 4.0],
    [4.0, np.inf, 4.0], [4.0, 3.0, -np.inf], [np.nan, np.nan, np.nan]])
def test_invalid_lengths_are_flagged_and_keep_the_pose(lengths):
    d = np.array(lengths, dtype=np.float64)
    tr = Tracker(MECH, START)
    assert tr.update(d) == TRACK_INVALID_LENGTHS            # fast path
    assert tr.update(list(lengths)) == TRACK_INVALID_LENGTHS  # converted path
    np.testing.assert_array_equal(tr.pose, START)
    assert "invalid leg lengths" in Tracker.describe(TRACK_INVALID_LENGTHS)
    # The kernel itself refuses them (compiled callers get the same status) ...
    out = np.full(3, -7.0)
    assert K.track(MECH.params, d, START, out, 20) == TRACK_INVALID_LENGTHS
    np.testing.assert_array_equal(out, START)
    # ... as does samm.track, with a ValueError.
    with pytest.raises(ValueError, match="finite and positive"):
        track(MECH, d, START)
    # A valid update after a refused one works.
    assert tr.update(inverse_kinematics(MECH, TARGET)) == TRACK_OK
    np.testing.assert_allclose(tr.pose, TARGET, atol=1e-9)


def test_track_path_stops_at_invalid_lengths():
    poses = START + np.outer(np.linspace(0.0, 0.1, 6), [0.0, 1.0, 0.1])
    lengths = inverse_kinematics(MECH, poses)
    lengths[3, 1] = np.nan
    out = np.empty_like(poses)
    status = np.full(len(poses), -1, np.int64)
    done = K.track_path(MECH.params, lengths, START, out, status, 20)
    assert done == 3
    assert status[3] == TRACK_INVALID_LENGTHS
    np.testing.assert_allclose(out[:3], poses[:3], atol=1e-9)
    np.testing.assert_array_equal(out[3], out[2])


@pytest.mark.parametrize("lengths", [np.zeros(2), np.zeros(4), [1.0, 2.0]])
def test_lengths_of_the_wrong_size_are_refused(lengths):
    tr = Tracker(MECH, START)
    with pytest.raises(ValueError, match="lengths must hold 3 numbers"):
        tr.update(lengths)
    np.testing.assert_array_equal(tr.pose, START)


@pytest.mark.parametrize("bad", [0, -3, 2.5, True, "20", None])
def test_max_iter_is_validated(bad):
    with pytest.raises(ValueError, match="max_iter"):
        Tracker(MECH, START, max_iter=bad)
    tr = Tracker(MECH, START)
    with pytest.raises(ValueError, match="max_iter"):
        tr.max_iter = bad
    assert tr.max_iter == 20


def test_update_allocates_no_array():
    poses = START + np.outer(np.linspace(0.0, 0.2, 2001), [0.0, 1.0, 0.1])
    rows = [np.ascontiguousarray(r) for r in inverse_kinematics(MECH, poses)]
    tr = Tracker(MECH, START)
    assert tr.update(rows[0]) == TRACK_OK  # compile or load outside the measurement
    rest = rows[1:]
    tracemalloc.start()
    try:
        before, _ = tracemalloc.get_traced_memory()
        tracemalloc.reset_peak()
        for d in rest:
            tr.update(d)
        after, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    # 2000 updates: a per-call array of three float64 alone would add >= 24 bytes each, and
    # a conversion (np.ascontiguousarray of a list) ~ 120 bytes.
    assert after - before < 512
    assert peak - before < 512
    np.testing.assert_allclose(tr.pose, poses[-1], atol=1e-9)
    # The oracle: the converted (list) path does allocate and is seen by the same measurement.
    tracemalloc.start()
    try:
        as_list = [float(v) for v in rows[-1]]
        tracemalloc.reset_peak()
        before, _ = tracemalloc.get_traced_memory()
        tr.update(as_list)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak - before > 24
