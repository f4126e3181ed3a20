"""The design's drawing as SVG, written from the drawing model (:mod:`samm.exports.drawing`),
the one the DXF is written from: an A3 sheet in millimetres (``width="420mm"``, one user unit
= 1 mm on paper) at the stated scale, each dimension a ``<g class="dimension" data-value=...>``,
each joint a ``<g class="joint">`` with its coordinates in its view's frame."""

from __future__ import annotations

import numpy as np

from ._geometry import DrawingView
from .drawing import Drawing, layout_drawing, scale_text

__all__ = ["svg_drawing"]


def escape(text: str) -> str:
    """``&``, ``<`` and ``>`` as XML entities, as :func:`xml.sax.saxutils.escape` writes them
    (without importing it: it brings :mod:`urllib.request`, tens of milliseconds of start-up)."""
    return text.replace("&", "&amp;").replace(">", "&gt;").replace("<", "&lt;")

_STYLE = ("text{font-family:'DejaVu Sans',Arial,Helvetica,sans-serif;fill:#000}"
          " .outline{fill:#eef3fb;stroke:#000;stroke-width:0.5} .link{stroke:#444;"
          "stroke-width:0.7;stroke-linecap:round} .frame{fill:none;stroke:#000;"
          "stroke-width:0.35} .dim,.ext{stroke:#c00;stroke-width:0.25;fill:none}"
          " .dimension text{fill:#c00} circle{fill:#fff;stroke:#000;stroke-width:0.35}"
          " .title{font-weight:bold}")


def _f(v: float) -> str:
    return f"{v:.3f}".rstrip("0").rstrip(".")


def svg_drawing(sheet: dict, views: list[DrawingView] | Drawing) -> bytes:
    """The drawing as one SVG page (A3, millimetres, at the drawing's scale).

    Parameters
    ----------
    sheet : dict
        The design sheet (:func:`samm.exports.design_sheet`).
    views : list of DrawingView, or Drawing
        The views (laid out here by :func:`samm.exports.drawing.layout_drawing`) or a drawing
        already laid out (the one the DXF is written from).
    """
    drw = views if isinstance(views, Drawing) else layout_drawing(sheet, views)
    k = drw.k
    name, pw, ph = drw.paper

    def xy(p) -> tuple[str, str]:
        return _f(float(p[0]) * k), _f(ph - float(p[1]) * k)

    out = []
    for poly in drw.frame:
        pts = " ".join(",".join(xy(p)) for p in poly)
        tag = "polygon" if len(poly) > 2 else "polyline"
        out.append(f'<{tag} class="frame" points="{pts}"/>')
    for _, poly in drw.polygons:
        pts = " ".join(",".join(xy(p)) for p in poly)
        out.append(f'<polygon class="outline" points="{pts}"/>')
    for _, seg in drw.lines:
        (x1, y1), (x2, y2) = xy(seg[0]), xy(seg[1])
        out.append(f'<line class="link" x1="{x1}" y1="{y1}" x2="{x2}" y2="{y2}"/>')
    r = _f(drw.joint_radius * k)
    for jname, px, py, lx, ly, view in drw.circles:
        cx, cy = xy((px, py))
        out.append(f'<g class="joint" data-name="{escape(jname)}" data-x="{lx!r}"'
                   f' data-y="{ly!r}" data-view="{view}"><circle cx="{cx}" cy="{cy}"'
                   f' r="{r}"/></g>')
    labels = {d["label"] for d in drw.dimensions}
    for d in drw.dimensions:
        p1, p2, base, n = d["p1"], d["p2"], d["base"], d["normal"]
        off = float(np.dot(base - p1, n))
        a2, b2 = p1 + n * off, p2 + n * off
        over = n * (1.5 / k)  # the extension lines run 1.5 mm past the dimension line
        gap = n * (0.8 / k)
        t = drw.texts[d["label"]]
        parts = [f'<g class="dimension" data-value="{d["value"]!r}"'
                 f' data-label="{escape(d["name"])}" data-view="{d["view"]}">']
        for p, q in ((p1 + gap, a2 + over), (p2 + gap, b2 + over)):
            (x1, y1), (x2, y2) = xy(p), xy(q)
            parts.append(f'<line class="ext" x1="{x1}" y1="{y1}" x2="{x2}" y2="{y2}"/>')
        (x1, y1), (x2, y2) = xy(a2), xy(b2)
        parts.append(f'<line class="dim" x1="{x1}" y1="{y1}" x2="{x2}" y2="{y2}"'
                     ' marker-start="url(#arrow)" marker-end="url(#arrow)"/>')
        parts.append(_text(t, xy, k) + "</g>")
        out.append("".join(parts))
    for i, t in enumerate(drw.texts):
        if i not in labels:
            out.append(_text(t, xy, k))
    title = (f"{sheet['study']}, design {sheet['design_id']} ({sheet['mechanism_type']}):"
             f" {sheet['description']}; lengths in {drw.unit}, scale {scale_text(drw.scale)}")
    svg = (f'<?xml version="1.0" encoding="UTF-8"?>\n'
           f'<svg xmlns="http://www.w3.org/2000/svg" width="{pw:g}mm" height="{ph:g}mm"'
           f' viewBox="0 0 {pw:g} {ph:g}" data-unit="{escape(drw.unit)}"'
           f' data-scale="{scale_text(drw.scale)}" data-paper="{name}">\n'
           f'<title>{escape(title)}</title>\n'
           '<defs><marker id="arrow" viewBox="0 0 10 10" refX="10" refY="5" markerWidth="2.5"'
           ' markerHeight="2.5" markerUnits="userSpaceOnUse" orient="auto-start-reverse">'
           '<path d="M 0 1.5 L 10 5 L 0 8.5 z" fill="#c00"/></marker></defs>\n'
           f'<style>{_STYLE}</style>\n'
           '<rect width="100%" height="100%" fill="white"/>\n'
           + "\n".join(out) + "\n</svg>\n")
    return svg.encode("utf-8")


def _text(t: dict, xy, k: float) -> str:
    x, y = xy((t["x"], t["y"]))
    anchor = "start" if t["align"] == "left" else "middle"
    cls = ' class="title"' if t["kind"] == "title" else ""
    return (f'<text x="{x}" y="{y}" font-size="{_f(t["h"] * k)}" text-anchor="{anchor}"'
            f' dominant-baseline="central" data-kind="{t["kind"]}"{cls}>'
            f'{escape(t["text"])}</text>')
