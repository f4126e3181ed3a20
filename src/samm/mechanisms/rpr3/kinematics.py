"""Kinematics of the planar 3-RPR mechanism: inverse and forward kinematics, the Jacobian,
manipulability, statics and tracking.

Every function takes an :class:`~samm.mechanisms.rpr3.Rpr3` first and checks that it is one
(:class:`~samm.errors.MechanismTypeError` otherwise: another mechanism's parameters would be read
as 3-RPR's). Poses are ``(x_H, y_H, phi)``, phi in radians.

References
----------
.. [1] W. K. Harris, "Optimal Design of a Planar 3-RPR Haptic Interface Based on
   Manipulability", MSc thesis, Brigham Young University, 2010.
.. [2] C. Gosselin, J. Sefrioui and M. J. Richard, "Solutions polynomiales au problème de la
   cinématique directe des manipulateurs parallèles plans à trois degrés de liberté",
   Mechanism and Machine Theory 27(2), 107-119, 1992.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from ..._checks import shown_value
from ..._lazy import lazy_module
from ...errors import SammWarning
from ..base import BatchSolutions, Solutions, require_instance
from . import _params as _p
from .geometry import Rpr3

_k = lazy_module("._kernels", __package__)  # the compiled kernels, imported on first call

__all__ = [
    "TRACK_INVALID_LENGTHS",
    "TRACK_MODE_CHANGE",
    "TRACK_NO_CONVERGENCE",
    "TRACK_OK",
    "TRACK_SINGULAR",
    "BatchSolutions",
    "NonUniqueWorkspaceWarning",
    "Solutions",
    "Tracker",
    "actuator_forces",
    "characteristic_length",
    "effort_matrices",
    "effort_matrix",
    "forward_kinematics",
    "forward_kinematics_batch",
    "handle_wrench",
    "inverse_condition_number",
    "inverse_kinematics",
    "isotropic_capability",
    "jacobian",
    "manipulability",
    "plate_joints",
    "track",
    "within_limits",
]

TRACK_OK = _p.TRACK_OK
TRACK_NO_CONVERGENCE = _p.TRACK_NO_CONVERGENCE
TRACK_MODE_CHANGE = _p.TRACK_MODE_CHANGE
TRACK_SINGULAR = _p.TRACK_SINGULAR
TRACK_INVALID_LENGTHS = _p.TRACK_INVALID_LENGTHS
_TRACK_MESSAGES = {
    TRACK_OK: "ok",
    TRACK_NO_CONVERGENCE: "did not converge (lengths not reachable from the previous pose)",
    TRACK_MODE_CHANGE: "assembly mode changed (det J changed sign: a singularity was crossed)",
    TRACK_SINGULAR: "pose is singular (det J = 0)",
    TRACK_INVALID_LENGTHS: "invalid leg lengths (each must be finite and positive)",
}
_F64 = np.dtype(np.float64)
_SHAPE_3 = (3,)
_STRIDES_3 = (8,)  # contiguous


def _require(mech, what: str) -> None:
    """MechanismTypeError unless ``mech`` is a 3-RPR design."""
    require_instance(mech, Rpr3, what, "a 3-RPR design (samm.mechanisms.rpr3.Rpr3)")


# ----------------------------------------------------------------------------------------------
# Inverse kinematics and the Jacobian: closed form, vectorized with NumPy over any leading shape.
# ----------------------------------------------------------------------------------------------
def _as_poses(pose, name="pose") -> np.ndarray:
    arr = np.asarray(pose, dtype=np.float64)
    if arr.ndim == 0 or arr.shape[-1] != 3:
        raise ValueError(f"{name} must have shape (..., 3) as (x, y, phi); got shape {arr.shape}")
    return arr


def plate_joints(mech: Rpr3, pose) -> np.ndarray:
    """Plate joints A, B, C at a pose.

    Parameters
    ----------
    mech : Rpr3
    pose : array_like of shape (..., 3)
        Poses ``(x_H, y_H, phi)``, phi in radians.

    Returns
    -------
    ndarray of shape (..., 3, 2)
        A, B, C for each pose.
    """
    _require(mech, "plate_joints")
    x = _as_poses(pose)
    phi = x[..., 2]
    a = x[..., :2] - mech.e * np.stack([np.cos(phi + mech.alpha), np.sin(phi + mech.alpha)], -1)
    b = a + mech.h2 * np.stack([np.cos(phi), np.sin(phi)], -1)
    c = a + mech.h1 * np.stack([np.cos(phi + mech.beta), np.sin(phi + mech.beta)], -1)
    return np.stack([a, b, c], axis=-2)


def inverse_kinematics(mech: Rpr3, pose) -> np.ndarray:
    """Leg lengths ``(d1, d2, d3)`` of each pose (closed form).

    Parameters
    ----------
    mech : Rpr3
    pose : array_like of shape (..., 3)
        Poses ``(x_H, y_H, phi)``, phi in radians.

    Returns
    -------
    ndarray of shape (..., 3)
        Leg lengths; limits are not applied (see :func:`within_limits`).

    Examples
    --------
    >>> mech = Rpr3(base_q=(10.0, 0.0), base_r=(5.0, 8.0))
    >>> inverse_kinematics(mech, [5.0, 3.0, 0.6]).round(6)
    array([4.908466, 4.934452, 4.099168])
    """
    _require(mech, "inverse_kinematics")
    joints = plate_joints(mech, pose)
    return np.linalg.norm(joints - mech.bases, axis=-1)


def within_limits(mech: Rpr3, lengths) -> np.ndarray:
    """Whether every leg length of each row lies in ``[d_min, d_max]``; shape (...)."""
    _require(mech, "within_limits")
    d = np.asarray(lengths, dtype=np.float64)
    return np.all((d >= mech.d_min) & (d <= mech.d_max), axis=-1)


def jacobian(mech: Rpr3, pose) -> np.ndarray:
    """The Jacobian ``J`` with ``qdot = J @ xdot`` (analytic).

    Row i is ``[u_ix, u_iy, r_ix u_iy - r_iy u_ix]``, with u_i the unit vector of leg i from its
    base joint to its plate joint and r_i the vector from H to that plate joint.

    Parameters
    ----------
    mech : Rpr3
    pose : array_like of shape (..., 3)

    Returns
    -------
    ndarray of shape (..., 3, 3)
        The third column is per radian of phi. NaN rows where a leg has zero length.

    Examples
    --------
    >>> mech = Rpr3(base_q=(10.0, 0.0), base_r=(5.0, 8.0))
    >>> jacobian(mech, [5.0, 3.0, 0.6]).round(4)
    array([[ 0.9169,  0.3991,  0.7554],
           [-0.78  ,  0.6258,  0.7893],
           [-0.1591, -0.9873,  0.7953]])
    """
    _require(mech, "jacobian")
    x = _as_poses(pose)
    joints = plate_joints(mech, x)
    legs = joints - mech.bases
    with np.errstate(invalid="ignore", divide="ignore"):
        u = legs / np.linalg.norm(legs, axis=-1, keepdims=True)
    r = joints - x[..., None, :2]
    third = r[..., 0] * u[..., 1] - r[..., 1] * u[..., 0]
    return np.concatenate([u, third[..., None]], axis=-1)


def manipulability(mech: Rpr3, pose) -> np.ndarray:
    """The thesis's manipulability ``omega = det J`` (a length), for each pose.

    |omega| -> 0 at a singularity; its sign tells which aspect the pose is in. It does not depend
    on where the handle sits on the plate.

    Parameters
    ----------
    mech : Rpr3
    pose : array_like of shape (..., 3)

    Returns
    -------
    ndarray of shape (...)
    """
    _require(mech, "manipulability")
    return np.linalg.det(jacobian(mech, pose))


def characteristic_length(mech: Rpr3) -> float:
    """The default characteristic length L of :func:`inverse_condition_number`.

    L is the root-mean-square distance from the handle H to the plate joints,
    ``sqrt((|A - H|^2 + |B - H|^2 + |C - H|^2) / 3)``: the rms speed of the plate joints per
    unit rotation rate about H, so that a rotation rate times L is comparable with a handle
    speed. It is fixed by the plate (rigid) and scales with the study's length unit; for the
    thesis's plate (handle at the centroid of an equilateral plate of side 2) it is the
    circumradius 2/sqrt(3).

    Examples
    --------
    >>> round(characteristic_length(Rpr3(base_q=(10.0, 0.0), base_r=(5.0, 8.0))), 6)
    1.154701
    """
    _require(mech, "characteristic_length")
    joints = plate_joints(mech, [0.0, 0.0, 0.0])
    return float(np.sqrt(np.mean(np.sum(joints * joints, axis=-1))))


def inverse_condition_number(mech: Rpr3, pose, *, length: float | None = None) -> np.ndarray:
    """The inverse condition number 1/kappa of the Jacobian, in [0, 1], at each pose.

    J mixes units: its first two columns are dimensionless, its third (per radian of phi) is a
    length. Its phi column is divided by a characteristic length L so that all three share
    one unit, then 1/kappa = sigma_min / sigma_max (singular values): 1 where the handle is
    isotropic, 0 at a singularity. kappa depends on L, which is a choice [1]_.

    Parameters
    ----------
    mech : Rpr3
    pose : array_like of shape (..., 3)
    length : float, optional
        L (> 0), in the mechanism's length unit; :func:`characteristic_length` by default.

    Returns
    -------
    ndarray of shape (...)

    References
    ----------
    .. [1] J.-P. Merlet, "Jacobian, manipulability, condition number, and accuracy of parallel
       robots", Journal of Mechanical Design 128(1), 199-206, 2006.

    Examples
    --------
    >>> mech = Rpr3(base_q=(10.0, 0.0), base_r=(5.0, 8.0))
    >>> inverse_condition_number(mech, [5.0, 3.0, 0.6]).round(4)
    np.float64(0.9357)
    """
    _require(mech, "inverse_condition_number")
    if length is None:
        length = characteristic_length(mech)
    elif isinstance(length, bool) or not (isinstance(length, int | float | np.floating)
                                          and math.isfinite(length) and length > 0):
        raise ValueError(f"length must be a positive finite number, got {length!r}")
    j = jacobian(mech, pose) * np.array([1.0, 1.0, 1.0 / float(length)])
    s = np.linalg.svd(j, compute_uv=False)
    return s[..., -1] / s[..., 0]


# ----------------------------------------------------------------------------------------------
# Forward kinematics.
# ----------------------------------------------------------------------------------------------
def _as_lengths(lengths) -> np.ndarray:
    d = np.asarray(lengths, dtype=np.float64)
    if d.ndim == 0 or d.shape[-1] != 3:
        raise ValueError(f"lengths must have shape (..., 3); got shape {d.shape}")
    if not np.all(np.isfinite(d)) or np.any(d <= 0):
        raise ValueError("lengths must be finite and positive")
    return d


# Lengths beyond this many times the design's size lose the FK polynomial's precision (its
# coefficients grow as d**4); a failure there is reported as lengths out of range.
_FK_RANGE = 1e6


def _design_size(mech: Rpr3) -> float:
    """The largest dimension of the design: base span, plate sides, plate offset."""
    pts = np.array([mech.base_p, mech.base_q, mech.base_r])
    span = float(np.max(np.ptp(pts, axis=0)))
    return max(span, mech.h1, mech.h2, mech.e)


def forward_kinematics_batch(mech: Rpr3, lengths, *, parallel: bool = False) -> BatchSolutions:
    """Every real assembly mode for each row of ``lengths`` (m, 3); see :func:`forward_kinematics`.

    With ``parallel``, the rows are shared among Numba's threads (the same results).

    Raises
    ------
    ValueError
        If some lengths admit a continuum of poses (an architecture singularity of the design).
    """
    _require(mech, "forward_kinematics_batch")
    d = np.ascontiguousarray(_as_lengths(lengths).reshape(-1, 3))
    m = d.shape[0]
    poses = np.full((m, _p.MAX_SOLUTIONS, 3), np.nan)
    det_j = np.full((m, _p.MAX_SOLUTIONS), np.nan)
    count = np.zeros(m, dtype=np.int64)
    kernel = _k.fk_all_batch_parallel if parallel else _k.fk_all_batch
    kernel(mech.params, d, poses, det_j, count)
    if np.any(count < 0):
        bad = d[int(np.argmax(count < 0))]
        size = _design_size(mech)
        if bad.max() > _FK_RANGE * size:  # precision lost, not a singular architecture
            raise ValueError(
                f"lengths {bad.tolist()} are out of range: more than {_FK_RANGE:g} times the"
                f" design's size ({size:g}), where forward kinematics loses its precision"
            )
        raise ValueError(
            f"lengths {bad.tolist()} admit a continuum of poses: this design is architecturally"
            " singular (base and plate similar)"
        )
    return BatchSolutions(poses, det_j, count)


def forward_kinematics(mech: Rpr3, lengths) -> Solutions:
    """Every real assembly mode (up to six) for leg lengths ``(d1, d2, d3)``.

    Eliminating the handle position leaves a trigonometric polynomial of degree 3 in phi, solved
    as a degree-6 polynomial in ``z = exp(i phi)`` (so phi = +-pi is an ordinary angle). Each root
    is polished by Newton's method on the closure equations and kept only if its inverse
    kinematics reproduces the lengths to a relative residual of 1e-9. Leg limits are not
    applied: use :func:`within_limits` on the lengths.

    Unlike the thesis [1]_ (one local solution from an initial guess), every mode is returned.

    Parameters
    ----------
    mech : Rpr3
    lengths : array_like of shape (3,)

    Returns
    -------
    Solutions
        Empty (``len == 0``) when the lengths cannot be assembled.

    Examples
    --------
    >>> mech = Rpr3(base_q=(10.0, 0.0), base_r=(5.0, 8.0))
    >>> sol = forward_kinematics(mech, [6.0, 6.0, 6.0])
    >>> len(sol)
    2
    >>> sol.poses.round(6)
    array([[ 5.078393,  2.453317, -1.865581],
           [ 4.921607,  2.453317,  1.865581]])
    >>> bool(np.allclose(inverse_kinematics(mech, sol.poses), 6.0))
    True
    >>> len(forward_kinematics(mech, [3.0, 3.0, 9.0]))  # cannot be assembled
    0
    """
    _require(mech, "forward_kinematics")
    d = _as_lengths(lengths)
    if d.shape != (3,):
        raise ValueError(f"lengths must have shape (3,); got shape {d.shape}")
    return forward_kinematics_batch(mech, d[None])[0]


def track(mech: Rpr3, lengths, previous_pose, *, max_iter: int = 20) -> tuple[np.ndarray, int]:
    """Tracking forward kinematics: the pose, in the previous pose's assembly mode, for new lengths.

    Newton's method from the previous pose; for a haptic loop, where lengths change little
    between samples. Lengths alone cannot tell a pose from its mirror across a fold
    singularity: when the true motion crosses det J = 0, the solver keeps to the previous
    aspect (a valid pose for those lengths, near the true one) or reports a failure;
    ``TRACK_MODE_CHANGE`` flags the cases where Newton lands in the other aspect. For the loop
    itself use :class:`Tracker` (no allocation per call) or call the kernel
    ``samm.mechanisms.rpr3._kernels.track`` from compiled code.

    Parameters
    ----------
    mech : Rpr3
    lengths : array_like of shape (3,)
    previous_pose : array_like of shape (3,)
    max_iter : int, default 20

    Returns
    -------
    pose : ndarray of shape (3,)
        The new pose, or the previous pose if the step failed.
    status : int
        ``TRACK_OK`` (0) on success; ``TRACK_NO_CONVERGENCE``, ``TRACK_MODE_CHANGE`` or
        ``TRACK_SINGULAR`` otherwise.

    Examples
    --------
    >>> mech = Rpr3(base_q=(10.0, 0.0), base_r=(5.0, 8.0))
    >>> d = inverse_kinematics(mech, [5.01, 3.0, 0.62])
    >>> pose, status = track(mech, d, [5.0, 3.0, 0.6])
    >>> status == TRACK_OK, pose.round(9).tolist()
    (True, [5.01, 3.0, 0.62])
    """
    _require(mech, "track")
    d = np.ascontiguousarray(_as_lengths(lengths), dtype=np.float64).reshape(3)
    prev = np.ascontiguousarray(_as_poses(previous_pose, "previous_pose"), np.float64).reshape(3)
    out = np.empty(3)
    status = _k.track(mech.params, d, prev, out, _max_iter(max_iter))
    return out, int(status)


MAX_ITER_LIMIT = 10_000
"""The most Newton iterations a tracking step may ask for (Newton converges in a handful or
not at all; the kernel takes a machine integer)."""


def _max_iter(value) -> int:
    """``max_iter`` checked: an integer from 1 to :data:`MAX_ITER_LIMIT`."""
    if (isinstance(value, bool) or not isinstance(value, int | np.integer)
            or not 1 <= value <= MAX_ITER_LIMIT):
        raise ValueError(f"max_iter = {shown_value(value)!r}: must be an integer from 1 to"
                         f" {MAX_ITER_LIMIT:,}")
    return int(value)


class NonUniqueWorkspaceWarning(SammWarning):
    """A :class:`Tracker` runs in a workspace that is not a uniqueness domain."""


def _uniqueness_of(uniqueness) -> tuple[bool | None, np.ndarray]:
    """(is a uniqueness domain, witnesses) of a one-workspace uniqueness check, or
    (None, no witness) without one."""
    empty = np.empty((0, 2, 3))
    empty.flags.writeable = False
    if uniqueness is None:
        return None, empty
    if not (hasattr(uniqueness, "is_domain") and hasattr(uniqueness, "witnesses")):
        raise TypeError("uniqueness must be a uniqueness check of the tracker's workspace"
                        " (samm.analysis.uniqueness.workspace_uniqueness(..., which=[label]))"
                        f" or None, got {type(uniqueness).__name__}")
    domain = np.asarray(uniqueness.is_domain)
    if domain.size != 1:
        raise ValueError(f"uniqueness must describe one workspace (which=[label]); it has"
                         f" {domain.size}")
    wit = np.array(uniqueness.witnesses[0], dtype=np.float64).reshape(-1, 2, 3)
    wit.flags.writeable = False
    return bool(domain.reshape(-1)[0]), wit


class Tracker:
    """Stateful tracking forward kinematics for a haptic loop.

    Holds the current pose in a private preallocated array; :meth:`update` runs one Newton solve
    in place (no allocation) and returns the status code.

    Parameters
    ----------
    mech : Rpr3
    pose : array_like of shape (3,)
        Starting pose (a pose of the assembly mode to follow); finite.
    max_iter : int, default 20
        Newton iterations per update, ≥ 1.

    Attributes
    ----------
    pose : ndarray of shape (3,)
        The latest pose (unchanged by a failed update), as a read-only float64 view of the
        tracker's own buffer: it changes with each successful update (copy it to keep a pose).
        Assigning ``tracker.pose = p`` validates ``p`` (shape (3,), finite) and copies it into
        that buffer; the buffer itself can never be replaced.
    max_iter : int
        Newton iterations per update; assigning it validates it.

    uniqueness : Uniqueness, optional
        The uniqueness check of the workspace the tracker runs in
        (:func:`samm.analysis.uniqueness.workspace_uniqueness` with ``which=[label]``): the
        tracker then reports whether that workspace is a uniqueness domain
        (:attr:`unique_domain`, :attr:`witnesses`) and warns (:class:`NonUniqueWorkspaceWarning`)
        when it is not.

    Notes
    -----
    Lengths that are not finite and positive (NaN, infinite, zero or negative: what
    :func:`track` refuses with a ValueError) make :meth:`update` return
    ``TRACK_INVALID_LENGTHS`` and keep the pose; the loop is never interrupted by an exception
    for a bad sample.

    Near a witness. In a workspace that is not a uniqueness domain some leg lengths d reach two
    poses p and q of the workspace, with the same sign of det J (a witness pair). The tracker
    cannot tell them apart from d: from a pose near p it returns p, from a pose near q it
    returns q, both with ``TRACK_OK`` (no status flags it, since no singularity lies between
    them). It follows the motion by continuity: along a non-singular assembly-mode change (a
    singularity-free path from p to q, :func:`samm.analysis.cusps.cusp_check`) sampled finely
    enough it reports ``TRACK_OK`` at every step and ends at q, although the lengths at the
    end equal those at the start. What is lost is the pose after a restart or a missed
    stretch of samples: starting again from p where the device is at q (or a stretch too
    long for Newton) gives the wrong pose without an error. Start the tracker from a pose
    known by other means, and keep the sample rate high near the witnesses.

    Examples
    --------
    >>> mech = Rpr3(base_q=(10.0, 0.0), base_r=(5.0, 8.0))
    >>> tr = Tracker(mech, [5.0, 3.0, 0.6])
    >>> tr.update(inverse_kinematics(mech, [5.0, 3.1, 0.61])) == TRACK_OK
    True
    >>> tr.pose.round(9).tolist()
    [5.0, 3.1, 0.61]
    >>> tr.update(np.array([5.0, -1.0, 4.0])) == TRACK_INVALID_LENGTHS
    True
    """

    __slots__ = ("_kernel", "_max_iter", "_params", "_pose", "_unique", "_view", "_witnesses")

    def __init__(self, mech: Rpr3, pose, *, max_iter: int = 20, uniqueness=None):
        _require(mech, "Tracker")
        self._unique, self._witnesses = _uniqueness_of(uniqueness)
        if self._unique is False:
            warnings.warn(
                f"the tracker's workspace is not a uniqueness domain: {len(self._witnesses)}"
                " witness pose pair(s) share their leg lengths (see Tracker.witnesses); the"
                " pose after a restart there is ambiguous", NonUniqueWorkspaceWarning,
                stacklevel=2)
        self._params = mech.params
        self._pose = np.zeros(3, dtype=np.float64)
        view = self._pose.view()
        view.flags.writeable = False
        self._view = view
        self.pose = pose
        self.max_iter = max_iter
        self._kernel = _k.track

    @property
    def pose(self) -> np.ndarray:
        """The latest pose: a read-only view of the tracker's buffer (see the class's doc)."""
        return self._view

    @pose.setter
    def pose(self, value) -> None:
        p = _as_poses(value)
        if p.shape != _SHAPE_3:
            raise ValueError(f"pose must have shape (3,) as (x, y, phi); got shape {p.shape}")
        if not np.all(np.isfinite(p)):
            raise ValueError(f"pose must be finite; got {p.tolist()}")
        self._pose[:] = p

    @property
    def unique_domain(self) -> bool | None:
        """Whether the tracker's workspace is a uniqueness domain (None: not checked)."""
        return self._unique

    @property
    def witnesses(self) -> np.ndarray:
        """Pairs of poses (w, 2, 3) of the workspace that share their leg lengths (empty when
        it is a uniqueness domain or was not checked)."""
        return self._witnesses

    @property
    def max_iter(self) -> int:
        """Newton iterations per update (≥ 1)."""
        return self._max_iter

    @max_iter.setter
    def max_iter(self, value) -> None:
        self._max_iter = _max_iter(value)

    def update(self, lengths: np.ndarray) -> int:
        """Solve for new leg lengths; return the status code.

        ``lengths`` should be a contiguous float64 ndarray of shape (3,) (the fast path: no
        conversion, no allocation); anything else is converted first, which costs an
        allocation (and a one-off compilation would otherwise land inside the loop). Lengths
        that are not finite and positive return ``TRACK_INVALID_LENGTHS`` (pose unchanged).

        Raises
        ------
        ValueError
            ``lengths`` does not hold exactly three numbers.
        """
        if not (type(lengths) is np.ndarray and lengths.dtype is _F64
                and lengths.shape == _SHAPE_3 and lengths.strides == _STRIDES_3):
            lengths = np.asarray(lengths, dtype=np.float64)
            if lengths.size != 3:
                raise ValueError(f"lengths must hold 3 numbers; got shape {lengths.shape}")
            lengths = np.ascontiguousarray(lengths).reshape(3)
        return self._kernel(self._params, lengths, self._pose, self._pose, self._max_iter)

    @staticmethod
    def describe(status: int) -> str:
        """A sentence for a status code."""
        return _TRACK_MESSAGES.get(int(status), f"unknown status {status}")


# statics (the handle wrench and the actuator forces, the isotropic capability) use the above
from .statics import (  # noqa: E402
    actuator_forces,
    effort_matrices,
    effort_matrix,
    handle_wrench,
    isotropic_capability,
)
