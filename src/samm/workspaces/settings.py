"""The ``[workspace]`` and ``[actuators]`` tables of a study: how a design's map is sampled and
the actuators' effort limits, each validated by its one frozen class.

:class:`WorkspaceSettings` and :class:`ActuatorSettings` are the workspace stage's settings
(method.md §2.2-2.4 and the force layers); the study loader (:mod:`samm.study`) builds them
from a study file. Every error names the key and the value (:class:`samm.errors.ConfigError`).

Examples
--------
>>> WorkspaceSettings.from_table({"h_step": 0.5}).h_step
0.5
>>> WorkspaceSettings.from_table({"h_step": -1})
Traceback (most recent call last):
...
samm.errors.ConfigError: workspace.h_step = -1: must be positive
"""

from __future__ import annotations

import copy
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

from .._checks import finite_number, positive_number, rectangle_pair
from .._units import tidy_degrees
from ..errors import ConfigError
from ..maps.layers import check_layer_names, check_layer_options, layer_option_names

__all__ = ["HAPTIC_KEYS", "LINK_KEYS", "ActuatorSettings", "LinkSettings", "WorkspaceSettings",
           "check_keys"]


def check_keys(section: str, table: Mapping[str, object], known: Iterable[str]) -> None:
    """Refuse a key of ``table`` not in ``known`` (the error names ``section.KEY``)."""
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
        ``[workspace]`` key: a :class:`samm.study.Study` sets it from
        ``design.constraints.workspace_rect`` (None without it), and :meth:`to_table` leaves it
        out.
    haptic_inputs : tuple of float or None
        The haptic layers' inputs (issue 28; :func:`samm.workspaces.haptic.haptic_constants`'
        order: the joint count steps, effort steps and joint-side rotor inertias of up to three
        actuators, the links' mass per length and the handle mass; 0 where not given). Not a
        ``[workspace]`` key: a :class:`samm.study.Study` sets it from its ``[actuators]`` and
        ``[links]`` tables when it names a haptic layer (None otherwise), and :meth:`to_table`
        leaves it out.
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
    haptic_inputs: tuple[float, ...] | None = None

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
        if self.haptic_inputs is not None:
            values = tuple(finite_number("workspace.haptic_inputs", v)
                           for v in self.haptic_inputs)
            if any(v < 0 for v in values):
                raise ConfigError("workspace.haptic_inputs", list(values),
                                  "must not hold a negative number")
            object.__setattr__(self, "haptic_inputs", values)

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
        check_keys("workspace", table, known)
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


HAPTIC_KEYS = ("encoder_cpr", "rotor_inertia", "torque_constant", "current_step")
"""The ``[actuators]`` keys of the haptic figures (issue 28), each one number or one per
actuator, written back only when given."""


