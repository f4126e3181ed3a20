"""Rich display in a notebook: the HTML tables and inline figures of ``_repr_html_`` and the
axes of ``.plot()``, shared by the mechanisms, the evaluations and the runs.

Imported by those methods only (never by ``import samm``); matplotlib is imported when a figure
is drawn. Figures are :class:`matplotlib.figure.Figure` objects (no GUI backend is touched)
unless ``.plot()`` is given no axes, when pyplot's current figure is used so that a notebook
shows it inline as any matplotlib plot.
"""

from __future__ import annotations

import base64
import html
import io
from collections.abc import Iterable, Sequence

__all__ = ["default_pose", "figure_html", "html_table", "mechanism_html", "mechanism_repr",
           "new_axes", "plot_mechanism", "section"]

_PAD = "padding:0.15em 0.8em 0.15em 0"
_STYLE = ("border-collapse:collapse;font-size:0.9em;margin:0.3em 0",
          f"text-align:left;{_PAD};border-bottom:1px solid #ccc",
          f"text-align:left;{_PAD}", f"text-align:right;{_PAD}")


def html_table(rows: Iterable[Sequence[object]], header: Sequence[str] = (), *,
               caption: str = "") -> str:
    """A compact HTML table: each cell escaped, the first column left-aligned.

    Parameters
    ----------
    rows : iterable of sequences
        The cells, already formatted (``str()`` is applied).
    header : sequence of str, optional
    caption : str, optional
    """
    table, th, left, right = _STYLE
    out = [f'<table style="{table}">']
    if caption:
        out.append(f'<caption style="text-align:left;font-weight:bold">{html.escape(caption)}'
                   "</caption>")
    if header:
        out.append("<tr>" + "".join(f'<th style="{th}">{html.escape(str(h))}</th>'
                                    for h in header) + "</tr>")
    for row in rows:
        cells = [html.escape(str(c)) for c in row]
        out.append("<tr>" + "".join(
            f'<td style="{left if i == 0 else right}">{c}</td>'
            for i, c in enumerate(cells)) + "</tr>")
    out.append("</table>")
    return "".join(out)


def figure_html(fig, *, dpi: int = 80, alt: str = "") -> str:
    """``fig`` as an inline ``<img>`` (a base64 PNG), for ``_repr_html_``."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    data = base64.b64encode(buf.getvalue()).decode("ascii")
    return f'<img alt="{html.escape(alt)}" src="data:image/png;base64,{data}"/>'


def new_axes(ax=None, *, figsize=(6.0, 5.0)):
    """``ax``, or new axes: on pyplot's new figure in a notebook's kernel or where pyplot is
    imported already (a notebook shows it inline), else on a new
    :class:`~matplotlib.figure.Figure` (no GUI backend touched)."""
    if ax is not None:
        return ax
    import sys

    if "matplotlib.pyplot" in sys.modules or "ipykernel" in sys.modules:
        import matplotlib.pyplot as plt

        return plt.figure(figsize=figsize, layout="constrained").add_subplot()
    from matplotlib.figure import Figure

    return Figure(figsize=figsize, layout="constrained").add_subplot()


def section(title: str, *parts: str) -> str:
    """Parts of one object's display in a block headed by ``title``."""
    return (f'<div><div style="font-weight:bold;margin-bottom:0.2em">{html.escape(title)}'
            f"</div>{''.join(parts)}</div>")


# ----------------------------------------------------------------------------------------------
# Mechanisms
# ----------------------------------------------------------------------------------------------
def _angle_keys(mech) -> set[str]:
    return {k.name for k in getattr(mech, "table_keys", ()) if k.dimension == "angle"}


def _degrees(value) -> str:
    """An angle in radians (or a tuple of them, or None) written in degrees: ``60°``."""
    from ._units import tidy_degrees

    if value is None:
        return "None"
    if isinstance(value, tuple | list):
        return "(" + ", ".join(_degrees(v) for v in value) + ")"
    return f"{tidy_degrees(float(value)):.12g}°"


