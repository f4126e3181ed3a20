"""The preset ``kotlarski2012-3rrr``: its dimensions against the numbers of the source it
cites (rshuka/PASS, src/problem/parallel_kinematic_machine_3PRRR.cpp at commit 28dbb67, which
attributes its 3-PRRR to Kotlarski et al., Frontiers of Mechanical Engineering 7(2), 2012),
joint by joint in that source's frame, and the source's trajectory pose reached by both legs'
circles. These check samm's reading of the source's geometry; the source states no computed
value (condition number, workspace) to reproduce."""

from __future__ import annotations

import math

import numpy as np

from samm.mechanisms.rrr3 import base_joints, elbows, inverse_kinematics, plate_joints
from samm.study import load_study

# The source's numbers (its frame: origin at one base joint, the end effector at a plate joint).
SOURCE_BASE = np.array([[0.6, math.sqrt(27) / 5], [0.0, 0.0], [1.2, 0.0]])
SOURCE_PLATE = np.array([[0.0, 0.0], [-0.125, -math.sqrt(3) / 8], [0.125, -math.sqrt(3) / 8]])
SOURCE_LINKS = (0.6, 0.6)
SOURCE_POSE = (0.3, 0.5, 0.0)  # the trajectory point of the constructor (x, y, gamma)
SAMM_ORDER = [1, 2, 0]  # samm's A1 lower left, A2 lower right, A3 on top


def _study():
    return load_study(preset="kotlarski2012-3rrr")


def test_the_preset_has_the_sources_joints():
    study = _study()
    mech = study.mechanism
    assert study.unit == "m"
    assert (mech.l1, mech.l2) == SOURCE_LINKS
    shift = SOURCE_BASE.mean(axis=0)  # samm's origin: the base's centre
    np.testing.assert_allclose(base_joints(mech) + shift, SOURCE_BASE[SAMM_ORDER], atol=1e-12)
    c = plate_joints(mech, [0.0, 0.0, 0.0])
    np.testing.assert_allclose(c - c[2], SOURCE_PLATE[SAMM_ORDER], atol=1e-12)


def test_the_sources_trajectory_pose_is_reached():
    mech = _study().mechanism
    shift = SOURCE_BASE.mean(axis=0)
    top = plate_joints(mech, [0.0, 0.0, 0.0])[2]  # the source's end effector: the top joint
    x, y, gamma = SOURCE_POSE
    pose = [x - shift[0] - top[0], y - shift[1] - top[1], gamma]
    c = plate_joints(mech, pose) + shift
    np.testing.assert_allclose(c - c[2] + [x, y], SOURCE_PLATE[SAMM_ORDER] + [x, y], atol=1e-12)
    np.testing.assert_allclose(c[2], [x, y], atol=1e-12)
    q = inverse_kinematics(mech, pose, mech.working_mode)
    assert np.all(np.isfinite(q))
    a, b = base_joints(mech), elbows(mech, q)
    np.testing.assert_allclose(np.linalg.norm(b - a, axis=1), SOURCE_LINKS[0], rtol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(c - shift - b, axis=1), SOURCE_LINKS[1],
                               rtol=1e-12)
