"""The 3-RPR's generated C: closed-form inverse kinematics and Jacobian, the tracker's Newton
continuation for forward kinematics, J^-T for the efforts (:mod:`samm.mechanisms.rpr3`)."""

from __future__ import annotations

import math

__all__ = ["DOC", "SOURCE", "constants"]


def constants(mech) -> list[tuple[str, float, str]]:
    """(macro, value, comment) of the design's constants."""
    return [("SAMM_P_X", mech.base_p[0], "base joint P (leg 1)"),
            ("SAMM_P_Y", mech.base_p[1], ""),
            ("SAMM_Q_X", mech.base_q[0], "base joint Q (leg 2)"),
            ("SAMM_Q_Y", mech.base_q[1], ""),
            ("SAMM_R_X", mech.base_r[0], "base joint R (leg 3)"),
            ("SAMM_R_Y", mech.base_r[1], ""),
            ("SAMM_H1", mech.h1, "plate side AC"),
            ("SAMM_H2", mech.h2, "plate side AB"),
            ("SAMM_BETA", mech.beta, "plate angle at A between AB and AC (rad)"),
            ("SAMM_E", mech.e, "distance from A to the handle H"),
            ("SAMM_ALPHA", mech.alpha, "direction of AH from AB (rad)"),
            ("SAMM_D_MIN", mech.d_min, "leg stroke: shortest leg"),
            ("SAMM_D_MAX", mech.d_max, "leg stroke: longest leg"),
            ("SAMM_COS_ALPHA", math.cos(mech.alpha), ""),
            ("SAMM_SIN_ALPHA", math.sin(mech.alpha), ""),
            ("SAMM_COS_BETA", math.cos(mech.beta), ""),
            ("SAMM_SIN_BETA", math.sin(mech.beta), "")]


DOC = """\
3-RPR: pose (x, y, phi) of the handle H, phi in radians; actuators the leg lengths
(d1, d2, d3), |A - P|, |B - Q|, |C - R|; wrench (fx, fy, m), m the moment about H.
samm_jacobian: J with qdot = J xdot (3 x 3, row i = (u_i, r_i x u_i), u_i the unit leg
direction, r_i = joint_i - H; third column per radian). samm_efforts: the leg forces
tau = J^-T w (positive pushing a leg longer). samm_fk follows the guess's assembly mode
(the sign of det J) by Newton's method, at most 20 iterations, as samm's Tracker."""

SOURCE = r"""
static const double samm_p[HP_N] = {SAMM_P_X, SAMM_P_Y, SAMM_Q_X, SAMM_Q_Y, SAMM_R_X,
                                    SAMM_R_Y, SAMM_H1, SAMM_H2, SAMM_BETA, SAMM_E, SAMM_ALPHA,
                                    SAMM_D_MIN, SAMM_D_MAX, SAMM_COS_ALPHA, SAMM_SIN_ALPHA,
                                    SAMM_COS_BETA, SAMM_SIN_BETA};

static int samm_stroke_ok(const double *d)
{
    int i;
    for (i = 0; i < 3; ++i)
        if (!(d[i] >= SAMM_D_MIN && d[i] <= SAMM_D_MAX)) return 0;
    return 1;
}

int samm_ik(const double *pose, double *q)
{
    if (!(samm_finite(pose[0]) && samm_finite(pose[1]) && samm_finite(pose[2]))) {
        q[0] = q[1] = q[2] = NAN;
        return SAMM_ERR_INVALID;
    }
    hp_ik_cs(samm_p, pose[0], pose[1], cos(pose[2]), sin(pose[2]), q);
    return samm_stroke_ok(q) ? SAMM_OK : SAMM_ERR_LIMITS;
}

int samm_fk(const double *q, const double *guess, double *pose)
{
    double prev[3];
    int status;
    prev[0] = guess[0]; prev[1] = guess[1]; prev[2] = guess[2];
    if (!(samm_finite(prev[0]) && samm_finite(prev[1]) && samm_finite(prev[2]))) {
        pose[0] = prev[0]; pose[1] = prev[1]; pose[2] = prev[2];
        return SAMM_ERR_INVALID;
    }
    status = hp_track(samm_p, q, prev, pose, 20);
    if (status != HP_OK) return hp_code(status);
    return samm_stroke_ok(q) ? SAMM_OK : SAMM_ERR_LIMITS;
}

int samm_jacobian(const double *pose, double *J)
{
    double j[6], r;
    const double *b = samm_p;
    int i, singular = 0;
    if (!(samm_finite(pose[0]) && samm_finite(pose[1]) && samm_finite(pose[2]))) {
        for (i = 0; i < 9; ++i) J[i] = NAN;
        return SAMM_ERR_INVALID;
    }
    hp_plate_cs(samm_p, pose[0], pose[1], cos(pose[2]), sin(pose[2]), j);
    for (i = 0; i < 3; ++i) {
        double lx = j[2 * i] - b[2 * i], ly = j[2 * i + 1] - b[2 * i + 1];
        r = sqrt(lx * lx + ly * ly);
        if (r == 0.0) {
            J[3 * i] = J[3 * i + 1] = J[3 * i + 2] = NAN;
            singular = 1;
            continue;
        }
        J[3 * i] = lx / r;
        J[3 * i + 1] = ly / r;
        J[3 * i + 2] = (j[2 * i] - pose[0]) * J[3 * i + 1] - (j[2 * i + 1] - pose[1]) * J[3 * i];
    }
    return singular ? SAMM_ERR_SINGULAR : SAMM_OK;
}

int samm_efforts(const double *pose, const double *wrench, double *efforts)
{
    double J[9], m[9], det, big = 1.0;
    int i, rc = samm_jacobian(pose, J);
    if (rc == SAMM_OK && !(samm_finite(wrench[0]) && samm_finite(wrench[1])
                           && samm_finite(wrench[2])))
        rc = SAMM_ERR_INVALID;
    if (rc == SAMM_OK) {
        for (i = 0; i < 9; ++i) big = fmax(big, fabs(J[i]));
        det = samm_det3(J[0], J[1], J[2], J[3], J[4], J[5], J[6], J[7], J[8]);
        if (!(fabs(det) > 1e-12 * big * big * big)) rc = SAMM_ERR_SINGULAR;
    }
    if (rc != SAMM_OK) {
        efforts[0] = efforts[1] = efforts[2] = NAN;
        return rc;
    }
    for (i = 0; i < 3; ++i) {  /* m = J^T */
        m[3 * i] = J[i]; m[3 * i + 1] = J[3 + i]; m[3 * i + 2] = J[6 + i];
    }
    efforts[0] = wrench[0]; efforts[1] = wrench[1]; efforts[2] = wrench[2];
    if (samm_solve3(m, efforts, 1) != 0) {
        efforts[0] = efforts[1] = efforts[2] = NAN;
        return SAMM_ERR_SINGULAR;
    }
    return SAMM_OK;
}
"""
