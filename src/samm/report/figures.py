"""The report's figures, as the thesis's results chapter draws them.

Every function returns a :class:`matplotlib.figure.Figure` built without pyplot (no global
state, no GUI backend); :func:`style` is the report's look (Okabe–Ito colours, cividis for
magnitudes, RdBu for signed values, light grids), applied with :func:`matplotlib.rc_context`
while a figure is built and saved. Lengths and characteristics are labelled in the run's units
(:class:`samm.workspaces.characteristics.Units`: the study's length unit, det J's dimension).

- :func:`counts_figure` — candidates left at each stage, this run beside the thesis's
  (Table 4-3);
- :func:`pareto_figure` — each objective against area: all candidates, the Pareto set and the
  reduced set (Figure 4-1);
- :func:`ranking_figure` — the trade-off score of each kept design, split into its ratios to
  the best (Tables 4-7, 4-9);
- :func:`design_figure` — one design: its workspace in the plane, its manipulability as a heat
  map and a 3-D surface (Table 4-4) and the device at a pose inside the workspace with the
  largest inscribed disc (Table 4-8);
- :func:`fixed_phi_figure` — det J of one design at one plate angle (Figures 2-5, 2-7), drawn by
  :func:`samm.plotting.plot_fixed_phi_map`;
- :func:`force_figure` — for a study with the ``force`` layer, one design's isotropic force over
  its workspace (min over φ) and its force polygon at the best point, with the inscribed
  isotropic-force circle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..workspaces.characteristics import Units
from ._format import FORCE_POINT, OKABE_ITO, fmt

__all__ = ["FORCE_POINT", "DesignCanvas", "ForcePolygon", "counts_figure", "design_figure",
           "fixed_phi_figure", "force_figure", "force_point", "force_polygon_at",
           "inscribed_radius", "merged_outline", "pareto_figure", "ranking_figure", "style",
           "surface_faces"]

C = OKABE_ITO
CANDIDATE_GREY = "#c8c8c8"
PARETO_COLOR = C["blue"]
SMART_COLOR = C["vermillion"]
THESIS_COLOR = C["orange"]
OBJECTIVE_COLORS = [C["blue"], C["orange"], C["green"], C["purple"], C["sky"], C["yellow"],
                    C["vermillion"], C["black"]]
_MAX_VECTOR_POINTS = 2_000  # a candidate cloud of more points is rasterized in SVG
_MAX_SURFACE_FACETS = 40  # per side of the 3-D surface (the heat map beside it has every cell)


def style():
    """A context manager applying the report's matplotlib style (restored on exit)."""
    import matplotlib as mpl
    from cycler import cycler

    return mpl.rc_context({
        "font.size": 9.0,
        "axes.titlesize": 10.0,
        "axes.titleweight": "bold",
        # titles at the axes' top (no tick labels there): matplotlib's search for a free place
        # measures every tick label at each draw
        "axes.titley": 1.0,
        "axes.labelsize": 9.0,
        "axes.spines.top": False,
        "axes.spines.right": False,
        "axes.grid": True,
        "grid.color": "#e6e6e6",
        "grid.linewidth": 0.6,
        "axes.axisbelow": True,
        "axes.prop_cycle": cycler(color=OBJECTIVE_COLORS),
        "legend.fontsize": 8.0,
        "legend.framealpha": 0.92,
        "legend.edgecolor": "#cccccc",
        "image.cmap": "cividis",
        "svg.fonttype": "path",  # self-contained SVG: no font needed to view it
        "svg.hashsalt": "samm-report",  # the same figure gives the same file
        "savefig.facecolor": "white",
        "figure.facecolor": "white",
    })


def _figure(width: float, height: float, *, constrained: bool = True):
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height), layout="constrained" if constrained else None)


