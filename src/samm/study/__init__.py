"""Studies: the TOML schema, built-in presets, ``--set section.key=VALUE`` overrides and the
frozen, validated :class:`Study`.

- :mod:`samm.study.load`: reading a study (:func:`load_study`, :func:`study_from_tables`,
  :func:`apply_override`, the unit);
- :mod:`samm.study.presets`: the built-in presets (:func:`preset_names`, :func:`preset_text`);
- :mod:`samm.study.model`: the frozen :class:`Study`, which holds one frozen settings object per
  table, each validated once by the stage that owns it
  (:class:`~samm.workspaces.settings.WorkspaceSettings`,
  :class:`~samm.workspaces.settings.ActuatorSettings`, :class:`~samm.designs.DesignSettings`,
  :class:`~samm.selection.SelectionSettings`);
- :mod:`samm.study.write`: :func:`study_to_toml`;
- :mod:`samm.study.convert`: :func:`convert_study` (:meth:`Study.to_unit`), a study in another
  length unit, exactly.

Each name is imported on first use (:mod:`samm._lazy`).

Examples
--------
>>> from samm.study import load_study
>>> study = load_study(preset="serial2r-demo", overrides=["mechanism.a2=1.5"])
>>> study.mechanism.a2, study.search.strategy, study.selection.method
(1.5, 'grid', 'smart')
>>> load_study(preset="serial2r-demo", overrides=["mechanism.a1=-2"])
Traceback (most recent call last):
...
samm.errors.ConfigError: mechanism.a1 = -2: must be positive
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._lazy import lazy_exports

if TYPE_CHECKING:  # the same names for type checkers and the API reference (never run)
    from ..designs import DesignSettings
    from ..selection import SelectionSettings
    from ..workspaces.settings import ActuatorSettings, WorkspaceSettings
    from .convert import convert_study
    from .load import apply_override, load_study, read_study_text, study_from_tables
    from .model import Study, actuator_bounds, differing_keys
    from .presets import DEFAULT_PRESET, preset_names, preset_text
    from .write import study_to_toml

# Imported on first use (PEP 562, :mod:`samm._lazy`): the presets need none of the rest.
_WHERE = {
    "DEFAULT_PRESET": ".presets",
    "preset_names": ".presets",
    "preset_text": ".presets",
    "ActuatorSettings": "..workspaces.settings",
    "WorkspaceSettings": "..workspaces.settings",
    "DesignSettings": "..designs",
    "SelectionSettings": "..selection",
    "convert_study": ".convert",
    "apply_override": ".load",
    "load_study": ".load",
    "read_study_text": ".load",
    "study_from_tables": ".load",
    "Study": ".model",
    "actuator_bounds": ".model",
    "differing_keys": ".model",
    "study_to_toml": ".write",
}
__getattr__, __dir__ = lazy_exports(__name__, _WHERE)

__all__ = [
    "DEFAULT_PRESET",
    "ActuatorSettings",
    "DesignSettings",
    "SelectionSettings",
    "Study",
    "WorkspaceSettings",
    "actuator_bounds",
    "apply_override",
    "convert_study",
    "differing_keys",
    "load_study",
    "preset_names",
    "preset_text",
    "read_study_text",
    "study_from_tables",
    "study_to_toml",
]
