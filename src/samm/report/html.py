"""The report page: one self-contained HTML file (no script, no network, no external file).

Figures are embedded as base64 PNG data URIs, so ``report.html`` opened alone shows everything;
each figure links its vector version in ``figures/`` (relative). Every string that comes from
the study (name, description, settings) is escaped with :func:`html.escape`.
"""

from __future__ import annotations

import base64
import math
from dataclasses import dataclass
from datetime import datetime
from html import escape

import numpy as np

from ..io.layout import FIGURES
from ..io.summary import ReferenceSummary, SearchSummary
from ..mechanisms.base import VariableGroup
from ..optimizers import strategy_name
from ..workspaces.characteristics import by_name, layer_columns
from ._data import STAGES, RunData, describe_thresholds, empty_reason, reference_of
from ._format import FORCE_POINT, fmt, fmt_int

__all__ = ["SECTIONS", "FigureFile", "render"]

SECTIONS = (
    ("settings", "Study settings"),
    ("counts", "Counts at each stage"),
    ("pareto", "Pareto plots"),
    ("designs", "The kept designs"),
    ("characteristics", "Characteristics and ranks"),
    ("fixed-phi-map", "Fixed-φ map of the top design"),
    ("convergence", "Grid convergence"),
    ("uniqueness", "Uniqueness domains"),
)


@dataclass(frozen=True)
class FigureFile:
    """A written figure: its PNG bytes (embedded), its files' names under ``figures/``."""

    png: bytes
    png_name: str
    svg_name: str
    alt: str

    def img(self, caption: str = "", *, cls: str = "") -> str:
        data = base64.b64encode(self.png).decode("ascii")
        links = (f'<a href="{FIGURES}/{escape(self.svg_name)}">SVG</a> · '
                 f'<a href="{FIGURES}/{escape(self.png_name)}">PNG</a>')
        cap = f"<figcaption>{caption} <span class=\"files\">{links}</span></figcaption>"
        c = f' class="{cls}"' if cls else ""
        return (f"<figure{c}><img src=\"data:image/png;base64,{data}\" alt=\"{escape(self.alt)}\""
                f">{cap}</figure>")


