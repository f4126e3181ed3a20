"""Loading a study: TOML files, the built-in presets, ``--set section.key=VALUE`` overrides.

Examples
--------
>>> study = load_study(preset="serial2r-demo", overrides=["mechanism.a2=1.5"])
>>> study.mechanism.a2
1.5
>>> load_study(preset="serial2r-demo", overrides=["mechanism.a1=-2"])
Traceback (most recent call last):
...
samm.errors.ConfigError: mechanism.a1 = -2: must be positive
"""

from __future__ import annotations

import re
import tomllib
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from .._units import DEFAULT_UNIT, check_unit
from ..designs.build import BuildSettings
from ..errors import ConfigError
from ..mechanisms import mechanism_from_table
from ..workspaces.settings import ActuatorSettings, LinkSettings, WorkspaceSettings
from .model import _SCALARS, _SECTIONS, _TOP_KEYS, Study, _reference
from .presets import DEFAULT_PRESET, preset_names, preset_text

__all__ = ["DEFAULT_PRESET", "apply_override", "load_study", "preset_names", "preset_text",
           "read_study_text", "study_from_tables"]

# ----------------------------------------------------------------------------------------------
# Overrides
# ----------------------------------------------------------------------------------------------
_BARE_WORD = re.compile(r"^[A-Za-z_][A-Za-z0-9_\-]*$")


def _parse_value(key: str, text: str) -> object:
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except ValueError as exc:  # Python's limit on an integer's digits, beside TOML's errors
        if not isinstance(exc, tomllib.TOMLDecodeError):
            raise ConfigError(key, f"{text[:20]}... ({len(text)} characters)",
                              "is not a number samm can read (an integer of more than 4300"
                              " digits)") from None
        if _BARE_WORD.match(text.strip()):  # let `--set mechanism.elbow=down` mean the string
            return text.strip()
        raise ConfigError(key, text, "is not a valid TOML value (strings need quotes)") from None


def apply_override(tables: dict[str, Any], override: str) -> None:
    """Apply one ``section.key=VALUE`` override (VALUE in TOML syntax) to raw study tables."""
    if "=" not in override:
        raise ConfigError("--set", override, "must look like section.key=VALUE")
    dotted, text = override.split("=", 1)
    dotted = dotted.strip()
    parts = dotted.split(".")
    if not all(parts) or len(parts) > 2:
        raise ConfigError("--set", override, "must look like section.key=VALUE")
    value = _parse_value(dotted, text)
    if len(parts) == 1:
        if parts[0] not in _SCALARS:
            raise ConfigError(
                dotted, value, f"unknown key (top-level keys: {', '.join(_SCALARS)}; tables: "
                f"{', '.join(_SECTIONS)})"
            )
        tables[parts[0]] = value
        return
    section, key = parts
    if section not in _SECTIONS:
        tables_list = ", ".join(_SECTIONS)
        raise ConfigError(dotted, value, f"unknown table {section!r} (tables: {tables_list})")
    tables.setdefault(section, {})[key] = value


# ----------------------------------------------------------------------------------------------
# Loading
# ----------------------------------------------------------------------------------------------
def _read_toml(text: str, source: str) -> dict[str, Any]:
    try:
        return tomllib.loads(text)
    except ValueError as exc:  # TOML's errors, and Python's limit on an integer's digits
        raise ConfigError("", None, f"{source}: not valid TOML ({exc})") from None


_MAX_STUDY_BYTES = 16 * 1024 * 1024  # a study file is a few kB; more is not a study


def read_study_text(path: str | Path) -> str:
    """The text of a study file, checked: a regular file, UTF-8 (a BOM is allowed), no NUL.

    The file type is checked before the file is opened, so that a FIFO or a device never
    blocks the reading.

    Raises
    ------
    ConfigError
        Naming the path and the reason.
    """
    import os
    import stat

    p = Path(path)

    def fail(reason: str) -> ConfigError:
        return ConfigError("", None, f"cannot read study file {str(p)!r}: {reason}")

    try:
        info = os.stat(p)
    except (OSError, ValueError) as exc:  # ValueError: a NUL in the path
        raise fail(getattr(exc, "strerror", None) or str(exc)) from None
    if stat.S_ISDIR(info.st_mode):
        raise fail("is a directory")
    if not stat.S_ISREG(info.st_mode):
        kind = ("a FIFO" if stat.S_ISFIFO(info.st_mode) else
                "a device" if stat.S_ISCHR(info.st_mode) or stat.S_ISBLK(info.st_mode) else
                "a socket" if stat.S_ISSOCK(info.st_mode) else "not a regular file")
        raise fail(f"is {kind}, not a regular file" if kind.startswith("a ") else kind)
    if info.st_size > _MAX_STUDY_BYTES:
        raise fail(f"{info.st_size} bytes is too large for a study file"
                   f" (at most {_MAX_STUDY_BYTES})")
    try:
        with open(p, "rb") as f:
            data = f.read(_MAX_STUDY_BYTES + 1)
    except OSError as exc:
        raise fail(exc.strerror or str(exc)) from None
    if b"\0" in data:
        raise fail("a binary file, not TOML text (it holds NUL bytes)")
    try:
        return data.decode("utf-8-sig")  # a UTF-8 byte-order mark is text with a mark
    except UnicodeDecodeError as exc:
        raise fail(f"not UTF-8 text (byte {exc.start}: {data[exc.start]:#04x})") from None


