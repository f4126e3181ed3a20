"""The parts of one design and its parts list: the plates' hole patterns, the links and legs.

:func:`design_parts` turns a design sheet (:func:`samm.exports.sheet.design_sheet`) and its
mechanism into :class:`Part` values, every length in the study's unit:

- the **base plate**: its holes (one per base joint, the motors' axes or the legs' pivots) with
  coordinates from one datum, the base frame's origin (the design sheet's x, y); for a 3-PRR,
  the rails' axes instead (each rail's base point A_i and the ends of its stroke);
- the **moving plate** (3-RPR, 3-RRR, 3-PRR): its holes and the handle point in the plate frame
  (the handle H at the origin, the plate at phi = 0);
- each **link or leg**: the length between its hole centres (a prismatic leg: its stroke, the
  pivot-to-pivot length from ``d_min`` to ``d_max``); a 3-PRR's **rails** with the sliders'
  stroke along them, its **sliders** and its distal links; a serial arm's two links.

Each hole is drilled at the study's ``[build] joint_diameter`` when it is given; otherwise the
hole diameter is None ("not given") and the parts say so. Identical parts (the same role and
the same numbers) are one part with a quantity and the joints each copy serves. Two joints at
one point (a 3-RPR's Q = P, a five-bar's coaxial motors, d = 0) are one hole shared by both,
stated on the part; the handle on a joint is stated the same way.

Numbers carry no float noise: each is rounded to 12 significant digits of the design's size
(``4.3e-16`` beside a 7 becomes 0; -0 is 0). :func:`parts_csv` writes the parts list,
:func:`holes_csv` every hole of every part, :func:`parts_json` both as strict JSON.

Examples
--------
A sheet needs only the keys that the parts read; a 3-RPR with Q at P:

>>> from samm.mechanisms.rpr3 import Rpr3
>>> mech = Rpr3(base_q=(0.0, 0.0), base_r=(5.0, 8.0))
>>> sheet = {"unit": "in", "mechanism": mech.to_table(), "actuators": [],
...          "base_joints": [{"name": n, "x": float(x), "y": float(y)}
...                          for n, (x, y) in zip("PQR", mech.bases)],
...          "plate_joints": [{"name": "A", "x": -1.0, "y": -0.57735026919},
...                           {"name": "B", "x": 1.0, "y": -0.57735026919},
...                           {"name": "C", "x": 0.0, "y": 1.154700538379}]}
>>> parts = design_parts(sheet, mech)
>>> [(p.name, p.quantity) for p in parts]
[('base plate', 1), ('moving plate', 1), ('leg', 3)]
>>> [h.name for h in parts[0].holes]
['P = Q', 'R']
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import asdict, dataclass

import numpy as np

from ..io.jsonio import dumps
from ..mechanisms.base import ANGLE

__all__ = ["PARTS_FORMAT", "Hole", "Part", "design_parts", "holes_csv", "parts_csv",
           "parts_json"]

PARTS_FORMAT = 1
"""The version of the parts JSON (its ``samm_parts`` key)."""

DIGITS = 12
"""Significant digits of the design's size that every number keeps."""

BASE_DATUM = "the base frame's origin (0, 0), the design sheet's base x, y"
PLATE_DATUM = "the handle H (plate frame: H at the origin, the plate at phi = 0)"
LINK_DATUM = "the first hole's centre, x along the link"
RAIL_DATUM = "the stroke's start (rho_min), x along the rail"
NO_DIAMETER = "hole diameter not given (set [build] joint_diameter)"


@dataclass(frozen=True)
class Hole:
    """One feature of a part: a hole (a pivot or a motor's axis), the handle point, or a point
    of a rail's axis.

    Attributes
    ----------
    name : str
        Its name (a joint's: ``"P"``; coincident joints joined: ``"P = Q"``).
    x, y : float
        Its centre from the part's datum (:attr:`Part.datum`), in the study's unit.
    joints : tuple of str
        The joints it carries (two or more: one hole shared by coincident joints).
    kind : str
        ``"hole"``, ``"handle"`` (the point the user holds; a hole when it is on a joint) or
        ``"rail"`` (a point of a rail's axis: no hole).
    note : str
        What is shared or special about it ("" when nothing).
    """

    name: str
    x: float
    y: float
    joints: tuple[str, ...]
    kind: str = "hole"
    note: str = ""


