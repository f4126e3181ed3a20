"""Evaluate one spatial design: its (x, y, z) map split into 3-D workspaces, each
characterized (issue 35; the planar counterpart is :mod:`samm.analysis.evaluation`).

The map is :func:`samm.maps.spatial.spatial_map` over the design's reach box at the study's
``workspace.h_step`` with its threshold T on |omega|; the workspaces are the 6-connected regions
of one sign (:func:`samm.workspaces.spatial.label3d`), each with its volume, surface points,
compactness, |omega| statistics, inscribed sphere and largest inscribed axis-aligned box
(:func:`samm.workspaces.spatial.characterize3d`; method.md §6.1).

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

from dataclasses import dataclass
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
    """

    mechanism: Any
    settings: WorkspaceSettings
    map: SpatialMap
    labels: np.ndarray
    workspaces: SpatialWorkspaces
    unit: str | None = None

    def workspace_rows(self) -> list[dict[str, int | float | None]]:
        """One dict per workspace: its characteristics (:data:`COLUMNS3D` order)."""
        return self.workspaces.rows()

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
                     box: bool = True, unit: str | None = None) -> SpatialEvaluation:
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

    Returns
    -------
    SpatialEvaluation
    """
    from ..workspaces.spatial import characterize3d, label3d

    key = "workspace.h_step" if step is None else "step"
    m = spatial_map(mech, settings.h_step if step is None else step, settings.threshold,
                    key=key)
    labels, signs = label3d(m.values)
    ws = characterize3d(m.values, labels, signs, step=m.step, origin=m.origin, box=box)
    return SpatialEvaluation(mech, settings, m, labels, ws, unit)
