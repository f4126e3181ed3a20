"""The report's sections on the kept designs: their cards, their tables, the top one's map.

Each builder returns one part of the page (:func:`samm.report.html.render` puts them in
order): the call-out naming the top-ranked design, a card per kept design (its facts and
figures, best rank first), the tables of their design variables, characteristics (at the final
and the sweep step) and trade-off ratios, and the fixed-φ map of the top design.
"""

from __future__ import annotations

import numpy as np

from ..mechanisms.base import VariableGroup
from ..workspaces.characteristics import by_name, layer_columns
from ._data import RunData, reference_of
from ._format import FORCE_POINT, FORCE_POINT_PLANAR, fmt, fmt_int
from .page import bar as _bar
from .page import cf as _cf
from .page import esc as _e
from .page import table as _table

__all__ = ["certified_badge", "characteristics_section", "designs_section", "fixed_phi_section",
           "fixed_phi_title", "top_callout"]

# The badge of each status of ``samm optimize --certify`` (method.md §3.5): its text, colour and
# what it means; inline styles, so that a report without certificates keeps its page as it was.
_BADGES = {
    "certified": ("certified", "#009E73",
                  "proved by interval arithmetic over the whole region, between the grid points"),
    "counterexample": ("counterexample", "#D55E00",
                       "a pose of the region that breaks a condition (drawn on the workspace)"),
    "undecided": ("undecided", "#E69F00",
                  "neither proved nor broken: boxes were left at the search's limits"),
    "unavailable": ("not certified", "#999999", "no certificate could be made"),
}


def certified_badge(entry) -> str:
    """The badge of one design's certificate (an entry of ``summary.json``'s ``certify``), or
    ``""`` for none."""
    if entry is None:
        return ""
    text, colour, meaning = _BADGES.get(entry["status"], _BADGES["unavailable"])
    if entry["status"] == "undecided" and entry.get("undecided_fraction") is not None:
        text += f" ({entry['undecided_fraction']:.2g} left)"
    why = entry.get("reason") or meaning
    return (f'<span class="certified-badge" title="{_e(why)}" style="display: inline-block;'
            f" padding: 0 8px; margin-left: 8px; border-radius: 12px; background: {colour};"
            f' color: #fff; font-size: .8rem; font-weight: 600;">{_e(text)}</span>')


def _certificates(run: RunData) -> dict:
    """The run's certificates by rank (none without ``samm optimize --certify``)."""
    cert = run.summary.certify
    return {} if cert is None else cert.by_rank()


def _layer_names(run: RunData) -> list[str]:
    """The summaries of the run's extra map layers (``conditioning_min``, ...) that its
    reduced set holds, at the sweep step and the final one; none for a run without layers."""
    return [c for c in layer_columns(run.layers)
            if c in run.smart and f"final_{c}" in run.smart]


def _design_facts(s: dict, i: int, units, cls, layers=()) -> str:
    def g(name):
        return s[name][i]

    def final(name):  # the final value with its unit, labelled from the registry
        u = units.of(name)
        return by_name(name).label, f"{fmt(g('final_' + name))}{' ' + u if u else ''}"

    row = {n: g(n) for n in cls.key_variables()}
    area_label, area = final("area")
    facts = [
        ("score", f"{float(g('score')):.3f}" if np.isfinite(g("score")) else "–"),
        *((grp.symbol, grp.format(row, fmt)) for grp in cls.key_groups),
        (area_label, f"{area} ({fmt_int(g('final_area_points'))} pts)"),
        *(final(name) for name in ("compactness", "mean", "std", "inscribed_radius",
                                   *(c for c in layers if f"final_{c}" in s))),
    ]
    return '<div class="facts">' + "".join(
        f"<span>{_e(k)} <b>{_e(v)}</b></span>" for k, v in facts) + "</div>"


