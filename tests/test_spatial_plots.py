"""The figures of a spatial design (samm.plotting.spatial, issue 35): the slices at stated z and
the 3-D view of a workspace -- the text the user reads, the geometry drawn checked against the
labels by brute force, bad arguments, files written where asked only."""

from __future__ import annotations

import re

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
from scipy import ndimage

from samm._units import format_quantity
from samm.analysis.spatial import evaluate_spatial
from samm.mechanisms.delta import Delta
from samm.plotting.spatial import (
    plot_slices,
    plot_workspace_3d,
    slice_planes,
    surface_points,
)
from samm.workspaces.settings import WorkspaceSettings

STEP = 0.01


@pytest.fixture(scope="module")
def ev():
    """The Falcon at a 1 cm step (39 x 25 x 25 points): two workspaces, one of each sign."""
    return evaluate_spatial(Delta.novint_falcon(), WorkspaceSettings(h_step=STEP,
                                                                     threshold=1e-5), unit="m")


def _panels(fig):
    return [a for a in fig.axes if a.get_title().startswith("z = ")]


def _by_gid(ax, gid):
    return [a for a in ax.get_children() if a.get_gid() == gid]


def _colorbar_label(fig):
    labels = [a.get_ylabel() for a in fig.axes if a.get_label() == "<colorbar>"]
    assert len(labels) == 1
    return labels[0]


def test_slice_text_the_user_reads(ev):
    fig = plot_slices(ev, [0.1, 0.12, 0.0703])  # the last snapped to the plane z = 0.07
    panels = _panels(fig)
    assert [a.get_title() for a in panels] == ["z = 0.100 m", "z = 0.120 m", "z = 0.070 m"]
    for ax in panels:
        assert (ax.get_xlabel(), ax.get_ylabel()) == ("x (m)", "y (m)")
        assert ax.get_aspect() == 1.0
    assert _colorbar_label(fig) == "|ω| (m³)"
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert legend == ["workspace 1 (ω < 0)", "its inscribed sphere", "its inscribed box"]
    bare = evaluate_spatial(ev.mechanism, ev.settings)  # no unit known: no unit printed
    fig = plot_slices(bare, [0.1])
    assert _panels(fig)[0].get_title() == "z = 0.100"
    assert _panels(fig)[0].get_xlabel() == "x"
    assert _colorbar_label(fig) == "|ω|"


def test_default_planes_are_the_snapped_quartiles(ev):
    w = ev.workspaces
    want = w.z_min[0] + (w.z_max[0] - w.z_min[0]) * np.array([0.25, 0.5, 0.75])
    k = slice_planes(ev)
    np.testing.assert_array_equal(k, [int(np.argmin(np.abs(ev.map.zs - z))) for z in want])
    for kk in k:  # each default plane cuts the chosen workspace
        assert np.any(ev.labels[kk] == w.label[0])
    w1 = slice_planes(ev, workspace=1)
    assert np.all(ev.map.zs[w1] < 0)
    assert np.all(ev.map.zs[k] > 0)


