"""The run directory: Parquet parts, manifest, resume and lock.

A sweep evaluates designs chunk by chunk (chunk ``i`` is the contiguous range of design ids
:meth:`RunStore.chunk_range` gives) and streams the rows of each finished chunk to a *run
directory* ``DIR``:

``DIR/manifest.json``
    ``{"format": "samm-run/1", "study": {...}, "study_hash": "<sha256 hex>", "n_designs": int,
    "chunk_size": int, "n_chunks": int, "columns": [names], "finished": [sorted chunk indices],
    "created": iso time, "updated": iso time, "parts": {"<chunk index>": {"sha256": "<hex>",
    "bytes": int, "rows": int, "design_ids": [first, last] or null}}}``. It is the only record
    of what is finished: a part file that the manifest does not list is ignored and written
    again. ``study_hash`` must be the hash of ``study`` (an edited study is refused).
    ``parts`` records each finished part's checksum (SHA-256 of the file), size, row count and
    design-id range; a manifest of an older samm without it is still read (its parts are then
    checked by their design ids alone).
``DIR/parts/chunk-000123.parquet``
    One Parquet file per finished chunk (possibly with zero rows, always with every column).
``DIR/candidates.parquet``
    Written by :meth:`RunStore.finalize`: all parts, concatenated in chunk order.
``DIR/.lock``
    Held (``flock``) by the process that writes the run; it holds that process's pid.

Parts are verified: :meth:`RunStore.open` (a resume) checks every finished part against the
manifest (its checksum; for a manifest without checksums, its design ids against the chunk's
range) and treats a damaged, truncated or swapped part as not finished, so the resumed sweep
computes that chunk again (:attr:`RunStore.redone` names them); :meth:`RunStore.finalize`
checks them again and refuses, with a :class:`RunDirectoryError` naming the part, to build a
candidate table from a part that does not match (resume the run to redo it).

Every file is written atomically (:func:`samm.io.atomic.atomic_write`): to a temporary file
``.NAME.PID.TOKEN.tmp`` in the same directory, flushed and ``fsync``-ed, moved into place with
:func:`os.replace`, then the directory is ``fsync``-ed. A part is in place before the manifest
lists it, so a process killed at any moment leaves a run that :meth:`RunStore.open` resumes.
Leftover temporary files are removed. JSON is strict (:mod:`samm.io.jsonio`: NaN as ``null``).
A finished run is read with :class:`samm.io.run.FinishedRun`.

pyarrow (``pip install samm[io]``) is imported only when a Parquet file is read or written.

Examples
--------
>>> study_hash({"name": "demo", "design": {"n": 3}})[:16]
'a8bcf5cc00882dc1'
"""

from __future__ import annotations

import contextlib
import errno
import hashlib
import json
import os
import threading
from collections.abc import Iterator, Mapping
from datetime import UTC, datetime
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any

import numpy as np

from ..errors import SammError
from .atomic import TEMP_NAME as _TMP_RE
from .atomic import TEMP_NAME_PID as _TMP_PID_RE
from .atomic import atomic_write as _atomic_write
from .atomic import atomic_write_bytes
from .atomic import fsync_dir as _fsync_dir
from .jsonio import atomic_write_json, jsonable
from .layout import CANDIDATES, LOCK, MANIFEST, PARTS, part_name

if TYPE_CHECKING:  # pragma: no cover
    import pyarrow

__all__ = [
    "FORMAT",
    "FORMAT_VERSION",
    "RunDirectoryError",
    "RunStore",
    "atomic_write_bytes",
    "atomic_write_json",
    "format_version",
    "read_manifest",
    "study_hash",
]

FORMAT_VERSION = 1
"""The version of the run directory's format this samm writes and reads."""
FORMAT = f"samm-run/{FORMAT_VERSION}"
"""The manifest's ``format``: ``samm-run/`` and :data:`FORMAT_VERSION`."""
_MANIFEST = MANIFEST
_PARTS = PARTS
_CANDIDATES = CANDIDATES
_LOCK = LOCK
_MANIFEST_KEYS = ("format", "study", "study_hash", "n_designs", "chunk_size", "n_chunks",
                  "columns", "finished", "created", "updated")
_PART_KEYS = ("sha256", "bytes", "rows", "design_ids")  # of each entry of the optional "parts"


