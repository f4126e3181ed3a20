"""The ``[build]`` table of a study: the sizes a built device has that an exact linkage lacks.

A linkage of points and segments can put two legs on one pivot or pass one link through
another; a device built from bearings and bars cannot. The ``[build]`` table gives the sizes
that decide what can be built, in the study's length unit:

``joint_diameter``
    The diameter of a joint (its bearing or pin). Two pivots whose centres are closer than it
    overlap; the parts (:mod:`samm.exports`) drill each hole at this diameter.
``link_width``
    The width of a link or leg (a prismatic leg's housing included): the clearance that links
    must keep from each other at every usable pose of the workspace.

A study without the table has no build sizes (the thesis's study: exact linkages, as the thesis
designs them). The table is validated once, here; every error names the key and the value.

Examples
--------
>>> BuildSettings.from_table({"joint_diameter": 0.5, "link_width": 0.25})
BuildSettings(joint_diameter=0.5, link_width=0.25)
>>> BuildSettings.from_table({"joint_diameter": 0})
Traceback (most recent call last):
...
samm.errors.ConfigError: build.joint_diameter = 0: must be positive
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from .._checks import positive_number
from ..errors import ConfigError

__all__ = ["BUILD_KEYS", "BuildSettings"]

BUILD_KEYS = ("joint_diameter", "link_width")
"""The keys of the ``[build]`` table, in the order they are written."""


@dataclass(frozen=True, kw_only=True)
class BuildSettings:
    """The ``[build]`` table: a built device's joint and link sizes, in the study's unit.

    Attributes
    ----------
    joint_diameter : float or None
        A joint's diameter (None: not given, joints are points).
    link_width : float or None
        A link's or leg's width (None: not given, links are segments).
    """

    joint_diameter: float | None = None
    link_width: float | None = None

    def __post_init__(self):
        for key in BUILD_KEYS:
            value = getattr(self, key)
            if value is not None:
                object.__setattr__(self, key, positive_number(f"build.{key}", value))

    @classmethod
    def from_table(cls, table: Mapping[str, object]) -> BuildSettings:
        """Validate a ``[build]`` table.

        Raises
        ------
        ConfigError
            An unknown key, or a size that is not a positive finite number.
        """
        if not isinstance(table, Mapping):
            raise ConfigError("build", table, "must be a table")
        for key in table:
            if key not in BUILD_KEYS:
                raise ConfigError(f"build.{key}", table[key],
                                  f"unknown key (known keys: {', '.join(BUILD_KEYS)})")
        return cls(**{key: table[key] for key in BUILD_KEYS if key in table})

    def to_table(self) -> dict[str, float]:
        """The table as given: the sizes that are set, in :data:`BUILD_KEYS` order."""
        return {key: getattr(self, key) for key in BUILD_KEYS if getattr(self, key) is not None}
