"""The device datasheet of one design of a finished run: the figures a haptic device maker
publishes (Hayward & Astley [1]_), over the workspace the run chose for the design.

The workspace is the design sheet's (:func:`samm.exports.sheet.design_context`: the workspace
the run ranked, re-mapped at the final step); over it :func:`design_datasheet` gives

- the **workspace**: its area, the largest inscribed disc (the workspace's own
  ``inscribed_radius``), the largest inscribed axis-aligned rectangle (W x H, the largest area
  of a block of the workspace's cells, :func:`largest_rectangle`), its bounding box and, for a
  mechanism with an orientation, the orientation range held at every location;
- the **force**: the isotropic force (:func:`samm.mechanisms.statics.isotropic_force`, the
  force available in every direction with every actuator within its limit), its minimum over
  the workspace (the peak force the device guarantees everywhere) and its mean, and for a
  3-DOF mechanism the isotropic torque likewise;
- the **haptic figures** (:mod:`samm.mechanisms.haptics`, method.md §2.12): the position
  resolution (worst and mean), the apparent mass (the least and the most eigenvalue over the
  workspace, the worst anisotropy ratio; the rotational entry of a 3-DOF mechanism) and the
  force resolution (worst and mean), each where the study gives its inputs, else reported as
  not available with the missing keys named;
- the **motor travel** used over the workspace beside each actuator's limits (the sheet's);
- the **assumptions**: the study's unit, every ``[actuators]`` and ``[links]`` value used.

A mean is over the workspace's locations, of each location's worst value over the sampled
orientations (the least force, the coarsest resolution), as the force layer reduces its
orientations; a worst (or least, most) is over every pose evaluated, with the pose it occurs
at. At most ``max_poses`` poses are evaluated (:data:`~samm.exports.sheet.MAX_STATIC_POSES`
by default): the boundary locations first, then the interior evenly strided, every location
at every sampled orientation.

Lengths are in the study's unit, angles in degrees, masses in kg, forces in N (actuator limits
in N·unit for revolute and N for prismatic actuators give forces in N).

References
----------
.. [1] V. Hayward and O. R. Astley, "Performance measures for haptic interfaces", in Robotics
   Research: The 7th International Symposium, Springer, 1996, pp. 195-207.
"""

from __future__ import annotations

import math

import numpy as np

from .._units import FORCE_UNIT, power_unit, tidy_degrees
from ..io.jsonio import dumps
from ..mechanisms.base import ANGLE
from .sheet import (
    MAX_STATIC_POSES,
    DesignContext,
    design_context,
    design_sheet,
    effort_matrices,
    workspace_mask,
)

__all__ = ["datasheet_json", "datasheet_rows", "datasheet_text", "design_datasheet",
           "largest_rectangle"]


# -- the workspace ------------------------------------------------------------------------------
def largest_rectangle(mask) -> tuple[int, int, int, int]:
    """The largest-area block of true cells of a 2-D bool ``mask``: ``(iy0, ix0, rows, cols)``
    (``mask[iy0:iy0 + rows, ix0:ix0 + cols]`` all true; ``(0, 0, 0, 0)`` for none; the first in
    row-major order of its bottom row among equal areas), by the largest rectangle in the
    histogram of each row (a stack, O(n) for n cells).

    Examples
    --------
    >>> m = np.zeros((4, 5), dtype=bool)
    >>> m[1:4, 0:2] = True; m[2:4, 0:5] = True
    >>> largest_rectangle(m)
    (2, 0, 2, 5)
    """
    m = np.asarray(mask, dtype=bool)
    ny, nx = m.shape
    h = np.zeros(nx, dtype=np.int64)
    best = (0, 0, 0, 0)
    area = 0
    for iy in range(ny):
        h = np.where(m[iy], h + 1, 0)
        heights = h.tolist()
        stack: list[int] = []
        for ix in range(nx + 1):
            cur = heights[ix] if ix < nx else 0
            while stack and heights[stack[-1]] >= cur:
                b = heights[stack.pop()]
                left = stack[-1] + 1 if stack else 0
                if b * (ix - left) > area:
                    area = b * (ix - left)
                    best = (iy - b + 1, left, b, ix - left)
            stack.append(ix)
    return best


