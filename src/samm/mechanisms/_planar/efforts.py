"""The torque and wrench layers' NumPy reference from effort matrices (3-RRR, 3-PRR).

The actuator efforts of a wrench ``w = (f_x, f_y, m)`` are ``tau = M w`` (the effort matrix
``M``, :mod:`samm.mechanisms.statics`' notation); these give the layers' values per pose as the
compiled kernels do, by another route.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

__all__ = ["effort_layer"]


def _limits3(limit) -> np.ndarray:
    """The three actuators' limits as the layer kernels read them: one number for all, or one
    per actuator with 0 (or a missing slot) meaning the first's; a first of 0 means 1."""
    a = np.zeros(3)
    v = np.atleast_1d(np.asarray(limit if limit is not None else 0.0, dtype=np.float64))[:3]
    a[:len(v)] = v
    if not a[0] > 0:
        a[0] = 1.0
    return np.where(a > 0, a, a[0])


def effort_layer(m: np.ndarray, name: str, options: Mapping[str, object] | None
                 ) -> np.ndarray:
    """Per-pose ``torque`` (``min_i c_i / |M[i, 2]|``) or ``wrench``
    (``min_i c_i / (F ||M[i, :2]|| + T |M[i, 2]|)``) from the effort matrices ``m``
    (..., 3, 3), ``tau = M w`` (:mod:`samm.mechanisms.statics`' notation)."""
    opts = options or {}
    c = _limits3(opts.get("actuator_limit"))
    moment = np.abs(m[..., 2])
    if name == "torque":
        need = moment
    else:
        force = float(opts.get("required_force") or 0.0)
        torque = float(opts.get("required_torque") or 0.0)
        need = force * np.linalg.norm(m[..., :2], axis=-1) + torque * moment
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.min(c / need, axis=-1)
