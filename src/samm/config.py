"""Study files: TOML schema, built-in presets and ``--set section.key=VALUE`` overrides.

A study file has top-level ``name``, ``description``, ``unit`` and, optionally, ``reference`` (a
published study to compare with, :mod:`samm.references`) and the tables ``[mechanism]``,
``[workspace]``, ``[actuators]`` (the actuators' effort limits, for the force layers:
:class:`ActuatorSettings`), ``[design]`` and ``[selection]``. ``unit`` is the study's length
unit, one of ``in``, ``mm``, ``cm``, ``m`` (``in`` when absent): every length of the study is in
it — the mechanism's, the handle steps, the design steps, the threshold T on det J (a length for
the 3-RPR) and the thresholds on lengths and areas — and every label says it. Angles are in
degrees in the file. Every error names the key and the value (:class:`samm.errors.ConfigError`).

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

import copy
import dataclasses
import math
import re
import tomllib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from ._checks import finite_number, positive_number
from ._units import DEFAULT_UNIT, check_unit, tidy_degrees
from .errors import ConfigError
from .maps.layers import check_layer_names, check_layer_options, layer_option_names
from .mechanisms import mechanism_from_table
from .optimizers.settings import SearchSettings, rectangle_pair
from .references import reference_names
from .selection import SelectionSettings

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
    "study_to_toml",
]

DEFAULT_PRESET = "harris2010"
_SECTIONS = ("mechanism", "workspace", "actuators", "design", "selection")
_SCALARS = ("name", "description", "unit", "reference")
_TOP_KEYS = (*_SCALARS, *_SECTIONS)


def _check_keys(section: str, table: Mapping[str, object], known: Iterable[str]) -> None:
    known = tuple(known)
    for key in table:
        if key not in known:
            raise ConfigError(
                f"{section}.{key}", table[key], f"unknown key (known keys: {', '.join(known)})"
            )


@dataclass(frozen=True, kw_only=True)
class WorkspaceSettings:
    """How a design's manipulability map is sampled (method.md §2.2); angles in radians,
    lengths in the study's unit.

    Attributes
    ----------
    h_step : float
        Handle grid step of the design sweep (thesis: 1.76, a step in its length unit like its
        Q and R steps; method.md §2.2).
    final_h_step : float
        Handle grid step of the final characterization (thesis: 0.30 in).
    phi_min, phi_max, phi_step : float
        Orientation range sampled from phi_min to phi_max in steps of phi_step (radians).
    threshold : float
        Ill-conditioning threshold T on |det J|, in det J's unit (a length for the 3-RPR;
        thesis: 0.1 in).
    layers : tuple of str
        Extra map layers to compute and summarize per workspace
        (:func:`samm.maps.layers.extra_layers`, e.g. ``("conditioning",)``); none by default.
    characteristic_length : float or None
        The length L dividing the 3-RPR Jacobian's phi column for the ``conditioning`` layer,
        in the study's length unit; None: the mechanism's default
        (:func:`samm.mechanisms.rpr3.characteristic_length`).
    actuator_limit : float, tuple of float, or None
        The limit |tau_i| <= actuator_limit of every actuator for the ``force`` and ``torque``
        layers (N for prismatic, N times the length unit for revolute actuators), or one limit
        per actuator (a study's ``[actuators]`` table sets it: :class:`ActuatorSettings`); None:
        1, the force per unit actuator effort. In a study file, ``[workspace] actuator_limit``
        is a deprecated alias of ``[actuators] limit`` (one number; still read and written
        back as given).
    required_force, required_torque : float or None
        The wrench the ``wrench`` layer requires everywhere (N, and N times the length unit for
        mechanisms with a moment at the handle): its ``wrench_area`` is the area of a
        workspace where every force up to required_force in any direction, with every moment
        up to required_torque, is available at every orientation. None: 0.
    rectangle : (float, float) or None
        The prescribed ``(W, H)`` rectangle whose scale the sweep computes per workspace
        (:mod:`samm.workspaces.rectangle`; a candidate column when set). Not a
        ``[workspace]`` key: a :class:`Study` sets it from ``design.constraints.workspace_rect``
        (None without it), and :meth:`to_table` leaves it out.
    """

    h_step: float = 1.76
    final_h_step: float = 0.30
    phi_min: float = math.radians(0.1)
    phi_max: float = math.radians(90.1)
    phi_step: float = math.radians(1.0)
    threshold: float = 0.1
    layers: tuple[str, ...] = ()
    characteristic_length: float | None = None
    actuator_limit: float | tuple[float, ...] | None = None
    required_force: float | None = None
    required_torque: float | None = None
    rectangle: tuple[float, float] | None = None

    def __post_init__(self):
        # Checked here too, so that a WorkspaceSettings built in Python is as valid as one read
        # from a file (from_table checks the file's values, in degrees, first).
        for key in ("h_step", "final_h_step", "phi_step"):
            object.__setattr__(self, key, positive_number(f"workspace.{key}", getattr(self, key)))
        for key in ("phi_min", "phi_max", "threshold"):
            object.__setattr__(self, key, finite_number(f"workspace.{key}", getattr(self, key)))
        if self.threshold < 0:
            raise ConfigError("workspace.threshold", self.threshold, "must not be negative")
        if self.phi_min > self.phi_max:
            raise ConfigError("workspace.phi_min", self.phi_min,
                              f"must not exceed workspace.phi_max ({self.phi_max:g}, radians)")
        if isinstance(self.layers, str):
            raise ConfigError("workspace.layers", self.layers,
                              'must be a list of layer names like ["conditioning"]')
        object.__setattr__(self, "layers", check_layer_names(self.layers, "workspace.layers"))
        try:
            options = check_layer_options(self.layer_options())
        except ConfigError as exc:
            raise exc.with_prefix("workspace") from None
        for key, value in options.items():
            object.__setattr__(self, key, value)
        if "wrench" in self.layers and self.required_force is None and \
                self.required_torque is None:
            raise ConfigError("workspace.layers", list(self.layers), "the wrench layer needs"
                              " workspace.required_force and/or workspace.required_torque")
        if self.rectangle is not None:
            object.__setattr__(self, "rectangle",
                               rectangle_pair(self.rectangle, "workspace.rectangle"))

    def layer_options(self) -> dict[str, float | tuple[float, ...] | None]:
        """The layer options (:attr:`samm.maps.layers.Layer.options`) this study sets, by name
        (an option not set takes its layer's default)."""
        return {key: getattr(self, key) for key in layer_option_names()
                if getattr(self, key) is not None}

    _DEGREES = ("phi_min", "phi_max", "phi_step")

    @classmethod
    def from_table(cls, table: Mapping[str, object]) -> WorkspaceSettings:
        """Validate a ``[workspace]`` table (angles in degrees)."""
        known = ("h_step", "final_h_step", "phi_min", "phi_max", "phi_step", "threshold",
                 "layers", "characteristic_length", "actuator_limit", "required_force",
                 "required_torque")
        _check_keys("workspace", table, known)
        kw: dict[str, Any] = {}
        for key in ("h_step", "final_h_step", "phi_step"):
            if key in table:
                kw[key] = positive_number(f"workspace.{key}", table[key])
        for key in ("phi_min", "phi_max"):
            if key in table:
                kw[key] = finite_number(f"workspace.{key}", table[key])
        if "threshold" in table:
            t = finite_number("workspace.threshold", table["threshold"])
            if t < 0:
                raise ConfigError("workspace.threshold", table["threshold"], "must not be negative")
            kw["threshold"] = t
        for key in cls._DEGREES:
            if key in kw:
                kw[key] = math.radians(kw[key])
        if "layers" in table:
            layers = table["layers"]
            if not isinstance(layers, list | tuple):
                raise ConfigError("workspace.layers", layers, 'must be a list of layer names like'
                                  ' ["conditioning"]')
            kw["layers"] = tuple(layers)
        if "characteristic_length" in table:
            kw["characteristic_length"] = positive_number("workspace.characteristic_length",
                                                          table["characteristic_length"])
        if "actuator_limit" in table:
            kw["actuator_limit"] = positive_number("workspace.actuator_limit",
                                                   table["actuator_limit"])
        for key in ("required_force", "required_torque"):
            if key in table:
                kw[key] = positive_number(f"workspace.{key}", table[key])
        phi_min = kw.get("phi_min", cls.phi_min)
        phi_max = kw.get("phi_max", cls.phi_max)
        if phi_min > phi_max:
            raise ConfigError(
                "workspace.phi_min", math.degrees(phi_min),
                f"must not exceed workspace.phi_max ({math.degrees(phi_max):g})",
            )
        return cls(**kw)

    def to_table(self) -> dict[str, object]:
        """The settings as a ``[workspace]`` table (angles in degrees)."""
        return {
            "h_step": self.h_step,
            "final_h_step": self.final_h_step,
            "phi_min": tidy_degrees(self.phi_min),
            "phi_max": tidy_degrees(self.phi_max),
            "phi_step": tidy_degrees(self.phi_step),
            "threshold": self.threshold,
            # Only when set, so that a study without layers keeps its table (and run hash).
            **({"layers": list(self.layers)} if self.layers else {}),
            **({"characteristic_length": self.characteristic_length}
               if self.characteristic_length is not None else {}),
            # Only when set, like the layers, so that existing runs keep their hash.
            **({"actuator_limit": (list(self.actuator_limit)
                                   if isinstance(self.actuator_limit, tuple)
                                   else self.actuator_limit)}
               if self.actuator_limit is not None else {}),
            **{key: getattr(self, key) for key in ("required_force", "required_torque")
               if getattr(self, key) is not None},
        }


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
    design : dict
        The ``[design]`` table as given (validated by the design-space stage).
    selection : dict
        The ``[selection]`` table as given, validated (:attr:`selection_settings` is it with
        every default filled in), knowing ``workspace.layers`` (an objective or threshold may
        name their summaries, ``conditioning_min``, ...); kept as given so that the study file
        and its hash round trip.
    actuators : ActuatorSettings or None
        The ``[actuators]`` table (None: not given, the force layers take
        ``workspace.actuator_limit`` or 1). When given, ``workspace.actuator_limit`` is set
        from it (its per-actuator symmetric limits, :meth:`ActuatorSettings.symmetric`).
    """

    name: str
    description: str = ""
    unit: str = DEFAULT_UNIT
    reference: str | None = None
    mechanism: Any
    workspace: WorkspaceSettings = field(default_factory=WorkspaceSettings)
    design: dict = field(default_factory=dict)
    selection: dict = field(default_factory=dict)
    actuators: ActuatorSettings | None = None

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
            if not isinstance(getattr(self, key), Mapping):
                raise ConfigError(key, getattr(self, key), "must be a table (a dict)")
        _check_study_actuators(self)
        _check_study_layers(self)
        _set_sweep_rectangle(self)

    @property
    def search(self):
        """The search keys of ``[design]`` as :class:`samm.optimizers.SearchSettings`
        (``strategy`` ``"grid"`` unless the study asks for a search)."""
        return search_settings(self.design, self.mechanism)

    @property
    def selection_settings(self) -> SelectionSettings:
        """The ``[selection]`` table as :class:`samm.selection.SelectionSettings`."""
        return SelectionSettings.from_table(self.selection, layers=self.workspace.layers)

    def to_dict(self) -> dict[str, object]:
        """The study as nested tables, ready for TOML or JSON (angles in degrees).

        ``reference`` appears only when the study declares one.
        """
        head = {"name": self.name, "description": self.description, "unit": self.unit}
        if self.reference is not None:
            head["reference"] = self.reference
        workspace = self.workspace.to_table()
        if self.actuators is not None:  # the limits are the [actuators] table's, not an alias
            workspace.pop("actuator_limit", None)
        return {
            **head,
            "mechanism": self.mechanism.to_table(),
            "workspace": workspace,
            # only when given, so that a study without it keeps its table (and run hash)
            **({"actuators": self.actuators.to_table()} if self.actuators is not None else {}),
            "design": copy.deepcopy(self.design),
            "selection": copy.deepcopy(self.selection),
        }


# ----------------------------------------------------------------------------------------------
# [actuators] (issue 15): the actuators' effort limits and transmissions
# ----------------------------------------------------------------------------------------------
def _numbers(key: str, value: object, n: int, what: str) -> tuple[float, ...]:
    """One positive number for all ``n`` actuators, or a list of ``n``; as an n-tuple."""
    if isinstance(value, list | tuple):
        if len(value) != n:
            raise ConfigError(key, value, f"must give {n} {what} (one per actuator) or one"
                              " number for all")
        return tuple(positive_number(key, v) for v in value)
    return (positive_number(key, value),) * n


@dataclass(frozen=True)
class ActuatorSettings:
    """The ``[actuators]`` table: each actuator's effort limits, for the force layers.

    Parameters
    ----------
    limit : float, list of float, or list of [min, max] pairs
        The actuator's effort limits at the motor: one number L for every actuator
        (-L <= tau <= L), one number per actuator, or one ``[min, max]`` pair per actuator
        (min < 0 < max), in N for a prismatic and N times the study's length unit for a
        revolute actuator. Default 1: the capability per unit actuator effort.
    transmission : float or list of float
        Each actuator's transmission ratio r > 0 (a gear or capstan: the joint's effort is r
        times the motor's), one number for all or one per actuator; default (None) 1, direct
        drive.
    n : int
        The number of actuators of the study's mechanism (validated against).

    Attributes
    ----------
    lo, hi : tuple of float
        The joint-side limits of each actuator, ``r_i min_i`` and ``r_i max_i``.

    Notes
    -----
    The isotropic force and torque use each actuator's symmetric part ``min(hi_i, -lo_i)``
    (:meth:`symmetric`): a force available in every direction needs both senses of every
    actuator. ``samm force``'s per-direction maximum and force polygon use ``lo``/``hi``.

    Examples
    --------
    >>> a = ActuatorSettings(limit=[[-2.0, 4.0], [-3.0, 1.0], [-5, 5]], transmission=2.0, n=3)
    >>> a.lo, a.hi, a.symmetric()
    ((-4.0, -6.0, -10.0), (8.0, 2.0, 10.0), (4.0, 2.0, 10.0))
    """

    limit: object = 1.0
    transmission: object = None
    n: int = 1
    lo: tuple[float, ...] = field(init=False, repr=False)
    hi: tuple[float, ...] = field(init=False, repr=False)

    def __post_init__(self):
        n = self.n
        if not isinstance(n, int) or isinstance(n, bool) or n < 1:
            raise ValueError(f"ActuatorSettings: n = {n!r} must be a positive integer")
        limit = self.limit
        key = "actuators.limit"
        if isinstance(limit, list | tuple):
            pairs = [isinstance(v, list | tuple) for v in limit]
            if any(pairs) and not all(pairs):
                raise ConfigError(key, limit, "must be one number, one number per actuator or"
                                  " one [min, max] pair per actuator, not a mix")
            if limit and all(pairs):
                if len(limit) != n:
                    raise ConfigError(key, limit, f"must give {n} [min, max] pairs (one per"
                                      " actuator)")
                lo, hi = [], []
                for pair in limit:
                    if len(pair) != 2:
                        raise ConfigError(key, limit, f"{list(pair)!r} is not a [min, max]"
                                          " pair")
                    a, b = (finite_number(key, v) for v in pair)
                    if not a < 0.0 < b:
                        raise ConfigError(key, limit, f"the pair {[a, b]!r} must have min < 0"
                                          " < max (the actuator must push and pull)")
                    lo.append(a)
                    hi.append(b)
            else:
                hi = list(_numbers(key, limit, n, "limits"))
                lo = [-v for v in hi]
        else:
            hi = list(_numbers(key, limit, n, "limits"))
            lo = [-v for v in hi]
        ratio = _numbers("actuators.transmission",
                         1.0 if self.transmission is None else self.transmission, n, "ratios")
        object.__setattr__(self, "lo", tuple(r * v for r, v in zip(ratio, lo, strict=True)))
        object.__setattr__(self, "hi", tuple(r * v for r, v in zip(ratio, hi, strict=True)))

    @classmethod
    def from_table(cls, table: Mapping[str, object], mechanism) -> ActuatorSettings:
        """Validate an ``[actuators]`` table for ``mechanism`` (its ``actuators`` count)."""
        _check_keys("actuators", table, ("limit", "transmission"))
        n = len(mechanism.actuators)
        return cls(limit=copy.deepcopy(table.get("limit", 1.0)),
                   transmission=copy.deepcopy(table.get("transmission")), n=n)

    def to_table(self) -> dict[str, object]:
        """The table as given (so that the study file and its hash round trip)."""
        def plain(v):
            return [plain(x) for x in v] if isinstance(v, list | tuple) else v
        out = {"limit": plain(self.limit)}
        if self.transmission is not None:
            out["transmission"] = plain(self.transmission)
        return out

    def symmetric(self) -> tuple[float, ...]:
        """Each actuator's symmetric joint-side limit ``min(hi_i, -lo_i)``: what the isotropic
        force and torque use (the kernels' ``actuator_limit``)."""
        return tuple(min(h, -lo) for lo, h in zip(self.lo, self.hi, strict=True))

    def pairs(self) -> list[list[float]]:
        """The joint-side ``[min, max]`` pair of each actuator (the statics' ``limit``)."""
        return [[lo, h] for lo, h in zip(self.lo, self.hi, strict=True)]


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


def _check_study_layers(study) -> None:
    """The ``torque`` layer and a required torque need a handle wrench with a moment."""
    if len(study.mechanism.wrench) < 3 and study.workspace.required_torque is not None:
        raise ConfigError("workspace.required_torque", study.workspace.required_torque,
                          f"the {study.mechanism.type} has no moment at the handle")
    if "torque" in study.workspace.layers and len(study.mechanism.wrench) < 3:
        raise ConfigError("workspace.layers", list(study.workspace.layers),
                          f"the torque layer needs a moment at the handle; the"
                          f" {study.mechanism.type}'s wrench is"
                          f" ({', '.join(c.name for c in study.mechanism.wrench)})")


def actuator_bounds(study) -> list[list[float]] | float:
    """The statics' ``limit`` of a study: its actuators' joint-side ``[min, max]`` pairs, else
    ``workspace.actuator_limit`` (a number or one per actuator), else 1."""
    if study.actuators is not None:
        return study.actuators.pairs()
    limit = study.workspace.actuator_limit
    if limit is None:
        return 1.0
    return list(limit) if isinstance(limit, tuple) else limit


# ----------------------------------------------------------------------------------------------
# Presets
# ----------------------------------------------------------------------------------------------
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


# ----------------------------------------------------------------------------------------------
# Overrides
# ----------------------------------------------------------------------------------------------
_BARE_WORD = re.compile(r"^[A-Za-z_][A-Za-z0-9_\-]*$")


def _parse_value(key: str, text: str) -> object:
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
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
    except tomllib.TOMLDecodeError as exc:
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
    """Validate raw study tables (as read from TOML) into a :class:`Study`."""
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
    from .designs import validate_design_table

    validate_design_table(tables.get("design", {}), mechanism.type)
    search_settings(tables.get("design", {}), mechanism)
    SelectionSettings.from_table(tables.get("selection", {}), layers=workspace.layers)
    return Study(
        name=name,
        description=description,
        unit=unit,
        reference=reference,
        mechanism=mechanism,
        workspace=workspace,
        design=copy.deepcopy(dict(tables.get("design", {}))),
        selection=copy.deepcopy(dict(tables.get("selection", {}))),
        actuators=actuators,
    )


def _set_sweep_rectangle(study: Study) -> None:
    """``workspace.rectangle`` from ``design.constraints.workspace_rect`` (None without it), so
    that the sweep computes the rectangle scale only when the study asks for it."""
    constraints = study.design.get("constraints", {})
    rect = None
    if isinstance(constraints, Mapping) and "workspace_rect" in constraints:
        rect = rectangle_pair(constraints["workspace_rect"], "design.constraints.workspace_rect")
    if study.workspace.rectangle != rect:
        object.__setattr__(study, "workspace",
                           dataclasses.replace(study.workspace, rectangle=rect))


def search_settings(design: Mapping[str, Any], mechanism) -> SearchSettings:
    """The search keys of a ``[design]`` table, validated (errors name ``design.KEY``)."""
    return SearchSettings.from_table(design, mechanism)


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


# ----------------------------------------------------------------------------------------------
# Writing
# ----------------------------------------------------------------------------------------------
def study_to_toml(study: Study | Mapping[str, Any]) -> str:
    """A study (or nested tables) as TOML text that :func:`load_study` reads back unchanged.

    Written by ``tomli_w`` (strings escaped as TOML wants them: newlines, quotes, backslashes,
    control characters): the top-level keys first (name, description, unit, reference), then
    the sections in the order mechanism, workspace, actuators, design, selection; a nested
    table (``[design.vary]``) after its section's own keys.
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
