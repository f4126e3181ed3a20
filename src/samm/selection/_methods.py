"""The reduction methods of a Pareto front by name, and the options each takes: what a study's
``[selection]`` table is validated against (:mod:`samm.selection.settings`) without importing
the reductions themselves (:mod:`samm.selection.reduce`, whose Pareto kernels need Numba)."""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

__all__ = ["METHODS", "METHOD_OPTIONS"]

METHOD_OPTIONS: Mapping[str, tuple[tuple[str, ...], tuple[str, ...]]] = MappingProxyType({
    "smart": (("delta_r", "delta_t"), ("normalize",)),
    "epsilon_box": (("eps",), ("normalize",)),
    "farthest_point": (("k",), ("normalize",)),
})
"""Each reduction method's required options and optional options, the thesis's first."""

METHODS: tuple[str, ...] = tuple(METHOD_OPTIONS)
"""The names of the reduction methods of :func:`samm.selection.reduce_front`, the thesis's
first."""
