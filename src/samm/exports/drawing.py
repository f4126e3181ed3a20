"""The drawing model: the views of :mod:`samm.exports._geometry` laid out on one sheet, at one
scale, with every label placed; the SVG (:mod:`samm.exports.svg`) and the DXF
(:mod:`samm.exports.dxf`) are both written from it.

The sheet is ISO A3 landscape (420 x 297 mm). The scale is the largest of the standard series
(10:1, 5:1, 2:1, 1:1, 1:2, 1:5, 1:10, 1:20, 1:50, 1:100, ...) at which every view fits the
sheet above the title block, the views side by side (or the device below the base and the
plate); every view is at that one scale. The model is in the study's unit at true size (the
DXF's model space, 1 drawing unit = 1 study unit); the paper is the model times ``k`` mm per
unit (``k`` = the scale times the unit's millimetres). Text heights, arrows, the label margins
and (without ``[build] joint_diameter``) the joint circles are sizes on paper, in mm.

Labels are placed one by one, each at the first of its candidate places (around its joint;
beside its dimension line, the line moved outward as far as needed) whose box, estimated from
the text's characters, is clear of every label placed before, of every joint circle and of the
title block: no two labels overlap.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from datetime import date

import numpy as np

from ._geometry import DECIMALS, DrawingView, format_number

__all__ = ["PAPER", "SCALES", "Drawing", "layout_drawing", "scale_text"]

PAPER = ("A3", 420.0, 297.0)
"""The sheet: its name, width and height in mm (landscape)."""
MM_PER_UNIT = {"mm": 1.0, "cm": 10.0, "m": 1000.0, "in": 25.4}
SCALES = [(10, 1), (5, 1), (2, 1), (1, 1), (1, 2), (1, 5), (1, 10), (1, 20), (1, 50), (1, 100),
          (1, 200), (1, 500), (1, 1000)]
"""The standard scales (paper : true), largest first."""
TEXT_MM = 3.0  # label height on paper
TITLE_MM = 3.5  # view titles
BLOCK_MM = 2.5  # title-block text
JOINT_MM = 3.0  # joint circle diameter on paper without [build] joint_diameter
ARROW_MM = 2.5
BORDER_MM = 10.0
MARGIN_MM = 24.0  # around each view, for its labels and dimensions
DIM_OFFSET_MM = 6.0


def scale_text(scale: tuple[int, int]) -> str:
    """``"1:5"``, ``"2:1"``."""
    return f"{scale[0]}:{scale[1]}"


@dataclass
class Drawing:
    """The laid-out drawing, in model coordinates (the study's unit, true size).

    Attributes
    ----------
    unit, decimals : str, int
        The study's unit and the decimals every number is given to.
    scale : (int, int)
        Paper to true (``(1, 5)``: 1:5).
    k : float
        Paper millimetres per model unit.
    paper : (str, float, float)
    joint_radius : float
        The joint circles' radius (model units).
    joint_note : str
        What the joint circles' size is.
    polygons, lines : list of ndarray
        Closed outlines and open segments, layer-tagged: ``(layer, points)``.
    circles : list of (name, x, y, local_x, local_y, view)
        Joints and handle (``local_*``: the coordinates in the view's frame).
    dimensions : list of dict
        ``p1``, ``p2`` (placed), ``base`` (a point of the dimension line), ``value``, ``name``,
        ``text`` (what is shown), ``label`` (its index in ``texts``), ``view``.
    texts : list of dict
        ``text``, ``x``, ``y`` (centre, or left end with ``align`` "left"), ``h``, ``layer``,
        ``align``, ``kind`` (``joint``, ``dimension``, ``title``, ``block``).
    frame : list of ndarray
        The border and the title block's lines.
    views : list of (title, lo, hi)
        Each view's box (model coordinates).
    """

    unit: str
    decimals: int
    scale: tuple[int, int]
    k: float
    paper: tuple = PAPER
    joint_radius: float = 0.0
    joint_note: str = ""
    polygons: list = field(default_factory=list)
    lines: list = field(default_factory=list)
    circles: list = field(default_factory=list)
    dimensions: list = field(default_factory=list)
    texts: list = field(default_factory=list)
    frame: list = field(default_factory=list)
    views: list = field(default_factory=list)


_WIDE = {" ": 0.32, ".": 0.32, ",": 0.32, "(": 0.39, ")": 0.39, "-": 0.36, "=": 0.84,
         ":": 0.34, "i": 0.28, "l": 0.28, "j": 0.28, "I": 0.3, "m": 0.97, "w": 0.82, "M": 0.86,
         "W": 0.99, "_": 0.5, "/": 0.34}


def text_width(text: str, h: float) -> float:
    """A generous estimate of the width of ``text`` at height ``h`` in a sans-serif font
    (DejaVu Sans's advances, the widest common one)."""
    em = sum(_WIDE.get(c, 0.72 if c.isupper() else 0.64) for c in text)
    return 1.06 * em * h + 0.3 * h


def _box(t: dict, k: float) -> tuple[float, float, float, float]:
    """A text's box on paper (mm)."""
    h = t["h"] * k
    w = text_width(t["text"], h)
    x, y = t["x"] * k, t["y"] * k
    x0 = x if t["align"] == "left" else x - w / 2
    return (x0 - 0.8, y - 0.75 * h, x0 + w + 0.8, y + 0.75 * h)


def _clear(box, boxes, segments=()) -> bool:
    """Whether ``box`` overlaps none of ``boxes`` and crosses none of ``segments`` (paper)."""
    return (all(box[2] <= b[0] or b[2] <= box[0] or box[3] <= b[1] or b[3] <= box[1]
                for b in boxes) and not any(_crosses(box, a, b) for a, b in segments))


def _crosses(box, a, b) -> bool:
    """Whether the segment ``a``-``b`` meets ``box`` (Liang-Barsky clipping; a segment whose
    own box lies wholly to one side of ``box`` is answered first: it cannot meet it)."""
    ax, ay, bx, by = float(a[0]), float(a[1]), float(b[0]), float(b[1])
    if (ax < box[0] and bx < box[0]) or (ax > box[2] and bx > box[2]) \
            or (ay < box[1] and by < box[1]) or (ay > box[3] and by > box[3]):
        return False
    lo, hi = 0.0, 1.0
    d = (bx - ax, by - ay)
    for p, q in ((-d[0], ax - box[0]), (d[0], box[2] - ax), (-d[1], ay - box[1]),
                 (d[1], box[3] - ay)):
        if p == 0:
            if q < 0:
                return False
            continue
        t = q / p
        if p < 0:
            lo = max(lo, t)
        else:
            hi = min(hi, t)
        if lo > hi:
            return False
    return True


def _extent(view: DrawingView) -> tuple[np.ndarray, np.ndarray]:
    pts = [np.array([[x, y]]) for _, x, y, _ in view.points]
    pts += [np.asarray(o, dtype=float) for o in view.outlines]
    pts += [np.asarray(s, dtype=float) for s in view.lines]
    allp = np.concatenate(pts) if pts else np.zeros((1, 2))
    return allp.min(axis=0), allp.max(axis=0)


def _arrangements(n: int) -> list[list[list[int]]]:
    rows = [[list(range(n))]]
    if n >= 3:
        rows.append([list(range(n - 1)), [n - 1]])
    return rows


def _fit(sizes, k: float, area) -> list[list[int]] | None:
    """The first arrangement of the views (rows of indices) that fits ``area`` (w, h mm)."""
    for rows in _arrangements(len(sizes)):
        width = max(sum(sizes[i][0] * k + 2 * MARGIN_MM for i in row) for row in rows)
        height = sum(max(sizes[i][1] * k for i in row) + 2 * MARGIN_MM for row in rows)
        if width <= area[0] and height <= area[1]:
            return rows
    return None


def _title_rows(sheet: dict, scale, joint_note: str, decimals: int) -> list[tuple[str, str]]:
    from .. import __version__

    unit = sheet["unit"]
    return [("study", str(sheet["study"])),
            ("design", f"{sheet['design_id']} ({sheet['mechanism_type']})"),
            ("unit", f"{unit}; angles in degrees"),
            ("dimensions", f"to {format_number(10.0 ** -decimals, decimals)} {unit}"),
            ("scale", f"{scale_text(scale)} on {PAPER[0]}"),
            ("joints", joint_note),
            ("date", date.today().isoformat()),
            ("samm", str(__version__))]


def layout_drawing(sheet: dict, views: list[DrawingView]) -> Drawing:
    """Lay ``views`` out on one sheet at one standard scale, with a title block and every
    label placed clear of the others (the module docstring)."""
    unit = sheet["unit"]
    decimals = DECIMALS.get(unit, 3)
    mm = MM_PER_UNIT.get(unit, 1.0)
    build = sheet.get("build") or {}
    dia = build.get("joint_diameter")
    _, pw, ph = PAPER
    block_h = 8 * 5.0 + 6.0
    area = (pw - 2 * BORDER_MM, ph - 2 * BORDER_MM - block_h - 4.0)
    ext = [_extent(v) for v in views]
    sizes = [np.maximum(hi - lo, 0.0) + (dia or 0.0) for lo, hi in ext]
    chosen = None
    for num, den in SCALES:
        rows = _fit(sizes, num / den * mm, area)
        if rows is not None:
            chosen = ((num, den), rows)
            break
    if chosen is None:
        chosen = (SCALES[-1], _arrangements(len(views))[-1])
    scale, rows = chosen
    k = scale[0] / scale[1] * mm
    if dia:
        joint_r = dia / 2
        note = f"circles at joint_diameter {format_number(dia, decimals)} {unit} ([build])"
    else:
        joint_r = JOINT_MM / 2 / k
        note = f"circles {format_number(JOINT_MM, 1)} mm on paper (no [build] joint_diameter)"
    drw = Drawing(unit, decimals, scale, k, PAPER, joint_r, note)

    # the views' boxes on paper, rows from the top, each row centred
    shifts = [None] * len(views)
    top = ph - BORDER_MM - 2.0
    for row in rows:
        row_h = max(sizes[i][1] * k for i in row) + 2 * MARGIN_MM
        row_w = sum(sizes[i][0] * k + 2 * MARGIN_MM for i in row)
        x = BORDER_MM + (area[0] - row_w) / 2
        for i in row:
            w, h = sizes[i] * k
            lo = ext[i][0] - (dia or 0.0) / 2
            box_x, box_y = x + MARGIN_MM, top - MARGIN_MM - (row_h - 2 * MARGIN_MM + h) / 2
            shifts[i] = np.array([box_x, box_y]) / k - lo
            x += w + 2 * MARGIN_MM
        top -= row_h

    obstacles: list = []
    segments: list = []  # on paper: every outline edge, link and dimension line
    block = _title_block(drw, sheet, scale, note, decimals, block_h)
    obstacles.append(block)
    for i, view in enumerate(views):
        s = shifts[i]
        lo, hi = ext[i][0] + s, ext[i][1] + s
        drw.views.append((view.title, lo, hi))
        title = {"text": view.title, "x": (lo[0] + hi[0]) / 2,
                 "y": hi[1] + (joint_r * k + MARGIN_MM - 6.0) / k, "h": TITLE_MM / k,
                 "layer": "TEXT", "align": "center", "kind": "title"}
        drw.texts.append(title)
        obstacles.append(_box(title, k))
        for o in view.outlines:
            o = np.asarray(o, dtype=float) + s
            drw.polygons.append(("OUTLINE", o))
            segments += [(o[j] * k, o[(j + 1) % len(o)] * k) for j in range(len(o))]
        for seg in view.lines:
            seg = np.asarray(seg, dtype=float) + s
            drw.lines.append(("LINKS", seg))
            segments.append((seg[0] * k, seg[1] * k))
        for name, x, y, _ in view.points:
            px, py = x + s[0], y + s[1]
            drw.circles.append((name, px, py, x, y, i))
            r = joint_r * k
            obstacles.append((px * k - r, py * k - r, px * k + r, py * k + r))
    for i, view in enumerate(views):
        s = shifts[i]
        centre = (ext[i][0] + ext[i][1]) / 2 + s
        for p1, p2, value, name in view.dimensions:
            _place_dimension(drw, obstacles, segments, np.asarray(p1) + s,
                             np.asarray(p2) + s, value, name, centre, i)
    for i, view in enumerate(views):
        s = shifts[i]
        for name, x, y, coords in view.points:
            text = (f"{name} ({format_number(x, decimals)}, {format_number(y, decimals)})"
                    if coords else name)
            _place_joint_label(drw, obstacles, segments, text, np.array([x, y]) + s)
    return drw


def _title_block(drw: Drawing, sheet, scale, note, decimals, block_h):
    """The border and the title block (bottom right); returns the block's box on paper."""
    k = drw.k
    _, pw, ph = PAPER
    b = BORDER_MM
    drw.frame.append(np.array([[b, b], [pw - b, b], [pw - b, ph - b], [b, ph - b]]) / k)
    rows = _title_rows(sheet, scale, note, decimals)
    key_w = 24.0
    val_w = max(text_width(v, BLOCK_MM) for _, v in rows) + 4.0
    w = key_w + val_w
    x0, y0 = pw - b - w, b
    head = block_h - 5.0 * len(rows)
    drw.frame.append(np.array([[x0, y0], [x0 + w, y0], [x0 + w, y0 + block_h],
                               [x0, y0 + block_h]]) / k)
    drw.texts.append({"text": f"{sheet['study']}: design {sheet['design_id']}",
                      "x": (x0 + 2.0) / k, "y": (y0 + block_h - head / 2) / k,
                      "h": TITLE_MM / k, "layer": "TEXT", "align": "left", "kind": "block"})
    for j, (key, value) in enumerate(rows):
        y = y0 + block_h - head - 5.0 * j
        drw.frame.append(np.array([[x0, y], [x0 + w, y]]) / k)
        for text, x in ((key, x0 + 2.0), (value, x0 + key_w + 2.0)):
            drw.texts.append({"text": text, "x": x / k, "y": (y - 2.5) / k, "h": BLOCK_MM / k,
                              "layer": "TEXT", "align": "left", "kind": "block"})
    drw.frame.append(np.array([[x0 + key_w, y0], [x0 + key_w, y0 + block_h - head]]) / k)
    return (x0 - 1.0, y0, pw, y0 + block_h + 1.0)


def _inside(box) -> bool:
    _, pw, ph = PAPER
    return (box[0] >= BORDER_MM and box[2] <= pw - BORDER_MM and box[1] >= BORDER_MM
            and box[3] <= ph - BORDER_MM)


def _place_joint_label(drw: Drawing, obstacles: list, segments: list, text: str,
                       p: np.ndarray) -> None:
    k = drw.k
    h = TEXT_MM
    w = text_width(text, h)
    r = drw.joint_radius * k + 0.8
    label = {"text": text, "x": 0.0, "y": 0.0, "h": h / k, "layer": "TEXT", "align": "center",
             "kind": "joint"}
    fallback = None
    # near the joint clear of every line, else near it across lines, else farther out
    for ring, avoid in [(j, segments) for j in range(3)] + [(j, ()) for j in range(3)] \
            + [(j, segments) for j in range(3, 12)]:
        for deg in (45, 135, -45, -135, 0, 180, 90, -90):
            c, sn = math.cos(math.radians(deg)), math.sin(math.radians(deg))
            d = r + ring * 0.8 * h
            cx = p[0] * k + c * d + (np.sign(c) * w / 2 if abs(c) > 0.1 else 0.0)
            cy = p[1] * k + sn * d + (np.sign(sn) * 0.7 * h if abs(sn) > 0.1 else 0.0)
            label["x"], label["y"] = cx / k, cy / k
            box = _box(label, k)
            fallback = fallback or (cx, cy)
            if _inside(box) and _clear(box, obstacles, avoid):
                drw.texts.append(label)
                obstacles.append(box)
                return
    label["x"], label["y"] = fallback[0] / k, fallback[1] / k  # pragma: no cover
    drw.texts.append(label)
    obstacles.append(_box(label, k))


def _place_dimension(drw: Drawing, obstacles: list, segments: list, p1, p2, value: float,
                     name: str, centre, view: int) -> None:
    k = drw.k
    d = p2 - p1
    u = d / np.hypot(*d)
    n = np.array([-u[1], u[0]])
    if np.dot((p1 + p2) / 2 - centre, n) < 0:
        n = -n  # the dimension outside the shape
    text = f"{name} = {format_number(value, drw.decimals)}" if name else \
        format_number(value, drw.decimals)
    h = TEXT_MM
    w = text_width(text, h)
    along = 0.5 * (abs(n[0]) * (w + 1.6) + abs(n[1]) * 1.5 * h)
    label = {"text": text, "x": 0.0, "y": 0.0, "h": h / k, "layer": "TEXT", "align": "center",
             "kind": "dimension"}
    placed = None
    texts = [_box(t, k) for t in drw.texts]  # the labels this one's lines must not cross
    # strict: clear of labels, joints and lines, its own lines crossing no label; then only
    # clear of labels and joints; then only of labels (never on another label)
    for level in range(3):
        for step in range(40):
            off = DIM_OFFSET_MM + step * 1.6 * h / 2
            for t in (0.5, 0.35, 0.65, 0.2, 0.8):
                mid = (p1 + t * d) * k + n * (off + 1.0 + along)
                label["x"], label["y"] = mid[0] / k, mid[1] / k
                box = _box(label, k)
                a, b = p1 * k + n * off, p2 * k + n * off
                own = [(a, b), (p1 * k + n * 0.8, a + n * 1.5),
                       (p2 * k + n * 0.8, b + n * 1.5)]
                if not _inside(box) or not _clear(box, texts if level == 2 else obstacles,
                                                  segments if level == 0 else ()):
                    continue
                if level == 0 and any(_crosses(o, *seg) for o in [*texts, box] for seg in own):
                    continue
                placed = off
                break
            if placed is not None:
                break
        if placed is not None:
            break
    if placed is None:  # pragma: no cover - a sheet too full: the first place
        placed = DIM_OFFSET_MM
        mid = (p1 + 0.5 * d) * k + n * (placed + 1.0 + along)
        label["x"], label["y"] = mid[0] / k, mid[1] / k
    obstacles.append(_box(label, k))
    a, b = p1 * k + n * placed, p2 * k + n * placed
    segments += [(a, b), (p1 * k, a), (p2 * k, b)]
    drw.texts.append(label)
    drw.dimensions.append({"p1": p1, "p2": p2, "base": p1 + n * placed / k, "value": value,
                           "name": name, "text": text, "label": len(drw.texts) - 1,
                           "normal": n, "view": view})
