"""The kinematics commands of one design at a pose: ``ik``, ``fk``, ``jacobian``, ``force``
and ``conditioning`` (the best characteristic length, at a pose or over a workspace)."""

from __future__ import annotations

import math

import numpy as np

from ..errors import ActuatorValueError, NotAvailableError
from ._common import (
    UsageError,
    actuator_json,
    actuators_flag,
    actuators_key,
    check_map,
    count,
    emit,
    first_run_notice,
    header,
    length_suffix,
    limit_text,
    limits_note,
    numbers,
    pose_json,
    pose_radians,
    pose_text,
    revolute,
    step_of,
    study_of,
)
from .parser import (
    actuator_names,
    add_allow_large,
    add_pose_arg,
    add_study_args,
    per_mechanism,
    study_command,
    wrench_components,
)


def add_parsers(sub) -> None:
    """Add ``ik``, ``fk``, ``jacobian``, ``force`` and ``conditioning`` to ``sub``."""
    actuators = per_mechanism(actuator_names)
    p = study_command(sub, "ik",
                      "Inverse kinematics: the actuator values of a handle pose (a prismatic"
                      " actuator's leg length or slider position along its rail, in the study's"
                      " unit; a revolute one's angle in degrees; in the study's working mode:"
                      f" {actuators}), and whether each lies within its limits.")
    add_study_args(p)
    add_pose_arg(p)
    p.set_defaults(run=_run_ik)

    p = study_command(sub, "fk",
                      "Forward kinematics: every pose (assembly mode) of the actuator values"
                      f" ({actuators}), each with its det J. Actuator limits are reported, not"
                      " applied.")
    add_study_args(p)
    p.add_argument("--lengths", "--joints", "--actuators", dest="actuators", nargs="+",
                   required=True,
                   metavar="V", help="actuator values, one per actuator (a prismatic"
                                     " actuator's leg length or signed slider position, in"
                                     " the study's unit; a revolute one's angle in degrees)")
    p.set_defaults(run=_run_fk)

    conventions = per_mechanism(lambda cls: cls.jacobian_doc.replace("; ", ", "))
    p = study_command(sub, "jacobian",
                      f"The Jacobian J in the mechanism's convention ({conventions}), det J, the"
                      " manipulability ω the maps use (method.md §2.11) and, optionally,"
                      " statics: the handle wrench from actuator forces (--forces) or the"
                      " actuator forces rendering a wrench (--wrench).")
    add_study_args(p)
    add_pose_arg(p)
    g = p.add_mutually_exclusive_group()
    g.add_argument("--forces", nargs="+", metavar="F",
                   help="actuator forces or torques, one per actuator: print the handle wrench")
    g.add_argument("--wrench", nargs="+", metavar="W",
                   help="wanted handle wrench (M: the moment about the handle;"
                        f" {per_mechanism(wrench_components)}): print the actuator forces or"
                        " torques rendering it")
    p.set_defaults(run=_run_jacobian)

    p = study_command(sub, "force",
                      "Force capability at a pose: with every actuator within its limits"
                      " ([actuators] limit and transmission, or the deprecated"
                      " workspace.actuator_limit; N for prismatic, N times the length unit for"
                      " revolute actuators; 1 when not set), the isotropic force (the largest"
                      " force available in every direction with zero moment, N), the isotropic"
                      " torque (3-DOF mechanisms: the largest moment with zero force), the"
                      " largest force along --direction, and the vertices of the zero-moment"
                      " force polygon (the force polytope's, for a spatial mechanism).")
    add_study_args(p)
    add_pose_arg(p)
    p.add_argument("--direction", nargs="+", metavar="F",
                   help="a force direction, FX FY (FX FY FZ for a spatial mechanism): print"
                        " the largest force along it")
    p.set_defaults(run=_run_force)

    p = study_command(sub, "conditioning",
                      "The characteristic length L that makes the design's Jacobian best"
                      " conditioned (method.md §2.9; Angeles: the L minimizing the condition"
                      " number kappa of the Jacobian with its rotation part scaled by L): at"
                      " --pose, the L maximizing 1/kappa there; otherwise, over the largest"
                      " workspace of the study's design (its map at --step, every orientation"
                      " of the range), the L maximizing the mean 1/kappa, the global"
                      " conditioning index (Gosselin & Angeles 1991). Prints L (study unit)"
                      " and 1/kappa (or the index) at L, at the mechanism's default L and at"
                      " workspace.characteristic_length when the study sets it. 3-DOF"
                      " mechanisms only"
                      f" ({', '.join(_three_dof())}).")
    add_study_args(p)
    add_pose_arg(p, required=False)
    p.add_argument("--step", type=float, metavar="S",
                   help="handle grid step of the workspace map (default: workspace.h_step)")
    p.add_argument("--bounds", nargs=2, type=float, metavar=("LO", "HI"),
                   help="search interval for L, study unit (default: 1e-4 to 10 times the"
                        " half-width of the design's handle grid)")
    add_allow_large(p)
    p.set_defaults(run=_run_conditioning)


