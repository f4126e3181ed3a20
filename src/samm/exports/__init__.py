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
``design-ID.pdf`` (with ``pdf``)
    The same drawing as PDF (:mod:`~samm.exports.pdf`, through matplotlib).
``design-ID.dxf``
    The same drawing as DXF (through ezdxf, ``pip install 'samm[cad]'``), with real
    dimension entities, in the study's unit (``$INSUNITS``).
``samm_design.h`` and ``samm_design.c`` (with ``code="c"``)
    The design's kinematics as C99 for a device's firmware (:mod:`~samm.exports.ccode`).
``design-ID-parts.csv``, ``design-ID-holes.csv`` and ``design-ID-parts.json``
    The parts (:mod:`~samm.exports.parts`): the base plate's hole pattern from the base frame's
    origin, the moving plate's holes and handle point in the plate frame, each link or leg
    (its length between hole centres, a prismatic leg's or a rail's stroke), identical parts
    counted once with a quantity, every hole at the study's ``[build] joint_diameter`` when
    it is given.
``design-ID-datasheet.json`` and ``design-ID-datasheet.md``
    The device datasheet (:mod:`~samm.exports.datasheet`): over the same workspace, its
    area, largest inscribed rectangle and disc and orientation range, the isotropic force
    (least and mean), the position resolution, apparent mass and force resolution (where the
    study's ``[actuators]`` and ``[links]`` give their inputs; else named as missing), the
    motor travel used, and every input it assumed.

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
from .ccode import CODE_LANGUAGES, c_sources
from .datasheet import datasheet_json, datasheet_text, design_datasheet
from .drawing import Drawing, layout_drawing
from .dxf import DXF_EXTRA, dxf_bytes, require_ezdxf, write_dxf
from .parts import Hole, Part, design_parts, holes_csv, parts_csv, parts_json
from .pdf import PDF_EXTRA, pdf_drawing, require_matplotlib
from .sheet import (
    MAX_STATIC_POSES,
    ExportError,
    design_context,
    design_sheet,
    sheet_csv,
    sheet_json,
)
from .svg import svg_drawing

__all__ = ["DXF_EXTRA", "MAX_STATIC_POSES", "PDF_EXTRA", "Drawing", "DrawingView",
           "ExportError", "ExportResult", "Hole", "Part", "c_sources", "datasheet_json",
           "datasheet_text", "design_datasheet", "design_parts", "design_sheet",
           "drawing_views", "dxf_bytes", "export_design", "export_files", "holes_csv",
           "layout_drawing", "parts_csv", "parts_json", "pdf_drawing", "require_ezdxf",
           "require_matplotlib", "sheet_csv", "sheet_json", "svg_drawing", "write_dxf"]


@dataclass(frozen=True)
class ExportResult:
    """What :func:`export_design` wrote: the sheet (as a dict) and the files, by kind."""

    sheet: dict
    files: dict[str, Path] = field(default_factory=dict)


def _check_code(code) -> None:
    if code is not None and code not in CODE_LANGUAGES:
        raise ExportError(f"code = {code!r}: not a language samm writes (known:"
                          f" {', '.join(CODE_LANGUAGES)})")


def export_files(run_dir, design_id: int, *, dxf: bool = True, pdf: bool = False,
                 max_static_poses: int = MAX_STATIC_POSES, code: str | None = None
                 ) -> tuple[dict, dict]:
    """The export's files in memory: ``(sheet, {kind: (file name, bytes)})``, kinds ``json``,
    ``csv``, ``svg``, (with ``dxf``) ``dxf``, (with ``pdf``) ``pdf``, the parts ``parts_csv``,
    ``holes_csv`` and ``parts_json``, the datasheet ``datasheet_json`` and ``datasheet_md``,
    and (with ``code="c"``) ``c_header`` and ``c_source``;
    :func:`export_design` writes them, the explorer sends them as one zip."""
    _check_code(code)
    if dxf:
        require_ezdxf()
    if pdf:
        require_matplotlib()
    context = design_context(run_dir, design_id)
    sheet, mech, pose = design_sheet(run_dir, design_id, max_static_poses=max_static_poses,
                                     context=context)
    drawing = layout_drawing(sheet, drawing_views(sheet, mech, pose))  # one, for SVG and DXF
    stem = f"design-{sheet['design_id']}"
    files = {"json": (f"{stem}.json", sheet_json(sheet)),
             "csv": (f"{stem}.csv", sheet_csv(sheet)),
             "svg": (f"{stem}.svg", svg_drawing(sheet, drawing))}
    if dxf:
        files["dxf"] = (f"{stem}.dxf", dxf_bytes(sheet, drawing))
    if pdf:
        files["pdf"] = (f"{stem}.pdf", pdf_drawing(sheet, drawing))
    build = _study_build(sheet)
    parts = design_parts(sheet, mech, build)
    files["parts_csv"] = (f"{stem}-parts.csv", parts_csv(parts))
    files["holes_csv"] = (f"{stem}-holes.csv", holes_csv(parts))
    files["parts_json"] = (f"{stem}-parts.json", parts_json(sheet, parts, build))
    datasheet = design_datasheet(run_dir, design_id, max_poses=max_static_poses,
                                 context=context, sheet=sheet)
    files["datasheet_json"] = (f"{stem}-datasheet.json", datasheet_json(datasheet))
    files["datasheet_md"] = (f"{stem}-datasheet.md", datasheet_text(datasheet).encode("utf-8"))
    if code == "c":
        (h_name, h), (c_name, c) = c_sources(
            mech, study=sheet["study"], design_id=sheet["design_id"], unit=sheet["unit"],
            description=sheet["description"]).items()
        files["c_header"], files["c_source"] = (h_name, h), (c_name, c)
    return sheet, files


def _study_build(sheet: dict):
    """The run's study's ``[build]`` settings, from its design sheet (None when it has
    none)."""
    from ..designs.build import BuildSettings

    table = sheet.get("build")
    return None if table is None else BuildSettings.from_table(table)


def export_design(run_dir, design_id: int, out=None, *, force: bool = False, dxf: bool = True,
                  pdf: bool = False, max_static_poses: int = MAX_STATIC_POSES,
                  code: str | None = None
                  ) -> ExportResult:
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
    code : {None, "c"}
        Also write the design's kinematics as code: ``"c"``, ``samm_design.h`` and
        ``samm_design.c`` (:mod:`samm.exports.ccode`).

    Returns
    -------
    ExportResult

    Raises
    ------
    FileExistsError
        ``out`` holds files and ``force`` is false (nothing is written).
    ExportError
        An unknown design, a design without a workspace, ezdxf missing with ``dxf``, or an
        unknown ``code``.
    RunDirectoryError
        ``run_dir`` is not a finished run.
    """
    _check_code(code)
    if dxf:
        require_ezdxf()
    if pdf:
        require_matplotlib()
    run_dir = Path(run_dir)
    out = Path(out) if out is not None else run_dir / f"export-design-{design_id}"
    if out.exists() and not out.is_dir():
        raise FileExistsError(errno.EEXIST, "exists and is not a directory", str(out))
    if out.is_dir() and any(out.iterdir()) and not force:
        raise FileExistsError(errno.EEXIST, "already holds files (use --force to write into"
                                            " it)", str(out))
    sheet, contents = export_files(run_dir, design_id, dxf=dxf, pdf=pdf,
                                   max_static_poses=max_static_poses, code=code)
    os.makedirs(out, exist_ok=True)
    files = {kind: atomic_write_bytes(out / name, data)
             for kind, (name, data) in contents.items()}
    return ExportResult(json.loads(dumps(sheet)), files)
