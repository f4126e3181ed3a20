"""Arrow arrays from NumPy columns without pyarrow's pandas shim.

``pyarrow.array`` (and ``pyarrow.table`` of NumPy columns, and a compute function given a NumPy
argument) first asks whether its argument is a pandas object, which imports pandas where it
is installed: about 50 MB of memory and a few tenths of a second for a process that never uses
it. :func:`arrow_array` wraps a 1-D numeric or boolean NumPy column's buffer as an Arrow array
instead (zero-copy for a contiguous numeric one), with the same values and type as
``pyarrow.array`` gives it (a NaN stays a NaN, not a null); any other column goes to
``pyarrow.array``. :func:`to_numpy` is ``to_numpy()`` of an Arrow column (whose conversion imports
pandas too) for a numeric or boolean column without nulls, read from its buffers;
:func:`read_parquet` reads one Parquet file without ``pyarrow.dataset`` (which imports pandas).
"""

from __future__ import annotations

import numpy as np

__all__ = ["arrow_array", "arrow_table", "read_parquet", "to_numpy"]


def arrow_array(values, dtype=None):
    """``pyarrow.array(values)`` for a 1-D NumPy column (cast to ``dtype`` first, if given),
    without importing pandas where the column is numeric or boolean."""
    import pyarrow as pa

    a = np.asarray(values) if dtype is None else np.asarray(values, dtype=dtype)
    if a.ndim == 1 and a.dtype.kind in "iuf" and a.dtype.isnative:
        a = np.ascontiguousarray(a)
        return pa.Array.from_buffers(pa.from_numpy_dtype(a.dtype), len(a),
                                     [None, pa.py_buffer(a)])
    if a.ndim == 1 and a.dtype.kind == "b":
        bits = np.packbits(a, bitorder="little")
        return pa.Array.from_buffers(pa.bool_(), len(a), [None, pa.py_buffer(bits)])
    return pa.array(a)


def arrow_table(columns):
    """``pyarrow.table(columns)`` of a mapping of names to 1-D NumPy columns, each converted
    by :func:`arrow_array`."""
    import pyarrow as pa

    return pa.table({name: arrow_array(v) for name, v in columns.items()})


def read_parquet(source, columns=None):
    """``pyarrow.parquet.read_table(source, columns=columns)`` of one Parquet file (a path or a
    buffer reader), read through :class:`pyarrow.parquet.ParquetFile`: ``read_table`` imports
    ``pyarrow.dataset``, and with it pandas, for a file as for a partitioned directory."""
    import pyarrow.parquet as pq

    with pq.ParquetFile(source) as f:
        return f.read(columns=None if columns is None else list(columns))


def _chunk_numpy(chunk) -> np.ndarray:
    """One Arrow array as NumPy, from its buffers where it is numeric or boolean without
    nulls (a read-only view of a numeric one), else by pyarrow's own conversion."""
    import pyarrow as pa

    t = chunk.type
    if chunk.null_count == 0 and (pa.types.is_integer(t) or pa.types.is_floating(t)):
        dtype = np.dtype(t.to_pandas_dtype())
        out = np.frombuffer(chunk.buffers()[1], dtype=dtype, count=len(chunk),
                            offset=chunk.offset * dtype.itemsize)
        out.setflags(write=False)  # a view of the table's memory: read-only, as pyarrow's
        return out
    if chunk.null_count == 0 and pa.types.is_boolean(t):
        bits = np.frombuffer(chunk.buffers()[1], dtype=np.uint8)
        return np.unpackbits(bits, count=chunk.offset + len(chunk),
                             bitorder="little")[chunk.offset:].astype(bool)
    return chunk.to_numpy(zero_copy_only=False)


def to_numpy(column) -> np.ndarray:
    """``column.to_numpy()`` of an Arrow array or chunked array (a table's column), without
    importing pandas for a numeric or boolean column without nulls."""
    chunks = column.chunks if hasattr(column, "chunks") else [column]
    if len(chunks) == 1:
        return _chunk_numpy(chunks[0])
    if not chunks:
        return column.to_numpy()
    return np.concatenate([_chunk_numpy(c) for c in chunks])  # a copy: writeable, as pyarrow's
