"""The Delta kernels' packed parameter vector of one design, without the kernels (no Numba).

:func:`pack` turns a :class:`~samm.mechanisms.delta.Delta` into the float64 vector that
:mod:`samm.mechanisms.delta._kernels` reads at the indices below (compiled in as constants).
Working modes are not in the vector: the kernels take them as three ints 0..3, the numbering
of :mod:`samm.mechanisms.delta.ik` (``mode = 2 k3 + k1``).
"""

from __future__ import annotations

import numpy as np

from ._geometry import Delta

# in the kernel cache stamp (samm._jit): the kernels read these names
__kernel_constants__ = True

__all__ = ["MAX_POSES", "N_PARAMS", "PARAMS", "P_A", "P_B", "P_C", "P_COS1", "P_D", "P_F",
           "P_R", "P_S", "P_SIN1", "TRACK_NO_CONVERGENCE", "TRACK_SINGULAR",
           "TRACK_UNREACHABLE", "pack"]

P_A, P_B, P_C, P_D, P_F, P_R, P_S = range(7)   # a, b, c, d + e, f, r, s
P_COS1 = 7    # cos(phi_i) at P_COS1 + i
P_SIN1 = 10   # sin(phi_i) at P_SIN1 + i
N_PARAMS = 13
PARAMS = ("a", "b", "c", "d+e", "f", "r", "s", "cos_phi1", "cos_phi2", "cos_phi3", "sin_phi1",
          "sin_phi2", "sin_phi3")

MAX_POSES = 32
"""Rows of the FK kernel's output buffer the entry point allocates (Stamper's bound is 16)."""

# tracking's failure codes (negative; a non-negative return is the number of Newton steps)
TRACK_NO_CONVERGENCE = -1
TRACK_UNREACHABLE = -2
TRACK_SINGULAR = -3


def pack(delta: Delta) -> np.ndarray:
    """The kernels' parameter vector of ``delta``, shape (N_PARAMS,), float64.

    Examples
    --------
    >>> v = pack(Delta.stamper_table31())
    >>> float(v[P_A]), float(v[P_D]), float(v[P_COS1 + 1])
    (4.0, 0.2, -0.4999999999999998)
    """
    out = np.empty(N_PARAMS)
    out[P_A], out[P_B], out[P_C], out[P_D] = delta.a, delta.b, delta.c, delta.offset
    out[P_F], out[P_R], out[P_S] = delta.f, delta.r, delta.s
    phi = np.asarray(delta.phi, dtype=float)
    out[P_COS1:P_COS1 + 3] = np.cos(phi)   # as Delta.rotations has them
    out[P_SIN1:P_SIN1 + 3] = np.sin(phi)
    return out
