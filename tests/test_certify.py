"""Certified workspaces (issue 34; method.md §3.5).

Oracles: exact rational arithmetic (:class:`fractions.Fraction`) and 40-digit decimal sines for
the interval operations (Hypothesis); the mechanism's own point evaluation for the conditions;
dense random sampling (100,000 poses a design) inside every certified region; and
counterexamples constructed on purpose (a threshold just above the region's sampled minimum of
|ω|, a leg limit that cuts the region between its grid points), each found with a pose the
mechanism's own evaluation rejects.
"""

from __future__ import annotations

import dataclasses
import json
import math
from decimal import Decimal, localcontext
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from samm.analysis.evaluation import evaluate
from samm.certify import branch_and_bound, certify_design, certify_workspace, region_boxes
from samm.certify import interval as iv
from samm.certify.expressions import conditions
from samm.certify.search import is_strict
from samm.cli import main
from samm.io.run import FinishedRun
from samm.runs import run_study
from samm.study import load_study

# ---------------------------------------------------------------- interval arithmetic
finite = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, allow_infinity=False)
unit = st.floats(min_value=0.0, max_value=1.0)


@st.composite
def intervals(draw, elements=finite):
    a, b = draw(elements), draw(elements)
    return min(a, b), max(a, b)


def _inside(lo, hi, t):
    """A point of [lo, hi] (the ends included), exact in floats."""
    x = lo + t * (hi - lo)
    return min(max(x, lo), hi)


def _contains(result, exact: Fraction) -> bool:
    lo, hi = float(result.lo), float(result.hi)
    return ((lo == -math.inf or Fraction(lo) <= exact)
            and (hi == math.inf or exact <= Fraction(hi)))


@settings(max_examples=300, deadline=None)
@given(intervals(), intervals(), unit, unit)
def test_arithmetic_encloses_the_exact_result(a, b, s, t):
    x, y = _inside(*a, s), _inside(*b, t)
    A, B = iv.Interval(*a), iv.Interval(*b)
    fx, fy = Fraction(x), Fraction(y)
    assert _contains(A + B, fx + fy)
    assert _contains(A - B, fx - fy)
    assert _contains(A * B, fx * fy)
    assert _contains(iv.sqr(A), fx * fx)
    assert float(iv.sqr(A).lo) >= 0.0
    if y != 0.0:
        assert _contains(A / B, fx / fy)
    if b[0] <= 0.0 <= b[1]:
        q = A / B
        assert float(q.lo) == -math.inf
        assert float(q.hi) == math.inf
    for end in (a[0], a[1]):  # the ends themselves: where rounding would show
        assert _contains(A * B, Fraction(end) * Fraction(b[1]))


@settings(max_examples=200, deadline=None)
@given(intervals(st.floats(min_value=0.0, max_value=1e6)), unit)
def test_sqrt_encloses(a, t):
    x = _inside(*a, t)
    r = iv.sqrt(iv.Interval(*a))
    lo, hi = Fraction(float(r.lo)), Fraction(float(r.hi))
    assert lo * lo <= Fraction(x) <= hi * hi


_PI = Decimal("3.14159265358979323846264338327950288419716939937510582097494459")


def _dsin(x: float) -> Decimal:
    """sin(x) to about 40 digits: reduced by a 60-digit pi, then its Taylor series."""
    with localcontext() as ctx:
        ctx.prec = 60
        d = Decimal(x)
        two_pi = 2 * _PI
        d -= two_pi * (d / two_pi).to_integral_value()
        term, total, n = d, d, 1
        while abs(term) > Decimal(10) ** -55:
            term = -term * d * d / ((2 * n) * (2 * n + 1))
            total += term
            n += 1
        return total


def _dsin_shift(x: float) -> Decimal:
    """cos(x) = sin(x + pi/2), the shift done in 60 digits (not in floats)."""
    with localcontext() as ctx:
        ctx.prec = 60
        d = Decimal(x) + _PI / 2
        two_pi = 2 * _PI
        d -= two_pi * (d / two_pi).to_integral_value()
        term, total, n = d, d, 1
        while abs(term) > Decimal(10) ** -55:
            term = -term * d * d / ((2 * n) * (2 * n + 1))
            total += term
            n += 1
        return total


_ORACLE = Decimal("1e-45")
angles = st.floats(min_value=-40.0, max_value=40.0, allow_nan=False)