_CSS = """
:root { --ink: #1d2329; --muted: #5b6670; --line: #dde2e6; --soft: #f4f6f8; --accent: #0072B2;
  --thesis: #b26b00; --thesis-bg: #fff6e6; --bad: #a33b00; --bad-bg: #fff1ea; }
* { box-sizing: border-box; }
html { font-size: 15px; }
body { margin: 0; color: var(--ink); background: #fff; line-height: 1.5;
  font-family: system-ui, -apple-system, "Segoe UI", Roboto, "Helvetica Neue", Arial, sans-serif; }
header.top { background: #12344d; color: #fff; padding: 28px 0 22px; }
header.top .wrap, main, footer { max-width: 1120px; margin: 0 auto; padding: 0 28px; }
header.top h1 { margin: 0 0 4px; font-size: 1.9rem; font-weight: 650; letter-spacing: .01em; }
header.top p { margin: 4px 0; color: #d5e3ee; }
header.top .meta { font-size: .85rem; color: #a9c3d6; }
header.top code { background: rgba(255,255,255,.14); color: #fff; }
nav.toc { background: var(--soft); border: 1px solid var(--line); border-radius: 8px;
  padding: 10px 18px; margin: 22px 0 8px; }
nav.toc ol { margin: 0; padding-left: 1.2em; columns: 2; column-gap: 40px; }
nav.toc a { color: var(--accent); text-decoration: none; }
nav.toc a:hover { text-decoration: underline; }
section { margin: 34px 0 10px; }
h2 { font-size: 1.35rem; border-bottom: 2px solid var(--ink); padding-bottom: 4px;
  margin: 0 0 14px; }
h3 { font-size: 1.05rem; margin: 20px 0 8px; }
p.note, .note { color: var(--muted); font-size: .88rem; }
table { border-collapse: collapse; font-size: .88rem; margin: 6px 0 14px;
  font-variant-numeric: tabular-nums; }
th, td { padding: 4px 10px; border-bottom: 1px solid var(--line); text-align: left;
  vertical-align: top; }
thead th { background: var(--soft); border-bottom: 2px solid #c4ccd3; font-weight: 600; }
tbody tr:nth-child(even) td { background: #fafbfc; }
td.num, th.num { text-align: right; white-space: nowrap; }
th.thesis, td.thesis { background: var(--thesis-bg) !important; color: var(--thesis); }
tr.top td { font-weight: 600; }
tr.unstable td { background: var(--bad-bg) !important; }
.grid2 { display: grid; grid-template-columns: repeat(auto-fit, minmax(330px, 1fr));
  gap: 6px 28px; }
.kv th { font-weight: 500; color: var(--muted); background: none; white-space: nowrap;
  border-bottom: 1px solid var(--line); }
.funnel { display: flex; flex-wrap: wrap; align-items: stretch; gap: 6px; margin: 8px 0 18px; }
.funnel .stage { flex: 1 1 120px; background: var(--soft); border: 1px solid var(--line);
  border-radius: 8px; padding: 10px 12px; text-align: center; }
.funnel .stage b { display: block; font-size: 1.45rem; color: var(--accent); }
.funnel .stage span { font-size: .8rem; color: var(--muted); }
.funnel .stage i { display: block; font-style: normal; font-size: .75rem; color: var(--thesis); }
.funnel .arrow { align-self: center; color: #9aa5ae; font-size: 1.3rem; }
.funnel .stage.zero { background: var(--bad-bg); border-color: #f0b79b; }
.funnel .stage.zero b { color: var(--bad); }
.callout { border-left: 5px solid var(--accent); background: #eef6fb; padding: 10px 16px;
  border-radius: 4px; margin: 12px 0; }
.callout.empty { border-color: var(--bad); background: var(--bad-bg); }
.callout h3 { margin: 0 0 4px; }
figure { margin: 10px 0 22px; }
figure img { display: block; max-width: 100%; height: auto; border: 1px solid var(--line);
  border-radius: 6px; background: #fff; }
figcaption { font-size: .85rem; color: var(--muted); margin-top: 6px; }
figcaption .files a { color: var(--accent); }
figure.narrow img { max-width: 720px; }
.card { border: 1px solid var(--line); border-radius: 10px; padding: 14px 18px 4px; margin: 18px 0;
  box-shadow: 0 1px 3px rgba(0,0,0,.05); }
.card h3 { margin-top: 0; }
.card .facts { display: flex; flex-wrap: wrap; gap: 6px 18px; font-size: .88rem; margin: 0 0 6px; }
.card .facts span b { color: var(--ink); }
.card .facts span { color: var(--muted); }
.rank { display: inline-block; min-width: 2.1em; padding: 0 6px; border-radius: 12px;
  background: #D55E00; color: #fff; text-align: center; font-weight: 600; margin-right: 6px; }
.bar { position: relative; min-width: 120px; }
.bar div { position: absolute; left: 0; top: 3px; bottom: 3px; background: #cfe3f1;
  border-radius: 2px; }
.bar span { position: relative; }
.chips { display: flex; flex-wrap: wrap; gap: 6px; margin: 8px 0 4px; }
.chips a { font-size: .82rem; background: var(--soft); border: 1px solid var(--line);
  border-radius: 14px; padding: 1px 10px; color: var(--accent); text-decoration: none; }
.scroll { overflow-x: auto; }
table.wide th, table.wide td { padding: 4px 8px; }
td a, .chips a, .callout a { color: var(--accent); text-decoration: none; }
td a:hover, .callout a:hover { text-decoration: underline; }
code { background: var(--soft); padding: 0 4px; border-radius: 3px; font-size: .9em; }
footer { color: var(--muted); font-size: .8rem; border-top: 1px solid var(--line);
  margin-top: 40px; padding-top: 12px; padding-bottom: 30px; }
@media print {
  @page { size: A4; margin: 12mm; }
  html { font-size: 10pt; }
  * { -webkit-print-color-adjust: exact; print-color-adjust: exact; }
  header.top { background: none; color: var(--ink); padding: 0 0 6px;
    border-bottom: 2px solid var(--ink); }
  header.top p, header.top .meta { color: var(--muted); }
  header.top code { background: var(--soft); color: var(--ink); }
  header.top .wrap, main, footer { max-width: none; padding: 0; }
  nav.toc, .chips, figcaption .files { display: none; }
  .scroll { overflow: visible; }
  table { font-size: 7.5pt; margin: 4px 0 10px; }
  th, td, table.wide th, table.wide td { padding: 2px 3px; }
  table.wide { font-size: 6.8pt; }
  td.num, th.num { white-space: normal; }
  th { overflow-wrap: anywhere; }
  thead { display: table-header-group; }
  tr, .card, figure, .funnel { break-inside: avoid; }
  h2, h3 { break-after: avoid; }
  figure.narrow img { max-width: 100%; }
  .card { box-shadow: none; padding: 8px 10px 2px; }
  section { margin: 18px 0 6px; }
}
"""