class RunDirectoryError(SammError):
    """A run directory cannot be created, opened, locked or finished as asked.

    The message names the directory and the problem, and can be shown to a user as it is.

    Parameters
    ----------
    path : str or os.PathLike
        The run directory.
    reason : str
        What is wrong, phrased to follow the directory's name.
    """

    def __init__(self, path: str | os.PathLike[str], reason: str):
        self.path = Path(path)
        self.reason = reason
        super().__init__(f"{self.path}: {reason}")


def study_hash(study: Mapping[str, Any]) -> str:
    """Return the SHA-256 hex digest of the canonical JSON of ``study``.

    The canonical JSON is ``json.dumps(study, sort_keys=True, separators=(",", ":"))``, so the
    order of keys does not matter, and a tuple hashes as the list with the same items.

    Parameters
    ----------
    study : mapping
        The resolved study, as plain JSON-compatible data.

    Returns
    -------
    str
        64 lowercase hexadecimal digits.

    Examples
    --------
    >>> study_hash({"a": 1, "b": [1, 2]}) == study_hash({"b": (1, 2), "a": 1})
    True
    """
    text = json.dumps(study, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def format_version(value: object) -> int | None:
    """The version number of a manifest's ``format`` (``"samm-run/1"`` -> 1), or None if it
    is not a samm run's format.

    Examples
    --------
    >>> format_version("samm-run/2"), format_version("other/1"), format_version(None)
    (2, None, None)
    """
    prefix = "samm-run/"
    if not isinstance(value, str) or not value.startswith(prefix):
        return None
    number = value[len(prefix):]
    return int(number) if number.isdigit() and number.isascii() else None


def read_manifest(path: str | os.PathLike[str]) -> dict[str, Any]:
    """The checked manifest of the run directory ``path`` (finished or not).

    Raises
    ------
    RunDirectoryError
        ``path`` holds no manifest, or one that does not read, is not strict JSON, is another
        samm's format (the message names both versions), lacks a key or holds a bad value, or
        whose study does not match its hash.
    """
    from .jsonio import loads

    path = Path(path)
    try:
        manifest = loads((path / _MANIFEST).read_bytes())
    except FileNotFoundError:
        raise RunDirectoryError(path, f"holds no samm run (no {_MANIFEST})") from None
    except OSError as exc:
        raise RunDirectoryError(path, f"{_MANIFEST} does not read: {exc}") from None
    except ValueError as exc:  # JSONDecodeError, bad UTF-8, NaN
        raise RunDirectoryError(path, f"{_MANIFEST} is not valid JSON ({exc})") from None
    RunStore._check_manifest(path, manifest)
    if study_hash(manifest["study"]) != manifest["study_hash"]:
        raise RunDirectoryError(path, f"{_MANIFEST}: its study does not match its study_hash")
    return manifest


# --------------------------------------------------------------------------------------------------
# Helpers
# --------------------------------------------------------------------------------------------------


def _arrow():
    """Import pyarrow and pyarrow.parquet, or say how to install them."""
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError as exc:  # pragma: no cover - pyarrow is installed for the tests
        raise SammError("run directories need pyarrow; install it with "
                        "'pip install samm[io]'") from exc
    return pa, pq


def _compression() -> str:
    import pyarrow as pa

    return "zstd" if pa.Codec.is_available("zstd") else "snappy"


def _now() -> str:
    return datetime.now(UTC).isoformat(timespec="seconds")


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


def _remove_leftovers(directory: Path, *, keep_live: bool) -> list[Path]:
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


def _canonical(value: Any) -> str:
    return json.dumps(jsonable(value), sort_keys=True, separators=(",", ":"))


def _differing_keys(old: Mapping[str, Any], new: Mapping[str, Any]) -> list[str]:
    keys = list(old) + [k for k in new if k not in old]
    return [str(k) for k in keys
            if k not in old or k not in new or _canonical(old[k]) != _canonical(new[k])]


def _is_index(value: object) -> bool:
    return isinstance(value, int | np.integer) and not isinstance(value, bool | np.bool_)


# --------------------------------------------------------------------------------------------------
# The run directory
# --------------------------------------------------------------------------------------------------


class RunStore:
    """A run directory: the candidate rows of a study's sweep, chunk by chunk.

    Make one with :meth:`create` (a new run) or :meth:`open` (resume an existing one), never
    directly. Hold :meth:`lock` while writing. Methods of one RunStore may be called from several
    threads; only one process should write a run at a time (which :meth:`lock` ensures).

    Attributes
    ----------
    path : pathlib.Path
        The run directory.
    study : dict
        The resolved study, as stored in the manifest.
    study_hash : str
        :func:`study_hash` of the study.
    n_designs, chunk_size, n_chunks : int
        Number of designs, designs per chunk (the last chunk may hold fewer) and chunks.
    columns : tuple of str
        Column names every chunk's table has, in order.

    Examples
    --------
    A sweep's loop, written to resume where a killed run stopped::

        try:
            store = RunStore.create(out, study=study, n_designs=n, chunk_size=256,
                                    columns=names)
        except RunDirectoryError:
            store = RunStore.open(out, study=study)        # --resume
        with store.lock():
            for i in store.pending():
                store.write_chunk(i, evaluate_designs(*store.chunk_range(i)))
            store.finalize()
    """

    def __init__(self, path: Path, manifest: dict[str, Any], *, _token: object = None):
        if _token is not _PRIVATE:
            raise TypeError("use RunStore.create(...) or RunStore.open(...)")
        self.path = path
        self._manifest = manifest
        self._mutex = threading.RLock()
        self._lock_fd: int | None = None
        self._adopt: dict[str, Any] | None = None  # a study to record on taking the lock
        self.redone: tuple[int, ...] = ()

    # ---------------------------------------------------------------------------- construction

    @classmethod
    def create(cls, path: str | os.PathLike[str], *, study: Mapping[str, Any], n_designs: int,
               chunk_size: int, columns: list[str]) -> RunStore:
        """Start a new run in ``path``.

        Parameters
        ----------
        path : str or os.PathLike
            The run directory. It must not exist (it is created, with its parents) or be empty;
            a ``.lock`` file and leftover temporary files do not count.
        study : mapping
            The resolved study (JSON-compatible data); stored in the manifest and hashed.
        n_designs : int
            Number of designs of the sweep, ≥ 0.
        chunk_size : int
            Designs per chunk, ≥ 1.
        columns : list of str
            Names of the candidate table's columns, in order; each chunk must have exactly these.

        Returns
        -------
        RunStore

        Raises
        ------
        RunDirectoryError
            ``path`` is a file, is not empty, or already holds a run.
        ValueError
            ``n_designs``, ``chunk_size`` or ``columns`` is invalid.
        TypeError
            ``study`` is not JSON-compatible.
        """
        if not _is_index(n_designs) or n_designs < 0:
            raise ValueError(f"n_designs = {n_designs!r}: must be an integer ≥ 0")
        if not _is_index(chunk_size) or chunk_size < 1:
            raise ValueError(f"chunk_size = {chunk_size!r}: must be an integer ≥ 1")
        cols = list(columns)
        if not cols or not all(isinstance(c, str) and c for c in cols):
            raise ValueError(f"columns = {columns!r}: must be a non-empty list of non-empty "
                             "strings")
        if len(set(cols)) != len(cols):
            dup = sorted({c for c in cols if cols.count(c) > 1})
            raise ValueError(f"columns = {columns!r}: repeated name(s) {', '.join(dup)}")
        if not isinstance(study, Mapping):
            raise TypeError(f"study must be a dict, got {type(study).__name__}")
        study = dict(study)
        digest = study_hash(study)

        path = Path(path)
        if path.exists() and not path.is_dir():
            raise RunDirectoryError(path, "is a file, not a directory; choose another --out")
        if (path / _MANIFEST).exists():
            raise RunDirectoryError(path, "holds a run already; use --resume or another --out")
        if path.is_dir():
            other = sorted(e.name for e in os.scandir(path)
                           if e.name != _LOCK and not _TMP_RE.match(e.name))
            if other:
                shown = ", ".join(other[:5]) + (", …" if len(other) > 5 else "")
                raise RunDirectoryError(path, f"is not empty ({shown}) and holds no samm run; "
                                              "choose another --out")
        path.mkdir(parents=True, exist_ok=True)
        _remove_leftovers(path, keep_live=True)

        n = int(n_designs)
        size = int(chunk_size)
        now = _now()
        manifest = {
            "format": FORMAT,
            "study": jsonable(study),
            "study_hash": digest,
            "n_designs": n,
            "chunk_size": size,
            "n_chunks": -(-n // size),
            "columns": cols,
            "finished": [],
            "created": now,
            "updated": now,
            "parts": {},
        }
        text = json.dumps(manifest, indent=2, sort_keys=False, allow_nan=False) + "\n"
        try:
            # The manifest is the one durable step: a kill before it leaves an "empty" directory.
            _atomic_write(path / _MANIFEST, lambda f: f.write(text.encode("utf-8")),
                          exclusive=True)
        except FileExistsError:
            raise RunDirectoryError(path, "holds a run already; use --resume or another "
                                          "--out") from None
        (path / _PARTS).mkdir(exist_ok=True)
        _fsync_dir(path)
        return cls(path, manifest, _token=_PRIVATE)

    @classmethod
    def open(cls, path: str | os.PathLike[str], *, study: Mapping[str, Any],
             may_differ_in: tuple[str, ...] = ()) -> RunStore:
        """Open an existing run in ``path`` to resume it (or read it).

        Leftover temporary files of dead processes are removed. Every finished part is
        verified against the manifest (see the module docstring); those that fail are treated
        as not finished (listed in :attr:`redone`), so that resuming writes them again.

        Parameters
        ----------
        path : str or os.PathLike
            The run directory.
        study : mapping
            The resolved study; it must be the one the run was created with (same
            :func:`study_hash`), except for the top-level keys in ``may_differ_in``.
        may_differ_in : tuple of str, optional
            Top-level keys of the study that do not change the sweep's rows (the
            ``selection``): a study that differs from the run's in those alone is accepted,
            and recorded in the manifest (with its hash) when :meth:`lock` is taken.

        Returns
        -------
        RunStore

        Raises
        ------
        RunDirectoryError
            ``path`` does not exist, holds no run, has an unreadable or inconsistent manifest,
            lacks the part of a finished chunk, or holds a different study.
        """
        path = Path(path)
        if not path.is_dir():
            what = "is not a directory" if path.exists() else "does not exist"
            raise RunDirectoryError(path, f"{what}; there is no run to resume")
        mpath = path / _MANIFEST
        try:
            raw = mpath.read_bytes()
        except FileNotFoundError:
            raise RunDirectoryError(path, f"holds no samm run (no {_MANIFEST}); start a new "
                                          "run instead of resuming") from None
        try:
            manifest = json.loads(raw)
        except (UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise RunDirectoryError(path, f"{_MANIFEST} is not valid JSON ({exc})") from None
        cls._check_manifest(path, manifest)

        if not isinstance(study, Mapping):
            raise TypeError(f"study must be a dict, got {type(study).__name__}")
        if study_hash(manifest["study"]) != manifest["study_hash"]:
            raise RunDirectoryError(path, f"{_MANIFEST}'s study does not match its study_hash "
                                          "(the manifest was edited or damaged); start a new "
                                          "run")
        adopt = None
        study = dict(study)
        if study_hash(study) != manifest["study_hash"]:
            keys = _differing_keys(manifest["study"], study)
            if not keys or not set(keys) <= set(may_differ_in):
                detail = f" (differs in: {', '.join(keys)})" if keys else ""
                raise RunDirectoryError(path, f"holds a different study{detail}; resume with "
                                              "the study it was created with, or use another "
                                              "--out")
            adopt = study

        _remove_leftovers(path, keep_live=True)
        _remove_leftovers(path / _PARTS, keep_live=True)
        store = cls(path, manifest, _token=_PRIVATE)
        store._adopt = adopt
        missing = [i for i in manifest["finished"] if not store.part_path(i).is_file()]
        if missing:
            raise RunDirectoryError(path, f"the manifest lists {len(missing)} finished chunk(s) "
                                          f"without a part file (first: chunk {missing[0]}); "
                                          "the run is damaged, start a new one")
        bad = [i for i in manifest["finished"] if store._part_problem(i) is not None]
        if bad:
            store._manifest = {**manifest,
                               "finished": [i for i in manifest["finished"] if i not in bad]}
            store.redone = tuple(bad)
        return store

    # ---------------------------------------------------------------------------- verification

    def _part_problem(self, i: int, data: bytes | None = None) -> str | None:
        """What is wrong with chunk ``i``'s part file (None: it is the part the manifest
        recorded). ``data``: the file's bytes, if already read."""
        path = self.part_path(i)
        if data is None:
            try:
                data = path.read_bytes()
            except OSError as exc:
                return f"cannot be read ({exc.strerror or exc})"
        entry = self._manifest.get("parts", {}).get(str(i))
        if entry is not None:
            if (hashlib.sha256(data).hexdigest() != entry["sha256"]
                    or len(data) != entry["bytes"]):
                return "does not match its checksum in manifest.json (damaged or replaced)"
            return None
        # No checksum (a manifest of an older samm): check the design ids against the chunk's
        # range, which a part copied over another fails.
        pa, pq = _arrow()
        try:
            table = pq.read_table(pa.BufferReader(data))
        except (pa.ArrowException, OSError, ValueError) as exc:
            return f"is not a readable Parquet file ({exc})"
        return self._ids_problem(i, table)

    def _ids_problem(self, i: int, table: Any) -> str | None:
        """What is wrong with the design ids (and columns) of chunk ``i``'s table, or None."""
        if list(table.column_names) != list(self.columns):
            return "does not have the run's columns"
        if "design_id" not in self.columns or table.num_rows == 0:
            return None
        try:
            self._check_design_ids(i, table.column("design_id"))
        except ValueError as exc:
            return f"holds the wrong designs ({str(exc).removeprefix(f'chunk {i}: ')})"
        return None

    def _part_error(self, i: int, problem: str) -> RunDirectoryError:
        return RunDirectoryError(self.path, f"part {self.part_path(i).relative_to(self.path)} of "
                                            f"chunk {i} {problem}; resume the run (--resume) "
                                            "to compute that chunk again")

    @staticmethod
    def _check_manifest(path: Path, m: Any) -> None:
        def bad(reason: str) -> RunDirectoryError:
            return RunDirectoryError(path, f"{_MANIFEST} {reason}")

        if not isinstance(m, dict):
            raise bad("is not a JSON object")
        version = format_version(m.get("format"))
        if version is None:
            raise bad(f"has format {m.get('format')!r}, not a samm run's; this samm reads"
                      f" {FORMAT!r}")
        if version != FORMAT_VERSION:
            newer = ("was written by a newer samm; upgrade samm to read it"
                     if version > FORMAT_VERSION else "was written by an older samm")
            raise bad(f"has format {m.get('format')!r} ({newer}); this samm reads {FORMAT!r}")
        absent = [k for k in _MANIFEST_KEYS if k not in m]
        if absent:
            raise bad(f"lacks {', '.join(absent)}")
        n, size, n_chunks = m["n_designs"], m["chunk_size"], m["n_chunks"]
        if not (_is_index(n) and _is_index(size) and _is_index(n_chunks)) or n < 0 or size < 1:
            raise bad("has invalid n_designs / chunk_size / n_chunks")
        if n_chunks != -(-n // size):
            raise bad(f"has n_chunks = {n_chunks}, but {n} designs in chunks of {size} make "
                      f"{-(-n // size)}")
        if not isinstance(m["study"], dict) or not isinstance(m["study_hash"], str):
            raise bad("has an invalid study or study_hash")
        cols = m["columns"]
        if not isinstance(cols, list) or not cols or not all(isinstance(c, str) for c in cols):
            raise bad("has invalid columns")
        fin = m["finished"]
        if (not isinstance(fin, list) or not all(_is_index(i) and 0 <= i < n_chunks for i in fin)
                or fin != sorted(set(fin))):
            raise bad("has an invalid list of finished chunks")
        parts = m.get("parts", {})  # absent in the manifests of an older samm
        if not isinstance(parts, dict) or not all(
                isinstance(e, dict) and set(e) == set(_PART_KEYS)
                and isinstance(e["sha256"], str) and _is_index(e["bytes"])
                and _is_index(e["rows"]) for e in parts.values()):
            raise bad("has an invalid table of parts")

    # ---------------------------------------------------------------------------- properties

    @property
    def manifest(self) -> dict[str, Any]:
        """A copy of the manifest as last written."""
        with self._mutex:
            return json.loads(json.dumps(self._manifest))

    @property
    def study(self) -> dict[str, Any]:
        return self.manifest["study"]

    @property
    def study_hash(self) -> str:
        return self._manifest["study_hash"]

    @property
    def n_designs(self) -> int:
        return self._manifest["n_designs"]

    @property
    def chunk_size(self) -> int:
        return self._manifest["chunk_size"]

    @property
    def n_chunks(self) -> int:
        return self._manifest["n_chunks"]

    @property
    def columns(self) -> tuple[str, ...]:
        return tuple(self._manifest["columns"])

    @property
    def finished(self) -> frozenset[int]:
        """Indices of the chunks whose part is written and recorded."""
        with self._mutex:
            return frozenset(self._manifest["finished"])

    @property
    def candidates_path(self) -> Path:
        """Where :meth:`finalize` writes the candidate table."""
        return self.path / _CANDIDATES

    def pending(self) -> list[int]:
        """Return the indices of the chunks not finished yet, ascending."""
        done = self.finished
        return [i for i in range(self.n_chunks) if i not in done]

    def _check_index(self, i: object) -> int:
        if not _is_index(i) or not 0 <= i < self.n_chunks:
            raise ValueError(f"chunk index {i!r}: must be an integer in [0, {self.n_chunks}) "
                             f"for the run in {self.path}")
        return int(i)

    def chunk_range(self, i: int) -> tuple[int, int]:
        """Return ``(start, stop)``: chunk ``i`` holds the design ids ``start <= id < stop``.

        Raises
        ------
        ValueError
            ``i`` is not a chunk index of this run.
        """
        i = self._check_index(i)
        start = i * self.chunk_size
        return start, min(start + self.chunk_size, self.n_designs)

    def part_path(self, i: int) -> Path:
        """Return the path of chunk ``i``'s Parquet part (which may not exist yet)."""
        return self.path / _PARTS / part_name(self._check_index(i))

    def __repr__(self) -> str:
        return (f"RunStore({str(self.path)!r}, {len(self.finished)}/{self.n_chunks} chunks "
                "finished)")

    # ---------------------------------------------------------------------------- lock

    @contextlib.contextmanager
    def lock(self) -> Iterator[RunStore]:
        """Hold the run's exclusive lock (``flock`` on ``DIR/.lock``) for the ``with`` block.

        The lock file then holds this process's pid. The operating system releases the lock when
        the process ends, however it ends, so a killed run can be resumed at once. On taking the
        lock, all leftover temporary files of other processes are removed.

        Yields
        ------
        RunStore
            This store.

        Raises
        ------
        RunDirectoryError
            Another process (or another ``lock()`` in this one) holds the lock.
        """
        import fcntl

        lock_path = self.path / _LOCK
        fd = os.open(lock_path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as exc:
                if exc.errno not in (errno.EAGAIN, errno.EACCES, errno.EWOULDBLOCK):
                    raise
                holder = os.pread(fd, 64, 0).decode("ascii", "replace").strip()
                if holder == str(os.getpid()):
                    raise RunDirectoryError(self.path, "is already locked by this process "
                                                       f"(pid {holder})") from None
                raise RunDirectoryError(
                    self.path, f"is in use by another samm process (pid {holder or 'unknown'}); "
                               "wait for it to finish or stop it, then --resume") from None
            os.ftruncate(fd, 0)
            os.pwrite(fd, f"{os.getpid()}\n".encode("ascii"), 0)
            self._lock_fd = fd
            _remove_leftovers(self.path, keep_live=False)
            _remove_leftovers(self.path / _PARTS, keep_live=False)
            if self._adopt is not None:  # a study that differs only in may_differ_in keys
                with self._mutex:
                    manifest = {**self._manifest, "study": jsonable(self._adopt),
                                "study_hash": study_hash(self._adopt), "updated": _now()}
                    atomic_write_json(self.path / _MANIFEST, manifest)
                    self._manifest = manifest
                    self._adopt = None
            try:
                yield self
            finally:
                self._lock_fd = None
                with contextlib.suppress(OSError):
                    os.ftruncate(fd, 0)
                fcntl.flock(fd, fcntl.LOCK_UN)
        finally:
            os.close(fd)

    # ---------------------------------------------------------------------------- writing

    def _to_table(self, i: int, data: Any) -> pyarrow.Table:
        pa, _ = _arrow()
        expected = list(self.columns)
        if isinstance(data, pa.Table):
            names = list(data.column_names)
        elif isinstance(data, Mapping):
            names = list(data)
        else:
            raise TypeError(f"chunk {i}: table must be a dict of 1-D arrays or a pyarrow.Table, "
                            f"got {type(data).__name__}")
        if names != expected:
            extra = [c for c in names if c not in expected]
            lacking = [c for c in expected if c not in names]
            detail = []
            if lacking:
                detail.append(f"missing {', '.join(lacking)}")
            if extra:
                detail.append(f"unexpected {', '.join(map(str, extra))}")
            if not detail:
                detail.append("wrong order")
            raise ValueError(f"chunk {i}: columns {names} do not match the run's columns "
                             f"{expected} ({'; '.join(detail)}) in {self.path}")
        if isinstance(data, Mapping):
            arrays = {}
            for name in expected:
                a = np.asarray(data[name])
                if a.ndim != 1:
                    raise ValueError(f"chunk {i}: column {name!r} has shape {a.shape}; each "
                                     "column must be 1-D")
                arrays[name] = a
            lengths = {name: len(a) for name, a in arrays.items()}
            if len(set(lengths.values())) > 1:
                raise ValueError(f"chunk {i}: columns have different lengths {lengths}")
            table = pa.table({name: pa.array(a) for name, a in arrays.items()})
        else:
            table = data
        if "design_id" in expected and table.num_rows:
            self._check_design_ids(i, table.column("design_id"))
        return table

    def _check_design_ids(self, i: int, column: Any) -> None:
        start, stop = self.chunk_range(i)
        if column.null_count:
            raise ValueError(f"chunk {i}: design_id has missing values")
        ids = np.asarray(column.to_numpy())
        if ids.min() < start or ids.max() >= stop:
            raise ValueError(f"chunk {i}: design_id must lie in [{start}, {stop}), got values "
                             f"from {ids.min()} to {ids.max()}")
        if np.any(np.diff(ids) < 0):
            raise ValueError(f"chunk {i}: rows must be sorted by design_id")

    def write_chunk(self, i: int, table: Mapping[str, Any] | pyarrow.Table) -> None:
        """Write chunk ``i``'s rows, then record the chunk as finished.

        The part is written atomically first, the manifest (also atomically) second, so a chunk
        the manifest lists always has a complete part. Writing a chunk already finished does
        nothing: finished data is never rewritten.

        Parameters
        ----------
        i : int
            The chunk index, in ``[0, n_chunks)``.
        table : dict of str to 1-D array_like, or pyarrow.Table
            The chunk's rows (possibly none), with exactly the run's :attr:`columns`, in order.
            Integer columns stay integers and float64 stays float64. With a ``design_id``
            column, its values must lie in :meth:`chunk_range` and be non-decreasing.

        Raises
        ------
        ValueError
            Bad chunk index, wrong columns, columns of different lengths or not 1-D, or
            ``design_id`` values outside the chunk or unsorted.
        TypeError
            ``table`` is neither a mapping nor a pyarrow.Table.
        """
        i = self._check_index(i)
        with self._mutex:
            if i in self._manifest["finished"]:
                return
            tbl = self._to_table(i, table)
            _, pq = _arrow()
            parts = self.path / _PARTS
            if not parts.is_dir():
                parts.mkdir(exist_ok=True)
                _fsync_dir(self.path)
            pa, _ = _arrow()
            sink = pa.BufferOutputStream()
            pq.write_table(tbl, sink, compression=_compression())
            data = sink.getvalue().to_pybytes()
            atomic_write_bytes(self.part_path(i), data)
            ids = None
            if "design_id" in self.columns and tbl.num_rows:
                column = tbl.column("design_id")
                ids = [int(column[0].as_py()), int(column[-1].as_py())]
            manifest = dict(self._manifest)
            manifest["finished"] = sorted({*manifest["finished"], i})
            manifest["updated"] = _now()
            parts = dict(manifest.get("parts", {}))
            parts[str(i)] = {"sha256": hashlib.sha256(data).hexdigest(), "bytes": len(data),
                             "rows": tbl.num_rows, "design_ids": ids}
            manifest["parts"] = parts
            atomic_write_json(self.path / _MANIFEST, manifest)
            self._manifest = manifest

    def write_json(self, name: str, data: Mapping[str, Any]) -> Path:
        """Write ``data`` atomically as the JSON file ``DIR/name`` (``summary.json``, …).

        Parameters
        ----------
        name : str
            A plain file name (no directory, not starting with ``.``), not ``manifest.json``.
        data : mapping
            The content; NaN becomes ``null`` (see :func:`atomic_write_json`).

        Returns
        -------
        pathlib.Path
            The file written.
        """
        if (not isinstance(name, str) or not name or name != Path(name).name
                or name.startswith(".") or "/" in name or "\\" in name or name == _MANIFEST):
            raise ValueError(f"name = {name!r}: must be a plain file name in {self.path}, "
                             f"not starting with '.', and not {_MANIFEST!r}")
        return atomic_write_json(self.path / name, data)

    # ---------------------------------------------------------------------------- finishing

    def finalize(self, metadata: Mapping[str, str] | None = None) -> Path:
        """Concatenate all parts, in chunk order, into ``DIR/candidates.parquet``.

        Parts are streamed one at a time, so memory stays bounded by the largest part. The
        table's schema is that of the first part with rows (columns of zero-row parts are cast to
        it); the file is written atomically. Calling it again rewrites the same table.

        Parameters
        ----------
        metadata : mapping of str to str, optional
            Key-value metadata of the table's schema (e.g. the study's unit).

        Returns
        -------
        pathlib.Path
            The path of ``candidates.parquet``.

        Raises
        ------
        RunDirectoryError
            Some chunks are not finished, or parts have incompatible column types.
        """
        pa, pq = _arrow()
        with self._mutex:
            pending = self.pending()
            if pending:
                first = ", ".join(map(str, pending[:5])) + (", …" if len(pending) > 5 else "")
                raise RunDirectoryError(self.path, f"{len(pending)} of {self.n_chunks} chunks "
                                                   f"are not finished ({first}); resume the "
                                                   "run before finalizing")
            paths = [self.part_path(i) for i in range(self.n_chunks)]
            schema = None
            for i in range(self.n_chunks):
                meta = self._verified_part(i, metadata_only=True)
                if schema is None or meta.num_rows > 0:
                    schema = meta.schema.to_arrow_schema().remove_metadata()
                if meta.num_rows > 0:
                    break
            if schema is None:  # no chunk at all
                schema = pa.schema([(c, pa.null()) for c in self.columns])
            if metadata:
                schema = schema.with_metadata(dict(metadata))

            def write(f: IO[bytes]) -> None:
                with pq.ParquetWriter(f, schema, compression=_compression()) as writer:
                    for i in range(len(paths)):
                        part = self._verified_part(i)
                        if part.num_rows == 0:
                            continue
                        if not part.schema.equals(schema, check_metadata=False):
                            try:
                                part = part.cast(schema)
                            except (pa.ArrowInvalid, pa.ArrowNotImplementedError,
                                    ValueError) as exc:
                                raise RunDirectoryError(
                                    self.path, f"chunk {i}'s columns ({part.schema.types}) do "
                                               f"not fit those of the run ({schema.types}): "
                                               f"{exc}") from None
                        writer.write_table(part)
                        del part

            _atomic_write(self.candidates_path, write)
            return self.candidates_path

    def _verified_part(self, i: int, *, metadata_only: bool = False) -> Any:
        """Chunk ``i``'s part, checked against the manifest: its table (or only its Parquet
        metadata); a RunDirectoryError naming the part if it does not match."""
        pa, pq = _arrow()
        path = self.part_path(i)
        try:
            data = path.read_bytes()
        except OSError as exc:
            raise self._part_error(i, f"cannot be read ({exc.strerror or exc})") from None
        problem = self._part_problem(i, data)
        if problem is not None:
            raise self._part_error(i, problem)
        try:
            if metadata_only:
                return pq.read_metadata(pa.BufferReader(data))
            table = pq.read_table(pa.BufferReader(data))
        except (pa.ArrowException, OSError, ValueError) as exc:
            raise self._part_error(i, f"is not a readable Parquet file ({exc})") from None
        entry = self._manifest.get("parts", {}).get(str(i))
        problem = self._ids_problem(i, table)
        if problem is None and entry is not None and table.num_rows != entry["rows"]:
            problem = f"has {table.num_rows} rows, the manifest records {entry['rows']}"
        if problem is not None:
            raise self._part_error(i, problem)
        return table

    def read_chunk(self, i: int) -> dict[str, np.ndarray]:
        """The rows of finished chunk ``i``, verified against the manifest, as columns.

        Raises
        ------
        RunDirectoryError
            The chunk is not finished, or its part does not match the manifest.
        """
        i = self._check_index(i)
        if i not in self._manifest["finished"]:
            raise RunDirectoryError(self.path, f"chunk {i} is not finished")
        table = self._verified_part(i)
        return {name: table.column(name).to_numpy() for name in table.column_names}

    def read_candidates(self) -> pyarrow.Table:
        """Read ``DIR/candidates.parquet`` (written by :meth:`finalize`).

        Raises
        ------
        RunDirectoryError
            The run has not been finalized.
        """
        _, pq = _arrow()
        path = self.candidates_path
        if not path.is_file():
            raise RunDirectoryError(self.path, f"has no {_CANDIDATES}; finish the run and call "
                                               "finalize() first")
        return pq.read_table(path)


_PRIVATE = object()
