"""The commands of a whole study and its run directory: ``optimize`` (sweep, select, rank),
``report`` and ``explore`` (one design's exports: :mod:`.exports`; the presets:
:mod:`.presets`)."""

from __future__ import annotations

import argparse
import functools
import sys

from ..errors import ConfigError
from ..io.names import safe_name
from ..io.parts import require_pyarrow
from ._common import UsageError, emit, first_run_notice, study_of
from .parser import add_allow_large, add_study_args, study_command
from .tables import ranked_table


def add_parsers(sub) -> None:
    """Add ``optimize``, ``explore`` and ``report`` to ``sub``."""
    from ..explorer.guard import DEFAULT_HOST, DEFAULT_PORT  # not the server: no kernels

    command = functools.partial(study_command, sub)
    p = command("optimize",
                "Run a study (method.md §2): every design of [design] is mapped at"
                " workspace.h_step and its workspaces characterized, one row per workspace"
                " streamed chunk by chunk to DIR/candidates.parquet (DIR/manifest.json lets an"
                " interrupted run continue with --resume; a damaged or replaced part is"
                " computed again); then [selection]: thresholds,"
                " Pareto filter (DIR/pareto.parquet), smart Pareto filter, re-mapping of the"
                " kept designs at workspace.final_h_step and trade-off ranks"
                " (DIR/smart.parquet); DIR/summary.json holds counts, timings and the grid"
                " convergence of the kept set (are the kept designs still Pareto-optimal among"
                " themselves at the final step, how far did their characteristics move)."
                " Prints the ranked designs (--json: the summary), and the counts of the"
                " study's declared reference (e.g. the thesis's) beside its own; a threshold"
                " that removes no candidate is warned about on stderr. With no --out the run"
                " goes to ./results/NAME-TIMESTAMP/. To select again with other settings,"
                " run --out DIR --resume with the changed [selection] (e.g. --set"
                " selection.k=5): the sweep is not repeated.")
    add_study_args(p)
    p.add_argument("--out", metavar="DIR", help="run directory (new, or the one to resume)")
    p.add_argument("--resume", action="store_true",
                   help="continue the interrupted run in --out (same study required, but"
                        " for [selection]: a study that changes only [selection] re-selects"
                        " the run's candidates, without sweeping again)")
    p.add_argument("--threads", type=int, metavar="N", help="compute threads (default: all cores)")
    p.add_argument("--chunk-size", type=int, metavar="N", default=None,
                   help="designs per chunk, the unit of resumption and of a Dask task"
                        " (default 8192; smaller chunks give a cluster more tasks, larger ones"
                        " cost less per design)")
    p.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                   help="show a progress line (default: on a terminal, not in CI)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--scheduler", metavar="ADDRESS",
                   help="run the sweep's chunks on the Dask cluster at ADDRESS"
                        " (e.g. tcp://host:8786); see docs/cluster.md")
    g.add_argument("--workers", type=int, metavar="N",
                   help="run the sweep on a local Dask cluster of N worker processes")
    p.add_argument("--report", action=argparse.BooleanOptionalAction, default=True,
                   help="write DIR/report.html and DIR/figures/ at the end (default: yes)")
    p.add_argument("--convergence", nargs="?", const="auto", default=None, metavar="STEP",
                   help="also sweep the study at a second handle step STEP into"
                        " DIR/convergence/ and report the overlap of the two kept sets"
                        " (default STEP: workspace.final_h_step, or half workspace.h_step"
                        " when the two are equal)")
    p.add_argument("--baseline", metavar="DIR",
                   help='with design.strategy = "nsga2": a finished grid run (a DIR of'
                        " samm optimize) whose front the search's hypervolume is measured"
                        " against, per generation (summary.json's search)")
    p.add_argument("--certify", nargs="?", const="inner", default=None,
                   choices=("inner", "cells"), metavar="REGION",
                   help="after the final stage, certify each kept design's workspace as"
                        " 'samm certify' does (REGION inner, the default, or cells): adds the"
                        " columns certified (certified, counterexample, undecided or"
                        " unavailable) and certify_undecided_fraction to DIR/smart.parquet"
                        " and the certificates to summary.json's certify (seconds a design)")
    add_allow_large(p)
    p.set_defaults(run=_run_optimize)

    p = sub.add_parser(
        "explore",
        description="Serve the design explorer of a finished run (the DIR of 'samm optimize')"
                    " on this machine: set thresholds, objectives, the reduction method and"
                    " trade-off weights and see the Pareto and reduced sets and the ranking"
                    " recomputed; hover and click designs for their maps, compare two, export"
                    " one as a study file. Prints the URL. Needs samm[explore] (fastapi,"
                    " uvicorn).")
    p.add_argument("run_dir", metavar="DIR", help="a finished run directory")
    p.add_argument("--host", default=DEFAULT_HOST,
                   help=f"address to listen on (default {DEFAULT_HOST}, this machine only; any"
                        " other address is reachable from the network and is served with a"
                        " warning)")
    p.add_argument("--port", type=int, default=DEFAULT_PORT,
                   help=f"port to listen on (default {DEFAULT_PORT}; 0: any free port)")
    p.add_argument("--allow-host", dest="allow_hosts", action="append", default=[],
                   metavar="NAME",
                   help="also answer requests whose Host header is NAME (repeatable; the"
                        " address listened on, this machine's names and the loopback names"
                        " are always allowed; '*': any host, no check)")
    p.add_argument("--open", action="store_true", help="open the app in the default browser")
    p.set_defaults(run=_run_explore)

    p = sub.add_parser("report",
                       description="Write DIR/report.html (one self-contained page: figures"
                       " embedded, no script, no network) and DIR/figures/ (each figure as PNG"
                       " and SVG) for the run directory DIR of 'samm optimize'; print the"
                       " page's path. Lengths are labelled in the study's unit, as the run"
                       " stored it.")
    p.add_argument("run_dir", metavar="DIR", help="the run directory of 'samm optimize'")
    p.add_argument("--figures", action=argparse.BooleanOptionalAction, default=True,
                   help="draw the figures (default: yes; needs matplotlib)")
    p.add_argument("--shared-scale", action="store_true",
                   help="draw every kept design's |det J| map on one colour scale")
    p.set_defaults(run=_run_report)