@dataclass(frozen=True)
class Part:
    """One part of a design (identical copies counted once, with a quantity).

    Attributes
    ----------
    name : str
        The part, unique in the design's list (``"base plate"``, ``"leg"``, ``"proximal link
        1"``).
    description : str
        What it is and how it joins the rest.
    quantity : int
        How many identical copies the device has.
    unit : str
        The study's length unit, of every length of the part.
    length : float or None
        The distance between its two hole centres (a link); None for a plate, a slider and a
        prismatic leg (whose length is its stroke).
    hole_diameter : float or None
        The study's ``[build] joint_diameter``; None when not given.
    stroke_min, stroke_max : float or None
        A prismatic leg's pivot-to-pivot length range (``d_min`` .. ``d_max``); a rail's
        slider positions along it from its base point (``rho_min`` .. ``rho_max``); else None.
    holes : tuple of Hole
        Its holes (and the handle point, the rail points) from :attr:`datum`.
    datum : str
        Where the holes' coordinates are measured from ("" when the part has none).
    instances : tuple of str
        The joints or legs each copy serves (``"leg 1 (P to A)"``), one per copy.
    note : str
        Anything the numbers leave out (shared holes, overlapping holes, the range used).
    """

    name: str
    description: str
    quantity: int
    unit: str
    length: float | None = None
    hole_diameter: float | None = None
    stroke_min: float | None = None
    stroke_max: float | None = None
    holes: tuple[Hole, ...] = ()
    datum: str = ""
    instances: tuple[str, ...] = ()
    note: str = ""

    def to_dict(self) -> dict:
        """The part as a JSON-ready dict (holes as dicts, tuples as lists)."""
        d = asdict(self)
        d["holes"] = [{**h, "joints": list(h["joints"])} for h in d["holes"]]
        d["instances"] = list(self.instances)
        return d


# -- numbers ---------------------------------------------------------------------------------

class _Tidy:
    """Rounds numbers to :data:`DIGITS` significant digits of the design's size."""

    def __init__(self, values):
        finite = [abs(float(v)) for v in values if v is not None and math.isfinite(float(v))]
        scale = max(finite, default=0.0) or 1.0
        self.decimals = DIGITS - 1 - math.floor(math.log10(scale))
        self.tol = 10.0 ** -(self.decimals - 3)  # coincident: within 1e-9..1e-8 of the size

    def __call__(self, v):
        if v is None:
            return None
        v = float(v)
        if not math.isfinite(v):
            return None
        return float(f"{round(v, self.decimals):.{DIGITS}g}") + 0.0  # -0 is 0


def _fmt(v) -> str:
    """A tidied number as text ('' for None): 12 significant digits, no trailing zeros."""
    return "" if v is None else f"{v:.{DIGITS}g}"


# -- features --------------------------------------------------------------------------------

def _features(points, tidy: _Tidy, kinds=None) -> tuple[Hole, ...]:
    """Holes of ``points`` [(name, x, y)]: coincident ones (within the tolerance) joined into
    one hole shared by their joints, named ``"P = Q"``."""
    kinds = kinds or {}
    groups: list[list] = []
    for name, x, y in points:
        for g in groups:
            if math.hypot(x - g[0][1], y - g[0][2]) <= tidy.tol:
                g.append((name, x, y))
                break
        else:
            groups.append([(name, x, y)])
    holes = []
    for g in groups:
        names = tuple(n for n, _, _ in g)
        kind = {kinds.get(n, "hole") for n in names}
        k = "hole" if "hole" in kind else kind.pop()
        note = ""
        if len(names) > 1:
            handle = [n for n in names if kinds.get(n) == "handle"]
            joints = [n for n in names if kinds.get(n, "hole") == "hole"]
            parts = []
            if len(joints) > 1:
                parts.append(f"one hole shared by the joints {', '.join(joints)}"
                             " (coincident)")
            if handle and joints:
                parts.append(f"the handle {handle[0]} is at joint {joints[0]}")
            note = "; ".join(parts) or f"{', '.join(names)} coincide"
        holes.append(Hole(" = ".join(names), tidy(g[0][1]), tidy(g[0][2]), names, k, note))
    return tuple(holes)


