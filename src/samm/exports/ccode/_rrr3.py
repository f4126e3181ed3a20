"""The symmetric 3-RRR's generated C: inverse kinematics in the design's working mode, forward
kinematics by the hanging-plate tracker on the elbows (samm's ``rrr3.track``), J = A^-1 B and
the torques J^T w (:mod:`samm.mechanisms.rrr3`)."""

from __future__ import annotations

import math

import numpy as np

from ._common import PLATE3

__all__ = ["DOC", "SOURCE", "constants"]


def constants(mech) -> list[tuple[str, float, str]]:
    """(macro, value, comment) of the design's constants."""
    from ...mechanisms._planar.circle import CA, SNA
    from ...mechanisms.rrr3 import ANGLES, base_joints

    a = base_joints(mech)
    out = [("SAMM_BASE_RADIUS", mech.base_radius, "R_b, the motors' circle"),
           ("SAMM_PLATE_RADIUS", mech.plate_radius, "R_p, the plate joints' circle"),
           ("SAMM_l1", mech.l1, "proximal links (motor to elbow)"),
           ("SAMM_l2", mech.l2, "distal links (elbow to plate joint)")]
    for i, s in enumerate(_signs(mech.working_mode), 1):
        out.append((f"SAMM_S{i}", s, f"working mode: sign of b_{i}"))
    out.append(("SAMM_SA", 1.0 if mech.assembly_mode == "+" else -1.0,
                f"assembly mode {mech.assembly_mode!r}: sign of det A"))
    for i in range(3):
        out += [(f"SAMM_ANGLE{i + 1}", ANGLES[i], f"joint angle a_{i + 1} (rad)"),
                (f"SAMM_A{i + 1}_X", a[i, 0], f"motor axis A_{i + 1}"),
                (f"SAMM_A{i + 1}_Y", a[i, 1], ""),
                # the tracker's base points, as samm's kernel computes them (R_b cos a_i exact)
                (f"SAMM_TA{i + 1}_X", mech.base_radius * CA[i], ""),
                (f"SAMM_TA{i + 1}_Y", mech.base_radius * SNA[i], "")]
    for i, key in enumerate(("q1_limits", "q2_limits", "q3_limits"), 1):
        lim = getattr(mech, key)
        lo, width = (0.0, 8.0) if lim is None else (lim[0], lim[1] - lim[0])
        note = "free motor (a width above a full turn)" if lim is None else "rad"
        out += [(f"SAMM_Q{i}_LO", lo, f"motor {i} range start ({note})"),
                (f"SAMM_Q{i}_WIDTH", width, f"motor {i} range width")]
    out += [("SAMM_SQRT3_RP", math.sqrt(3.0) * mech.plate_radius, "plate side sqrt(3) R_p")]
    return out


def _signs(mode: str) -> np.ndarray:
    return np.array([1.0 if c == "+" else -1.0 for c in mode])


DOC = """\
3-RRR: pose (x, y, phi) of the handle P at the plate's centre, phi in radians; actuators the
motor angles (q1, q2, q3), rad, counterclockwise from +x; wrench (fx, fy, m), m about P.
samm_jacobian: J = dx/dq = A^-1 B (3 x 3, columns per radian) in the design's working mode.
samm_efforts: the motor torques tau = J^T w. samm_fk: the plate hung from the elbows by the
distal links, by Newton's method from the guess keeping its assembly mode (sign det A), at
most 30 iterations, as samm's rrr3.track. The motor limits are checked (SAMM_ERR_LIMITS)."""

