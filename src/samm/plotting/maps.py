"""Map and workspace figures of one design, and the outline geometry they draw.

- :func:`plot_evaluation` -- the phi-range map, workspaces outlined, the device in the largest;
- :func:`plot_fixed_phi_map` -- a fixed-phi map as the thesis's Figures 2-5/2-7 (or an extra
  layer of it);
- :func:`fixed_phi_figure` -- the report's fixed-phi map of one design, its chosen workspace
  outlined;
- :func:`plot_aspects` -- a design's aspects projected on (x, y) and (x, phi);
- :func:`cell_outline`, :func:`merged_outline` -- the boundary segments of masked grid cells.
"""

from __future__ import annotations

import math
import os

import numpy as np

from .._units import force_unit, format_quantity, power_unit
from ..maps.layers import ALL_LAYERS as LAYERS
from ._common import OKABE_ITO, _figure, _free_corner, save_figure
from .device import _any_pose, draw_device

__all__ = ["cell_outline", "fixed_phi_figure", "merged_outline", "plot_aspects",
           "plot_evaluation", "plot_fixed_phi_map"]

C = OKABE_ITO


def _cells(fmap, mask):
    """Physical coordinates of the masked cells' centres."""
    iy, ix = np.nonzero(mask)
    return np.column_stack([fmap.xs[ix], fmap.ys[iy]])


def _box(mask, pad: int = 1):
    iy, ix = np.nonzero(mask)
    ny, nx = mask.shape
    return (slice(max(iy.min() - pad, 0), min(iy.max() + pad + 1, ny)),
            slice(max(ix.min() - pad, 0), min(ix.max() + pad + 1, nx)))


def cell_outline(mask, xs, ys, step: float):
    """Segments of the boundary of the masked cells (squares of side ``step`` on the grid).

    Returns
    -------
    ndarray of shape (k, 2, 2)
        Segments ``[[x0, y0], [x1, y1]]``, for a :class:`matplotlib.collections.LineCollection`.
    """
    m = np.pad(np.asarray(mask, dtype=bool), 1)
    h = step / 2
    x_edges = np.concatenate([[xs[0] - step], xs, [xs[-1] + step]])
    y_edges = np.concatenate([[ys[0] - step], ys, [ys[-1] + step]])
    iy, ix = np.nonzero(m[:, 1:] != m[:, :-1])  # between columns ix and ix + 1
    x = x_edges[ix] + h
    y = y_edges[iy]
    vertical = np.stack([np.column_stack([x, y - h]), np.column_stack([x, y + h])], axis=1)
    iy, ix = np.nonzero(m[1:, :] != m[:-1, :])  # between rows iy and iy + 1
    x = x_edges[ix]
    y = y_edges[iy] + h
    horizontal = np.stack([np.column_stack([x - h, y]), np.column_stack([x + h, y])], axis=1)
    return np.concatenate([vertical, horizontal])


def _cells_patch(fmap, mask, **kw):
    """One patch covering the masked cells (a square of side ``step`` per point)."""
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path as MplPath

    h = fmap.step / 2
    c = _cells(fmap, mask)
    corners = np.array([[-h, -h], [h, -h], [h, h], [-h, h], [-h, -h]])
    verts = (c[:, None, :] + corners[None, :, :]).reshape(-1, 2)
    codes = np.tile([MplPath.MOVETO, MplPath.LINETO, MplPath.LINETO, MplPath.LINETO,
                     MplPath.CLOSEPOLY], len(c)).astype(MplPath.code_type)
    return PathPatch(MplPath(verts, codes), **kw)


def _runs(major, minor):
    """Runs of consecutive ``minor`` indices at one ``major`` index, from pairs sorted by
    (major, minor): (major, first minor, last minor) of each run."""
    if not len(major):
        return major, minor, minor
    brk = np.flatnonzero((np.diff(major) != 0) | (np.diff(minor) != 1)) + 1
    first = np.concatenate([[0], brk])
    last = np.concatenate([brk - 1, [len(major) - 1]])
    return major[first], minor[first], minor[last]