def _margins(fig, left: float, right: float, bottom: float, top: float, **kw) -> None:
    """Fixed margins in inches (no layout engine: a figure laid out once, by hand, is cheap)."""
    w, h = fig.get_size_inches()
    fig.subplots_adjust(left=left / w, right=1 - right / w, bottom=bottom / h, top=1 - top / h,
                        **kw)


# ----------------------------------------------------------------------------------------------
# Counts
# ----------------------------------------------------------------------------------------------
def counts_figure(stages, ours: dict, thesis: dict | None = None,
                  thesis_label: str = "thesis (Harris 2010), as published"):
    """Horizontal bars (log scale): how many are left at each stage, ours and a reference's.

    Parameters
    ----------
    stages : sequence of (key, label)
    ours, thesis : dict of key to int
        This run's counts and, when the study declares a reference, the reference's.
    thesis_label : str
        The reference's legend entry.
    """
    fig = _figure(6.4, 0.42 * len(stages) + 1.1, constrained=False)
    _margins(fig, 1.55, 0.15, 0.5, 0.3)
    ax = fig.add_subplot()
    y = np.arange(len(stages))[::-1].astype(float)
    height = 0.38 if thesis else 0.6
    vals = [max(int(ours.get(k, 0)), 0) for k, _ in stages]
    series = [("this run", vals, PARETO_COLOR, +height / 2 if thesis else 0.0)]
    if thesis:
        series.append((thesis_label, [thesis.get(k, 0) for k, _ in stages], THESIS_COLOR,
                       -height / 2))
    top = max([1, *vals, *(thesis.get(k, 0) for k, _ in stages)] if thesis else [1, *vals])
    for label, v, color, dy in series:
        bars = ax.barh(y + dy, [max(x, 0.8) - 0.8 for x in v], height=height * 0.95,
                       color=color, label=label, left=0.8)
        for b, x in zip(bars, v, strict=True):
            ax.text(max(x, 0.8) * 1.08, b.get_y() + b.get_height() / 2, f"{x:,}", va="center",
                    ha="left", fontsize=8)
    ax.set_xscale("log")
    from matplotlib.ticker import FuncFormatter, NullLocator

    ax.xaxis.set_minor_locator(NullLocator())
    ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:,.0f}" if v >= 1 else f"{v:g}"))
    ax.set_xlim(0.8, top * 12)
    ax.set_yticks(y, [label for _, label in stages])
    ax.grid(axis="y", visible=False)
    ax.set_xlabel("how many are left (log scale)")
    ax.set_title("From designs to a handful: the selection stages")
    ax.legend(loc="lower right")
    return fig


def search_figure(search):
    """The hypervolume of a search's front after each generation (summary.json's ``search``,
    a :class:`samm.io.summary.SearchSummary`), with the grid baseline's when there is one."""
    from ..optimizers import strategy_name

    hv = np.asarray(search.hypervolume, dtype=float)
    x = (np.arange(hv.size) + 1) * int(search.population)
    fig = _figure(6.4, 3.0)
    ax = fig.add_subplot()
    ax.plot(x, hv, marker="o", ms=3, color=PARETO_COLOR,
            label=f"{strategy_name(search.strategy)} front")
    b = search.baseline
    if b:
        ax.axhline(b.hypervolume, color=THESIS_COLOR, ls="--", label="grid baseline's front")
    ax.set_xlabel("evaluations")
    ax.set_ylabel("hypervolume (normalized)")
    ax.set_title("Search convergence: hypervolume of the front")
    ax.legend(loc="lower right")
    return fig