@settings(max_examples=300, deadline=None)
@given(intervals(angles), unit)
def test_sin_cos_enclose_40_digit_values(a, t):
    x = _inside(*a, t)
    for fn, exact in ((iv.sin, _dsin), (iv.cos, _dsin_shift)):
        r = fn(iv.Interval(*a))
        for p in (a[0], x, a[1]):
            with localcontext() as ctx:  # _ORACLE: the oracle's own error (60 digits)
                ctx.prec = 80
                assert Decimal(float(r.lo)) - _ORACLE <= exact(p), (fn, a, p)
                assert exact(p) <= Decimal(float(r.hi)) + _ORACLE, (fn, a, p)


def test_sin_cos_range_reduction_over_wide_intervals():
    # pi/2 inside: the maximum 1 (an end's value would miss it); whole turns: [-1, 1]
    s = iv.sin(iv.Interval(np.array([1.0, 2.0 * math.pi * 10 + 1.0, -2.0, 0.0]),
                           np.array([2.0, 2.0 * math.pi * 10 + 2.0, -1.0, 7.0])))
    assert s.hi[0] == 1.0
    assert s.hi[1] == 1.0
    assert s.lo[2] == -1.0
    assert s.lo[3] == -1.0
    assert s.hi[3] == 1.0
    assert s.lo[0] < math.sin(1.0) < math.sin(2.0)
    assert s.lo[0] > math.sin(1.0) - 1e-14
    c = iv.cos(iv.Interval(np.array([3.0, -0.5]), np.array([3.5, 0.5])))
    assert c.lo[0] == -1.0
    assert c.hi[1] == 1.0
    assert c.lo[1] < math.cos(0.5)


def _toy(x, y):
    return iv.sin(x) * y - x / (iv.sqr(y) + 1.0) + iv.sqrt(iv.sqr(x) + iv.sqr(y)) * iv.cos(y)


@settings(max_examples=150, deadline=None)
@given(intervals(st.floats(-5, 5)), intervals(st.floats(-5, 5)), unit, unit)
def test_centred_form_encloses_point_values(a, b, s, t):
    lo, hi = np.array([[a[0], b[0]]]), np.array([[a[1], b[1]]])
    duals, centres = iv.variables(lo, hi)
    f = iv.mean_value(_toy(*duals), _toy(*centres), duals)
    natural = _toy(*duals).value
    assert f.lo[0] >= natural.lo[0]
    assert f.hi[0] <= natural.hi[0]
    x, y = _inside(*a, s), _inside(*b, t)
    point = _toy(iv.Interval(x), iv.Interval(y))  # a rigorous enclosure of f(x, y)
    assert point.lo <= f.hi[0]
    assert f.lo[0] <= point.hi
    # the gradient's enclosure holds a central difference at an interior point
    if (a[1] - a[0]) > 1e-3:
        x = min(max(x, a[0] + 1e-4), a[1] - 1e-4)
        g = (float(_toy(x + 1e-6, y)) - float(_toy(x - 1e-6, y))) / 2e-6
        gx = _toy(*duals).grad[0]
        assert gx.lo[0] - 1e-5 <= g <= gx.hi[0] + 1e-5


def test_centred_form_tightens_on_small_boxes():
    lo = np.array([[0.3, 0.7]])
    duals, centres = iv.variables(lo, lo + 1e-3)
    nat = _toy(*duals)
    f = iv.mean_value(nat, _toy(*centres), duals)
    gx, gy = np.meshgrid(np.linspace(0.3, 0.301, 101), np.linspace(0.7, 0.701, 101))
    values = _toy(gx, gy)
    sampled = values.max() - values.min()  # at most the true range's width
    assert f.lo[0] <= values.min()
    assert values.max() <= f.hi[0]
    assert f.width()[0] < 1.01 * sampled  # overestimation O(w²)
    assert nat.value.width()[0] > 2.0 * sampled  # the natural form's, O(w)


