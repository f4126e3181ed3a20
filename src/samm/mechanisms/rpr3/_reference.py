"""Plain NumPy/SciPy reference kinematics of the planar 3-RPR mechanism (no Numba).

A slow, careful implementation written independently of :mod:`samm.mechanisms.rpr3._kernels`, for
tests and benchmarks to check the kernels against. It shares only the closed-form geometry of
:mod:`samm.mechanisms.rpr3` (inverse kinematics, Jacobian, det J).

Forward kinematics (:func:`fk_reference`) eliminates differently from the kernel. The unknowns are
the handle itself, taken relative to base joint R, and phi. At a fixed phi the plate only
translates, so the handle must lie on three circles, ``|H - w_i(phi)| = d_i``, whose "virtual
base" centres are ``w_i = base_i + e u(phi + alpha) - o_i(phi)`` with ``o_1 = 0``,
``o_2 = h2 u(phi)`` and ``o_3 = h1 u(phi + beta)``. Subtracting leg 3's squared equation from legs
1 and 2 gives a 2 x 2 linear system for ``G = H - R``; putting its adjugate solution back into
leg 3 gives a scalar ``f(phi) = |adj(M) b - det(M) v_3|^2 - d_3^2 det(M)^2`` with no poles. It is
scanned densely over phi (no polynomial is formed and no eigenvalues are taken):

* sign changes between samples are refined by :func:`scipy.optimize.brentq`;
* local minima of ``|f|`` with no sign change beside them (tangent roots, or two roots between
  two samples) are refined by :func:`scipy.optimize.minimize_scalar`, and split by brentq when
  the refined extremum crosses zero.

At each root the handle candidates are the pairwise intersections of the three circles (this also
covers angles where the linear system is rank deficient, e.g. two modes sharing one phi); each is
polished by :func:`scipy.optimize.least_squares` on the three length equations, kept only if its
inverse kinematics reproduces the lengths to a relative residual of ``FK_RESIDUAL``, and
deduplicated.

Tracking (:func:`track_reference`) is :func:`scipy.optimize.root` (``hybr``) on the same three
equations from the previous pose.

Examples
--------
>>> import numpy as np
>>> from samm.mechanisms.rpr3 import Rpr3, inverse_kinematics
>>> mech = Rpr3(base_q=(10.0, 0.0), base_r=(5.0, 8.0))
>>> poses, det_j = fk_reference(mech, [6.0, 6.0, 6.0])
>>> poses.round(6)
array([[ 5.078393,  2.453317, -1.865581],
       [ 4.921607,  2.453317,  1.865581]])
>>> pose, ok = track_reference(mech, inverse_kinematics(mech, [5.01, 3.0, 0.62]), [5, 3, 0.6])
>>> ok, pose.round(9).tolist()
(True, [5.01, 3.0, 0.62])
"""

from __future__ import annotations

import math

import numpy as np
from scipy import optimize

from . import Rpr3, inverse_kinematics, jacobian, manipulability

__all__ = ["FK_RESIDUAL", "N_SCAN", "fk_reference", "scan_function", "track_reference"]

#: A pose is accepted when ``max |d_ik - d| / max d`` is at most this (the kernels' criterion).
FK_RESIDUAL = 1e-9
#: Number of phi samples of the scan over [-pi, pi).
N_SCAN = 2048

# Refined extrema of |f| below this fraction of f's magnitude are tried as tangent roots; the
# inverse-kinematics check decides.
_TANGENT_TOL = 1e-6
# Circle-intersection candidates whose relative residual exceeds this are not polished.
_CANDIDATE_TOL = 1e-4
# Two accepted poses closer than this (angle in radians; position relative to the length scale)
# are one mode.
_DUPLICATE_TOL = 1e-7


def _u(t):
    return np.stack([np.cos(t), np.sin(t)], axis=-1)


def _wrap(phi: float) -> float:
    """phi wrapped to (-pi, pi]."""
    w = math.remainder(float(phi), 2.0 * math.pi)
    return math.pi if w <= -math.pi else w


