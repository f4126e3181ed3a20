"""The design's drawing as DXF, through ezdxf (``pip install 'samm[cad]'``), written from the
drawing model (:mod:`samm.exports.drawing`) the SVG is written from: true size in the study's
unit (``$INSUNITS``), laid out for printing at the drawing's scale, with real DIMENSION
entities in a dimension style of samm's own, ``SAMM``: length factor 1 (the text is the
measurement in the study's unit), the decimals of the unit (DIMDEC), trailing zeros dropped
(DIMZIN 8), a point as the decimal separator, and the text, arrows and gaps sized for the
paper at that scale."""

from __future__ import annotations

import io
import math
from pathlib import Path

from ..io.atomic import atomic_write_bytes
from ._geometry import DrawingView
from .drawing import ARROW_MM, TEXT_MM, Drawing, layout_drawing
from .sheet import ExportError

__all__ = ["DIMSTYLE", "DXF_EXTRA", "dxf_bytes", "require_ezdxf", "write_dxf"]

DXF_EXTRA = "cad"
"""The optional extra that brings ezdxf (``pip install 'samm[cad]'``)."""
DIMSTYLE = "SAMM"
"""The dimension style of every dimension of the drawing."""
_INSUNITS = {"in": 1, "mm": 4, "cm": 5, "m": 6}


def require_ezdxf():
    """Import ezdxf, or raise :class:`ExportError` naming the extra that brings it."""
    try:
        import ezdxf
    except ImportError:
        raise ExportError(f"the DXF drawing needs ezdxf: pip install 'samm[{DXF_EXTRA}]'"
                          " (or export without it: --no-dxf)") from None
    return ezdxf


def write_dxf(path, sheet: dict, views: list[DrawingView] | Drawing) -> Path:
    """Write :func:`dxf_bytes` to ``path`` (atomically)."""
    return atomic_write_bytes(path, dxf_bytes(sheet, views))


def _dimstyle(doc, drw: Drawing) -> None:
    k = drw.k
    style = doc.dimstyles.new(DIMSTYLE)
    for key, value in {"dimlfac": 1.0, "dimdec": drw.decimals, "dimzin": 8, "dimdsep": 46,
                       "dimtxt": TEXT_MM / k, "dimasz": ARROW_MM / k, "dimexe": 1.5 / k,
                       "dimexo": 0.8 / k, "dimgap": 0.6 / k, "dimtad": 0, "dimtih": 1,
                       "dimtoh": 1, "dimtmove": 2, "dimclrd": 1, "dimclre": 1, "dimclrt": 1,
                       "dimpost": "", "dimscale": 1.0}.items():
        style.dxf.set(key, value)


def dxf_bytes(sheet: dict, views: list[DrawingView] | Drawing) -> bytes:
    """The drawing as DXF (R2010) bytes: outlines as closed polylines, links as lines, joints
    as circles, texts, the border and title block, and an aligned DIMENSION per dimension
    (style :data:`DIMSTYLE`; its text ``NAME = <>``, the measurement as the style formats it)."""
    ezdxf = require_ezdxf()
    from ezdxf.enums import TextEntityAlignment

    drw = views if isinstance(views, Drawing) else layout_drawing(sheet, views)
    doc = ezdxf.new("R2010", setup=False)
    doc.units = _INSUNITS[drw.unit]
    doc.header["$MEASUREMENT"] = 0 if drw.unit == "in" else 1
    doc.header["$LUPREC"] = drw.decimals
    for name, colour in (("OUTLINE", 7), ("JOINTS", 5), ("LINKS", 8), ("DIMENSIONS", 1),
                         ("TEXT", 7), ("FRAME", 7)):
        doc.layers.add(name, color=colour)
    _dimstyle(doc, drw)
    msp = doc.modelspace()
    for poly in drw.frame:
        msp.add_lwpolyline([tuple(p) for p in poly], close=len(poly) > 2,
                           dxfattribs={"layer": "FRAME"})
    for layer, poly in drw.polygons:
        msp.add_lwpolyline([tuple(p) for p in poly], close=True, dxfattribs={"layer": layer})
    for layer, seg in drw.lines:
        msp.add_line(tuple(seg[0]), tuple(seg[1]), dxfattribs={"layer": layer})
    for _, x, y, *_ in drw.circles:
        msp.add_circle((x, y), drw.joint_radius, dxfattribs={"layer": "JOINTS"})
    labels = {d["label"] for d in drw.dimensions}
    for i, t in enumerate(drw.texts):
        if i in labels:
            continue
        align = (TextEntityAlignment.MIDDLE_LEFT if t["align"] == "left"
                 else TextEntityAlignment.MIDDLE_CENTER)
        msp.add_text(t["text"], height=t["h"], dxfattribs={"layer": t["layer"]}
                     ).set_placement((t["x"], t["y"]), align=align)
    for d in drw.dimensions:
        p1, p2 = d["p1"], d["p2"]
        angle = math.degrees(math.atan2(p2[1] - p1[1], p2[0] - p1[0]))
        t = drw.texts[d["label"]]
        text = f"{d['name']} = <>" if d["name"] else "<>"
        dim = msp.add_linear_dim(base=tuple(d["base"]), p1=tuple(p1), p2=tuple(p2),
                                 angle=angle, text=text, dimstyle=DIMSTYLE,
                                 dxfattribs={"layer": "DIMENSIONS"})
        dim.set_location((t["x"], t["y"]), leader=False, relative=False)
        dim.render()
    stream = io.StringIO()
    doc.write(stream)
    return stream.getvalue().encode("utf-8")
