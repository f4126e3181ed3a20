"""The 3-PRR's generated C (general geometry): inverse kinematics in the design's working
mode, forward kinematics by the hanging-plate tracker on the sliders (samm's ``prr3.track``),
J = B^-1 A and the slider forces J^-T w (:mod:`samm.mechanisms.prr3`)."""

from __future__ import annotations

import math

__all__ = ["DOC", "SOURCE", "constants"]


def constants(mech) -> list[tuple[str, float, str]]:
    """(macro, value, comment) of the design's constants: the general geometry (rails' origins
    and directions, plate joints, per-leg links) and the tracker's 3-RPR plate constants as
    samm's kernels compute them (``_kernels.rail``, ``_kernels.plate3``)."""
    from ...mechanisms.prr3 import rails
    from ...mechanisms.prr3._kernels import plate3, rail

    a, d = rails(mech)
    out = [("SAMM_RHO_MIN", mech.rho_min, "slider stroke start"),
           ("SAMM_RHO_MAX", mech.rho_max, "slider stroke end")]
    for i, c in enumerate(mech.working_mode, 1):
        out.append((f"SAMM_S{i}", 1.0 if c == "+" else -1.0, f"working mode: sign of b_{i}"))
    out.append(("SAMM_SA", 1.0 if mech.assembly_mode == "+" else -1.0,
                f"assembly mode {mech.assembly_mode!r}: sign of det A"))
    params = mech.params
    c = mech.plate_points
    for i in range(3):
        tx, ty, tdx, tdy = rail(params, i)
        out += [(f"SAMM_L{i + 1}", mech.legs[i], f"distal link {i + 1}"),
                (f"SAMM_C{i + 1}_X", c[i, 0], f"plate joint c_{i + 1} in the plate frame"),
                (f"SAMM_C{i + 1}_Y", c[i, 1], ""),
                (f"SAMM_A{i + 1}_X", a[i, 0], f"rail {i + 1}: origin A_{i + 1}"),
                (f"SAMM_A{i + 1}_Y", a[i, 1], ""),
                (f"SAMM_D{i + 1}_X", d[i, 0], f"rail {i + 1}: unit direction d_{i + 1}"),
                (f"SAMM_D{i + 1}_Y", d[i, 1], ""),
                # the tracker's rails, as samm's kernel computes them
                (f"SAMM_TA{i + 1}_X", tx, ""), (f"SAMM_TA{i + 1}_Y", ty, ""),
                (f"SAMM_TD{i + 1}_X", tdx, ""), (f"SAMM_TD{i + 1}_Y", tdy, "")]
    h1, h2, beta, e, alpha, delta = plate3(params)
    out += [("SAMM_H1", h1, "the tracker's 3-RPR plate: side |c3 - c1|"),
            ("SAMM_H2", h2, "side |c2 - c1|"), ("SAMM_BETA", beta, "angle at c1 (rad)"),
            ("SAMM_E", e, "handle offset |c1|"), ("SAMM_ALPHA", alpha, "handle angle (rad)"),
            ("SAMM_COS_ALPHA", math.cos(alpha), ""), ("SAMM_SIN_ALPHA", math.sin(alpha), ""),
            ("SAMM_COS_BETA", math.cos(beta), ""), ("SAMM_SIN_BETA", math.sin(beta), ""),
            ("SAMM_DELTA", delta, "its plate angle is phi + delta (rad)"),
            ("SAMM_LMIN", min(mech.legs), "shortest distal link"),
            ("SAMM_LMAX", max(mech.legs), "longest distal link"),
            ("SAMM_TYPE2", 1e-12 * math.prod(mech.legs) * mech.plate_rho,
             "type-2 tolerance on det A: 1e-12 l1 l2 l3 max|c_i|")]
    return out


DOC = """\
3-PRR: pose (x, y, phi) of the handle P at the plate frame's origin, phi in radians;
actuators the slider positions (rho1, rho2, rho3) along the rails from A_i (signed lengths);
wrench (fx, fy, m), m about P. samm_jacobian: J = B^-1 A with qdot = J xdot (3 x 3, third column per
radian) in the design's working mode. samm_efforts: the slider forces tau = J^-T w. samm_fk:
the plate hung from the sliders by the distal links, by Newton's method from the guess
keeping its assembly mode (sign det A), at most 30 iterations, as samm's prr3.track. The
stroke [rho_min, rho_max] is checked (SAMM_ERR_LIMITS)."""

