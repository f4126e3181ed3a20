"""Figures of one spatial design (issue 35): its map sliced at stated heights, and a 3-D view of
one of its workspaces.

- :func:`plot_slices` -- |omega| on planes z = const, the chosen workspace outlined on each, the
  circle where the plane cuts its inscribed sphere and the rectangle where it cuts its largest
  inscribed box;
- :func:`plot_workspace_3d` -- the chosen workspace's surface points coloured by |omega|, its
  inscribed box as a wireframe, its volume in the title;
- :func:`surface_points` -- the members of a workspace with a face neighbour outside it;
- :func:`draw_delta_3d` -- a Delta at a handle position as a 3-D line drawing (base, arms,
  parallelograms, platform), its joints from :func:`delta_joints`.

Both take a :class:`~samm.analysis.spatial.SpatialEvaluation`
(:func:`~samm.analysis.spatial.evaluate_spatial`); the workspace index ``workspace`` counts as
there, largest first (0: the largest). matplotlib is imported inside the functions only.
"""

from __future__ import annotations

import math
import os
from numbers import Integral

import numpy as np

from .._units import format_quantity, power_unit
from ._common import OKABE_ITO, _figure, save_figure
from .maps import _outline, _paren

__all__ = ["MAX_SURFACE_POINTS", "delta_joints", "draw_delta_3d", "plot_slices",
           "plot_workspace_3d", "slice_planes", "surface_points"]

C = OKABE_ITO
MAX_SURFACE_POINTS = 6000
"""The most surface points :func:`plot_workspace_3d` draws; beyond, every k-th of them (in the
grid's C order, k the smallest that keeps them under this), said in the figure's note."""


def _check_workspace(ev, workspace) -> int:
    n = len(ev.workspaces)
    if isinstance(workspace, bool) or not isinstance(workspace, Integral) \
            or not 0 <= int(workspace) < n:
        raise ValueError(f"workspace: {workspace!r} is not a workspace index of this design"
                         f" (it has {n} workspace{'s' if n != 1 else ''}: 0..{n - 1})"
                         if n else f"workspace: {workspace!r}: this design has no workspace")
    return int(workspace)


def _decimals(step: float) -> int:
    """Decimals that tell two grid planes ``step`` apart (3 at a 0.01 step)."""
    return max(0, math.ceil(-math.log10(step) - 1e-9) + 1)


def _fmt_z(z: float, step: float, unit: str | None) -> str:
    text = f"{z:.{_decimals(step)}f}"
    if float(text) == 0.0:
        text = text.lstrip("-")
    return f"{text} {unit}" if unit else text


def slice_planes(ev, zs=None, *, workspace: int = 0) -> np.ndarray:
    """The indices of the grid planes :func:`plot_slices` draws.

    Parameters
    ----------
    ev : SpatialEvaluation
    zs : sequence of float, optional
        Heights (the study's unit), each snapped to the nearest grid plane. Default: the
        quartiles of the chosen workspace's z range (z_min + (z_max - z_min)·(1/4, 1/2, 3/4)),
        snapped, repeats dropped.
    workspace : int, optional
        The chosen workspace (0: the largest).

    Returns
    -------
    ndarray of int
        Indices into ``ev.map.zs``.

    Raises
    ------
    ValueError
        For a workspace index out of range, an empty or non-finite ``zs``, or a z farther than
        half a step beyond the grid's planes (the message names it and the grid's z range).
    """
    j = _check_workspace(ev, workspace)
    grid = np.asarray(ev.map.zs, dtype=float)
    step = float(ev.map.step)
    if zs is None:
        w = ev.workspaces
        lo, hi = float(w.z_min[j]), float(w.z_max[j])
        want = lo + (hi - lo) * np.array([0.25, 0.5, 0.75])
    else:
        want = np.atleast_1d(np.asarray(zs, dtype=float))
        if want.ndim != 1 or want.size == 0 or not np.all(np.isfinite(want)):
            raise ValueError(f"zs: {zs!r} must be one or more finite heights")
    out = []
    for z in want:
        if not grid[0] - 0.5 * step <= z <= grid[-1] + 0.5 * step:
            raise ValueError(f"zs: z = {z:g} is outside the map's grid (its planes run from"
                             f" z = {grid[0]:g} to {grid[-1]:g} at step {step:g})")
        k = int(np.argmin(np.abs(grid - z)))
        if k not in out:
            out.append(k)
    return np.array(out, dtype=np.intp)