def _overlaps(holes, diameter, unit: str) -> str:
    """A note naming the distinct holes of one part closer than the joint diameter."""
    if diameter is None:
        return ""
    out = []
    real = [h for h in holes if h.kind == "hole"]
    for i, a in enumerate(real):
        for b in real[i + 1:]:
            dist = math.hypot(a.x - b.x, a.y - b.y)
            if dist < diameter:
                out.append(f"holes {a.name} and {b.name} overlap (centres {dist:.6g} {unit}"
                           f" apart, less than the joint diameter {diameter:g} {unit})")
    return "; ".join(out)


def _join(*notes: str) -> str:
    return "; ".join(n for n in notes if n)


# -- the parts of each mechanism -------------------------------------------------------------

@dataclass(frozen=True)
class _Copy:
    """One copy of a link, leg, rail or slider before identical copies are counted."""

    name: str
    description: str
    length: float | None
    lo: float | None
    hi: float | None
    points: tuple  # ((hole name, x, y), ...) in the part's own frame
    kinds: tuple  # ((hole name, kind), ...)
    note: str
    instance: str
    drilled: bool = True  # it has pivot holes (a rail has none)


class _Builder:
    """Collects one design's parts; identical links and legs become one part with a
    quantity."""

    def __init__(self, sheet: dict, diameter, tidy: _Tidy):
        self.unit = sheet["unit"]
        self.d = tidy(diameter)
        self.tidy = tidy
        self.parts: list[Part] = []
        self._copies: list[_Copy] = []

    def _no_diameter(self) -> str:
        return "" if self.d is not None else NO_DIAMETER

    def plate(self, name, description, points, datum, kinds=None, note=""):
        """A plate (quantity 1): its ``points`` [(name, x, y)] from ``datum``."""
        holes = _features(points, self.tidy, kinds)
        shared = "; ".join(f"{h.name}: {h.note}" for h in holes if h.note)
        drilled = any(h.kind == "hole" for h in holes)
        self.parts.append(Part(
            name, description, 1, self.unit, hole_diameter=self.d if drilled else None,
            holes=holes, datum=datum,
            note=_join(note, shared, _overlaps(holes, self.d, self.unit),
                       self._no_diameter() if drilled else "")))

    def link(self, name, description, length, ends, instance, *, far_kind="hole", note=""):
        """A link of ``length`` between the holes named ``ends`` (at 0 and ``length`` along
        it), one copy serving ``instance``."""
        length = self.tidy(length)
        self._copies.append(_Copy(name, description, length, None, None,
                                  ((ends[0], 0.0, 0.0), (ends[1], length, 0.0)),
                                  ((ends[1], far_kind),), note, instance))

    def stroke(self, name, description, lo, hi, instance, *, length=None, points=(),
               kinds=(), note="", drilled=True):
        """A prismatic leg, a rail or a slider: its stroke ``lo`` .. ``hi`` (None: none),
        its ``points`` and their ``kinds``; ``drilled``: it has pivot holes."""
        self._copies.append(_Copy(name, description, self.tidy(length), self.tidy(lo),
                                  self.tidy(hi), tuple(points), tuple(kinds), note, instance,
                                  drilled))

    def finish(self) -> list[Part]:
        """Every part: the plates, then the copies grouped (the same role and numbers)."""
        groups: dict[tuple, list[_Copy]] = {}
        for c in self._copies:
            key = (c.name, c.description, c.length, c.lo, c.hi, c.note,
                   tuple((n, self.tidy(x), self.tidy(y)) for n, x, y in c.points))
            groups.setdefault(key, []).append(c)
        count: dict[str, int] = {}
        for key in groups:
            count[key[0]] = count.get(key[0], 0) + 1
        for copies in groups.values():
            c = copies[0]
            instances = tuple(x.instance for x in copies)
            label = c.name
            if count[c.name] > 1:  # the same role at different sizes: named by their copies
                label = f"{c.name} " + ", ".join(i.split(" (")[0].split()[-1]
                                                 for i in instances)
            holes = _features(c.points, self.tidy, dict(c.kinds)) if c.points else ()
            extra = ""
            if len(c.points) == 2 and len(holes) == 1:
                extra = f"zero length: one hole shared by {c.points[0][0]} and {c.points[1][0]}"
            self.parts.append(Part(
                label, c.description, len(copies), self.unit, length=c.length,
                hole_diameter=self.d if c.drilled else None, stroke_min=c.lo, stroke_max=c.hi,
                holes=holes, datum=(LINK_DATUM if c.drilled else RAIL_DATUM) if holes else "",
                instances=instances,
                note=_join(c.note, extra, _overlaps(holes, self.d, self.unit),
                           self._no_diameter() if c.drilled else "")))
        self._copies = []
        return self.parts


