"""Uniqueness domains (samm.analysis.uniqueness): the compiled check against its NumPy
reference on an independent scanning FK (brute force), witnesses checked by inverse kinematics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from samm.analysis.evaluation import evaluate
from samm.analysis.uniqueness import _uniqueness_reference, workspace_uniqueness
from samm.errors import NotAvailableError
from samm.mechanisms.base import MechanismBase
from samm.mechanisms.rpr3 import Rpr3, forward_kinematics, inverse_kinematics, manipulability
from samm.mechanisms.rpr3._reference import fk_reference
from samm.mechanisms.serial2r import Serial2R
from samm.study import WorkspaceSettings

# A 3-RPR found by a random search over plates and bases (this test suite's own design): over
# phi 105.3..135.3 deg its largest workspace holds poses with the same leg lengths.
CUSPIDAL = Rpr3(base_q=(1.5, 0.0), base_r=(-8.25, -14.45), h1=6.94, h2=7.52, beta=1.64, e=0.5,
                alpha=0.3, d_min=1.0, d_max=12.0)
CUSPIDAL_WS = WorkspaceSettings(phi_min=math.radians(105.3), phi_max=math.radians(135.3),
                                phi_step=math.radians(5.0), threshold=0.05)
HARRIS = Rpr3(base_q=(2.2, 0.0), base_r=(2.2, 2.2))


@pytest.fixture(scope="module")
def cuspidal_eval():
    return evaluate(CUSPIDAL, CUSPIDAL_WS, step=1.0)


def _in_workspace(ev, label, pose):
    m = ev.map
    ix = math.floor((pose[0] - m.xs[0]) / m.step + 0.5)
    iy = math.floor((pose[1] - m.ys[0]) / m.step + 0.5)
    inside = 0 <= ix < m.xs.size and 0 <= iy < m.ys.size and ev.labels[iy, ix] == label
    d = (pose[2] - m.phis[0]) % (2 * math.pi)
    return inside and d <= m.phis[-1] - m.phis[0] + 1e-9


def test_witnesses_share_leg_lengths_and_lie_in_the_workspace(cuspidal_eval):
    ev = cuspidal_eval
    u = workspace_uniqueness(CUSPIDAL, ev.map, ev.labels)
    assert u.label.tolist() == list(range(1, len(ev.workspaces) + 1))
    assert not u.is_domain.all()
    j = int(np.argmax(~u.is_domain))
    lab = int(u.label[j])
    assert u.uniqueness[j] == pytest.approx(1 - u.non_unique[j] / u.poses[j])
    assert 0 < u.uniqueness[j] < 1
    for p, q in u.witnesses[j]:
        # an independent check: the same lengths, two different poses, both in the workspace,
        # det J of the workspace's sign at both
        np.testing.assert_allclose(inverse_kinematics(CUSPIDAL, q), inverse_kinematics(CUSPIDAL, p),
                                   rtol=1e-8)
        assert np.abs(p - q).max() > 1e-3
        assert _in_workspace(ev, lab, p)
        assert _in_workspace(ev, lab, q)
        sign = np.sign(ev.map.values[ev.labels == lab][0])
        assert manipulability(CUSPIDAL, p) * sign > 0
        assert manipulability(CUSPIDAL, q) * sign > 0


def test_poses_count_the_workspace_points_times_the_orientations(cuspidal_eval):
    ev = cuspidal_eval
    u = workspace_uniqueness(CUSPIDAL, ev.map, ev.labels)
    counts = np.bincount(ev.labels.ravel())[1:]
    np.testing.assert_array_equal(u.poses, counts * ev.map.phis.size)


def test_compiled_check_matches_the_numpy_reference_on_the_compiled_fk(cuspidal_eval):
    ev = cuspidal_eval

    def fk(d):
        s = forward_kinematics(CUSPIDAL, d)
        return s.poses, s.det_j

    u = workspace_uniqueness(CUSPIDAL, ev.map, ev.labels)
    r = _uniqueness_reference(CUSPIDAL, ev.map, ev.labels, fk=fk)
    np.testing.assert_array_equal(u.non_unique, r.non_unique)
    for a, b in zip(u.witnesses, r.witnesses, strict=True):
        np.testing.assert_allclose(a, b, atol=1e-9)


@pytest.mark.slow
def test_compiled_check_matches_brute_force_scanning_fk(cuspidal_eval):
    """The oracle: the reference with the scanning FK of rpr3._reference (no polynomial)."""
    ev = cuspidal_eval
    u = workspace_uniqueness(CUSPIDAL, ev.map, ev.labels, which=[1])
    r = _uniqueness_reference(CUSPIDAL, ev.map, ev.labels, which=[1],
                              fk=lambda d: fk_reference(CUSPIDAL, d, n_scan=512))
    assert r.non_unique[0] > 0
    np.testing.assert_array_equal(u.non_unique, r.non_unique)
    np.testing.assert_allclose(u.witnesses[0], r.witnesses[0], atol=1e-7)


def test_harris_default_workspaces_are_uniqueness_domains():
    ev = evaluate(HARRIS, WorkspaceSettings())
    u = workspace_uniqueness(HARRIS, ev.map, ev.labels)
    assert len(u.label) == len(ev.workspaces) >= 1
    assert u.is_domain.all()
    assert np.all(u.uniqueness == 1.0)
    assert all(w.shape == (0, 2, 3) for w in u.witnesses)


def test_serial_arm_through_the_generic_fk_batch():
    """The 2R arm's FK is unique: no witness. Its fk_batch (vectorized) gives what the
    default one (a loop over fk) gives."""
    from samm.study import load_study

    study = load_study(preset="serial2r-demo", overrides=["workspace.h_step=0.3"])
    ev = evaluate(study.mechanism, study.workspace)
    u = workspace_uniqueness(study.mechanism, ev.map, ev.labels)
    assert u.is_domain.all()
    assert isinstance(study.mechanism, Serial2R)
    poses, _det, count = study.mechanism.fk_batch(np.array([[0.3, 1.0], [0.1, -0.5]]))
    assert poses.shape == (2, 1, 2)
    assert count.tolist() == [1, 1]
    np.testing.assert_allclose(poses[0, 0], study.mechanism.fk([0.3, 1.0]).poses[0])
    generic = MechanismBase.fk_batch(study.mechanism, np.array([[0.3, 1.0], [0.1, -0.5]]))
    np.testing.assert_array_equal(generic[0], poses)
    np.testing.assert_array_equal(generic[2], count)


def test_no_fk_is_not_available():
    class NoFk(MechanismBase):
        type = "nofk"
        pose = ()

    with pytest.raises(NotAvailableError, match="forward kinematics"):
        NoFk().fk_batch(np.ones((2, 3)))


def test_bad_labels_are_refused(cuspidal_eval):
    ev = cuspidal_eval
    with pytest.raises(ValueError, match="shape"):
        workspace_uniqueness(CUSPIDAL, ev.map, ev.labels[1:])
    with pytest.raises(ValueError, match="label 99"):
        workspace_uniqueness(CUSPIDAL, ev.map, ev.labels, which=[99])
    with pytest.raises(ValueError, match="no usable point"):
        workspace_uniqueness(CUSPIDAL, ev.map, np.where(ev.map.values == 0, 1, 0))


def test_stride_checks_a_subgrid_of_the_poses(cuspidal_eval):
    ev = cuspidal_eval
    full = workspace_uniqueness(CUSPIDAL, ev.map, ev.labels)
    u = workspace_uniqueness(CUSPIDAL, ev.map, ev.labels, stride=2)
    iy, ix = np.indices(ev.labels.shape)
    on = (iy % 2 == 0) & (ix % 2 == 0)
    n_phi = len(set(range(0, ev.map.phis.size, 2)) | {ev.map.phis.size - 1})
    for j, lab in enumerate(u.label):
        pts = int(np.count_nonzero(on & (ev.labels == lab))) or \
            int(np.count_nonzero(ev.labels == lab))
        assert u.poses[j] == pts * n_phi
    # a subset of the poses: no more non-unique poses than the full check
    assert np.all(u.non_unique <= full.non_unique)
    with pytest.raises(ValueError, match="stride"):
        workspace_uniqueness(CUSPIDAL, ev.map, ev.labels, stride=0)
