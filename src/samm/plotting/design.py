"""One design's figure: its workspace as a heat map and a 3-D surface of |det J|, and the device
at a pose inside the workspace with the largest inscribed disc (the thesis's Tables 4-4, 4-8)."""

from __future__ import annotations

import numpy as np

from .._units import NO_UNIT, format_quantity
from ..workspaces.characteristics import Units
from ._common import OKABE_ITO, _figure, _free_corner, _limits
from .device import _draw_bases, draw_device
from .maps import _box, _cells, _cells_patch, _outline

__all__ = ["DesignCanvas", "design_figure", "surface_faces"]

C = OKABE_ITO
_MAX_SURFACE_FACETS = 40  # per side of the 3-D surface (the heat map beside it has every cell)


def surface_faces(X, Y, Z) -> tuple[np.ndarray, np.ndarray]:
    """The faces of a surface over a grid whose ``Z`` is NaN outside a region, as one regular
    ndarray: (faces (n, 4, 3), mean z of each face's finite corners).

    A grid cell with its 4 corners finite is a quad; one with 3 a triangle, its missing corner
    replaced by the corner before it (a zero-length edge: drawn the same); fewer: no face --
    as ``plot_surface(rstride=1, cstride=1)`` draws it. matplotlib itself pads ragged faces
    with uninitialised memory (``np.empty``) and projects those vertices too, which can overflow
    (``RuntimeWarning: overflow encountered in dot``, depending on what the memory held).
    """
    P = np.stack([np.asarray(X, dtype=np.float64), np.asarray(Y, dtype=np.float64),
                  np.asarray(Z, dtype=np.float64)], axis=-1)
    # corners in matplotlib's perimeter order: (i, j), (i, j+1), (i+1, j+1), (i+1, j)
    quads = np.stack([P[:-1, :-1], P[:-1, 1:], P[1:, 1:], P[1:, :-1]], axis=-2)
    quads = quads.reshape(-1, 4, 3)
    finite = np.all(np.isfinite(quads), axis=-1)  # (cells, 4)
    keep = finite.sum(axis=1) >= 3
    quads, finite = quads[keep], finite[keep]
    for k in range(4):  # a missing corner takes the one before it (finite: at most one missing)
        bad = ~finite[:, k]
        quads[bad, k] = quads[bad, k - 1]
    z = np.where(finite, quads[..., 2], 0.0)
    return quads, z.sum(axis=1) / finite.sum(axis=1)


