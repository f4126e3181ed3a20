"""Evaluate one design: its phi-range map, split into workspaces, each characterized.

Examples
--------
>>> from samm.config import load_study
>>> study = load_study(preset="serial2r-demo", overrides=["workspace.h_step=0.3"])
>>> ev = evaluate(study.mechanism, study.workspace)
>>> len(ev.workspaces) >= 1, int(ev.workspaces.area_points[0]) > 0
(True, True)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ._units import tidy_degrees
from .config import WorkspaceSettings
from .maps import ManipulabilityMap, phi_range_map
from .workspaces import Workspaces, characterize, label

__all__ = ["Evaluation", "evaluate"]


@dataclass(frozen=True, eq=False)
class Evaluation:
    """One design's map and workspaces.

    Attributes
    ----------
    mechanism : Mechanism
    settings : WorkspaceSettings
    map : ManipulabilityMap
        The phi-range map (mean omega where usable, 0 elsewhere).
    labels : ndarray of shape (ny, nx)
        Workspace labels of the map (0: unusable); see :func:`samm.workspaces.label`.
    workspaces : Workspaces
        One entry per workspace, largest first.
    """

    mechanism: Any
    settings: WorkspaceSettings
    map: ManipulabilityMap
    labels: np.ndarray
    workspaces: Workspaces

    def to_dict(self) -> dict[str, object]:
        """JSON-ready summary: design, map settings and the workspaces (angles in degrees)."""
        m = self.map
        return {
            "design": self.mechanism.to_table(),
            "map": {
                "step": m.step,
                "nx": int(m.xs.size),
                "ny": int(m.ys.size),
                "origin": list(m.origin),
                "phi_min": tidy_degrees(float(m.phis[0])),
                "phi_max": tidy_degrees(float(m.phis[-1])),
                "phi_samples": int(m.phis.size),
                "threshold": m.threshold,
                "usable_points": int(np.count_nonzero(m.values)),
            },
            "workspaces": self.workspaces.rows(),
        }

    def pose_inside_largest(self) -> np.ndarray | None:
        """A pose inside the largest workspace: its inscribed disc's centre, mid phi range."""
        if len(self.workspaces) == 0:
            return None
        phis = self.map.phis
        return np.array([self.workspaces.inscribed_x[0], self.workspaces.inscribed_y[0],
                         0.5 * (phis[0] + phis[-1])])


def evaluate(mech, settings: WorkspaceSettings | None = None, *,
             step: float | None = None) -> Evaluation:
    """Map one design over its handle grid and characterize its workspaces.

    Parameters
    ----------
    mech : Mechanism
        The design: a registered mechanism class's instance (:mod:`samm.mechanisms`).
    settings : WorkspaceSettings, optional
        Orientation range and threshold; the thesis's by default.
    step : float, optional
        Handle grid step; ``settings.h_step`` by default.

    Returns
    -------
    Evaluation
    """
    settings = WorkspaceSettings() if settings is None else settings
    step = settings.h_step if step is None else step
    m = phi_range_map(mech, step=step, phi_min=settings.phi_min, phi_max=settings.phi_max,
                      phi_step=settings.phi_step, threshold=settings.threshold)
    labels, signs = label(m.values)
    ws = characterize(m.values, labels, signs, step=m.step, origin=m.origin)
    return Evaluation(mech, settings, m, labels, ws)
