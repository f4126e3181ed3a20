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
    unit : str or None
        The study's length unit (``evaluate(study)`` sets it), for the figures, the tables
        and the display; None where it was not given (labels then say no unit).
    """

    mechanism: Any
    settings: WorkspaceSettings
    map: ManipulabilityMap
    labels: np.ndarray
    workspaces: Workspaces
    layer_characteristics: dict = field(default_factory=dict)
    unit: str | None = None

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

    # -- notebooks ---------------------------------------------------------------------------
    def plot(self, ax=None, *, unit: str | None = None):
        """The phi-range map, the workspaces outlined and the device drawn in the largest
        (:func:`samm.plotting.plot_evaluation`), labelled in ``unit`` (default :attr:`unit`).

        Returns
        -------
        matplotlib.axes.Axes
        """
        from .._display import plot_evaluation_axes

        return plot_evaluation_axes(self, ax, unit=unit)

    def _repr_html_(self) -> str:
        """A notebook's display: the map's settings, the workspaces' main characteristics (in
        :attr:`unit`, to significant digits) and the map drawn."""
        from .._display import evaluation_html

        return evaluation_html(self)

    def __repr__(self) -> str:
        n = len(self.workspaces)
        return (f"Evaluation({type(self.mechanism).__name__}, {n} workspace"
                f"{'s' if n != 1 else ''}, {self.map.xs.size} x {self.map.ys.size} points at"
                f" step {self.map.step:g}{' ' + self.unit if self.unit else ''})")


def evaluate(mech, settings: WorkspaceSettings | None = None, *,
             step: float | None = None, unit: str | None = None) -> Evaluation:
    """Map one design over its handle grid and characterize its workspaces.

    Parameters
    ----------
    mech : Mechanism or Study
        The design: a registered mechanism class's instance (:mod:`samm.mechanisms`), or a
        :class:`~samm.study.Study`, whose mechanism, workspace settings and unit are used
        (``settings`` and ``unit`` then default to the study's).
    settings : WorkspaceSettings, optional
        Orientation range and threshold; the thesis's by default.
    step : float, optional
        Handle grid step; ``settings.h_step`` by default.
    unit : str, optional
        The study's length unit, kept as :attr:`Evaluation.unit` for the figures and the
        display (one of ``in``, ``mm``, ``cm``, ``m``).

    Returns
    -------
    Evaluation

    Raises
    ------
    ConfigError
        If the map would need more memory than :func:`samm._checks.memory_limit` allows
        (naming ``workspace.h_step``, or ``step`` when given), before anything is allocated.
    """
    from ..study.model import Study

    if isinstance(mech, Study):
        settings = mech.workspace if settings is None else settings
        unit = mech.unit if unit is None else unit
        mech = mech.mechanism
    if unit is not None:
        from .._units import check_unit

        check_unit("unit", unit)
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
    return Evaluation(mech, settings, m, labels, ws, extra, unit)
