"""The resolved study: a frozen :class:`Study` of frozen settings, one per table.

A study file has top-level ``name``, ``description``, ``unit`` and, optionally, ``reference`` (a
published study to compare with, :mod:`samm.references`) and the tables ``[mechanism]``,
``[workspace]``, ``[actuators]`` (the actuators' effort limits, for the force layers, and their
encoders, rotors and current steps: :class:`samm.workspaces.settings.ActuatorSettings`),
``[links]`` (the links' masses, for the apparent mass at the handle:
:class:`samm.workspaces.settings.LinkSettings`), ``[build]`` (a built device's joint and link
sizes: :class:`samm.designs.build.BuildSettings`), ``[design]`` and ``[selection]``. ``unit``
is the study's length unit, one of ``in``, ``mm``, ``cm``, ``m`` (``in`` when absent): every
length of the study is in it — the mechanism's, the handle steps, the design steps, the
threshold T on det J (a length for the 3-RPR) and the thresholds on lengths and areas — and
every label says it. Angles are in degrees in the file. Every error names the key and the value
(:class:`samm.errors.ConfigError`).

Each table is validated once, by the settings class of the stage that owns it:
:class:`~samm.workspaces.settings.WorkspaceSettings` and
:class:`~samm.workspaces.settings.ActuatorSettings` (the workspace stage),
:class:`~samm.designs.DesignSettings` (the design space and the search) and
:class:`~samm.selection.SelectionSettings`; :class:`Study` holds them, and checks what spans
two tables (the actuators against the mechanism, the layers a selection names, the torque
layer's moment, the sweep's rectangle from the design's constraint).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from .._units import DEFAULT_UNIT, check_unit
from ..designs import DesignSettings, SearchSettings
from ..designs.build import BuildSettings
from ..errors import ConfigError
from ..maps.layers import check_mechanism_layers, haptic_layer_names
from ..references import reference, reference_names
from ..selection import SelectionSettings
from ..workspaces.settings import ActuatorSettings, LinkSettings, WorkspaceSettings

__all__ = ["Study", "actuator_bounds", "differing_keys"]

_SECTIONS = ("mechanism", "workspace", "actuators", "links", "build", "design", "selection")
_SCALARS = ("name", "description", "unit", "reference")
_TOP_KEYS = (*_SCALARS, *_SECTIONS)


@dataclass(frozen=True, kw_only=True)
class Study:
    """A resolved, validated study.

    Attributes
    ----------
    name : str
    description : str
    unit : str
        The study's length unit (one of ``in``, ``mm``, ``cm``, ``m``): every length, the
        threshold T and area thresholds are in it, and every label states it.
    reference : str or None
        The published study this one is compared with (a name of
        :func:`samm.references.reference_names`), or None: compared with nothing.
    mechanism : object
        The mechanism's geometry: a registered mechanism class's instance
        (:mod:`samm.mechanisms`).
    workspace : WorkspaceSettings
    design : DesignSettings
        The ``[design]`` table, validated for the mechanism (a table given here is validated
        into one: :meth:`DesignSettings.from_table <samm.designs.DesignSettings.from_table>`);
        it keeps the table as given, so that the study file and its hash round trip.
    selection : SelectionSettings
        The ``[selection]`` table, validated knowing ``workspace.layers`` (an objective or
        threshold may name their summaries, ``conditioning_min``, ...; a table given here is
        validated into one); it keeps the table as given, like ``design``.
    search : SearchSettings
        ``design.search``, the search keys of ``[design]`` (``strategy`` ``"grid"`` unless the
        study asks for a search); set from ``design``, not an argument.
    actuators : ActuatorSettings or None
        The ``[actuators]`` table (None: not given, the force layers take
        ``workspace.actuator_limit`` or 1). When given, ``workspace.actuator_limit`` is set
        from it (its per-actuator symmetric limits, :meth:`ActuatorSettings.symmetric`).
    links : LinkSettings or None
        The ``[links]`` table (the links' masses, for the apparent mass at the handle; None:
        not given, massless links).
    build : BuildSettings or None
        The ``[build]`` table (None: not given, the design is an exact linkage: joints are
        points and links segments, as in the thesis).
    """

    name: str
    description: str = ""
    unit: str = DEFAULT_UNIT
    reference: str | None = None
    mechanism: Any
    workspace: WorkspaceSettings = field(default_factory=WorkspaceSettings)
    design: DesignSettings = field(default_factory=dict)
    selection: SelectionSettings = field(default_factory=dict)
    actuators: ActuatorSettings | None = None
    build: BuildSettings | None = None
    links: LinkSettings | None = None
    search: SearchSettings = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        # What study_from_tables checks of a file, checked of a Study built in Python as well.
        if not isinstance(self.name, str) or not self.name.strip():
            raise ConfigError("name", self.name, "must be a non-empty string")
        if not isinstance(self.description, str):
            raise ConfigError("description", self.description, "must be a string")
        object.__setattr__(self, "unit", check_unit("unit", self.unit))
        if self.reference is not None:
            object.__setattr__(self, "reference", _reference(self.reference))
        if not isinstance(self.workspace, WorkspaceSettings):
            raise ConfigError("workspace", self.workspace, "must be a WorkspaceSettings")
        if not (hasattr(self.mechanism, "to_table") and hasattr(self.mechanism, "type")):
            raise ConfigError("mechanism", self.mechanism,
                              "must be a mechanism's geometry (e.g. samm.Rpr3)")
        for key in ("design", "selection"):
            value = getattr(self, key)
            if not isinstance(value, Mapping | (DesignSettings if key == "design"
                                                 else SelectionSettings)):
                raise ConfigError(key, value, "must be a table (a dict)")
        _check_study_actuators(self)
        if self.links is not None and not isinstance(self.links, LinkSettings):
            raise ConfigError("links", self.links, "must be a LinkSettings")
        if self.build is not None and not isinstance(self.build, BuildSettings):
            raise ConfigError("build", self.build, "must be a BuildSettings")
        _set_build_layer(self)
        object.__setattr__(self, "design", _design(self.design, self.mechanism))
        object.__setattr__(self, "selection", _selection(
            self.selection, self.workspace.layers, bool(getattr(self.mechanism, "spatial",
                                                                 False))))
        object.__setattr__(self, "search", self.design.search)
        _check_study_layers(self)
        _set_haptic_inputs(self)
        _check_study_reference(self)
        _set_sweep_rectangle(self)

    def to_unit(self, unit: str) -> Study:
        """This study with every length, area, threshold, design range and margin in ``unit``
        (``"in"``, ``"mm"``, ``"cm"``, ``"m"``), converted exactly: :func:`samm.study.convert_study`
        (its docstring lists each key scaled).

        Examples
        --------
        >>> from samm.study import load_study
        >>> load_study(preset="rrr3-demo").to_unit("mm").mechanism.l1
        101.6
        """
        from .convert import convert_study

        return convert_study(self, unit)

    @property
    def selection_settings(self) -> SelectionSettings:
        """Deprecated: :attr:`selection` itself (a :class:`samm.selection.SelectionSettings`)."""
        return self.selection

    # -- notebooks ---------------------------------------------------------------------------
    def plot(self, ax=None, pose=None):
        """The study's mechanism drawn at ``pose`` (default: a pose inside its reach,
        :meth:`samm.mechanisms.base.MechanismBase.default_pose`), labelled in :attr:`unit`.
        Returns the matplotlib axes."""
        return self.mechanism.plot(ax, pose, unit=self.unit)

    def _repr_html_(self) -> str:
        """A notebook's display: the mechanism's parameters in the study's unit and its
        drawing."""
        from .._display import mechanism_html

        return mechanism_html(self.mechanism, self.unit,
                              title=f"Study {self.name!r} ({self.unit}): {self.description}")

    def to_dict(self) -> dict[str, object]:
        """The study as nested tables, ready for TOML or JSON (angles in degrees).

        ``reference`` appears only when the study declares one.
        """
        head = {"name": self.name, "description": self.description, "unit": self.unit}
        if self.reference is not None:
            head["reference"] = self.reference
        workspace = self.workspace.to_table()
        if self.build is not None and self.build.link_width is not None:
            # the clearance layer is the [build] table's (_set_build_layer), not a given layer
            workspace["layers"] = [n for n in workspace.get("layers", []) if n != "clearance"]
            if not workspace["layers"]:
                del workspace["layers"]
        if self.actuators is not None:  # the limits are the [actuators] table's, not an alias
            workspace.pop("actuator_limit", None)
        return {
            **head,
            "mechanism": self.mechanism.to_table(),
            "workspace": workspace,
            # only when given, so that a study without it keeps its table (and run hash)
            **({"actuators": self.actuators.to_table()} if self.actuators is not None else {}),
            **({"links": self.links.to_table()} if self.links is not None else {}),
            **({"build": self.build.to_table()} if self.build is not None else {}),
            "design": self.design.to_table(),
            "selection": self.selection.given_table(),
        }



def _design(value: DesignSettings | Mapping, mechanism) -> DesignSettings:
    """``design`` validated for ``mechanism``: settings validated for it kept as they are, a
    table (or settings of another mechanism) validated, once."""
    if isinstance(value, DesignSettings):
        if value.mechanism is mechanism or value.mechanism == mechanism:
            return value
        value = value.table
    return DesignSettings.from_table(value, mechanism)


def _selection(value: SelectionSettings | Mapping, layers: tuple[str, ...],
               spatial: bool = False) -> SelectionSettings:
    """``selection`` validated knowing the study's ``layers`` and whether its mechanism is
    spatial (the 3-D characteristics): settings validated for them kept as they are, a table
    (or other settings) validated, once."""
    if isinstance(value, SelectionSettings):
        if value.layers == tuple(layers) and value.spatial == spatial:
            return value
        value = value.given_table()
    return SelectionSettings.from_table(value, layers=layers, spatial=spatial)


def _check_study_actuators(study) -> None:
    """A Study's ``actuators`` fit its mechanism and set ``workspace.actuator_limit``."""
    from dataclasses import replace

    act = study.actuators
    if act is None:
        return
    if not isinstance(act, ActuatorSettings):
        raise ConfigError("actuators", act, "must be an ActuatorSettings")
    n = len(study.mechanism.actuators)
    if act.n != n:
        raise ConfigError("actuators.limit", act.limit, f"is for {act.n} actuators; the"
                          f" {study.mechanism.type} has {n}")
    sym = act.symmetric()
    value = sym[0] if len(set(sym)) == 1 else sym  # one shared limit stays one number
    if study.workspace.actuator_limit != value:
        object.__setattr__(study, "workspace", replace(study.workspace, actuator_limit=value))


