"""ik_batch and fk_batch of every mechanism against their row-by-row definitions (ik and the
base class's loop over fk), which the uniqueness check relies on."""

from __future__ import annotations

import numpy as np
import pytest

from samm.mechanisms.base import MechanismBase
from samm.study import load_study

PRESETS = ["harris2010", "rrr3-demo", "prr3-demo", "haply-2diy", "serial2r-demo"]


def _poses(mech, n: int = 11) -> np.ndarray:
    """A grid of poses over the design's square (and orientations for a 3-DOF pose)."""
    cx, cy = mech.grid_center()
    h = mech.grid_half_width()
    g = np.linspace(-0.6, 0.6, n)
    pts = np.array([(cx + h * a, cy + h * b) for a in g for b in g])
    if len(mech.pose) == 2:
        return pts
    phis = np.radians([-10.0, 0.0, 20.0])
    return np.array([(x, y, p) for x, y in pts for p in phis])


@pytest.mark.parametrize("preset", PRESETS)
def test_ik_batch_is_ik_row_by_row(preset):
    mech = load_study(preset=preset).mechanism
    poses = _poses(mech)
    rows = np.array([np.asarray(mech.ik(p), dtype=np.float64) for p in poses])
    batch = mech.ik_batch(poses)
    assert batch.shape == (poses.shape[0], len(mech.actuators))
    np.testing.assert_array_equal(batch, rows)  # bit for bit, NaN where out of reach
    assert MechanismBase.ik_batch(mech, poses).tobytes() == rows.tobytes()


@pytest.mark.parametrize("preset", PRESETS)
def test_fk_batch_is_fk_row_by_row(preset):
    mech = load_study(preset=preset).mechanism
    q = mech.ik_batch(_poses(mech))
    q = q[np.all(np.isfinite(q), axis=1)]
    assert q.shape[0] > 10
    poses, det, count = mech.fk_batch(q)
    ref_poses, ref_det, ref_count = MechanismBase.fk_batch(mech, q)
    np.testing.assert_array_equal(count, ref_count)
    k = ref_poses.shape[1]
    assert poses.shape[1] >= k
    assert np.all(np.isnan(poses[:, k:]))
    assert np.all(np.isnan(det[:, k:]))
    np.testing.assert_allclose(poses[:, :k], ref_poses, rtol=1e-12,
                               atol=1e-12 * mech.grid_half_width())
    np.testing.assert_allclose(det[:, :k], ref_det, rtol=1e-10, atol=0)
    assert count.max() >= 1


@pytest.mark.parametrize("preset", ["haply-2diy", "serial2r-demo"])
def test_fk_batch_refuses_values_that_are_not_finite(preset):
    mech = load_study(preset=preset).mechanism
    with pytest.raises(ValueError, match="finite"):
        mech.fk_batch(np.array([[0.1, 0.2], [np.nan, 0.3]]))
