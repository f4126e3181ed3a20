"""Aspects (samm.analysis.aspects) and the cusp check (samm.analysis.cusps) of the 3-RPR."""

from __future__ import annotations

import math

import numpy as np
import pytest

from samm.analysis.aspects import _aspects_reference, aspects, shortest_path
from samm.analysis.cusps import cusp_check
from samm.errors import NotAvailableError
from samm.mechanisms.rpr3 import (
    Rpr3,
    forward_kinematics,
    inverse_kinematics,
    manipulability,
    within_limits,
)
from samm.mechanisms.rpr3._reference import fk_reference

HARRIS = Rpr3(base_q=(2.2, 0.0), base_r=(2.2, 2.2))  # the harris2010 preset's design
OTHER = Rpr3(base_q=(7.7, 0.0), base_r=(-4.4, 6.6), h1=3.0, h2=2.0, beta=1.2, e=0.7, alpha=0.4)


def _unlimited(m: Rpr3) -> Rpr3:
    """The same geometry with leg limits too wide to matter on its grid."""
    return Rpr3(base_q=m.base_q, base_r=m.base_r, base_p=m.base_p, h1=m.h1, h2=m.h2,
                beta=m.beta, e=m.e, alpha=m.alpha, d_min=1e-3, d_max=60.0)


@pytest.mark.parametrize("mech", [HARRIS, OTHER])
def test_kernel_matches_the_scipy_reference(mech):
    a = aspects(mech, step=1.0, phi_step=math.radians(10.0))
    labels, signs = _aspects_reference(mech, step=1.0, phi_step=math.radians(10.0))
    np.testing.assert_array_equal(a.labels, labels)
    np.testing.assert_array_equal(a.signs, signs)
    assert a.periodic
    assert a.phis.size == 36


@pytest.mark.parametrize("mech", [HARRIS, OTHER])
def test_generic_3rpr_without_limits_has_two_aspects(mech):
    """Coste (2010): a generic 3-RPR has exactly two aspects (one per sign of det J) when
    its legs have no limits; with limits much wider than the device, two on the grid."""
    a = aspects(_unlimited(mech), step=2.0, phi_step=math.radians(10.0))
    assert len(a) == 2
    assert sorted(a.signs.tolist()) == [-1, 1]
    # and the same geometry within its real leg limits has more: the limits cut the aspects
    assert len(aspects(mech, step=1.0, phi_step=math.radians(10.0))) >= 2


def test_rows_characterize_each_aspect():
    a = aspects(HARRIS)
    rows = a.rows()
    assert sum(r["cells"] for r in rows) == int(np.count_nonzero(a.labels))
    assert [r["cells"] for r in rows] == sorted((r["cells"] for r in rows), reverse=True)
    big = rows[0]
    sel = a.labels == big["label"]
    kk, iy, ix = np.nonzero(sel)
    assert big["x_min"] == pytest.approx(a.xs[ix].min())
    assert big["centroid_y"] == pytest.approx(a.ys[iy].mean())
    assert big["volume"] == pytest.approx(big["cells"] * a.step ** 2 * 5.0)
    # every labelled cell is within the limits with the aspect's det J sign
    poses = np.stack([a.xs[ix], a.ys[iy], a.phis[kk]], axis=-1)
    assert within_limits(HARRIS, inverse_kinematics(HARRIS, poses)).all()
    assert np.all(manipulability(HARRIS, poses) * a.signs[big["label"] - 1] > 0)


def test_shortest_path_stays_in_one_aspect():
    a = aspects(HARRIS)
    cells = np.argwhere(a.labels == 1)
    path = shortest_path(a, tuple(cells[0]), tuple(cells[-1]))
    assert path is not None
    assert np.all(a.labels[tuple(path.T)] == 1)
    steps = np.abs(np.diff(path, axis=0))
    steps[:, 0] = np.minimum(steps[:, 0], a.phis.size - steps[:, 0])  # phi wraps round
    assert np.all(steps.sum(axis=1) == 1)
    other = np.argwhere(a.labels == 2)[0]
    assert shortest_path(a, tuple(cells[0]), tuple(other)) is None


