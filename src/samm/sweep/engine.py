"""The sweep engine: the candidate rows of a range of designs, from the compiled sweep kernel.

Every design is mapped over its own handle grid at ``workspace.h_step`` and its workspaces
characterized (:mod:`samm.sweep._kernels`); one row per workspace.

Columns of the candidate table: the design variables of the mechanism (its ``variables``, in
order; angles in degrees), ``design_id``, ``workspace`` (its rank within the design, 0 =
largest), then the characteristics of the registry
(:data:`samm.workspaces.characteristics.TABLE_CHARACTERISTICS`; integers as int64, the rest
float64), then, when the study asks for extra map layers (``workspace.layers``), their
per-workspace summaries (:mod:`samm.workspaces.layers`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..designs import DesignSpace
from ..maps import check_order, check_step, phi_samples
from ..maps.layers import haptic_layer_names, kernel_layer_names, pack_layers
from ..mechanisms import DEFAULT_TYPE, mechanism_class
from ..mechanisms._dispatch import SHARED_IDS, check_kernel_id
from ..workspaces import N_COLUMNS
from ..workspaces.characteristics import (
    COL,
    TABLE_CHARACTERISTICS,
    layer_kernel_offsets,
    layer_kernel_width,
)
from ..workspaces.layers import layer_columns
from ..workspaces.rectangle import SCALE_COLUMN

__all__ = ["CHARACTERISTICS", "DEFAULT_CHUNK_SIZE", "candidate_columns", "count_evaluations",
           "share_groups", "sweep_designs"]

CHARACTERISTICS = tuple(c.name for c in TABLE_CHARACTERISTICS)
"""The characteristic columns of the candidate table, in order."""
DEFAULT_CHUNK_SIZE = 8192
"""Designs per chunk (one Parquet part, one Dask task, the unit of resumption). Each chunk
costs a Parquet part written and fsynced, then read back and verified when the run is
finalized, and the tail of one parallel kernel call: with 2048 the 0.30-step harris2010 run
(6,657 designs) took 0.168 s against 0.134 s in one chunk, its kernels 0.106 s."""
# Workspaces per design kept in the kernel's buffer; a design with more is redone alone with
# room for all (the same bits). Small, so that the buffer (touched sparsely, in parallel) does
# not cost more page faults than the sweep's work: at 64, a fresh 6,657-design buffer at the
# 1.76 step took 0.1-0.2 s of faults on this 2-core machine against a 0.012 s kernel.
_CAPACITY = 16
_GROUP_VALUES = 2**21  # values (float64) a batch of designs sharing legs holds at once
_MIN_MEAN_GROUP = 4  # designs per group below which sharing does not pay
_GROUPS_PER_THREAD = 16  # groups are split so that each thread gets at least this many


def candidate_columns(mechanism=None, layers=(), rectangle=None) -> list[str]:
    """The columns of the candidate table of a mechanism, in order.

    Parameters
    ----------
    mechanism : str, mechanism class or design, optional
        Whose table (by default the default mechanism type's, that of a ``[mechanism]`` table
        without a ``type``).
    layers : sequence of str
        The study's extra map layers (``workspace.layers``; none by default): their
        per-workspace summaries come last.
    rectangle : (float, float), optional
        The study's prescribed rectangle (``workspace.rectangle``, from
        ``design.constraints.workspace_rect``): its scale
        (:data:`samm.workspaces.rectangle.SCALE_COLUMN`) is the last column.
    """
    cls = mechanism_class(DEFAULT_TYPE if mechanism is None else mechanism)
    return [*cls.variable_names(), "design_id", "workspace", *CHARACTERISTICS,
            *layer_columns(layers), *((SCALE_COLUMN,) if rectangle is not None else ())]


@dataclass(frozen=True)
class _Grid:
    step: float
    phis: np.ndarray  # in checking order
    threshold: float
    layers: tuple[str, ...]
    layer_ids: np.ndarray
    reduces: np.ndarray
    layer_args: np.ndarray
    rect: tuple[float, float] = (0.0, 0.0)  # (W, H) of workspace.rectangle; (0, 0): none

    @property
    def width(self) -> int:  # every kernel statistic, then the rectangle scale if asked
        return N_COLUMNS + layer_kernel_width(self.layers) + (self.rect[0] > 0.0)


def _grid(settings, step: float, natural_phi_order: bool = False) -> _Grid:
    phis = phi_samples(settings.phi_min, settings.phi_max, settings.phi_step)
    if not natural_phi_order:
        phis = phis[check_order(phis.size)]
    check_step("step", step)
    layers = kernel_layer_names(settings.layers)  # the haptic layers: their own pass
    ids, reduces, args = pack_layers(layers, settings.layer_options() if layers else None)
    rect = getattr(settings, "rectangle", None)
    rect = (0.0, 0.0) if rect is None else (float(rect[0]), float(rect[1]))
    return _Grid(float(step), phis, float(settings.threshold), layers, ids, reduces, args, rect)


def _kernel_rows(kind: int, params: np.ndarray, grid: _Grid, capacity: int,
                 flags: int = 15):
    from ._kernels import sweep_chunk, sweep_layer_chunk

    rows = np.empty((params.shape[0], capacity, grid.width))
    counts = np.empty(params.shape[0], dtype=np.int64)
    # The kernel's threads claim designs one at a time (samm._atomic): designs of very
    # different cost are balanced between them.
    if grid.layers:
        sweep_layer_chunk(kind, params, grid.step, grid.phis, grid.threshold, grid.layer_ids,
                          grid.reduces, grid.layer_args, rows, counts, flags, *grid.rect)
    else:
        sweep_chunk(kind, params, grid.step, grid.phis, grid.threshold, rows, counts, flags,
                    *grid.rect)
    return rows, counts


_ONE_GROUP = np.array([0, 1], dtype=np.int64)  # starts of one group of one design


def _can_share(cls, kind: int) -> bool:
    """Whether mechanism ``cls`` (kernel id ``kind``) has late variables and the shared-legs
    kernels."""
    return bool(cls.late_variables) and kind in SHARED_IDS


def share_groups(cls, kind: int, params: np.ndarray) -> np.ndarray | None:
    """Boundaries of the groups of consecutive designs that share legs, or None.

    Designs (rows of ``params``) are in one group when they differ only in the mechanism's
    ``late_variables``; groups are split so that every Numba thread gets
    ``_GROUPS_PER_THREAD`` of them (the groups run in parallel; the kernel bounds their memory
    itself, in batches of designs): a run of designs longer than that is split into near-equal
    groups. None when the mechanism
    declares no late variables, has no shared-legs kernels, or its groups would be too small
    to pay (fewer than ``_MIN_MEAN_GROUP`` designs on average).

    Parameters
    ----------
    cls : mechanism class
    kind : int
        Its kernel id.
    params : ndarray of shape (n, n_params)
        Packed designs, in sweep order.

    Returns
    -------
    ndarray of int64 or None
        ``starts``: group g is ``params[starts[g]:starts[g + 1]]``.
    """
    late = tuple(cls.late_variables)
    n = params.shape[0]
    if not _can_share(cls, kind) or n == 0:
        return None
    keep = np.ones(params.shape[1], dtype=bool)
    keep[[cls.variable(name).param for name in late]] = False
    key = params[:, keep]
    new = np.ones(n, dtype=bool)
    new[1:] = np.any(key[1:] != key[:-1], axis=1)
    heads = np.flatnonzero(new)
    if n / heads.size < _MIN_MEAN_GROUP:
        return None
    import numba

    cap = max(1, -(-n // (_GROUPS_PER_THREAD * numba.get_num_threads())))
    ends = np.append(heads[1:], n)
    # a run longer than cap is split into near-equal parts (balanced between the threads)
    starts = [a + (np.arange(-(-(b - a) // cap)) * (b - a)) // -(-(b - a) // cap)
              for a, b in zip(heads, ends, strict=True)]
    return np.append(np.concatenate(starts), n).astype(np.int64)


def _group_rows(kind: int, params: np.ndarray, starts: np.ndarray, grid: _Grid, capacity: int):
    from ._kernels import sweep_groups, sweep_layer_groups

    rows = np.empty((params.shape[0], capacity, grid.width))
    counts = np.empty(params.shape[0], dtype=np.int64)
    # The kernel's threads claim groups one at a time (samm._atomic): groups differ in cost.
    if grid.layers:
        sweep_layer_groups(kind, params, starts, grid.step, grid.phis, grid.threshold,
                           _GROUP_VALUES, grid.layer_ids, grid.reduces, grid.layer_args,
                           rows, counts, *grid.rect)
    else:
        sweep_groups(kind, params, starts, grid.step, grid.phis, grid.threshold,
                     _GROUP_VALUES, rows, counts, *grid.rect)
    return rows, counts


def sweep_designs(space: DesignSpace, start: int, stop: int, settings, *,
                  step: float | None = None, flags: int = 15,
                  natural_phi_order: bool = False,
                  share: bool = True) -> dict[str, np.ndarray]:
    """Candidate rows (one per workspace) of designs ``start:stop``, as columns.

    Parameters
    ----------
    space : DesignSpace
    start, stop : int
        Design ids (rows of the space).
    settings : WorkspaceSettings
    step : float, optional
        Handle grid step (``settings.h_step`` by default).
    flags, natural_phi_order
        Switch the pruning ideas off, for benchmarks only (see
        :func:`samm.sweep._kernels.sweep_chunk`); the rows are the same.
    share : bool
        Share the work of legs across designs (:func:`samm.sweep._kernels.sweep_groups`)
        where the mechanism supports it, the pruning ideas are all on and the designs come
        in groups (:func:`share_groups`; a single design is a group of one, so that a
        command compiles one sweep kernel), with or without extra layers; False: never
        (each design alone, for benchmarks). The rows are the same, bit for bit.

    Returns
    -------
    dict of str to ndarray
        The columns of :func:`candidate_columns` (with ``settings.layers`` and
        ``settings.rectangle``).
    """
    step = settings.h_step if step is None else step
    grid = _grid(settings, step, natural_phi_order)
    kind = space.base.kernel_id
    check_kernel_id(kind)
    params = np.ascontiguousarray(space.params(start, stop))
    params.setflags(write=False)  # read-only like Mechanism.params: one compiled specialization
    starts = None
    if share and flags == 15 and not natural_phi_order and params.shape[0] > 1:
        starts = share_groups(space.mechanism_class, kind, params)
    elif share and flags == 15 and not natural_phi_order and params.shape[0] == 1 \
            and _can_share(space.mechanism_class, kind):
        starts = _ONE_GROUP  # the same rows; one kernel (sweep_groups) per command to compile
    if starts is not None:
        rows, counts = _group_rows(kind, params, starts, grid, _CAPACITY)
    else:
        rows, counts = _kernel_rows(kind, params, grid, _CAPACITY, flags)
    ks = counts.copy()
    redone = {}
    for d in np.flatnonzero(counts < 0):
        # more workspaces than the buffer held: redo this design with room for all (by the
        # path that ran: the same bits, and no second kernel to compile)
        one = params[d : d + 1]
        r, c = (_kernel_rows(kind, one, grid, -int(counts[d]), flags) if starts is None
                else _group_rows(kind, one, _ONE_GROUP, grid, -int(counts[d])))
        ks[d] = int(c[0])
        redone[d] = r[0, : ks[d]]
    n_rows = int(ks.sum())
    local = np.repeat(np.arange(params.shape[0], dtype=np.int64), ks)  # design of each row
    rank = np.arange(n_rows, dtype=np.int64) - np.repeat(np.cumsum(ks) - ks, ks)
    if redone:
        chars = np.vstack([redone.get(d, rows[d, : ks[d]]) for d in np.flatnonzero(ks)])
    else:  # rows[d, :ks[d]] of every design, in design order, in one gather
        chars = rows[np.arange(rows.shape[1]) < ks[:, None]]
    columns: dict[str, np.ndarray] = {}
    base = space.base.variable_values()
    varied = {name: j for j, name in enumerate(space.names)}
    for name in space.mechanism_class.variable_names():
        if name in varied:
            columns[name] = space.values[start + local, varied[name]].astype(np.float64)
        else:
            columns[name] = np.full(n_rows, base[name])
    columns["design_id"] = start + local
    columns["workspace"] = rank
    for c in TABLE_CHARACTERISTICS:
        col = chars[:, getattr(COL, c.name)]
        columns[c.name] = col.astype(np.int64) if c.is_integer else col
    for j, name in zip(layer_kernel_offsets(grid.layers), layer_columns(grid.layers),
                       strict=True):
        columns[name] = chars[:, N_COLUMNS + j]
    if haptic_layer_names(settings.layers):  # issue 28: their own pass, after the kernels
        from ..workspaces.haptic import candidate_columns as haptic_columns

        extra = haptic_columns(kind, params, start, settings, grid.step, grid.phis, columns)
        tail = {c: columns.pop(c) for c in layer_columns(grid.layers)}
        columns.update({c: tail[c] if c in tail else extra[c]
                        for c in layer_columns(settings.layers)})
    if grid.rect[0] > 0.0:
        columns[SCALE_COLUMN] = chars[:, grid.width - 1]
    return columns




def count_evaluations(space: DesignSpace, start: int, stop: int, settings, *,
                      step: float | None = None, share: bool = True) -> dict[str, int]:
    """What :func:`sweep_designs` evaluates for designs ``start:stop``, for benchmarks.

    Runs counting copies of the sweep's map loops (:func:`samm.sweep._kernels.count_chunk`,
    :func:`~samm.sweep._kernels.count_groups`: the same checks in the same order, serial,
    without labelling), so the sweep itself carries no counters.

    Returns
    -------
    dict of str to int
        ``designs``; ``shared`` (whether the shared-legs path ran); ``locations`` (design,
        location) pairs visited; ``evaluations``: poses evaluated design by design (all legs
        on the per-design path, only the late leg on the shared one); ``shared_evaluations``:
        poses at which the shared legs were evaluated, once per group (0 on the per-design
        path); ``usable``: usable (design, location) pairs; ``orientations``; ``unavoidable``:
        usable x orientations, the poses no method can skip.
    """
    from ._kernels import count_chunk, count_groups

    step = settings.h_step if step is None else step
    grid = _grid(settings, step)
    kind = space.base.kernel_id
    check_kernel_id(kind)
    params = np.ascontiguousarray(space.params(start, stop))
    out = np.zeros((params.shape[0], 3), dtype=np.int64)
    starts = None
    if share and params.shape[0] > 1:
        starts = share_groups(space.mechanism_class, kind, params)
    shared_evals = 0
    if starts is not None:
        groups = np.zeros((starts.size - 1, 2), dtype=np.int64)
        count_groups(kind, params, starts, grid.step, grid.phis, grid.threshold, _GROUP_VALUES,
                     out, groups)
        shared_evals = int(groups[:, 1].sum())
    else:
        count_chunk(kind, params, grid.step, grid.phis, grid.threshold, out)
    total = out.sum(axis=0)
    n_phi = int(grid.phis.size)
    return {"designs": int(params.shape[0]), "shared": starts is not None,
            "locations": int(total[0]), "evaluations": int(total[1]),
            "shared_evaluations": shared_evals, "usable": int(total[2]),
            "orientations": n_phi, "unavoidable": int(total[2]) * n_phi}