def _workspace(ctx: DesignContext, characteristics: dict, unit: str) -> dict:
    ev, j, mech, study = ctx.ev, ctx.j, ctx.mech, ctx.study
    m = ev.map
    step = float(m.step)
    mask = workspace_mask(ev, j)
    iy, ix = np.nonzero(mask)
    y0, x0 = int(iy.min()), int(ix.min())
    by, bx, rows, cols = largest_rectangle(mask[y0:iy.max() + 1, x0:ix.max() + 1])
    by, bx = by + y0, bx + x0
    c = {k: v["value"] for k, v in characteristics.items()}
    r = float(c["inscribed_radius"])
    out = {
        "index": j, "step": step, "unit": unit, "locations": int(mask.sum()),
        "area": {"value": float(c["area"]), "unit": power_unit(unit, 2)},
        "inscribed_disc": {"radius": r, "diameter": 2.0 * r, "x": float(c["inscribed_x"]),
                           "y": float(c["inscribed_y"]), "unit": unit},
        "inscribed_rectangle": {
            "width": cols * step, "height": rows * step, "area": cols * rows * step * step,
            "x_min": float(m.xs[bx]) - 0.5 * step, "y_min": float(m.ys[by]) - 0.5 * step,
            "unit": unit,
            "note": "the largest-area axis-aligned block of the workspace's cells (squares of"
                    " side step centred on its points)"},
        "bounding_box": {k: float(c[k]) for k in ("x_min", "x_max", "y_min", "y_max")}
        | {"unit": unit},
        "orientation_range": None,
    }
    if mech.has_orientation:
        out["orientation_range"] = {"min": tidy_degrees(float(m.phis[0])),
                                    "max": tidy_degrees(float(m.phis[-1])),
                                    "samples": len(m.phis), "unit": "deg",
                                    "note": "held at every location of the workspace"}
    rect = study.search.constraints.get("workspace_rect")
    if rect is not None:
        from ..workspaces.rectangle import rectangle_scale

        w, hgt = (float(v) for v in rect)
        s = rectangle_scale(mask, width=w, height=hgt, step=step)
        out["required_rectangle"] = {"width": w, "height": hgt, "scale": s, "fits": s >= 1.0,
                                     "unit": unit}
    return out


def _locations(ev, j: int, limit: int) -> tuple[np.ndarray, int]:
    """Up to ``limit`` locations (n, 2) of workspace ``j``, the boundary's first, then the
    interior evenly strided, and the workspace's number of locations."""
    m = ev.map
    mask = workspace_mask(ev, j)
    pad = np.pad(mask, 1)
    inner = pad[1:-1, 1:-1] & pad[:-2, 1:-1] & pad[2:, 1:-1] & pad[1:-1, :-2] & pad[1:-1, 2:]

    def xy(cells):
        iy, ix = np.nonzero(cells)
        return np.stack([m.xs[ix], m.ys[iy]], axis=-1)

    first, rest = xy(mask & ~inner), xy(mask & inner)
    total = len(first) + len(rest)
    if len(first) >= limit:
        return first[np.linspace(0, len(first) - 1, limit).round().astype(int)], total
    room = limit - len(first)
    if len(rest) > room:
        rest = rest[np.linspace(0, len(rest) - 1, room).round().astype(int)]
    return np.concatenate([first, rest]), total


# -- the per-pose figures -----------------------------------------------------------------------
def _worst_sums(vectors: np.ndarray) -> np.ndarray:
    """:func:`samm.mechanisms.haptics.worst_sum` of each pose's rows: ``vectors`` (N, n, 2)."""
    import itertools

    n = vectors.shape[1]
    signs = np.array([(1.0, *s) for s in itertools.product((1.0, -1.0), repeat=n - 1)])
    return np.max(np.linalg.norm(np.einsum("sn,pnk->psk", signs, vectors), axis=2), axis=1)


