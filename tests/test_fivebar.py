"""The five-bar pantograph: its kinematics against independent oracles, its map kernels against
the NumPy reference, and the Haply software's conventions."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from samm import maps
from samm.errors import ConfigError, MechanismTypeError, SingularPoseError
from samm.mechanisms import _dispatch, mechanism_from_table
from samm.mechanisms.fivebar import (
    ASSEMBLY_MODES,
    WORKING_MODES,
    FiveBar,
    _kernels,
    forward_kinematics,
    implicit_jacobians,
    inverse_kinematics,
    jacobian,
    manipulability,
)
from samm.mechanisms.serial2r import Serial2R

MODES = list(itertools.product(WORKING_MODES, ASSEMBLY_MODES))


def _bar(**kw):
    base = {"d": 0.04, "l1": 0.07, "l2": 0.08, "L1": 0.09, "L2": 0.1}
    return FiveBar(**(base | kw))


def _constraints(bar, p, q):
    """F_i(x, q) = |P - A_i(q_i)|^2 - L_i^2, written out from the frame (the oracle)."""
    a1 = np.array([bar.l1 * math.cos(q[0]), bar.l1 * math.sin(q[0])])
    a2 = np.array([bar.d + bar.l2 * math.cos(q[1]), bar.l2 * math.sin(q[1])])
    return np.array([np.sum((p - a1) ** 2) - bar.L1**2, np.sum((p - a2) ** 2) - bar.L2**2])


def _mode_of(bar, p, q):
    """(working mode, assembly mode) of a handle point and motor angles, from the cross
    products written out directly."""
    o = [np.zeros(2), np.array([bar.d, 0.0])]
    a = [np.array([bar.l1 * math.cos(q[0]), bar.l1 * math.sin(q[0])]),
         np.array([bar.d + bar.l2 * math.cos(q[1]), bar.l2 * math.sin(q[1])])]

    def cross(u, v):
        return u[0] * v[1] - u[1] * v[0]

    b = [cross(a[i] - o[i], p - a[i]) for i in range(2)]
    det_a = cross(p - a[0], p - a[1])
    return ("+" if b[0] > 0 else "-") + ("+" if b[1] > 0 else "-"), "+" if det_a > 0 else "-"


def _random_points(rng, bar, n):
    return np.column_stack([rng.uniform(-0.1, 0.14, n), rng.uniform(-0.15, 0.18, n)])


def test_the_constructor_names_the_bad_field():
    with pytest.raises(ConfigError, match="l1"):
        _bar(l1=0.0)
    with pytest.raises(ConfigError, match="d = -1"):
        _bar(d=-1.0)
    with pytest.raises(ConfigError, match="working_mode"):
        _bar(working_mode="+")
    with pytest.raises(ConfigError, match="assembly_mode"):
        _bar(assembly_mode="up")
    with pytest.raises(ConfigError, match="min_transmission"):
        _bar(min_transmission=1.0)
    with pytest.raises(ConfigError, match="unknown key"):
        mechanism_from_table({"type": "fivebar", "d": 0, "l1": 1, "l2": 1, "L1": 1, "L2": 1,
                              "a1": 2})
    with pytest.raises(ConfigError, match="L2"):
        mechanism_from_table({"type": "fivebar", "d": 0, "l1": 1, "l2": 1, "L1": 1})
    bar = _bar(working_mode="++", assembly_mode="-", min_transmission=0.3)
    assert mechanism_from_table(bar.to_table()) == bar
    assert bar.describe("m") == "d=0.04, l=(0.07, 0.08), L=(0.09, 0.1) m, modes ++/-"
    assert FiveBar.describe_row({"d": 0.04, "l1": 0.07, "l2": 0.08, "L1": 0.09, "L2": 0.1},
                                "m") == "d = 0.04, l = (0.07, 0.08), L = (0.09, 0.1) m"


def test_functions_refuse_another_mechanism():
    arm = Serial2R(a1=1.0, a2=1.0)
    for f, args in ((inverse_kinematics, ([0.0, 1.0],)), (forward_kinematics, ([0.0, 1.0],)),
                    (jacobian, ([0.0, 1.0], [0.0, 1.0])),
                    (manipulability, ([0.0, 1.0], [0.0, 1.0]))):
        with pytest.raises(MechanismTypeError, match="needs a five-bar pantograph"):
            f(arm, *args)


@pytest.mark.parametrize("mode", WORKING_MODES)
def test_ik_puts_each_leg_at_its_length_in_the_asked_working_mode(mode, rng):
    bar = _bar()
    pts = _random_points(rng, bar, 400)
    q = inverse_kinematics(bar, pts, mode)
    ok = np.all(np.isfinite(q), axis=1)
    assert 50 < ok.sum() < 400
    for p, qi in zip(pts[ok], q[ok], strict=True):
        np.testing.assert_allclose(_constraints(bar, p, qi), 0.0, atol=1e-14)
        assert _mode_of(bar, p, qi)[0] == mode
    # out of reach: a leg's distance from its motor outside [|l - L|, l + L]
    r1 = np.hypot(pts[:, 0], pts[:, 1])
    r2 = np.hypot(pts[:, 0] - bar.d, pts[:, 1])
    reach = ((r1 <= bar.l1 + bar.L1) & (r1 >= bar.L1 - bar.l1)
             & (r2 <= bar.l2 + bar.L2) & (r2 >= bar.L2 - bar.l2))
    np.testing.assert_array_equal(ok, reach)


@pytest.mark.parametrize(("mode", "assembly"), MODES)
def test_fk_of_ik_returns_the_point_over_every_mode(mode, assembly, rng):
    bar = _bar(working_mode=mode, assembly_mode=assembly)
    pts = _random_points(rng, bar, 300)
    seen = 0
    for p in pts:
        q = bar.ik(p)
        if not np.all(np.isfinite(q)):
            continue
        sol = bar.fk(q)
        assert len(sol) == 2  # the legs reach p, so both circles meet: two assembly modes
        k = int(np.argmin(np.linalg.norm(sol.poses - p, axis=1)))
        np.testing.assert_allclose(sol.poses[k], p, atol=1e-13)
        # every FK solution is verified by IK in its own working mode, with its own det J
        for x, det in zip(sol.poses, sol.det_j, strict=True):
            w, _ = _mode_of(bar, x, q)
            np.testing.assert_allclose(inverse_kinematics(bar, x, w), q, atol=1e-10)
            np.testing.assert_allclose(_constraints(bar, x, q), 0.0, atol=1e-14)
            assert det == pytest.approx(float(np.linalg.det(jacobian(bar, x, q))), rel=1e-9)
        # the design's assembly mode comes first
        assert _mode_of(bar, sol.poses[0], q)[1] == assembly
        seen += 1
    assert seen > 30


def test_assembly_mode_counts_match_brute_force(rng):
    """0, 1 or 2 handle points: the sign changes of |X - A2| - L2 around the circle of A1."""
    bar = _bar(d=0.1, L1=0.05, L2=0.06)  # elbows near and far: 0 and 2 both occur
    t = np.linspace(0.0, 2 * math.pi, 200_001)
    counts = {0: 0, 2: 0}
    for q in rng.uniform(-math.pi, math.pi, (150, 2)):
        a1 = np.array([bar.l1 * math.cos(q[0]), bar.l1 * math.sin(q[0])])
        a2 = np.array([bar.d + bar.l2 * math.cos(q[1]), bar.l2 * math.sin(q[1])])
        circle = a1 + bar.L1 * np.column_stack([np.cos(t), np.sin(t)])
        g = np.hypot(*(circle - a2).T) - bar.L2
        brute = int(np.count_nonzero(np.sign(g[1:]) != np.sign(g[:-1])))
        got = len(bar.fk(q))
        assert got == brute, q
        counts[got] = counts.get(got, 0) + 1
    assert counts[0] > 5
    assert counts[2] > 5


def test_both_implicit_jacobians_match_finite_differences(rng):
    bar = _bar()
    h = 1e-7
    n = 0
    for p in _random_points(rng, bar, 60):
        q = bar.ik(p)
        if not np.all(np.isfinite(q)):
            continue
        a, b = implicit_jacobians(bar, p, q)
        # F(x, q) = 0 differentiates to dF/dx xdot + dF/dq qdot = 0, i.e. A = dF/dx / 2 and
        # B = -dF/dq / 2
        dfdx = np.column_stack([(_constraints(bar, p + e, q) - _constraints(bar, p - e, q))
                                / (2 * h) for e in h * np.eye(2)])
        dfdq = np.column_stack([(_constraints(bar, p, q + e) - _constraints(bar, p, q - e))
                                / (2 * h) for e in h * np.eye(2)])
        np.testing.assert_allclose(a, dfdx / 2, atol=1e-8)
        np.testing.assert_allclose(b, -dfdq / 2, atol=1e-8)
        assert b[0, 1] == b[1, 0] == 0.0
        # J = dx/dq: finite differences of the forward kinematics in the same assembly mode
        k = 0 if np.linalg.det(a) > 0 else 1
        dx = np.column_stack([(forward_kinematics(bar, q + e)[k]
                               - forward_kinematics(bar, q - e)[k]) / (2 * h)
                              for e in h * np.eye(2)])
        np.testing.assert_allclose(jacobian(bar, p, q), dx, atol=1e-7)
        assert float(manipulability(bar, p, q)) == pytest.approx(np.linalg.det(dx), rel=1e-6)
        n += 1
    assert n > 10


def test_singularities_of_both_types_are_reported():
    # type 1: with d = 1 and l = L = 1 leg 1 is straight at 2 (cos 60, sin 60): det B = 0
    bar = FiveBar(d=1.0, l1=1.0, l2=1.0, L1=1.0, L2=1.0)
    p = np.array([1.0, math.sqrt(3.0)])
    a, b = implicit_jacobians(bar, p, bar.ik(p))
    assert np.linalg.det(b) == pytest.approx(0.0, abs=1e-7)
    assert abs(np.linalg.det(a)) > 0.5
    with pytest.raises(SingularPoseError, match="type-1"):
        bar.wrench_from_forces(p, [1.0, 1.0])
    assert bar.det_j_at(p) == pytest.approx(0.0, abs=1e-7)
    # type 2: with d = 2 and l = L = 1, mode "-+" reaches (1, 1) with the elbows at (0, 1) and
    # (2, 1): the distal links are aligned, det A = 0
    bar = FiveBar(d=2.0, l1=1.0, l2=1.0, L1=1.0, L2=1.0)
    p = np.array([1.0, 1.0])
    q = bar.ik(p)
    np.testing.assert_allclose(q, [math.pi / 2, math.pi / 2], atol=1e-12)
    a, _ = implicit_jacobians(bar, p, q)
    assert np.linalg.det(a) == pytest.approx(0.0, abs=1e-12)
    with pytest.raises(SingularPoseError, match="type-2"):
        bar.wrench_from_forces(p, [1.0, 1.0])
    ok, _ = bar.reachable_manipulability(np.array([[1.0, 1.0, 0.0], [1.0, 1.02, 0.0],
                                                   [1.0, 1.5, 0.0]]))
    # the type-2 margin (|sin| between the distal links >= 0.1) excludes its neighbourhood
    np.testing.assert_array_equal(ok, [False, False, True])
    table = _kernels.map_prepare(np.ascontiguousarray(bar.params), np.zeros(1))
    assert not _kernels.map_point(np.ascontiguousarray(bar.params), table, 0, 1.0, 1.02, 0.0)[0]


def test_statics_both_ways_balance_power(rng):
    bar = _bar()
    p = np.array([0.03, 0.11])
    j = bar.jacobian_at(p)
    f = rng.normal(size=2)
    tau = bar.forces_for_wrench(p, f)
    np.testing.assert_allclose(tau, j.T @ f, rtol=1e-14)
    np.testing.assert_allclose(bar.wrench_from_forces(p, tau), f, rtol=1e-10)
    qdot = rng.normal(size=2)
    assert tau @ qdot == pytest.approx(f @ (j @ qdot), rel=1e-12)


def test_tracking_follows_the_nearest_assembly_mode():
    bar = _bar()
    p = np.array([0.03, 0.11])
    q = bar.ik(p)
    sol = bar.fk(q)
    for x in sol.poses:
        got, status = bar.track_pose(q, x + 1e-3)
        assert status == 0
        np.testing.assert_allclose(got, x)
    # q = (180, 0) deg: elbows at (-0.07, 0) and (0.18, 0), further apart than L1 + L2
    got, status = _bar(d=0.1).track_pose([math.pi, 0.0], p)
    assert status == 1
    np.testing.assert_array_equal(got, p)


# -- Haply's software ([1] in samm.mechanisms.fivebar) ---------------------------------------
def _haply_handle(lp, big_l, d, th1, th2):
    """The handle of Haply's pantograph FK (UnityHAPI Pantagraph.cs), rewritten from its maths:
    the radical axis of the two distal circles, x = M y + N, put in the circle of A1 gives a
    quadratic in y whose larger root is the handle."""
    xa, ya = lp * math.cos(th1), lp * math.sin(th1)
    xb, yb = d + lp * math.cos(th2), lp * math.sin(th2)
    r, s = xa * xa + ya * ya, xb * xb + yb * yb
    m = (ya - yb) / (xb - xa)
    n = 0.5 * (s - r) / (xb - xa)
    qa, qb, qc = m * m + 1, 2 * (m * n - m * xa - ya), n * n - 2 * n * xa + r - big_l**2
    y = (-qb + math.sqrt(qb * qb - 4 * qa * qc)) / (2 * qa)
    return m * y + n, y


def _haply_jacobian(lp, big_l, d, th1, th2, x):
    """Haply's Jacobian (same source) from the distal links' angles phi_i (acos of their x
    direction), without its length factor lp."""
    phi1 = math.acos((x - lp * math.cos(th1)) / big_l)
    phi2 = math.acos((x - d - lp * math.cos(th2)) / big_l)
    s21, s12, s22 = math.sin(phi2 - phi1), math.sin(th1 - phi2), math.sin(th2 - phi2)
    return np.array([[-(math.sin(th1) * s21 + math.sin(phi1) * s12) / s21,
                      math.sin(phi1) * s22 / s21],
                     [(math.cos(th1) * s21 + math.cos(phi1) * s12) / s21,
                      -math.cos(phi1) * s22 / s21]])


def test_haply_pantograph_kinematics_are_reproduced():
    """Haply's defaults there: l = 0.05, L = 0.07, d = 0.02 m; angles in its frame."""
    lp, big_l, d = 0.05, 0.07, 0.02
    bar = FiveBar(d=d, l1=lp, l2=lp, L1=big_l, L2=big_l)  # default modes -+ / +
    n = 0
    for t1 in np.radians(np.arange(95.0, 175.0, 7.0)):
        for t2 in np.radians(np.arange(5.0, 85.0, 7.0)):
            x, y = _haply_handle(lp, big_l, d, t1, t2)
            sol = bar.fk([t1, t2])
            np.testing.assert_allclose(sol.poses[0], [x, y], rtol=0, atol=1e-15)
            if min(y - lp * math.sin(t1), y - lp * math.sin(t2)) > 0:  # acos's branch: handle
                j = jacobian(bar, sol.poses[0], [t1, t2])              # above both elbows
                np.testing.assert_allclose(j, lp * _haply_jacobian(lp, big_l, d, t1, t2, x),
                                           rtol=1e-9, atol=1e-15)
                n += 1
    assert n > 50


