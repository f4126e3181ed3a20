"""Files: atomic writes, strict JSON, the run directory's store (the writer) and a finished run
(the reader).

- :mod:`.atomic`: :func:`~.atomic.atomic_write`, the one way samm writes a file;
- :mod:`.jsonio`: strict JSON (NaN and infinity as ``null``), written and read;
- :mod:`.layout`: the names of a run directory's files (:class:`~.layout.RunLayout`);
- :mod:`.summary`: :class:`~.summary.RunSummary`, ``summary.json`` typed;
- :mod:`.store`: :class:`~.store.RunStore`, a run directory being written chunk by chunk, with
  :mod:`.manifest` (its manifest), :mod:`.lock` (its lock), :mod:`.parts` (its Parquet parts)
  and :mod:`.errors` (:class:`~.errors.RunDirectoryError`);
- :mod:`.run`: :class:`~.run.FinishedRun`, a finished run directory, read;
- :mod:`.names`: :func:`~.names.safe_name`, a study name made safe for a file name.

Nothing here imports pyarrow until a Parquet file is read or written.
"""
