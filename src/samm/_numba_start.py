"""Numba's target started without SciPy's linear algebra, which no samm kernel uses.

When Numba first compiles or loads a kernel it imports :mod:`numba.np.arraymath`, whose
module body tries ``import scipy.linalg.cython_blas`` only to decide (``_HAVE_BLAS``) whether
the inner products of ``np.correlate`` and ``np.convolve`` inside a kernel call BLAS's dot
(numba 0.68: ``_get_inner_prod``; ``np.dot`` and ``np.linalg`` themselves import SciPy when
they are compiled). That import runs ``scipy.linalg``'s package, which pulls in
``numpy.f2py``, ``numpy.testing``, ``unittest`` and more: about 14 MB of a samm run's peak
memory and 0.2 s of its start, for a choice that no samm kernel depends on (none calls
``np.correlate``, ``np.convolve`` or a BLAS routine: they are written out in loops, see
:mod:`samm.mechanisms._linalg`).

:func:`install` (called when :mod:`samm._jit` is imported) adds a finder to
:data:`sys.meta_path` that, only while :mod:`numba.np.arraymath` itself is executed, makes
``scipy.linalg.cython_blas`` unimportable, so that Numba takes its BLAS-free branch; the
finder removes itself at that first import. Nothing else changes: ``np.linalg`` functions in
a kernel still import SciPy when they are compiled, and ``import scipy.linalg`` works as
before. In the same process a kernel of the user's own that calls ``np.correlate`` or
``np.convolve`` then sums its products in a loop instead of calling BLAS (the same value up to
rounding). Where
SciPy's linear algebra is already imported, or Numba's target already started, nothing is
done.
"""

from __future__ import annotations

import importlib.abc
import importlib.machinery
import sys

__all__ = ["install"]

_ARRAYMATH = "numba.np.arraymath"
_BLAS = "scipy.linalg.cython_blas"


class _Loader(importlib.abc.Loader):
    """``numba.np.arraymath``'s own loader, executing the module with ``scipy.linalg``'s
    BLAS unimportable."""

    def __init__(self, loader):
        self._loader = loader

    def create_module(self, spec):
        return self._loader.create_module(spec)

    def exec_module(self, module) -> None:
        blocked = _BLAS not in sys.modules and "scipy.linalg" not in sys.modules
        if blocked:
            sys.modules[_BLAS] = None  # an import of it raises ModuleNotFoundError
        try:
            self._loader.exec_module(module)
        finally:
            if blocked and _BLAS in sys.modules and sys.modules[_BLAS] is None:
                del sys.modules[_BLAS]

    def __getattr__(self, name):  # get_source, get_filename, ...: the real loader's
        return getattr(self._loader, name)


class _Finder(importlib.abc.MetaPathFinder):
    """Finds ``numba.np.arraymath`` as the path finder does, with :class:`_Loader`; once."""

    def find_spec(self, name, path=None, target=None):
        if name != _ARRAYMATH:
            return None
        _remove()
        spec = importlib.machinery.PathFinder.find_spec(name, path, target)
        if spec is None or spec.loader is None or "scipy.linalg" in sys.modules:
            return spec
        spec.loader = _Loader(spec.loader)
        return spec


def _remove() -> None:
    sys.meta_path[:] = [f for f in sys.meta_path if not isinstance(f, _Finder)]


def install() -> None:
    """Start Numba's target without ``scipy.linalg`` (see the module's notes), unless it has
    started already or SciPy's linear algebra is imported."""
    if _ARRAYMATH in sys.modules or "scipy.linalg" in sys.modules:
        return
    if not any(isinstance(f, _Finder) for f in sys.meta_path):
        sys.meta_path.insert(0, _Finder())
