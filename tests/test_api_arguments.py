"""Issue 30, item 8: the API's functions refuse what they cannot use with an error that names
the argument, never an IndexError, an AttributeError or an OverflowError from deep inside."""

from __future__ import annotations

import numpy as np
import pytest

from samm.analysis.evaluation import evaluate
from samm.mechanisms import fivebar, serial2r
from samm.mechanisms.rpr3 import Rpr3, Tracker, inverse_kinematics, track
from samm.study import load_study


@pytest.fixture(scope="module")
def bar():
    return load_study(preset="haply-2diy").mechanism


@pytest.fixture(scope="module")
def arm():
    return load_study(preset="serial2r-demo").mechanism


@pytest.mark.parametrize("value", [0.05, (0.0, 0.1, 0.3), [[1.0, 2.0, 3.0]]])
def test_five_bar_and_2r_functions_want_pairs(bar, arm, value):
    """A scalar was an IndexError; three coordinates were silently cut to two."""
    calls = [(fivebar.inverse_kinematics, bar, "point"), (fivebar.forward_kinematics, bar, "q"),
             (serial2r.inverse_kinematics, arm, "point"),
             (serial2r.forward_kinematics, arm, "theta"), (serial2r.jacobian, arm, "theta"),
             (serial2r.manipulability, arm, "theta")]
    for fn, mech, name in calls:
        with pytest.raises(ValueError, match=rf"^{name} must have shape \(\.\.\., 2\)"):
            fn(mech, value)


def test_pairs_of_the_right_shape_still_work(bar, arm):
    q = fivebar.inverse_kinematics(bar, (0.0, 0.1))
    assert q.shape == (2,)
    assert fivebar.forward_kinematics(bar, q).shape == (2, 2)
    grid = np.full((4, 5, 2), 0.5)
    assert serial2r.inverse_kinematics(arm, grid).shape == (4, 5, 2)


@pytest.mark.parametrize("max_iter", [10**30, 0, -1, 2.5, True, 10_001])
def test_track_max_iter_is_checked(max_iter):
    mech = Rpr3(base_q=(10.0, 0.0), base_r=(5.0, 8.0))
    pose = np.array([5.0, 3.0, 0.6])
    d = inverse_kinematics(mech, pose)
    with pytest.raises(ValueError, match=r"^max_iter = .*: must be an integer from 1 to"
                                         r" 10,000"):
        track(mech, d, pose, max_iter=max_iter)
    with pytest.raises(ValueError, match=r"^max_iter = "):
        Tracker(mech, pose, max_iter=max_iter)
    assert track(mech, d, pose, max_iter=10_000)[1] == 0


@pytest.mark.parametrize("uniqueness", [5, "x", [True]])
def test_tracker_uniqueness_must_be_a_check(uniqueness):
    mech = Rpr3(base_q=(10.0, 0.0), base_r=(5.0, 8.0))
    with pytest.raises(TypeError, match="uniqueness must be a uniqueness check"):
        Tracker(mech, [5.0, 3.0, 0.6], uniqueness=uniqueness)


@pytest.mark.parametrize("mech", [None, 3, "rpr3", {"type": "rpr3"}])
def test_evaluate_wants_a_mechanism(mech):
    with pytest.raises(TypeError, match="evaluate needs a mechanism's geometry"):
        evaluate(mech)


def test_evaluate_wants_workspace_settings():
    with pytest.raises(TypeError, match="settings must be a WorkspaceSettings"):
        evaluate(load_study().mechanism, {"h_step": 1.0})


@pytest.mark.parametrize("argv", [
    ["ik", "--pose", "1e300", "1e300", "0"], ["conditioning", "--pose", "1e300", "1e300", "0"],
    ["jacobian", "--preset", "haply-2diy", "--pose", "1e300", "1e300"],
    ["force", "--preset", "prr3-demo", "--pose", "1e300", "1e300", "0"],
])
def test_the_command_line_refuses_a_pose_past_the_study_bound(argv, capsys):
    """Issue 30, item 8: extreme poses printed raw RuntimeWarning lines (overflow in numpy)
    before their error; they are refused as a study's numbers are, in one line."""
    import warnings

    from samm.cli import main

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no RuntimeWarning may escape
        assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.strip().endswith("1e300 is too large (at most 1e+15 in magnitude)"), err
    assert len(err.strip().splitlines()) == 1