def _three_dof() -> list[str]:
    from ..mechanisms import registered_mechanisms

    return [kind for kind, cls in registered_mechanisms().items()
            if len(cls.pose) == 3 and cls.orientation_index() is not None]


def _run_ik(args) -> int:
    given = numbers(args, [("pose", "--pose")])
    study = study_of(args)
    mech = study.mechanism
    pose = pose_radians(args, mech, given["pose"])
    values = np.asarray(mech.ik(pose), dtype=np.float64)
    reached = bool(np.all(np.isfinite(values)))
    inside = [bool(v) for v in mech.actuators_within_limits(values)] if reached \
        else [False] * len(values)
    payload = {"pose": pose_json(mech, pose), "actuators": [a.name for a in mech.actuators],
               actuators_key(mech): actuator_json(mech, values), "reachable": reached,
               "within_limits": reached and all(inside), "actuators_within_limits": inside}
    lines = [header(study), f"pose {pose_text(mech, pose, study.unit)}"]
    if not reached:
        lines.append("no solution: the pose is out of reach")
    else:
        for i, (a, v, ok) in enumerate(zip(mech.actuators, values, inside, strict=True)):
            shown = (f"{math.degrees(v):.9g} deg" if revolute(a)
                     else f"{v:.9g}{length_suffix(study.unit)}")
            lines.append(f"  {a.name} = {shown}"
                         + ("" if ok else f"   (outside limits){limit_text(mech, i, study.unit)}"))
        note = limits_note(mech, pose, study.unit)[2]
        if note:
            lines.append(f"note: {note}")
    emit(args, payload, "\n".join(lines))
    return 0


def _run_fk(args) -> int:
    given = numbers(args, [("actuators", "--lengths/--joints")])
    study = study_of(args)
    mech = study.mechanism
    values = given["actuators"]
    flag = actuators_flag(mech)
    count(args, flag, values, [a.name for a in mech.actuators],
           f"the actuators of {mech.type}")
    try:  # each actuator's own domain: legs positive, sliders signed, angles any finite
        mech.check_actuators(values)
    except ActuatorValueError as exc:
        raise UsageError(f"samm fk: error: {flag} {exc.reason}, got {exc.actuator} ="
                         f" {exc.value:g}") from None
    q = [math.radians(v) if revolute(a) else v
         for a, v in zip(mech.actuators, values, strict=True)]
    try:
        sol = mech.fk(q)
    except ValueError as exc:  # lengths out of range, or an architecturally singular design
        raise UsageError(f"samm fk: error: {exc}") from None
    modes = mech.offers("modes")  # a mechanism's mode names, if it has them
    solutions = [{**pose_json(mech, p), "det_j": float(w),
                  **(mech.solution_modes(q, p) if modes else {})}
                 for p, w in zip(sol.poses, sol.det_j, strict=True)]
    inside = bool(np.all(mech.actuators_within_limits(q)))
    payload = {actuators_key(mech): list(values), "within_limits": inside,
               "solutions": solutions}
    shown = ", ".join(f"{a.name}={v:g}" + (" deg" if revolute(a) else "")
                      for a, v in zip(mech.actuators, values, strict=True))
    lines = [header(study), f"actuators {shown}" + ("" if inside else "  (outside the limits)")]
    if not solutions:
        lines.append("no assembly: these actuator values cannot be assembled")
    else:
        lines.append(f"{len(solutions)} assembly mode{'s' if len(solutions) > 1 else ''}:")
        heads = [f"{c.name} (deg)" if c.dimension == "angle" else
                 f"{c.name} ({study.unit})" if c.dimension == "length" else c.name
                 for c in mech.pose]
        lines.append(f"  {'#':>2}  " + " ".join(f"{h:>12}" for h in [*heads, "det J"]))
        for i, s in enumerate(solutions, 1):
            lines.append(f"  {i:>2}  " + " ".join(
                f"{v:12.6g}" if k == "det_j" else f"{v:12.6f}" if isinstance(v, float)
                else f"{k}={v}" for k, v in s.items()))
    emit(args, payload, "\n".join(lines))
    return 0


