"""Names made safe for file names: the study name in a run directory's or an export's name."""

from __future__ import annotations

import re

__all__ = ["MAX_NAME_CHARS", "safe_name"]

MAX_NAME_CHARS = 64  # the name part of a default run directory's or an exported file's name


def safe_name(name: str, *, limit: int = MAX_NAME_CHARS) -> str:
    """``name`` as a safe file-name part: a slug of ASCII letters, digits, ``.``, ``_``, ``-``.

    Any other character (a path separator, NUL, a space, a non-ASCII letter) becomes ``_``,
    runs of ``_`` one ``_``; leading dots, underscores and dashes are dropped (no hidden file,
    no ``..``, no option-like name); at most ``limit`` characters; ``study`` when nothing is
    left. The result never names another directory: ``Path("results") / safe_name(x)`` stays
    in ``results``.

    Examples
    --------
    >>> safe_name("../../../x")
    'x'
    >>> safe_name("/etc/passwd")
    'etc_passwd'
    >>> safe_name("Harris 2010 (MSc)")
    'Harris_2010_MSc'
    >>> safe_name("..")
    'study'
    """
    slug = re.sub(r"[^A-Za-z0-9._-]+", "_", str(name))
    slug = re.sub(r"\.{2,}", ".", slug)
    slug = slug.lstrip("._-")[:limit].rstrip("._-")
    return slug or "study"
