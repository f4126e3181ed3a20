"""Numba kernels of the haptic map layers, shared by every mechanism (issue 28; method.md §2.12).

A mechanism's layer kernels (``layer_resolution``, ``layer_force_resolution`` and
``layer_inertia`` in its ``_kernels``) compute, at one pose, its joint-rate Jacobian ``Jq``
(``qdot = Jq xdot``, n x n) and, for the apparent mass, the velocity Jacobians ``G`` of its
links' end points (``v = G xdot``, 2 x n); these kernels do the rest, allocation-free, with a
2-DOF mechanism embedded in the 3-DOF form (``Jq = [[Jq2, 0], [0, 1]]``: a third "actuator"
of zero step and zero inertia, and no phi column in any G), so that one code serves all.
Their NumPy reference is :mod:`samm.mechanisms.haptics` (the tests compare them pose by pose).

A Jacobian is a 9-tuple, row-major; a G a 6-tuple (row x, then row y); the apparent mass
``Lambda`` (symmetric 3 x 3) a 6-tuple ``(l00, l01, l02, l11, l12, l22)``.

The layers' constants (``consts``, from the study's ``[actuators]`` and ``[links]`` tables
through :mod:`samm.maps.layers`): ``resolution`` and ``force_resolution``: ``consts[:3]`` the
joint count steps ``2 pi / (cpr r)`` (or ``1 / (cpr r)``) and effort steps ``k di r``; the
inertia layers: ``consts[:3]`` the joint-side rotor inertias ``I r^2``, ``consts[4]`` the
mass per length, ``consts[5]`` the handle mass.
"""

from __future__ import annotations

import math

from ..._jit import jit

__all__ = ["INERTIA_HEAVY", "INERTIA_LIGHT", "INERTIA_RATIO", "copy_prepare", "force_resolution3",
           "g_fixed", "g_handle", "g_prismatic", "g_revolute", "inertia_value", "lam_bar",
           "lam_start", "position_resolution3"]

# Which figure of the apparent mass a layer_inertia call returns (the layer id's offset from
# samm.mechanisms._layer_ids.INERTIA_LIGHT).
INERTIA_LIGHT = 0  # the smallest eigenvalue of its translational block (kg)
INERTIA_HEAVY = 1  # the largest (kg)
INERTIA_RATIO = 2  # their ratio (inf where the smallest is not > 0)


@jit
def copy_prepare(params, args, consts):
    """A haptic layer's constants: its argument row as given (every slot is the study's, 0
    meaning 0: a step or a mass not given is none)."""
    for i in range(min(args.shape[0], consts.shape[0])):
        consts[i] = args[i]
    return True


@jit(inline="always")
def _worst3(ax, ay, bx, by, cx, cy):
    """``max_{s in {-1, 1}^3} ||s_a a + s_b b + s_c c||`` (s_a = +1: a pattern and its negative
    give the same norm), as :func:`samm.mechanisms.haptics.worst_sum`."""
    best = 0.0
    for sb in (1.0, -1.0):
        for sc in (1.0, -1.0):
            vx = ax + sb * bx + sc * cx
            vy = ay + sb * by + sc * cy
            best = max(best, vx * vx + vy * vy)
    return math.sqrt(best)


@jit(inline="always")
def position_resolution3(j, s0, s1, s2):
    """The worst-case handle position quantum ``max_s ||Jx[:2] diag(s0, s1, s2) s||`` with
    ``Jx = Jq^-1``: column i of Jq^-1 is the cross product of Jq's other two rows (i, j, k
    cyclic) over det Jq."""
    r0x, r0y, r0z = j[0], j[1], j[2]
    r1x, r1y, r1z = j[3], j[4], j[5]
    r2x, r2y, r2z = j[6], j[7], j[8]
    det = r0x * (r1y * r2z - r1z * r2y) - r0y * (r1x * r2z - r1z * r2x) \
        + r0z * (r1x * r2y - r1y * r2x)
    if det == 0.0 or det != det:
        return math.inf
    k0 = s0 / det
    k1 = s1 / det
    k2 = s2 / det
    # (x, y) of r1 x r2, r2 x r0, r0 x r1
    return _worst3((r1y * r2z - r1z * r2y) * k0, (r1z * r2x - r1x * r2z) * k0,
                   (r2y * r0z - r2z * r0y) * k1, (r2z * r0x - r2x * r0z) * k1,
                   (r0y * r1z - r0z * r1y) * k2, (r0z * r1x - r0x * r1z) * k2)


