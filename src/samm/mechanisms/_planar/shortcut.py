"""The symmetric shortcut of the 3-RRR and the 3-PRR (no Numba): a radius expanded to three
points ``r u(a_i)`` on the base circle (a = 210, 330, 90 degrees, :mod:`.circle`), in the
constructor and as the design variables' links, by the same floating-point operations
(``scale * r + 0.0``), so that a symmetric design and the general one with the expanded numbers
have the same kernel parameters bit for bit."""

from __future__ import annotations

from .circle import CA, SNA

__all__ = ["circle_links", "circle_points"]


def circle_points(r: float) -> tuple[tuple[float, float], ...]:
    """``r u(a_i)`` for i = 1, 2, 3, as :func:`circle_links` has ``pack`` compute it."""
    return tuple((CA[i] * r + 0.0, SNA[i] * r + 0.0) for i in range(3))


def circle_links(first: int) -> tuple[tuple[int, float, float], ...]:
    """The links of a radius variable over the six coordinates from parameter ``first``:
    ``params[first + 2 i] = CA[i] r``, ``params[first + 2 i + 1] = SNA[i] r``."""
    return tuple(link for i in range(3) for link in ((first + 2 * i, CA[i], 0.0),
                                                      (first + 2 * i + 1, SNA[i], 0.0)))