# --------------------------------------------------------------------- branch-and-bound
def test_branch_and_bound_outcomes():
    def conds(c):
        x, y = c
        return [("disc", iv.sqr(x) + iv.sqr(y) - 0.01)]

    def violates(p):
        return p[:, 0] ** 2 + p[:, 1] ** 2 - 0.01 < 0.0

    r = branch_and_bound(conds, violates, [[0.2, 0.2]], [[1.0, 1.0]])
    assert r.status == "certified"
    assert r.undecided_fraction == 0.0
    r = branch_and_bound(conds, violates, [[-0.5, 0.05]], [[1.0, 1.0]])
    assert r.status == "counterexample"
    assert violates(r.pose[None])[0]
    assert np.all(r.box[0] <= r.pose)
    assert np.all(r.pose <= r.box[1])
    # (x - 1/3)(x - 1/3) >= 0 holds everywhere with equality on a line: as a product (not
    # sqr), never proved next to it, never violated: undecided, the boxes left at the depth
    # limit about 2⁻ᵈᵉᵖᵗʰ of the volume (sqr's enclosure is never negative: certified)
    t = 1.0 / 3.0
    r = branch_and_bound(lambda c: [("square", iv.sqr(c[0] - t))],
                         lambda p: (p[:, 0] - t) ** 2 < 0.0, [[0.0, 0.0]], [[1.0, 1.0]])
    assert r.status == "certified"

    def tangent(c):
        return [("tangent", (c[0] - t) * (c[0] - t))]

    r = branch_and_bound(tangent, lambda p: (p[:, 0] - t) ** 2 < 0.0, [[0.0, 0.0]],
                         [[1.0, 1.0]], max_depth=12)
    assert r.status == "undecided"
    assert 0.0 < r.undecided_fraction <= 4 * 2.0 ** -6
    r = branch_and_bound(tangent, lambda p: (p[:, 0] - t) ** 2 < 0.0, [[0.0, 0.0]],
                         [[1.0, 1.0]], max_boxes=10)
    assert r.status == "undecided"
    assert r.boxes == 10


# ------------------------------------------------------------------- the 3-RPR's conditions
@pytest.fixture(scope="module")
def harris_study():
    return load_study(preset="harris2010")


def test_rpr3_conditions_match_the_mechanism(harris_study, rng):
    mech = harris_study.mechanism
    poses = np.c_[rng.uniform(-4, 8, 5000), rng.uniform(-4, 8, 5000), rng.uniform(-1, 2, 5000)]
    ok, w = mech.reachable_manipulability(poses)
    conds = {c[0]: c[1] for c in conditions(mech, tuple(poses.T), 1.0, 0.0)}
    np.testing.assert_allclose(conds["manipulability"], w, rtol=0, atol=1e-12)
    d = mech.ik(poses[0])
    assert math.isclose(conds["d1 >= d_min"][0], d[0] ** 2 - mech.d_min ** 2, abs_tol=1e-11)
    legs = np.all([conds[f"d{i} >= d_min"] >= 0 for i in (1, 2, 3)]
                  + [conds[f"d{i} <= d_max"] >= 0 for i in (1, 2, 3)], axis=0)
    assert np.array_equal(legs, ok)


PRESETS = ["serial2r-demo", "haply-2diy", "desktop-pantograph", "icube-pantograph",
           "rrr3-demo", "kotlarski2012-3rrr", "prr3-demo"]


@pytest.mark.parametrize("preset", PRESETS)
def test_conditions_match_the_mechanism(preset, rng):
    """Every mechanism's conditions hold exactly where its reachable_manipulability counts a
    pose usable, and its omega is the mechanism's (random poses over its handle grid)."""
    mech = load_study(preset=preset).mechanism
    (cx, cy), h = mech.grid_center(), mech.grid_half_width()
    n = 20_000
    poses = np.c_[rng.uniform(cx - h, cx + h, n), rng.uniform(cy - h, cy + h, n),
                  rng.uniform(-1.0, 1.0, n)]
    ok, w = mech.reachable_manipulability(poses)
    assert 0.01 < ok.mean() < 0.99
    coords = tuple(poses.T) if mech.has_orientation else tuple(poses[:, :2].T)
    with np.errstate(all="ignore"):
        conds = conditions(mech, coords, 1.0, 0.0)
    holds = np.ones(n, dtype=bool)
    for cond in conds[1:]:
        g = np.asarray(cond[1])
        holds &= (g > 0) if is_strict(cond) else (g >= 0)
    assert np.array_equal(holds, ok)
    np.testing.assert_allclose(np.asarray(conds[0][1])[ok], w[ok], rtol=0,
                               atol=1e-12 * max(1.0, float(np.abs(w).max())))


