"""The work of a study, estimated from the study alone, and refused beyond a memory budget.

Before a command allocates anything, :func:`check_work` computes what the study will ask for
and refuses (a :class:`samm.errors.ConfigError` naming the key) what exceeds
:func:`samm._checks.memory_limit` (2 GiB unless ``--allow-large``, ``SAMM_ALLOW_LARGE=1`` or
``SAMM_MEMORY_LIMIT=SIZE`` says otherwise):

- the design space: its number of designs from the ranges' lengths and the named space's count
  (:func:`samm.designs.design_count`; no enumeration) and the memory of its table;
- the sweep: the handle grid of the largest design (its mechanism's grid half-width) at
  ``workspace.h_step``, times the bytes per location (:data:`samm.maps._grid.MAP_BYTES_PER_POINT`
  and per extra layer), times the threads that map at once; the orientation samples;
- the final re-mapping: one map at ``workspace.final_h_step``.

:class:`WorkEstimate` also gives a rough bound on the time: the number of (location,
orientation) checks if nothing were pruned (the sweep prunes most of them).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._checks import check_memory, format_bytes
from ..designs import DesignSpace, design_space, design_table_bytes
from ..maps._grid import PHI_BYTES, axis_length, check_map_size, map_bytes, phi_count
from ..workspaces.characteristics import N_COLUMNS, layer_kernel_width
from .engine import _CAPACITY, DEFAULT_CHUNK_SIZE

__all__ = ["WorkEstimate", "check_search_work", "check_work", "estimate_work",
           "max_grid_half_width"]

_BLOCK = 1 << 16


@dataclass(frozen=True)
class WorkEstimate:
    """What a study's sweep and final re-mapping ask for (estimates, in bytes and counts).

    Attributes
    ----------
    designs : int
    orientations : int
        Orientation samples per location.
    half_width : float
        The largest design's handle-grid half-width (study length unit).
    sweep_axis, final_axis : int
        Grid points per axis at ``workspace.h_step`` and ``workspace.final_h_step``.
    threads : int
        Designs mapped at once in the sweep.
    sweep_map_bytes, final_map_bytes : int
        One design's map at each step.
    design_table_bytes : int
    sweep_bytes : int
        The sweep's peak: ``threads`` maps, the design table and a chunk's row buffer.
    location_checks : int
        (Location, orientation) pairs of the whole sweep if nothing were pruned: an upper bound
        on its work.
    """

    designs: int
    orientations: int
    half_width: float
    sweep_axis: int
    final_axis: int
    threads: int
    sweep_map_bytes: int
    final_map_bytes: int
    design_table_bytes: int
    sweep_bytes: int
    location_checks: int

    def describe(self) -> str:
        """One line for a user."""
        return (f"{self.designs:,} designs; sweep: {self.sweep_axis:,}^2 grid points x "
                f"{self.orientations:,} orientations per design, "
                f"{format_bytes(self.sweep_bytes)} at most ({self.threads} threads); final "
                f"map: {self.final_axis:,}^2 points, {format_bytes(self.final_map_bytes)}; "
                f"at most {self.location_checks:.3g} location checks")


def max_grid_half_width(space: DesignSpace) -> float:
    """The largest handle-grid half-width over the designs of ``space`` (in blocks of
    designs, compiled)."""
    from ._kernels import grid_half_widths

    kind = space.base.kernel_id
    best = 0.0
    for start in range(0, len(space), _BLOCK):
        params = np.ascontiguousarray(space.params(start, start + _BLOCK))
        params.setflags(write=False)  # read-only like Mechanism.params (one specialization)
        out = np.empty(params.shape[0])
        grid_half_widths(kind, params, out)
        best = max(best, float(out.max()))
    return best


def _threads(threads: int | None) -> int:
    import numba

    return int(threads) if threads is not None else int(numba.config.NUMBA_NUM_THREADS)


def estimate_work(study, space: DesignSpace | None = None, *, threads: int | None = None,
                  chunk_size: int = DEFAULT_CHUNK_SIZE, step: float | None = None
                  ) -> WorkEstimate:
    """Estimate the study's work (see the module docstring); ``step`` replaces the sweep's
    ``workspace.h_step``. Builds the design space unless given (which checks its size)."""
    space = design_space(study) if space is None else space
    ws = study.workspace
    step = ws.h_step if step is None else step
    n_phi = phi_count(ws.phi_min, ws.phi_max, ws.phi_step)
    half = max_grid_half_width(space)
    n_layers = len(ws.layers)
    t = _threads(threads)
    n_sweep, n_final = axis_length(half, step), axis_length(half, ws.final_h_step)
    sweep_map = map_bytes(n_sweep, n_phi, n_layers)
    table = design_table_bytes(len(space), len(space.names))
    width = N_COLUMNS + layer_kernel_width(ws.layers)  # the kernel's row (sweep.engine)
    rows = min(chunk_size, max(1, len(space))) * _CAPACITY * width * 8
    return WorkEstimate(
        designs=len(space), orientations=n_phi, half_width=half, sweep_axis=n_sweep,
        final_axis=n_final, threads=t, sweep_map_bytes=sweep_map,
        final_map_bytes=map_bytes(n_final, n_phi, n_layers), design_table_bytes=table,
        sweep_bytes=t * sweep_map + table + rows,
        location_checks=len(space) * n_sweep * n_sweep * n_phi)


def check_work(study, space: DesignSpace | None = None, *, threads: int | None = None,
               chunk_size: int = DEFAULT_CHUNK_SIZE, step: float | None = None,
               step_key: str = "workspace.h_step", final: bool = True) -> WorkEstimate:
    """Refuse a study whose sweep (and, with ``final``, final re-mapping) would need more
    memory than :func:`samm._checks.memory_limit`, before anything is allocated.

    Parameters
    ----------
    study : Study
    space : DesignSpace, optional
        The study's design space, if built already.
    threads : int, optional
        Designs mapped at once (default: Numba's thread count).
    chunk_size : int
    step : float, optional
        The sweep's handle step (default ``workspace.h_step``), named ``step_key`` in errors.
    final : bool
        Also check the final re-mapping at ``workspace.final_h_step``.

    Returns
    -------
    WorkEstimate

    Raises
    ------
    ConfigError
        Naming the key (``design``, ``workspace.h_step``, ``workspace.final_h_step``,
        ``workspace.phi_step``) and giving the estimate and the limit.
    """
    ws = study.workspace
    phi_deg = math.degrees(ws.phi_step)
    n_phi = phi_count(ws.phi_min, ws.phi_max, ws.phi_step)
    check_memory("workspace.phi_step", phi_deg, n_phi * PHI_BYTES * _threads(threads),
                 f"{n_phi:,} orientation samples per design need")
    space = design_space(study) if space is None else space
    est = estimate_work(study, space, threads=threads, chunk_size=chunk_size, step=step)
    n_layers = len(ws.layers)
    check_map_size(est.half_width, ws.h_step if step is None else step, n_phi, n_layers,
                   key=step_key, copies=est.threads, phi_key="workspace.phi_step",
                   phi_value=phi_deg)
    check_memory(step_key, ws.h_step if step is None else step, est.sweep_bytes,
                 f"the sweep ({est.threads} threads' maps, the table of {est.designs:,} designs"
                 " and a chunk's rows) needs")
    if final:
        check_map_size(est.half_width, ws.final_h_step, n_phi, n_layers,
                       key="workspace.final_h_step", phi_key="workspace.phi_step",
                       phi_value=phi_deg)
    return est


def check_search_work(study) -> int:
    """Refuse a search (``design.strategy`` ``"nsga2"`` or ``"nsga3"``) whose tables would need
    more memory than :func:`samm._checks.memory_limit`, before its run directory is created:
    the values of its ``design.evaluations`` designs (and their copy) and, read back at its
    end, a candidate row per design. Returns the estimate in bytes.

    Raises
    ------
    ConfigError
        Naming ``design.evaluations``, with the estimate and the limit.
    """
    search = study.search
    width = N_COLUMNS + layer_kernel_width(study.workspace.layers)
    need = (design_table_bytes(search.evaluations, len(search.bounds))
            + search.evaluations * width * 8)
    check_memory("design.evaluations", search.evaluations, need,
                 f"the search's tables of {search.evaluations:,} designs need")
    return need
