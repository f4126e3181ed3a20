"""Evaluate one design: its phi-range map, split into workspaces, each characterized.

Examples
--------
>>> from samm.study import load_study
>>> study = load_study(preset="serial2r-demo", overrides=["workspace.h_step=0.3"])
>>> ev = evaluate(study.mechanism, study.workspace)
>>> len(ev.workspaces) >= 1, int(ev.workspaces.area_points[0]) > 0
(True, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._units import tidy_degrees
from ..maps import ManipulabilityMap, check_map_size, check_step, phi_count
from ..maps.layers import haptic_layer_names, kernel_layer_names
from ..workspaces import Workspaces
from ..workspaces.characteristics import layer_columns
from ..workspaces.settings import WorkspaceSettings

__all__ = ["Evaluation", "evaluate"]


@dataclass(frozen=True, eq=False)
class Evaluation:
    """One design's map and workspaces.

    Attributes
    ----------
    mechanism : Mechanism
    settings : WorkspaceSettings
    map : ManipulabilityMap
        The phi-range map (mean omega where usable, 0 elsewhere), with the extra layers of
        ``settings.layers``.
    labels : ndarray of shape (ny, nx)
        Workspace labels of the map (0: unusable); see :func:`samm.workspaces.label`.
    workspaces : Workspaces
        One entry per workspace, largest first.
    layer_characteristics : dict of str to ndarray
        Each extra layer summarized over each workspace, in the order of ``workspaces``
        (:func:`samm.workspaces.layers.characterize_layers`); empty without extra layers.
    """

    mechanism: Any
    settings: WorkspaceSettings
    map: ManipulabilityMap
    labels: np.ndarray
    workspaces: Workspaces
    layer_characteristics: dict = field(default_factory=dict)

    def workspace_rows(self) -> list[dict[str, int | float]]:
        """One dict per workspace: its characteristics, then its per-layer ones."""
        rows = self.workspaces.rows()
        for name, column in self.layer_characteristics.items():
            for row, value in zip(rows, column.tolist(), strict=True):
                row[name] = value
        return rows

    def to_dict(self) -> dict[str, object]:
        """JSON-ready summary: design, map settings and the workspaces (angles in degrees)."""
        m = self.map
        out = {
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
            "workspaces": self.workspace_rows(),
        }
        if m.layers:
            out["map"]["layers"] = list(m.layers)
        return out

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

    Raises
    ------
    ConfigError
        If the map would need more memory than :func:`samm._checks.memory_limit` allows
        (naming ``workspace.h_step``, or ``step`` when given), before anything is allocated.
    """
    # the kernels (and Numba) are imported by the first evaluation, not with this module: an
    # Evaluation read back from a run (samm.analysis.stored) needs none of them
    from ..maps import phi_range_map
    from ..workspaces import characterize, label
    from ..workspaces.layers import characterize_layers

    if not (hasattr(mech, "grid_half_width") and hasattr(mech, "kernel_id")):
        raise TypeError("evaluate needs a mechanism's geometry (e.g. samm.mechanisms.rpr3.Rpr3,"
                        f" or a study's .mechanism), got {type(mech).__name__}")
    if settings is not None and not isinstance(settings, WorkspaceSettings):
        raise TypeError("settings must be a WorkspaceSettings (a study's .workspace) or None,"
                        f" got {type(settings).__name__}")
    settings = WorkspaceSettings() if settings is None else settings
    key = "workspace.h_step" if step is None else "step"
    step = settings.h_step if step is None else step
    layers = kernel_layer_names(settings.layers)  # the haptic ones have their own pass
    haptic = haptic_layer_names(settings.layers)
    check_step(key, step)
    check_map_size(mech.grid_half_width(), step,
                   phi_count(settings.phi_min, settings.phi_max, settings.phi_step),
                   len(layers), key=key, phi_key="workspace.phi_step",
                   phi_value=math.degrees(settings.phi_step))
    m = phi_range_map(mech, step=step, phi_min=settings.phi_min, phi_max=settings.phi_max,
                      phi_step=settings.phi_step, threshold=settings.threshold, layers=layers,
                      layer_options=settings.layer_options() if layers else None)
    labels, signs = label(m.values)
    ws = characterize(m.values, labels, signs, step=m.step, origin=m.origin)
    extra = characterize_layers(m.layers, labels, ws, step=m.step) if layers else {}
    if haptic:  # issue 28: their own pass over the usable locations (method.md §2.12)
        from ..workspaces.haptic import characterize_haptic

        extra.update(characterize_haptic(mech, settings, m, labels, ws))
        extra = {c: extra[c] for c in layer_columns(settings.layers)}
    return Evaluation(mech, settings, m, labels, ws, extra)
