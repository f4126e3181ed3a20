"""The 3-RRR's motor limits (issue 18): the study-file form (degrees, read modulo a turn,
errors naming the key), the map kernels against the NumPy reference with limits, the maps
against a brute-force check of the motor angles, and the ik command's report."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from samm import maps
from samm.cli import main
from samm.errors import ConfigError
from samm.mechanisms import _dispatch, mechanism_from_table
from samm.mechanisms.rrr3 import Rrr3, _kernels, _params, inverse_kinematics

BASE = {"type": "rrr3", "base_radius": 1.0, "plate_radius": 0.3, "l1": 0.6, "l2": 0.6}


def _mech(**kw) -> Rrr3:
    args = {k: v for k, v in BASE.items() if k != "type"}
    args.update(kw)
    return Rrr3(**args)


def test_limits_in_degrees_round_trip_through_the_table():
    mech = mechanism_from_table({**BASE, "q1_limits": [150.0, 250.0], "q3_limits": [-30, 90]})
    assert mech.q1_limits == pytest.approx((math.radians(150), math.radians(250)))
    assert mech.q2_limits is None
    table = mech.to_table()
    assert table["q1_limits"] == [150.0, 250.0]
    assert table["q3_limits"] == [-30.0, 90.0]
    assert "q2_limits" not in table
    assert mechanism_from_table(table) == mech
    assert "q1_limits" not in _mech().to_table()  # free motors: no key
    assert _mech().params[_kernels.MOTOR_LIMITED] == 0.0
    p = mech.params
    assert len(p) == _params.N_PARAMS == len(_params.PARAMS)
    assert p[_kernels.MOTOR_LIMITED] == 1.0
    assert p[_kernels.Q1_LO] == pytest.approx(math.radians(150))
    assert p[_kernels.Q1_WIDTH] == pytest.approx(math.radians(100))
    assert p[_kernels.Q2_WIDTH] == 8.0  # free: wider than a turn, never checked


@pytest.mark.parametrize(("value", "words"), [([10.0, 10.0], "lo < hi"),
                                              ([0.0, 400.0], "full turn"),
                                              (45.0, "two angles"),
                                              ([0.0, "x"], "")])
def test_a_bad_limit_names_its_key(value, words):
    with pytest.raises(ConfigError, match="q2_limits") as info:
        mechanism_from_table({**BASE, "q2_limits": value})
    assert words in str(info.value)


def test_actuators_within_limits_reads_angles_modulo_a_turn():
    mech = _mech(q1_limits=(math.radians(170), math.radians(200)))  # crosses +-180 degrees
    inside = mech.actuators_within_limits(np.radians([[-175.0, 0, 0], [175.0, 0, 0],
                                                      [160.0, 0, 0], [185.0 - 360, 5, 5]]))
    np.testing.assert_array_equal(inside[:, 0], [True, True, False, True])
    assert inside[:, 1:].all()  # free motors
    with pytest.raises(ValueError, match="shape"):
        mech.actuators_within_limits([0.0, 1.0])


def _home_limits(half_width_deg):
    """Each motor's range: its home angle (the pose (0, 0, 0) in mode "+++") +- half_width."""
    q0 = inverse_kinematics(_mech(), [0.0, 0.0, 0.0])
    h = math.radians(half_width_deg)
    return {f"q{i + 1}_limits": (q0[i] - h, q0[i] + h) for i in range(3)}


def test_map_kernels_match_the_numpy_reference_with_limits():
    mech = _mech(**_home_limits(25.0))
    free = _mech()
    p = np.ascontiguousarray(mech.params)
    phis = np.array([-0.2, 0.1])
    table = _kernels.map_prepare(p, phis)
    xs = np.linspace(-0.6, 0.6, 41)
    k = 1
    pts = np.array([[x, y, phis[k]] for y in xs for x in xs])
    ok, w = mech.reachable_manipulability(pts)
    ok_free, _ = free.reachable_manipulability(pts)
    assert 0 < ok.sum() < ok_free.sum()  # the limits cut the usable set, not to nothing
    assert not np.any(ok & ~ok_free)
    q = inverse_kinematics(mech, pts)
    for (x, y, _), o, wi, qi in zip(pts, ok, w, q, strict=True):
        got = _dispatch.point(mech.kernel_id, p, table, k, x, y, phis[k])
        assert bool(got[0]) == bool(o), (x, y)
        ok_det, det = _kernels.det_j_point(p, x, y, phis[k])
        if o:
            assert det == got[1]
        assert bool(ok_det) == bool(o)
        if o:  # brute force: every motor angle within its range
            assert got[1] == pytest.approx(wi, rel=1e-8, abs=1e-8)
            for i in range(3):
                lo, hi = getattr(mech, f"q{i + 1}_limits")
                turns = np.floor((qi[i] - lo) / (2 * np.pi))  # the angle's turn above lo
                assert qi[i] - 2 * np.pi * turns <= hi + 1e-12
    # the vectorized all-orientations kernel takes the limits too
    out = np.zeros(len(phis))
    for x, y, _ in pts[::7]:
        every = _dispatch.omega_all(mech.kernel_id, p, table, 0, len(phis), x, y, out)
        usable = [_dispatch.point(mech.kernel_id, p, table, j, x, y, phis[j])[0]
                  for j in range(len(phis))]
        assert bool(every) == all(usable)