def designs_section(run: RunData, figs: dict, unit: str, reason: str | None) -> str:
    s = run.smart
    cls = type(run.study.mechanism)
    head = '<section id="designs"><h2>4. The kept designs</h2>'
    if not run.n_smart:
        return (head + f'<div class="callout empty"><h3>The reduced set is empty</h3>'
                f"<p>{_e(reason or 'No design was kept.')}</p></div></section>")
    chips = "".join(f'<a href="#design-{int(s["rank"][i])}">#{int(s["rank"][i])} · design'
                    f' {int(s["design_id"][i])}</a>' for i in range(run.n_smart))
    ref = reference_of(run)
    cf44, cf48 = _cf(ref, "surfaces"), _cf(ref, "devices")
    intro = ("<p>Each kept design re-mapped at the final handle step"
             f" ({_e(fmt(run.summary.final_step, 4))} {_e(unit)}), best rank first:"
             " (a) its workspace in the plane with its manipulability |ω| as a heat map"
             " (the best point marked +, the design's other workspaces outlined in grey) and"
             f" (b) as a surface{cf44}; (c) the device — its base joints,"
             " links and handle — at the centre of the workspace's largest inscribed"
             f" disc, mid orientation range{cf48}."
             + (" With the force layer, a second figure: the isotropic force over the workspace"
                " and the force polygon at its location of largest |ω|."
                if "force" in run.layers else "") + "</p>"
             f'<div class="chips">{chips}</div>')
    certs = _certificates(run)
    if certs:
        region = run.summary.certify.region
        intro += ('<p class="note">Beside each design, its certificate (<code>samm optimize'
                  " --certify</code>, method.md §3.5): over the "
                  + ("squares between its final grid points" if region == "inner"
                     else "cells of its final grid") +
                  " × the orientation range, interval arithmetic proved (certified) that ω"
                  " keeps its sign with |ω| ≥ T, every actuator stays within its limits and"
                  " the type-2 margin holds; or found a pose that breaks one (counterexample,"
                  " marked × on the workspace); or left part of the region undecided.</p>")
    cards = []
    for i in range(run.n_smart):
        rank, did = int(s["rank"][i]), int(s["design_id"][i])
        key = f"design-{rank}"
        if key in figs:
            body = figs[key].img(f"Design {did} (rank {rank}): workspace, manipulability map and"
                                 " surface, device drawing.")
            force = figs.get(f"force-{rank}")
            if force is not None:
                oriented = run.study.mechanism.has_orientation
                body += force.img(f"Design {did} (rank {rank}): (a) the isotropic force — the"
                                  " largest force available in every direction — over the"
                                  " workspace, N"
                                  + (", its minimum over the φ range" if oriented else "")
                                  + "; (b) the force polygon (the handle forces the actuators"
                                  " render within their limits) at "
                                  + _e(FORCE_POINT if oriented else FORCE_POINT_PLANAR)
                                  + ", with the inscribed isotropic-force circle dashed.")
        elif not np.isfinite(s["final_area"][i]):
            body = ('<p class="callout empty">Its workspace vanished at the final step: no map'
                    " to draw; it is ranked last.</p>")
        elif "buildable_at_final" in s and not bool(s["buildable_at_final"][i]):
            body = ('<p class="callout empty">Not buildable: at the final step two of its links'
                    " come closer than the build's link width (link clearance"
                    f" {_e(fmt(s['final_clearance_min'][i]))} {_e(unit)}; the sweep's coarser"
                    " grid passed between those poses). It is ranked after every buildable"
                    " design and not drawn.</p>")
        else:
            body = '<p class="note">Figures were not drawn (written with figures off).</p>'
        badge = certified_badge(certs.get(rank))
        cards.append(f'<div class="card" id="design-{rank}"><h3><span class="rank">#{rank}</span>'
                     f"design {did}{badge}</h3>"
                     f"{_design_facts(s, i, run.units, cls, _layer_names(run))}"
                     f"{body}</div>")
    return head + intro + "".join(cards) + "</section>"


