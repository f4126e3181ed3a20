"""The five-bar pantograph's generated C: inverse kinematics in the design's working mode, the
two circle intersections of forward kinematics (the one nearest the guess, as samm's
``FiveBar.track_pose``), J = A^-1 B and the torques J^T f (:mod:`samm.mechanisms.fivebar`)."""

from __future__ import annotations

from ._common import EFFORTS_2DOF

__all__ = ["DOC", "SOURCE", "constants"]


def constants(mech) -> list[tuple[str, float, str]]:
    """(macro, value, comment) of the design's constants."""
    s1, s2, sa = (float(v) for v in mech.params[5:8])
    out = [("SAMM_D", mech.d, "distance between the motors: O1 = (0, 0), O2 = (d, 0)"),
           ("SAMM_l1", mech.l1, "proximal link 1 (motor 1 to elbow 1)"),
           ("SAMM_l2", mech.l2, "proximal link 2"),
           ("SAMM_L1", mech.L1, "distal link 1 (elbow 1 to the handle)"),
           ("SAMM_L2", mech.L2, "distal link 2"),
           ("SAMM_S1", s1, f"working mode {mech.working_mode!r}: sign of b1"),
           ("SAMM_S2", s2, "sign of b2"),
           ("SAMM_SA", sa, f"assembly mode {mech.assembly_mode!r}: sign of det A")]
    for i, lim in ((1, mech.q1_limits), (2, mech.q2_limits)):
        lo, width = (0.0, 8.0) if lim is None else (lim[0], lim[1] - lim[0])
        note = "free motor (a width above a full turn)" if lim is None else "rad"
        out += [(f"SAMM_Q{i}_LO", lo, f"motor {i} range start ({note})"),
                (f"SAMM_Q{i}_WIDTH", width, f"motor {i} range width")]
    return out


DOC = """\
Five-bar pantograph: pose (x, y) of the handle; actuators the motor angles (q1, q2), rad,
counterclockwise from +x; wrench (fx, fy). samm_jacobian: J = dx/dq = A^-1 B (2 x 2, columns
per radian), in the design's working mode. samm_efforts: the motor torques tau = J^T f.
samm_fk: of the (at most) two handle points of the motor angles, the one nearest the guess,
as samm's FiveBar.track_pose (unique: no iteration). The motor limits are checked
(SAMM_ERR_LIMITS); the elbow limits and handle region of a study are not."""

SOURCE = r"""
static int samm_motors_ok(const double *q)
{
    return samm_angle_in(q[0], SAMM_Q1_LO, SAMM_Q1_WIDTH)
           && samm_angle_in(q[1], SAMM_Q2_LO, SAMM_Q2_WIDTH);
}

/* Motor angles of the handle point (x, y) in the working mode; 0 where a leg cannot reach. */
static int samm_angles(double x, double y, double *q)
{
    const double ox[2] = {0.0, SAMM_D}, lp[2] = {SAMM_l1, SAMM_l2};
    const double ld[2] = {SAMM_L1, SAMM_L2}, s[2] = {SAMM_S1, SAMM_S2};
    int i;
    for (i = 0; i < 2; ++i) {
        double px = x - ox[i], py = y, r = hypot(px, py), c, t;
        c = (lp[i] * lp[i] + r * r - ld[i] * ld[i]) / (2.0 * lp[i] * r);
        if (!(c >= -1.0 && c <= 1.0)) return 0;
        t = atan2(py, px) - s[i] * acos(c);
        q[i] = atan2(sin(t), cos(t));
    }
    return 1;
}

int samm_ik(const double *pose, double *q)
{
    if (!(samm_finite(pose[0]) && samm_finite(pose[1]))) {
        q[0] = q[1] = NAN;
        return SAMM_ERR_INVALID;
    }
    if (!samm_angles(pose[0], pose[1], q)) {
        q[0] = q[1] = NAN;
        return SAMM_ERR_UNREACHABLE;
    }
    return samm_motors_ok(q) ? SAMM_OK : SAMM_ERR_LIMITS;
}

int samm_fk(const double *q, const double *guess, double *pose)
{
    double a1x, a1y, vx, vy, dist, along, h, ux, uy, mx, my, px, py, nx, ny, dp, dn;
    double gx = guess[0], gy = guess[1];
    if (!(samm_finite(q[0]) && samm_finite(q[1]) && samm_finite(gx) && samm_finite(gy))) {
        pose[0] = gx; pose[1] = gy;
        return SAMM_ERR_INVALID;
    }
    a1x = SAMM_l1 * cos(q[0]);
    a1y = SAMM_l1 * sin(q[0]);
    vx = SAMM_D + SAMM_l2 * cos(q[1]) - a1x;
    vy = SAMM_l2 * sin(q[1]) - a1y;
    dist = hypot(vx, vy);
    along = (SAMM_L1 * SAMM_L1 - SAMM_L2 * SAMM_L2 + dist * dist) / (2.0 * dist);
    h = SAMM_L1 * SAMM_L1 - along * along;
    if (!(dist > 0.0 && h >= 0.0 && samm_finite(along))) {
        pose[0] = gx; pose[1] = gy;
        return SAMM_ERR_UNREACHABLE;
    }
    h = sqrt(h);
    ux = vx / dist; uy = vy / dist;
    mx = a1x + along * ux; my = a1y + along * uy;
    px = mx - h * uy; py = my + h * ux;   /* det A > 0: assembly mode "+" */
    nx = mx + h * uy; ny = my - h * ux;   /* det A < 0: "-" */
    if (SAMM_SA < 0.0) { double t = px; px = nx; nx = t; t = py; py = ny; ny = t; }
    dp = sqrt((px - gx) * (px - gx) + (py - gy) * (py - gy));  /* the design's mode first */
    dn = sqrt((nx - gx) * (nx - gx) + (ny - gy) * (ny - gy));
    if (dn < dp) { pose[0] = nx; pose[1] = ny; }
    else { pose[0] = px; pose[1] = py; }
    return samm_motors_ok(q) ? SAMM_OK : SAMM_ERR_LIMITS;
}

int samm_jacobian(const double *pose, double *J)
{
    double q[2], u1x, u1y, u2x, u2y, b1, b2, det;
    int rc = samm_ik(pose, q);
    if (rc == SAMM_OK || rc == SAMM_ERR_LIMITS) {
        double e1x = SAMM_l1 * cos(q[0]), e1y = SAMM_l1 * sin(q[0]);
        double e2x = SAMM_D + SAMM_l2 * cos(q[1]), e2y = SAMM_l2 * sin(q[1]);
        u1x = pose[0] - e1x; u1y = pose[1] - e1y;
        u2x = pose[0] - e2x; u2y = pose[1] - e2y;
        b1 = e1x * u1y - e1y * u1x;
        b2 = (e2x - SAMM_D) * u2y - e2y * u2x;
        det = u1x * u2y - u1y * u2x;
        if (!(fabs(det) > 1e-12 * SAMM_L1 * SAMM_L2)) {
            rc = SAMM_ERR_SINGULAR;  /* type 2: the distal links aligned, J infinite */
        } else {
            J[0] = u2y * b1 / det;  J[1] = -u1y * b2 / det;
            J[2] = -u2x * b1 / det; J[3] = u1x * b2 / det;
            return SAMM_OK;
        }
    }
    J[0] = J[1] = J[2] = J[3] = NAN;
    return rc;
}

""" + EFFORTS_2DOF
