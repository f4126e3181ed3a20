"""The 3-RRR's generated C (general geometry, per-leg constants): inverse kinematics in the
design's working mode, forward kinematics by the hanging-plate tracker on the elbows (samm's
``rrr3.track``), J = A^-1 B and the torques J^T w (:mod:`samm.mechanisms.rrr3`)."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["DOC", "SOURCE", "constants"]


def constants(mech) -> list[tuple[str, float, str]]:
    """(macro, value, comment) of the design's constants: the general geometry (base joints,
    plate joints in the plate frame, each leg's lengths) and the equivalent 3-RPR's plate
    (samm's ``rrr3._kernels.rpr3_params``: h1, h2, beta, e, alpha, and delta, the angle of
    c_2 - c_1, by which its angle is turned)."""
    a = np.array(mech.base_xy, dtype=np.float64)
    c = np.array(mech.plate_xy, dtype=np.float64)
    l1, l2 = mech.l1_legs, mech.l2_legs
    out = []
    for i in range(3):
        out += [(f"SAMM_A{i + 1}_X", a[i, 0], f"motor axis A_{i + 1}"),
                (f"SAMM_A{i + 1}_Y", a[i, 1], ""),
                (f"SAMM_C{i + 1}_X", c[i, 0], f"plate joint c_{i + 1} (plate frame)"),
                (f"SAMM_C{i + 1}_Y", c[i, 1], ""),
                (f"SAMM_L1_{i + 1}", l1[i], f"leg {i + 1}: proximal link (motor to elbow)"),
                (f"SAMM_L2_{i + 1}", l2[i], f"leg {i + 1}: distal link (elbow to plate)")]
    for i, s in enumerate(_signs(mech.working_mode), 1):
        out.append((f"SAMM_S{i}", s, f"working mode: sign of b_{i}"))
    out.append(("SAMM_SA", 1.0 if mech.assembly_mode == "+" else -1.0,
                f"assembly mode {mech.assembly_mode!r}: sign of det A"))
    for i, key in enumerate(("q1_limits", "q2_limits", "q3_limits"), 1):
        lim = getattr(mech, key)
        lo, width = (0.0, 8.0) if lim is None else (lim[0], lim[1] - lim[0])
        note = "free motor (a width above a full turn)" if lim is None else "rad"
        out += [(f"SAMM_Q{i}_LO", lo, f"motor {i} range start ({note})"),
                (f"SAMM_Q{i}_WIDTH", width, f"motor {i} range width")]
    delta = math.atan2(c[1, 1] - c[0, 1], c[1, 0] - c[0, 0])
    beta = math.atan2(c[2, 1] - c[0, 1], c[2, 0] - c[0, 0]) - delta
    alpha = math.atan2(-c[0, 1], -c[0, 0]) - delta
    out += [("SAMM_H1", math.hypot(c[2, 0] - c[0, 0], c[2, 1] - c[0, 1]),
             "equivalent 3-RPR: plate side |c_3 - c_1|"),
            ("SAMM_H2", math.hypot(c[1, 0] - c[0, 0], c[1, 1] - c[0, 1]),
             "plate side |c_2 - c_1|"),
            ("SAMM_BETA", beta, "plate angle at c_1 (rad)"),
            ("SAMM_E", math.hypot(c[0, 0], c[0, 1]), "handle offset |c_1|"),
            ("SAMM_ALPHA", alpha, "handle angle (rad)"),
            ("SAMM_DELTA", delta, "angle of c_2 - c_1: the 3-RPR's phi' = phi + delta"),
            ("SAMM_COS_ALPHA", math.cos(alpha), ""), ("SAMM_SIN_ALPHA", math.sin(alpha), ""),
            ("SAMM_COS_BETA", math.cos(beta), ""), ("SAMM_SIN_BETA", math.sin(beta), ""),
            ("SAMM_DMIN", 0.5 * min(l2), "half the shortest distal link"),
            ("SAMM_DMAX", 2.0 * max(l2), "twice the longest distal link"),
            ("SAMM_TYPE2_TOL", 1e-12 * mech._l2_product * mech.plate_rho,
             "type-2 tolerance on |det A|: 1e-12 l2_1 l2_2 l2_3 max_i |c_i|")]
    return out


def _signs(mode: str) -> np.ndarray:
    return np.array([1.0 if c == "+" else -1.0 for c in mode])


DOC = """\
3-RRR: pose (x, y, phi) of the handle P (the plate frame's origin), phi in radians; actuators the
motor angles (q1, q2, q3), rad, counterclockwise from +x; wrench (fx, fy, m), m about P.
samm_jacobian: J = dx/dq = A^-1 B (3 x 3, columns per radian) in the design's working mode.
samm_efforts: the motor torques tau = J^T w. samm_fk: the plate hung from the elbows by the
distal links, by Newton's method from the guess keeping its assembly mode (sign det A), at
most 30 iterations, as samm's rrr3.track. The motor limits are checked (SAMM_ERR_LIMITS)."""

SOURCE = r"""
static const double samm_ax[3] = {SAMM_A1_X, SAMM_A2_X, SAMM_A3_X};
static const double samm_ay[3] = {SAMM_A1_Y, SAMM_A2_Y, SAMM_A3_Y};
static const double samm_cx[3] = {SAMM_C1_X, SAMM_C2_X, SAMM_C3_X};
static const double samm_cy[3] = {SAMM_C1_Y, SAMM_C2_Y, SAMM_C3_Y};
static const double samm_l1[3] = {SAMM_L1_1, SAMM_L1_2, SAMM_L1_3};
static const double samm_l2[3] = {SAMM_L2_1, SAMM_L2_2, SAMM_L2_3};
static const double samm_s[3] = {SAMM_S1, SAMM_S2, SAMM_S3};

static int samm_motors_ok(const double *q)
{
    return samm_angle_in(q[0], SAMM_Q1_LO, SAMM_Q1_WIDTH)
           && samm_angle_in(q[1], SAMM_Q2_LO, SAMM_Q2_WIDTH)
           && samm_angle_in(q[2], SAMM_Q3_LO, SAMM_Q3_WIDTH);
}

static int samm_pose_finite(const double *pose)
{
    return samm_finite(pose[0]) && samm_finite(pose[1]) && samm_finite(pose[2]);
}

/* The plate joints C_i = P + R(phi) c_i, c[6]. */
static void samm_plate(const double *pose, double *c)
{
    double cp = cos(pose[2]), sp = sin(pose[2]);
    int i;
    for (i = 0; i < 3; ++i) {
        c[2 * i] = pose[0] + (cp * samm_cx[i] - sp * samm_cy[i]);
        c[2 * i + 1] = pose[1] + (sp * samm_cx[i] + cp * samm_cy[i]);
    }
}
/* Motor angles of a pose in the working mode; 0 where a leg cannot reach. */
static int samm_angles(const double *pose, double *q)
{
    double c[6];
    int i;
    samm_plate(pose, c);
    for (i = 0; i < 3; ++i) {
        double vx = c[2 * i] - samm_ax[i], vy = c[2 * i + 1] - samm_ay[i], r = hypot(vx, vy);
        double k = (samm_l1[i] * samm_l1[i] + r * r - samm_l2[i] * samm_l2[i])
                   / (2.0 * samm_l1[i] * r), t;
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
    const double d[3] = {SAMM_L2_1, SAMM_L2_2, SAMM_L2_3};
    double p[HP_N], prev[3];
    int i, status;
    prev[0] = guess[0]; prev[1] = guess[1]; prev[2] = guess[2] + SAMM_DELTA;
    if (!(samm_finite(q[0]) && samm_finite(q[1]) && samm_finite(q[2])
          && samm_pose_finite(prev))) {
        pose[0] = guess[0]; pose[1] = guess[1]; pose[2] = guess[2];
        return SAMM_ERR_INVALID;
    }
    /* the equivalent 3-RPR: bases at the elbows, legs l2_i (samm's rrr3 rpr3_params), its
       angle phi' = phi + delta */
    for (i = 0; i < 3; ++i) {
        p[2 * i] = samm_ax[i] + samm_l1[i] * cos(q[i]);
        p[2 * i + 1] = samm_ay[i] + samm_l1[i] * sin(q[i]);
    }
    p[HP_H1] = SAMM_H1; p[HP_H2] = SAMM_H2; p[HP_BETA] = SAMM_BETA;
    p[HP_E] = SAMM_E; p[HP_ALPHA] = SAMM_ALPHA;
    p[HP_CA] = SAMM_COS_ALPHA; p[HP_SA] = SAMM_SIN_ALPHA;
    p[HP_CB] = SAMM_COS_BETA; p[HP_SB] = SAMM_SIN_BETA;
    p[HP_DMIN] = SAMM_DMIN; p[HP_DMAX] = SAMM_DMAX;
    status = hp_track(p, d, prev, pose, 30);
    if (status != HP_OK) {
        pose[0] = guess[0]; pose[1] = guess[1]; pose[2] = guess[2];
        return hp_code(status);
    }
    pose[2] -= SAMM_DELTA;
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
            double ex = samm_ax[i] + samm_l1[i] * cos(q[i]);
            double ey = samm_ay[i] + samm_l1[i] * sin(q[i]);
            double wx = c[2 * i] - ex, wy = c[2 * i + 1] - ey;
            double ox = c[2 * i] - pose[0], oy = c[2 * i + 1] - pose[1];
            a[3 * i] = wx; a[3 * i + 1] = wy; a[3 * i + 2] = ox * wy - oy * wx;
            J[3 * i + i] = (ex - samm_ax[i]) * wy - (ey - samm_ay[i]) * wx;  /* B = diag(b_i) */
        }
        det = samm_det3(a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7], a[8]);
        if (!(fabs(det) > SAMM_TYPE2_TOL)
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
