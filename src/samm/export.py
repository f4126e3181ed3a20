"""Engineering export of one design of a finished run: a design sheet and a dimensioned drawing.

A designer's next step after choosing a design is to build it. :func:`export_design` writes,
into a directory the caller names (refused when it holds files, unless ``force``):

``design-ID.json`` and ``design-ID.csv``
    The design sheet: the study, the design's ``[mechanism]`` table, every dimension of it with
    the study's unit (lengths) or degrees (angles), the joint coordinates (the base joints in
    the base frame; the plate joints in the plate frame: the handle H at the origin, the plate
    at phi = 0), the workspace the run chose for the design (re-mapped at the final step, its
    characteristics), the range of each actuator actually used over that workspace (every
    usable location at every sampled orientation, from the inverse kinematics) beside its
    limits, and the statics over the workspace: the largest actuator effort per unit handle
    force (worst direction) and, for 3-DOF mechanisms, per unit moment, and with
    ``workspace.actuator_limit`` the handle force guaranteed in every direction.
``design-ID.svg``
    A dimensioned drawing (hand-written SVG): the base (joints, their coordinates, the
    distances between them) and the plate in its frame (joints, handle, side lengths, the
    handle offset); for a mechanism without a plate, the device at a reference pose with its
    link lengths.
``design-ID.dxf``
    The same drawing as DXF (through ezdxf, ``pip install 'samm[cad]'``), with real
    dimension entities, in the study's unit (``$INSUNITS``).

Every file is written atomically (:mod:`samm.io.atomic`). The export is generic over the
mechanism protocol (:mod:`samm.mechanisms.base`): the table keys and their dimensions, the
drawing, the inverse kinematics, the actuators and their range, the statics.
"""

from __future__ import annotations

import csv
import errno
import io
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from xml.sax.saxutils import escape

import numpy as np

from ._units import FORCE_UNIT, force_unit, tidy_degrees
from .errors import SammError, SingularPoseError, UnreachablePoseError
from .io.atomic import atomic_write_bytes
from .io.jsonio import dumps
from .io.run import FinishedRun
from .mechanisms.base import ANGLE, LENGTH

__all__ = ["DXF_EXTRA", "DrawingView", "ExportError", "ExportResult", "design_sheet",
           "drawing_views", "dxf_bytes", "export_design", "export_files", "require_ezdxf",
           "svg_drawing", "write_dxf"]

DXF_EXTRA = "cad"
"""The optional extra that brings ezdxf (``pip install 'samm[cad]'``)."""
MAX_STATIC_POSES = 5000
"""At most this many poses of the workspace go through the statics (the boundary first)."""
_INSUNITS = {"in": 1, "mm": 4, "cm": 5, "m": 6}


class ExportError(SammError):
    """An export cannot be made as asked (an unknown design, a missing library)."""


def require_ezdxf():
    """Import ezdxf, or raise :class:`ExportError` naming the extra that brings it."""
    try:
        import ezdxf
    except ImportError:
        raise ExportError(f"the DXF drawing needs ezdxf: pip install 'samm[{DXF_EXTRA}]'"
                          " (or export without it: --no-dxf)") from None
    return ezdxf


# ----------------------------------------------------------------------------------------------
# The design sheet
# ----------------------------------------------------------------------------------------------
def _chosen_workspace(ev, smart_row: dict | None) -> int:
    """The final map's workspace the run ranked (nearest centroid of the same sign, as the
    pipeline matches them), or the largest when the design was not kept."""
    ws = ev.workspaces
    if len(ws) == 0:
        raise ExportError("the design has no usable workspace at the final step; nothing to"
                          " export")
    if smart_row is None:
        return 0
    same = np.flatnonzero(ws.sign == smart_row["sign"])
    if len(same) == 0:
        return 0
    dist = np.hypot(ws.centroid_x[same] - smart_row["centroid_x"],
                    ws.centroid_y[same] - smart_row["centroid_y"])
    return int(same[int(np.argmin(dist))])


