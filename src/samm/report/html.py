"""The report page: one self-contained HTML file (no script, no network, no external file).

Figures are embedded as base64 PNG data URIs, so ``report.html`` opened alone shows everything;
each figure links its vector version in ``figures/`` (relative). Every string that comes from
the study (name, description, settings) is escaped with :func:`html.escape`.

:func:`render` assembles the page from its parts: the shell (:mod:`.page`: the style sheet,
:class:`FigureFile`, the HTML builders) and the sections, in the order of :data:`SECTIONS`
(:mod:`.sections`: settings, counts, Pareto plots; :mod:`.designs`: the kept designs, their
characteristics, the fixed-φ map; :mod:`.stability`: grid convergence, uniqueness domains;
:mod:`.datasheet`: the top design's device datasheet).
"""

from __future__ import annotations

from datetime import datetime

from ._data import RunData, empty_reason
from ._format import fmt_int
from .datasheet import datasheet_section
from .designs import (
    characteristics_section,
    designs_section,
    fixed_phi_section,
    fixed_phi_title,
    top_callout,
)
from .page import CSS, FigureFile
from .page import esc as _e
from .sections import counts_section, pareto_section, settings_section
from .stability import convergence_section, uniqueness_section

__all__ = ["SECTIONS", "FigureFile", "render"]

SECTIONS = (
    ("settings", "Study settings"),
    ("counts", "Counts at each stage"),
    ("pareto", "Pareto plots"),
    ("designs", "The kept designs"),
    ("characteristics", "Characteristics and ranks"),
    ("fixed-phi-map", "Map of the top design"),  # its title: designs.fixed_phi_title
    ("convergence", "Grid convergence"),
    ("datasheet", "Datasheet of the top design"),
    ("uniqueness", "Uniqueness domains"),
)


def render(run: RunData, figs: dict, *, space_names=(), phi_deg: float | None = None,
           version: str = "", datasheet: str | None = None) -> str:
    """The report page as a string; lengths in the run's unit. ``datasheet``: the datasheet
    section (:func:`~samm.report.datasheet.datasheet_section`) when the caller made it."""
    unit = run.unit
    reason = empty_reason(run)
    st = run.study
    titles = dict(SECTIONS) | {"fixed-phi-map": fixed_phi_title(st.mechanism)}
    toc = "".join(f'<li><a href="#{sid}">{_e(title)}</a></li>' for sid, title in titles.items())
    now = datetime.now().strftime("%Y-%m-%d %H:%M")
    c = run.counts
    subtitle = (f"{fmt_int(c.designs)} designs → {fmt_int(c.workspaces)}"
                f" candidate workspaces → {fmt_int(c.smart)} kept")
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{_e(st.name)} — samm study report</title>",
        f"<style>{CSS}</style></head><body>",
        f'<header class="top"><div class="wrap"><h1>{_e(st.name)}</h1>',
        f"<p>{_e(st.description)}</p>" if st.description else "",
        f"<p>{_e(subtitle)}</p>",
        f'<p class="meta">samm {_e(version)} study report · run directory'
        f" <code>{_e(run.path.name)}</code> · written {_e(now)}</p></div></header>",
        "<main>",
        f'<nav class="toc" aria-label="Contents"><ol>{toc}</ol></nav>',
        top_callout(run, unit),
        settings_section(run, unit, space_names),
        counts_section(run, figs, reason),
        pareto_section(run, figs, unit),
        designs_section(run, figs, unit, reason),
        characteristics_section(run, figs, unit, space_names),
        fixed_phi_section(run, figs, unit, phi_deg),
        convergence_section(run),
        datasheet_section(run) if datasheet is None else datasheet,
        uniqueness_section(run),
        "</main>",
        "<footer>Method: W. K. Harris, <i>Optimal Design of a Planar 3-RPR Haptic Interface"
        " Based on Manipulability</i>, MSc thesis, Brigham Young University, 2010; smart"
        " Pareto filter after Mattson, Mullur &amp; Messac, Engineering Optimization 36(6),"
        " 2004. Table and figure numbers refer to the thesis. This page needs no network and"
        " no script.</footer>",
        "</body></html>",
    ]
    return "\n".join(p for p in parts if p)
