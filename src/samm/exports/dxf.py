"""The design's dimensioned drawing as DXF, through ezdxf (``pip install 'samm[cad]'``): real
dimension entities, in the study's unit (``$INSUNITS``)."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from ..io.atomic import atomic_write_bytes
from ._geometry import DrawingView, _fmt
from .sheet import ExportError

__all__ = ["DXF_EXTRA", "dxf_bytes", "require_ezdxf", "write_dxf"]

DXF_EXTRA = "cad"
"""The optional extra that brings ezdxf (``pip install 'samm[cad]'``)."""
_INSUNITS = {"in": 1, "mm": 4, "cm": 5, "m": 6}


def require_ezdxf():
    """Import ezdxf, or raise :class:`ExportError` naming the extra that brings it."""
    try:
        import ezdxf
    except ImportError:
        raise ExportError(f"the DXF drawing needs ezdxf: pip install 'samm[{DXF_EXTRA}]'"
                          " (or export without it: --no-dxf)") from None
    return ezdxf


def write_dxf(path, sheet: dict, views: list[DrawingView]) -> Path:
    """Write :func:`dxf_bytes` to ``path`` (atomically)."""
    return atomic_write_bytes(path, dxf_bytes(sheet, views))


def dxf_bytes(sheet: dict, views: list[DrawingView]) -> bytes:
    """The views as a DXF drawing (ezdxf): each view offset along x, joints as circles with
    their names, outlines as closed polylines, and an aligned DIMENSION entity per dimension
    (its measurement is the distance). Units: ``$INSUNITS`` from the study's unit."""
    ezdxf = require_ezdxf()
    doc = ezdxf.new("R2010", setup=True)
    doc.units = _INSUNITS[sheet["unit"]]
    doc.header["$MEASUREMENT"] = 0 if sheet["unit"] == "in" else 1
    for name, colour in (("OUTLINE", 7), ("JOINTS", 5), ("LINKS", 8), ("DIMENSIONS", 1),
                         ("TEXT", 7)):
        doc.layers.add(name, color=colour)
    msp = doc.modelspace()
    x0 = 0.0
    for view in views:
        coords = [np.array([[x, y]]) for _, x, y in view.points]
        coords += [np.asarray(o) for o in view.outlines] + [np.asarray(s) for s in view.lines]
        allp = np.concatenate(coords)
        lo, hi = allp.min(axis=0), allp.max(axis=0)
        span = float(max(hi[0] - lo[0], hi[1] - lo[1], 1e-9))
        shift = np.array([x0 - lo[0], 0.0])
        r = span / 80
        h = span / 40
        msp.add_text(view.title, height=h, dxfattribs={"layer": "TEXT"}).set_placement(
            (x0, hi[1] + 6 * h))
        for o in view.outlines:
            msp.add_lwpolyline([tuple(p + shift) for p in np.asarray(o)], close=True,
                               dxfattribs={"layer": "OUTLINE"})
        for s in view.lines:
            msp.add_line(tuple(s[0] + shift), tuple(s[1] + shift), dxfattribs={"layer": "LINKS"})
        for name, x, y in view.points:
            p = np.array([x, y]) + shift
            msp.add_circle(tuple(p), r, dxfattribs={"layer": "JOINTS"})
            msp.add_text(f"{name} ({_fmt(x)}, {_fmt(y)})", height=h,
                         dxfattribs={"layer": "TEXT"}).set_placement(tuple(p + 2 * r))
        centre = allp.mean(axis=0)
        for p1, p2, _, _ in view.dimensions:
            p1, p2 = np.asarray(p1), np.asarray(p2)
            d = p2 - p1
            n = np.array([-d[1], d[0]]) / (np.hypot(*d) or 1.0)
            if np.dot((p1 + p2) / 2 - centre, n) < 0:
                n = -n
            dim = msp.add_aligned_dim(p1=tuple(p1 + shift), p2=tuple(p2 + shift),
                                      distance=3 * h, dimstyle="EZDXF",
                                      override={"dimtxt": h, "dimasz": h},
                                      dxfattribs={"layer": "DIMENSIONS"})
            dim.render()
        x0 += (hi[0] - lo[0]) + span * 0.6

    stream = io.StringIO()
    doc.write(stream)
    return stream.getvalue().encode("utf-8")
