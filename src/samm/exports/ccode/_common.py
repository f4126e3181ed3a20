"""C text shared by every mechanism's generated code: return codes, small linear algebra, the
revolute-limit test and the hanging-plate tracker (the 3-RPR's Newton continuation, which the
3-RRR and the 3-PRR reuse with their elbows or sliders as the bases).

Each piece is a port, line for line, of the NumPy or Numba code it names, so that the generated
functions return what samm returns (``tests/test_ccode.py`` compares them at random poses).
"""

from __future__ import annotations

import math

__all__ = ["EFFORTS_2DOF", "ERROR_CODES", "HANGING", "HELPERS", "PLATE3", "literal"]

#: (macro, value, meaning) of the generated functions' return codes, in the header's order.
ERROR_CODES = (
    ("SAMM_OK", 0, "success"),
    ("SAMM_ERR_UNREACHABLE", -1, "the pose is out of reach (no inverse kinematics), or the"
                                 " actuator values cannot be assembled"),
    ("SAMM_ERR_LIMITS", -2, "an actuator value is outside its limits (the outputs are still"
                            " written: the values or the pose the limits exclude)"),
    ("SAMM_ERR_SINGULAR", -3, "the pose is singular: the Jacobian or the statics are not"
                              " defined there"),
    ("SAMM_ERR_NO_CONVERGENCE", -4, "forward kinematics: Newton's method from the guess did"
                                    " not converge (values not reachable from the guess)"),
    ("SAMM_ERR_MODE_CHANGE", -5, "forward kinematics: the solution from the guess is in"
                                 " another assembly mode (a singularity lies between them)"),
    ("SAMM_ERR_INVALID", -6, "an input is not finite (or a leg length is not positive)"),
)


def literal(value: float) -> str:
    """An exact C double literal of ``value`` (``%.17g``, which round-trips every double),
    with a decimal point so that it is never read as an integer."""
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"a design constant must be finite, got {v!r}")
    text = f"{v:.17g}"
    if not any(c in text for c in ".en"):
        text += ".0"
    return text


HELPERS = r"""
#define SAMM_TWO_PI 6.2831853071795862
#define SAMM_PI_3 1.0471975511965976
#define SAMM_PI_6 0.52359877559829882
#define SAMM_COS_PI_3 0.50000000000000011
#define SAMM_SIN_PI_3 0.8660254037844386
#define SAMM_COS_PI_6 0.86602540378443871
#define SAMM_SIN_PI_6 0.49999999999999994

static int samm_finite(double v) { return isfinite(v) != 0; }

/* The determinant of the 3x3 matrix of rows (a00 a01 a02), (a10 ...), (a20 ...). */
static double samm_det3(double a00, double a01, double a02, double a10, double a11, double a12,
                        double a20, double a21, double a22)
{
    return a00 * (a11 * a22 - a12 * a21) - a01 * (a10 * a22 - a12 * a20)
           + a02 * (a10 * a21 - a11 * a20);
}

/* Solve the row-major 3x3 system m x = b for nrhs right-hand sides (b: 3 x nrhs, row-major,
   overwritten by x) by Gaussian elimination with partial pivoting, as LAPACK's dgesv.
   Returns 0, or -1 for an exactly singular matrix. */
static int samm_solve3(double *m, double *b, int nrhs)
{
    int k, i, j;
    for (k = 0; k < 3; ++k) {
        int p = k;
        for (i = k + 1; i < 3; ++i)
            if (fabs(m[3 * i + k]) > fabs(m[3 * p + k])) p = i;
        if (m[3 * p + k] == 0.0) return -1;
        if (p != k) {
            for (j = 0; j < 3; ++j) { double t = m[3 * k + j]; m[3 * k + j] = m[3 * p + j];
                                      m[3 * p + j] = t; }
            for (j = 0; j < nrhs; ++j) { double t = b[nrhs * k + j];
                                         b[nrhs * k + j] = b[nrhs * p + j];
                                         b[nrhs * p + j] = t; }
        }
        for (i = k + 1; i < 3; ++i) {
            double f = m[3 * i + k] / m[3 * k + k];
            for (j = k; j < 3; ++j) m[3 * i + j] -= f * m[3 * k + j];
            for (j = 0; j < nrhs; ++j) b[nrhs * i + j] -= f * b[nrhs * k + j];
        }
    }
    for (k = 2; k >= 0; --k)
        for (j = 0; j < nrhs; ++j) {
            double s = b[nrhs * k + j];
            for (i = k + 1; i < 3; ++i) s -= m[3 * k + i] * b[nrhs * i + j];
            b[nrhs * k + j] = s / m[3 * k + k];
        }
    return 0;
}

/* Whether the angle q lies in [lo, lo + width] modulo a full turn (samm's in_angle_range;
   a width of a full turn or more: every angle). */
static int samm_angle_in(double q, double lo, double width)
{
    double t;
    if (width >= SAMM_TWO_PI) return 1;
    t = fmod(q - lo, SAMM_TWO_PI);
    if (t < 0.0) t += SAMM_TWO_PI;
    return t <= width;
}
"""

