"""The Delta as a registered mechanism (issue 35): ``type = "delta"`` in a study file, its
table checked key by key, and the kinematics commands (ik, fk, jacobian, force, haptics) on it,
read as the user reads them; the planar map stage refuses it, writing nothing."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from samm.cli import main
from samm.errors import ConfigError, NotAvailableError
from samm.mechanisms import mechanism_from_table, statics
from samm.mechanisms.delta import Delta, fk, ik, jacobian
from samm.study import load_study

FALCON = """\
name = "falcon"
unit = "m"

[mechanism]
type = "delta"
a = 0.060
b = 0.1025
c = 0.01443
d = 0.01125
e = 0.01125
f = -0.025
r = 0.0400
s = -0.02309
phi = [105.0, -15.0, -135.0]
"""

# Stamper (1997) Table 3.1's design; he gives no unit (the study's unit is only a label here)
STAMPER = """\
name = "stamper-table31"
unit = "in"

[mechanism]
type = "delta"
a = 4.0
b = 5.8
c = 5.0
d = 0.1
e = 0.1
r = 5.0
phi = [0.0, 120.0, 240.0]
"""

# Stamper (1997) Table 3.3: the 16 poses of Table 3.1's design at theta = (10, 45, 35) deg
TABLE_33 = [(2.281, -1.106, 5.93193), (2.502, -0.729, 6.059), (2.058, -0.678, 5.927),
            (2.282, -0.294, 6.036), (-0.643, -0.155, -2.520), (-0.791, 0.266, -2.292),
            (-0.508, 0.293, -2.697), (-0.649, 0.710, -2.439), (-1.090, 0.730, -2.492),
            (-0.956, 0.318, -2.760), (-1.229, 0.290, -2.338), (-1.088, -0.126, -2.577),
            (1.967, -0.306, 6.353), (1.738, -0.696, 6.231), (2.197, -0.748, 6.385),
            (1.971, -1.131, 6.245)]


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture
def falcon(tmp_path):
    path = tmp_path / "falcon.toml"
    path.write_text(FALCON, encoding="utf-8")
    return str(path)


@pytest.fixture
def stamper(tmp_path):
    path = tmp_path / "stamper.toml"
    path.write_text(STAMPER, encoding="utf-8")
    return str(path)


def test_the_study_file_gives_the_falcon_of_libnifalcon(falcon):
    mech = load_study(falcon).mechanism
    ref = Delta.novint_falcon()
    assert isinstance(mech, Delta)
    assert (mech.a, mech.b, mech.c, mech.d, mech.e, mech.f, mech.r, mech.s) == \
        (ref.a, ref.b, ref.c, ref.d, ref.e, ref.f, ref.r, ref.s)
    np.testing.assert_allclose(mech.phi, ref.phi, rtol=0, atol=1e-15)  # degrees -> radians
    assert mech.working_mode == (0, 0, 0)
    # the table round trip, and the design variables that set it
    assert mechanism_from_table(mech.to_table()) == mech
    assert mech.to_table()["phi"] == [105.0, -15.0, -135.0]
    assert mech.variable_values()["phi1"] == pytest.approx(105.0)
    assert mech.describe("m") == ("Delta a=0.06, b=0.1025, c=0.01443, d=0.01125, e=0.01125,"
                                  " r=0.04, f=-0.025, s=-0.02309 m, phi=(105, -15, -135) deg")


@pytest.mark.parametrize(("key", "value", "message"), [
    ("phi", [0.0, 120.0], "phi = .*three leg angles in degrees"),
    ("phi", [0.0, 180.0, 240.0], "legs 1 and 2 are parallel"),
    ("phi", "north", "three leg angles"),
    ("a", 0.0, "a = 0.0: must be a finite length > 0"),
    ("b", -1.0, "b = -1.0: must be a finite length > 0"),
    ("c", math.inf, "c = inf: must be a finite length"),
    ("working_mode", [0, 4, 0], "working_mode = .*three integers 0..3"),
    ("working_mode", "000", "working_mode = '000'"),
    ("arm", 1.0, "arm = 1.0: unknown key"),
])
def test_a_bad_table_names_the_key_and_value(key, value, message):
    table = {"type": "delta", "a": 4.0, "b": 5.8, "c": 5.0, "r": 5.0,
             "phi": [0.0, 120.0, 240.0], key: value}
    with pytest.raises(ConfigError, match=message) as err:
        mechanism_from_table(table)
    assert err.value.key == key


def test_a_missing_key_is_named():
    with pytest.raises(ConfigError, match="phi = None: is required"):
        mechanism_from_table({"type": "delta", "a": 4.0, "b": 5.8, "c": 5.0, "r": 5.0})


def test_ik_prints_the_motor_angles_in_degrees(capsys, falcon):
    pose = [0.01, -0.02, 0.11]
    code, out, err = run(capsys, "ik", falcon, "--pose", *map(str, pose), "--json")
    assert code == 0, err
    data = json.loads(out)
    assert data["actuators"] == ["theta1", "theta2", "theta3"]
    assert data["pose"] == {"x": 0.01, "y": -0.02, "z": 0.11}
    np.testing.assert_allclose(data["angles"], np.degrees(ik(Delta.novint_falcon(), pose)),
                               rtol=1e-12)
    code, out, err = run(capsys, "ik", falcon, "--pose", *map(str, pose))
    assert code == 0, err
    assert "pose x=0.01 m, y=-0.02 m, z=0.11 m" in out
    assert f"theta1 = {data['angles'][0]:.9g} deg" in out


def test_fk_prints_stamper_table_33_every_pose(capsys, stamper):
    """`samm fk` of Stamper's Table 3.1 design at (10, 45, 35) deg prints his 16 poses."""
    code, out, err = run(capsys, "fk", stamper, "--actuators", "10", "45", "35", "--json")
    assert code == 0, err
    sols = json.loads(out)["solutions"]
    assert len(sols) == 16
    got = np.array([[s["x"], s["y"], s["z"]] for s in sols])
    for p in TABLE_33:  # each published pose, to its printed digits, and no other
        assert np.min(np.max(np.abs(got - p), axis=1)) < 6e-4, p
    delta = Delta.stamper_table31()
    for s in sols:  # each pose's det J in its own working modes, and IK gives the angles back
        modes = [int(m) for m in s["working_mode"].split()]
        parts = jacobian(delta, [s["x"], s["y"], s["z"]], modes)
        assert s["det_j"] == pytest.approx(parts.type1 / parts.type2, rel=1e-9)
        np.testing.assert_allclose(np.degrees(ik(delta, [s["x"], s["y"], s["z"]], modes)),
                                   [10.0, 45.0, 35.0], atol=1e-7)
    code, out, err = run(capsys, "fk", stamper, "--actuators", "10", "45", "35")
    assert code == 0, err
    assert "16 assembly modes:" in out
    assert "x (in)" in out
    assert "z (in)" in out
    assert "working_mode=" in out


