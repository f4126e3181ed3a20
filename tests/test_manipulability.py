"""The manipulability omega every mechanism maps (method.md §2.11, issue 27).

omega = det Â det B̂, with the velocity constraints A xdot = B qdot scaled row by row so that
the translational part of A's row i is the unit direction of distal link (leg) i, must vanish at
every singularity type a mechanism has. Oracles: paths of poses toward singular poses found
analytically (a leg straight, a distal link perpendicular to its rail, the arm straight) or by
bisection on det A, walked in steps of a configuration distance eps (omega must fall to 0
linearly in eps, while the former det J, ``det_j_at``, blows up where it did); and det Â det B̂
built from central finite differences of each mechanism's loop-closure equations, written here
from the geometry, on random usable poses. Each value is checked through the map kernel, the
mechanism's ``manipulability_at`` and its NumPy references (``reachable_manipulability``,
``pose_layer``).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from samm import mechanisms
from samm.mechanisms import _dispatch
from samm.mechanisms.base import MechanismBase
from samm.mechanisms.fivebar import FiveBar
from samm.mechanisms.fivebar import implicit_jacobians as fivebar_ab
from samm.mechanisms.prr3 import Prr3, rails
from samm.mechanisms.prr3 import implicit_jacobians as prr3_ab
from samm.mechanisms.prr3 import plate_joints as prr3_plate
from samm.mechanisms.rpr3 import Rpr3
from samm.mechanisms.rpr3.kinematics import plate_joints as rpr3_plate
from samm.mechanisms.rrr3 import Rrr3, base_joints
from samm.mechanisms.rrr3 import implicit_jacobians as rrr3_ab
from samm.mechanisms.rrr3 import plate_joints as rrr3_plate
from samm.mechanisms.serial2r import Serial2R

EPS = 10.0 ** -np.arange(2, 6)  # configuration distances to the singular pose, 1e-2 ... 1e-5


def _kernel(mech, pose):
    """(usable, omega) of the map kernel at one pose."""
    p = np.ascontiguousarray(mech.params)
    phi = float(pose[2]) if len(pose) > 2 else 0.0
    table = _dispatch.prepare(mech.kernel_id, p, np.array([phi]))
    ok, w = _dispatch.point(mech.kernel_id, p, table, 0, float(pose[0]), float(pose[1]), phi)
    return bool(ok), float(w)


def _pose_arg(mech, pose):
    return np.asarray(pose[:len(mech.pose)], dtype=np.float64)


def _every_omega(mech, pose) -> float:
    """omega at ``pose`` through the kernel, manipulability_at and both NumPy references, which
    must agree (and find the pose usable)."""
    ok, w = _kernel(mech, pose)
    full = np.array([*pose[:2], pose[2] if len(pose) > 2 else 0.0])
    ok_ref, w_ref = mech.reachable_manipulability(full[None] if mech.type != "fivebar"
                                                  else full[None, :2])
    layer = mech.pose_layer("det_j", full[None] if mech.type != "fivebar" else full[None, :2])
    at = mech.manipulability_at(_pose_arg(mech, pose))
    assert ok, pose
    assert bool(ok_ref[0]), pose
    # independent arithmetic: near a type-1 singularity a square root of a difference of
    # squares carries ~1e-16 / eps^2 of relative rounding
    assert w == pytest.approx(at, rel=1e-5)
    assert w_ref[0] == pytest.approx(at, rel=1e-5)
    assert layer[0] == pytest.approx(at, rel=1e-5)
    return w


def _check_path(mech, poses, eps, *, old_blows_up: bool):
    """omega along poses at distances eps (decreasing) from a singular pose: every evaluation
    agrees, |omega| decreases monotonically to a small value, proportionally to eps, and the
    former det J blows up (or not) as stated."""
    w = np.array([_every_omega(mech, p) for p in poses])
    a = np.abs(w)
    assert np.all(np.diff(a) < 0), a
    ratio = a / eps
    # first order: omega / eps tends to a nonzero constant, its steps shrinking with eps
    assert ratio[-1] > 0
    assert ratio[-1] == pytest.approx(ratio[-2], rel=0.05)
    steps = np.abs(np.diff(ratio))
    assert steps[-1] <= 0.2 * steps[-2] + 1e-6 * ratio[-1]
    assert a[-1] < 2e-3 * a[0]
    old = np.array([mech.det_j_at(_pose_arg(mech, p)) for p in poses])
    if old_blows_up:
        # the former det J diverges here ...
        assert abs(old[-1]) > 0.5 * eps[0] / eps[-1] * abs(old[0])
        # ... like 1 / eps
        assert np.abs(old[-2:]) * eps[-2:] == pytest.approx([abs(old[-1]) * eps[-1]] * 2,
                                                             rel=1e-3)
    else:
        assert abs(old[-1]) < 1e-2 * abs(old[0])  # it vanished here too
    return w, old


def _with_assembly(mech, pose):
    """The design with the assembly mode (sign det A) of ``pose``, margins off."""
    table = mech.to_table()
    if mech.type == "fivebar":
        q = mech.ik(pose[:2])
        a, _ = fivebar_ab(mech, pose[:2], q)
    elif mech.type == "rrr3":
        q = mech.ik(pose)
        a, _ = rrr3_ab(mech, pose, q)
    else:
        q = mech.ik(pose)
        a, _ = prr3_ab(mech, pose, q)
    table["assembly_mode"] = "+" if np.linalg.det(a) > 0 else "-"
    table["min_transmission"] = 0.0
    return type(mech).from_table(table)


def _det_a(mech, pose) -> float:
    """det A at ``pose`` in the design's working mode (NaN out of reach)."""
    q = mech.ik(pose[:len(mech.pose)])
    if not np.all(np.isfinite(q)):
        return math.nan
    fn = {"fivebar": fivebar_ab, "rrr3": rrr3_ab, "prr3": prr3_ab}[mech.type]
    a, _ = fn(mech, np.asarray(pose[:len(mech.pose)]), q)
    return float(np.linalg.det(a))


