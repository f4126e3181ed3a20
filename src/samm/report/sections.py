"""The report's sections on the study and its funnel: settings, counts, search, Pareto plots.

Each builder returns one ``<section>`` of the page (:func:`samm.report.html.render` puts them
in order): the study's settings (mechanism, workspace maps, design space, selection), the
counts at each stage beside the reference's (a funnel, the tables of counts, grid steps and
timings, and a search's paragraph and convergence plot), and the Pareto plots.
"""

from __future__ import annotations

from ..io.summary import SearchSummary
from ..optimizers import strategy_name
from ._data import STAGES, RunData, describe_thresholds, reference_of
from ._format import fmt, fmt_int
from .page import cf as _cf
from .page import esc as _e
from .page import kv as _kv
from .page import seconds as _seconds
from .page import table as _table
from .page import unit_of as _unit_of
from .page import value as _value

__all__ = ["counts_section", "pareto_section", "settings_section"]


def settings_section(run: RunData, unit: str, space_names) -> str:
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
         f"|ω| ≥ {_e(fmt(ws['threshold']))} {_e(units.det_j)}"),
    ]
    if not st.mechanism.has_orientation:  # the device has no orientation: no φ range
        wrows.pop(2)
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


def counts_section(run: RunData, figs: dict, reason: str | None) -> str:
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


def pareto_section(run: RunData, figs: dict, unit: str) -> str:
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
