"""The design sheet of one design of a finished run: its numbers, as JSON and CSV.

The study, the design's ``[mechanism]`` table, every dimension of it with the study's unit
(lengths) or degrees (angles), the joint coordinates (the base joints in the base frame; the
plate joints in the plate frame: the handle H at the origin, the plate at phi = 0), the
workspace the run chose for the design (re-mapped at the final step, its characteristics), the
range of each actuator actually used over that workspace (every usable location at every
sampled orientation, from the inverse kinematics) beside its limits, and the statics over the
workspace (:mod:`samm.exports` describes the whole export).
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, field

import numpy as np

from .._units import FORCE_UNIT, force_unit, tidy_degrees
from ..errors import SammError
from ..io.jsonio import dumps
from ..io.run import FinishedRun
from ..mechanisms import statics
from ..mechanisms.base import ANGLE, LENGTH

__all__ = ["MAX_STATIC_POSES", "DesignContext", "ExportError", "design_context", "design_sheet",
           "effort_matrices", "sheet_csv", "sheet_json"]

MAX_STATIC_POSES = 1000
"""At most this many poses of the workspace go through the statics (the boundary first: the
efforts peak there; each pose is a few plain-NumPy solves, about half a millisecond)."""


class ExportError(SammError):
    """An export cannot be made as asked (an unknown design, a missing library)."""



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


def workspace_mask(ev, j: int) -> np.ndarray:
    """The cells of row ``j`` of ``ev.workspaces``: ``ev.labels == ev.workspaces.label[j]`` (the
    rows are ordered by the workspaces' characteristics, not by their labels)."""
    return ev.labels == int(ev.workspaces.label[j])


def _workspace_poses(ev, j: int, mech) -> np.ndarray:
    """Every usable pose of workspace ``j``: its cells at every sampled orientation."""
    m = ev.map
    iy, ix = np.nonzero(workspace_mask(ev, j))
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
    mask = workspace_mask(ev, j)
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
    """The actuator values of every pose, (n, n_actuators): the mechanism's ``ik_batch``
    (vectorized where its inverse kinematics is; the same values as ``ik`` pose by pose), or
    ``ik`` pose by pose for a mechanism without one."""
    shape = (len(poses), len(mech.actuators))
    if hasattr(mech, "ik_batch"):
        return np.asarray(mech.ik_batch(poses), dtype=np.float64).reshape(shape)
    return np.array([np.asarray(mech.ik(p), dtype=np.float64) for p in poses]).reshape(shape)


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


def _statics(ctx: DesignContext, poses: np.ndarray, n_total: int) -> dict | None:
    """The largest actuator effort per unit handle force (and moment) over ``poses``."""
    mech, study = ctx.mech, ctx.study
    if not len(mech.wrench) or not len(poses):
        return None
    n_act = len(mech.actuators)
    per_force = np.zeros(n_act)
    per_moment = np.zeros(n_act) if len(mech.wrench) >= 3 else None
    used = 0
    for m in effort_matrices(ctx, poses):
        if not np.all(np.isfinite(m)):  # the statics failed there, or are not finite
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
        body = [{"name": (d.body_labels[i] if i < len(d.body_labels) else f"C{i + 1}"),
                 "x": float(x), "y": float(y)} for i, (x, y) in enumerate(local)]
    return bases, body


def _plate_frame(mech, pose, d) -> np.ndarray:
    """The body's vertices in the plate frame: the handle at the origin, the plate at phi 0."""
    pose = np.asarray(pose, dtype=np.float64)
    phi = mech.orientation(pose) or 0.0  # a body without an orientation: drawn as it is
    c, s = math.cos(-phi), math.sin(-phi)
    rel = np.asarray(d.body, dtype=np.float64) - np.asarray(d.handle, dtype=np.float64)
    return np.round(rel @ np.array([[c, s], [-s, c]]), 12) + 0.0


@dataclass(frozen=True, eq=False)
class DesignContext:
    """What the design sheet is made from: the run's study and design space, the design's
    geometry, its map at the final step (the one the run stored, :mod:`samm.analysis.stored`, for
a kept design; else mapped again) and the workspace the run chose in it (index ``j``
    of ``ev.workspaces``), and the run's ranked row of the design (None when not kept).
    :func:`design_context` makes it; the datasheet (:mod:`samm.exports.datasheet`) reuses
    it, so that both describe one workspace."""

    run: object
    study: object
    space: object
    mech: object
    ev: object
    j: int
    smart_row: dict | None
    efforts: dict = field(default_factory=dict, repr=False)
    """The effort matrices computed so far (:func:`effort_matrices`), by pose: the sheet's
    statics and the datasheet's compute a pose they share once."""


def effort_matrices(ctx: DesignContext, poses: np.ndarray) -> np.ndarray:
    """Each pose's :func:`~samm.mechanisms.statics.effort_matrix` (N, n_actuators, n_wrench),
    NaN where the statics fail (a singular or unreachable pose); a pose computed before for
    ``ctx`` (the same float64 values, bit for bit) is not computed again, and the others are
    computed together (:func:`~samm.mechanisms.statics.effort_matrices`)."""
    mech = ctx.mech
    x = np.asarray(poses, dtype=np.float64)
    done = ctx.efforts
    keys = [p.tobytes() for p in x]
    new = [k for k, key in enumerate(keys) if key not in done]
    if new:
        for k, m in zip(new, statics.effort_matrices(mech, x[new]), strict=True):
            done[keys[k]] = m
    shape = (len(mech.actuators), len(mech.wrench))
    return np.stack([done[key] for key in keys]) if keys else np.full((0, *shape), np.nan)


def design_context(run_dir, design_id: int) -> DesignContext:
    """The :class:`DesignContext` of design ``design_id`` of a finished run (its final map).

    Raises
    ------
    RunDirectoryError
        ``run_dir`` is not a finished run, or its study does not load.
    ExportError
        ``design_id`` is not a design of the run, or has no workspace at the final step.
    """
    from ..analysis.stored import final_evaluation  # no kernel until it maps a design
    from ..designs import design_space
    from ..study import study_from_tables

    run = FinishedRun(run_dir)
    study = run.study(study_from_tables)
    run.require_planar(study, "a design of the run (its sheet, drawing, datasheet, certificate)")
    if study.search.strategy == "grid":
        space = design_space(study)
    else:  # a search's designs are its candidates' rows, by design id
        from ..runs import run_design_space

        space = run_design_space(study, run.table(
            "candidates", ["design_id", *study.search.variables]))
    if isinstance(design_id, bool) or not isinstance(design_id, int | np.integer) \
            or not 0 <= int(design_id) < len(space):
        raise ExportError(f"design {design_id!r}: not a design of this run (its designs are 0"
                          f" to {len(space) - 1})")
    design_id = int(design_id)
    if np.isnan(space.values[design_id]).any():
        raise ExportError(f"design {design_id}: the search did not evaluate it; nothing to"
                          " export")
    smart = run.table("smart")
    rows = np.flatnonzero(np.asarray(smart.get("design_id", []), dtype=np.int64) == design_id)
    smart_row = None
    if len(rows):
        r = int(rows[np.argmin(np.asarray(smart["rank"])[rows])])
        smart_row = {k: (v[r].item() if hasattr(v[r], "item") else v[r])
                     for k, v in smart.items()}
    mech = space.mechanism(design_id)
    # a kept design's final map, as the run stored it; else (another design, an older run) mapped
    ev = final_evaluation(run.path, design_id, mech, study.workspace)
    return DesignContext(run, study, space, mech, ev, _chosen_workspace(ev, smart_row),
                         smart_row)


def design_sheet(run_dir, design_id: int, *, max_static_poses: int = MAX_STATIC_POSES,
                 context: DesignContext | None = None) -> tuple[dict, object, np.ndarray]:
    """The design sheet of design ``design_id`` of a finished run.

    Parameters
    ----------
    run_dir : path
        A finished run.
    design_id : int
        The design.
    max_static_poses : int
        At most this many poses go through the statics.
    context : DesignContext, optional
        The design's :func:`design_context`, when the caller has it already (it is made
        otherwise).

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
    ctx = context if context is not None else design_context(run_dir, design_id)
    run, study, space, mech, ev, j = ctx.run, ctx.study, ctx.space, ctx.mech, ctx.ev, ctx.j
    smart_row = ctx.smart_row
    design_id = int(design_id)
    unit = study.unit
    step = study.workspace.final_h_step
    ws = ev.workspaces
    poses = _workspace_poses(ev, j, mech)
    phis = ev.map.phis
    ref = np.array([ws.inscribed_x[j], ws.inscribed_y[j], 0.5 * (phis[0] + phis[-1])]
                   if mech.has_orientation else [ws.inscribed_x[j], ws.inscribed_y[j]])
    bases, body = _joint_rows(mech, ref)
    from ..workspaces.characteristics import Units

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
        "build": None if study.build is None else study.build.to_table(),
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
        "statics": _statics(ctx, _boundary_first(ev, j, mech, max_static_poses), len(poses)),
    }
    return sheet, mech, ref


def sheet_json(sheet: dict) -> bytes:
    """The sheet as strict JSON (:func:`samm.io.jsonio.dumps`), indented, ending in a newline."""
    return (dumps(sheet, indent=2) + "\n").encode("utf-8")


def _readable(value):
    """A CSV cell: a float to 12 significant digits and 12 decimals (21.6, not
    21.599999999999998; 0, not 3.674e-16 or -0.0); anything else as it is."""
    if isinstance(value, float) and math.isfinite(value):
        return f"{round(value, 12) + 0.0:.12g}"  # + 0.0: -0.0 is 0
    return value


class _Rows:
    """A csv writer whose numbers are :func:`_readable`."""

    def __init__(self, w):
        self._w = w

    def writerow(self, row):
        self._w.writerow([_readable(v) for v in row])


def sheet_csv(sheet: dict) -> bytes:
    """The sheet as CSV: section, name, value, unit, note; the numbers to 12 significant
    digits (the JSON holds them exactly)."""
    buf = io.StringIO()
    w = _Rows(csv.writer(buf, lineterminator="\n"))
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

