"""Engineering export of one design of a finished run: a design sheet and a dimensioned drawing.

A designer's next step after choosing a design is to build it. :func:`export_design` writes,
into a directory the caller names (refused when it holds files, unless ``force``):

``design-ID.json`` and ``design-ID.csv``
    The design sheet: the study, the design's ``[mechanism]`` table, every dimension of it with
    the study's unit (lengths) or degrees (angles), the joint coordinates (the base joints in
    the base frame; the plate joints in the plate frame: the handle H at the origin, the plate
    at phi = 0), the workspace the run chose for the design (re-mapped at the final step, its
    characteristics), the range of each actuator actually used over that workspace (every
    usable location at every sampled orientation, from the inverse kinematics) beside its
    limits, and the statics over the workspace: the largest actuator effort per unit handle
    force (worst direction) and, for 3-DOF mechanisms, per unit moment, and with
    ``workspace.actuator_limit`` the handle force guaranteed in every direction.
``design-ID.svg``
    A dimensioned drawing (hand-written SVG): the base (joints, their coordinates, the
    distances between them) and the plate in its frame (joints, handle, side lengths, the
    handle offset); for a mechanism without a plate, the device at a reference pose with its
    link lengths.
``design-ID.dxf``
    The same drawing as DXF (through ezdxf, ``pip install 'samm[cad]'``), with real
    dimension entities, in the study's unit (``$INSUNITS``).

Every file is written atomically (:mod:`samm.io.atomic`). The export is generic over the
mechanism protocol (:mod:`samm.mechanisms.base`): the table keys and their dimensions, the
drawing, the inverse kinematics, the actuators and their range, the statics.

The parts: :mod:`~samm.exports.sheet` (the design sheet, its JSON and CSV),
:mod:`~samm.exports._geometry` (the drawing's views), :mod:`~samm.exports.svg` and
:mod:`~samm.exports.dxf` (the drawing written out); this module writes them together.
"""

from __future__ import annotations

import errno
import json
import os
from dataclasses import dataclass, field
from pathlib import Path

from ..io.atomic import atomic_write_bytes
from ..io.jsonio import dumps
from ._geometry import DrawingView, drawing_views
from .drawing import Drawing, layout_drawing
from .dxf import DXF_EXTRA, dxf_bytes, require_ezdxf, write_dxf
from .sheet import MAX_STATIC_POSES, ExportError, design_sheet, sheet_csv, sheet_json
from .svg import svg_drawing

__all__ = ["DXF_EXTRA", "MAX_STATIC_POSES", "Drawing", "DrawingView", "ExportError",
           "ExportResult", "design_sheet", "drawing_views", "dxf_bytes", "export_design",
           "export_files", "layout_drawing", "require_ezdxf", "sheet_csv", "sheet_json",
           "svg_drawing", "write_dxf"]


@dataclass(frozen=True)
class ExportResult:
    """What :func:`export_design` wrote: the sheet (as a dict) and the files, by kind."""

    sheet: dict
    files: dict[str, Path] = field(default_factory=dict)


def export_files(run_dir, design_id: int, *, dxf: bool = True,
                 max_static_poses: int = MAX_STATIC_POSES) -> tuple[dict, dict]:
    """The export's files in memory: ``(sheet, {kind: (file name, bytes)})``, kinds ``json``,
    ``csv``, ``svg`` and (with ``dxf``) ``dxf``; :func:`export_design` writes them, the
    explorer sends them as one zip."""
    if dxf:
        require_ezdxf()
    sheet, mech, pose = design_sheet(run_dir, design_id, max_static_poses=max_static_poses)
    drawing = layout_drawing(sheet, drawing_views(sheet, mech, pose))  # one, for SVG and DXF
    stem = f"design-{sheet['design_id']}"
    files = {"json": (f"{stem}.json", sheet_json(sheet)),
             "csv": (f"{stem}.csv", sheet_csv(sheet)),
             "svg": (f"{stem}.svg", svg_drawing(sheet, drawing))}
    if dxf:
        files["dxf"] = (f"{stem}.dxf", dxf_bytes(sheet, drawing))
    return sheet, files


def export_design(run_dir, design_id: int, out=None, *, force: bool = False, dxf: bool = True,
                  max_static_poses: int = MAX_STATIC_POSES) -> ExportResult:
    """Write the design sheet and drawing of one design of a finished run into ``out``.

    Parameters
    ----------
    run_dir : path
        A finished run (``samm optimize --out DIR``).
    design_id : int
        The design (any design of the run's space; a kept one exports the workspace the run
        ranked, another its largest workspace at the final step).
    out : path, optional
        The directory to write into (created); default ``RUN_DIR/export-design-ID``.
    force : bool
        Write into ``out`` even when it already holds files (those of the export are replaced).
    dxf : bool
        Also write the DXF drawing (needs ezdxf, ``samm[cad]``).
    max_static_poses : int
        At most this many poses go through the statics.

    Returns
    -------
    ExportResult

    Raises
    ------
    FileExistsError
        ``out`` holds files and ``force`` is false (nothing is written).
    ExportError
        An unknown design, a design without a workspace, or ezdxf missing with ``dxf``.
    RunDirectoryError
        ``run_dir`` is not a finished run.
    """
    if dxf:
        require_ezdxf()
    run_dir = Path(run_dir)
    out = Path(out) if out is not None else run_dir / f"export-design-{design_id}"
    if out.exists() and not out.is_dir():
        raise FileExistsError(errno.EEXIST, "exists and is not a directory", str(out))
    if out.is_dir() and any(out.iterdir()) and not force:
        raise FileExistsError(errno.EEXIST, "already holds files (use --force to write into"
                                            " it)", str(out))
    sheet, contents = export_files(run_dir, design_id, dxf=dxf,
                                   max_static_poses=max_static_poses)
    os.makedirs(out, exist_ok=True)
    files = {kind: atomic_write_bytes(out / name, data)
             for kind, (name, data) in contents.items()}
    return ExportResult(json.loads(dumps(sheet)), files)
