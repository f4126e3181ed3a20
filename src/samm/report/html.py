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

from ..mechanisms.base import VariableGroup
from ._data import STAGES, THESIS, RunData, describe_thresholds, empty_reason
from ._format import fmt, fmt_int

__all__ = ["SECTIONS", "FigureFile", "render"]

SECTIONS = (
    ("settings", "Study settings"),
    ("counts", "Counts at each stage"),
    ("pareto", "Pareto plots"),
    ("designs", "The kept designs"),
    ("characteristics", "Characteristics and ranks"),
    ("fixed-phi-map", "Fixed-φ map of the top design"),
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
        links = (f'<a href="figures/{escape(self.svg_name)}">SVG</a> · '
                 f'<a href="figures/{escape(self.png_name)}">PNG</a>')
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
@media print { header.top { background: none; color: var(--ink); } nav.toc { display: none; }
  .card, figure { break-inside: avoid; } }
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
        ("ill-conditioning threshold T", f"|det J| ≥ {_e(fmt(ws['threshold']))} {_e(unit)}"),
    ]
    design = dict(st.design)
    space = design.get("space", cls.default_space)
    drows = [("space", _e(space)), ("designs", _e(fmt_int(run.counts.get("designs", 0))))]
    named = cls.named_space(space)
    for o in named.options if named is not None else ():
        drows.append((_e(o.doc), f"{_e(fmt(design.get(o.name, o.default)))}"
                                 f"{_e(_unit_of(o.dimension, unit))}"))
    for k, v in design.get("vary", {}).items():
        drows.append((f"vary {_e(k)}", _value(v)))
    sel = run.selection
    srows = [
        ("candidates", _e(sel.get("candidates", "all"))),
        ("thresholds", _e(describe_thresholds(sel, unit) or "none")),
        ("objectives", _e(", ".join(f"{n} ({'max' if d == 'max' else 'min'})"
                                    for n, d in run.objectives))),
        ("reduction", _e(sel.get("method", "smart"))),
    ]
    method = sel.get("method", "smart")
    if method == "smart":
        srows += [("Δt", _value(sel.get("delta_t"))), ("Δr", _value(sel.get("delta_r")))]
    elif method == "epsilon_box":
        srows += [("ε", _value(sel.get("eps")))]
    else:
        srows += [("k", _value(sel.get("k")))]
    srows += [("normalized objectives", _value(sel.get("normalize", True))),
              ("weights", _value(sel.get("weights") or "all 1"))]
    return (f'<section id="settings"><h2>1. Study settings</h2>'
            f'<p class="note">Study <b>{_e(st.name)}</b>; lengths in {_e(unit)}, angles in'
            " degrees. The method is the thesis's (docs/method.md §2).</p>"
            '<div class="grid2">'
            + _kv(rows, caption=f"Mechanism ({_e(mech.get('type', ''))})")
            + "<div>" + _kv(wrows, caption="Workspace maps") + _kv(drows, caption="Design space")
            + "</div>" + _kv(srows, caption="Selection") + "</div></section>")