# ----------------------------------------------------------------------------------------------
# Pareto plots
# ----------------------------------------------------------------------------------------------
def pareto_figure(candidates: dict, pareto: dict, smart: dict, objectives, *,
                  units: Units | None = None, threshold: dict | None = None, smart_labels=None):
    """Each objective against area (or against the first objective when area is not one).

    Parameters
    ----------
    candidates, pareto, smart : dict of str to ndarray
        Columns of the three tables (values at the sweep step).
    objectives : list of (name, direction)
    units : Units, optional
        For the axis labels (inches and a det J of length by default).
    threshold : dict, optional
        ``{"min": ..., "max": ...}`` on the x characteristic: drawn as dashed lines.
    smart_labels : sequence of str, optional
        A label for each row of ``smart`` (its rank), written beside its point.
    """
    units = Units() if units is None else units
    names = [n for n, _ in objectives]
    x_name = "area" if "area" in names else names[0]
    directions = dict(objectives)
    others = [n for n in names if n != x_name] or [x_name]
    n = len(others)
    fig = _figure(min(4.1 * n, 13.5), 4.3, constrained=False)
    _margins(fig, 0.65, 0.15, 0.55, 0.6, wspace=0.3)
    axes = [fig.add_subplot(1, n, i + 1) for i in range(n)]
    big = len(candidates.get(x_name, ())) > _MAX_VECTOR_POINTS
    for ax, y_name in zip(axes, others, strict=True):
        if x_name in candidates and y_name in candidates and len(candidates[x_name]):
            ax.scatter(candidates[x_name], candidates[y_name], s=5, color=CANDIDATE_GREY,
                       linewidths=0, label=f"all candidates ({len(candidates[x_name]):,})",
                       rasterized=big, zorder=1)
        if len(pareto.get(x_name, ())):
            ax.scatter(pareto[x_name], pareto[y_name], s=22, facecolors="none",
                       edgecolors=PARETO_COLOR, linewidths=1.0, marker="o",
                       label=f"Pareto-optimal ({len(pareto[x_name]):,})", zorder=2)
        if len(smart.get(x_name, ())):
            ax.scatter(smart[x_name], smart[y_name], s=46, color=SMART_COLOR, marker="D",
                       edgecolors="black", linewidths=0.6,
                       label=f"reduced set ({len(smart[x_name]):,})", zorder=3)
            if smart_labels is not None:
                ax.autoscale_view()
                place_labels(ax, smart[x_name], smart[y_name], smart_labels, fontsize=7,
                             color="#333333", zorder=4)
        if threshold:
            _threshold_lines(ax, threshold)
        if not len(candidates.get(x_name, ())):
            ax.text(0.5, 0.5, "no candidate workspace", transform=ax.transAxes, ha="center",
                    va="center", color="#777777")
        ax.set_xlabel(units.label(x_name, directions.get(x_name)))
        ax.set_ylabel(units.label(y_name, directions.get(y_name)))
        short = y_name if y_name != x_name else "objectives"
        ax.set_title(f"{short} vs {x_name}")
    handles, labels = axes[0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="upper center", ncols=len(handles), frameon=False,
                   bbox_to_anchor=(0.5, 1.0))
    return fig


_LABEL_OFFSETS = ((4, 3), (4, -10), (-1, 3), (-1, -10), (4, 11), (-1, 11), (4, -18),
                  (-1, -18), (12, -4), (-9, -4), (4, 19), (-1, 19))  # points, from the point


