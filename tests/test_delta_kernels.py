"""The Delta's compiled kernels (issue 35) against the NumPy model and independent oracles."""

from __future__ import annotations

import numpy as np
import pytest

from samm.mechanisms.delta import (
    FALCON_MODES,
    Delta,
    falcon_encoder_to_theta,
    fk,
    ik,
    ik_all,
    jacobian,
    track,
)
from samm.mechanisms.delta import _kernels as kernels
from samm.mechanisms.delta._params import N_PARAMS, P_A, P_COS1, P_D, PARAMS, pack
from samm.mechanisms.delta.compiled import (
    fk_compiled,
    ik_compiled,
    omega_compiled,
    omega_map,
    track_compiled,
)
from test_delta import THETA_31, _load, _random_design, _same_poses


def _points(rng, delta, n):
    return rng.normal(0.0, 0.4 * delta.b, (n, 3)) + np.array([0.0, 0.0, 0.7 * delta.b])


def _wide_design(rng) -> Delta:
    """test_delta's test_fk_matches_brute_force_wide_designs generator."""
    a = rng.uniform(0.3, 3.0)
    return Delta(a=a, b=rng.uniform(0.8, 5.0) * a, c=rng.uniform(-1.0, 2.0),
                 d=rng.uniform(0.0, 1.0), e=rng.uniform(0.0, 1.0), r=rng.uniform(0.0, 2.0),
                 phi=tuple(rng.uniform(-np.pi, np.pi, 3)), f=rng.normal(0.0, 0.3),
                 s=rng.normal(0.0, 0.3))


def test_pack_layout():
    delta = Delta.novint_falcon()
    v = pack(delta)
    assert v.shape == (N_PARAMS,) == (len(PARAMS),)
    assert v[P_A] == delta.a
    assert v[P_D] == delta.d + delta.e
    np.testing.assert_array_equal(v[P_COS1:P_COS1 + 3], delta.rotations()[:, 0, 0])


def test_ik_matches_numpy_every_mode():
    rng = np.random.default_rng(1)
    reached = 0
    for _ in range(30):
        delta = _random_design(rng)
        for p in _points(rng, delta, 20):
            t1, t2, t3 = ik_all(delta, p)
            for modes in [(0, 0, 0), (1, 2, 3), (3, 1, 0), (2, 3, 1)]:
                got = ik_compiled(delta, p, modes)
                ref = np.stack([t[np.arange(3), list(modes)] for t in (t1, t2, t3)], axis=1)
                np.testing.assert_allclose(got, ref, rtol=0, atol=1e-13)
                np.testing.assert_array_equal(np.isnan(got), np.isnan(ref))
                reached += bool(np.all(np.isfinite(got)))
    assert reached > 500          # both reachable and unreachable points were met


def test_omega_matches_jacobian_parts():
    rng = np.random.default_rng(2)
    finite = nan = 0
    for _ in range(40):
        delta = _random_design(rng)
        for p in _points(rng, delta, 25):
            modes = tuple(int(m) for m in rng.integers(0, 4, 3))
            parts = jacobian(delta, p, modes)
            ref = parts.type1 * parts.type2
            got = omega_compiled(delta, p, modes)
            if np.isnan(ref):
                assert np.isnan(got)
                nan += 1
                continue
            size = delta.a * delta.a * delta.b   # omega is a length cubed: 1e-12 of its scale
            assert abs(got - ref) <= 1e-10 * abs(ref) + 1e-12 * size, (delta, p, modes)
            finite += 1
    assert finite > 300
    assert nan > 50


def test_omega_against_finite_differences_of_the_ik():
    """omega = det A det B from the IK alone: with J^-1 = B^-1 A (rows grad theta_1i) and A's
    rows unit vectors, b_i^2 = 1 / |grad theta_1i|^2, so omega = det J^-1 prod b_i^2."""
    rng = np.random.default_rng(3)
    checked = 0
    h = 1e-6
    while checked < 30:
        delta = _random_design(rng)
        p = _points(rng, delta, 1)[0]
        modes = tuple(int(m) for m in rng.integers(0, 4, 3))
        if np.any(np.isnan(ik(delta, p, modes))):
            continue
        w = omega_compiled(delta, p, modes)
        parts = jacobian(delta, p, modes)
        if abs(parts.type1) < 1e-2 * delta.a**3 or abs(parts.type2) < 1e-2:
            continue
        grad = np.array([(ik(delta, p + h * e, modes) - ik(delta, p - h * e, modes)) / (2 * h)
                         for e in np.eye(3)]).T
        grad = np.angle(np.exp(1j * grad * 2 * h)) / (2 * h)   # a wrap at +-pi is no jump
        w_fd = np.linalg.det(grad) / np.prod(np.sum(grad * grad, axis=1))
        assert abs(w - w_fd) <= 1e-5 * abs(w), (w, w_fd)
        # and the rows: A's are the unit directions, B's entries the inverse lengths
        b_fd = 1.0 / np.linalg.norm(grad, axis=1)
        np.testing.assert_allclose(np.abs(parts.b_diag), b_fd, rtol=1e-6)
        checked += 1


