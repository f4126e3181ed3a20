"""Vectorized interval arithmetic with outward rounding, and interval gradients for the centred
(mean-value) form.

An :class:`Interval` holds two float64 arrays ``lo`` and ``hi`` of one shape: many intervals
at once (one per box of a branch-and-bound). Every operation returns an enclosure of the exact
real result over its operands' intervals:

- ``+``, ``-``, ``*``, ``/`` and :func:`sqrt` are correctly rounded in IEEE 754 (an error of at
  most half an ulp), so each end is moved outward by one ulp (:func:`numpy.nextafter`);
- :func:`sin` and :func:`cos` come from the platform's libm or NumPy's SIMD routines, which
  are not correctly rounded (documented to a few ulp); their ends are moved outward by
  ``TRIG_REL`` relatively plus ``TRIG_ABS`` absolutely, far above any such error, and clamped
  to [-1, 1]. Over a wide interval the extrema come from the critical points
  ``pi/2 + k pi`` found in the interval (a point within ``1e-12`` of an end counts as inside:
  this can only widen the result);
- a division by an interval that contains 0 gives [-inf, inf]; NaN never escapes (an
  indeterminate product such as 0 x inf becomes [-inf, inf]).

A :class:`Dual` carries an interval value and the interval enclosure of its gradient over the
box (forward differentiation in interval arithmetic). :func:`mean_value` combines the two into
the centred form ``f(c) + sum_k G_k (X_k - c_k)``, intersected with the natural enclosure: the
natural form's overestimation shrinks linearly with the box's width, the centred form's
quadratically.

The functions :func:`sin`, :func:`cos`, :func:`sqrt` and :func:`sqr` accept plain floats and
arrays too, so that one expression serves point evaluation (NumPy), interval evaluation and
gradient evaluation (:mod:`samm.certify.expressions`).

Examples
--------
>>> x = Interval(1.0, 2.0)
>>> y = x * x - x          # the natural form overestimates: [1 - 2, 4 - 1]
>>> float(y.lo[()]) <= -1.0 and float(y.hi[()]) >= 3.0
True
>>> s = sin(Interval(0.0, 4.0))
>>> float(s.hi[()]) == 1.0 and float(s.lo[()]) < math.sin(4.0)
True
"""

from __future__ import annotations

import functools
import math

import numpy as np

__all__ = ["TRIG_ABS", "TRIG_REL", "Dual", "Interval", "cos", "maximum", "mean_value", "sin",
           "sqr", "sqrt", "variables"]

TRIG_REL = 16.0 * 2.0 ** -52
"""Relative outward widening of a sine or cosine value (16 ulp; the routines NumPy calls are
documented to 1 ulp (glibc) or 4 ulp (SVML))."""
TRIG_ABS = 4.0 * 2.0 ** -52
"""Absolute outward widening of a sine or cosine value (4 ulp of 1)."""

_INF = np.inf
_TWO_PI = 2.0 * math.pi
_CRITICAL_TOL = 1e-12


def _quiet(fn):
    """Run ``fn`` with NumPy's floating-point warnings off: an overflow to infinity is a valid
    outward end, and NaN ends are replaced (:func:`_ends`)."""
    @functools.wraps(fn)
    def wrapper(*args):
        with np.errstate(all="ignore"):
            return fn(*args)
    return wrapper


def _down(a: np.ndarray) -> np.ndarray:
    return np.nextafter(a, -_INF)


def _up(a: np.ndarray) -> np.ndarray:
    return np.nextafter(a, _INF)