def _counts(run: RunData, figs: dict, reason: str | None) -> str:
    c = run.counts
    t = run.summary.get("timings", {})
    boxes = []
    for i, (key, label) in enumerate(STAGES):
        n = int(c.get(key, 0))
        cls = "stage zero" if n == 0 else "stage"
        boxes.append(f'<div class="{cls}"><b>{fmt_int(n)}</b><span>{_e(label)}</span>'
                     f"<i>thesis: {fmt_int(THESIS[key])}</i></div>")
        if i < len(STAGES) - 1:
            boxes.append('<div class="arrow">→</div>')
    rows = [(_e(label), fmt_int(c.get(key, 0)), fmt_int(THESIS[key])) for key, label in STAGES]
    counts_table = _table(["stage", "this run", "thesis (Harris 2010)"], rows, num=(1, 2),
                          header_cls={2: "thesis"})
    trows = [
        ("sweep (map and characterize every design)", _seconds(t.get("sweep_s")), ""),
        ("selection (thresholds, Pareto, reduction)", _seconds(t.get("selection_s")), ""),
        ("final re-mapping of the kept designs", _seconds(t.get("final_s")), ""),
        ("total", f"<b>{_seconds(t.get('total_s'))}</b>",
         f"<b>{_seconds(THESIS['total_s'])}</b>"),
        ("compilation / cache load (before the clock)", _seconds(t.get("compile_s")), ""),
    ]
    time_table = _table(["stage", "this run", "thesis (Harris 2010)"], trows, num=(1, 2),
                        header_cls={2: "thesis"})
    steps = _table(
        ["handle step", "this run", "thesis (Harris 2010)"],
        [("sweep", _e(fmt(run.summary.get("sweep_step"), 4)), _e(THESIS["sweep_step"])),
         ("final", _e(fmt(run.summary.get("final_step"), 4)), _e(fmt(THESIS["final_step"])))],
        num=(1, 2), header_cls={2: "thesis"})
    speed = ""
    total = t.get("total_s")
    if isinstance(total, int | float) and total > 0:
        speed = (f"<p class=\"note\">The whole study took {_seconds(total)} here; the thesis"
                 f" reports 8 h ({_e(THESIS['machine'])}), about {THESIS['total_s'] / total:,.0f}"
                 " times longer, on other hardware.</p>")
    empty = (f'<div class="callout empty" id="empty-reason"><h3>No design to show</h3>'
             f"<p>{_e(reason)}</p></div>") if reason else ""
    fig = figs["counts"].img("Candidates left at each stage, this run beside the thesis's"
                             " published counts (log scale).", cls="narrow") \
        if "counts" in figs else ""
    return (f'<section id="counts"><h2>2. Counts at each stage</h2>'
            f'<div class="funnel">{"".join(boxes)}</div>{empty}'
            '<div class="grid2"><div><h3>Counts (cf. the thesis\'s Table 4-3)</h3>'
            f"{counts_table}<h3>Handle grid steps</h3>{steps}</div>"
            f"<div><h3>Timings</h3>{time_table}{speed}</div></div>"
            '<p class="note">The thesis\'s column is what Harris (2010) reports for its own run'
            " (docs/method.md §2.6). Its sweep step is ambiguous, so its counts are orders of"
            " magnitude to compare with, not targets.</p>"
            f"{fig}</section>")


def _pareto(run: RunData, figs: dict, unit: str) -> str:
    if "pareto" not in figs:
        body = '<p class="note">Figures were not drawn (written with figures off).</p>'
    else:
        body = figs["pareto"].img(
            "Each objective against area at the sweep step (cf. the thesis's Figure 4-1):"
            " every candidate workspace (grey), the Pareto-optimal set (blue circles) and the"
            " reduced set (vermillion diamonds, labelled with their rank). The Pareto set is"
            f" non-dominated in all {len(run.objectives)} objectives at once, so in a"
            " two-objective view some of its points look dominated.")
    return f'<section id="pareto"><h2>3. Pareto plots</h2>{body}</section>'


