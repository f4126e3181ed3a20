"""The drawing's views, in the study's unit, shared by the SVG (:mod:`samm.exports.svg`) and
the DXF (:mod:`samm.exports.dxf`) through one layout (:mod:`samm.exports.drawing`).

The views: the base (its joints with their coordinates, the distances between them), the plate
in its frame (joints, handle H, sides, the handle offset) when the mechanism has one, and the
device at the reference pose with every link drawn (every leg, the 3-RRR's proximal and distal
links, the 3-PRR's rails), each link whose length is a constant of the design dimensioned once
under its key's name. Points that coincide (two pivots at one place: Q = P, a five-bar with
d = 0) are one point named by both (``"P = Q"``); a zero-length distance is not dimensioned.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["DECIMALS", "DrawingView", "drawing_views", "format_number"]

DECIMALS = {"mm": 2, "cm": 3, "m": 4, "in": 3}
"""Decimal places of every number on the drawing, by the study's unit (0.01 mm, 0.001 in)."""


def format_number(value: float, decimals: int) -> str:
    """``value`` rounded to ``decimals`` places, trailing zeros dropped, never ``-0``
    (as a DXF dimension with DIMDEC = ``decimals`` and DIMZIN = 8 shows it).

    Examples
    --------
    >>> format_number(21.599999999999998, 3), format_number(3.674e-16, 3), format_number(2, 3)
    ('21.6', '0', '2')
    """
    text = f"{float(value):.{decimals}f}"
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


@dataclass(frozen=True)
class DrawingView:
    """One view of the drawing, in the study's unit, in its own frame.

    Attributes
    ----------
    title : str
    points : list of (name, x, y, with_coordinates)
        Joints and the handle; coincident ones are one point named ``"A = B"``.
    outlines : list of ndarray of shape (k, 2)
        Closed polygons (the base triangle, the plate).
    lines : list of ndarray of shape (2, 2)
        Open segments (links, rails).
    dimensions : list of (p1, p2, value, name)
        Aligned dimensions from ``p1`` to ``p2``, measuring ``value`` (= |p2 - p1| > 0).
    """

    title: str
    points: list = field(default_factory=list)
    outlines: list = field(default_factory=list)
    lines: list = field(default_factory=list)
    dimensions: list = field(default_factory=list)


def _dim(p1, p2, name: str = ""):
    p1, p2 = np.asarray(p1, dtype=float), np.asarray(p2, dtype=float)
    return (p1, p2, float(np.hypot(*(p2 - p1))), name)


def _tolerance(xy: np.ndarray) -> float:
    """Two points nearer than this coincide: 1e-9 of the view's size (at least 1e-12)."""
    span = float(np.abs(xy).max()) if len(xy) else 0.0
    return max(1e-9 * span, 1e-12)


def _merged(named: list[tuple[str, float, float]], with_coordinates: bool, tol: float):
    """Coincident points as one: ``[(name, x, y, with_coordinates)]`` and, per input point, the
    index of its merged point."""
    out, index = [], []
    for name, x, y in named:
        for k, (n, px, py, w) in enumerate(out):
            if math.hypot(x - px, y - py) <= tol:
                out[k] = (f"{n} = {name}", px, py, w)
                index.append(k)
                break
        else:
            index.append(len(out))
            out.append((name, float(x), float(y), with_coordinates))
    return out, index


def _ring(view: DrawingView, names: list[str], xy: np.ndarray, tol: float) -> None:
    """The outline and side dimensions of a ring of points (the base, the plate), skipping
    zero-length sides and sides already dimensioned."""
    n = len(xy)
    distinct = [i for i in range(n) if all(np.hypot(*(xy[i] - xy[k])) > tol for k in range(i))]
    if len(distinct) >= 3:
        view.outlines.append(xy[distinct])
    elif len(distinct) == 2:
        view.lines.append(xy[distinct])
    pairs = [(i, (i + 1) % n) for i in range(n)] if n >= 3 else [(0, 1)] if n == 2 else []
    group = _merged([(m, x, y) for m, (x, y) in zip(names, xy, strict=True)], True, tol)[1]
    done: set[frozenset] = set()
    for i, k in pairs:
        key = frozenset((group[i], group[k]))
        if len(key) < 2 or key in done:
            continue
        done.add(key)
        view.dimensions.append(_dim(xy[i], xy[k], f"{names[i]}{names[k]}"))


def _link_names(sheet: dict) -> list[tuple[str, float]]:
    """The design's scalar lengths ``(key, value)``, in table order: the names a link whose
    length is one of them is dimensioned under."""
    return [(d["key"], float(d["value"])) for d in sheet.get("dimensions", [])
            if d["unit"] == sheet["unit"] and isinstance(d["value"], int | float)
            and not isinstance(d["value"], bool) and d["value"] > 0]


def drawing_views(sheet: dict, mech, pose) -> list[DrawingView]:
    """The views of the drawing: the base, the plate (when the mechanism has one) and, with a
    mechanism, the device at ``pose`` with every link."""
    bases = [(b["name"], b["x"], b["y"]) for b in sheet["base_joints"]]
    pts = np.array([[x, y] for _, x, y in bases]) if bases else np.zeros((0, 2))
    tol = _tolerance(pts)
    base = DrawingView("base (base frame)")
    base.points.extend(_merged(bases, True, tol)[0])
    _ring(base, [n for n, _, _ in bases], pts, tol)
    views = [base]
    body = sheet["plate_joints"]
    if body:
        b = np.array([[r["x"], r["y"]] for r in body])
        tol_p = _tolerance(b)
        plate = DrawingView("plate (plate frame: H at the origin, phi = 0)")
        named = [(r["name"], r["x"], r["y"]) for r in body] + [("H", 0.0, 0.0)]
        plate.points.extend(_merged(named, True, tol_p)[0])
        _ring(plate, [r["name"] for r in body], b, tol_p)
        if np.hypot(*b[0]) > tol_p:
            plate.dimensions.append(_dim(b[0], (0.0, 0.0), f"{body[0]['name']}H"))
        views.append(plate)
    if mech is not None:
        views.append(_device_view(sheet, mech, pose))
    return views


def _device_view(sheet: dict, mech, pose) -> DrawingView:
    """The device at ``pose``: bases, every link, the plate, the handle; each length of the
    design's table dimensioned once, on the first link (in the mechanism's order) of that
    length not dimensioned yet (two keys of one value: the second on the next such link)."""
    d = mech.drawing(pose)
    bases = [(b["name"], b["x"], b["y"]) for b in sheet["base_joints"]]
    handle = (float(d.handle[0]), float(d.handle[1]))
    segs = [np.asarray(s, dtype=float) for s in d.links]
    body = np.asarray(d.body, dtype=float).reshape(-1, 2)
    every = np.concatenate([np.asarray(d.bases, dtype=float).reshape(-1, 2), body,
                            np.array([handle]), *segs]) if segs else np.array([handle])
    tol = _tolerance(every)
    dev = DrawingView("device at the reference pose")
    dev.points.extend(_merged([*bases, ("H", *handle)], False, tol)[0])
    if len(body) >= 3:
        dev.outlines.append(body)
    lengths = _link_names(sheet)
    named: set[str] = set()
    for seg in segs:
        length = float(np.hypot(*(seg[1] - seg[0])))
        if length <= tol:
            continue
        dev.lines.append(seg)
        key = next((k for k, v in lengths if k not in named
                    and abs(v - length) <= 1e-9 * max(v, 1.0)), None)
        if key is not None:
            named.add(key)
            dev.dimensions.append(_dim(seg[0], seg[1], key))
    return dev
