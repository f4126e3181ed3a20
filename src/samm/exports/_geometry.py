"""The drawing's views, shared by the SVG (:mod:`samm.exports.svg`) and the DXF
(:mod:`samm.exports.dxf`): the base (joints, the distances between them) and the plate in its
frame, or, for a mechanism without a plate, the device at a reference pose with its links."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["DrawingView", "drawing_views"]


@dataclass(frozen=True)
class DrawingView:
    """One view of the drawing, in the study's unit.

    Attributes
    ----------
    title : str
    points : list of (name, x, y)
        Joints (named) and the handle.
    outlines : list of ndarray of shape (k, 2)
        Closed polygons (the base triangle, the plate).
    lines : list of ndarray of shape (2, 2)
        Open segments (links).
    dimensions : list of (p1, p2, value, label)
        Aligned dimensions: from ``p1`` to ``p2``, measuring ``value`` (= |p2 - p1|).
    """

    title: str
    points: list = field(default_factory=list)
    outlines: list = field(default_factory=list)
    lines: list = field(default_factory=list)
    dimensions: list = field(default_factory=list)


def _dim(p1, p2, label: str = ""):
    p1, p2 = np.asarray(p1, dtype=float), np.asarray(p2, dtype=float)
    return (p1, p2, float(np.hypot(*(p2 - p1))), label)


def drawing_views(sheet: dict, mech, pose) -> list[DrawingView]:
    """The views of the drawing: the base, then the plate (or the device at ``pose``)."""
    bases = [(b["name"], b["x"], b["y"]) for b in sheet["base_joints"]]
    pts = np.array([[x, y] for _, x, y in bases]) if bases else np.zeros((0, 2))
    base = DrawingView("base (base frame)", points=list(bases))
    if len(pts) >= 3:
        base.outlines.append(pts)
    if len(pts) >= 2:
        pairs = [(i, (i + 1) % len(pts)) for i in range(len(pts))] if len(pts) >= 3 \
            else [(0, 1)]
        for i, k in pairs:
            base.dimensions.append(_dim(pts[i], pts[k], f"{bases[i][0]}{bases[k][0]}"))
    views = [base]
    body = sheet["plate_joints"]
    if body:
        b = np.array([[r["x"], r["y"]] for r in body])
        plate = DrawingView("plate (plate frame: H at the origin, phi = 0)",
                            points=[(r["name"], r["x"], r["y"]) for r in body] + [("H", 0.0, 0.0)],
                            outlines=[b])
        for i in range(len(b)):
            k = (i + 1) % len(b)
            plate.dimensions.append(_dim(b[i], b[k], f"{body[i]['name']}{body[k]['name']}"))
        plate.dimensions.append(_dim(b[0], (0.0, 0.0), f"{body[0]['name']}H"))
        views.append(plate)
    else:
        d = mech.drawing(pose)
        dev = DrawingView("device at the reference pose",
                          points=[*bases, ("H", float(d.handle[0]), float(d.handle[1]))])
        for seg in d.links:
            seg = np.asarray(seg, dtype=float)
            dev.lines.append(seg)
            dev.dimensions.append(_dim(seg[0], seg[1]))
        views.append(dev)
    return views


def _fmt(v: float) -> str:
    return f"{v:.4g}"

