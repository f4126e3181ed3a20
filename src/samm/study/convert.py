"""A study converted to another length unit, exactly: :func:`convert_study` (and
:meth:`Study.to_unit <samm.study.Study.to_unit>`, ``samm preset show NAME --unit UNIT``).

Every quantity of a study that carries a length is scaled by the factor between the two units
to its power (k = 25.4 from ``in`` to ``mm``; 0.0254 m to the inch, exactly); angles, counts,
forces (N), masses (kg), currents (A) and dimensionless numbers are left as they are. Each
value is the exact product, rounded once (a value whose exact product is a short decimal, 0.6
in = 15.24 mm, is written as that decimal). The scaled keys, by table:

- ``[mechanism]``: every key its mechanism's ``table_keys`` give the dimension ``length``
  (points too: the 3-RPR's ``base_p``, ``base_q``, ``base_r``, ``h1``, ``h2``, ``e``,
  ``d_min``, ``d_max``; the five-bar's ``d``, ``l1``, ``l2``, ``L1``, ``L2``,
  ``handle_y_min``; the 3-RRR's ``base_radius``, ``plate_radius``, ``l1``, ``l2``; the
  3-PRR's ``base_radius``, ``plate_radius``, ``l``, ``rho_min``, ``rho_max``; the 2R arm's
  ``a1``, ``a2``), k¹;
- ``[workspace]``: ``h_step``, ``final_h_step``, ``characteristic_length``, k¹;
  ``threshold`` (T on ω, a length^``det_j_length_power``: k¹ for the 3-RPR, 3-RRR and 3-PRR,
  k² for the five-bar and the 2R arm); ``required_torque`` (N·length), k¹; the deprecated
  ``actuator_limit`` as ``[actuators] limit``;
- ``[actuators]``, per actuator by its kind: ``limit`` (N·length for a revolute actuator, k¹;
  N for a prismatic one), ``torque_constant`` (N·length/A, k¹, revolute), ``rotor_inertia``
  (kg·length², k², revolute; kg for a prismatic one), ``encoder_cpr`` (counts per length unit
  of a prismatic actuator, k⁻¹; per revolution for a revolute one). A study of revolute
  actuators with no limit given (1 N·length unit, the force per unit effort) gets
  ``[actuators] limit = k``: the same limit in the new unit;
- ``[links]``: ``mass_per_length`` (kg per length unit), k⁻¹;
- ``[build]``: ``joint_diameter``, ``link_width``, k¹;
- ``[design]``: the named space's options of dimension ``length`` (the 3-RPR's ``q_step``,
  ``r_step``; the five-bar's ``d_max``, ``d_step``, ``l_min`` ... ``total_max``; written
  even when they were left at their defaults, which are numbers in no unit),
  ``[design.vary]`` ranges (``start``, ``stop``, ``step``) and lists, and ``design.bounds``
  of length variables, k¹; ``design.constraints`` ``min_base_spacing``, ``max_base_span``,
  ``workspace_disc`` and ``workspace_rect`` (W, H), k¹;
- ``[selection]``: each threshold by its characteristic's dimension (``area``, k²; ``mean``
  and ``std`` of ω, as ``threshold``; lengths such as ``inscribed_radius``, k¹; a layer's
  summaries by the layer's: ``torque_min``, k¹; counts, forces and dimensionless ones, k⁰);
  with ``normalize = false`` only, ``delta_t``, ``delta_r`` and ``eps``, which are then in
  the objectives' own units, one per objective by its dimension (with ``normalize = true``
  they are on [0, 1] and kept).

Grid steps scaled with the lengths sample the same points, so a converted study keeps its
designs (their ids, workspaces, ranks and selection): ``tests/test_unit_conversion.py`` runs
converted studies and compares.

Examples
--------
>>> from samm.study import load_study
>>> mm = convert_study(load_study(preset="serial2r-demo"), "mm")
>>> mm.unit, mm.mechanism.a1, mm.workspace.h_step, mm.workspace.threshold
('mm', 50.8, 6.35, 64.516)
>>> convert_study(mm, "in").mechanism.a1
2.0
>>> convert_study(mm, "inch")
Traceback (most recent call last):
...
samm.errors.ConfigError: unit = 'inch': must be one of in, mm, cm, m (the study's length unit)
"""