def _workspace_poses(ev, j: int, mech) -> np.ndarray:
    """Every usable pose of workspace ``j``: its cells at every sampled orientation."""
    m = ev.map
    iy, ix = np.nonzero(ev.labels == (j + 1))
    xy = np.stack([m.xs[ix], m.ys[iy]], axis=-1)
    if not mech.has_orientation:
        return xy
    n_phi = len(m.phis)
    poses = np.empty((len(xy) * n_phi, 3))
    poses[:, :2] = np.repeat(xy, n_phi, axis=0)
    poses[:, 2] = np.tile(m.phis, len(xy))
    return poses


def _boundary_first(ev, j: int, mech, limit: int) -> np.ndarray:
    """Up to ``limit`` poses of workspace ``j`` for the statics: the boundary cells' first (the
    efforts peak near the singular curves and the reach), then the interior, evenly strided."""
    m = ev.map
    mask = ev.labels == (j + 1)
    pad = np.pad(mask, 1)
    inner = pad[1:-1, 1:-1] & pad[:-2, 1:-1] & pad[2:, 1:-1] & pad[1:-1, :-2] & pad[1:-1, 2:]
    edge = mask & ~inner
    n_phi = len(m.phis) if mech.has_orientation else 1

    def poses(cells):
        iy, ix = np.nonzero(cells)
        xy = np.stack([m.xs[ix], m.ys[iy]], axis=-1)
        if not mech.has_orientation:
            return xy
        out = np.empty((len(xy) * n_phi, 3))
        out[:, :2] = np.repeat(xy, n_phi, axis=0)
        out[:, 2] = np.tile(m.phis, len(xy))
        return out

    first, rest = poses(edge), poses(mask & inner)
    if len(first) >= limit:
        return first[np.linspace(0, len(first) - 1, limit).round().astype(int)]
    room = limit - len(first)
    if len(rest) > room:
        rest = rest[np.linspace(0, len(rest) - 1, room).round().astype(int)]
    return np.concatenate([first, rest])


def _angle_span(values: np.ndarray) -> tuple[float, float]:
    """(lo, hi) in radians of angles that may straddle +-pi: measured from their circular mean,
    so a range through 180 degrees is one interval (lo may be below -pi, hi above pi)."""
    c = math.atan2(float(np.mean(np.sin(values))), float(np.mean(np.cos(values))))
    d = np.mod(values - c + math.pi, 2 * math.pi) - math.pi
    return c + float(d.min()), c + float(d.max())


def _ik_all(mech, poses: np.ndarray) -> np.ndarray:
    """The actuator values of every pose, (n, n_actuators): in one call where the mechanism's
    ``ik`` takes a batch, else pose by pose."""
    n_act = len(mech.actuators)
    try:
        q = np.asarray(mech.ik(poses), dtype=np.float64)
        if q.shape == (len(poses), n_act):
            return q
    except ValueError:  # an ik of one pose only
        pass
    return np.array([np.asarray(mech.ik(p), dtype=np.float64) for p in poses]
                    ).reshape(len(poses), n_act)


def _actuator_rows(mech, poses: np.ndarray, unit: str) -> list[dict]:
    q = _ik_all(mech, poses)
    rng = mech.actuator_range()
    rows = []
    for i, a in enumerate(mech.actuators):
        v = q[:, i]
        v = v[np.isfinite(v)]
        revolute = a.dimension == ANGLE
        if v.size == 0:
            lo = hi = math.nan
        elif revolute:
            lo, hi = _angle_span(v)
        else:
            lo, hi = float(v.min()), float(v.max())
        conv = math.degrees if revolute else float
        row = {"name": a.name, "kind": a.kind, "unit": "deg" if revolute else unit,
               "used_min": conv(lo), "used_max": conv(hi), "used_span": conv(hi - lo),
               "limit_min": None, "limit_max": None}
        if rng is not None:
            row["limit_min"], row["limit_max"] = conv(float(rng[0][i])), conv(float(rng[1][i]))
        rows.append(row)
    return rows