def mechanism_repr(mech) -> str:
    """The dataclass repr of a mechanism with its angles in degrees, as study files and the
    command line write them: ``Rpr3(base_q=(2.2, 0.0), ..., beta=60°, ...)``."""
    import dataclasses

    if not dataclasses.is_dataclass(mech):
        return object.__repr__(mech)
    angles = _angle_keys(mech)
    # a class may leave out fields that are None (a form's unused keys) and name itself as
    # its public class (a form's subclass): MechanismBase.repr_omit_none, .repr_name
    omit = set(getattr(mech, "repr_omit_none", ()))
    parts = [f"{f.name}={_degrees(getattr(mech, f.name)) if f.name in angles else repr(getattr(mech, f.name))}"  # noqa: E501
             for f in dataclasses.fields(mech)
             if f.repr and not (f.name in omit and getattr(mech, f.name) is None)]
    return f"{getattr(mech, 'repr_name', None) or type(mech).__name__}({', '.join(parts)})"


def _value(v) -> str:
    if isinstance(v, bool) or v is None or isinstance(v, str):
        return str(v)
    if isinstance(v, int | float):
        return f"{float(v):.6g}"
    if isinstance(v, list | tuple):
        return "(" + ", ".join(_value(x) for x in v) + ")"
    return str(v)


def mechanism_rows(mech, unit: str | None = None) -> list[tuple[str, str, str]]:
    """(what, value, unit) of each key of the mechanism's ``[mechanism]`` table (table units:
    angles in degrees; lengths in ``unit``, or "length" where the unit is not known)."""
    table = mech.to_table()
    rows = []
    for key in getattr(mech, "table_keys", ()):
        if key.name == "type" or key.name not in table:
            continue
        u = {"length": unit or "(length)", "angle": "°"}.get(key.dimension, "")
        rows.append((key.label, _value(table[key.name]), u))
    return rows


def default_pose(mech, n: int = 41):
    """A pose inside the mechanism's reach: of a grid of ``n`` x ``n`` handle locations over
    the square it maps (at orientation 0), the usable one of largest |ω| (first in grid
    order among equals); the grid's centre, nudged, when none is usable."""
    import numpy as np

    cx, cy = mech.grid_center()
    h = float(mech.grid_half_width())
    g = np.linspace(-h, h, n)
    xx, yy = np.meshgrid(cx + g, cy + g)
    poses = np.stack([xx, yy, np.zeros_like(xx)], axis=-1).reshape(-1, 3)
    ok, w = mech.reachable_manipulability(poses)
    ok = np.asarray(ok, dtype=bool)
    if ok.any():
        best = int(np.flatnonzero(ok)[np.argmax(np.abs(np.asarray(w)[ok]))])
        pose = poses[best]
    else:
        pose = np.array([cx + 0.25 * h, cy + 0.25 * h, 0.0])
    return pose[:len(mech.pose)].copy()


def plot_mechanism(mech, ax=None, pose=None, *, unit: str | None = None, title: str = ""):
    """Draw ``mech`` at ``pose`` (its :func:`default_pose` by default) on ``ax`` (new axes by
    default); lengths labelled in ``unit`` when given. Returns the axes."""
    import numpy as np

    from .plotting._common import _limits
    from .plotting.device import _draw_bases, draw_device

    pose = default_pose(mech) if pose is None else np.asarray(pose, dtype=np.float64)
    ax = new_axes(ax, figsize=(4.8, 4.2))
    drawing = mech.drawing(pose)
    draw_device(ax, drawing)
    _draw_bases(ax, drawing, drawing.bases)
    _limits(ax, [drawing.bases, drawing.handle, *drawing.links, drawing.body],
            margin=0.12)
    ax.set_aspect("equal")
    suffix = f" ({unit})" if unit else ""
    ax.set_xlabel(f"x{suffix}")
    ax.set_ylabel(f"y{suffix}")
    ax.set_title(title or f"{type(mech).__name__} at {mech.pose_label(pose, unit=unit or '')}",
                 fontsize=9)
    return ax