def _variable_groups(cls, space_names) -> list:
    """The key groups of the mechanism, then each varied variable outside them."""
    groups = list(cls.key_groups)
    shown = {n for g in groups for n in g.names}
    for n in space_names:
        if n not in shown:
            v = cls.variable(n)
            groups.append(VariableGroup(v.symbol, (n,), v.doc))
    return groups


def characteristics_section(run: RunData, figs: dict, unit: str, space_names=()) -> str:
    s = run.smart
    cls = type(run.study.mechanism)
    head = '<section id="characteristics"><h2>5. Characteristics and ranks</h2>'
    if not run.n_smart:
        return head + '<p class="note">No kept design: nothing to tabulate.</p></section>'
    rows_idx = range(run.n_smart)

    def first(k):
        return "top" if k == 0 else ""

    u = _e(unit)

    def num(name, i, digits=4):
        return _e(fmt(s[name][i], digits))

    def ident(i):
        return [f'<a href="#design-{int(s["rank"][i])}">{int(s["rank"][i])}</a>',
                _e(int(s["design_id"][i]))]

    groups = _variable_groups(cls, space_names)
    variables = _table(
        ["rank", "design", *(_e(g.header) for g in groups)],
        [[*ident(i), *(_e(g.format({n: s[n][i] for n in g.names}, lambda v: fmt(v, 4)))
                       for g in groups)] for i in rows_idx],
        num=(0, 1), row_cls=first)
    dims = sorted({cls.variable(n).dimension for g in groups for n in g.names})
    dims_note = "; ".join({"length": f"lengths in {u}", "angle": "angles in degrees"}.get(d, d)
                          for d in dims if d != "dimensionless")
    layered = _layer_names(run)
    chars = ["area_points", "area", "perimeter_points", "compactness", "mean", "std", "median",
             "inscribed_radius", *layered]
    titles = [_e(run.units.label(c)) for c in chars]

    formats = {"area_points": "{:,.0f}", "area": "{:,.2f}", "perimeter_points": "{:,.0f}",
               "compactness": "{:.2f}", "mean": "{:.3f}", "std": "{:.4f}", "median": "{:.3f}",
               "inscribed_radius": "{:.2f}", **dict.fromkeys(layered, "{:.3f}")}

    def fixed(name, c, i):
        v = float(s[name][i])
        return _e(formats[c].format(v)) if np.isfinite(v) else "–"

    def char_table(prefix):
        return _table(["rank", "design", *titles],
                      [[*ident(i), *(fixed(prefix + c, c, i) for c in chars)] for i in rows_idx],
                      num=range(len(titles) + 2), row_cls=first, cls="wide")

    objectives = run.objectives
    weights = run.selection.get("weights") or {}
    ratio_rows = []
    for i in rows_idx:
        ratio_rows.append([*ident(i), *(_bar(float(s[f"ratio_{n}"][i])) for n, _ in objectives),
                           _bar(float(s["score"][i])), _e(int(s["rank"][i]))])
    ratio_head = [f"{_e(n)} {'value/best' if d == 'max' else 'best/value'}"
                  + (f" ×{_e(fmt(weights[n]))}" if n in weights else "") for n, d in objectives]
    certs = _certificates(run)
    if certs:  # samm optimize --certify: the certificate beside the rank
        for row, i in zip(ratio_rows, rows_idx, strict=True):
            row.append(certified_badge(certs.get(int(s["rank"][i]))) or "–")
    ratios = _table(["rank", "design", *ratio_head, "score", "rank",
                     *(["certified"] if certs else [])], ratio_rows,
                    num=(0, 1, len(objectives) + 3), row_cls=first, cls="wide")
    fig = figs["ranking"].img("Each design's score as the sum of its (weighted) ratios to the"
                              " best, scaled so the best design scores 1.", cls="narrow") \
        if "ranking" in figs else ""
    ref = reference_of(run)
    areas = ""
    if ref and ref.tables.get("areas"):
        areas = (f" The physical areas are λ·s² {u}²; the {_e(ref.kind or 'reference')}'s"
                 f" {_e(ref.tables['areas'])}"
                 f" converts points to {_e(ref.unit)}² inconsistently with its own"
                 f" {_e(fmt(ref.final_step))} grid (a point of which covers"
                 f" {_e(fmt(ref.final_step ** 2))} {_e(ref.unit)}²): compare the point"
                 " counts λ with its"
                 f" {_e(ref.tables.get('final', 'tables'))}, not its in² figures.")
    return (head + f"<h3>Design variables{_cf(ref, 'bases')}</h3>"
            f'<p class="note">The variables that name each design ({_e(dims_note)}).</p>'
            f"{variables}"
            f"<h3>At the final step{_cf(ref, 'final')}</h3>"
            f'<p class="note" id="final-step-note">Re-mapped at the final handle step'
            f" {_e(fmt(run.summary.final_step, 4))} {u}: these values rank the designs."
            f"{areas}</p>{char_table('final_')}"
            "<h3>At the sweep step</h3>"
            f'<p class="note">As found by the sweep, at handle step'
            f" {_e(fmt(run.summary.sweep_step, 4))} {u}: these values chose the designs."
            f"</p>{char_table('')}"
            f"<h3>Ratio to the best, trade-off score and rank{_cf(ref, 'scores')}</h3>"
            '<p class="note">For each characteristic, the ratio to the best value in the kept'
            " set (value/best where more is better, best/value where less is); a design's score"
            " is the sum of its ratios divided by the largest such sum. A guide for the"
            f" designer, not a verdict.</p>{ratios}{fig}</section>")