def _motor_angles(mech, poses):
    """The motor angles (n, k) of poses (n, d) in the design's working mode, NaN out of reach."""
    with np.errstate(all="ignore"):
        return np.asarray(mech.ik_batch(poses[:, :len(mech.pose)]), dtype=np.float64)


def _with_motor_limits(preset, leg, kind, rng):
    """The preset's design with motor ``leg``'s angle range cut to bind on its reachable poses:
    ``narrow`` its 25-75 % quantiles (a range under half a turn), ``wide`` the complement of
    that (over half a turn, crossing +-180 degrees where the angles do)."""
    mech = load_study(preset=preset).mechanism
    (cx, cy), h = mech.grid_center(), mech.grid_half_width()
    poses = np.c_[rng.uniform(cx - h, cx + h, 4000), rng.uniform(cy - h, cy + h, 4000),
                  rng.uniform(-1.0, 1.0, 4000)]
    ok, _ = mech.reachable_manipulability(poses)
    q = _motor_angles(mech, poses[ok])[:, leg]
    centre = math.atan2(np.mean(np.sin(q)), np.mean(np.cos(q)))
    rel = np.mod(q - centre + math.pi, 2 * math.pi) - math.pi  # about the mean direction
    a, b = (float(centre + t) for t in np.quantile(rel, [0.25, 0.75]))
    limits = (a, b) if kind == "narrow" else (b, a + 2 * math.pi)
    assert (limits[1] - limits[0] <= math.pi) == (kind == "narrow")
    return dataclasses.replace(mech, **{f"q{leg + 1}_limits": limits})


MOTOR_LIMITS = [("haply-2diy", 0, "narrow"), ("haply-2diy", 1, "wide"),
                ("desktop-pantograph", 0, "wide"), ("rrr3-demo", 1, "narrow"),
                ("rrr3-demo", 2, "wide")]


_MECHS = {name: load_study(preset=name).mechanism for name in PRESETS}
_MECHS.update({f"{p} q{leg + 1} {kind}": _with_motor_limits(p, leg, kind,
                                                           np.random.default_rng(leg))
               for p, leg, kind in MOTOR_LIMITS})


@settings(max_examples=80, deadline=None)
@given(st.sampled_from(sorted(_MECHS)), st.lists(unit, min_size=6, max_size=6),
       st.floats(1e-4, 0.2), st.integers(0, 2**32 - 1))
def test_condition_enclosures_hold_point_values(preset, u, size, seed):
    """Every condition's centred-form enclosure over a random box holds its value at random
    points of the box (the float evaluation, within its own rounding: 1e-12 of the scale)."""
    mech = _MECHS[preset]
    (cx, cy), h = mech.grid_center(), mech.grid_half_width()
    d = len(mech.pose)
    centre = np.array([cx + (2 * u[0] - 1) * h, cy + (2 * u[1] - 1) * h, 2 * u[2] - 1][:d])
    width = size * np.array([h, h, 1.0][:d]) * (0.1 + np.array(u[3:3 + d]))
    lo, hi = (centre - width)[None], (centre + width)[None]
    duals, centres = iv.variables(lo, hi)
    sign = 1.0 if u[5] < 0.5 else -1.0
    natural = conditions(mech, duals, sign, 0.1)
    at_c = conditions(mech, centres, sign, 0.1)
    points = _sample(lo, hi, 200, np.random.default_rng(seed))
    with np.errstate(all="ignore"):
        values = conditions(mech, tuple(points.T), sign, 0.1)
    for nat, cen, val in zip(natural, at_c, values, strict=True):
        e = iv.mean_value(nat[1], cen[1], duals)
        v = np.asarray(val[1])
        v = v[np.isfinite(v)]
        tol = 1e-12 * max(1.0, float(np.max(np.abs(v), initial=0.0)))
        assert np.all(e.lo[0] - tol <= v), (nat[0], e, v.min())
        assert np.all(v <= e.hi[0] + tol), (nat[0], e, v.max())