SOURCE = r"""
static const double samm_ax[3] = {SAMM_A1_X, SAMM_A2_X, SAMM_A3_X};
static const double samm_ay[3] = {SAMM_A1_Y, SAMM_A2_Y, SAMM_A3_Y};
static const double samm_dx[3] = {SAMM_D1_X, SAMM_D2_X, SAMM_D3_X};
static const double samm_dy[3] = {SAMM_D1_Y, SAMM_D2_Y, SAMM_D3_Y};
static const double samm_s[3] = {SAMM_S1, SAMM_S2, SAMM_S3};

static int samm_stroke_ok(const double *rho)
{
    int i;
    for (i = 0; i < 3; ++i)
        if (!(rho[i] >= SAMM_RHO_MIN && rho[i] <= SAMM_RHO_MAX)) return 0;
    return 1;
}

static const double samm_l[3] = {SAMM_L1, SAMM_L2, SAMM_L3};
static const double samm_cx[3] = {SAMM_C1_X, SAMM_C2_X, SAMM_C3_X};
static const double samm_cy[3] = {SAMM_C1_Y, SAMM_C2_Y, SAMM_C3_Y};

static int samm_pose_finite(const double *pose)
{
    return samm_finite(pose[0]) && samm_finite(pose[1]) && samm_finite(pose[2]);
}

/* The plate joints C_i = P + R(phi) c_i, c[6]. */
static void samm_plate(const double *pose, double *c)
{
    double cs = cos(pose[2]), sn = sin(pose[2]);
    int i;
    for (i = 0; i < 3; ++i) {
        c[2 * i] = pose[0] + (cs * samm_cx[i] - sn * samm_cy[i]);
        c[2 * i + 1] = pose[1] + (sn * samm_cx[i] + cs * samm_cy[i]);
    }
}

/* Slider positions of a pose in the working mode; 0 where a plate joint is out of reach. */
static int samm_sliders(const double *pose, double *rho)
{
    double c[6];
    int i;
    samm_plate(pose, c);
    for (i = 0; i < 3; ++i) {
        double vx = c[2 * i] - samm_ax[i], vy = c[2 * i + 1] - samm_ay[i];
        double t = vx * samm_dx[i] + vy * samm_dy[i], n = vx * samm_dy[i] - vy * samm_dx[i];
        double h2 = samm_l[i] * samm_l[i] - n * n;
        if (h2 < 0.0 && h2 >= -1e-12 * samm_l[i] * samm_l[i]) h2 = 0.0;
        if (!(h2 >= 0.0)) return 0;
        rho[i] = t - samm_s[i] * sqrt(h2);
    }
    return 1;
}

int samm_ik(const double *pose, double *q)
{
    if (!samm_pose_finite(pose)) {
        q[0] = q[1] = q[2] = NAN;
        return SAMM_ERR_INVALID;
    }
    if (!samm_sliders(pose, q)) {
        q[0] = q[1] = q[2] = NAN;
        return SAMM_ERR_UNREACHABLE;
    }
    return samm_stroke_ok(q) ? SAMM_OK : SAMM_ERR_LIMITS;
}

int samm_fk(const double *q, const double *guess, double *pose)
{
    const double d[3] = {SAMM_L1, SAMM_L2, SAMM_L3};
    const double tx[3] = {SAMM_TA1_X, SAMM_TA2_X, SAMM_TA3_X};
    const double ty[3] = {SAMM_TA1_Y, SAMM_TA2_Y, SAMM_TA3_Y};
    const double tdx[3] = {SAMM_TD1_X, SAMM_TD2_X, SAMM_TD3_X};
    const double tdy[3] = {SAMM_TD1_Y, SAMM_TD2_Y, SAMM_TD3_Y};
    double p[HP_N], prev[3];
    int i, status;
    prev[0] = guess[0]; prev[1] = guess[1]; prev[2] = guess[2] + SAMM_DELTA;
    if (!(samm_pose_finite(q) && samm_pose_finite(prev))) {
        pose[0] = guess[0]; pose[1] = guess[1]; pose[2] = guess[2];
        return SAMM_ERR_INVALID;
    }
    /* the equivalent 3-RPR: bases at the sliders, legs l_i (samm's prr3 rpr3_params) */
    for (i = 0; i < 3; ++i) {
        p[2 * i] = tx[i] + q[i] * tdx[i];
        p[2 * i + 1] = ty[i] + q[i] * tdy[i];
    }
    p[HP_H1] = SAMM_H1; p[HP_H2] = SAMM_H2; p[HP_BETA] = SAMM_BETA;
    p[HP_E] = SAMM_E; p[HP_ALPHA] = SAMM_ALPHA;
    p[HP_CA] = SAMM_COS_ALPHA; p[HP_SA] = SAMM_SIN_ALPHA;
    p[HP_CB] = SAMM_COS_BETA; p[HP_SB] = SAMM_SIN_BETA;
    p[HP_DMIN] = 0.5 * SAMM_LMIN; p[HP_DMAX] = 2.0 * SAMM_LMAX;
    status = hp_track(p, d, prev, pose, 30);
    if (status != HP_OK) {
        pose[0] = guess[0]; pose[1] = guess[1]; pose[2] = guess[2];
        return hp_code(status);
    }
    pose[2] -= SAMM_DELTA;
    return samm_stroke_ok(q) ? SAMM_OK : SAMM_ERR_LIMITS;
}

/* The implicit model at a pose: rows of A (a[9]) and b_i (b[3]); the samm_ik code. */
static int samm_model(const double *pose, double *a, double *b)
{
    double rho[3], c[6];
    int i;
    if (!samm_pose_finite(pose)) return SAMM_ERR_INVALID;
    if (!samm_sliders(pose, rho)) return SAMM_ERR_UNREACHABLE;
    samm_plate(pose, c);
    for (i = 0; i < 3; ++i) {
        double wx = c[2 * i] - (samm_ax[i] + rho[i] * samm_dx[i]);
        double wy = c[2 * i + 1] - (samm_ay[i] + rho[i] * samm_dy[i]);
        double ox = c[2 * i] - pose[0], oy = c[2 * i + 1] - pose[1];
        a[3 * i] = wx; a[3 * i + 1] = wy; a[3 * i + 2] = ox * wy - oy * wx;
        b[i] = wx * samm_dx[i] + wy * samm_dy[i];
        if (!(fabs(b[i]) > 1e-12 * samm_l[i])) return SAMM_ERR_SINGULAR;  /* type 1 */
    }
    return SAMM_OK;
}

int samm_jacobian(const double *pose, double *J)
{
    double a[9], b[3];
    int i, rc = samm_model(pose, a, b);
    for (i = 0; i < 9; ++i) J[i] = rc == SAMM_OK ? a[i] / b[i / 3] : NAN;
    return rc;
}

int samm_efforts(const double *pose, const double *wrench, double *efforts)
{
    double a[9], b[3], m[9], det;
    int i, rc = samm_model(pose, a, b);
    if (rc == SAMM_OK && !samm_pose_finite(wrench)) rc = SAMM_ERR_INVALID;
    if (rc == SAMM_OK) {
        det = samm_det3(a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7], a[8]);
        if (!(fabs(det) > SAMM_TYPE2))
            rc = SAMM_ERR_SINGULAR;  /* type 2 */
    }
    if (rc == SAMM_OK) {
        for (i = 0; i < 3; ++i) {  /* m = A^T */
            m[3 * i] = a[i]; m[3 * i + 1] = a[3 + i]; m[3 * i + 2] = a[6 + i];
            efforts[i] = wrench[i];
        }
        if (samm_solve3(m, efforts, 1) != 0) rc = SAMM_ERR_SINGULAR;
    }
    if (rc != SAMM_OK) {
        efforts[0] = efforts[1] = efforts[2] = NAN;
        return rc;
    }
    for (i = 0; i < 3; ++i) efforts[i] *= b[i];
    return SAMM_OK;
}
"""
