"""Numba map kernels of the serial two-bar arm (parameters: a1, a2, +1/-1 for the elbow).

The arm has no orientation: phi is ignored. See :mod:`samm.mechanisms._dispatch` for the
kernels' contract.
"""

from __future__ import annotations

import math

import numpy as np

from ..._jit import jit
from .._limits import wrench_consts2
from .._linalg import inverse_condition_2x2


@jit
def map_reject(params, table, x, y):
    r = math.hypot(x, y)
    return r > params[0] + params[1] or r < abs(params[0] - params[1])


@jit
def map_span(params, table, y):
    r = params[0] + params[1]
    if abs(y) > r:
        return 1.0, 0.0
    h = math.sqrt(r * r - y * y)
    return -h, h


@jit
def map_grid(params):
    return 0.0, 0.0, params[0] + params[1]


@jit
def map_box(params):
    r = params[0] + params[1]
    return -r, r, -r, r


@jit
def map_prepare(params, phis):
    return np.zeros((phis.shape[0], 1))


@jit
def map_point(params, table, k, x, y, phi):
    a1 = params[0]
    a2 = params[1]
    c = (x * x + y * y - a1 * a1 - a2 * a2) / (2.0 * a1 * a2)
    if c < -1.0 or c > 1.0:
        return False, 0.0
    return True, a1 * a2 * params[2] * math.sqrt(1.0 - c * c)


@jit
def map_omega_all(params, table, k0, n, x, y, out):
    # the same at every orientation; at k0, not a literal 0 (a second compiled specialization)
    ok, w = map_point(params, table, k0, x, y, 0.0)
    for k in range(k0, n):
        out[k] = w
    return ok


# Layer kernels (the contract is in samm.mechanisms._dispatch; the layers in samm.maps.layers).
@jit
def layer_conditioning_prepare(params, args, consts):
    """J = d(x, y)/d(theta) has one unit (length) in both columns: no characteristic length."""
    return True


@jit
def layer_conditioning(params, table, consts, k, x, y, phi):
    """1/kappa of J at the tip position (x, y); NaN out of reach.

    The singular values do not depend on theta1 (it rotates J), so J is taken at theta1 = 0:
    ``[[-a2 s2, -a2 s2], [a1 + a2 c2, a2 c2]]``.
    """
    a1 = params[0]
    a2 = params[1]
    c = (x * x + y * y - a1 * a1 - a2 * a2) / (2.0 * a1 * a2)
    if c < -1.0 or c > 1.0:
        return math.nan
    s = params[2] * math.sqrt(1.0 - c * c)
    return inverse_condition_2x2(-a2 * s, -a2 * s, a1 + a2 * c, a2 * c)


@jit
def layer_force_prepare(params, args, consts):
    """The joints' torque limits ``args[:2]`` (``args[0]`` 0: 1;
    ``args[1]`` 0: ``args[0]``'s): ``consts[0]`` = the largest,
    c_max, and ``consts[1:3]`` = c_max / c_i (exactly 1 with one shared limit)."""
    c1 = args[0] if args[0] > 0.0 else 1.0
    c2 = args[1] if args.shape[0] > 1 and args[1] > 0.0 else c1
    cmax = max(c1, c2)
    consts[0] = cmax
    consts[1] = 1.0 if c1 == cmax else cmax / c1
    consts[2] = 1.0 if c2 == cmax else cmax / c2
    return True


@jit
def layer_force(params, table, consts, k, x, y, phi):
    """The isotropic tip force at (x, y): the largest |f| the joints (joint i within +-c_i)
    hold in every direction; NaN out of reach.

    ``tau = J^T f``: tau_i is f dotted with column i of J, whose norms are |p| = hypot(x, y)
    (theta1 turns the whole arm about the base) and a2, so the isotropic force is
    ``min(c_1 / |p|, c_2 / a2) = c_max / max(|p| c_max / c_1, a2 c_max / c_2)``.
    """
    a1 = params[0]
    a2 = params[1]
    c = (x * x + y * y - a1 * a1 - a2 * a2) / (2.0 * a1 * a2)
    if c < -1.0 or c > 1.0:
        return math.nan
    return consts[0] / max(math.sqrt(x * x + y * y) * consts[1], a2 * consts[2])


@jit
def layer_force_all(params, table, consts, n, x, y, out):
    """:func:`layer_force` into ``out[:n]``: it does not depend on phi, so computed once."""
    v = layer_force(params, table, consts, n - 1, x, y, 0.0)  # not a literal 0: see above
    for k in range(n):
        out[k] = v


@jit
def layer_wrench_prepare(params, args, consts):
    """The ``wrench`` layer's constants (:func:`samm.mechanisms._limits.wrench_consts2`)."""
    return wrench_consts2(args, consts)


@jit
def layer_wrench(params, table, consts, k, x, y, phi):
    """The wrench margin at (x, y): the largest s such that every force of magnitude at most
    s F is held with actuator i within +-c_i, ``min_i c_i / (F ||column i of J||)``; the
    required force is feasible where it is >= 1. NaN where not usable; inf when F = 0."""
    a1 = params[0]
    a2 = params[1]
    c = (x * x + y * y - a1 * a1 - a2 * a2) / (2.0 * a1 * a2)
    if c < -1.0 or c > 1.0:
        return math.nan
    n1 = math.sqrt(x * x + y * y)  # the columns of J: |p| and a2
    n2 = a2
    den = 1.0
    f = consts[4]
    best = math.inf
    if f * n1 > 0.0:
        best = min(best, consts[0] * den / (f * n1))
    if f * n2 > 0.0:
        best = min(best, consts[1] * den / (f * n2))
    return best
