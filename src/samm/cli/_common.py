"""What the commands share: the study, numbers from the command line, the pose and the
actuators through the mechanism protocol, ``--json`` (strict JSON), headers, units, the checks
before a map, and the first run's notice.

Angles are degrees on the command line and in JSON; the library works in radians.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence

import numpy as np

from .._checks import MAX_MAGNITUDE
from ..io.jsonio import dumps
from .parser import UsageError


def study_of(args):
    """The study of a command's STUDY, ``--preset`` and ``--set`` arguments."""
    from ..study import load_study

    return load_study(args.study, preset=args.preset, overrides=args.overrides)


def emit(args, payload: dict, text: str) -> None:
    """Print ``payload`` as strict JSON (NaN and infinity as null) with ``--json``, else
    ``text``."""
    if args.json:
        print(dumps(payload, indent=2))
    else:
        print(text)


def header(study) -> str:
    """The first line of a command's text: the study, its mechanism and the design."""
    m = study.mechanism
    return f"{study.name} ({m.type}): {m.describe(study.unit)}"


def units_of(study):
    """The study's :class:`samm.workspaces.characteristics.Units`."""
    from ..workspaces.characteristics import Units

    return Units.of_study(study)


# -------------------------------------------------------------------------- numbers and poses
def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def numbers(args, names: Sequence[tuple[str, str]]) -> dict[str, list[float] | None]:
    """The numeric multi-value options ``names`` ((dest, flag) pairs) as floats.

    A last value that is no number, when no STUDY was given, is the STUDY (``--pose 1 2 3
    study.toml``): the option takes as many values as the mechanism has coordinates.
    """
    out: dict[str, list[float] | None] = {}
    for dest, flag in names:
        raw = getattr(args, dest)
        if raw is None:
            out[dest] = None
            continue
        raw = list(raw)
        if args.study is None and len(raw) > 1 and not _is_number(raw[-1]):
            args.study = raw.pop()
        values = []
        for text in raw:
            if not _is_number(text):
                raise UsageError(f"samm {args.command}: error: argument {flag}: invalid float"
                                 f" value: {text!r}")
            if dest in ("forces", "wrench") and not math.isfinite(float(text)):
                # (--pose and the actuator values are checked with the mechanism's count)
                raise UsageError(f"samm {args.command}: error: {flag} values must be finite,"
                                 f" got {text!r}")
            if math.isfinite(float(text)) and abs(float(text)) > MAX_MAGNITUDE:
                # the study's own bound on a number: beyond it the kinematics overflow
                raise UsageError(f"samm {args.command}: error: argument {flag}: {text} is too"
                                 f" large (at most {MAX_MAGNITUDE:g} in magnitude)")
            values.append(float(text))
        out[dest] = values
    return out


def count(args, flag: str, values: list[float], names: Sequence[str], what: str) -> None:
    """Refuse ``values`` of ``flag`` unless there is one per name of ``names``."""
    if len(values) != len(names):
        raise UsageError(f"samm {args.command}: error: argument {flag}: expected {len(names)}"
                         f" arguments ({what}: {' '.join(names)}), got {len(values)}")


def pose_radians(args, mech, values: list[float]) -> list[float]:
    """``--pose`` values (angles in degrees) as the mechanism's pose (radians), checked."""
    count(args, "--pose", values, [c.name for c in mech.pose],
          f"the pose coordinates of {mech.type}")
    if not all(map(math.isfinite, values)):
        raise UsageError(f"samm {args.command}: error: --pose values must be finite")
    return [math.radians(v) if c.dimension == "angle" else v
            for c, v in zip(mech.pose, values, strict=True)]


def pose_json(mech, pose) -> dict[str, float]:
    """The pose for JSON: angles in degrees, tidied (30.0, not 29.999999999999996)."""
    from .._units import tidy_degrees

    return {c.name: tidy_degrees(float(v)) if c.dimension == "angle" else float(v)
            for c, v in zip(mech.pose, pose, strict=True)}


def pose_text(mech, pose, unit: str | None = None) -> str:
    """The pose as ``x=1 y=2 phi=30 deg``; with the study's length ``unit``, its lengths say it:
    ``x=1 in, y=2 in, phi=30 deg``."""
    if unit is None:
        return " ".join(f"{k}={v:g}" + (" deg" if c.dimension == "angle" else "")
                        for c, (k, v) in zip(mech.pose, pose_json(mech, pose).items(),
                                             strict=True))
    return ", ".join(f"{k}={v:g}" + (" deg" if c.dimension == "angle" else
                                     f" {unit}" if c.dimension == "length" else "")
                     for c, (k, v) in zip(mech.pose, pose_json(mech, pose).items(), strict=True))


def revolute(a) -> bool:
    """Whether actuator ``a`` is revolute (its values are angles: degrees outside)."""
    return a.kind == "revolute"


