"""The explorer's movable design: one design's scene, and everything at one pose of it.

:class:`DesignPoses`, a base of :class:`samm.explorer.state.ExplorerRun`, answers the design
card's "move the design" view:

``GET /api/design/{id}/scene``
    the design drawn to scale over its workspaces: the final map's usable cells of each
    workspace (as row runs) and their outlines (cell edges), the grid, the orientation range,
    the threshold T, the actuators and their limits, a start pose inside the largest workspace;
``GET /api/design/{id}/pose?x=..&y=..&phi=..``
    at one pose (``phi`` in degrees, 3-DOF mechanisms only; lengths in the study's unit): the
    inverse kinematics in the design's working mode, the drawing (every joint and link,
    :meth:`drawing <samm.mechanisms.base.Mechanism.drawing>`), each actuator's value against its
    limits (degrees for revolute ones), the manipulability ω (the map's own per-pose value,
    ``reachable_manipulability``) and T, the force polygon and isotropic force where the study
    gives actuator limits (:mod:`samm.mechanisms.statics`), the haptic figures where the study
    maps the haptic layers (:func:`samm.mechanisms.haptics.haptic_figures`), the workspace of
    the final map the location lies in, and a ``status``: ``ok``, ``outside`` (no inverse
    kinematics, or a condition of the map other than the actuator limits), ``limit`` (an
    actuator beyond its limits) or ``singular`` (|ω| < T), with the reason.

Query parameters are checked here (:func:`parse_pose`): 400 naming the parameter for one that is
missing, unknown, repeated, not a number, not finite or too large.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np

from .._checks import MAX_MAGNITUDE
from ..errors import NotAvailableError, SammError
from ..maps.layers import haptic_layer_names
from .guard import ClientError

__all__ = ["DesignPoses", "actuator_limits_of", "outline", "parse_pose"]

_MAX_QUERY = 2_000  # characters of a query string the pose endpoint reads


def parse_pose(items, mech, default_phi: float = 0.0) -> np.ndarray:
    """The pose of a ``/pose`` query (``items``: its ``(name, value)`` pairs) for ``mech``.

    ``x`` and ``y`` (the study's length unit) are required; ``phi`` (degrees) is taken by a
    mechanism whose pose has an orientation, ``default_phi`` (radians) when not given.

    Returns
    -------
    ndarray
        The pose in the mechanism's coordinates (radians for the orientation).

    Raises
    ------
    ClientError
        400 naming the parameter: missing, unknown, given twice, not a finite number of
        magnitude at most 1e15, or ``phi`` for a mechanism without an orientation.
    """
    oriented = mech.has_orientation
    known = ("x", "y", "phi") if oriented else ("x", "y")
    given: dict[str, float] = {}
    for name, text in items:
        if name not in known:
            extra = "" if name != "phi" else f" (a {mech.type} design has no orientation)"
            raise ClientError(400, f"unknown query parameter {name[:40]!r}{extra}; known:"
                                   f" {', '.join(known)}")
        if name in given:
            raise ClientError(400, f"query parameter {name} is given twice")
        try:
            v = float(text)
        except (TypeError, ValueError):
            raise ClientError(400, f"query parameter {name} must be a number, got"
                                   f" {str(text)[:40]!r}") from None
        if not math.isfinite(v):
            raise ClientError(400, f"query parameter {name} must be finite, got {text[:40]!r}")
        if abs(v) > MAX_MAGNITUDE:
            raise ClientError(400, f"query parameter {name} is too large (at most"
                                   f" {MAX_MAGNITUDE:g} in magnitude), got {text[:40]!r}")
        given[name] = v
    for name in ("x", "y"):
        if name not in given:
            raise ClientError(400, f"query parameter {name} is missing (the handle's {name} in"
                                   " the study's length unit)")
    # the pose in the mechanism's own order of coordinates: lengths x, y, the angle phi
    values = {"x": given["x"], "y": given["y"],
              "phi": math.radians(given["phi"]) if "phi" in given else default_phi}
    pose = np.zeros(len(mech.pose))
    lengths = iter(("x", "y"))
    for k, c in enumerate(mech.pose):
        pose[k] = values["phi"] if c.dimension == "angle" else values[next(lengths)]
    return pose


def actuator_limits_of(mech) -> list[tuple[float, float] | None]:
    """Each actuator's limits ``(lo, hi)`` (radians for a revolute one), None where it has
    none: the mechanism's ``actuator_range()``, else its ``<actuator>_limits`` fields (the
    five-bar's and the 3-RRR's motor ranges), else its ``rho_min``/``rho_max`` stroke (the
    3-PRR's sliders)."""
    rng = mech.actuator_range()
    n = len(mech.actuators)
    if rng is not None:
        return [(float(rng[0][i]), float(rng[1][i])) for i in range(n)]
    out: list[tuple[float, float] | None] = []
    for a in mech.actuators:
        lim = getattr(mech, f"{a.name}_limits", None)
        if lim is None and hasattr(mech, "rho_min") and a.name.startswith("rho"):
            lim = (mech.rho_min, mech.rho_max)
        out.append(None if lim is None else (float(lim[0]), float(lim[1])))
    return out


def _runs(row: np.ndarray) -> list[tuple[int, int]]:
    """The runs ``[a, b)`` of True in a boolean vector."""
    d = np.diff(np.concatenate([[0], row.astype(np.int8), [0]]))
    return list(zip(np.flatnonzero(d == 1).tolist(), np.flatnonzero(d == -1).tolist(),
                    strict=True))


def outline(mask: np.ndarray, xs: np.ndarray, ys: np.ndarray, step: float) -> dict:
    """A region of grid cells (``mask[iy, ix]``, each cell the square of side ``step`` about
    ``(xs[ix], ys[iy])``) as ``runs`` (``[x_left, x_right, y_centre]`` per row run of cells:
    its area) and ``edges`` (``[x1, y1, x2, y2]``: the cell sides between the region and the
    rest, merged along rows and columns: its outline)."""
    mask = np.asarray(mask, dtype=bool)
    h = 0.5 * step
    x0, y0 = float(xs[0]) - h, float(ys[0]) - h
    runs = [[x0 + a * step, x0 + b * step, float(ys[iy])]
            for iy in range(mask.shape[0]) for a, b in _runs(mask[iy])]
    p = np.pad(mask, 1)
    edges = []
    horizontal = p[1:, 1:-1] != p[:-1, 1:-1]  # (ny + 1, nx): the side below row k
    for k in range(horizontal.shape[0]):
        edges += [[x0 + a * step, y0 + k * step, x0 + b * step, y0 + k * step]
                  for a, b in _runs(horizontal[k])]
    vertical = p[1:-1, 1:] != p[1:-1, :-1]  # (ny, nx + 1): the side left of column k
    for k in range(vertical.shape[1]):
        edges += [[x0 + k * step, y0 + a * step, x0 + k * step, y0 + b * step]
                  for a, b in _runs(vertical[:, k])]
    return {"runs": runs, "edges": edges}


def _drawing(mech, pose) -> dict | None:
    try:
        d = mech.drawing(pose)
    except (SammError, ValueError, np.linalg.LinAlgError):
        return None
    out = {"bases": np.asarray(d.bases, dtype=np.float64).tolist(),
           "links": [np.asarray(s, dtype=np.float64).tolist() for s in d.links],
           "body": np.asarray(d.body, dtype=np.float64).reshape(-1, 2).tolist(),
           "handle": np.asarray(d.handle, dtype=np.float64).tolist(),
           "label": d.label, "base_labels": list(d.base_labels),
           "body_labels": list(d.body_labels)}
    points = [*out["bases"], *(p for s in out["links"] for p in s), *out["body"],
              out["handle"]]
    return out if all(math.isfinite(v) for p in points for v in p) else None


class DesignPoses:
    """The movable view of one design of a run (a base of
    :class:`~samm.explorer.state.ExplorerRun`, whose ``study``, ``space``, ``units`` and
    ``evaluation()`` it uses)."""

    def _pose_context(self, i: int) -> SimpleNamespace:
        """Design ``i``'s mechanism, its final map's labels and what every pose answer uses."""
        cache = self.__dict__.setdefault("_pose_contexts", {})
        if i not in cache:
            if len(cache) >= 64:
                cache.pop(next(iter(cache)))
            mech = self.space.mechanism(i)
            ev = self.evaluation(i)
            ws = self.study.workspace
            study = self.study
            force = study.actuators is not None or ws.actuator_limit is not None
            cache[i] = SimpleNamespace(
                mech=mech, ev=ev, limits=actuator_limits_of(mech), force=force,
                haptic=haptic_layer_names(ws.layers),
                # haptic_figures reads the design from .mechanism, the rest from the study
                haptic_study=SimpleNamespace(mechanism=mech, actuators=study.actuators,
                                             links=study.links))
        return cache[i]

    # -- the scene ---------------------------------------------------------------------------
    def pose_scene(self, i: int) -> dict:
        """What ``/api/design/{i}/scene`` answers (see the module docstring)."""
        c = self._pose_context(i)
        mech, ev, ws = c.mech, c.ev, self.study.workspace
        m = ev.map
        oriented = mech.has_orientation
        mid_phi = 0.5 * (ws.phi_min + ws.phi_max) if oriented else 0.0
        regions = []
        for j, lab in enumerate(np.asarray(ev.workspaces.label).tolist()):
            regions.append({"workspace": j, "sign": int(np.sign(
                np.nanmean(m.values[ev.labels == lab]))),
                **outline(ev.labels == lab, m.xs, m.ys, m.step)})
        if regions:  # the largest workspace's location of largest |omega|, mid orientation
            inside = ev.labels == ev.workspaces.label[0]
            score = np.where(inside, np.abs(np.nan_to_num(m.values)), -1.0)
            iy, ix = np.unravel_index(int(np.argmax(score)), score.shape)
            start = [float(m.xs[ix]), float(m.ys[iy])]
        else:
            start = [float(v) for v in mech.grid_center()]
        pose = parse_pose([("x", start[0]), ("y", start[1])], mech, mid_phi)
        drawing = _drawing(mech, pose)
        # the view: the workspaces and the device at the start pose (the grid without either)
        pts = [[r[k], r[2] + s * 0.5 * m.step] for w in regions for r in w["runs"]
               for k in (0, 1) for s in (-1, 1)]
        if not regions:
            pts += [[float(m.xs[0]), float(m.ys[0])], [float(m.xs[-1]), float(m.ys[-1])]]
        if drawing is not None:
            pts += drawing["bases"] + [p for s in drawing["links"] for p in s]
        pts_a = np.array(pts)
        lo, hi = pts_a.min(axis=0), pts_a.max(axis=0)
        pad = 0.06 * float(max(hi - lo)) + m.step
        return {
            "design_id": i,
            "type": mech.type,
            "unit": self.study.unit,
            "omega_unit": self.units.det_j,
            "oriented": oriented,
            "phi_range": ([math.degrees(ws.phi_min), math.degrees(ws.phi_max)]
                          if oriented else None),
            "threshold": float(ws.threshold),
            "step": float(m.step),
            "grid": {"x": [float(m.xs[0]), float(m.xs[-1])],
                     "y": [float(m.ys[0]), float(m.ys[-1])]},
            "extent": [float(lo[0] - pad), float(hi[0] + pad), float(lo[1] - pad),
                       float(hi[1] + pad)],
            "workspaces": regions,
            "start": {"x": start[0], "y": start[1],
                      **({"phi": math.degrees(mid_phi)} if oriented else {})},
            "actuators": [self._actuator_info(a, lim) for a, lim in
                          zip(mech.actuators, c.limits, strict=True)],
            "force": c.force,
            "haptic": list(c.haptic),
            "pose_url": f"/api/design/{i}/pose",
        }

    def _actuator_info(self, a, lim) -> dict:
        rev = a.kind == "revolute"
        conv = math.degrees if rev else float
        return {"name": a.name, "kind": a.kind, "unit": "deg" if rev else self.study.unit,
                "min": None if lim is None else conv(lim[0]),
                "max": None if lim is None else conv(lim[1])}

    # -- one pose ----------------------------------------------------------------------------
    def pose_at(self, i: int, items) -> dict:
        """What ``/api/design/{i}/pose`` answers for the query ``items`` ((name, value)
        pairs); ClientError 400 for a bad parameter (:func:`parse_pose`)."""
        items = list(items)
        if sum(len(str(k)) + len(str(v)) for k, v in items) > _MAX_QUERY:
            raise ClientError(400, f"the query is longer than {_MAX_QUERY} characters")
        c = self._pose_context(i)
        mech, ws = c.mech, self.study.workspace
        mid_phi = 0.5 * (ws.phi_min + ws.phi_max) if mech.has_orientation else 0.0
        pose = parse_pose(items, mech, mid_phi)
        return self.pose_answer(c, pose)

    def pose_answer(self, c: SimpleNamespace, pose: np.ndarray) -> dict:
        """Everything at ``pose`` of the design of context ``c`` (:meth:`_pose_context`)."""
        mech, ws, unit = c.mech, self.study.workspace, self.study.unit
        with np.errstate(invalid="ignore", divide="ignore"):
            q = np.asarray(mech.ik(pose), dtype=np.float64).reshape(-1)
        reached = bool(np.all(np.isfinite(q)))
        within = ([bool(v) for v in mech.actuators_within_limits(q)] if reached
                  else [False] * len(q))
        actuators = []
        for a, v, lim, ok in zip(mech.actuators, q, c.limits, within, strict=True):
            row = self._actuator_info(a, lim)
            if not math.isfinite(v):
                value = None
            elif a.kind == "revolute":  # shown where its range is (limits are modulo 2 pi)
                base = lim[0] if lim is not None else -math.pi
                value = math.degrees(base + float(np.mod(v - base, 2 * math.pi)))
            else:
                value = float(v)
            actuators.append({**row, "value": value, "within": ok})
        with np.errstate(invalid="ignore", divide="ignore"):
            usable, w = mech.reachable_manipulability(pose[None])
        usable = bool(np.asarray(usable).reshape(-1)[0]) and reached
        omega = float(np.asarray(w).reshape(-1)[0]) if usable else None
        if omega is None and reached:
            try:
                omega = float(mech.manipulability_at(pose))
            except (SammError, ValueError, np.linalg.LinAlgError):
                omega = None
        if omega is not None and not math.isfinite(omega):
            omega = None
        t = float(ws.threshold)
        if not reached:
            status, reason = "outside", ("no inverse kinematics solution: the pose is out of"
                                         " reach in the design's working mode")
        elif not all(within):
            status = "limit"
            reason = ", ".join(
                f"{r['name']} = {r['value']:.4g} {r['unit']} outside [{r['min']:.4g},"
                f" {r['max']:.4g}] {r['unit']}" if r["min"] is not None
                else f"{r['name']} outside its range"
                for r in actuators if not r["within"])
        elif not usable:
            status, reason = "outside", ("not usable in the map although the actuators reach it"
                                         " (the design's assembly mode, transmission margin or"
                                         " passive joint limits exclude it)")
        elif not abs(omega) >= t:
            status, reason = "singular", (f"near a singularity: |ω| = {abs(omega):.4g} < T ="
                                          f" {t:.4g} {self.units.det_j}".rstrip())
        else:
            status, reason = "ok", ""
        notes = []
        if mech.has_orientation:
            phi = mech.orientation(pose)
            if not ws.phi_min - 1e-12 <= phi <= ws.phi_max + 1e-12:
                notes.append(f"φ = {math.degrees(phi):.4g}° is outside the study's orientation"
                             f" range [{math.degrees(ws.phi_min):.4g}°,"
                             f" {math.degrees(ws.phi_max):.4g}°]")
        workspace = self._workspace_at(c, pose)
        if workspace is None:
            notes.append("the handle's location is in no workspace of the final map")
        out = {
            "pose": {"x": float(pose[0]), "y": float(pose[1]),
                     **({"phi": math.degrees(mech.orientation(pose))}
                        if mech.has_orientation else {})},
            "status": status,
            "reason": reason,
            "notes": notes,
            "reachable": reached,
            "usable": usable,
            "actuators": actuators,
            "omega": omega,
            "threshold": t,
            "omega_unit": self.units.det_j,
            "workspace": workspace,
            "drawing": _drawing(mech, pose) if reached else None,
        }
        if c.force:
            out["force"] = self._force(c, pose, reached, unit)
        if c.haptic:
            out["haptic"] = self._haptic(c, pose, reached)
        return out

    @staticmethod
    def _workspace_at(c, pose) -> int | None:
        """The workspace (index, largest first) of the final map's cell holding the handle."""
        m, ev = c.ev.map, c.ev
        ix = int(np.rint((pose[0] - m.xs[0]) / m.step))
        iy = int(np.rint((pose[1] - m.ys[0]) / m.step))
        if not (0 <= ix < len(m.xs) and 0 <= iy < len(m.ys)):
            return None
        lab = int(ev.labels[iy, ix])
        hits = np.flatnonzero(np.asarray(ev.workspaces.label) == lab) if lab else []
        return int(hits[0]) if len(hits) else None

    def _force(self, c, pose, reached: bool, unit: str) -> dict:
        from ..mechanisms import statics
        from ..study import actuator_bounds

        if not reached:
            return {"available": False, "reason": "out of reach"}
        limit = actuator_bounds(self.study)
        try:
            poly = statics.force_polygon(c.mech, pose, limit)
            out = {"available": True, "unit": "N", "polygon": poly.tolist(),
                   "isotropic": statics.isotropic_force(c.mech, pose, limit)}
            if len(c.mech.wrench) >= 3:
                out["isotropic_torque"] = statics.isotropic_torque(c.mech, pose, limit)
                out["torque_unit"] = f"N·{unit}"
        except (SammError, ValueError, np.linalg.LinAlgError, NotAvailableError) as exc:
            return {"available": False, "reason": f"no statics at this pose: {exc}"}
        return out

    def _haptic(self, c, pose, reached: bool) -> dict:
        from ..mechanisms.haptics import haptic_figures

        if not reached:
            return {"available": False, "reason": "out of reach"}
        try:
            f = haptic_figures(c.haptic_study, pose)
        except (SammError, ValueError, np.linalg.LinAlgError) as exc:
            return {"available": False, "reason": f"no haptic figures at this pose: {exc}"}
        return {"available": True, "layers": list(c.haptic),
                "position_resolution": f["position_resolution"],
                "position_resolution_unit": self.study.unit,
                "force_resolution": f["force_resolution"], "force_resolution_unit": "N",
                "apparent_mass": f.get("apparent_mass"), "apparent_mass_unit": "kg"}
