"""A package's public names, imported on first use (PEP 562).

``samm`` and ``samm.study`` expose their API this way: ``import samm`` then imports no
kernel, no Numba and no study machinery, and ``samm.Rpr3``, ``from samm import Rpr3``,
``dir(samm)`` and tab completion work as if every name had been imported.

Examples
--------
>>> import samm
>>> "Rpr3" in dir(samm) and "load_study" in samm.__all__
True
>>> samm.Rpr3.__module__
'samm.mechanisms.rpr3.geometry'
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable, Mapping

__all__ = ["lazy_exports"]


def lazy_exports(package: str, where: Mapping[str, str]
                 ) -> tuple[Callable[[str], object], Callable[[], list[str]]]:
    """The ``__getattr__`` and ``__dir__`` of a package whose names ``where`` maps to the
    modules that define them (relative to the package, e.g. ``".mechanisms.rpr3"``).

    A name is imported on first access and then stored in the package, so later accesses are
    plain attribute lookups. An unknown name raises :class:`AttributeError` as usual.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    where : mapping of str to str
        Public name -> the module (relative to ``package``) it is imported from.
    """

    def module_getattr(name: str) -> object:
        try:
            module = where[name]
        except KeyError:
            raise AttributeError(f"module {package!r} has no attribute {name!r}") from None
        value = getattr(importlib.import_module(module, package), name)
        setattr(sys.modules[package], name, value)
        return value

    def module_dir() -> list[str]:
        return sorted(set(vars(sys.modules[package])) | set(where))

    return module_getattr, module_dir
