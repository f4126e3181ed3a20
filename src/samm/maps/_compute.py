"""The maps computed through the kernels: :func:`phi_range_map` and :func:`fixed_phi_map`
(re-exported by :mod:`samm.maps`, which imports this module, and so Numba, on first use)."""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping

import numpy as np

from ..errors import ConfigError
from . import layers
from ._grid import check_map_size, check_order, check_step, handle_grid, phi_count, phi_samples
from ._kernels import (
    _fixed_phi_kernel,
    _fixed_phi_layers_kernel,
    _phi_range_kernel,
    _phi_range_layers_kernel,
    map_layer_constants,
    map_table,
)
from ._result import ManipulabilityMap

__all__ = ["fixed_phi_map", "phi_range_map"]


def _layers(mech, names, layer_options):
    """(names, ids, reduces, per-design constants) of the extra layers asked for."""
    names = layers.check_layer_names(names)
    own = layers.haptic_layer_names(names)
    if own:  # issue 28: not a map's layers (samm.workspaces.haptic)
        raise ConfigError("layers", list(names), f"the {own[0]} layer is summarized per"
                          " workspace by a pass of its own (samm.workspaces.haptic), not drawn"
                          " on a map")
    ids, reduces, args = layers.pack_layers(names, layer_options)
    if not names:
        return names, ids, reduces, args
    consts = map_layer_constants(mech.kernel_id, mech.params, ids, args)
    return names, ids, reduces, consts


def phi_range_map(
    mech,
    *,
    step: float,
    phi_min: float = math.radians(0.1),
    phi_max: float = math.radians(90.1),
    phi_step: float = math.radians(1.0),
    threshold: float = 0.1,
    layers: Iterable[str] = (),
    layer_options: Mapping[str, float | None] | None = None,
) -> ManipulabilityMap:
    """The phi-range manipulability map of one design (method.md §2.2).

    Parameters
    ----------
    mech : Mechanism
        Any geometry implementing :class:`samm.mechanisms.base.Mechanism`.
    step : float
        Handle grid step.
    phi_min, phi_max, phi_step : float
        Orientation samples, radians (defaults: the thesis's 0.1 deg to 90.1 deg by 1 deg).
    threshold : float
        Ill-conditioning threshold T >= 0 on |omega| (thesis: 0.1).
    layers : iterable of str, optional
        Extra layers to compute (:func:`samm.maps.layers.extra_layers`), e.g.
        ``["conditioning"]``; none by default.
    layer_options : mapping, optional
        The layers' options (:attr:`samm.maps.layers.Layer.options`), e.g.
        ``{"characteristic_length": 2.0}``; an option left out or None takes the mechanism's
        default.

    Returns
    -------
    ManipulabilityMap
        ``values`` holds the mean omega where usable, 0 elsewhere; ``layers`` the extra layers,
        each reduced over phi where usable, NaN elsewhere.

    Raises
    ------
    ValueError
        For a bad step, orientation range or threshold.
    ConfigError
        For an unknown layer or a bad layer option (naming it), or a map that would need more
        memory than :func:`samm._checks.memory_limit` allows (2 GiB unless lifted), refused
        before anything is allocated.
    """
    if not (math.isfinite(threshold) and threshold >= 0):
        raise ValueError(f"threshold must be finite and >= 0, got {threshold!r}")
    names, ids, reduces, consts = _layers(mech, layers, layer_options)
    check_step("step", step)
    check_map_size(mech.grid_half_width(), step, phi_count(phi_min, phi_max, phi_step),
                   len(names), phi_value=phi_step)
    xs, ys = handle_grid(mech, step)
    phis = phi_samples(phi_min, phi_max, phi_step)
    checked = phis[check_order(phis.size)]
    table = map_table(mech.kernel_id, mech.params, checked)
    out = np.empty((ys.size, xs.size))
    _phi_range_kernel(mech.kernel_id, mech.params, table, xs, ys, checked, float(threshold), out)
    extra = {}
    if names:
        lay = np.empty((len(names), ys.size, xs.size))
        _phi_range_layers_kernel(mech.kernel_id, mech.params, table, xs, ys, checked, out, ids,
                                 reduces, consts, lay)
        extra = {name: lay[i] for i, name in enumerate(names)}
    return ManipulabilityMap(out, xs, ys, float(step), phis, float(threshold), extra)


def fixed_phi_map(mech, phi: float, *, step: float, layers: Iterable[str] = (),
                  layer_options: Mapping[str, float | None] | None = None) -> ManipulabilityMap:
    """Signed omega = det J over the handle grid at plate angle ``phi`` (radians).

    Unreachable locations (a joint beyond its limits) hold NaN. The thesis draws these maps as
    contours of det J with the singular curve (omega = 0) and the unreachable region (Figures 2-5
    and 2-7 [1]_). Extra ``layers`` (with ``layer_options``, as for :func:`phi_range_map`)
    hold their per-pose value at the reachable locations, NaN elsewhere.
    """
    if not math.isfinite(phi):
        raise ValueError(f"phi must be finite, got {phi!r}")
    names, ids, _, consts = _layers(mech, layers, layer_options)
    check_step("step", step)
    check_map_size(mech.grid_half_width(), step, 1, len(names))
    xs, ys = handle_grid(mech, step)
    phis = np.array([float(phi)])
    table = map_table(mech.kernel_id, mech.params, phis)
    out = np.empty((ys.size, xs.size))
    _fixed_phi_kernel(mech.kernel_id, mech.params, table, xs, ys, float(phi), out)
    extra = {}
    if names:
        lay = np.empty((len(names), ys.size, xs.size))
        _fixed_phi_layers_kernel(mech.kernel_id, mech.params, table, xs, ys, phis, out, ids,
                                 consts, lay)
        extra = {name: lay[i] for i, name in enumerate(names)}
    return ManipulabilityMap(out, xs, ys, float(step), phis, 0.0, extra)