def merged_outline(mask, xs, ys, step: float):
    """The segments of :func:`cell_outline`, each straight run of them joined into one.

    The same lines, far fewer of them: a workspace's outline is a few dozen segments rather
    than hundreds, cheap to draw and to write as SVG.

    Returns
    -------
    ndarray of shape (k, 2, 2)
    """
    m = np.pad(np.asarray(mask, dtype=bool), 1)
    h = step / 2
    x_edges = np.concatenate([[xs[0] - step], xs, [xs[-1] + step]])
    y_edges = np.concatenate([[ys[0] - step], ys, [ys[-1] + step]])
    ix, iy = np.nonzero((m[:, 1:] != m[:, :-1]).T)  # by column, then row
    ix, iy0, iy1 = _runs(ix, iy)
    x = x_edges[ix] + h
    vertical = np.stack([np.column_stack([x, y_edges[iy0] - h]),
                         np.column_stack([x, y_edges[iy1] + h])], axis=1)
    iy, ix = np.nonzero(m[1:, :] != m[:-1, :])  # by row, then column
    iy, ix0, ix1 = _runs(iy, ix)
    y = y_edges[iy] + h
    horizontal = np.stack([np.column_stack([x_edges[ix0] - h, y]),
                           np.column_stack([x_edges[ix1] + h, y])], axis=1)
    return np.concatenate([vertical, horizontal])


def _outline(ax, mask, xs, ys, step, *, merged: bool = True, colors="black", linewidths=1.0,
             zorder: float = 2):
    """Outline the masked cells: one path of :func:`merged_outline`'s segments (added without
    updating the data limits, which the caller sets), or, ``merged=False``, a
    :class:`~matplotlib.collections.LineCollection` of :func:`cell_outline`'s. Returns the
    artist added."""
    if not merged:
        from matplotlib.collections import LineCollection

        return ax.add_collection(LineCollection(cell_outline(mask, xs, ys, step),
                                                capstyle="projecting", colors=colors,
                                                linewidths=linewidths, zorder=zorder))
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path as MplPath

    seg = merged_outline(mask, xs, ys, step)
    codes = np.tile([MplPath.MOVETO, MplPath.LINETO], len(seg)).astype(MplPath.code_type)
    return ax.add_artist(PathPatch(MplPath(seg.reshape(-1, 2), codes), fill=False,
                                   edgecolor=colors, linewidth=linewidths,
                                   capstyle="projecting", zorder=zorder))


def _zoom(ax, fmap, mask, extra_points, *, margin=0.08):
    """Limit the axes to the masked cells and the extra points (bases, device), with a margin."""
    iy, ix = np.nonzero(mask)
    pts = [np.asarray(p, dtype=float).reshape(-1, 2) for p in extra_points]
    if ix.size:
        pts.append(np.column_stack([fmap.xs[ix], fmap.ys[iy]]))
    allp = np.vstack(pts)
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    pad = margin * max(float((hi - lo).max()), 4 * fmap.step) + fmap.step
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)


def _outline_workspaces(ax, ev, *, max_outlines=12):
    xs, ys = ev.map.xs, ev.map.ys
    for i in range(min(len(ev.workspaces), max_outlines)):
        mask = (ev.labels == ev.workspaces.label[i]).astype(float)
        ax.contour(xs, ys, mask, levels=[0.5], colors=["black" if i == 0 else "#555555"],
                   linewidths=[1.8 if i == 0 else 0.8])


def _paren(unit: str | None) -> str:
    """`` (unit)`` for a label, or nothing where the unit is not known."""
    return f" ({unit})" if unit else ""


