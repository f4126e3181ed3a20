"""Atomic file writes: a reader sees the old file or the new one, never a part of either.

Every file samm writes — a run's parts and manifest, its tables and summary, the report's page
and figures, a saved figure — goes through :func:`atomic_write`: the content is written to a
temporary file ``.NAME.PID.TOKEN.tmp`` in the same directory, flushed and ``fsync``-ed, moved
over the file with :func:`os.replace`, and the directory is ``fsync``-ed. If the writer fails,
the temporary file is removed and the old file is left as it was. The pid in the temporary
name lets the run store remove the leftovers of a killed process (and only those).

Examples
--------
>>> import tempfile, pathlib
>>> folder = pathlib.Path(tempfile.mkdtemp())
>>> atomic_write_bytes(folder / "a.txt", b"hello").read_bytes()
b'hello'
>>> atomic_write(folder / "b.txt", lambda f: f.write(b"by a writer")).read_text()
'by a writer'
"""

from __future__ import annotations

import contextlib
import errno
import os
import re
import secrets
from collections.abc import Callable
from pathlib import Path
from typing import IO

__all__ = ["TEMP_NAME", "atomic_write", "atomic_write_bytes", "fsync_dir", "temp_path"]

TEMP_NAME = re.compile(r"^\..+\.tmp$")
"""What the name of a temporary file of :func:`atomic_write` looks like."""
TEMP_NAME_PID = re.compile(r"^\..+\.(\d+)\.[0-9a-f]+\.tmp$")
"""The same, with the writing process's pid as group 1."""


def fsync_dir(directory: str | os.PathLike[str]) -> None:
    """Make a rename or unlink in ``directory`` durable (no-op where that is impossible)."""
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:  # pragma: no cover - platforms without directory file descriptors
        return
    try:
        os.fsync(fd)
    except OSError:  # pragma: no cover - some file systems refuse fsync on directories
        pass
    finally:
        os.close(fd)


def temp_path(path: str | os.PathLike[str]) -> Path:
    """A fresh temporary name ``.NAME.PID.TOKEN.tmp`` next to ``path``."""
    path = Path(path)
    return path.with_name(f".{path.name}.{os.getpid()}.{secrets.token_hex(4)}.tmp")


def atomic_write(path: str | os.PathLike[str], write: Callable[[IO[bytes]], object], *,
                 exclusive: bool = False, mode: int | None = None, durable: bool = True) -> Path:
    """Write ``path`` through ``write(file)`` into a temporary file, then move it into place.

    Parameters
    ----------
    path : str or os.PathLike
        The file to write; its directory must exist.
    write : callable
        Called once with the temporary file, open for writing bytes; it writes the content
        (``pq.write_table(table, f)``, ``fig.savefig(f, format="png")``, ``f.write(data)``).
    exclusive : bool
        Fail with :class:`FileExistsError` instead of replacing an existing ``path`` (atomic
        "create if absent").
    mode : int, optional
        Permission bits of the new file (``0o644``: readable by all); default the umask's.
    durable : bool
        ``fsync`` the file before the rename and the directory after it (default). Without,
        the write is still atomic for readers but may be lost in a power cut.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    FileExistsError
        With ``exclusive``, when ``path`` exists.
    Exception
        Whatever ``write`` raises; ``path`` is then unchanged and no temporary file is left. An
        :class:`OSError` (a disk full, a read-only directory) names ``path``, not the
        temporary file.
    """
    path = Path(path)
    tmp = temp_path(path)
    try:
        with open(tmp, "xb") as f:
            write(f)
            f.flush()
            if mode is not None:
                os.fchmod(f.fileno(), mode)
            if durable:
                os.fsync(f.fileno())
        if exclusive:
            try:
                os.link(tmp, path)  # atomic "create if absent"
            except FileExistsError:
                raise
            except OSError:  # pragma: no cover - file systems without hard links
                if path.exists():
                    raise FileExistsError(errno.EEXIST, "File exists", str(path)) from None
                os.replace(tmp, path)
            else:
                os.unlink(tmp)
        else:
            os.replace(tmp, path)
    except OSError as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if exc.filename is None or str(exc.filename) == str(tmp):
            # the error names the file the caller asked for, never the temporary one (a disk
            # full in write() names no file at all)
            raise type(exc)(exc.errno, exc.strerror or str(exc), str(path)) from None
        raise
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    if durable:
        fsync_dir(path.parent)
    return path


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes, **options) -> Path:
    """Write ``data`` to ``path`` with :func:`atomic_write` (same options).

    Parameters
    ----------
    path : str or os.PathLike
        The file to write; its directory must exist.
    data : bytes
        The new content.
    **options
        ``exclusive``, ``mode``, ``durable`` of :func:`atomic_write`.

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    payload = bytes(data)
    return atomic_write(path, lambda f: f.write(payload), **options)