def _check_study_reference(study) -> None:
    """A published reference compares only with a study of the mechanism it studies."""
    if study.reference is None:
        return
    ref = reference(study.reference)
    if ref.mechanism != study.mechanism.type:
        raise ConfigError("reference", study.reference,
                          f"is a study of the {ref.mechanism} ({ref.label}); this study's"
                          f" mechanism is the {study.mechanism.type}: its counts would mean"
                          ' nothing here (reference = "" for none)')


def _check_study_layers(study) -> None:
    """The ``torque`` layer and a required torque need a handle wrench with a moment."""
    if len(study.mechanism.wrench) < 3 and study.workspace.required_torque is not None:
        raise ConfigError("workspace.required_torque", study.workspace.required_torque,
                          f"the {study.mechanism.type} has no moment at the handle")
    check_mechanism_layers(study.mechanism, study.workspace.layers, "workspace.layers")


# issue 28: what each haptic layer needs, in words (the keys that give it)
_HAPTIC_NEEDS = {
    "resolution": "actuators.encoder_cpr",
    "force_resolution": "actuators.torque_constant and actuators.current_step",
    "inertia": "a [links] table or actuators.rotor_inertia",
}


def _set_haptic_inputs(study) -> None:
    """``workspace.haptic_inputs`` from the study's ``[actuators]`` and ``[links]`` tables when
    it names a haptic layer (:func:`samm.workspaces.haptic.haptic_constants`' order: the joint
    count steps, effort steps and joint-side rotor inertias, the mass per length and the handle
    mass; 0 where not given), else None; a haptic layer without its inputs is a ConfigError
    naming ``workspace.layers`` and the missing key."""
    layers = haptic_layer_names(study.workspace.layers)
    values = None
    if layers:
        from ..mechanisms.haptics import count_steps, force_steps

        mech, act, links = study.mechanism, study.actuators, study.links
        n = len(mech.actuators)
        r = act.ratios() if act is not None else (1.0,) * n
        get = (lambda key: act.per_actuator(key)) if act is not None else (lambda key: None)
        cpr, kt, di = get("encoder_cpr"), get("torque_constant"), get("current_step")
        rotor = get("rotor_inertia")
        have = {"resolution": cpr is not None,
                "force_resolution": kt is not None and di is not None,
                "inertia": links is not None or rotor is not None}
        for name in layers:
            if not have[name]:
                raise ConfigError("workspace.layers", list(study.workspace.layers),
                                  f"the {name} layer needs {_HAPTIC_NEEDS[name]}")
        pad = [0.0] * (3 - n)
        steps = list(count_steps(mech, cpr, r)) if cpr is not None else [0.0] * n
        efforts = list(force_steps(mech, kt, di, r)) if have["force_resolution"] else [0.0] * n
        inertia = ([float(i * k * k) for i, k in zip(rotor, r, strict=True)]
                   if rotor is not None else [0.0] * n)
        values = tuple(float(v) for v in (
            *steps, *pad, *efforts, *pad, *inertia, *pad,
            links.mass_per_length if links is not None else 0.0,
            links.handle_mass if links is not None else 0.0))
    if study.workspace.haptic_inputs != values:
        object.__setattr__(study, "workspace",
                           dataclasses.replace(study.workspace, haptic_inputs=values))


