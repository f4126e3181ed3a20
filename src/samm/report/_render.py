"""Drawing and saving the report's figures, the many design figures in parallel.

Each figure is saved as PNG and SVG (each file written to a temporary name and renamed into
place, readable by all). The design figures — one per kept design, each a few tenths of a
second to draw twice — are shared out between this process and worker processes
(``python -m samm.report._render TASKDIR``, plain subprocesses: nothing of the caller's
``__main__`` is re-run). The tasks are pickled into a temporary folder; each process takes the
next task by creating its claim file exclusively, draws it and leaves a done marker. A task a
worker did not finish (it crashed, hung or could not start) is drawn here, so workers only ever
make the report faster.

Nothing outlives the report: a worker exits when its parent dies (Linux: the kernel signals it,
``PR_SET_PDEATHSIG``; elsewhere it checks its parent before each task), removing the task folder
as it goes, and a task folder whose owner died unnoticed (``samm-report-PID-*`` in the temporary
directory) is removed by the next report.
"""

from __future__ import annotations

import io
import os
import pickle
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from ..io.atomic import atomic_write_bytes

__all__ = ["DesignTask", "TaskRunner", "default_workers", "remove_orphan_taskdirs",
           "save_figure_files"]

_PNG_DPI = 100
_WORKER_TIMEOUT_S = 600.0


