"""A box that holds every handle position a Delta reaches (the 3-D maps' grid box).

In leg i's frame (``_geometry``), Stamper's Eqs. 3.2-3.4 bound the handle point:

- ``|p_v + f| = |b cos(theta_3)| <= b``;
- ``q = |(p_u + c, p_w)| = |a (cos t1, sin t1) + rho (cos t2, sin t2)| <= a + |rho| <= Q`` with
  ``rho = d + e + b sin(theta_3)``, so ``Q = a + |d + e| + b``.

So ``|z| = |p_w| <= Q``, and in the (x, y) plane the point lies in leg i's rectangle: the slab
``|v_i . (x, y) - s + f| <= b`` across the slab ``|u_i . (x, y) - r + c| <= Q`` (u_i, v_i the
leg's horizontal axes at the angle phi_i). The box is the bounding box of the three rectangles'
intersection (clipped exactly, Sutherland-Hodgman) times ``[-Q, Q]`` in z: no point outside it
is reached by every leg in any working mode, so a map over it misses no usable point.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["reach_box"]


def _clip(poly: list[tuple[float, float]], nx: float, ny: float, c: float):
    """The part of the convex polygon ``poly`` where ``nx x + ny y <= c``."""
    out = []
    n = len(poly)
    for k in range(n):
        p, q = poly[k], poly[(k + 1) % n]
        fp, fq = nx * p[0] + ny * p[1] - c, nx * q[0] + ny * q[1] - c
        if fp <= 0.0:
            out.append(p)
        if (fp < 0.0 < fq) or (fq < 0.0 < fp):
            t = fp / (fp - fq)
            out.append((p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])))
    return out


def reach_box(delta) -> tuple[np.ndarray, np.ndarray]:
    """The box ``(lo, hi)`` (each shape (3,), the design's length unit) outside which no leg
    reaches the handle (module docstring); an empty box (``lo > hi``) where the legs' planar
    bounds do not meet.

    Examples
    --------
    >>> from samm.mechanisms.delta import Delta
    >>> lo, hi = reach_box(Delta.stamper_table31())
    >>> float(hi[2])                     # a + d + e + b
    10.0
    """
    big = 2.0 * (abs(delta.r) + abs(delta.c) + abs(delta.s) + abs(delta.f)
                 + delta.a + abs(delta.offset) + delta.b) + 1.0
    poly = [(-big, -big), (big, -big), (big, big), (-big, big)]
    q_max = delta.a + abs(delta.offset) + delta.b
    for phi in delta.phi:
        cu, su = math.cos(phi), math.sin(phi)         # u_i = (cos, sin)
        cv, sv = -math.sin(phi), math.cos(phi)        # v_i = (-sin, cos)
        for nx, ny, lo, hi in ((cu, su, delta.r - delta.c - q_max, delta.r - delta.c + q_max),
                               (cv, sv, delta.s - delta.f - delta.b,
                                delta.s - delta.f + delta.b)):
            poly = _clip(poly, nx, ny, hi)
            if poly:
                poly = _clip(poly, -nx, -ny, -lo)
            if not poly:
                return np.full(3, math.inf), np.full(3, -math.inf)
    pts = np.array(poly)
    lo = np.array([pts[:, 0].min(), pts[:, 1].min(), -q_max])
    hi = np.array([pts[:, 0].max(), pts[:, 1].max(), q_max])
    return lo, hi
