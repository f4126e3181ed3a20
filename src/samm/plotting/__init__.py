"""Figures of one design: its maps, its workspaces, the device at a pose, its force capability.

matplotlib is imported inside the functions only (never by ``import samm``); figures are built
with :class:`matplotlib.figure.Figure`, so no GUI backend is touched. Colour maps are colour-blind
safe (cividis for magnitudes, RdBu for signed values), the lines Okabe and Ito's palette.

- :mod:`~samm.plotting.device` -- the linkage drawn at a pose (:func:`draw_device`);
- :mod:`~samm.plotting.maps` -- the phi-range map with the workspaces outlined
  (:func:`plot_evaluation`), fixed-phi maps (:func:`plot_fixed_phi_map`,
  :func:`fixed_phi_figure`), the aspects (:func:`plot_aspects`) and the outline geometry
  (:func:`cell_outline`, :func:`merged_outline`);
- :mod:`~samm.plotting.force` -- the isotropic force over a workspace and the force polygon
  (:func:`force_figure`, :func:`force_polygon_at`);
- :mod:`~samm.plotting.design` -- the report's figure of one design (:func:`design_figure`,
  drawn on a reusable :class:`DesignCanvas`);
- :mod:`~samm.plotting.spatial` -- a spatial design's map sliced at stated z
  (:func:`plot_slices`), a 3-D view of one of its workspaces (:func:`plot_workspace_3d`) and
  a Delta drawn in 3-D at a handle position (:func:`draw_delta_3d`).

The run-level figures (the selection's funnel, Pareto fronts, rankings, a search's
convergence) are the report's (:mod:`samm.report.figures`).
"""

from __future__ import annotations

from ._common import OKABE_ITO, save_figure
from .design import DesignCanvas, design_figure, surface_faces
from .device import draw_device
from .force import ForcePolygon, force_figure, force_point, force_polygon_at, inscribed_radius
from .maps import (
    cell_outline,
    fixed_phi_figure,
    merged_outline,
    plot_aspects,
    plot_evaluation,
    plot_fixed_phi_map,
)
from .spatial import draw_delta_3d, plot_slices, plot_workspace_3d

__all__ = ["OKABE_ITO", "DesignCanvas", "ForcePolygon", "cell_outline", "design_figure",
           "draw_delta_3d", "draw_device", "fixed_phi_figure", "force_figure", "force_point",
           "force_polygon_at", "inscribed_radius", "merged_outline", "plot_aspects",
           "plot_evaluation", "plot_fixed_phi_map", "plot_slices", "plot_workspace_3d",
           "save_figure", "surface_faces"]