def _virtual_bases(mech: Rpr3, phi):
    """Centres ``w_i - R`` of the three handle circles, each of shape (..., 2)."""
    phi = np.asarray(phi, dtype=np.float64)
    r = np.asarray(mech.base_r, dtype=np.float64)
    eu = mech.e * _u(phi + mech.alpha)
    v1 = (np.asarray(mech.base_p) - r) + eu
    v2 = (np.asarray(mech.base_q) - r) + eu - mech.h2 * _u(phi)
    v3 = eu - mech.h1 * _u(phi + mech.beta)
    return v1, v2, v3


def _cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def scan_function(mech: Rpr3, lengths, phi):
    """The scalar whose zeros are the plate angles of the assembly modes.

    Parameters
    ----------
    mech : Rpr3
    lengths : array_like of shape (3,)
    phi : float or ndarray
        Plate angles, radians.

    Returns
    -------
    f : float or ndarray
        ``|adj(M) b - det(M) v_3|^2 - d_3^2 det(M)^2`` (see the module docstring); a trigonometric
        polynomial in phi, zero at every real assembly mode.
    magnitude : float or ndarray
        ``|adj(M) b - det(M) v_3|^2 + d_3^2 det(M)^2``, the size of the terms that cancel in f,
        for tolerances.
    """
    d1, d2, d3 = (float(x) for x in np.asarray(lengths, dtype=np.float64).reshape(3))
    v1, v2, v3 = _virtual_bases(mech, phi)
    # Leg i minus leg 3:  2 G . (v3 - vi) = d_i^2 - d_3^2 - |v_i|^2 + |v_3|^2.
    s3 = np.sum(v3 * v3, axis=-1)
    a1 = 2.0 * (v3 - v1)
    a2 = 2.0 * (v3 - v2)
    b1 = d1 * d1 - d3 * d3 - np.sum(v1 * v1, axis=-1) + s3
    b2 = d2 * d2 - d3 * d3 - np.sum(v2 * v2, axis=-1) + s3
    det = _cross(a1, a2)
    # adj(M) b for M = [[a1x, a1y], [a2x, a2y]].
    gx = a2[..., 1] * b1 - a1[..., 1] * b2
    gy = -a2[..., 0] * b1 + a1[..., 0] * b2
    rx = gx - det * v3[..., 0]
    ry = gy - det * v3[..., 1]
    big = rx * rx + ry * ry
    small = d3 * d3 * det * det
    return big - small, big + small


def _circle_intersections(c1, r1, c2, r2, tiny, out) -> bool:
    """Append the (at most two) intersections of two circles; tangency is clamped, not dropped.

    Returns True when the circles coincide (centres and radii within ``tiny``): then every point
    of one is on the other, and nothing is appended.
    """
    dx, dy = c2[0] - c1[0], c2[1] - c1[1]
    dist2 = dx * dx + dy * dy
    if not dist2 > tiny * tiny:
        return abs(r1 - r2) <= tiny
    dist = math.sqrt(dist2)
    along = (r1 * r1 - r2 * r2 + dist2) / (2.0 * dist)
    h2 = r1 * r1 - along * along
    h = math.sqrt(h2) if h2 > 0.0 else 0.0
    mx = c1[0] + along * dx / dist
    my = c1[1] + along * dy / dist
    out.append((mx - h * dy / dist, my + h * dx / dist))
    if h > 0.0:
        out.append((mx + h * dy / dist, my - h * dx / dist))
    return False


def _relative_residual(mech: Rpr3, d: np.ndarray, pose) -> float:
    return float(np.max(np.abs(inverse_kinematics(mech, pose) - d)) / np.max(d))


def _candidate_poses(mech: Rpr3, d: np.ndarray, phi: float, scale: float) -> list[np.ndarray]:
    """Handle positions at angle phi that nearly satisfy all three legs.

    Raises ValueError when the three handle circles coincide (a continuum of poses).
    """
    v = _virtual_bases(mech, phi)
    r = np.asarray(mech.base_r, dtype=np.float64)
    points: list[tuple[float, float]] = []
    coincident = [
        _circle_intersections(v[i], d[i], v[j], d[j], 1e-12 * scale, points)
        for i, j in ((0, 1), (0, 2), (1, 2))
    ]
    if all(coincident):
        raise ValueError(
            f"lengths {d.tolist()} admit a continuum of poses at phi = {phi:.6g}: this design"
            " is architecturally singular (base and plate congruent)"
        )
    out = []
    for gx, gy in points:
        pose = np.array([gx + r[0], gy + r[1], phi])
        if _relative_residual(mech, d, pose) <= _CANDIDATE_TOL:
            out.append(pose)
    return out


