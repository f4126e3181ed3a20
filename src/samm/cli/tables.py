"""The printed tables whose columns are characteristics: one design's workspaces
(``samm evaluate``) and the ranked designs (``samm optimize``).

Which characteristics are columns, their headers, units and cell formats come from the
registry (:func:`samm.workspaces.characteristics.table_columns`); this module lays them out.
"""

from __future__ import annotations

import math
import re

from .._units import format_quantity
from ..workspaces.characteristics import table_columns
from ._common import units_of


def workspace_columns(layers=()) -> tuple[str, ...]:
    """The names of the columns of :func:`workspace_table`, for a study of extra layers
    ``layers``."""
    return tuple(c.name for c in table_columns("workspaces", layers))


def workspace_table(rows: list[dict], units, layers=()) -> list[str]:
    """The lines of the table of one design's workspaces (``rows``: their characteristics)."""
    columns = table_columns("workspaces", layers)
    heads = [units.header(c.name) for c in columns]
    widths = [max(9, len(h)) for h in heads]
    head = "  ".join(f"{h:>{w}}" for h, w in zip(heads, widths, strict=True))
    lines = [f"  {'#':>3}  {head}"]
    for i, r in enumerate(rows, 1):
        cells = "  ".join(f"{cell(r[c.name], c):>{w}}"
                          for c, w in zip(columns, widths, strict=True))
        lines.append(f"  {i:>3}  {cells}")
    return lines


def cell(value, c) -> str:
    """A table cell of characteristic ``c``: a float to 4 significant digits for its size
    (:func:`samm._units.format_quantity`: ``31,980``, ``0.04800``, ``5.787e-04``, never
    ``3.198e+04``); an integer whole, in its ``cell_format`` (``+d`` for a sign)."""
    if c.is_integer or isinstance(value, int | bool):
        return format(int(value), c.cell_format if c.is_integer else "d")
    return format_quantity(value)


_WIDTH = re.compile(r"^(\d*)(.*)$")


def _width_and_spec(spec: str) -> tuple[int, str]:
    """``"8.3f"`` -> ``(8, ".3f")``: a format spec's least width, and the rest."""
    width, rest = _WIDTH.match(spec).groups()
    return int(width or 0), rest


def ranked_table(study, smart_rows: list[dict], smart_columns: dict) -> list[str]:
    """The lines of the ranked designs: rank, score, design id, the final characteristics of
    the registry's ``"ranked"`` table (and of the study's layers), the varied design
    variables, and the design in words.

    Parameters
    ----------
    study : samm.study.Study
    smart_rows : list of dict
        The summary's ranked rows (``RunSummary.smart``), best first.
    smart_columns : dict
        The ranked table's columns (``result.smart``), for the design variables' values.
    """
    if study.mechanism.spatial:  # the 3-D characteristics' registry (issue 35)
        from ..workspaces.spatial.characteristics import SpatialUnits, spatial_table_columns

        units = SpatialUnits.of_study(study)
        ranked = spatial_table_columns("ranked", study.workspace.layers)
    else:
        units, ranked = units_of(study), table_columns("ranked", study.workspace.layers)
    describe = type(study.mechanism).describe_row
    columns = [c for c in ranked if f"final_{c.name}" in smart_rows[0]]
    heads = [units.header(c.name) for c in columns]
    specs = [_width_and_spec(c.rank_cell_format) for c in columns]
    widths = [max(len(h), least) for h, (least, _) in zip(heads, specs, strict=True)]
    # the cells: 4 significant digits for their size (format_quantity), in the spec's width
    varied = varied_variables(study)
    vh = [variable_header(v, study.unit) for v in varied]
    vw = [max(len(x), 7) for x in vh]
    values = smart_variables(smart_columns, varied)
    lines = [f"  {'rank':>4} {'score':>6} {'design':>6} "
             + " ".join(f"{h:>{w}}" for h, w in zip(heads, widths, strict=True))
             + "".join(f" {x:>{n}}" for x, n in zip(vh, vw, strict=True))
             + "  design"]
    for r in smart_rows:
        var = values.get((r["design_id"], r["workspace"]), {})
        lines.append(f"  {r['rank']:>4} {r['score']:6.3f} {r['design_id']:>6}"
                     + "".join(f" {format_quantity(r[f'final_{c.name}']):>{w}}"
                               for c, w in zip(columns, widths, strict=True))
                     + "".join(f" {var.get(v.name, math.nan):>{n}.6g}"
                               for v, n in zip(varied, vw, strict=True))
                     + f"  {describe(r, study.unit)}")
    return lines


def varied_variables(study) -> list:
    """The design variables the study's design space varies (a named space's, then
    ``[design.vary]``'s), in the design space's order."""
    cls = type(study.mechanism)
    named = cls.named_space(study.design.space)
    names = [*(named.sets if named is not None else ()), *study.design.vary]
    return [cls.variable(n) for n in dict.fromkeys(names)]


def variable_header(v, unit: str) -> str:
    """A ranked table's header for a design variable: its symbol and unit (``Q_x (in)``)."""
    u = unit if v.dimension == "length" else "deg" if v.dimension == "angle" else ""
    return f"{v.symbol} ({u})" if u else v.symbol


def smart_variables(smart: dict, varied) -> dict:
    """``(design_id, workspace) -> {variable: value}`` from the ranked table's columns."""
    ids = smart.get("design_id", ())
    out = {}
    for i in range(len(ids)):
        out[(int(ids[i]), int(smart["workspace"][i]))] = {
            v.name: float(smart[v.name][i]) for v in varied if v.name in smart}
    return out