def test_harris_default_is_cuspidal_within_its_leg_limits():
    """Issue 19: the harris2010 default design has leg lengths with two FK solutions of the
    same det J sign; the check joins them by a singularity-free path within the limits."""
    c = cusp_check(HARRIS)
    assert c.candidates > 0
    assert c.cuspidal
    d, (p, q) = c.lengths, c.poses
    # the two modes, by the independent scanning FK: both solutions of d, same det J sign
    ref_poses, ref_det = fk_reference(HARRIS, d)
    for pose in (p, q):
        i = int(np.argmin(np.abs(ref_poses - pose).sum(axis=1)))
        assert np.abs(ref_poses[i] - pose).max() < 1e-6
    assert np.sign(c.det_j[0]) == np.sign(c.det_j[1])
    assert np.sum(np.sign(ref_det) == np.sign(c.det_j[0])) >= 2
    # the path: from one mode to the other, within the limits, det J of one sign, no jump
    path = c.path
    np.testing.assert_allclose(path[0], p)
    np.testing.assert_allclose(path[-1, :2], q[:2])
    assert math.isclose(math.remainder(path[-1, 2] - q[2], 2 * math.pi), 0.0, abs_tol=1e-9)
    assert within_limits(HARRIS, inverse_kinematics(HARRIS, path)).all()
    assert np.all(manipulability(HARRIS, path) * np.sign(c.det_j[0]) > 0)
    assert np.abs(np.diff(path, axis=0)).max() < 0.2
    assert c.to_dict()["cuspidal"] is True


def test_narrow_strokes_leave_no_candidate():
    narrow = Rpr3(base_q=(10.0, 0.0), base_r=(5.0, 8.0), d_min=5.5, d_max=6.5)
    c = cusp_check(narrow, n_lengths=12)
    assert not c.cuspidal
    # brute force over a denser grid with the same FK: no two modes share a det J sign
    g = np.linspace(5.5, 6.5, 16)
    d = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    for row in d[::7]:
        s = np.sign(forward_kinematics(narrow, row).det_j)
        assert (s > 0).sum() <= 1
        assert (s < 0).sum() <= 1


def test_innocenti_parenti_castelli_six_real_solutions():
    """The 3-RPR of Innocenti & Parenti-Castelli (bases (0, 0), (15.91, 0), (0, 10); plate
    sides 17.04, 20.84, 16.54; leg lengths 14.98, 15.38, 12), as used by Zein, Wenger &
    Chablat (MMT 2008), has six real assembly modes. The numbers are quoted from memory: the
    papers could not be checked in this session; both FKs (the compiled one and the scanning
    reference) find six here."""
    ab, ac, bc = 17.04, 20.84, 16.54
    beta = math.acos((ab * ab + ac * ac - bc * bc) / (2 * ab * ac))
    m = Rpr3(base_q=(15.91, 0.0), base_r=(0.0, 10.0), h2=ab, h1=ac, beta=beta, e=0.0,
             alpha=0.0, d_min=0.1, d_max=40.0)
    d = [14.98, 15.38, 12.0]
    sol = forward_kinematics(m, d)
    # Zein, Wenger & Chablat (MMT 2008) show non-singular assembly-mode changes of this
    # manipulator: the check finds one (legs free to 40: two aspects, as Coste 2010 says)
    c = cusp_check(m)
    assert c.cuspidal
    assert c.n_aspects == 2
    assert np.all(manipulability(m, c.path) * np.sign(c.det_j[0]) > 0)
    ref, _ = fk_reference(m, d)
    assert len(sol) == 6
    assert len(ref) == 6
    np.testing.assert_allclose(inverse_kinematics(m, sol.poses), np.tile(d, (6, 1)), rtol=1e-9)


def test_cusp_check_needs_limits_and_valid_samples():
    with pytest.raises(ValueError, match="n_lengths"):
        cusp_check(HARRIS, n_lengths=1)
    from samm.study import load_study

    arm = load_study(preset="serial2r-demo").mechanism
    with pytest.raises(NotAvailableError, match="actuator limits"):
        cusp_check(arm)