# ----------------------------------------------------------------------------------------------
# Small builders
# ----------------------------------------------------------------------------------------------
def _e(value) -> str:
    return escape(str(value))


def _cls(*names: str) -> str:
    joined = " ".join(n for n in names if n)
    return f' class="{joined}"' if joined else ""


def _table(headers, rows, *, num=(), cls: str = "", row_cls=None, header_cls=None) -> str:
    """An HTML table; cells are HTML already (escape before); ``num`` marks numeric columns.

    A table of class ``wide`` scrolls sideways in a narrow window.
    """
    num = set(num)
    header_cls = header_cls or {}

    def cell_cls(i):
        return _cls("num" if i in num else "", header_cls.get(i, ""))

    head = "".join(f"<th{cell_cls(i)}>{h}</th>" for i, h in enumerate(headers))
    body = []
    for k, row in enumerate(rows):
        cells = "".join(f"<td{cell_cls(i)}>{c}</td>" for i, c in enumerate(row))
        body.append(f"<tr{_cls(row_cls(k) if row_cls else '')}>{cells}</tr>")
    table = (f"<table{_cls(cls)}><thead><tr>{head}</tr></thead>"
             f"<tbody>{''.join(body)}</tbody></table>")
    return f'<div class="scroll">{table}</div>' if "wide" in cls.split() else table


def _kv(pairs, *, caption: str = "") -> str:
    rows = "".join(f"<tr><th>{k}</th><td>{v}</td></tr>" for k, v in pairs)
    cap = f"<h3>{caption}</h3>" if caption else ""
    return f'<div>{cap}<table class="kv"><tbody>{rows}</tbody></table></div>'


def _value(v) -> str:
    if isinstance(v, list | tuple):
        return "(" + ", ".join(_e(fmt(x, 6)) for x in v) + ")"
    if isinstance(v, dict):
        return ", ".join(f"{_e(k)} = {_value(x)}" for k, x in v.items()) or "–"
    if isinstance(v, str):
        return _e(v)
    return _e(fmt(v, 6))


def _seconds(s) -> str:
    if s is None or not isinstance(s, int | float) or not math.isfinite(s):
        return "–"
    if s >= 3600:
        return f"{s / 3600:.3g} h"
    if s >= 60:
        return f"{s / 60:.3g} min"
    if s < 0.001:
        return "< 1 ms"
    if s < 0.1:
        return f"{s * 1e3:.3g} ms"
    return f"{s:.3g} s"


# ----------------------------------------------------------------------------------------------
# Sections
# ----------------------------------------------------------------------------------------------
def _unit_of(dimension: str, unit: str) -> str:
    return f" {unit}" if dimension == "length" else "°" if dimension == "angle" else ""


