"""Numba kernels of the maps: generic over the mechanism, whose kernels are reached through
:mod:`samm.mechanisms._dispatch` (validate nothing; :mod:`samm.maps` does).

The primary layer, det J, decides usability and its mean is the map's value
(:func:`location_value`); extra layers (:mod:`samm.maps.layers`) are evaluated afterwards, at
usable locations only (:func:`location_layers`), so a map without them costs what it did.

The entry points (``_phi_range_kernel``, ``_fixed_phi_kernel``, their ``_layers`` variants,
``map_table`` and ``map_layer_constants``) are compiled once per mechanism kind
(:func:`samm._jit.per_kind`), with that kind's dispatch branches only.
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from .._atomic import WORKERS, fetch_add, new_counter
from .._jit import jit, per_kind
from ..mechanisms import _dispatch as _kernels
from ..mechanisms._layer_ids import N_LAYER_ARGS, REDUCE_MAX, REDUCE_MEAN, REDUCE_MIN

__all__ = ["EARLY_CHECKS", "REDUCE_MAX", "REDUCE_MEAN", "REDUCE_MIN", "check_layers",
           "layer_constants", "location_layers", "location_value", "map_layer_constants",
           "map_table"]

EARLY_CHECKS = 8  # orientations checked one by one (with early exit) before the vectorized rest

# How a layer reduces over the orientations at one location (samm.maps.layers.Layer.reduce):
# REDUCE_MEAN, REDUCE_MIN and REDUCE_MAX, from samm.mechanisms._layer_ids (imported above).


@jit(inline="always")
def location_value(kind, params, table, x, y, phis, threshold, scratch, use_reject=True,
                   early=EARLY_CHECKS):
    """The phi-range map's value at one handle location (0 if unusable); see :mod:`samm.maps`.

    The first few orientations (in checking order) are tried one at a time, since most
    locations fail there; a location that passes them has the rest computed in one
    vectorizable loop into ``scratch`` (length >= len(phis)). ``use_reject=False`` skips the
    mechanism's cheap reach bound and ``early=len(phis)`` checks every orientation one by one
    (same result, for benchmarks).
    """
    if use_reject and _kernels.reject(kind, params, table, x, y):
        return 0.0
    n = phis.shape[0]
    m = min(n, early)
    total = 0.0
    sign = 0.0
    for k in range(m):
        ok, w = _kernels.point(kind, params, table, k, x, y, phis[k])
        # |w| >= T and one sign over the range; w == 0 (T = 0) has no sign: unusable.
        if not ok or not (abs(w) >= threshold) or w == 0.0:
            return 0.0
        s = 1.0 if w > 0.0 else -1.0
        if k == 0:
            sign = s
        elif s != sign:
            return 0.0
        total += w
    if n > m:
        if not _kernels.omega_all(kind, params, table, m, n, x, y, scratch):
            return 0.0
        for k in range(m, n):
            w = scratch[k]
            if not (abs(w) >= threshold) or w == 0.0 or (w > 0.0) != (sign > 0.0):
                return 0.0
            total += w
    return total / n


@jit(inline="always")
def _phi_range_loop(kind, params, table, xs, ys, phis, threshold, out):
    claim = new_counter()  # rows differ in cost: see samm._atomic
    for _worker in prange(WORKERS):
        while True:
            iy = fetch_add(claim)
            if iy >= ys.shape[0]:
                break
            y = ys[iy]
            scratch = np.empty(phis.shape[0])
            lo, hi = _kernels.span(kind, params, table, y)
            for ix in range(xs.shape[0]):
                x = xs[ix]
                if x < lo or x > hi:
                    out[iy, ix] = 0.0
                else:
                    out[iy, ix] = location_value(kind, params, table, x, y, phis, threshold,
                                                 scratch)


@jit(inline="always")
def _fixed_phi_loop(kind, params, table, xs, ys, phi, out):
    for iy in prange(ys.shape[0]):
        for ix in range(xs.shape[0]):
            ok, w = _kernels.point(kind, params, table, 0, xs[ix], ys[iy], phi)
            out[iy, ix] = w if ok else np.nan


# ----------------------------------------------------------------------------------------------
# Extra layers
# ----------------------------------------------------------------------------------------------
@jit(inline="always")
def layer_constants(kind, params, layer_ids, args):
    """Per-design constants of every layer, shape (n_layers, N_LAYER_ARGS), and whether the
    mechanism has a kernel for each of them."""
    n = layer_ids.shape[0]
    consts = np.zeros((n, N_LAYER_ARGS))
    ok = True
    for i in range(n):
        ok = _kernels.layer_prepare(kind, layer_ids[i], params, args[i], consts[i]) and ok
    return consts, ok


@jit(inline="always")
def check_layers(kind, params, layer_ids, args):
    """Raise ValueError unless mechanism ``kind`` has a kernel for every layer (called before
    the parallel loops: raising inside one would keep it from running in parallel). Inlined, so
    that a kernel of one kind (:func:`samm._jit.per_kind`) compiles that kind's layers only."""
    consts, ok = layer_constants(kind, params, layer_ids, args)
    if not ok:
        raise ValueError("a layer has no kernel for this mechanism (see samm.mechanisms._dispatch)")
    return consts


