"""The ``samm`` command line: thin — it parses, calls the library and prints.

Angles are degrees on the command line and in JSON; the library works in radians.
Usage errors exit with status 2 and one line naming the problem.
"""

from __future__ import annotations

import argparse
import math
import re
import sys
from collections.abc import Sequence

import numpy as np

from .errors import ActuatorValueError, ConfigError, NotAvailableError, SammError
from .io.jsonio import dumps
from .io.names import safe_name

__all__ = ["main", "safe_name"]

EXIT_USAGE = 2
EXIT_ERROR = 1
EXIT_INTERRUPTED = 130  # 128 + SIGINT, what a shell reports for a command stopped by Ctrl-C


class UsageError(Exception):
    """A bad command line; printed as one line, exit status 2."""


# What argparse takes for a value rather than an option: a word starting with "-" then a digit,
# or "-." then a digit (-2, -2., -.5, -9.8e-05, -2E+1; argparse's own pattern knows only -N and
# -N.N, so `--pose -9.8e-05 5 30` failed). A malformed one (-1e) is then a value, refused by
# the option's own check with its name ("argument --pose: invalid float value: '-1e'").
_NEGATIVE_NUMBER = re.compile(r"^-\.?\d")


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        # set before any option is added, so argparse's _has_negative_number_optionals stays
        # empty (no option looks like a number) and every such word is a value
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def error(self, message: str):  # one line instead of argparse's usage block
        raise UsageError(f"{self.prog}: error: {message} (see '{self.prog} --help')")


_STUDY_HELP = """\
The mechanism comes from a study file (STUDY, TOML; its [mechanism] table) or a built-in preset
(--preset NAME); with neither, the default preset harris2010 is used. Repeated
--set section.key=VALUE overrides any value (VALUE in TOML syntax, e.g.
--set workspace.h_step=0.3 --set workspace.phi_max=45). Lengths are in the study's unit
(its top-level unit: in, mm, cm or m; --set unit=mm), angles in degrees."""