def place_labels(ax, xs, ys, texts, *, fontsize: float = 7, **kw) -> list:
    """Annotate points with short labels that overlap neither one another nor the points.

    Each label takes the first of a few positions around its point (right above, right
    below, left above, ...) whose box (estimated from the font size and the text's length)
    meets no label already placed and no other point; where none is free, the position that
    overlaps least. The axes' limits must be set. Returns the annotations.
    """
    fig = ax.figure
    to_pt = 72.0 / fig.dpi
    pts = ax.transData.transform(np.column_stack([np.asarray(xs, dtype=float),
                                                  np.asarray(ys, dtype=float)])) * to_pt
    mark = 5.0  # half a marker (the reduced set's diamonds), points
    boxes: list[tuple[float, float, float, float]] = [
        (px - mark, py - mark, px + mark, py + mark) for px, py in pts]
    own = list(range(len(pts)))

    def overlap(b, skip):
        total = 0.0
        for k, c in enumerate(boxes):
            if k == skip:
                continue
            w = min(b[2], c[2]) - max(b[0], c[0])
            h = min(b[3], c[3]) - max(b[1], c[1])
            if w > 0 and h > 0:
                total += w * h
        return total

    out = []
    for i, ((px, py), text) in enumerate(zip(pts, texts, strict=True)):
        w, h = 0.75 * fontsize * len(str(text)), 1.15 * fontsize  # a little over the glyphs
        best, best_cost = None, math.inf
        for dx, dy in _LABEL_OFFSETS:
            x0 = px + dx if dx >= 0 else px + dx - w
            b = (x0, py + dy, x0 + w, py + dy + h)
            cost = overlap(b, own[i])
            if cost < best_cost:
                best, best_cost = (x0 - px, dy, b), cost
            if cost == 0:
                break
        dx, dy, b = best
        boxes.append(b)
        out.append(ax.annotate(str(text), (xs[i], ys[i]), xytext=(dx, dy),
                               textcoords="offset points", fontsize=fontsize, ha="left",
                               va="bottom", **kw))
    return out


def _threshold_lines(ax, threshold: dict) -> None:
    """Dashed lines at the threshold's bounds inside the data's range; a note for the others."""
    ax.autoscale_view()
    x0, x1 = ax.get_xlim()
    for side, word in (("min", "≥"), ("max", "≤")):
        v = threshold.get(side)
        if v is None:
            continue
        if x0 <= v <= x1:
            ax.axvline(v, color="#555555", ls="--", lw=0.9, zorder=1.5)
            ax.annotate("threshold", (v, 1.0), xycoords=("data", "axes fraction"),
                        xytext=(3, -10), textcoords="offset points", fontsize=7, color="#555555")
        else:
            ax.text(0.99 if v > x1 else 0.01, 0.98, f"threshold {word} {fmt(v)}: off the axis",
                    transform=ax.transAxes, ha="right" if v > x1 else "left", va="top",
                    fontsize=7, color="#555555")
    ax.set_xlim(x0, x1)


# ----------------------------------------------------------------------------------------------
# Ranking
# ----------------------------------------------------------------------------------------------
def ranking_figure(smart: dict, rows, objectives, weights: dict | None = None):
    """The trade-off score of each kept design as stacked bars of its weighted ratios.

    Parameters
    ----------
    smart : dict of str to ndarray
        The ranked table (``ratio_<objective>``, ``score``, ``rank``, ``design_id``).
    rows : sequence of int
        Its rows to draw (in rank order), those with a score.
    objectives : list of (name, direction)
    weights : dict, optional
    """
    weights = weights or {}
    rows = list(rows)
    fig = _figure(6.8, 0.32 * len(rows) + 1.6, constrained=False)
    _margins(fig, 1.45, 0.15, 1.05, 0.3)
    ax = fig.add_subplot()
    y = np.arange(len(rows))[::-1].astype(float)
    parts = np.array([[weights.get(n, 1.0) * float(smart[f"ratio_{n}"][r]) for n, _ in objectives]
                      for r in rows]).reshape(len(rows), len(objectives))
    score = np.array([float(smart["score"][r]) for r in rows])
    total = parts.sum(axis=1)
    scale = np.divide(score, total, out=np.zeros_like(score), where=total > 0)
    left = np.zeros(len(rows))
    for k, (name, direction) in enumerate(objectives):
        w = parts[:, k] * scale
        word = "value/best" if direction == "max" else "best/value"
        wt = weights.get(name, 1.0)
        label = f"{name} ({word}{'' if wt == 1.0 else f', weight {wt:g}'})"
        ax.barh(y, w, left=left, height=0.7, color=OBJECTIVE_COLORS[k % len(OBJECTIVE_COLORS)],
                label=label, edgecolor="white", linewidth=0.5)
        left += w
    for yy, s in zip(y, score, strict=True):
        ax.text(s + 0.01, yy, f"{s:.3f}", va="center", fontsize=8)
    ax.set_yticks(y, [f"#{int(smart['rank'][r])}  design {int(smart['design_id'][r])}"
                      for r in rows])
    ax.set_xlim(0, 1.12)
    ax.grid(axis="y", visible=False)
    ax.set_xlabel("trade-off score (weighted sum of ratios to the best ÷ the largest sum)")
    ax.set_title("Trade-off score and what it is made of")
    fig.legend(loc="lower center", ncols=2, frameon=False, bbox_to_anchor=(0.5, 0.0))
    return fig