def mechanism_html(mech, unit: str | None = None, *, title: str = "") -> str:
    """A mechanism's ``_repr_html_``: its parameters (with ``unit``) beside its drawing."""
    table = html_table(mechanism_rows(mech, unit), ("parameter", "value", "unit"))
    try:
        ax = plot_mechanism(mech, _figure_axes((4.2, 3.8)), unit=unit)
        picture = figure_html(ax.figure, alt=f"{type(mech).__name__} drawn at a pose")
    except ImportError:  # no matplotlib: the table alone
        picture = ""
    body = (f'<div style="display:flex;gap:1.5em;align-items:flex-start">'
            f"<div>{table}</div><div>{picture}</div></div>")
    return section(title or f"{type(mech).__name__} ({getattr(mech, 'type', '')})", body)


def _figure_axes(figsize):
    """Axes on a new :class:`~matplotlib.figure.Figure` (never pyplot's: for inline HTML)."""
    from matplotlib.figure import Figure

    return Figure(figsize=figsize, layout="constrained").add_subplot()


# ----------------------------------------------------------------------------------------------
# Evaluations and runs
# ----------------------------------------------------------------------------------------------
def header(name: str, unit: str | None, det_j_length_power: int) -> str:
    """A characteristic's short table header, with its unit where the length unit is known
    (``area (mm²)``); counts and dimensionless ones keep their words."""
    from .workspaces.characteristics import Units, by_name

    c = by_name(name)
    if not unit:
        return c.short
    return Units(unit, det_j_length_power).header(name)


def cell(value, name: str | None = None) -> str:
    """A table cell: :func:`samm._units.format_quantity` (signs as ``+1``/``-1``)."""
    from ._units import format_quantity

    if name == "sign":
        return f"{int(value):+d}"
    return format_quantity(value)


def plot_evaluation_axes(ev, ax=None, *, unit: str | None = None):
    """An evaluation's ``.plot()``: :func:`samm.plotting.plot_evaluation` on ``ax`` (new axes
    by default); returns the axes."""
    from .plotting import plot_evaluation

    ax = new_axes(ax, figsize=(6.4, 5.6))
    plot_evaluation(ev, unit=unit, ax=ax)
    return ax


def evaluation_html(ev, *, max_rows: int = 8) -> str:
    """An :class:`~samm.analysis.evaluation.Evaluation`'s ``_repr_html_``."""
    from ._units import format_quantity, power_unit, tidy_degrees
    from .workspaces.characteristics import table_columns

    mech, m, unit = ev.mechanism, ev.map, ev.unit
    power = mech.det_j_length_power
    columns = table_columns("workspaces", ev.settings.layers)
    rows = ev.workspace_rows()
    body = [[str(i), *(cell(r[c.name], c.name) for c in columns)]
            for i, r in enumerate(rows[:max_rows], 1)]
    more = f" (the {max_rows} largest shown)" if len(rows) > max_rows else ""
    table = html_table(body, ["#", *(header(c.name, unit, power) for c in columns)],
                       caption=f"{len(rows)} workspace{'s' if len(rows) != 1 else ''}{more}")
    u = f" {unit}" if unit else ""
    phi = (f"; {m.phis.size} orientations {tidy_degrees(float(m.phis[0])):g}°.."
           f"{tidy_degrees(float(m.phis[-1])):g}°" if mech.has_orientation else "")
    unit_j = power_unit(unit, power) if unit else ""
    settings = (f"map: {m.xs.size} x {m.ys.size} points at step {m.step:g}{u}{phi};"
                f" T = {format_quantity(m.threshold, unit_j)};"
                f" {int((m.values != 0).sum()):,} usable points")
    try:
        from .plotting import plot_evaluation

        picture = figure_html(plot_evaluation(ev), alt="the map and its workspaces")
    except ImportError:
        picture = ""
    return section(f"Evaluation of {type(mech).__name__}: {mech.describe(unit or '')}",
                   f"<div>{html.escape(settings)}</div>", table, picture)


def _run_data(path):
    from .report._data import load_run

    return load_run(path)


