"""The offline report of a spatial run (issue 35): one self-contained HTML page, the planar
report's shell (:mod:`.page`), with the run's funnel and settings, the ranked designs and, for
the best-ranked ones, their final workspace's characteristics, its |ω| on planes z = const
(:func:`samm.plotting.plot_slices`) and a 3-D view of it
(:func:`samm.plotting.plot_workspace_3d`).

Each figure's design is re-mapped at the run's final step (``samm evaluate`` of that design), and
its workspace is the one the run ranked (the same sign and final volume).
"""

from __future__ import annotations

import io
import os
from pathlib import Path

import numpy as np

from ..io.atomic import atomic_write_bytes
from ..io.layout import FIGURES, REPORT
from ._format import fmt
from .page import CSS, FigureFile, esc, kv, table

__all__ = ["DESIGNS_DRAWN", "write_spatial_report"]

DESIGNS_DRAWN = 3
"""How many of the best-ranked designs the page draws."""
_RANKED = ("volume", "compactness", "mean", "std", "inscribed_radius", "box_size_x",
           "box_size_y", "box_size_z")


def _figure(fig, folder: Path, stem: str, alt: str) -> FigureFile:
    """Save ``fig`` as ``stem``.png and .svg in ``folder`` (atomically); the PNG's bytes."""
    import matplotlib.pyplot as plt

    files = {}
    for suffix in ("png", "svg"):
        buf = io.BytesIO()
        fig.savefig(buf, format=suffix, dpi=110)
        files[suffix] = buf.getvalue()
        atomic_write_bytes(folder / f"{stem}.{suffix}", files[suffix])
    plt.close(fig)
    return FigureFile(files["png"], f"{stem}.png", f"{stem}.svg", alt)


def _workspace_index(ev, row: dict) -> int | None:
    """The index, in ``ev.workspaces``, of the ranked row's final workspace."""
    ws = ev.workspaces
    same = np.flatnonzero((ws.sign == row["final_sign"])
                          & np.isclose(ws.volume, row["final_volume"], rtol=1e-12, atol=0))
    return int(same[0]) if len(same) else None


def write_spatial_report(run_dir: str | os.PathLike, *, figures: bool = True,
                         designs: int = DESIGNS_DRAWN) -> Path:
    """Write ``run_dir/report.html`` (and its figures in ``run_dir/figures/``) for a finished
    spatial run.

    Parameters
    ----------
    run_dir : path-like
        A run of a spatial study (``samm optimize`` of a Delta's).
    figures : bool
        Draw the figures (matplotlib); without them the page has its tables only.
    designs : int
        How many of the best-ranked designs get their figures.

    Returns
    -------
    Path
        The page.
    """
    from ..analysis.spatial import evaluate_spatial
    from ..designs import design_space
    from ..io.run import FinishedRun
    from ..study import study_from_tables
    from ..workspaces.spatial.characteristics import SpatialUnits, spatial_by_name

    run = FinishedRun(run_dir)
    study = run.study(study_from_tables)
    s = run.summary
    units = SpatialUnits.of_study(study)
    root = Path(run_dir)
    folder = root / FIGURES
    c = s.counts
    parts = [f"<header class=\"top\"><div class=\"wrap\"><h1>{esc(study.name)}</h1>"
             f"<p>{esc(study.mechanism.describe(study.unit))}</p>"
             f"<p class=\"meta\">a spatial study (mechanism {esc(study.mechanism.type)}):"
             " 3-D workspaces, 6-connected, characterized at the final step</p>"
             "</div></header><main>"]
    funnel = (f"{c.designs:,} designs → {c.workspaces:,} candidate workspaces →"
              f" {c.post_threshold:,} after thresholds → {c.pareto:,} Pareto-optimal →"
              f" {c.smart:,} kept")
    objectives = ", ".join(esc(o) for o in s.selection.get("objectives", ()))
    parts.append("<section id=\"run\"><h2>The run</h2>" + kv([
        ("funnel", esc(funnel)),
        ("sweep step", esc(f"{s.sweep_step:g} {study.unit}")),
        ("final step", esc(f"{s.final_step:g} {study.unit}")),
        ("threshold T on |ω|", esc(f"{study.workspace.threshold:g} {units.det_j}")),
        ("objectives", objectives),
        ("selection", esc(s.selection.get("method", ""))),
        ("time", esc(f"{s.timings.total_s:.1f} s (of which {s.timings.compile_s:.1f} s"
                     " compile/load)")),
    ]) + "</section>")
    from ..workspaces.spatial.characteristics import spatial_layer_columns

    ranked = (*_RANKED, *spatial_layer_columns(study.workspace.layers))
    heads = ["rank", "score", "design"] + [esc(units.header(n)) for n in ranked]
    rows = []
    for r in s.smart:
        score = "–" if r["score"] is None else f"{r['score']:.3f}"
        cells = [str(r["rank"]), score, str(r["design_id"])]
        cells += [fmt(r.get(f"final_{n}")) for n in ranked]
        rows.append(cells)
    parts.append("<section id=\"ranked\"><h2>Ranked designs</h2>"
                 + table(heads, rows, num=range(len(heads)))
                 + "<p class=\"note\">Final values: each kept workspace re-mapped at the final"
                 " step; the inscribed box is the largest axis-aligned block of the"
                 " workspace's cells.</p></section>")
    if figures and s.smart:
        space = design_space(study)
        for r in s.smart[:designs]:
            d = int(r["design_id"])
            ev = evaluate_spatial(space.mechanism(d), study.workspace, step=s.final_step,
                                  box=True, unit=study.unit)
            j = _workspace_index(ev, r)
            body = [f"<section id=\"design-{d}\"><h2>Rank {r['rank']}: design {d}</h2>",
                    f"<p>{esc(space.mechanism(d).describe(study.unit))}</p>"]
            if j is None:
                body.append("<p class=\"note\">Its workspace is not found at the final step.</p>")
            else:
                from ..plotting import plot_slices, plot_workspace_3d

                body.append(kv([(esc(spatial_by_name(n).label + (f" ({units.of(n)})"
                                                                 if units.of(n) else "")),
                                 fmt(r.get(f"final_{n}")))
                                for n in ("volume", "compactness", "mean", "std", "median",
                                          "inscribed_radius", "box_volume", "centroid_z")]))
                folder.mkdir(exist_ok=True)
                sl = _figure(plot_slices(ev, workspace=j, unit=study.unit), folder,
                             f"spatial-design-{d}-slices", f"design {d}: |ω| on planes z")
                view = _figure(plot_workspace_3d(ev, workspace=j, unit=study.unit), folder,
                               f"spatial-design-{d}-3d", f"design {d}: its workspace in 3-D")
                body.append(sl.img(esc(f"Design {d}: |ω| on planes z = const through its"
                                       " workspace (outline), the cuts of its inscribed"
                                       " sphere and box.")))
                body.append(view.img(esc(f"Design {d}: its workspace's surface points by |ω|"
                                         " and its inscribed box.")))
            body.append("</section>")
            parts.append("".join(body))
    parts.append("</main><footer><p class=\"note\">samm: the report of a spatial run"
                 " (issue 35); the explorer and the exports of a spatial run are not available"
                 " yet.</p></footer>")
    page = ("<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{esc(study.name)}: samm report</title><style>{CSS}</style></head><body>"
            + "".join(parts) + "</body></html>")
    path = root / REPORT
    atomic_write_bytes(path, page.encode("utf-8"))
    return path
