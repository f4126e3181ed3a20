"""The haptic figures (samm.mechanisms.haptics) against independent references: the kinetic
energy of the moving parts by finite differences of their positions, brute force and sampled
support functions for the resolutions, and the closed form of a rotor-only pantograph."""

from __future__ import annotations

import math

import numpy as np
import pytest

from samm.errors import ConfigError
from samm.mechanisms import haptics as hp
from samm.study import load_study
from samm.workspaces.settings import ActuatorSettings, LinkSettings

POSES = {  # a usable pose of each preset's base design
    "haply-2diy": [0.019, 0.10],
    "harris2010": [3.3, -2.2, 0.3],
    "rrr3-demo": [0.0, 0.0, 0.3],
    "prr3-demo": [0.0, 0.0, 0.3],
    "serial2r-demo": [-1.5, -1.5],
}


def _kinetic_energy(mech, pose, xdot, mu, mh, rotor, ratio, h=1e-6):
    """T of the moving parts from positions only: each bar's end velocities and the joint
    rates by central differences along xdot."""
    p = np.asarray(pose, dtype=float)
    plus, minus = hp.bars(mech, p + h * xdot), hp.bars(mech, p - h * xdot)
    t = 0.0
    for (a, b, _, _), (ap, bp, _, _), (am, bm, _, _) in zip(hp.bars(mech, p), plus, minus,
                                                            strict=True):
        va, vb = (ap - am) / (2 * h), (bp - bm) / (2 * h)
        t += mu * math.hypot(*(b - a)) / 6.0 * (va @ va + va @ vb + vb @ vb)
    qdot = (mech.ik(p + h * xdot) - mech.ik(p - h * xdot)) / (2 * h)
    t += 0.5 * np.sum(np.asarray(rotor) * np.asarray(ratio) ** 2 * qdot ** 2)
    return t + 0.5 * mh * (xdot[0] ** 2 + xdot[1] ** 2)


@pytest.mark.parametrize("preset", list(POSES))
def test_apparent_mass_is_the_kinetic_energy(preset):
    mech = load_study(preset=preset).mechanism
    n = len(mech.actuators)
    rotor, ratio = [0.3, 0.5, 0.7][:n], [2.0, 1.5, 1.0][:n]
    lam = hp.apparent_mass_matrix(mech, POSES[preset], mass_per_length=0.7, handle_mass=0.2,
                                 rotor_inertia=rotor, transmission=ratio)
    np.testing.assert_allclose(lam, lam.T, rtol=1e-12, atol=1e-12)
    rng = np.random.default_rng(3)
    for _ in range(3):
        xdot = rng.normal(size=len(mech.pose))
        t = _kinetic_energy(mech, POSES[preset], xdot, 0.7, 0.2, rotor, ratio)
        assert 0.5 * xdot @ lam @ xdot == pytest.approx(t, rel=1e-7)


@pytest.mark.parametrize("preset", ["haply-2diy", "serial2r-demo"])
def test_rotor_only_mass_is_the_closed_form(preset):
    mech = load_study(preset=preset).mechanism
    j = mech.jacobian_at(POSES[preset])  # xdot = J qdot for both
    lam = hp.apparent_mass_matrix(mech, POSES[preset], rotor_inertia=2.5)
    ref = 2.5 * np.linalg.inv(j @ j.T)
    np.testing.assert_allclose(lam, ref, rtol=1e-10, atol=1e-12 * np.abs(ref).max())


@pytest.mark.parametrize("preset", list(POSES))
def test_the_resolutions_are_support_functions(preset):
    """max_s ||sum s_i v_i|| = max over unit u of sum |u . v_i|: sampled u from below."""
    mech = load_study(preset=preset).mechanism
    n = len(mech.actuators)
    steps = hp.count_steps(mech, [1000.0, 2000.0, 4000.0][:n], 2.0)
    res = hp.position_resolution(mech, POSES[preset], steps)
    _, jx = hp.handle_jacobians(mech, POSES[preset])
    v = (jx[:2] * steps).T
    u = np.stack([np.cos(t := np.linspace(0, 2 * np.pi, 20001)), np.sin(t)], axis=1)
    sampled = np.max(np.abs(u @ v.T).sum(axis=1))
    assert sampled <= res * (1 + 1e-12)
    assert sampled == pytest.approx(res, rel=1e-6)
    full = max(np.linalg.norm(np.asarray(s) @ v)
               for s in np.array(np.meshgrid(*[[-1, 1]] * n)).reshape(n, -1).T)
    assert res == pytest.approx(full, rel=1e-14)
    f = hp.force_resolution(mech, POSES[preset], hp.force_steps(mech, 0.03, 0.001, 2.0))
    jq, _ = hp.handle_jacobians(mech, POSES[preset])
    w = 0.03 * 0.001 * 2.0 * jq[:, :2]
    assert f == pytest.approx(np.max(np.abs(u @ w.T).sum(axis=1)), rel=1e-6)


def test_count_steps_read_the_actuator_kind():
    rpr3 = load_study(preset="harris2010").mechanism
    fivebar = load_study(preset="haply-2diy").mechanism
    np.testing.assert_allclose(hp.count_steps(rpr3, 500.0, 2.0), [1e-3] * 3)
    np.testing.assert_allclose(hp.count_steps(fivebar, 4880), [2 * np.pi / 4880] * 2)


def test_one_count_on_the_haply_gen3():
    """Gen 3 at (0.019, 0.1) m: one count of either encoder moves the handle by at most
    ~1e-4 m (the motor's count step times the link's lever)."""
    study = load_study(preset="haply-2diy")
    fig = hp.haptic_figures(study, POSES["haply-2diy"])
    steps = fig["inputs"]["count_step"]
    assert steps == [pytest.approx(2 * np.pi / 4880)] * 2
    assert 0.0 < fig["position_resolution"] < 0.16 * steps[0] * 2
    mass = fig["apparent_mass"]
    assert 0 < mass["min"] <= mass["max"]
    assert mass["ratio"] >= 1.0
    assert mass["min"] >= 0.02  # at least the handle's mass


def test_settings_validate_and_round_trip():
    a = ActuatorSettings(limit=1.0, n=2, encoder_cpr=[4880, 1000], rotor_inertia=0.0,
                         torque_constant=0.03, current_step=0.001)
    assert a.per_actuator("encoder_cpr") == (4880.0, 1000.0)
    assert a.to_table()["encoder_cpr"] == [4880, 1000]
    assert "torque_constant" not in ActuatorSettings(limit=1.0, n=2).to_table()
    with pytest.raises(ConfigError, match=r"actuators\.encoder_cpr"):
        ActuatorSettings(limit=1.0, n=2, encoder_cpr=[1, 2, 3])
    with pytest.raises(ConfigError, match=r"actuators\.rotor_inertia"):
        ActuatorSettings(limit=1.0, n=2, rotor_inertia=-1.0)
    with pytest.raises(ConfigError, match=r"links\.mass_per_length"):
        LinkSettings.from_table({"mass_per_length": "heavy"})
    with pytest.raises(ConfigError, match=r"links\.colour"):
        LinkSettings.from_table({"colour": 1})
    study = load_study(preset="haply-2diy")
    assert study.to_dict()["links"] == {"mass_per_length": 0.1, "handle_mass": 0.02}
    from samm.study import study_from_tables

    again = study_from_tables(study.to_dict())
    assert again.links == study.links
    assert again.actuators == study.actuators
    assert "links" not in load_study(preset="harris2010").to_dict()
