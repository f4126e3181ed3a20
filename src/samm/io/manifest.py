"""A run directory's manifest: its format, its study's hash, and its checks.

``manifest.json`` (:data:`samm.io.layout.MANIFEST`) is the only record of what a sweep has
finished (the fields are described in :mod:`samm.io.store`). This module knows its format
(:data:`FORMAT`, ``samm-run/N``), hashes a study (:func:`study_hash`), builds a new run's
manifest (:func:`new_manifest`), checks one that was read (:func:`check_manifest`), and reads
and checks that of a directory (:func:`read_manifest`).

Examples
--------
>>> format_version(FORMAT) == FORMAT_VERSION
True
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Mapping
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np

from .errors import RunDirectoryError
from .jsonio import jsonable
from .layout import MANIFEST

__all__ = ["FORMAT", "FORMAT_VERSION", "changed_keys", "check_manifest", "format_version",
           "is_index", "new_manifest", "read_manifest", "study_hash", "utc_now"]

FORMAT_VERSION = 1
"""The version of the run directory's format this samm writes and reads."""
FORMAT = f"samm-run/{FORMAT_VERSION}"
"""The manifest's ``format``: ``samm-run/`` and :data:`FORMAT_VERSION`."""
_MANIFEST = MANIFEST
_MANIFEST_KEYS = ("format", "study", "study_hash", "n_designs", "chunk_size", "n_chunks",
                  "columns", "finished", "created", "updated")
_PART_KEYS = ("sha256", "bytes", "rows", "design_ids")  # of each entry of the optional "parts"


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
    check_manifest(path, manifest)
    if study_hash(manifest["study"]) != manifest["study_hash"]:
        raise RunDirectoryError(path, f"{_MANIFEST}: its study does not match its study_hash")
    return manifest


def check_manifest(path: Path, m: Any) -> None:
    """Check a manifest ``m`` read from the run directory ``path`` (not its study's hash).

    Raises
    ------
    RunDirectoryError
        ``m`` is not an object, is another samm's format (the message names both versions),
        lacks a key or holds a bad value.
    """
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
    if not (is_index(n) and is_index(size) and is_index(n_chunks)) or n < 0 or size < 1:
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
    if (not isinstance(fin, list) or not all(is_index(i) and 0 <= i < n_chunks for i in fin)
            or fin != sorted(set(fin))):
        raise bad("has an invalid list of finished chunks")
    parts = m.get("parts", {})  # absent in the manifests of an older samm
    if not isinstance(parts, dict) or not all(
            isinstance(e, dict) and set(e) == set(_PART_KEYS)
            and isinstance(e["sha256"], str) and is_index(e["bytes"])
            and is_index(e["rows"]) for e in parts.values()):
        raise bad("has an invalid table of parts")


def new_manifest(study: Mapping[str, Any], digest: str, *, n_designs: int, chunk_size: int,
                 columns: list[str]) -> dict[str, Any]:
    """The manifest of a new run: nothing finished yet.

    Parameters
    ----------
    study : mapping
        The resolved study (JSON-compatible data).
    digest : str
        Its :func:`study_hash`.
    n_designs, chunk_size : int
        Number of designs (≥ 0) and designs per chunk (≥ 1), checked by the caller.
    columns : list of str
        The candidate table's columns, in order.
    """
    n = int(n_designs)
    size = int(chunk_size)
    now = utc_now()
    return {
        "format": FORMAT,
        "study": jsonable(study),
        "study_hash": digest,
        "n_designs": n,
        "chunk_size": size,
        "n_chunks": -(-n // size),
        "columns": columns,
        "finished": [],
        "created": now,
        "updated": now,
        "parts": {},
    }


def utc_now() -> str:
    """The time now, UTC, to the second, in ISO 8601 (the manifest's ``created``, ``updated``)."""
    return datetime.now(UTC).isoformat(timespec="seconds")


def _canonical(value: Any) -> str:
    return json.dumps(jsonable(value), sort_keys=True, separators=(",", ":"))


def changed_keys(old: Mapping[str, Any], new: Mapping[str, Any]) -> list[str]:
    """The top-level keys in which two studies (plain data) differ, ``old``'s order first."""
    keys = list(old) + [k for k in new if k not in old]
    return [str(k) for k in keys
            if k not in old or k not in new or _canonical(old[k]) != _canonical(new[k])]


def is_index(value: object) -> bool:
    """Whether ``value`` is an integer (NumPy's included), not a bool."""
    return isinstance(value, int | np.integer) and not isinstance(value, bool | np.bool_)