def _funnel(counts) -> str:
    """The selection's stages from a summary's counts (:class:`samm.io.summary.Counts`):
    ``N candidate workspaces -> ...``."""
    within = (f" -> {counts.within_constraints} within the design constraints"
              if counts.within_constraints is not None else "")
    return (f"{counts.workspaces} candidate workspaces{within} ->"
            f" {counts.post_threshold} after thresholds -> {counts.pareto} Pareto-optimal"
            f" -> {counts.smart} kept")


def _run_optimize(args) -> int:
    import time
    from datetime import datetime
    from pathlib import Path

    t_command = getattr(args, "started", None) or time.perf_counter()  # the command's start

    from ..runs import check_run_options, run_study
    from ..sweep import DEFAULT_CHUNK_SIZE

    study = study_of(args)
    if args.resume and not args.out:
        raise UsageError("samm optimize: error: --resume needs --out DIR (the run to continue)")
    for name in ("threads", "chunk_size", "workers"):
        value = getattr(args, name)
        if value is not None and value < 1:
            flag = "--" + name.replace("_", "-")
            raise UsageError(f"samm optimize: error: {flag} must be at least 1, got {value}")
    import numba

    if args.threads is not None and args.threads > numba.config.NUMBA_NUM_THREADS:
        raise UsageError(f"samm optimize: error: --threads {args.threads}: this machine runs at"
                         f" most {numba.config.NUMBA_NUM_THREADS}")
    from ..sweep.dask import max_local_workers

    if args.workers is not None and args.workers > max_local_workers():
        raise UsageError(f"samm optimize: error: --workers {args.workers}: a local cluster"
                         f" runs at most {max_local_workers()} worker processes on this"
                         " machine (4 per CPU)")
    try:  # the library's one check of both, before anything is created
        second = check_run_options(study, convergence_step=args.convergence,
                                   baseline=args.baseline)
    except ConfigError as exc:
        flag = {"convergence_step": "--convergence", "baseline": "--baseline"}[exc.key]
        raise UsageError(f"samm optimize: error: {flag} {exc.value}: {exc.reason}") from None
    if args.out:
        out = Path(args.out)
        if out.exists() and not out.is_dir():
            raise UsageError(f"samm optimize: error: --out {args.out}: exists and is not a"
                             " directory")
        if not out.exists() and out.parent.exists() and not out.parent.is_dir():
            raise UsageError(f"samm optimize: error: --out {args.out}: {str(out.parent)!r} is"
                             " not a directory")
        if args.resume and not out.exists():
            raise UsageError(f"samm optimize: error: --out {args.out}: does not exist; --resume"
                             " continues the run in an existing directory (drop --resume to"
                             " start one there)")
    else:
        stamp = datetime.now().strftime("%Y%m%d-%H%M%S")
        slug = safe_name(study.name)
        out = Path("results") / f"{slug}-{stamp}"
        n = 2
        while out.exists():  # two runs in the same second
            out = Path("results") / f"{slug}-{stamp}-{n}"
            n += 1
    if args.certify is not None and study.mechanism.spatial:
        raise UsageError(f"samm optimize: error: --certify is not available for a spatial"
                         f" study (mechanism {study.mechanism.type}) yet")
    require_pyarrow()  # a run directory needs it: say so before compiling and sweeping
    first_run_notice(args, "run_study", study)
    try:
        result = run_study(study, out, resume=args.resume,
                           chunk_size=args.chunk_size or DEFAULT_CHUNK_SIZE,
                           threads=args.threads, progress=args.progress,
                           scheduler=args.scheduler, workers=args.workers,
                           convergence_step=second, baseline=args.baseline)
    except OSError as exc:
        if exc.filename is not None:
            raise
        # e.g. a full disk seen by the Parquet writer, which names no file: name the run
        raise OSError(exc.errno, exc.strerror or str(exc), str(out)) from None
    s = result.summary
    if args.certify is not None:
        from ..certify.run import certify_run

        s = certify_run(out, region=args.certify)
    summary = {**s.to_json(), "run_directory": str(out)}
    for warning in s.warnings:
        print(f"samm optimize: warning: {warning}", file=sys.stderr)
    if s.redone_chunks:
        shown = ", ".join(map(str, s.redone_chunks))
        print(f"samm optimize: warning: the part(s) of chunk(s) {shown} in {out} did not match"
              " the manifest (damaged or replaced) and were computed again", file=sys.stderr)
    c, t = s.counts, s.timings
    report_s = None
    if args.report:  # written first, so that the total below counts it
        from ..report import write_report

        t_report = time.perf_counter()
        summary["report"] = str(write_report(out))
        report_s = time.perf_counter() - t_report
        summary["report_s"] = report_s
    report = f", report {report_s:.3f} s" if report_s is not None else ""
    lines = [f"{study.name}: {c.designs} designs -> {_funnel(c)}"
             f" ({s.selection['method']})",
             f"time: sweep {t.sweep_s:.3f} s, selection {t.selection_s:.3f} s,"
             f" final re-mapping {t.final_s:.3f} s{report}, total"
             f" {time.perf_counter() - t_command:.3f} s (the command since it started"
             + (", its report included" if report_s is not None else "")
             + f"; of which {t.compile_s:.2f} s compile/load)"]
    ref = s.reference
    if ref:
        rc = ref.counts
        lines.append(f"{ref.label}, as published: {rc.designs} designs -> {_funnel(rc)}"
                     f" (sweep step {ref.sweep_step:g}, final {ref.final_step:g})")
        if ref.study_differs_in:
            lines.append(f"  this study differs from the {ref.preset} preset, the reference's"
                         f" own study, in: {', '.join(ref.study_differs_in)}")
    lines.extend(_convergence_lines(s.convergence))
    lines.extend(_search_lines(s.search))
    if s.resumed_chunks:
        lines.append(f"resumed: {s.resumed_chunks} chunk(s) were already done")
    lines.extend(_certify_lines(s.certify))
    if s.smart:
        lines.append(f"ranked designs (final step {s.final_step:g} {study.unit}):")
        lines += ranked_table(study, s.smart, result.smart)
    else:
        lines.append("no design passed the selection (see summary.json)")
    lines.append(f"results in {out}/ (candidates, pareto and smart tables, summary.json)")
    if args.report:
        lines.append(f"report: {summary['report']}")
    emit(args, summary, "\n".join(lines))
    return 0