def load_study(
    path: str | Path | None = None,
    *,
    preset: str | None = None,
    overrides: Iterable[str] = (),
) -> Study:
    """Load, override and validate a study.

    Parameters
    ----------
    path : str or Path, optional
        A study file (TOML).
    preset : str, optional
        A built-in preset name. With neither ``path`` nor ``preset``, the default preset
        (``harris2010``) is used; giving both is an error.
    overrides : iterable of str, or str
        ``section.key=VALUE`` strings (VALUE in TOML syntax), applied in order; one string is
        one override.

    Returns
    -------
    Study

    Raises
    ------
    ConfigError
        Naming the key and value of the first problem found, or the study file and why it
        cannot be read (missing, not a regular file, not UTF-8 text, binary).
    TypeError
        If ``overrides`` is neither a string nor an iterable of strings.
    """
    if isinstance(overrides, str):
        overrides = (overrides,)
    else:
        try:
            overrides = tuple(overrides)
        except TypeError:
            raise TypeError("overrides must be a string or an iterable of strings, got"
                            f" {type(overrides).__name__}") from None
    for override in overrides:
        if not isinstance(override, str):
            raise TypeError(f"each override must be a string, got {override!r}")
    if path is not None and preset is not None:
        raise ConfigError("", None, "give a study file or --preset, not both")
    if path is not None:
        p = Path(path)
        text = read_study_text(p)
        tables = _read_toml(text, str(p))
        default_name = p.stem
    else:
        name = preset or DEFAULT_PRESET
        tables = _read_toml(preset_text(name), f"preset {name}")
        default_name = name
    for override in overrides:
        apply_override(tables, override)
    return study_from_tables(tables, default_name=default_name)


def study_from_tables(tables: Mapping[str, Any], *, default_name: str = "study") -> Study:
    """Validate raw study tables (as read from TOML) into a :class:`Study`.

    Raises
    ------
    ConfigError
        Naming the key and value of the first problem found.
    """
    for key in tables:
        if key not in _TOP_KEYS:
            raise ConfigError(key, tables[key], f"unknown key (known: {', '.join(_TOP_KEYS)})")
    for section in _SECTIONS:
        if section in tables and not isinstance(tables[section], Mapping):
            raise ConfigError(section, tables[section], "must be a table")
    if "mechanism" not in tables:
        raise ConfigError("mechanism", None, "the study has no [mechanism] table")
    name = tables.get("name", default_name)
    if not isinstance(name, str) or not name.strip():
        raise ConfigError("name", name, "must be a non-empty string")
    description = tables.get("description", "")
    if not isinstance(description, str):
        raise ConfigError("description", description, "must be a string")
    unit = check_unit("unit", tables.get("unit", DEFAULT_UNIT))
    reference = _reference(tables.get("reference", ""))
    try:
        mechanism = mechanism_from_table(tables["mechanism"])
    except ConfigError as exc:
        raise exc.with_prefix("mechanism") from None
    workspace = WorkspaceSettings.from_table(tables.get("workspace", {}))
    actuators = None
    if "actuators" in tables:
        actuators = ActuatorSettings.from_table(tables["actuators"], mechanism)
        if workspace.actuator_limit is not None:
            raise ConfigError("workspace.actuator_limit", workspace.actuator_limit,
                              "is a deprecated alias of [actuators] limit: give only the"
                              " [actuators] table")
    build = BuildSettings.from_table(tables["build"]) if "build" in tables else None
    links = LinkSettings.from_table(tables["links"]) if "links" in tables else None
    # [design] and [selection] are validated by the Study, once (DesignSettings and
    # SelectionSettings: each key by one function).
    return Study(
        name=name,
        description=description,
        unit=unit,
        reference=reference,
        mechanism=mechanism,
        workspace=workspace,
        design=tables.get("design", {}),
        selection=tables.get("selection", {}),
        actuators=actuators,
        build=build,
        links=links,
    )