# -- map kernels against the NumPy reference ------------------------------------------------
@pytest.mark.parametrize(("mode", "assembly"), MODES)
def test_map_kernels_match_the_numpy_reference(mode, assembly):
    bar = _bar(working_mode=mode, assembly_mode=assembly, min_transmission=0.15)
    p = np.ascontiguousarray(bar.params)
    table = _kernels.map_prepare(p, np.zeros(1))
    xs = np.linspace(-0.16, 0.2, 61)
    ys = np.linspace(-0.18, 0.18, 61)
    pts = np.array([[x, y, 0.0] for y in ys for x in xs])
    ok, w = bar.reachable_manipulability(pts)
    cond = bar.pose_layer("conditioning", pts)
    x0, x1, y0, y1 = _kernels.map_box(p)
    assert 0 < ok.sum() < len(pts)  # (few in some modes: "-+" with "-" needs folded legs)
    consts = np.zeros(2)
    for (x, y, _), o, wi, ci in zip(pts, ok, w, cond, strict=True):
        got = _dispatch.point(bar.kernel_id, p, table, 0, x, y, 0.0)
        assert bool(got[0]) == bool(o), (x, y)
        # the reference goes through arccos, which loses digits where a leg is nearly straight
        # (det J -> 0): an absolute tolerance of 1e-7 of the scale l1 l2 of det J there
        assert got[1] == pytest.approx(wi, rel=1e-9, abs=1e-7 * bar.l1 * bar.l2)
        c = _kernels.layer_conditioning(p, table, consts, 0, x, y, 0.0)
        if o:
            assert c == pytest.approx(ci, rel=1e-9, abs=1e-7)  # 1/kappa -> 0 there too
            assert np.sign(wi) == (1 if mode in ("++", "--") else -1) * (
                1 if assembly == "+" else -1)  # det J keeps the modes' sign
            assert not _kernels.map_reject(p, table, x, y)
            lo, hi = _kernels.map_span(p, table, y)
            assert lo <= x <= hi
            assert x0 <= x <= x1
            assert y0 <= y <= y1
        else:
            assert math.isnan(c)


