"""One design's force capability: its isotropic force over a workspace and its force polygon
(the handle forces the actuators render within their limits) with the inscribed circle."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._units import NO_UNIT
from ..workspaces.characteristics import Units
from ._common import OKABE_ITO, _figure, _limits
from .maps import _box, _outline

__all__ = ["ForcePolygon", "force_figure", "force_point", "force_polygon_at",
           "inscribed_radius"]

C = OKABE_ITO


@dataclass(frozen=True)
class ForcePolygon:
    """The zero-moment force polygon of one design at its best point.

    Attributes
    ----------
    pose : ndarray of shape (3,) or (2,)
        (x, y, phi) of the point (:data:`samm.report._format.FORCE_POINT`), phi in radians;
        (x, y) for a mechanism whose pose has no orientation (the planar arms).
    vertices : ndarray of shape (k, 2)
        The polygon's vertices (N), counter-clockwise, as
        :func:`samm.mechanisms.statics.force_polygon` gives them; empty where the statics
        fail (a singular pose).
    radius : float
        The isotropic force (N): the radius of the largest disc about 0 inside the polygon,
        measured on the polygon itself (:func:`inscribed_radius`); NaN without a polygon.
    moment : bool
        Whether the mechanism's handle wrench has a moment (the polygon is its zero-moment
        section).
    """

    pose: np.ndarray
    vertices: np.ndarray
    radius: float
    moment: bool


def inscribed_radius(vertices) -> float:
    """The radius of the largest disc about the origin inside the convex polygon ``vertices``
    (counter-clockwise, the origin inside): the least distance from 0 to an edge's line."""
    v = np.asarray(vertices, dtype=np.float64)
    if len(v) < 3:
        return math.nan
    a, b = v, np.roll(v, -1, axis=0)
    edge = b - a
    cross = a[:, 0] * edge[:, 1] - a[:, 1] * edge[:, 0]  # |a x edge| = distance * |edge|
    length = np.hypot(edge[:, 0], edge[:, 1])
    keep = length > 0
    return float(np.min(np.abs(cross[keep]) / length[keep]))


def force_point(ev, j: int) -> np.ndarray:
    """The pose :func:`force_polygon_at` uses in workspace ``j``: the location of largest
    |det J| (mean over phi), at mid orientation range (``FORCE_POINT``); (x, y) only for a
    mechanism whose pose has no orientation."""
    m = ev.map
    mask = ev.labels == ev.workspaces.label[j]
    mag = np.where(mask, np.abs(m.values), -np.inf)
    k = int(np.argmax(mag))
    iy, ix = divmod(k, mag.shape[1])
    if not ev.mechanism.has_orientation:
        return np.array([m.xs[ix], m.ys[iy]])
    return np.array([m.xs[ix], m.ys[iy], 0.5 * (m.phis[0] + m.phis[-1])])


def force_polygon_at(ev, j: int, limit=1.0) -> ForcePolygon:
    """The force polygon of ``ev.mechanism`` at :func:`force_point` of workspace ``j``, for
    the actuator limits ``limit`` (as :func:`samm.mechanisms.statics.force_polygon` takes
    them: :func:`samm.study.actuator_bounds` of the study)."""
    from ..errors import SammError
    from ..mechanisms import statics

    mech = ev.mechanism
    pose = force_point(ev, j)
    try:
        verts = statics.force_polygon(mech, pose, limit)
    except (SammError, ValueError, np.linalg.LinAlgError):
        verts = np.zeros((0, 2))
    return ForcePolygon(pose, verts, inscribed_radius(verts), len(mech.wrench) >= 3)


