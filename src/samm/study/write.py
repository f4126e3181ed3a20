"""A study as TOML text: :func:`study_to_toml` writes what :func:`samm.study.load_study` reads
back unchanged (a run directory stores the resolved study this way)."""

from __future__ import annotations

import re
from collections.abc import Mapping
from typing import Any

from .model import _SCALARS, _SECTIONS, Study

__all__ = ["study_to_toml"]


def _toml_key(key: str) -> str:
    return key if re.fullmatch(r"[A-Za-z0-9_-]+", key) else _toml_value(key)


def _toml_value(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, Mapping):
        return "{ " + ", ".join(f"{_toml_key(k)} = {_toml_value(v)}" for k, v in value.items()) \
            + " }" if value else "{}"
    raise TypeError(f"cannot write {type(value).__name__} to TOML")


def study_to_toml(study: Study | Mapping[str, Any]) -> str:
    """A study (or nested tables) as TOML text that :func:`load_study` reads back unchanged."""
    data = study.to_dict() if isinstance(study, Study) else study
    lines = []
    for key in _SCALARS:
        if key in data:
            lines.append(f"{key} = {_toml_value(data[key])}")
    for section in _SECTIONS:
        table = data.get(section)
        if table is None:
            continue
        lines.append("")
        lines.append(f"[{section}]")
        lines.extend(f"{_toml_key(k)} = {_toml_value(v)}" for k, v in table.items())
    return "\n".join(lines) + "\n"
