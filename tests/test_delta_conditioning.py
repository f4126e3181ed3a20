"""The Delta's conditioning layer (issue 35): 1/kappa of Stamper's J = J_I^-1 J_F, compiled
(closed-form eigenvalues, no LAPACK) against NumPy's SVD, at random points and near both
singularity types, and through the 3-D stage (evaluate_spatial, sweep_spatial)."""

from __future__ import annotations

import numpy as np
import pytest

from samm.analysis.spatial import evaluate_spatial
from samm.errors import ConfigError
from samm.mechanisms.delta import Delta, ik_all, jacobian
from samm.mechanisms.delta._conditioning import inv_cond3
from samm.mechanisms.delta.compiled import cond_compiled, cond_map, omega_map
from samm.mechanisms.delta.ik import leg_point
from samm.sweep.spatial import sweep_spatial
from samm.workspaces.settings import WorkspaceSettings
from samm.workspaces.spatial import COLUMNS3D
from test_delta import _random_design
from test_spatial_sweep import NAMES, STEP, _designs

LAYER = ("conditioning_mean", "conditioning_min", "gci_integral")


def _reference(delta, p, modes) -> float:
    """NumPy: 1 / cond_2 of Stamper's J = J_I^-1 J_F (NaN where a leg does not reach)."""
    parts = jacobian(delta, p, modes)
    if not np.all(np.isfinite(parts.a_matrix)):
        return np.nan
    return 1.0 / np.linalg.cond(parts.inverse, 2)


def test_matches_numpy_at_random_points():
    rng = np.random.default_rng(35)
    checked = 0
    for _ in range(40):
        delta = _random_design(rng)
        lo, hi = delta.spatial_box()
        for _ in range(60):
            p = rng.uniform(lo, hi)
            modes = tuple(int(m) for m in rng.integers(0, 4, 3))
            want = _reference(delta, p, modes)
            got = cond_compiled(delta, p, modes)
            if np.isnan(want):
                assert np.isnan(got), (p, modes)
                continue
            assert 0.0 < got <= 1.0
            assert got == pytest.approx(want, rel=1e-9), (p, modes)
            checked += 1
    assert checked > 500, checked


def test_closed_form_on_graded_and_singular_matrices():
    rng = np.random.default_rng(7)
    for _ in range(200):
        m = rng.normal(size=(3, 3))
        for scale in (1.0, 1e-4, 1e-8, 1e-12):   # a row blown up: the type-1 shape
            g = m.copy()
            g[rng.integers(3)] /= scale
            assert inv_cond3(g) == pytest.approx(1.0 / np.linalg.cond(g, 2), rel=1e-9)
        u, _, vt = np.linalg.svd(m)
        for s3 in (1e-3, 1e-9, 1e-13):           # sigma_min -> 0: the type-2 shape
            g = u @ np.diag([2.0, 0.7, s3]) @ vt
            assert inv_cond3(g) == pytest.approx(s3 / 2.0, rel=1e-5)
    assert inv_cond3(np.eye(3) * 3.0) == 1.0
    assert inv_cond3(np.zeros((3, 3))) == 0.0
    assert inv_cond3(np.array([[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 1.0, 0.0]])) < 1e-8
    assert np.isnan(inv_cond3(np.full((3, 3), np.inf)))


def test_near_a_type2_singularity():
    delta = Delta.stamper_table31()

    def det_a(x):   # test_delta's type-2 point along y = 0, z = 8, mode 0
        return jacobian(delta, [x, 0.0, 8.0], (0, 0, 0)).type2
    lo, hi = 4.35, 4.40
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if det_a(mid) > 0 else (lo, mid)
    values = []
    for dx in (1e-2, 1e-4, 1e-6, 1e-8):
        p = [lo - dx, 0.0, 8.0]
        got = cond_compiled(delta, p, (0, 0, 0))
        assert got == pytest.approx(_reference(delta, p, (0, 0, 0)), rel=1e-6)
        values.append(got)
    # 1/kappa -> 0 linearly in the distance (a simple zero of det A)
    assert values[-1] < 1e-7
    assert values[2] / values[3] == pytest.approx(100.0, rel=1e-3)
    assert cond_compiled(delta, [lo, 0.0, 8.0], (0, 0, 0)) < 1e-12


def test_near_a_type1_singularity():
    delta = Delta.stamper_table31()
    values = []
    # At the fold the distance to the boundary is ~eps^2, so the position determines b_1 ~ eps
    # only to a relative ~ulp / eps^2, in NumPy's IK as in the kernel's: that is the tolerance
    # (1e-9 at eps = 1e-3, 2e-3 at 1e-6), not the 1/kappa computation's error.
    for eps in (1e-2, 1e-3, 1e-4, 1e-5, 1e-6):
        # leg 1 nearly stretched: theta_2 - theta_1 = eps (test_delta's type-1 point)
        p = leg_point(delta, 0, 1.0, 1.0 + eps, 0.3)
        t1 = ik_all(delta, p)[0][0]
        mode = int(np.argmin(np.abs(t1[:2] - 1.0)))   # the branch that gives theta_1 back
        modes = (mode, 0, 0)
        assert abs(jacobian(delta, p, modes).b_diag[0]) < 10 * eps
        got = cond_compiled(delta, p, modes)
        tol = max(1e-9, 10 * np.finfo(float).eps / eps ** 2)
        assert got == pytest.approx(_reference(delta, p, modes), rel=tol)
        values.append(got)
    assert values[-1] < 1e-5
    ratios = np.array(values[:-1]) / np.array(values[1:])
    assert np.all(np.abs(ratios[1:] - 10.0) < 0.2), ratios   # 1/kappa ~ b_1 ~ eps as eps -> 0