def _points(rows) -> list[tuple[str, float, float]]:
    return [(r["name"], float(r["x"]), float(r["y"])) for r in rows]


def _used(sheet: dict) -> str:
    """The range of each prismatic actuator used over the chosen workspace, for a note."""
    rows = [a for a in sheet.get("actuators", []) if a.get("kind") == "prismatic"
            and a.get("used_min") is not None and math.isfinite(a["used_min"])]
    if not rows:
        return ""
    return ("used over the chosen workspace: "
            + ", ".join(f"{a['name']} {a['used_min']:.6g}..{a['used_max']:.6g}" for a in rows))


def _plate_points(sheet: dict) -> tuple[list, dict]:
    pts = [*_points(sheet["plate_joints"]), ("H", 0.0, 0.0)]
    return pts, {"H": "handle"}


def _base_datum(sheet: dict, where: str) -> str:
    return f"{BASE_DATUM} ({where})" if where else BASE_DATUM


def _rpr3(b: _Builder, sheet: dict, mech) -> None:
    bases = _points(sheet["base_joints"])
    on_p = "base joint P" if math.hypot(bases[0][1], bases[0][2]) <= b.tidy.tol else ""
    b.plate("base plate", "fixed base: one pivot per leg (P, Q, R)", bases,
            _base_datum(sheet, on_p))
    pts, kinds = _plate_points(sheet)
    b.plate("moving plate", "the plate: the legs' pivots A, B, C and the handle H", pts,
            PLATE_DATUM, kinds)
    t = sheet["mechanism"]
    plate = [r["name"] for r in sheet["plate_joints"]]
    for i, (base, _, _) in enumerate(bases):
        b.stroke("leg", "prismatic leg (actuated): a pivot hole at each end, base to plate;"
                 " the pivot-to-pivot length runs over the stroke", t["d_min"], t["d_max"],
                 f"leg {i + 1} ({base} to {plate[i]})", note=_used(sheet))


def _fivebar(b: _Builder, sheet: dict, mech) -> None:
    t = sheet["mechanism"]
    bases = _points(sheet["base_joints"])
    b.plate("base plate", "fixed base: the two motors' axes O1, O2", bases,
            _base_datum(sheet, "motor O1's axis"))
    for i in (1, 2):
        b.link("proximal link", "driven by its motor: a hole on the motor's axis, one at the"
               " elbow", t[f"l{i}"], ("motor axis", "elbow"), f"link {i} (l{i}, on O{i})")
    for i in (1, 2):
        b.link("distal link", "passive: a hole at the elbow, one at the handle P (shared by"
               " the two distal links, coaxial)", t[f"L{i}"], ("elbow", "handle P"),
               f"link {i} (L{i})")


def _rrr3(b: _Builder, sheet: dict, mech) -> None:
    bases = _points(sheet["base_joints"])
    symmetric = "base_radius" in sheet["mechanism"]
    b.plate("base plate", "fixed base: the three motors' axes A1, A2, A3", bases,
            _base_datum(sheet, "the centre of the motors' circle" if symmetric else ""))
    pts, kinds = _plate_points(sheet)
    b.plate("moving plate", "the plate: the distal links' pivots and the handle H", pts,
            PLATE_DATUM, kinds)
    plate = [r["name"] for r in sheet["plate_joints"]]
    for i, (base, _, _) in enumerate(bases):  # each leg's own lengths (one per leg, or common)
        b.link("proximal link", "driven by its motor: a hole on the motor's axis, one at the"
               " elbow", mech.l1_legs[i], ("motor axis", "elbow"), f"leg {i + 1} (on {base})")
    for i in range(len(bases)):
        b.link("distal link", "passive: a hole at the elbow, one at the plate joint",
               mech.l2_legs[i], ("elbow", "plate joint"), f"leg {i + 1} (to {plate[i]})")


