"""A study as TOML text: :func:`study_to_toml` writes what :func:`samm.study.load_study` reads
back unchanged (a run directory stores the resolved study this way)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from .model import _SCALARS, _SECTIONS, Study

__all__ = ["study_to_toml"]


def study_to_toml(study: Study | Mapping[str, Any]) -> str:
    """A study (or nested tables) as TOML text that :func:`load_study` reads back unchanged.

    Written by ``tomli_w`` (strings escaped as TOML wants them: newlines, quotes, backslashes,
    control characters): the top-level keys first (name, description, unit, reference), then
    the sections in the order mechanism, workspace, actuators, links, build, design, selection; a
    nested table (``[design.vary]``) after its section's own keys.
    """
    import tomli_w

    data = study.to_dict() if isinstance(study, Study) else study
    doc: dict[str, Any] = {key: data[key] for key in _SCALARS if key in data}
    for section in _SECTIONS:
        table = data.get(section)
        if table is not None:
            doc[section] = _plain(table)
    try:
        return tomli_w.dumps(doc)
    except TypeError as exc:
        raise TypeError(f"cannot write the study to TOML: {exc}") from None


def _plain(value: object) -> object:
    """``value`` with tuples as lists and mappings as dicts (what ``tomli_w`` writes)."""
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    return value
