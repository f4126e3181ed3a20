"""The Parquet tables of a run directory: a candidate table read as columns, a result table
written with the study's units in its key-value metadata (``samm.unit``, ``samm.units``)."""

from __future__ import annotations

from pathlib import Path

from ..io.atomic import atomic_write
from ..workspaces.characteristics import Units

__all__ = ["read_columns", "write_table"]


def read_columns(path) -> dict:
    """The columns of the Parquet table at ``path``, as NumPy arrays by name."""
    from ..io._arrow import read_parquet, to_numpy

    table = read_parquet(path)
    return {name: to_numpy(table.column(name)) for name in table.column_names}


def write_table(path: Path, table, units: Units) -> None:
    """Write ``table`` to ``path`` atomically, with the units of its columns ``units``."""
    import pyarrow.parquet as pq

    meta = {**(table.schema.metadata or {}),
            **{k.encode(): v.encode() for k, v in units.table_metadata(table.column_names).items()}}
    table = table.replace_schema_metadata(meta)
    atomic_write(path, lambda f: pq.write_table(table, f))