def _design_facts(s: dict, i: int, unit: str, cls) -> str:
    def g(name):
        return s[name][i]

    row = {n: g(n) for n in cls.key_variables()}
    facts = [
        ("score", f"{float(g('score')):.3f}" if np.isfinite(g("score")) else "–"),
        *((grp.symbol, grp.format(row, fmt)) for grp in cls.key_groups),
        ("area", f"{fmt(g('final_area'))} {unit}² ({fmt_int(g('final_area_points'))} pts)"),
        ("compactness", fmt(g("final_compactness"))),
        ("mean |det J|", f"{fmt(g('final_mean'))} {unit}"),
        ("std", f"{fmt(g('final_std'))} {unit}"),
        ("inscribed radius", f"{fmt(g('final_inscribed_radius'))} {unit}"),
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
    intro = ("<p>Each kept design re-mapped at the final handle step"
             f" ({_e(fmt(run.summary.get('final_step'), 4))} {_e(unit)}), best rank first:"
             " (a) its workspace in the plane with its manipulability |det J| as a heat map"
             " (the best point marked +, the design's other workspaces outlined in grey) and"
             " (b) as a surface (cf. the thesis's Table 4-4); (c) the device — its base joints,"
             " links and handle — at the centre of the workspace's largest inscribed"
             " disc, mid orientation range (cf. Table 4-8).</p>"
             f'<div class="chips">{chips}</div>')
    cards = []
    for i in range(run.n_smart):
        rank, did = int(s["rank"][i]), int(s["design_id"][i])
        key = f"design-{rank}"
        if key in figs:
            body = figs[key].img(f"Design {did} (rank {rank}): workspace, manipulability map and"
                                 " surface, device drawing.")
        elif not np.isfinite(s["final_area"][i]):
            body = ('<p class="callout empty">Its workspace vanished at the final step: no map'
                    " to draw; it is ranked last.</p>")
        else:
            body = '<p class="note">Figures were not drawn (written with figures off).</p>'
        cards.append(f'<div class="card" id="design-{rank}"><h3><span class="rank">#{rank}</span>'
                     f"design {did}</h3>{_design_facts(s, i, unit, cls)}{body}</div>")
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
    chars = ["area_points", "area", "perimeter_points", "compactness", "mean", "std", "median",
             "inscribed_radius"]
    titles = ["area λ (pts)", f"area ({u}²)", "perimeter ρ (pts)", "compactness ζ",
              f"mean |det J| ({u})", f"std ({u})", f"median ({u})", f"inscribed radius ({u})"]

    formats = {"area_points": "{:,.0f}", "area": "{:,.2f}", "perimeter_points": "{:,.0f}",
               "compactness": "{:.2f}", "mean": "{:.3f}", "std": "{:.4f}", "median": "{:.3f}",
               "inscribed_radius": "{:.2f}"}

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
    return (head + "<h3>Design variables (cf. the thesis's Table 4-9)</h3>"
            f'<p class="note">The variables that name each design ({_e(dims_note)}).</p>'
            f"{variables}"
            "<h3>At the final step (cf. Table 4-6)</h3>"
            f'<p class="note">Re-mapped at the final handle step'
            f" {_e(fmt(run.summary.get('final_step'), 4))} {u}: these values rank the designs."
            f"</p>{char_table('final_')}"
            "<h3>At the sweep step (cf. Table 4-5)</h3>"
            f'<p class="note">As found by the sweep, at handle step'
            f" {_e(fmt(run.summary.get('sweep_step'), 4))} {u}: these values chose the designs."
            f"</p>{char_table('')}"
            "<h3>Ratio to the best, trade-off score and rank (cf. Table 4-7)</h3>"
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
            f" {_e(fmt(s['final_area'][i]))} {_e(unit)}², compactness"
            f" {_e(fmt(s['final_compactness'][i]))}, mean |det J| {_e(fmt(s['final_mean'][i]))}"
            f" {_e(unit)}. <a href=\"#design-{int(s['rank'][i])}\">See it drawn</a>.</p></div>")


def render(run: RunData, figs: dict, *, unit: str = "in", space_names=(),
           phi_deg: float | None = None, version: str = "") -> str:
    """The report page as a string."""
    reason = empty_reason(run, unit)
    st = run.study
    toc = "".join(f'<li><a href="#{sid}">{_e(title)}</a></li>' for sid, title in SECTIONS)
    now = datetime.now().strftime("%Y-%m-%d %H:%M")
    c = run.counts
    subtitle = (f"{fmt_int(c.get('designs', 0))} designs → {fmt_int(c.get('workspaces', 0))}"
                f" candidate workspaces → {fmt_int(c.get('smart', 0))} kept")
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
        "</main>",
        "<footer>Method: W. K. Harris, <i>Optimal Design of a Planar 3-RPR Haptic Interface"
        " Based on Manipulability</i>, MSc thesis, Brigham Young University, 2010; smart"
        " Pareto filter after Mattson, Mullur &amp; Messac, Engineering Optimization 36(6),"
        " 2004. Table and figure numbers refer to the thesis. This page needs no network and"
        " no script.</footer>",
        "</body></html>",
    ]
    return "\n".join(p for p in parts if p)
