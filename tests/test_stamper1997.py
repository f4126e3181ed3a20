"""Stamper's design study (thesis 1997, Ch. 5): the global conditioning index and the volume of
the Delta with legs at 0/120/240 degrees, through samm's compiled sweep and its
``conditioning`` layer (issue 35).

Stamper's definitions (his Table 5.1, Eqs. 5.1-5.2, Table 5.2; the reading of
``stamper_study.md``, the issue's design-study notes):

- the workspace W is every point of the hemisphere ``|p| <= a + b + d + e``, z >= 0, that every
  leg reaches (IK real): reachability only, no threshold, no working mode; so samm's map at
  threshold 0 keeps both signs and every workspace, and W is the sum of their volumes;
- eta = ∫_W (1/kappa) dW, **not** divided by W (Gosselin & Angeles's eta / W would put the
  optimum at a = 0.46), kappa the 2-norm condition number of his J = J_I^-1 J_F (Eq. 4.13),
  which is dimensionally uniform: no characteristic length; samm's ``gci_integral`` is that
  integral over one workspace, so eta is their sum;
- the working mode is not stated; the prototype's (his Tables 7.2-7.3, Fig. 8.7) is samm's
  (0, 0, 0), the one used here;
- with c - r = 0 and d + e = 0 nothing reaches beyond a + b, so the hemisphere clips nothing.

**The half z >= 0.** samm's grid is the multiples of the step over the reach box, so the plane
z = 0 is a plane of grid points. For these designs (c = r, d + e = 0, f = s = 0) the map is
symmetric under the point reflection p -> -p (each leg's motor axis passes through the base
centre: the reflection turns each leg's planar two-link solution by 180 degrees about its
motor axis, keeping its side, and maps theta_3 to pi - theta_3, keeping sin theta_3), which is
checked below point by point. So the sum over the whole symmetric grid, halved, is the sum over
z > 0 plus half the plane z = 0: the trapezoid rule of Stamper's half-space. No restriction of
the map is needed; a ``z >= 0`` cut of the grid (a z_min) would count the plane z = 0 with
full weight instead, a bias of half a step's slab (at R/40 and a = .44: +0.4 % on eta,
+0.8 % on W, beyond the tolerance on W).

Anchors (Stamper prints no value of W or eta, only the optimal variables): his GCI optimum
a = .44, b = .56 (Table 5.2, Sec. 5.5) is argmax_a eta on a = 0.20 .. 0.60 in 0.01 steps, step
R/40 with R = a + b = 1 (the neighbours are 0.3-0.7 % lower; the grid error < 0.05 %);
eta(0.44) = 0.2720 +- 0.0005 and W(0.44) = 0.7985 +- 0.004 are samm's own values (an
independent NumPy recomputation on cell centres, R/40 to R/120 grids and 12 M Monte Carlo
points). His symmetric volume optimum a = .32 (Sec. 5.5) is not the argmax of W (samm's is
0.29-0.30: the curve is flat) but lies within 1.5 % of the best W.
"""

from __future__ import annotations

import numpy as np
import pytest

from samm.analysis.spatial import evaluate_spatial
from samm.mechanisms.delta import Delta
from samm.sweep.spatial import sweep_spatial
from samm.workspaces.settings import WorkspaceSettings

R = 1.0                  # a + b + d + e, Stamper's total leg length
STEP = R / 40
A = np.round(np.arange(0.20, 0.60 + 1e-9, 0.01), 2)


def _design(a: float) -> Delta:
    return Delta(a=a, b=R - a, c=0.0, d=0.0, e=0.0, r=0.0,
                 phi=tuple(np.radians([0.0, 120.0, 240.0])), working_mode=(0, 0, 0))


@pytest.fixture(scope="module")
def study():
    """eta and W of every a (b = R - a) from one sweep with the conditioning layer: the sums
    over all workspaces of the whole grid, halved (the module docstring)."""
    base = _design(0.44)
    table = sweep_spatial(base, ["a", "b"], np.column_stack([A, R - A]), STEP, 0.0,
                          max_workspaces=4000, layers=["conditioning"])
    ids = table["design_id"]
    assert np.array_equal(np.unique(ids), np.arange(A.size))
    kept = np.bincount(ids, minlength=A.size)
    n_ws = np.zeros(A.size, dtype=np.int64)
    n_ws[ids] = table["n_workspaces"]
    assert np.array_equal(kept, n_ws)   # no workspace left out: the sums are complete
    eta = np.bincount(ids, table["gci_integral"], minlength=A.size) / 2.0
    vol = np.bincount(ids, table["volume"], minlength=A.size) / 2.0
    return eta, vol


def test_the_grid_is_point_symmetric_so_half_is_the_hemisphere():
    ev = evaluate_spatial(_design(0.44), WorkspaceSettings(h_step=STEP, threshold=0.0),
                          box=False, layers=("conditioning",))
    m = ev.map
    for axis in (m.xs, m.ys, m.zs):
        np.testing.assert_allclose(axis, -axis[::-1], atol=1e-12)
    usable = m.values != 0
    assert np.array_equal(usable, usable[::-1, ::-1, ::-1])
    cond = ev.layers["conditioning"]
    # to rounding (1e-6: points next to a leg's fold, where b_i is known to ~ulp / distance)
    np.testing.assert_allclose(cond[usable], cond[::-1, ::-1, ::-1][usable], rtol=1e-6)
    # the two halves' sums, each with half the plane z = 0, agree: either is eta
    s3 = STEP ** 3
    k0 = int(np.flatnonzero(np.abs(m.zs) < 1e-12)[0])
    c = np.nan_to_num(cond)
    upper = (c[k0 + 1:].sum() + 0.5 * c[k0].sum()) * s3
    lower = (c[:k0].sum() + 0.5 * c[k0].sum()) * s3
    total = ev.layer_columns["gci_integral"].sum()
    assert upper == pytest.approx(lower, rel=1e-10)
    assert upper == pytest.approx(total / 2.0, rel=1e-10)
    # nothing reaches beyond a + b: the hemisphere |p| <= R clips nothing
    zz, yy, xx = np.meshgrid(m.zs, m.ys, m.xs, indexing="ij")
    assert np.sqrt(xx ** 2 + yy ** 2 + zz ** 2)[usable].max() <= R + 1e-12


def test_gci_optimum_is_stampers_a_044(study):
    eta, _ = study
    best = int(np.argmax(eta))
    assert A[best] == 0.44
    # a clear maximum: both neighbours lower by more than the grid error (< 0.05 %)
    assert eta[best - 1] < eta[best] * (1 - 1e-3)
    assert eta[best + 1] < eta[best] * (1 - 1e-3)


def test_gci_and_volume_values_at_the_optimum(study):
    eta, vol = study
    i = int(np.flatnonzero(A == 0.44)[0])
    assert eta[i] == pytest.approx(0.2720, abs=0.0005)
    assert vol[i] == pytest.approx(0.7985, abs=0.004)


def test_symmetric_volume_optimum_near_stampers_a_032(study):
    _, vol = study
    best = int(np.argmax(vol))
    assert 0.28 <= A[best] <= 0.32            # samm: 0.29-0.30, a flat maximum
    i = int(np.flatnonzero(A == 0.32)[0])
    assert vol[i] / vol[best] > 0.985         # his a = .32 within 1.5 % of the best W
