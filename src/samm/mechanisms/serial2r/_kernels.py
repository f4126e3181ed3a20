"""Numba map kernels of the serial two-bar arm (parameters: a1, a2, +1/-1 for the elbow).

The arm has no orientation: phi is ignored. See :mod:`samm.mechanisms._dispatch` for the
kernels' contract.
"""

from __future__ import annotations

import math

import numpy as np

from ..._jit import jit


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
    ok, w = map_point(params, table, 0, x, y, 0.0)
    for k in range(k0, n):
        out[k] = w
    return ok