def _settings(run: RunData, unit: str, space_names) -> str:
    st = run.study
    units = run.units
    cls = type(st.mechanism)
    mech = st.mechanism.to_table()
    keys = {k.name: k for k in cls.table_keys}
    varied = {cls.variable(n).key for n in space_names}
    rows = []
    for k, v in mech.items():
        u = _unit_of(keys[k].dimension, unit) if k in keys else ""
        note = ' <span class="note">(varied by the design space)</span>' if k in varied else ""
        name = keys[k].label if k in keys else k
        rows.append((_e(name), _value(v) + (_e(u) if not isinstance(v, str) else "") + note))
    ws = st.workspace.to_table()
    wrows = [
        ("handle step, sweep", f"{_e(fmt(ws['h_step'], 6))} {_e(unit)}"),
        ("handle step, final", f"{_e(fmt(ws['final_h_step'], 6))} {_e(unit)}"),
        ("orientation range φ", f"{_e(fmt(ws['phi_min']))}° to {_e(fmt(ws['phi_max']))}°"
                                f" in steps of {_e(fmt(ws['phi_step']))}°"),
        ("ill-conditioning threshold T",
         f"|det J| ≥ {_e(fmt(ws['threshold']))} {_e(units.det_j)}"),
    ]
    design = st.design.to_table()
    space = design.get("space", cls.default_space)
    drows = [("space", _e(space)), ("designs", _e(fmt_int(run.counts.designs)))]
    named = cls.named_space(space)
    search = run.summary.search
    if search:  # a search replaces the named space's grid by its bounds
        named = None
        drows = [("strategy", _search_name(search)),
                 ("designs evaluated", _e(fmt_int(search.evaluations))),
                 ("population, seed", f"{fmt_int(search.population)}, {_e(search.seed)}"),
                 *((f"bounds of {_e(k)}", f"[{_e(fmt(lo))}, {_e(fmt(hi))}]")
                   for k, (lo, hi) in search.bounds.items())]
    for k, v in design.get("constraints", {}).items():
        drows.append((f"constraint {_e(k)}", f"{_e(fmt(v))} {_e(unit)}"))
    for o in named.options if named is not None else ():
        drows.append((_e(o.doc), f"{_e(fmt(design.get(o.name, o.default)))}"
                                 f"{_e(_unit_of(o.dimension, unit))}"))
    for k, v in design.get("vary", {}).items():
        drows.append((f"vary {_e(k)}", _value(v)))
    sel = run.selection  # the full table: every default filled in
    srows = [
        ("candidates", _e(sel["candidates"])),
        ("thresholds", _e(describe_thresholds(sel, units) or "none")
         + "".join(f' <span class="note">({_e(n)}: removes no candidate)</span>'
                   for n in run.summary.idle_thresholds)),
        ("objectives", _e(", ".join(f"{n} ({'max' if d == 'max' else 'min'})"
                                    for n, d in run.objectives))),
        ("reduction", _e(sel["method"])),
    ]
    method = sel["method"]
    if method == "smart":
        srows += [("Δt", _value(sel["delta_t"])), ("Δr", _value(sel["delta_r"]))]
    elif method == "epsilon_box":
        srows += [("ε", _value(sel["eps"]))]
    else:
        srows += [("k", _value(sel["k"]))]
    srows += [("normalized objectives", _value(sel["normalize"])),
              ("weights", _value(sel["weights"] or "all 1"))]
    warnings = "".join(f"<p>{_e(w)}</p>" for w in run.warnings)
    if warnings:
        warnings = (f'<div class="callout empty" id="warnings"><h3>Warning</h3>{warnings}'
                    "<p>Such a threshold does nothing: check its value and its unit.</p></div>")
    return (f'<section id="settings"><h2>1. Study settings</h2>'
            f'<p class="note">Study <b>{_e(st.name)}</b>; lengths in {_e(unit)}, angles in'
            " degrees. The method is the thesis's (docs/method.md §2).</p>" + warnings +
            '<div class="grid2">'
            + _kv(rows, caption=f"Mechanism ({_e(mech.get('type', ''))})")
            + "<div>" + _kv(wrows, caption="Workspace maps") + _kv(drows, caption="Design space")
            + "</div>" + _kv(srows, caption="Selection") + "</div></section>")


def _cf(ref: ReferenceSummary | None, key: str) -> str:
    """A pointer to where the reference tabulates ``key``, or "" without a reference."""
    where = ref.tables.get(key) if ref else None
    return f" (cf. the {_e(ref.kind or 'reference')}'s {_e(where)})" if where else ""


