"""The report's run-level figures, as the thesis's results chapter draws them.

Every function returns a :class:`matplotlib.figure.Figure` built without pyplot (no global
state, no GUI backend); :func:`style` is the report's look (Okabe–Ito colours, cividis for
magnitudes, RdBu for signed values, light grids), applied with :func:`matplotlib.rc_context`
while a figure is built and saved. Lengths and characteristics are labelled in the run's units
(:class:`samm.workspaces.characteristics.Units`: the study's length unit, det J's dimension).

- :func:`counts_figure` — candidates left at each stage, this run beside the thesis's
  (Table 4-3);
- :func:`search_figure` — the hypervolume of a search's front after each generation;
- :func:`pareto_figure` — each objective against area: all candidates, the Pareto set and the
  reduced set (Figure 4-1);
- :func:`ranking_figure` — the trade-off score of each kept design, split into its ratios to
  the best (Tables 4-7, 4-9).

The figures of one design are :mod:`samm.plotting`'s, drawn in this style by the report:
:func:`samm.plotting.design_figure` (its workspace in the plane, its manipulability as a heat
map and a 3-D surface, Table 4-4, and the device at a pose inside the workspace with the
largest inscribed disc, Table 4-8), :func:`samm.plotting.fixed_phi_figure` (det J at one plate
angle, Figures 2-5, 2-7) and, for a study with the ``force`` layer,
:func:`samm.plotting.force_figure` (the isotropic force over the workspace and the force
polygon at the best point).
"""

from __future__ import annotations

import math

import numpy as np

from ..plotting._common import _figure
from ..workspaces.characteristics import Units
from ._format import OKABE_ITO, fmt

__all__ = ["counts_figure", "pareto_figure", "place_labels", "ranking_figure", "search_figure",
           "style"]

C = OKABE_ITO
CANDIDATE_GREY = "#c8c8c8"
PARETO_COLOR = C["blue"]
SMART_COLOR = C["vermillion"]
THESIS_COLOR = C["orange"]
OBJECTIVE_COLORS = [C["blue"], C["orange"], C["green"], C["purple"], C["sky"], C["yellow"],
                    C["vermillion"], C["black"]]
_MAX_VECTOR_POINTS = 2_000  # a candidate cloud of more points is rasterized in SVG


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