from __future__ import annotations

import copy
import math
from fractions import Fraction

from .._units import check_unit

__all__ = ["UNIT_METRES", "convert_study", "length_factor", "scale_length"]

UNIT_METRES = {"in": Fraction(254, 10000), "mm": Fraction(1, 1000), "cm": Fraction(1, 100),
               "m": Fraction(1)}
"""Each length unit in metres, exactly (the inch is 0.0254 m by definition)."""


def length_factor(from_unit: str, to_unit: str) -> Fraction:
    """The exact factor k that turns a length in ``from_unit`` into one in ``to_unit``.

    Examples
    --------
    >>> length_factor("in", "mm"), length_factor("m", "mm"), length_factor("mm", "in")
    (Fraction(127, 5), Fraction(1000, 1), Fraction(5, 127))
    """
    return UNIT_METRES[check_unit("unit", from_unit)] / UNIT_METRES[check_unit("unit", to_unit)]


def scale_length(value, factor: Fraction, power: int = 1):
    """``value`` times ``factor`` to ``power``, exactly and rounded once (numbers; lists and
    tuples of numbers, element by element, as lists; anything else as it is).

    The exact product is rounded to the nearest float; when it lies within 4 units in the
    last place of a decimal of 12 significant digits (15.24 for 0.6 in in mm), that decimal
    is returned, as a person would have written it.

    Examples
    --------
    >>> scale_length(0.6, length_factor("in", "mm")), scale_length([1, 2], Fraction(1000), 2)
    (15.24, [1000000.0, 2000000.0])
    """
    if isinstance(value, list | tuple):
        return [scale_length(v, factor, power) for v in value]
    if power == 0 or isinstance(value, bool) or not isinstance(value, int | float):
        return value
    v = float(value)
    if not math.isfinite(v) or v == 0.0:
        return v
    exact = Fraction(v) * factor ** power
    y = float(exact)
    tidy = float(f"{y:.12g}")
    return tidy if abs(Fraction(tidy) - exact) <= 4 * Fraction(math.ulp(y)) else y


def convert_study(study, unit: str):
    """``study`` with every length-carrying quantity in ``unit`` (the module docstring lists
    them); the same study when ``unit`` is its own.

    Parameters
    ----------
    study : samm.study.Study
    unit : str
        One of ``in``, ``mm``, ``cm``, ``m``.

    Returns
    -------
    samm.study.Study
        Validated as any study is (:func:`samm.study.study_from_tables`); its ``to_dict()``
        is what ``samm preset show NAME --unit UNIT`` prints as TOML.

    Raises
    ------
    ConfigError
        ``unit = VALUE`` for a unit that is not a study's length unit.
    """
    from .load import study_from_tables

    unit = check_unit("unit", unit)
    if unit == study.unit:
        return study
    k = length_factor(study.unit, unit)
    tables = copy.deepcopy(study.to_dict())
    tables["unit"] = unit
    mech = study.mechanism
    cls = type(mech)
    tables["mechanism"] = _mechanism(tables["mechanism"], cls, k)
    kinds = [a.kind for a in cls.actuators]
    tables["workspace"] = _workspace(tables["workspace"], mech.det_j_length_power, k)
    if "actuator_limit" in tables["workspace"]:  # the deprecated alias: written as [actuators]
        tables["actuators"] = {"limit": tables["workspace"].pop("actuator_limit")}
    if "actuators" in tables:
        tables["actuators"] = _actuators(tables["actuators"], kinds, k)
    elif "revolute" in kinds:  # 1 N·(old unit) per actuator, implied: stated in the new unit
        tables["actuators"] = _actuators({"limit": 1.0}, kinds, k)
    if "links" in tables:
        links = tables["links"]
        if "mass_per_length" in links:
            links["mass_per_length"] = scale_length(links["mass_per_length"], k, -1)
    if "build" in tables:
        tables["build"] = {key: scale_length(v, k) for key, v in tables["build"].items()}
    tables["design"] = _design(tables["design"], study.design, cls, k)
    tables["selection"] = _selection(tables["selection"], study.selection,
                                     mech.det_j_length_power, k)
    return study_from_tables(tables, default_name=study.name)