def test_fk_finds_the_falcon_pose_of_libnifalcon(capsys, falcon):
    theta = np.degrees(ik(Delta.novint_falcon(), [0.01, -0.02, 0.11]))
    code, out, err = run(capsys, "fk", falcon, "--actuators", *map(repr, theta.tolist()),
                         "--json")
    assert code == 0, err
    sols = json.loads(out)["solutions"]
    mine = [s for s in sols if s["working_mode"] == "0 0 0"]
    assert len(mine) == 1
    np.testing.assert_allclose([mine[0]["x"], mine[0]["y"], mine[0]["z"]], [0.01, -0.02, 0.11],
                               atol=1e-12)
    assert len(sols) == len(fk(Delta.novint_falcon(), np.radians(theta)))


def test_jacobian_and_torques_balance_power(capsys, falcon):
    pose = [0.01, -0.02, 0.11]
    code, out, err = run(capsys, "jacobian", falcon, "--pose", *map(str, pose), "--json")
    assert code == 0, err
    data = json.loads(out)
    j = np.array(data["jacobian"])
    mech = load_study(falcon).mechanism
    # J = dp/dtheta by finite differences of the IK's inverse
    h = 1e-7
    dq = np.column_stack([(mech.ik(np.add(pose, e)) - mech.ik(np.subtract(pose, e))) / (2 * h)
                          for e in h * np.eye(3)])
    np.testing.assert_allclose(np.linalg.inv(dq), j, rtol=1e-6, atol=1e-9)
    assert data["det_j"] == pytest.approx(np.linalg.det(j), rel=1e-9)
    parts = jacobian(mech, pose)
    assert data["manipulability"] == pytest.approx(parts.type1 * parts.type2, rel=1e-12)
    force = [1.0, -2.0, 3.0]
    code, out, err = run(capsys, "jacobian", falcon, "--pose", *map(str, pose), "--wrench",
                         *map(str, force), "--json")
    assert code == 0, err
    tau = np.array(json.loads(out)["forces"])
    # virtual work: tau . thetadot = f . pdot for pdot = J thetadot
    thetadot = np.array([0.3, -0.1, 0.7])
    assert tau @ thetadot == pytest.approx(np.dot(force, j @ thetadot), rel=1e-9)


