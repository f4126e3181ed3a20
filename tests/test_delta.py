"""The Delta's kinematics (issue 35, first step): Stamper's tables, libnifalcon, oracles."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from samm.mechanisms.delta import (
    FALCON_MODES,
    Delta,
    falcon_encoder_to_theta,
    falcon_theta_to_encoder,
    fk,
    fk_brute_force,
    ik,
    ik_all,
    jacobian,
    leg_point,
    torques,
    track,
)

DATA = Path(__file__).parent / "data"
THETA_31 = np.radians([10.0, 45.0, 35.0])   # Stamper's Table 3.1 input angles

# Stamper (1997) Table 3.3: solution number, px, py, pz; Table 3.2: t31 of the same solution
TABLE_33 = {
    1: (2.281, -1.106, 5.931), 2: (2.502, -0.729, 6.059), 3: (2.058, -0.678, 5.927),
    4: (2.282, -0.294, 6.036), 5: (-0.643, -0.155, -2.520), 6: (-0.791, 0.266, -2.292),
    7: (-0.508, 0.293, -2.697), 8: (-0.649, 0.710, -2.439), 25: (-1.090, 0.730, -2.492),
    26: (-0.956, 0.318, -2.760), 27: (-1.229, 0.290, -2.338), 28: (-1.088, -0.126, -2.577),
    29: (1.967, -0.306, 6.353), 30: (1.738, -0.696, 6.231), 31: (2.197, -0.748, 6.385),
    32: (1.971, -1.131, 6.245),
}
TABLE_32 = {1: -1.213, 2: -1.135, 3: -1.125, 4: -1.052, 5: -1.027, 6: -0.955, 7: -0.951,
            8: -0.884, 25: 0.881, 26: 0.947, 27: 0.951, 28: 1.022, 29: 1.054, 30: 1.128,
            31: 1.138, 32: 1.218}
TABLE_34 = [(-0.955, 0.319, -2.762), (2.210, -0.739, 6.392)]


def _load(name):
    rows = [line.strip() for line in (DATA / name).read_text().splitlines()
            if line.strip() and not line.startswith("#")]
    names = rows[0].split(",")
    data = np.array([[float(v) for v in row.split(",")] for row in rows[1:]])
    return {n: data[:, i] for i, n in enumerate(names)}


def _same_poses(res, ref, atol=1e-9):
    """The same poses with the same working modes, in any order (ties in z may swap)."""
    assert len(res) == len(ref)
    for p, m in zip(ref.positions, ref.modes, strict=True):
        dist = np.max(np.abs(res.positions - p), axis=1)
        k = int(np.argmin(dist))
        assert dist[k] <= atol, p
        np.testing.assert_array_equal(res.modes[k], m)


def _random_design(rng) -> Delta:
    a = rng.uniform(0.5, 2.0)
    return Delta(a=a, b=rng.uniform(1.5, 4.0) * a, c=rng.uniform(0.0, 1.0),
                 d=rng.uniform(0.0, 0.3), e=rng.uniform(0.0, 0.3), r=rng.uniform(0.5, 1.5),
                 phi=tuple(np.radians([0.0, 120.0, 240.0]) + rng.normal(0.0, 0.2, 3)),
                 f=rng.normal(0.0, 0.1), s=rng.normal(0.0, 0.1))


def _match(found, printed, tol):
    """Pair each printed pose with the one found nearest; every distance within tol."""
    found = np.asarray(found)
    used = set()
    for p in printed:
        k = int(np.argmin(np.max(np.abs(found - np.asarray(p)), axis=1)))
        assert np.max(np.abs(found[k] - p)) <= tol, (p, found[k])
        used.add(k)
    assert len(used) == len(printed)


def test_stamper_table_33_all_sixteen_poses():
    res = fk(Delta.stamper_table31(), THETA_31)
    assert len(res) == 16                       # all 16, nothing else
    half = 0.0005 + 1e-9                         # half a unit of the printed last digit
    off = []
    for no, printed in TABLE_33.items():
        k = int(np.argmin(np.max(np.abs(res.positions - printed), axis=1)))
        dev = np.abs(res.positions[k] - printed)
        off += [(no, "xyz"[j]) for j in range(3) if dev[j] > half]
        assert np.all(dev <= 2 * half), (no, res.positions[k])
        # Table 3.2's half-angle tangent of leg 1's theta_3 for the same solution
        t3 = ik_all(Delta.stamper_table31(), res.positions[k])[2][0, res.modes[k, 0]]
        assert abs(math.tan(t3 / 2.0) - TABLE_32[no]) <= half, no
    # 47 of the 48 printed coordinates round to the computed ones; solution 1's pz is printed
    # 5.931 where the pose (brute-force oracle and residuals agree) has 5.93193: one unit of
    # the last digit, a truncation or slip in the thesis
    assert off == [(1, "z")]
    _match(res.positions, list(TABLE_33.values()), 2 * half)
    # the 16 poses are the 2 x 2^3 combinations of the theta_3 branches (Stamper: 16 postures)
    assert len({tuple(m) for m in res.modes}) == 16


def test_full_degree_32_eliminant_gives_the_same_poses(monkeypatch):
    """The fallback (Stamper's degree-32 polynomial, +-i roots kept) finds the same 16 poses."""
    import importlib

    fk_module = importlib.import_module("samm.mechanisms.delta.fk")
    delta = Delta.stamper_table31()
    short = fk(delta, THETA_31)
    monkeypatch.setattr(fk_module, "_DEGREE16_TOL", -1.0)
    full = fk(delta, THETA_31)
    _same_poses(full, short, atol=1e-12)


def test_stamper_table_34_special_case():
    delta = Delta.stamper_table34()
    res = fk(delta, THETA_31)
    assert len(res) == 2
    _match(res.positions, TABLE_34, 0.0005 + 1e-9)
    # d = e = 0: the theta_3 branches are one posture (Stamper 3.2.2): modes 2, 3 = modes 0, 1
    t1 = ik_all(delta, res.positions)[0]
    np.testing.assert_allclose(t1[..., 2:], t1[..., :2], atol=1e-12)


def test_ik_branches_reach_the_point():
    rng = np.random.default_rng(7)
    for _ in range(20):
        delta = _random_design(rng)
        p = rng.normal(0.0, 0.3, 3) + np.array([0.0, 0.0, delta.b * 0.7])
        t1, t2, t3 = ik_all(delta, p)
        for leg in range(3):
            for m in range(4):
                if np.isnan(t1[leg, m]):
                    continue
                np.testing.assert_allclose(leg_point(delta, leg, t1[leg, m], t2[leg, m],
                                                     t3[leg, m]), p, atol=1e-12)
                # the labels: k3 the sign of sin(theta_3), k1 the side of Q
                assert (math.sin(t3[leg, m]) >= 0) == (m < 2)
                rho = delta.offset + delta.b * math.sin(t3[leg, m])
                assert (rho * math.sin(t2[leg, m] - t1[leg, m]) > 0) == (m % 2 == 0)


def test_ik_fk_round_trips_random_designs():
    rng = np.random.default_rng(11)
    checked = 0
    while checked < 25:
        delta = _random_design(rng)
        p = rng.normal(0.0, 0.3, 3) + np.array([0.0, 0.0, delta.b * 0.7])
        modes = tuple(int(m) for m in rng.integers(0, 4, 3))
        theta = ik(delta, p, modes)
        if np.any(np.isnan(theta)):
            continue
        res = fk(delta, theta)
        dist = np.max(np.abs(res.positions - p), axis=1)
        k = int(np.argmin(dist))
        assert dist[k] <= 1e-10, (delta, p, modes)
        assert tuple(res.modes[k]) == modes
        for q, m in zip(res.positions, res.modes, strict=True):   # FK then IK, every pose
            np.testing.assert_allclose(ik(delta, q, tuple(int(v) for v in m)), theta,
                                       atol=1e-9)
        checked += 1


@pytest.mark.parametrize("seed", range(6))
def test_fk_matches_brute_force_oracle(seed):
    rng = np.random.default_rng(100 + seed)
    delta = _random_design(rng)
    theta = rng.uniform(-1.2, 1.2, 3)
    _same_poses(fk(delta, theta), fk_brute_force(delta, theta, n=400))


@pytest.mark.parametrize("case", ["stamper", "equal-angles", "nearly-equal", "falcon"])
def test_fk_matches_brute_force_special_inputs(case):
    delta = Delta.novint_falcon() if case == "falcon" else Delta.stamper_table31()
    theta = {"stamper": THETA_31, "equal-angles": np.radians([30.0, 30.0, 30.0]),
             "nearly-equal": np.radians([30.0, 30.0 + 1e-7, 30.0 - 1e-7]),
             "falcon": falcon_encoder_to_theta([300, -200, 100])}[case]
    res = fk(delta, theta)
    assert len(res) > 0
    _same_poses(res, fk_brute_force(delta, theta, n=600))


@pytest.mark.parametrize("eps", [1e-12, 1e-9, 1e-8, 1e-6, 1e-4])
def test_fk_near_equal_motor_angles(eps):
    """B points at almost one height: the eliminant's real roots are near-double."""
    delta = Delta.stamper_table31()
    theta = np.radians([30.0, 30.0, 30.0]) + np.array([0.0, eps, -eps])
    res = fk(delta, theta)
    assert len(res) == 16
    _same_poses(res, fk_brute_force(delta, theta, n=400))


def test_fk_matches_brute_force_wide_designs():
    """Any leg angles, c beyond r, large offsets, any motor angles: 0 to 16 poses."""
    rng = np.random.default_rng(77)
    counts = set()
    for _ in range(12):
        a = rng.uniform(0.3, 3.0)
        delta = Delta(a=a, b=rng.uniform(0.8, 5.0) * a, c=rng.uniform(-1.0, 2.0),
                      d=rng.uniform(0.0, 1.0), e=rng.uniform(0.0, 1.0), r=rng.uniform(0.0, 2.0),
                      phi=tuple(rng.uniform(-np.pi, np.pi, 3)), f=rng.normal(0.0, 0.3),
                      s=rng.normal(0.0, 0.3))
        theta = rng.uniform(-np.pi, np.pi, 3)
        res = fk(delta, theta)
        _same_poses(res, fk_brute_force(delta, theta, n=300))
        counts.add(len(res))
    assert len(counts) >= 3      # the cases are not all alike


def test_jacobian_against_finite_differences():
    rng = np.random.default_rng(5)
    checked = 0
    while checked < 15:
        delta = _random_design(rng)
        p = rng.normal(0.0, 0.3, 3) + np.array([0.0, 0.0, delta.b * 0.7])
        modes = tuple(int(m) for m in rng.integers(0, 4, 3))
        theta = ik(delta, p, modes)
        if np.any(np.isnan(theta)):
            continue
        parts = jacobian(delta, p, modes)
        if abs(parts.type1) < 1e-3 or abs(parts.type2) < 1e-3:
            continue
        # Stamper's Eq. 4.12, written out
        t1, t2, t3 = (t[np.arange(3), list(modes)] for t in ik_all(delta, p))
        ph = np.array(delta.phi)
        j_f = np.stack([np.cos(t2) * np.sin(t3) * np.cos(ph) - np.cos(t3) * np.sin(ph),
                        np.cos(t3) * np.cos(ph) + np.cos(t2) * np.sin(t3) * np.sin(ph),
                        np.sin(t2) * np.sin(t3)], axis=1)
        np.testing.assert_allclose(parts.a_matrix, j_f, atol=1e-14)
        np.testing.assert_allclose(parts.b_diag, delta.a * np.sin(t2 - t1) * np.sin(t3),
                                   atol=1e-14)
        h = 1e-6
        inv_fd = np.array([(ik(delta, p + h * e, modes) - ik(delta, p - h * e, modes)) / (2 * h)
                           for e in np.eye(3)]).T
        np.testing.assert_allclose(parts.inverse, inv_fd, atol=1e-6 * (1 + np.abs(inv_fd).max()))
        fwd_fd = np.array([(track(delta, theta + h * e, p, modes)[0]
                            - track(delta, theta - h * e, p, modes)[0]) / (2 * h)
                           for e in np.eye(3)]).T
        np.testing.assert_allclose(parts.forward, fwd_fd, atol=1e-6 * (1 + np.abs(fwd_fd).max()))
        np.testing.assert_allclose(parts.forward @ parts.inverse, np.eye(3), atol=1e-9)
        checked += 1


def test_type1_singularity_where_arm_and_forearm_align():
    delta = Delta.stamper_table31()
    # leg 1 stretched: theta_2 = theta_1, so its two arm branches merge (Stamper Eq. 3.9)
    p = leg_point(delta, 0, 1.0, 1.0, 0.3)
    t1 = ik_all(delta, p)[0][0]
    assert abs(t1[0] - t1[1]) < 1e-6
    parts = jacobian(delta, p, (0, 0, 0))
    assert np.all(np.isfinite(parts.a_matrix))
    assert abs(parts.b_diag[0]) < 1e-6
    assert abs(parts.type1) < 1e-6
    assert abs(parts.type2) > 1e-2            # not a type-2 point
    near = jacobian(delta, leg_point(delta, 0, 1.0, 1.3, 0.3), (0, 0, 0))
    assert abs(near.type1) > 1e-2


def test_type2_singularity_where_the_links_are_coplanar():
    delta = Delta.stamper_table31()
    # along y = 0, z = 8 in mode 0, det A changes sign between x = 4.35 and 4.40

    def det_a(x):
        return jacobian(delta, [x, 0.0, 8.0], (0, 0, 0)).type2
    lo, hi = 4.35, 4.40
    assert det_a(lo) > 0 > det_a(hi)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if det_a(mid) > 0 else (lo, mid)
    parts = jacobian(delta, [lo, 0.0, 8.0], (0, 0, 0))
    assert abs(parts.type2) < 1e-12
    assert abs(parts.type1) > 1e-2            # not a type-1 point
    assert np.linalg.cond(parts.a_matrix) > 1e10
    # the three CD directions are coplanar: their triple product is det A
    rows = parts.a_matrix
    assert abs(np.dot(rows[0], np.cross(rows[1], rows[2]))) < 1e-12


def test_statics_virtual_work():
    delta = Delta.novint_falcon()
    rng = np.random.default_rng(3)
    p = np.array([0.01, -0.02, 0.12])
    theta = ik(delta, p)
    for _ in range(5):
        f = rng.normal(0.0, 5.0, 3)
        tau = torques(delta, p, f)
        dtheta = rng.normal(0.0, 1e-5, 3)   # central difference of the displacement
        dp = (track(delta, theta + dtheta, p)[0] - track(delta, theta - dtheta, p)[0]) / 2
        assert abs(tau @ dtheta - f @ dp) <= 1e-6 * abs(f @ dp)
        np.testing.assert_allclose(jacobian(delta, p).inverse.T @ tau, f, rtol=1e-10)


def test_tracking_follows_a_path():
    delta = Delta.novint_falcon()
    s = np.linspace(0.0, 2.0 * np.pi, 400)
    path = np.stack([0.03 * np.cos(s), 0.03 * np.sin(2 * s), 0.12 + 0.02 * np.sin(3 * s)], 1)
    thetas = ik(delta, path)
    assert np.all(np.isfinite(thetas))
    p = path[0]
    for q, theta in zip(path[1:], thetas[1:], strict=True):
        p, ok = track(delta, theta, p, max_iter=4)
        assert ok
        assert np.max(np.abs(p - q)) < 1e-12


def test_falcon_against_libnifalcon_fk_table():
    delta = Delta.novint_falcon()
    tab = _load("delta_falcon_fk_libnifalcon.csv")
    enc = np.stack([tab["enc1"], tab["enc2"], tab["enc3"]], 1)
    theta = falcon_encoder_to_theta(enc)
    # libnifalcon converts with 0.0174532925 for pi/180: ~1e-9 rad
    np.testing.assert_allclose(theta, np.stack([tab["theta1"], tab["theta2"], tab["theta3"]], 1),
                               atol=1e-8)
    np.testing.assert_allclose(falcon_theta_to_encoder(theta), enc, atol=1e-9)
    pos = np.stack([tab["x"], tab["y"], tab["z"]], 1)
    assert len(pos) == 120
    for t, q in zip(theta, pos, strict=True):
        res = fk(delta, t)
        falcon = np.flatnonzero(np.all(res.modes == FALCON_MODES, axis=1))
        assert len(falcon) == 1
        # libnifalcon holds angles as floats: 1e-7 m
        np.testing.assert_allclose(res.positions[falcon[0]], q, atol=1e-7)
        np.testing.assert_allclose(track(delta, t, q + 0.005)[0], q, atol=1e-7)


def test_falcon_against_libnifalcon_ik_table():
    tab = _load("delta_falcon_ik_libnifalcon.csv")
    pos = np.stack([tab["x"], tab["y"], tab["z"]], 1)
    theta = np.stack([tab["theta1"], tab["theta2"], tab["theta3"]], 1)
    assert len(pos) == 120
    # libnifalcon stores theta_3 as a float before using it in Eq. 3.9: 1e-6 rad
    np.testing.assert_allclose(ik(Delta.novint_falcon(), pos), theta, atol=1e-6)


def test_falcon_geometry_is_the_header():
    delta = Delta.novint_falcon()
    assert (delta.a, delta.b, delta.c, delta.d, delta.e, delta.f, delta.r, delta.s) == \
        (0.060, 0.1025, 0.01443, 0.01125, 0.01125, -0.025, 0.0400, -0.02309)
    np.testing.assert_allclose(np.degrees(delta.phi), [105.0, -15.0, -135.0], atol=1e-12)
    assert float(falcon_encoder_to_theta(0)) == pytest.approx(math.radians(35.0))


@pytest.mark.parametrize(("field", "value"), [("a", 0.0), ("b", -1.0), ("c", math.nan),
                                              ("phi", (0.0, 0.0, 1.0))])
def test_bad_design_names_the_field(field, value):
    kwargs = {"a": 1.0, "b": 2.0, "c": 0.5, "d": 0.1, "e": 0.1, "r": 1.0, "phi": (0.0, 2.0, 4.0)}
    kwargs[field] = value
    with pytest.raises(ValueError, match=field):
        Delta(**kwargs)


def test_bad_inputs_name_the_argument():
    delta = Delta.stamper_table31()
    with pytest.raises(ValueError, match="theta"):
        fk(delta, [0.1, 0.2])
    with pytest.raises(ValueError, match="modes"):
        ik(delta, [0.0, 0.0, 5.0], (0, 4, 0))
