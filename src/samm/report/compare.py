"""The comparison page of ``samm compare --out DIR``: ``compare.html`` and ``compare.csv``.

One self-contained page (no script, no network, no other file): the side-by-side table of a
:class:`samm.analysis.compare.Comparison`, its notes, and one figure per study side by
side — the manipulability of the study's design at the middle of its orientation range with
its largest workspace outlined (:func:`samm.plotting.fixed_phi_figure`), embedded as a
base64 PNG.
"""

from __future__ import annotations

import base64
import io
import math
import os
from html import escape
from pathlib import Path

from ..io.atomic import atomic_write_bytes
from ..workspaces.characteristics import by_name

__all__ = ["comparison_figures", "not_a_folder", "render_comparison", "write_comparison"]

_CSS = """
body{font-family:system-ui,sans-serif;margin:1.5em;color:#222;max-width:110em}
table{border-collapse:collapse;margin:1em 0}
th,td{border:1px solid #ccc;padding:.3em .6em;text-align:left}
td.num{text-align:right;font-variant-numeric:tabular-nums}
th{background:#f3f3f3}
.figs{display:flex;flex-wrap:wrap;gap:1em}
figure{margin:0;flex:1 1 22em;max-width:34em}
figure img{width:100%;height:auto}
figcaption{font-size:.9em;color:#444}
.note{color:#8a4b00}
"""


def _num(value, digits: int = 4) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "—"
    return f"{value:.{digits}g}"


def comparison_figures(cmp) -> list[bytes]:
    """One PNG per study: det J of its design at the middle of its orientation range, its
    largest workspace (if any) outlined."""
    from ..plotting.maps import fixed_phi_figure
    from .figures import style

    out = []
    for s in cmp.studies:
        ev = s.evaluation
        phis = ev.map.phis
        phi = 0.5 * (float(phis[0]) + float(phis[-1]))
        workspace = (ev, 0) if len(ev.workspaces) else None
        with style():
            fig = fixed_phi_figure(s.study.mechanism, phi, ev.map.step, unit=s.study.unit,
                                   title=s.study.name, workspace=workspace)
            buf = io.BytesIO()
            fig.savefig(buf, format="png", dpi=100)
        out.append(buf.getvalue())
    return out


def render_comparison(cmp, figures: list[bytes] | None = None) -> str:
    """The comparison page's HTML text (``figures``: :func:`comparison_figures`, or none)."""
    rows = cmp.rows()
    u = cmp.unit
    heads = ["study", "mechanism", "design", f"largest workspace area ({u}²)", "compactness",
             by_name("mean").label, "worst 1/κ", "GCI (mean 1/κ)", "worst isotropic force",
             "threshold T", f"L ({u})", f"step ({u})", "φ range (deg)"]
    cells = []
    for r in rows:
        cells.append([
            escape(r["study"]), escape(r["mechanism"]), escape(r["design"]),
            _num(r["area"]) if r["area"] is not None else "no workspace",
            _num(r["compactness"]), _num(r["mean"]),
            _num(r["conditioning_min"]), _num(r["dexterity_mean"]), _num(r["force_min"]),
            f"{_num(r['threshold'])} {escape(r['threshold_unit'])}",
            _num(r["characteristic_length"], 6), _num(r["step"]),
            f"{r['phi_min']:g} to {r['phi_max']:g} ({r['phi_samples']})"])
    numeric = set(range(3, 12))
    table = ["<table><thead><tr>" + "".join(f"<th>{escape(h)}</th>" for h in heads)
             + "</tr></thead><tbody>"]
    for row in cells:
        table.append("<tr>" + "".join(f"<td class=\"num\">{c}</td>" if i in numeric
                                      else f"<td>{c}</td>" for i, c in enumerate(row))
                     + "</tr>")
    table.append("</tbody></table>")
    notes = "".join(f"<p class=\"note\">Note: {escape(n)}.</p>" for n in cmp.notes())
    figs = ""
    if figures:
        items = []
        for r, png in zip(rows, figures, strict=True):
            data = base64.b64encode(png).decode("ascii")
            caption = (f"{r['study']} ({r['mechanism']}): ω at mid orientation range,"
                       " the largest workspace (usable over the whole range) outlined")
            items.append(f"<figure><img src=\"data:image/png;base64,{data}\""
                         f" alt=\"{escape(caption)}\"><figcaption>{escape(caption)}"
                         "</figcaption></figure>")
        figs = "<h2>Designs</h2><div class=\"figs\">" + "".join(items) + "</div>"
    return ("<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\">"
            "<title>samm compare</title>"
            f"<style>{_CSS}</style></head><body>"
            "<h1>Designs side by side</h1>"
            "<p>Each study's design (a finished run's: its best-ranked one), mapped over its"
            " orientation range with the conditioning and dexterity layers at the"
            " characteristic length L and the force layer: the largest workspace's area, its"
            " compactness and mean |ω|, the worst inverse condition number 1/κ"
            " over it, the global conditioning index (GCI, the mean 1/κ; Gosselin &amp;"
            " Angeles 1991) and the worst isotropic force (the largest force available in"
            " every direction, the actuators within the study's limits). T is each study's"
            " threshold on |ω|, in ω's own dimension.</p>"
            + "".join(table) + notes + figs + "</body></html>\n")


def write_comparison(cmp, out: str | os.PathLike, *, figures: bool = True) -> list[Path]:
    """Write ``out/compare.html`` and ``out/compare.csv`` (atomically; ``out`` and its missing
    parents are made, as ``samm optimize --out`` makes a run's). Everything is rendered before the
    first file or folder is written.

    Returns
    -------
    list of Path
        The two files written.

    Raises
    ------
    NotADirectoryError
        If ``out``, or the nearest of its parents that exists, is not a directory (nothing
        written).
    """
    out = Path(out)
    blocker = not_a_folder(out)
    if blocker is not None:
        raise NotADirectoryError(20, "not a directory", str(blocker))
    html = render_comparison(cmp, comparison_figures(cmp) if figures else None)
    csv = cmp.csv_text()
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / "compare.html", out / "compare.csv"]
    atomic_write_bytes(paths[0], html.encode("utf-8"), mode=0o644)
    atomic_write_bytes(paths[1], csv.encode("utf-8"), mode=0o644)
    return paths


def not_a_folder(out: Path) -> Path | None:
    """The path that keeps ``out`` from being a folder: ``out`` itself or the nearest of its
    parents that exists, when that is not a directory; None when ``out`` can be made."""
    for path in (out, *out.absolute().parents):
        if path.exists():
            return None if path.is_dir() else path
    return None