def plot_evaluation(ev, path: str | os.PathLike | None = None, *, unit: str | None = None,
                    ax=None, counterexample: dict | None = None):
    """The phi-range map of one design, workspaces outlined, device drawn in the largest one.

    Parameters
    ----------
    ev : Evaluation
        From :func:`samm.analysis.evaluation.evaluate`.
    path : path-like, optional
        Where to save (PNG, SVG, PDF… from the suffix).
    unit : str, optional
        The study's length unit, for the labels (det J's unit follows from the mechanism's
        ``det_j_length_power``). Default: the evaluation's own (``ev.unit``, set when it was
        evaluated from a study); labels without a unit where neither says one.
    ax : matplotlib.axes.Axes, optional
        Draw on these axes (their figure takes the colour bar) instead of a new figure.
    counterexample : dict, optional
        A certificate's counterexample pose (``{"x": .., "y": .., "phi": degrees}``,
        :func:`samm.certify.certify_workspace`): marked ×, with a legend entry.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn on (``ax``'s when given).
    """
    unit = unit or getattr(ev, "unit", None)
    if ax is None:
        fig = _figure()
        ax = fig.add_subplot()
    else:
        fig = ax.figure
    values = np.where(ev.map.values == 0, np.nan, ev.map.values)
    vmax = float(np.nanmax(np.abs(values))) if np.any(np.isfinite(values)) else 1.0
    im = ax.imshow(values, origin="lower", extent=ev.map.extent, cmap="RdBu", vmin=-vmax,
                   vmax=vmax, interpolation="nearest")
    over = " over the φ range" if ev.mechanism.has_orientation else ""
    unit_j = power_unit(unit, ev.mechanism.det_j_length_power) if unit else ""
    fig.colorbar(im, ax=ax, label=f"mean ω{over}{_paren(unit_j)}", shrink=0.85)
    _outline_workspaces(ax, ev)
    pose = ev.pose_inside_largest()
    title = "no usable workspace"
    drawing = ev.mechanism.drawing(pose if pose is not None else _any_pose(ev.mechanism))
    draw_device(ax, drawing)
    _zoom(ax, ev.map, ev.map.values != 0,
          [drawing.bases, drawing.handle, *drawing.links, drawing.body])
    if pose is not None:
        w = ev.workspaces
        circle_r = float(w.inscribed_radius[0])
        t = np.linspace(0, 2 * math.pi, 200)
        ax.plot(pose[0] + circle_r * np.cos(t), pose[1] + circle_r * np.sin(t), "--",
                color="#e69f00", lw=1.2, label="largest inscribed disc")
        area = format_quantity(float(w.area[0]), power_unit(unit, 2) if unit else "")
        title = (f"{len(w)} workspace{'s' if len(w) != 1 else ''}; largest: "
                 f"λ={int(w.area_points[0])} pts ({area}), "
                 f"ζ={format_quantity(float(w.compactness[0]), digits=3)}")
    if counterexample is not None:
        label = ", ".join(f"{'φ' if k == 'phi' else k} = {v:.4g}{'°' if k == 'phi' else ''}"
                          for k, v in counterexample.items())
        ax.plot(counterexample["x"], counterexample["y"], "X", ms=11, mfc="#D55E00",
                mec="black", mew=0.8, ls="", zorder=6, label=f"counterexample: {label}")
    ax.set_title(title, fontsize=10)
    ax.set_xlabel(f"x{_paren(unit)}")
    ax.set_ylabel(f"y{_paren(unit)}")
    ax.set_aspect("equal")
    ax.legend(loc="upper right", fontsize=8, framealpha=0.9)
    if path is not None:
        save_figure(fig, path)
    return fig