def force_figure(ev, j: int, limit=1.0, *, units: Units | None = None, title: str = ""):
    """Two panels of one design's force capability in workspace ``j``.

    (a) the isotropic force (N) over the workspace, its minimum over the φ range (the map's
    ``force`` layer: ``ev`` must come from a study with it), the point of (b) marked +;
    (b) the force polygon there (:func:`force_polygon_at`: the handle forces the actuators
    render within their limits, with zero moment for a mechanism with one), its vertices
    marked, and the inscribed isotropic-force circle dashed.
    """
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle, Polygon
    from matplotlib.ticker import MaxNLocator

    m, ws, mech = ev.map, ev.workspaces, ev.mechanism
    if units is None:  # the evaluation's unit (a study's); a bare mechanism's has none
        units = Units(getattr(ev, "unit", None) or NO_UNIT, ev.mechanism.det_j_length_power)
    unit = units.length
    mask = ev.labels == ws.label[j]
    poly = force_polygon_at(ev, j, limit)
    fig = _figure(9.6, 4.4, constrained=False)
    if title:
        fig.suptitle(title, fontsize=11, fontweight="bold", x=0.01, y=0.975, ha="left")
    gs = fig.add_gridspec(1, 2, left=0.07, right=0.98, bottom=0.2, top=0.86, wspace=0.35,
                          width_ratios=(1.15, 1.0))
    axa, axb = fig.add_subplot(gs[0, 0]), fig.add_subplot(gs[0, 1])

    # (a) the isotropic force over the workspace, min over phi
    box = _box(mask, pad=3)
    force = np.where(mask, m.layer("force"), np.nan)[box]
    xs, ys = m.xs[box[1]], m.ys[box[0]]
    h = m.step / 2
    finite = force[np.isfinite(force)]
    lo, hi = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    im = axa.imshow(force, origin="lower", extent=(xs[0] - h, xs[-1] + h, ys[0] - h, ys[-1] + h),
                    cmap="cividis", vmin=lo, vmax=hi, interpolation="nearest")
    cb = fig.colorbar(im, ax=axa, shrink=0.9, pad=0.02)
    cb.set_label("isotropic force (N)" + (", min over the φ range"
                                          if len(m.phis) > 1 and mech.has_orientation else ""))
    cb.locator = MaxNLocator(4)
    _outline(axa, mask[box], xs, ys, m.step, colors="black", linewidths=1.2)
    axa.plot(poly.pose[0], poly.pose[1], "P", ms=9, mfc="white", mec="black", mew=0.8)
    axa.set_aspect("equal")
    axa.locator_params(nbins=4)
    axa.grid(False)
    axa.set_xlabel(f"x ({unit})")
    axa.set_ylabel(f"y ({unit})")
    worst = f"{lo:.3g}" if finite.size else "–"
    axa.set_title(f"(a) isotropic force: at least {worst} N")

    # (b) the force polygon at the point, with the isotropic-force circle
    where = mech.pose_label(poly.pose)
    if len(poly.vertices) >= 3:
        v = poly.vertices
        axb.add_patch(Polygon(v, closed=True, facecolor=C["sky"], alpha=0.35,
                              edgecolor=C["blue"], lw=1.4, zorder=2, label="force polygon"))
        axb.plot(v[:, 0], v[:, 1], "o", ms=4, color=C["blue"], zorder=3)
        r = poly.radius
        axb.add_patch(Circle((0.0, 0.0), r, fill=False, ls="--", lw=1.3, ec=C["orange"],
                             zorder=4))
        axb.plot([0.0], [0.0], "+", color="black", ms=8, zorder=5)
        _limits(axb, [v, [[-r, -r], [r, r]]], margin=0.06)
        axb.legend(handles=[
            Line2D([], [], color=C["blue"], lw=1.4, marker="o", ms=4,
                   label="force polygon" + (" (zero moment)" if poly.moment else "")),
            Line2D([], [], ls="--", color=C["orange"], label=f"isotropic force {r:.3g} N"),
        ], loc="upper center", bbox_to_anchor=(0.5, -0.15), ncols=2, frameon=False,
            fontsize=7)
        axb.set_title(f"(b) force polygon at {where}")
    else:
        axb.text(0.5, 0.5, "singular pose: no force polygon", transform=axb.transAxes,
                 ha="center", va="center", color="#777777")
        axb.set_title(f"(b) at {where}")
    axb.set_aspect("equal")
    axb.locator_params(nbins=5)
    axb.set_xlabel("fx (N)")
    axb.set_ylabel("fy (N)")
    return fig
