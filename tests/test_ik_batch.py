"""The 3-RRR's and 3-PRR's ``ik`` of a batch of poses: each pose's result as alone, bit for
bit (the design sheet's actuator ranges, and the report's datasheet, take them in one call)."""

from __future__ import annotations

import numpy as np
import pytest

from samm.exports.sheet import _ik_all
from samm.mechanisms.prr3 import Prr3
from samm.mechanisms.rrr3 import Rrr3

MECHS = [Rrr3(base_radius=1.0, plate_radius=0.3, l1=0.6, l2=0.6),
         Prr3(base_radius=1.0, plate_radius=0.3, l=1.0)]


@pytest.mark.parametrize("mech", MECHS, ids=lambda m: type(m).__name__)
def test_a_batch_of_poses_is_each_pose_alone(mech):
    rng = np.random.default_rng(5)
    # inside and far outside the reach: the unreachable ones NaN in both
    poses = np.column_stack([rng.uniform(-1.5, 1.5, 400), rng.uniform(-1.5, 1.5, 400),
                             rng.uniform(-3.0, 3.0, 400)])
    one_by_one = np.array([mech.ik(p) for p in poses])
    assert one_by_one.shape == (400, 3)
    assert np.isnan(one_by_one).any()
    assert np.isfinite(one_by_one).any()
    batch = mech.ik(poses)
    assert batch.shape == (400, 3)
    np.testing.assert_array_equal(batch, one_by_one)  # NaN where NaN, equal bits elsewhere
    np.testing.assert_array_equal(_ik_all(mech, poses), one_by_one)
    np.testing.assert_array_equal(mech.ik(poses.reshape(20, 20, 3)), batch.reshape(20, 20, 3))
    assert mech.ik(poses[0]).shape == (3,)


@pytest.mark.parametrize("mech", MECHS, ids=lambda m: type(m).__name__)
def test_a_pose_of_another_shape_is_refused(mech):
    with pytest.raises(ValueError, match="shape"):
        mech.ik(np.zeros(2))
