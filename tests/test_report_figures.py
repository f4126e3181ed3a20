"""The report's figure fixes: labels that do not overlap, one colour scale across the kept
designs, the chosen workspace outlined on the fixed-phi map, a page legible when printed."""

from __future__ import annotations

import math

import numpy as np
import pytest

from _tools import chromium, require_or_skip
from samm.analysis.evaluation import evaluate
from samm.study import load_study

pytest.importorskip("matplotlib")

from samm.plotting import cell_outline, design_figure, fixed_phi_figure
from samm.report.figures import place_labels, style


@pytest.fixture(scope="module")
def ev():
    study = load_study(overrides=["workspace.h_step=0.4"])
    return evaluate(study.mechanism, study.workspace)


def _overlap(a, b) -> bool:
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def test_labels_of_close_points_do_not_overlap():
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    rng = np.random.default_rng(3)
    x = np.concatenate([rng.normal(5, 0.4, 10), [1.0, 9.0]])
    y = np.concatenate([rng.normal(5, 0.4, 10), [1.0, 9.0]])
    fig = Figure(figsize=(4, 4))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    ax.scatter(x, y, s=46, marker="D")
    ax.set_xlim(0, 10)
    ax.set_ylim(0, 10)
    texts = [f"#{i + 1}" for i in range(len(x))]
    labels = place_labels(ax, x, y, texts, fontsize=7)
    renderer = fig.canvas.get_renderer()
    boxes = [t.get_window_extent(renderer) for t in labels]
    assert [t.get_text() for t in labels] == texts
    for i in range(len(boxes)):
        for k in range(i + 1, len(boxes)):
            assert not _overlap(boxes[i], boxes[k]), (texts[i], texts[k])
    # a label stays next to its point (within 25 points)
    pts = ax.transData.transform(np.column_stack([x, y]))
    for b, (px, py) in zip(boxes, pts, strict=True):
        cx, cy = (b.x0 + b.x1) / 2, (b.y0 + b.y1) / 2
        assert np.hypot(cx - px, cy - py) < 25 * fig.dpi / 72


def test_naive_labels_would_overlap():
    """The oracle of the test above fails for the old placement (one fixed offset)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(4, 4))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    ax.set_xlim(0, 10)
    ax.set_ylim(0, 10)
    a = ax.annotate("#1", (5, 5), xytext=(4, 3), textcoords="offset points", fontsize=7)
    b = ax.annotate("#2", (5.05, 5.02), xytext=(4, 3), textcoords="offset points", fontsize=7)
    r = fig.canvas.get_renderer()
    assert _overlap(a.get_window_extent(r), b.get_window_extent(r))
    c = place_labels(ax, [5, 5.05], [5, 5.02], ["#1", "#2"])
    assert not _overlap(c[0].get_window_extent(r), c[1].get_window_extent(r))


def test_one_colour_scale_across_designs(ev):
    from samm.report import shared_scale_of
    from samm.report._render import DesignTask
    from samm.workspaces.characteristics import Units

    j = 0
    with style():
        own = design_figure(ev, j)
        shared = design_figure(ev, j, scale=(0.0, 5.0))
    mask = ev.labels == ev.workspaces.label[j]
    v = np.abs(ev.map.values[mask])
    assert own.axes[0].images[0].get_clim() == pytest.approx((v.min(), v.max()))
    assert shared.axes[0].images[0].get_clim() == (0.0, 5.0)
    assert "one scale for every kept design" in shared.axes[3].get_ylabel()
    tasks = [DesignTask("a", "a", ev, k, Units(), "") for k in range(len(ev.workspaces))]
    lo = min(np.abs(ev.map.values[ev.labels == ev.workspaces.label[k]]).min()
             for k in range(len(ev.workspaces)))
    hi = max(np.abs(ev.map.values[ev.labels == ev.workspaces.label[k]]).max()
             for k in range(len(ev.workspaces)))
    assert shared_scale_of(tasks) == (lo, hi)


def test_the_fixed_phi_map_outlines_the_chosen_workspace(ev):
    import math

    from matplotlib.collections import LineCollection

    with style():
        fig = fixed_phi_figure(ev.mechanism, 0.5 * (ev.map.phis[0] + ev.map.phis[-1]),
                               ev.map.step, workspace=(ev, 0))
    ax = fig.axes[0]
    mask = ev.labels == ev.workspaces.label[0]
    want = cell_outline(mask, ev.map.xs, ev.map.ys, ev.map.step)
    got = [c for c in ax.collections if isinstance(c, LineCollection)
           and len(c.get_segments()) == len(want)]
    assert got, "no outline of the workspace"
    np.testing.assert_allclose(np.array(got[0].get_segments()), want)
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "chosen workspace (whole φ range)" in labels
    assert "singular curve (ω = 0)" in labels
    assert math.isfinite(ev.workspaces.area[0])


@pytest.mark.slow  # drives Chromium
def test_the_page_is_legible_when_printed(tmp_path):
    """Printed (print media, A4: 186 mm = 703 px between the margins), nothing runs past the
    page's width (a wide table would be cut), the smallest text is at least 6.5 pt, and
    Chromium prints a PDF of several pages."""
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        sync_playwright = None
    exe = chromium()
    if sync_playwright is None or exe is None:
        require_or_skip("needs Playwright and Chromium")
    from samm.report import write_report
    from samm.runs import run_study

    run = tmp_path / "run"
    run_study(load_study(overrides=["workspace.h_step=0.8", "workspace.final_h_step=0.4",
                                    "design.q_step=2.2", "design.r_step=4.4",
                                    "selection.thresholds={area={min=4.0}}"]), run,
              progress=False)
    page_path = write_report(run, figures=False)
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=exe, args=["--no-sandbox"])
        pg = b.new_page(viewport={"width": 703, "height": 1000})
        pg.goto(page_path.as_uri())
        pg.emulate_media(media="print")
        width = pg.evaluate("document.documentElement.clientWidth")
        over = pg.evaluate("""() => [...document.querySelectorAll('table, figure, .funnel')]
            .filter(e => e.getBoundingClientRect().right > document.documentElement.clientWidth
                    + 1).map(e => e.tagName + '.' + e.className)""")
        smallest = pg.evaluate("""() => Math.min(...[...document.querySelectorAll(
            'td, th, p, li, figcaption')].filter(e => e.offsetParent)
            .map(e => parseFloat(getComputedStyle(e).fontSize)))""")
        hidden = pg.evaluate("getComputedStyle(document.querySelector('nav.toc')).display")
        pdf = pg.pdf(format="A4")
        b.close()
    assert width == 703
    assert over == []
    assert smallest * 72 / 96 >= 6.5
    assert hidden == "none"
    assert pdf.startswith(b"%PDF")
    assert pdf.count(b"/Type /Page") - pdf.count(b"/Type /Pages") >= 2


def test_the_fixed_phi_legend_hides_no_base_joint():
    """The legend takes a corner free of the base joints: harris2010's top design (4061:
    Q = (13.2, 0), R = (8.8, 11)) has base R in the upper right, where plot_fixed_phi_map puts
    the legend."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from samm.designs import design_space
    from samm.plotting.device import _any_pose

    mech = design_space(load_study()).mechanism(4061)
    bases = mech.drawing(_any_pose(mech)).bases
    assert tuple(bases[2]) == pytest.approx((8.8, 11.0))
    with style():
        fig = fixed_phi_figure(mech, math.radians(45.0), 0.4)
    FigureCanvasAgg(fig).draw()
    ax = fig.axes[0]
    box = ax.get_legend().get_window_extent()
    for x, y in ax.transData.transform(bases):
        assert not (box.x0 - 6 <= x <= box.x1 + 6 and box.y0 - 6 <= y <= box.y1 + 6), (x, y)