def _statics(mech, poses: np.ndarray, n_total: int, study) -> dict | None:
    """The largest actuator effort per unit handle force (and moment) over ``poses``."""
    from .mechanisms import statics

    if not len(mech.wrench) or not len(poses):
        return None
    n_act = len(mech.actuators)
    per_force = np.zeros(n_act)
    per_moment = np.zeros(n_act) if len(mech.wrench) >= 3 else None
    used = 0
    for p in poses:
        try:
            m = statics.effort_matrix(mech, p)
        except (SingularPoseError, UnreachablePoseError, ValueError):
            continue
        if not np.all(np.isfinite(m)):
            continue
        used += 1
        np.maximum(per_force, np.linalg.norm(m[:, :2], axis=1), out=per_force)
        if per_moment is not None:
            np.maximum(per_moment, np.abs(m[:, 2]), out=per_moment)
    if not used:
        return None
    unit = study.unit
    effort = [force_unit(unit, 1, 1) if a.dimension == ANGLE else FORCE_UNIT
              for a in mech.actuators]
    out: dict = {
        "poses": used, "workspace_poses": n_total,
        "poses_note": ("every pose of the workspace" if used == n_total else
                       f"{used} of the workspace's {n_total} poses: every boundary location's"
                       " first, then the interior evenly strided"),
        "effort_per_unit_force": [
            {"actuator": a.name, "value": float(v), "unit": f"{e}/{FORCE_UNIT}"}
            for a, v, e in zip(mech.actuators, per_force, effort, strict=True)],
    }
    if per_moment is not None:
        moment = force_unit(unit, 1, 1)
        out["effort_per_unit_moment"] = [
            {"actuator": a.name, "value": float(v), "unit": f"{e}/({moment})"}
            for a, v, e in zip(mech.actuators, per_moment, effort, strict=True)]
    limit = getattr(study.workspace, "actuator_limit", None)
    if limit is not None:
        out["actuator_limit"] = float(limit)
        out["guaranteed_force"] = {"value": float(limit / per_force.max()), "unit": FORCE_UNIT,
                                   "note": "the handle force available in every direction at"
                                           " every pose evaluated, with every actuator within"
                                           " +-actuator_limit"}
        out["peak_effort_for_guaranteed_force"] = [
            {"actuator": a.name, "value": float(limit * v / per_force.max()), "unit": e}
            for a, v, e in zip(mech.actuators, per_force, effort, strict=True)]
    return out


def _dimension_rows(mech, unit: str) -> list[dict]:
    table = mech.to_table()
    rows = []
    for key in type(mech).table_keys:
        if key.name == "type" or key.name not in table:
            continue
        value = table[key.name]
        u = unit if key.dimension == LENGTH else "deg" if key.dimension == ANGLE else ""
        rows.append({"key": key.name, "label": key.label, "value": value, "unit": u})
    return rows


def _joint_rows(mech, pose: np.ndarray) -> tuple[list[dict], list[dict]]:
    """Base joints (base frame) and plate joints (plate frame: H at 0, phi = 0)."""
    d = mech.drawing(pose)
    bases = [{"name": (d.base_labels[i] if i < len(d.base_labels) else f"base {i + 1}"),
              "x": float(x), "y": float(y)} for i, (x, y) in enumerate(np.asarray(d.bases))]
    body = []
    if len(d.body):
        local = _plate_frame(mech, pose, d)
        body = [{"name": (d.body_labels[i] if i < len(d.body_labels) else f"joint {i + 1}"),
                 "x": float(x), "y": float(y)} for i, (x, y) in enumerate(local)]
    return bases, body