@pytest.mark.parametrize(("preset", "leg", "kind"), MOTOR_LIMITS)
def test_motor_limit_conditions_match_the_mechanism(preset, leg, kind, rng):
    """Motor angle ranges (read modulo a turn), narrower and wider than half a turn: the
    conditions hold exactly where the mechanism's own evaluation counts a pose usable, and the
    range excludes some poses that are usable without it."""
    mech = _with_motor_limits(preset, leg, kind, rng)
    free = dataclasses.replace(mech, **{f"q{leg + 1}_limits": None})
    (cx, cy), h = mech.grid_center(), mech.grid_half_width()
    n = 20_000
    poses = np.c_[rng.uniform(cx - h, cx + h, n), rng.uniform(cy - h, cy + h, n),
                  rng.uniform(-1.0, 1.0, n)]
    ok, _ = mech.reachable_manipulability(poses)
    ok_free, _ = free.reachable_manipulability(poses)
    assert 0.1 * ok_free.sum() < (ok_free & ~ok).sum() < 0.9 * ok_free.sum()
    coords = tuple(poses.T) if mech.has_orientation else tuple(poses[:, :2].T)
    with np.errstate(all="ignore"):
        conds = conditions(mech, coords, 1.0, 0.0)
    assert any(c[0].startswith(f"q{leg + 1} ") for c in conds)
    holds = np.ones(n, dtype=bool)
    for cond in conds[1:]:
        g = np.asarray(cond[1])
        holds &= (g > 0) if is_strict(cond) else (g >= 0)
    assert np.array_equal(holds, ok)


@settings(max_examples=300, deadline=None)
@given(intervals(), intervals(), intervals(), intervals(), unit, unit)
def test_maximum_encloses_and_its_centred_form_holds(a, b, c, d, s, t):
    """max of two interval expressions of x (a + b x and c - d x²): the natural enclosure is
    exact at the ends, and the centred form with the hull gradient holds the point values."""
    lo, hi = min(a[0], c[0]), max(a[1], c[1])
    if not hi > lo:
        return
    duals, centres = iv.variables(np.array([[lo]]), np.array([[hi]]))

    def f(x):
        return iv.maximum(b[0] + b[1] * x, d[0] - d[1] * iv.sqr(x))

    e = iv.mean_value(f(duals[0]), f(centres[0]), duals)
    for u in (s, t, 0.0, 1.0):
        x = _inside(lo, hi, u)
        v = max(b[0] + b[1] * x, d[0] - d[1] * x * x)
        tol = 1e-12 * max(1.0, abs(v), abs(b[0]), abs(b[1] * x), abs(d[0]), abs(d[1] * x * x))
        assert float(e.lo[0]) - tol <= v <= float(e.hi[0]) + tol, (x, v, e)
    assert float(iv.maximum(iv.Interval(a[0], a[1]), iv.Interval(c[0], c[1])).lo) == max(
        a[0], c[0])


# ------------------------------------------------------------- certified regions: oracles
DESIGNS = [("harris2010", (2.2, 0.0), (2.2, 2.2)), ("harris2010", (0.0, 0.0), (0.0, 8.8)),
           ("harris2010", (4.4, 0.0), (4.4, 2.2)), ("serial2r-demo",), ("haply-2diy",),
           ("desktop-pantograph",), ("rrr3-demo",), ("prr3-demo",)]


def _sample(lo, hi, n, rng):
    """n poses uniform over the union of boxes (each box by its volume)."""
    vol = np.prod(hi - lo, axis=1)
    k = rng.choice(len(lo), size=n, p=vol / vol.sum())
    return lo[k] + rng.random((n, lo.shape[1])) * (hi[k] - lo[k])


def _api(poses):
    """Poses (n, 2) or (n, 3) as the mechanisms' point evaluation takes them (n, 3)."""
    return poses if poses.shape[1] == 3 else np.c_[poses, np.zeros(len(poses))]


def _violating(mech, poses, sign, threshold):
    ok, w = mech.reachable_manipulability(_api(poses))
    return ~ok | ~(sign * w >= threshold) | (w == 0)


def _pose(mech, coords: dict) -> np.ndarray:
    """A certificate's pose (angles in degrees) as the search's coordinates (radians)."""
    return np.array([math.radians(coords[c.name]) if c.dimension == "angle" else coords[c.name]
                     for c in mech.pose])


def _design_id(d):
    return d[0] if len(d) == 1 else f"Q{d[1][0]}-R{d[2][0]},{d[2][1]}"


@pytest.fixture(scope="module", params=DESIGNS, ids=_design_id)
def design(request):
    study = load_study(preset=request.param[0])
    mech = study.mechanism
    if len(request.param) > 1:
        mech = dataclasses.replace(mech, base_q=request.param[1], base_r=request.param[2])
    ev = evaluate(mech, study.workspace, step=study.workspace.final_h_step)
    return mech, ev


