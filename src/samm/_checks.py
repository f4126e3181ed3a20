"""Checks of study values, shared by every table's validation; errors name the key and value."""

from __future__ import annotations

import contextlib
import contextvars
import math
import os
import re
from collections.abc import Iterator

import numpy as np

from .errors import ConfigError

__all__ = ["DEFAULT_MEMORY_LIMIT", "MAX_MAGNITUDE", "allowing_large", "check_memory",
           "finite_number", "finite_values", "format_bytes", "memory_limit", "positive_number",
           "rectangle_pair", "shown_value"]

DEFAULT_MEMORY_LIMIT = 2 * 1024**3
"""The memory one step of a study may ask for before it is refused: 2 GiB (see
:func:`memory_limit`)."""

_ALLOW_LARGE: contextvars.ContextVar[bool] = contextvars.ContextVar("samm_allow_large",
                                                                    default=False)
_SIZE = re.compile(r"^\s*([0-9]+(?:\.[0-9]*)?)\s*([kmgt]?i?b?)?\s*$", re.IGNORECASE)
_FACTORS = {"": 1, "b": 1, "k": 1e3, "kb": 1e3, "m": 1e6, "mb": 1e6, "g": 1e9, "gb": 1e9,
            "t": 1e12, "tb": 1e12, "ki": 1024, "kib": 1024, "mi": 1024**2, "mib": 1024**2,
            "gi": 1024**3, "gib": 1024**3, "ti": 1024**4, "tib": 1024**4}


MAX_MAGNITUDE = 1e15
"""The largest magnitude a study's number may have: beyond any length, force or threshold a
study can mean in any of its units, and small enough that the powers the kinematics take of it
(a sixth power in the 3-RRR's manipulability) stay finite."""


def finite_number(key: str, value: object, *, limit: float | None = MAX_MAGNITUDE) -> float:
    """``value`` as a float; ConfigError unless it is a finite real number (not a bool) of
    magnitude at most ``limit`` (:data:`MAX_MAGNITUDE`; None: any finite float, for a relative
    weight); a 400-digit integer is refused, not overflowed.
    """
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise ConfigError(key, value, "must be a number")
    try:
        v = float(value)
    except OverflowError:
        v = math.inf
    if math.isnan(v) or (math.isinf(v) and not isinstance(value, int | np.integer)):
        raise ConfigError(key, shown_value(value), "must be finite")
    if math.isinf(v):
        raise ConfigError(key, shown_value(value), "is too large (beyond a float)")
    if limit is not None and abs(v) > limit:
        raise ConfigError(key, shown_value(value), f"is too large (at most {limit:g} in magnitude)")
    return v


def finite_values(key: str, value: object) -> np.ndarray:
    """``value`` (a number or an array_like of them: a pose, actuator values, forces) as a
    float64 array of its shape; ConfigError naming ``key`` and the first bad element unless
    each is a number that :func:`finite_number` takes (finite, at most :data:`MAX_MAGNITUDE`
    in magnitude: no NaN, infinity or overflow reaches the kinematics)."""
    if isinstance(value, np.ndarray) and value.dtype.kind in "fiu":
        a = np.asarray(value, dtype=np.float64)
        bad = ~(np.abs(a) <= MAX_MAGNITUDE)
        if not bad.any():
            return a
        i = np.unravel_index(int(np.argmax(bad)), a.shape) if a.ndim else ()
        finite_number(f"{key}{list(i) if a.ndim else ''}", value[i].item())
    try:
        items = np.asarray(value, dtype=object)
    except ValueError as exc:  # ragged nesting
        raise ConfigError(key, value, f"is not an array of numbers ({exc})") from None
    out = np.empty(items.shape, dtype=np.float64)
    for i, v in np.ndenumerate(items):
        out[i] = finite_number(f"{key}{list(i) if items.ndim else ''}", v)
    return out