def _certify_lines(cert) -> list[str]:
    """The certificates' line of the optimize summary (none without --certify)."""
    if cert is None:
        return []
    from collections import Counter

    counts = Counter(d["status"] for d in cert.designs)
    shown = ", ".join(f"{n} {k}" for k, n in counts.items()) or "no kept design"
    lines = [f"certified ({cert.region} region, {cert.seconds:.1f} s): {shown}"]
    for d in cert.designs:
        if d["status"] in ("counterexample", "undecided"):
            if d["status"] == "undecided":
                extra = f", {d['undecided_fraction']:.3g} of the region undecided"
            else:
                pose = d["counterexample"]["pose"]
                extra = " at " + ", ".join(f"{k} = {v:.5g}" for k, v in pose.items())
            lines.append(f"  rank {d['rank']} (design {d['design_id']}): {d['status']}{extra}")
    return lines


def _search_lines(search) -> list[str]:
    """The lines of a search (:class:`samm.io.summary.SearchSummary`; None for a grid run) in
    the optimize summary."""
    from ..optimizers import strategy_name

    if not search:
        return []
    lines = [f"search: {strategy_name(search.strategy)}, {search.evaluations} evaluations in"
             f" {search.generations} generations of {search.population} (seed {search.seed}),"
             f" {sum(search.feasible_per_generation)} feasible designs"]
    hv = search.hypervolume
    if hv:
        text = (f"  hypervolume of the front: {hv[0]:.4g} after generation 1, {hv[-1]:.4g} at"
                " the end")
        b = search.baseline
        if b:
            reach = b.evaluations_to_reach
            text += (f"; grid baseline {b.hypervolume:.4g} (ratio at the end"
                     f" {b.ratio[-1]:.3f}, reached after "
                     + (f"{reach} evaluations)" if reach else "never)"))
        lines.append(text)
    return lines


