"""Studies: the TOML schema, built-in presets, ``--set section.key=VALUE`` overrides and the
frozen, validated :class:`Study`.

- :mod:`samm.study.load`: reading a study (:func:`load_study`, :func:`study_from_tables`,
  :func:`apply_override`, the presets, the unit);
- :mod:`samm.study.model`: the frozen :class:`Study`, which holds one frozen settings object per
  table, each validated once by the stage that owns it
  (:class:`~samm.workspaces.settings.WorkspaceSettings`,
  :class:`~samm.workspaces.settings.ActuatorSettings`, :class:`~samm.designs.DesignSettings`,
  :class:`~samm.selection.SelectionSettings`);
- :mod:`samm.study.write`: :func:`study_to_toml`.

Examples
--------
>>> study = load_study(preset="serial2r-demo", overrides=["mechanism.a2=1.5"])
>>> study.mechanism.a2, study.search.strategy, study.selection.method
(1.5, 'grid', 'smart')
>>> load_study(preset="serial2r-demo", overrides=["mechanism.a1=-2"])
Traceback (most recent call last):
...
samm.errors.ConfigError: mechanism.a1 = -2: must be positive
"""

from __future__ import annotations

from ..designs import DesignSettings
from ..selection import SelectionSettings
from ..workspaces.settings import ActuatorSettings, WorkspaceSettings
from .load import (
    DEFAULT_PRESET,
    apply_override,
    load_study,
    preset_names,
    preset_text,
    read_study_text,
    study_from_tables,
)
from .model import Study, actuator_bounds, differing_keys
from .write import study_to_toml

__all__ = [
    "DEFAULT_PRESET",
    "ActuatorSettings",
    "DesignSettings",
    "SelectionSettings",
    "Study",
    "WorkspaceSettings",
    "actuator_bounds",
    "apply_override",
    "differing_keys",
    "load_study",
    "preset_names",
    "preset_text",
    "read_study_text",
    "study_from_tables",
    "study_to_toml",
]
