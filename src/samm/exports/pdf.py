"""The design's drawing as PDF, written from the drawing model (:mod:`samm.exports.drawing`),
the one the SVG and the DXF are written from: the same A3 sheet at the same scale, every line,
joint, dimension and label where the SVG has it, printable at 100 % to measure true.

Drawn with matplotlib's PDF backend (the ``plot`` extra), without pyplot: no window, no global
state. matplotlib is imported only when a PDF is asked for.
"""

from __future__ import annotations

import io

import numpy as np

from ._geometry import DrawingView
from .drawing import Drawing, layout_drawing, scale_text
from .sheet import ExportError

__all__ = ["PDF_EXTRA", "pdf_drawing", "require_matplotlib"]

PDF_EXTRA = "plot"
"""The optional extra that brings matplotlib (``pip install 'samm[plot]'``)."""
_MM_PER_INCH = 25.4
_PT_PER_MM = 72.0 / 25.4
_RED = "#cc0000"


def require_matplotlib():
    """Import matplotlib, or raise :class:`ExportError` naming the extra that brings it."""
    try:
        import matplotlib
    except ImportError:
        raise ExportError(f"the PDF drawing needs matplotlib: pip install 'samm[{PDF_EXTRA}]'"
                          " (or export without it: no --pdf)") from None
    return matplotlib


def pdf_drawing(sheet: dict, views: list[DrawingView] | Drawing) -> bytes:
    """The drawing as a one-page PDF (A3 landscape, at the drawing's scale).

    Parameters
    ----------
    sheet : dict
        The design sheet (:func:`samm.exports.design_sheet`).
    views : list of DrawingView, or Drawing
        The views (laid out here) or the drawing already laid out (the one the SVG and the
        DXF are written from).

    Returns
    -------
    bytes
        The PDF; its metadata's title names the study, the design, the unit and the scale.
    """
    require_matplotlib()
    from matplotlib.backends.backend_pdf import FigureCanvasPdf
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle, FancyArrowPatch, Polygon

    drw = views if isinstance(views, Drawing) else layout_drawing(sheet, views)
    k = drw.k
    name, pw, ph = drw.paper
    fig = Figure(figsize=(pw / _MM_PER_INCH, ph / _MM_PER_INCH))
    FigureCanvasPdf(fig)
    ax = fig.add_axes((0.0, 0.0, 1.0, 1.0))
    ax.set_xlim(0.0, pw)
    ax.set_ylim(0.0, ph)  # paper millimetres, y up (the model's own direction)
    ax.set_axis_off()

    def mm(p) -> np.ndarray:
        return np.asarray(p, dtype=np.float64) * k

    lw = _PT_PER_MM  # a line width of 1 mm, in points
    for poly in drw.frame:
        pts = mm(poly)
        ax.add_patch(Polygon(pts, closed=len(poly) > 2, fill=False, lw=0.35 * lw, ec="black"))
    for _, poly in drw.polygons:
        ax.add_patch(Polygon(mm(poly), closed=True, fc="#eef3fb", ec="black", lw=0.5 * lw))
    for _, seg in drw.lines:
        s = mm(seg)
        ax.plot(s[:, 0], s[:, 1], color="#444444", lw=0.7 * lw, solid_capstyle="round")
    for _, px, py, *_ in drw.circles:
        ax.add_patch(Circle((px * k, py * k), drw.joint_radius * k, fc="white", ec="black",
                            lw=0.35 * lw, zorder=3))
    for d in drw.dimensions:
        p1, p2, base, n = d["p1"], d["p2"], d["base"], d["normal"]
        off = float(np.dot(base - p1, n))
        a2, b2 = p1 + n * off, p2 + n * off
        over, gap = n * (1.5 / k), n * (0.8 / k)
        for p, q in ((p1 + gap, a2 + over), (p2 + gap, b2 + over)):
            e = mm([p, q])
            ax.plot(e[:, 0], e[:, 1], color=_RED, lw=0.25 * lw)
        ax.add_patch(FancyArrowPatch(tuple(mm(a2)), tuple(mm(b2)), arrowstyle="<|-|>",
                                     mutation_scale=2.5 * _PT_PER_MM, color=_RED,
                                     lw=0.25 * lw, shrinkA=0, shrinkB=0))
    labels = {d["label"] for d in drw.dimensions}
    for i, t in enumerate(drw.texts):
        ax.text(t["x"] * k, t["y"] * k, t["text"], fontsize=t["h"] * k * _PT_PER_MM,
                ha="left" if t["align"] == "left" else "center", va="center",
                family="DejaVu Sans", color=_RED if i in labels else "black",
                fontweight="bold" if t["kind"] == "title" else "normal", zorder=4)
    title = (f"{sheet['study']}, design {sheet['design_id']} ({sheet['mechanism_type']}):"
             f" {sheet['description']}; lengths in {drw.unit}, scale {scale_text(drw.scale)}")
    buf = io.BytesIO()
    fig.savefig(buf, format="pdf", metadata={"Title": title, "Creator": "samm",
                                             "Subject": f"{name} sheet"})
    return buf.getvalue()