def _bisect(f, lo: float, hi: float) -> float:
    """A root of f in [lo, hi] (f(lo), f(hi) of opposite signs) to rounding."""
    flo = f(lo)
    assert flo * f(hi) < 0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        fm = f(mid)
        if fm == 0.0 or mid in (lo, hi):
            return mid
        if (fm > 0) == (flo > 0):
            lo, flo = mid, fm
        else:
            hi = mid
    return 0.5 * (lo + hi)


# ---- paths toward each singularity type ------------------------------------------------------
def test_serial2r_omega_is_det_j_and_vanishes_with_theta2():
    arm = Serial2R(a1=2.0, a2=1.0)
    poses = [np.array([2.0 * math.cos(0.4) + math.cos(0.4 + e),
                       2.0 * math.sin(0.4) + math.sin(0.4 + e)]) for e in EPS]
    w, old = _check_path(arm, poses, EPS, old_blows_up=False)
    at = np.array([arm.manipulability_at(p) for p in poses])
    np.testing.assert_array_equal(at, old)  # the same function: omega is det J
    assert w / EPS == pytest.approx(2.0 * np.sin(EPS) / EPS, rel=1e-4)


def test_rpr3_omega_is_the_thesis_det_j_and_vanishes_at_type_2():
    mech = Rpr3(base_q=(2.2, 0.0), base_r=(2.2, 2.2), d_min=0.01, d_max=100.0)
    y, phi = 1.0, 0.2
    f = lambda x: mech.det_j_at([x, y, phi])  # noqa: E731
    xs = np.linspace(-3.0, 5.0, 161)
    vals = np.array([f(x) for x in xs])
    i = int(np.flatnonzero(np.sign(vals[:-1]) != np.sign(vals[1:]))[0])
    x0 = _bisect(f, xs[i], xs[i + 1])
    side = xs[i] if abs(vals[i]) > 0 else xs[i + 1]
    s = math.copysign(1.0, side - x0)
    poses = [np.array([x0 + s * e, y, phi]) for e in EPS]
    _, old = _check_path(mech, poses, EPS, old_blows_up=False)
    at = np.array([mech.manipulability_at(p) for p in poses])
    np.testing.assert_array_equal(at, old)  # the thesis's det J, bit for bit
    _, ref = mech.reachable_manipulability(np.array(poses))
    np.testing.assert_array_equal(ref, old)
    np.testing.assert_array_equal(mech.pose_layer("det_j", np.array(poses)), old)


