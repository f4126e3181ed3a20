"""The design sweep of a spatial mechanism (issue 35): many designs, each mapped over its own
reach box, split into 3-D workspaces and characterized, in one parallel kernel.

:func:`sweep_spatial` packs the designs (``Mechanism.pack``: a base design with some design
variables set), drops the invalid ones (``Mechanism.invalid``) and those whose legs reach no
common point, lays each design's grid over its reach box exactly as
:func:`samm.maps.spatial.spatial_axes` does (the multiples of the step covering the box),
bounds the memory before anything is allocated, and runs :mod:`._spatial_kernels`: the threads
claim designs from a shared counter and map, label (6-connectivity) and characterize each with
the one-design kernels, so a design's rows equal those of
:func:`samm.analysis.spatial.evaluate_spatial` of that design bit for bit.

The rows are the workspaces, the largest first within a design; at most ``max_workspaces`` of
each design are kept, the rest are counted (``n_workspaces`` is the design's number of them,
kept or not), not redone.

``layers=("conditioning",)`` adds, per kept workspace, the columns of the layer
(:data:`~samm.workspaces.spatial._columns.LAYER3D_COLUMNS`: ``conditioning_mean``,
``conditioning_min``, ``gci_integral``) through a kernel of its own; without it the sweep is
the same kernel as before, bit for bit and at the same speed.
"""

from __future__ import annotations

import math

import numpy as np

from .._checks import check_memory
from ..errors import ConfigError

__all__ = ["SWEEP3D_BYTES_PER_POINT", "sweep_spatial"]

SWEEP3D_BYTES_PER_POINT = 56
"""Bytes a thread needs per grid point of its largest design while it works on it: the map
(float64) in its own buffer, then what the labelling and the characterization allocate (the
int32 labels, the labelling's int64 stack and int8 signs, the gathered |omega| (float64), the
inscribed sphere's int64 scratch, the box's bool mask), rounded up."""


def _check_threshold(threshold) -> float:
    if isinstance(threshold, bool) or not isinstance(threshold, int | float) \
            or not (math.isfinite(threshold) and threshold >= 0.0):
        raise ConfigError("workspace.threshold", threshold, "must be a finite number >= 0")
    return float(threshold)


def _check_step(step) -> float:
    if isinstance(step, bool) or not isinstance(step, int | float) \
            or not (math.isfinite(step) and step > 0.0):
        raise ConfigError("workspace.h_step", step, "must be a finite length > 0")
    return float(step)


def _check_layers(layers) -> tuple[str, ...]:
    from ..workspaces.spatial._columns import LAYERS3D

    if isinstance(layers, str) or not isinstance(layers, list | tuple):
        raise ConfigError("layers", layers, 'must be a list of layer names like ["conditioning"]')
    for name in layers:
        if name not in LAYERS3D:
            raise ConfigError("layers", list(layers), f"{name!r} is not a layer of a 3-D map"
                              f" (known: {', '.join(LAYERS3D)})")
    return tuple(dict.fromkeys(layers))


def _grids(lo: np.ndarray, hi: np.ndarray, step: float):
    """Each box's grid as :func:`samm.maps.spatial.spatial_axes` lays it: the origin
    ``k0 step`` (``k0 = floor(lo / step)``) and the counts ``ceil(hi / step) - k0 + 1``."""
    k0 = np.floor(lo / step)
    k1 = np.ceil(hi / step)
    return k0 * step, (k1 - k0 + 1).astype(np.int64)