def test_inner_region_certified_and_dense_sampling_agrees(design, rng):
    mech, ev = design
    cert = certify_workspace(mech, ev, 0, region="inner")
    assert cert["status"] == "certified", cert
    assert cert["undecided_fraction"] == 0.0
    assert cert["counterexample"] is None
    lo, hi = region_boxes(ev, int(ev.workspaces.label[0]), "inner")
    poses = _sample(lo, hi, 100_000, rng)
    bad = _violating(mech, poses, float(ev.workspaces.sign[0]), ev.settings.threshold)
    assert not bad.any(), poses[bad][:3]


def test_cells_region_counterexample_is_a_real_violation(design):
    mech, ev = design
    cert = certify_workspace(mech, ev, 0, region="cells")
    assert cert["status"] == "counterexample"
    c = cert["counterexample"]
    pose = _pose(mech, c["pose"])
    sign = float(ev.workspaces.sign[0])
    assert _violating(mech, pose[None], sign, ev.settings.threshold)[0]
    assert c["violates"]
    assert not (c["usable"] and sign * c["manipulability"] >= ev.settings.threshold)
    # the pose lies in the region: in a cell of the workspace, within the orientation range
    lo, hi = region_boxes(ev, int(ev.workspaces.label[0]), "cells")
    assert np.any(np.all((lo <= pose + 1e-12) & (pose - 1e-12 <= hi), axis=1))
    box_lo, box_hi = (_pose(mech, b) for b in (c["box"]["lo"], c["box"]["hi"]))
    assert np.all(box_lo <= pose + 1e-12)
    assert np.all(pose <= box_hi + 1e-12)


def _least_omega(mech, lo, hi, sign, rng):
    """The least sign·ω over the union of boxes: 100,000 samples, the best 20 polished by
    L-BFGS-B inside their own boxes (the minimum sits on a box's face more often than not)."""
    from scipy.optimize import minimize

    vol = np.prod(hi - lo, axis=1)
    k = rng.choice(len(lo), size=100_000, p=vol / vol.sum())
    poses = lo[k] + rng.random((len(k), lo.shape[1])) * (hi[k] - lo[k])
    _, w = mech.reachable_manipulability(_api(poses))
    best = float(np.min(sign * w))
    for i in np.argsort(sign * w)[:20]:
        res = minimize(lambda p: sign * float(mech.reachable_manipulability(_api(p[None]))[1][0]),
                       poses[i], method="L-BFGS-B",
                       bounds=list(zip(lo[k[i]], hi[k[i]], strict=True)))
        best = min(best, float(res.fun))
    return best


def test_threshold_just_above_the_minimum_is_found(design, rng):
    mech, ev = design
    sign = float(ev.workspaces.sign[0])
    lo, hi = region_boxes(ev, int(ev.workspaces.label[0]), "inner")
    least = _least_omega(mech, lo, hi, sign, rng)
    cert = certify_workspace(mech, ev, 0, region="inner", threshold=least + 1e-3)
    assert cert["status"] == "counterexample"
    c = cert["counterexample"]
    assert c["violates"] == ["manipulability"]
    pose = _pose(mech, c["pose"])
    _, w0 = mech.reachable_manipulability(_api(pose[None]))
    assert sign * w0[0] < least + 1e-3
    # and just below it (by the margin the centred form needs at this depth), certified
    assert certify_workspace(mech, ev, 0, region="inner",
                             threshold=least - 1e-3)["status"] == "certified"


@pytest.fixture(scope="module")
def coarse_phi(harris_study):
    """A design whose shortest leg over its inner region is between two of its orientation
    samples, at a 10° orientation step (the gap grows with the step)."""
    study = load_study(preset="harris2010", overrides=["workspace.phi_step=10.0"])
    mech = dataclasses.replace(study.mechanism, base_q=(4.4, 0.0), base_r=(4.4, 2.2))
    return mech, evaluate(mech, study.workspace, step=study.workspace.final_h_step)