def _pose_of(mech, pose) -> dict:
    return {c.name: (tidy_degrees(float(v)) if c.dimension == ANGLE else float(v))
            for c, v in zip(mech.pose, pose, strict=True)}


class _Reducer:
    """Worst and mean of per-pose values (N,) over ``n_phi`` orientations per location."""

    def __init__(self, mech, poses: np.ndarray, n_phi: int):
        self.mech, self.poses, self.n_phi = mech, poses, n_phi

    def extreme(self, values, unit: str, worst: str) -> dict:
        v = np.asarray(values, dtype=np.float64)
        if np.all(np.isnan(v)):
            return {"value": None, "unit": unit, "at": None}
        k = int(np.nanargmin(v) if worst == "min" else np.nanargmax(v))
        return {"value": float(v[k]), "unit": unit, "at": _pose_of(self.mech, self.poses[k])}

    def mean(self, values, unit: str, worst: str) -> dict:
        per = np.asarray(values, dtype=np.float64).reshape(-1, self.n_phi)
        if np.all(np.isnan(per)):
            return {"value": None, "unit": unit}
        with np.errstate(invalid="ignore"):
            loc = np.nanmin(per, axis=1) if worst == "min" else np.nanmax(per, axis=1)
        return {"value": float(np.nanmean(loc)), "unit": unit}


def _steps_or_missing(act, keys):
    """Each key's per-actuator values, or the list of the missing ``actuators.KEY`` names."""
    values = {k: (act.per_actuator(k) if act is not None else None) for k in keys}
    missing = [f"actuators.{k}" for k, v in values.items() if v is None]
    return values, missing


def _unavailable(missing: list[str]) -> dict:
    return {"available": False, "missing": missing}


