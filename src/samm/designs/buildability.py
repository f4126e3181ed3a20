"""Buildability of a design: its pivots' spacing and its links' clearance (the ``[build]`` table).

A linkage of points and segments can put two legs on one pivot or pass one link through
another; a device of bearings and bars cannot. With a ``[build]`` table
(:class:`samm.designs.build.BuildSettings`) a design is buildable when

- ``pivot_spacing >= joint_diameter``: the smallest distance between two distinct pivots of one
  body (the base's pivots; the plate's joints) is at least a joint's diameter. Two pivots that
  coincide (within 1e-9 of the design's scale) are one shared axis where the mechanism allows it
  (:data:`SHARED_AXIS`: the five-bar's coaxial motors, d = 0, as Haply's Gen 2 builds them) and
  are left out of the minimum; where it does not, their distance, 0, is the spacing (refused);
- ``clearance_min >= link_width``: at every usable pose of the workspace, every checked pair of
  links (:func:`link_pairs`: links not joined at a common joint) keeps this distance, the
  segment-segment distance of their centre lines. The sweep computes it per pose as the
  ``clearance`` map layer (reduced by the minimum over the orientations, summarized by its
  minimum over the workspace: the candidate column ``clearance_min``).

Motor travel needs no check of its own: a pose is usable only where every actuator lies within
its limits (the 3-RPR's strokes, the 3-PRR's, the motor ranges of the five-bar and the 3-RRR:
method.md §2.2 and each mechanism's map), so the travel used over a workspace is within them
by construction (the design sheet reports the range used beside the limits).

This module is the NumPy reference of the compiled layer (:mod:`samm.mechanisms._clearance`)
and computes the design-level spacing; docs/method.md ("Buildability") states the pairs.
"""

from __future__ import annotations

import numpy as np

__all__ = ["CLEARANCE_COLUMN", "SHARED_AXIS", "build_keep", "design_pivot_spacing", "link_pairs",
           "links_at", "pivot_spacing", "point_segment_distance", "pose_clearance",
           "segment_distance"]

CLEARANCE_COLUMN = "clearance_min"
"""The candidate column of a workspace's smallest link clearance (the study's unit)."""

SHARED_AXIS = {"fivebar": True, "rpr3": False, "rrr3": False, "prr3": False, "serial2r": False}
"""Whether coincident base pivots are one shared axis (True) or refused (False), by mechanism.

The five-bar's two motors on one axis (d = 0) is a real design: two motors stacked on one
shaft line, the Haply Gen 2. A 3-RPR, 3-RRR or 3-PRR with two legs on one base pivot would need
two bearings stacked on one pin with the legs in different planes, which the planar model (and
its clearance check) does not describe: refused."""

_COINCIDENT = 1e-9  # relative to the design's scale


