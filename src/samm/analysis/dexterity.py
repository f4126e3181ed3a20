"""Dexterity that does not depend on the unit: the characteristic length and the global
conditioning index, for any mechanism with a ``conditioning`` layer (plain NumPy).

The Jacobian of a 3-DOF planar mechanism mixes translation and rotation, so its condition number
kappa means something only once the rotation is scaled by a characteristic length L (the
``characteristic_length`` option of the ``conditioning`` and ``dexterity`` layers,
:mod:`samm.maps.layers`) [1]_ [2]_. samm makes L explicit:

- each mechanism's default (``characteristic_length`` not given) is fixed by its geometry and
  scales with the unit: the rms distance from the handle to the plate joints for the 3-RPR and
  the 3-RRR (R_p for the latter's symmetric plate);
- :func:`best_characteristic_length` gives the L that maximizes the mean of 1/kappa over a set
  of poses (Angeles's characteristic length is the one minimizing kappa [2]_; over a workspace
  that is the L maximizing the global conditioning index), for a study to pass explicitly;
- :func:`global_conditioning_index` is Gosselin and Angeles's index [3]_, the mean of 1/kappa
  over the poses of a workspace, as the ``dexterity_mean`` characteristic reports it.

References
----------
.. [1] J.-P. Merlet, "Jacobian, manipulability, condition number, and accuracy of parallel
   robots", Journal of Mechanical Design 128(1), 199-206, 2006.
.. [2] J. Angeles, *Fundamentals of Robotic Mechanical Systems*, 4th ed., Springer, 2014, §4.9.
.. [3] C. Gosselin and J. Angeles, "A global performance index for the kinematic optimization
   of robotic manipulators", Journal of Mechanical Design 113(3), 220-226, 1991.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["best_characteristic_length", "default_characteristic_length",
           "global_conditioning_index", "workspace_poses"]


def _inverse_condition(mech, poses, length) -> np.ndarray:
    return np.asarray(mech.pose_layer("conditioning", poses, {"characteristic_length": length}),
                      dtype=np.float64)


def default_characteristic_length(mech) -> float:
    """The characteristic length the ``conditioning`` layer of ``mech`` uses when none is
    given, in the mechanism's length unit (fixed by its geometry, so it scales with the unit).

    Raises
    ------
    ValueError
        If the mechanism's Jacobian has one unit (the 2R arm, the five-bar): L plays no part.
    """
    if not mech.offers("characteristic_length"):
        raise ValueError(f"mechanism {mech.type!r}: its Jacobian has one unit, so it has no"
                         " characteristic length (a 3-DOF mechanism has one: rpr3, rrr3, prr3)")
    return float(mech.default_characteristic_length())


def workspace_poses(fmap, mask) -> np.ndarray:
    """Every pose (x, y, phi) of a map's locations ``mask`` (ny, nx) at each of its
    orientations, shape (n_locations * n_phi, 3): a workspace's poses on its uniform grid, for
    :func:`global_conditioning_index` and :func:`best_characteristic_length`."""
    iy, ix = np.nonzero(np.asarray(mask, dtype=bool))
    phis = np.asarray(fmap.phis, dtype=np.float64)
    return np.stack([np.repeat(fmap.xs[ix], phis.size), np.repeat(fmap.ys[iy], phis.size),
                     np.tile(phis, ix.size)], axis=-1)


def global_conditioning_index(mech, poses, length: float | None = None) -> float:
    """The mean of 1/kappa over ``poses`` (..., n_pose), the workspace's poses on a uniform
    grid: Gosselin and Angeles's global conditioning index (NaN if a pose is not usable).

    ``length`` is the characteristic length (the mechanism's default when None).
    """
    return float(np.mean(_inverse_condition(mech, poses, length)))


def _bounds(mech, bounds) -> tuple[float, float]:
    if bounds is None:
        ref = float(mech.grid_half_width())
        return 1e-4 * ref, 10.0 * ref
    lo, hi = (float(b) for b in bounds)
    if not (0 < lo < hi and math.isfinite(hi)):
        raise ValueError(f"bounds must be 0 < lo < hi, finite; got {bounds!r}")
    return lo, hi


def best_characteristic_length(mech, poses, bounds: tuple[float, float] | None = None,
                               *, xtol: float = 1e-6) -> float:
    """The characteristic length L maximizing the mean of 1/kappa over ``poses``.

    Angeles's characteristic length is the one minimizing the condition number of the
    dimensionally homogenized Jacobian (Angeles, *Fundamentals of Robotic Mechanical
    Systems*); over the poses of a workspace this is the L maximizing Gosselin and Angeles's
    global conditioning index (J. Mech. Des. 113(3), 1991). One pose (shape (3,) or
    (1, 3)) gives the L of that pose.

    The search runs on log L: a scan of 65 points over ``bounds``, then a bounded
    golden-section search (``scipy.optimize.minimize_scalar``) between the scan's neighbours of
    its best point, so that a cost with more than one local maximum still gives the global one
    to the scan's resolution.

    Parameters
    ----------
    mech : Mechanism
        A design with a ``conditioning`` layer whose option ``characteristic_length`` matters
        (a 3-DOF mechanism: 3-RPR, 3-RRR, 3-PRR).
    poses : array_like of shape (n, 3) or (3,)
        Usable poses (a workspace's, or a sample of them); a pose that is not usable makes the
        mean NaN and is refused.
    bounds : (float, float), optional
        The search interval for L (> 0); default 1e-4 to 10 times the half-width of the
        design's handle grid (``grid_half_width()``, a length of the device).
    xtol : float
        Tolerance on log L.

    Returns
    -------
    float
        L, in the mechanism's length unit.

    Raises
    ------
    ValueError
        If ``bounds`` is not 0 < lo < hi (finite), a pose is not usable, or the mechanism has
        no characteristic length (:func:`default_characteristic_length`).
    """
    from scipy.optimize import minimize_scalar

    default_characteristic_length(mech)  # refuses a mechanism whose J has one unit
    poses = np.atleast_2d(np.asarray(poses, dtype=np.float64))
    lo, hi = _bounds(mech, bounds)

    def cost(t):
        return -float(np.mean(_inverse_condition(mech, poses, math.exp(t))))

    ts = np.linspace(math.log(lo), math.log(hi), 65)
    costs = np.array([cost(t) for t in ts])
    if not np.all(np.isfinite(costs)):
        raise ValueError("poses: every pose must be usable (1/kappa is NaN at"
                         f" {int(np.count_nonzero(np.isnan(_inverse_condition(mech, poses, lo))))}"
                         " of them)")
    k = int(np.argmin(costs))
    a, b = ts[max(k - 1, 0)], ts[min(k + 1, ts.size - 1)]
    res = minimize_scalar(cost, bounds=(a, b), method="bounded", options={"xatol": xtol})
    t = res.x if res.fun <= costs[k] else ts[k]
    return math.exp(t)
