"""Deprecated: the study loader moved to :mod:`samm.study`; this module re-exports its public
names so that older imports (``from samm.config import load_study``) keep working.

Use :mod:`samm.study` (:func:`~samm.study.load_study`, :class:`~samm.study.Study`, ...);
:class:`~samm.workspaces.settings.WorkspaceSettings` and
:class:`~samm.workspaces.settings.ActuatorSettings` belong to the workspace stage.

Examples
--------
>>> study = load_study(preset="serial2r-demo", overrides=["mechanism.a2=1.5"])
>>> study.mechanism.a2
1.5
"""

from __future__ import annotations

from .study import (
    DEFAULT_PRESET,
    ActuatorSettings,
    Study,
    WorkspaceSettings,
    actuator_bounds,
    apply_override,
    differing_keys,
    load_study,
    preset_names,
    preset_text,
    read_study_text,
    study_from_tables,
    study_to_toml,
)

__all__ = [
    "DEFAULT_PRESET",
    "ActuatorSettings",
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