def _polish(mech: Rpr3, d: np.ndarray, pose: np.ndarray) -> np.ndarray:
    """Levenberg-Marquardt on the three length equations (unsquared) from ``pose``."""
    if _relative_residual(mech, d, pose) <= 1e-15:
        return pose
    sol = optimize.least_squares(
        lambda x: inverse_kinematics(mech, x) - d,
        pose,
        jac=lambda x: jacobian(mech, x),
        method="lm",
        xtol=1e-15,
        ftol=1e-15,
        gtol=1e-15,
        max_nfev=200,
    )
    return sol.x


def _as_lengths(lengths) -> np.ndarray:
    d = np.asarray(lengths, dtype=np.float64)
    if d.shape != (3,):
        raise ValueError(f"lengths must have shape (3,); got shape {d.shape}")
    if not np.all(np.isfinite(d)) or np.any(d <= 0):
        raise ValueError("lengths must be finite and positive")
    return d


def _bracketed_root(fun, lo: float, hi: float) -> float:
    """A zero of ``fun`` in [lo, hi], where the scan saw a sign change.

    The end values are evaluated again (an end at +pi is -pi + 2 pi, not the sample at -pi); if
    rounding has lost the sign change, the root sits at an end: return the smaller end.
    """
    fa, fb = fun(lo), fun(hi)
    if fa * fb < 0.0:
        return float(optimize.brentq(fun, lo, hi, xtol=1e-15, rtol=1e-15, maxiter=200))
    return lo if abs(fa) <= abs(fb) else hi


def _root_angles(mech: Rpr3, d: np.ndarray, n_scan: int) -> list[float]:
    """Candidate plate angles: every zero of :func:`scan_function` the scan can see."""
    grid = -math.pi + 2.0 * math.pi * np.arange(n_scan) / n_scan
    step = 2.0 * math.pi / n_scan
    f, mag = scan_function(mech, d, grid)
    fscale = float(np.max(mag))
    if not fscale > 0.0 or float(np.max(np.abs(f))) <= 1e-11 * fscale:
        raise ValueError(
            f"lengths {d.tolist()} admit a continuum of poses: this design is architecturally"
            " singular (base and plate similar)"
        )

    def fun(t):
        return float(scan_function(mech, d, t)[0])

    roots: list[float] = []
    nxt = np.roll(f, -1)
    crossing = f * nxt < 0.0  # crossing[k]: a sign change on [grid[k], grid[k] + step]
    for k in np.flatnonzero(f == 0.0):
        roots.append(float(grid[k]))
    for k in np.flatnonzero(crossing):
        roots.append(_bracketed_root(fun, float(grid[k]), float(grid[k]) + step))
    # Local minima of |f| with no sign change on either side: a tangent root, two roots between
    # neighbouring samples, or nothing.
    af = np.abs(f)
    prv = np.roll(af, 1)
    is_min = (af <= prv) & (af <= np.roll(af, -1)) & (f != 0.0)
    is_min &= ~crossing & ~np.roll(crossing, 1)
    for k in np.flatnonzero(is_min):
        sign = 1.0 if f[k] > 0.0 else -1.0
        lo = float(grid[k]) - step
        hi = float(grid[k]) + step
        res = optimize.minimize_scalar(
            lambda t, s=sign: s * fun(t), bounds=(lo, hi), method="bounded",
            options={"xatol": 1e-13, "maxiter": 500},
        )
        tm, vm = float(res.x), float(res.fun)
        if vm < 0.0:
            # The extremum crosses zero: two roots, one each side.
            roots.append(_bracketed_root(fun, lo, tm))
            roots.append(_bracketed_root(fun, tm, hi))
        elif vm <= _TANGENT_TOL * fscale:
            roots.append(tm)
    return roots