def actuator_bounds(study) -> list[list[float]] | float:
    """The statics' ``limit`` of a study: its actuators' joint-side ``[min, max]`` pairs, else
    ``workspace.actuator_limit`` (a number or one per actuator), else 1."""
    if study.actuators is not None:
        return study.actuators.pairs()
    limit = study.workspace.actuator_limit
    if limit is None:
        return 1.0
    return list(limit) if isinstance(limit, tuple) else limit



def _set_build_layer(study: Study) -> None:
    """A ``[build]`` table with ``link_width`` maps the ``clearance`` layer (issue 28): its
    workspace minimum ``clearance_min`` is the links' clearance the sweep checks. Added after
    the given layers; :meth:`Study.to_dict` leaves it out again (the table implies it)."""
    if study.build is None or study.build.link_width is None:
        return
    if "clearance" not in study.workspace.layers:
        object.__setattr__(study, "workspace", dataclasses.replace(
            study.workspace, layers=(*study.workspace.layers, "clearance")))


def _set_sweep_rectangle(study: Study) -> None:
    """``workspace.rectangle`` from ``design.constraints.workspace_rect`` (None without it), so
    that the sweep computes the rectangle scale only when the study asks for it."""
    rect = study.search.constraints.get("workspace_rect")
    if study.workspace.rectangle != rect:
        object.__setattr__(study, "workspace",
                           dataclasses.replace(study.workspace, rectangle=rect))




