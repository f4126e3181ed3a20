"""Drawing and saving the report's figures; the design figures optionally in a process pool.

Each figure is saved as PNG and SVG from one draw (:mod:`samm.report._twin`; each file written
to a temporary name and renamed into place, readable by all). The design figures — one per
kept design, about a quarter of a second each — are drawn in this process, or, with workers,
by the standard library's :class:`concurrent.futures.ProcessPoolExecutor`. On Linux its
workers are ``fork`` copies of this process made once matplotlib is imported and its fonts
loaded here (by the first figure): they start in milliseconds, so one worker pays even on two
CPUs. Elsewhere they are ``spawn`` processes
(nothing of the caller's ``__main__`` is re-run), which cost about as much to start as three or
four figures, and are started only where several CPUs are free and the figures are many. A
forked worker runs no Numba kernel (it only draws), so the caller's Numba thread pool does not
matter to it. While the workers draw from the front of the list (each handed one task at a
time, so that none waits in the pool's queue), this process draws its own figures and then the
tasks no worker has been handed, from the back; it draws its design figures on one
:class:`~samm.plotting.DesignCanvas`, as each worker does. A worker that crashes
breaks the pool; the figures it did not draw are then drawn here, so workers only ever make the
report faster.
"""

from __future__ import annotations

import collections
import io
import os
import sys
import warnings
from dataclasses import dataclass
from pathlib import Path

from ..io.atomic import atomic_write_bytes

__all__ = ["DesignTask", "TaskRunner", "default_workers", "save_figure_files"]

_PNG_DPI = 100
# zlib level 3 rather than 6: a quarter less time to write a figure, a few % larger
_PNG_KWARGS = {"compress_level": 3}


