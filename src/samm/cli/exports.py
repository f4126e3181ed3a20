"""The commands of one design of a finished run: ``export`` (its design sheet, drawing, parts
and code) and ``datasheet`` (its device datasheet)."""

from __future__ import annotations

import argparse

from ._common import UsageError, emit


def add_parsers(sub) -> None:
    """Add ``export`` and ``datasheet`` to ``sub``."""
    _add_export_parser(sub)
    _add_datasheet_parser(sub)


def _add_export_parser(sub) -> None:
    p = sub.add_parser(
        "export",
        description="Write the engineering export of one design of the run directory DIR of"
                    " 'samm optimize' into --out (default DIR/export-design-ID; refused when it"
                    " holds files, unless --force): design-ID.json and .csv (the design sheet:"
                    " joint coordinates, dimensions in the study's unit, the actuator ranges"
                    " used over the design's workspace at the final step beside their limits,"
                    " the actuator efforts per unit handle force over it), design-ID.svg and"
                    " design-ID.dxf (one drawing, on A3 at a standard scale with a title"
                    " block: the base, the plate and the device with every link, dimensioned"
                    " in the study's unit; the DXF needs ezdxf: pip install 'samm[cad]'),"
                    " design-ID-parts.csv, design-ID-holes.csv and design-ID-parts.json (the"
                    " parts: plates with their hole patterns, links and legs with their lengths"
                    " and strokes, quantities; holes at the study's [build] joint_diameter when"
                    " given); with --code c also samm_design.h and samm_design.c, the design's"
                    " kinematics as C99 for the device's firmware (samm_ik, samm_fk,"
                    " samm_jacobian, samm_efforts).")
    add_run_design(p)
    p.add_argument("--out", metavar="OUT", help="the directory to write into")
    p.add_argument("--force", action="store_true",
                   help="write into --out even when it holds files")
    p.add_argument("--dxf", action=argparse.BooleanOptionalAction, default=True,
                   help="also write the DXF drawing (default: yes; needs ezdxf)")
    p.add_argument("--pdf", action="store_true",
                   help="also write the drawing as PDF (design-ID.pdf: the SVG's sheet, to"
                        " print at 100 %%; needs matplotlib)")
    p.add_argument("--code", choices=["c"], metavar="LANG",
                   help="also write the design's kinematics as code: c (samm_design.h and"
                        " samm_design.c, C99, no allocation, only <math.h>)")
    p.add_argument("--json", action="store_true", help="print the design sheet as JSON")
    p.set_defaults(run=_run_export)


def add_run_design(p) -> None:
    """The arguments of a command on one design of a finished run: DIR and --design ID
    (export, datasheet, certify)."""
    p.add_argument("run_dir", metavar="DIR", help="the run directory of 'samm optimize'")
    p.add_argument("--design", type=int, required=True, metavar="ID",
                   help="the design id (as in the ranked table, the report or the explorer)")


def _run_dir(args):
    """``args.run_dir`` as a Path, a directory (else the command's one-line usage error)."""
    from pathlib import Path

    run_dir = Path(args.run_dir)
    if not run_dir.is_dir():
        what = "is not a directory" if run_dir.exists() else "does not exist"
        raise UsageError(f"samm {args.command}: error: {args.run_dir}: {what}")
    return run_dir


def _run_export(args) -> int:
    from pathlib import Path

    from ..exports import ExportError, export_design, require_ezdxf, require_matplotlib

    run_dir = _run_dir(args)
    out = Path(args.out) if args.out else run_dir / f"export-design-{args.design}"
    if out.exists() and not out.is_dir():
        raise UsageError(f"samm export: error: --out {out}: exists and is not a directory")
    if out.is_dir() and any(out.iterdir()) and not args.force:
        raise UsageError(f"samm export: error: --out {out}: already holds files (--force to"
                         " write into it)")
    try:
        if args.dxf:
            require_ezdxf()
        if args.pdf:
            require_matplotlib()
        result = export_design(run_dir, args.design, out, force=args.force, dxf=args.dxf,
                               pdf=args.pdf, code=args.code)
    except ExportError as exc:  # a damaged run is 'samm: error: DIR: ...', exit 1, as in report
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
    emit(args, {**s, "files": {k: str(v) for k, v in result.files.items()}}, "\n".join(lines))
    return 0


def _add_datasheet_parser(sub) -> None:
    p = sub.add_parser(
        "datasheet",
        description="Print the device datasheet of one design of the run directory DIR of"
                    " 'samm optimize' (Hayward & Astley 1996), over the workspace the run"
                    " chose for it re-mapped at the final step (the design sheet's): its"
                    " usable area, largest inscribed axis-aligned rectangle (W x H) and disc,"
                    " orientation range; the isotropic peak force (least over the workspace,"
                    " and mean; N); the position resolution (worst and mean, study unit;"
                    " needs [actuators] encoder_cpr), the apparent mass (least and most"
                    " eigenvalue, kg, and the worst anisotropy; needs [actuators]"
                    " rotor_inertia or [links]) and the force resolution (worst and mean, N;"
                    " needs [actuators] torque_constant and current_step), a figure without"
                    " its inputs named as not available; the motor travel used beside the"
                    " limits; and every input it assumed. 'samm export' writes the same as"
                    " design-ID-datasheet.json and .md.")
    add_run_design(p)
    p.add_argument("--max-poses", type=int, default=None, metavar="N",
                   help="evaluate at most N poses, the boundary's first (default 5000)")
    p.add_argument("--json", action="store_true", help="print the datasheet as JSON")
    p.set_defaults(run=_run_datasheet)


def _run_datasheet(args) -> int:
    from ..exports import MAX_STATIC_POSES, ExportError, datasheet_text, design_datasheet

    run_dir = _run_dir(args)
    limit = MAX_STATIC_POSES if args.max_poses is None else args.max_poses
    if limit < 1:
        raise UsageError(f"samm datasheet: error: --max-poses {limit}: must be at least 1")
    try:
        ds = design_datasheet(run_dir, args.design, max_poses=limit)
    except ExportError as exc:  # a damaged run is 'samm: error: DIR: ...', exit 1, as in report
        raise UsageError(f"samm datasheet: error: {exc}") from None
    emit(args, ds, datasheet_text(ds).rstrip("\n"))
    return 0