def test_map_layer_is_the_pointwise_value():
    rng = np.random.default_rng(3)
    for delta, step in [(Delta.stamper_table31(), 0.9), (Delta.novint_falcon(), 0.008)]:
        lo, _ = delta.spatial_box()
        origin = np.floor(lo / step) * step
        for modes in [(0, 0, 0), (1, 3, 2)]:
            shape = (17, 15, 19)
            omega = omega_map(delta, modes, origin, step, shape, 0.0)
            layer = cond_map(delta, modes, origin, step, omega)
            assert np.array_equal(np.isnan(layer), omega == 0)
            assert (omega != 0).sum() > 100
            idx = np.argwhere(omega != 0)
            for iz, iy, ix in idx[rng.choice(len(idx), 60, replace=False)]:
                p = origin + step * np.array([ix, iy, iz])
                assert layer[iz, iy, ix] == cond_compiled(delta, p, modes)
                assert layer[iz, iy, ix] == pytest.approx(_reference(delta, p, modes),
                                                          rel=1e-9)


def test_evaluate_spatial_layer_columns_against_numpy():
    delta = Delta.novint_falcon()
    settings = WorkspaceSettings(h_step=0.006, threshold=1e-6)
    plain = evaluate_spatial(delta, settings, box=False)
    ev = evaluate_spatial(delta, settings, box=False, layers=("conditioning",))
    # the map and the workspaces are those of the plain evaluation, bit for bit
    np.testing.assert_array_equal(ev.map.values, plain.map.values)
    for name in COLUMNS3D[:23]:
        np.testing.assert_array_equal(getattr(ev.workspaces, name),
                                      getattr(plain.workspaces, name))
    assert plain.layer_columns == {}
    assert plain.layers == {}
    layer = ev.layers["conditioning"]
    m = ev.map
    s3 = m.step ** 3
    for r, lab in enumerate(ev.workspaces.label):
        pts = np.argwhere(ev.labels == lab)
        ref = np.array([_reference(delta, [m.xs[ix], m.ys[iy], m.zs[iz]], delta.working_mode)
                        for iz, iy, ix in pts[:400]])
        got = layer[tuple(pts[:400].T)]
        # rtol 1e-6, not 1e-9: a grid point next to the reach boundary (a leg's fold) has b_i
        # determined only to ~ulp / distance by the position (test_near_a_type1_singularity)
        np.testing.assert_allclose(got, ref, rtol=1e-6)
        vals = layer[ev.labels == lab]
        assert ev.layer_columns["conditioning_mean"][r] == pytest.approx(vals.mean(), rel=1e-12)
        assert ev.layer_columns["conditioning_min"][r] == vals.min()
        assert ev.layer_columns["gci_integral"][r] == pytest.approx(vals.sum() * s3, rel=1e-12)
    rows = ev.workspace_rows()
    assert set(LAYER) <= rows[0].keys()
    with pytest.raises(ConfigError, match="layers"):
        evaluate_spatial(delta, settings, layers=("force",))


def test_sweep_layer_is_evaluate_spatial_bit_for_bit():
    base = Delta.stamper_table31()
    values = _designs(60, seed=11)
    threshold = 2.0
    plain = sweep_spatial(base, NAMES, values, STEP, threshold)
    table = sweep_spatial(base, NAMES, values, STEP, threshold, layers=["conditioning"])
    # the columns without the layer are the plain sweep's
    assert list(table) == list(plain) + list(LAYER)
    for name in plain:
        np.testing.assert_array_equal(table[name], plain[name], err_msg=name)
    checked = 0
    for d in range(values.shape[0]):
        mine = table["design_id"] == d
        if not mine.any():
            continue
        delta = Delta.from_table(base.with_variables(dict(zip(NAMES, values[d], strict=True))))
        ev = evaluate_spatial(delta, WorkspaceSettings(h_step=STEP, threshold=threshold),
                              box=False, layers=("conditioning",))
        for name in LAYER:
            np.testing.assert_array_equal(table[name][mine],
                                          ev.layer_columns[name][:mine.sum()], err_msg=name)
        checked += 1
    assert checked > 30
    one = sweep_spatial(base, NAMES, values, STEP, threshold, layers=["conditioning"],
                        threads=1)
    for name in LAYER:
        np.testing.assert_array_equal(one[name], table[name])
    with pytest.raises(ConfigError, match="layers"):
        sweep_spatial(base, NAMES, values, STEP, threshold, layers="conditioning")
    with pytest.raises(ConfigError, match="'omega' is not a layer"):
        sweep_spatial(base, NAMES, values, STEP, threshold, layers=["omega"])
