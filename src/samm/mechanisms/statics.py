"""Force capability from actuator limits, for any mechanism with statics (plain NumPy).

A mechanism's statics give the actuator efforts ``tau = M w`` that render a handle wrench ``w``
(its ``forces_for_wrench``: ``M = J^-T`` in samm's ``qdot = J xdot`` convention, e.g. the
3-RPR; ``M = J^T`` for the serial arm, whose J maps the other way). With every actuator within
``lo_i <= tau_i <= hi_i`` (``lo_i < 0 < hi_i``) the available wrenches form a polytope; this
module gives, at one pose:

- :func:`isotropic_force`: the largest |f| available in every direction with zero moment, the
  radius of the largest disc about 0 in the force polytope,
  ``min_i min(hi_i, -lo_i) / ||M[i, force]||`` [1]_;
- :func:`isotropic_torque`: the largest |m| available in either sense with zero force
  (3-DOF mechanisms);
- :func:`max_force_along`: the largest force along one direction (zero moment);
- :func:`force_polygon`: the vertices of the zero-moment force polytope, counter-clockwise.

Actuator limits (:func:`actuator_limits`) are one number for every actuator, one per actuator,
or one ``[min, max]`` pair per actuator, in N for a prismatic and in N times the length unit for
a revolute actuator; forces then come out in N and moments in N times the length unit.

The compiled per-pose kernels of the ``force`` map layer (:mod:`samm.maps.layers`) compute
:func:`isotropic_force` for one limit shared by every actuator; this module, built on each
mechanism's own statics, is their independent reference.

References
----------
.. [1] P. Chiacchio, Y. Bouffard-Vercelli and F. Pierrot, "Force polytope and force ellipsoid
   for redundant manipulators", Journal of Robotic Systems 14(8), 613-620, 1997.

Examples
--------
>>> import math
>>> from samm.mechanisms.serial2r import Serial2R
>>> arm = Serial2R(a1=math.sqrt(2.0), a2=1.0)
>>> tip = arm.fk([0.0, math.radians(135.0)]).poses[0]
>>> round(isotropic_force(arm, tip, 5.0), 12)
5.0
"""

from __future__ import annotations

import contextlib
import itertools

import numpy as np

from ..errors import ConfigError

__all__ = ["actuator_limits", "effort_matrices", "effort_matrices_by_pose", "effort_matrix",
           "force_columns", "force_polygon", "isotropic_force", "isotropic_torque",
           "max_force_along", "moment_column", "transposed_columns", "unit_columns",
           "wrench_layer_reference", "wrench_margin"]


def actuator_limits(limit, n: int, key: str = "actuators.limit"
                    ) -> tuple[np.ndarray, np.ndarray]:
    """Validate actuator limits for ``n`` actuators; returns ``(lo, hi)``, each of shape (n,).

    Parameters
    ----------
    limit : float, sequence of n floats, or sequence of n [min, max] pairs
        One symmetric limit for all, one per actuator, or an explicit range per actuator.
    n : int
    key : str
        The name errors give.

    Raises
    ------
    ConfigError
        Naming ``key``: not numbers, the wrong count, a limit not > 0, or a pair not
        ``min < 0 < max``.

    Examples
    --------
    >>> actuator_limits(2.0, 2)
    (array([-2., -2.]), array([2., 2.]))
    >>> actuator_limits([[-1, 3], [-2, 2]], 2)
    (array([-1., -2.]), array([3., 2.]))
    """
    try:
        a = np.asarray(limit, dtype=np.float64)
    except (TypeError, ValueError):
        raise ConfigError(key, limit, "must be a number, a list of numbers or a list of"
                          " [min, max] pairs") from None
    if a.ndim == 0:
        a = np.full(n, float(a))
    if a.ndim == 1:
        if a.shape != (n,):
            raise ConfigError(key, limit, f"must give {n} limits (one per actuator)")
        if not (np.all(np.isfinite(a)) and np.all(a > 0)):
            raise ConfigError(key, limit, "every limit must be a finite number > 0")
        return -a, a.copy()
    if a.shape != (n, 2):
        raise ConfigError(key, limit, f"must be a number, {n} numbers or {n} [min, max] pairs")
    if not (np.all(np.isfinite(a)) and np.all(a[:, 0] < 0) and np.all(a[:, 1] > 0)):
        raise ConfigError(key, limit, "every [min, max] pair must have min < 0 < max")
    return a[:, 0].copy(), a[:, 1].copy()