def test_phi_range_map_with_limits_matches_the_reference():
    mech = _mech(**_home_limits(20.0))
    kw = {"step": 0.05, "phi_min": -0.2, "phi_max": 0.2, "phi_step": 0.1, "threshold": 0.01,
          "layers": ["conditioning"]}
    fast = maps.phi_range_map(mech, **kw)
    ref = maps._phi_range_map_reference(mech, **kw)
    free = maps.phi_range_map(_mech(), **kw)
    assert 0 < np.count_nonzero(fast.values) < np.count_nonzero(free.values)
    np.testing.assert_array_equal(fast.values != 0, ref.values != 0)
    np.testing.assert_allclose(fast.values, ref.values, rtol=1e-8, atol=1e-9)
    # a full turn of range changes nothing
    turn = {f"q{i}_limits": (-math.pi, math.pi) for i in (1, 2, 3)}
    np.testing.assert_array_equal(maps.phi_range_map(_mech(**turn), **kw).values, free.values)


def test_the_ik_command_reports_the_limits(tmp_path, capsys):
    q0 = np.degrees(inverse_kinematics(_mech(), [0.0, 0.0, 0.0]))
    lines = ["[mechanism]", *(f"{k} = {v!r}" if isinstance(v, str) else f"{k} = {v}"
                              for k, v in BASE.items()),
             f"q1_limits = [{q0[0] - 10:.6f}, {q0[0] + 10:.6f}]"]
    study = tmp_path / "limited.toml"
    study.write_text("\n".join(lines).replace("'", '"') + "\n", encoding="utf-8")
    assert main(["ik", str(study), "--pose", "0", "0", "0", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["within_limits"] is True
    q = np.degrees(inverse_kinematics(_mech(), [0.0, 0.25, 0.0]))
    assert abs(q[0] - q0[0]) > 20  # motor 1 out of its range there, the others free
    assert main(["ik", str(study), "--pose", "0", "0.25", "0", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["actuators_within_limits"] == [False, True, True]
    assert data["within_limits"] is False


def test_a_sweep_with_motor_limits_equals_per_design_evaluation():
    from samm.analysis.evaluation import evaluate
    from samm.designs import design_space
    from samm.study import load_study
    from samm.sweep import sweep_designs

    # rrr3-demo's home motor angles are (-22.72, 97.28, -142.72) degrees: +-35 about them
    sets = ["mechanism.q1_limits=[-57.72, 12.28]", "mechanism.q2_limits=[62.28, 132.28]",
            "mechanism.q3_limits=[-177.72, -107.72]", "workspace.h_step=0.6",
            "workspace.phi_step=5.0",
            "design.vary={base_radius=[5.0, 6.0], l2={start=3.0, stop=4.0, step=1.0}}"]
    study = load_study(preset="rrr3-demo", overrides=sets)
    free = load_study(preset="rrr3-demo", overrides=sets[3:])
    space, free_space = design_space(study), design_space(free)
    assert len(space) == 4
    assert space.mechanism(0).q3_limits is not None
    rows = sweep_designs(space, 0, len(space), study.workspace)
    free_rows = sweep_designs(free_space, 0, len(free_space), free.workspace)
    area = {d: rows["area"][rows["design_id"] == d].sum() for d in range(len(space))}
    free_area = {d: free_rows["area"][free_rows["design_id"] == d].sum()
                 for d in range(len(space))}
    for d in range(len(space)):
        ev = evaluate(space.mechanism(d), study.workspace, step=study.workspace.h_step)
        np.testing.assert_array_equal(rows["area"][rows["design_id"] == d],
                                      np.asarray(ev.workspaces.area))
        assert area[d] <= free_area[d]
    assert sum(area.values()) < sum(free_area.values())  # the limits cut some designs' area
    assert sum(area.values()) > 0
