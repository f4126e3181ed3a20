"""The statics' effort matrices from one Jacobian (``effort_matrix_at``) and, for the 3-RPR,
vectorized over poses (``effort_matrices_at``) against their definition: column k is the
mechanism's own ``forces_for_wrench(pose, e_k)``, NaN where that refuses the pose.

Equality is bit for bit (the values and the signs of zeros): the export's design sheet and
datasheet print these numbers, and the shortcut must not change a digit of them.
"""

from __future__ import annotations

import numpy as np
import pytest

from _tools import singular_pose
from samm.mechanisms import statics
from samm.mechanisms.rpr3 import Rpr3, plate_joints
from samm.study import load_study

PRESETS = ["harris2010", "haply-2diy", "rrr3-demo", "prr3-demo", "serial2r-demo"]


def reference(mech, poses):
    """Column k = ``forces_for_wrench(pose, e_k)``, NaN where any column raises."""
    n_act, n_w = len(mech.actuators), len(mech.wrench)
    out = np.full((len(poses), n_act, n_w), np.nan)
    for i, p in enumerate(poses):
        try:
            cols = [np.asarray(mech.forces_for_wrench(p, e), dtype=np.float64)
                    for e in np.eye(n_w)]
        except ValueError:  # SingularPoseError, UnreachablePoseError
            continue
        out[i] = np.stack(cols, axis=-1)
    return out


def same_bits(a, b):
    """Equal values, NaN where the other is NaN, and the same sign of every zero."""
    return (a.shape == b.shape and np.array_equal(a, b, equal_nan=True)
            and np.array_equal(np.signbit(a), np.signbit(b)))


def sample_poses(mech, rng, n):
    """Poses over and beyond the design's grid (half of them near its centre, at small
    angles): usable, unreachable and near-singular ones."""
    cx, cy = mech.grid_center()
    hw = np.repeat([1.3, 0.4], [n - n // 2, n // 2]) * mech.grid_half_width()
    xy = np.column_stack([cx + hw * rng.uniform(-1, 1, n), cy + hw * rng.uniform(-1, 1, n)])
    if len(mech.pose) == 2:
        return xy
    phi = np.repeat([np.pi, 0.4], [n - n // 2, n // 2]) * rng.uniform(-1, 1, n)
    return np.column_stack([xy, phi])


@pytest.mark.parametrize("preset", PRESETS)
def test_effort_matrices_equal_the_columns_of_forces_for_wrench(preset):
    mech = load_study(preset=preset).mechanism
    rng = np.random.default_rng(7)
    poses = sample_poses(mech, rng, 400)
    ref = reference(mech, poses)
    usable = np.isfinite(ref).all(axis=(1, 2))
    # the sample holds poses the statics render and (but for the 3-RPR, whose statics refuse
    # only a singular J: the next test) poses they refuse
    assert usable.sum() >= 40, usable.sum()
    assert preset == "harris2010" or (~usable).sum() >= 40, (~usable).sum()
    got = statics.effort_matrices(mech, poses)
    assert same_bits(got, ref)
    for p, r, ok in zip(poses[:60], ref[:60], usable[:60], strict=True):
        if ok:
            assert same_bits(statics.effort_matrix(mech, p), r)
        else:
            with pytest.raises(ValueError, match=r"singular|reach|refuse"):
                statics.effort_matrix(mech, p)


def test_rpr3_vectorized_effort_matrices_at_singular_and_zero_leg_poses():
    mech = Rpr3(base_q=(2.2, 0.0), base_r=(2.2, 2.2))
    rng = np.random.default_rng(3)
    on_curve = singular_pose(mech)
    a = plate_joints(mech, [0.0, 0.0, 0.0])[0]  # plate joint A on base P: leg 1 of length 0
    poses = np.vstack([sample_poses(mech, rng, 300), on_curve, [-a[0], -a[1], 0.0]])
    ref = reference(mech, poses)
    assert np.isnan(ref[-1]).all()  # refused: a leg of length 0 (J not finite)
    assert np.isnan(ref[-2]).all()  # refused: on the singular curve
    assert same_bits(mech.effort_matrices_at(poses), ref)
    assert same_bits(statics.effort_matrices(mech, poses), ref)
    # one pose, and none
    assert same_bits(mech.effort_matrices_at(poses[:1]), ref[:1])
    assert mech.effort_matrices_at(np.empty((0, 3))).shape == (0, 3, 3)


def test_a_mechanism_without_its_own_matrix_uses_forces_for_wrench():
    class Columns:  # a plug-in mechanism with statics only
        actuators = ("a", "b")
        wrench = ("fx", "fy")
        calls = 0

        def forces_for_wrench(self, pose, wrench):
            Columns.calls += 1
            if pose[0] < 0:
                raise ValueError("refused")
            return np.array([[1.0, 2.0], [3.0, pose[0]]]) @ wrench

    mech = Columns()
    got = statics.effort_matrices(mech, np.array([[1.0, 0.0], [-1.0, 0.0], [5.0, 0.0]]))
    assert np.isnan(got[1]).all()
    assert np.array_equal(got[0], [[1.0, 2.0], [3.0, 1.0]])
    assert np.array_equal(got[2], [[1.0, 2.0], [3.0, 5.0]])
    assert Columns.calls == 5  # two columns each, the refused pose stops at its first


@pytest.mark.parametrize("preset", PRESETS)
def test_ik_batch_equals_ik_pose_by_pose(preset):
    """The design sheet's actuator ranges come from ``ik_batch``: the same bits as ``ik``."""
    mech = load_study(preset=preset).mechanism
    poses = sample_poses(mech, np.random.default_rng(11), 300)
    one = np.array([np.asarray(mech.ik(p), dtype=np.float64) for p in poses])
    assert np.isfinite(one).any()
    assert preset == "harris2010" or np.isnan(one).any()  # the 3-RPR's IK has no reach limit
    assert same_bits(np.asarray(mech.ik_batch(poses), dtype=np.float64), one)


def test_five_bar_batch_with_an_exactly_singular_a_goes_pose_by_pose(monkeypatch):
    """A batch holding an exactly singular A (``np.linalg.solve`` refuses the whole batch) is
    answered pose by pose, as ``jacobian_at`` refuses just that pose."""
    import samm.mechanisms.fivebar as fb

    mech = load_study(preset="haply-2diy").mechanism
    poses = sample_poses(mech, np.random.default_rng(5), 200)
    ref = reference(mech, poses)
    real = fb.jacobian

    def refuse_batches(bar, point, q):
        if np.ndim(point) > 1:
            raise np.linalg.LinAlgError("Singular matrix")
        return real(bar, point, q)

    monkeypatch.setattr(fb, "jacobian", refuse_batches)
    assert same_bits(mech.effort_matrices_at(poses), ref)