def _unit_edges_from_outline(patch, ev):
    """The outline's segments cut into unit cell faces, as integer (2 x, 2 y) of their ends
    in half steps of the grid (exact)."""
    m = ev.map
    v = patch.get_path().vertices.reshape(-1, 2, 2)
    edges = set()
    for (x0, y0), (x1, y1) in v:
        a = np.rint([(x0 - m.xs[0]) / STEP * 2, (y0 - m.ys[0]) / STEP * 2]).astype(int)
        b = np.rint([(x1 - m.xs[0]) / STEP * 2, (y1 - m.ys[0]) / STEP * 2]).astype(int)
        n = int(np.abs(b - a).max() // 2)
        assert n >= 1
        assert np.count_nonzero(b - a) == 1
        d = (b - a) // n
        for i in range(n):
            p, q = a + i * d, a + (i + 1) * d
            edges.add((min(tuple(p), tuple(q)), max(tuple(p), tuple(q))))
    return edges


def _unit_edges_from_labels(mask):
    """Brute force: the faces between a member cell and a non-member (or off-grid) one."""
    ny, nx = mask.shape
    edges = set()
    for iy in range(ny):
        for ix in range(nx):
            if not mask[iy, ix]:
                continue
            cx, cy = 2 * ix, 2 * iy  # the cell's centre in half steps
            for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                jx, jy = ix + dx, iy + dy
                if 0 <= jx < nx and 0 <= jy < ny and mask[jy, jx]:
                    continue
                if dx:
                    p, q = (cx + dx, cy - 1), (cx + dx, cy + 1)
                else:
                    p, q = (cx - 1, cy + dy), (cx + 1, cy + dy)
                edges.add((min(p, q), max(p, q)))
    return edges


@pytest.mark.parametrize("workspace", [0, 1])
def test_outline_is_the_workspace_boundary_on_the_plane(ev, workspace):
    label = ev.workspaces.label[workspace]
    k = slice_planes(ev, workspace=workspace)
    fig = plot_slices(ev, ev.map.zs[k], workspace=workspace)
    for ax, kk in zip(_panels(fig), k, strict=True):
        (patch,) = _by_gid(ax, "workspace-outline")
        mask = ev.labels[kk] == label
        assert _unit_edges_from_outline(patch, ev) == _unit_edges_from_labels(mask)


def test_sphere_and_box_cuts(ev):
    w, m = ev.workspaces, ev.map
    seen_circle = seen_rect = seen_none = 0
    fig = plot_slices(ev, m.zs[(m.zs >= w.z_min[0]) & (m.zs <= w.z_max[0])], ncols=4)
    for ax in _panels(fig):
        z = float(ax.get_title().split()[2])
        k = int(np.argmin(np.abs(m.zs - z)))
        X, Y = np.meshgrid(m.xs, m.ys)
        member = ev.labels[k] == w.label[0]
        circles = _by_gid(ax, "sphere-cut")
        dz = z - w.inscribed_z[0]
        if abs(dz) < w.inscribed_radius[0]:
            (c,) = circles
            rc = np.sqrt(w.inscribed_radius[0] ** 2 - dz ** 2)
            assert c.radius == pytest.approx(rc, rel=1e-12)
            assert c.center == pytest.approx((w.inscribed_x[0], w.inscribed_y[0]))
            inside = (X - c.center[0]) ** 2 + (Y - c.center[1]) ** 2 <= c.radius ** 2
            assert inside.any()
            assert np.all(member[inside])
            seen_circle += 1
        else:
            assert circles == []
        rects = _by_gid(ax, "box-cut")
        if abs(z - w.box_z[0]) < w.box_size_z[0] / 2:
            (r,) = rects
            assert (r.get_width(), r.get_height()) == pytest.approx(
                (w.box_size_x[0], w.box_size_y[0]))
            inside = ((r.get_x() < X) & (r.get_x() + r.get_width() > X)
                      & (r.get_y() < Y) & (r.get_y() + r.get_height() > Y))
            # the box's points on this plane: its nx x ny block, every one a member
            assert inside.sum() == w.box_nx[0] * w.box_ny[0]
            assert np.all(member[inside])
            seen_rect += 1
        else:
            assert rects == []
            seen_none += 1
    assert seen_circle
    assert seen_rect
    assert seen_none


def test_a_plane_outside_the_workspace_says_so(ev):
    z = float(ev.map.zs[0])  # on the grid, below every workspace
    fig = plot_slices(ev, [z, 0.1])
    empty, full = _panels(fig)
    (note,) = _by_gid(empty, "no-workspace-note")
    assert "does not reach this plane" in note.get_text()
    assert _by_gid(empty, "workspace-outline") == []
    assert _by_gid(full, "no-workspace-note") == []
    assert _by_gid(full, "workspace-outline")


def test_bad_arguments_are_named(ev):
    with pytest.raises(ValueError, match=r"workspace: 2 is not a workspace index .*2 workspaces"):
        plot_slices(ev, workspace=2)
    with pytest.raises(ValueError, match=r"workspace: True"):
        plot_workspace_3d(ev, workspace=True)
    with pytest.raises(ValueError, match=r"workspace: -1"):
        plot_workspace_3d(ev, workspace=-1)
    hi = float(ev.map.zs[-1])
    with pytest.raises(ValueError, match=r"zs: z = 0\.5 is outside the map's grid .*"
                                         + re.escape(f"{hi:g}")):
        plot_slices(ev, [0.1, 0.5])
    with pytest.raises(ValueError, match=r"zs: "):
        plot_slices(ev, [])
    with pytest.raises(ValueError, match=r"zs: "):
        plot_slices(ev, [float("nan")])
    with pytest.raises(ValueError, match=r"max_points: 0"):
        plot_workspace_3d(ev, max_points=0)


@pytest.mark.parametrize("workspace", [0, 1])
def test_surface_points_against_scipy(ev, workspace):
    mask = ev.labels == ev.workspaces.label[workspace]
    six = ndimage.generate_binary_structure(3, 1)
    surface = mask & ~ndimage.binary_erosion(mask, six, border_value=0)
    got = surface_points(ev.labels, ev.workspaces.label[workspace])
    np.testing.assert_array_equal(got, np.argwhere(surface))
    assert len(got) == ev.workspaces.surface_points[workspace]


def test_3d_view_text_and_geometry(ev):
    w = ev.workspaces
    fig = plot_workspace_3d(ev)
    ax = fig.axes[0]
    assert (ax.get_xlabel(), ax.get_ylabel(), ax.get_zlabel()) == ("x (m)", "y (m)", "z (m)")
    title = ax.get_title()
    assert title == f"workspace 1 (ω < 0): volume {format_quantity(float(w.volume[0]), 'm³')}"
    number = float(re.search(r"volume ([\d.,]+) m³", title).group(1).replace(",", ""))
    assert number == pytest.approx(w.volume[0], rel=5e-4)
    assert _colorbar_label(fig) == "|ω| (m³)"
    (pts,) = _by_gid(ax, "surface-points")
    assert len(pts.get_offsets()) == w.surface_points[0]
    note = [t.get_text() for t in fig.texts if t.get_gid() == "surface-note"]
    assert note == [f"all {int(w.surface_points[0]):,} surface points"]
    (box,) = _by_gid(ax, "inscribed-box")
    seg = np.asarray(box._segments3d)
    assert seg.shape == (12, 2, 3)
    lo, hi = seg.reshape(-1, 3).min(axis=0), seg.reshape(-1, 3).max(axis=0)
    c = np.array([w.box_x[0], w.box_y[0], w.box_z[0]])
    size = np.array([w.box_size_x[0], w.box_size_y[0], w.box_size_z[0]])
    np.testing.assert_allclose(lo, c - size / 2, rtol=0, atol=1e-15)
    np.testing.assert_allclose(hi, c + size / 2, rtol=0, atol=1e-15)
    lengths = np.linalg.norm(seg[:, 1] - seg[:, 0], axis=1)
    np.testing.assert_allclose(np.sort(lengths), np.sort(np.repeat(size, 4)), rtol=1e-12)
    # equal box aspect: the axes' box is proportional to their data ranges
    ranges = np.array([np.ptp(ax.get_xlim()), np.ptp(ax.get_ylim()), np.ptp(ax.get_zlim())])
    aspect = np.asarray(ax.get_box_aspect())
    np.testing.assert_allclose(aspect / aspect[0], ranges / ranges[0], rtol=1e-9)


def test_3d_view_subsamples_and_says_so(ev):
    n = int(ev.workspaces.surface_points[1])
    fig = plot_workspace_3d(ev, 1, max_points=n // 3)
    (pts,) = _by_gid(fig.axes[0], "surface-points")
    every = -(-n // (n // 3))
    assert len(pts.get_offsets()) == len(range(0, n, every)) <= n // 3
    note = next(t.get_text() for t in fig.texts if t.get_gid() == "surface-note")
    assert note == f"{len(range(0, n, every)):,} of {n:,} surface points drawn (one in {every})"
    assert fig.axes[0].get_title().startswith("workspace 2 (ω > 0): volume ")


@pytest.mark.parametrize("suffix", ["png", "svg", "pdf"])
def test_files_written_where_asked_only(ev, tmp_path, monkeypatch, suffix):
    monkeypatch.chdir(tmp_path)
    plot_slices(ev)
    plot_workspace_3d(ev)
    assert list(tmp_path.iterdir()) == []
    plot_slices(ev, path=tmp_path / "out" / f"slices.{suffix}")
    plot_workspace_3d(ev, path=tmp_path / "out" / f"view.{suffix}")
    files = sorted(p.name for p in (tmp_path / "out").iterdir())
    assert files == sorted([f"slices.{suffix}", f"view.{suffix}"])
    magic = {"png": b"\x89PNG", "svg": b"<?xml", "pdf": b"%PDF"}[suffix]
    for name in files:
        data = (tmp_path / "out" / name).read_bytes()
        assert data.startswith(magic)
        assert len(data) < 600_000
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


@pytest.mark.parametrize("p", [(0.0, 0.0, 0.11), (0.03, -0.02, 0.09), (-0.04, 0.03, 0.14)])
def test_delta_joints_close_every_leg_at_the_handle(p):
    from samm.mechanisms.delta import ik_all, leg_point
    from samm.plotting.spatial import delta_joints

    d = Delta.novint_falcon()
    j = delta_joints(d, p)
    np.testing.assert_allclose(j["P"], np.tile(p, (3, 1)), rtol=0, atol=1e-13)
    t1, t2, t3 = ik_all(d, np.asarray(p))
    for i in range(3):  # the chain drawn is the module's forward chain of each leg
        angles = [t[i, d.working_mode[i]] for t in (t1, t2, t3)]
        np.testing.assert_allclose(j["P"][i], leg_point(d, i, *angles), rtol=0, atol=1e-13)
    np.testing.assert_allclose(np.linalg.norm(j["B"] - j["A"], axis=1), d.a, rtol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(j["C"] - j["B"], axis=1), d.d, rtol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(j["E"] - j["D"], axis=1), d.e, rtol=1e-12)
    rods = j["rods"]
    np.testing.assert_allclose(np.linalg.norm(rods[:, :, 1] - rods[:, :, 0], axis=-1), d.b,
                               rtol=1e-12)
    # a parallelogram: both rods the same vector, its short sides along the motor axis
    np.testing.assert_allclose(rods[:, 0, 1] - rods[:, 0, 0], rods[:, 1, 1] - rods[:, 1, 0],
                               rtol=0, atol=1e-14)
    axis = j["axes"][:, 1] - j["axes"][:, 0]
    for end in (0, 1):
        side = rods[:, 1, end] - rods[:, 0, end]
        np.testing.assert_allclose(np.cross(side, axis), 0.0, atol=1e-15)
        np.testing.assert_allclose(np.linalg.norm(side, axis=1), 0.3 * d.b, rtol=1e-12)


def test_delta_drawing_text_and_refusal(ev, tmp_path):
    from samm.errors import UnreachablePoseError
    from samm.plotting.spatial import draw_delta_3d

    d = Delta.novint_falcon()
    fig = draw_delta_3d(d, (0.0, 0.0, 0.11), unit="m", path=tmp_path / "delta.svg")
    ax = fig.axes[0]
    assert ax.get_title() == "delta at handle (0, 0, 0.110) (m)"
    assert (ax.get_xlabel(), ax.get_ylabel(), ax.get_zlabel()) == ("x (m)", "y (m)", "z (m)")
    assert {a.get_gid() for a in ax.get_children()} >= {
        "arms", "parallelogram-rods", "parallelogram-ends", "motor-axes", "base", "platform"}
    assert [p.name for p in tmp_path.iterdir()] == ["delta.svg"]
    over = plot_workspace_3d(ev)  # drawn over the workspace view, its title kept
    title = over.axes[0].get_title()
    draw_delta_3d(d, (0.0, 0.0, 0.11), ax=over.axes[0])
    assert over.axes[0].get_title() == title
    with pytest.raises(UnreachablePoseError, match=r"point \(0, 0, 1\) is out of reach of leg"):
        draw_delta_3d(d, (0.0, 0.0, 1.0))
