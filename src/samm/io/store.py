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

The pieces live beside this module: :mod:`.manifest` (the manifest's format, checks and the
study's hash), :mod:`.lock` (the lock and the leftover temporary files), :mod:`.parts` (the
Parquet parts: a chunk's table, verification, :meth:`RunStore.finalize`) and :mod:`.errors`
(:class:`RunDirectoryError`); this module keeps :class:`RunStore` and re-exports their public
names.

pyarrow (``pip install samm[io]``) is imported only when a Parquet file is read or written.

Examples
--------
>>> study_hash({"name": "demo", "design": {"n": 3}})[:16]
'a8bcf5cc00882dc1'
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import threading
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .atomic import TEMP_NAME as _TMP_RE
from .atomic import atomic_write as _atomic_write
from .atomic import atomic_write_bytes
from .atomic import fsync_dir as _fsync_dir
from .errors import RunDirectoryError
from .jsonio import atomic_write_json, jsonable
from .layout import CANDIDATES, LOCK, MANIFEST, PARTS, part_name
from .lock import acquire_lock, release_lock
from .lock import remove_leftovers as _remove_leftovers
from .manifest import (
    FORMAT,
    FORMAT_VERSION,
    check_manifest,
    format_version,
    new_manifest,
    read_manifest,
    study_hash,
)
from .manifest import changed_keys as _differing_keys
from .manifest import is_index as _is_index
from .manifest import utc_now as _now
from .parts import PartFiles, _arrow, _compression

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

_MANIFEST = MANIFEST
_PARTS = PARTS
_CANDIDATES = CANDIDATES
_LOCK = LOCK


# --------------------------------------------------------------------------------------------------
# The run directory
# --------------------------------------------------------------------------------------------------
_HOLDS_A_RUN = ("holds a run already: add --resume to continue it (or to select again with a"
                " changed [selection]), or give another --out for a new run")


class RunStore(PartFiles):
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
            raise RunDirectoryError(path, _HOLDS_A_RUN)
        if path.is_dir():
            other = sorted(e.name for e in os.scandir(path)
                           if e.name != _LOCK and not _TMP_RE.match(e.name))
            if other:
                shown = ", ".join(other[:5]) + (", …" if len(other) > 5 else "")
                raise RunDirectoryError(path, f"is not empty ({shown}) and holds no samm run; "
                                              "choose another --out")
        path.mkdir(parents=True, exist_ok=True)
        _remove_leftovers(path, keep_live=True)

        manifest = new_manifest(study, digest, n_designs=n_designs, chunk_size=chunk_size,
                                columns=cols)
        text = json.dumps(manifest, indent=2, sort_keys=False, allow_nan=False) + "\n"
        try:
            # The manifest is the one durable step: a kill before it leaves an "empty" directory.
            _atomic_write(path / _MANIFEST, lambda f: f.write(text.encode("utf-8")),
                          exclusive=True)
        except FileExistsError:
            raise RunDirectoryError(path, _HOLDS_A_RUN) from None
        (path / _PARTS).mkdir(exist_ok=True)
        _fsync_dir(path)
        return cls(path, manifest, _token=_PRIVATE)

    @classmethod
    def open(cls, path: str | os.PathLike[str], *, study: Mapping[str, Any],
             may_differ_in: tuple[str, ...] = (), columns=None) -> RunStore:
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
        columns : sequence of str, optional
            The candidate columns the resuming sweep writes: while a chunk is left to write, the
            manifest's must be these (an edited manifest, or a run of another samm, is refused
            here, not with a traceback when the first chunk is written).

        Returns
        -------
        RunStore

        Raises
        ------
        RunDirectoryError
            ``path`` does not exist, holds no run, has an unreadable or inconsistent manifest,
            or holds a different study. (A finished chunk whose part is missing or damaged is
            no error: it is listed in :attr:`redone` and written again.)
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
        check_manifest(path, manifest)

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
        # One damage policy (issue 30): a finished chunk whose part is gone, truncated, empty
        # or replaced is recomputed alike (its designs are known from the manifest).
        bad = [i for i in manifest["finished"] if store._part_problem(i) is not None]
        if bad:
            store._manifest = {**manifest,
                               "finished": [i for i in manifest["finished"] if i not in bad]}
            store.redone = tuple(bad)
        # ... unless the manifest's columns are not the sweep's, which no chunk could be
        # written with (checked once the damaged chunks are known: they are left to write).
        unfinished = len(store._manifest["finished"]) < manifest["n_chunks"]
        if columns is not None and unfinished and list(manifest["columns"]) != list(columns):
            raise RunDirectoryError(path, f"{_MANIFEST}'s columns are not the ones this study's"
                                          " sweep writes (the manifest was edited, or the run"
                                          " is of another samm); start a new run (another"
                                          " --out)")
        return store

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
        fd = acquire_lock(self.path)
        try:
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
                release_lock(fd)
        finally:
            os.close(fd)

    # ---------------------------------------------------------------------------- writing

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


_PRIVATE = object()