def _counts(run: RunData, figs: dict, reason: str | None) -> str:
    c = run.counts
    t = run.summary.timings
    ref = reference_of(run)
    rc = ref.counts if ref else None
    boxes = []
    for i, (key, label) in enumerate(STAGES):
        n = int(getattr(c, key))
        cls = "stage zero" if n == 0 else "stage"
        theirs = (f"<i>{_e(ref.kind or ref.name)}: {fmt_int(getattr(rc, key))}</i>"
                  if ref else "")
        boxes.append(f'<div class="{cls}"><b>{fmt_int(n)}</b><span>{_e(label)}</span>'
                     f"{theirs}</div>")
        if i < len(STAGES) - 1:
            boxes.append('<div class="arrow">→</div>')
    heads = ["stage", "this run", *([_e(ref.label)] if ref else [])]
    num, hcls = ((1, 2), {2: "thesis"}) if ref else ((1,), {})
    rows = [(_e(label), fmt_int(getattr(c, key)), *([fmt_int(getattr(rc, key))] if ref else []))
            for key, label in STAGES]
    counts_table = _table(heads, rows, num=num, header_cls=hcls)
    ref_total = [f"<b>{_seconds(ref.total_s)}</b>"] if ref else []
    blank = [""] if ref else []
    trows = [
        ("sweep (map and characterize every design)", _seconds(t.sweep_s), *blank),
        ("selection (thresholds, Pareto, reduction)", _seconds(t.selection_s), *blank),
        ("final re-mapping of the kept designs", _seconds(t.final_s), *blank),
        *([("second sweep (--convergence)", _seconds(t.convergence_s), *blank)]
          if t.convergence_s is not None else []),
        ("total", f"<b>{_seconds(t.total_s)}</b>", *ref_total),
        ("compilation / cache load (before the clock)", _seconds(t.compile_s), *blank),
    ]
    time_table = _table(heads, trows, num=num, header_cls=hcls)
    steps = _table(
        ["handle step", *heads[1:]],
        [("sweep", _e(fmt(run.summary.sweep_step, 4)),
          *([_e(fmt(ref.sweep_step, 4))] if ref else [])),
         ("final", _e(fmt(run.summary.final_step, 4)),
          *([_e(fmt(ref.final_step, 4))] if ref else []))],
        num=num, header_cls=hcls)
    speed = ""
    total = t.total_s
    if ref and isinstance(total, int | float) and total > 0:
        speed = (f"<p class=\"note\">The whole study took {_seconds(total)} here;"
                 f" {_e(ref.label)} reports {_seconds(ref.total_s)}"
                 f" ({_e(ref.machine)}), about {ref.total_s / total:,.0f}"
                 " times longer, on other hardware.</p>")
    empty = (f'<div class="callout empty" id="empty-reason"><h3>No design to show</h3>'
             f"<p>{_e(reason)}</p></div>") if reason else ""
    caption = ("Candidates left at each stage, this run beside the reference's published counts"
               " (log scale)." if ref else "Candidates left at each stage (log scale).")
    fig = figs["counts"].img(caption, cls="narrow") if "counts" in figs else ""
    if ref:
        notes = "".join(f"<li>{_e(n)}</li>" for n in ref.notes)
        differs = ref.study_differs_in
        if differs:
            same = (f' <b id="reference-differs">This study differs from the {_e(ref.preset)}'
                    " preset, the reference's own study, in "
                    + ", ".join(f"<code>{_e(k)}</code>" for k in differs)
                    + ": its counts are not the reference's study's.</b>")
        elif differs is not None:
            same = f" This study is the reference's own study (preset {_e(ref.preset)})."
        else:
            same = ""
        about = (f'<p class="note" id="reference-note">The study declares <b>{_e(ref.name)}'
                 f"</b> as its reference: the {_e(ref.label)} column is what"
                 f" {_e(ref.citation)} reports for its own run (docs/method.md §2.6).{same}"
                 f'</p><ul class="note">{notes}</ul>')
    else:
        about = ('<p class="note" id="reference-note">The study declares no reference'
                 " (a study file's <code>reference</code> key, e.g. the harris2010 preset's),"
                 " so its counts are compared with no published study's.</p>")
    return (f'<section id="counts"><h2>2. Counts at each stage</h2>'
            f'<div class="funnel">{"".join(boxes)}</div>{empty}'
            f'<div class="grid2"><div><h3>Counts{_cf(ref, "counts")}</h3>'
            f"{counts_table}<h3>Handle grid steps</h3>{steps}</div>"
            f"<div><h3>Timings</h3>{time_table}{speed}</div></div>"
            f"{about}{fig}{_search(run, figs)}</section>")


def _search_name(search: SearchSummary) -> str:
    """The search's algorithm, named (summary.json's ``search.strategy``)."""
    return f"{strategy_name(search.strategy)} (pymoo)"


def _search(run: RunData, figs: dict) -> str:
    """A search's paragraph and its convergence plot (design.strategy = "nsga2" or "nsga3")."""
    s = run.summary.search
    if not s:
        return ""
    text = (f'<h3 id="search">The search</h3><p>{_search_name(s)} evaluated'
            f" {fmt_int(s.evaluations)} designs in {fmt_int(s.generations)} generations of"
            f" {fmt_int(s.population)} (seed {_e(s.seed)}) over "
            + ", ".join(f"<code>{_e(k)}</code> in [{_e(fmt(lo))}, {_e(fmt(hi))}]"
                        for k, (lo, hi) in s.bounds.items())
            + "; constraints: " + _e(", ".join(s.constraint_names)) + ".")
    b = s.baseline
    if b and s.hypervolume:
        reach = b.evaluations_to_reach
        text += (f" Its front's hypervolume ends at {b.ratio[-1]:.3f} times the grid"
                 f" baseline's ({_e(b.run)})"
                 + (f", which it passed after {fmt_int(reach)} evaluations." if reach else
                    ", which it did not reach."))
    text += "</p>"
    if "search" in figs:
        text += figs["search"].img("Hypervolume of the search's front after each generation"
                                   " (objectives normalized by the reference set, reference"
                                   " point (1, …, 1)).", cls="narrow")
    return text


