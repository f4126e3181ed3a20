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

import hashlib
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

__all__ = ["SMART_COLUMNS", "SUMMARY", "TABLES", "FinishedRun", "table_digests"]

_FILES = (MANIFEST, SUMMARY, *TABLES.values())
_SELECTION_FILES = {SUMMARY, TABLES["pareto"], TABLES["smart"]}
SMART_COLUMNS = ("design_id", "workspace", "rank", "score", "final_area", "final_area_points")
"""The columns of the reduced (smart) table every reader needs, besides the final objectives
(``final_NAME``)."""
_BLOCK = 1 << 20


def _file_digest(path: Path) -> dict[str, Any]:
    """``{"sha256": hex, "bytes": int}`` of the file at ``path``, read in blocks."""
    h = hashlib.sha256()
    n = 0
    with open(path, "rb") as f:
        while block := f.read(_BLOCK):
            h.update(block)
            n += len(block)
    return {"sha256": h.hexdigest(), "bytes": n}


def table_digests(path: str | os.PathLike[str]) -> dict[str, dict[str, Any]]:
    """The SHA-256 and size of each table of the run directory ``path`` (``summary.json``'s
    ``tables``: written by the run after its tables, checked by :class:`FinishedRun`)."""
    return {name: _file_digest(Path(path) / file) for name, file in TABLES.items()}


def _stamp(path: Path) -> tuple[int, int, int] | None:
    try:
        st = path.stat()
    except OSError:
        return None
    return st.st_size, st.st_mtime_ns, st.st_ino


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
        self._stamps = self._check_tables()

    # ------------------------------------------------------------------------------- integrity
    def _check_tables(self) -> dict[str, tuple | None]:
        """Check each table against ``summary.json``'s record of it (its size, then its
        SHA-256); return the files' stamps (size, modification time, inode) as read.

        The one damage check of a finished run's tables, for every reader (the report, the
        explorer, export, datasheet): a table damaged, truncated or replaced (another run's, or
        another table) is refused naming the file; a resume writes the tables again. A run of
        an older samm, whose summary records no table, is checked by its columns alone.
        """
        names = (MANIFEST, SUMMARY, *TABLES.values())
        stamps = {name: _stamp(self.path / name) for name in names}
        for name, file in TABLES.items() if self.summary.tables is not None else ():
            entry = self.summary.tables.get(name)
            try:
                got = None if entry is None else (
                    _file_digest(self.path / file) if stamps[file] is not None
                    and stamps[file][0] == entry["bytes"] else {"sha256": "", "bytes": -1})
            except OSError as exc:
                raise RunDirectoryError(self.path, f"{file} does not read: {exc}") from None
            if got != entry:
                what = ("is not recorded in " + SUMMARY if entry is None else
                        f"does not match its checksum in {SUMMARY} (damaged or replaced)")
                raise RunDirectoryError(self.path, f"{file} {what}; resume the run with its"
                                                   " study (samm optimize STUDY --out"
                                                   f" {self.path} --resume) to write its"
                                                   " tables again")
        if list(self.column_names("candidates")) != list(self.manifest["columns"]):
            raise RunDirectoryError(self.path, f"{MANIFEST}'s columns are not those of"
                                               f" {TABLES['candidates']} (the manifest was"
                                               " edited, or a table replaced); start a new run"
                                               " (another --out)")
        return stamps

    def check_unchanged(self) -> None:
        """Refuse, as when the run was opened, a run whose files changed since (cheap: the
        files' stamps; only a changed one is read again).

        Raises
        ------
        RunDirectoryError
            A file changed: the message says what is wrong with the run now, or, where the run
            is whole but not the one read (a resume selected again), that it changed.
        """
        names = list(self._stamps)
        if all(_stamp(self.path / n) == self._stamps[n] for n in names):
            return
        again = FinishedRun(self.path)  # the same checks: a damaged file is named
        same = (self.summary.tables is not None and again.summary.tables == self.summary.tables
                and again.manifest["study_hash"] == self.manifest["study_hash"])
        if not same:
            raise RunDirectoryError(self.path, "changed since it was read (a resume, or files"
                                               " copied in); read it again (restart the"
                                               " command)")
        self._stamps = again._stamps

    def smart_table(self, objective_names=()) -> dict[str, np.ndarray]:
        """The reduced (smart) table, checked for the columns every reader needs
        (:data:`SMART_COLUMNS` and ``final_NAME`` of each of ``objective_names``).

        Raises
        ------
        RunDirectoryError
            The table does not read or lacks a column (the message names them).
        """
        smart = self.table("smart")
        needed = [*SMART_COLUMNS, *(f"final_{n}" for n in objective_names)]
        missing = [c for c in dict.fromkeys(needed) if c not in smart]
        if missing:
            raise RunDirectoryError(self.path, f"{TABLES['smart']} is damaged: it lacks the"
                                               f" column(s) {', '.join(missing)}")
        return smart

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

    def require_planar(self, study, what: str) -> None:
        """NotAvailableError unless the run's ``study`` is of a planar mechanism: ``what``
        (the report, the explorer, ...) reads the planar run's tables (issue 35: a spatial
        run has its candidate, Pareto and ranked tables and summary.json, not these yet)."""
        if getattr(study.mechanism, "spatial", False):
            from ..errors import NotAvailableError

            raise NotAvailableError(
                f"{what}: not available yet for a run of a spatial study (mechanism"
                f" {study.mechanism.type}); its tables (candidates, pareto, smart) and"
                f" summary.json are in {self.path}")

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

    def to_pandas(self, name: str = "smart", columns=None):
        """Table ``name`` as a pandas DataFrame: :meth:`table`'s columns, in its order.

        Needs pandas (``pip install 'samm[pandas]'``); samm itself never imports it.

        Parameters
        ----------
        name : {"smart", "candidates", "pareto"}
            Default ``"smart"``: the ranked, re-mapped designs, best first.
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

    # ------------------------------------------------------------------------------- notebooks
    def plot(self, ax=None, *, y: str | None = None):
        """A Pareto plot of the run: objective ``y`` (default the first that is not on the
        x axis) against area, every candidate, the Pareto set and the ranked reduced set, in
        the study's units.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Where to draw; new axes by default (pyplot's in a notebook, shown inline).
        y : str, optional
            An objective of the run's selection.

        Returns
        -------
        matplotlib.axes.Axes
        """
        from .._display import pareto_axes

        return pareto_axes(self.path, ax, y=y)

    def _repr_html_(self) -> str:
        """A notebook's display: the counts at each stage, the ranked designs (in the study's
        units, to significant digits) and the Pareto plots."""
        from .._display import run_html

        return run_html(self.path)