# ----------------------------------------------------------------------------------------------
# One design
# ----------------------------------------------------------------------------------------------
def _base_labels(drawing, n: int) -> list[str]:
    if len(drawing.base_labels) == n:
        return list(drawing.base_labels)
    return [f"B{i + 1}" for i in range(n)]


def _draw_bases(ax, drawing, bases, *, labels=True) -> None:
    ax.plot(bases[:, 0], bases[:, 1], "^", color="black", ms=9, markerfacecolor="white",
            markeredgewidth=1.5, zorder=6, label="base joints")
    if not labels:
        return
    names = _base_labels(drawing, len(bases))
    groups: dict[tuple, list[str]] = {}  # bases at one place share a label ("P = Q")
    for (bx, by), name in zip(bases, names, strict=True):
        groups.setdefault((round(float(bx), 9), round(float(by), 9)), []).append(name)
    for (bx, by), group in groups.items():
        ax.annotate(" = ".join(group), (bx, by), xytext=(0, -15), textcoords="offset points",
                    ha="center", fontsize=9, fontweight="bold", zorder=7)


def _limits(ax, points, *, margin: float, square: bool = True) -> None:
    pts = np.vstack([np.asarray(p, dtype=float).reshape(-1, 2) for p in points])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    span = float((hi - lo).max())
    pad = margin * max(span, 1e-9) + margin
    if square:
        c = 0.5 * (lo + hi)
        half = 0.5 * span + pad
        ax.set_xlim(c[0] - half, c[0] + half)
        ax.set_ylim(c[1] - half, c[1] + half)
    else:
        ax.set_xlim(lo[0] - pad, hi[0] + pad)
        ax.set_ylim(lo[1] - pad, hi[1] + pad)