def _prr3(b: _Builder, sheet: dict, mech) -> None:
    from ..mechanisms.prr3 import rails

    t = sheet["mechanism"]
    lo, hi = float(t["rho_min"]), float(t["rho_max"])
    _, d = rails(mech)  # the rails' directions, the mechanism's own
    pts, kinds = [], {}
    for i, (name, x, y) in enumerate(_points(sheet["base_joints"])):
        pts.append((name, x, y))
        kinds[name] = "rail"
        for end, rho in (("start", lo), ("end", hi)):
            pts.append((f"rail {i + 1} {end}", x + rho * d[i, 0], y + rho * d[i, 1]))
            kinds[f"rail {i + 1} {end}"] = "rail"
    b.plate("base plate", "fixed base: three rails; per rail its base point A_i (rho = 0) and"
            " the axis points where the slider's pivot starts (rho_min) and ends (rho_max)"
            " its stroke", pts, _base_datum(sheet, "the centre of the rails' base circle"
                                            if mech.base_radius is not None
                                            else "the base frame's origin"),
            kinds, note="rail points, not holes: the rail's axis passes through them")
    pts, kinds = _plate_points(sheet)
    b.plate("moving plate", "the plate: the distal links' pivots and the handle H", pts,
            PLATE_DATUM, kinds)
    plate = [r["name"] for r in sheet["plate_joints"]]
    for i, r in enumerate(sheet["base_joints"]):
        b.stroke("rail", "linear rail on the base: the slider's pivot travels from rho_min to"
                 " rho_max along it, measured from the base point A_i; length is that travel"
                 " (the rail is longer by the slider's own length)", lo, hi,
                 f"rail {i + 1} (through {r['name']})", length=hi - lo,
                 points=(("stroke start", 0.0, 0.0), ("stroke end", hi - lo, 0.0)),
                 kinds=(("stroke start", "rail"), ("stroke end", "rail")), drilled=False)
    for i in range(len(plate)):
        b.stroke("slider", "the carriage on a rail (actuated), carrying one pivot hole: its"
                 " distal link's", None, None, f"slider {i + 1} (rail {i + 1})",
                 note=_used(sheet))
    legs = t["l"] if isinstance(t["l"], list) else [t["l"]] * len(plate)  # one, or per leg
    for i in range(len(plate)):
        b.link("distal link", "passive: a hole at the slider's pivot, one at the plate joint",
               legs[i], ("slider pivot", "plate joint"), f"link {i + 1} (to {plate[i]})")


def _serial2r(b: _Builder, sheet: dict, mech) -> None:
    t = sheet["mechanism"]
    b.plate("base plate", "fixed base: the first motor's axis O",
            _points(sheet["base_joints"]), _base_datum(sheet, "the base joint O"))
    b.link("link 1", "driven by the base motor: a hole on its axis O, one at the elbow",
           t["a1"], ("motor axis O", "elbow"), "link 1 (a1)")
    b.link("link 2", "driven at the elbow: a hole at the elbow, the handle at its tip",
           t["a2"], ("elbow", "handle"), "link 2 (a2)", far_kind="handle",
           note="the tip is the handle point, not a hole")


def _generic(b: _Builder, sheet: dict, mech) -> None:
    """A mechanism samm knows no parts of: its plates from the sheet, each segment of its
    drawing at the reference pose as a link."""
    b.plate("base plate", "fixed base: its base joints", _points(sheet["base_joints"]),
            BASE_DATUM)
    if sheet["plate_joints"]:
        pts, kinds = _plate_points(sheet)
        b.plate("moving plate", "the moving body: its joints and the handle H", pts,
                PLATE_DATUM, kinds)
    pose = np.array([math.radians(v) if c.dimension == ANGLE else v
                     for c, v in zip(mech.pose, sheet["reference_pose"].values(), strict=True)])
    for k, seg in enumerate(mech.drawing(pose).links):
        seg = np.asarray(seg, dtype=np.float64)
        b.link("link", "a segment of the drawing", float(np.hypot(*(seg[1] - seg[0]))),
               ("end 1", "end 2"), f"link {k + 1}",
               note=f"measured at the reference pose: samm knows no parts of a {mech.type}"
                    " (an actuated length varies)")