def _add_study_args(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("study")
    g.add_argument("study", nargs="?", metavar="STUDY", help="a study file (TOML)")
    g.add_argument("--preset", metavar="NAME", help="a built-in preset (see 'samm preset list')")
    g.add_argument(
        "--set", dest="overrides", action="append", default=[], metavar="SECTION.KEY=VALUE",
        help="override one value of the study (repeatable; VALUE in TOML syntax)",
    )
    p.add_argument("--json", action="store_true", help="print machine-readable JSON")


def _add_pose_arg(p: argparse.ArgumentParser, required: bool = True) -> None:
    p.add_argument(
        "--pose", nargs="+", metavar="C", required=required,
        help="handle pose, one value per pose coordinate of the mechanism, angles in degrees"
             " (3-RPR: X Y PHI; 2R arm: X Y)",
    )


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``samm`` and its commands (the defaults are the library's)."""
    from .analysis.aspects import DEFAULT_PHI_RANGE_DEGREES, DEFAULT_PHI_STEP_DEGREES
    from .analysis.cusps import DEFAULT_LENGTHS_PER_LEG
    from .explorer.server import DEFAULT_HOST, DEFAULT_PORT

    parser = _Parser(
        prog="samm",
        description=(
            "samm: optimal kinematic design of haptic interfaces (planar 3-RPR, serial 2R arm),"
            " by\n"
            "singularity avoidance and manipulability maximization (Harris 2010).\n\n"
            "  a whole study:  optimize (sweep, select, rank, report), report, explore\n"
            "  one design:     evaluate (workspaces), map (det J at one angle), aspects\n"
            "  to build one:   export (design sheet, dimensioned SVG/DXF drawing)\n"
            "  kinematics:     ik, fk (every assembly mode), jacobian (and statics), force,\n"
            "                  conditioning (the best characteristic length)\n"
            "  side by side:   compare (two or more studies' designs)\n"
            "  study files:    preset list | preset show NAME"
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="Run 'samm COMMAND --help' for a command's options.",
    )
    parser.add_argument("--version", action="version", version=f"samm {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    def command(name: str, summary: str, description: str) -> argparse.ArgumentParser:
        return sub.add_parser(
            name, help=summary, description=f"{description}\n\n{_STUDY_HELP}",
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )

    p = command("ik", "inverse kinematics: actuator values of a pose",
                "Inverse kinematics: the actuator values of a handle pose (3-RPR: the leg"
                " lengths d1, d2, d3; 2R arm: the joint angles theta1, theta2 on the study's"
                " elbow branch, in degrees), and whether each lies within its limits.")
    _add_study_args(p)
    _add_pose_arg(p)
    p.set_defaults(run=_run_ik)

    p = command("fk", "forward kinematics: every pose of given actuator values",
                "Forward kinematics: every pose (assembly mode) of the actuator values (3-RPR:"
                " leg lengths D1 D2 D3, up to six modes, each verified by inverse kinematics;"
                " 2R arm: joint angles in degrees, one pose), with its det J. Actuator limits"
                " are reported, not applied.")
    _add_study_args(p)
    p.add_argument("--lengths", "--joints", "--actuators", dest="actuators", nargs="+",
                   required=True,
                   metavar="V", help="actuator values, one per actuator (lengths of prismatic"
                                     " actuators, angles in degrees of revolute ones)")
    p.set_defaults(run=_run_fk)

    p = command("jacobian", "Jacobian and manipulability (det J) at a pose",
                "The Jacobian J in the mechanism's convention (3-RPR: qdot = J xdot, its third"
                " column per radian of phi; 2R arm: xdot = J thetadot), the manipulability"
                " det J and, optionally, statics: the handle wrench from actuator forces"
                " (--forces) or the actuator forces rendering a wrench (--wrench).")
    _add_study_args(p)
    _add_pose_arg(p)
    g = p.add_mutually_exclusive_group()
    g.add_argument("--forces", nargs="+", metavar="F",
                   help="actuator forces or torques, one per actuator: print the handle wrench")
    g.add_argument("--wrench", nargs="+", metavar="W",
                   help="wanted handle wrench (3-RPR: FX FY M, the moment about H; 2R arm:"
                        " FX FY): print the actuator forces or torques rendering it")
    p.set_defaults(run=_run_jacobian)

    p = command("force", "force capability at a pose from the actuator limits",
                "Force capability at a pose: with every actuator within its limits"
                " ([actuators] limit and transmission, or the deprecated"
                " workspace.actuator_limit; N for prismatic, N times the length unit for"
                " revolute actuators; 1 when not set), the isotropic force (the largest force"
                " available in every direction with zero moment, N), the isotropic torque"
                " (3-RPR: the largest moment with zero force), the largest force along"
                " --direction, and the vertices of the zero-moment force polygon.")
    _add_study_args(p)
    _add_pose_arg(p)
    p.add_argument("--direction", nargs=2, metavar=("FX", "FY"),
                   help="a force direction: print the largest force along it")
    p.set_defaults(run=_run_force)

    _add_conditioning_parser(command)
    _add_compare_parser(sub)

    p = command("evaluate", "map one design and characterize its workspaces",
                "Evaluate one design (method.md §2.2-2.4): its manipulability map over the"
                " handle grid and the orientation range of [workspace], split into"
                " singularity-free workspaces, each characterized (area, perimeter, compactness,"
                " mean, std, median, inscribed disc, ...). Largest workspace first.")
    _add_study_args(p)
    p.add_argument("--step", type=float, metavar="S",
                   help="handle grid step (default: workspace.h_step)")
    p.add_argument("--plot", metavar="FILE", help="draw the map, workspaces and device (PNG, SVG)")
    _add_allow_large(p)
    p.set_defaults(run=_run_evaluate)

    p = command("aspects", "singularity-free regions of one design and its cusp check",
                "The aspects of one design (method.md §3.2): the connected regions of poses"
                " (x, y, phi) within the joint limits where det J keeps one sign, on a pose grid"
                " (the reachable box at --step, phi over --phi-range at --phi-step; the whole"
                " circle wraps round), counted and characterized (cells, volume, bounding"
                " box, centroid, phi extent); and the cusp check (method.md §3.3): whether the"
                " design can change assembly mode without crossing a singularity within its"
                " leg limits (two FK solutions of one det J sign joined by a checked"
                " singularity-free path). Largest aspect first.")
    _add_study_args(p)
    p.add_argument("--step", type=float, metavar="S",
                   help="handle step of the pose grid (default: the reachable box's larger"
                        " side / 40)")
    p.add_argument("--phi-step", type=float, default=DEFAULT_PHI_STEP_DEGREES, metavar="DEG",
                   help=f"orientation step in degrees (default {DEFAULT_PHI_STEP_DEGREES:g})")
    p.add_argument("--phi-range", type=float, nargs=2, default=DEFAULT_PHI_RANGE_DEGREES,
                   metavar=("MIN", "MAX"),
                   help="orientation range in degrees (default"
                        f" {' '.join(f'{v:g}' for v in DEFAULT_PHI_RANGE_DEGREES)}: the whole"
                        " circle)")
    p.add_argument("--lengths-per-leg", type=int, default=DEFAULT_LENGTHS_PER_LEG, metavar="N",
                   help="leg-length samples per leg of the cusp check (default"
                        f" {DEFAULT_LENGTHS_PER_LEG})")
    p.add_argument("--plot", metavar="FILE", help="draw the aspects (PNG, SVG)")
    p.set_defaults(run=_run_aspects)

    p = command("map", "draw a fixed-phi manipulability map",
                "Draw det J over the handle grid at one plate angle (the thesis's Figures 2-5"
                " and 2-7): contours of det J, the singular curve and the unreachable region.")
    _add_study_args(p)
    p.add_argument("--phi", type=float, default=0.0, metavar="DEG",
                   help="plate angle in degrees (default 0)")
    p.add_argument("--step", type=float, metavar="S",
                   help="handle grid step (default: workspace.final_h_step)")
    p.add_argument("--plot", metavar="FILE", help="output figure (PNG, SVG)")
    p.add_argument("--save", metavar="FILE",
                   help="save the map's numbers: FILE.npy, the drawn quantity (det J, or --layer)"
                        " as an array of shape (ny, nx), rows along y from the grid origin the"
                        " JSON gives, NaN where unreachable; FILE.csv, one row per grid point:"
                        " x, y (study unit), det J (and the layer)")
    p.add_argument("--layer", metavar="NAME",
                   help="draw this extra map layer (e.g. conditioning) instead of det J, and"
                        " report its min, max and number of points where it is defined")
    _add_allow_large(p)
    p.set_defaults(run=_run_map)

    p = command("optimize", "run a whole study: sweep, select, rank",
                "Run a study (method.md §2): every design of [design] is mapped at"
                " workspace.h_step and its workspaces characterized, one row per workspace"
                " streamed chunk by chunk to DIR/candidates.parquet (DIR/manifest.json lets an"
                " interrupted run continue with --resume; a damaged or replaced part is"
                " computed again); then [selection]: thresholds,"
                " Pareto filter (DIR/pareto.parquet), smart Pareto filter, re-mapping of the"
                " kept designs at workspace.final_h_step and trade-off ranks"
                " (DIR/smart.parquet); DIR/summary.json holds counts, timings and the grid"
                " convergence of the kept set (are the kept designs still Pareto-optimal among"
                " themselves at the final step, how far did their characteristics move)."
                " Prints the ranked designs (--json: the summary), and the counts of the"
                " study's declared reference (e.g. the thesis's) beside its own; a threshold"
                " that removes no candidate is warned about on stderr. With no --out the run"
                " goes to ./results/NAME-TIMESTAMP/. To select again with other settings,"
                " run --out DIR --resume with the changed [selection] (e.g. --set"
                " selection.k=5): the sweep is not repeated.")
    _add_study_args(p)
    p.add_argument("--out", metavar="DIR", help="run directory (new, or the one to resume)")
    p.add_argument("--resume", action="store_true",
                   help="continue the interrupted run in --out (same study required, but"
                        " for [selection]: a study that changes only [selection] re-selects"
                        " the run's candidates, without sweeping again)")
    p.add_argument("--threads", type=int, metavar="N", help="compute threads (default: all cores)")
    p.add_argument("--chunk-size", type=int, metavar="N", default=None,
                   help="designs per chunk, the unit of resumption and of a Dask task"
                        " (default 8192; smaller chunks give a cluster more tasks, larger ones"
                        " cost less per design)")
    p.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                   help="show a progress line (default: on a terminal, not in CI)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--scheduler", metavar="ADDRESS",
                   help="run the sweep's chunks on the Dask cluster at ADDRESS"
                        " (e.g. tcp://host:8786); see docs/cluster.md")
    g.add_argument("--workers", type=int, metavar="N",
                   help="run the sweep on a local Dask cluster of N worker processes")
    p.add_argument("--report", action=argparse.BooleanOptionalAction, default=True,
                   help="write DIR/report.html and DIR/figures/ at the end (default: yes)")
    p.add_argument("--convergence", nargs="?", const="auto", default=None, metavar="STEP",
                   help="also sweep the study at a second handle step STEP into"
                        " DIR/convergence/ and report the overlap of the two kept sets"
                        " (default STEP: workspace.final_h_step, or half workspace.h_step"
                        " when the two are equal)")
    p.add_argument("--baseline", metavar="DIR",
                   help='with design.strategy = "nsga2": a finished grid run (a DIR of'
                        " samm optimize) whose front the search's hypervolume is measured"
                        " against, per generation (summary.json's search)")
    _add_allow_large(p)
    p.set_defaults(run=_run_optimize)

    p = sub.add_parser(
        "explore", help="browse a finished run in a local web app",
        description="Serve the design explorer of a finished run (the DIR of 'samm optimize')"
                    " on this machine: set thresholds, objectives, the reduction method and"
                    " trade-off weights and see the Pareto and reduced sets and the ranking"
                    " recomputed; hover and click designs for their maps, compare two, export"
                    " one as a study file. Prints the URL. Needs samm[explore] (fastapi,"
                    " uvicorn).")
    p.add_argument("run_dir", metavar="DIR", help="a finished run directory")
    p.add_argument("--host", default=DEFAULT_HOST,
                   help=f"address to listen on (default {DEFAULT_HOST}, this machine only; any"
                        " other address is reachable from the network and is served with a"
                        " warning)")
    p.add_argument("--port", type=int, default=DEFAULT_PORT,
                   help=f"port to listen on (default {DEFAULT_PORT}; 0: any free port)")
    p.add_argument("--allow-host", dest="allow_hosts", action="append", default=[],
                   metavar="NAME",
                   help="also answer requests whose Host header is NAME (repeatable; the"
                        " address listened on, this machine's names and the loopback names"
                        " are always allowed; '*': any host, no check)")
    p.add_argument("--open", action="store_true", help="open the app in the default browser")
    p.set_defaults(run=_run_explore)

    p = sub.add_parser("report", help="write the HTML report of a finished study",
                       description="Write DIR/report.html (one self-contained page: figures"
                       " embedded, no script, no network) and DIR/figures/ (each figure as PNG"
                       " and SVG) for the run directory DIR of 'samm optimize'; print the"
                       " page's path. Lengths are labelled in the study's unit, as the run"
                       " stored it.")
    p.add_argument("run_dir", metavar="DIR", help="the run directory of 'samm optimize'")
    p.add_argument("--figures", action=argparse.BooleanOptionalAction, default=True,
                   help="draw the figures (default: yes; needs matplotlib)")
    p.add_argument("--shared-scale", action="store_true",
                   help="draw every kept design's |det J| map on one colour scale")
    p.set_defaults(run=_run_report)

    _add_export_parser(sub)

    p = sub.add_parser("preset", help="list the built-in presets or print one as a study file",
                       description="Built-in presets: 'samm preset list' names them; 'samm preset"
                       " show NAME' prints one as a study file to start from.")
    psub = p.add_subparsers(dest="preset_command", metavar="ACTION", parser_class=_Parser)
    psub.add_parser("list", help="name the built-in presets").set_defaults(run=_run_preset_list)
    ps = psub.add_parser("show", help="print a preset as a study file")
    ps.add_argument("name", metavar="NAME", help="preset name")
    ps.set_defaults(run=_run_preset_show)
    return parser


def _add_export_parser(sub) -> None:
    p = sub.add_parser(
        "export", help="export one design of a finished run: design sheet and drawing",
        description="Write the engineering export of one design of the run directory DIR of"
                    " 'samm optimize' into --out (default DIR/export-design-ID; refused when it"
                    " holds files, unless --force): design-ID.json and .csv (the design sheet:"
                    " joint coordinates, dimensions in the study's unit, the actuator ranges"
                    " used over the design's workspace at the final step beside their limits,"
                    " the actuator efforts per unit handle force over it), design-ID.svg and"
                    " design-ID.dxf (a dimensioned drawing of the base and the plate; the DXF"
                    " needs ezdxf: pip install 'samm[cad]').")
    p.add_argument("run_dir", metavar="DIR", help="the run directory of 'samm optimize'")
    p.add_argument("--design", type=int, required=True, metavar="ID",
                   help="the design id (as in the ranked table, the report or the explorer)")
    p.add_argument("--out", metavar="OUT", help="the directory to write into")
    p.add_argument("--force", action="store_true",
                   help="write into --out even when it holds files")
    p.add_argument("--dxf", action=argparse.BooleanOptionalAction, default=True,
                   help="also write the DXF drawing (default: yes; needs ezdxf)")
    p.add_argument("--json", action="store_true", help="print the design sheet as JSON")
    p.set_defaults(run=_run_export)


def _run_export(args) -> int:
    from pathlib import Path

    from .exports import ExportError, export_design, require_ezdxf
    from .io.store import RunDirectoryError

    run_dir = Path(args.run_dir)
    if not run_dir.is_dir():
        what = "is not a directory" if run_dir.exists() else "does not exist"
        raise UsageError(f"samm export: error: {args.run_dir}: {what}")
    out = Path(args.out) if args.out else run_dir / f"export-design-{args.design}"
    if out.exists() and not out.is_dir():
        raise UsageError(f"samm export: error: --out {out}: exists and is not a directory")
    if out.is_dir() and any(out.iterdir()) and not args.force:
        raise UsageError(f"samm export: error: --out {out}: already holds files (--force to"
                         " write into it)")
    try:
        if args.dxf:
            require_ezdxf()
        result = export_design(run_dir, args.design, out, force=args.force, dxf=args.dxf)
    except (ExportError, RunDirectoryError) as exc:
        raise UsageError(f"samm export: error: {exc}") from None
    s = result.sheet
    lines = [f"design {s['design_id']} of {s['study']} ({s['mechanism_type']}):"
             f" {s['description']}"]
    for a in s["actuators"]:
        lim = ("" if a["limit_min"] is None else
               f" (limits {a['limit_min']:.4g} to {a['limit_max']:.4g})")
        lines.append(f"  {a['name']} used {a['used_min']:.4g} to {a['used_max']:.4g}"
                     f" {a['unit']}{lim}")
    lines += [f"wrote {p}" for p in result.files.values()]
    _emit(args, {**s, "files": {k: str(v) for k, v in result.files.items()}}, "\n".join(lines))
    return 0


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("samm")
    except PackageNotFoundError:  # running from a source tree
        return "unknown"


def _add_allow_large(p: argparse.ArgumentParser) -> None:
    p.add_argument("--allow-large", action="store_true",
                   help="lift the memory limit: without it, a map, design space or sweep"
                        " estimated to need more than 2 GiB (or SAMM_MEMORY_LIMIT) is refused"
                        " before anything is allocated, with the estimate and the key to"
                        " change (SAMM_ALLOW_LARGE=1 does the same)")


# ----------------------------------------------------------------------------------------------
def _study(args):
    from .study import load_study

    return load_study(args.study, preset=args.preset, overrides=args.overrides)


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _numbers(args, names: Sequence[tuple[str, str]]) -> dict[str, list[float] | None]:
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
            values.append(float(text))
        out[dest] = values
    return out


def _count(args, flag: str, values: list[float], names: Sequence[str], what: str) -> None:
    if len(values) != len(names):
        raise UsageError(f"samm {args.command}: error: argument {flag}: expected {len(names)}"
                         f" arguments ({what}: {' '.join(names)}), got {len(values)}")


def _pose_radians(args, mech, values: list[float]) -> list[float]:
    _count(args, "--pose", values, [c.name for c in mech.pose],
           f"the pose coordinates of {mech.type}")
    if not all(map(math.isfinite, values)):
        raise UsageError(f"samm {args.command}: error: --pose values must be finite")
    return [math.radians(v) if c.dimension == "angle" else v
            for c, v in zip(mech.pose, values, strict=True)]


def _pose_json(mech, pose) -> dict[str, float]:
    """The pose for JSON: angles in degrees, tidied (30.0, not 29.999999999999996)."""
    from ._units import tidy_degrees

    return {c.name: tidy_degrees(float(v)) if c.dimension == "angle" else float(v)
            for c, v in zip(mech.pose, pose, strict=True)}


def _pose_text(mech, pose) -> str:
    return " ".join(f"{k}={v:g}" + (" deg" if c.dimension == "angle" else "")
                    for c, (k, v) in zip(mech.pose, _pose_json(mech, pose).items(), strict=True))


def _revolute(a) -> bool:
    return a.kind == "revolute"


def _actuators_key(mech) -> str:
    """The JSON key of actuator values: lengths (prismatic), angles (revolute, degrees)."""
    kinds = {a.kind for a in mech.actuators}
    return "lengths" if kinds == {"prismatic"} else "angles" if kinds == {"revolute"} \
        else "values"


def _actuators_flag(mech) -> str:
    kinds = {a.kind for a in mech.actuators}
    return "--lengths" if kinds == {"prismatic"} else "--joints" if kinds == {"revolute"} \
        else "--lengths/--joints"


def _actuator_json(mech, values) -> list[float | None]:
    return [None if not math.isfinite(v) else math.degrees(v) if _revolute(a) else float(v)
            for a, v in zip(mech.actuators, values, strict=True)]


def _emit(args, payload: dict, text: str) -> None:
    if args.json:
        print(dumps(payload, indent=2))  # strict JSON: NaN and infinity as null
    else:
        print(text)


def _header(study) -> str:
    m = study.mechanism
    return f"{study.name} ({m.type}): {m.describe(study.unit)}"


def _units(study):
    from .workspaces.characteristics import Units

    return Units.of_study(study)


def _limit_text(mech, i: int) -> str:
    """`` (limits 3 to 10)`` for actuator ``i`` where the mechanism states its range."""
    rng = mech.actuator_range()
    if rng is None:
        return ""
    a = mech.actuators[i]
    lo, hi = (math.degrees(float(r[i])) if _revolute(a) else float(r[i]) for r in rng)
    return f" (limits {lo:g} to {hi:g}{' deg' if _revolute(a) else ''})"


def _limits_note(mech, pose) -> tuple[bool, list[bool], str | None]:
    """Whether the pose can be reached within the actuator limits: (reachable, each
    actuator within its limits, a sentence naming those outside, or None when all are in)."""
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
            shown = f"{math.degrees(v):.6g} deg" if _revolute(a) else f"{v:.6g}"
            outside.append(f"{a.name} = {shown}{_limit_text(mech, i)}")
    return True, inside, ("the pose is outside the actuator limits: " + ", ".join(outside)
                          + "; the device cannot take it")


# The compiled entry points each command calls first (module, kernel) and about how many
# seconds a cold compile of each (with the kernels it calls) takes on a 2-core machine: Numba's
# compile events of a cold `samm optimize` of the 3-RPR (sweep_groups 20 s, _phi_range_kernel
# 3 s, the selection's small kernels 2 s; each compiled for the study's mechanism only,
# samm._jit.per_kind); benchmarks/bench_coldstart.py --kernels times it all.
# A name "a|b" stands for kernels a command calls one of, depending on the study (the sweep's
# shared-legs path or its per-design path): the entry is cold only when none of them is cached.
_COLD_KERNELS = {
    "optimize": (("samm.sweep._kernels", "sweep_groups|sweep_chunk", 20),
                 ("samm.maps._kernels", "_phi_range_kernel", 3),
                 ("samm.selection._kernels", "_front_kernel", 2)),
    "evaluate": (("samm.maps._kernels", "_phi_range_kernel", 3),
                 ("samm.workspaces._kernels", "_characterize_kernel", 6)),
    "map": (("samm.maps._kernels", "_fixed_phi_kernel", 2),),
}


def _first_run_notice(args, command: str) -> None:
    """Say on stderr, before a cold compile, that the first run compiles the kernels.

    Shown only when a kernel ``command`` starts with has nothing in the on-disk cache (the
    check reads Numba's index files only), and never with ``--json``.
    """
    if getattr(args, "json", False):
        return
    import importlib

    from ._jit import uncached

    entries = _COLD_KERNELS[command]
    groups = [[getattr(importlib.import_module(m), name) for name in names.split("|")]
              for m, names, _ in entries]
    cold = {id(k) for k in uncached([k for group in groups for k in group])}
    seconds = sum(s for group, (_, _, s) in zip(groups, entries, strict=True)
                  if all(id(k) in cold for k in group))
    if seconds:
        print(f"samm: compiling kernels, first run only — about {seconds} s (later runs load"
              " them from the on-disk cache)", file=sys.stderr, flush=True)


def _run_ik(args) -> int:
    given = _numbers(args, [("pose", "--pose")])
    study = _study(args)
    mech = study.mechanism
    pose = _pose_radians(args, mech, given["pose"])
    values = np.asarray(mech.ik(pose), dtype=np.float64)
    reached = bool(np.all(np.isfinite(values)))
    inside = [bool(v) for v in mech.actuators_within_limits(values)] if reached \
        else [False] * len(values)
    payload = {"pose": _pose_json(mech, pose), "actuators": [a.name for a in mech.actuators],
               _actuators_key(mech): _actuator_json(mech, values), "reachable": reached,
               "within_limits": reached and all(inside), "actuators_within_limits": inside}
    lines = [_header(study), f"pose {_pose_text(mech, pose)}"]
    if not reached:
        lines.append("no solution: the pose is out of reach")
    else:
        for i, (a, v, ok) in enumerate(zip(mech.actuators, values, inside, strict=True)):
            shown = f"{math.degrees(v):.9g} deg" if _revolute(a) else f"{v:.9g}"
            lines.append(f"  {a.name} = {shown}"
                         + ("" if ok else f"   (outside limits){_limit_text(mech, i)}"))
        note = _limits_note(mech, pose)[2]
        if note:
            lines.append(f"note: {note}")
    _emit(args, payload, "\n".join(lines))
    return 0


def _run_fk(args) -> int:
    given = _numbers(args, [("actuators", "--lengths/--joints")])
    study = _study(args)
    mech = study.mechanism
    values = given["actuators"]
    flag = _actuators_flag(mech)
    _count(args, flag, values, [a.name for a in mech.actuators],
           f"the actuators of {mech.type}")
    try:  # each actuator's own domain: legs positive, sliders signed, angles any finite
        mech.check_actuators(values)
    except ActuatorValueError as exc:
        raise UsageError(f"samm fk: error: {flag} {exc.reason}, got {exc.actuator} ="
                         f" {exc.value:g}") from None
    q = [math.radians(v) if _revolute(a) else v
         for a, v in zip(mech.actuators, values, strict=True)]
    try:
        sol = mech.fk(q)
    except ValueError as exc:  # lengths out of range, or an architecturally singular design
        raise UsageError(f"samm fk: error: {exc}") from None
    modes = mech.offers("modes")  # a mechanism's mode names, if it has them
    solutions = [{**_pose_json(mech, p), "det_j": float(w),
                  **(mech.solution_modes(q, p) if modes else {})}
                 for p, w in zip(sol.poses, sol.det_j, strict=True)]
    inside = bool(np.all(mech.actuators_within_limits(q)))
    payload = {_actuators_key(mech): list(values), "within_limits": inside,
               "solutions": solutions}
    shown = ", ".join(f"{a.name}={v:g}" + (" deg" if _revolute(a) else "")
                      for a, v in zip(mech.actuators, values, strict=True))
    lines = [_header(study), f"actuators {shown}" + ("" if inside else "  (outside the limits)")]
    if not solutions:
        lines.append("no assembly: these actuator values cannot be assembled")
    else:
        lines.append(f"{len(solutions)} assembly mode{'s' if len(solutions) > 1 else ''}:")
        heads = [f"{c.name} (deg)" if c.dimension == "angle" else c.name for c in mech.pose]
        lines.append(f"  {'#':>2}  " + " ".join(f"{h:>12}" for h in [*heads, "det J"]))
        for i, s in enumerate(solutions, 1):
            lines.append(f"  {i:>2}  " + " ".join(
                f"{v:12.6f}" if isinstance(v, float) else f"{k}={v}" for k, v in s.items()))
    _emit(args, payload, "\n".join(lines))
    return 0


def _run_jacobian(args) -> int:
    given = _numbers(args, [("pose", "--pose"), ("forces", "--forces"), ("wrench", "--wrench")])
    study = _study(args)
    mech = study.mechanism
    pose = _pose_radians(args, mech, given["pose"])
    j = np.asarray(mech.jacobian_at(pose))
    w = mech.det_j_at(pose)
    omega = mech.manipulability_at(pose)  # the mapped manipulability (method.md §2.11)
    payload: dict = {"pose": _pose_json(mech, pose), "jacobian": j.tolist(), "det_j": w,
                     "manipulability": omega, "jacobian_units": mech.jacobian_units}
    lines = [_header(study), f"pose {_pose_text(mech, pose)}", f"J ({mech.jacobian_doc}):"]
    lines += ["  [" + "  ".join(f"{v:10.6f}" for v in row) + "]" for row in j]
    lines.append(f"det J = {w:.9g}")
    lines.append(f"manipulability omega = {omega:.9g} ({mech.manipulability_doc})")
    try:
        reached, inside, note = _limits_note(mech, pose)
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
        _count(args, "--forces", forces, [f"f{i + 1}" for i in range(len(mech.actuators))],
               f"one per actuator of {mech.type}")
        f = mech.wrench_from_forces(pose, forces)
        payload["forces"] = forces
        payload["wrench"] = {k: float(v) for k, v in zip(names, f, strict=True)}
        lines.append(f"handle wrench from forces {forces}: "
                     + " ".join(f"{k}={v:.9g}" for k, v in zip(names, f, strict=True)))
    if given["wrench"] is not None:
        wrench = given["wrench"]
        _count(args, "--wrench", wrench, names, f"the handle wrench of {mech.type}")
        tau = mech.forces_for_wrench(pose, wrench)
        payload["wrench"] = dict(zip(names, wrench, strict=True))
        payload["forces"] = [float(v) for v in tau]
        lines.append("actuator forces for the wrench: "
                     + ", ".join(f"f{i + 1}={v:.9g}" for i, v in enumerate(tau)))
    _emit(args, payload, "\n".join(lines))
    return 0


def _run_force(args) -> int:
    from .mechanisms import statics

    given = _numbers(args, [("pose", "--pose"), ("direction", "--direction")])
    study = _study(args)
    mech = study.mechanism
    pose = _pose_radians(args, mech, given["pose"])
    from .study import actuator_bounds

    # joint-side limits: [actuators] pairs (times their transmissions), else the one number
    limit = actuator_bounds(study)
    iso = statics.isotropic_force(mech, pose, limit)
    poly = statics.force_polygon(mech, pose, limit)
    payload: dict = {"pose": _pose_json(mech, pose), "actuator_limit": limit,
                     "isotropic_force": iso, "polytope_vertices": poly.tolist()}
    limit_text = (f"+-{limit:g} (workspace.actuator_limit)" if isinstance(limit, float | int)
                  else ", ".join(f"[{lo:g}, {hi:g}]" for lo, hi in limit) + " ([actuators])"
                  if study.actuators is not None else ", ".join(f"+-{v:g}" for v in limit))
    lines = [_header(study), f"pose {_pose_text(mech, pose)}",
             f"actuator limits {limit_text}", f"isotropic force {iso:.9g} N"]
    if len(mech.wrench) >= 3:
        payload["isotropic_torque"] = statics.isotropic_torque(mech, pose, limit)
        lines.append(f"isotropic torque {payload['isotropic_torque']:.9g} N·{study.unit}")
    if given["direction"] is not None:
        u = given["direction"]
        if not (all(map(math.isfinite, u)) and math.hypot(*u) > 0):
            raise UsageError(f"samm {args.command}: error: --direction must be a nonzero,"
                             f" finite FX FY, got {u}")
        payload["direction"] = u
        payload["max_force"] = statics.max_force_along(mech, pose, u, limit)
        lines.append(f"largest force along ({u[0]:g}, {u[1]:g}): {payload['max_force']:.9g} N")
    lines.append("force polygon (zero moment), N:")
    lines += [f"  ({fx:12.6f}, {fy:12.6f})" for fx, fy in poly]
    _emit(args, payload, "\n".join(lines))
    return 0


def _add_conditioning_parser(command) -> None:
    p = command("conditioning", "the best characteristic length of a 3-DOF design",
                "The characteristic length L that makes the design's Jacobian best conditioned"
                " (method.md §2.9; Angeles: the L minimizing the condition number kappa of the"
                " Jacobian with its rotation part scaled by L): at --pose, the L maximizing 1/kappa"
                " there; otherwise, over the largest workspace of the study's design (its map"
                " at --step, every orientation of the range), the L maximizing the mean 1/kappa,"
                " the global conditioning index (Gosselin & Angeles 1991). Prints L (study unit)"
                " and 1/kappa (or the index) at L, at the mechanism's default L and at"
                " workspace.characteristic_length when the study sets it. 3-DOF mechanisms"
                " only (3-RPR, 3-RRR, 3-PRR).")
    _add_study_args(p)
    _add_pose_arg(p, required=False)
    p.add_argument("--step", type=float, metavar="S",
                   help="handle grid step of the workspace map (default: workspace.h_step)")
    p.add_argument("--bounds", nargs=2, type=float, metavar=("LO", "HI"),
                   help="search interval for L, study unit (default: 1e-4 to 10 times the"
                        " half-width of the design's handle grid)")
    _add_allow_large(p)
    p.set_defaults(run=_run_conditioning)


def _run_conditioning(args) -> int:
    from .analysis.dexterity import (
        best_characteristic_length,
        default_characteristic_length,
        global_conditioning_index,
        workspace_poses,
    )

    given = _numbers(args, [("pose", "--pose")])
    study = _study(args)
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
    lines = [_header(study)]
    if given["pose"] is not None:
        pose = _pose_radians(args, mech, given["pose"])
        poses = np.array([pose])
        if not np.isfinite(mech.pose_layer("conditioning", poses, None)[0]):
            raise UsageError(f"samm {args.command}: error: --pose {_pose_text(mech, pose)} is not"
                             " usable in the design's working and assembly modes (unreachable,"
                             " beyond a joint limit or a singularity margin)")
        payload["scope"] = "pose"
        payload["pose"] = _pose_json(mech, pose)
        what = "1/kappa"
        lines.append(f"pose {_pose_text(mech, pose)}")
    else:
        from .analysis.evaluation import evaluate

        step = _step(args, study.workspace.h_step)
        _check_map(study, step, args, "workspace.h_step")
        _first_run_notice(args, "evaluate")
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
    _emit(args, payload, "\n".join(lines))
    return 0


def _add_compare_parser(sub) -> None:
    p = sub.add_parser(
        "compare", help="two or more studies' designs side by side",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Compare the designs of two or more studies (method.md §2.9-2.10): each"
                    " STUDY, a study file or a preset name (and each --preset NAME, after them), is"
                    " evaluated at its own design (the one 'samm map' draws) with its own"
                    " orientation range and threshold T, at --step (default: its"
                    " workspace.final_h_step), with the conditioning and dexterity layers at one"
                    " characteristic length L (--length; default each study's"
                    " workspace.characteristic_length, else its mechanism's default, the rms"
                    " distance from the handle to the plate joints). Prints one row per study: the"
                    " largest workspace's area, the worst 1/kappa over it, the global conditioning"
                    " index (GCI, mean 1/kappa; Gosselin & Angeles 1991), T and L; notes where"
                    " the studies' steps, L or orientation ranges differ. The studies must share"
                    " one length unit. --out DIR writes DIR/compare.html (one self-contained page,"
                    " the designs' det J maps side by side) and DIR/compare.csv, nothing else."
                    " --set overrides apply to every study."
                    "\n\nLengths are in the studies' unit (their top-level unit), angles in"
                    " degrees; VALUE of --set in TOML syntax (e.g. --set workspace.phi_min=-14.9).")
    p.add_argument("studies", nargs="*", metavar="STUDY",
                   help="a study file (TOML) or a preset name")
    p.add_argument("--preset", dest="presets", action="append", default=[], metavar="NAME",
                   help="a built-in preset (repeatable; see 'samm preset list')")
    p.add_argument("--set", dest="overrides", action="append", default=[],
                   metavar="SECTION.KEY=VALUE",
                   help="override one value of every study (repeatable; VALUE in TOML syntax)")
    p.add_argument("--length", type=float, metavar="L",
                   help="the characteristic length L of every study, in their unit")
    p.add_argument("--step", type=float, metavar="S",
                   help="handle grid step of every study (default: each one's"
                        " workspace.final_h_step)")
    p.add_argument("--out", metavar="DIR",
                   help="write DIR/compare.html and DIR/compare.csv (DIR made when missing)")
    p.add_argument("--figures", action=argparse.BooleanOptionalAction, default=True,
                   help="with --out, draw the designs' maps into the page (default: yes;"
                        " needs matplotlib)")
    p.add_argument("--json", action="store_true", help="print machine-readable JSON")
    _add_allow_large(p)
    p.set_defaults(run=_run_compare)


def _compare_out(args):
    """--out as a Path, checked before anything is computed (None without --out)."""
    import importlib.util
    from pathlib import Path

    if args.out is None:
        return None
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise UsageError(f"samm compare: error: --out {args.out}: exists and is not a folder")
    if not out.exists() and not out.absolute().parent.is_dir():
        raise UsageError(f"samm compare: error: --out {args.out}: folder"
                         f" {str(out.absolute().parent)!r} does not exist")
    if args.figures and importlib.util.find_spec("matplotlib") is None:
        raise UsageError("samm compare: error: --out draws figures with matplotlib (pip install"
                         " 'samm[plot]'), or give --no-figures")
    return out


def _compare_table(cmp) -> list[str]:
    u = cmp.unit

    def num(v, digits=4):
        return "-" if v is None else f"{v:.{digits}g}"

    heads = ("study", "mechanism", f"area ({u}²)", "worst 1/κ", "GCI", "T", f"L ({u})",
             "design")
    rows = [(r["study"], r["mechanism"],
             "none" if r["area"] is None else num(r["area"]), num(r["conditioning_min"]),
             num(r["dexterity_mean"]), f"{num(r['threshold'])} {r['threshold_unit']}",
             num(r["characteristic_length"], 6), r["design"]) for r in cmp.rows()]
    widths = [max(len(h), *(len(row[i]) for row in rows)) for i, h in enumerate(heads)]
    right = {2, 3, 4, 5, 6}

    def line(cells):
        return "  ".join(f"{c:>{w}}" if i in right else f"{c:<{w}}"
                         for i, (c, w) in enumerate(zip(cells, widths, strict=True))).rstrip()

    return [line(heads), line(["-" * w for w in widths]), *(line(r) for r in rows)]


def _run_compare(args) -> int:
    from .analysis.compare import compare, resolve_study

    specs = [*args.studies, *args.presets]
    if len(specs) < 2:
        raise UsageError(f"samm compare: error: give two or more studies (study files or"
                         f" preset names), got {len(specs)}{': ' + specs[0] if specs else ''}"
                         " (see 'samm compare --help')")
    for flag, value in (("--length", args.length), ("--step", args.step)):
        if value is not None and not (math.isfinite(value) and value > 0):
            raise UsageError(f"samm compare: error: {flag} must be positive, got {value:g}")
    out = _compare_out(args)
    studies = []
    for i, spec in enumerate(specs):
        try:
            studies.append(resolve_study(spec, args.overrides) if i < len(args.studies)
                           else _study_of_preset(spec, args.overrides))
        except ConfigError as exc:
            raise UsageError(f"samm compare: error: {spec}: {exc}") from None
    cmp = compare(studies, length=args.length, step=args.step)
    payload = cmp.to_dict()
    lines = [f"{len(studies)} designs side by side (lengths in {cmp.unit}; T in each det J's"
             " unit):", *_compare_table(cmp)]
    lines += [f"note: {n}" for n in cmp.notes()]
    payload["written"] = None
    if out is not None:
        from .report.compare import write_comparison

        paths = write_comparison(cmp, out, figures=args.figures)
        payload["written"] = [str(p) for p in paths]
        lines.append(f"written: {', '.join(map(str, paths))}")
    _emit(args, payload, "\n".join(lines))
    return 0


def _study_of_preset(name: str, overrides):
    from .study import load_study

    return load_study(preset=name, overrides=overrides)


def _step(args, default: float) -> float:
    if args.step is None:
        return default
    if not (math.isfinite(args.step) and args.step > 0):
        raise UsageError(f"samm {args.command}: error: --step must be positive, got {args.step}")
    return args.step


def _plot_path(args):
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


# The characteristics ``samm evaluate`` prints, and how; their headers and units come from the
# registry (samm.workspaces.characteristics).
_COLUMNS = (("sign", "{:+d}"), ("area_points", "{:d}"), ("area", "{:.4g}"),
            ("perimeter_points", "{:d}"), ("compactness", "{:.4g}"), ("mean", "{:.4g}"),
            ("std", "{:.4g}"), ("median", "{:.4g}"), ("inscribed_radius", "{:.4g}"))


def _evaluate_columns(layers=()) -> tuple[tuple[str, str], ...]:
    """:data:`_COLUMNS`, then the summaries of the study's extra layers ``layers``."""
    from .workspaces.characteristics import layer_columns

    return (*_COLUMNS, *((name, "{:.4g}") for name in layer_columns(layers)))


def _workspace_table(rows: list[dict], units, layers=()) -> list[str]:
    columns = _evaluate_columns(layers)
    heads = [units.header(key) for key, _ in columns]
    widths = [max(9, len(h)) for h in heads]
    head = "  ".join(f"{h:>{w}}" for h, w in zip(heads, widths, strict=True))
    lines = [f"  {'#':>3}  {head}"]
    for i, r in enumerate(rows, 1):
        cells = "  ".join(f"{fmt.format(r[key]):>{w}}"
                          for (key, fmt), w in zip(columns, widths, strict=True))
        lines.append(f"  {i:>3}  {cells}")
    return lines


def _check_map(study, step: float, args, default_key: str, *, n_phi: int | None = None,
               n_layers: int = 0) -> None:
    """Refuse a map beyond the memory limit before computing it, naming --step or the key."""
    from .maps import check_map_size, phi_count

    ws = study.workspace
    if n_phi is None:
        n_phi = phi_count(ws.phi_min, ws.phi_max, ws.phi_step)
    if isinstance(step, int | float) and math.isfinite(step) and step > 0:
        check_map_size(study.mechanism.grid_half_width(), step, n_phi, n_layers,
                       key="--step" if args.step is not None else default_key,
                       phi_key="workspace.phi_step", phi_value=math.degrees(ws.phi_step))


def _run_evaluate(args) -> int:
    from .analysis.evaluation import evaluate

    study = _study(args)
    step = _step(args, study.workspace.h_step)
    _check_map(study, step, args, "workspace.h_step", n_layers=len(study.workspace.layers))
    plot = _plot_path(args)
    _first_run_notice(args, "evaluate")
    ev = evaluate(study.mechanism, study.workspace, step=step)
    units = _units(study)
    payload = {**ev.to_dict(), "unit": study.unit,
               "units": units.column_units(
                   c for c, _ in _evaluate_columns(study.workspace.layers))}
    m = payload["map"]
    lines = [_header(study),
             f"map: {m['nx']} x {m['ny']} points at step {m['step']:g} {study.unit},"
             f" {m['phi_samples']} orientations {m['phi_min']:g}..{m['phi_max']:g} deg,"
             f" T = {m['threshold']:g} {units.det_j}; {m['usable_points']} usable points",
             f"{len(payload['workspaces'])} workspace(s), largest first:"]
    lines += _workspace_table(payload["workspaces"], units, study.workspace.layers)
    if plot is not None:
        from .plotting import plot_evaluation

        plot_evaluation(ev, plot, unit=study.unit)
        payload["plot"] = str(plot)
        lines.append(f"figure written to {plot}")
    _emit(args, payload, "\n".join(lines))
    return 0


def _run_aspects(args) -> int:
    from .analysis.aspects import aspects
    from .analysis.cusps import cusp_check

    study = _study(args)
    mech = study.mechanism
    step = _step(args, None)
    lo, hi = args.phi_range
    if not (math.isfinite(args.phi_step) and args.phi_step > 0):
        raise UsageError(f"samm aspects: error: --phi-step must be positive, got"
                         f" {args.phi_step}")
    if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi and hi - lo <= 360.0):
        raise UsageError(f"samm aspects: error: --phi-range {lo:g} {hi:g}: must be finite,"
                         " ordered and at most 360 degrees wide")
    if args.lengths_per_leg < 2:
        raise UsageError(f"samm aspects: error: --lengths-per-leg must be at least 2, got"
                         f" {args.lengths_per_leg}")
    plot = _plot_path(args)
    try:
        asp = aspects(mech, step=step, phi_min=math.radians(lo), phi_max=math.radians(hi),
                      phi_step=math.radians(args.phi_step))
    except ValueError as exc:
        raise UsageError(f"samm aspects: error: {exc}") from None
    try:
        cusp = cusp_check(mech, n_lengths=args.lengths_per_leg, asp=asp)
        cusp_out = cusp.to_dict()
    except NotAvailableError as exc:
        cusp, cusp_out = None, {"cuspidal": None, "reason": str(exc)}
    rows = asp.rows()
    payload = {"design": mech.to_table(), "unit": study.unit,
               "grid": {"step": asp.step, "nx": int(asp.xs.size), "ny": int(asp.ys.size),
                        "n_phi": int(asp.phis.size),
                        "phi_min": float(np.degrees(asp.phis[0])) if asp.phis.size else None,
                        "phi_step": math.degrees(asp.phi_step), "periodic": asp.periodic,
                        "threshold": asp.threshold},
               "count": len(rows), "aspects": rows, "cusp": cusp_out}
    lines = [_header(study),
             f"pose grid: {asp.xs.size} x {asp.ys.size} points at step {asp.step:g}"
             f" {study.unit}, {asp.phis.size} orientations at {math.degrees(asp.phi_step):g}"
             f" deg{' (the whole circle)' if asp.periodic else ''}",
             f"{len(rows)} aspect(s), largest first:"]
    for r in rows:
        lines.append(f"  {r['label']:>3}  det J {'+' if r['sign'] > 0 else '-'}  {r['cells']:>7}"
                     f" cells  x {r['x_min']:.3g}..{r['x_max']:.3g}  y {r['y_min']:.3g}.."
                     f"{r['y_max']:.3g}  phi {r['phi_min']:.4g}..{r['phi_max']:.4g} deg"
                     f"{'  (full turn)' if r['full_turn'] else ''}")
    if cusp is None:
        lines.append(f"cusp check: not available ({cusp_out['reason']})")
    elif cusp.cuspidal:
        lines.append(f"cuspidal within the leg limits: leg lengths"
                     f" {', '.join(f'{v:.4g}' for v in cusp.lengths)} {study.unit} reach two"
                     f" poses of aspect {cusp.aspect}, joined by a singularity-free path"
                     f" ({cusp.candidates} of {cusp.samples} samples had two modes of one det J"
                     " sign)")
    else:
        lines.append(f"not cuspidal at this resolution: {cusp.candidates} of {cusp.samples}"
                     " leg-length samples had two modes of one det J sign, none joined by a"
                     " singularity-free path")
    if plot is not None:
        from .plotting import plot_aspects

        plot_aspects(asp, plot, unit=study.unit, cusp=cusp)
        payload["plot"] = str(plot)
        lines.append(f"figure written to {plot}")
    _emit(args, payload, "\n".join(lines))
    return 0


def _run_map(args) -> int:
    from .maps import fixed_phi_map
    from .plotting import plot_fixed_phi_map

    if args.plot is None and args.save is None:
        raise UsageError("samm map: error: the following arguments are required: --plot or"
                         " --save (see 'samm map --help')")
    save = _map_save_path(args)
    study = _study(args)
    step = _step(args, study.workspace.final_h_step)
    _check_map(study, step, args, "workspace.final_h_step", n_phi=1)
    if not math.isfinite(args.phi):
        raise UsageError("samm map: error: --phi must be finite")
    plot = _plot_path(args)
    layer = getattr(args, "layer", None)
    if layer is not None:
        from .maps.layers import ALL_LAYERS, extra_layers

        if layer not in extra_layers(more=True):
            raise UsageError(f"samm map: error: --layer {layer}: unknown layer (known:"
                             f" {', '.join(extra_layers())}) (and:"
                             f" {', '.join(extra_layers(more=True)[len(extra_layers()):])})")
        if ALL_LAYERS[layer].needs_moment and len(study.mechanism.wrench) < 3:
            raise UsageError(f"samm map: error: --layer {layer}: needs a moment at the handle;"
                             f" the {study.mechanism.type}'s wrench has none")
    _first_run_notice(args, "map")
    fmap = fixed_phi_map(study.mechanism, math.radians(args.phi), step=step,
                         layers=() if layer is None else (layer,),
                         layer_options=None if layer is None
                         else study.workspace.layer_options())
    if plot is not None:
        plot_fixed_phi_map(fmap, study.mechanism, plot, unit=study.unit, layer=layer)
    if save is not None:
        _save_map(fmap, save, study, layer)
    v = fmap.values
    reach = np.isfinite(v)
    payload = {"design": study.mechanism.to_table(), "unit": study.unit, "phi": args.phi,
               "step": step,
               "points": int(v.size), "reachable_points": int(reach.sum()),
               "positive_points": int((v > 0).sum()), "negative_points": int((v < 0).sum()),
               "plot": str(plot)}
    payload["plot"] = None if plot is None else str(plot)
    payload["origin"] = list(fmap.origin)
    payload["shape"] = list(v.shape)
    payload["saved"] = None if save is None else str(save)
    written = "; ".join([*([f"figure written to {plot}"] if plot else []),
                         *([f"map saved to {save}"] if save else [])])
    text = (f"det J at phi = {args.phi:g} deg: {payload['reachable_points']} of {v.size} points"
            f" reachable ({payload['positive_points']} positive, {payload['negative_points']}"
            f" negative); {written}")
    if layer is not None:
        lv = fmap.layers[layer]
        defined = np.isfinite(lv)
        payload["layer"] = {"name": layer, "usable_points": int(defined.sum()),
                            "min": float(lv[defined].min()) if defined.any() else None,
                            "max": float(lv[defined].max()) if defined.any() else None}
        lo, hi = payload["layer"]["min"], payload["layer"]["max"]
        text = (f"{layer} at phi = {args.phi:g} deg: defined at {int(defined.sum())} of"
                f" {v.size} points"
                + (f", from {lo:.4g} to {hi:.4g}" if defined.any() else "")
                + f"; {written}")
    _emit(args, payload, text)
    return 0


def _map_save_path(args):
    from pathlib import Path

    if args.save is None:
        return None
    path = Path(args.save)
    if path.suffix.lower() not in (".npy", ".csv"):
        raise UsageError(f"samm map: error: --save {args.save}: use a .npy or .csv file name")
    if path.parent and not path.parent.exists():
        raise UsageError(f"samm map: error: --save {args.save}: folder {str(path.parent)!r}"
                         " does not exist")
    return path


def _save_map(fmap, path, study, layer: str | None) -> None:
    """Write the map's numbers to ``path`` (.npy: the drawn array; .csv: a row per point)."""
    import io

    from .io.atomic import atomic_write_bytes

    drawn = fmap.values if layer is None else fmap.layers[layer]
    if path.suffix.lower() == ".npy":
        buf = io.BytesIO()
        np.save(buf, np.asarray(drawn, dtype=np.float64))
        atomic_write_bytes(path, buf.getvalue())
        return
    from .workspaces.characteristics import Units

    unit_j = Units.of_study(study).det_j
    xx, yy = np.meshgrid(fmap.xs, fmap.ys)
    cols = [xx.ravel(), yy.ravel(), np.asarray(fmap.values).ravel()]
    head = [f"x ({study.unit})", f"y ({study.unit})", f"det_j ({unit_j})"]
    if layer is not None:
        cols.append(np.asarray(fmap.layers[layer]).ravel())
        head.append(layer)
    lines = [",".join(head)]
    lines += [",".join("" if not math.isfinite(v) else repr(float(v)) for v in row)
              for row in zip(*cols, strict=True)]
    atomic_write_bytes(path, ("\n".join(lines) + "\n").encode("utf-8"))


def _funnel(counts) -> str:
    """The selection's stages from a summary's counts (:class:`samm.io.summary.Counts`):
    ``N candidate workspaces -> ...``."""
    within = (f" -> {counts.within_constraints} within the design constraints"
              if counts.within_constraints is not None else "")
    return (f"{counts.workspaces} candidate workspaces{within} ->"
            f" {counts.post_threshold} after thresholds -> {counts.pareto} Pareto-optimal"
            f" -> {counts.smart} kept")


def _run_optimize(args) -> int:
    from datetime import datetime
    from pathlib import Path

    from .runs import check_run_options, run_study
    from .sweep import DEFAULT_CHUNK_SIZE

    study = _study(args)
    if args.resume and not args.out:
        raise UsageError("samm optimize: error: --resume needs --out DIR (the run to continue)")
    for name in ("threads", "chunk_size", "workers"):
        value = getattr(args, name)
        if value is not None and value < 1:
            flag = "--" + name.replace("_", "-")
            raise UsageError(f"samm optimize: error: {flag} must be at least 1, got {value}")
    import numba

    if args.threads is not None and args.threads > numba.config.NUMBA_NUM_THREADS:
        raise UsageError(f"samm optimize: error: --threads {args.threads}: this machine runs at"
                         f" most {numba.config.NUMBA_NUM_THREADS}")
    try:  # the library's one check of both, before anything is created
        second = check_run_options(study, convergence_step=args.convergence,
                                   baseline=args.baseline)
    except ConfigError as exc:
        flag = {"convergence_step": "--convergence", "baseline": "--baseline"}[exc.key]
        raise UsageError(f"samm optimize: error: {flag} {exc.value}: {exc.reason}") from None
    if args.out:
        out = Path(args.out)
        if out.exists() and not out.is_dir():
            raise UsageError(f"samm optimize: error: --out {args.out}: exists and is not a"
                             " directory")
        if not out.exists() and out.parent.exists() and not out.parent.is_dir():
            raise UsageError(f"samm optimize: error: --out {args.out}: {str(out.parent)!r} is"
                             " not a directory")
        if args.resume and not out.exists():
            raise UsageError(f"samm optimize: error: --out {args.out}: does not exist; --resume"
                             " continues the run in an existing directory (drop --resume to"
                             " start one there)")
    else:
        stamp = datetime.now().strftime("%Y%m%d-%H%M%S")
        slug = safe_name(study.name)
        out = Path("results") / f"{slug}-{stamp}"
        n = 2
        while out.exists():  # two runs in the same second
            out = Path("results") / f"{slug}-{stamp}-{n}"
            n += 1
    from .io.store import _arrow

    _arrow()  # a run directory needs pyarrow: say so before compiling and sweeping, not after
    _first_run_notice(args, "optimize")
    try:
        result = run_study(study, out, resume=args.resume,
                           chunk_size=args.chunk_size or DEFAULT_CHUNK_SIZE,
                           threads=args.threads, progress=args.progress,
                           scheduler=args.scheduler, workers=args.workers,
                           convergence_step=second, baseline=args.baseline)
    except OSError as exc:
        if exc.filename is not None:
            raise
        # e.g. a full disk seen by the Parquet writer, which names no file: name the run
        raise OSError(exc.errno, exc.strerror or str(exc), str(out)) from None
    s = result.summary
    summary = {**s.to_json(), "run_directory": str(out)}
    for warning in s.warnings:
        print(f"samm optimize: warning: {warning}", file=sys.stderr)
    if s.redone_chunks:
        shown = ", ".join(map(str, s.redone_chunks))
        print(f"samm optimize: warning: the part(s) of chunk(s) {shown} in {out} did not match"
              " the manifest (damaged or replaced) and were computed again", file=sys.stderr)
    c, t = s.counts, s.timings
    lines = [f"{study.name}: {c.designs} designs -> {_funnel(c)}"
             f" ({s.selection['method']})",
             f"time: sweep {t.sweep_s:.3f} s, selection {t.selection_s:.3f} s,"
             f" final re-mapping {t.final_s:.3f} s, total {t.total_s:.3f} s"
             f" (+ {t.compile_s:.2f} s compile/load)"]
    ref = s.reference
    if ref:
        rc = ref.counts
        lines.append(f"{ref.label}, as published: {rc.designs} designs -> {_funnel(rc)}"
                     f" (sweep step {ref.sweep_step:g}, final {ref.final_step:g})")
        if ref.study_differs_in:
            lines.append(f"  this study differs from the {ref.preset} preset, the reference's"
                         f" own study, in: {', '.join(ref.study_differs_in)}")
    lines.extend(_convergence_lines(s.convergence))
    lines.extend(_search_lines(s.search))
    if s.resumed_chunks:
        lines.append(f"resumed: {s.resumed_chunks} chunk(s) were already done")
    if s.smart:
        units = _units(study)
        describe = type(study.mechanism).describe_row
        from .workspaces.characteristics import layer_columns

        extra = [c for c in layer_columns(study.workspace.layers)
                 if f"final_{c}" in s.smart[0]]
        h = {k: units.header(k) for k in ("area", "compactness", "mean", "std", *extra)}
        w = {k: max(len(v), n)
             for (k, v), n in zip(h.items(), (8, 8, 7, 7, *(7,) * len(extra)), strict=True)}
        varied = _varied_variables(study)
        vh = [_variable_header(v, study.unit) for v in varied]
        vw = [max(len(x), 7) for x in vh]
        values = _smart_variables(result.smart, varied)
        lines.append(f"ranked designs (final step {s.final_step:g} {study.unit}):")
        lines.append(f"  {'rank':>4} {'score':>6} {'design':>6} "
                     + " ".join(f"{h[k]:>{w[k]}}" for k in h)
                     + "".join(f" {x:>{n}}" for x, n in zip(vh, vw, strict=True))
                     + "  design")
        for r in s.smart:
            var = values.get((r["design_id"], r["workspace"]), {})
            lines.append(f"  {r['rank']:>4} {r['score']:6.3f} {r['design_id']:>6}"
                         f" {r['final_area']:{w['area']}.3f}"
                         f" {r['final_compactness']:{w['compactness']}.3f}"
                         f" {r['final_mean']:{w['mean']}.4f} {r['final_std']:{w['std']}.4f}"
                         + "".join(f" {r[f'final_{c}']:{w[c]}.4f}" for c in extra)
                         + "".join(f" {var.get(v.name, math.nan):>{n}.6g}"
                                   for v, n in zip(varied, vw, strict=True))
                         + f"  {describe(r, study.unit)}")
    else:
        lines.append("no design passed the selection (see summary.json)")
    lines.append(f"results in {out}/ (candidates, pareto and smart tables, summary.json)")
    if args.report:
        from .report import write_report

        summary["report"] = str(write_report(out))
        lines.append(f"report: {summary['report']}")
    _emit(args, summary, "\n".join(lines))
    return 0


def _search_lines(search) -> list[str]:
    """The lines of a search (:class:`samm.io.summary.SearchSummary`; None for a grid run) in
    the optimize summary."""
    from .optimizers import strategy_name

    if not search:
        return []
    lines = [f"search: {strategy_name(search.strategy)}, {search.evaluations} evaluations in"
             f" {search.generations} generations of {search.population} (seed {search.seed}),"
             f" {sum(search.feasible_per_generation)} feasible designs"]
    hv = search.hypervolume
    if hv:
        text = (f"  hypervolume of the front: {hv[0]:.4g} after generation 1, {hv[-1]:.4g} at"
                " the end")
        b = search.baseline
        if b:
            reach = b.evaluations_to_reach
            text += (f"; grid baseline {b.hypervolume:.4g} (ratio at the end"
                     f" {b.ratio[-1]:.3f}, reached after "
                     + (f"{reach} evaluations)" if reach else "never)"))
        lines.append(text)
    return lines


def _varied_variables(study) -> list:
    """The design variables the study's design space varies (a named space's, then
    ``[design.vary]``'s), in the design space's order."""
    cls = type(study.mechanism)
    named = cls.named_space(study.design.space)
    names = [*(named.sets if named is not None else ()), *study.design.vary]
    return [cls.variable(n) for n in dict.fromkeys(names)]


def _variable_header(v, unit: str) -> str:
    """A ranked table's header for a design variable: its symbol and unit (``Q_x (in)``)."""
    u = unit if v.dimension == "length" else "deg" if v.dimension == "angle" else ""
    return f"{v.symbol} ({u})" if u else v.symbol


def _smart_variables(smart: dict, varied) -> dict:
    """``(design_id, workspace) -> {variable: value}`` from the ranked table's columns."""
    ids = smart.get("design_id", ())
    out = {}
    for i in range(len(ids)):
        out[(int(ids[i]), int(smart["workspace"][i]))] = {
            v.name: float(smart[v.name][i]) for v in varied if v.name in smart}
    return out


def _convergence_lines(conv) -> list[str]:
    """The grid-convergence lines of the optimize summary
    (:class:`samm.io.summary.ConvergenceSummary`)."""
    n = conv.kept if conv else 0
    if not n:
        return []
    lines = [f"grid convergence (sweep step {conv.sweep_step:g} -> final"
             f" {conv.final_step:g}): {conv.still_pareto} of {n} kept designs still"
             f" Pareto-optimal among the kept at the final step (stability"
             f" {conv.stability:.2f})"
             + (f", {conv.vanished} vanished" if conv.vanished else "")
             + (f", {conv.failing_thresholds} fail the thresholds there"
                if conv.failing_thresholds else "")]
    moves = [f"{name} {c.median:.1%} (max {c.max:.1%})"
             for name, c in conv.abs_relative_change.items() if c.median is not None]
    if moves:
        lines.append("  median |relative change|: " + ", ".join(moves))
    for d in conv.designs:
        if d.pareto_at_final:
            continue
        what = ("its workspace vanished at the final step" if d.vanished_at_final else
                "dominated at the final step by design(s) "
                + ", ".join(str(b) for b in d.dominated_by))
        lines.append(f"  design {d.design_id} (workspace {d.workspace}): {what}")
    second = conv.second_sweep
    if second:
        lines.append(f"second sweep at step {second.step:g} ({second.run}/):"
                     f" {_funnel(second.counts)};"
                     f" overlap with this sweep (Jaccard of design ids): kept"
                     f" {second.kept_jaccard:.2f}, Pareto {second.pareto_jaccard:.2f}")
    return lines


def _run_report(args) -> int:
    from pathlib import Path

    from .report import write_report

    if not Path(args.run_dir).exists():
        raise UsageError(f"samm report: error: {args.run_dir}: does not exist; give the run"
                         " directory of a finished 'samm optimize'")

    print(write_report(args.run_dir, figures=args.figures, shared_scale=args.shared_scale))
    return 0


def _run_explore(args) -> int:
    import importlib.util

    from .io.store import RunDirectoryError

    if not 0 <= args.port <= 65535:
        raise UsageError(f"samm explore: error: --port must be from 0 to 65535, got {args.port}")
    missing = [m for m in ("fastapi", "uvicorn") if importlib.util.find_spec(m) is None]
    if missing:
        raise UsageError(f"samm explore: error: the explorer needs {' and '.join(missing)}"
                         " (pip install 'samm[explore]')")
    from .explorer import serve

    try:
        serve(args.run_dir, host=args.host, port=args.port, open_browser=args.open,
              allowed_hosts=args.allow_hosts)
    except RunDirectoryError as exc:
        raise UsageError(f"samm explore: error: {exc}") from None
    except OSError as exc:  # port in use, unknown host
        raise UsageError(f"samm explore: error: cannot listen on {args.host}:{args.port}:"
                         f" {exc.strerror or exc}") from None
    return 0


def _run_preset_list(args) -> int:
    from .study import preset_names

    print("\n".join(preset_names()))
    return 0


def _run_preset_show(args) -> int:
    from .study import preset_text

    sys.stdout.write(preset_text(args.name))
    return 0


def _run_command(args) -> int:
    """Run the parsed command; with ``--allow-large``, without the memory limit."""
    if getattr(args, "allow_large", False):
        from ._checks import allowing_large

        with allowing_large():
            return args.run(args)
    return args.run(args)


# ----------------------------------------------------------------------------------------------
_INTERRUPT_GRACE_S = 3.0


def _force_exit_after_interrupt() -> None:  # pragma: no cover - ends the process
    """Exit with 130 if a Ctrl-C's KeyboardInterrupt did not end the command in time.

    Python reports, and drops, an exception raised in a callback from C code; Numba's compiler
    runs such callbacks, so a Ctrl-C during the first compilation would otherwise be lost. Every
    file samm writes is atomic and every run resumable, so ending the process here loses nothing.
    """
    import os
    import time

    time.sleep(_INTERRUPT_GRACE_S)
    sys.stderr.write("samm: interrupted\n")
    sys.stderr.flush()
    os._exit(EXIT_INTERRUPTED)


def _interrupt_guard():
    """A SIGINT handler for the duration of a command: the usual KeyboardInterrupt, and, should
    that be swallowed, an exit with status 130 a few seconds later (see
    :func:`_force_exit_after_interrupt`). Returns the handler it replaced (None when this is not
    the main thread, where signal handlers cannot be set)."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        return None
    fired = threading.Event()

    def on_sigint(signum, frame):
        if not fired.is_set():
            fired.set()
            threading.Thread(target=_force_exit_after_interrupt, name="samm-interrupt",
                             daemon=True).start()
        raise KeyboardInterrupt

    return signal.signal(signal.SIGINT, on_sigint)


def _quiet_interrupts(unraisable, *, _report=sys.unraisablehook) -> None:
    """``sys.unraisablehook`` during a command: a KeyboardInterrupt that Python could not raise
    (inside a C callback) prints nothing; the interrupt guard ends the command."""
    if not isinstance(unraisable.exc_value, KeyboardInterrupt):
        _report(unraisable)


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``samm`` with ``argv`` (default: ``sys.argv[1:]``); return the exit status."""
    import signal

    previous = _interrupt_guard()
    hook = sys.unraisablehook
    if previous is not None:
        sys.unraisablehook = _quiet_interrupts
    try:
        return _main(argv)
    finally:
        if previous is not None:
            signal.signal(signal.SIGINT, previous)
            sys.unraisablehook = hook


def _main(argv: Sequence[str] | None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        if not hasattr(args, "run"):
            if args.command is None:
                parser.print_help()
                return EXIT_USAGE
            # a command with sub-actions given none, e.g. 'samm preset'
            raise UsageError(f"samm {args.command}: error: choose an action"
                             f" (see 'samm {args.command} --help')")
        return _run_command(args)
    except UsageError as exc:
        print(exc, file=sys.stderr)
        return EXIT_USAGE
    except (ConfigError, NotAvailableError) as exc:
        print(f"samm: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except SammError as exc:
        print(f"samm: error: {exc}", file=sys.stderr)
        return EXIT_ERROR
    except BrokenPipeError:  # e.g. 'samm preset show harris2010 | head'
        return 0
    except KeyboardInterrupt:  # Ctrl-C: no traceback, the shell's status for SIGINT
        print("samm: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except OSError as exc:  # disk full, read-only or missing folder, ...: one line
        print(f"samm: error: {_os_error_text(exc)}", file=sys.stderr)
        return EXIT_ERROR


def _os_error_text(exc: OSError) -> str:
    """An OSError as one line naming the path and the reason."""
    reason = exc.strerror or str(exc) or type(exc).__name__
    where = exc.filename if exc.filename is not None else None
    return f"{where}: {reason}" if where is not None else reason


if __name__ == "__main__":
    sys.exit(main())