def fixed_phi_title(mechanism) -> str:
    """The title of the top design's map section (and its entry in the contents): a fixed-φ
    map where the device has an orientation, its one manipulability map where it has none."""
    if mechanism.has_orientation:
        return "Fixed-φ map of the top design"
    return "Manipulability map of the top design"


def fixed_phi_section(run: RunData, figs: dict, unit: str, phi_deg: float | None) -> str:
    oriented = run.study.mechanism.has_orientation
    head = (f'<section id="fixed-phi-map"><h2>6. {_e(fixed_phi_title(run.study.mechanism))}'
            "</h2>")
    if "fixed-phi" not in figs:
        why = ("no design was kept" if not len(run.usable_smart())
               else "figures were not drawn (written with figures off)")
        return head + f'<p class="note">No map: {_e(why)}.</p></section>'
    at = f" at φ = {phi_deg:.4g}° (mid orientation range)" if oriented else ""
    return head + figs["fixed-phi"].img(
        f"The manipulability ω of the top-ranked design{at} over the handle grid at the final"
        " step (cf. the thesis's Figures 2-5 and 2-7): contours of ω, the singular curve ω = 0"
        " (bold) and the unreachable region (grey).",
        cls="narrow") + "</section>"


def top_callout(run: RunData, unit: str) -> str:
    usable = run.usable_smart()
    if not len(usable):
        return ""
    s, i = run.smart, int(usable[0])
    cls = type(run.study.mechanism)
    row = {n: s[n][i] for n in cls.key_variables()}
    return ('<div class="callout"><h3>Top-ranked design</h3>'
            f"<p>Design {int(s['design_id'][i])}: {_e(cls.describe_row(row, unit, fmt))};"
            " a workspace of"
            f" {_e(fmt(s['final_area'][i]))} {_e(run.units.area)}, compactness"
            f" {_e(fmt(s['final_compactness'][i]))}, {_e(by_name('mean').label)}"
            f" {_e(fmt(s['final_mean'][i]))}"
            f" {_e(run.units.det_j)}. <a href=\"#design-{int(s['rank'][i])}\">See it drawn</a>."
            "</p></div>")