def test_leg_limit_between_grid_points_is_found(coarse_phi):
    mech, ev = coarse_phi
    lo, hi = region_boxes(ev, int(ev.workspaces.label[0]), "inner")
    # the region's grid poses: the squares' corners at every sampled orientation
    corners = np.unique(np.concatenate([lo[:, :2], hi[:, :2], np.c_[lo[:, 0], hi[:, 1]],
                                        np.c_[hi[:, 0], lo[:, 1]]]), axis=0)
    grid = np.stack(np.broadcast_arrays(corners[:, :1], corners[:, 1:2],
                                        ev.map.phis[None, :]), axis=-1).reshape(-1, 3)
    legs = _legs(mech, grid)
    on_grid = float(legs.min())
    # poses between the orientation samples: the same corners at a 20 times finer step
    phis = ev.map.phis
    fine = np.linspace(phis[0], phis[-1], 20 * (len(phis) - 1) + 1)
    dense = np.stack(np.broadcast_arrays(corners[:, :1], corners[:, 1:2], fine[None, :]),
                     axis=-1).reshape(-1, 3)
    between = float(_legs(mech, dense).min())
    assert between < on_grid - 1e-3  # the shortest leg lies between the grid's samples
    cut = dataclasses.replace(mech, d_min=0.5 * (between + on_grid))
    assert not _violating(cut, grid, float(ev.workspaces.sign[0]), ev.settings.threshold).any()
    cert = certify_workspace(cut, ev, 0, region="inner")
    assert cert["status"] == "counterexample"
    c = cert["counterexample"]
    assert any(v.endswith(">= d_min") for v in c["violates"])
    assert not c["usable"]
    pose = np.array([c["pose"]["x"], c["pose"]["y"], math.radians(c["pose"]["phi"])])
    assert float(np.min(_legs(cut, pose[None]))) < cut.d_min
    assert certify_workspace(mech, ev, 0, region="inner")["status"] == "certified"


def test_a_limit_touched_exactly_is_undecided(coarse_phi):
    """d_min set to a leg length the region reaches (at a grid pose, its least): never
    violated, never proved next to it, so undecided, with a small fraction left."""
    mech, ev = coarse_phi
    sign = float(ev.workspaces.sign[0])
    lo, _ = region_boxes(ev, int(ev.workspaces.label[0]), "inner")
    cut = dataclasses.replace(mech, d_min=float(np.min(_legs(mech, lo))))  # a box's corner
    cert = certify_workspace(cut, ev, 0, region="inner", max_boxes=20_000)
    if cert["status"] == "counterexample":  # another pose of the region is shorter still
        pose = cert["counterexample"]["pose"]
        p = np.array([pose["x"], pose["y"], math.radians(pose["phi"])])
        assert _violating(cut, p[None], sign, ev.settings.threshold)[0]
    else:
        assert cert["status"] == "undecided"
        assert 0.0 < cert["undecided_fraction"] < 0.05


@pytest.mark.parametrize("preset", ["haply-2diy", "desktop-pantograph"])
def test_motor_limits_certified_and_cut(preset, rng):
    """Motor 1's angle range about a workspace's inner region: the range the region uses,
    widened by 0.02 rad, is certified (over half a turn here: the five-bar's motors sweep most
    of a turn over these workspaces), and, where the region uses less than half a turn, so is a
    range over half a turn that leaves out only an arc the region does not use; the middle half
    of the used range gives a counterexample, a pose whose motor angle the mechanism's own
    evaluation rejects."""
    study = load_study(preset=preset)
    mech = study.mechanism
    ev = evaluate(mech, study.workspace, step=study.workspace.final_h_step)
    lo, hi = region_boxes(ev, int(ev.workspaces.label[0]), "inner")
    q = _motor_angles(mech, _sample(lo, hi, 20_000, rng))[:, 0]
    assert np.all(np.isfinite(q))
    centre = math.atan2(np.mean(np.sin(q)), np.mean(np.cos(q)))
    rel = np.mod(q - centre + math.pi, 2 * math.pi) - math.pi
    a, b = centre + float(rel.min()), centre + float(rel.max())
    used = b - a
    assert 0.05 < used < 2 * math.pi - 0.5
    cases = [((a - 0.02, b + 0.02), " >= " if used + 0.04 <= math.pi else " in ")]
    if used < math.pi - 0.1:  # a range over half a turn that leaves out an arc below a
        gap = (2 * math.pi - used - 0.04) / 2
        cases.append(((a - 0.02, a - 0.02 + 2 * math.pi - gap), " in "))
    for limits, branch in cases:
        limited = dataclasses.replace(mech, q1_limits=limits)
        with np.errstate(all="ignore"):  # the names only, at a pose of no interest
            names = [c[0] for c in conditions(limited, [np.zeros(1)] * 2, 1.0, 0.1)]
        assert any(n.startswith("q1" + branch) for n in names), names
        assert certify_workspace(limited, ev, 0, region="inner")["status"] == "certified"
    cut = dataclasses.replace(mech, q1_limits=(a + 0.25 * used, a + 0.75 * used))
    with np.errstate(all="ignore"):
        names = [c[0] for c in conditions(cut, [np.zeros(1)] * 2, 1.0, 0.1)]
    assert used / 2 > math.pi or "q1 <= q1_limits[1]" in names  # under half a turn: both
    cert = certify_workspace(cut, ev, 0, region="inner")
    assert cert["status"] == "counterexample"
    c = cert["counterexample"]
    assert any(v.startswith("q1 ") for v in c["violates"]), c["violates"]
    pose = np.array([c["pose"]["x"], c["pose"]["y"]])
    assert _violating(cut, pose[None], float(ev.workspaces.sign[0]), ev.settings.threshold)[0]
    assert not cut.actuators_within_limits(_motor_angles(cut, pose[None])[0])[0]