# ----------------------------------------------------------------------------------------------
# The tables
# ----------------------------------------------------------------------------------------------
def _power(dimension: str) -> int:
    """The length power of a mechanism key's or a design variable's dimension."""
    return 1 if dimension == "length" else 0


def _mechanism(table: dict, cls, k: Fraction) -> dict:
    dims = {key.name: key.dimension for key in cls.table_keys}
    return {key: scale_length(v, k, _power(dims.get(key, ""))) for key, v in table.items()}


def _workspace(table: dict, det_j_power: int, k: Fraction) -> dict:
    powers = {"h_step": 1, "final_h_step": 1, "characteristic_length": 1,
              "threshold": det_j_power, "required_torque": 1}
    return {key: scale_length(v, k, powers.get(key, 0)) for key, v in table.items()}


def _per_actuator(value, powers: list[int], k: Fraction):
    """One value per actuator (or one for all, or ``[min, max]`` pairs), each scaled by its
    actuator's power; one number stays one number when every actuator has the same power."""
    if isinstance(value, list | tuple):
        return [scale_length(v, k, p) for v, p in zip(value, powers, strict=True)]
    if len(set(powers)) == 1:
        return scale_length(value, k, powers[0])
    return [scale_length(value, k, p) for p in powers]


def _actuators(table: dict, kinds: list[str], k: Fraction) -> dict:
    revolute = [kind == "revolute" for kind in kinds]
    powers = {"limit": [1 if r else 0 for r in revolute],
              "torque_constant": [1 if r else 0 for r in revolute],
              "rotor_inertia": [2 if r else 0 for r in revolute],
              "encoder_cpr": [0 if r else -1 for r in revolute]}
    return {key: _per_actuator(v, powers[key], k) if key in powers else v
            for key, v in table.items()}


def _design(table: dict, settings, cls, k: Fraction) -> dict:
    out = dict(table)
    options = {o.name: o for s in cls.spaces for o in s.options}
    named = cls.named_space(settings.space)
    if named is not None:  # the defaults are numbers in no unit: state them, converted
        for o in named.options:
            out.setdefault(o.name, settings.options[o.name])
    for key, value in list(out.items()):
        if key in options:
            out[key] = scale_length(value, k, _power(options[key].dimension))

    def variable_power(name: str) -> int:
        try:
            return _power(cls.variable(name).dimension)
        except KeyError:
            return 0

    if "vary" in out:
        vary = {}
        for name, spec in out["vary"].items():
            p = variable_power(name)
            vary[name] = (scale_length(spec, k, p) if isinstance(spec, list) else
                          {key: scale_length(v, k, p) for key, v in spec.items()})
        out["vary"] = vary
    if "bounds" in out and isinstance(out["bounds"], dict):
        out["bounds"] = {name: scale_length(pair, k, variable_power(name))
                         for name, pair in out["bounds"].items()}
    if "constraints" in out and isinstance(out["constraints"], dict):
        out["constraints"] = {key: scale_length(v, k) for key, v in out["constraints"].items()}
    return out


def _selection(table: dict, settings, det_j_power: int, k: Fraction) -> dict:
    from ..workspaces.characteristics import by_name

    def power(name: str) -> int:
        return by_name(name).dimension.length_power(det_j_power)

    out = dict(table)
    if "thresholds" in out:
        out["thresholds"] = {name: {side: scale_length(v, k, power(name))
                                    for side, v in bounds.items()}
                             for name, bounds in out["thresholds"].items()}
    if not settings.normalize:  # the deltas and boxes are in the objectives' own units
        powers = [power(name) for name in settings.objective_names]
        if any(powers):
            used = settings.reduce_options()
            for key in ("delta_t", "delta_r", "eps"):
                if key in out or key in used:
                    values = [scale_length(v, k, p) for v, p in
                              zip(settings.per_objective(key), powers, strict=True)]
                    out[key] = values[0] if len(set(values)) == 1 else values
    return out
