"""The report page's shell: its style sheet, its figures, and the small HTML builders.

The page is one self-contained HTML file (no script, no network, no external file): the style
sheet (:data:`CSS`, screen and print) is inline, and each figure (:class:`FigureFile`) is
embedded as a base64 PNG data URI that links its vector version in ``figures/`` (relative).
The builders (:func:`table`, :func:`kv`, :func:`value`, ...) make the HTML the sections
(:mod:`.sections`, :mod:`.designs`, :mod:`.stability`) are written with; every string that
comes from the study is escaped (:func:`esc`, :func:`html.escape`).
"""

from __future__ import annotations

import base64
import math
from dataclasses import dataclass
from html import escape

import numpy as np

from ..io.layout import FIGURES
from ..io.summary import ReferenceSummary
from ._format import fmt

__all__ = ["CSS", "FigureFile", "bar", "cf", "class_attr", "esc", "kv", "pct", "seconds",
           "table", "unit_of", "value"]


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


CSS = """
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
.kv th { font-weight: 500; color: var(--muted); background: none; min-width: 8em;
  border-bottom: 1px solid var(--line); }
.kv td { min-width: 6em; }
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
"""The page's style sheet (screen and print), inlined in its ``<style>``."""


# ----------------------------------------------------------------------------------------------
# Small builders
# ----------------------------------------------------------------------------------------------
def esc(value) -> str:
    """``value`` as text, HTML-escaped."""
    return escape(str(value))


def class_attr(*names: str) -> str:
    """`` class="..."`` of the non-empty ``names``, or "" for none."""
    joined = " ".join(n for n in names if n)
    return f' class="{joined}"' if joined else ""


def table(headers, rows, *, num=(), cls: str = "", row_cls=None, header_cls=None) -> str:
    """An HTML table; cells are HTML already (escape before); ``num`` marks numeric columns.

    A table of class ``wide`` scrolls sideways in a narrow window.
    """
    num = set(num)
    header_cls = header_cls or {}

    def cell_cls(i):
        return class_attr("num" if i in num else "", header_cls.get(i, ""))

    head = "".join(f"<th{cell_cls(i)}>{h}</th>" for i, h in enumerate(headers))
    body = []
    for k, row in enumerate(rows):
        cells = "".join(f"<td{cell_cls(i)}>{c}</td>" for i, c in enumerate(row))
        body.append(f"<tr{class_attr(row_cls(k) if row_cls else '')}>{cells}</tr>")
    table = (f"<table{class_attr(cls)}><thead><tr>{head}</tr></thead>"
             f"<tbody>{''.join(body)}</tbody></table>")
    return f'<div class="scroll">{table}</div>' if "wide" in cls.split() else table


def kv(pairs, *, caption: str = "") -> str:
    """A two-column table of ``(key, value)`` pairs (HTML already), under an ``<h3>`` caption."""
    rows = "".join(f"<tr><th>{k}</th><td>{v}</td></tr>" for k, v in pairs)
    cap = f"<h3>{caption}</h3>" if caption else ""
    return f'<div>{cap}<table class="kv"><tbody>{rows}</tbody></table></div>'


def value(v) -> str:
    """A setting's value, escaped: a list as ``(a, b)``, a table as ``k = v, ...``."""
    if isinstance(v, list | tuple):
        return "(" + ", ".join(esc(fmt(x, 6)) for x in v) + ")"
    if isinstance(v, dict):
        return ", ".join(f"{esc(k)} = {value(x)}" for k, x in v.items()) or "–"
    if isinstance(v, str):
        return esc(v)
    return esc(fmt(v, 6))


def seconds(s) -> str:
    """A duration in s, ms, min or h, to 3 digits ("–" for none)."""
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


def unit_of(dimension: str, unit: str) -> str:
    """The suffix of a value of ``dimension``: `` unit`` for a length, ``°`` for an angle."""
    return f" {unit}" if dimension == "length" else "°" if dimension == "angle" else ""


def cf(ref: ReferenceSummary | None, key: str) -> str:
    """A pointer to where the reference tabulates ``key``, or "" without a reference."""
    where = ref.tables.get(key) if ref else None
    return f" (cf. the {esc(ref.kind or 'reference')}'s {esc(where)})" if where else ""


def bar(value, best=1.0) -> str:
    """``value`` with a bar of its fraction of ``best`` behind it ("–" if not finite)."""
    if not np.isfinite(value):
        return "–"
    w = max(0.0, min(1.0, float(value) / best)) * 100
    return (f'<div class="bar"><div style="width:{w:.1f}%"></div>'
            f"<span>{float(value):.3f}</span></div>")


def pct(v) -> str:
    """A relative change as a signed percentage ("–" if not finite)."""
    v = float(v)
    return f"{v:+.1%}" if np.isfinite(v) else "–"