_BUILDERS = {"rpr3": _rpr3, "fivebar": _fivebar, "rrr3": _rrr3, "prr3": _prr3,
             "serial2r": _serial2r}


def design_parts(sheet: dict, mech, build=None) -> list[Part]:
    """The parts of one design.

    Parameters
    ----------
    sheet : dict
        Its design sheet (:func:`samm.exports.sheet.design_sheet`): ``unit``, ``mechanism``
        (the table), ``base_joints``, ``plate_joints``, ``actuators`` (for the range used)
        and, for a mechanism samm knows no parts of, ``reference_pose``.
    mech : Mechanism
        The design (the 3-PRR's rail directions, a plug-in mechanism's drawing).
    build : BuildSettings, optional
        The study's ``[build]`` table (:attr:`samm.study.Study.build`); its
        ``joint_diameter`` is every hole's diameter. None: not given.

    Returns
    -------
    list of Part
        The base plate, the moving plate where there is one, then the links, legs, rails and
        sliders, identical ones counted once.
    """
    diameter = None if build is None else build.joint_diameter
    t = sheet["mechanism"]
    sizes = [v for k, v in t.items() if isinstance(v, int | float) and not isinstance(v, bool)
             and k not in ("beta", "alpha", "rail_angle", "min_transmission")]
    sizes += [c for r in (*sheet["base_joints"], *sheet["plate_joints"]) for c in (r["x"], r["y"])]
    tidy = _Tidy(sizes)
    b = _Builder(sheet, diameter, tidy)
    _BUILDERS.get(mech.type, _generic)(b, sheet, mech)
    return b.finish()


# -- files -----------------------------------------------------------------------------------

PARTS_COLUMNS = ("part", "description", "quantity", "length", "hole_diameter", "stroke_min",
                 "stroke_max", "unit", "instances", "note")
HOLES_COLUMNS = ("part", "hole", "kind", "x", "y", "diameter", "unit", "joints", "datum",
                 "note")


def parts_csv(parts: list[Part]) -> bytes:
    """The parts list as CSV (:data:`PARTS_COLUMNS`): one row per part; an empty cell is a
    value not given (a plate's length, a hole diameter without ``[build]``)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(PARTS_COLUMNS)
    for p in parts:
        w.writerow([p.name, p.description, p.quantity, _fmt(p.length), _fmt(p.hole_diameter),
                    _fmt(p.stroke_min), _fmt(p.stroke_max), p.unit, "; ".join(p.instances),
                    p.note])
    return buf.getvalue().encode("utf-8")


def holes_csv(parts: list[Part]) -> bytes:
    """Every hole of every part as CSV (:data:`HOLES_COLUMNS`), from each part's datum."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(HOLES_COLUMNS)
    for p in parts:
        for h in p.holes:
            dia = p.hole_diameter if h.kind == "hole" else None
            w.writerow([p.name, h.name, h.kind, _fmt(h.x), _fmt(h.y), _fmt(dia), p.unit,
                        "; ".join(h.joints), p.datum, h.note])
    return buf.getvalue().encode("utf-8")


def parts_document(sheet: dict, parts: list[Part], build=None) -> dict:
    """The parts as a JSON-ready dict: the design, the hole diameter, every part."""
    return {
        "samm_parts": PARTS_FORMAT,
        "study": sheet.get("study"),
        "design_id": sheet.get("design_id"),
        "mechanism_type": sheet["mechanism"].get("type"),
        "unit": sheet["unit"],
        "joint_diameter": None if build is None else build.joint_diameter,
        "joint_diameter_note": ("every hole's diameter, the study's [build] joint_diameter"
                                if build is not None and build.joint_diameter is not None
                                else NO_DIAMETER),
        "parts": [p.to_dict() for p in parts],
    }


def parts_json(sheet: dict, parts: list[Part], build=None) -> bytes:
    """:func:`parts_document` as strict JSON (:func:`samm.io.jsonio.dumps`), indented."""
    return (dumps(parts_document(sheet, parts, build), indent=2) + "\n").encode("utf-8")
