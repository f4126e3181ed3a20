"""Strict JSON: what samm writes is valid JSON, with ``null`` where a number is NaN or infinite.

Python's :mod:`json` writes NaN and ±infinity as the bare words ``NaN`` and ``Infinity``, which
are not JSON (a browser's ``JSON.parse`` rejects them). :func:`dumps` writes them as ``null``,
and NumPy scalars and arrays as numbers and lists; the run store, the study summary, the CLI's
``--json`` and the explorer's API all write through it. :func:`loads` reads strict JSON only.

Examples
--------
>>> import numpy as np
>>> dumps({"a": float("nan"), "b": np.float32(1.5), "c": np.array([1.0, np.inf])})
'{"a": null, "b": 1.5, "c": [1.0, null]}'
>>> loads('{"a": NaN}')
Traceback (most recent call last):
...
ValueError: not strict JSON: NaN is not a JSON value
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from .atomic import atomic_write_bytes

__all__ = ["atomic_write_json", "dumps", "dumps_bytes", "jsonable", "loads"]


def jsonable(obj: Any) -> Any:
    """A copy of ``obj`` that :func:`json.dumps` writes as strict JSON.

    Non-finite floats become None, NumPy scalars and arrays become Python numbers and (nested)
    lists, tuples become lists, and mapping keys that are not strings become strings.
    """
    if isinstance(obj, Mapping):
        return {k if isinstance(k, str) else str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _array_list(obj)
    if isinstance(obj, np.generic):
        return jsonable(obj.item())
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def _array_list(values: np.ndarray) -> list:
    """An array as nested lists of Python values, NaN and ±inf as None (fast for big arrays)."""
    if values.dtype.kind == "f":
        bad = ~np.isfinite(values)
        if bad.any():
            out = values.astype(object)
            out[bad] = None
            return out.tolist()
        return values.tolist()
    if values.dtype.kind in "biu":
        return values.tolist()
    return jsonable(values.tolist())


def dumps(obj: Any, *, indent: int | None = None, compact: bool = False) -> str:
    """``obj`` as strict JSON text (see :func:`jsonable`); keys keep their order.

    Parameters
    ----------
    obj : object
    indent : int, optional
        Indent nested values by this many spaces (one line without).
    compact : bool
        No spaces after ``,`` and ``:`` (for the explorer's answers).

    Raises
    ------
    TypeError
        ``obj`` holds something JSON cannot represent.
    """
    separators = (",", ":") if compact else None
    return json.dumps(jsonable(obj), indent=indent, separators=separators, allow_nan=False)


def dumps_bytes(obj: Any, **options) -> bytes:
    """:func:`dumps` as UTF-8 bytes."""
    return dumps(obj, **options).encode("utf-8")


def _reject_constant(word: str):
    raise ValueError(f"not strict JSON: {word} is not a JSON value")


def loads(text: str | bytes) -> Any:
    """Parse strict JSON: the words ``NaN``, ``Infinity`` and ``-Infinity`` are errors.

    Raises
    ------
    ValueError
        The text is not valid JSON (:class:`json.JSONDecodeError`, a ValueError) or holds one
        of those words.
    """
    return json.loads(text, parse_constant=_reject_constant)


def atomic_write_json(path: str | os.PathLike[str], obj: Any, **options) -> Path:
    """Write ``obj`` as strict JSON to ``path`` atomically (:func:`samm.io.atomic.atomic_write`).

    The JSON is indented by 2, keeps the keys' order and ends with a newline; NaN and ±infinity
    become ``null`` and NumPy values numbers and lists (:func:`jsonable`).

    Parameters
    ----------
    path : str or os.PathLike
        The file to write; its directory must exist.
    obj : object
        Anything :func:`json.dumps` accepts after those conversions.
    **options
        ``exclusive``, ``mode``, ``durable`` of :func:`~samm.io.atomic.atomic_write`.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    TypeError
        ``obj`` holds something JSON cannot represent.
    """
    text = dumps(obj, indent=2) + "\n"
    return atomic_write_bytes(path, text.encode("utf-8"), **options)
