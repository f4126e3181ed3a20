"""Is a design cuspidal within its joint limits? (docs/method.md §3.3)

A parallel mechanism is *cuspidal* when it can change assembly mode without crossing a
singularity (Innocenti & Parenti-Castelli 1992; Zein, Wenger & Chablat, Mechanism and Machine
Theory 43(4), 2008; Coste 2010): then two poses with the same actuator values lie in one aspect,
and the actuator values do not tell them apart even away from the singularities.

:func:`cusp_check` looks for such a change in two steps:

1. *the same-sign test*, over the actuator space: the actuator values of an ``n^m`` grid over
   their limits (``n`` per actuator) are solved by the forward kinematics (every mode, with its
   det J); a sample with two modes of the same det J sign, each with ``|det J|`` above the
   aspects' threshold, is a *candidate*;
2. *confirmation*: both modes of a candidate are located in the aspects of the design
   (:func:`samm.analysis.aspects.aspects`, within the joint limits); when they lie in one aspect, a
   shortest path of grid cells joins them, and the polyline mode -> cells -> mode is checked
   densely (``substeps`` points per segment, angles unwrapped along it): every point within the
   joint limits, det J of the modes' sign and ``|det J|`` above the threshold. A path that
   passes is an explicit non-singular assembly-mode change: the design is cuspidal.

A design is reported cuspidal only with such a path. No candidate, or candidates none of which
is confirmed (their modes lie in different aspects, the joint limits between them), reads "not
cuspidal at this resolution": a sampled test, not a proof.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from .._checks import check_memory
from ..errors import ConfigError, NotAvailableError
from .aspects import _PHI_STEP, Aspects, _threshold, aspects, poses_ok, shortest_path

__all__ = ["DEFAULT_LENGTHS_PER_LEG", "CuspCheck", "cusp_check"]

DEFAULT_LENGTHS_PER_LEG = 10
"""Samples per actuator of :func:`cusp_check` by default."""


@dataclass(frozen=True, eq=False)
class CuspCheck:
    """The result of :func:`cusp_check`.

    Attributes
    ----------
    cuspidal : bool
        A non-singular assembly-mode change within the joint limits was found and confirmed.
    samples : int
        Actuator samples (those that cannot be assembled, by the mechanism's cheap
        ``assembly_possible`` test where it has one, are not solved).
    candidates : int
        Samples with two modes of one det J sign.
    tried : int
        Candidate pairs whose two modes lie in one aspect (by their nearest cells) and whose
        path was built and checked (at most ``max_pairs``).
    lengths : ndarray of shape (n_actuators,) or None
        The actuator values of the confirmed pair.
    poses : ndarray of shape (2, n_pose) or None
        Its two modes (radians).
    det_j : ndarray of shape (2,) or None
    path : ndarray of shape (m, n_pose) or None
        The checked singularity-free path from the first mode to the second (angles unwrapped).
    aspect : int
        The aspect label holding the path (0 when none).
    n_aspects : int
        The number of aspects of the design on the grid used.
    seconds : float
        Wall time of the check.
    """

    cuspidal: bool
    samples: int
    candidates: int
    tried: int
    lengths: np.ndarray | None
    poses: np.ndarray | None
    det_j: np.ndarray | None
    path: np.ndarray | None
    aspect: int
    n_aspects: int
    seconds: float

    def to_dict(self) -> dict[str, object]:
        """JSON-ready (angles in degrees)."""
        def deg(p):
            if p is None:
                return None
            q = np.array(p, dtype=np.float64)
            if q.shape[-1] > 2:
                q[..., 2] = np.degrees(q[..., 2])
            return q.tolist()

        return {"cuspidal": self.cuspidal, "samples": self.samples,
                "candidates": self.candidates, "tried": self.tried,
                "lengths": None if self.lengths is None else self.lengths.tolist(),
                "poses": deg(self.poses),
                "det_j": None if self.det_j is None else self.det_j.tolist(),
                "path_points": 0 if self.path is None else len(self.path),
                "aspect": self.aspect, "n_aspects": self.n_aspects, "seconds": self.seconds}


def _limits(mech) -> tuple[np.ndarray, np.ndarray]:
    """Each actuator's range ``(lo, hi)``, of a mechanism that declares the cusp check."""
    rng = mech.actuator_range() if mech.offers("cusps") else None
    if rng is None:
        raise NotAvailableError(f"the cusp check needs the actuator limits: not available for"
                                f" mechanism {mech.type}")
    return np.asarray(rng[0], dtype=np.float64), np.asarray(rng[1], dtype=np.float64)


