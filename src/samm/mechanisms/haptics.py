"""Haptic performance at one pose (plain NumPy): position resolution, apparent mass and force
resolution, the figures a haptic device is rated by besides its workspace and force (Hayward &
Astley [1]_; method.md §2.12).

Every mechanism's statics give ``tau = M w`` (:func:`samm.mechanisms.statics.effort_matrix`);
power balance ``tau . qdot = w . xdot`` makes the joint rates ``qdot = Jq xdot`` with
``Jq = M^-T`` and the handle rates ``xdot = Jx qdot`` with ``Jx = M^T``, whatever convention the
mechanism's own ``jacobian_at`` uses. X is the pose (x, y) or (x, y, phi), or a spatial
mechanism's (x, y, z); q the actuators (radians for revolute, the study's length unit for
prismatic ones). The handle's translational coordinates are the wrench's force components
(:func:`samm.mechanisms.statics.force_columns`: x, y in the plane; x, y, z for the Delta); the
figures below take those rows, written ``[:2]`` for a planar mechanism.

:func:`position_resolution`
    ``max_{s in {-1, 1}^n} ||Jx[:2] diag(dq) s||``: the largest handle displacement that a change
    of one encoder count on every actuator (each in either sense) makes, the size of the cell of
    handle positions that the encoders cannot tell apart. ``dq_i = 2 pi / (cpr_i r_i)`` rad for a
    revolute actuator and ``1 / (cpr_i r_i)`` length units for a prismatic one (``cpr`` counts
    per motor revolution, or per unit of motor travel), ``r_i`` the transmission.
:func:`force_resolution`
    ``max_{s in {-1, 1}^n} ||(Jq^T diag(dtau) s)[:2]||`` with ``dtau_i = k_i di_i r_i`` (torque
    constant, current step, transmission): the largest handle force change that a change of one
    current step on every actuator makes (the force part of the wrench; for a 3-DOF mechanism
    the moment that comes with it is not counted). The same construction as the position
    resolution, so both are worst cases over the same sign patterns.
:func:`apparent_mass`
    ``Lambda = Jq^T M_q Jq`` from the kinetic energy ``T = 1/2 xdot^T Lambda xdot`` of the
    moving parts: every link a uniform bar (mass ``mass_per_length`` times its length; a
    bar whose ends move at ``va``, ``vb`` with its points' velocities in between linear has
    ``T = m/6 (|va|^2 + va . vb + |vb|^2)``), the handle mass at H, and each rotor
    ``1/2 I_r r^2 qdot^2``. Its translational 2 x 2 block's eigenvalues (kg) are the least and
    most mass the hand feels moving the handle (at fixed orientation for a 3-DOF mechanism);
    the rotational entry ``Lambda[2, 2]`` (kg times the length unit squared) is reported
    separately.

Mass models (assumptions, stated in method.md §2.12): a link's end points are its joints; a
leg of the 3-RPR is one uniform bar from its base pivot to its plate joint of mass
``mass_per_length`` times its current length (its points' velocities linear between the two
ends, the base pivot at rest); the plate's mass is the handle mass, lumped at H; a 3-PRR's
slider is its actuator's moving mass (``rotor_inertia`` of a prismatic actuator, kg), its rail
fixed; a serial arm's second motor rides at the elbow but only its rotor term is counted (its
housing mass: add it to the links).

References
----------
.. [1] V. Hayward and O. R. Astley, "Performance measures for haptic interfaces", in Robotics
   Research: The 7th International Symposium, Springer, 1996, pp. 195-207.

Examples
--------
>>> import math
>>> from samm.mechanisms.serial2r import Serial2R
>>> arm = Serial2R(a1=1.0, a2=1.0)
>>> tip = arm.fk([0.0, math.pi / 2]).poses[0]
>>> lam = apparent_mass_matrix(arm, tip, rotor_inertia=[1.0, 1.0])
>>> bool(np.allclose(lam, np.linalg.inv(arm.jacobian_at(tip) @ arm.jacobian_at(tip).T)))
True
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from ..errors import ConfigError
from .statics import effort_matrix, force_columns

__all__ = ["apparent_mass", "apparent_mass_matrix", "bars", "count_steps", "force_resolution",
           "force_steps", "handle_jacobians", "haptic_figures", "position_resolution",
           "worst_sum"]


def handle_jacobians(mech, pose, effort=None) -> tuple[np.ndarray, np.ndarray]:
    """``(Jq, Jx)``: ``qdot = Jq xdot`` and ``xdot = Jx qdot`` at ``pose`` (n x n), from the
    mechanism's statics (``Jx = M^T``, ``Jq = M^-T``); ``effort``: ``M`` at ``pose`` where
    the caller has it (:func:`~samm.mechanisms.statics.effort_matrix`'s, bit for bit).

    Raises
    ------
    SingularPoseError
        Where the statics cannot render every wrench.
    """
    m = effort_matrix(mech, pose) if effort is None else np.asarray(effort, dtype=np.float64)
    jx = m.T.copy()
    return np.linalg.inv(jx), jx


def worst_sum(vectors) -> float:
    """``max_{s in {-1, 1}^n} ||sum_i s_i v_i||`` of the rows ``v_i`` of ``vectors`` (n, d), by
    enumeration of the sign patterns (``s_1 = +1``: a pattern and its negative give the same
    norm)."""
    v = np.asarray(vectors, dtype=np.float64)
    n = v.shape[0]
    signs = np.array([(1.0, *s) for s in itertools.product((1.0, -1.0), repeat=n - 1)])
    return float(np.max(np.linalg.norm(signs @ v, axis=1)))


def count_steps(mech, encoder_cpr, transmission=1.0) -> np.ndarray:
    """Each actuator's joint step of one encoder count: ``2 pi / (cpr r)`` rad (revolute) or
    ``1 / (cpr r)`` length units (prismatic: ``cpr`` counts per unit of motor travel)."""
    n = len(mech.actuators)
    cpr = np.broadcast_to(np.asarray(encoder_cpr, dtype=np.float64), (n,))
    r = np.broadcast_to(np.asarray(transmission, dtype=np.float64), (n,))
    full = np.array([2.0 * math.pi if a.kind == "revolute" else 1.0 for a in mech.actuators])
    return full / (cpr * r)


def force_steps(mech, torque_constant, current_step, transmission=1.0) -> np.ndarray:
    """Each actuator's joint effort step ``k_i di_i r_i`` (N times the length unit, or N)."""
    n = len(mech.actuators)
    return np.broadcast_to(np.asarray(torque_constant, dtype=np.float64)
                           * np.asarray(current_step, dtype=np.float64)
                           * np.asarray(transmission, dtype=np.float64), (n,)).copy()


def position_resolution(mech, pose, steps) -> float:
    """The worst-case handle position quantization at ``pose`` (study length unit), for joint
    count steps ``steps`` (:func:`count_steps`): ``max_s ||Jx[:2] diag(steps) s||``."""
    _, jx = handle_jacobians(mech, pose)
    return worst_sum((jx[force_columns(mech)] * np.asarray(steps, dtype=np.float64)).T)


def force_resolution(mech, pose, steps) -> float:
    """The worst-case handle force quantum at ``pose`` (N), for joint effort steps ``steps``
    (:func:`force_steps`): ``max_s ||(Jq^T diag(steps) s)[:2]||``."""
    jq, _ = handle_jacobians(mech, pose)
    return worst_sum(jq[:, force_columns(mech)] * np.asarray(steps, dtype=np.float64)[:, None])


# -- the moving parts ---------------------------------------------------------------------------
# An end point of a bar: ("fixed",), ("handle",) (rigid with the handle frame), ("revolute", i,
# centre) (on a link turned by actuator i about centre) or ("prismatic", i, direction) (carried
# by actuator i along a unit direction).
def bars(mech, pose) -> list[tuple[np.ndarray, np.ndarray, tuple, tuple]]:
    """The moving links of ``mech`` at ``pose`` as bars ``(a, b, end_a, end_b)``: the end
    points and how each moves (see the module's mass models)."""
    if getattr(mech, "spatial", False):
        from ..errors import NotAvailableError

        raise NotAvailableError(f"the apparent mass of the links ([links]) is not available for"
                                f" mechanism {mech.type} yet (no mass model of its links; the"
                                " rotors' part, [actuators] rotor_inertia, is)")
    d = mech.drawing(pose)
    links = [np.asarray(seg, dtype=np.float64) for seg in d.links]
    kind = mech.type
    fixed, handle = ("fixed",), ("handle",)
    if kind == "rpr3":
        return [(s[0], s[1], fixed, handle) for s in links]
    if kind == "serial2r":
        o, e = links[0]
        rev = ("revolute", 0, o)
        return [(o, e, fixed, rev), (e, links[1][1], rev, handle)]
    if kind == "fivebar":
        out = []
        for i in range(2):
            o, e = links[2 * i]
            rev = ("revolute", i, o)
            out += [(o, e, fixed, rev), (e, links[2 * i + 1][1], rev, handle)]
        return out
    if kind == "rrr3":
        out = []
        for i in range(3):
            a, b = links[i]
            rev = ("revolute", i, a)
            out += [(a, b, fixed, rev), (b, links[3 + i][1], rev, handle)]
        return out
    if kind == "prr3":
        from .prr3 import rails

        _, direction = rails(mech)
        return [(links[3 + i][0], links[3 + i][1], ("prismatic", i, direction[i]), handle)
                for i in range(3)]
    raise ConfigError("mechanism.type", kind, "has no mass model for the apparent mass")


def _point_jacobian(point, end, handle, jq) -> np.ndarray:
    """``G`` (2, n) with the point's velocity ``G xdot``."""
    n = jq.shape[1]
    if end[0] == "fixed":
        return np.zeros((2, n))
    if end[0] == "handle":
        g = np.zeros((2, n))
        g[0, 0] = g[1, 1] = 1.0
        if n == 3:  # d/dphi of H + R(phi) c: the offset turned by 90 degrees
            g[0, 2] = -(point[1] - handle[1])
            g[1, 2] = point[0] - handle[0]
        return g
    i = end[1]
    if end[0] == "revolute":
        r = point - end[2]
        return np.outer([-r[1], r[0]], jq[i])
    return np.outer(end[2], jq[i])


def apparent_mass_matrix(mech, pose, *, mass_per_length=0.0, handle_mass=0.0,
                         rotor_inertia=0.0, transmission=1.0, effort=None) -> np.ndarray:
    """The apparent mass matrix ``Lambda`` (n x n) at ``pose``: ``T = 1/2 xdot^T Lambda xdot``.

    Parameters
    ----------
    mech
        A mechanism.
    pose : array_like
        The handle pose.
    mass_per_length : float
        Every link's mass per length unit (kg per unit).
    handle_mass : float
        The mass at H (kg).
    rotor_inertia, transmission : float or array_like
        Each actuator's rotor inertia (kg times the length unit squared; a prismatic
        actuator's moving mass, kg) and transmission ratio.
    effort : ndarray, optional
        The effort matrix ``M`` at ``pose`` (:func:`~samm.mechanisms.statics.effort_matrix`),
        where the caller has computed it; by default computed here.

    Returns
    -------
    ndarray of shape (n, n)
        Translational entries in kg, the rotational one in kg times the length unit squared.
    """
    jq, _ = handle_jacobians(mech, pose, effort)
    n = jq.shape[0]
    h = np.asarray(pose, dtype=np.float64)[:2]
    lam = np.zeros((n, n))
    if mass_per_length:
        for a, b, ea, eb in bars(mech, pose):
            m = mass_per_length * float(np.hypot(*(b - a)))
            ga = _point_jacobian(a, ea, h, jq)
            gb = _point_jacobian(b, eb, h, jq)
            cross = ga.T @ gb
            # T = m/6 (|va|^2 + va . vb + |vb|^2) = 1/2 xdot^T (m/3 (...)) xdot
            lam += m / 3.0 * (ga.T @ ga + gb.T @ gb + 0.5 * (cross + cross.T))
    r = np.broadcast_to(np.asarray(transmission, dtype=np.float64), (n,))
    rotor = np.broadcast_to(np.asarray(rotor_inertia, dtype=np.float64), (n,))
    lam += (jq.T * (rotor * r * r)) @ jq
    for i in force_columns(mech):  # the handle's mass in each translational direction
        lam[i, i] += handle_mass
    return lam


def apparent_mass(lam, translational=(0, 1)) -> dict[str, float]:
    """The figures of an apparent mass matrix: ``min`` and ``max``, the least and largest
    eigenvalues of its translational block (rows and columns ``translational``: the 2 x 2 one
    of a planar mechanism, the whole 3 x 3 of the Delta's; kg), ``ratio`` = max / min (inf when
    min is 0), and ``rotational``, the entry of the one other coordinate where there is one
    (a planar 3-DOF mechanism's ``Lambda[2, 2]``)."""
    lam = np.asarray(lam, dtype=np.float64)
    t = list(translational)
    block = lam[np.ix_(t, t)]
    eig = np.linalg.eigvalsh(0.5 * (block + block.T))
    lo, hi = eig[0], eig[-1]
    out = {"min": float(lo), "max": float(hi),
           "ratio": float(hi / lo) if lo > 0 else math.inf}
    rest = [i for i in range(lam.shape[0]) if i not in t]
    if len(rest) == 1:
        out["rotational"] = float(lam[rest[0], rest[0]])
    return out


def haptic_figures(study, pose) -> dict[str, object]:
    """Every haptic figure of ``study``'s design at ``pose`` that its ``[actuators]`` and
    ``[links]`` tables allow (a figure whose inputs are not given is None), with the inputs.

    Returns
    -------
    dict
        ``position_resolution`` (length unit), ``force_resolution`` (N), ``apparent_mass``
        (:func:`apparent_mass`'s dict, kg) and ``inputs``: the per-actuator count and effort
        steps, rotor inertias, transmissions, mass per length and handle mass used.
    """
    mech = study.mechanism
    act, links = study.actuators, study.links
    n = len(mech.actuators)
    r = act.ratios() if act is not None else (1.0,) * n
    inputs: dict[str, object] = {"transmission": list(r)}
    out: dict[str, object] = {"position_resolution": None, "force_resolution": None}
    cpr = act.per_actuator("encoder_cpr") if act is not None else None
    if cpr is not None:
        steps = count_steps(mech, cpr, r)
        inputs["count_step"] = steps.tolist()
        out["position_resolution"] = position_resolution(mech, pose, steps)
    kt = act.per_actuator("torque_constant") if act is not None else None
    di = act.per_actuator("current_step") if act is not None else None
    if kt is not None and di is not None:
        steps = force_steps(mech, kt, di, r)
        inputs["effort_step"] = steps.tolist()
        out["force_resolution"] = force_resolution(mech, pose, steps)
    rotor = act.per_actuator("rotor_inertia") if act is not None else None
    mu = links.mass_per_length if links is not None else 0.0
    mh = links.handle_mass if links is not None else 0.0
    inputs.update(rotor_inertia=None if rotor is None else list(rotor), mass_per_length=mu,
                  handle_mass=mh)
    if rotor is None and links is None:
        out["apparent_mass"] = None
    else:
        lam = apparent_mass_matrix(mech, pose, mass_per_length=mu, handle_mass=mh,
                                   rotor_inertia=0.0 if rotor is None else rotor,
                                   transmission=r)
        out["apparent_mass"] = apparent_mass(lam, force_columns(mech))
        out["apparent_mass_matrix"] = lam.tolist()
    out["inputs"] = inputs
    return out