SOURCE = r"""
static const double samm_ang[3] = {SAMM_ANGLE1, SAMM_ANGLE2, SAMM_ANGLE3};
static const double samm_ax[3] = {SAMM_A1_X, SAMM_A2_X, SAMM_A3_X};
static const double samm_ay[3] = {SAMM_A1_Y, SAMM_A2_Y, SAMM_A3_Y};
static const double samm_s[3] = {SAMM_S1, SAMM_S2, SAMM_S3};

static int samm_motors_ok(const double *q)
{
    return samm_angle_in(q[0], SAMM_Q1_LO, SAMM_Q1_WIDTH)
           && samm_angle_in(q[1], SAMM_Q2_LO, SAMM_Q2_WIDTH)
           && samm_angle_in(q[2], SAMM_Q3_LO, SAMM_Q3_WIDTH);
}

""" + PLATE3 + r"""
/* Motor angles of a pose in the working mode; 0 where a leg cannot reach. */
static int samm_angles(const double *pose, double *q)
{
    double c[6];
    int i;
    samm_plate(pose, c);
    for (i = 0; i < 3; ++i) {
        double vx = c[2 * i] - samm_ax[i], vy = c[2 * i + 1] - samm_ay[i], r = hypot(vx, vy);
        double k = (SAMM_l1 * SAMM_l1 + r * r - SAMM_l2 * SAMM_l2) / (2.0 * SAMM_l1 * r), t;
        if (fabs(k) - 1.0 <= 1e-12) k = fmin(fmax(k, -1.0), 1.0);
        if (!(k >= -1.0 && k <= 1.0)) return 0;
        t = atan2(vy, vx) - samm_s[i] * acos(k);
        q[i] = atan2(sin(t), cos(t));
    }
    return 1;
}

int samm_ik(const double *pose, double *q)
{
    if (!samm_pose_finite(pose)) {
        q[0] = q[1] = q[2] = NAN;
        return SAMM_ERR_INVALID;
    }
    if (!samm_angles(pose, q)) {
        q[0] = q[1] = q[2] = NAN;
        return SAMM_ERR_UNREACHABLE;
    }
    return samm_motors_ok(q) ? SAMM_OK : SAMM_ERR_LIMITS;
}

int samm_fk(const double *q, const double *guess, double *pose)
{
    const double d[3] = {SAMM_l2, SAMM_l2, SAMM_l2};
    double p[HP_N], prev[3];
    int i, status;
    prev[0] = guess[0]; prev[1] = guess[1]; prev[2] = guess[2];
    if (!(samm_finite(q[0]) && samm_finite(q[1]) && samm_finite(q[2])
          && samm_pose_finite(prev))) {
        pose[0] = prev[0]; pose[1] = prev[1]; pose[2] = prev[2];
        return SAMM_ERR_INVALID;
    }
    /* the equivalent 3-RPR: bases at the elbows, every leg l2 (samm's rrr3 rpr3_params) */
    {
        const double tx[3] = {SAMM_TA1_X, SAMM_TA2_X, SAMM_TA3_X};
        const double ty[3] = {SAMM_TA1_Y, SAMM_TA2_Y, SAMM_TA3_Y};
        for (i = 0; i < 3; ++i) {
            p[2 * i] = tx[i] + SAMM_l1 * cos(q[i]);
            p[2 * i + 1] = ty[i] + SAMM_l1 * sin(q[i]);
        }
    }
    p[HP_H1] = SAMM_SQRT3_RP; p[HP_H2] = SAMM_SQRT3_RP; p[HP_BETA] = SAMM_PI_3;
    p[HP_E] = SAMM_PLATE_RADIUS; p[HP_ALPHA] = SAMM_PI_6;
    p[HP_CA] = SAMM_COS_PI_6; p[HP_SA] = SAMM_SIN_PI_6;
    p[HP_CB] = SAMM_COS_PI_3; p[HP_SB] = SAMM_SIN_PI_3;
    p[HP_DMIN] = 0.5 * SAMM_l2; p[HP_DMAX] = 2.0 * SAMM_l2;
    status = hp_track(p, d, prev, pose, 30);
    if (status != HP_OK) return hp_code(status);
    return samm_motors_ok(q) ? SAMM_OK : SAMM_ERR_LIMITS;
}

int samm_jacobian(const double *pose, double *J)
{
    double q[3], c[6], a[9], det;
    int i, rc;
    if (!samm_pose_finite(pose)) rc = SAMM_ERR_INVALID;
    else rc = samm_angles(pose, q) ? SAMM_OK : SAMM_ERR_UNREACHABLE;
    if (rc == SAMM_OK) {
        samm_plate(pose, c);
        for (i = 0; i < 9; ++i) J[i] = 0.0;
        for (i = 0; i < 3; ++i) {
            double ex = samm_ax[i] + SAMM_l1 * cos(q[i]), ey = samm_ay[i] + SAMM_l1 * sin(q[i]);
            double wx = c[2 * i] - ex, wy = c[2 * i + 1] - ey;
            double ox = c[2 * i] - pose[0], oy = c[2 * i + 1] - pose[1];
            a[3 * i] = wx; a[3 * i + 1] = wy; a[3 * i + 2] = ox * wy - oy * wx;
            J[3 * i + i] = (ex - samm_ax[i]) * wy - (ey - samm_ay[i]) * wx;  /* B = diag(b_i) */
        }
        det = samm_det3(a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7], a[8]);
        if (!(fabs(det) > 1e-12 * SAMM_l2 * SAMM_l2 * SAMM_l2 * SAMM_PLATE_RADIUS)
            || samm_solve3(a, J, 3) != 0)
            rc = SAMM_ERR_SINGULAR;  /* type 2: the distal links' lines meet in a point */
        else
            return SAMM_OK;
    }
    for (i = 0; i < 9; ++i) J[i] = NAN;
    return rc;
}

int samm_efforts(const double *pose, const double *wrench, double *efforts)
{
    double J[9];
    int i, rc = samm_jacobian(pose, J);
    if (rc == SAMM_OK && !samm_pose_finite(wrench)) rc = SAMM_ERR_INVALID;
    if (rc != SAMM_OK) {
        efforts[0] = efforts[1] = efforts[2] = NAN;
        return rc;
    }
    for (i = 0; i < 3; ++i)
        efforts[i] = J[i] * wrench[0] + J[3 + i] * wrench[1] + J[6 + i] * wrench[2];
    return SAMM_OK;
}
"""