def _nonnegative(key: str, value: object, n: int) -> tuple[float, ...]:
    """As :func:`_numbers`, but 0 is allowed (a negligible rotor)."""
    values = value if isinstance(value, list | tuple) else [value] * n
    if len(values) != n:
        raise ConfigError(key, value, f"must give {n} values (one per actuator) or one number"
                          " for all")
    out = tuple(finite_number(key, v) for v in values)
    if any(v < 0 for v in out):
        raise ConfigError(key, value, "must not be negative")
    return out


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
        times the motor's, the motor's speed r times the joint's), one number for all or one
        per actuator; default (None) 1, direct drive.
    encoder_cpr : float or list of float, optional
        The motor encoder's counts per revolution (revolute actuator) or per study length unit
        of motor travel (prismatic actuator: a linear encoder); the joint's count step is
        ``2 pi / (cpr r)`` rad, or ``1 / (cpr r)`` length units. For the ``resolution`` layer.
    rotor_inertia : float or list of float, optional
        The motor rotor's moment of inertia about its axis, in kg times the study's length unit
        squared (kg·m² in a study in metres); for a prismatic actuator the moving mass of its
        motor side, in kg. The joint feels ``rotor_inertia r^2``. For the ``inertia`` layers.
    torque_constant : float or list of float, optional
        The motor's torque constant, N times the study's length unit per A (a prismatic
        actuator's force constant, N/A). For the ``force_resolution`` layer, with
        ``current_step``.
    current_step : float or list of float, optional
        The smallest step of the motor current its driver commands, A (e.g. one DAC or PWM
        count). The joint's effort step is ``torque_constant current_step r``.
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
    encoder_cpr: object = None
    rotor_inertia: object = None
    torque_constant: object = None
    current_step: object = None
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
        for key in HAPTIC_KEYS:  # validated here, read by ratios() and the haptic figures
            value = getattr(self, key)
            if value is not None:
                if key == "rotor_inertia":  # a rotor may be negligible: 0 allowed
                    _nonnegative(f"actuators.{key}", value, n)
                else:
                    _numbers(f"actuators.{key}", value, n, "values")

    @classmethod
    def from_table(cls, table: Mapping[str, object], mechanism) -> ActuatorSettings:
        """Validate an ``[actuators]`` table for ``mechanism`` (its ``actuators`` count)."""
        check_keys("actuators", table, ("limit", "transmission", *HAPTIC_KEYS))
        n = len(mechanism.actuators)
        return cls(limit=copy.deepcopy(table.get("limit", 1.0)),
                   transmission=copy.deepcopy(table.get("transmission")), n=n,
                   **{key: copy.deepcopy(table[key]) for key in HAPTIC_KEYS if key in table})

    def to_table(self) -> dict[str, object]:
        """The table as given (so that the study file and its hash round trip)."""
        def plain(v):
            return [plain(x) for x in v] if isinstance(v, list | tuple) else v
        out = {"limit": plain(self.limit)}
        if self.transmission is not None:
            out["transmission"] = plain(self.transmission)
        # only when given, so that a table without them keeps its run hash
        out.update({key: plain(getattr(self, key)) for key in HAPTIC_KEYS
                    if getattr(self, key) is not None})
        return out

    def ratios(self) -> tuple[float, ...]:
        """Each actuator's transmission ratio r (1 when not given)."""
        return _numbers("actuators.transmission",
                        1.0 if self.transmission is None else self.transmission, self.n,
                        "ratios")

    def per_actuator(self, key: str) -> tuple[float, ...] | None:
        """``key`` (one of :data:`HAPTIC_KEYS`) as one value per actuator, or None when not
        given."""
        value = getattr(self, key)
        if value is None:
            return None
        if key == "rotor_inertia":
            return _nonnegative(f"actuators.{key}", value, self.n)
        return _numbers(f"actuators.{key}", value, self.n, "values")

    def symmetric(self) -> tuple[float, ...]:
        """Each actuator's symmetric joint-side limit ``min(hi_i, -lo_i)``: what the isotropic
        force and torque use (the kernels' ``actuator_limit``)."""
        return tuple(min(h, -lo) for lo, h in zip(self.lo, self.hi, strict=True))

    def pairs(self) -> list[list[float]]:
        """The joint-side ``[min, max]`` pair of each actuator (the statics' ``limit``)."""
        return [[lo, h] for lo, h in zip(self.lo, self.hi, strict=True)]


# ----------------------------------------------------------------------------------------------
# [links] (issue 28): the links' masses, for the inertia layers
# ----------------------------------------------------------------------------------------------
LINK_KEYS = ("mass_per_length", "handle_mass")
"""The keys of the ``[links]`` table, in the order they are written."""


@dataclass(frozen=True, kw_only=True)
class LinkSettings:
    """The ``[links]`` table: the moving links' masses, for the apparent mass at the handle
    (the ``inertia`` layers and ``samm haptics``; :mod:`samm.mechanisms.haptics`).

    Attributes
    ----------
    mass_per_length : float
        Every link's (and leg's) mass per study length unit, kg per unit: each link is a
        uniform bar of mass ``mass_per_length`` times its length (a prismatic leg: its current
        length). Default 0: massless links.
    handle_mass : float
        The mass at the handle point H (the handle, and the plate of a 3-DOF mechanism lumped
        at H), kg. Default 0.

    Examples
    --------
    >>> LinkSettings.from_table({"mass_per_length": 0.2, "handle_mass": 0.05}).to_table()
    {'mass_per_length': 0.2, 'handle_mass': 0.05}
    >>> LinkSettings.from_table({"handle_mass": -1})
    Traceback (most recent call last):
    ...
    samm.errors.ConfigError: links.handle_mass = -1: must not be negative
    """

    mass_per_length: float = 0.0
    handle_mass: float = 0.0
    given: tuple[str, ...] = field(default=(), repr=False, compare=False)

    def __post_init__(self):
        for key in LINK_KEYS:
            value = finite_number(f"links.{key}", getattr(self, key))
            if value < 0:
                raise ConfigError(f"links.{key}", getattr(self, key), "must not be negative")
            object.__setattr__(self, key, value)

    @classmethod
    def from_table(cls, table: Mapping[str, object]) -> LinkSettings:
        """Validate a ``[links]`` table (errors name ``links.KEY``)."""
        if not isinstance(table, Mapping):
            raise ConfigError("links", table, "must be a table")
        check_keys("links", table, LINK_KEYS)
        return cls(**{key: table[key] for key in LINK_KEYS if key in table},
                   given=tuple(key for key in LINK_KEYS if key in table))

    def to_table(self) -> dict[str, float]:
        """The table as given (the keys that were set; both when built in Python)."""
        keys = self.given or LINK_KEYS
        return {key: getattr(self, key) for key in keys}
