"""Draw each mechanism's parameters for the docs: docs/figures/<type>.svg.

Each figure is one design of the mechanism drawn by samm itself (the mechanism's
``drawing(pose)``, through ``samm.plotting.draw_device``) at a reachable pose, with the names of
its parameters written on it: the lengths beside the links they measure, the angles on arcs,
the joints by name. ``make docs`` runs it before MkDocs (as ``gen_cli.py``), and the docs hook
(docs/hooks.py) runs it when a figure is missing; the figures are generated files (not
committed, listed in .gitignore). Text stays text in the SVG (``svg.fonttype = none``), so the
labels can be searched and tested (tests/test_docs.py).

    python docs/gen_figures.py            # write docs/figures/*.svg
    python docs/gen_figures.py --check    # exit 1 when a figure is missing or empty
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

FIGURES = Path(__file__).resolve().parent / "figures"
SRC = FIGURES.parent.parent / "src"
if str(SRC) not in sys.path:  # the figures of the tree they document
    sys.path.insert(0, str(SRC))
ACCENT = "#0072b2"   # Okabe-Ito blue: the labels of lengths
ANGLE = "#d55e00"    # vermillion: the angles


@dataclass
class Figure:
    """One mechanism's labelled sketch: the design, the pose and the labels written."""

    name: str
    mech: object
    pose: tuple
    title: str
    labels: list[str] = field(default_factory=list)


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def _normal(p0, p1) -> np.ndarray:
    d = _unit(np.asarray(p1, float) - np.asarray(p0, float))
    return np.array([-d[1], d[0]])


class Sketch:
    """The annotations drawn over a device, each label recorded."""

    def __init__(self, ax, fig: Figure, size: float):
        self.ax, self.fig, self.size = ax, fig, size

    def text(self, at, label, *, color="black", weight="bold", size=10):
        self.ax.annotate(label, tuple(at), ha="center", va="center", fontsize=size,
                         color=color, fontweight=weight, zorder=9)
        self.fig.labels.append(label)

    def length(self, p0, p1, label, *, side=1.0, at=0.5):
        """``label`` beside the segment p0-p1 (on its left for side > 0), at the fraction
        ``at`` of it."""
        p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
        mid = p0 + at * (p1 - p0) + side * 0.045 * self.size * _normal(p0, p1)
        self.text(mid, label, color=ACCENT)

    def dimension(self, p0, p1, label, *, offset):
        """A dimension line parallel to p0-p1, ``offset`` (a length) to its left."""
        p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
        n = offset * _normal(p0, p1)
        self.ax.annotate("", tuple(p1 + n), tuple(p0 + n), zorder=8,
                         arrowprops={"arrowstyle": "<->", "color": ACCENT, "lw": 1.0})
        for p in (p0, p1):
            self.ax.plot(*np.array([p, p + 1.1 * n]).T, color=ACCENT, lw=0.6, zorder=8)
        self.text((p0 + p1) / 2 + n + 0.04 * self.size * np.sign(offset) * _normal(p0, p1),
                  label, color=ACCENT)

    def angle(self, at, a0, a1, label, *, radius=None, where=0.5):
        """An arc at ``at`` from direction a0 to a1 (radians, counterclockwise), labelled at
        the fraction ``where`` of the arc."""
        r = radius or 0.12 * self.size
        t = np.linspace(a0, a1, 40)
        at = np.asarray(at, float)
        self.ax.plot(at[0] + r * np.cos(t), at[1] + r * np.sin(t), color=ANGLE, lw=1.0,
                     zorder=8)
        mid = a0 + where * (a1 - a0)
        self.text(at + 1.35 * r * np.array([math.cos(mid), math.sin(mid)]), label, color=ANGLE)

    def ray(self, at, direction, length, *, style=":"):
        """A thin reference line (an axis, a direction) from ``at``."""
        at = np.asarray(at, float)
        end = at + length * np.array([math.cos(direction), math.sin(direction)])
        self.ax.plot(*np.array([at, end]).T, style, color="gray", lw=0.8, zorder=1)

    def point(self, at, label, *, toward=(0.0, -1.0)):
        """A joint's name, a little away from it."""
        self.text(np.asarray(at, float) + 0.06 * self.size * _unit(toward), label)


def _rpr3(s: Sketch, d) -> None:
    m = s.fig.mech
    a, b, c = d.body
    h = d.handle
    phi = s.fig.pose[2]
    for base, name, toward in zip(d.bases, ("P", "Q", "R"), ((0, -1), (0, -1), (1, 0.3)),
                                  strict=True):
        s.point(base, name, toward=toward)
    for joint, name, toward in ((a, "A", (-0.3, -1)), (b, "B", (1, -0.2)), (c, "C", (-1, 0.3))):
        s.point(joint, name, toward=toward)
    s.point(h, "H", toward=(1, 0.9))
    for i, (base, joint) in enumerate(zip(d.bases, d.body, strict=True)):
        s.length(base, joint, f"d{i + 1}", side=1.0 if i != 1 else -1.0)
    s.length(a, c, "h1", side=1.0)
    s.length(a, b, "h2", side=-1.0)
    s.length(a, h, "e", side=-0.5, at=0.8)
    s.ray(a, phi, 1.3 * m.h2)
    s.ray(a, 0.0, 0.5 * m.h2, style="--")
    s.angle(a, phi, phi + m.beta, "β", radius=0.5 * m.h1, where=0.8)
    s.angle(a, phi, phi + m.alpha, "α", radius=0.3 * m.h1, where=0.45)
    s.angle(a, 0.0, phi, "φ", radius=0.75 * m.h2, where=0.3)