def _pareto(run: RunData, figs: dict, unit: str) -> str:
    if "pareto" not in figs:
        body = '<p class="note">Figures were not drawn (written with figures off).</p>'
    else:
        cf = _cf(reference_of(run), "pareto_plots")
        body = figs["pareto"].img(
            f"Each objective against area at the sweep step{cf}:"
            " every candidate workspace (grey), the Pareto-optimal set (blue circles) and the"
            " reduced set (vermillion diamonds, labelled with their rank). The Pareto set is"
            f" non-dominated in all {len(run.objectives)} objectives at once, so in a"
            " two-objective view some of its points look dominated.")
    return f'<section id="pareto"><h2>3. Pareto plots</h2>{body}</section>'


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


def _designs(run: RunData, figs: dict, unit: str, reason: str | None) -> str:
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
             " (a) its workspace in the plane with its manipulability |det J| as a heat map"
             " (the best point marked +, the design's other workspaces outlined in grey) and"
             f" (b) as a surface{cf44}; (c) the device — its base joints,"
             " links and handle — at the centre of the workspace's largest inscribed"
             f" disc, mid orientation range{cf48}."
             + (" With the force layer, a second figure: the isotropic force over the workspace"
                " and the force polygon at its location of largest |det J|."
                if "force" in run.layers else "") + "</p>"
             f'<div class="chips">{chips}</div>')
    cards = []
    for i in range(run.n_smart):
        rank, did = int(s["rank"][i]), int(s["design_id"][i])
        key = f"design-{rank}"
        if key in figs:
            body = figs[key].img(f"Design {did} (rank {rank}): workspace, manipulability map and"
                                 " surface, device drawing.")
            force = figs.get(f"force-{rank}")
            if force is not None:
                body += force.img(f"Design {did} (rank {rank}): (a) the isotropic force — the"
                                  " largest force available in every direction — over the"
                                  " workspace, N, its minimum over the φ range; (b) the force"
                                  " polygon (the handle forces the actuators render within their"
                                  " limits) at " + _e(FORCE_POINT) + ", with the inscribed"
                                  " isotropic-force circle dashed.")
        elif not np.isfinite(s["final_area"][i]):
            body = ('<p class="callout empty">Its workspace vanished at the final step: no map'
                    " to draw; it is ranked last.</p>")
        else:
            body = '<p class="note">Figures were not drawn (written with figures off).</p>'
        cards.append(f'<div class="card" id="design-{rank}"><h3><span class="rank">#{rank}</span>'
                     f"design {did}</h3>{_design_facts(s, i, run.units, cls, _layer_names(run))}"
                     f"{body}</div>")
    return head + intro + "".join(cards) + "</section>"


def _bar(value, best=1.0) -> str:
    if not np.isfinite(value):
        return "–"
    w = max(0.0, min(1.0, float(value) / best)) * 100
    return (f'<div class="bar"><div style="width:{w:.1f}%"></div>'
            f"<span>{float(value):.3f}</span></div>")


def _variable_groups(cls, space_names) -> list:
    """The key groups of the mechanism, then each varied variable outside them."""
    groups = list(cls.key_groups)
    shown = {n for g in groups for n in g.names}
    for n in space_names:
        if n not in shown:
            v = cls.variable(n)
            groups.append(VariableGroup(v.symbol, (n,), v.doc))
    return groups


