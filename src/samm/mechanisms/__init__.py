"""Mechanisms: one subpackage each, and the registry that maps a study's ``type`` to its class.

Each mechanism owns everything about itself behind the protocol of
:class:`samm.mechanisms.base.MechanismBase`: its ``[mechanism]`` table, its design variables and
named design spaces, its description, its kinematics, its map kernels and its drawing. The
stages of the pipeline (design spaces, maps, workspaces, the sweep, selection, the command line,
the report, the explorer) never name one: they look its class up here by ``type``.

The registry knows the built-in mechanisms by type and module (``_BUILT_IN``) and imports a
mechanism's subpackage, with its kernels, on its first use: importing this package imports no
mechanism (and no Numba); :data:`MECHANISM_TYPES` names them without importing them, and
:func:`registered_mechanisms` imports them all.

Adding a mechanism: a subpackage ``mechanisms/<name>/`` (the class, its kernels in
``_kernels.py``), a kernel id in :mod:`._ids` with its branch in :mod:`._dispatch`, and an entry
in ``_BUILT_IN`` below (or a call of :func:`register_mechanism`).

Examples
--------
>>> mechanism_class("serial2r").__name__
'Serial2R'
>>> mechanism_from_table({"type": "serial2r", "a1": 2.0, "a2": 1.0}).describe()
'links a1=2, a2=1, elbow up'
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping
from typing import TYPE_CHECKING

from ..errors import ConfigError

if TYPE_CHECKING:
    from .base import MechanismBase

__all__ = ["DEFAULT_TYPE", "MECHANISM_TYPES", "mechanism_class", "mechanism_from_table",
           "register_mechanism", "registered_mechanisms"]

DEFAULT_TYPE = "rpr3"  # a [mechanism] table without a type
# type -> (its subpackage, its class), in registry order; imported on first use
_BUILT_IN: dict[str, tuple[str, str]] = {
    "rpr3": (".rpr3", "Rpr3"),
    "serial2r": (".serial2r", "Serial2R"),
    "fivebar": (".fivebar", "FiveBar"),
    "rrr3": (".rrr3", "Rrr3"),
    "prr3": (".prr3", "Prr3"),
    "delta": (".delta", "Delta"),  # issue 35: spatial; its kinematics only so far
}
_REGISTRY: dict[str, type[MechanismBase] | None] = dict.fromkeys(_BUILT_IN)  # None: not imported
MECHANISM_TYPES = tuple(_REGISTRY)


def _load(kind: str) -> type[MechanismBase]:
    """The class of registered type ``kind``, its subpackage imported on first use."""
    cls = _REGISTRY[kind]
    if cls is None:
        module, name = _BUILT_IN[kind]
        cls = getattr(importlib.import_module(module, __name__), name)
        if cls.type != kind:  # the table above and the class disagree
            raise RuntimeError(f"samm.mechanisms: {module[1:]}.{name}.type is {cls.type!r},"
                               f" registered as {kind!r}")
        _REGISTRY[kind] = cls
    return cls


def register_mechanism(cls: type[MechanismBase]) -> type[MechanismBase]:
    """Register a mechanism class under its ``type`` (usable as a class decorator).

    Raises
    ------
    ValueError
        If the class lacks part of the protocol (see
        :func:`samm.mechanisms.base.protocol_problems`) or its type is taken.

    Notes
    -----
    Its map kernels are reached by its ``kernel_id``, which needs its own branch in
    :mod:`samm.mechanisms._dispatch` (an id without one maps nothing).
    """
    global MECHANISM_TYPES
    from .base import protocol_problems

    problems = protocol_problems(cls)
    if problems:
        raise ValueError(f"cannot register {cls!r}: {'; '.join(problems)}")
    if cls.type in _REGISTRY and _load(cls.type) is not cls:
        raise ValueError(f"mechanism type {cls.type!r} is already registered")
    _REGISTRY[cls.type] = cls
    MECHANISM_TYPES = tuple(_REGISTRY)
    return cls


def registered_mechanisms() -> dict[str, type[MechanismBase]]:
    """A copy of the registry: type to class (every mechanism imported)."""
    return {kind: _load(kind) for kind in _REGISTRY}


def mechanism_class(kind: object) -> type[MechanismBase]:
    """The class of mechanism ``kind`` (a type name, a class or a design).

    Raises
    ------
    ConfigError
        For an unknown type (key ``type``).
    """
    if isinstance(kind, str) and kind in _REGISTRY:
        return _load(kind)
    from .base import MechanismBase

    if isinstance(kind, type) and issubclass(kind, MechanismBase):
        return kind
    if isinstance(kind, MechanismBase):
        return type(kind)
    raise ConfigError("type", kind, f"unknown mechanism (known: {', '.join(_REGISTRY)})")


def mechanism_from_table(table: Mapping[str, object]):
    """Build the geometry of a ``[mechanism]`` table; its ``type`` picks the mechanism.

    Raises
    ------
    ConfigError
        For an unknown ``type`` or a bad value (key given without the ``mechanism.`` prefix).
    """
    return mechanism_class(table.get("type", DEFAULT_TYPE)).from_table(table)