def test_fivebar_omega_vanishes_with_a_leg_straight_and_folded():
    bar = FiveBar(d=0.02, l1=0.05, l2=0.05, L1=0.07, L2=0.07)
    for folded in (False, True):
        # leg 1 with its elbow angle eps from straight (pi) or folded (0), toward 60 degrees
        r = [math.sqrt(0.05 ** 2 + 0.07 ** 2 + (-2 if folded else 2) * 0.05 * 0.07
                       * math.cos(e)) for e in EPS]
        beta = math.radians(70.0 if folded else 60.0)
        poses = [np.array([ri * math.cos(beta), ri * math.sin(beta)]) for ri in r]
        mech = _with_assembly(bar, poses[-1])
        w, _ = _check_path(mech, poses, EPS, old_blows_up=False)
        # omega = det A b1 b2 / (L1 L2)^2 with b1 = l1 L1 sin(alpha_1) -> +-l1 L1 eps
        a, b = fivebar_ab(mech, poses[-1], mech.ik(poses[-1]))
        expect = np.linalg.det(a) * 0.05 * 0.07 * b[1, 1] / (0.07 * 0.07) ** 2
        assert abs(w[-1]) / EPS[-1] == pytest.approx(abs(expect), rel=1e-5)


def test_fivebar_omega_vanishes_with_the_distal_links_aligned():
    # working mode "++" (both elbows on one hand): det A changes sign inside the legs' reach
    bar = FiveBar(d=0.02, l1=0.05, l2=0.05, L1=0.07, L2=0.07, working_mode="++",
                  min_transmission=0.0)
    x = 0.05  # off the symmetric line: a generic crossing of det A = 0
    f = lambda y: _det_a(bar, [x, y])  # noqa: E731
    ys = np.linspace(-0.05, 0.08, 261)
    vals = np.array([f(y) for y in ys])
    good = np.isfinite(vals[:-1]) & np.isfinite(vals[1:])
    i = int(np.flatnonzero(good & (np.sign(vals[:-1]) != np.sign(vals[1:])))[0])
    y0 = _bisect(f, ys[i], ys[i + 1])
    above = ys[i + 1] if vals[i + 1] > 0 else ys[i]
    s = math.copysign(1.0, above - y0)
    poses = [np.array([x, y0 + s * 0.01 * e]) for e in EPS]
    mech = _with_assembly(bar, poses[0])
    w, old = _check_path(mech, poses, EPS, old_blows_up=True)  # det B / det A did
    # omega = det J tau^2, tau = det A / (L1 L2)
    for p, wi, oi in zip(poses, w, old, strict=True):
        assert wi == pytest.approx(oi * (_det_a(mech, p) / 0.07 ** 2) ** 2, rel=1e-9)


def _rrr3_demo(**kw):
    return Rrr3(base_radius=6.0, plate_radius=2.0 / math.sqrt(3.0), l1=4.0, l2=4.0, **kw)


def test_rrr3_omega_vanishes_with_a_leg_straight_and_folded():
    phi = 0.1
    for folded in (False, True):
        if folded:  # leg 1 folds (reach l1 - l2 = 1) near its motor, the others still reach
            mech = Rrr3(base_radius=3.0, plate_radius=2.0 / math.sqrt(3.0), l1=4.0, l2=3.0,
                        min_transmission=0.0)
            a = base_joints(mech)[0]
            c = a - 1.5 * a / np.linalg.norm(a)
            p0 = np.array([*(c - mech.plate_radius * np.array(
                [math.cos(phi + math.radians(210.0)), math.sin(phi + math.radians(210.0))])),
                phi])
        else:
            mech = _rrr3_demo(min_transmission=0.0)
            p0 = np.array([0.5, 0.3, phi])
            a = base_joints(mech)[0]
        c = rrr3_plate(mech, p0)[0]
        e = (c - a) / np.linalg.norm(c - a)
        r0 = np.linalg.norm(c - a)
        sign = -2.0 if folded else 2.0
        l1, l2 = mech.l1, mech.l2
        r = np.sqrt(l1 ** 2 + l2 ** 2 + sign * l1 * l2 * np.cos(EPS))
        poses = [np.array([*(p0[:2] + (ri - r0) * e), phi]) for ri in r]
        mech = _with_assembly(mech, poses[-1])
        w, _ = _check_path(mech, poses, EPS, old_blows_up=False)
        # b_1 / (l1 l2) = sin of the elbow angle: omega / eps -> det Â b̂_2 b̂_3 (the same
        # pose limit), each factor from the implicit Jacobians at the last pose
        aa, bb = rrr3_ab(mech, poses[-1], mech.ik(poses[-1]))
        expect = (np.linalg.det(aa / l2) * bb[1, 1] * bb[2, 2] / (l1 * l2) ** 2)
        assert abs(w[-1]) / EPS[-1] == pytest.approx(abs(expect), rel=1e-5)