def _run_jacobian(args) -> int:
    given = numbers(args, [("pose", "--pose"), ("forces", "--forces"), ("wrench", "--wrench")])
    study = study_of(args)
    mech = study.mechanism
    pose = pose_radians(args, mech, given["pose"])
    j = np.asarray(mech.jacobian_at(pose))
    w = mech.det_j_at(pose)
    omega = mech.manipulability_at(pose)  # the mapped manipulability (method.md §2.11)
    payload: dict = {"pose": pose_json(mech, pose), "jacobian": j.tolist(), "det_j": w,
                     "manipulability": omega, "jacobian_units": mech.jacobian_units}
    lines = [header(study), f"pose {pose_text(mech, pose, study.unit)}",
             f"J ({mech.jacobian_doc}):"]
    lines += ["  [" + "  ".join(f"{v:10.6f}" for v in row) + "]" for row in j]
    lines.append(f"det J = {w:.9g}")
    lines.append(f"manipulability omega = {omega:.9g} ({mech.manipulability_doc})")
    try:
        reached, inside, note = limits_note(mech, pose, study.unit)
    except NotAvailableError:  # a mechanism without inverse kinematics or limits
        reached, inside, note = None, None, None
    if reached is not None:
        payload["within_limits"] = reached and all(inside)
        payload["actuators_within_limits"] = inside
    if note:
        lines.append(f"note: {note}")
    names = [c.name for c in mech.wrench]
    if given["forces"] is not None:
        forces = given["forces"]
        count(args, "--forces", forces, [f"f{i + 1}" for i in range(len(mech.actuators))],
               f"one per actuator of {mech.type}")
        f = mech.wrench_from_forces(pose, forces)
        payload["forces"] = forces
        payload["wrench"] = {k: float(v) for k, v in zip(names, f, strict=True)}
        lines.append(f"handle wrench from forces {forces}: "
                     + " ".join(f"{k}={v:.9g}" for k, v in zip(names, f, strict=True)))
    if given["wrench"] is not None:
        wrench = given["wrench"]
        count(args, "--wrench", wrench, names, f"the handle wrench of {mech.type}")
        tau = mech.forces_for_wrench(pose, wrench)
        payload["wrench"] = dict(zip(names, wrench, strict=True))
        payload["forces"] = [float(v) for v in tau]
        lines.append("actuator forces for the wrench: "
                     + ", ".join(f"f{i + 1}={v:.9g}" for i, v in enumerate(tau)))
    emit(args, payload, "\n".join(lines))
    return 0


def _run_force(args) -> int:
    from ..mechanisms import statics

    given = numbers(args, [("pose", "--pose"), ("direction", "--direction")])
    study = study_of(args)
    mech = study.mechanism
    pose = pose_radians(args, mech, given["pose"])
    from ..study import actuator_bounds

    # joint-side limits: [actuators] pairs (times their transmissions), else the one number
    limit = actuator_bounds(study)
    iso = statics.isotropic_force(mech, pose, limit)
    poly = statics.force_polygon(mech, pose, limit)
    payload: dict = {"pose": pose_json(mech, pose), "actuator_limit": limit,
                     "isotropic_force": iso, "polytope_vertices": poly.tolist()}
    limit_text = (f"+-{limit:g} (workspace.actuator_limit)" if isinstance(limit, float | int)
                  else ", ".join(f"[{lo:g}, {hi:g}]" for lo, hi in limit) + " ([actuators])"
                  if study.actuators is not None else ", ".join(f"+-{v:g}" for v in limit))
    lines = [header(study), f"pose {pose_text(mech, pose, study.unit)}",
             f"actuator limits {limit_text}", f"isotropic force {iso:.9g} N"]
    if statics.moment_column(mech) is not None:
        payload["isotropic_torque"] = statics.isotropic_torque(mech, pose, limit)
        lines.append(f"isotropic torque {payload['isotropic_torque']:.9g} N·{study.unit}")
    if given["direction"] is not None:
        u = given["direction"]
        names = [mech.wrench[i].name for i in statics.force_columns(mech)]
        if len(u) != len(names):
            raise UsageError(f"samm {args.command}: error: --direction takes"
                             f" {len(names)} numbers ({' '.join(n.upper() for n in names)})"
                             f" for mechanism {mech.type}, got {len(u)}")
        if not (all(map(math.isfinite, u)) and math.hypot(*u) > 0):
            raise UsageError(f"samm {args.command}: error: --direction must be a nonzero,"
                             f" finite {' '.join(n.upper() for n in names)}, got {u}")
        payload["direction"] = u
        payload["max_force"] = statics.max_force_along(mech, pose, u, limit)
        shown = ", ".join(f"{v:g}" for v in u)
        lines.append(f"largest force along ({shown}): {payload['max_force']:.9g} N")
    if poly.shape[1] == 2:
        lines.append("force polygon (zero moment), N:")
        lines += [f"  ({fx:12.6f}, {fy:12.6f})" for fx, fy in poly]
    else:
        lines.append(f"force polytope, {len(poly)} vertices, N:")
        lines += ["  (" + ", ".join(f"{v:12.6f}" for v in row) + ")" for row in poly]
    emit(args, payload, "\n".join(lines))
    return 0