def _characteristics(run: RunData, figs: dict, unit: str, space_names=()) -> str:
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
    ratios = _table(["rank", "design", *ratio_head, "score", "rank"], ratio_rows,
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


def _fixed_phi(run: RunData, figs: dict, unit: str, phi_deg: float | None) -> str:
    head = '<section id="fixed-phi-map"><h2>6. Fixed-φ map of the top design</h2>'
    if "fixed-phi" not in figs:
        why = ("no design was kept" if not len(run.usable_smart())
               else "figures were not drawn (written with figures off)")
        return head + f'<p class="note">No map: {_e(why)}.</p></section>'
    return head + figs["fixed-phi"].img(
        f"det J of the top-ranked design at φ = {phi_deg:.4g}° (mid orientation range) over"
        " the handle grid at the final step (cf. the thesis's Figures 2-5 and 2-7): contours of"
        " det J, the singular curve det J = 0 (bold) and the unreachable region (grey).",
        cls="narrow") + "</section>"


def _pct(v) -> str:
    v = float(v)
    return f"{v:+.1%}" if np.isfinite(v) else "–"


def _convergence(run: RunData) -> str:
    head = '<section id="convergence"><h2>7. Grid convergence</h2>'
    conv = run.summary.convergence
    if not conv:
        return (head + '<p class="note">This run\'s summary.json holds no convergence figures'
                " (it was written by an older samm).</p></section>")
    sweep, final = fmt(conv.sweep_step, 4), fmt(conv.final_step, 4)
    n = conv.kept
    second = conv.second_sweep
    same_step = conv.sweep_step == conv.final_step
    parts = [head]
    if not n:
        parts.append('<p class="note">No kept design: nothing to compare.</p>')
    elif same_step:
        where = ("below" if second else "beside a sweep at another step (<code>samm optimize"
                 " --convergence STEP</code>)")
        parts.append(
            f'<p id="convergence-figure">The sweep ran at the final step ({_e(final)}): the kept'
            " designs were chosen on the values that rank them, so nothing moved between the"
            f" steps; all {n} are Pareto-optimal among the kept. How the choice depends on the"
            f" step shows only {where}.</p>")
    else:
        parts.append(
            f'<p id="convergence-figure">The designs were chosen at the sweep step {_e(sweep)}'
            f" and ranked re-mapped at the final step {_e(final)}. At the final step"
            f" <b>{conv.still_pareto} of {n}</b> kept designs are still Pareto-optimal among"
            f" the kept designs: stability <b>{conv.stability:.2f}</b>"
            + (f"; {conv.vanished} vanished" if conv.vanished else "")
            + (f"; {conv.failing_thresholds} no longer pass the thresholds"
               if conv.failing_thresholds else "")
            + ". A design that is dominated there would not have been kept had the sweep run"
            " at the final step.</p>")
    if n and not same_step:
        objectives = list(conv.abs_relative_change)
        ids = {int(d): int(r) for d, r in zip(run.smart.get("design_id", []),
                                              run.smart.get("rank", []), strict=True)}
        rows = []
        for d in conv.designs:
            if d.vanished_at_final:
                status = "no: its workspace vanished"
            elif d.pareto_at_final:
                status = "yes"
            else:
                status = "no: dominated by design " + ", ".join(_e(b) for b in d.dominated_by)
            rows.append([_e(ids.get(d.design_id, "–")), _e(d.design_id), _e(d.workspace),
                         status, "yes" if d.passes_thresholds_at_final else "no",
                         *(_pct(np.nan if d.change[o] is None else d.change[o])
                           for o in objectives)])
        cls = lambda k: "" if conv.designs[k].pareto_at_final else "unstable"  # noqa: E731
        parts.append(_table(
            ["rank", "design", "workspace", "Pareto-optimal among the kept at the final step",
             "passes the thresholds there", *(f"Δ {_e(o)}" for o in objectives)],
            rows, num=(0, 1, 2, *range(5, 5 + len(objectives))), cls="wide", row_cls=cls))
        moves = ", ".join(f"{_e(o)} {c.median:.1%} (max {c.max:.1%})"
                          for o, c in conv.abs_relative_change.items()
                          if c.median is not None)
        parts.append(
            '<p class="note">Δ: the relative change of each objective from the sweep step to'
            " the final step (final − sweep)/|sweep|; counts of points are compared as"
            f" physical quantities (λ·s², ρ·s). Median |Δ| over the kept designs: {moves}.</p>")
    if second:
        c = second.counts
        only_a = ", ".join(_e(d) for d in second.kept_only_first) or "none"
        only_b = ", ".join(_e(d) for d in second.kept_only_second) or "none"
        both = ", ".join(_e(d) for d in second.kept_both) or "none"
        parts.append(
            f'<h3 id="second-sweep">A second sweep at step {_e(fmt(second.step, 4))}</h3>'
            f"<p>The same study swept at {_e(fmt(second.step, 4))} (its run directory:"
            f" <code>{_e(second.run)}/</code>): {fmt_int(c.workspaces)} candidate"
            f" workspaces → {fmt_int(c.post_threshold)} after the thresholds →"
            f" {fmt_int(c.pareto)} Pareto-optimal → {fmt_int(c.smart)} kept. Overlap with"
            " this run (Jaccard index of design ids, 1 = the same designs): kept sets"
            f" <b>{second.kept_jaccard:.2f}</b>, Pareto sets"
            f" <b>{second.pareto_jaccard:.2f}</b>.</p>"
            + _table(["", "designs"], [("kept by both", both), ("kept only here", only_a),
                                       ("kept only by the second sweep", only_b)]))
    return "".join(parts) + "</section>"


def _uniqueness_section(run: RunData) -> str:
    """Whether each kept design's final workspace is a uniqueness domain (docs/method.md §3.1);
    the designs whose workspace is not are flagged."""
    head = '<section id="uniqueness"><h2>Uniqueness domains</h2>'
    u = np.asarray(run.smart.get("final_uniqueness", []), dtype=np.float64)
    ids = list(run.smart.get("design_id", []))
    ranks = list(run.smart.get("rank", []))
    if u.size == 0 or not np.isfinite(u).any():
        return (head + '<p class="note">Not checked: no kept design, or the mechanism has no'
                " forward kinematics (or the run predates the check).</p></section>")
    bad = [i for i in range(u.size) if np.isfinite(u[i]) and u[i] < 1.0]
    text = ("<p>A workspace is a <i>uniqueness domain</i> when no two of its usable poses"
            " share their actuator values: a haptic loop that tracks the pose from its sensors"
            " cannot then mistake one assembly mode for another inside it. For each kept"
            " design's final workspace, the fraction of its checked poses whose actuator values"
            " have no other assembly mode in the same workspace (1: a uniqueness domain).</p>")
    if bad:
        flags = ", ".join(f"{_e(ids[i])} (rank {_e(ranks[i])})" for i in bad)
        text += (f'<p class="callout empty" id="not-unique"><b>Not a uniqueness domain:</b>'
                 f" design {flags}: some leg lengths there reach two poses of the same"
                 " workspace (a tracker can jump between them).</p>")
    else:
        text += '<p id="all-unique">Every kept design\'s workspace is a uniqueness domain.</p>'
    rows = [[_e(ranks[i]), _e(ids[i]),
             "–" if not np.isfinite(u[i]) else f"{u[i]:.4f}",
             "–" if not np.isfinite(u[i]) else ("yes" if u[i] >= 1.0 else "<b>no</b>")]
            for i in range(u.size)]
    return (head + text + _table(["rank", "design", "uniqueness", "uniqueness domain"], rows,
                                 num=(0, 1, 2)) + "</section>")


def _top_callout(run: RunData, unit: str) -> str:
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


def render(run: RunData, figs: dict, *, space_names=(), phi_deg: float | None = None,
           version: str = "") -> str:
    """The report page as a string; lengths in the run's unit."""
    unit = run.unit
    reason = empty_reason(run)
    st = run.study
    toc = "".join(f'<li><a href="#{sid}">{_e(title)}</a></li>' for sid, title in SECTIONS)
    now = datetime.now().strftime("%Y-%m-%d %H:%M")
    c = run.counts
    subtitle = (f"{fmt_int(c.designs)} designs → {fmt_int(c.workspaces)}"
                f" candidate workspaces → {fmt_int(c.smart)} kept")
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{_e(st.name)} — samm study report</title>",
        f"<style>{_CSS}</style></head><body>",
        f'<header class="top"><div class="wrap"><h1>{_e(st.name)}</h1>',
        f"<p>{_e(st.description)}</p>" if st.description else "",
        f"<p>{_e(subtitle)}</p>",
        f'<p class="meta">samm {_e(version)} study report · run directory'
        f" <code>{_e(run.path.name)}</code> · written {_e(now)}</p></div></header>",
        "<main>",
        f'<nav class="toc" aria-label="Contents"><ol>{toc}</ol></nav>',
        _top_callout(run, unit),
        _settings(run, unit, space_names),
        _counts(run, figs, reason),
        _pareto(run, figs, unit),
        _designs(run, figs, unit, reason),
        _characteristics(run, figs, unit, space_names),
        _fixed_phi(run, figs, unit, phi_deg),
        _convergence(run),
        _uniqueness_section(run),
        "</main>",
        "<footer>Method: W. K. Harris, <i>Optimal Design of a Planar 3-RPR Haptic Interface"
        " Based on Manipulability</i>, MSc thesis, Brigham Young University, 2010; smart"
        " Pareto filter after Mattson, Mullur &amp; Messac, Engineering Optimization 36(6),"
        " 2004. Table and figure numbers refer to the thesis. This page needs no network and"
        " no script.</footer>",
        "</body></html>",
    ]
    return "\n".join(p for p in parts if p)