@jit(inline="always")
def location_layers(kind, params, table, x, y, phis, layer_ids, reduces, consts, out, iy, ix,
                    scratch):
    """Every extra layer at one usable location, reduced over ``phis``, into ``out[:, iy, ix]``.

    Each layer's values at every orientation come in one call
    (:func:`samm.mechanisms._dispatch.layer_all`) into ``scratch`` (length >= len(phis)), then
    reduce: a mean is summed in the order of ``phis`` (as :func:`location_value` sums det J); a
    NaN sample makes the location's value NaN. (No reduction stops at a NaN: it is flagged
    beside the loop, whose result it discards anyway; see :func:`_extreme`.)
    """
    n = phis.shape[0]
    for i in range(layer_ids.shape[0]):
        _kernels.layer_all(kind, layer_ids[i], params, table, consts[i], n, x, y, phis, scratch)
        out[i, iy, ix] = reduce_samples(scratch, n, reduces[i])


@jit(inline="always")
def reduce_samples(a, n, red):
    """A layer's samples ``a[:n]`` over the orientations reduced as :func:`location_layers`
    reduces them (``red``: REDUCE_MEAN, REDUCE_MIN or REDUCE_MAX)."""
    if red == REDUCE_MEAN:
        nan = False
        acc = 0.0
        for k in range(n):
            v = a[k]
            nan |= v != v
            acc += v
        acc = acc / n
    else:
        nan, acc = _extreme(a, n, red == REDUCE_MIN)
    return math.nan if nan else acc


@jit(inline="always")
def _extreme(a, n, lowest):
    """(whether a[:n] holds a NaN, its min if ``lowest`` else its max), the extreme being the
    value a loop ``acc = min(acc, a[k])`` from ``acc = inf`` (max: from -inf) gives, bit for bit.

    Four running extremes over interleaved samples (four independent chains instead of one:
    about 2.5x faster) give the same value wherever the NaN-free extreme is unique as a bit
    pattern: min and max only select, and equal values have equal bits except 0.0 and -0.0.
    An extreme that is zero is therefore redone in order, as the plain loop takes it.
    """
    sign = 1.0 if lowest else -1.0
    a0 = a1 = a2 = a3 = math.inf
    nan = False
    k = 0
    while k + 4 <= n:  # the extremes of sign * a: min(sign * v) = sign * (min or max of v)
        v0 = a[k]
        v1 = a[k + 1]
        v2 = a[k + 2]
        v3 = a[k + 3]
        nan |= (v0 != v0) | (v1 != v1) | (v2 != v2) | (v3 != v3)
        a0 = min(a0, sign * v0)
        a1 = min(a1, sign * v1)
        a2 = min(a2, sign * v2)
        a3 = min(a3, sign * v3)
        k += 4
    while k < n:
        v = a[k]
        nan |= v != v
        a0 = min(a0, sign * v)
        k += 1
    acc = sign * min(min(a0, a1), min(a2, a3))
    if acc == 0.0 and not nan:
        acc = math.inf if lowest else -math.inf
        for k in range(n):
            acc = min(acc, a[k]) if lowest else max(acc, a[k])
    return nan, acc


