"""One draw, two files (samm.report._twin): the PNG and SVG of a figure drawn once are those
matplotlib's own savefig draws twice; the merged workspace outline is the cell outline."""

from __future__ import annotations

import io
import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from samm.plotting import cell_outline, merged_outline
from samm.report._twin import TwinRenderer, render_png_svg
from samm.report.figures import style

SVG = "{http://www.w3.org/2000/svg}"


def _figure():
    """A figure with what the report's figures hold: lines, markers, a scatter, an image, a
    rasterized collection, a patch clipped to a circle, text at angles, a legend, 3-D axes."""
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle, Rectangle

    rng = np.random.default_rng(0)
    fig = Figure(figsize=(6.0, 3.0), dpi=100)
    ax = fig.add_subplot(1, 2, 1)
    ax.imshow(rng.random((6, 8)), extent=(0, 8, 0, 6), interpolation="nearest")
    ax.plot([0, 8], [0, 6], "o-", lw=1.5, label="line")
    ax.scatter(rng.random(50) * 8, rng.random(50) * 6, s=8, label="points")
    ax.scatter(rng.random(300) * 8, rng.random(300) * 6, s=3, rasterized=True)
    r = ax.add_patch(Rectangle((1, 1), 5, 3, alpha=0.4, ls="--"))
    r.set_clip_path(Circle((3, 3), 2, transform=ax.transData))
    ax.annotate("note", (4, 3), xytext=(5, 5), textcoords="offset points", rotation=30)
    ax.set_title("title")
    ax.set_xlabel("x (in)")
    ax.legend(loc="upper right")
    ax3 = fig.add_subplot(1, 2, 2, projection="3d")
    X, Y = np.meshgrid(np.linspace(0, 1, 6), np.linspace(0, 1, 6))
    ax3.plot_surface(X, Y, X * Y, rasterized=True)
    fig.suptitle("suptitle", x=0.01, ha="left")
    return fig


def _paths(svg: bytes) -> list[tuple[str, list[float]]]:
    """(group id, the numbers of its path's d) of every drawn path outside text and legends
    (whose frames are sized from the text's metrics), in order."""
    root = ET.fromstring(svg)
    out = []

    def walk(node, gid):
        for child in node:
            tag = child.tag.replace(SVG, "")
            if tag == "defs":
                continue
            if tag == "g":
                cid = child.get("id", gid)
                if cid.startswith(("text", "legend")):
                    continue
                walk(child, cid)
            elif tag == "path":
                out.append((gid, [float(v) for v in
                                  re.findall(r"-?\d+(?:\.\d+)?(?:e-?\d+)?", child.get("d"))]))

    walk(root, "")
    return out


def _savefig(fig_fn, fmt: str) -> bytes:
    with style():
        buf = io.BytesIO()
        fig_fn().savefig(buf, format=fmt, dpi=100, metadata={"Date": None} if fmt == "svg"
                         else None)
        return buf.getvalue()


def test_the_png_is_the_one_savefig_draws():
    from PIL import Image

    with style():
        png, _ = render_png_svg(_figure(), dpi=100)
    ours = np.asarray(Image.open(io.BytesIO(png)))
    theirs = np.asarray(Image.open(io.BytesIO(_savefig(_figure, "png"))))
    assert ours.shape == theirs.shape == (300, 600, 4)
    np.testing.assert_array_equal(ours, theirs)


def test_the_svg_draws_the_paths_savefig_draws():
    """Every path (lines, markers, patches, clip paths, axes, ticks) at the same place, to
    the SVG's rounding; only text is laid out with Agg's metrics instead of the SVG's."""
    with style():
        _, svg = render_png_svg(_figure(), dpi=100, svg_metadata={"Date": None})
    ours, theirs = _paths(svg), _paths(_savefig(_figure, "svg"))
    assert len(ours) == len(theirs) > 50
    for (ga, a), (gb, b) in zip(ours, theirs, strict=True):
        assert ga == gb
        np.testing.assert_allclose(a, b, atol=0.02, err_msg=ga)
    root = ET.fromstring(svg)
    assert root.get("width") == "432pt"  # 6 x 3 in
    assert root.get("height") == "216pt"
    assert len(root.findall(f".//{SVG}image")) == 3  # the image and the two rasterized artists
    texts = [g for g in root.iter(f"{SVG}g") if g.get("id", "").startswith("text")]
    assert len(texts) == len([g for g in ET.fromstring(_savefig(_figure, "svg")).iter(f"{SVG}g")
                              if g.get("id", "").startswith("text")])