def _ends(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """NaN ends (0 x inf, inf - inf) replaced by the whole line."""
    bad = np.isnan(lo) | np.isnan(hi)
    if bad.any():
        lo = np.where(bad, -_INF, lo)
        hi = np.where(bad, _INF, hi)
    return lo, hi


class Interval:
    """Intervals ``[lo, hi]``, element-wise over arrays of one shape.

    Parameters
    ----------
    lo : array_like
    hi : array_like, optional
        ``lo`` when left out (a point interval, exact: no rounding is applied).
    """

    __slots__ = ("hi", "lo")
    __array_priority__ = 1000  # ndarray op Interval -> Interval's reflected operator

    def __init__(self, lo, hi=None):
        self.lo = np.asarray(lo, dtype=np.float64)
        self.hi = self.lo if hi is None else np.asarray(hi, dtype=np.float64)

    # -- construction and inspection -----------------------------------------------------
    @staticmethod
    def of(value) -> Interval:
        """``value`` as an Interval (a float or array becomes a point interval)."""
        return value if isinstance(value, Interval) else Interval(value)

    def mid(self) -> np.ndarray:
        """The midpoints (within the intervals: ``lo + (hi - lo) / 2``, finite ends only)."""
        return self.lo + 0.5 * (self.hi - self.lo)

    def width(self) -> np.ndarray:
        return self.hi - self.lo

    def mag(self) -> np.ndarray:
        """max |x| over each interval."""
        return np.maximum(np.abs(self.lo), np.abs(self.hi))

    def contains(self, x) -> np.ndarray:
        x = np.asarray(x, dtype=np.float64)
        return (self.lo <= x) & (x <= self.hi)

    def intersect(self, other: Interval) -> Interval:
        """The intersection (both enclose one quantity, so it is not empty)."""
        return Interval(np.maximum(self.lo, other.lo), np.minimum(self.hi, other.hi))

    def __getitem__(self, index) -> Interval:
        return Interval(self.lo[index], self.hi[index])

    def __repr__(self) -> str:
        return f"Interval({self.lo!r}, {self.hi!r})"

    # -- arithmetic ----------------------------------------------------------------------
    def __neg__(self) -> Interval:
        return Interval(-self.hi, -self.lo)

    @_quiet
    def __add__(self, other) -> Interval:
        if isinstance(other, Dual):
            return NotImplemented
        o = Interval.of(other)
        return Interval(*_ends(_down(self.lo + o.lo), _up(self.hi + o.hi)))

    __radd__ = __add__

    @_quiet
    def __sub__(self, other) -> Interval:
        if isinstance(other, Dual):
            return NotImplemented
        o = Interval.of(other)
        return Interval(*_ends(_down(self.lo - o.hi), _up(self.hi - o.lo)))

    def __rsub__(self, other) -> Interval:
        return Interval.of(other) - self

    @_quiet
    def __mul__(self, other) -> Interval:
        if isinstance(other, Dual):
            return NotImplemented
        o = Interval.of(other)
        if o.lo.ndim == 0 and o.lo == o.hi:
            c = float(o.lo)  # an exact scalar (a point interval is exact): two products
            a, b = self.lo * c, self.hi * c
            return Interval(*_ends(_down(np.minimum(a, b)), _up(np.maximum(a, b))))
        p = (self.lo * o.lo, self.lo * o.hi, self.hi * o.lo, self.hi * o.hi)
        lo = np.minimum(np.minimum(p[0], p[1]), np.minimum(p[2], p[3]))
        hi = np.maximum(np.maximum(p[0], p[1]), np.maximum(p[2], p[3]))
        return Interval(*_ends(_down(lo), _up(hi)))

    __rmul__ = __mul__

    @_quiet
    def __truediv__(self, other) -> Interval:
        if isinstance(other, Dual):
            return NotImplemented
        o = Interval.of(other)
        q = (self.lo / o.lo, self.lo / o.hi, self.hi / o.lo, self.hi / o.hi)
        lo = np.minimum(np.minimum(q[0], q[1]), np.minimum(q[2], q[3]))
        hi = np.maximum(np.maximum(q[0], q[1]), np.maximum(q[2], q[3]))
        zero = (o.lo <= 0.0) & (o.hi >= 0.0)
        lo = np.where(zero, -_INF, lo)
        hi = np.where(zero, _INF, hi)
        return Interval(*_ends(_down(lo), _up(hi)))

    def __rtruediv__(self, other) -> Interval:
        return Interval.of(other) / self


@_quiet
def _sqr(a: Interval) -> Interval:
    l2, h2 = a.lo * a.lo, a.hi * a.hi
    lo = np.where(a.lo >= 0.0, l2, np.where(a.hi <= 0.0, h2, 0.0))
    hi = np.maximum(l2, h2)
    return Interval(np.maximum(_down(lo), 0.0), _up(hi))


@_quiet
def _sqrt(a: Interval) -> Interval:
    """sqrt over the non-negative part of each interval (the expressions take it of sums of
    squares only)."""
    return Interval(np.maximum(_down(np.sqrt(np.maximum(a.lo, 0.0))), 0.0),
                    _up(np.sqrt(np.maximum(a.hi, 0.0))))


def _contains_critical(lo, hi, at: float) -> np.ndarray:
    """Whether some ``at + 2 k pi`` lies in [lo, hi] (within a relative 1e-12: may say yes
    for a point just outside, which only widens the enclosure)."""
    tol = _CRITICAL_TOL * (1.0 + np.abs(lo) + np.abs(hi))
    k = np.ceil((lo - tol - at) / _TWO_PI)
    return at + k * _TWO_PI <= hi + tol


@_quiet
def _trig(a: Interval, fn, max_at: float, min_at: float) -> Interval:
    fa, fb = fn(a.lo), fn(a.hi)
    lo = np.minimum(fa, fb)
    hi = np.maximum(fa, fb)
    lo = lo - (TRIG_REL * np.abs(lo) + TRIG_ABS)
    hi = hi + (TRIG_REL * np.abs(hi) + TRIG_ABS)
    wide = ~(a.hi - a.lo < _TWO_PI)  # also NaN and infinite ends
    hi = np.where(wide | _contains_critical(a.lo, a.hi, max_at), 1.0, hi)
    lo = np.where(wide | _contains_critical(a.lo, a.hi, min_at), -1.0, lo)
    return Interval(np.maximum(lo, -1.0), np.minimum(hi, 1.0))


def _sin(a: Interval) -> Interval:
    return _trig(a, np.sin, 0.5 * math.pi, -0.5 * math.pi)


def _cos(a: Interval) -> Interval:
    return _trig(a, np.cos, 0.0, math.pi)


class Dual:
    """An interval value and the interval enclosure of its gradient over the box.

    Parameters
    ----------
    value : Interval
    grad : tuple of Interval
        One per box coordinate (``None`` entries are exact zeros).
    """

    __slots__ = ("grad", "value")
    __array_priority__ = 1001

    def __init__(self, value: Interval, grad: tuple):
        self.value = value
        self.grad = grad

    @staticmethod
    def _split(other):
        if isinstance(other, Dual):
            return other.value, other.grad
        return Interval.of(other), None

    def _combine(self, value, ga, gb, fa, fb):
        """value with gradient fa * ga + fb * gb (fa, fb factors or None for 1)."""
        n = len(self.grad)
        out = []
        for k in range(n):
            a = None if ga is None else ga[k]
            b = None if gb is None else gb[k]
            ta = None if a is None else (a if fa is None else a * fa)
            tb = None if b is None else (b if fb is None else b * fb)
            out.append(ta if tb is None else tb if ta is None else ta + tb)
        return Dual(value, tuple(out))

    def __neg__(self) -> Dual:
        return Dual(-self.value, tuple(None if g is None else -g for g in self.grad))

    def __add__(self, other) -> Dual:
        v, g = self._split(other)
        return self._combine(self.value + v, self.grad, g, None, None)

    __radd__ = __add__

    def __sub__(self, other) -> Dual:
        v, g = self._split(other)
        gneg = None if g is None else tuple(None if x is None else -x for x in g)
        return self._combine(self.value - v, self.grad, gneg, None, None)

    def __rsub__(self, other) -> Dual:
        return (-self) + other

    def __mul__(self, other) -> Dual:
        v, g = self._split(other)
        return self._combine(self.value * v, self.grad, g, v, self.value)

    __rmul__ = __mul__

    def __truediv__(self, other) -> Dual:
        v, g = self._split(other)
        q = self.value / v
        inv = 1.0 / v
        gneg = None if g is None else tuple(None if x is None else -x for x in g)
        return self._combine(q, self.grad, gneg, inv, q * inv)

    def __rtruediv__(self, other) -> Dual:
        v = Interval.of(other)
        q = v / self.value
        factor = -(q / self.value)
        return Dual(q, tuple(None if g is None else g * factor for g in self.grad))

    def _chain(self, value: Interval, derivative: Interval) -> Dual:
        return Dual(value, tuple(None if g is None else g * derivative for g in self.grad))


def sqr(a):
    """a², exact in sign (never negative) for intervals; ``a * a`` for floats and arrays."""
    if isinstance(a, Dual):
        return a._chain(_sqr(a.value), a.value * 2.0)
    if isinstance(a, Interval):
        return _sqr(a)
    return a * a


def sqrt(a):
    """The square root (of the non-negative part, for intervals)."""
    if isinstance(a, Dual):
        v = _sqrt(a.value)
        return a._chain(v, 0.5 / v)
    if isinstance(a, Interval):
        return _sqrt(a)
    with np.errstate(invalid="ignore"):  # NaN out of the domain: the condition fails
        return np.sqrt(a)


def sin(a):
    """The sine, with the range reduction of wide intervals."""
    if isinstance(a, Dual):
        return a._chain(_sin(a.value), _cos(a.value))
    if isinstance(a, Interval):
        return _sin(a)
    return np.sin(a)


def cos(a):
    """The cosine, with the range reduction of wide intervals."""
    if isinstance(a, Dual):
        return a._chain(_cos(a.value), -_sin(a.value))
    if isinstance(a, Interval):
        return _cos(a)
    return np.cos(a)


def _hull(a: Interval | None, b: Interval | None) -> Interval | None:
    """The interval hull of two gradient entries (``None`` is an exact zero)."""
    if a is None and b is None:
        return None
    a = Interval(0.0) if a is None else a
    b = Interval(0.0) if b is None else b
    return Interval(np.minimum(a.lo, b.lo), np.maximum(a.hi, b.hi))


def _pick(where: np.ndarray, a: Interval | None, b: Interval | None) -> Interval | None:
    """``a`` where ``where``, else ``b`` (element-wise; ``None`` is an exact zero)."""
    if a is None and b is None:
        return None
    a = Interval(0.0) if a is None else a
    b = Interval(0.0) if b is None else b
    return Interval(np.where(where, a.lo, b.lo), np.where(where, a.hi, b.hi))


def maximum(a, b):
    """max(a, b): exact for intervals (the larger of each end: no rounding); for
    :class:`Dual`, the gradient is a's where a lies wholly above b, b's where b lies wholly
    above a, and the hull of both elsewhere, which encloses the generalized gradient of the
    maximum of two smooth functions, so the centred form stays valid (Lebourg's mean value
    theorem); ``np.maximum`` for floats and arrays."""
    if isinstance(a, Dual) or isinstance(b, Dual):
        a = a if isinstance(a, Dual) else Dual(Interval.of(a), (None,) * len(b.grad))
        b = b if isinstance(b, Dual) else Dual(Interval.of(b), (None,) * len(a.grad))
        value = Interval(np.maximum(a.value.lo, b.value.lo), np.maximum(a.value.hi, b.value.hi))
        a_over = a.value.lo >= b.value.hi
        b_over = b.value.lo >= a.value.hi
        grad = []
        for ga, gb in zip(a.grad, b.grad, strict=True):
            both = _hull(ga, gb)
            if both is None:
                grad.append(None)
                continue
            g = _pick(b_over, gb, both)
            grad.append(_pick(a_over, ga, g))
        return Dual(value, tuple(grad))
    if isinstance(a, Interval) or isinstance(b, Interval):
        a, b = Interval.of(a), Interval.of(b)
        return Interval(np.maximum(a.lo, b.lo), np.maximum(a.hi, b.hi))
    return np.maximum(a, b)


def variables(lo: np.ndarray, hi: np.ndarray) -> tuple[list[Dual], list[Interval]]:
    """The box coordinates as :class:`Dual` seeds, and the centres as point intervals.

    Parameters
    ----------
    lo, hi : ndarray of shape (n, d)
        n boxes in d coordinates.

    Returns
    -------
    duals : list of Dual
        Coordinate k over the boxes, with gradient e_k.
    centres : list of Interval
        Coordinate k of each box's centre (a point interval).
    """
    lo = np.asarray(lo, dtype=np.float64)
    hi = np.asarray(hi, dtype=np.float64)
    d = lo.shape[1]
    one = Interval(np.ones(len(lo)))
    duals = [Dual(Interval(lo[:, k], hi[:, k]), tuple(one if j == k else None for j in range(d)))
             for k in range(d)]
    mid = lo + 0.5 * (hi - lo)
    return duals, [Interval(mid[:, k]) for k in range(d)]


def mean_value(natural: Dual, at_centre: Interval, box: list[Dual]) -> Interval:
    """The centred form ``F(c) + sum_k G_k (X_k - c_k)`` intersected with the natural
    enclosure.

    Parameters
    ----------
    natural : Dual
        The expression over the boxes (its value is the natural enclosure, its gradient G).
    at_centre : Interval
        The expression at the boxes' centres (an enclosure of f(c)).
    box : list of Dual
        The box coordinates (:func:`variables`; their values are X_k, their midpoints c_k).
    """
    total = Interval.of(at_centre)
    for g, x in zip(natural.grad, box, strict=True):
        if g is None:
            continue
        c = x.value.mid()
        total = total + g * (x.value - c)
    return natural.value.intersect(total)
