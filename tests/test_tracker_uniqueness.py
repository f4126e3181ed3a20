"""The Tracker and uniqueness domains: what it reports, and how it behaves near a witness."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from samm.analysis.cusps import cusp_check
from samm.analysis.evaluation import evaluate
from samm.analysis.uniqueness import workspace_uniqueness
from samm.mechanisms.rpr3 import (
    TRACK_OK,
    NonUniqueWorkspaceWarning,
    Rpr3,
    Tracker,
    inverse_kinematics,
)
from samm.study import WorkspaceSettings

CUSPIDAL = Rpr3(base_q=(1.5, 0.0), base_r=(-8.25, -14.45), h1=6.94, h2=7.52, beta=1.64, e=0.5,
                alpha=0.3, d_min=1.0, d_max=12.0)
CUSPIDAL_WS = WorkspaceSettings(phi_min=math.radians(105.3), phi_max=math.radians(135.3),
                                phi_step=math.radians(5.0), threshold=0.05)
HARRIS = Rpr3(base_q=(2.2, 0.0), base_r=(2.2, 2.2))


@pytest.fixture(scope="module")
def witness_check():
    ev = evaluate(CUSPIDAL, CUSPIDAL_WS, step=1.0)
    u = workspace_uniqueness(CUSPIDAL, ev.map, ev.labels, which=[1])
    assert not u.is_domain[0]
    return u


def test_tracker_reports_a_workspace_that_is_not_a_uniqueness_domain(witness_check):
    u = witness_check
    p = u.witnesses[0][0][0]
    with pytest.warns(NonUniqueWorkspaceWarning, match="not a uniqueness domain"):
        tr = Tracker(CUSPIDAL, p, uniqueness=u)
    assert tr.unique_domain is False
    np.testing.assert_array_equal(tr.witnesses, u.witnesses[0])
    assert not tr.witnesses.flags.writeable


def test_near_a_witness_the_tracker_keeps_the_mode_it_starts_in(witness_check):
    """The same lengths, two poses: each tracker returns the pose of its own history, both
    with TRACK_OK."""
    p, q = witness_check.witnesses[0][0]
    d = inverse_kinematics(CUSPIDAL, p)
    np.testing.assert_allclose(inverse_kinematics(CUSPIDAL, q), d, rtol=1e-8)
    out = []
    for start in (p, q):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", NonUniqueWorkspaceWarning)
            tr = Tracker(CUSPIDAL, start + np.array([0.01, -0.01, 0.005]),
                         uniqueness=witness_check)
        assert tr.update(d) == TRACK_OK
        out.append(tr.pose.copy())
    np.testing.assert_allclose(out[0], p, atol=1e-7)
    np.testing.assert_allclose(out[1], q, atol=1e-7)


def test_a_uniqueness_domain_is_reported_without_a_warning():
    ev = evaluate(HARRIS, WorkspaceSettings())
    u = workspace_uniqueness(HARRIS, ev.map, ev.labels, which=[1])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        tr = Tracker(HARRIS, [ev.map.xs[0], ev.map.ys[0], 0.5], uniqueness=u)
    assert tr.unique_domain is True
    assert tr.witnesses.shape == (0, 2, 3)
    assert Tracker(HARRIS, [5.0, 3.0, 0.6]).unique_domain is None
    with pytest.raises(ValueError, match="one workspace"):
        Tracker(HARRIS, [5.0, 3.0, 0.6],
                uniqueness=workspace_uniqueness(HARRIS, ev.map, ev.labels))


def test_tracker_follows_a_non_singular_assembly_mode_change():
    """Along the cusp check's singularity-free path the tracker reports TRACK_OK at every
    sample and ends in the other mode of the starting lengths."""
    c = cusp_check(HARRIS)
    assert c.cuspidal
    t = np.linspace(0.0, 1.0, 5)[:-1]
    fine = c.path[:-1, None] + t[None, :, None] * np.diff(c.path, axis=0)[:, None]
    path = np.concatenate([fine.reshape(-1, 3), c.path[-1:]])
    tr = Tracker(HARRIS, path[0])
    for pose in path[1:]:
        assert tr.update(inverse_kinematics(HARRIS, pose)) == TRACK_OK
        np.testing.assert_allclose(tr.pose, pose, atol=1e-6)
    np.testing.assert_allclose(inverse_kinematics(HARRIS, tr.pose), c.lengths, rtol=1e-9)
    q = c.poses[1]
    np.testing.assert_allclose(tr.pose[:2], q[:2], atol=1e-9)
    assert math.isclose(math.remainder(tr.pose[2] - q[2], 2 * math.pi), 0.0, abs_tol=1e-9)
    assert np.abs(tr.pose[:2] - c.poses[0][:2]).max() > 1.0
