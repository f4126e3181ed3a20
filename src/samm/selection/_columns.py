"""Helpers shared by the selection stages: the columns of a characteristic table."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np


def _table_length(columns: Mapping[str, object]) -> int:
    """The common length of the 1-D columns of a characteristic table."""
    if len(columns) == 0:
        raise ValueError("columns is empty: the number of candidates is unknown")
    lengths = {}
    for name in columns:
        arr = np.asarray(columns[name])
        if arr.ndim != 1:
            raise ValueError(f"column {name!r} must be 1-D, got shape {arr.shape}")
        lengths[name] = arr.shape[0]
    if len(set(lengths.values())) > 1:
        raise ValueError(f"columns have different lengths: {lengths}")
    return next(iter(lengths.values()))


def _real_column(columns: Mapping[str, object], name: str) -> np.ndarray:
    if name not in columns:
        raise ValueError(f"unknown column {name!r}; columns are {sorted(columns)}")
    arr = np.asarray(columns[name])
    if arr.dtype.kind not in "biuf":
        raise ValueError(f"column {name!r} must be real numbers, got dtype {arr.dtype}")
    return arr.astype(np.float64, copy=False)