def _fivebar(s: Sketch, d) -> None:
    m = s.fig.mech
    o1, o2 = d.bases
    e1, e2 = d.links[0][1], d.links[2][1]
    s.point(o1, "O1", toward=(-1, -1))
    s.point(o2, "O2", toward=(1, -1))
    s.point(e1, "A1", toward=(-1, 0))
    s.point(e2, "A2", toward=(1, 0))
    s.point(d.handle, "P = (x, y)", toward=(0, 1))
    s.dimension(o1, o2, "d", offset=-0.09 * s.size)
    s.length(o1, e1, "l1", side=1.0)
    s.length(e1, d.handle, "L1", side=1.0)
    s.length(o2, e2, "l2", side=-1.0)
    s.length(e2, d.handle, "L2", side=-1.0)
    for o, e, name in ((o1, e1, "q1"), (o2, e2, "q2")):
        s.ray(o, 0.0, 0.3 * m.l1, style="--")
        s.angle(o, 0.0, math.atan2(e[1] - o[1], e[0] - o[0]), name, radius=0.35 * m.l1)


def _rrr3(s: Sketch, d) -> None:
    m = s.fig.mech
    a, c, h = d.bases, d.body, d.handle
    b = np.array([link[1] for link in d.links[:3]])
    s.ax.add_patch(_circle((0, 0), m.base_radius))
    s.ax.plot(0, 0, "+", color="gray")
    s.point((0, 0), "O", toward=(0.6, -1))
    s.length((0, 0), a[1], "R_b", side=1.0)
    s.ax.plot(*np.array([(0, 0), a[1]]).T, ":", color="gray", lw=0.8)
    for i in range(3):
        s.point(a[i], f"A{i + 1}", toward=a[i])
        s.point(b[i], f"B{i + 1}", toward=b[i] - a[i])
        s.point(c[i], f"C{i + 1}", toward=c[i] - h)
    s.length(a[0], b[0], "l1", side=-1.0, at=0.6)
    s.length(b[0], c[0], "l2", side=-1.0)
    s.ax.plot(*np.array([h, c[1]]).T, ":", color="gray", lw=0.8)
    s.length(h, c[1], "R_p", side=-1.0)
    s.point(h, "P", toward=(-1, -0.3))
    q1 = math.atan2(b[0][1] - a[0][1], b[0][0] - a[0][0])
    s.ray(a[0], 0.0, 0.6 * m.l1, style="--")
    s.angle(a[0], min(0.0, q1), max(0.0, q1), "q1", radius=0.5 * m.l1)
    phi = s.fig.pose[2]
    s.ray(h, math.pi / 2, 2.2 * m.plate_radius, style="--")
    s.angle(h, math.pi / 2, math.pi / 2 + phi, "φ", radius=1.8 * m.plate_radius, where=1.0)


def _prr3(s: Sketch, d) -> None:
    m = s.fig.mech
    a, c, h = d.bases, d.body, d.handle
    sliders = np.array([link[0] for link in d.links[3:]])
    s.ax.add_patch(_circle((0, 0), m.base_radius))
    s.ax.plot(0, 0, "+", color="gray")
    s.length((0, 0), a[1], "R_b", side=1.0)
    s.ax.plot(*np.array([(0, 0), a[1]]).T, ":", color="gray", lw=0.8)
    for i in range(3):
        s.point(a[i], f"A{i + 1}", toward=a[i])
        s.point(sliders[i], f"B{i + 1}", toward=sliders[i] - c[i])
        s.point(c[i], f"C{i + 1}", toward=c[i] - h)
    rail = d.links[0]
    s.point(rail[1], "rail 1 (ρ_max)", toward=rail[1] - rail[0])
    s.point(rail[0], "ρ_min", toward=rail[0] - rail[1])
    s.length(a[0], sliders[0], "ρ1", side=-1.0)
    s.length(sliders[0], c[0], "l", side=1.0)
    s.ax.plot(*np.array([h, c[2]]).T, ":", color="gray", lw=0.8)
    s.length(h, c[2], "R_p", side=-1.0)
    s.point(h, "P", toward=(0.8, -1))
    radial = math.radians(210.0)
    s.ray(a[0], radial, 0.25 * m.base_radius, style="--")
    s.angle(a[0], radial, radial + m.rail_angle, "γ", radius=0.2 * m.base_radius)