def _plate_frame(mech, pose, d) -> np.ndarray:
    """The body's vertices in the plate frame: the handle at the origin, the plate at phi 0."""
    pose = np.asarray(pose, dtype=np.float64)
    phi = mech.orientation(pose) or 0.0  # a body without an orientation: drawn as it is
    c, s = math.cos(-phi), math.sin(-phi)
    rel = np.asarray(d.body, dtype=np.float64) - np.asarray(d.handle, dtype=np.float64)
    return np.round(rel @ np.array([[c, s], [-s, c]]), 12) + 0.0


@dataclass(frozen=True)
class ExportResult:
    """What :func:`export_design` wrote: the sheet (as a dict) and the files, by kind."""

    sheet: dict
    files: dict[str, Path] = field(default_factory=dict)


def design_sheet(run_dir, design_id: int, *, max_static_poses: int = MAX_STATIC_POSES
                 ) -> tuple[dict, object, np.ndarray]:
    """The design sheet of design ``design_id`` of a finished run.

    Returns
    -------
    (sheet, mechanism, reference_pose)
        The sheet as a JSON-ready dict (see the module docstring), the design's geometry and
        the pose its drawing is made at (the chosen workspace's inscribed centre, mid
        orientation range).

    Raises
    ------
    RunDirectoryError
        ``run_dir`` is not a finished run, or its study does not load.
    ExportError
        ``design_id`` is not a design of the run, or has no workspace at the final step.
    """
    from .analysis.evaluation import evaluate
    from .designs import design_space
    from .study import study_from_tables

    run = FinishedRun(run_dir)
    study = run.study(study_from_tables)
    space = design_space(study)
    if isinstance(design_id, bool) or not isinstance(design_id, int | np.integer) \
            or not 0 <= int(design_id) < len(space):
        raise ExportError(f"design {design_id!r}: not a design of this run (its designs are 0"
                          f" to {len(space) - 1})")
    design_id = int(design_id)
    smart = run.table("smart")
    rows = np.flatnonzero(np.asarray(smart.get("design_id", []), dtype=np.int64) == design_id)
    smart_row = None
    if len(rows):
        r = int(rows[np.argmin(np.asarray(smart["rank"])[rows])])
        smart_row = {k: (v[r].item() if hasattr(v[r], "item") else v[r])
                     for k, v in smart.items()}
    mech = space.mechanism(design_id)
    unit = study.unit
    step = study.workspace.final_h_step
    ev = evaluate(mech, study.workspace, step=step)
    j = _chosen_workspace(ev, smart_row)
    ws = ev.workspaces
    poses = _workspace_poses(ev, j, mech)
    phis = ev.map.phis
    ref = np.array([ws.inscribed_x[j], ws.inscribed_y[j], 0.5 * (phis[0] + phis[-1])]
                   if mech.has_orientation else [ws.inscribed_x[j], ws.inscribed_y[j]])
    bases, body = _joint_rows(mech, ref)
    from .workspaces.characteristics import Units

    units = Units.of_study(study)
    row = ws.rows()[j]
    for name, column in ev.layer_characteristics.items():
        row[name] = float(column[j])
    sheet = {
        "samm_export": 1,
        "run": str(run.path),
        "study": study.name,
        "design_id": design_id,
        "mechanism_type": mech.type,
        "description": type(mech).describe_row(space.variables(design_id), unit),
        "unit": unit,
        "mechanism": mech.to_table(),
        "dimensions": _dimension_rows(mech, unit),
        "base_joints": bases,
        "plate_joints": body,
        "reference_pose": {c.name: (tidy_degrees(float(v)) if c.dimension == ANGLE
                                    else float(v)) for c, v in zip(mech.pose, ref, strict=True)},
        "ranked": None if smart_row is None else {
            "rank": int(smart_row["rank"]), "score": float(smart_row["score"]),
            "sweep_workspace": int(smart_row["workspace"])},
        "workspace": {
            "index": j, "step": step, "unit": unit,
            **({"phi_min": tidy_degrees(float(phis[0])), "phi_max": tidy_degrees(float(phis[-1])),
                "phi_samples": len(phis)} if mech.has_orientation else {}),
            "locations": int(row["area_points"]),
            "poses": len(poses),
            "characteristics": {k: {"value": v, "unit": units.of(k)} for k, v in row.items()},
        },
        "actuators": _actuator_rows(mech, poses, unit),
        "statics": _statics(mech, _boundary_first(ev, j, mech, max_static_poses),
                            len(poses), study),
    }
    return sheet, mech, ref