def _legs(mech, poses):
    from samm.mechanisms.rpr3 import inverse_kinematics

    return inverse_kinematics(mech, poses)


# ------------------------------------------------------------------------ samm certify
HARRIS = ["workspace.h_step=0.8", "workspace.final_h_step=0.4", "design.q_step=4.4",
          "design.r_step=4.4", "selection.thresholds={area={min=4.0}}"]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("certify") / "run"
    run_study(load_study(overrides=HARRIS), out, progress=False)
    smart = FinishedRun(out).table("smart")
    return out, int(smart["design_id"][0])


def test_cli_json(run, capsys):
    out, design_id = run
    assert main(["certify", str(out), "--design", str(design_id), "--region", "inner",
                 "--json"]) == 0
    doc = json.loads(capsys.readouterr().out, parse_constant=lambda c: pytest.fail(c))
    assert list(doc) == ["status", "counterexample", "undecided_fraction", "boxes", "seconds"]
    assert doc == {**certify_design(out, design_id, region="inner"), "seconds": doc["seconds"]}
    assert main(["certify", str(out), "--design", str(design_id)]) == 0
    text = capsys.readouterr().out
    assert text.startswith(f"design {design_id} (inner): ")  # the default region
    assert main(["certify", str(out), "--design", str(design_id), "--region", "cells"]) == 0
    assert capsys.readouterr().out.startswith(f"design {design_id} (cells): ")


@pytest.mark.parametrize(("argv", "message"), [
    (["--design", "99999"], "design 99999: not a design of this run"),
    (["--design", "0", "--max-depth", "-1"], "--max-depth -1: must be at least 0"),
    (["--design", "0", "--max-boxes", "0"], "--max-boxes 0: must be at least 1"),
    (["--design", "0", "--region", "disc"], "argument --region: invalid choice: 'disc'"),
])
def test_cli_errors_name_the_flag(run, capsys, argv, message):
    out, _ = run
    assert main(["certify", str(out), *argv]) == 2
    assert message in capsys.readouterr().err


def test_cli_missing_directory(tmp_path, capsys):
    assert main(["certify", str(tmp_path / "none"), "--design", "0"]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_evaluate_certify(capsys):
    """``samm evaluate --certify`` gives each workspace the certificate of certify_workspace."""
    assert main(["evaluate", "--preset", "haply-2diy", "--certify", "inner", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out, parse_constant=lambda c: pytest.fail(c))
    study = load_study(preset="haply-2diy")
    ev = evaluate(study.mechanism, study.workspace)
    assert len(doc["certificates"]) == len(ev.workspaces) == len(doc["workspaces"])
    for j, cert in enumerate(doc["certificates"]):
        again = certify_workspace(study.mechanism, ev, j, region="inner")
        assert cert == {**again, "seconds": cert["seconds"]}
    assert main(["evaluate", "--preset", "haply-2diy", "--certify"]) == 0
    assert "certificates (inner):\n  workspace 1: " in capsys.readouterr().out
    assert main(["evaluate", "--certify", "disc"]) == 2
    assert "argument --certify: invalid choice: 'disc'" in capsys.readouterr().err
