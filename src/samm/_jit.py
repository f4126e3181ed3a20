"""The one JIT decorator, with the project's defaults.

Kernels are compiled lazily on first call (no eager signatures, nothing compiled at import),
in nopython mode, releasing the GIL, and cached on disk so a second process starts fast.
Set ``SAMM_JIT_CACHE=0`` to turn the on-disk cache off (e.g. on a read-only install).
:func:`uncached` tells, without compiling anything, which kernels a first call would compile
(the command line says so before it starts: "compiling kernels, first run only");
:func:`cold_start_seconds` says how long the first call of a library operation
(:data:`FIRST_CALLS`) would compile for.
:func:`per_kind` makes a kernel that is compiled once per mechanism kind, only for the kinds
a process uses, with the kind a compile-time constant.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import os
import sys
import threading
import time
import types
from pathlib import Path

import numba

from ._numba_start import install as _start_numba_without_scipy_linalg

_start_numba_without_scipy_linalg()

__all__ = ["FIRST_CALLS", "HAPTIC_CALLS", "LAYERED_CALLS", "SPATIAL_CALLS", "PerKind",
           "cache_enabled", "cold_start_seconds", "compile_seconds", "entry_seconds", "jit",
           "per_kind", "uncached"]

_CACHE = os.environ.get("SAMM_JIT_CACHE", "1").strip().lower() not in {"0", "false", "no", "off"}


def _kernel_sources(package: Path) -> list[Path]:
    """The modules whose content the cache stamp covers: those that define kernels, and those
    that hold constants kernels read (marked ``__kernel_constants__ = True``)."""
    out = []
    for path in sorted(package.rglob("*.py")):
        text = path.read_bytes()
        if (path.name == "_jit.py" or b"_jit import jit" in text
                or b"__kernel_constants__ = True" in text):
            out.append(path)
    return out


def _invalidate_stale_caches() -> None:
    """Drop samm's on-disk Numba caches when any samm source file changed.

    Numba checks only the cached function's own file, not the kernels it calls from other
    modules, so an edited callee could be served stale. A stamp of the content of every module
    of :func:`_kernel_sources` (kernels and the constants they read, e.g. the characteristics'
    column indices) guards them all instead; a read-only install is left alone.
    """
    package = Path(__file__).resolve().parent
    digest = hashlib.sha256()
    for path in _kernel_sources(package):
        digest.update(path.relative_to(package).as_posix().encode())
        digest.update(path.read_bytes())
    stamp_text = digest.hexdigest()
    stamp = package / "__pycache__" / "samm-kernels.stamp"
    try:
        if stamp.exists() and stamp.read_text() == stamp_text:
            return
        for pattern in ("__pycache__/*.nbi", "__pycache__/*.nbc"):
            for cache_file in package.rglob(pattern):
                cache_file.unlink(missing_ok=True)
        stamp.parent.mkdir(exist_ok=True)
        tmp = stamp.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(stamp_text)
        os.replace(tmp, stamp)
    except OSError:  # read-only install: Numba then caches elsewhere, keyed by its own rules
        pass


if _CACHE:
    _invalidate_stale_caches()


def jit(fn=None, **options):
    """Decorate ``fn`` as a Numba kernel with samm's defaults.

    Parameters
    ----------
    fn : callable, optional
        The function to compile. When omitted, a decorator is returned.
    **options
        Overrides for ``numba.njit`` (e.g. ``parallel=True``).
    """
    opts = {"cache": _CACHE, "nogil": True, "error_model": "numpy"}
    opts.update(options)
    if fn is None:
        return lambda f: _named(numba.njit(**opts)(_interned(f)))
    return _named(numba.njit(**opts)(_interned(fn)))


def _interned(fn):
    """``fn`` with its code's file name (and that of the code objects within) the very string
    of its module's ``__file__``.

    A kernel whose closure holds another kernel is keyed in Numba's cache by the pickle of
    that kernel's function: its code object, and its module's ``__file__`` among the globals
    cloudpickle keeps. Pickle writes a string met before as a reference to it, by identity.
    Compiled from source, the code's file name *is* the module's ``__file__``; loaded from
    bytecode (``.pyc``) it is an equal string of its own. The pickles, and so the cache keys,
    then differ between the first process after an install or an edit and the processes after
    it, and the holder was compiled twice. One string for both makes the pickle the same
    either way (``tests/test_per_kind.py``).
    """
    code = getattr(fn, "__code__", None)
    if isinstance(code, types.CodeType):
        name = getattr(fn, "__globals__", {}).get("__file__")
        if not (isinstance(name, str) and name == code.co_filename):
            name = sys.intern(code.co_filename)
        new = _same_filename(code, name)
        if new is not code:
            fn.__code__ = new
    return fn


def _same_filename(code: types.CodeType, name: str) -> types.CodeType:
    """``code`` (and the code objects in its constants) with ``co_filename`` the object
    ``name`` (equal to it)."""
    consts = tuple(_same_filename(c, name) if isinstance(c, types.CodeType)
                   and c.co_filename == name else c for c in code.co_consts)
    if code.co_filename is name and all(a is b for a, b in zip(consts, code.co_consts,
                                                                strict=True)):
        return code
    return code.replace(co_filename=name, co_consts=consts)


def _named(dispatcher, kind=None):
    """``dispatcher`` with an identity that is the same in every process: its module and
    qualified name (and, for a :func:`per_kind` kernel, its kind).

    Numba pickles a dispatcher under a random identity of its process (``_uuid``), and its
    on-disk cache keys a closure's compilations by the pickled contents of the closure's
    cells. A kernel whose closure holds another kernel (a per-kind kernel's parallel loop
    calling that kind's one-design kernel) would then get a new key in every process: never
    loaded, compiled anew each time, a new entry added to its cache each time. A fixed
    identity makes the key stable. A closure other than a per-kind kernel's keeps Numba's
    (``per_kind`` names it with its kind); so does a dispatcher already named.
    """
    fn = getattr(dispatcher, "py_func", None)
    if fn is None or (fn.__closure__ is not None and kind is None):
        return dispatcher
    name = f"samm:{fn.__module__}:{fn.__qualname__}" + ("" if kind is None else f":{kind}")
    with contextlib.suppress(AssertionError, AttributeError):  # named, or Numba changed
        dispatcher._set_uuid(name)
    return dispatcher


class PerKind:
    """A kernel specialized per mechanism kind (see :func:`per_kind`).

    ``kernel[kind]`` is the compiled kernel of one kind (made on first use, once per process);
    ``kernel(kind, *args)`` calls it.
    """

    def __init__(self, make):
        self._make = make
        self._kernels: dict = {}
        self._lock = threading.Lock()
        functools.update_wrapper(self, make)

    def __getitem__(self, kind: int):
        kernel = self._kernels.get(kind)
        if kernel is None:
            with self._lock:  # one dispatcher per kind, even from several threads
                kernel = self._kernels.get(kind)
                if kernel is None:
                    kernel = self._kernels[kind] = _named(self._make(kind), kind)
        return kernel

    def __call__(self, kind: int, *args):
        return self[kind](*args)

    def probe(self):
        """A specialization that is never called: it has the kernel's cache index, which holds
        every kind's compilations (one index per function, keyed by the closure's contents)."""
        return self[None]


def per_kind(make) -> PerKind:
    """Decorate ``make(kind)``, which returns a :func:`jit` kernel that is a closure over
    ``kind``, as one kernel per mechanism kind (a :class:`PerKind`).

    Numba reads a closure's integer as a constant, so every ``if kind == ...`` of the
    dispatch (:mod:`samm.mechanisms._dispatch`) inlined into the kernel is pruned before
    typing: a kind's kernel compiles its own mechanism's branches only, and only when a
    process first calls it. Each kind's compilation is cached on disk under its own key (the
    cache index key hashes the closure's contents), so a second process loads it.
    """
    return PerKind(make)


class _CompileClock:
    """Seconds this process spent holding Numba's compiler lock: compiling kernels and
    loading them from the on-disk cache (both happen under the lock, on a kernel's first call
    with new argument types). Nested holds count once; each thread has its own depth."""

    def __init__(self):
        self.seconds = 0.0
        self._local = threading.local()
        self._guard = threading.Lock()

    def on_start(self, _event) -> None:
        depth = getattr(self._local, "depth", 0)
        if depth == 0:
            self._local.t0 = time.perf_counter()
        self._local.depth = depth + 1

    def on_end(self, _event) -> None:
        depth = getattr(self._local, "depth", 0) - 1
        self._local.depth = max(depth, 0)
        if depth == 0:
            elapsed = time.perf_counter() - self._local.t0
            with self._guard:
                self.seconds += elapsed


def _make_clock() -> _CompileClock:
    from numba.core import event

    clock = _CompileClock()

    class _Listener(event.Listener):
        def on_start(self, e):
            clock.on_start(e)

        def on_end(self, e):
            clock.on_end(e)

    event.register("numba:compiler_lock", _Listener())
    return clock


_CLOCK = _make_clock()


def compile_seconds() -> float:
    """Seconds this process has spent so far compiling kernels or loading them from the on-disk
    cache (under Numba's compiler lock). A stage that takes the difference over its run from
    its wall time reports its own work only (the command line's "compile/load" figure gets the
    rest): a kernel's first call in a process costs its compilation (cold) or its cache load
    (warm, tens of milliseconds for a big kernel), whichever stage makes it."""
    return _CLOCK.seconds


def cache_enabled() -> bool:
    """Whether kernels are cached on disk (``SAMM_JIT_CACHE`` is not ``0``)."""
    return _CACHE


def _closure_key(dispatcher) -> tuple[str, str]:
    """The part of Numba's cache index key that tells one closure's compilations from
    another's (numba.core.caching.Cache._index_key: hashes of the bytecode and of the
    closure's contents)."""
    from numba.core.serialize import dumps

    f = dispatcher.py_func
    cells = b"" if f.__closure__ is None else dumps(tuple(c.cell_contents for c in f.__closure__))
    return (hashlib.sha256(f.__code__.co_code).hexdigest(), hashlib.sha256(cells).hexdigest())


def uncached(kernels, kind: int | None = None) -> list:
    """The kernels among ``kernels`` that have nothing in Numba's on-disk cache.

    A first call of such a kernel compiles it (seconds to tens of seconds); a kernel with a
    cached entry for the current source is loaded instead. Only the cache's small index file
    is read (no compilation, no import of the cached code), so this is cheap enough to ask
    before every command. Where the cache is off (``SAMM_JIT_CACHE=0``) or cannot be read, it
    returns ``[]``: it then has nothing to tell.

    A :class:`PerKind` kernel counts as cached when the compilation of mechanism ``kind`` is
    (any kind's when ``kind`` is None).

    Parameters
    ----------
    kernels : iterable of numba dispatchers or PerKind
        Kernels made by :func:`jit` or :func:`per_kind`.
    kind : int, optional
        The mechanism kind (``kernel_id``) a command uses.

    Returns
    -------
    list
        Those with no cached compilation, in the order given.
    """
    if not _CACHE:
        return []
    out = []
    for kernel in kernels:
        try:
            probe = kernel.probe() if isinstance(kernel, PerKind) else kernel
            index = probe._cache._cache_file._load_index()  # {} when absent or stale
            if index and isinstance(kernel, PerKind) and kind is not None:
                key = _closure_key(kernel[kind])
                index = [k for k in index if k[2] == key]
        except Exception:  # Numba's internals changed: say nothing
            return []
        if not index:
            out.append(kernel)
    return out


# The compiled entry points each library operation calls first, as (module, kernel, seconds):
# about how many seconds a cold compile of what each stands for takes on a 2-core machine.
# Measured with benchmarks/bench_coldstart.py --kernels (Numba's compile events, thread CPU
# time of each first call with everything compiled for it) on a shared, loaded machine, and
# scaled by 0.8, the ratio of the idle figures for harris2010 (28 s compiling before
# the sweep, 12 s after it) to this measurement (34.9 s and 15.4 s CPU): harris2010 (3-RPR,
# no layers) 50.3 s CPU = sweep_groups 34.9 + the final stage ~13 + the selection 2.4;
# rrr3-demo (3-RRR, the clearance layer of its [build]) 103.5 s CPU = sweep_layer_chunk 79.1 +
# the final stage ~22 + the selection 2.5. ``seconds`` is one number or, where the mechanism
# matters, a mapping of mechanism type to seconds ("*": any other); see :func:`entry_seconds`.
# The final stage's entry (the phi-range map of a kept design) stands for everything the final
# re-mapping compiles: the map, the labels and characteristics, the mechanism's FK and the
# uniqueness check; the selection's for the Pareto front and the reduced set.
# A name "a|b" stands for kernels the operation calls one of, depending on the study (the sweep's
# shared-legs path or its per-design path): the entry is cold only when none of them is cached.
# The modules are named, not imported: this module is below them all.
FIRST_CALLS: dict[str, tuple[tuple[str, str, int | dict[str, int]], ...]] = {
    "run_study": (("samm.sweep._kernels", "sweep_groups|sweep_chunk", 28),
                  ("samm.maps._kernels", "_phi_range_kernel", 10),
                  ("samm.selection._kernels", "_front_kernel", 2)),
    "evaluate": (("samm.maps._kernels", "_phi_range_kernel", 4),
                 ("samm.workspaces._kernels", "_characterize_kernel", 8)),
    "fixed_phi_map": (("samm.maps._kernels", "_fixed_phi_kernel", 2),),
}
"""``operation -> ((module, kernel names, seconds), ...)``: the kernels a first call of
``samm.runs.run_study``, ``samm.analysis.evaluation.evaluate`` or ``samm.maps.fixed_phi_map``
compiles, and about how long each takes cold (per mechanism type where it differs)."""

LAYERED_CALLS: dict[str, tuple[tuple[str, str, int | dict[str, int]], ...]] = {
    "run_study": (("samm.sweep._kernels", "sweep_layer_groups|sweep_layer_chunk", 63),
                  ("samm.maps._kernels", "_phi_range_layers_kernel", 18),
                  ("samm.selection._kernels", "_front_kernel", 2)),
}
""":data:`FIRST_CALLS` of a study with extra map layers (``workspace.layers``, with the
clearance layer a ``[build]`` table adds): its sweep and final maps compile the layered
kernels, which hold every layer of the mechanism (rrr3-demo's figures)."""

HAPTIC_CALLS: dict[str, tuple[tuple[str, str, int | dict[str, int]], ...]] = {
    "run_study": (("samm.workspaces._haptic_pass", "haptic_sweep", 21),),
}
"""What a study naming a haptic layer (``resolution``, ``force_resolution``, ``inertia``)
compiles besides :data:`FIRST_CALLS` or :data:`LAYERED_CALLS`: the haptic layers' own pass
(:mod:`samm.workspaces.haptic`). Measured as the rest (its compile CPU, fresh cache, loaded
machine, scaled by 0.8): 26.0 s for the 3-RPR and 25.7 s for the serial 2R, 18-23 s for the
others; one figure for all."""


SPATIAL_CALLS: dict[str, tuple[tuple[str, str, int | dict[str, int]], ...]] = {
    "run_study": (("samm.sweep._spatial_kernels", "sweep3d", 25),
                  ("samm.workspaces.spatial._kernels", "_characterize3d_kernel", 8),
                  ("samm.selection._kernels", "_front_kernel", 2)),
    "evaluate": (("samm.mechanisms.delta._kernels", "omega_map", 3),
                 ("samm.workspaces.spatial._kernels", "_characterize3d_kernel", 8)),
}
""":data:`FIRST_CALLS` of a spatial study (the Delta's, issue 35): its 3-D sweep (25 s cold,
measured with a fresh cache on this 2-core machine), the 3-D workspaces of its final maps and
the selection; ``evaluate``: the one-design map and characterization."""


def entry_seconds(seconds: int | dict[str, int], mechanism: str | None = None) -> int:
    """The seconds of one :data:`FIRST_CALLS` entry for ``mechanism`` (a type name; the
    largest figure when None)."""
    if isinstance(seconds, int):
        return seconds
    if mechanism is None:
        return max(seconds.values())
    return seconds.get(mechanism, seconds["*"])


def cold_start_seconds(operation: str, study=None) -> int:
    """About how many seconds a first call of ``operation`` (a key of :data:`FIRST_CALLS`)
    would spend compiling kernels now: the sum over its entries with nothing cached (an
    entry of alternatives counts only when none is cached); 0 when all are cached, or when
    the cache is off (see :func:`uncached`).

    Parameters
    ----------
    operation : str
    study : Study, optional
        The study the operation runs: only its mechanism kind's compilations count as
        cached, its type's figures are summed, a study with extra map layers
        (``study.workspace.layers``) is looked up in :data:`LAYERED_CALLS`, and one with a
        haptic layer adds :data:`HAPTIC_CALLS`. Without it, any
        kind's count and the largest figures of :data:`FIRST_CALLS` are summed.

    Raises
    ------
    KeyError
        For an operation not in :data:`FIRST_CALLS`, naming the known ones.
    """
    import importlib

    try:
        entries = FIRST_CALLS[operation]
    except KeyError:
        raise KeyError(f"unknown operation {operation!r} (known: {', '.join(FIRST_CALLS)})"
                       ) from None
    mechanism = None if study is None else study.mechanism
    layers = () if study is None else tuple(study.workspace.layers)
    if getattr(mechanism, "spatial", False):  # one spatial kind so far: any kind's counts
        entries = SPATIAL_CALLS.get(operation, ())
        mechanism, layers = None, ()
    if layers:
        layer_module = importlib.import_module("samm.maps.layers")
        if layer_module.kernel_layer_names(layers):  # the haptic layers are not the kernels'
            entries = LAYERED_CALLS.get(operation, entries)
        if layer_module.haptic_layer_names(layers):
            entries = (*entries, *HAPTIC_CALLS.get(operation, ()))
    kind = None if mechanism is None else int(mechanism.kernel_id)
    name = None if mechanism is None else str(mechanism.type)
    groups = [[getattr(importlib.import_module(m), n) for n in names.split("|")]
              for m, names, _ in entries]
    flat = [k for group in groups for k in group]
    cold = {id(k) for k in (uncached(flat) if kind is None else uncached(flat, kind))}
    return sum(entry_seconds(s, name) for group, (_, _, s) in zip(groups, entries, strict=True)
               if all(id(k) in cold for k in group))
