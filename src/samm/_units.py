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

__all__ = ["DEFAULT_UNIT", "LENGTH_UNITS", "UNIT_NAMES", "check_unit", "power_unit",
           "tidy_degrees"]

LENGTH_UNITS = ("in", "mm", "cm", "m")
"""The length units a study may state."""
UNIT_NAMES = {"in": "inches", "mm": "millimetres", "cm": "centimetres", "m": "metres"}
"""Each unit in words, for sentences ("lengths in millimetres")."""
DEFAULT_UNIT = "in"
"""The unit of a study that states none (the thesis's inches)."""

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