@jit(inline="always")
def force_resolution3(j, s0, s1, s2):
    """The worst-case handle force quantum ``max_s ||(Jq^T diag(s0, s1, s2) s)[:2]||``: the
    force part of the wrench ``Jq^T tau`` (power balance)."""
    return _worst3(j[0] * s0, j[1] * s0, j[3] * s1, j[4] * s1, j[6] * s2, j[7] * s2)


@jit(inline="always")
def g_fixed():
    """The G of a point at rest."""
    return (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


@jit(inline="always")
def g_handle(ox, oy):
    """The G of a point rigid with the handle frame at offset (ox, oy) from H:
    ``v = (xdot, ydot) + phidot (-oy, ox)``."""
    return (1.0, 0.0, -oy, 0.0, 1.0, ox)


@jit(inline="always")
def g_revolute(rx, ry, j, i):
    """The G of a point at (rx, ry) from the axis of a link turned by actuator i:
    ``v = qdot_i (-ry, rx)``, ``qdot_i = Jq[i] . xdot``."""
    a = j[3 * i]
    b = j[3 * i + 1]
    c = j[3 * i + 2]
    return (-ry * a, -ry * b, -ry * c, rx * a, rx * b, rx * c)


@jit(inline="always")
def g_prismatic(dx, dy, j, i):
    """The G of a point carried by actuator i along the unit direction (dx, dy)."""
    a = j[3 * i]
    b = j[3 * i + 1]
    c = j[3 * i + 2]
    return (dx * a, dx * b, dx * c, dy * a, dy * b, dy * c)


@jit(inline="always")
def _gtg(g, h):
    """The symmetric part of ``G^T H`` (3 x 3) as a 6-tuple."""
    return (_sym(g, h, 0, 0), _sym(g, h, 0, 1), _sym(g, h, 0, 2), _sym(g, h, 1, 1),
            _sym(g, h, 1, 2), _sym(g, h, 2, 2))


@jit(inline="always")
def _sym(g, h, p, q):
    """Entry (p, q) of ``(G^T H + H^T G) / 2``."""
    return 0.5 * (g[p] * h[q] + g[3 + p] * h[3 + q] + h[p] * g[q] + h[3 + p] * g[3 + q])


@jit(inline="always")
def lam_bar(lam, m, ga, gb):
    """``lam`` plus a uniform bar of mass m whose ends move with ``ga``, ``gb``:
    ``T = m/6 (|va|^2 + va . vb + |vb|^2)``, i.e. ``m/3 (Ga^T Ga + Gb^T Gb + sym(Ga^T Gb))``."""
    aa = _gtg(ga, ga)
    bb = _gtg(gb, gb)
    ab = _gtg(ga, gb)
    k = m / 3.0
    return (lam[0] + k * (aa[0] + bb[0] + ab[0]), lam[1] + k * (aa[1] + bb[1] + ab[1]),
            lam[2] + k * (aa[2] + bb[2] + ab[2]), lam[3] + k * (aa[3] + bb[3] + ab[3]),
            lam[4] + k * (aa[4] + bb[4] + ab[4]), lam[5] + k * (aa[5] + bb[5] + ab[5]))


@jit(inline="always")
def lam_start(j, consts):
    """The rotors' and the handle's part of Lambda: ``sum_i I_i r_i^2 Jq[i]^T Jq[i]``
    (``consts[:3]``) plus the handle mass (``consts[5]``) on the translational diagonal."""
    l00 = consts[5]
    l01 = 0.0
    l02 = 0.0
    l11 = consts[5]
    l12 = 0.0
    l22 = 0.0
    for i in range(3):
        w = consts[i]
        a = j[3 * i]
        b = j[3 * i + 1]
        c = j[3 * i + 2]
        l00 += w * a * a
        l01 += w * a * b
        l02 += w * a * c
        l11 += w * b * b
        l12 += w * b * c
        l22 += w * c * c
    return (l00, l01, l02, l11, l12, l22)


@jit(inline="always")
def inertia_value(lam, which):
    """One figure of the translational block ``[[l00, l01], [l01, l11]]`` of Lambda: its
    smallest eigenvalue (``INERTIA_LIGHT``, as det / largest: no cancellation), its largest
    (``INERTIA_HEAVY``) or their ratio (``INERTIA_RATIO``, inf where the smallest is not
    > 0)."""
    a = lam[0]
    b = lam[1]
    d = lam[3]
    mean = 0.5 * (a + d)
    hi = mean + math.hypot(0.5 * (a - d), b)
    lo = (a * d - b * b) / hi if hi > 0.0 else 0.0
    if which == INERTIA_HEAVY:
        return hi
    if which == INERTIA_LIGHT:
        return lo
    return hi / lo if lo > 0.0 else math.inf