def _figures(ctx: DesignContext, poses: np.ndarray, n_phi: int, unit: str) -> dict:
    from ..mechanisms import haptics
    from ..mechanisms.statics import actuator_limits
    from ..study import actuator_bounds

    mech, study = ctx.mech, ctx.study
    act, links = study.actuators, study.links
    n = len(mech.actuators)
    red = _Reducer(mech, poses, n_phi)
    mats = effort_matrices(ctx, poses)  # shared with the sheet's statics where they meet
    ok = np.all(np.isfinite(mats.reshape(len(poses), -1)), axis=1)
    out: dict = {"poses_failed": int((~ok).sum())}
    r = np.asarray(act.ratios() if act is not None else (1.0,) * n)
    # the isotropic force and torque (samm.mechanisms.statics)
    if act is None and study.workspace.actuator_limit is None:
        out["force"] = _unavailable(["actuators.limit"])
    else:
        lo, hi = actuator_limits(actuator_bounds(study), n)
        sym = np.minimum(hi, -lo)
        with np.errstate(divide="ignore", invalid="ignore"):
            iso = np.min(sym / np.linalg.norm(mats[:, :, :2], axis=2), axis=1)
        force = {"available": True,
                 "isotropic_min": red.extreme(iso, FORCE_UNIT, "min"),
                 "isotropic_mean": red.mean(iso, FORCE_UNIT, "min")}
        if len(mech.wrench) >= 3:
            moment = f"{FORCE_UNIT}·{unit}"
            with np.errstate(divide="ignore", invalid="ignore"):
                tor = np.min(sym / np.abs(mats[:, :, 2]), axis=1)
            force["isotropic_torque_min"] = red.extreme(tor, moment, "min")
            force["isotropic_torque_mean"] = red.mean(tor, moment, "min")
        out["force"] = force
    # the position resolution: rows Jx[:2, i] = M[i, :2] times each count step
    values, missing = _steps_or_missing(act, ["encoder_cpr"])
    if missing:
        out["position_resolution"] = _unavailable(missing)
    else:
        steps = haptics.count_steps(mech, values["encoder_cpr"], r)
        res = _worst_sums(mats[:, :, :2] * steps[None, :, None])
        out["position_resolution"] = {"available": True,
                                      "worst": red.extreme(res, unit, "max"),
                                      "mean": red.mean(res, unit, "max")}
    # the force resolution: rows of Jq = M^-T times each effort step
    values, missing = _steps_or_missing(act, ["torque_constant", "current_step"])
    if missing:
        out["force_resolution"] = _unavailable(missing)
    else:
        steps = haptics.force_steps(mech, values["torque_constant"], values["current_step"], r)
        jq = np.full_like(mats, np.nan)
        jq[ok] = np.linalg.inv(np.transpose(mats[ok], (0, 2, 1)))
        fres = _worst_sums(jq[:, :, :2] * steps[None, :, None])
        out["force_resolution"] = {"available": True,
                                   "worst": red.extreme(fres, FORCE_UNIT, "max"),
                                   "mean": red.mean(fres, FORCE_UNIT, "max")}
    # the apparent mass (haptics.apparent_mass_matrix, pose by pose)
    rotor = act.per_actuator("rotor_inertia") if act is not None else None
    if rotor is None and links is None:
        out["apparent_mass"] = _unavailable(["actuators.rotor_inertia", "links"])
    else:
        lam = np.full((len(poses), n, n), np.nan)
        for k in np.flatnonzero(ok):
            lam[k] = haptics.apparent_mass_matrix(
                mech, poses[k], mass_per_length=links.mass_per_length if links else 0.0,
                handle_mass=links.handle_mass if links else 0.0,
                rotor_inertia=0.0 if rotor is None else rotor, transmission=r,
                effort=mats[k])
        t = lam[:, :2, :2]
        eig = np.full((len(poses), 2), np.nan)
        eig[ok] = np.linalg.eigvalsh(0.5 * (t[ok] + np.transpose(t[ok], (0, 2, 1))))
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(eig[:, 0] > 0, eig[:, 1] / eig[:, 0], np.where(ok, np.inf, np.nan))
        mass = {"available": True, "min": red.extreme(eig[:, 0], "kg", "min"),
                "max": red.extreme(eig[:, 1], "kg", "max"),
                "ratio_worst": red.extreme(ratio, "", "max")}
        if len(mech.wrench) >= 3:
            rot = f"kg·{power_unit(unit, 2)}"
            mass["rotational_min"] = red.extreme(lam[:, 2, 2], rot, "min")
            mass["rotational_max"] = red.extreme(lam[:, 2, 2], rot, "max")
        out["apparent_mass"] = mass
    return out