def test_phi_range_map_matches_the_reference():
    bar = FiveBar(d=0.038, l1=0.07, l2=0.07, L1=0.09, L2=0.09)
    kw = {"step": 0.004, "phi_min": 0.0, "phi_max": 0.0, "phi_step": 1.0, "threshold": 1e-3}
    fast = maps.phi_range_map(bar, **kw)
    ref = maps._phi_range_map_reference(bar, **kw)
    assert np.count_nonzero(fast.values) > 200
    np.testing.assert_array_equal(fast.values != 0, ref.values != 0)
    np.testing.assert_allclose(fast.values, ref.values, rtol=1e-9, atol=1e-7 * 0.07 * 0.07)
    # the device's working region above the motors is in the map, with its omega (method.md
    # §2.11): det J times the squared transmission det A / (L1 L2)
    ix = int(np.argmin(np.abs(fast.xs - 0.02)))
    iy = int(np.argmin(np.abs(fast.ys - 0.1)))
    x, y = fast.xs[ix], fast.ys[iy]
    assert fast.values[iy, ix] == pytest.approx(bar.manipulability_at([x, y]), rel=1e-9)
    a, _ = implicit_jacobians(bar, [x, y], bar.ik([x, y]))
    tau = np.linalg.det(a) / (bar.L1 * bar.L2)
    assert fast.values[iy, ix] == pytest.approx(bar.det_j_at([x, y]) * tau ** 2, rel=1e-9)


def test_the_symmetric_design_space():
    from samm.designs import design_space
    from samm.study import load_study

    study = load_study(preset="haply-2diy", overrides=[
        "design.space='symmetric'", "design.vary={}", "design.d_max=0.02", "design.l_step=0.015",
        "design.L_min=0.07", "design.L_max=0.08"])
    space = design_space(study)
    assert space.names == ("d", "l1", "l2", "L1", "L2")
    rows = {tuple(r) for r in space.values.tolist()}
    expected = {(d, lp, lp, ld, ld) for d in (0.0, 0.01, 0.02) for lp in (0.04, 0.055, 0.07)
                for ld in (0.07, 0.08)}
    assert rows == expected
    assert len(space) == 18
    bar = space.mechanism(5)
    assert bar.l1 == bar.l2
    assert bar.L1 == bar.L2