# ------------------------------------------- a mechanism without an orientation says no φ
def _svg_text(fig) -> str:
    """Every text of a figure: its SVG's text elements (text kept as text) and its artists'."""
    import io
    import re

    import matplotlib as mpl
    import matplotlib.pyplot as plt

    buf = io.StringIO()
    with mpl.rc_context({"svg.fonttype": "none"}):
        fig.savefig(buf, format="svg")
    texts = [t.get_text() for t in fig.findobj(mpl.text.Text)]
    plt.close(fig)
    svg = re.findall(r"<text\b[^>]*>(.*?)</text>", buf.getvalue(), flags=re.DOTALL)
    assert svg  # the SVG holds its text as text
    return " ".join([*svg, *texts])


def _says_phi(text: str) -> bool:
    """Whether ``text`` names the angle: φ, or the word phi (not inside "graphics")."""
    import re

    return "φ" in text or re.search(r"(?<![a-z])phi", text.lower()) is not None


def _five_bar():
    from samm.designs import design_space

    study = load_study(preset="haply-2diy", overrides=['workspace.layers=["force"]'])
    return evaluate(design_space(study).mechanism(1), study.workspace), study


def test_the_five_bar_figures_say_nothing_of_phi():
    from samm.plotting import force_figure
    from samm.workspaces.characteristics import Units

    ev5, _ = _five_bar()
    assert not ev5.mechanism.has_orientation
    units = Units(length="m", det_j_length_power=2)
    with style():
        texts = {"design": _svg_text(design_figure(ev5, 0, units=units, title="five-bar")),
                 "fixed": _svg_text(fixed_phi_figure(ev5.mechanism, 0.0, ev5.map.step,
                                                     unit="m", title="five-bar",
                                                     workspace=(ev5, 0))),
                 "force": _svg_text(force_figure(ev5, 0, units=units, title="five-bar"))}
    for name, text in texts.items():
        assert not _says_phi(text), (name, text)
    assert "(c) device at (" in texts["design"]


def test_the_rpr3_figures_still_name_phi(ev):
    with style():
        text = _svg_text(design_figure(ev, 0, title="3-RPR"))
    assert _says_phi(text)
    assert "φ = " in text
    assert "mean over the φ range" in text


def test_the_five_bar_export_sheet_says_nothing_of_phi(tmp_path):
    from samm.exports import export_design
    from samm.runs import run_study

    study = load_study(preset="haply-2diy", overrides=[
        "design.vary={d={start=0.01,stop=0.02,step=0.01},L1=[0.06,0.07]}"])
    run_study(study, tmp_path / "run", progress=False)
    result = export_design(tmp_path / "run", 0, tmp_path / "out", dxf=False)
    assert set(result.files) >= {"json", "csv", "svg"}
    for kind, path in result.files.items():
        text = path.read_text("utf-8")
        assert not _says_phi(text), (kind, text)
    assert "phi_min" not in result.sheet["workspace"]
    assert list(result.sheet["reference_pose"]) == ["x", "y"]