@jit(inline="always")
def _phi_range_layers_loop(kind, params, table, xs, ys, phis, values, layer_ids, reduces,
                             consts, out):
    """Extra layers of a phi-range map where ``values`` (its det J layer) is usable, NaN
    elsewhere; ``out`` has shape (n_layers, ny, nx)."""
    claim = new_counter()  # rows differ in cost: see samm._atomic
    for _worker in prange(WORKERS):
        while True:
            iy = fetch_add(claim)
            if iy >= ys.shape[0]:
                break
            scratch = np.empty(phis.shape[0])
            for ix in range(xs.shape[0]):
                if values[iy, ix] != 0.0:
                    location_layers(kind, params, table, xs[ix], ys[iy], phis, layer_ids,
                                    reduces, consts, out, iy, ix, scratch)
                else:
                    for i in range(layer_ids.shape[0]):
                        out[i, iy, ix] = np.nan


@jit(inline="always")
def _fixed_phi_layers_loop(kind, params, table, xs, ys, phis, values, layer_ids, consts, out):
    """Extra layers of a fixed-phi map where ``values`` (det J) is reachable (not NaN)."""
    for iy in prange(ys.shape[0]):
        for ix in range(xs.shape[0]):
            reachable = values[iy, ix] == values[iy, ix]
            for i in range(layer_ids.shape[0]):
                if reachable:
                    out[i, iy, ix] = _kernels.layer_point(kind, layer_ids[i], params, table,
                                                          consts[i], 0, xs[ix], ys[iy], phis[0])
                else:
                    out[i, iy, ix] = np.nan


# ----------------------------------------------------------------------------------------------
# Entry points: one compiled kernel per mechanism kind (samm._jit.per_kind)
# ----------------------------------------------------------------------------------------------
@per_kind
def map_table(kind):
    """The ``prepare`` table of mechanism ``kind``: ``map_table(kind, params, phis)``."""
    @jit
    def map_table(params, phis):
        return _kernels.prepare(kind, params, phis)
    return map_table


@per_kind
def map_layer_constants(kind):
    """:func:`check_layers` of mechanism ``kind``: ``map_layer_constants(kind, params, ids,
    args)``."""
    @jit
    def map_layer_constants(params, layer_ids, args):
        return check_layers(kind, params, layer_ids, args)
    return map_layer_constants


@per_kind
def _phi_range_kernel(kind):
    """:func:`_phi_range_loop` of mechanism ``kind``."""
    @jit(parallel=True)
    def _phi_range_kernel(params, table, xs, ys, phis, threshold, out):
        _phi_range_loop(kind, params, table, xs, ys, phis, threshold, out)
    return _phi_range_kernel


@per_kind
def _fixed_phi_kernel(kind):
    """:func:`_fixed_phi_loop` of mechanism ``kind``."""
    @jit(parallel=True)
    def _fixed_phi_kernel(params, table, xs, ys, phi, out):
        _fixed_phi_loop(kind, params, table, xs, ys, phi, out)
    return _fixed_phi_kernel


@per_kind
def _phi_range_layers_kernel(kind):
    """:func:`_phi_range_layers_loop` of mechanism ``kind``."""
    @jit(parallel=True)
    def _phi_range_layers_kernel(params, table, xs, ys, phis, values, layer_ids, reduces, consts,
                                 out):
        _phi_range_layers_loop(kind, params, table, xs, ys, phis, values, layer_ids, reduces,
                               consts, out)
    return _phi_range_layers_kernel


@per_kind
def _fixed_phi_layers_kernel(kind):
    """:func:`_fixed_phi_layers_loop` of mechanism ``kind``."""
    @jit(parallel=True)
    def _fixed_phi_layers_kernel(params, table, xs, ys, phis, values, layer_ids, consts, out):
        _fixed_phi_layers_loop(kind, params, table, xs, ys, phis, values, layer_ids, consts, out)
    return _fixed_phi_layers_kernel
