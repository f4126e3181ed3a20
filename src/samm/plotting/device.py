"""The linkage drawn at a pose: its base joints, links or legs, moving body and handle."""

from __future__ import annotations

import numpy as np

__all__ = ["draw_device"]


def draw_device(ax, drawing, *, color="black") -> None:
    """Draw bases (triangles), links, the moving body and the handle on ``ax``."""
    for link in drawing.links:
        ax.plot(link[:, 0], link[:, 1], "-", color=color, lw=2.0, solid_capstyle="round")
    if len(drawing.body):
        body = np.vstack([drawing.body, drawing.body[:1]])
        ax.fill(body[:, 0], body[:, 1], facecolor="#dddddd", edgecolor=color, lw=1.5, alpha=0.9)
        ax.plot(drawing.body[:, 0], drawing.body[:, 1], "o", color=color, ms=4)
    ax.plot(drawing.bases[:, 0], drawing.bases[:, 1], "^", color=color, ms=9,
            markerfacecolor="white", markeredgewidth=1.5, label="base joints")
    ax.plot(*drawing.handle, "*", color="#e69f00", ms=13, markeredgecolor=color, label="handle")


def _any_pose(mech):
    cx, cy = mech.grid_center()
    return np.array([cx + 0.25 * mech.grid_half_width(), cy + 0.25 * mech.grid_half_width(), 0.0])


def _base_labels(drawing, n: int) -> list[str]:
    if len(drawing.base_labels) == n:
        return list(drawing.base_labels)
    return [f"B{i + 1}" for i in range(n)]


def _draw_bases(ax, drawing, bases, *, labels=True) -> None:
    ax.plot(bases[:, 0], bases[:, 1], "^", color="black", ms=9, markerfacecolor="white",
            markeredgewidth=1.5, zorder=6, label="base joints")
    if not labels:
        return
    names = _base_labels(drawing, len(bases))
    groups: dict[tuple, list[str]] = {}  # bases at one place share a label ("P = Q")
    for (bx, by), name in zip(bases, names, strict=True):
        groups.setdefault((round(float(bx), 9), round(float(by), 9)), []).append(name)
    for (bx, by), group in groups.items():
        ax.annotate(" = ".join(group), (bx, by), xytext=(0, -15), textcoords="offset points",
                    ha="center", fontsize=9, fontweight="bold", zorder=7)