def test_rrr3_omega_vanishes_at_type_2_where_det_j_diverged():
    """rrr3-demo's base design at (0.5, 0.3) in: type 2 at phi = 41.0098 degrees, where the
    former det J = det B / det A was -9.1e6 at 1e-4 degrees from it."""
    mech = _rrr3_demo(min_transmission=0.0)
    f = lambda phi: _det_a(mech, [0.5, 0.3, phi])  # noqa: E731
    phi0 = _bisect(f, math.radians(30.0), math.radians(50.0))
    assert math.degrees(phi0) == pytest.approx(41.0098, abs=1e-4)
    s = math.copysign(1.0, math.radians(30.0) - phi0)
    poses = [np.array([0.5, 0.3, phi0 + s * e]) for e in EPS]
    mech = _with_assembly(mech, poses[0])
    _check_path(mech, poses, EPS, old_blows_up=True)
    old = mech.det_j_at([0.5, 0.3, phi0 + s * math.radians(1e-4)])
    assert old == pytest.approx(-9.1e6, rel=0.02)


def _prr3(**kw):
    return Prr3(base_radius=5.0, plate_radius=2.0 / math.sqrt(3.0), l=6.0, rho_min=-30.0,
                rho_max=30.0, **kw)


def test_prr3_omega_vanishes_with_a_distal_link_perpendicular_to_its_rail():
    mech = _prr3(min_transmission=0.0)
    phi = 0.1
    p0 = np.array([0.3, -0.2, phi])
    a, d = rails(mech)
    c = prr3_plate(mech, p0)[0]
    v = c - a[0]
    n0 = float(v[0] * d[0, 1] - v[1] * d[0, 0])
    m = np.array([d[0, 1], -d[0, 0]])  # moving C_1 by t m changes n = v x d by t
    target = math.copysign(1.0, n0) * mech.l * np.cos(EPS)
    poses = [np.array([*(p0[:2] + (t - n0) * m), phi]) for t in target]
    mech = _with_assembly(mech, poses[-1])
    w, _ = _check_path(mech, poses, EPS, old_blows_up=True)  # det A / det B did
    # b_1 / l = cos of the distal link to its rail = sin(eps)
    aa, bb = prr3_ab(mech, poses[-1], mech.ik(poses[-1]))
    expect = np.linalg.det(aa / mech.l) * bb[1, 1] * bb[2, 2] / mech.l ** 2
    assert abs(w[-1]) / EPS[-1] == pytest.approx(abs(expect), rel=1e-5)


def test_prr3_omega_vanishes_at_type_2():
    mech = _prr3(min_transmission=0.0)
    f = lambda phi: _det_a(mech, [0.5, 0.3, phi])  # noqa: E731
    phis = np.radians(np.linspace(-80.0, 80.0, 321))
    vals = np.array([f(p) for p in phis])
    good = np.isfinite(vals[:-1]) & np.isfinite(vals[1:])
    i = int(np.flatnonzero(good & (np.sign(vals[:-1]) != np.sign(vals[1:])))[0])
    phi0 = _bisect(f, phis[i], phis[i + 1])
    s = math.copysign(1.0, phis[i] - phi0)
    poses = [np.array([0.5, 0.3, phi0 + s * e]) for e in EPS]
    mech = _with_assembly(mech, poses[0])
    _check_path(mech, poses, EPS, old_blows_up=False)  # det A / det B vanished here too


# ---- omega = det Â det B̂ from finite differences of the closures -------------------------
def _closures(mech):
    """(f(x, q), the actuators of x, unit-length row scaling of B̂ beyond Â's): the loop
    closures f_i(x, q) = 0 written from the geometry, independently of the implicit Jacobians,
    and each mechanism's extra normalization of B̂ (the 3-RRR's 1/l1)."""
    if mech.type == "serial2r":
        def f(x, q):
            return x[:2] - np.array([mech.a1 * math.cos(q[0]) + mech.a2 * math.cos(q[0] + q[1]),
                                     mech.a1 * math.sin(q[0]) + mech.a2 * math.sin(q[0] + q[1])])
        return f, 1.0
    if mech.type == "rpr3":
        bases = np.array([mech.base_p, mech.base_q, mech.base_r])

        def f(x, q):
            c = rpr3_plate(mech, x)
            return np.sum((c - bases) ** 2, axis=-1) - q ** 2
        return f, 1.0
    if mech.type == "fivebar":
        def f(x, q):
            o = np.array([[0.0, 0.0], [mech.d, 0.0]])
            lp = np.array([mech.l1, mech.l2])
            e = o + lp[:, None] * np.column_stack([np.cos(q), np.sin(q)])
            return np.sum((x[:2] - e) ** 2, axis=-1) - np.array([mech.L1, mech.L2]) ** 2
        return f, 1.0
    if mech.type == "rrr3":
        def f(x, q):
            e = base_joints(mech) + mech.l1 * np.column_stack([np.cos(q), np.sin(q)])
            return np.sum((rrr3_plate(mech, x) - e) ** 2, axis=-1) - mech.l2 ** 2
        return f, 1.0 / mech.l1
    if mech.type == "prr3":
        a, d = rails(mech)

        def f(x, q):
            return np.sum((prr3_plate(mech, x) - a - q[:, None] * d) ** 2, axis=-1) - mech.l ** 2
        return f, 1.0
    raise AssertionError(mech.type)