# -- the assumptions ----------------------------------------------------------------------------
def _assumptions(ctx: DesignContext, unit: str) -> dict:
    from ..mechanisms import haptics
    from ..study import actuator_bounds

    mech, study = ctx.mech, ctx.study
    act, links = study.actuators, study.links
    n = len(mech.actuators)
    r = act.ratios() if act is not None else (1.0,) * n
    source = ("actuators.limit" if act is not None else "workspace.actuator_limit"
              if study.workspace.actuator_limit is not None else None)
    bounds = None if source is None else actuator_bounds(study)
    from ..mechanisms.statics import actuator_limits

    lo, hi = actuator_limits(bounds if bounds is not None else 1.0, n)
    rows = []
    for i, a in enumerate(mech.actuators):
        rev = a.kind == "revolute"
        row = {"name": a.name, "kind": a.kind, "transmission": float(r[i]),
               "limit": None if source is None else {
                   "min": float(lo[i]), "max": float(hi[i]),
                   "unit": f"{FORCE_UNIT}·{unit}" if rev else FORCE_UNIT,
                   "note": "at the joint (the motor's limit times the transmission)"}}
        given = {k: (act.per_actuator(k) if act is not None else None)
                 for k in ("encoder_cpr", "rotor_inertia", "torque_constant", "current_step")}
        units = {"encoder_cpr": "counts/rev" if rev else f"counts/{unit}",
                 "rotor_inertia": f"kg·{power_unit(unit, 2)}" if rev else "kg",
                 "torque_constant": f"{FORCE_UNIT}·{unit}/A" if rev else f"{FORCE_UNIT}/A",
                 "current_step": "A"}
        for k, v in given.items():
            row[k] = None if v is None else {"value": float(v[i]), "unit": units[k]}
        if given["encoder_cpr"] is not None:
            s = haptics.count_steps(mech, given["encoder_cpr"], r)[i]
            row["count_step"] = {"value": float(s), "unit": "rad" if rev else unit}
        if given["torque_constant"] is not None and given["current_step"] is not None:
            s = haptics.force_steps(mech, given["torque_constant"], given["current_step"], r)[i]
            row["effort_step"] = {"value": float(s),
                                  "unit": f"{FORCE_UNIT}·{unit}" if rev else FORCE_UNIT}
        rows.append(row)
    return {
        "unit": unit, "actuator_limit_source": source, "actuators": rows,
        "links": None if links is None else {
            "mass_per_length": {"value": links.mass_per_length, "unit": f"kg/{unit}"},
            "handle_mass": {"value": links.handle_mass, "unit": "kg"}},
        "mass_model": "every link a uniform bar (mass_per_length times its length), the handle"
                      " mass at H, each actuator's rotor_inertia (a prismatic one's moving"
                      " mass) times its transmission squared (method.md §2.12); a value not"
                      " given counts as zero",
    }


