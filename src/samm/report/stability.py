"""The report's sections on how robust the choice is: grid convergence, uniqueness domains.

:func:`convergence_section` compares the kept designs at the sweep step and the final step (and
with a second sweep, ``--convergence STEP``); :func:`uniqueness_section` says whether each kept
design's final workspace is a uniqueness domain (docs/method.md §3.1).
"""

from __future__ import annotations

import numpy as np

from ._data import RunData
from ._format import fmt, fmt_int
from .page import esc as _e
from .page import pct as _pct
from .page import table as _table

__all__ = ["convergence_section", "uniqueness_section"]


def convergence_section(run: RunData) -> str:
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
            + (f"; {conv.unbuildable} unbuildable there (links closer than the build's link"
               " width; ranked last)" if conv.unbuildable else "")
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
            elif d.unbuildable_at_final:
                status = "unbuildable: links closer than the link width"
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


def uniqueness_section(run: RunData) -> str:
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