def fk_reference(mech: Rpr3, lengths, *, n_scan: int = N_SCAN) -> tuple[np.ndarray, np.ndarray]:
    """Every real assembly mode for leg lengths ``(d1, d2, d3)``: a slow, independent reference.

    See the module docstring for the method. Leg limits are not applied.

    Parameters
    ----------
    mech : Rpr3
    lengths : array_like of shape (3,)
    n_scan : int, default N_SCAN
        Number of phi samples of the scan over [-pi, pi).

    Returns
    -------
    poses : ndarray of shape (n, 3)
        ``(x_H, y_H, phi)``, phi wrapped to (-pi, pi], sorted by phi; ``n`` from 0 to 6 (empty
        when the lengths cannot be assembled).
    det_j : ndarray of shape (n,)
        det J of each pose (:func:`samm.mechanisms.rpr3.manipulability`).

    Raises
    ------
    ValueError
        For lengths that are not three finite positive numbers, or that admit a continuum of
        poses (an architecture singularity).

    Notes
    -----
    Two distinct roots of the scan function closer than the scan can separate, and not crossing
    zero between samples, are found only if their refined extremum crosses zero; a root pair so
    close that rounding hides the crossing (a pose within about 1e-8 rad of a singularity) may be
    reported as one pose or none.

    Examples
    --------
    >>> mech = Rpr3(base_q=(10.0, 0.0), base_r=(5.0, 8.0))
    >>> fk_reference(mech, [3.0, 3.0, 9.0])[0].shape  # cannot be assembled
    (0, 3)
    """
    d = _as_lengths(lengths)
    scale = float(
        d.sum() + mech.h1 + mech.h2
        + np.linalg.norm(np.subtract(mech.base_q, mech.base_p))
        + np.linalg.norm(np.subtract(mech.base_r, mech.base_p))
    )
    found: list[tuple[float, np.ndarray]] = []  # (residual, pose)
    for phi in _root_angles(mech, d, int(n_scan)):
        for cand in _candidate_poses(mech, d, _wrap(phi), scale):
            pose = _polish(mech, d, cand)
            if not np.all(np.isfinite(pose)):
                continue
            pose[2] = _wrap(pose[2])
            res = _relative_residual(mech, d, pose)
            if not res <= FK_RESIDUAL:
                continue
            for i, (old_res, old) in enumerate(found):
                if (
                    abs(_wrap(pose[2] - old[2])) <= _DUPLICATE_TOL
                    and np.hypot(*(pose[:2] - old[:2])) <= _DUPLICATE_TOL * scale
                ):
                    if res < old_res:
                        found[i] = (res, pose)
                    break
            else:
                found.append((res, pose))
    if not found:
        return np.empty((0, 3)), np.empty(0)
    poses = np.array([p for _, p in found])
    poses = poses[np.argsort(poses[:, 2], kind="stable")]
    return poses, np.asarray(manipulability(mech, poses), dtype=np.float64)


def track_reference(
    mech: Rpr3, lengths, previous_pose, *, check_mode: bool = True
) -> tuple[np.ndarray, bool]:
    """Tracking forward kinematics by :func:`scipy.optimize.root` (``hybr``) from the previous pose.

    Parameters
    ----------
    mech : Rpr3
    lengths : array_like of shape (3,)
    previous_pose : array_like of shape (3,)
        The starting guess, a pose of the assembly mode to follow.
    check_mode : bool, default True
        Also fail when det J at the new pose is zero or of the other sign than at the previous
        pose (the kernel's ``TRACK_SINGULAR`` and ``TRACK_MODE_CHANGE``).

    Returns
    -------
    pose : ndarray of shape (3,)
        The new pose (phi not wrapped, so a path stays continuous), or a copy of the previous
        pose if the step failed.
    ok : bool
        Whether the solver converged to lengths within a relative residual of ``FK_RESIDUAL``
        (and, with ``check_mode``, in the previous pose's aspect).
    """
    d = _as_lengths(lengths)
    prev = np.array(previous_pose, dtype=np.float64).reshape(3)
    sol = optimize.root(
        lambda x: inverse_kinematics(mech, x) - d,
        prev,
        jac=lambda x: jacobian(mech, x),
        method="hybr",
        options={"xtol": 1e-14},
    )
    x = np.asarray(sol.x, dtype=np.float64)
    ok = bool(np.all(np.isfinite(x))) and _relative_residual(mech, d, x) <= FK_RESIDUAL
    if ok and check_mode:
        w_new = float(manipulability(mech, x))
        w_old = float(manipulability(mech, prev))
        scale = float(d.sum() + mech.h1 + mech.h2)
        ok = abs(w_new) > 1e-12 * scale and w_new * w_old > 0.0
    return (x, True) if ok else (prev.copy(), False)