def _free_corner(ax, points, segments=(), *, size=(0.42, 0.3)) -> str:
    """The corner of ``ax`` (limits set) whose box of ``size`` (axes fraction) holds fewest
    of ``points`` and of points along ``segments`` (pairs of points): where a legend hides
    least (``loc="best"`` costs a search at every draw).
    """
    pts = np.vstack([np.asarray(p, dtype=float).reshape(-1, 2) for p in points])
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    if segments:
        t = np.linspace(0.0, 1.0, 25)[:, None]
        pts = np.vstack([pts, *(a + t * (b - a) for a, b in
                                (np.asarray(s, dtype=float) for s in segments))])
    u = (pts[:, 0] - x0) / (x1 - x0)
    v = (pts[:, 1] - y0) / (y1 - y0)
    w, h = size
    corners = {"upper left": (u < w) & (v > 1 - h), "upper right": (u > 1 - w) & (v > 1 - h),
               "lower left": (u < w) & (v < h), "lower right": (u > 1 - w) & (v < h)}
    return min(corners, key=lambda k: int(corners[k].sum()))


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
             zorder: float = 2) -> None:
    """Outline the masked cells: one path of :func:`merged_outline`'s segments (added without
    updating the data limits, which the caller sets), or, ``merged=False``, a
    :class:`~matplotlib.collections.LineCollection` of :func:`cell_outline`'s."""
    if not merged:
        from matplotlib.collections import LineCollection

        ax.add_collection(LineCollection(cell_outline(mask, xs, ys, step),
                                         capstyle="projecting", colors=colors,
                                         linewidths=linewidths, zorder=zorder))
        return
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path as MplPath

    seg = merged_outline(mask, xs, ys, step)
    codes = np.tile([MplPath.MOVETO, MplPath.LINETO], len(seg)).astype(MplPath.code_type)
    ax.add_artist(PathPatch(MplPath(seg.reshape(-1, 2), codes), fill=False, edgecolor=colors,
                            linewidth=linewidths, capstyle="projecting", zorder=zorder))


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
                  scale: tuple[float, float] | None = None, canvas: DesignCanvas | None = None):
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
        The study's units (inches by default; det J's dimension is the mechanism's).
    title : str
        The figure's title.
    scale : (float, float), optional
        The colour scale's |det J| range (one scale across several designs); default this
        workspace's own range.
    canvas : DesignCanvas, optional
        Draw on this canvas (cleared first) rather than on a new one: its figure is returned.
    """
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle, Patch
    from matplotlib.ticker import MaxNLocator

    from ..plotting import draw_device

    m, ws, mech = ev.map, ev.workspaces, ev.mechanism
    units = Units(det_j_length_power=mech.det_j_length_power) if units is None else units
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
    cb.set_label(f"|det J| ({unit_j}){over}"
                 + ("" if scale is None else "; one scale for every kept design"))
    cb.locator = MaxNLocator(4)
    others = (values != 0)[box] & ~mask[box]
    if others.any():
        _outline(axa, others, xs, ys, m.step, colors="#999999", linewidths=0.7)
    _outline(axa, mask[box], xs, ys, m.step, colors="black", linewidths=1.2)
    k = np.nanargmax(mag)
    axa.plot(xs[k % mag.shape[1]], ys[k // mag.shape[1]], "P", ms=9, mfc="white", mec="black",
             mew=0.8)
    axa.set_aspect("equal")
    axa.locator_params(nbins=4)
    axa.set_anchor("N")
    axa.set_xlabel(f"x ({unit})")
    axa.set_ylabel(f"y ({unit})")
    axa.grid(False)
    axa.set_title(f"(a) workspace in the plane: {ws.area[j]:.4g} {units.area}")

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
    axb.set_zlabel(f"|det J| ({unit_j})", labelpad=-4)
    axb.tick_params(labelsize=7, pad=-1)
    axb.set_title(f"(b) |det J|: mean {ws.mean[j]:.3g}, std {ws.std[j]:.2g} {unit_j}")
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
        Line2D([], [], ls="--", color=C["orange"], label=f"inscribed disc, r = {r:.3g} {unit}"),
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


# ----------------------------------------------------------------------------------------------
# Fixed-phi map
# ----------------------------------------------------------------------------------------------
def fixed_phi_figure(mech, phi: float, step: float, *, unit: str = "in", title: str = "",
                     workspace=None):
    """det J of ``mech`` at plate angle ``phi`` (radians) over its handle grid at ``step``.

    Drawn by :func:`samm.plotting.plot_fixed_phi_map` (the style of ``samm map``). With
    ``workspace = (ev, j)`` (the design's evaluation and the index of its chosen workspace)
    that workspace, usable over the whole orientation range, is outlined.
    """
    from ..maps import fixed_phi_map
    from ..plotting import plot_fixed_phi_map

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
    from ..plotting import _any_pose

    bases = mech.drawing(_any_pose(mech)).bases
    reach = _cells(fmap, np.isfinite(fmap.values))
    ax.legend(handles=handles, labels=labels, fontsize=8,
              loc=_free_corner(ax, [reach, *([bases] * 50)], size=(0.5, 0.3)))
    if title:
        at = f" at φ = {math.degrees(phi):.4g}°" if mech.has_orientation else ""
        ax.set_title(f"{title}: det J{at}", fontsize=10)
    return fig


# ----------------------------------------------------------------------------------------------
# Force capability of one design (a run whose study has the force layer)
# ----------------------------------------------------------------------------------------------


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
    units = (Units(det_j_length_power=ev.mechanism.det_j_length_power) if units is None
             else units)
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
