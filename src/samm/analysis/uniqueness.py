"""Uniqueness domains: do the actuator values of a workspace determine its pose?

A workspace (:func:`samm.workspaces.label`) is singularity-free, but that does not make the
inverse kinematics one-to-one on it: a cuspidal 3-RPR can reach two poses of one workspace with
the same leg lengths (Innocenti & Parenti-Castelli 1992; Zein, Wenger & Chablat, Mechanism and
Machine Theory 43(4), 2008). A haptic loop that tracks the pose from its sensors needs a
*uniqueness domain*: no two usable poses of the workspace share their actuator values.

What is computed (docs/method.md §3.1). The usable poses of workspace j are the grid points of
label j, each at every sampled orientation ``phis`` (for a mechanism whose pose is ``(x, y)``
only, the points alone). For each such pose p, the forward kinematics of its actuator values
``ik(p)`` gives every assembly mode q (:meth:`~samm.mechanisms.base.MechanismBase.fk_batch`).
A mode q *lies in the workspace* when

* q is not p (``|x_q - x_p| + |y_q - y_p| > tol·L`` or ``|wrap(phi_q - phi_p)| > tol``, with
  ``tol = 1e-6`` and L the design's grid half-width),
* its nearest grid point (rounding ``(x_q - x0)/step`` and ``(y_q - y0)/step``) carries label j,
* its orientation lies in ``[phis[0], phis[-1]]`` (to 1e-9 rad, angles wrapped), and
* its det J has the workspace's sign.

p is *non-unique* when some mode q of ``ik(p)`` lies in the workspace; (p, q) is a witness. The
workspace's ``uniqueness`` is the fraction of its usable poses that are unique: 1 for a
uniqueness domain (at the map's resolution), lower otherwise.

:func:`workspace_uniqueness` runs a compiled membership kernel on the mechanism's compiled FK;
:func:`_uniqueness_reference` is its plain NumPy version (FK given by the caller, e.g. the
scanning FK of :mod:`samm.mechanisms.rpr3._reference`), for the tests.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._jit import jit

__all__ = ["Uniqueness", "workspace_uniqueness"]

_TOL = 1e-6
_PHI_TOL = 1e-9


@dataclass(frozen=True, eq=False)
class Uniqueness:
    """Whether each workspace of a map is a uniqueness domain.

    Attributes
    ----------
    label : ndarray of shape (k,), int32
        The workspaces checked (their labels in the map's label array).
    poses : ndarray of shape (k,), int64
        Usable poses checked in each workspace (grid points × orientations).
    non_unique : ndarray of shape (k,), int64
        Poses whose actuator values have another assembly mode in the same workspace.
    uniqueness : ndarray of shape (k,), float64
        ``1 - non_unique / poses``: 1 for a uniqueness domain.
    witnesses : list of ndarray of shape (w, 2, n_pose)
        Per workspace, up to ``max_witnesses`` pairs (p, q) sharing their actuator values
        (angles in radians), in the order the poses were checked.
    """

    label: np.ndarray
    poses: np.ndarray
    non_unique: np.ndarray
    uniqueness: np.ndarray
    witnesses: list

    @property
    def is_domain(self) -> np.ndarray:
        """True for the workspaces that are uniqueness domains (no witness)."""
        return self.non_unique == 0

    def of(self, label: int) -> int:
        """The index of workspace ``label`` in these arrays (KeyError if it was not checked)."""
        hit = np.flatnonzero(self.label == label)
        if hit.size == 0:
            raise KeyError(f"workspace label {label} was not checked")
        return int(hit[0])


@jit
def _wrap(a):
    return math.atan2(math.sin(a), math.cos(a))


@jit
def _member(q, det, labels, lab, sign, x0, y0, step, phi0, span, full):
    """Whether pose q (its det J ``det``) lies in workspace ``lab`` (module docstring)."""
    if not (det * sign > 0.0):
        return False
    ix = math.floor((q[0] - x0) / step + 0.5)
    iy = math.floor((q[1] - y0) / step + 0.5)
    if ix < 0 or iy < 0 or iy >= labels.shape[0] or ix >= labels.shape[1]:
        return False
    if labels[iy, ix] != lab:
        return False
    if q.shape[0] > 2 and not full:
        d = _wrap(q[2] - phi0)
        if d < -_PHI_TOL:
            d += 2.0 * math.pi
        if d > span + _PHI_TOL:
            return False
    return True


@jit
def _uniqueness_kernel(poses, sols, dets, counts, labels, lab, sign, x0, y0, step, phi0, span,
                       full, scale, out_flag, out_other):
    """For each pose i: out_flag[i] = whether a mode of its FK (other than itself) lies in
    workspace ``lab``; out_other[i] = that mode's index in ``sols[i]`` (-1 if none)."""
    n_pose = poses.shape[1]
    for i in range(poses.shape[0]):
        out_flag[i] = False
        out_other[i] = -1
        for s in range(counts[i]):
            q = sols[i, s]
            dist = abs(q[0] - poses[i, 0]) + abs(q[1] - poses[i, 1])
            same = dist <= _TOL * scale
            if n_pose > 2:
                same = same and abs(_wrap(q[2] - poses[i, 2])) <= _TOL
            if same:
                continue
            if _member(q, dets[i, s], labels, lab, sign, x0, y0, step, phi0, span, full):
                out_flag[i] = True
                out_other[i] = s
                break


def _workspace_poses(labels, lab, xs, ys, phis, n_pose, stride=1):
    iy, ix = np.nonzero(labels == lab)
    if stride > 1:
        keep = (ix % stride == 0) & (iy % stride == 0)
        if keep.any():
            iy, ix = iy[keep], ix[keep]
    pts = np.stack([xs[ix], ys[iy]], axis=-1)
    if n_pose == 2:
        return pts
    if stride > 1:  # every stride-th orientation too, and the last
        phis = phis[np.unique(np.r_[np.arange(0, phis.size, stride), phis.size - 1])]
    k = phis.size
    out = np.empty((pts.shape[0], k, 3))
    out[:, :, :2] = pts[:, None, :]
    out[:, :, 2] = phis[None, :]
    return out.reshape(-1, 3)


def _ik_rows(mech, poses):
    """Actuator values of every row of ``poses`` (:meth:`ik_batch`, vectorized where the
    mechanism has it)."""
    n_act = len(mech.actuators)
    if hasattr(mech, "ik_batch"):
        return np.asarray(mech.ik_batch(poses), dtype=np.float64).reshape(-1, n_act)
    return np.array([mech.ik(p) for p in poses], dtype=np.float64).reshape(-1, n_act)


def _phi_range(phis):
    phi0 = float(phis[0])
    span = float(phis[-1] - phis[0])
    return phi0, span, bool(span >= 2.0 * math.pi - 1e-12)


def _check(the_map, labels):
    """(labels, signs per label, xs, ys, phis, step) of a map and its workspace labels."""
    values = np.asarray(the_map.values, dtype=np.float64)
    labels = np.ascontiguousarray(labels, dtype=np.int32)
    if labels.shape != values.shape:
        raise ValueError(f"labels must have the map's shape {values.shape}; got {labels.shape}")
    k = int(labels.max(initial=0))
    signs = np.zeros(k, dtype=np.int8)
    flat, lab = values.ravel(), labels.ravel()
    first = np.full(k + 1, -1, dtype=np.int64)
    idx = np.flatnonzero(lab)
    first[lab[idx[::-1]]] = idx[::-1]  # the first point of each label
    for j in range(1, k + 1):
        if first[j] < 0 or not flat[first[j]] != 0:
            raise ValueError(f"labels: label {j} has no usable point; use label(values)")
        signs[j - 1] = 1 if flat[first[j]] > 0 else -1
    phis = np.atleast_1d(np.asarray(the_map.phis, dtype=np.float64))
    return (labels, signs, np.asarray(the_map.xs, dtype=np.float64),
            np.asarray(the_map.ys, dtype=np.float64), phis, float(the_map.step))


def workspace_uniqueness(mech, the_map, labels, *, which=None, max_witnesses: int = 10,
                         stride: int = 1) -> Uniqueness:
    """Whether each workspace is a uniqueness domain over its orientation range.

    Parameters
    ----------
    mech : MechanismBase
        The design (any mechanism with an FK: :meth:`fk_batch`).
    the_map : ManipulabilityMap
        Its phi-range map (:func:`samm.maps.phi_range_map`): grid, step and orientations.
    labels : ndarray of shape (ny, nx)
        Workspace labels of the map (:func:`samm.workspaces.label`); 0 is unusable.
    which : iterable of int, optional
        The labels to check (every label by default).
    max_witnesses : int, default 10
        Pairs kept per workspace.
    stride : int, default 1
        Check the poses of every ``stride``-th grid point along x and y only (of the map's
        whole grid; every point of a workspace too small to hold one), at every
        ``stride``-th orientation (and the last); the other modes are still located on the
        full map. 1: every usable pose.

    Returns
    -------
    Uniqueness

    Raises
    ------
    NotAvailableError
        For a mechanism without forward kinematics.
    ValueError
        For inconsistent arrays.

    Examples
    --------
    >>> from samm.study import load_study
    >>> from samm.analysis.evaluation import evaluate
    >>> study = load_study(preset="harris2010")
    >>> ev = evaluate(study.mechanism, study.workspace)
    >>> u = workspace_uniqueness(ev.mechanism, ev.map, ev.labels)
    >>> u.label.tolist(), u.is_domain.tolist()
    ([1, 2], [True, True])
    """
    if isinstance(stride, bool) or not isinstance(stride, int | np.integer) or stride < 1:
        raise ValueError(f"stride = {stride!r}: must be an integer >= 1")
    labels, signs, xs, ys, phis, step = _check(the_map, labels)
    which = range(1, signs.size + 1) if which is None else [int(w) for w in which]
    n_pose = len(mech.pose)
    phi0, span, full = _phi_range(phis)
    scale = float(mech.grid_half_width())
    out = {"label": [], "poses": [], "non_unique": [], "witnesses": []}
    for lab in which:
        if not 1 <= lab <= signs.size:
            raise ValueError(f"which: label {lab} is not one of 1..{signs.size}")
        poses = np.ascontiguousarray(_workspace_poses(labels, lab, xs, ys, phis, n_pose,
                                                      int(stride)))
        q = _ik_rows(mech, poses)
        sols, dets, counts = mech.fk_batch(q)
        sols = np.ascontiguousarray(sols[..., :n_pose], dtype=np.float64)
        dets = np.ascontiguousarray(dets, dtype=np.float64)
        counts = np.ascontiguousarray(np.maximum(counts, 0), dtype=np.int64)
        flag = np.empty(poses.shape[0], dtype=np.bool_)
        other = np.empty(poses.shape[0], dtype=np.int64)
        _uniqueness_kernel(poses, sols, dets, counts, labels, lab, float(signs[lab - 1]),
                           float(xs[0]), float(ys[0]), float(step), phi0, span, full, scale,
                           flag, other)
        hit = np.flatnonzero(flag)[:max_witnesses]
        wit = np.stack([poses[hit], sols[hit, other[hit]]], axis=1) if hit.size else \
            np.empty((0, 2, n_pose))
        out["label"].append(lab)
        out["poses"].append(poses.shape[0])
        out["non_unique"].append(int(flag.sum()))
        out["witnesses"].append(wit)
    return _result(out)


def _result(out) -> Uniqueness:
    poses = np.asarray(out["poses"], dtype=np.int64)
    non = np.asarray(out["non_unique"], dtype=np.int64)
    with np.errstate(invalid="ignore", divide="ignore"):
        u = np.where(poses > 0, 1.0 - non / np.maximum(poses, 1), np.nan)
    return Uniqueness(np.asarray(out["label"], dtype=np.int32), poses, non, u,
                      out["witnesses"])


def _uniqueness_reference(mech, the_map, labels, *, fk, which=None,
                          max_witnesses: int = 10) -> Uniqueness:
    """Plain NumPy version of :func:`workspace_uniqueness`, with the FK ``fk(values) ->
    (poses (n, n_pose), det_j (n,))`` given by the caller (one row of actuator values)."""
    labels, signs, xs, ys, phis, step = _check(the_map, labels)
    which = range(1, signs.size + 1) if which is None else [int(w) for w in which]
    n_pose = len(mech.pose)
    phi0, span, full = _phi_range(phis)
    scale = float(mech.grid_half_width())
    out = {"label": [], "poses": [], "non_unique": [], "witnesses": []}
    for lab in which:
        poses = _workspace_poses(labels, lab, xs, ys, phis, n_pose)
        sign = signs[lab - 1]
        n_non, wit = 0, []
        for p in poses:
            qs, det = fk(np.asarray(mech.ik(p), dtype=np.float64))
            qs = np.asarray(qs, dtype=np.float64).reshape(-1, n_pose)
            det = np.asarray(det, dtype=np.float64).reshape(-1)
            if qs.shape[0] == 0:
                continue
            far = np.abs(qs[:, 0] - p[0]) + np.abs(qs[:, 1] - p[1]) > _TOL * scale
            if n_pose > 2:
                dphi = np.angle(np.exp(1j * (qs[:, 2] - p[2])))
                far |= np.abs(dphi) > _TOL
            ix = np.floor((qs[:, 0] - xs[0]) / step + 0.5).astype(np.int64)
            iy = np.floor((qs[:, 1] - ys[0]) / step + 0.5).astype(np.int64)
            inside = (ix >= 0) & (iy >= 0) & (ix < xs.size) & (iy < ys.size)
            lab_q = np.zeros(qs.shape[0], dtype=np.int64)
            lab_q[inside] = labels[iy[inside], ix[inside]]
            ok = far & (lab_q == lab) & (det * sign > 0)
            if n_pose > 2 and not full:
                d = np.angle(np.exp(1j * (qs[:, 2] - phi0)))
                d = np.where(d < -_PHI_TOL, d + 2 * np.pi, d)
                ok &= d <= span + _PHI_TOL
            if ok.any():
                n_non += 1
                if len(wit) < max_witnesses:
                    wit.append(np.stack([p, qs[int(np.argmax(ok))]]))
        out["label"].append(lab)
        out["poses"].append(poses.shape[0])
        out["non_unique"].append(n_non)
        out["witnesses"].append(np.array(wit).reshape(-1, 2, n_pose))
    return _result(out)