def _unwrap(points: np.ndarray) -> np.ndarray:
    if points.shape[1] > 2:
        points = points.copy()
        points[:, 2] = np.unwrap(points[:, 2])
    return points


def _dense(points: np.ndarray, substeps: int) -> np.ndarray:
    t = np.linspace(0.0, 1.0, substeps + 1)[:-1]
    seg = points[:-1, None, :] + t[None, :, None] * (points[1:] - points[:-1])[:, None, :]
    return np.concatenate([seg.reshape(-1, points.shape[1]), points[-1:]], axis=0)


def _path_ok(mech, points: np.ndarray, sign: int, threshold: float) -> bool:
    return poses_ok(mech, points, sign, threshold)


CUSP_BYTES_PER_SAMPLE = 256
"""Bytes the cusp check holds per sample of the actuators' grid: its actuator values, every FK
solution's pose and det J, and the temporaries of building them (measured: about 175 for the
3-RPR at 150 samples per leg, peak RSS over the 10-per-leg run's; with room)."""


def check_cusp_budget(mech, n_lengths: object, key: str = "n_lengths") -> None:
    """Refuse ``n_lengths`` (samples per actuator of :func:`cusp_check`) that is not an integer
    >= 2, or whose ``n_lengths ** n`` samples would need more memory than the work budget
    (:func:`samm._checks.memory_limit`; ``--allow-large`` lifts it), before anything is
    allocated.

    Raises
    ------
    ConfigError
        Naming ``key`` and the value.
    """
    if isinstance(n_lengths, bool) or not isinstance(n_lengths, int) or n_lengths < 2:
        raise ConfigError(key, n_lengths, "must be an integer >= 2")
    samples = float(n_lengths) ** len(mech.actuators)
    check_memory(key, n_lengths, samples * CUSP_BYTES_PER_SAMPLE,
                 f"the cusp check's {samples:.3g} samples need")