def test_the_svg_places_text_as_savefig_does():
    """Each text's anchor within 1.5 points of savefig's: a centred or rotated text is placed
    from Agg's hinted metrics at 100 dpi, savefig's SVG from the outlines' own; the 9-point
    labels move by at most a stroke's width."""
    def anchors(svg):
        root = ET.fromstring(svg)
        out = []
        for g in root.iter(f"{SVG}g"):
            if g.get("id", "").startswith("text"):
                inner = g.find(f"{SVG}g")
                m = re.search(r"translate\(([-\d.e]+)(?: ([-\d.e]+))?\)", inner.get("transform"))
                out.append((float(m.group(1)), float(m.group(2) or 0)))
        return np.array(out)

    with style():
        _, svg = render_png_svg(_figure(), dpi=100, svg_metadata={"Date": None})
    np.testing.assert_allclose(anchors(svg), anchors(_savefig(_figure, "svg")), atol=1.5)


def test_a_drawing_call_it_does_not_pass_on_raises():
    tw = TwinRenderer(object(), object(), 100)
    with pytest.raises(NotImplementedError, match="draw_unknown"):
        tw.draw_unknown()
    with pytest.raises(NotImplementedError, match="start_filter"):
        tw.start_filter()


def test_a_figure_the_one_draw_cannot_take_is_saved_by_savefig_twice(tmp_path, monkeypatch):
    """Where the one-draw renderer meets what it does not know (another matplotlib's
    internals), the figure's files are still written: savefig's PNG and SVG."""
    from samm.report import _render, _twin

    def refuse(*args, **kwargs):
        raise NotImplementedError("TwinRenderer: draw_unknown is not drawn to both files")

    monkeypatch.setattr(_twin, "render_png_svg", refuse)
    with style():  # as the report draws its figures
        png = _render.save_figure_files(_figure(), tmp_path, "f")
    assert png == (tmp_path / "f.png").read_bytes()
    from PIL import Image

    ours = np.asarray(Image.open(io.BytesIO(png)))
    theirs = np.asarray(Image.open(io.BytesIO(_savefig(_figure, "png"))))
    np.testing.assert_array_equal(ours, theirs)
    assert _paths((tmp_path / "f.svg").read_bytes()) == _paths(_savefig(_figure, "svg"))


def _unit_edges(segments, step):
    """Each segment split into unit edges of length ``step``: a set of rounded endpoints."""
    out = set()
    for (x0, y0), (x1, y1) in np.asarray(segments):
        n = round(float(max(abs(x1 - x0), abs(y1 - y0)) / step))
        for k in range(n):
            a = (x0 + (x1 - x0) * k / n, y0 + (y1 - y0) * k / n)
            b = (x0 + (x1 - x0) * (k + 1) / n, y0 + (y1 - y0) * (k + 1) / n)
            out.add(tuple(sorted((tuple(np.round(a, 9)), tuple(np.round(b, 9))))))
    return out


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_merged_outline_is_the_cell_outline_in_fewer_segments(seed):
    rng = np.random.default_rng(seed)
    mask = rng.random((14, 17)) < 0.55
    mask[3:10, 4:12] = True  # a block: long straight runs
    xs, ys = 0.25 * np.arange(17) - 1.0, 0.25 * np.arange(14) + 2.0
    cells = cell_outline(mask, xs, ys, 0.25)
    merged = merged_outline(mask, xs, ys, 0.25)
    assert _unit_edges(merged, 0.25) == _unit_edges(cells, 0.25)
    assert len(_unit_edges(cells, 0.25)) == len(cells)  # the oracle's edges are unit edges
    assert len(merged) < len(cells)
    # runs are straight: horizontal or vertical
    d = merged[:, 1] - merged[:, 0]
    assert np.all((np.abs(d[:, 0]) < 1e-12) | (np.abs(d[:, 1]) < 1e-12))


def test_the_merged_outline_of_nothing_is_empty():
    mask = np.zeros((4, 5), dtype=bool)
    assert merged_outline(mask, np.arange(5.0), np.arange(4.0), 1.0).shape == (0, 2, 2)


def test_a_design_drawn_on_a_used_canvas_is_the_one_drawn_on_a_new_figure():
    """DesignCanvas: the figure of a design is the same bytes (PNG and SVG) whatever the
    canvas drew before -- the oracle is the design drawn alone on a new figure."""
    from samm.analysis.evaluation import evaluate
    from samm.designs import design_space
    from samm.plotting import DesignCanvas, design_figure
    from samm.study import load_study

    study = load_study(overrides=["workspace.h_step=0.8"])
    space = design_space(study)
    evs = [evaluate(space.mechanism(d), study.workspace) for d in (4061, 235)]
    def files(fig):
        return render_png_svg(fig, dpi=100, svg_metadata={"Date": None})

    with style():
        alone = [files(design_figure(ev, 0, title=f"d{k}")) for k, ev in enumerate(evs)]
        canvas = DesignCanvas()
        for order in ((0, 1), (1, 0)):
            for k in order:
                fig = design_figure(evs[k], 0, title=f"d{k}", canvas=canvas)
                assert fig is canvas.fig
                assert files(fig) == alone[k], (order, k)
    assert alone[0] != alone[1]