def _convergence_lines(conv) -> list[str]:
    """The grid-convergence lines of the optimize summary
    (:class:`samm.io.summary.ConvergenceSummary`)."""
    n = conv.kept if conv else 0
    if not n:
        return []
    lines = [f"grid convergence (sweep step {conv.sweep_step:g} -> final"
             f" {conv.final_step:g}): {conv.still_pareto} of {n} kept designs still"
             f" Pareto-optimal among the kept at the final step (stability"
             f" {conv.stability:.2f})"
             + (f", {conv.vanished} vanished" if conv.vanished else "")
             + (f", {conv.failing_thresholds} fail the thresholds there"
                if conv.failing_thresholds else "")
             + (f", {conv.unbuildable} unbuildable there (links closer than"
                " build.link_width; ranked last)" if conv.unbuildable else "")]
    moves = [f"{name} {c.median:.1%} (max {c.max:.1%})"
             for name, c in conv.abs_relative_change.items() if c.median is not None]
    if moves:
        lines.append("  median |relative change|: " + ", ".join(moves))
    for d in conv.designs:
        if d.unbuildable_at_final:
            lines.append(f"  design {d.design_id} (workspace {d.workspace}): its links come"
                         " closer than build.link_width at the final step (ranked last)")
            continue
        if d.pareto_at_final:
            continue
        what = ("its workspace vanished at the final step" if d.vanished_at_final else
                "dominated at the final step by design(s) "
                + ", ".join(str(b) for b in d.dominated_by))
        lines.append(f"  design {d.design_id} (workspace {d.workspace}): {what}")
    second = conv.second_sweep
    if second:
        lines.append(f"second sweep at step {second.step:g} ({second.run}/):"
                     f" {_funnel(second.counts)};"
                     f" overlap with this sweep (Jaccard of design ids): kept"
                     f" {second.kept_jaccard:.2f}, Pareto {second.pareto_jaccard:.2f}")
    return lines


def _run_report(args) -> int:
    from pathlib import Path

    from ..report import write_report

    if not Path(args.run_dir).exists():
        raise UsageError(f"samm report: error: {args.run_dir}: does not exist; give the run"
                         " directory of a finished 'samm optimize'")

    print(write_report(args.run_dir, figures=args.figures, shared_scale=args.shared_scale))
    return 0


def _run_explore(args) -> int:
    import importlib.util
    from pathlib import Path

    if not 0 <= args.port <= 65535:
        raise UsageError(f"samm explore: error: --port must be from 0 to 65535, got {args.port}")
    if not Path(args.run_dir).exists():  # a missing path is a usage error, as in report
        raise UsageError(f"samm explore: error: {args.run_dir}: does not exist; give the run"
                         " directory of a finished 'samm optimize'")
    missing = [m for m in ("fastapi", "uvicorn") if importlib.util.find_spec(m) is None]
    if missing:
        raise UsageError(f"samm explore: error: the explorer needs {' and '.join(missing)}"
                         " (pip install 'samm[explore]')")
    from ..explorer import serve

    try:
        serve(args.run_dir, host=args.host, port=args.port, open_browser=args.open,
              allowed_hosts=args.allow_hosts)
    except OSError as exc:  # port in use, unknown host (a damaged run: SammError, exit 1)
        raise UsageError(f"samm explore: error: cannot listen on {args.host}:{args.port}:"
                         f" {exc.strerror or exc}") from None
    return 0