def _sphere_cut(ws, j: int, z: float):
    """(cx, cy, radius) of the circle where the plane z cuts workspace j's inscribed sphere,
    or None where it misses it."""
    r, dz = float(ws.inscribed_radius[j]), z - float(ws.inscribed_z[j])
    if r <= 0.0 or abs(dz) >= r:
        return None
    return float(ws.inscribed_x[j]), float(ws.inscribed_y[j]), math.sqrt(r * r - dz * dz)


def _box_cut(ws, j: int, z: float):
    """(x0, y0, width, height) of the rectangle where the plane z cuts workspace j's inscribed
    box (its cells' faces), or None where it misses it or no box was computed."""
    if not ws.has_box or float(ws.box_size_z[j]) <= 0.0 \
            or abs(z - float(ws.box_z[j])) >= 0.5 * float(ws.box_size_z[j]):
        return None
    sx, sy = float(ws.box_size_x[j]), float(ws.box_size_y[j])
    return float(ws.box_x[j]) - 0.5 * sx, float(ws.box_y[j]) - 0.5 * sy, sx, sy


def plot_slices(ev, zs=None, *, workspace: int = 0, path: str | os.PathLike | None = None,
                unit: str | None = None, ncols: int | None = None):
    """|omega| on planes z = const through a spatial design's map, one panel a plane.

    Each panel shows |omega| where the map is usable (blank elsewhere; one colour scale for
    all panels), the chosen workspace's outline on that plane (the faces between its cells and
    the others', the cells squares of side ``step`` centred on the grid points), the circle
    where the plane cuts the workspace's inscribed sphere and the rectangle where it cuts its
    largest inscribed box. A plane the workspace does not reach says so in the panel.

    Parameters
    ----------
    ev : SpatialEvaluation
        From :func:`samm.analysis.spatial.evaluate_spatial`.
    zs : sequence of float, optional
        The heights, each drawn on its nearest grid plane (the title gives that plane's z).
        Default: three through the chosen workspace (:func:`slice_planes`).
    workspace : int, optional
        The chosen workspace, 0 the largest.
    path : path-like, optional
        Where to save (PNG, SVG, PDF… from the suffix).
    unit : str, optional
        The length unit for the labels (default ``ev.unit``; none where neither says one).
    ncols : int, optional
        Panels a row (default: all in one row up to 4, else rows of 3).

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        As :func:`slice_planes`.
    """
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle, Rectangle

    unit = unit or getattr(ev, "unit", None)
    j = _check_workspace(ev, workspace)
    planes = slice_planes(ev, zs, workspace=j)
    m, ws = ev.map, ev.workspaces
    step = float(m.step)
    n = planes.size
    ncols = ncols or (n if n <= 4 else 3)
    nrows = -(-n // ncols)
    fig = _figure(3.3 * ncols + 1.2, 3.3 * nrows + 0.6)
    axes = np.atleast_1d(fig.subplots(nrows, ncols, squeeze=False).ravel())
    mags = np.abs(m.values[planes])
    vmax = float(mags.max()) if mags.size and mags.max() > 0 else 1.0
    extent = (m.xs[0] - step / 2, m.xs[-1] + step / 2, m.ys[0] - step / 2, m.ys[-1] + step / 2)
    label = int(ws.label[j])
    member = ev.labels == label
    _, iy_all, ix_all = np.nonzero(member)
    pad = 2 * step
    xlim = (m.xs[ix_all.min()] - pad, m.xs[ix_all.max()] + pad)
    ylim = (m.ys[iy_all.min()] - pad, m.ys[iy_all.max()] + pad)
    im = None
    for ax, k in zip(axes, planes, strict=False):
        z = float(m.zs[k])
        plane = np.where(m.values[k] == 0, np.nan, np.abs(m.values[k]))
        im = ax.imshow(plane, origin="lower", extent=extent, cmap="cividis", vmin=0.0,
                       vmax=vmax, interpolation="nearest")
        mask = member[k]
        if mask.any():
            _outline(ax, mask, m.xs, m.ys, step, colors=C["vermillion"], linewidths=1.6,
                     zorder=4).set_gid("workspace-outline")
        else:
            ax.text(0.5, 0.5, "the chosen workspace\ndoes not reach this plane",
                    transform=ax.transAxes, ha="center", va="center", fontsize=9,
                    bbox={"facecolor": "white", "alpha": 0.85, "edgecolor": "none"},
                    gid="no-workspace-note")
        cut = _sphere_cut(ws, j, z)
        if cut is not None:
            ax.add_patch(Circle(cut[:2], cut[2], fill=False, ls="--", lw=1.3,
                                edgecolor=C["orange"], zorder=5, gid="sphere-cut"))
        cut = _box_cut(ws, j, z)
        if cut is not None:
            ax.add_patch(Rectangle(cut[:2], cut[2], cut[3], fill=False, lw=1.3,
                                   edgecolor=C["sky"], zorder=5, gid="box-cut"))
        ax.set_xlim(*xlim)
        ax.set_ylim(*ylim)
        ax.set_aspect("equal")
        ax.set_title(f"z = {_fmt_z(z, step, unit)}", fontsize=10)
        ax.set_xlabel(f"x{_paren(unit)}")
        ax.set_ylabel(f"y{_paren(unit)}")
    for ax in axes[n:]:
        ax.set_visible(False)
    unit_w = power_unit(unit, ev.mechanism.det_j_length_power) if unit else ""
    fig.colorbar(im, ax=list(axes[:n]), label=f"|ω|{_paren(unit_w)}", shrink=0.85)
    sign = "ω > 0" if int(ws.sign[j]) > 0 else "ω < 0"
    handles = [Line2D([], [], color=C["vermillion"], lw=1.6,
                      label=f"workspace {j + 1} ({sign})"),
               Line2D([], [], color=C["orange"], lw=1.3, ls="--", label="its inscribed sphere"),
               Line2D([], [], color=C["sky"], lw=1.3, label="its inscribed box")]
    fig.legend(handles=handles[:3 if ws.has_box else 2], loc="outside lower center",
               ncols=3, fontsize=8, frameon=False)
    if path is not None:
        save_figure(fig, path)
    return fig


def surface_points(labels, label: int) -> np.ndarray:
    """The (iz, iy, ix) indices of the points of workspace ``label`` with at least one of
    their 6 face neighbours outside it (beyond the grid counts as outside), in C order: the
    points :attr:`~samm.workspaces.spatial.SpatialWorkspaces.surface_points` counts.

    Returns
    -------
    ndarray of shape (n, 3), int
    """
    inside = np.pad(np.asarray(labels) == label, 1)
    core = inside[1:-1, 1:-1, 1:-1]
    interior = core.copy()
    for axis in range(3):
        for shift in (slice(None, -2), slice(2, None)):
            sl = [slice(1, -1)] * 3
            sl[axis] = shift
            interior &= inside[tuple(sl)]
    return np.argwhere(core & ~interior)


def _box_edges(x0, x1, y0, y1, z0, z1) -> np.ndarray:
    """The 12 edges of an axis-aligned box, (12, 2, 3)."""
    corners = np.array([[x, y, z] for z in (z0, z1) for y in (y0, y1) for x in (x0, x1)])
    pairs = [(a, b) for a in range(8) for b in range(a + 1, 8)
             if bin(a ^ b).count("1") == 1]
    return np.array([[corners[a], corners[b]] for a, b in pairs])


def plot_workspace_3d(ev, workspace: int = 0, *, path: str | os.PathLike | None = None,
                      unit: str | None = None, max_points: int = MAX_SURFACE_POINTS):
    """A 3-D view of one workspace of a spatial design: its surface points coloured by |omega|
    and its largest inscribed box as a wireframe.

    The surface points are the members with a face neighbour outside the workspace
    (:func:`surface_points`); past ``max_points`` every k-th is drawn (the note under the
    title says so). They are rasterized in vector files (SVG, PDF), so a file stays small.
    The axes keep the workspace's proportions (equal box aspect).

    Parameters
    ----------
    ev : SpatialEvaluation
    workspace : int, optional
        The chosen workspace, 0 the largest.
    path : path-like, optional
        Where to save (PNG, SVG, PDF… from the suffix).
    unit : str, optional
        The length unit for the labels (default ``ev.unit``).
    max_points : int, optional
        The most surface points drawn.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.lines import Line2D
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    unit = unit or getattr(ev, "unit", None)
    j = _check_workspace(ev, workspace)
    if isinstance(max_points, bool) or not isinstance(max_points, Integral) or max_points < 1:
        raise ValueError(f"max_points: {max_points!r} must be an integer >= 1")
    m, ws = ev.map, ev.workspaces
    idx = surface_points(ev.labels, int(ws.label[j]))
    total = len(idx)
    every = max(1, -(-total // int(max_points)))
    idx = idx[::every]
    iz, iy, ix = idx.T
    x, y, z = m.xs[ix], m.ys[iy], m.zs[iz]
    mag = np.abs(m.values[iz, iy, ix])
    fig = _figure(6.8, 6.0)
    ax = fig.add_subplot(projection="3d", computed_zorder=False)
    sc = ax.scatter(x, y, z, c=mag, cmap="cividis", s=4, linewidths=0, depthshade=False,
                    vmin=0.0, vmax=float(mag.max()) if mag.size else 1.0, zorder=0.5)
    ax.set_rasterization_zorder(1)  # the points as one bitmap in SVG/PDF
    sc.set_gid("surface-points")
    handles = [Line2D([], [], ls="", marker="o", ms=4, color="#555555",
                      label="surface points")]
    if ws.has_box and float(ws.box_volume[j]) > 0:
        half = 0.5 * np.array([ws.box_size_x[j], ws.box_size_y[j], ws.box_size_z[j]])
        c = np.array([ws.box_x[j], ws.box_y[j], ws.box_z[j]])
        edges = _box_edges(*(v for a in range(3) for v in (c[a] - half[a], c[a] + half[a])))
        ax.add_collection3d(Line3DCollection(edges, colors=C["vermillion"], linewidths=1.8,
                                             gid="inscribed-box"))
        size = " x ".join(format_quantity(float(2 * h), digits=3) for h in half)
        handles.append(Line2D([], [], color=C["vermillion"], lw=1.8,
                              label=f"inscribed box {size}{_paren(unit)}"))
    s = float(m.step)
    lo = np.array([m.xs[ix].min(), m.ys[iy].min(), m.zs[iz].min()]) - s
    hi = np.array([m.xs[ix].max(), m.ys[iy].max(), m.zs[iz].max()]) + s
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect(tuple(hi - lo), zoom=0.9)
    ax.set_xlabel(f"x{_paren(unit)}")
    ax.set_ylabel(f"y{_paren(unit)}")
    ax.set_zlabel(f"z{_paren(unit)}")
    vol = format_quantity(float(ws.volume[j]), power_unit(unit, 3) if unit else "")
    sign = "ω > 0" if int(ws.sign[j]) > 0 else "ω < 0"
    ax.set_title(f"workspace {j + 1} ({sign}): volume {vol}", fontsize=10)
    drawn = (f"all {total:,} surface points" if every == 1 else
             f"{len(idx):,} of {total:,} surface points drawn (one in {every})")
    fig.text(0.5, 0.01, drawn, ha="center", fontsize=8, gid="surface-note")
    unit_w = power_unit(unit, ev.mechanism.det_j_length_power) if unit else ""
    fig.colorbar(sc, ax=ax, label=f"|ω|{_paren(unit_w)}", shrink=0.7, pad=0.1)
    ax.legend(handles=handles, loc="upper left", fontsize=8)
    if path is not None:
        save_figure(fig, path)
    return fig


def delta_joints(delta, p, *, width: float | None = None) -> dict[str, np.ndarray]:
    """The joints of a Delta with its handle at ``p``, in its working modes, in the base frame.

    Stamper's chain (:mod:`samm.mechanisms.delta`), in leg i's frame shifted to the base
    centre: the motor axis point A = (r, s, 0) (the axis along v), the elbow
    B = A + a (cos t1, 0, sin t1), C = B + d e2 and E = D + e e2 with e2 = (cos t2, 0, sin t2),
    the parallelogram side D - C = b (sin t3 e2 + cos t3 v), the handle P = E - (c, f, 0).
    The parallelogram's short sides run along v (so the platform translates); their length is
    no design parameter and is drawn as ``width``.

    Parameters
    ----------
    delta : Delta
    p : array_like of 3 float
        The handle position (x, y, z).
    width : float, optional
        The parallelograms' drawn width (default ``0.3 b``).

    Returns
    -------
    dict of str to ndarray
        ``"A"``, ``"B"``, ``"C"``, ``"D"``, ``"E"``, ``"P"``: shape (3, 3), row i leg i's joint
        (``"P"``: the handle as each leg's chain puts it); ``"rods"``: (3, 2, 2, 3), leg i's two
        parallelogram rods (ends C, D), and ``"axes"``: (3, 2, 3), each motor axis drawn
        ``width`` long.

    Raises
    ------
    UnreachablePoseError
        Where a leg does not reach ``p`` in its working mode.
    """
    from ..errors import UnreachablePoseError
    from ..mechanisms.delta import ik_all

    p = np.asarray(p, dtype=float).reshape(3)
    t1, t2, t3 = ik_all(delta, p)
    modes = np.asarray(delta.working_mode)
    t1, t2, t3 = (t[np.arange(3), modes] for t in (t1, t2, t3))
    if not np.all(np.isfinite(t1)):
        leg = int(np.argmax(~np.isfinite(t1)))
        raise UnreachablePoseError(f"point ({p[0]:g}, {p[1]:g}, {p[2]:g}) is out of reach of"
                                   f" leg {leg + 1} in working mode {list(delta.working_mode)}")
    w = 0.3 * delta.b if width is None else float(width)
    zero, one = np.zeros(3), np.ones(3)
    v = np.stack([zero, one, zero], axis=-1)
    e2 = np.stack([np.cos(t2), zero, np.sin(t2)], axis=-1)
    a_ = np.stack([np.full(3, delta.r), np.full(3, delta.s), zero], axis=-1)
    b_ = a_ + delta.a * np.stack([np.cos(t1), zero, np.sin(t1)], axis=-1)
    c_ = b_ + delta.d * e2
    d_ = c_ + delta.b * (np.sin(t3)[:, None] * e2 + np.cos(t3)[:, None] * v)
    e_ = d_ + delta.e * e2
    p_ = e_ - np.array([delta.c, delta.f, 0.0])
    half = 0.5 * w * v
    rods = np.stack([np.stack([c_ - half, d_ - half], axis=1),
                     np.stack([c_ + half, d_ + half], axis=1)], axis=1)
    axes = np.stack([a_ - half, a_ + half], axis=1)
    rot = delta.rotations()  # base = R^T (leg frame): row vector times R, leg by leg

    def base(x):
        return np.einsum("i...k,ikl->i...l", x, rot)

    return {"A": base(a_), "B": base(b_), "C": base(c_), "D": base(d_), "E": base(e_),
            "P": base(p_), "rods": base(rods), "axes": base(axes)}


def draw_delta_3d(delta, p, *, ax=None, path: str | os.PathLike | None = None,
                  unit: str | None = None, width: float | None = None):
    """A Delta with its handle at ``p`` as a 3-D line drawing (:func:`delta_joints`): the base
    triangle through the motor axes, each arm A-B, the offsets B-C and D-E, each parallelogram
    (two rods and its short sides), the platform triangle through the E joints, the handle.

    Parameters
    ----------
    delta : Delta
    p : array_like of 3 float
    ax : mpl_toolkits.mplot3d.axes3d.Axes3D, optional
        Draw on these axes (e.g. over :func:`plot_workspace_3d`'s) instead of a new figure.
    path : path-like, optional
    unit : str, optional
        The length unit for the labels.
    width : float, optional
        The parallelograms' drawn width (default ``0.3 b``).

    Returns
    -------
    matplotlib.figure.Figure
    """
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    j = delta_joints(delta, p, width=width)
    own = ax is None
    if own:
        fig = _figure(6.0, 6.0)
        ax = fig.add_subplot(projection="3d", computed_zorder=False)
    else:
        fig = ax.figure
    arms = np.stack([j["A"], j["B"]], axis=1)
    offsets = np.concatenate([np.stack([j["B"], j["C"]], axis=1),
                              np.stack([j["D"], j["E"]], axis=1)])
    rods = j["rods"].reshape(-1, 2, 3)
    ends = j["rods"].transpose(0, 2, 1, 3).reshape(-1, 2, 3)  # short sides: at C, at D
    for segs, color, lw, gid in ((j["axes"], C["black"], 3.0, "motor-axes"),
                                 (arms, C["blue"], 2.5, "arms"),
                                 (offsets, C["blue"], 1.5, "offsets"),
                                 (rods, C["green"], 1.5, "parallelogram-rods"),
                                 (ends, C["green"], 1.5, "parallelogram-ends")):
        ax.add_collection3d(Line3DCollection(segs, colors=color, linewidths=lw, gid=gid))
    for tri, color, gid in ((j["A"], C["black"], "base"), (j["E"], C["vermillion"],
                                                          "platform")):
        loop = np.vstack([tri, tri[:1]])
        ax.plot(loop[:, 0], loop[:, 1], loop[:, 2], "-", color=color, lw=1.5, gid=gid)
    q = np.asarray(p, dtype=float).reshape(3)
    ax.scatter([q[0]], [q[1]], [q[2]], marker="*", s=120, color=C["orange"],
               edgecolors="black", depthshade=False, gid="handle")
    pts = np.vstack([j["axes"].reshape(-1, 3), j["rods"].reshape(-1, 3), j["E"], q[None]])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    c, half = 0.5 * (lo + hi), 0.55 * float((hi - lo).max())
    if own:  # a figure of its own: a cube around the device
        ax.set_xlim(c[0] - half, c[0] + half)
        ax.set_ylim(c[1] - half, c[1] + half)
        ax.set_zlim(c[2] - half, c[2] + half)
        ax.set_box_aspect((1, 1, 1))
        ax.set_xlabel(f"x{_paren(unit)}")
        ax.set_ylabel(f"y{_paren(unit)}")
        ax.set_zlabel(f"z{_paren(unit)}")
        where = ", ".join(format_quantity(float(v), digits=3) for v in q)
        ax.set_title(f"{delta.type} at handle ({where}){_paren(unit)}", fontsize=10)
    if path is not None:
        save_figure(fig, path)
    return fig