def test_force_gives_the_force_polytope_in_three_dimensions(capsys, falcon):
    pose = [0.01, -0.02, 0.11]
    code, out, err = run(capsys, "force", falcon, "--pose", *map(str, pose), "--direction",
                         "0", "0", "1", "--json")
    assert code == 0, err
    data = json.loads(out)
    assert "isotropic_torque" not in data  # the Delta's handle only translates
    verts = np.array(data["polytope_vertices"])
    assert verts.shape[1] == 3
    mech = load_study(falcon).mechanism
    m = statics.effort_matrix(mech, pose)  # tau = M f, |tau_i| <= 1
    # every vertex is feasible with three active constraints
    assert np.all(np.abs(m @ verts.T) <= 1 + 1e-9)
    assert np.all(np.sum(np.isclose(np.abs(m @ verts.T), 1.0, atol=1e-9), axis=0) >= 3)
    # the largest force along +z, on the polytope's boundary: one torque at its limit
    fz = data["max_force"]
    assert np.max(np.abs(m @ [0.0, 0.0, fz])) == pytest.approx(1.0, rel=1e-12)
    # the isotropic force: the largest sphere about 0, against many sampled directions
    rng = np.random.default_rng(5)
    u = rng.normal(size=(20_000, 3))
    u /= np.linalg.norm(u, axis=1)[:, None]
    along = 1.0 / np.max(np.abs(u @ m.T), axis=1)
    assert data["isotropic_force"] <= along.min() + 1e-12
    assert data["isotropic_force"] == pytest.approx(along.min(), rel=5e-3)
    code, out, err = run(capsys, "force", falcon, "--pose", *map(str, pose))
    assert code == 0, err
    assert "isotropic torque" not in out
    assert f"force polytope, {len(verts)} vertices, N:" in out
    code, out, err = run(capsys, "force", falcon, "--pose", *map(str, pose), "--direction",
                         "0", "1")
    assert code == 2
    assert "--direction takes 3 numbers (FX FY FZ) for mechanism delta, got 2" in err


def test_an_unreachable_pose_is_said(capsys, falcon):
    code, _out, err = run(capsys, "jacobian", falcon, "--pose", "0", "0", "1.0")
    assert code != 0
    assert "out of reach" in err


@pytest.mark.parametrize("command", ["aspects", "map"])
def test_the_planar_map_stage_refuses_the_delta_and_writes_nothing(capsys, falcon, tmp_path,
                                                                    command):
    out_dir = tmp_path / "run"
    argv = [command, falcon] + {"aspects": [],
                                "map": ["--save", str(tmp_path / "map.npy")]}[command]
    code, _out, err = run(capsys, *argv)
    assert code == 2
    assert "not available for mechanism delta: it moves in (x, y, z)" in err
    assert not out_dir.exists()
    assert not (tmp_path / "map.npy").exists()
    with pytest.raises(NotAvailableError, match="delta"):
        load_study(falcon).mechanism.grid_half_width()


def test_haptics_of_the_delta_in_three_dimensions(capsys, falcon):
    """`samm haptics`: the position resolution (the worst handle step of one encoder count on
    every motor, each sign pattern tracked by the FK), the rotors' apparent mass (from a finite
    difference of the IK), the handle mass in x, y and z; no rotational entry; [links] said."""
    import itertools

    pose = np.array([0.01, -0.02, 0.11])
    cpr, inertia, mass = 4000, 2e-5, 0.05
    argv = ["haptics", falcon, "--pose", *map(str, pose), "--json",
            "--set", f"actuators.encoder_cpr={cpr}", "--set", f"actuators.rotor_inertia={inertia}",
            "--set", "actuators.limit=0.5"]
    code, out, err = run(capsys, *argv)
    assert code == 0, err
    data = json.loads(out)
    mech = load_study(falcon).mechanism
    theta = mech.ik(pose)
    dq = 2 * math.pi / cpr
    worst = 0.0
    for signs in itertools.product((1.0, -1.0), repeat=3):
        moved, status = mech.track_pose(theta + dq * np.array(signs), pose)
        assert status == 0
        worst = max(worst, float(np.linalg.norm(moved - pose)))
    assert data["position_resolution"] == pytest.approx(worst, rel=1e-3)
    h = 1e-7
    jq = np.column_stack([(mech.ik(pose + e) - mech.ik(pose - e)) / (2 * h)
                          for e in h * np.eye(3)])
    lam = inertia * jq.T @ jq
    eig = np.linalg.eigvalsh(lam)
    am = data["apparent_mass"]
    assert am["min"] == pytest.approx(eig[0], rel=1e-6)
    assert am["max"] == pytest.approx(eig[-1], rel=1e-6)
    assert "rotational" not in am
    code, out, err = run(capsys, *argv, "--set", f"links.handle_mass={mass}")
    assert code == 0, err
    lam2 = np.array(json.loads(out)["apparent_mass_matrix"])
    np.testing.assert_allclose(lam2 - np.array(data["apparent_mass_matrix"]),
                               mass * np.eye(3), atol=1e-15)
    code, out, err = run(capsys, *argv, "--set", "links.mass_per_length=0.1")
    assert code == 2
    assert "the apparent mass of the links ([links]) is not available for mechanism delta" in err
