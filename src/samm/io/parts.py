"""A run directory's Parquet part files: a chunk's table, checked, and its part, verified.

Each finished chunk ``i`` of a sweep is one Parquet file, ``DIR/parts/chunk-000123.parquet``
(:func:`samm.io.layout.part_name`), with every column of the run (possibly no row). This module
holds what concerns those files, as :class:`PartFiles`, the base of
:class:`samm.io.store.RunStore`: building a chunk's table from its columns (their names, shapes
and design ids checked), verifying a part against its manifest entry (checksum and size; for a
manifest of an older samm, its design ids against the chunk's range), reading a part back, and
concatenating the parts into ``DIR/candidates.parquet`` (:meth:`PartFiles.finalize`).

pyarrow (``pip install samm[io]``) is imported only when a Parquet file is read or written.
"""

from __future__ import annotations

import hashlib
import threading
from collections.abc import Mapping
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any

import numpy as np

from ..errors import SammError
from ._arrow import arrow_table, read_parquet, to_numpy
from .atomic import atomic_write as _atomic_write
from .errors import RunDirectoryError
from .layout import CANDIDATES

if TYPE_CHECKING:  # pragma: no cover
    import pyarrow

__all__ = ["PartFiles", "require_pyarrow"]

_CANDIDATES = CANDIDATES


_NO_PYARROW = "run directories need pyarrow; install it with 'pip install samm[io]'"


def require_pyarrow() -> None:
    """Refuse at once (:class:`~samm.errors.SammError`) where pyarrow, which writes and reads
    run directories, is not installed, without importing it (``samm optimize`` asks before it
    compiles and sweeps)."""
    import importlib.util

    if importlib.util.find_spec("pyarrow") is None:
        raise SammError(_NO_PYARROW)


def _arrow():
    """Import pyarrow and pyarrow.parquet, or say how to install them."""
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError as exc:  # pragma: no cover - pyarrow is installed for the tests
        raise SammError(_NO_PYARROW) from exc
    return pa, pq


def _compression() -> str:
    import pyarrow as pa

    return "zstd" if pa.Codec.is_available("zstd") else "snappy"



class PartFiles:
    """The part files of a run directory: the base of :class:`samm.io.store.RunStore`.

    It holds no state of its own: its methods use the run store's :attr:`path`, manifest
    (``_manifest``, guarded by ``_mutex``), :attr:`columns`, :attr:`n_chunks` and chunk
    geometry (:meth:`chunk_range`, :meth:`part_path`, :meth:`pending`).
    """

    path: Path
    _manifest: dict[str, Any]
    _mutex: threading.RLock
    columns: tuple[str, ...]
    n_chunks: int
    candidates_path: Path

    if TYPE_CHECKING:  # pragma: no cover - given by RunStore
        def chunk_range(self, i: int) -> tuple[int, int]: ...
        def part_path(self, i: int) -> Path: ...
        def pending(self) -> list[int]: ...
        def _check_index(self, i: object) -> int: ...

    # ---------------------------------------------------------------------------- a chunk's table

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
            table = arrow_table(arrays)
        else:
            table = data
        if "design_id" in expected and table.num_rows:
            self._check_design_ids(i, table.column("design_id"))
        return table

    def _check_design_ids(self, i: int, column: Any) -> None:
        start, stop = self.chunk_range(i)
        if column.null_count:
            raise ValueError(f"chunk {i}: design_id has missing values")
        ids = np.asarray(to_numpy(column))
        if ids.min() < start or ids.max() >= stop:
            raise ValueError(f"chunk {i}: design_id must lie in [{start}, {stop}), got values "
                             f"from {ids.min()} to {ids.max()}")
        if np.any(np.diff(ids) < 0):
            raise ValueError(f"chunk {i}: rows must be sorted by design_id")

    # ---------------------------------------------------------------------------- verification

    def _part_problem(self, i: int, data: bytes | None = None) -> str | None:
        """What is wrong with chunk ``i``'s part file (None: it is the part the manifest
        recorded). ``data``: the file's bytes, if already read.

        The one check of a part, on resume as on finalize: its checksum and size (for a
        manifest of an older samm, which has none, its design ids against the chunk's range),
        then what the manifest's entry says of it besides: its columns, its row count and its
        first and last design id (an edited entry is found here, and the chunk computed again
        on resume, rather than refused at the end of every resume).
        """
        path = self.part_path(i)
        if data is None:
            try:
                data = path.read_bytes()
            except OSError as exc:
                return f"cannot be read ({exc.strerror or exc})"
        entry = self._manifest.get("parts", {}).get(str(i))
        if entry is not None and (hashlib.sha256(data).hexdigest() != entry["sha256"]
                                  or len(data) != entry["bytes"]):
            return "does not match its checksum in manifest.json (damaged or replaced)"
        pa, pq = _arrow()
        try:
            meta = pq.read_metadata(pa.BufferReader(data))
            names = list(meta.schema.to_arrow_schema().names)
            ids = (read_parquet(pa.BufferReader(data), columns=["design_id"])
                   if "design_id" in names and meta.num_rows else None)
        except (pa.ArrowException, OSError, ValueError) as exc:
            return f"is not a readable Parquet file ({exc})"
        if names != list(self.columns):
            return "does not have the run's columns"
        if ids is not None:
            try:
                self._check_design_ids(i, ids.column("design_id"))
            except ValueError as exc:
                return f"holds the wrong designs ({str(exc).removeprefix(f'chunk {i}: ')})"
        if entry is None:
            return None
        if meta.num_rows != entry["rows"]:
            return f"has {meta.num_rows} rows, the manifest records {entry['rows']}"
        first_last = (None if ids is None else
                      [int(ids.column("design_id")[0].as_py()),
                       int(ids.column("design_id")[-1].as_py())])
        if entry["design_ids"] != first_last:
            return (f"holds design ids {first_last}, the manifest records"
                    f" {entry['design_ids']}")
        return None

    def _part_error(self, i: int, problem: str) -> RunDirectoryError:
        return RunDirectoryError(self.path, f"part {self.part_path(i).relative_to(self.path)} of "
                                            f"chunk {i} {problem}; resume the run (--resume) "
                                            "to compute that chunk again")

    # ---------------------------------------------------------------------------- reading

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
            return read_parquet(pa.BufferReader(data))
        except (pa.ArrowException, OSError, ValueError) as exc:
            raise self._part_error(i, f"is not a readable Parquet file ({exc})") from None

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
        return {name: to_numpy(table.column(name)) for name in table.column_names}

    def read_candidates(self) -> pyarrow.Table:
        """Read ``DIR/candidates.parquet`` (written by :meth:`finalize`).

        Raises
        ------
        RunDirectoryError
            The run has not been finalized.
        """
        _arrow()
        path = self.candidates_path
        if not path.is_file():
            raise RunDirectoryError(self.path, f"has no {_CANDIDATES}; finish the run and call "
                                               "finalize() first")
        return read_parquet(path)