def _run_conditioning(args) -> int:
    from ..analysis.dexterity import (
        best_characteristic_length,
        default_characteristic_length,
        global_conditioning_index,
        workspace_poses,
    )

    given = numbers(args, [("pose", "--pose")])
    study = study_of(args)
    mech = study.mechanism
    try:
        default = default_characteristic_length(mech)
    except ValueError as exc:
        raise UsageError(f"samm {args.command}: error: {exc}") from None
    bounds = None
    if args.bounds is not None:
        lo, hi = args.bounds
        if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
            raise UsageError(f"samm {args.command}: error: --bounds must be 0 < LO < HI,"
                             f" finite, got {lo:g} {hi:g}")
        bounds = (lo, hi)
    payload: dict = {"unit": study.unit}
    lines = [header(study)]
    if given["pose"] is not None:
        pose = pose_radians(args, mech, given["pose"])
        poses = np.array([pose])
        if not np.isfinite(mech.pose_layer("conditioning", poses, None)[0]):
            raise UsageError(f"samm {args.command}: error: --pose {pose_text(mech, pose)} is not"
                             " usable in the design's working and assembly modes (unreachable,"
                             " beyond a joint limit or a singularity margin)")
        payload["scope"] = "pose"
        payload["pose"] = pose_json(mech, pose)
        what = "1/kappa"
        lines.append(f"pose {pose_text(mech, pose, study.unit)}")
    else:
        from ..analysis.evaluation import evaluate

        step = step_of(args, study.workspace.h_step)
        check_map(study, step, args, "workspace.h_step")
        first_run_notice(args, "evaluate")
        ev = evaluate(mech, study.workspace, step=step)
        if len(ev.workspaces.label) == 0:
            raise UsageError(f"samm {args.command}: error: the design has no workspace at step"
                             f" {step:g} {study.unit} (try --pose, or another design)")
        label = int(ev.workspaces.label[0])
        poses = workspace_poses(ev.map, ev.labels == label)
        payload["scope"] = "workspace"
        payload["workspace"] = {"step": step, "locations": int(poses.shape[0] // ev.map.phis.size),
                                "orientations": int(ev.map.phis.size),
                                "poses": int(poses.shape[0])}
        what = "global conditioning index (mean 1/kappa)"
        lines.append(f"largest workspace at step {step:g} {study.unit}:"
                     f" {payload['workspace']['locations']} locations x"
                     f" {payload['workspace']['orientations']} orientations")
    best = best_characteristic_length(mech, poses, bounds)
    lengths = {"best": best, "default": default,
               "study": study.workspace.characteristic_length}
    values = {k: None if v is None else global_conditioning_index(mech, poses, v)
              for k, v in lengths.items()}
    payload["characteristic_length"] = lengths
    payload["inverse_condition" if payload["scope"] == "pose" else "conditioning_index"] = values
    payload["bounds"] = list(bounds) if bounds is not None else None
    names = {"best": "best L", "default": "default L",
             "study": "workspace.characteristic_length"}
    lines.append(f"{what}:")
    for k, name in names.items():
        if lengths[k] is not None:
            lines.append(f"  {name:<32} {lengths[k]:12.6g} {study.unit}   {values[k]:.6f}")
    emit(args, payload, "\n".join(lines))
    return 0
