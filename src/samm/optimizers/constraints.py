"""Design-level constraints and objectives: what a search (and the grid's filter) asks of a design.

Constraints follow pymoo's convention: one violation per design and constraint, feasible where
it is <= 0. The designer's constraints (``[design.constraints]``) read the mechanism's base
joints (:meth:`samm.mechanisms.base.MechanismBase.base_points`):

- ``min_base_spacing = s``: ``s - min_{i<j} |B_i - B_j|``;
- ``max_base_span = w``: ``max_{i<j} |B_i - B_j| - w``.

The prescribed workspaces are bounds on a candidate (a row of the candidate table):
``workspace_disc = r`` on its ``inscribed_radius``, ``workspace_rect = [W, H]`` on its
rectangle scale ``s`` (:func:`rectangle_scales`: the largest ``s`` such that an axis-aligned
``s·W x s·H`` rectangle lies in the workspace's cells; ``s >= 1`` is feasible). A study with
``workspace_rect`` has the sweep compute it while each design's labels are in memory (the
candidate column :data:`RECT_SCALE`, :mod:`samm.workspaces.rectangle`); for a table without
that column (a run made before it, or a baseline swept without the rectangle)
:func:`rectangle_scales` computes the same values after the sweep, from the design's map re-made
at the sweep step (:func:`samm.maps.phi_range_map`, the values the sweep labels), and only for
rows whose bounding box and area allow the rectangle at all (the others get that bound, < 1).

A design's objectives in a search are those of its *representative* candidate: its first
workspace (in the candidate table's order, 0 = largest) that is a candidate
(``candidates = "best_per_design"`` allows only workspace 0) and passes the thresholds; a design
with none is infeasible, its ``thresholds`` violation the smallest over its candidates of the
summed relative threshold violations (one plus the number of thresholds when it has no
candidate at all). This module does not import :mod:`samm.selection` (a higher layer): the
pipeline passes the objectives as ``(name, direction)`` pairs and the thresholds as bounds.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from ..workspaces.rectangle import RECT_RTOL as _RECT_RTOL
from ..workspaces.rectangle import SCALE_COLUMN

__all__ = ["RECT_COLUMNS", "RECT_SCALE", "base_violations", "design_objectives", "designer_mask",
           "pivot_constrained", "pivot_violations", "rectangle_scales", "rows_within_constraints"]

RECT_SCALE = SCALE_COLUMN
"""The rectangle scale's column: the candidate table's with ``workspace_rect``, and a search's
goal column."""
RECT_COLUMNS = ("design_id", "workspace", "sign", "area_points", "x_min", "x_max", "y_min",
                "y_max")
"""The candidate columns :func:`rectangle_scales` reads."""


def _pair_distances(points: np.ndarray) -> np.ndarray:
    """Distances between every pair of base joints, shape (n, k (k - 1) / 2)."""
    k = points.shape[1]
    i, j = np.triu_indices(k, 1)
    return np.hypot(points[:, i, 0] - points[:, j, 0], points[:, i, 1] - points[:, j, 1])


def base_violations(mechanism_class, params: np.ndarray,
                    constraints: Mapping[str, float]) -> dict[str, np.ndarray]:
    """The designer's constraint violations of packed designs (``G <= 0`` is feasible).

    Parameters
    ----------
    mechanism_class : type
        The designs' class.
    params : ndarray of shape (n, n_params)
        Packed designs (:meth:`~samm.mechanisms.base.MechanismBase.pack`).
    constraints : mapping
        ``min_base_spacing`` and/or ``max_base_span`` (lengths); other keys are ignored.

    Returns
    -------
    dict of str to ndarray of shape (n,)

    Examples
    --------
    >>> import numpy as np
    >>> from samm.mechanisms import mechanism_from_table
    >>> m = mechanism_from_table({"type": "rpr3", "base_q": [3, 0], "base_r": [0, 4]})
    >>> g = base_violations(type(m), m.params[None, :], {"min_base_spacing": 3.5,
    ...                                                  "max_base_span": 5.0})
    >>> float(g["min_base_spacing"][0]), float(g["max_base_span"][0])
    (0.5, 0.0)
    """
    out: dict[str, np.ndarray] = {}
    if not any(k in constraints for k in ("min_base_spacing", "max_base_span")):
        return out  # workspace_disc is a bound on candidates, not on the base
    d = _pair_distances(mechanism_class.base_points(np.asarray(params, dtype=np.float64)))
    if "min_base_spacing" in constraints:
        out["min_base_spacing"] = constraints["min_base_spacing"] - d.min(axis=1)
    if "max_base_span" in constraints:
        out["max_base_span"] = d.max(axis=1) - constraints["max_base_span"]
    return out


def pivot_constrained(study) -> bool:
    """Whether a search of ``study`` has the ``pivot_spacing`` constraint (issue 28: a
    ``[build]`` table with ``joint_diameter``)."""
    build = getattr(study, "build", None)
    return build is not None and build.joint_diameter is not None


def pivot_violations(study, names, values: np.ndarray) -> np.ndarray:
    """``joint_diameter - pivot_spacing`` of designs ``values`` (columns ``names``) of
    ``study`` (:func:`samm.designs.buildability.pivot_spacing`; feasible where <= 0, a
    design whose pivots are one shared axis and have no other pair gets -joint_diameter)."""
    from ..designs import DesignSpace
    from ..designs.buildability import pivot_spacing

    space = DesignSpace(tuple(names), np.ascontiguousarray(values, dtype=np.float64),
                        study.mechanism)
    spacing = pivot_spacing(space)
    d = study.build.joint_diameter
    return d - np.where(np.isfinite(spacing), spacing, 2.0 * d)


def designer_mask(mechanism_class, params: np.ndarray,
                  constraints: Mapping[str, float]) -> np.ndarray:
    """Which packed designs satisfy every designer constraint, bool (n,)."""
    keep = np.ones(np.asarray(params).shape[0], dtype=bool)
    for g in base_violations(mechanism_class, params, constraints).values():
        keep &= g <= 0
    return keep


def _scale_bound(columns: Mapping[str, np.ndarray], rect, step: float) -> np.ndarray:
    """An upper bound of each row's rectangle scale from its bounding box and area: a block of
    a x b cells needs a box of at least a x b cells and a·b <= area_points."""
    w, h = rect
    nx = np.rint((np.asarray(columns["x_max"]) - np.asarray(columns["x_min"])) / step) + 1
    ny = np.rint((np.asarray(columns["y_max"]) - np.asarray(columns["y_min"])) / step) + 1
    area = np.asarray(columns["area_points"], dtype=np.float64) * (step * step)
    return np.minimum(np.minimum(nx * step / w, ny * step / h), np.sqrt(area / (w * h)))


def rectangle_scales(space, workspace, columns: Mapping[str, np.ndarray],
                     rect: tuple[float, float]) -> np.ndarray:
    """The rectangle scale of candidate rows (see the module docstring).

    Parameters
    ----------
    space : DesignSpace
        The run's designs (``design_id`` indexes it).
    workspace : WorkspaceSettings
        The study's ``[workspace]`` (the sweep step, the orientations, the threshold).
    columns : mapping of str to ndarray
        The rows' :data:`RECT_COLUMNS`.
    rect : (float, float)
        ``(W, H)``, in the study's unit.

    Returns
    -------
    ndarray of shape (n,)
        The scale of each row (1.0 where it is within 1e-9 of 1): exact where the rectangle
        may fit, the bound of ``_scale_bound`` (< 1) where it cannot.

    Raises
    ------
    RuntimeError
        If a re-made map does not give back a row's workspace (not the sweep's map).
    """
    from ..maps import phi_range_map
    from ..workspaces import characterize, label
    from ..workspaces.rectangle import rectangle_scale

    step = float(workspace.h_step)
    s = _scale_bound(columns, rect, step)
    todo = np.flatnonzero(s >= 1.0 - _RECT_RTOL)
    ids = np.asarray(columns["design_id"], dtype=np.int64)
    for d in np.unique(ids[todo]):
        m = phi_range_map(space.mechanism(int(d)), step=step, phi_min=workspace.phi_min,
                          phi_max=workspace.phi_max, phi_step=workspace.phi_step,
                          threshold=workspace.threshold)
        labels, signs = label(m.values)
        ws = characterize(m.values, labels, signs, step=m.step, origin=m.origin)
        for r in todo[ids[todo] == d]:
            j = int(columns["workspace"][r])
            if (j >= len(ws.label) or ws.area_points[j] != columns["area_points"][r]
                    or ws.sign[j] != columns["sign"][r]
                    or abs(ws.x_min[j] - columns["x_min"][r]) > 1e-6 * step
                    or abs(ws.y_max[j] - columns["y_max"][r]) > 1e-6 * step):
                raise RuntimeError(f"design {int(d)}: its re-made map at step {step:g} does not"
                                   f" hold workspace {j} of the candidate table")
            lab = int(ws.label[j])
            rows_, cols_ = np.nonzero(labels == lab)
            mask = labels[rows_.min():rows_.max() + 1, cols_.min():cols_.max() + 1] == lab
            s[r] = rectangle_scale(mask, width=rect[0], height=rect[1], step=step)
    return np.where(np.abs(s - 1.0) <= _RECT_RTOL, 1.0, s)


def rows_within_constraints(space, columns: Mapping[str, np.ndarray],
                            constraints: Mapping[str, float], workspace=None) -> np.ndarray:
    """Which candidate rows satisfy the designer's constraints (the grid's filter stage, and
    the explorer's): their design's base joints, their workspace's ``inscribed_radius`` and
    (``workspace_rect``: the column :data:`RECT_SCALE` when the rows have it, else computed
    by :func:`rectangle_scales`, which needs ``workspace``, the study's ``[workspace]``, and
    the columns of :data:`RECT_COLUMNS`) its rectangle scale.

    Parameters
    ----------
    space : DesignSpace
        The run's designs (``design_id`` indexes it).
    columns : mapping of str to ndarray
        The rows (``design_id``; ``inscribed_radius`` for ``workspace_disc``;
        :data:`RECT_COLUMNS` for ``workspace_rect``).
    constraints : mapping
        ``[design.constraints]``.

    Returns
    -------
    ndarray of shape (n,), bool
    """
    ids = np.asarray(columns["design_id"], dtype=np.int64)
    keep = np.ones(ids.size, dtype=bool)
    if any(k in constraints for k in ("min_base_spacing", "max_base_span")) and ids.size:
        used = np.unique(ids)
        ok = designer_mask(space.mechanism_class,
                           space.mechanism_class.pack(space.base, space.names,
                                                      space.values[used]), constraints)
        keep &= ok[np.searchsorted(used, ids)]
    if "workspace_disc" in constraints:
        keep &= np.asarray(columns["inscribed_radius"]) >= constraints["workspace_disc"]
    if "workspace_rect" in constraints and ids.size and RECT_SCALE in columns:
        keep &= np.asarray(columns[RECT_SCALE]) >= 1.0
    elif "workspace_rect" in constraints and ids.size:
        if workspace is None:
            raise ValueError("workspace: the study's [workspace] is needed for workspace_rect")
        todo = np.flatnonzero(keep)  # the rows the other constraints keep
        scales = rectangle_scales(space, workspace, {k: np.asarray(columns[k])[todo]
                                                     for k in RECT_COLUMNS},
                                  constraints["workspace_rect"])
        keep[todo] = scales >= 1.0
    return keep


def design_objectives(rows: Mapping[str, np.ndarray], start: int, n: int,
                      objectives: Sequence[tuple[str, str]],
                      thresholds: Mapping[str, tuple[float | None, float | None]],
                      best_per_design: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """The objectives (minimize form) and threshold violation of designs ``start:start + n``.

    Parameters
    ----------
    rows : mapping of str to ndarray
        Their candidate rows (sorted by design id, then workspace, as the sweep writes them).
    start, n : int
        The designs' first id and count.
    objectives : sequence of (name, "max" | "min")
    thresholds : mapping of str to (lo, hi)
        Inclusive bounds, None for an open side.
    best_per_design : bool
        Only workspace 0 of each design is a candidate.

    Returns
    -------
    F : ndarray of shape (n, len(objectives))
        A maximized objective negated; 0 for a design with no representative candidate.
    G : ndarray of shape (n,)
        0 for a design with one, the violation described in the module docstring otherwise.

    Examples
    --------
    >>> import numpy as np
    >>> rows = {"design_id": np.array([10, 10, 12]), "workspace": np.array([0, 1, 0]),
    ...         "area": np.array([1.0, 5.0, 8.0]), "std": np.array([0.1, 0.2, 0.3])}
    >>> F, G = design_objectives(rows, 10, 3, [("area", "max"), ("std", "min")],
    ...                          {"area": (4.0, None)})
    >>> F.tolist(), G.tolist()
    ([[-5.0, 0.2], [0.0, 0.0], [-8.0, 0.3]], [0.0, 2.0, 0.0])
    """
    local = np.asarray(rows["design_id"], dtype=np.int64) - int(start)
    m = len(local)
    Fr = np.empty((m, len(objectives)))
    for j, (name, direction) in enumerate(objectives):
        v = np.asarray(rows[name], dtype=np.float64)
        Fr[:, j] = -v if direction == "max" else v
    violation = np.zeros(m)
    for name, (lo, hi) in thresholds.items():
        v = np.asarray(rows[name], dtype=np.float64)
        with np.errstate(invalid="ignore", divide="ignore"):
            if lo is not None:
                violation += np.where(np.isnan(v), 1.0,
                                      np.maximum(0.0, lo - v) / max(abs(lo), 1e-12))
            if hi is not None:
                violation += np.where(np.isnan(v), 1.0,
                                      np.maximum(0.0, v - hi) / max(abs(hi), 1e-12))
    candidate = np.all(np.isfinite(Fr), axis=1)
    if best_per_design:
        candidate &= np.asarray(rows["workspace"]) == 0
    violation[~candidate] = np.inf
    passing = np.flatnonzero(candidate & (violation == 0))
    F = np.zeros((n, len(objectives)))
    G = np.full(n, float(len(thresholds) + 1))
    if m:
        np.minimum.at(G, local, violation)
    if passing.size:
        # rows are sorted by design, then workspace: the first passing row of each design
        designs, first = np.unique(local[passing], return_index=True)
        F[designs] = Fr[passing[first]]
        G[designs] = 0.0
    return F, G