def shown_value(value: object) -> object:
    """A huge integer as its first digits and its length, not 400 digits in a message."""
    if isinstance(value, int) and abs(value) >= 10**20:
        text = str(abs(value))
        return f"{'-' if value < 0 else ''}{text[:6]}...({len(text)} digits)"
    return value


def positive_number(key: str, value: object) -> float:
    """``value`` as a float; ConfigError unless it is a finite number > 0."""
    v = finite_number(key, value)
    if v <= 0:
        raise ConfigError(key, value, "must be positive")
    return v


# ----------------------------------------------------------------------------------------------
# The work budget: memory asked for before it is allocated
# ----------------------------------------------------------------------------------------------


def memory_limit() -> int | None:
    """The memory (bytes) one step may ask for, or None for no limit.

    :data:`DEFAULT_MEMORY_LIMIT` (2 GiB) unless the environment says otherwise:
    ``SAMM_ALLOW_LARGE=1`` (or the command line's ``--allow-large``, see :func:`allowing_large`)
    lifts the limit; ``SAMM_MEMORY_LIMIT`` sets it (``8GiB``, ``500MB``, a number of bytes).

    Raises
    ------
    ConfigError
        ``SAMM_MEMORY_LIMIT`` is not a size.
    """
    if _ALLOW_LARGE.get() or os.environ.get("SAMM_ALLOW_LARGE", "").strip().lower() in {
            "1", "true", "yes", "on"}:
        return None
    text = os.environ.get("SAMM_MEMORY_LIMIT")
    if text is None or not text.strip():
        return DEFAULT_MEMORY_LIMIT
    m = _SIZE.match(text)
    if not m or (m.group(2) or "").lower() not in _FACTORS:
        raise ConfigError("SAMM_MEMORY_LIMIT", text, "must be a size such as 8GiB, 500MB or a"
                          " number of bytes")
    return int(float(m.group(1)) * _FACTORS[(m.group(2) or "").lower()])


@contextlib.contextmanager
def allowing_large() -> Iterator[None]:
    """Lift the memory limit (:func:`memory_limit`) inside the ``with`` block (this thread or
    task only): what ``--allow-large`` does."""
    token = _ALLOW_LARGE.set(True)
    try:
        yield
    finally:
        _ALLOW_LARGE.reset(token)


def format_bytes(n: float) -> str:
    """``n`` bytes for a message: ``14.4 GiB``, ``512 MiB``, ``3 kiB``, ``80 B`` (beyond a
    float, ``more than 1e+308 B``)."""
    try:
        n = float(n)
    except OverflowError:
        n = math.inf
    if not math.isfinite(n):
        return "more than 1e+308 B"
    for unit, factor in (("TiB", 1024**4), ("GiB", 1024**3), ("MiB", 1024**2), ("kiB", 1024)):
        if n >= factor:
            return f"{n / factor:.3g} {unit}"
    return f"{int(n)} B"


def check_memory(key: str, value: object, need: float, what: str) -> None:
    """ConfigError naming ``key = value`` when ``need`` bytes exceed :func:`memory_limit`.

    ``what`` says what needs them (``"one design's map needs"``); the message gives the
    estimate, the limit and the override.
    """
    limit = memory_limit()
    if limit is None or need <= limit:
        return
    raise ConfigError(key, value, f"{what} {format_bytes(need)} (limit {format_bytes(limit)});"
                      " refused before allocating anything: choose smaller values, or lift the"
                      " limit with --allow-large (SAMM_ALLOW_LARGE=1) or SAMM_MEMORY_LIMIT=SIZE"
                      " if you mean it")


def rectangle_pair(value: object, key: str) -> tuple[float, float]:
    """``[W, H]``: two positive lengths (errors name ``key``); a rectangle's sides in a study
    (``workspace.rectangle``, ``design.constraints.workspace_rect``)."""
    if isinstance(value, str) or not isinstance(value, list | tuple) or len(value) != 2:
        raise ConfigError(key, value, "must be [W, H]: the rectangle's sides along x and y")
    return (positive_number(f"{key}[0]", value[0]), positive_number(f"{key}[1]", value[1]))
