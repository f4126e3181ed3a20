"""Reading a finished run directory: the one reader the report and the explorer share.

A study's run directory, once :func:`samm.runs.run_study` (``samm optimize``) has finished
it, holds (see :mod:`samm.io.store` for the files the sweep writes):

``manifest.json``
    The run store's manifest: the resolved study (as tables), its hash, the sweep's chunks (all
    finished) and the candidate table's columns.
``summary.json``
    Counts at each stage, timings, the selection settings used and the ranked designs.
``candidates.parquet``, ``pareto.parquet``, ``smart.parquet``
    The candidate table, its Pareto-optimal rows and the ranked, re-mapped reduced set.

:class:`FinishedRun` checks all of that when it opens a directory, and reads the tables only
when asked, and only the columns asked for. Anything missing or damaged is a
:class:`~samm.io.errors.RunDirectoryError` naming the directory and the file.

Examples
--------
>>> import tempfile
>>> FinishedRun(tempfile.mkdtemp())  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
samm.io.errors.RunDirectoryError: ...: is not a finished samm run (no manifest.json, ...
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from .._units import DEFAULT_UNIT
from ..errors import ConfigError, SammError
from ._arrow import read_parquet, to_numpy
from .errors import RunDirectoryError
from .jsonio import loads
from .layout import MANIFEST, SUMMARY, TABLES, RunLayout
from .manifest import read_manifest
from .parts import _arrow
from .summary import RunSummary, SummaryError

__all__ = ["SUMMARY", "TABLES", "FinishedRun"]

_FILES = (MANIFEST, SUMMARY, *TABLES.values())
_SELECTION_FILES = {SUMMARY, TABLES["pareto"], TABLES["smart"]}


class FinishedRun:
    """A finished study's run directory, checked and opened for reading.

    Parameters
    ----------
    path : str or os.PathLike
        The run directory of a finished ``samm optimize``.

    Attributes
    ----------
    path : pathlib.Path
    layout : RunLayout
        The paths of the run's files.
    manifest : dict
        ``manifest.json``: its sweep is finished and its study matches its hash.
    summary : RunSummary
        ``summary.json``: it holds the counts of every stage, the selection's included.

    Raises
    ------
    RunDirectoryError
        ``path`` does not exist or is not a directory; a file of a finished run is missing
        (the message names them); ``manifest.json`` or ``summary.json`` is not valid JSON or
        not what a finished run holds (the message names the key); the manifest's format is
        another samm's (the message names both versions); the sweep is not finished.
    """

    def __init__(self, path: str | os.PathLike[str]):
        self.path = path = Path(path)
        self.layout = RunLayout(path)
        if not path.is_dir():
            what = "is not a directory" if path.exists() else "does not exist"
            raise RunDirectoryError(path, f"{what}; give the run directory of a finished"
                                          " 'samm optimize'")
        missing = [name for name in _FILES if not (path / name).is_file()]
        if MANIFEST in missing:
            raise RunDirectoryError(path, f"is not a finished samm run (no {', '.join(missing)});"
                                          " run 'samm optimize --out DIR' to the end first")
        self.manifest = self._manifest()
        if missing:
            if set(missing) <= _SELECTION_FILES:
                raise RunDirectoryError(path, f"is not a finished samm run: it holds a finished"
                                              f" sweep but no selection (no"
                                              f" {', '.join(missing)}); run 'samm optimize"
                                              " --resume --out DIR' to select")
            raise RunDirectoryError(path, f"is not a finished samm run (no {', '.join(missing)});"
                                          " run 'samm optimize --out DIR' to the end first")
        try:
            self.summary = RunSummary.from_json(self._json(SUMMARY))
        except SummaryError as exc:
            raise RunDirectoryError(path, f"{SUMMARY} is not the summary of a finished study"
                                          f" ({exc}); run 'samm optimize' into the"
                                          " directory") from None

    def _json(self, name: str) -> Any:
        try:
            return loads((self.path / name).read_bytes())
        except OSError as exc:
            raise RunDirectoryError(self.path, f"{name} does not read: {exc}") from None
        except ValueError as exc:  # JSONDecodeError, bad UTF-8, NaN
            raise RunDirectoryError(self.path, f"{name} is not valid JSON ({exc})") from None

    def _manifest(self) -> dict[str, Any]:
        manifest = read_manifest(self.path)
        n_done, n_chunks = len(manifest["finished"]), manifest["n_chunks"]
        if n_done != n_chunks:
            raise RunDirectoryError(self.path, f"the sweep is not finished ({MANIFEST} lists"
                                               f" {n_done} of {n_chunks} chunks finished);"
                                               " resume it with 'samm optimize --resume --out"
                                               " DIR'")
        return manifest

    # ------------------------------------------------------------------------------- content
    @property
    def study_tables(self) -> dict[str, Any]:
        """The resolved study, as tables (``samm.study.study_from_tables`` reads them)."""
        return self.manifest["study"]

    @property
    def unit(self) -> str:
        """The study's length unit, as the run stored it (inches for a run that states none)."""
        unit = self.summary.unit or self.study_tables.get("unit")
        return unit if isinstance(unit, str) else DEFAULT_UNIT

    def study(self, from_tables):
        """The run's study, rebuilt from the manifest.

        Parameters
        ----------
        from_tables : callable
            :func:`samm.study.study_from_tables` (passed in: this layer does not import the
            configuration's).

        Raises
        ------
        RunDirectoryError
            The study does not load (the message says why).
        """
        try:
            return from_tables(self.study_tables)
        except ConfigError as exc:
            raise RunDirectoryError(self.path, f"the run's study does not load: {exc}") from None

    def table_path(self, name: str) -> Path:
        """The file of table ``name`` (one of :data:`TABLES`)."""
        return self.layout.table(name)

    def column_names(self, name: str) -> tuple[str, ...]:
        """The columns of table ``name``, in order (read from the file's footer only)."""
        _, pq = _arrow()
        path = self.table_path(name)
        try:
            return tuple(pq.read_schema(path).names)
        except (OSError, ValueError) as exc:  # pyarrow's errors derive from these
            raise RunDirectoryError(self.path, f"{path.name} does not read: {exc}") from None

    def table(self, name: str, columns=None, *, required=()) -> dict[str, np.ndarray]:
        """Read table ``name`` (all of it, or the columns asked for) as NumPy columns.

        Parameters
        ----------
        name : {"candidates", "pareto", "smart"}
        columns : iterable of str, optional
            The columns to read; those the table does not have are left out. Default all.
        required : iterable of str
            Columns that must be there (read whether or not ``columns`` names them).

        Returns
        -------
        dict of str to ndarray
            In the table's column order.

        Raises
        ------
        RunDirectoryError
            The file does not read as Parquet, or lacks a required column.
        """
        _, pq = _arrow()
        path = self.table_path(name)
        try:
            names = None
            if columns is not None:
                have = set(pq.read_schema(path).names)
                names = [c for c in dict.fromkeys([*columns, *required]) if c in have]
            table = read_parquet(path, columns=names)
        except (OSError, ValueError) as exc:  # pyarrow's errors derive from these
            raise RunDirectoryError(self.path, f"{path.name} does not read: {exc}") from None
        out = {c: to_numpy(table.column(c)) for c in table.column_names}
        for c in required:
            if c not in out:
                raise RunDirectoryError(self.path, f"{path.name} has no column {c!r}")
        return out

    def to_pandas(self, name: str, columns=None):
        """Table ``name`` as a pandas DataFrame: :meth:`table`'s columns, in its order.

        Needs pandas (``pip install 'samm[pandas]'``); samm itself never imports it.

        Parameters
        ----------
        name : {"candidates", "pareto", "smart"}
        columns : iterable of str, optional
            The columns to read (as for :meth:`table`). Default all.

        Returns
        -------
        pandas.DataFrame

        Raises
        ------
        SammError
            pandas is not installed (the message says how to install it).
        RunDirectoryError
            As :meth:`table`.
        """
        try:
            import pandas
        except ImportError as exc:
            raise SammError("FinishedRun.to_pandas needs pandas; install it with"
                            " \"pip install 'samm[pandas]'\"") from exc
        return pandas.DataFrame(self.table(name, columns))

    def __repr__(self) -> str:
        return f"FinishedRun({str(self.path)!r})"
