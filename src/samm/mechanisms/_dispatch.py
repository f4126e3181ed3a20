"""One switch over the mechanisms' map kernels, so the generic map and sweep kernels can be
compiled once and cached on disk.

(Numba does not cache a kernel that takes other kernels as arguments: it would compile the maps
anew in every process. Dispatching on an integer ``kind`` keeps every callee a global, which
caches.) Every switch is inlined (``inline="always"``); the generic kernels' entry points are
compiled per kind (:func:`samm._jit.per_kind`), with ``kind`` a constant of the closure, so
Numba prunes the branches of every other kind after inlining, before typing: a kernel compiles
its own mechanism's kernels only, and there is no branch left at run time. A switch's
condition on the kind must therefore stay a plain comparison of ``kind`` with an id (such as
``kind == RPR3``), which the pruning recognizes (tests/test_per_kind.py checks it).

Each mechanism supplies five kernels, registered below under its ``kernel_id``:

``prepare(params, phis) -> table``, a 2-D float64 ndarray
    Per-design precomputation, in the mechanism's own layout (the other kernels read it).
``reject(params, table, x, y) -> bool``
    True if location (x, y) is unusable for every orientation (a cheap bound; False if unsure).
``span(params, table, y) -> (x_lo, x_hi)``
    On the grid row at height y, every usable location has x_lo <= x <= x_hi (a cheap bound;
    empty when x_lo > x_hi).
``point(params, table, j, x, y, phi) -> (bool, float)``
    Whether pose (x, y, phi = phis[j]) is reachable (joint limits) and its manipulability omega.
``omega_all(params, table, j0, n, x, y, out) -> bool``
    omega at (x, y, phis[j]) into ``out[j]`` for j0 <= j < n, with no early exit (so the loop
    vectorizes), and whether every sample was reachable.
``box(params) -> (x_min, x_max, y_min, y_max)``
    A box holding every usable location.
``grid(params) -> (cx, cy, half_width)``
    The square of handle locations a design's map covers (its ``grid_center()`` and
    ``grid_half_width()``), for the sweep, where every design has its own.

and, for each extra map layer (:mod:`samm.maps.layers`; ids in
:mod:`samm.mechanisms._layer_ids`), two more, reached through :func:`layer_prepare` and
:func:`layer_point` (the primary layer, det J, is the mechanism's ``point`` kernel itself: it
needs no kernels of its own):

``layer_<name>_prepare(params, args, consts) -> bool``
    Per-design constants of the layer into ``consts`` (length ``N_LAYER_ARGS``), from its
    arguments ``args`` (the study's options, 0 meaning "the mechanism's default").
``layer_<name>(params, table, consts, j, x, y, phi) -> float``
    The layer's value at pose (x, y, phis[j]), a pose known to be usable.

A layer may share another's per-pose kernels (``dexterity`` is ``conditioning`` reduced by the
mean over phi): it is mapped to that layer at the top of both switches.

The layer switch has an explicit branch per mechanism and per layer: an unknown pair makes
``layer_prepare`` return False (the generic kernels raise on it before their parallel loops, since
raising inside one would serialize it) and ``layer_point`` return NaN.

Every mechanism has its own explicit branch in each switch; an id without one runs no
mechanism's kernel: it maps nothing (an empty box, every location rejected and unreachable).
Kernels cannot raise inside the sweep's parallel loop without losing the parallelism, so the
Python entry points check the id first (:func:`check_kernel_id`).
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import jit
from . import _clearance  # issue 28
from ._ids import FIVEBAR, PRR3, RPR3, RRR3, SERIAL2R
from ._layer_ids import CLEARANCE, CONDITIONING, DET_J, DEXTERITY, FORCE, TORQUE, WRENCH
from .fivebar import _kernels as _fivebar
from .prr3 import _kernels as _prr3  # issue 18
from .rpr3 import _kernels as _rpr3
from .rrr3 import _kernels as _rrr3  # issue 18
from .serial2r import _kernels as _serial2r

__all__ = ["FIVEBAR", "KERNELS", "KERNEL_IDS", "PRR3", "RPR3", "RRR3", "SERIAL2R", "box",
           "check_kernel_id", "grid", "layer_point", "layer_prepare", "omega_all", "point",
           "prepare", "reject", "span"]
__all__ += ["layer_all"]  # issue 15

KERNEL_IDS = (RPR3, SERIAL2R, FIVEBAR, RRR3, PRR3)  # each has a branch in every switch below
KERNELS = ("prepare", "reject", "span", "point", "omega_all", "box", "grid")


def check_kernel_id(kind: int) -> None:
    """ValueError unless ``kind`` is the id of a mechanism with kernels here."""
    if kind not in KERNEL_IDS:
        raise ValueError(f"kernel id {kind!r} has no map kernels (known ids: {KERNEL_IDS})")


@jit(inline="always")
def prepare(kind, params, phis):
    if kind == RPR3:
        return _rpr3.map_prepare(params, phis)
    if kind == SERIAL2R:
        return _serial2r.map_prepare(params, phis)
    if kind == FIVEBAR:
        return _fivebar.map_prepare(params, phis)
    # -- rrr3 (issue 18) --
    if kind == RRR3:
        return _rrr3.map_prepare(params, phis)
    # -- end rrr3 --
    # -- prr3 (issue 18) --
    if kind == PRR3:
        return _prr3.map_prepare(params, phis)
    # -- end prr3 --
    return np.zeros((phis.shape[0], 1))


@jit(inline="always")
def reject(kind, params, table, x, y):
    if kind == RPR3:
        return _rpr3.map_reject(params, table, x, y)
    if kind == SERIAL2R:
        return _serial2r.map_reject(params, table, x, y)
    if kind == FIVEBAR:
        return _fivebar.map_reject(params, table, x, y)
    # -- rrr3 (issue 18) --
    if kind == RRR3:
        return _rrr3.map_reject(params, table, x, y)
    # -- end rrr3 --
    # -- prr3 (issue 18) --
    if kind == PRR3:
        return _prr3.map_reject(params, table, x, y)
    # -- end prr3 --
    return True


@jit(inline="always")
def span(kind, params, table, y):
    if kind == RPR3:
        return _rpr3.map_span(params, table, y)
    if kind == SERIAL2R:
        return _serial2r.map_span(params, table, y)
    if kind == FIVEBAR:
        return _fivebar.map_span(params, table, y)
    # -- rrr3 (issue 18) --
    if kind == RRR3:
        return _rrr3.map_span(params, table, y)
    # -- end rrr3 --
    # -- prr3 (issue 18) --
    if kind == PRR3:
        return _prr3.map_span(params, table, y)
    # -- end prr3 --
    return 1.0, 0.0


@jit(inline="always")
def point(kind, params, table, j, x, y, phi):
    if kind == RPR3:
        return _rpr3.map_point(params, table, j, x, y, phi)
    if kind == SERIAL2R:
        return _serial2r.map_point(params, table, j, x, y, phi)
    if kind == FIVEBAR:
        return _fivebar.map_point(params, table, j, x, y, phi)
    # -- rrr3 (issue 18) --
    if kind == RRR3:
        return _rrr3.map_point(params, table, j, x, y, phi)
    # -- end rrr3 --
    # -- prr3 (issue 18) --
    if kind == PRR3:
        return _prr3.map_point(params, table, j, x, y, phi)
    # -- end prr3 --
    return False, 0.0


@jit(inline="always")
def box(kind, params):
    if kind == RPR3:
        return _rpr3.map_box(params)
    if kind == SERIAL2R:
        return _serial2r.map_box(params)
    if kind == FIVEBAR:
        return _fivebar.map_box(params)
    # -- rrr3 (issue 18) --
    if kind == RRR3:
        return _rrr3.map_box(params)
    # -- end rrr3 --
    # -- prr3 (issue 18) --
    if kind == PRR3:
        return _prr3.map_box(params)
    # -- end prr3 --
    return 0.0, -1.0, 0.0, -1.0


@jit(inline="always")
def grid(kind, params):
    if kind == RPR3:
        return _rpr3.map_grid(params)
    if kind == SERIAL2R:
        return _serial2r.map_grid(params)
    if kind == FIVEBAR:
        return _fivebar.map_grid(params)
    # -- rrr3 (issue 18) --
    if kind == RRR3:
        return _rrr3.map_grid(params)
    # -- end rrr3 --
    # -- prr3 (issue 18) --
    if kind == PRR3:
        return _prr3.map_grid(params)
    # -- end prr3 --
    return 0.0, 0.0, 0.0


@jit(inline="always")
def omega_all(kind, params, table, k0, n, x, y, out):
    if kind == RPR3:
        return _rpr3.map_omega_all(params, table, k0, n, x, y, out)
    if kind == SERIAL2R:
        return _serial2r.map_omega_all(params, table, k0, n, x, y, out)
    if kind == FIVEBAR:
        return _fivebar.map_omega_all(params, table, k0, n, x, y, out)
    # -- rrr3 (issue 18) --
    if kind == RRR3:
        return _rrr3.map_omega_all(params, table, k0, n, x, y, out)
    # -- end rrr3 --
    # -- prr3 (issue 18) --
    if kind == PRR3:
        return _prr3.map_omega_all(params, table, k0, n, x, y, out)
    # -- end prr3 --
    return False


@jit(inline="always")
def layer_prepare(kind, layer, params, args, consts):
    # -- dexterity (issue 18): the conditioning layer's kernels, reduced by the mean --
    if layer == DEXTERITY:
        layer = CONDITIONING
    # -- end dexterity --
    if layer == DET_J:  # the map's own kernel: no constants, for every mechanism with kernels
        return kind in KERNEL_IDS
    if layer == CLEARANCE:  # issue 28: no constants, every mechanism (_clearance)
        return kind in KERNEL_IDS
    if kind == RPR3:
        if layer == CONDITIONING:
            return _rpr3.layer_conditioning_prepare(params, args, consts)
        if layer in (FORCE, TORQUE):  # issue 15: the same constants
            return _rpr3.layer_force_prepare(params, args, consts)
        if layer == WRENCH:  # issue 15
            return _rpr3.layer_wrench_prepare(params, args, consts)
        return False
    if kind == SERIAL2R:
        if layer == CONDITIONING:
            return _serial2r.layer_conditioning_prepare(params, args, consts)
        if layer == FORCE:
            return _serial2r.layer_force_prepare(params, args, consts)
        if layer == WRENCH:  # issue 15
            return _serial2r.layer_wrench_prepare(params, args, consts)
        return False
    if kind == FIVEBAR:
        if layer == CONDITIONING:
            return _fivebar.layer_conditioning_prepare(params, args, consts)
        if layer == FORCE:
            return _fivebar.layer_force_prepare(params, args, consts)
        if layer == WRENCH:  # issue 15
            return _fivebar.layer_wrench_prepare(params, args, consts)
        return False
    # -- rrr3 (issue 18) --
    if kind == RRR3:
        if layer == CONDITIONING:
            return _rrr3.layer_conditioning_prepare(params, args, consts)
        if layer == FORCE:
            return _rrr3.layer_force_prepare(params, args, consts)
        if layer == TORQUE:  # issue 15
            return _rrr3.layer_torque_prepare(params, args, consts)
        if layer == WRENCH:  # issue 15
            return _rrr3.layer_wrench_prepare(params, args, consts)
        return False
    # -- end rrr3 --
    # -- prr3 (issue 18) --
    if kind == PRR3:
        if layer == CONDITIONING:
            return _prr3.layer_conditioning_prepare(params, args, consts)
        if layer == FORCE:
            return _prr3.layer_force_prepare(params, args, consts)
        if layer == TORQUE:  # issue 15
            return _prr3.layer_torque_prepare(params, args, consts)
        if layer == WRENCH:  # issue 15
            return _prr3.layer_wrench_prepare(params, args, consts)
        return False
    # -- end prr3 --
    return False


@jit(inline="always")
def layer_point(kind, layer, params, table, consts, j, x, y, phi):
    # -- dexterity (issue 18): the conditioning layer's kernels, reduced by the mean --
    if layer == DEXTERITY:
        layer = CONDITIONING
    # -- end dexterity --
    if layer == DET_J:  # det J at a usable pose: the mechanism's own point kernel
        return point(kind, params, table, j, x, y, phi)[1] if kind in KERNEL_IDS else math.nan
    if layer == CLEARANCE:  # issue 28
        return _clearance.clearance_point(kind, params, x, y, phi)
    if kind == RPR3:
        if layer == CONDITIONING:
            return _rpr3.layer_conditioning(params, table, consts, j, x, y, phi)
        if layer == FORCE:
            return _rpr3.layer_force(params, table, consts, j, x, y, phi)
        if layer == TORQUE:  # issue 15
            return _rpr3.layer_torque(params, table, consts, j, x, y, phi)
        if layer == WRENCH:  # issue 15
            return _rpr3.layer_wrench(params, table, consts, j, x, y, phi)
        return math.nan
    if kind == SERIAL2R:
        if layer == CONDITIONING:
            return _serial2r.layer_conditioning(params, table, consts, j, x, y, phi)
        if layer == FORCE:
            return _serial2r.layer_force(params, table, consts, j, x, y, phi)
        if layer == WRENCH:  # issue 15
            return _serial2r.layer_wrench(params, table, consts, j, x, y, phi)
        return math.nan
    if kind == FIVEBAR:
        if layer == CONDITIONING:
            return _fivebar.layer_conditioning(params, table, consts, j, x, y, phi)
        if layer == FORCE:
            return _fivebar.layer_force(params, table, consts, j, x, y, phi)
        if layer == WRENCH:  # issue 15
            return _fivebar.layer_wrench(params, table, consts, j, x, y, phi)
        return math.nan
    # -- rrr3 (issue 18) --
    if kind == RRR3:
        if layer == CONDITIONING:
            return _rrr3.layer_conditioning(params, table, consts, j, x, y, phi)
        if layer == FORCE:
            return _rrr3.layer_force(params, table, consts, j, x, y, phi)
        if layer == TORQUE:  # issue 15
            return _rrr3.layer_torque(params, table, consts, j, x, y, phi)
        if layer == WRENCH:  # issue 15
            return _rrr3.layer_wrench(params, table, consts, j, x, y, phi)
        return math.nan
    # -- end rrr3 --
    # -- prr3 (issue 18) --
    if kind == PRR3:
        if layer == CONDITIONING:
            return _prr3.layer_conditioning(params, table, consts, j, x, y, phi)
        if layer == FORCE:
            return _prr3.layer_force(params, table, consts, j, x, y, phi)
        if layer == TORQUE:  # issue 15
            return _prr3.layer_torque(params, table, consts, j, x, y, phi)
        if layer == WRENCH:  # issue 15
            return _prr3.layer_wrench(params, table, consts, j, x, y, phi)
        return math.nan
    # -- end prr3 --
    return math.nan


# ----------------------------------------------------------------------------------------------
# Shared legs (the sweep's designs-in-groups path, samm.sweep._kernels.sweep_groups)
#
# A mechanism whose class declares ``late_variables`` (the design variables that only its last
# leg reads, e.g. the 3-RPR's base joint R) supplies, beside the kernels above, six more, so
# that designs differing only in those variables share the other legs' work (the sweep groups
# them; its table, from ``prepare``, must not depend on the late variables either):
#
# ``shared_size() -> int``
#     Rows of the shared buffer.
# ``shared_reject(params, table, x, y) -> bool``
#     True if (x, y) is out of the shared legs' reach for every orientation (a cheap bound).
# ``shared_all(params, table, n, x, y, buf) -> bool``
#     The shared legs' quantities at (x, y, phis[k]), k < n, into ``buf`` (shared_size(), n);
#     whether they stayed within their limits at every orientation.
# ``late_reject(params, table, x, y) -> bool``
#     True if (x, y) is out of the late leg's reach for every orientation (a cheap bound).
# ``late_sign(params, table, buf, k, x, y, threshold) -> int``
#     Where the shared legs are within limits, whether pose (x, y, phis[k]) passes the map's
#     test by ``point``'s result (ok, w): 0 unless ok and |w| >= threshold and w != 0, else the
#     sign of w (the same decision as from w itself; it may skip computing w).
# ``late_omega_all(params, table, buf, k0, n, x, y, out) -> bool``
#     ``omega_all``'s values from ``buf``, bit for bit, and whether the late leg stayed within
#     its limits.
# ----------------------------------------------------------------------------------------------
SHARED_IDS = (RPR3,)  # each has a branch in every shared-legs switch below
SHARED_KERNELS = ("shared_size", "shared_reject", "shared_all", "late_reject", "late_sign",
                  "late_omega_all")
__all__ += ["SHARED_IDS", "SHARED_KERNELS", *SHARED_KERNELS]


@jit(inline="always")
def shared_size(kind):
    if kind == RPR3:
        return _rpr3.N_SHARED
    return 1


@jit(inline="always")
def shared_reject(kind, params, table, x, y):
    if kind == RPR3:
        return _rpr3.map_shared_reject(params, table, x, y)
    return True


@jit(inline="always")
def shared_all(kind, params, table, n, x, y, buf):
    if kind == RPR3:
        return _rpr3.map_shared_all(params, table, n, x, y, buf)
    return False


@jit(inline="always")
def late_reject(kind, params, table, x, y):
    if kind == RPR3:
        return _rpr3.map_late_reject(params, table, x, y)
    return True


@jit(inline="always")
def late_sign(kind, params, table, buf, k, x, y, threshold):
    if kind == RPR3:
        return _rpr3.map_late_sign(params, table, buf, k, x, y, threshold)
    return 0


@jit(inline="always")
def late_omega_all(kind, params, table, buf, k0, n, x, y, out):
    if kind == RPR3:
        return _rpr3.map_late_omega_all(params, table, buf, k0, n, x, y, out)
    return False


# ---- issue 15 (force capability): a layer at every orientation of one location, in one call --
@jit(inline="always")
def layer_all(kind, layer, params, table, consts, n, x, y, phis, out):
    """The layer at (x, y, phis[k]) into ``out[k]`` for 0 <= k < n: the mechanism's
    ``layer_<name>_all`` kernel where it has one (one vectorizable loop, or one value for a
    layer that does not depend on phi), else :func:`layer_point` per orientation. Either way
    each value has the bits :func:`layer_point` gives."""
    if layer == CLEARANCE:  # issue 28: one scratch for every orientation
        _clearance.clearance_all(kind, params, n, x, y, phis, out)
        return
    if kind == RPR3:
        if layer == FORCE:
            _rpr3.layer_force_all(params, table, consts, n, x, y, out)
            return
        if layer == TORQUE:
            _rpr3.layer_torque_all(params, table, consts, n, x, y, out)
            return
    elif kind == SERIAL2R:
        if layer == FORCE:
            _serial2r.layer_force_all(params, table, consts, n, x, y, out)
            return
    elif kind == FIVEBAR and layer == FORCE:
        _fivebar.layer_force_all(params, table, consts, n, x, y, out)
        return
    for k in range(n):
        out[k] = layer_point(kind, layer, params, table, consts, k, x, y, phis[k])
# ---- end issue 15 ------------------------------------------------------------------------------


# ---- issue 15: a layer computed with det J at the shared-legs path's locations ----------------
__all__ += ["fused_layer", "late_omega_layer_all"]


@jit(inline="always")
def fused_layer(kind, layer_ids):
    """Index of the layer (among ``layer_ids``) whose values :func:`late_omega_layer_all`
    computes together with det J for mechanism ``kind``, or -1 for none."""
    if kind == RPR3:
        for i in range(layer_ids.shape[0]):
            if layer_ids[i] == FORCE:
                return i
    return -1


@jit(inline="always")
def late_omega_layer_all(kind, params, table, buf, n, x, y, consts, out, values):
    """:func:`late_omega_all` from k = 0 into ``out`` and the :func:`fused_layer`'s values
    (:func:`layer_point`'s bits) into ``values``, in one pass."""
    if kind == RPR3:
        return _rpr3.map_late_omega_force_all(params, table, buf, n, x, y, consts, out, values)
    return False
# ---- end issue 15 --------------------------------------------------------------------------------

