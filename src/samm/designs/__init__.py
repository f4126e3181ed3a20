"""The design stage: which designs a study tries.

- :mod:`.settings`: the ``[design]`` table validated once (:class:`DesignSettings`, with the
  search keys' :class:`SearchSettings` and the strategies' names);
- :mod:`.build`: the ``[build]`` table (:class:`BuildSettings`: a built device's joint and
  link sizes);
- :mod:`.space`: the enumerated design space of a study (:class:`DesignSpace`,
  :func:`design_space`, :func:`design_count`), generic over the mechanism's design variables.
"""

from .build import BUILD_KEYS, BuildSettings
from .settings import (
    CONSTRAINT_KEYS,
    SEARCH_KEYS,
    SEARCHES,
    STRATEGIES,
    STRATEGY_NAMES,
    DesignSettings,
    SearchSettings,
    strategy_name,
)
from .space import DesignSpace, design_count, design_space, design_table_bytes

__all__ = ["BUILD_KEYS", "CONSTRAINT_KEYS", "SEARCHES", "SEARCH_KEYS", "STRATEGIES",
           "STRATEGY_NAMES", "BuildSettings", "DesignSettings", "DesignSpace", "SearchSettings",
           "design_count", "design_space", "design_table_bytes", "strategy_name"]
