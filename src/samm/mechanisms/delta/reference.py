"""Brute-force FK of the Delta: the oracle for :func:`samm.mechanisms.delta.fk.fk`.

Independent of the elimination: leg 1's own serial chain (Stamper's Eqs. 3.2-3.4, its motor
angle given) puts P at a point of the 2-torus of its passive angles (theta_21, theta_31); the
other two legs' closure residuals (:func:`~samm.mechanisms.delta.fk.torus_residuals`) are
evaluated on a regular grid of that square, every grid cell where both change sign is refined
by Newton's method in the two passive angles (chain-rule Jacobian), and the distinct
converged poses (confirmed by the inverse kinematics) are returned. It costs ``n x n``
evaluations and a Newton solve per sign-change cell (about 1 s at n = 600) and finds every pose
whose cell the grid resolves: it is a check, not the FK.
"""

from __future__ import annotations

import numpy as np

from ._geometry import Delta
from .fk import FKResult, _finish, torus_residuals
from .ik import leg_point

__all__ = ["fk_brute_force"]


def _others(delta: Delta, theta, t2, t3):
    p = leg_point(delta, 0, theta[0], t2, t3)
    g, _ = torus_residuals(delta, theta, p)
    return g[..., 1:], p


def _others_jacobian(delta: Delta, theta, t2, t3) -> np.ndarray:
    """d(g_2, g_3) / d(theta_21, theta_31): the residuals' gradients times leg 1's chain."""
    p = leg_point(delta, 0, theta[0], t2, t3)
    _, grad = torus_residuals(delta, theta, p)
    rho = delta.offset + delta.b * np.sin(t3)
    d2 = rho * np.array([-np.sin(t2), 0.0, np.cos(t2)])
    d3 = delta.b * np.array([np.cos(t3) * np.cos(t2), -np.sin(t3), np.cos(t3) * np.sin(t2)])
    rot = delta.rotations()[0]
    return grad[1:] @ np.stack([d2 @ rot, d3 @ rot], axis=1)


def fk_brute_force(delta: Delta, theta, n: int = 600) -> FKResult:
    """Every real pose found by a scan of leg 1's passive angles.

    Parameters
    ----------
    delta : Delta
        The design.
    theta : array_like, shape (3,)
        Motor angles, radians.
    n : int, optional
        Grid points per passive angle over [-pi, pi).

    Returns
    -------
    FKResult
        The poses, refined and labelled as :func:`~samm.mechanisms.delta.fk.fk` does.
    """
    theta = np.asarray(theta, dtype=float)
    grid = -np.pi + 2.0 * np.pi * np.arange(n + 1) / n
    t2, t3 = np.meshgrid(grid, grid, indexing="ij")
    g, _ = _others(delta, theta, t2, t3)
    sg = np.sign(g)
    cands = []
    for k in range(2):
        s = sg[..., k]
        corners = np.stack([s[:-1, :-1], s[1:, :-1], s[:-1, 1:], s[1:, 1:]])
        change = (corners.max(axis=0) > 0) & (corners.min(axis=0) < 0)
        cands.append(change)
    cells = np.argwhere(cands[0] & cands[1])
    h = 2.0 * np.pi / n
    found = []
    for i, j in cells:
        x = np.array([grid[i] + h / 2, grid[j] + h / 2])
        for it in range(40):
            f0, _ = _others(delta, theta, x[0], x[1])
            jac = _others_jacobian(delta, theta, x[0], x[1])
            try:
                step = np.linalg.solve(jac, f0)
            except np.linalg.LinAlgError:
                break
            # damped (one grid cell or two) while far, plain Newton for the last steps
            x = x - (np.clip(step, -2 * h, 2 * h) if it < 30 else step)
            if np.max(np.abs(step)) < 1e-14:
                break
        f0, p = _others(delta, theta, x[0], x[1])
        if np.all(np.isfinite(p)) and np.max(np.abs(f0)) < 1e-12:
            found.append(tuple(p))
    return _finish(delta, theta, found, refine=False)
