"""The five-bar pantograph's joint limits: motor angle ranges (read modulo a full turn) and the
passive elbow angle range, in the model, the study file (named errors), the NumPy reference
and the map kernels (the rule "joint limits respected")."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from samm import maps
from samm.errors import ConfigError
from samm.mechanisms import _dispatch, mechanism_from_table
from samm.mechanisms.fivebar import (
    ASSEMBLY_MODES,
    WORKING_MODES,
    FiveBar,
    _kernels,
    elbow_angles,
    in_angle_range,
    inverse_kinematics,
)
from samm.study import load_study

MODES = list(itertools.product(WORKING_MODES, ASSEMBLY_MODES))
R = math.radians


def _bar(**kw):
    base = {"d": 0.04, "l1": 0.07, "l2": 0.08, "L1": 0.09, "L2": 0.1}
    return FiveBar(**(base | kw))


def _grid(n=61):
    xs = np.linspace(-0.16, 0.2, n)
    ys = np.linspace(-0.18, 0.18, n)
    return np.array([[x, y] for y in ys for x in xs])


def test_bad_limits_name_their_field():
    with pytest.raises(ConfigError, match="q1_limits"):
        _bar(q1_limits=(1.0, 0.5))
    with pytest.raises(ConfigError, match=r"q2_limits.*full turn"):
        _bar(q2_limits=(-4.0, 3.0))
    with pytest.raises(ConfigError, match=r"q1_limits.*two angles"):
        _bar(q1_limits=(1.0,))
    with pytest.raises(ConfigError, match="q2_limits"):
        _bar(q2_limits=(0.0, math.nan))
    with pytest.raises(ConfigError, match=r"elbow_limits.*\[0, 180\]"):
        _bar(elbow_limits=(R(10), R(190)))
    with pytest.raises(ConfigError, match="elbow_limits"):
        _bar(elbow_limits=(R(-5), R(170)))


def test_the_study_file_takes_limits_in_degrees_and_names_bad_ones():
    study = load_study(preset="haply-2diy", overrides=[
        "mechanism.q1_limits=[-30, 210]", "mechanism.q2_limits=[-30.0, 210.0]",
        "mechanism.elbow_limits=[15, 165]"])
    bar = study.mechanism
    assert bar.q1_limits == (R(-30), R(210))
    assert bar.elbow_limits == (R(15), R(165))
    table = bar.to_table()
    assert table["q1_limits"] == [-30.0, 210.0]
    assert table["elbow_limits"] == [15.0, 165.0]
    assert mechanism_from_table(table) == bar
    # a design without limits keeps its table as it was (no new keys)
    assert "q1_limits" not in load_study(preset="haply-2diy").mechanism.to_table()
    with pytest.raises(ConfigError, match=r"mechanism\.q1_limits"):
        load_study(preset="haply-2diy", overrides=["mechanism.q1_limits=[90, 10]"])
    with pytest.raises(ConfigError, match=r"mechanism\.elbow_limits"):
        load_study(preset="haply-2diy", overrides=["mechanism.elbow_limits=[0, 200]"])
    with pytest.raises(ConfigError, match=r"mechanism\.q2_limits"):
        load_study(preset="haply-2diy", overrides=["mechanism.q2_limits='wide'"])


def test_angle_ranges_wrap_by_full_turns():
    rng = np.random.default_rng(3)
    lims = (R(150), R(250))  # crosses pi: [150, 180] and [-180, -110] degrees
    q = rng.uniform(-10.0, 10.0, 5000)
    deg = np.degrees(q) % 360.0  # brute force: the angle in [0, 360)
    expected = (deg >= 150.0) & (deg <= 250.0)
    np.testing.assert_array_equal(in_angle_range(q, lims), expected)
    assert in_angle_range(np.array([7.0, -100.0]), None).all()
    assert not in_angle_range(np.array([math.nan]), lims).any()


def test_elbow_angles_follow_the_law_of_cosines(rng):
    bar = _bar()
    for mode in WORKING_MODES:
        pts = _grid(31)
        q = inverse_kinematics(bar, pts, mode)
        keep = np.all(np.isfinite(q), axis=1)
        got = elbow_angles(bar, pts[keep], q[keep])
        # oracle: the triangle motor-elbow-handle with sides l_i, L_i, r_i = |P - O_i|
        for i, (ox, lp, ld) in enumerate(((0.0, bar.l1, bar.L1), (bar.d, bar.l2, bar.L2))):
            r2 = (pts[keep, 0] - ox) ** 2 + pts[keep, 1] ** 2
            c = np.clip((lp * lp + ld * ld - r2) / (2 * lp * ld), -1.0, 1.0)
            np.testing.assert_allclose(got[:, i], np.arccos(c), atol=1e-6)


def test_actuators_within_limits():
    bar = _bar(q1_limits=(R(0), R(180)), q2_limits=(R(-30), R(210)))
    assert bar.actuators_within_limits([R(90), R(200)]).tolist() == [True, True]
    assert bar.actuators_within_limits([R(-10), R(-20)]).tolist() == [False, True]
    assert bar.actuators_within_limits([R(180 + 360), R(-40)]).tolist() == [True, False]
    assert _bar().actuators_within_limits([100.0, -7.0]).tolist() == [True, True]


LIMITS = [{"q1_limits": (R(20), R(160))},
          {"q2_limits": (R(150), R(300))},
          {"elbow_limits": (R(40), R(140))},
          {"q1_limits": (R(-90), R(200)), "q2_limits": (R(-20), R(180)),
           "elbow_limits": (R(20), R(160))}]


@pytest.mark.parametrize("limits", LIMITS, ids=["q1", "q2-wrapping", "elbow", "all"])
@pytest.mark.parametrize(("mode", "assembly"), [("-+", "+"), ("+-", "-"), ("++", "+"), ("--", "-")])
def test_map_kernels_respect_limits_like_the_reference(limits, mode, assembly):
    bar = _bar(working_mode=mode, assembly_mode=assembly, min_transmission=0.15, **limits)
    free = _bar(working_mode=mode, assembly_mode=assembly, min_transmission=0.15)
    p = np.ascontiguousarray(bar.params)
    table = _kernels.map_prepare(p, np.zeros(1))
    pts = _grid()
    ok, w = bar.reachable_manipulability(pts)
    ok_free, _ = free.reachable_manipulability(pts)
    assert ok.sum() > 0
    assert not np.any(ok & ~ok_free)  # limits only remove locations
    assert np.any(ok_free & ~ok)  # and these remove some
    q = inverse_kinematics(bar, pts, mode)
    # the kept locations satisfy every limit, checked from the motor angles written out
    for key, i in (("q1_limits", 0), ("q2_limits", 1)):
        if key in limits:
            lo, hi = np.degrees(limits[key])
            deg = (np.degrees(q[ok, i]) - lo) % 360.0
            assert np.all(deg <= hi - lo + 1e-9)
    for (x, y), o, wi in zip(pts, ok, w, strict=True):
        got = _dispatch.point(bar.kernel_id, p, table, 0, x, y, 0.0)
        assert bool(got[0]) == bool(o), (x, y)
        assert got[1] == pytest.approx(wi, rel=1e-9, abs=1e-7 * bar.l1 * bar.l2)


def test_the_map_of_a_limited_design_matches_the_reference():
    bar = FiveBar(d=0.038, l1=0.07, l2=0.07, L1=0.09, L2=0.09, q1_limits=(R(-20), R(120)),
                  q2_limits=(R(60), R(200)), elbow_limits=(R(30), R(150)))
    kw = {"step": 0.004, "phi_min": 0.0, "phi_max": 0.0, "phi_step": 1.0, "threshold": 1e-3}
    fast = maps.phi_range_map(bar, **kw)
    ref = maps._phi_range_map_reference(bar, **kw)
    free = maps.phi_range_map(FiveBar(d=0.038, l1=0.07, l2=0.07, L1=0.09, L2=0.09), **kw)
    assert 50 < np.count_nonzero(fast.values) < np.count_nonzero(free.values)
    np.testing.assert_array_equal(fast.values != 0, ref.values != 0)
    np.testing.assert_allclose(fast.values, ref.values, rtol=1e-9, atol=1e-7 * 0.07 * 0.07)