def _write_file(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically, readable by all (no fsync: a figure is redrawn)."""
    atomic_write_bytes(path, data, mode=0o644, durable=False)


def save_figure_files(fig, folder: Path, name: str) -> bytes:
    """Save ``fig`` as ``folder/name.png`` and ``folder/name.svg``; return the PNG's bytes."""
    from .figures import freeze_layout

    freeze_layout(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=_PNG_DPI)
    png = buf.getvalue()
    _write_file(folder / f"{name}.png", png)
    buf = io.BytesIO()
    fig.savefig(buf, format="svg")
    _write_file(folder / f"{name}.svg", buf.getvalue())
    return png


@dataclass(frozen=True)
class DesignTask:
    """One design figure to draw: :func:`samm.report.figures.design_figure` arguments."""

    key: str
    name: str
    ev: object
    j: int
    units: object  # samm.workspaces.characteristics.Units
    title: str

    def draw(self, folder: Path) -> None:
        from .figures import design_figure, style

        with style():
            fig = design_figure(self.ev, self.j, units=self.units, title=self.title)
            save_figure_files(fig, folder, self.name)


def default_workers(n_tasks: int) -> int:
    """Worker processes worth starting for ``n_tasks`` design figures on this machine.

    A worker costs about as much to start as three or four figures cost to draw; this process
    draws the other figures meanwhile and then takes design figures too.
    """
    try:
        cpus = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        cpus = os.cpu_count() or 1
    if n_tasks < 4 or cpus < 2:
        return 0
    return max(0, min(cpus - 1, -(-n_tasks // 4), 8))


def _claim(taskdir: Path, i: int) -> bool:
    try:
        fd = os.open(taskdir / f"{i}.claim", os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
    except FileExistsError:
        return False
    os.close(fd)
    return True


def _done(taskdir: Path, i: int) -> bool:
    return (taskdir / f"{i}.done").exists()


def _work(taskdir: Path, tasks: list, folder: Path, *, claim: bool = True,
          parent: int | None = None) -> None:
    """Draw every task not yet claimed (with ``claim=False``: every task not yet done).

    With ``parent`` (a worker's), stop as soon as that process is no longer the parent.
    """
    for i, task in enumerate(tasks):
        if parent is not None and os.getppid() != parent:
            return  # the report was abandoned (its process died)
        if claim and not _claim(taskdir, i):
            continue
        if not claim and _done(taskdir, i):
            continue
        task.draw(folder)
        (taskdir / f"{i}.done").touch()


class TaskRunner:
    """Share design tasks between this process and ``workers`` worker processes.

    :meth:`start` launches the workers, which import and warm up matplotlib while this process
    reads the run and re-maps the designs; :meth:`submit` hands them the tasks; :meth:`finish`
    draws what is left here, waits for the workers, draws whatever they did not finish and
    cleans up. Use it as a context manager (``finish`` on exit, workers stopped on error).
    """

    def __init__(self, folder: Path, workers: int = 0):
        self.folder = Path(folder).resolve()
        self.workers = max(0, int(workers))
        self.tasks: list = []
        self._taskdir: Path | None = None
        self._procs: list = []
        self._submitted = False
        self._finished = False

    def __enter__(self) -> TaskRunner:
        return self.start()

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.finish()
        else:
            self._stop()

    def start(self) -> TaskRunner:
        remove_orphan_taskdirs()
        self._taskdir = Path(tempfile.mkdtemp(prefix=f"{_TASKDIR_PREFIX}{os.getpid()}-"))
        env = dict(os.environ)
        src = str(Path(__file__).resolve().parents[2])  # the folder holding the samm package
        env["PYTHONPATH"] = os.pathsep.join(p for p in (src, env.get("PYTHONPATH")) if p)
        for _ in range(self.workers):
            try:
                self._procs.append(subprocess.Popen(
                    [sys.executable, "-m", "samm.report._render", str(self._taskdir),
                     str(os.getpid())],
                    stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                    stderr=subprocess.DEVNULL, env=env))
            except OSError:  # cannot start processes here: draw everything in this one
                break
        return self

    def submit(self, tasks: list) -> None:
        """Hand the tasks to the workers (once)."""
        assert self._taskdir is not None, "start() first"
        self.tasks = list(tasks)
        data = pickle.dumps((self.tasks, str(self.folder)), protocol=pickle.HIGHEST_PROTOCOL)
        atomic_write_bytes(self._taskdir / "tasks.pkl", data, durable=False)
        self._submitted = True

    def finish(self) -> None:
        taskdir = self._taskdir
        assert taskdir is not None, "start() first"
        if self._finished:
            return
        self._finished = True
        try:
            if not self._submitted:
                self.submit([])
            _work(taskdir, self.tasks, self.folder)
            deadline = time.monotonic() + _WORKER_TIMEOUT_S
            for p in self._procs:
                try:
                    p.wait(timeout=max(deadline - time.monotonic(), 0.1))
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()
            _work(taskdir, self.tasks, self.folder, claim=False)  # what a worker left undone
        finally:
            self._stop()

    def _stop(self) -> None:
        for p in self._procs:
            if p.poll() is None:
                p.kill()
                p.wait()
        self._procs = []
        if self._taskdir is not None:
            shutil.rmtree(self._taskdir, ignore_errors=True)


_TASKDIR_PREFIX = "samm-report-"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's process: alive
        return True
    return True


def remove_orphan_taskdirs(tmp: str | None = None) -> list[Path]:
    """Remove the task folders (``samm-report-PID-*``) of reports whose process is gone.

    Returns the folders removed. Folders of live processes, and names not of that form, are
    left alone.
    """
    removed = []
    root = Path(tmp or tempfile.gettempdir())
    try:
        entries = list(root.glob(f"{_TASKDIR_PREFIX}*-*"))
    except OSError:
        return removed
    for p in entries:
        owner = p.name[len(_TASKDIR_PREFIX):].split("-", 1)[0]
        if not owner.isdigit() or not p.is_dir() or p.is_symlink():
            continue
        try:
            if p.stat().st_uid != os.getuid():
                continue
        except (OSError, AttributeError):
            continue
        if not _alive(int(owner)):
            shutil.rmtree(p, ignore_errors=True)
            removed.append(p)
    return removed


def _die_with_parent(taskdir: Path) -> None:
    """Have the kernel send this worker SIGTERM when its parent dies (Linux), and on SIGTERM
    remove the task folder and exit at once."""
    def on_term(signum, frame):
        shutil.rmtree(taskdir, ignore_errors=True)
        os._exit(0)

    signal.signal(signal.SIGTERM, on_term)
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            pr_set_pdeathsig = 1
            libc.prctl(pr_set_pdeathsig, int(signal.SIGTERM), 0, 0, 0)
        except (OSError, AttributeError):  # no prctl: the getppid checks remain
            pass


def _warm_up() -> None:
    """Import the figure machinery and load the fonts (while the tasks are being prepared)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from .figures import _figure, style

    with style():
        fig = _figure(1, 1, constrained=False)
        fig.add_subplot(projection="3d").set_title("x")
        FigureCanvasAgg(fig).draw()


def _worker_main(argv: list[str]) -> int:
    taskdir = Path(argv[0])
    parent = int(argv[1]) if len(argv) > 1 else os.getppid()
    _die_with_parent(taskdir)
    try:
        if os.getppid() == parent:  # else the parent died before the signal was asked for
            _worker_tasks(taskdir, parent)
    finally:
        if os.getppid() != parent:  # abandoned: nobody else will remove the task folder
            shutil.rmtree(taskdir, ignore_errors=True)
    return 0


def _worker_tasks(taskdir: Path, parent: int) -> None:
    _warm_up()
    deadline = time.monotonic() + _WORKER_TIMEOUT_S
    while not (taskdir / "tasks.pkl").exists():
        if os.getppid() != parent or not taskdir.is_dir() or time.monotonic() > deadline:
            return  # the report was abandoned
        time.sleep(0.005)
    with open(taskdir / "tasks.pkl", "rb") as f:
        tasks, folder = pickle.load(f)
    _work(taskdir, tasks, Path(folder), parent=parent)


if __name__ == "__main__":
    sys.exit(_worker_main(sys.argv[1:]))