def effort_matrix(mech, pose) -> np.ndarray:
    """``M`` with actuator efforts ``tau = M w`` for handle wrenches ``w``, shape
    (n_actuators, n_wrench), column k being ``mech.forces_for_wrench(pose, e_k)``.

    A mechanism with an ``effort_matrix_at(pose)`` method gives the matrix itself, from one
    Jacobian (each built-in mechanism: the same columns, bit for bit, as its
    ``forces_for_wrench``); otherwise the columns are its ``forces_for_wrench`` of each unit
    wrench.

    Raises
    ------
    SingularPoseError
        Where the mechanism's statics cannot render every wrench (a parallel singularity).
    """
    own = getattr(mech, "effort_matrix_at", None)
    if own is not None:
        return own(pose)
    return unit_columns(lambda e: mech.forces_for_wrench(pose, e), len(mech.wrench))


def unit_columns(efforts, n: int) -> np.ndarray:
    """The matrix whose column k is ``efforts(e_k)`` (float64), ``e_k`` the k-th unit wrench of
    ``n``: how each mechanism's ``effort_matrix_at`` builds its matrix from one Jacobian."""
    return np.stack([np.asarray(efforts(e), dtype=np.float64) for e in np.eye(n)], axis=-1)


def transposed_columns(j: np.ndarray) -> np.ndarray:
    """``M = J^T`` of a Jacobian or of each of a stack ``j`` (..., n, n), column k computed as
    ``J^T @ e_k``: the ``effort_matrix_at`` and ``effort_matrices_at`` of a mechanism whose
    statics are ``tau = J^T w`` (the same bits as its ``forces_for_wrench`` of each unit
    wrench)."""
    jt = np.swapaxes(j, -1, -2)
    return np.stack([jt @ e for e in np.eye(j.shape[-1])], axis=-1)


def effort_matrices(mech, poses) -> np.ndarray:
    """Each pose's :func:`effort_matrix`, shape (N, n_actuators, n_wrench), NaN where the statics
    fail (a singular or unreachable pose, or one the mechanism refuses).

    A mechanism with an ``effort_matrices_at(poses)`` method computes them together
    (vectorized: the 3-RPR, the five-bar and the 3-RRR), bit for bit as :func:`effort_matrix`
    pose by pose (``tests/test_effort_matrices.py``).

    Parameters
    ----------
    mech : Mechanism
    poses : array_like of shape (N, pose size)
    """
    x = np.asarray(poses, dtype=np.float64)
    own = getattr(mech, "effort_matrices_at", None)
    if own is not None:
        return own(x)
    return effort_matrices_by_pose(mech, x)


def effort_matrices_by_pose(mech, poses) -> np.ndarray:
    """:func:`effort_matrices` pose by pose (:func:`effort_matrix` at each): the definition,
    and where a mechanism's vectorized ``effort_matrices_at`` cannot answer for a batch."""
    x = np.asarray(poses, dtype=np.float64)
    shape = (len(mech.actuators), len(mech.wrench))
    out = np.full((len(x), *shape), np.nan)
    for k, p in enumerate(x):
        # SingularPoseError and UnreachablePoseError are ValueErrors; the row stays NaN
        with contextlib.suppress(ValueError):
            out[k] = effort_matrix(mech, p)
    return out


def _split(mech, pose, limit):
    m = effort_matrix(mech, pose)
    lo, hi = actuator_limits(limit, m.shape[0])
    return m, lo, hi


def force_columns(mech) -> list[int]:
    """The indices of the force components of ``mech``'s wrench (``(fx, fy)`` of a planar
    mechanism, ``(fx, fy, fz)`` of a spatial one): the wrench coordinates of dimension
    ``"force"``."""
    return [i for i, c in enumerate(mech.wrench) if c.dimension == "force"]


def moment_column(mech) -> int | None:
    """The index of the moment component of ``mech``'s wrench, or None (a mechanism whose
    handle only translates)."""
    cols = [i for i, c in enumerate(mech.wrench) if c.dimension != "force"]
    return cols[0] if len(cols) == 1 else None


def isotropic_force(mech, pose, limit=1.0) -> float:
    """The largest force magnitude available in every direction with zero moment at ``pose``:
    ``min_i min(hi_i, -lo_i) / ||M[i, force]||`` (N for limits in N / N·length; ``force``
    the wrench's force components, :func:`force_columns`)."""
    m, lo, hi = _split(mech, pose, limit)
    norms = np.linalg.norm(m[:, force_columns(mech)], axis=1)
    with np.errstate(divide="ignore"):
        return float(np.min(np.minimum(hi, -lo) / norms))


def isotropic_torque(mech, pose, limit=1.0) -> float:
    """The largest moment magnitude about the handle available in either sense with zero force,
    ``min_i min(hi_i, -lo_i) / |M[i, 2]|``.

    Raises
    ------
    ValueError
        For a mechanism whose wrench has no moment (fewer than 3 components).
    """
    k = moment_column(mech)
    if k is None:
        raise ValueError(f"{type(mech).__name__}: its handle wrench has no moment")
    m, lo, hi = _split(mech, pose, limit)
    with np.errstate(divide="ignore"):
        return float(np.min(np.minimum(hi, -lo) / np.abs(m[:, k])))