def point_segment_distance(p, a, b):
    """Distance from points ``p`` to segments ``a``-``b`` (arrays (..., 2), broadcast)."""
    p, a, b = (np.asarray(v, dtype=np.float64) for v in (p, a, b))
    ab = b - a
    den = np.sum(ab * ab, axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.where(den > 0, np.sum((p - a) * ab, axis=-1) / np.where(den > 0, den, 1.0), 0.0)
    t = np.clip(t, 0.0, 1.0)
    return np.hypot(*np.moveaxis(p - (a + t[..., None] * ab), -1, 0))


def segment_distance(a, b, c, d):
    """Smallest distance between segments ``a``-``b`` and ``c``-``d`` (arrays (..., 2)).

    0 where they cross; otherwise the least of the four endpoint-to-segment distances (the
    minimum of two non-crossing segments is at an endpoint of one of them).
    """
    a, b, c, d = (np.asarray(v, dtype=np.float64) for v in (a, b, c, d))

    def cross(o, u, v):
        return (u[..., 0] - o[..., 0]) * (v[..., 1] - o[..., 1]) \
            - (u[..., 1] - o[..., 1]) * (v[..., 0] - o[..., 0])

    d1, d2, d3, d4 = cross(a, b, c), cross(a, b, d), cross(c, d, a), cross(c, d, b)
    crossing = (d1 * d2 < 0) & (d3 * d4 < 0)
    m = np.minimum(np.minimum(point_segment_distance(a, c, d), point_segment_distance(b, c, d)),
                   np.minimum(point_segment_distance(c, a, b), point_segment_distance(d, a, b)))
    return np.where(crossing, 0.0, m)


def link_pairs(mech) -> list[tuple[int, int]]:
    """The pairs of links whose clearance is checked, as indices into :func:`links_at`'s list.

    - ``rpr3``: links = legs P-A, Q-B, R-C, then the plate's sides B-C, C-A, A-B (the side
      opposite leg i's joint is link 3 + i): every pair of legs, and each leg with the plate
      side opposite its joint (6 pairs);
    - ``rrr3``: links = proximal A_i-B_i (0..2), distal B_i-C_i (3..5), plate sides
      C_2-C_3, C_3-C_1, C_1-C_2 (6..8): every link of leg i with every link of leg j != i, and
      both links of leg i with the plate side opposite C_i (18 pairs);
    - ``prr3``: links = distal links B_i-C_i (0..2), plate sides as above (3..5): every pair of
      distal links and each with the opposite side (6 pairs; the rails are the base's);
    - ``fivebar``: links = proximal O1-E1, distal E1-H, proximal O2-E2, distal E2-H: the
      proximal links with each other (unless they share the coaxial motor axis, d = 0) and each
      proximal link with the other leg's distal link (2 or 3 pairs);
    - ``serial2r``: none (its two links share the elbow).
    """
    t = mech.type
    if t == "rpr3":
        return [(0, 1), (0, 2), (1, 2), (0, 3), (1, 4), (2, 5)]
    if t == "rrr3":
        legs = [(0, 3), (1, 4), (2, 5)]
        out = [(a, b) for i in range(3) for j in range(i + 1, 3) for a in legs[i]
               for b in legs[j]]
        return out + [(k, 6 + i) for i in range(3) for k in legs[i]]
    if t == "prr3":
        return [(0, 1), (0, 2), (1, 2), (0, 3), (1, 4), (2, 5)]
    if t == "fivebar":
        pairs = [(0, 3), (2, 1)]
        d = abs(float(mech.d))
        coaxial = d <= _COINCIDENT * max(d, float(mech.l1), float(mech.l2))
        return pairs if coaxial else [(0, 2), *pairs]
    return []


def _sides(c):
    return [(c[1], c[2]), (c[2], c[0]), (c[0], c[1])]


def links_at(mech, pose) -> list[tuple[np.ndarray, np.ndarray]]:
    """The links of ``mech`` at one usable pose, as (start, end) points (the NumPy reference,
    from the mechanism's own drawing: its inverse kinematics in the design's modes)."""
    d = mech.drawing(np.asarray(pose, dtype=np.float64))
    links = [(np.asarray(s[0], float), np.asarray(s[1], float)) for s in d.links]
    t = mech.type
    if t == "rpr3":
        return links + _sides(np.asarray(d.body, float))
    if t == "rrr3":
        return links + _sides(np.asarray(d.body, float))
    if t == "prr3":
        return links[3:] + _sides(np.asarray(d.body, float))
    return links


def pose_clearance(mech, pose) -> float:
    """The smallest distance between checked links (:func:`link_pairs`) at one pose; inf when
    the mechanism has no checked pair."""
    links = links_at(mech, pose)
    out = np.inf
    for i, j in link_pairs(mech):
        out = min(out, float(segment_distance(*links[i], *links[j])))
    return out


def _pivots(mech) -> tuple[np.ndarray, np.ndarray]:
    """(base pivots, plate pivots) of one design, each (k, 2) in its own frame."""
    t = mech.type
    if t == "rpr3":
        base = np.array([mech.base_p, mech.base_q, mech.base_r], dtype=np.float64)
        plate = np.array([[0.0, 0.0], [mech.h2, 0.0],
                          [mech.h1 * np.cos(mech.beta), mech.h1 * np.sin(mech.beta)]])
        return base, plate
    if t == "prr3":  # the rails' origins and the plate joints, general geometry
        from ..mechanisms.prr3 import rails

        return rails(mech)[0], np.asarray(mech.plate_points, dtype=np.float64)
    if t == "rrr3":  # the general geometry (the symmetric keys expanded)
        return (np.array(mech.base_xy, dtype=np.float64),
                np.array(mech.plate_xy, dtype=np.float64))
    if t == "fivebar":
        return np.array([[0.0, 0.0], [float(mech.d), 0.0]]), np.zeros((0, 2))
    return np.zeros((1, 2)), np.zeros((0, 2))


def _min_pair(b: np.ndarray, shared: bool, scale: float) -> float:
    """The smallest distance between points ``b``; coincident ones (within 1e-9 of ``scale``)
    count as one shared axis (left out) where ``shared``, else as 0."""
    if len(b) < 2:
        return np.inf
    i, j = np.triu_indices(len(b), 1)
    dist = np.hypot(*(b[i] - b[j]).T)
    coincident = dist <= _COINCIDENT * max(scale, 1e-300)
    dist = np.where(coincident, np.inf if shared else 0.0, dist)
    return float(dist.min())


def design_pivot_spacing(mech) -> float:
    """The smallest distance between two distinct pivots of one body of design ``mech``
    (module docstring): its base pivots (coincident ones one shared axis where
    :data:`SHARED_AXIS` allows) and its plate's joints; inf where there is no pair."""
    base, plate = _pivots(mech)
    scale = float(np.max(np.abs(np.concatenate([base.ravel(), plate.ravel(), [1e-300]]))))
    shared = SHARED_AXIS.get(mech.type, False)
    return min(_min_pair(base, shared, scale), _min_pair(plate, False, scale))


def pivot_spacing(space, ids=None) -> np.ndarray:
    """:func:`design_pivot_spacing` of designs ``ids`` (all by default) of a
    :class:`~samm.designs.DesignSpace`; the 3-RPR's base pivots vectorized (its grids are
    large), the plate's joints once when the plate does not vary."""
    ids = np.arange(len(space)) if ids is None else np.asarray(ids, dtype=np.int64)
    t = space.base.type
    plate_vars = {"h1", "h2", "beta", "plate_radius", "base_radius"}
    if t != "rpr3" or set(space.names) & plate_vars:
        return np.array([design_pivot_spacing(space.mechanism(int(k))) for k in ids])
    cls = space.mechanism_class
    params = np.asarray(cls.pack(space.base, space.names, space.values[ids]))
    pts = cls.base_points(params)
    i, j = np.triu_indices(pts.shape[1], 1)
    dist = np.hypot(*(pts[:, i] - pts[:, j]).transpose(2, 0, 1))
    _, plate = _pivots(space.base)
    scale = np.maximum(np.max(np.abs(pts.reshape(len(ids), -1)), axis=1, initial=0.0),
                       float(np.max(np.abs(plate))))
    dist = np.where(dist <= _COINCIDENT * scale[:, None], 0.0, dist)
    return np.minimum(dist.min(axis=1, initial=np.inf), _min_pair(plate, False, 1.0))


def build_keep(build, spacing, clearance) -> np.ndarray:
    """Which rows are buildable under ``build`` (a BuildSettings; None: all), from their
    ``pivot_spacing`` and ``clearance_min`` (either may be None: not checked)."""
    n = len(spacing if spacing is not None else clearance)
    keep = np.ones(n, dtype=bool)
    if build is None:
        return keep
    if build.joint_diameter is not None and spacing is not None:
        keep &= np.asarray(spacing) >= build.joint_diameter
    if build.link_width is not None and clearance is not None:
        c = np.asarray(clearance, dtype=np.float64)
        keep &= ~(c < build.link_width)  # NaN (no pair checked) keeps
    return keep
