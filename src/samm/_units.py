"""Units for files, the command line and JSON: angles (degrees there, radians in the Python
API) and the study's length unit.

A study states its length unit once (the top-level ``unit`` of the study file, one of
:data:`LENGTH_UNITS`; ``"in"`` when absent, the thesis's inches). Every length of the study is
in that unit (the mechanism, the handle steps, the design steps, the threshold T on det J when
det J is a length) and every label, table and figure states it; nothing is converted.
"""

from __future__ import annotations

import math

from .errors import ConfigError

__all__ = ["DEFAULT_UNIT", "LENGTH_UNITS", "NO_UNIT", "UNIT_NAMES", "check_unit", "format_quantity",
           "power_unit", "tidy_degrees"]

LENGTH_UNITS = ("in", "mm", "cm", "m")
"""The length units a study may state."""
UNIT_NAMES = {"in": "inches", "mm": "millimetres", "cm": "centimetres", "m": "metres"}
"""Each unit in words, for sentences ("lengths in millimetres")."""
DEFAULT_UNIT = "in"
"""The unit of a study that states none (the thesis's inches)."""
NO_UNIT = "length"
"""The length unit a figure names where none is known (a mechanism evaluated without a
study): the word, never a guessed unit."""

_SUPERSCRIPTS = {2: "²", 3: "³", 4: "⁴", -1: "⁻¹", -2: "⁻²", -3: "⁻³"}


def tidy_degrees(radians: float) -> float:
    """Degrees, tidied (60.0 rather than 59.99999999999999) when the tidy value is exact.

    Examples
    --------
    >>> tidy_degrees(math.radians(60.0))
    60.0
    """
    d = math.degrees(radians)
    tidy = round(d, 10)
    return tidy if math.radians(tidy) == radians else d


def check_unit(key: str, value: object) -> str:
    """``value`` if it is one of :data:`LENGTH_UNITS`; else ConfigError naming ``key``.

    Examples
    --------
    >>> check_unit("unit", "mm")
    'mm'
    >>> check_unit("unit", "inch")
    Traceback (most recent call last):
    ...
    samm.errors.ConfigError: unit = 'inch': must be one of in, mm, cm, m (the study's length unit)
    """
    if not isinstance(value, str) or value not in LENGTH_UNITS:
        raise ConfigError(key, value,
                          f"must be one of {', '.join(LENGTH_UNITS)} (the study's length unit)")
    return value


def power_unit(unit: str, power: int) -> str:
    """The unit of a quantity of dimension length^power: '' for 0, 'mm', 'mm²', 'mm³', ….

    Examples
    --------
    >>> power_unit("in", 2), power_unit("mm", 1), power_unit("m", 0)
    ('in²', 'mm', '')
    """
    if power == 0:
        return ""
    if power == 1:
        return unit
    return f"{unit}{_SUPERSCRIPTS.get(power, f'^{power}')}"


FORCE_UNIT = "N"
"""The unit of forces: actuator limits are in N (prismatic) or N times the study's length unit
(revolute), so that forces come out in N and moments in N times the length unit."""


MASS_UNIT = "kg"
"""The unit of mass (the apparent mass at the handle, issue 28)."""


def force_unit(unit: str, length_power: int, force_power: int, mass_power: int = 0) -> str:
    """The unit of a quantity of dimension mass^mass_power force^force_power
    length^length_power.

    Examples
    --------
    >>> force_unit("mm", 0, 1), force_unit("in", 1, 1), force_unit("m", 2, 0)
    ('N', 'N·in', 'm²')
    >>> force_unit("m", 0, 0, 1), force_unit("mm", 2, 0, 1)
    ('kg', 'kg·mm²')
    """
    parts = [power_unit(MASS_UNIT, mass_power) if mass_power else "",
             power_unit(FORCE_UNIT, force_power) if force_power else "",
             power_unit(unit, length_power)]
    return "·".join(p for p in parts if p)


def format_quantity(value, unit: str | None = "", digits: int = 4) -> str:
    """A measured value to ``digits`` significant digits, for its size, with its unit.

    One rule for every figure, table and repr of the Python API: exactly ``digits``
    significant digits (trailing zeros kept, so ``0.04800 m²`` says how precise it is), in
    fixed notation with thousands separated for magnitudes from 0.001 to below 10¹²
    (``31,980 mm²``, never ``3.198e+04``), in scientific notation outside it (``7.123e-05``);
    integers whole (``1,234``); ``0`` for zero, ``–`` for NaN or None.

    Parameters
    ----------
    value : float or int or None
    unit : str, optional
        Appended after a space when not empty.
    digits : int
        Significant digits (at least 1).

    Examples
    --------
    >>> format_quantity(31983.4, "mm²"), format_quantity(0.048, "m²")
    ('31,980 mm²', '0.04800 m²')
    >>> format_quantity(0.00071234), format_quantity(2.5, "in", digits=3)
    ('7.123e-04', '2.50 in')
    >>> format_quantity(9.99996), format_quantity(1234), format_quantity(float("nan"), "mm")
    ('10.00', '1,234', '–')
    """
    suffix = f" {unit}" if unit else ""
    if value is None or isinstance(value, bool):
        return "–" if value is None else str(value)
    if hasattr(value, "dtype") and getattr(value.dtype, "kind", "") in "iu":
        value = int(value)
    if isinstance(value, int):
        return f"{value:,}{suffix}"
    v = float(value)
    if not math.isfinite(v):
        return "–" if math.isnan(v) else f"{v}{suffix}"
    if v == 0:
        return f"0{suffix}"
    digits = max(1, int(digits))
    if not 1e-3 <= abs(v) < 1e12:
        return f"{v:.{digits - 1}e}{suffix}"
    exponent = math.floor(math.log10(abs(float(f"{v:.{digits - 1}e}"))))  # after rounding
    if exponent >= digits - 1:  # whole: round to the digits, separate thousands
        return f"{round(v, digits - 1 - exponent):,.0f}{suffix}"
    return f"{v:,.{digits - 1 - exponent}f}{suffix}"