# -- the datasheet ------------------------------------------------------------------------------
def design_datasheet(run_dir, design_id: int, *, max_poses: int = MAX_STATIC_POSES,
                     context: DesignContext | None = None, sheet: dict | None = None) -> dict:
    """The device datasheet of design ``design_id`` of a finished run (see the module
    docstring).

    Parameters
    ----------
    run_dir : path
        A finished run (``samm optimize --out DIR``).
    design_id : int
        Any design of the run's space (a kept one: the workspace the run ranked; another: its
        largest at the final step).
    max_poses : int
        At most this many poses are evaluated (whole locations: every sampled orientation of
        each), the boundary's first.
    context, sheet : optional
        The design's :func:`~samm.exports.sheet.design_context` and design sheet, when the
        caller has them (the export): made otherwise.

    Returns
    -------
    dict
        JSON-ready: ``samm_datasheet`` (1), ``study``, ``design_id``, ``mechanism_type``,
        ``description``, ``unit``, ``force_unit``, ``ranked``, ``workspace`` (``index``, the
        row of the final map's workspaces the sheet describes; area,
        ``inscribed_disc``, ``inscribed_rectangle``, ``bounding_box``,
        ``orientation_range``), ``evaluated`` (poses, locations, how they were chosen),
        ``force``, ``position_resolution``, ``apparent_mass``, ``force_resolution`` (each
        ``{"available": False, "missing": [keys]}`` without its inputs; each figure a
        ``{"value", "unit"}``, an extreme with the pose ``at`` which it occurs),
        ``motor_travel`` (the sheet's actuator rows) and ``assumptions``.

    Raises
    ------
    RunDirectoryError
        ``run_dir`` is not a finished run.
    ExportError
        ``design_id`` is not a design of the run, or has no workspace at the final step.
    ValueError
        ``max_poses`` is not a positive integer.
    """
    if isinstance(max_poses, bool) or not isinstance(max_poses, int) or max_poses < 1:
        raise ValueError(f"max_poses = {max_poses!r}: must be a positive integer")
    ctx = context if context is not None else design_context(run_dir, design_id)
    if sheet is None:
        sheet, _, _ = design_sheet(run_dir, design_id, max_static_poses=1, context=ctx)
    mech, study = ctx.mech, ctx.study
    unit = study.unit
    phis = ctx.ev.map.phis if mech.has_orientation else np.zeros(1)
    n_phi = len(phis)
    xy, n_locations = _locations(ctx.ev, ctx.j, max(1, max_poses // n_phi))
    if mech.has_orientation:
        poses = np.empty((len(xy) * n_phi, 3))
        poses[:, :2] = np.repeat(xy, n_phi, axis=0)
        poses[:, 2] = np.tile(phis, len(xy))
    else:
        poses = xy
    figures = _figures(ctx, poses, n_phi, unit)
    failed = figures.pop("poses_failed")
    every = len(xy) == n_locations
    return {
        "samm_datasheet": 1,
        "study": sheet["study"], "design_id": sheet["design_id"],
        "mechanism_type": sheet["mechanism_type"], "description": sheet["description"],
        "unit": unit, "force_unit": FORCE_UNIT, "ranked": sheet["ranked"],
        "workspace": _workspace(ctx, sheet["workspace"]["characteristics"], unit),
        "evaluated": {
            "poses": len(poses), "locations": len(xy), "orientations": n_phi,
            "workspace_locations": n_locations, "poses_failed": failed,
            "note": ("every location of the workspace" if every else
                     f"{len(xy)} of the workspace's {n_locations} locations: every boundary"
                     " location first, then the interior evenly strided")
                    + (" at every sampled orientation" if mech.has_orientation else "")},
        **figures,
        "motor_travel": sheet["actuators"],
        "assumptions": _assumptions(ctx, unit),
    }


def datasheet_json(ds: dict) -> bytes:
    """The datasheet as strict JSON (:func:`samm.io.jsonio.dumps`), indented, ending in a
    newline."""
    return (dumps(ds, indent=2) + "\n").encode("utf-8")


def _v(fig: dict, digits: int = 4) -> str:
    value = fig["value"]
    text = "-" if value is None or not math.isfinite(value) else f"{value:.{digits}g}"
    return f"{text} {fig['unit']}".rstrip()


def _at(fig: dict) -> str:
    if not fig["at"]:
        return "-"
    return ", ".join(f"{k} = {v:.4g}" for k, v in fig["at"].items())


def _missing(fig: dict) -> str:
    return "not available (the study gives no " + ", ".join(fig["missing"]) + ")"


def datasheet_rows(ds: dict) -> list[tuple[str, list[tuple[str, str]]]]:
    """The datasheet as ``[(section, [(label, text), ...]), ...]``, every figure with its unit
    (what :func:`datasheet_text` and the report's section show)."""
    u = ds["unit"]
    w = ds["workspace"]
    rect, disc, box = w["inscribed_rectangle"], w["inscribed_disc"], w["bounding_box"]
    work = [("usable area", f"{_v(w['area'])} (final step {w['step']:.4g} {u},"
                            f" {w['locations']} locations)"),
            ("largest inscribed rectangle",
             f"{rect['width']:.4g} × {rect['height']:.4g} {u} (from x = {rect['x_min']:.4g},"
             f" y = {rect['y_min']:.4g} {u})"),
            ("largest inscribed disc", f"diameter {disc['diameter']:.4g} {u} (centre"
                                       f" {disc['x']:.4g}, {disc['y']:.4g} {u})"),
            ("bounding box", f"x {box['x_min']:.4g} to {box['x_max']:.4g} {u},"
                             f" y {box['y_min']:.4g} to {box['y_max']:.4g} {u}")]
    if w["orientation_range"]:
        o = w["orientation_range"]
        work.append(("orientation range", f"{o['min']:.4g} to {o['max']:.4g} deg at every"
                                          f" location ({o['samples']} orientations)"))
    if "required_rectangle" in w:
        q = w["required_rectangle"]
        work.append((f"required {q['width']:.4g} × {q['height']:.4g} {u} rectangle",
                     f"{'fits' if q['fits'] else 'does not fit'} (scale {q['scale']:.4g})"))
    f = ds["force"]
    if not f["available"]:
        force = [("isotropic peak force", _missing(f))]
    else:
        force = [("isotropic peak force, least over the workspace",
                  f"{_v(f['isotropic_min'])} (at {_at(f['isotropic_min'])})"),
                 ("isotropic peak force, mean", _v(f["isotropic_mean"]))]
        if "isotropic_torque_min" in f:
            force += [("isotropic torque, least", _v(f["isotropic_torque_min"])),
                      ("isotropic torque, mean", _v(f["isotropic_torque_mean"]))]
    p, m, fr = ds["position_resolution"], ds["apparent_mass"], ds["force_resolution"]
    hap = [("position resolution", _missing(p) if not p["available"] else
            f"worst {_v(p['worst'])} (at {_at(p['worst'])}), mean {_v(p['mean'])}")]
    if not m["available"]:
        hap.append(("apparent mass", _missing(m)))
    else:
        hap.append(("apparent mass", f"{_v(m['min'])} to {_v(m['max'])}, worst anisotropy"
                                     f" (largest / smallest eigenvalue) {_v(m['ratio_worst'])}"))
        if "rotational_min" in m:
            hap.append(("apparent rotational inertia",
                        f"{_v(m['rotational_min'])} to {_v(m['rotational_max'])}"))
    hap.append(("force resolution", _missing(fr) if not fr["available"] else
                f"worst {_v(fr['worst'])} (at {_at(fr['worst'])}), mean {_v(fr['mean'])}"))
    travel = []
    for a in ds["motor_travel"]:
        lim = ("" if a["limit_min"] is None else
               f" (limits {a['limit_min']:.4g} to {a['limit_max']:.4g} {a['unit']})")
        travel.append((a["name"], f"{a['used_min']:.4g} to {a['used_max']:.4g} {a['unit']},"
                                  f" span {a['used_span']:.4g} {a['unit']}{lim}"))
    e, a = ds["evaluated"], ds["assumptions"]
    src = a["actuator_limit_source"]
    assume = [("units", f"lengths in {u}, angles in degrees, masses in kg, forces in"
                        f" {ds['force_unit']}"),
              ("evaluated", f"{e['poses']} poses, {e['note']}"
               + (f"; {e['poses_failed']} poses without statics skipped"
                  if e["poses_failed"] else "")),
              ("actuator limits", f"from {src}" if src else "not given (actuators.limit)")]
    for row in a["actuators"]:
        parts = [f"transmission {row['transmission']:.4g}"]
        if row["limit"]:
            parts.append(f"limit {row['limit']['min']:.4g} to {row['limit']['max']:.4g}"
                         f" {row['limit']['unit']}")
        for k in ("encoder_cpr", "rotor_inertia", "torque_constant", "current_step"):
            parts.append(f"{k} {_v(row[k], 6)}" if row[k] else f"{k} not given")
        assume.append((f"{row['name']} ({row['kind']})", ", ".join(parts)))
    lk = a["links"]
    assume.append(("links", f"mass_per_length {_v(lk['mass_per_length'], 6)}, handle_mass"
                            f" {_v(lk['handle_mass'], 6)}" if lk else
                   "not given ([links] mass_per_length, handle_mass)"))
    assume.append(("mass model", a["mass_model"]))
    return [("Workspace", work), ("Force", force), ("Haptic figures", hap),
            ("Motor travel used", travel), ("Assumptions", assume)]


def datasheet_text(ds: dict) -> str:
    """The datasheet as Markdown text (``samm datasheet``'s output and the export's
    ``design-ID-datasheet.md``), every figure with its unit."""
    lines = [f"# Datasheet: design {ds['design_id']} of {ds['study']}", "",
             f"{ds['mechanism_type']}: {ds['description']}", ""]
    if ds["ranked"]:
        lines += [f"Rank {ds['ranked']['rank']} of the run (score {ds['ranked']['score']:.4g}).",
                  ""]
    for title, rows in datasheet_rows(ds):
        lines += [f"## {title}", "", *(f"- {k}: {v}" for k, v in rows), ""]
    return "\n".join(lines)