# The 3-RPR's tracking forward kinematics (samm.mechanisms.rpr3._kernels: plate_point, ik_point,
# det_j_point, _closure, _newton, _relative_residual, track), on a packed 3-RPR parameter vector
# p[HP_N] = (P, Q, R, h1, h2, beta, e, alpha, d_min, d_max, cos alpha, sin alpha, cos beta,
# sin beta): the sines and cosines of phi + alpha and phi + beta come from angle sums (two
# trigonometric calls a Newton step instead of four; the same values to rounding).
HANGING = r"""
enum { HP_PX, HP_PY, HP_QX, HP_QY, HP_RX, HP_RY, HP_H1, HP_H2, HP_BETA, HP_E, HP_ALPHA,
       HP_DMIN, HP_DMAX, HP_CA, HP_SA, HP_CB, HP_SB, HP_N };
enum { HP_OK, HP_NO_CONVERGENCE, HP_MODE_CHANGE, HP_SINGULAR, HP_INVALID };

/* Plate joints A, B, C (j[6]) at (x, y) with c = cos phi, s = sin phi; the angle sums
   phi + alpha, phi + beta from the design's cos and sin of alpha and beta. */
static void hp_plate_cs(const double *p, double x, double y, double c, double s, double *j)
{
    double ca = c * p[HP_CA] - s * p[HP_SA], sa = s * p[HP_CA] + c * p[HP_SA];
    double cb = c * p[HP_CB] - s * p[HP_SB], sb = s * p[HP_CB] + c * p[HP_SB];
    j[0] = x - p[HP_E] * ca;
    j[1] = y - p[HP_E] * sa;
    j[2] = j[0] + p[HP_H2] * c;
    j[3] = j[1] + p[HP_H2] * s;
    j[4] = j[0] + p[HP_H1] * cb;
    j[5] = j[1] + p[HP_H1] * sb;
}

static void hp_ik_cs(const double *p, double x, double y, double c, double s, double *d)
{
    double j[6], v[6];
    int i;
    hp_plate_cs(p, x, y, c, s, j);
    for (i = 0; i < 6; ++i) v[i] = j[i] - p[i];
    d[0] = sqrt(v[0] * v[0] + v[1] * v[1]);
    d[1] = sqrt(v[2] * v[2] + v[3] * v[3]);
    d[2] = sqrt(v[4] * v[4] + v[5] * v[5]);
}

static double hp_det_j_cs(const double *p, double x, double y, double c, double s)
{
    double j[6], u1x, u1y, u2x, u2y, u3x, u3y, n1, n2, n3, m1, m2, m3;
    hp_plate_cs(p, x, y, c, s, j);
    u1x = j[0] - p[HP_PX]; u1y = j[1] - p[HP_PY];
    u2x = j[2] - p[HP_QX]; u2y = j[3] - p[HP_QY];
    u3x = j[4] - p[HP_RX]; u3y = j[5] - p[HP_RY];
    n1 = sqrt(u1x * u1x + u1y * u1y);
    n2 = sqrt(u2x * u2x + u2y * u2y);
    n3 = sqrt(u3x * u3x + u3y * u3y);
    if (n1 == 0.0 || n2 == 0.0 || n3 == 0.0) return NAN;
    m1 = (j[0] - x) * u1y - (j[1] - y) * u1x;
    m2 = (j[2] - x) * u2y - (j[3] - y) * u2x;
    m3 = (j[4] - x) * u3y - (j[5] - y) * u3x;
    return samm_det3(u1x, u1y, m1, u2x, u2y, m2, u3x, u3y, m3) / (n1 * n2 * n3);
}

/* Squared-closure residuals g[3] and their Jacobian m[9] w.r.t. (ax, ay, phi), a = A - P. */
static void hp_closure(const double *p, const double *d, double ax, double ay, double phi,
                       double *g, double *m)
{
    double qx = p[HP_QX] - p[HP_PX], qy = p[HP_QY] - p[HP_PY];
    double rx = p[HP_RX] - p[HP_PX], ry = p[HP_RY] - p[HP_PY];
    double c = cos(phi), s = sin(phi);
    double cb = c * p[HP_CB] - s * p[HP_SB], sb = s * p[HP_CB] + c * p[HP_SB];
    double w2x = ax + p[HP_H2] * c - qx, w2y = ay + p[HP_H2] * s - qy;
    double w3x = ax + p[HP_H1] * cb - rx, w3y = ay + p[HP_H1] * sb - ry;
    g[0] = ax * ax + ay * ay - d[0] * d[0];
    g[1] = w2x * w2x + w2y * w2y - d[1] * d[1];
    g[2] = w3x * w3x + w3y * w3y - d[2] * d[2];
    m[0] = 2.0 * ax; m[1] = 2.0 * ay; m[2] = 0.0;
    m[3] = 2.0 * w2x; m[4] = 2.0 * w2y; m[5] = 2.0 * p[HP_H2] * (-w2x * s + w2y * c);
    m[6] = 2.0 * w3x; m[7] = 2.0 * w3y; m[8] = 2.0 * p[HP_H1] * (-w3x * sb + w3y * cb);
}

/* Newton's method on the closures; 0 only where the iteration broke down. */
static int hp_newton(const double *p, const double *d, double *ax, double *ay, double *phi,
                     int max_iter, double scale)
{
    double tiny = 1e-15 * scale * scale, g[3], m[9], det, dx, dy, dp;
    int it;
    for (it = 0; it < max_iter; ++it) {
        hp_closure(p, d, *ax, *ay, *phi, g, m);
        if (fabs(g[0]) <= tiny && fabs(g[1]) <= tiny && fabs(g[2]) <= tiny) return 1;
        det = samm_det3(m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8]);
        if (det == 0.0 || !samm_finite(det)) return 0;
        dx = samm_det3(g[0], m[1], m[2], g[1], m[4], m[5], g[2], m[7], m[8]) / det;
        dy = samm_det3(m[0], g[0], m[2], m[3], g[1], m[5], m[6], g[2], m[8]) / det;
        dp = samm_det3(m[0], m[1], g[0], m[3], m[4], g[1], m[6], m[7], g[2]) / det;
        *ax -= dx; *ay -= dy; *phi -= dp;
        if (fabs(dx) + fabs(dy) <= 1e-15 * scale && fabs(dp) <= 1e-15) return 1;
    }
    return samm_finite(*ax + *ay + *phi);
}

static double hp_residual(const double *p, const double *d, double x, double y, double c,
                          double s)
{
    double e[3], worst, big;
    hp_ik_cs(p, x, y, c, s, e);
    worst = fmax(fmax(fabs(e[0] - d[0]), fabs(e[1] - d[1])), fabs(e[2] - d[2]));
    big = fmax(fmax(d[0], d[1]), d[2]);
    return worst / big;
}

/* The pose of leg lengths d nearest prev in its assembly mode (samm's rpr3 track); writes the
   pose, or prev on failure, into out (which may be prev). Returns an HP_ status. */
static int hp_track(const double *p, const double *d, const double *prev, double *out,
                    int max_iter)
{
    double x0 = prev[0], y0 = prev[1], phi0 = prev[2], scale, ax, ay, phi, x, y, c, s;
    double c0 = cos(phi0), s0 = sin(phi0);
    int status = HP_OK;
    if (!(0.0 < d[0] && d[0] < INFINITY && 0.0 < d[1] && d[1] < INFINITY && 0.0 < d[2]
          && d[2] < INFINITY)) {
        out[0] = x0; out[1] = y0; out[2] = phi0;
        return HP_INVALID;
    }
    scale = d[0] + d[1] + d[2] + p[HP_H1] + p[HP_H2];
    ax = x0 - p[HP_E] * (c0 * p[HP_CA] - s0 * p[HP_SA]) - p[HP_PX];
    ay = y0 - p[HP_E] * (s0 * p[HP_CA] + c0 * p[HP_SA]) - p[HP_PY];
    phi = phi0;
    if (!hp_newton(p, d, &ax, &ay, &phi, max_iter, scale)) {
        status = HP_NO_CONVERGENCE;
    }
    c = cos(phi);
    s = sin(phi);
    x = p[HP_PX] + ax + p[HP_E] * (c * p[HP_CA] - s * p[HP_SA]);
    y = p[HP_PY] + ay + p[HP_E] * (s * p[HP_CA] + c * p[HP_SA]);
    if (status == HP_OK && !(hp_residual(p, d, x, y, c, s) <= 1e-9)) {
        status = HP_NO_CONVERGENCE;
    }
    if (status == HP_OK) {
        double w_new = hp_det_j_cs(p, x, y, c, s), w_old = hp_det_j_cs(p, x0, y0, c0, s0);
        if (!(fabs(w_new) > 1e-12 * scale)) status = HP_SINGULAR;
        else if (w_new * w_old < 0.0) status = HP_MODE_CHANGE;
    }
    if (status == HP_OK) { out[0] = x; out[1] = y; out[2] = phi; }
    else { out[0] = x0; out[1] = y0; out[2] = phi0; }
    return status;
}

/* An HP_ status as the SAMM_ERR_ code samm_fk returns. */
static int hp_code(int status)
{
    switch (status) {
    case HP_OK: return SAMM_OK;
    case HP_NO_CONVERGENCE: return SAMM_ERR_NO_CONVERGENCE;
    case HP_MODE_CHANGE: return SAMM_ERR_MODE_CHANGE;
    case HP_SINGULAR: return SAMM_ERR_SINGULAR;
    default: return SAMM_ERR_INVALID;
    }
}
"""


