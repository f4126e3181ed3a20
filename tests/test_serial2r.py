"""The serial two-bar arm: the thesis's illustration, det J = a1 a2 sin(theta2)."""

from __future__ import annotations

import numpy as np
import pytest

from samm.errors import ConfigError
from samm.mechanisms.serial2r import (
    Serial2R,
    forward_kinematics,
    inverse_kinematics,
    jacobian,
    manipulability,
)
from samm.study import study_from_tables


def test_jacobian_matches_central_differences(rng):
    arm = Serial2R(a1=1.7, a2=0.9)
    for theta in rng.uniform(-np.pi, np.pi, (20, 2)):
        h = 1e-6
        e1, e2 = np.array([h, 0.0]), np.array([0.0, h])
        fd = np.column_stack([
            (forward_kinematics(arm, theta + e1) - forward_kinematics(arm, theta - e1)) / (2 * h),
            (forward_kinematics(arm, theta + e2) - forward_kinematics(arm, theta - e2)) / (2 * h),
        ])
        np.testing.assert_allclose(jacobian(arm, theta), fd, atol=1e-8)


def test_det_j_is_a1_a2_sin_theta2_independent_of_theta1(rng):
    arm = Serial2R(a1=2.0, a2=0.5)
    theta = rng.uniform(-np.pi, np.pi, (100, 2))
    np.testing.assert_allclose(np.linalg.det(jacobian(arm, theta)),
                               2.0 * 0.5 * np.sin(theta[:, 1]), atol=1e-12)
    np.testing.assert_allclose(manipulability(arm, theta), np.linalg.det(jacobian(arm, theta)),
                               atol=1e-12)
    # Largest at theta2 = +-90 deg, zero when straight or folded.
    assert manipulability(arm, [0.3, np.pi / 2]) == pytest.approx(1.0)
    assert manipulability(arm, [0.3, 0.0]) == pytest.approx(0.0)


@pytest.mark.parametrize("elbow", ["up", "down"])
def test_ik_round_trip_and_branch(rng, elbow):
    arm = Serial2R(a1=1.2, a2=0.8, elbow=elbow)
    theta = rng.uniform(-np.pi, np.pi, (200, 2))
    theta[:, 1] = np.abs(theta[:, 1]) * (1 if elbow == "up" else -1)
    back = inverse_kinematics(arm, forward_kinematics(arm, theta))
    np.testing.assert_allclose(forward_kinematics(arm, back), forward_kinematics(arm, theta),
                               atol=1e-9)
    assert np.all(np.sign(back[:, 1]) == (1 if elbow == "up" else -1))
    assert np.all(np.isnan(inverse_kinematics(arm, [3.0, 0.0])))


def test_validation_and_study_table():
    with pytest.raises(ConfigError, match="must be positive"):
        Serial2R(a1=0.0, a2=1.0)
    with pytest.raises(ConfigError, match=r'"up" or "down"'):
        Serial2R(a1=1.0, a2=1.0, elbow="sideways")
    study = study_from_tables({"mechanism": {"type": "serial2r", "a1": 2.0, "a2": 1.0}})
    assert study.mechanism == Serial2R(a1=2.0, a2=1.0)
    with pytest.raises(ConfigError, match=r"mechanism\.a3"):
        study_from_tables({"mechanism": {"type": "serial2r", "a1": 2.0, "a2": 1.0, "a3": 1}})
    with pytest.raises(ConfigError, match=r"mechanism\.a2 = None: is required"):
        study_from_tables({"mechanism": {"type": "serial2r", "a1": 2.0}})