def _fd_omega(mech, x, q) -> float:
    f, extra = _closures(mech)
    n = len(x)
    h = 1e-6
    a = np.empty((n, n))
    b = np.empty((n, n))
    for j in range(n):
        dx = np.zeros(n)
        dx[j] = h
        a[:, j] = (f(x + dx, q) - f(x - dx, q)) / (2 * h)
        dq = np.zeros(n)
        dq[j] = h
        b[:, j] = -(f(x, q + dq) - f(x, q - dq)) / (2 * h)
    # scale each row so that the translational part of A's row is a unit vector
    s = 1.0 / np.linalg.norm(a[:, :2], axis=1)
    if mech.type == "serial2r":  # A = I already (unit rows): nothing to scale
        s = np.ones(n)
    return float(np.linalg.det(s[:, None] * a) * np.linalg.det(s[:, None] * b) * extra ** n)


DESIGNS = [
    Serial2R(a1=2.0, a2=1.0),
    Rpr3(base_q=(2.2, 0.0), base_r=(2.2, 2.2)),
    FiveBar(d=0.02, l1=0.05, l2=0.06, L1=0.07, L2=0.08, min_transmission=0.0),
    Rrr3(base_radius=6.0, plate_radius=1.2, l1=4.0, l2=3.5, min_transmission=0.0),
    Rrr3(base_radius=6.0, plate_radius=1.2, l1=4.0, l2=3.5, working_mode="+-+",
         assembly_mode="+", min_transmission=0.0),
    Prr3(base_radius=5.0, plate_radius=1.2, l=6.0, rail_angle=math.radians(75.0),
         rho_min=-8.0, rho_max=8.0, min_transmission=0.0),
]


@pytest.mark.parametrize("mech", DESIGNS, ids=lambda m: m.type)
def test_omega_is_det_a_hat_times_det_b_hat_from_finite_differences(mech):
    rng = np.random.default_rng(27)
    cx, cy = mech.grid_center()
    h = mech.grid_half_width()
    n = 4000
    poses = np.column_stack([cx + h * rng.uniform(-1, 1, n), cy + h * rng.uniform(-1, 1, n),
                             rng.uniform(-0.4, 0.4, n)])
    arg = poses if len(mech.pose) == 3 else poses[:, :2]
    ok, w = mech.reachable_manipulability(arg)
    idx = np.flatnonzero(ok)[:25]
    assert len(idx) >= 10
    layer = mech.pose_layer("det_j", arg[idx])
    for i, lw in zip(idx, layer, strict=True):
        x = arg[i]
        q = np.asarray(mech.ik(x), dtype=np.float64)
        expect = _fd_omega(mech, x, q)
        assert w[i] == pytest.approx(expect, rel=1e-6)
        assert lw == pytest.approx(expect, rel=1e-6)
        assert mech.manipulability_at(x) == pytest.approx(expect, rel=1e-6)
        k_ok, kw = _kernel(mech, poses[i])
        assert k_ok
        assert kw == pytest.approx(expect, rel=1e-6)
        # the sign that splits the workspaces is det J's, as before
        assert np.sign(kw) == np.sign(mech.det_j_at(x))


def test_every_mechanism_documents_and_implements_its_omega():
    for name, cls in mechanisms.registered_mechanisms().items():
        assert cls.manipulability_doc.startswith("omega = "), name
        assert cls.manipulability_at is not MechanismBase.manipulability_at, name
        assert cls.det_j_length_power in ((3,) if cls.spatial else (1, 2)), name
    assert Rrr3.det_j_length_power == 1  # omega is a length, like the 3-RPR's
    assert FiveBar.det_j_length_power == 2  # omega is a length², like det J