def pareto_axes(path, ax=None, *, y: str | None = None):
    """One Pareto plot of the finished run at ``path``: objective ``y`` (default: the first
    objective that is not the x one) against area (or the first objective when area is not
    one): all candidates, the Pareto set, the reduced set labelled by rank. Returns the axes."""
    run = _run_data(path)
    names = [n for n, _ in run.objectives]
    x = "area" if "area" in names else names[0]
    others = [n for n in names if n != x] or [x]
    y = others[0] if y is None else y
    if y not in names:
        raise ValueError(f"y: {y!r} is not an objective of this run (it has: {', '.join(names)})")
    from .report.figures import CANDIDATE_GREY, PARETO_COLOR, SMART_COLOR

    ax = new_axes(ax, figsize=(5.2, 4.2))
    c, p, s = run.candidates, run.pareto, run.smart
    ax.scatter(c[x], c[y], s=5, color=CANDIDATE_GREY, linewidths=0,
               label=f"all candidates ({len(c[x]):,})")
    ax.scatter(p[x], p[y], s=22, facecolors="none", edgecolors=PARETO_COLOR,
               label=f"Pareto-optimal ({len(p[x]):,})")
    ax.scatter(s[x], s[y], s=46, color=SMART_COLOR, marker="D", edgecolors="black",
               linewidths=0.6, label=f"reduced set ({len(s[x]):,})")
    for xi, yi, r in zip(s[x], s[y], s["rank"], strict=True):
        ax.annotate(f"#{int(r)}", (xi, yi), xytext=(4, 3), textcoords="offset points",
                    fontsize=7)
    directions = dict(run.objectives)
    ax.set_xlabel(run.units.label(x, directions.get(x)))
    ax.set_ylabel(run.units.label(y, directions.get(y)))
    ax.legend(fontsize=7)
    return ax


def ranked_rows(run, max_rows: int | None = None) -> tuple[list[str], list[list[str]]]:
    """The header and rows of a run's ranked designs (its reduced set, best first): rank,
    score, design id, the design in words and each final objective, in the run's units."""
    smart, units = run.smart, run.units
    mech_cls = type(run.study.mechanism)
    names = [n for n, _ in run.objectives]
    head = ["rank", "score", "design", "geometry",
            *(units.header(n) if n in _names() else n for n in names)]
    rows = []
    count = len(smart.get("design_id", ()))
    variables = [v for v in mech_cls.variable_names() if v in smart]
    missing = [float("nan")] * count
    for i in range(count if max_rows is None else min(count, max_rows)):
        row = {v: float(smart[v][i]) for v in variables}
        rows.append([str(int(smart["rank"][i])), cell(smart["score"][i]),
                     str(int(smart["design_id"][i])),
                     mech_cls.describe_row(row, run.unit) if len(variables) == len(
                         mech_cls.variable_names()) else "",
                     *(cell(smart.get(f"final_{n}", missing)[i]) for n in names)])
    return head, rows


def _names() -> set[str]:
    from .workspaces.characteristics import CHARACTERISTICS

    return {c.name for c in CHARACTERISTICS}


def run_html(path, *, max_rows: int = 10) -> str:
    """A finished run's ``_repr_html_``: its counts, its ranked designs and its Pareto plots."""
    from ._units import UNIT_NAMES

    run = _run_data(path)
    c = run.counts
    counts = (f"{c.designs:,} designs → {c.workspaces:,} workspaces → {c.post_threshold:,}"
              f" after the thresholds → {c.pareto:,} Pareto-optimal → {c.smart:,} kept;"
              f" lengths in {UNIT_NAMES.get(run.unit, run.unit)}")
    head, rows = ranked_rows(run, max_rows)
    more = f" (the first {max_rows} shown)" if run.n_smart > max_rows else ""
    table = html_table(rows, head, caption=f"ranked designs{more}")
    try:
        from .report.figures import pareto_figure

        fig = pareto_figure(run.candidates, run.pareto, run.smart, run.objectives,
                            units=run.units,
                            smart_labels=[f"#{int(r)}" for r in run.smart.get("rank", [])])
        picture = figure_html(fig, dpi=60, alt="Pareto plots")
    except ImportError:
        picture = ""
    return section(f"Run of {run.study.name!r} ({run.path})",
                   f"<div>{html.escape(counts)}</div>", table, picture)