def sweep_spatial(mech_base, names, values, step: float, threshold: float = 0.0, *,
                  box: bool = False, max_workspaces: int = 16,
                  threads: int | None = None, layers=()) -> dict[str, np.ndarray]:
    """Map and characterize many designs of a spatial mechanism.

    Parameters
    ----------
    mech_base : Mechanism
        A spatial mechanism (``spatial = True``): every variable not in ``names`` comes from it.
    names : sequence of str
        Design variables (``mech_base.variable_names()``), one per column of ``values``.
    values : array_like of shape (n, len(names))
        The designs, in table units (angles in degrees).
    step : float
        The grid step (the study's ``workspace.h_step``), the same along x, y and z.
    threshold : float, optional
        The ill-conditioning threshold T on |omega| (``workspace.threshold``).
    box : bool, optional
        Find each workspace's largest inscribed box (the costliest characteristic); without it
        the ``box_*`` columns are absent.
    max_workspaces : int, optional
        Rows kept per design (its largest workspaces); the others are dropped, counted in
        ``n_workspaces``.
    threads : int, optional
        Numba threads (default: all); the process's setting is restored afterwards.
    layers : sequence of str, optional
        Per-point layers to summarize per workspace (:data:`~samm.workspaces.spatial._columns.
        LAYERS3D`: ``"conditioning"``, 1/kappa of the Jacobian); none by default.

    Returns
    -------
    dict of str to ndarray
        One row per kept workspace: the design variables (``names``, table units),
        ``design_id`` (the row of ``values``), ``workspace`` (its rank in the design, 0 the
        largest), ``n_workspaces`` (the design's number of workspaces), then the
        characteristics of :data:`~samm.workspaces.spatial.COLUMNS3D` but ``label`` (the
        ``box_*`` ones only with ``box``), then each layer's columns (``conditioning_mean``,
        ``conditioning_min``: the mean and min of 1/kappa over the workspace's points;
        ``gci_integral``: their sum times step³, ∫ 1/kappa dV). Invalid designs, those whose
        legs reach no common point and those with no workspace have no row.

    Raises
    ------
    NotAvailableError
        For a planar mechanism.
    ConfigError
        A bad step, threshold, ``max_workspaces`` or ``layers`` (named), or buffers beyond the
        memory limit (``workspace.h_step``, before anything is allocated).
    ValueError
        A design variable the mechanism does not have, or ``values`` of the wrong shape.

    Examples
    --------
    >>> import numpy as np
    >>> from samm.mechanisms.delta import Delta
    >>> t = sweep_spatial(Delta.novint_falcon(), ["a"], np.array([[0.06], [0.07]]), 0.01,
    ...                   1e-5, max_workspaces=1)
    >>> t["design_id"].tolist(), t["volume_points"].tolist(), t["n_workspaces"].tolist()
    ([0, 1], [2854, 3682], [2, 6])
    """
    import numba

    from ..errors import NotAvailableError
    from ..mechanisms._spatial_dispatch import sweep_inputs
    from ..workspaces.spatial import BOX_COLUMNS, COLUMNS3D
    from ..workspaces.spatial._columns import DTYPES3D, LAYER3D_COLUMNS, N_COLUMNS3D
    from ._spatial_kernels import sweep3d

    if not getattr(mech_base, "spatial", False):
        raise NotAvailableError(f"a spatial sweep is not available for mechanism"
                                f" {mech_base.type}: it is planar (samm.sweep sweeps it)")
    step = _check_step(step)
    threshold = _check_threshold(threshold)
    if isinstance(max_workspaces, bool) or not isinstance(max_workspaces, int | np.integer) \
            or max_workspaces < 1:
        raise ConfigError("max_workspaces", max_workspaces, "must be an integer >= 1")
    layers = _check_layers(layers)
    names = list(names)
    known = mech_base.variable_names()
    for name in names:
        if name not in known:
            raise ValueError(f"names: {name!r} is not a design variable of {mech_base.type}"
                             f" (known: {', '.join(known)})")
    values = np.asarray(values, dtype=np.float64)
    cls = type(mech_base)
    packed = cls.pack(mech_base, names, values)
    ok = np.flatnonzero(~cls.invalid(packed))
    kind, params, modes, lo, hi = sweep_inputs(mech_base.type, packed[ok])
    reach = np.all(lo <= hi, axis=1)
    ok, params, modes, lo, hi = ok[reach], params[reach], modes[reach], lo[reach], hi[reach]
    origins, shapes = _grids(lo, hi, step)
    if threads is None:
        threads = numba.config.NUMBA_NUM_THREADS
    if not (isinstance(threads, int) and 1 <= threads <= numba.config.NUMBA_NUM_THREADS):
        raise ValueError(f"threads must be between 1 and {numba.config.NUMBA_NUM_THREADS},"
                         f" got {threads!r}")
    n = ok.size
    points = shapes.prod(axis=1).astype(np.float64) if n else np.zeros(1)
    largest = float(points.max())
    per_point = SWEEP3D_BYTES_PER_POINT + 8 * len(layers)   # a layer: one more float64 map
    need = (min(threads, max(n, 1)) * largest * per_point
            + float(n) * max_workspaces * (N_COLUMNS3D + 3 * len(layers)) * 8)
    check_memory("workspace.h_step", step, need,
                 f"the sweep of {n:,} designs (the largest grid {largest:,.0f} points, on"
                 f" {threads} threads) needs")
    rows = np.full((n, int(max_workspaces), N_COLUMNS3D), np.nan)
    counts = np.zeros(n, dtype=np.int64)
    lrows = np.full((n, int(max_workspaces), 3), np.nan) if layers else None
    if n:
        before = numba.get_num_threads()
        numba.set_num_threads(threads)
        try:
            if layers:
                from ._spatial_kernels import sweep3d_cond

                sweep3d_cond(kind, params, modes, np.ascontiguousarray(origins), shapes, step,
                             threshold, bool(box), rows, counts, lrows)
            else:
                sweep3d(kind, params, modes, np.ascontiguousarray(origins), shapes, step,
                        threshold, bool(box), rows, counts)
        finally:
            numba.set_num_threads(before)
    kept = np.minimum(counts, max_workspaces)
    design = np.repeat(np.arange(n), kept)
    rank = np.arange(kept.sum()) - np.repeat(np.cumsum(kept) - kept, kept)
    flat = rows[design, rank]
    out: dict[str, np.ndarray] = {}
    for j, name in enumerate(names):
        out[name] = values[ok[design], j].copy()
    out["design_id"] = ok[design].astype(np.int64)
    out["workspace"] = rank.astype(np.int64)
    out["n_workspaces"] = counts[design].copy()
    for c, name in enumerate(COLUMNS3D):
        if name == "label" or (name in BOX_COLUMNS and not box):
            continue
        out[name] = flat[:, c].astype(DTYPES3D[name])
    for layer in layers:
        lflat = lrows[design, rank]
        for c, name in enumerate(LAYER3D_COLUMNS[layer]):
            out[name] = lflat[:, c].copy()
    return out