def test_a_study_angle_past_a_full_turn_is_said_in_degrees(capsys):
    """Issue 30, item 8: ``beta = 400`` in a study printed the API's warning (radians,
    Rpr3.from_degrees) with a source path; it is one line in the study's degrees."""
    from samm.cli import main

    assert main(["evaluate", "--set", "mechanism.beta=400", "--step", "1.76"]) == 0
    err = capsys.readouterr().err
    assert err.strip() == ("samm: warning: beta = 400 degrees is more than a full turn (the"
                           " same as 40 degrees)")


# The hostile probe (benchmarks/probe_hostile.py, issue 30): the package's kinematics functions
# took infinities and 1e308 to a RuntimeWarning and NaN, and a 60-digit integer to an
# OverflowError; each value now passes samm._checks.finite_values, the number check of the
# study files and the command line, and is refused naming the argument and the element.
_MECHS = {
    "rpr3": lambda: Rpr3(base_q=(10.0, 0.0), base_r=(5.0, 8.0)),
    "rrr3": lambda: load_study(preset="rrr3-demo").mechanism,
    "fivebar": lambda: load_study(preset="haply-2diy").mechanism,
    "serial2r": lambda: load_study(preset="serial2r-demo").mechanism,
}
_API_CASES = [  # (function name, its second value argument, the pose, the key the error names)
    ("manipulability_at", None, [1e308, 1e16, np.inf], "pose[0]"),
    ("jacobian", None, [1e308, -0.0], "pose[0]"),
    ("jacobian", None, np.array([1e300, 0.1, 0.2], dtype=object), "pose[0]"),
    ("handle_wrench", [1.0, 1.0, 1.0], np.array([1e300, 0.1, 0.2], dtype=object), "pose[0]"),
    ("actuator_forces", [1.0, 0.0, 0.0], [-np.inf, 0.5, 0.0], "pose[0]"),
    ("inverse_kinematics", None, [10**60, 0.0, 0.0], "pose[0]"),
    ("actuator_forces", [1.0, 0.0, 0.0], 10**60, "pose"),
    ("inverse_kinematics", None, [0.1, float("nan")], "pose[1]"),
    ("forward_kinematics", None, ["x", 1.0, 1.0], "values[0]"),
    ("handle_wrench", [np.inf, 0.0, 0.0], [0.1, 0.1, 0.0], "forces[0]"),  # (its forces bad)
]


@pytest.mark.parametrize("kind", sorted(_MECHS))
@pytest.mark.parametrize(("name", "extra", "pose", "key"), _API_CASES)
def test_the_kinematics_functions_refuse_what_is_not_a_finite_number(kind, name, extra, pose,
                                                                     key):
    import re
    import warnings

    import samm

    mech = _MECHS[kind]()
    fn = getattr(samm, name)
    args = (mech, pose) if extra is None else (mech, pose, extra)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no RuntimeWarning on the way
        with pytest.raises(ValueError, match=rf"^{re.escape(key)} = .*: (must be|is too)"):
            fn(*args)


def test_finite_values_keep_ordinary_poses_and_their_results():
    import samm
    from samm._checks import finite_values

    a = np.array([[0.1, 0.2, 0.3], [1.0, 2.0, 3.0]])
    assert finite_values("pose", a) is not None
    assert np.array_equal(finite_values("pose", a), a)
    assert finite_values("pose", [1, 2.5, np.float32(3)]).dtype == np.float64
    mech = _MECHS["rpr3"]()
    pose = [5.0, 3.0, 0.6]
    assert np.array_equal(samm.inverse_kinematics(mech, pose), mech.ik(pose))