# ----------------------------------------------------------------------------------------------
# A design that moves
# ----------------------------------------------------------------------------------------------
def loop_path(mech, frames: int = 24):
    """A closed path of ``frames`` poses inside the reach: a circle about
    :func:`default_pose` (its orientation swung by ±0.2 rad where the pose has one), the
    largest of radii h/4, h/8, … (h the half width of the square the maps cover) whose every
    pose is usable; the default pose alone where none is."""
    import numpy as np

    centre = default_pose(mech)
    h = float(mech.grid_half_width())
    t = np.linspace(0.0, 2.0 * np.pi, frames, endpoint=False)
    for k in range(2, 8):
        r = h / 2.0 ** k
        path = np.repeat(centre[None], frames, axis=0)
        path[:, 0] += r * np.cos(t)
        path[:, 1] += r * np.sin(t)
        if len(centre) > 2:
            path[:, 2] += 0.2 * np.sin(t)
        full = path if path.shape[1] == 3 else np.c_[path, np.zeros(frames)]
        ok, _ = mech.reachable_manipulability(full)
        if np.all(ok):
            return path
    return centre[None].copy()


_PLAYER_ICONS = {"fa fa-minus": "−", "fa fa-plus": "+", "fa fa-fast-backward": "⏮",
                 "fa fa-step-backward": "⏴|", "fa fa-play fa-flip-horizontal": "◀",
                 "fa fa-pause": "⏸", "fa fa-play": "▶", "fa fa-step-forward": "|⏵",
                 "fa fa-fast-forward": "⏭"}
"""matplotlib's player buttons (Font Awesome classes) as text symbols."""


class Motion:
    """A mechanism moved along a path of poses, shown in a notebook as an animation (each
    frame the linkage drawn at its pose, ω in the title), with no widget library: matplotlib's
    JavaScript player with the frames embedded, offline.

    Attributes
    ----------
    mechanism : Mechanism
    poses : ndarray of shape (n, d)
        The path (radians for the orientation).
    manipulability : ndarray of shape (n,)
        ω at each pose (the maps' quantity), NaN where the pose is not usable.
    """

    def __init__(self, mech, poses, *, unit: str | None = None, interval: int = 120):
        import numpy as np

        self.mechanism = mech
        self.poses = np.atleast_2d(np.asarray(poses, dtype=np.float64))
        if self.poses.shape[1] != len(mech.pose) or not np.all(np.isfinite(self.poses)):
            raise ValueError(f"poses must be finite rows of {len(mech.pose)} values"
                             f" ({', '.join(c.name for c in mech.pose)}); got shape"
                             f" {self.poses.shape}")
        full = self.poses if self.poses.shape[1] == 3 else np.c_[self.poses,
                                                                 np.zeros(len(self.poses))]
        ok, w = mech.reachable_manipulability(full)
        self.manipulability = np.where(ok, w, np.nan)
        self.unit = unit
        self.interval = int(interval)

    def frame(self, ax, k: int):
        """Draw frame ``k`` on ``ax`` (cleared first): the linkage at pose k, the path, and
        ω in the title."""
        from ._units import format_quantity

        ax.clear()
        p = self.poses[k]
        w = self.manipulability[k]
        state = f"ω = {format_quantity(float(w))}" if w == w else "not usable"
        plot_mechanism(self.mechanism, ax, p, unit=self.unit,
                       title=f"{self.mechanism.pose_label(p, unit=self.unit or '')}: {state}")
        ax.plot(self.poses[:, 0], self.poses[:, 1], ":", color="#888888", lw=1.0)
        return ax

    def animation(self):
        """The matplotlib FuncAnimation over the poses (on a new figure)."""
        from matplotlib.animation import FuncAnimation

        ax = _figure_axes((4.6, 4.0))
        return FuncAnimation(ax.figure, lambda k: self.frame(ax, k), frames=len(self.poses),
                             interval=self.interval)

    def _repr_html_(self) -> str:
        """matplotlib's player, made offline: its one remote resource (an icon font's
        stylesheet from a CDN) dropped and its icons drawn as text symbols."""
        import re

        html = self.animation().to_jshtml(default_mode="loop")
        html = re.sub(r'<link rel="stylesheet"\s+href="https?://[^"]*"\s*/?>', "", html)
        return re.sub(r'<i class="(fa [^"]*)"></i>',
                      lambda m: _PLAYER_ICONS.get(m.group(1), "·"), html)

    def __repr__(self) -> str:
        return f"Motion({type(self.mechanism).__name__}, {len(self.poses)} poses)"