def _serial2r(s: Sketch, d) -> None:
    m = s.fig.mech
    elbow, tip = d.links[0][1], d.handle
    s.point((0, 0), "O", toward=(0, -1))
    s.point(elbow, "elbow", toward=(-1, 0.3))
    s.point(tip, "tip (x, y)", toward=(1, 0.4))
    s.length((0, 0), elbow, "a1", side=1.0)
    s.length(elbow, tip, "a2", side=1.0)
    t1 = math.atan2(elbow[1], elbow[0])
    t12 = math.atan2(tip[1] - elbow[1], tip[0] - elbow[0])
    s.ray((0, 0), 0.0, 0.35 * m.a1, style="--")
    s.angle((0, 0), 0.0, t1, "θ1", radius=0.3 * m.a1)
    s.ray(elbow, t1, 0.5 * m.a2, style="--")
    s.angle(elbow, min(t1, t12), max(t1, t12), "θ2", radius=0.3 * m.a2)


def _circle(center, radius):
    from matplotlib.patches import Circle

    return Circle(center, radius, fill=False, ls=":", color="gray", lw=0.8)


def figures() -> list[tuple[Figure, object]]:
    """Each mechanism's sketch: the design drawn, its pose and how it is labelled."""
    from samm import FiveBar, Prr3, Rpr3, Rrr3, Serial2R

    return [
        (Figure("rpr3", Rpr3(base_q=(9.0, 0.0), base_r=(4.0, 8.5), h1=3.0, h2=3.0,
                              e=math.sqrt(3.0)), (4.6, 3.4, 0.3),
                "3-RPR: base joints P, Q, R, legs d1..d3, plate ABC, handle H"), _rpr3),
        (Figure("fivebar", FiveBar(d=0.04, l1=0.05, l2=0.05, L1=0.07, L2=0.07),
                (0.02, 0.085), "five-bar: motors O1, O2, elbows A1, A2, handle P"),
         _fivebar),
        (Figure("rrr3", Rrr3(base_radius=6.0, plate_radius=2 / math.sqrt(3), l1=4.0, l2=4.0),
                (1.2, 0.9, 0.3), "3-RRR: motors A_i, elbows B_i, plate joints C_i, handle P"),
         _rrr3),
        (Figure("prr3", Prr3(base_radius=5.0, plate_radius=2 / math.sqrt(3), l=6.0,
                             rho_min=-6.0, rho_max=6.0),
                (0.3, 0.2, 0.15), "3-PRR: rails through A_i, sliders B_i, plate joints C_i"),
         _prr3),
        (Figure("serial2r", Serial2R(a1=2.0, a2=1.0), (1.6, 1.5),
                "serial 2R: links a1, a2, joint angles θ1, θ2"), _serial2r),
    ]


def draw(fig: Figure, annotate, path: Path) -> Path:
    """Draw ``fig`` into ``path`` (SVG), its labels recorded in ``fig.labels``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from samm.plotting import draw_device

    mech, pose = fig.mech, np.asarray(fig.pose, dtype=float)
    values = np.asarray(mech.ik(pose), dtype=float)
    if not np.all(np.isfinite(values)):
        raise ValueError(f"{fig.name}: the pose {fig.pose} is not reachable")
    drawing = mech.drawing(pose)
    pts = np.vstack([drawing.bases, drawing.handle[None, :], *drawing.links,
                     drawing.body.reshape(-1, 2)])
    size = float(np.ptp(pts, axis=0).max())
    with plt.rc_context({"svg.fonttype": "none", "svg.hashsalt": "samm-docs",
                         "font.family": "DejaVu Sans"}):
        f, ax = plt.subplots(figsize=(6.4, 5.2))
        draw_device(ax, drawing)
        annotate(Sketch(ax, fig, size), drawing)
        ax.set_aspect("equal")
        ax.margins(0.12)
        ax.set_axis_off()
        ax.set_title(fig.title, fontsize=10)
        path.parent.mkdir(parents=True, exist_ok=True)
        f.savefig(path, format=path.suffix[1:], bbox_inches="tight",
                  metadata={"Date": None} if path.suffix == ".svg" else None)
        plt.close(f)
    return path


def main(argv: list[str] | None = None) -> int:
    """Write every figure (or, with --check, say which is missing)."""
    argv = sys.argv[1:] if argv is None else argv
    if argv == ["--check"]:
        missing = [f.name for f, _ in figures()
                   if not (FIGURES / f"{f.name}.svg").is_file()
                   or (FIGURES / f"{f.name}.svg").stat().st_size == 0]
        for name in missing:
            print(f"docs/figures/{name}.svg is missing: run 'python docs/gen_figures.py'")
        return 1 if missing else 0
    for fig, annotate in figures():
        path = draw(fig, annotate, FIGURES / f"{fig.name}.svg")
        print(f"wrote {path.relative_to(FIGURES.parent.parent)} ({', '.join(fig.labels)})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