def test_map_is_the_pointwise_kernel_and_the_threshold_rule():
    delta = Delta.stamper_table31()
    origin, step, shape = (-6.0, -5.5, -3.0), 0.37, (33, 31, 29)
    for modes in [(0, 0, 0), (1, 3, 2)]:
        full = omega_map(delta, modes, origin, step, shape)
        assert full.shape == (29, 31, 33)
        params = pack(delta)
        loop = np.zeros_like(full)
        for iz in range(shape[2]):
            for iy in range(shape[1]):
                for ix in range(shape[0]):
                    w = kernels.omega_point(params, origin[0] + ix * step, origin[1] + iy * step,
                                            origin[2] + iz * step, *modes)
                    loop[iz, iy, ix] = 0.0 if np.isnan(w) else w
        np.testing.assert_array_equal(full, loop)
        assert 0.05 < np.mean(full != 0.0) < 0.95
        thr = float(np.median(np.abs(full[full != 0.0])))
        cut = omega_map(delta, modes, origin, step, shape, threshold=thr)
        np.testing.assert_array_equal(cut, np.where(np.abs(full) >= thr, full, 0.0))
        # against the NumPy Jacobian at some grid points
        rng = np.random.default_rng(4)
        for _ in range(200):
            ix, iy, iz = (int(rng.integers(0, n)) for n in shape)
            parts = jacobian(delta, np.array(origin) + step * np.array([ix, iy, iz]), modes)
            ref = parts.type1 * parts.type2
            ref = 0.0 if np.isnan(ref) else ref
            assert abs(full[iz, iy, ix] - ref) <= 1e-10 * abs(ref) + 1e-12


def test_map_arguments_are_checked(monkeypatch):
    delta = Delta.stamper_table31()
    good = {"modes": (0, 0, 0), "origin": (0.0, 0.0, 0.0), "step": 0.1, "shape": (2, 2, 2)}
    for key, bad in [("modes", (0, 4, 0)), ("origin", (0.0, 0.0)), ("step", 0.0),
                     ("step", float("nan")), ("shape", (2, 0, 2)), ("shape", (2, 2)),
                     ("threshold", -1.0)]:
        kwargs = dict(good, **{key: bad})
        with pytest.raises(ValueError, match=key):
            omega_map(delta, **kwargs)
    monkeypatch.setenv("SAMM_MEMORY_LIMIT", "1MB")
    with pytest.raises(ValueError, match="shape"):
        omega_map(delta, **dict(good, shape=(100, 100, 100)))


def test_tracking_matches_numpy_along_a_path():
    delta = Delta.novint_falcon()
    s = np.linspace(0.0, 2.0 * np.pi, 400)
    path = np.stack([0.03 * np.cos(s), 0.03 * np.sin(2 * s), 0.12 + 0.02 * np.sin(3 * s)], 1)
    thetas = ik(delta, path)
    p = q_np = path[0]
    for q, theta in zip(path[1:], thetas[1:], strict=True):
        p_np, ok_np = track(delta, theta, q_np, max_iter=4)
        p, ok = track_compiled(delta, theta, p, max_iter=4)
        assert ok
        assert ok_np
        assert np.max(np.abs(p - q)) < 1e-12
        np.testing.assert_allclose(p, p_np, rtol=0, atol=1e-13)
        q_np = p_np


