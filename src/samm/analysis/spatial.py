"""Evaluate one spatial design: its (x, y, z) map split into 3-D workspaces, each
characterized (issue 35; the planar counterpart is :mod:`samm.analysis.evaluation`).

The map is :func:`samm.maps.spatial.spatial_map` over the design's reach box at the study's
``workspace.h_step`` with its threshold T on |omega|; the workspaces are the 6-connected regions
of one sign (:func:`samm.workspaces.spatial.label3d`), each with its volume, surface points,
compactness, |omega| statistics, inscribed sphere and largest inscribed axis-aligned box
(:func:`samm.workspaces.spatial.characterize3d`; method.md §6.1). ``layers=("conditioning",)``
adds a second per-point array, 1/kappa of the Jacobian at the usable points (the mechanism's
``conditioning_grid``), and per workspace its mean, min and integral (``conditioning_mean``,
``conditioning_min``, ``gci_integral`` = the sum of 1/kappa s³ over its points, Stamper's
unnormalized global conditioning index restricted to it; method.md §6.2).

Examples
--------
>>> from samm.mechanisms.delta import Delta
>>> from samm.workspaces.settings import WorkspaceSettings
>>> ev = evaluate_spatial(Delta.novint_falcon(), WorkspaceSettings(h_step=0.01,
...                                                                 threshold=1e-5))
>>> int(ev.workspaces.sign[0]), ev.map.shape
(-1, (39, 25, 25))
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..maps.spatial import SpatialMap, spatial_map
from ..workspaces.settings import WorkspaceSettings
from ..workspaces.spatial import SpatialWorkspaces

__all__ = ["SpatialEvaluation", "evaluate_spatial"]


@dataclass(frozen=True, eq=False)
class SpatialEvaluation:
    """One spatial design's map and workspaces.

    Attributes
    ----------
    mechanism : Mechanism
        A spatial mechanism (``spatial = True``).
    settings : WorkspaceSettings
    map : SpatialMap
        omega where usable, 0 elsewhere.
    labels : ndarray of shape (nz, ny, nx)
        Workspace labels of the map (0: unusable).
    workspaces : SpatialWorkspaces
        One entry per workspace, largest first.
    unit : str or None
        The study's length unit, where known.
    layers : dict of str to ndarray
        Each asked layer's per-point array (nz, ny, nx), NaN where the map is unusable.
    layer_columns : dict of str to ndarray
        Each layer's per-workspace columns (float64, the workspaces' order).
    """

    mechanism: Any
    settings: WorkspaceSettings
    map: SpatialMap
    labels: np.ndarray
    workspaces: SpatialWorkspaces
    unit: str | None = None
    layers: dict[str, np.ndarray] = field(default_factory=dict)
    layer_columns: dict[str, np.ndarray] = field(default_factory=dict)

    def workspace_rows(self) -> list[dict[str, int | float | None]]:
        """One dict per workspace: its characteristics (:data:`COLUMNS3D` order), then the
        layers' columns."""
        rows = self.workspaces.rows()
        for name, col in self.layer_columns.items():
            for row, v in zip(rows, col.tolist(), strict=True):
                row[name] = v
        return rows

    def to_dict(self) -> dict[str, object]:
        """JSON-ready summary: the design, the map's grid and the workspaces."""
        m = self.map
        return {
            "design": self.mechanism.to_table(),
            "map": {"step": m.step, "nx": int(m.xs.size), "ny": int(m.ys.size),
                    "nz": int(m.zs.size), "origin": list(m.origin), "threshold": m.threshold,
                    "usable_points": int(np.count_nonzero(m.values)),
                    "connectivity": 6},
            "workspaces": self.workspace_rows(),
        }

    def __repr__(self) -> str:
        n = len(self.workspaces)
        nz, ny, nx = self.map.shape
        return (f"SpatialEvaluation({self.mechanism.describe(self.unit or '')}: {n}"
                f" workspace{'s' if n != 1 else ''} on a {nx} x {ny} x {nz} grid)")


def evaluate_spatial(mech, settings: WorkspaceSettings, *, step: float | None = None,
                     box: bool = True, unit: str | None = None,
                     layers=()) -> SpatialEvaluation:
    """Map a spatial design over its reach box and characterize its workspaces.

    Parameters
    ----------
    mech : Mechanism
        A spatial mechanism.
    settings : WorkspaceSettings
        Its ``h_step`` (unless ``step`` is given) and ``threshold`` are used.
    step : float, optional
        The grid step (default ``settings.h_step``).
    box : bool, optional
        Find each workspace's largest inscribed box (the costliest characteristic).
    unit : str, optional
        The study's length unit, kept for display.
    layers : sequence of str, optional
        Per-point layers (``"conditioning"``: 1/kappa of the Jacobian); none by default.

    Returns
    -------
    SpatialEvaluation

    Raises
    ------
    ConfigError
        An unknown layer (``layers``), or the map's errors (:func:`~samm.maps.spatial.
        spatial_map`).
    """
    from ..sweep.spatial import _check_layers
    from ..workspaces.spatial import characterize3d, label3d
    from ..workspaces.spatial._columns import LAYER3D_COLUMNS

    layers = _check_layers(layers)

    key = "workspace.h_step" if step is None else "step"
    m = spatial_map(mech, settings.h_step if step is None else step, settings.threshold,
                    key=key)
    labels, signs = label3d(m.values)
    ws = characterize3d(m.values, labels, signs, step=m.step, origin=m.origin, box=box)
    per_point: dict[str, np.ndarray] = {}
    columns: dict[str, np.ndarray] = {}
    for layer in layers:   # "conditioning", the one 3-D layer
        from ..workspaces.spatial._kernels import _layer3d_kernel

        grid = mech.conditioning_grid(m.origin, m.step, m.values)
        grid.flags.writeable = False
        per_point[layer] = grid
        cols = _layer3d_kernel(grid, labels, ws.label.astype(np.int64), m.step)
        for c, name in enumerate(LAYER3D_COLUMNS[layer]):
            columns[name] = cols[:, c].copy()
    return SpatialEvaluation(mech, settings, m, labels, ws, unit, per_point, columns)
