"""Numba kernels shared by the planar mechanisms (private: only mechanism packages use them).

The 3x3 determinant, the motor-angle check of a limited revolute motor (five-bar, 3-RRR), the
base circle of the symmetric 3-RRR and 3-PRR (joints at a = 210, 330, 90 degrees) and the
torque / wrench rows of a pose of the 3-RRR or 3-PRR (whose ``_pose`` kernels return the same
rows: ok, det A, ..., (w_i, o_i x w_i) for each leg, b_i). Moved here unchanged from the
mechanisms that defined them, so every result is bit-identical.
"""

from __future__ import annotations

import math

from ..._jit import jit
from .circle import CA, SNA  # cos and sin of the joints' angles a_i = 210, 330, 90 degrees

__all__ = ["CA", "SNA", "TWO_PI", "det3", "motor_ok", "torque_rows", "wrench_prepare3",
           "wrench_rows"]

TWO_PI = 2.0 * math.pi


@jit
def det3(a00, a01, a02, a10, a11, a12, a20, a21, a22):
    """The determinant of the 3x3 matrix of rows (a00, a01, a02), (a10, ...), (a20, ...)."""
    return (
        a00 * (a11 * a22 - a12 * a21)
        - a01 * (a10 * a22 - a12 * a20)
        + a02 * (a10 * a21 - a11 * a20)
    )


@jit
def motor_ok(ax, ay, lo, width):
    """Whether the motor angle atan2(ay, ax) lies in [lo, lo + width] modulo 2 pi."""
    if width >= TWO_PI:
        return True
    t = math.atan2(ay, ax) - lo
    t -= TWO_PI * math.floor(t / TWO_PI)
    return t <= width


@jit
def wrench_prepare3(params, args, consts):
    """Constants of the ``wrench`` layer: the legs' limits ``args[:3]`` (as
    the force layers read them) into ``consts[:3]``, the required force F and
    torque M (``args[4]``, ``args[5]``, >= 0) into ``consts[4]``, ``consts[5]``."""
    n = args.shape[0]
    c1 = args[0] if args[0] > 0.0 else 1.0
    consts[0] = c1
    consts[1] = args[1] if n > 1 and args[1] > 0.0 else c1
    consts[2] = args[2] if n > 2 and args[2] > 0.0 else c1
    consts[4] = args[4] if n > 5 else 0.0
    consts[5] = args[5] if n > 5 else 0.0
    return True


@jit(inline="always")
def torque_rows(r, consts):
    """The isotropic torque of a pose's ``_pose`` result ``r`` (shared by the 3-RRR and the
    3-PRR, whose ``_pose`` returns the same rows): with ``tau_i = b_i (adj A)[:, i] . w /
    det A``, column i of adj A the cross product ``a_j x a_k``, the torque with zero force is
    ``c_max |det A| / sqrt(max_i (c_max / c_i)^2 b_i^2 (a_j x a_k)_z^2)``; inf where no motor
    feels a moment."""
    w1x, w1y = r[3], r[4]
    w2x, w2y = r[6], r[7]
    w3x, w3y = r[9], r[10]
    # z components of a2 x a3, a3 x a1, a1 x a2.
    z1 = w2x * w3y - w2y * w3x
    z2 = w3x * w1y - w3y * w1x
    z3 = w1x * w2y - w1y * w2x
    g = max(consts[1] * (r[12] * r[12] * (z1 * z1)),
            consts[2] * (r[13] * r[13] * (z2 * z2)),
            consts[3] * (r[14] * r[14] * (z3 * z3)))
    if g == 0.0:
        return math.inf
    return consts[0] * abs(r[1]) / math.sqrt(g)


@jit(inline="always")
def wrench_rows(r, consts):
    """The wrench margin of a pose's ``_pose`` result ``r`` (constants of
    :func:`wrench_prepare3`): ``|det A| min_i c_i / (|b_i| (F ||(a_j x a_k)_xy||
    + M |(a_j x a_k)_z|))``, i.e. ``min_i c_i / (F ||(J^-T)[i, :2]|| + M |(J^-T)[i, 2]|)``
    in :mod:`samm.mechanisms.statics`' notation; a motor needing nothing is skipped (inf when
    F = M = 0)."""
    w1x, w1y, m1 = r[3], r[4], r[5]
    w2x, w2y, m2 = r[6], r[7], r[8]
    w3x, w3y, m3 = r[9], r[10], r[11]
    f = consts[4]
    t = consts[5]
    e1 = w2y * m3 - m2 * w3y
    f1 = m2 * w3x - w2x * m3
    z1 = w2x * w3y - w2y * w3x
    e2 = w3y * m1 - m3 * w1y
    f2 = m3 * w1x - w3x * m1
    z2 = w3x * w1y - w3y * w1x
    e3 = w1y * m2 - m1 * w2y
    f3 = m1 * w2x - w1x * m2
    z3 = w1x * w2y - w1y * w2x
    d1 = abs(r[12]) * (f * math.sqrt(e1 * e1 + f1 * f1) + t * abs(z1))
    d2 = abs(r[13]) * (f * math.sqrt(e2 * e2 + f2 * f2) + t * abs(z2))
    d3 = abs(r[14]) * (f * math.sqrt(e3 * e3 + f3 * f3) + t * abs(z3))
    best = math.inf
    if d1 > 0.0:
        best = min(best, consts[0] / d1)
    if d2 > 0.0:
        best = min(best, consts[1] / d2)
    if d3 > 0.0:
        best = min(best, consts[2] / d3)
    return abs(r[1]) * best if best < math.inf else math.inf
