"""The certified conditions of each mechanism, written once for point, interval and gradient
evaluation.

A mechanism's entry in :data:`EXPRESSIONS` takes the design, the pose coordinates (floats or
arrays, :class:`~samm.certify.interval.Interval` or :class:`~samm.certify.interval.Dual`), the
workspace's sign and the threshold T, and returns the conditions that the maps apply to a pose,
each as ``(name, g)`` with the condition ``g >= 0``:

- ``manipulability``: ``sign * omega - T`` (|omega| >= T with the workspace's sign: the maps'
  rule of method.md §2.2 with omega of §2.11);
- the actuator limits, as squared lengths where the actuator is a length (no square root);
- the type-2 margin (``min_transmission``) where the mechanism has one.

The same function evaluated on NumPy floats is compared in the tests with the mechanism's own
``reachable_manipulability`` (the maps' NumPy reference), so the formulas here cannot drift from
the mechanism's meaning unnoticed.
"""

from __future__ import annotations

from ..errors import NotAvailableError
from .interval import cos, sin, sqr, sqrt

__all__ = ["EXPRESSIONS", "conditions", "supported"]


def _det3(a, b, c):
    """det of the 3 x 3 matrix with rows a, b, c (each a 3-tuple), by the first column."""
    return (a[0] * (b[1] * c[2] - b[2] * c[1]) - b[0] * (a[1] * c[2] - a[2] * c[1])
            + c[0] * (a[1] * b[2] - a[2] * b[1]))


def rpr3(mech, pose, sign: float, threshold: float) -> list[tuple[str, object]]:
    """The 3-RPR's conditions (method.md §1, §2.2).

    With r_i the vector from the handle H to plate joint i (a function of phi only) and
    L_i = H + r_i - B_i leg i (B_i its base joint), the Jacobian's row i is
    (L_i, r_i x L_i) / d_i with d_i = |L_i|, and r_i x L_i = r_i x (H - B_i); so
    omega = det J = det M / (d_1 d_2 d_3), M's rows (L_i, r_i x (H - B_i)).
    The leg limits read d_min² <= |L_i|² <= d_max².
    """
    x, y, phi = pose
    ca, sa = cos(phi + mech.alpha), sin(phi + mech.alpha)
    c0, s0 = cos(phi), sin(phi)
    cb, sb = cos(phi + mech.beta), sin(phi + mech.beta)
    r1 = (-mech.e * ca, -mech.e * sa)
    r2 = (r1[0] + mech.h2 * c0, r1[1] + mech.h2 * s0)
    r3 = (r1[0] + mech.h1 * cb, r1[1] + mech.h1 * sb)
    rows, squares = [], []
    for r, b in zip((r1, r2, r3), (mech.base_p, mech.base_q, mech.base_r), strict=True):
        hx, hy = x - b[0], y - b[1]
        lx, ly = hx + r[0], hy + r[1]
        rows.append((lx, ly, r[0] * hy - r[1] * hx))
        squares.append(sqr(lx) + sqr(ly))
    omega = _det3(*rows) / (sqrt(squares[0]) * sqrt(squares[1]) * sqrt(squares[2]))
    out = [("manipulability", sign * omega - threshold)]
    lo2, hi2 = mech.d_min * mech.d_min, mech.d_max * mech.d_max
    for i, dd in enumerate(squares, start=1):
        out.append((f"d{i} >= d_min", dd - lo2))
        out.append((f"d{i} <= d_max", hi2 - dd))
    return out


EXPRESSIONS = {"rpr3": rpr3}
"""Mechanism type -> its conditions (see the module docstring)."""


def supported() -> tuple[str, ...]:
    """The mechanism types that can be certified."""
    return tuple(EXPRESSIONS)


def conditions(mech, pose, sign: float, threshold: float) -> list[tuple[str, object]]:
    """The conditions of ``mech`` at ``pose`` (see the module docstring).

    Raises
    ------
    NotAvailableError
        For a mechanism without an entry in :data:`EXPRESSIONS`.
    """
    fn = EXPRESSIONS.get(mech.type)
    if fn is None:
        raise NotAvailableError(f"certification is not available for mechanism {mech.type}"
                                f" (available: {', '.join(supported())})")
    return fn(mech, pose, sign, threshold)