def wrench_margin(mech, pose, force, torque=0.0, limit=1.0) -> float:
    """The largest s such that every wrench with |f| <= s force (any direction) and
    |m| <= s torque is available at ``pose``:
    ``min_i min(hi_i, -lo_i) / (force ||M[i, :2]|| + torque |M[i, 2]|)``; the required wrench
    is feasible where it is >= 1 (inf when nothing is required). ``torque`` must be 0 for a
    mechanism without a moment at the handle."""
    m, lo, hi = _split(mech, pose, limit)
    need = force * np.linalg.norm(m[:, force_columns(mech)], axis=1)
    k = moment_column(mech)
    if k is not None:
        need = need + torque * np.abs(m[:, k])
    elif torque:
        raise ValueError(f"{type(mech).__name__}: its handle wrench has no moment")
    with np.errstate(divide="ignore"):
        return float(np.min(np.minimum(hi, -lo) / need))


def max_force_along(mech, pose, direction, limit=1.0) -> float:
    """The largest t >= 0 such that the force ``t u`` (``u`` = ``direction`` normalized, zero
    moment) keeps every actuator within its limits."""
    cols = force_columns(mech)
    names = ", ".join(mech.wrench[i].name for i in cols)
    u = np.asarray(direction, dtype=np.float64)
    if u.shape != (len(cols),) or not np.all(np.isfinite(u)) or not np.linalg.norm(u) > 0:
        raise ValueError(f"direction must be a nonzero ({names}); got {direction!r}")
    u = u / (np.hypot(*u) if len(cols) == 2 else np.linalg.norm(u))
    m, lo, hi = _split(mech, pose, limit)
    a = m[:, cols] @ u
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(a > 0, hi / a, np.where(a < 0, lo / a, np.inf))
    return float(np.min(t))


def force_polygon(mech, pose, limit=1.0) -> np.ndarray:
    """The vertices of the zero-moment force polytope ``{f : lo <= M[:, force] f <= hi}``:
    for two force components (k, 2), counter-clockwise from the first vertex at or after angle
    0, every intersection of two constraint lines that satisfies all constraints; for three
    (a spatial mechanism's ``(fx, fy, fz)``) the (k, 3) intersections of three constraint
    planes that satisfy all, sorted by azimuth, then elevation."""
    m, lo, hi = _split(mech, pose, limit)
    cols = force_columns(mech)
    n = len(cols)
    a = np.concatenate([m[:, cols], -m[:, cols]])
    b = np.concatenate([hi, -lo])
    pts = []
    for idx in itertools.combinations(range(len(a)), n):
        mat = a[list(idx)]
        if abs(np.linalg.det(mat)) < 1e-12 * max(1.0, np.abs(mat).max()) ** n:
            continue
        p = np.linalg.solve(mat, b[list(idx)])
        if np.all(a @ p <= b + 1e-9 * np.maximum(1.0, np.abs(b))):
            pts.append(p)
    if not pts:
        return np.zeros((0, n))
    pts = np.unique(np.round(np.array(pts), 12), axis=0)
    ang = np.mod(np.arctan2(pts[:, 1], pts[:, 0]), 2 * np.pi)
    if n == 2:
        return pts[np.argsort(ang)]
    elev = np.arctan2(pts[:, 2], np.hypot(pts[:, 0], pts[:, 1]))
    return pts[np.lexsort((elev, np.round(ang, 12)))]


def wrench_layer_reference(mech, poses, options=None, usable=None) -> np.ndarray:
    """The ``wrench`` map layer's NumPy reference, for any mechanism: :func:`wrench_margin` at
    each of ``poses`` (..., pose size or more) with the layer's ``options``
    (``actuator_limit``, ``required_force``, ``required_torque``); NaN where ``usable`` is False,
    0 at a parallel singularity (no statics there: no margin)."""
    from ..errors import SingularPoseError

    opts = options or {}
    limit = opts.get("actuator_limit") or 1.0
    force = opts.get("required_force") or 0.0
    torque = opts.get("required_torque") or 0.0
    p = np.asarray(poses, dtype=np.float64)
    flat = p.reshape(-1, p.shape[-1])
    ok = np.ones(len(flat), bool) if usable is None else np.asarray(usable).reshape(-1)
    out = np.full(len(flat), np.nan)
    for i, pose in enumerate(flat):
        if ok[i]:
            try:
                out[i] = wrench_margin(mech, pose[:len(mech.pose)], force, torque, limit)
            except SingularPoseError:
                out[i] = 0.0
    return out.reshape(p.shape[:-1])