def _csv_bytes(sheet: dict) -> bytes:
    """The sheet as CSV: section, name, value, unit, note."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["section", "name", "value", "unit", "note"])
    for k in ("study", "design_id", "mechanism_type", "description", "unit"):
        w.writerow(["design", k, sheet[k], "", ""])
    for d in sheet["dimensions"]:
        value = d["value"]
        if isinstance(value, list):
            w.writerow(["dimension", f"{d['key']}.x", value[0], d["unit"], d["label"]])
            w.writerow(["dimension", f"{d['key']}.y", value[1], d["unit"], d["label"]])
        else:
            w.writerow(["dimension", d["key"], value, d["unit"], d["label"]])
    for section, rows in (("base_joint", sheet["base_joints"]),
                          ("plate_joint", sheet["plate_joints"])):
        for r in rows:
            note = "base frame" if section == "base_joint" else "plate frame (H at 0, phi 0)"
            w.writerow([section, f"{r['name']}.x", r["x"], sheet["unit"], note])
            w.writerow([section, f"{r['name']}.y", r["y"], sheet["unit"], note])
    for name, c in sheet["workspace"]["characteristics"].items():
        w.writerow(["workspace", name, c["value"], c["unit"], ""])
    for a in sheet["actuators"]:
        for k in ("used_min", "used_max", "used_span", "limit_min", "limit_max"):
            if a[k] is not None:
                w.writerow(["actuator", f"{a['name']}.{k}", a[k], a["unit"], a["kind"]])
    st = sheet["statics"]
    if st:
        for key in ("effort_per_unit_force", "effort_per_unit_moment",
                    "peak_effort_for_guaranteed_force"):
            for r in st.get(key, []):
                w.writerow(["statics", f"{r['actuator']}.{key}", r["value"], r["unit"],
                            st["poses_note"]])
        if "guaranteed_force" in st:
            g = st["guaranteed_force"]
            w.writerow(["statics", "guaranteed_force", g["value"], g["unit"], g["note"]])
    return buf.getvalue().encode("utf-8")


# ----------------------------------------------------------------------------------------------
# The drawing: views shared by the SVG and the DXF
# ----------------------------------------------------------------------------------------------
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


def svg_drawing(sheet: dict, views: list[DrawingView]) -> bytes:
    """The views as one SVG page (mm-free: drawing units scaled to fit, dimensions labelled in
    the study's unit); each dimension is a ``<g class="dimension" data-value=...>``."""
    unit = sheet["unit"]
    panel, margin, right, head = 460.0, 50.0, 130.0, 60.0
    parts = []
    for k, view in enumerate(views):
        coords = [np.array([[x, y]]) for _, x, y in view.points]
        coords += [np.asarray(o) for o in view.outlines] + [np.asarray(s) for s in view.lines]
        allp = np.concatenate(coords) if coords else np.zeros((1, 2))
        lo, hi = allp.min(axis=0), allp.max(axis=0)
        span = float(max(hi[0] - lo[0], hi[1] - lo[1], 1e-9))
        room = panel - margin - right  # the joints' labels run to the right
        scale = room / span
        ox = k * panel + margin + (room - (hi[0] - lo[0]) * scale) / 2
        oy = head + margin + (room + (hi[1] - lo[1]) * scale) / 2

        def tr(p, lo=lo, scale=scale, ox=ox, oy=oy):
            return (ox + (p[0] - lo[0]) * scale, oy - (p[1] - lo[1]) * scale)

        g = [f'<g class="view" data-title="{escape(view.title)}">',
             f'<text x="{k * panel + panel / 2:.2f}" y="{head - 10:.2f}" class="title"'
             f' text-anchor="middle">{escape(view.title)}</text>']
        centre = allp.mean(axis=0)
        for o in view.outlines:
            pts = " ".join(f"{x:.2f},{y:.2f}" for x, y in (tr(p) for p in o))
            g.append(f'<polygon class="outline" points="{pts}"/>')
        for s in view.lines:
            (x1, y1), (x2, y2) = tr(s[0]), tr(s[1])
            g.append(f'<line class="link" x1="{x1:.2f}" y1="{y1:.2f}" x2="{x2:.2f}"'
                     f' y2="{y2:.2f}"/>')
        for p1, p2, value, label in view.dimensions:
            a, b = np.array(tr(p1)), np.array(tr(p2))
            d = b - a
            length = float(np.hypot(*d)) or 1.0
            n = np.array([-d[1], d[0]]) / length
            mid_world = (np.asarray(p1) + np.asarray(p2)) / 2
            mid = np.array(tr(mid_world))
            away = np.array(tr(centre))
            if np.dot(mid - away, n) < 0:
                n = -n  # dimension lines outside the shape
            off = 18.0
            a2, b2 = a + n * off, b + n * off
            text = (f"{label} = " if label else "") + f"{_fmt(value)} {unit}"
            # clear of the dimension line: half the label's width across a steep line
            t = mid + n * (off + 8 + abs(n[0]) * 3.5 * len(text)) + np.array([0.0, 4.0])
            g.append(
                f'<g class="dimension" data-value="{value!r}" data-label="{escape(label)}">'
                f'<line class="ext" x1="{a[0]:.2f}" y1="{a[1]:.2f}" x2="{a2[0]:.2f}"'
                f' y2="{a2[1]:.2f}"/><line class="ext" x1="{b[0]:.2f}" y1="{b[1]:.2f}"'
                f' x2="{b2[0]:.2f}" y2="{b2[1]:.2f}"/>'
                f'<line class="dim" x1="{a2[0]:.2f}" y1="{a2[1]:.2f}" x2="{b2[0]:.2f}"'
                f' y2="{b2[1]:.2f}" marker-start="url(#arrow)" marker-end="url(#arrow)"/>'
                f'<text x="{t[0]:.2f}" y="{t[1]:.2f}" text-anchor="middle">{escape(text)}'
                f'</text></g>')
        for name, x, y in view.points:
            px, py = tr((x, y))
            g.append(f'<g class="joint" data-name="{escape(name)}" data-x="{x!r}"'
                     f' data-y="{y!r}"><circle cx="{px:.2f}" cy="{py:.2f}" r="4"/>'
                     f'<text x="{px + 7:.2f}" y="{py - 7:.2f}">{escape(name)} ({_fmt(x)},'
                     f' {_fmt(y)})</text></g>')
        g.append("</g>")
        parts.append("\n".join(g))
    width = panel * len(views)
    height = head + panel - right + margin + 40
    title = (f"{sheet['study']}, design {sheet['design_id']} ({sheet['mechanism_type']}):"
             f" {sheet['description']}; lengths in {unit}")
    svg = (f'<?xml version="1.0" encoding="UTF-8"?>\n'
           f'<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0f}" height="{height:.0f}"'
           f' viewBox="0 0 {width:.0f} {height:.0f}" data-unit="{escape(unit)}">\n'
           f'<title>{escape(title)}</title>\n'
           '<defs><marker id="arrow" viewBox="0 0 10 10" refX="5" refY="5" markerWidth="6"'
           ' markerHeight="6" orient="auto-start-reverse"><path d="M 0 0 L 10 5 L 0 10 z"/>'
           '</marker></defs>\n'
           '<style>text{font:12px sans-serif} .title{font-weight:bold}'
           ' .outline{fill:#eef3fb;stroke:#000;stroke-width:1.5} .link{stroke:#555;'
           'stroke-width:2} .dim,.ext{stroke:#c00;stroke-width:0.8} .dimension text{fill:#c00}'
           ' circle{fill:#fff;stroke:#000;stroke-width:1.5}</style>\n'
           f'<rect width="100%" height="100%" fill="white"/>\n'
           f'<text x="10" y="20">{escape(title)}</text>\n'
           + "\n".join(parts) + "\n</svg>\n")
    return svg.encode("utf-8")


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


# ----------------------------------------------------------------------------------------------
def export_files(run_dir, design_id: int, *, dxf: bool = True,
                 max_static_poses: int = MAX_STATIC_POSES) -> tuple[dict, dict]:
    """The export's files in memory: ``(sheet, {kind: (file name, bytes)})``, kinds ``json``,
    ``csv``, ``svg`` and (with ``dxf``) ``dxf``; :func:`export_design` writes them, the
    explorer sends them as one zip."""
    if dxf:
        require_ezdxf()
    sheet, mech, pose = design_sheet(run_dir, design_id, max_static_poses=max_static_poses)
    views = drawing_views(sheet, mech, pose)
    stem = f"design-{sheet['design_id']}"
    files = {"json": (f"{stem}.json", (dumps(sheet, indent=2) + "\n").encode("utf-8")),
             "csv": (f"{stem}.csv", _csv_bytes(sheet)),
             "svg": (f"{stem}.svg", svg_drawing(sheet, views))}
    if dxf:
        files["dxf"] = (f"{stem}.dxf", dxf_bytes(sheet, views))
    return sheet, files


def export_design(run_dir, design_id: int, out=None, *, force: bool = False, dxf: bool = True,
                  max_static_poses: int = MAX_STATIC_POSES) -> ExportResult:
    """Write the design sheet and drawing of one design of a finished run into ``out``.

    Parameters
    ----------
    run_dir : path
        A finished run (``samm optimize --out DIR``).
    design_id : int
        The design (any design of the run's space; a kept one exports the workspace the run
        ranked, another its largest workspace at the final step).
    out : path, optional
        The directory to write into (created); default ``RUN_DIR/export-design-ID``.
    force : bool
        Write into ``out`` even when it already holds files (those of the export are replaced).
    dxf : bool
        Also write the DXF drawing (needs ezdxf, ``samm[cad]``).
    max_static_poses : int
        At most this many poses go through the statics.

    Returns
    -------
    ExportResult

    Raises
    ------
    FileExistsError
        ``out`` holds files and ``force`` is false (nothing is written).
    ExportError
        An unknown design, a design without a workspace, or ezdxf missing with ``dxf``.
    RunDirectoryError
        ``run_dir`` is not a finished run.
    """
    if dxf:
        require_ezdxf()
    run_dir = Path(run_dir)
    out = Path(out) if out is not None else run_dir / f"export-design-{design_id}"
    if out.exists() and not out.is_dir():
        raise FileExistsError(errno.EEXIST, "exists and is not a directory", str(out))
    if out.is_dir() and any(out.iterdir()) and not force:
        raise FileExistsError(errno.EEXIST, "already holds files (use --force to write into"
                                            " it)", str(out))
    sheet, contents = export_files(run_dir, design_id, dxf=dxf,
                                   max_static_poses=max_static_poses)
    os.makedirs(out, exist_ok=True)
    files = {kind: atomic_write_bytes(out / name, data)
             for kind, (name, data) in contents.items()}
    return ExportResult(json.loads(dumps(sheet)), files)