def _plot_surface(ax, X, Y, Z, *, cmap: str, vmin: float, vmax: float):
    """``ax.plot_surface(X, Y, Z, rstride=1, cstride=1, linewidth=0)`` for a Z that is NaN
    outside a region, from :func:`surface_faces` (regular faces only)."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    faces, avg_z = surface_faces(X, Y, Z)
    coll = Poly3DCollection(faces, cmap=cmap, linewidth=0, antialiased=False)
    coll.set_array(avg_z)
    coll.set_clim(vmin, vmax)
    ax.add_collection3d(coll, autolim=False)
    if len(faces):
        ax.auto_scale_xyz(faces[..., 0], faces[..., 1], faces[..., 2], had_data=False)
    return coll


class DesignCanvas:
    """The figure and axes of :func:`design_figure`, made once and refilled for each design.

    Making a figure's four axes (and their ticks, at its first draw) costs about a third of
    drawing one design figure. A process that draws several keeps one canvas: :meth:`clear`
    removes every artist a design added and resets the data limits, so that a design's figure
    is the same, byte for byte, whatever the canvas held before (tested). The colour bar is
    made once, on a placeholder image, and then always updated to the design's heat map, the
    same way for the first design as for the others. Not for concurrent use (one canvas per
    thread or process); the figure returned is this canvas's, valid until the next design.
    """

    def __init__(self):
        fig = _figure(13.6, 4.9, constrained=False)
        gs = fig.add_gridspec(1, 3, left=0.045, right=0.985, bottom=0.11, top=0.86,
                              wspace=0.3)
        self.fig = fig
        self.axa = fig.add_subplot(gs[0, 0])
        self.axb = fig.add_subplot(gs[0, 1], projection="3d", computed_zorder=False)
        self.axc = fig.add_subplot(gs[0, 2])
        placeholder = self.axa.imshow(np.zeros((1, 1)), cmap="cividis")
        self.colorbar = fig.colorbar(placeholder, ax=self.axa, shrink=0.9, pad=0.02)
        self.clear()

    def clear(self) -> None:
        """Remove what a design drew; reset the data limits and autoscaling."""
        for ax in (self.axa, self.axb, self.axc):
            if ax.get_legend() is not None:
                ax.get_legend().remove()
            for group in (ax.images, ax.lines, ax.collections, ax.patches, ax.texts,
                          ax.artists):
                for a in list(group):
                    a.remove()
            ax.relim()
            ax.set_autoscale_on(True)


def design_figure(ev, j: int, *, units: Units | None = None, title: str = "",
                  scale: tuple[float, float] | None = None, canvas: DesignCanvas | None = None,
                  counterexample: dict | None = None):
    """Three panels of one design's workspace ``j`` (an index into ``ev.workspaces``).

    (a) the workspace in the plane, its manipulability |det J| as a heat map (the design's
    other workspaces outlined in grey); (b) the same as a 3-D surface; (c) the device (base
    joints, links or legs and plate, handle) at the centre of the workspace's largest inscribed
    disc and mid orientation range, the workspace shaded and outlined, the disc dashed.

    Parameters
    ----------
    ev : Evaluation
        The design re-mapped (:func:`samm.analysis.evaluation.evaluate`).
    j : int
        Which workspace of ``ev.workspaces``.
    units : Units, optional
        The study's units (default: the evaluation's unit, set when it was evaluated
        from a study, else inches; det J's dimension is the mechanism's).
    title : str
        The figure's title.
    scale : (float, float), optional
        The colour scale's |det J| range (one scale across several designs); default this
        workspace's own range.
    canvas : DesignCanvas, optional
        Draw on this canvas (cleared first) rather than on a new one: its figure is returned.
    counterexample : dict, optional
        A certificate's counterexample pose (``{"x": .., "y": .., "phi": degrees}``, as
        :func:`samm.certify.certify_workspace` gives it): marked × on (a), with a legend.
    """
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle, Patch
    from matplotlib.ticker import MaxNLocator

    m, ws, mech = ev.map, ev.workspaces, ev.mechanism
    if units is None:  # the evaluation's unit (a study's); a bare mechanism's has none
        units = Units(getattr(ev, "unit", None) or NO_UNIT, mech.det_j_length_power)
    unit, unit_j = units.length, units.det_j
    mask = ev.labels == ws.label[j]
    values = m.values
    if canvas is None:
        canvas = DesignCanvas()
    else:
        canvas.clear()
    fig, axa, axb, axc = canvas.fig, canvas.axa, canvas.axb, canvas.axc
    fig.suptitle(title, fontsize=11, fontweight="bold", x=0.01, y=0.975, ha="left")
    pose = np.array([ws.inscribed_x[j], ws.inscribed_y[j], 0.5 * (m.phis[0] + m.phis[-1])]
                    if mech.has_orientation else [ws.inscribed_x[j], ws.inscribed_y[j]])
    drawing = mech.drawing(pose)
    over = ", mean over the φ range" if mech.has_orientation else ""
    bases = drawing.bases

    # (a) heat map of |det J| over the workspace, in the plane
    box = _box(mask, pad=3)
    mag = np.where(mask, np.abs(values), np.nan)[box]
    xs, ys = m.xs[box[1]], m.ys[box[0]]
    h = m.step / 2
    finite = mag[np.isfinite(mag)]
    lo, hi = (float(finite.min()), float(finite.max())) if scale is None else scale
    im = axa.imshow(mag, origin="lower", extent=(xs[0] - h, xs[-1] + h, ys[0] - h, ys[-1] + h),
                    cmap="cividis", vmin=lo, vmax=hi, interpolation="nearest")
    cb = canvas.colorbar
    cb.update_normal(im)
    cb.set_label(f"|ω| ({unit_j}){over}"
                 + ("" if scale is None else "; one scale for every kept design"))
    cb.locator = MaxNLocator(4)
    others = (values != 0)[box] & ~mask[box]
    if others.any():
        _outline(axa, others, xs, ys, m.step, colors="#999999", linewidths=0.7)
    _outline(axa, mask[box], xs, ys, m.step, colors="black", linewidths=1.2)
    k = np.nanargmax(mag)
    axa.plot(xs[k % mag.shape[1]], ys[k // mag.shape[1]], "P", ms=9, mfc="white", mec="black",
             mew=0.8)
    if counterexample is not None:
        label = ", ".join(f"{'φ' if k == 'phi' else k} = {v:.4g}{'°' if k == 'phi' else ''}"
                          for k, v in counterexample.items())
        axa.plot(counterexample["x"], counterexample["y"], "X", ms=10, mfc="#D55E00",
                 mec="black", mew=0.8, ls="", label=f"counterexample: {label}")
        axa.legend(loc="upper center", bbox_to_anchor=(0.5, -0.3), fontsize=7,
                   frameon=False)
    axa.set_aspect("equal")
    axa.locator_params(nbins=4)
    axa.set_anchor("N")
    axa.set_xlabel(f"x ({unit})")
    axa.set_ylabel(f"y ({unit})")
    axa.grid(False)
    axa.set_title(f"(a) workspace in the plane: {format_quantity(float(ws.area[j]), units.area)}")

    # (b) 3-D surface
    X, Y = np.meshgrid(xs, ys)
    stride = max(1, -(-max(mag.shape) // _MAX_SURFACE_FACETS))  # facets: each is an artist
    sub = (slice(None, None, stride), slice(None, None, stride))
    surf = _plot_surface(axb, X[sub], Y[sub], mag[sub], cmap="cividis", vmin=lo, vmax=hi)
    surf.set_rasterized(True)
    pad = 0.05 * (hi - lo) if hi > lo else 0.05 * max(hi, 1e-9)
    axb.set_zlim(lo - pad, hi + pad)
    axb.view_init(elev=30, azim=-60)
    dx, dy = float(np.ptp(xs)) + m.step, float(np.ptp(ys)) + m.step
    axb.set_box_aspect((dx, dy, 0.55 * max(dx, dy)), zoom=0.95)
    for axis in (axb.xaxis, axb.yaxis, axb.zaxis):
        axis.set_major_locator(MaxNLocator(3))
    axb.set_xlabel(f"x ({unit})", labelpad=-4)
    axb.set_ylabel(f"y ({unit})", labelpad=-4)
    axb.set_zlabel(f"|ω| ({unit_j})", labelpad=-4)
    axb.tick_params(labelsize=7, pad=-1)
    axb.set_title(f"(b) |ω|: mean {format_quantity(float(ws.mean[j]), digits=3)}, "
                  f"std {format_quantity(float(ws.std[j]), unit_j, digits=2)}")
    axb.title.set_y(1.0)  # mplot3d lowers a 3-D title to 0.92; at the top, as (a) and (c)'s
    axb.set_anchor("N")

    # (c) the device
    _limits(axc, [_cells(m, mask), bases, *drawing.links, drawing.body], margin=0.08)
    axc.add_artist(_cells_patch(m, mask, facecolor=C["sky"], alpha=0.4, edgecolor="none",
                               zorder=1))
    _outline(axc, mask, m.xs, m.ys, m.step, colors=C["blue"], linewidths=1.2, zorder=2)
    r = float(ws.inscribed_radius[j])
    axc.add_patch(Circle((pose[0], pose[1]), r, fill=False, ls="--", lw=1.3, ec=C["orange"],
                         zorder=4))
    draw_device(axc, drawing)
    _draw_bases(axc, drawing, bases)
    axc.legend(handles=[
        Patch(facecolor=C["sky"], alpha=0.5, edgecolor=C["blue"], label="workspace"),
        Line2D([], [], ls="--", color=C["orange"],
               label=f"inscribed disc, r = {format_quantity(r, unit, digits=3)}"),
        Line2D([], [], color="black", lw=2, label=drawing.label),
        Line2D([], [], ls="", marker="*", color=C["orange"], markeredgecolor="black", ms=10,
               label="handle"),
    ], loc=_free_corner(axc, [_cells(m, mask), bases, drawing.body], drawing.links),
        fontsize=7)
    axc.set_aspect("equal")
    axc.locator_params(nbins=5)
    axc.set_anchor("N")
    axc.grid(False)
    axc.set_xlabel(f"x ({unit})")
    axc.set_ylabel(f"y ({unit})")
    axc.set_title(f"(c) device at {mech.pose_label(pose)}")
    return fig