def _write_file(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically, readable by all (no fsync: a figure is redrawn)."""
    atomic_write_bytes(path, data, mode=0o644, durable=False)


def save_figure_files(fig, folder: Path, name: str) -> bytes:
    """Save ``fig`` as ``folder/name.png`` and ``folder/name.svg``, drawn once for both
    (:func:`samm.report._twin.render_png_svg`); return the PNG's bytes."""
    from ._twin import render_png_svg

    try:
        png, svg = render_png_svg(fig, dpi=_PNG_DPI, png_kwargs=_PNG_KWARGS,
                                  svg_metadata={"Date": None})  # the same figure, the same file
    except (AttributeError, TypeError, NotImplementedError):
        # The one-draw renderer leans on matplotlib internals (and draws only the calls it
        # knows): where this matplotlib differs, draw twice, as savefig always does.
        png, svg = _save_twice(fig)
    _write_file(folder / f"{name}.png", png)
    _write_file(folder / f"{name}.svg", svg)
    # The figure's renderers (its pixel buffers, the SVG's text) are held by its texts, and
    # those of a figure or design drawn before by reference cycles: collected now (a young
    # generation: a millisecond), not when the interpreter next counts enough allocations.
    import gc

    gc.collect(1)
    return png


def _save_twice(fig) -> tuple[bytes, bytes]:
    """``fig``'s PNG and SVG from two :meth:`~matplotlib.figure.Figure.savefig` calls."""
    png, svg = io.BytesIO(), io.BytesIO()
    fig.savefig(png, format="png", dpi=_PNG_DPI, pil_kwargs=_PNG_KWARGS)
    fig.savefig(svg, format="svg", dpi=_PNG_DPI, metadata={"Date": None})
    return png.getvalue(), svg.getvalue()


@dataclass(frozen=True)
class DesignTask:
    """One design figure to draw: :func:`samm.plotting.design_figure` arguments."""

    key: str
    name: str
    ev: object
    j: int
    units: object  # samm.workspaces.characteristics.Units
    title: str
    scale: tuple[float, float] | None = None  # one colour scale across the designs
    # a run with the force layer: its force figure's name and the statics' actuator limits
    force_name: str = ""
    force_limit: object = None
    # samm optimize --certify: the pose of the design's counterexample, marked on (a)
    counterexample: dict | None = None

    def draw(self, folder: Path) -> None:
        from ..plotting.design import design_figure
        from ..plotting.force import force_figure
        from .figures import style

        with style():
            fig = design_figure(self.ev, self.j, units=self.units, title=self.title,
                                scale=self.scale, canvas=_canvas(),
                                **({} if self.counterexample is None
                                   else {"counterexample": self.counterexample}))
            save_figure_files(fig, folder, self.name)
            if self.force_name:
                fig = force_figure(self.ev, self.j, self.force_limit, units=self.units,
                                   title=self.title)
                save_figure_files(fig, folder, self.force_name)


_CANVAS: list = []  # this process's DesignCanvas: the design figures draw on it in turn


def _canvas():
    """This process's :class:`~samm.plotting.DesignCanvas` (made at its first use, in
    the report's style; a forked worker that inherits one has its own copy)."""
    if not _CANVAS:
        from ..plotting.design import DesignCanvas

        _CANVAS.append(DesignCanvas())
    return _CANVAS[0]


def _fork_available() -> bool:
    """Whether the pool's workers are forked (Linux, where ``fork`` is a start method)."""
    import multiprocessing

    return sys.platform.startswith("linux") and "fork" in multiprocessing.get_all_start_methods()


def _cpus() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def default_workers(n_tasks: int, *, cpus: int | None = None, fork: bool | None = None) -> int:
    """Worker processes worth starting for ``n_tasks`` design figures on this machine.

    A forked worker (Linux) starts in milliseconds: one per CPU beyond this process's, one for
    every four figures (this process draws the others and takes unstarted tasks back), none
    below four figures. A spawned worker costs about as much to start as three or four figures
    cost to draw, and this process draws the other figures meanwhile: none below 8 figures or
    4 CPUs.

    Parameters
    ----------
    n_tasks : int
        The number of design figures.
    cpus, fork : optional
        The CPUs this process may use and whether workers are forked (default: this machine's).
    """
    cpus = _cpus() if cpus is None else int(cpus)
    fork = _fork_available() if fork is None else bool(fork)
    if fork:
        if n_tasks < 4 or cpus < 2:
            return 0
        return max(0, min(cpus - 1, n_tasks // 4, 8))
    if n_tasks < 8 or cpus < 4:
        return 0
    return max(0, min(cpus - 1, n_tasks // 4, 8))


def _draw(task: DesignTask, folder: str) -> str:
    """Draw one task (in a worker process); return its name."""
    task.draw(Path(folder))
    return task.name


# The tasks of the pool being forked: a forked worker finds them here, as they were when it was
# made, and is sent their indices only (nothing to pickle: the re-mapped designs are large).
_INHERITED: list = []


def _draw_inherited(index: int, folder: str) -> str:
    """Draw task ``index`` of :data:`_INHERITED` (in a forked worker); return its name."""
    return _draw(_INHERITED[index], folder)


def _die_with_parent(parent: int) -> None:
    """End this worker when the report's process dies: the pool's queues do not tell a
    spawned worker (it holds both ends of their pipes), so the kernel is asked to signal it
    (Linux, ``PR_SET_PDEATHSIG``) and a thread checks its parent twice a second."""
    import signal
    import sys
    import threading
    import time

    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, int(signal.SIGKILL), 0, 0, 0)  # 1: PR_SET_PDEATHSIG
        except (OSError, AttributeError):  # no prctl: the thread remains
            pass

    def watch():
        while os.getppid() == parent:
            time.sleep(0.5)
        os._exit(0)

    if os.getppid() != parent:  # the parent died before the signal was asked for
        os._exit(0)
    threading.Thread(target=watch, name="samm-report-parent", daemon=True).start()


def _worker_init(parent: int, warm: bool = True) -> None:
    """A worker's initializer: die with the report, then (a spawned worker) warm up the figure
    machinery; a forked one has it from the report's process."""
    _die_with_parent(parent)
    if warm:
        _warm_up()


def _warm_up() -> None:
    """Import the figure machinery and load the fonts."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from .figures import _figure, style

    with style():
        fig = _figure(1, 1, constrained=False)
        fig.add_subplot(projection="3d").set_title("x")
        FigureCanvasAgg(fig).draw()


def _prepare_fork(warm: bool = True) -> bool:
    """What a forked worker should find ready: matplotlib, its back ends and the 3-D axes
    imported, the fonts loaded and a first figure drawn (``warm``; the caller, which needs all
    of it too, may have drawn a figure of its own instead), and the objects made so far frozen
    out of the garbage collector's reach (unless the caller froze them), so that a worker's
    collections do not copy every inherited page. Returns whether it froze them."""
    import gc

    if warm:
        _warm_up()
    else:
        import mpl_toolkits.mplot3d  # noqa: F401
    if gc.get_freeze_count():
        return False
    gc.freeze()
    return True


class TaskRunner:
    """Draw design tasks here or in a :class:`~concurrent.futures.ProcessPoolExecutor`.

    :meth:`start` starts the pool (spawned workers import matplotlib while this process reads
    the run and re-maps the designs; forked ones are made at :meth:`submit`, from this process
    with matplotlib loaded); :meth:`submit` hands each worker its first task, and a thread of
    this process hands a worker the next task from the front of the list as soon as it is done
    with one, so that no task waits in the pool's queue; :meth:`finish` draws here the tasks
    no worker has been handed, from the last, waits for the others and draws here whatever a
    worker did not (all of them without workers). Use it as a context manager (``finish`` on
    exit, the pool cancelled on error).
    """

    def __init__(self, folder: Path, workers: int = 0):
        import threading

        self.folder = Path(folder).resolve()
        self.workers = max(0, int(workers))
        self.tasks: list = []
        self._pool = None
        self._pending: collections.deque = collections.deque()  # task indices no one has
        self._lock = threading.Lock()
        self._in_flight: dict = {}  # future -> task index
        self._drawn_there: set[int] = set()  # drawn by a worker
        self._drawn_here: set[int] = set()
        self._feeder = None
        self._stopping = False
        self._finished = False
        self._fork = False

    def __enter__(self) -> TaskRunner:
        return self.start()

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.finish()
        else:
            self._stop()

    def start(self) -> TaskRunner:
        if self.workers:
            import multiprocessing
            from concurrent.futures import ProcessPoolExecutor

            self._fork = _fork_available()
            ctx = multiprocessing.get_context("fork" if self._fork else "spawn")
            try:
                self._pool = ProcessPoolExecutor(
                    self.workers, mp_context=ctx, initializer=_worker_init,
                    initargs=(os.getpid(), not self._fork))
            except OSError:  # cannot start processes here: draw everything in this one
                self._pool = None
        return self

    def _send(self, i: int):
        """Hand task ``i`` to the pool (the lock held); its future."""
        if self._fork:  # the worker has the tasks (_INHERITED, as they were at the fork)
            f = self._pool.submit(_draw_inherited, i, str(self.folder))
        else:
            f = self._pool.submit(_draw, self.tasks[i], str(self.folder))
        self._in_flight[f] = i
        return f

    def submit(self, tasks: list, *, warm: bool = True) -> None:
        """Hand the tasks to the pool (once); without one they wait for :meth:`finish`.

        ``warm=False``: this process has drawn a figure already (the fonts are loaded), so a
        forked worker needs no warm-up figure drawn first.
        """
        self.tasks = list(tasks)
        self._pending = collections.deque(range(len(self.tasks)))
        if self._pool is None or not self.tasks:
            return
        froze = _prepare_fork(warm) if self._fork else False
        first = []
        try:
            with warnings.catch_warnings():
                # Python >= 3.12 warns of fork() in a process with threads (the caller's
                # Numba pool): a forked worker only draws, it never runs a kernel
                warnings.filterwarnings("ignore", "This process .* is multi-threaded",
                                        DeprecationWarning)
                if self._fork:
                    _INHERITED[:] = self.tasks
                with self._lock:  # the workers are forked at the first task handed over
                    while len(first) < self.workers and self._pending:
                        first.append(self._send(self._pending[0]))
                        self._pending.popleft()
        except (RuntimeError, OSError):  # the pool broke before it started: draw here
            pass
        finally:
            if self._fork:
                if froze:
                    import gc

                    gc.unfreeze()
                _INHERITED.clear()  # the workers have their copies
        if first:
            import threading

            self._feeder = threading.Thread(target=self._feed, args=(set(first),),
                                            name="samm-report-feeder", daemon=True)
            self._feeder.start()

    def _feed(self, in_flight: set) -> None:
        """Hand a worker the next task (from the front) each time one is done."""
        from concurrent.futures import FIRST_COMPLETED, wait
        from concurrent.futures.process import BrokenProcessPool

        while in_flight:
            done, in_flight = wait(in_flight, return_when=FIRST_COMPLETED)
            broken = False
            for f in done:
                exc = f.exception() if not f.cancelled() else None
                if f.cancelled() or exc is not None:
                    broken = broken or isinstance(exc, BrokenProcessPool) or f.cancelled()
                else:  # a task that failed there is drawn here (finish)
                    self._drawn_there.add(self._in_flight[f])
            if broken:
                return  # the pool is gone: finish draws what is left here
            with self._lock:
                while not self._stopping and len(in_flight) < self.workers and self._pending:
                    try:
                        f = self._send(self._pending[0])
                    except (RuntimeError, OSError):
                        return
                    self._pending.popleft()
                    in_flight.add(f)

    def finish(self) -> None:
        if self._finished:
            return
        self._finished = True
        try:
            while True:
                with self._lock:  # the tasks no worker has: here, from the last
                    if not self._pending:
                        break
                    i = self._pending.pop() if self._feeder is not None else \
                        self._pending.popleft()
                self.tasks[i].draw(self.folder)
                self._drawn_here.add(i)
            if self._feeder is not None:
                self._feeder.join()
            for i, t in enumerate(self.tasks):
                # a worker that died (a broken pool) or failed: its figure is drawn here
                if i not in self._drawn_there and i not in self._drawn_here:
                    t.draw(self.folder)
        finally:
            self._stop()

    def _stop(self) -> None:
        with self._lock:
            self._stopping = True
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None
        if self._feeder is not None:
            self._feeder.join()
