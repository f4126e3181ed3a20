"""The built-in presets: their names and TOML texts (samm/presets/*.toml).

This module imports nothing of samm's computing, so ``samm preset list`` and ``samm preset
show`` start in the time Python does.

Examples
--------
>>> "harris2010" in preset_names()
True
>>> preset_text("serial2r-demo").count("[mechanism]")
1
"""

from __future__ import annotations

from importlib import resources

from ..errors import ConfigError

__all__ = ["DEFAULT_PRESET", "preset_names", "preset_text"]

DEFAULT_PRESET = "harris2010"


def preset_names() -> list[str]:
    """Names of the built-in presets."""
    files = resources.files("samm").joinpath("presets").iterdir()
    return sorted(p.name[:-5] for p in files if p.name.endswith(".toml"))


def preset_text(name: str) -> str:
    """The TOML text of a built-in preset.

    Raises
    ------
    ConfigError
        If there is no such preset.
    """
    if name not in preset_names():
        available = ", ".join(preset_names())
        raise ConfigError("preset", name, f"no such preset (available: {available})")
    return resources.files("samm").joinpath("presets", f"{name}.toml").read_text("utf-8")