def _reference(value: object) -> str | None:
    """Validate ``reference``: a known reference's name, or ``""`` (none)."""
    known = reference_names()
    if not isinstance(value, str) or (value and value not in known):
        raise ConfigError("reference", value, f"unknown reference (known: {', '.join(known)};"
                                              ' "" for none)')
    return value or None


def differing_keys(study: Study, other: Study) -> list[str]:
    """The dotted keys (``workspace.h_step``) whose values differ between two studies, in the
    order of ``study``'s tables, then ``other``'s; ``name`` and ``description`` are ignored.

    Examples
    --------
    >>> from samm.study import load_study
    >>> differing_keys(load_study(overrides=["workspace.h_step=0.3", "name='x'"]), load_study())
    ['workspace.h_step']
    """
    def flat(data: Mapping[str, Any]) -> dict[str, object]:
        out = {}
        for key, value in data.items():
            if key in ("name", "description"):
                continue
            if key in _SECTIONS and isinstance(value, Mapping):
                out.update({f"{key}.{k}": v for k, v in value.items()})
            else:
                out[key] = value
        return out

    a, b = flat(study.to_dict()), flat(other.to_dict())
    keys = [*a, *(k for k in b if k not in a)]
    return [k for k in keys if a.get(k, _MISSING) != b.get(k, _MISSING)]


_MISSING = object()