def test_tracking_random_designs_and_failure_codes():
    rng = np.random.default_rng(6)
    checked = 0
    params_of = {}
    while checked < 40:
        delta = _random_design(rng)
        p = _points(rng, delta, 1)[0]
        modes = tuple(int(m) for m in rng.integers(0, 4, 3))
        theta = ik(delta, p, modes)
        if np.any(np.isnan(theta)):
            continue
        start = p + rng.normal(0.0, 1e-3 * delta.b, 3)
        ref, ok_ref = track(delta, theta, start, modes)
        got, ok = track_compiled(delta, theta, start, modes)
        assert ok == ok_ref
        if ok:
            np.testing.assert_allclose(got, ref, rtol=0, atol=1e-12 * delta.b)
            np.testing.assert_allclose(got, p, rtol=0, atol=1e-9 * delta.b)
        params_of[checked] = (delta, theta, modes)
        checked += 1
    # the codes: steps taken, no convergence in 0 steps, a start out of reach
    delta, theta, modes = params_of[0]
    out = np.empty(3)
    far = np.array([0.0, 0.0, 100.0 * delta.b])
    assert kernels.track(pack(delta), theta, far, *modes, 1e-12, 20, out) == \
        kernels.TRACK_UNREACHABLE
    p = fk_compiled(delta, theta).positions[0]
    start = p + 1e-4
    assert kernels.track(pack(delta), theta, start, *fk(delta, theta).modes[0], 1e-12, 0,
                         out) == kernels.TRACK_NO_CONVERGENCE
    assert kernels.track(pack(delta), theta, start, *fk(delta, theta).modes[0], 1e-12, 20,
                         out) > 0


def test_fk_stamper_tables_and_falcon():
    for delta, theta in [(Delta.stamper_table31(), THETA_31), (Delta.stamper_table34(), THETA_31),
                         (Delta.novint_falcon(), falcon_encoder_to_theta([300, -200, 100])),
                         (Delta.stamper_table31(), np.radians([30.0, 30.0, 30.0]))]:
        ref = fk(delta, theta)
        got = fk_compiled(delta, theta)
        assert len(ref) > 0
        _same_poses(got, ref, atol=1e-9 * delta.b)
    assert len(fk_compiled(Delta.stamper_table31(), THETA_31)) == 16


def test_fk_falcon_encoder_table():
    delta = Delta.novint_falcon()
    tab = _load("delta_falcon_fk_libnifalcon.csv")
    theta = falcon_encoder_to_theta(np.stack([tab["enc1"], tab["enc2"], tab["enc3"]], 1))
    for t in theta:
        _same_poses(fk_compiled(delta, t), fk(delta, t), atol=1e-9 * delta.b)


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["random", "wide", "round-trip"])
def test_fk_sets_equal_numpy_random(kind):
    """At least 200 designs and angles of each generator: the same pose set, modes and all."""
    rng = np.random.default_rng({"random": 21, "wide": 22, "round-trip": 23}[kind])
    counts = set()
    for _ in range(200):
        delta = _random_design(rng) if kind != "wide" else _wide_design(rng)
        if kind == "round-trip":
            p = _points(rng, delta, 1)[0]
            theta = ik(delta, p, tuple(int(m) for m in rng.integers(0, 4, 3)))
            if np.any(np.isnan(theta)):
                theta = rng.uniform(-1.2, 1.2, 3)
        else:
            theta = rng.uniform(-1.2, 1.2, 3) if kind == "random" \
                else rng.uniform(-np.pi, np.pi, 3)
        ref = fk(delta, theta)
        got = fk_compiled(delta, theta)
        _same_poses(got, ref, atol=1e-9 * (delta.a + delta.b))
        counts.add(len(ref))
    assert len(counts) >= 3


def test_fk_near_equal_motor_angles():
    delta = Delta.stamper_table31()
    for eps in [1e-12, 1e-9, 1e-6, 1e-4]:
        theta = np.radians([30.0, 30.0, 30.0]) + np.array([0.0, eps, -eps])
        got = fk_compiled(delta, theta)
        assert len(got) == 16
        _same_poses(got, fk(delta, theta), atol=1e-9 * delta.b)


def test_fk_falcon_modes_and_round_trip():
    delta = Delta.novint_falcon()
    theta = ik(delta, [0.01, -0.02, 0.12])
    res = fk_compiled(delta, theta)
    falcon = np.flatnonzero(np.all(res.modes == FALCON_MODES, axis=1))
    assert len(falcon) == 1
    np.testing.assert_allclose(res.positions[falcon[0]], [0.01, -0.02, 0.12], atol=1e-12)


def test_bad_arguments_name_themselves():
    delta = Delta.stamper_table31()
    with pytest.raises(ValueError, match="theta"):
        fk_compiled(delta, [0.1, 0.2])
    with pytest.raises(ValueError, match="p_prev"):
        track_compiled(delta, [0.1, 0.2, 0.3], [0.0, 0.0])
    with pytest.raises(ValueError, match="modes"):
        ik_compiled(delta, [0.0, 0.0, 5.0], (0, 1))
    with pytest.raises(ValueError, match="delta"):
        omega_compiled("falcon", [0.0, 0.0, 5.0])
