"""``samm haptics``: the haptic figures of one design at a pose (position and force resolution,
apparent mass) beside its force capability (:mod:`samm.mechanisms.haptics`)."""

from __future__ import annotations

from ._common import emit, header, numbers, pose_json, pose_radians, pose_text, study_of
from .parser import add_pose_arg, add_study_args, study_command


def add_parsers(sub) -> None:
    """Add ``haptics`` to ``sub``."""
    p = study_command(sub, "haptics",
                      "The figures a haptic device is rated by (Hayward & Astley 1996), at one"
                      " pose of the study's design: the position resolution (the largest handle"
                      " displacement of one encoder count on every actuator, study unit; needs"
                      " [actuators] encoder_cpr), the apparent mass at the handle (the"
                      " eigenvalues of the translational block of Lambda = Jq^T M(q) Jq, kg,"
                      " their ratio, and for 3-DOF mechanisms the rotational entry; from"
                      " [links] mass_per_length and handle_mass and [actuators] rotor_inertia),"
                      " the force resolution (the largest handle force change of one current"
                      " step on every actuator, N; needs [actuators] torque_constant and"
                      " current_step) and, as 'samm force' prints them, the isotropic force and"
                      " torque. A figure whose inputs the study does not give is null"
                      " (method.md §2.12).")
    add_study_args(p)
    add_pose_arg(p)
    p.set_defaults(run=_run_haptics)


def _figure(value, fmt: str, missing: str) -> str:
    return missing if value is None else format(value, fmt)


def _run_haptics(args) -> int:
    from ..mechanisms import haptics, statics
    from ..study import actuator_bounds

    given = numbers(args, [("pose", "--pose")])
    study = study_of(args)
    mech = study.mechanism
    pose = pose_radians(args, mech, given["pose"])
    limit = actuator_bounds(study)
    figures = haptics.haptic_figures(study, pose)
    iso = statics.isotropic_force(mech, pose, limit)
    unit = study.unit
    payload: dict = {"pose": pose_json(mech, pose), "unit": unit,
                     "position_resolution": figures["position_resolution"],
                     "apparent_mass": figures["apparent_mass"],
                     "apparent_mass_matrix": figures.get("apparent_mass_matrix"),
                     "isotropic_force": iso,
                     "force_resolution": figures["force_resolution"],
                     "actuator_limit": limit, "inputs": figures["inputs"]}
    lines = [header(study), f"pose {pose_text(mech, pose, study.unit)}",
             "position resolution "
             + _figure(figures["position_resolution"], ".6g", "- (no [actuators] encoder_cpr)")
             + ("" if figures["position_resolution"] is None else f" {unit}")]
    mass = figures["apparent_mass"]
    if mass is None:
        lines.append("apparent mass - (no [links] table nor [actuators] rotor_inertia)")
    else:
        lines.append(f"apparent mass {mass['min']:.6g} to {mass['max']:.6g} kg"
                     f" (ratio {mass['ratio']:.4g})")
        if "rotational" in mass:
            lines.append(f"apparent rotational inertia {mass['rotational']:.6g} kg·{unit}²")
    lines.append(f"isotropic force {iso:.6g} N")
    if statics.moment_column(mech) is not None:
        payload["isotropic_torque"] = statics.isotropic_torque(mech, pose, limit)
        lines.append(f"isotropic torque {payload['isotropic_torque']:.6g} N·{unit}")
    lines.append("force resolution "
                 + _figure(figures["force_resolution"], ".6g",
                           "- (no [actuators] torque_constant and current_step)")
                 + ("" if figures["force_resolution"] is None else " N"))
    emit(args, payload, "\n".join(lines))
    return 0