def actuators_key(mech) -> str:
    """The JSON key of actuator values: lengths (prismatic), angles (revolute, degrees)."""
    kinds = {a.kind for a in mech.actuators}
    return "lengths" if kinds == {"prismatic"} else "angles" if kinds == {"revolute"} \
        else "values"


def actuators_flag(mech) -> str:
    """The option that gives ``samm fk`` the mechanism's actuator values."""
    kinds = {a.kind for a in mech.actuators}
    return "--lengths" if kinds == {"prismatic"} else "--joints" if kinds == {"revolute"} \
        else "--lengths/--joints"


def actuator_json(mech, values) -> list[float | None]:
    """Actuator values for JSON: angles in degrees, an unreachable value as null."""
    return [None if not math.isfinite(v) else math.degrees(v) if revolute(a) else float(v)
            for a, v in zip(mech.actuators, values, strict=True)]


def limit_text(mech, i: int, unit: str = "") -> str:
    """`` (limits 3 to 10 in)`` for actuator ``i`` where the mechanism states its range (a
    prismatic actuator's in the study's length ``unit``, a revolute one's in degrees)."""
    rng = mech.actuator_range()
    if rng is None:
        return ""
    a = mech.actuators[i]
    lo, hi = (math.degrees(float(r[i])) if revolute(a) else float(r[i]) for r in rng)
    return f" (limits {lo:g} to {hi:g}{' deg' if revolute(a) else length_suffix(unit)})"


def length_suffix(unit: str) -> str:
    """`` in`` after a length in the study's unit (nothing when the unit is not known)."""
    return f" {unit}" if unit else ""


def limits_note(mech, pose, unit: str = "") -> tuple[bool, list[bool], str | None]:
    """Whether the pose can be reached within the actuator limits: (reachable, each
    actuator within its limits, a sentence naming those outside, or None when all are in;
    lengths in the study's ``unit``)."""
    values = np.asarray(mech.ik(pose), dtype=np.float64)
    if not np.all(np.isfinite(values)):
        return False, [False] * len(mech.actuators), \
            "the pose is out of reach (no inverse kinematics solution)"
    inside = [bool(v) for v in mech.actuators_within_limits(values)]
    if all(inside):
        return True, inside, None
    outside = []
    for i, (a, v, ok) in enumerate(zip(mech.actuators, values, inside, strict=True)):
        if not ok:
            shown = f"{math.degrees(v):.6g} deg" if revolute(a) else f"{v:.6g}{length_suffix(unit)}"
            outside.append(f"{a.name} = {shown}{limit_text(mech, i, unit)}")
    return True, inside, ("the pose is outside the actuator limits: " + ", ".join(outside)
                          + "; the device cannot take it")


# ------------------------------------------------------------------------------ maps, files
def step_of(args, default: float) -> float:
    """``--step``, checked positive, or ``default``."""
    if args.step is None:
        return default
    if not (math.isfinite(args.step) and args.step > 0):
        raise UsageError(f"samm {args.command}: error: --step must be positive, got {args.step}")
    return args.step


def plot_path(args):
    """``--plot`` as a Path (a .png, .svg or .pdf in an existing folder), or None."""
    from pathlib import Path

    if args.plot is None:
        return None
    path = Path(args.plot)
    if path.suffix.lower() not in (".png", ".svg", ".pdf"):
        raise UsageError(f"samm {args.command}: error: --plot {args.plot}: use a .png, .svg or"
                         " .pdf file name")
    if path.parent and not path.parent.exists():
        raise UsageError(f"samm {args.command}: error: --plot {args.plot}: folder"
                         f" {str(path.parent)!r} does not exist")
    return path


def check_map(study, step: float, args, default_key: str, *, n_phi: int | None = None,
              n_layers: int = 0) -> None:
    """Refuse a map beyond the memory limit before computing it, naming --step or the key."""
    from ..maps import check_map_size, phi_count

    ws = study.workspace
    if n_phi is None:
        n_phi = phi_count(ws.phi_min, ws.phi_max, ws.phi_step)
    if isinstance(step, int | float) and math.isfinite(step) and step > 0:
        check_map_size(study.mechanism.grid_half_width(), step, n_phi, n_layers,
                       key="--step" if args.step is not None else default_key,
                       phi_key="workspace.phi_step", phi_value=math.degrees(ws.phi_step))


def first_run_notice(args, operation: str, study=None) -> None:
    """Say on stderr, before a cold compile, that the first run compiles the kernels.

    Shown only when a kernel the library's ``operation`` (a key of
    :data:`samm._jit.FIRST_CALLS`) starts with has nothing in the on-disk cache (the check
    reads Numba's index files only), and never with ``--json``. With the ``study`` the command
    runs, the estimate is its mechanism's and its layers' (:func:`samm._jit.cold_start_seconds`).
    """
    if getattr(args, "json", False):
        return
    from .._jit import cold_start_seconds

    seconds = cold_start_seconds(operation, study)
    if seconds:
        print(f"samm: compiling kernels, first run only — about {seconds} s (later runs load"
              " them from the on-disk cache)", file=sys.stderr, flush=True)
