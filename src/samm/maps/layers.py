"""Map layers: the named per-pose quantities a map carries, and how each reduces over phi.

A layer is one number per pose (x, y, phi). The phi-range map reduces it over the sampled
orientations at each handle location (the mean, or the minimum for a quantity that must be
guaranteed over the whole range), and the workspace characterization summarizes each reduced
layer over each workspace (:mod:`samm.workspaces.layers`).

``det_j``, the primary layer, is the manipulability omega (the thesis's det J for the 3-RPR;
one convention for every mechanism, method.md §2.11): it alone decides
which locations are usable (method.md §2.2) and its mean is the map's ``values``, from which
every characteristic of :class:`samm.workspaces.Workspaces` follows. Extra layers are
evaluated only at usable locations and only when asked for (``[workspace] layers``); a map or a
sweep without them costs what it cost before layers existed.

Adding a per-pose quantity means: one kernel pair per mechanism (``layer_<name>_prepare`` and
``layer_<name>`` in its ``_kernels``, plus a NumPy reference in its ``pose_layer``), one id in
:mod:`samm.mechanisms._layer_ids` with a branch per mechanism in
:func:`samm.mechanisms._dispatch.layer_point`, and one :class:`Layer` entry below. No kernel
signature changes: a layer's options (study keys) reach its kernels as one row of numbers.

Layers
------
det_j
    The manipulability omega = det Â det B̂ (method.md §2.11): with the velocity constraints
    A xdot = B qdot, each row scaled so that the translational part of A's row i is the unit
    direction of distal link (leg) i; 0 at every singularity type, growing away from all of
    them, its sign the aspect; mean over phi. Per mechanism (its ``manipulability_doc``,
    ``manipulability_at``): the 3-RPR's is the thesis's det J (a length); the serial 2R's its
    det J = a1 a2 sin(theta2) (a length squared); the five-bar's det A b1 b2 / (L1 L2)^2, its
    det J = det B / det A times the squared transmission (a length squared); the 3-RRR's
    det A b1 b2 b3 / (l1^3 l2^6) and the 3-PRR's det A b1 b2 b3 / l^6 (lengths). The layer id
    and the candidate table's columns keep the name ``det_j``; a mechanism's ``det_j_at``
    keeps its own det J, which for the five-bar, the 3-RRR and the 3-PRR is infinite at one
    singularity type and is not what is mapped.
conditioning
    The inverse condition number 1/kappa = sigma_min / sigma_max of J, in [0, 1]: 1 where the
    handle moves (and resists) equally well in every direction (isotropic), 0 at a singularity;
    reduced by the minimum over phi, the dexterity guaranteed over the whole orientation range
    [1]_ [2]_. J must have one unit in all its columns for kappa to mean anything: the 2R
    arm's J = d(x, y)/d(theta) has; the 3-RPR's mixes translation and rotation, so its phi
    column is divided by a characteristic length L (option ``characteristic_length``, in the
    study's length unit; default: the rms distance from the handle to the plate joints, see
    :func:`samm.mechanisms.rpr3.characteristic_length`). kappa then depends on L: a choice, not
    a property of the device [3]_.
dexterity
    The same 1/kappa (the ``conditioning`` layer's per-pose kernels, the same option
    ``characteristic_length``), reduced by the *mean* over phi: its workspace mean,
    ``dexterity_mean``, is the global conditioning index of Gosselin and Angeles [5]_, the mean
    of 1/kappa over the workspace's poses (x, y, phi): every orientation of the range is usable
    at a workspace location and the grid is uniform, so the mean over the locations of the mean
    over phi is the mean over the three-dimensional workspace. It does not depend on the unit
    when L scales with it (the default does).
force
    The isotropic force: the largest force magnitude the actuators, each within +-limit (option
    ``actuator_limit``, N for prismatic, N times the study's length unit for revolute
    actuators; default 1: the force per unit actuator effort), render in every direction with
    zero moment [4]_; in N. Reduced by the minimum over phi: the force guaranteed over the
    whole orientation range. With ``tau = J^-T w`` (samm's ``qdot = J xdot``), it is
    ``min_i limit / ||row i of J^-T, force columns||``
    (:func:`samm.mechanisms.statics.isotropic_force`, the NumPy reference). ``actuator_limit``
    may give one limit per actuator (its symmetric part min(max, -min) for a [min, max] pair,
    times the actuator's transmission ratio: see
    :class:`samm.workspaces.settings.ActuatorSettings`).
torque
    The isotropic torque: the largest moment about the handle the actuators render in either
    sense with zero force, ``min_i limit_i / |(J^-T)[i, 2]|`` (3-DOF mechanisms only; N times
    the study's length unit), minimum over phi
    (:func:`samm.mechanisms.statics.isotropic_torque`, the NumPy reference).
wrench
    The wrench margin for a required force F and torque M (options ``required_force``, N, and
    ``required_torque``, N times the length unit; the latter only with a moment at the handle):
    ``s = min_i limit_i / (F ||row i of J^-T, force|| + M |row i of J^-T, moment|)``, the
    factor by which the set {|f| <= F, |m| <= M} can grow and stay available; minimum over phi.
    Its summary ``wrench_area`` is the workspace's wrench-feasible area: its points where the
    required wrench is available at every orientation (s >= 1)
    (:func:`samm.mechanisms.statics.wrench_margin`, the NumPy reference).

References
----------
.. [1] J. K. Salisbury and J. J. Craig, "Articulated hands: force control and kinematic
   issues", The International Journal of Robotics Research 1(1), 4-17, 1982.
.. [2] J. Angeles, *Fundamentals of Robotic Mechanical Systems*, 4th ed., Springer, 2014,
   §4.9 (kinetostatic performance indices, the characteristic length).
.. [3] J.-P. Merlet, "Jacobian, manipulability, condition number, and accuracy of parallel
   robots", Journal of Mechanical Design 128(1), 199-206, 2006.
.. [4] P. Chiacchio, Y. Bouffard-Vercelli and F. Pierrot, "Force polytope and force ellipsoid
   for redundant manipulators", Journal of Robotic Systems 14(8), 613-620, 1997.
.. [5] C. Gosselin and J. Angeles, "A global performance index for the kinematic optimization
   of robotic manipulators", Journal of Mechanical Design 113(3), 220-226, 1991.

Examples
--------
>>> LAYERS["conditioning"].reduce, LAYERS["conditioning"].dimension
('min', 0)
>>> extra_layers(), extra_layers(more=True)
(('conditioning', 'force', 'dexterity'), ('conditioning', 'force', 'dexterity', 'torque', 'wrench'))
>>> LAYERS["dexterity"].per_pose, LAYERS["dexterity"].reduce
('conditioning', 'mean')
>>> LAYERS["force"].force, LAYERS["force"].dimension
(1, 0)
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from .._checks import positive_number
from ..errors import ConfigError
from ..mechanisms._layer_ids import (
    CLEARANCE,
    CONDITIONING,
    DET_J,
    DEXTERITY,
    FORCE,
    MAX_ACTUATORS,
    N_LAYER_ARGS,
    REDUCE_MAX,
    REDUCE_MEAN,
    REDUCE_MIN,
    TORQUE,
    WRENCH,
)

__all__ = [
    "ALL_LAYERS",
    "BUILD_LAYERS",
    "HAPTIC_LAYERS",
    "LAYERS",
    "MOMENT_LAYERS",
    "MORE_LAYERS",
    "PRIMARY",
    "REDUCTIONS",
    "Layer",
    "check_layer_names",
    "check_layer_options",
    "check_mechanism_layers",
    "extra_layers",
    "get_layer",
    "haptic_layer_names",
    "kernel_layer_names",
    "layer_option_names",
    "option_width",
    "pack_layers",
]

PRIMARY = "det_j"

VECTOR_OPTIONS = MappingProxyType({"actuator_limit": MAX_ACTUATORS})
"""Layer options holding one number per actuator, and their slots in a layer's argument row
(a single number fills every slot; an actuator's slot of 0 means its default)."""


def option_width(option: str) -> int:
    """The slots option ``option`` takes in a layer's argument row (1 for a number)."""
    return VECTOR_OPTIONS.get(option, 1)
REDUCTIONS = MappingProxyType({"mean": REDUCE_MEAN, "min": REDUCE_MIN, "max": REDUCE_MAX})


@dataclass(frozen=True)
class Layer:
    """One registered map layer.

    Attributes
    ----------
    name : str
        Its name in studies, maps and column names (``conditioning`` -> ``conditioning_min``).
    layer_id : int
        Its id in the kernels' dispatch (:mod:`samm.mechanisms._layer_ids`).
    reduce : {"mean", "min", "max"}
        How its per-pose values reduce over the orientations at one handle location.
    dimension : int or None
        Its unit as a power of the study's length unit (0: dimensionless); None where it
        depends on the mechanism (omega: a length for the 3-RPR, the 3-RRR and the 3-PRR, a
        length squared for the 2R arm and the five-bar: ``det_j_length_power``).
    symbol : str
        A short symbol for tables and axes.
    label : str
        A plain-words label for reports.
    doc : str
        One sentence on what it measures.
    options : tuple of str
        The ``[workspace]`` keys it reads, in the order its kernels receive them (0 in a
        kernel's argument row means "not given: the mechanism's default").
    force : int
        The power of force (N) in its unit, times the length unit to :attr:`dimension`
        (0: none; the ``force`` layer: 1, with dimension 0, in N).
    per_pose : str
        The layer whose per-pose values (a mechanism's ``pose_layer`` and kernels) this one
        reduces, when it is another's (``dexterity``: ``conditioning``); empty: its own.
    statistics : tuple of str
        Its summaries over a workspace (characteristics ``<name>_<statistic>``), among the
        kernel's ``("min", "mean", "p05")``: the min and mean by default; the force layers
        add ``p05``, the 5th percentile over the workspace's points; ``area`` is the area of
        the points where the layer is at least 1 (the ``wrench`` layer's feasible area).
    needs_moment : bool
        Whether only a mechanism whose handle wrench has a moment has it (``torque``).
    own_pass : bool
        Whether its own pass computes it (:mod:`samm.workspaces.haptic`, the haptic layers of
        :data:`HAPTIC_LAYERS`) rather than the map and sweep kernels: it has no kernel id, the
        kernels never see it (:func:`kernel_layer_names`), and its summaries are that pass's
        columns (:func:`samm.workspaces.haptic.haptic_columns`).
    """

    name: str
    layer_id: int
    reduce: str
    dimension: int | None
    symbol: str
    label: str
    doc: str
    options: tuple[str, ...] = ()
    force: int = 0
    per_pose: str = ""

    @property
    def pose_name(self) -> str:
        """The name a mechanism's ``pose_layer`` knows this layer's per-pose values by."""
        return self.per_pose or self.name
    statistics: tuple[str, ...] = ("min", "mean")
    needs_moment: bool = False
    own_pass: bool = False

    def __post_init__(self):
        if self.reduce not in REDUCTIONS:
            raise ValueError(f"Layer {self.name}: reduce = {self.reduce!r} must be one of"
                             f" {', '.join(REDUCTIONS)}")
        if sum(option_width(o) for o in self.options) > N_LAYER_ARGS:
            raise ValueError(f"Layer {self.name}: its options need more than {N_LAYER_ARGS}"
                             " argument slots")


LAYERS: Mapping[str, Layer] = MappingProxyType({layer.name: layer for layer in (
    Layer(PRIMARY, DET_J, "mean", None, "ω", "manipulability ω",
          "The manipulability omega = det Â det B̂ (the 3-RPR's: the thesis's det J), 0 at every"
          " singularity; decides usability (|omega| >= T, one sign over the orientation range)."),
    Layer("conditioning", CONDITIONING, "min", 0, "1/κ", "inverse condition number (1/κ)",
          "sigma_min / sigma_max of the unit-consistent Jacobian, in [0, 1] (1: isotropic); "
          "the worst over the orientation range.",
          options=("characteristic_length",)),
    Layer("force", FORCE, "min", 0, "F_iso", "isotropic force",
          "the largest force available in every direction with zero moment, the actuators within"
          " +-actuator_limit; the worst over the orientation range.",
          options=("actuator_limit",), force=1,
          statistics=("min", "mean", "p05")),
    # -- dexterity (issue 18) --
    Layer("dexterity", DEXTERITY, "mean", 0, "η", "dexterity (mean 1/κ over φ)",
          "the inverse condition number of the unit-consistent Jacobian, in [0, 1], mean over the"
          " orientation range; its workspace mean is the global conditioning index (Gosselin &"
          " Angeles 1991).",
          options=("characteristic_length",), per_pose="conditioning"),
    # -- end dexterity --
)})
"""Every layer of every mechanism, by name; ``det_j`` first."""

# ---- issue 15: more force layers (not every mechanism has them all) -------------------------
MORE_LAYERS: Mapping[str, Layer] = MappingProxyType({layer.name: layer for layer in (
    Layer("torque", TORQUE, "min", 1, "M_iso", "isotropic torque",
          "the largest moment about the handle available in either sense with zero force, the"
          " actuators within their limits; the worst over the orientation range.",
          options=("actuator_limit",), force=1, statistics=("min", "mean", "p05"),
          needs_moment=True),
    Layer("wrench", WRENCH, "min", 0, "s_w", "wrench margin",
          "the largest factor s such that every wrench with |f| <= s required_force and |m| <="
          " s required_torque is available, the actuators within their limits (the required"
          " wrench is feasible where s >= 1); the worst over the orientation range.",
          options=("actuator_limit", "required_force", "required_torque"),
          statistics=("min", "mean", "p05", "area")),
)})
"""Layers beyond :data:`LAYERS`: ``torque`` (mechanisms whose handle wrench has a moment, the
3-RPR, 3-RRR and 3-PRR) and ``wrench``, whose ``wrench_area`` is the wrench-feasible area of a
workspace."""

MOMENT_LAYERS: Mapping[str, Layer] = MappingProxyType(
    {n: layer for n, layer in MORE_LAYERS.items() if layer.needs_moment})
"""The layers of the mechanisms whose handle wrench has a moment (``torque``); a study of
another mechanism cannot ask for them (:mod:`samm.study` says so)."""

# ---- issue 28: buildability (samm.designs.buildability) ----------------------------------
BUILD_LAYERS: Mapping[str, Layer] = MappingProxyType({layer.name: layer for layer in (
    Layer("clearance", CLEARANCE, "min", 1, "c", "link clearance",
          "the smallest distance between the centre lines of two links not joined at a common"
          " joint (samm.designs.buildability.link_pairs); the worst over the orientation range."
          " A study's [build] link_width adds it and keeps the workspaces where its minimum is"
          " at least link_width.",
          statistics=("min",)),
)})
"""The layer a study's ``[build]`` table adds (``clearance``; a study may list it too)."""

# ---- issue 28: the haptic layers, computed by a pass of their own (samm.workspaces.haptic) ---
HAPTIC_LAYERS: Mapping[str, Layer] = MappingProxyType({layer.name: layer for layer in (
    Layer("resolution", -1, "max", 1, "δx", "position resolution",
          "the worst-case handle position quantization, max over s in {-1, 1}^n of ||J_x"
          " diag(dq) s|| with dq_i one encoder count of actuator i; the worst over the"
          " orientation range.",
          statistics=("min", "mean", "max"), own_pass=True),
    Layer("force_resolution", -1, "max", 0, "δF", "force resolution",
          "the worst-case handle force quantization, max over s in {-1, 1}^n of the force part"
          " of J_q^T diag(dtau) s with dtau_i = torque_constant current_step transmission; the"
          " worst over the orientation range.",
          force=1, statistics=("min", "mean", "max"), own_pass=True),
    Layer("inertia", -1, "max", 0, "Λ", "apparent mass",
          "the apparent mass at the handle, Lambda = J_q^T M(q) J_q (translational block): its"
          " smallest eigenvalue (the least over the orientation range), its largest (the most)"
          " and their ratio (the most).",
          statistics=("min", "mean", "max"), own_pass=True),
)})
"""The haptic layers (issue 28; method.md §2.12), from a study's ``[actuators]`` and ``[links]``
tables: computed by their own pass over the usable locations of the workspaces
(:mod:`samm.workspaces.haptic`), never by the map and sweep kernels, so that a study that does
not name them compiles none of their code."""

ALL_LAYERS: Mapping[str, Layer] = MappingProxyType({**LAYERS, **MORE_LAYERS, **BUILD_LAYERS,
                                                    **HAPTIC_LAYERS})
""":data:`LAYERS`, :data:`MORE_LAYERS`, :data:`BUILD_LAYERS` and :data:`HAPTIC_LAYERS`: every
name a study may give."""


def kernel_layer_names(names: Iterable[str]) -> tuple[str, ...]:
    """The layers of ``names`` that the map and sweep kernels compute (all but the haptic
    layers, :attr:`Layer.own_pass`), in order.

    Examples
    --------
    >>> kernel_layer_names(["force", "resolution", "conditioning"])
    ('force', 'conditioning')
    """
    return tuple(n for n in check_layer_names(names) if not ALL_LAYERS[n].own_pass)


def haptic_layer_names(names: Iterable[str]) -> tuple[str, ...]:
    """The haptic layers of ``names`` (:data:`HAPTIC_LAYERS`), in order."""
    return tuple(n for n in check_layer_names(names) if ALL_LAYERS[n].own_pass)


def extra_layers(more: bool = False) -> tuple[str, ...]:
    """The names of the layers every mechanism has (every layer of :data:`LAYERS` but the
    primary one); with ``more``, those of :data:`MORE_LAYERS` too."""
    names = tuple(name for name in LAYERS if name != PRIMARY)
    return (*names, *MORE_LAYERS) if more else names


def _known() -> str:
    return (f"(known: {', '.join(extra_layers())})"
            f" (and: {', '.join((*MORE_LAYERS, *BUILD_LAYERS, *HAPTIC_LAYERS))})")


def get_layer(name: str) -> Layer:
    """The registered layer ``name``.

    Raises
    ------
    ConfigError
        If there is no such layer (key ``layers``).
    """
    if not isinstance(name, str) or name not in ALL_LAYERS:
        raise ConfigError("layers", name, f"unknown layer {_known()}")
    return ALL_LAYERS[name]


def check_layer_names(names: Iterable[str], key: str = "layers") -> tuple[str, ...]:
    """Validate a list of extra layers to compute; returns it as a tuple.

    Raises
    ------
    ConfigError
        Naming ``key``: not a list of strings, an unknown layer, the primary layer (always
        computed), or a layer named twice.
    """
    if isinstance(names, str | bytes) or not isinstance(names, Iterable):
        raise ConfigError(key, names, f'must be a list of layer names like ["conditioning"]'
                          f" (known: {', '.join(extra_layers())})")
    names = list(names)
    seen: list[str] = []
    for name in names:
        if name == PRIMARY:
            raise ConfigError(key, names, f"{PRIMARY!r} is the primary layer, always computed:"
                              " list only extra layers")
        if not isinstance(name, str) or name not in ALL_LAYERS:
            raise ConfigError(key, names, f"unknown layer {name!r} {_known()}")
        if name in seen:
            raise ConfigError(key, names, f"names layer {name!r} twice")
        seen.append(name)
    return tuple(seen)


def check_mechanism_layers(mechanism, names: Iterable[str], key: str = "layers",
                           value: object = None) -> tuple[str, ...]:
    """:func:`check_layer_names`, then that ``mechanism`` can map each: a layer that needs a
    moment at the handle (``torque``) needs a handle wrench with one.

    Parameters
    ----------
    mechanism
        A mechanism (its ``wrench`` coordinates are read).
    names : iterable of str
    key : str
        The key the errors name (``workspace.layers``, or a command-line flag).
    value : object, optional
        The value the errors show (default: the list of names).

    Raises
    ------
    ConfigError
        As :func:`check_layer_names`, or for a moment layer the mechanism cannot map.

    Examples
    --------
    >>> from samm.mechanisms.serial2r import Serial2R
    >>> try:
    ...     check_mechanism_layers(Serial2R(a1=1.0, a2=1.0), ["torque"])
    ... except ValueError as exc:
    ...     print(exc.reason)
    the torque layer needs a moment at the handle; the serial2r's wrench is (fx, fy)
    """
    names = check_layer_names(names, key)
    if len(mechanism.wrench) >= 3:  # (fx, fy, m): a moment at the handle
        return names
    for name in names:
        if ALL_LAYERS[name].needs_moment:
            raise ConfigError(key, list(names) if value is None else value,
                              f"the {name} layer needs a moment at the handle; the"
                              f" {mechanism.type}'s wrench is"
                              f" ({', '.join(c.name for c in mechanism.wrench)})")
    return names


def layer_option_names() -> tuple[str, ...]:
    """Every option some layer reads, in registry order."""
    out: list[str] = []
    for layer in ALL_LAYERS.values():
        out += [o for o in layer.options if o not in out]
    return tuple(out)


def check_layer_options(options: Mapping[str, object] | None
                        ) -> dict[str, float | tuple[float, ...] | None]:
    """Validate layer options: known names, each None (the default) or a positive number; an
    option of :data:`VECTOR_OPTIONS` may instead be a sequence of positive numbers (one per
    actuator, at most its width), returned as a tuple.

    Raises
    ------
    ConfigError
        Naming the option.
    """
    known = layer_option_names()
    out: dict[str, float | tuple[float, ...] | None] = {}
    for key, value in dict(options or {}).items():
        if key not in known:
            raise ConfigError(key, value, f"unknown layer option (known: {', '.join(known)})")
        if value is None:
            out[key] = None
            continue
        if key in VECTOR_OPTIONS and isinstance(value, list | tuple | np.ndarray):
            values = tuple(positive_number(key, v) for v in value)
            if not 1 <= len(values) <= VECTOR_OPTIONS[key]:
                raise ConfigError(key, value, f"must hold 1 to {VECTOR_OPTIONS[key]} numbers"
                                  " (one per actuator)")
            out[key] = values
            continue
        out[key] = positive_number(key, value)
    return out


def pack_layers(names: Iterable[str], options: Mapping[str, object] | None = None
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The kernels' form of a list of extra layers (the haptic layers, which the kernels do
    not compute, left out: :func:`kernel_layer_names`).

    Returns
    -------
    ids : ndarray of int64, shape (n,)
        Each layer's :attr:`Layer.layer_id`.
    reduces : ndarray of int64, shape (n,)
        Each layer's reduction code.
    args : ndarray of float64, shape (n, N_LAYER_ARGS)
        Each layer's options in its order, 0 where not given.
    """
    names = kernel_layer_names(names)
    opts = check_layer_options(options)
    ids = np.array([ALL_LAYERS[n].layer_id for n in names], dtype=np.int64)
    reduces = np.array([REDUCTIONS[ALL_LAYERS[n].reduce] for n in names], dtype=np.int64)
    args = np.zeros((len(names), N_LAYER_ARGS))
    for i, n in enumerate(names):
        j = 0
        for option in ALL_LAYERS[n].options:
            width = option_width(option)
            value = opts.get(option)
            if value is not None:
                # a number fills every slot; a tuple its first slots (the rest stay 0)
                v = np.broadcast_to(value, (width,)) if np.ndim(value) == 0 else value
                args[i, j:j + len(v)] = v
            j += width
    return ids, reduces, args
