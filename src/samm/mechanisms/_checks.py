"""The mechanism protocol's conformance check (:func:`protocol_problems`), run by the registry
and the tests. Private: import it from :mod:`samm.mechanisms.base`.
"""

from __future__ import annotations

from ._protocol_types import CAPABILITIES

# Members a registered mechanism must have (checked by the registry and the tests).
_CLASS_MEMBERS = ("type", "variables", "table_keys", "key_groups", "spaces", "default_space",
                  "pose", "actuators", "wrench", "jacobian_doc", "jacobian_units",
                  "from_table")
_INSTANCE_MEMBERS = ("to_table", "params", "kernel_id", "grid_center", "grid_half_width",
                     "reachable_manipulability", "drawing", "describe")
KINEMATICS = ("ik", "actuators_within_limits", "fk", "track_pose", "jacobian_at", "det_j_at",
              "wrench_from_forces", "forces_for_wrench")
# The methods each capability stands for: a declared capability's are implemented (overridden),
# an undeclared one's are not (the base's raise NotAvailableError).
CAPABILITY_METHODS = {
    "ik": ("ik",), "limits": ("actuators_within_limits",), "fk": ("fk",),
    "tracking": ("track_pose",), "jacobian": ("jacobian_at", "det_j_at"),
    "statics": ("wrench_from_forces", "forces_for_wrench"), "modes": ("solution_modes",),
    "characteristic_length": ("default_characteristic_length",),
    "assembly_check": ("assembly_possible",), "cusps": ("actuator_range",),
}
assert set(CAPABILITY_METHODS) == CAPABILITIES


def protocol_problems(cls: type, *, kinematics: bool = False) -> list[str]:
    """What ``cls`` lacks of the mechanism protocol (empty when nothing).

    With ``kinematics``, also list the kinematics methods it does not implement.
    """
    from .base import MechanismBase  # here: base imports this module

    problems = []
    if not (isinstance(cls, type) and issubclass(cls, MechanismBase)):
        return [f"{cls!r} does not derive from samm.mechanisms.base.MechanismBase"]
    for name in (*_CLASS_MEMBERS, *_INSTANCE_MEMBERS):
        if not hasattr(cls, name):
            problems.append(f"{cls.__name__} has no {name}")
    if problems:
        return problems
    if not isinstance(cls.type, str) or not cls.type:
        problems.append(f"{cls.__name__}.type must be a non-empty string")
    names = [v.name for v in cls.variables]
    if not names:
        problems.append(f"{cls.__name__} has no design variables")
    if len(set(names)) != len(names):
        problems.append(f"{cls.__name__} repeats a design variable name")
    keys = {k.name for k in cls.table_keys}
    for v in cls.variables:
        if v.key not in keys:
            problems.append(f"{cls.__name__}: variable {v.name} sets unknown key {v.key!r}")
        if v.param < 0 and not v.links:
            problems.append(f"{cls.__name__}: variable {v.name} has no kernel parameter")
    for g in cls.key_groups:
        for n in g.names:
            if n not in names:
                problems.append(f"{cls.__name__}: key group {g.symbol} names unknown {n!r}")
    for n in cls.late_variables:
        if n not in names:
            problems.append(f"{cls.__name__}: late variable {n!r} is not a design variable")
    if cls.default_space not in cls.space_names():
        problems.append(f"{cls.__name__}: default_space {cls.default_space!r} is not a space")
    for s in cls.spaces:
        if s.name == "grid":
            problems.append(f"{cls.__name__}: a named space may not be called grid")
        for n in s.sets:
            if n not in names:
                problems.append(f"{cls.__name__}: space {s.name} sets unknown {n!r}")
    if not cls.pose:
        problems.append(f"{cls.__name__} names no pose coordinates")
    if not cls.actuators:
        problems.append(f"{cls.__name__} names no actuators")
    unknown = set(cls.capabilities) - CAPABILITIES
    if unknown:
        problems.append(f"{cls.__name__} declares unknown capabilities {sorted(unknown)}")
    for cap, methods in CAPABILITY_METHODS.items():
        done = [getattr(cls, m) is not getattr(MechanismBase, m) for m in methods]
        if cap in cls.capabilities and not all(done):
            problems.append(f"{cls.__name__} declares {cap} but does not implement"
                            f" {', '.join(m for m, d in zip(methods, done, strict=True) if not d)}")
        elif cap not in cls.capabilities and any(done):
            problems.append(f"{cls.__name__} implements {', '.join(methods)} but does not"
                            f" declare {cap!r} in its capabilities")
    if kinematics:
        for name in KINEMATICS:
            if getattr(cls, name) is getattr(MechanismBase, name):
                problems.append(f"{cls.__name__} does not implement {name}")
    return problems
