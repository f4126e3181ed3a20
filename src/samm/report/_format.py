"""Colours and number formats shared by the report's figures and tables."""

from __future__ import annotations

import math

import numpy as np

from ..plotting._common import OKABE_ITO  # Okabe & Ito's colour-blind-safe palette

__all__ = ["FORCE_POINT", "OKABE_ITO", "fmt", "fmt_int"]

# The characteristics' labels and units are the registry's (samm.workspaces.characteristics:
# Units.label, Units.of), for the run's unit.


def fmt(value, digits: int = 4) -> str:
    """A number for a table: ``digits`` significant digits, thousands separated; '–' for NaN."""
    if value is None:
        return "–"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int | np.integer):
        return f"{int(value):,}"
    try:
        v = float(value)
    except (TypeError, ValueError):
        return str(value)
    if not math.isfinite(v):
        return "–"
    if v != 0 and (abs(v) >= 1e12 or abs(v) < 1e-3):
        return f"{v:.{digits - 1}e}"
    if abs(v) >= 10 ** digits:
        return f"{v:,.0f}"
    text = f"{v:,.{digits}g}" if abs(v) >= 1 else f"{v:.{digits}g}"
    return text


def fmt_int(value) -> str:
    """An integer count with thousands separators ('–' for NaN)."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        return str(value)
    if not math.isfinite(v):
        return "–"
    return f"{round(v):,}"

FORCE_POINT = ("the workspace's location of largest |ω| (mean over the φ range; marked +),"
               " at mid orientation range")
"""Where the report draws a design's force polygon, in words (for captions): see
:func:`samm.plotting.force_point`."""
FORCE_POINT_PLANAR = "the workspace's location of largest |ω| (marked +)"
""":data:`FORCE_POINT` for a mechanism without an orientation (a five-bar, a serial arm)."""