def plot_fixed_phi_map(fmap, mech, path: str | os.PathLike | None = None, *,
                       unit: str | None = None, layer: str | None = None):
    """A fixed-phi map as the thesis's Figures 2-5/2-7: contours of det J, the singular curve
    (det J = 0) and the unreachable region; or, with ``layer``, that extra layer's values
    (with the same singular curve and unreachable region).

    Parameters
    ----------
    fmap : ManipulabilityMap
        From :func:`samm.maps.fixed_phi_map`.
    mech : Mechanism
        The design (its bases are drawn).
    path : path-like, optional
    unit : str, optional
        The study's length unit, for the labels (det J's follows from the mechanism); labels
        without a unit when not given.
    layer : str, optional
        An extra layer of ``fmap`` (:attr:`samm.maps.ManipulabilityMap.layers`) to draw
        instead of det J.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if layer is not None and layer not in fmap.layers:
        raise ValueError(f"layer: {layer!r} is not a layer of this map (it has:"
                         f" {', '.join(fmap.layers) or 'none'})")
    unit_j = power_unit(unit, mech.det_j_length_power) if unit else ""
    fig = _figure()
    ax = fig.add_subplot()
    v = fmap.values
    finite = np.isfinite(v)
    vmax = float(np.nanmax(np.abs(v))) if finite.any() else 1.0
    unreachable = np.where(finite, np.nan, 1.0)
    ax.imshow(unreachable, origin="lower", extent=fmap.extent, cmap="Greys", vmin=0, vmax=2.5,
              interpolation="nearest")
    if finite.any() and layer is not None:
        lv = fmap.layers[layer]
        lo, hi = float(np.nanmin(lv)), float(np.nanmax(lv))
        cs = ax.contourf(fmap.xs, fmap.ys, lv, levels=np.linspace(lo, hi if hi > lo else lo + 1,
                                                                  21), cmap="viridis")
        lu = (force_unit(unit or "", LAYERS[layer].dimension, LAYERS[layer].force)
              if unit or not LAYERS[layer].dimension else "")
        fig.colorbar(cs, ax=ax, label=LAYERS[layer].label + (f" ({lu})" if lu else ""),
                     shrink=0.85)
    elif finite.any():
        cs = ax.contourf(fmap.xs, fmap.ys, v, levels=np.linspace(-vmax, vmax, 21), cmap="RdBu")
        fig.colorbar(cs, ax=ax, label=f"ω{_paren(unit_j)}", shrink=0.85)
        ax.contour(fmap.xs, fmap.ys, v, levels=np.linspace(-vmax, vmax, 11), colors="k",
                   linewidths=0.3)
    if finite.any() and np.nanmin(v) < 0 < np.nanmax(v):
        ax.contour(fmap.xs, fmap.ys, v, levels=[0.0], colors="black", linewidths=2.0)
    bases = mech.drawing(_any_pose(mech)).bases
    _zoom(ax, fmap, finite, [bases])
    ax.plot(bases[:, 0], bases[:, 1], "^", color="black", ms=9, markerfacecolor="white",
            markeredgewidth=1.5)
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    ax.legend(handles=[Line2D([], [], color="black", lw=2, label="singular curve (ω = 0)"),
                       Patch(color="#b0b0b0", label="unreachable"),
                       Line2D([], [], ls="", marker="^", color="black", markerfacecolor="white",
                              label="base joints")], loc="upper right", fontsize=8)
    what = "ω" if layer is None else layer
    ax.set_title(f"{what} at φ = {math.degrees(float(fmap.phis[0])):g}°"
                 if mech.has_orientation else what, fontsize=10)
    ax.set_xlabel(f"x{_paren(unit)}")
    ax.set_ylabel(f"y{_paren(unit)}")
    ax.set_aspect("equal")
    if path is not None:
        save_figure(fig, path)
    return fig


def plot_aspects(asp, path: str | os.PathLike | None = None, *, unit: str | None = None,
                 max_aspects: int = 8, cusp=None):
    """Draw the aspects of one design (:func:`samm.analysis.aspects.aspects`): each aspect's cells
    projected on the handle plane (x, y) and on (x, phi), largest first, with the confirmed
    non-singular assembly-mode change of ``cusp`` (a :class:`samm.analysis.cusps.CuspCheck`) when
    one was found. Returns the figure (saved to ``path`` when given)."""
    fig = _figure(11.0, 5.0)
    ax_xy, ax_xp = fig.subplots(1, 2)
    rows = asp.rows()
    colors = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown",
              "tab:pink", "tab:olive")
    kk, iy, ix = np.nonzero(asp.labels)
    lab = asp.labels[kk, iy, ix]
    for n, r in enumerate(rows[:max_aspects]):
        sel = lab == r["label"]
        c = colors[n % len(colors)]
        name = f"aspect {r['label']} (ω {'+' if r['sign'] > 0 else '−'}, {r['cells']} cells)"
        xy = np.unique(np.stack([ix[sel], iy[sel]], axis=-1), axis=0)
        ax_xy.scatter(asp.xs[xy[:, 0]], asp.ys[xy[:, 1]], s=6, color=c, alpha=0.35,
                      label=name, linewidths=0)
        xp = np.unique(np.stack([ix[sel], kk[sel]], axis=-1), axis=0)
        ax_xp.scatter(asp.xs[xp[:, 0]], np.degrees(asp.phis[xp[:, 1]]), s=6, color=c,
                      alpha=0.35, linewidths=0)
    if cusp is not None and cusp.path is not None:
        p = cusp.path
        ax_xy.plot(p[:, 0], p[:, 1], "k-", lw=1.2, label="non-singular assembly-mode change")
        ax_xy.plot(cusp.poses[:, 0], cusp.poses[:, 1], "k*", ms=10)
        if p.shape[1] > 2:
            ax_xp.plot(p[:, 0], np.degrees(np.angle(np.exp(1j * p[:, 2]))), "k.", ms=2)
    ax_xy.set_xlabel(f"x{_paren(unit)}")
    ax_xy.set_ylabel(f"y{_paren(unit)}")
    ax_xy.set_aspect("equal", adjustable="datalim")
    ax_xy.set_title("aspects projected on the handle plane")
    ax_xy.legend(loc="upper right", fontsize=7)
    ax_xp.set_xlabel(f"x{_paren(unit)}")
    ax_xp.set_ylabel("φ (°)")
    ax_xp.set_title("projected on (x, φ)")
    if path is not None:
        save_figure(fig, path)
    return fig


def fixed_phi_figure(mech, phi: float, step: float, *, unit: str | None = None, title: str = "",
                     workspace=None):
    """det J of ``mech`` at plate angle ``phi`` (radians) over its handle grid at ``step``.

    Drawn by :func:`plot_fixed_phi_map` (the style of ``samm map``). With
    ``workspace = (ev, j)`` (the design's evaluation and the index of its chosen workspace)
    that workspace, usable over the whole orientation range, is outlined. ``unit``: the
    study's length unit (default: that of the workspace's evaluation, if any).
    """
    from ..maps import fixed_phi_map

    if unit is None and workspace is not None:
        unit = getattr(workspace[0], "unit", None)

    fmap = fixed_phi_map(mech, phi, step=step)
    fig = plot_fixed_phi_map(fmap, mech, unit=unit)
    ax = fig.axes[0]
    old = ax.get_legend()
    handles = list(old.legend_handles)
    labels = [t.get_text() for t in old.get_texts()]
    old.remove()
    if workspace is not None:
        from matplotlib.lines import Line2D

        ev, j = workspace
        mask = ev.labels == ev.workspaces.label[j]
        _outline(ax, mask, ev.map.xs, ev.map.ys, ev.map.step, colors=C["orange"],
                 linewidths=1.8, zorder=5, merged=False)
        chosen = "chosen workspace" + (" (whole φ range)" if mech.has_orientation else "")
        handles.append(Line2D([], [], color=C["orange"], lw=1.8, label=chosen))
        labels.append(chosen)
    # the legend in the corner that hides no base joint (each weighs as 50 cells) and least
    # of the map (plot_fixed_phi_map puts it upper right, where a base joint can be)
    bases = mech.drawing(_any_pose(mech)).bases
    reach = _cells(fmap, np.isfinite(fmap.values))
    ax.legend(handles=handles, labels=labels, fontsize=8,
              loc=_free_corner(ax, [reach, *([bases] * 50)], size=(0.5, 0.3)))
    if title:
        at = f" at φ = {math.degrees(phi):.4g}°" if mech.has_orientation else ""
        ax.set_title(f"{title}: det J{at}", fontsize=10)
    return fig
