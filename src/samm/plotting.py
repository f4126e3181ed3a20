"""Figures of one design: its phi-range map with workspaces and device, and fixed-phi maps.

matplotlib is imported here only (never by ``import samm``); figures are built with
:class:`matplotlib.figure.Figure`, so no GUI backend is touched. Colour maps are colour-blind
safe (cividis for magnitudes, RdBu for signed values).
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from ._units import DEFAULT_UNIT, force_unit, power_unit
from .io.atomic import atomic_write
from .maps.layers import ALL_LAYERS as LAYERS

__all__ = ["draw_device", "plot_aspects", "plot_evaluation", "plot_fixed_phi_map", "save_figure"]

_UNIT = DEFAULT_UNIT  # the thesis's inches; the command line and the explorer pass the study's


def _figure(width=6.4, height=5.6):
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height), layout="constrained")


def save_figure(fig, path: str | os.PathLike, *, dpi: int = 150) -> Path:
    """Save ``fig`` atomically (a temporary file renamed into place); format from the suffix."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fmt = path.suffix[1:].lower() or None
    return atomic_write(path, lambda f: fig.savefig(f, format=fmt, dpi=dpi))


def draw_device(ax, drawing, *, color="black") -> None:
    """Draw bases (triangles), links, the moving body and the handle on ``ax``."""
    for link in drawing.links:
        ax.plot(link[:, 0], link[:, 1], "-", color=color, lw=2.0, solid_capstyle="round")
    if len(drawing.body):
        body = np.vstack([drawing.body, drawing.body[:1]])
        ax.fill(body[:, 0], body[:, 1], facecolor="#dddddd", edgecolor=color, lw=1.5, alpha=0.9)
        ax.plot(drawing.body[:, 0], drawing.body[:, 1], "o", color=color, ms=4)
    ax.plot(drawing.bases[:, 0], drawing.bases[:, 1], "^", color=color, ms=9,
            markerfacecolor="white", markeredgewidth=1.5, label="base joints")
    ax.plot(*drawing.handle, "*", color="#e69f00", ms=13, markeredgecolor=color, label="handle")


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


def plot_evaluation(ev, path: str | os.PathLike | None = None, *, unit: str = _UNIT):
    """The phi-range map of one design, workspaces outlined, device drawn in the largest one.

    Parameters
    ----------
    ev : Evaluation
        From :func:`samm.analysis.evaluation.evaluate`.
    path : path-like, optional
        Where to save (PNG, SVG, PDF… from the suffix).
    unit : str
        The study's length unit, for the labels (det J's unit follows from the mechanism's
        ``det_j_length_power``).

    Returns
    -------
    matplotlib.figure.Figure
    """
    unit_j = power_unit(unit, ev.mechanism.det_j_length_power)
    fig = _figure()
    ax = fig.add_subplot()
    values = np.where(ev.map.values == 0, np.nan, ev.map.values)
    vmax = float(np.nanmax(np.abs(values))) if np.any(np.isfinite(values)) else 1.0
    im = ax.imshow(values, origin="lower", extent=ev.map.extent, cmap="RdBu", vmin=-vmax,
                   vmax=vmax, interpolation="nearest")
    over = " over the φ range" if ev.mechanism.has_orientation else ""
    fig.colorbar(im, ax=ax, label=f"mean det J{over} ({unit_j})", shrink=0.85)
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
        title = (f"{len(w)} workspace{'s' if len(w) != 1 else ''}; largest: "
                 f"λ={int(w.area_points[0])} pts ({float(w.area[0]):.3g} {power_unit(unit, 2)}), "
                 f"ζ={float(w.compactness[0]):.3g}")
    ax.set_title(title, fontsize=10)
    ax.set_xlabel(f"x ({unit})")
    ax.set_ylabel(f"y ({unit})")
    ax.set_aspect("equal")
    ax.legend(loc="upper right", fontsize=8, framealpha=0.9)
    if path is not None:
        save_figure(fig, path)
    return fig


def _any_pose(mech):
    cx, cy = mech.grid_center()
    return np.array([cx + 0.25 * mech.grid_half_width(), cy + 0.25 * mech.grid_half_width(), 0.0])


def plot_fixed_phi_map(fmap, mech, path: str | os.PathLike | None = None, *,
                       unit: str = _UNIT, layer: str | None = None):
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
    unit : str
        The study's length unit, for the labels (det J's follows from the mechanism).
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
    unit_j = power_unit(unit, mech.det_j_length_power)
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
        lu = force_unit(unit, LAYERS[layer].dimension, LAYERS[layer].force)
        fig.colorbar(cs, ax=ax, label=LAYERS[layer].label + (f" ({lu})" if lu else ""),
                     shrink=0.85)
    elif finite.any():
        cs = ax.contourf(fmap.xs, fmap.ys, v, levels=np.linspace(-vmax, vmax, 21), cmap="RdBu")
        fig.colorbar(cs, ax=ax, label=f"det J ({unit_j})", shrink=0.85)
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

    ax.legend(handles=[Line2D([], [], color="black", lw=2, label="singular curve (det J = 0)"),
                       Patch(color="#b0b0b0", label="unreachable"),
                       Line2D([], [], ls="", marker="^", color="black", markerfacecolor="white",
                              label="base joints")], loc="upper right", fontsize=8)
    what = "det J" if layer is None else layer
    ax.set_title(f"{what} at φ = {math.degrees(float(fmap.phis[0])):g}°"
                 if mech.has_orientation else what, fontsize=10)
    ax.set_xlabel(f"x ({unit})")
    ax.set_ylabel(f"y ({unit})")
    ax.set_aspect("equal")
    if path is not None:
        save_figure(fig, path)
    return fig


def plot_aspects(asp, path: str | os.PathLike | None = None, *, unit: str = _UNIT,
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
        name = f"aspect {r['label']} (det J {'+' if r['sign'] > 0 else '−'}, {r['cells']} cells)"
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
    ax_xy.set_xlabel(f"x ({unit})")
    ax_xy.set_ylabel(f"y ({unit})")
    ax_xy.set_aspect("equal", adjustable="datalim")
    ax_xy.set_title("aspects projected on the handle plane")
    ax_xy.legend(loc="upper right", fontsize=7)
    ax_xp.set_xlabel(f"x ({unit})")
    ax_xp.set_ylabel("φ (°)")
    ax_xp.set_title("projected on (x, φ)")
    if path is not None:
        save_figure(fig, path)
    return fig
