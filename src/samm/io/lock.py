"""A run directory's lock, and the removal of the temporary files its writers leave.

One process writes a run at a time: it holds ``flock`` on ``DIR/.lock``
(:data:`samm.io.layout.LOCK`), which then holds its pid (:func:`acquire_lock`,
:func:`release_lock`). The operating system releases the lock when the process ends, however it
ends. A writer killed mid-write leaves temporary files (``.NAME.PID.TOKEN.tmp``,
:mod:`samm.io.atomic`); :func:`remove_leftovers` removes them.
"""

from __future__ import annotations

import contextlib
import errno
import os
from pathlib import Path

from .atomic import TEMP_NAME as _TMP_RE
from .atomic import TEMP_NAME_PID as _TMP_PID_RE
from .atomic import fsync_dir as _fsync_dir
from .errors import RunDirectoryError
from .layout import LOCK

__all__ = ["acquire_lock", "release_lock", "remove_leftovers"]


def _pid_alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # pragma: no cover - someone else's live process
        return True
    except OSError:  # pragma: no cover
        return True
    return True


def remove_leftovers(directory: Path, *, keep_live: bool) -> list[Path]:
    """Remove temporary files (``.*.tmp``) in ``directory``.

    With ``keep_live``, keep those whose name carries the pid of a live process (a writer may be
    using them); without, keep only this process's own.
    """
    removed = []
    try:
        entries = list(os.scandir(directory))
    except FileNotFoundError:
        return removed
    for entry in entries:
        if not _TMP_RE.match(entry.name) or not entry.is_file(follow_symlinks=False):
            continue
        m = _TMP_PID_RE.match(entry.name)
        pid = int(m.group(1)) if m else None
        if pid is not None and (pid == os.getpid() or (keep_live and _pid_alive(pid))):
            continue
        with contextlib.suppress(FileNotFoundError):
            os.unlink(entry.path)
            removed.append(Path(entry.path))
    if removed:
        _fsync_dir(directory)
    return removed



def acquire_lock(path: Path) -> int:
    """Take the exclusive lock of the run directory ``path`` (``flock`` on ``path/.lock``,
    without waiting) and write this process's pid into the lock file.

    Returns
    -------
    int
        The lock file's descriptor: give it to :func:`release_lock`, then close it.

    Raises
    ------
    RunDirectoryError
        Another process (or another holder in this one) holds the lock.
    """
    import fcntl

    fd = os.open(path / LOCK, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            if exc.errno not in (errno.EAGAIN, errno.EACCES, errno.EWOULDBLOCK):
                raise
            holder = os.pread(fd, 64, 0).decode("ascii", "replace").strip()
            if holder == str(os.getpid()):
                raise RunDirectoryError(path, "is already locked by this process "
                                              f"(pid {holder})") from None
            raise RunDirectoryError(
                path, f"is in use by another samm process (pid {holder or 'unknown'}); "
                      "wait for it to finish or stop it, then --resume") from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode("ascii"), 0)
    except BaseException:
        os.close(fd)
        raise
    return fd


def release_lock(fd: int) -> None:
    """Empty the lock file (no pid: no holder) and release its lock; ``fd`` stays open."""
    import fcntl

    with contextlib.suppress(OSError):
        os.ftruncate(fd, 0)
    fcntl.flock(fd, fcntl.LOCK_UN)
