"""A package's public names, imported on first use (PEP 562), and a module imported on its
first attribute access.

``samm`` and ``samm.study`` expose their API this way: ``import samm`` then imports no
kernel, no Numba and no study machinery, and ``samm.Rpr3``, ``from samm import Rpr3``,
``dir(samm)`` and tab completion work as if every name had been imported.

A mechanism's class reaches its compiled kernels through :func:`lazy_module`
(``_k = lazy_module("._kernels", __package__)``): the class and its plain-NumPy methods (the
design sheet, the statics, the drawing) then import no Numba; the first kernel call does. The
kernels' parameter layout, which the class reads too, lives in a kernel-free ``_params``
module.

Examples
--------
>>> import samm
>>> "Rpr3" in dir(samm) and "load_study" in samm.__all__
True
>>> samm.Rpr3.__module__
'samm.mechanisms.rpr3.geometry'
>>> k = lazy_module("samm.mechanisms.rpr3._kernels")
>>> k.MAX_SOLUTIONS
6
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
from collections.abc import Callable, Mapping

__all__ = ["LazyModule", "lazy_exports", "lazy_module"]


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


class LazyModule:
    """A stand-in for a module that imports it on the first access of one of its attributes
    (then every access is a plain ``getattr`` on the module). Made by :func:`lazy_module`.

    The import goes through :func:`importlib.import_module`, so it is the module
    ``sys.modules`` holds (imported once, under the import system's lock, whichever thread
    gets there first).
    """

    __slots__ = ("_module", "_name")

    def __init__(self, name: str):
        self._name = name
        self._module = None

    def __getattr__(self, attr: str):
        module = self._module
        if module is None:
            module = importlib.import_module(self._name)
            self._module = module
        return getattr(module, attr)

    def __repr__(self) -> str:
        state = "imported" if self._module is not None else "not imported yet"
        return f"<lazy module {self._name!r} ({state})>"


def lazy_module(name: str, anchor: str | None = None) -> LazyModule:
    """Module ``name``, imported on the first access of one of its attributes.

    Parameters
    ----------
    name : str
        The module's absolute name, or one relative to ``anchor`` (``"._kernels"``, resolved
        as :func:`importlib.util.resolve_name` does).
    anchor : str, optional
        The package a relative ``name`` is relative to: the caller's ``__package__``.
    """
    return LazyModule(importlib.util.resolve_name(name, anchor) if name.startswith(".")
                      else name)