def cusp_check(mech, *, n_lengths: int = DEFAULT_LENGTHS_PER_LEG, asp: Aspects | None = None,
               step: float | None = None, phi_step: float = _PHI_STEP, substeps: int = 8,
               max_pairs: int = 20) -> CuspCheck:
    """Whether a design can change assembly mode without a singularity, within its joint
    limits (module docstring).

    Parameters
    ----------
    mech : Mechanism
        A design that declares the ``"cusps"`` capability: an FK (:meth:`fk_batch`), map
        kernels and an actuator range (:meth:`actuator_range`; the 3-RPR's ``[d_min, d_max]``).
    n_lengths : int, default 10
        Samples per actuator over its range (``n_lengths**3`` FK solves for three).
    asp : Aspects, optional
        The design's aspects (computed over the whole circle at ``step``, ``phi_step`` when
        omitted, and only when there is a candidate).
    step, phi_step : float, optional
        The aspects' grid (see :func:`samm.analysis.aspects.aspects`).
    substeps : int, default 8
        Points checked per segment of a path.
    max_pairs : int, default 20
        Paths built and checked at most (for the candidate pairs whose modes lie in one
        aspect).

    Returns
    -------
    CuspCheck

    Raises
    ------
    NotAvailableError
        For a mechanism without FK or actuator limits.

    Examples
    --------
    >>> from samm.mechanisms.rpr3 import Rpr3
    >>> c = cusp_check(Rpr3(base_q=(2.2, 0.0), base_r=(2.2, 2.2)))
    >>> c.candidates > 0
    True
    """
    t0 = time.perf_counter()
    check_cusp_budget(mech, n_lengths)
    lo, hi = _limits(mech)
    n_act = len(mech.actuators)
    grids = [np.linspace(lo[i], hi[i], n_lengths) for i in range(n_act)]
    lengths = np.stack(np.meshgrid(*grids, indexing="ij"), -1).reshape(-1, n_act)
    rows = np.flatnonzero(mech.assembly_possible(lengths)) if mech.offers("assembly_check") \
        else np.arange(lengths.shape[0])
    poses, det_j, _count = mech.fk_batch(lengths[rows])
    lengths = lengths[rows]
    thr = _threshold(mech, None)
    with np.errstate(invalid="ignore"):
        pos, neg = det_j > thr, det_j < -thr
    rows = np.flatnonzero((pos.sum(axis=1) >= 2) | (neg.sum(axis=1) >= 2))
    candidates = int(rows.size)
    result = {"cuspidal": False, "samples": int(n_lengths ** n_act), "candidates": candidates,
              "tried": 0, "lengths": None, "poses": None, "det_j": None, "path": None,
              "aspect": 0, "n_aspects": 0}
    if candidates:
        if asp is None:
            asp = aspects(mech, step=step, phi_step=phi_step)
        result["n_aspects"] = len(asp)
        # every mode of the candidates away from a singularity, located in the aspects
        r_idx, m_idx = np.nonzero(pos[rows] | neg[rows])
        r_idx = rows[r_idx]
        sign = np.where(pos[r_idx, m_idx], 1, -1)
        idx, inside = asp.cells(poses[r_idx, m_idx])
        lab = np.where(inside, asp.labels[idx[:, 0], idx[:, 1], idx[:, 2]], 0)
        good = (lab > 0) & (asp.signs[np.maximum(lab, 1) - 1] == sign) if len(asp) else \
            np.zeros(lab.shape, dtype=bool)  # no aspect at this grid: no pair to join
        # modes whose nearest cell is not in an aspect of their sign (next to a singularity
        # or a limit) are left out; per sample, sign and aspect, the two modes farthest from a
        # singularity make its pair, and the pairs go farthest from a singularity first
        r_idx, m_idx, sign, lab, idx = (r_idx[good], m_idx[good], sign[good], lab[good],
                                        idx[good])
        size = np.abs(det_j[r_idx, m_idx])
        order = np.lexsort((-size, lab, sign, r_idx))
        key = np.stack([r_idx, sign, lab], axis=-1)[order]
        first = np.r_[True, np.any(key[1:] != key[:-1], axis=1)]
        starts = np.flatnonzero(first)
        second = starts + 1
        ok = second < order.size
        ok[ok] &= ~first[second[ok]]
        a_at, b_at = order[starts[ok]], order[second[ok]]
        by_score = np.argsort(-size[b_at], kind="stable")
        same = [(int(r_idx[a]), int(m_idx[a]), int(m_idx[b]), int(sign[a]),
                 tuple(int(v) for v in idx[a]), tuple(int(v) for v in idx[b]))
                for a, b in zip(a_at[by_score], b_at[by_score], strict=True)]
        for i, a, b, s, ca, cb in same[:max_pairs]:
            result["tried"] += 1
            pa, pb = poses[i, a], poses[i, b]
            cells = shortest_path(asp, ca, cb)
            if cells is None:
                continue
            centres = np.stack([asp.xs[cells[:, 2]], asp.ys[cells[:, 1]],
                                asp.phis[cells[:, 0]]], axis=-1)[:, :poses.shape[2]]
            points = _unwrap(np.concatenate([pa[None], centres, pb[None]], axis=0))
            # the unwrapped end must be the second mode (modulo a whole turn)
            path = _dense(points, substeps)
            if not _path_ok(mech, path, s, thr):
                continue
            result.update(cuspidal=True, lengths=lengths[i].copy(),
                          poses=np.stack([pa, pb]), det_j=np.array([det_j[i, a], det_j[i, b]]),
                          path=path, aspect=int(asp.labels[ca]))
            break
    return CuspCheck(**result, seconds=time.perf_counter() - t0)
