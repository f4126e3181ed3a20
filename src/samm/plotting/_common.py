"""What the figures of :mod:`samm.plotting` share: the palette, a new figure, saving one, and
axes helpers (square limits around points, the emptiest corner for a legend).

matplotlib is imported inside the functions only (never by ``import samm``).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..io.atomic import atomic_write

__all__ = ["OKABE_ITO", "save_figure"]

# Okabe & Ito's colour-blind-safe palette.
OKABE_ITO = {
    "black": "#000000",
    "orange": "#E69F00",
    "sky": "#56B4E9",
    "green": "#009E73",
    "yellow": "#F0E442",
    "blue": "#0072B2",
    "vermillion": "#D55E00",
    "purple": "#CC79A7",
}


def _figure(width: float = 6.4, height: float = 5.6, *, constrained: bool = True):
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height), layout="constrained" if constrained else None)


def save_figure(fig, path: str | os.PathLike, *, dpi: int = 150) -> Path:
    """Save ``fig`` atomically (a temporary file renamed into place); format from the suffix."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fmt = path.suffix[1:].lower() or None
    return atomic_write(path, lambda f: fig.savefig(f, format=fmt, dpi=dpi))


def _limits(ax, points, *, margin: float, square: bool = True) -> None:
    pts = np.vstack([np.asarray(p, dtype=float).reshape(-1, 2) for p in points])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    span = float((hi - lo).max())
    pad = margin * max(span, 1e-9) + margin
    if square:
        c = 0.5 * (lo + hi)
        half = 0.5 * span + pad
        ax.set_xlim(c[0] - half, c[0] + half)
        ax.set_ylim(c[1] - half, c[1] + half)
    else:
        ax.set_xlim(lo[0] - pad, hi[0] + pad)
        ax.set_ylim(lo[1] - pad, hi[1] + pad)


def _free_corner(ax, points, segments=(), *, size=(0.42, 0.3)) -> str:
    """The corner of ``ax`` (limits set) whose box of ``size`` (axes fraction) holds fewest
    of ``points`` and of points along ``segments`` (pairs of points): where a legend hides
    least (``loc="best"`` costs a search at every draw).
    """
    pts = np.vstack([np.asarray(p, dtype=float).reshape(-1, 2) for p in points])
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    if segments:
        t = np.linspace(0.0, 1.0, 25)[:, None]
        pts = np.vstack([pts, *(a + t * (b - a) for a, b in
                                (np.asarray(s, dtype=float) for s in segments))])
    u = (pts[:, 0] - x0) / (x1 - x0)
    v = (pts[:, 1] - y0) / (y1 - y0)
    w, h = size
    corners = {"upper left": (u < w) & (v > 1 - h), "upper right": (u > 1 - w) & (v > 1 - h),
               "lower left": (u < w) & (v < h), "lower right": (u > 1 - w) & (v < h)}
    return min(corners, key=lambda k: int(corners[k].sum()))
