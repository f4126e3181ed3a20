"""The serial 2R arm's generated C: inverse kinematics on the elbow branch, the unique forward
kinematics, J = d(x, y)/d(theta) and the torques J^T f (:mod:`samm.mechanisms.serial2r`)."""

from __future__ import annotations

from ._common import EFFORTS_2DOF

__all__ = ["DOC", "SOURCE", "constants"]


def constants(mech) -> list[tuple[str, float, str]]:
    """(macro, value, comment) of the design's constants."""
    return [("SAMM_A1", mech.a1, "link 1 (base to elbow)"),
            ("SAMM_A2", mech.a2, "link 2 (elbow to tip)"),
            ("SAMM_ELBOW", 1.0 if mech.elbow == "up" else -1.0,
             f"elbow branch {mech.elbow!r}: sign of sin(theta2)")]


DOC = """\
Serial 2R arm: pose (x, y) of the tip; actuators the joint angles (theta1, theta2), rad;
wrench (fx, fy). samm_jacobian: J = d(x, y)/d(theta) (2 x 2) on the elbow branch.
samm_efforts: the joint torques tau = J^T f. samm_fk: the tip (unique; the guess is not
used). The joints have no limits."""

SOURCE = r"""
static int samm_angles(double x, double y, double *q)
{
    double c = (x * x + y * y - SAMM_A1 * SAMM_A1 - SAMM_A2 * SAMM_A2) / (2 * SAMM_A1 * SAMM_A2);
    double s;
    if (!(c >= -1.0 && c <= 1.0)) return 0;
    s = SAMM_ELBOW * sqrt(1.0 - c * c);
    q[1] = atan2(s, c);
    q[0] = atan2(y, x) - atan2(SAMM_A2 * s, SAMM_A1 + SAMM_A2 * c);
    return 1;
}

int samm_ik(const double *pose, double *q)
{
    int rc = SAMM_OK;
    if (!(samm_finite(pose[0]) && samm_finite(pose[1]))) rc = SAMM_ERR_INVALID;
    else if (!samm_angles(pose[0], pose[1], q)) rc = SAMM_ERR_UNREACHABLE;
    if (rc != SAMM_OK) q[0] = q[1] = NAN;
    return rc;
}

int samm_fk(const double *q, const double *guess, double *pose)
{
    if (!(samm_finite(q[0]) && samm_finite(q[1]))) {
        pose[0] = guess[0]; pose[1] = guess[1];
        return SAMM_ERR_INVALID;
    }
    pose[0] = SAMM_A1 * cos(q[0]) + SAMM_A2 * cos(q[0] + q[1]);
    pose[1] = SAMM_A1 * sin(q[0]) + SAMM_A2 * sin(q[0] + q[1]);
    return SAMM_OK;
}

int samm_jacobian(const double *pose, double *J)
{
    double q[2], s1, c1, s12, c12;
    int rc = samm_ik(pose, q);
    if (rc != SAMM_OK) {
        J[0] = J[1] = J[2] = J[3] = NAN;
        return rc;
    }
    s1 = sin(q[0]); c1 = cos(q[0]); s12 = sin(q[0] + q[1]); c12 = cos(q[0] + q[1]);
    J[0] = -SAMM_A1 * s1 - SAMM_A2 * s12; J[1] = -SAMM_A2 * s12;
    J[2] = SAMM_A1 * c1 + SAMM_A2 * c12;  J[3] = SAMM_A2 * c12;
    return SAMM_OK;
}

""" + EFFORTS_2DOF
