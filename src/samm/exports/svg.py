"""The design's dimensioned drawing as SVG (hand-written): each view a panel, each dimension a
``<g class="dimension" data-value=...>``, each joint a ``<g class="joint">`` with its
coordinates."""

from __future__ import annotations

from xml.sax.saxutils import escape

import numpy as np

from ._geometry import DrawingView, _fmt

__all__ = ["svg_drawing"]


def svg_drawing(sheet: dict, views: list[DrawingView]) -> bytes:
    """The views as one SVG page (mm-free: drawing units scaled to fit, dimensions labelled in
    the study's unit); each dimension is a ``<g class="dimension" data-value=...>``."""
    unit = sheet["unit"]
    panel, margin, right, head = 460.0, 50.0, 130.0, 60.0
    parts = []
    for k, view in enumerate(views):
        coords = [np.array([[x, y]]) for _, x, y in view.points]
        coords += [np.asarray(o) for o in view.outlines] + [np.asarray(s) for s in view.lines]
        allp = np.concatenate(coords) if coords else np.zeros((1, 2))
        lo, hi = allp.min(axis=0), allp.max(axis=0)
        span = float(max(hi[0] - lo[0], hi[1] - lo[1], 1e-9))
        room = panel - margin - right  # the joints' labels run to the right
        scale = room / span
        ox = k * panel + margin + (room - (hi[0] - lo[0]) * scale) / 2
        oy = head + margin + (room + (hi[1] - lo[1]) * scale) / 2

        def tr(p, lo=lo, scale=scale, ox=ox, oy=oy):
            return (ox + (p[0] - lo[0]) * scale, oy - (p[1] - lo[1]) * scale)

        g = [f'<g class="view" data-title="{escape(view.title)}">',
             f'<text x="{k * panel + panel / 2:.2f}" y="{head - 10:.2f}" class="title"'
             f' text-anchor="middle">{escape(view.title)}</text>']
        centre = allp.mean(axis=0)
        for o in view.outlines:
            pts = " ".join(f"{x:.2f},{y:.2f}" for x, y in (tr(p) for p in o))
            g.append(f'<polygon class="outline" points="{pts}"/>')
        for s in view.lines:
            (x1, y1), (x2, y2) = tr(s[0]), tr(s[1])
            g.append(f'<line class="link" x1="{x1:.2f}" y1="{y1:.2f}" x2="{x2:.2f}"'
                     f' y2="{y2:.2f}"/>')
        for p1, p2, value, label in view.dimensions:
            a, b = np.array(tr(p1)), np.array(tr(p2))
            d = b - a
            length = float(np.hypot(*d)) or 1.0
            n = np.array([-d[1], d[0]]) / length
            mid_world = (np.asarray(p1) + np.asarray(p2)) / 2
            mid = np.array(tr(mid_world))
            away = np.array(tr(centre))
            if np.dot(mid - away, n) < 0:
                n = -n  # dimension lines outside the shape
            off = 18.0
            a2, b2 = a + n * off, b + n * off
            text = (f"{label} = " if label else "") + f"{_fmt(value)} {unit}"
            # clear of the dimension line: half the label's width across a steep line
            t = mid + n * (off + 8 + abs(n[0]) * 3.5 * len(text)) + np.array([0.0, 4.0])
            g.append(
                f'<g class="dimension" data-value="{value!r}" data-label="{escape(label)}">'
                f'<line class="ext" x1="{a[0]:.2f}" y1="{a[1]:.2f}" x2="{a2[0]:.2f}"'
                f' y2="{a2[1]:.2f}"/><line class="ext" x1="{b[0]:.2f}" y1="{b[1]:.2f}"'
                f' x2="{b2[0]:.2f}" y2="{b2[1]:.2f}"/>'
                f'<line class="dim" x1="{a2[0]:.2f}" y1="{a2[1]:.2f}" x2="{b2[0]:.2f}"'
                f' y2="{b2[1]:.2f}" marker-start="url(#arrow)" marker-end="url(#arrow)"/>'
                f'<text x="{t[0]:.2f}" y="{t[1]:.2f}" text-anchor="middle">{escape(text)}'
                f'</text></g>')
        for name, x, y in view.points:
            px, py = tr((x, y))
            g.append(f'<g class="joint" data-name="{escape(name)}" data-x="{x!r}"'
                     f' data-y="{y!r}"><circle cx="{px:.2f}" cy="{py:.2f}" r="4"/>'
                     f'<text x="{px + 7:.2f}" y="{py - 7:.2f}">{escape(name)} ({_fmt(x)},'
                     f' {_fmt(y)})</text></g>')
        g.append("</g>")
        parts.append("\n".join(g))
    width = panel * len(views)
    height = head + panel - right + margin + 40
    title = (f"{sheet['study']}, design {sheet['design_id']} ({sheet['mechanism_type']}):"
             f" {sheet['description']}; lengths in {unit}")
    svg = (f'<?xml version="1.0" encoding="UTF-8"?>\n'
           f'<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0f}" height="{height:.0f}"'
           f' viewBox="0 0 {width:.0f} {height:.0f}" data-unit="{escape(unit)}">\n'
           f'<title>{escape(title)}</title>\n'
           '<defs><marker id="arrow" viewBox="0 0 10 10" refX="5" refY="5" markerWidth="6"'
           ' markerHeight="6" orient="auto-start-reverse"><path d="M 0 0 L 10 5 L 0 10 z"/>'
           '</marker></defs>\n'
           '<style>text{font:12px sans-serif} .title{font-weight:bold}'
           ' .outline{fill:#eef3fb;stroke:#000;stroke-width:1.5} .link{stroke:#555;'
           'stroke-width:2} .dim,.ext{stroke:#c00;stroke-width:0.8} .dimension text{fill:#c00}'
           ' circle{fill:#fff;stroke:#000;stroke-width:1.5}</style>\n'
           f'<rect width="100%" height="100%" fill="white"/>\n'
           f'<text x="10" y="20">{escape(title)}</text>\n'
           + "\n".join(parts) + "\n</svg>\n")
    return svg.encode("utf-8")