# The symmetric plate of the 3-RRR and the 3-PRR (samm.mechanisms.rrr3/prr3: plate joints
# C_i = P + R_p u(phi + a_i)); it follows the mechanism's own ``samm_ang`` table.
PLATE3 = r"""
static int samm_pose_finite(const double *pose)
{
    return samm_finite(pose[0]) && samm_finite(pose[1]) && samm_finite(pose[2]);
}

/* The plate joints C_i = P + R_p u(phi + a_i), c[6]. */
static void samm_plate(const double *pose, double *c)
{
    int i;
    for (i = 0; i < 3; ++i) {
        c[2 * i] = pose[0] + SAMM_PLATE_RADIUS * cos(pose[2] + samm_ang[i]);
        c[2 * i + 1] = pose[1] + SAMM_PLATE_RADIUS * sin(pose[2] + samm_ang[i]);
    }
}
"""

# The statics of a 2-DOF mechanism whose samm_jacobian gives J = dx/dq (the five-bar, the 2R
# arm): the actuator efforts tau = J^T f.
EFFORTS_2DOF = r"""
int samm_efforts(const double *pose, const double *wrench, double *efforts)
{
    double J[4];
    int rc = samm_jacobian(pose, J);
    if (rc == SAMM_OK && !(samm_finite(wrench[0]) && samm_finite(wrench[1])))
        rc = SAMM_ERR_INVALID;
    if (rc != SAMM_OK) {
        efforts[0] = efforts[1] = NAN;
        return rc;
    }
    efforts[0] = J[0] * wrench[0] + J[2] * wrench[1];
    efforts[1] = J[1] * wrench[0] + J[3] * wrench[1];
    return SAMM_OK;
}
"""
