"""The study report: one HTML page, as the thesis's results chapter, from a run directory.

:func:`write_report` reads what :func:`samm.runs.run_study` wrote in a run directory and
writes ``DIR/report.html`` (atomically) and ``DIR/figures/`` (each figure as PNG and SVG). The
page is self-contained: no script, no network, no external style sheet or font; the figures are
embedded as PNG data URIs and link their files in ``figures/``. It shows

- the study's settings and the counts at each stage (designs, candidate workspaces, after the
  thresholds, Pareto-optimal, reduced set) with timings; for a study that declares a reference
  (``reference = "harris2010"``, :mod:`samm.references`), beside the reference's own counts
  (the thesis's Table 4-3; docs/method.md §2.6), clearly labelled as the reference's, and
  only then;
- the Pareto plots: each objective against area (the thesis's Figure 4-1);
- each kept design re-mapped at the final step: its workspace, its manipulability as a heat map
  and a surface (Table 4-4), the device at a pose inside the workspace with the largest
  inscribed disc (Table 4-8); for a study with the ``force`` layer, its isotropic force over
  the workspace (N, the minimum over the φ range) and its force polygon at the workspace's point
  of largest |det J|, with the inscribed isotropic-force circle;
- the characteristics in points and physical units at the final step (Table 4-5; its physical
  areas, Table 4-7, convert points inconsistently), the ratios to the best and trade-off scores
  (Table 4-6), ranks and the designs' variables (Table 4-9);
- a fixed-phi map of the top design at mid orientation range (Figures 2-5, 2-7);
- the grid convergence of the kept set: which kept designs are still Pareto-optimal among the
  kept at the final step, how far their characteristics moved, and with ``samm optimize
  --convergence`` the overlap with the kept set of a sweep at a second step.

Table and figure numbers are the thesis's, cited for a study that declares it as its reference.

A study whose reduced set is empty still gets a report, which names the stage that emptied it.

A figure that an earlier report of the same run drew from the same inputs with the same code
(samm's sources, matplotlib's and NumPy's versions), whose files are still there as written, is
kept rather than drawn again (the manifest ``figures/.samm-figures.json`` records each figure's
key and its files' SHA-256): writing the report again costs little more than the page.

A figure file that is not as samm wrote it (its SHA-256 is not the manifest's: the user edited
it) is never deleted nor drawn over: one the new report does not draw stays where it is, no
longer samm's; one it draws again is first moved aside to ``NAME.edited.EXT`` (or
``NAME.edited-2.EXT``, ...). Either way a :class:`FigureKeptWarning` names it.

matplotlib is imported by this package only when figures are drawn (never by ``import samm``).

Examples
--------
From the command line (``samm report DIR``), or::

    from samm.report import write_report
    path = write_report("results/harris2010-20240101-120000")
"""

from __future__ import annotations

import dataclasses
import math
import os
import re
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..errors import SammWarning
from ..io.jsonio import atomic_write_json, loads
from ..io.layout import FIGURE_MANIFEST, REPORT
from ..io.layout import FIGURES as _FIGURES
from ._data import RunData, empty_reason, load_run

__all__ = ["FigureKeptWarning", "RunData", "empty_reason", "load_run", "main",
           "shared_scale_of", "write_report"]


class FigureKeptWarning(SammWarning):
    """A figure file the user edited (not as samm wrote it) that the report kept: left in
    place, or moved aside before the figure was drawn again."""



def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("samm")
    except PackageNotFoundError:
        return "unknown"


def _matching_workspace(ws, row: dict) -> int | None:
    """The workspace of a re-mapped design that the final characteristics came from.

    As :mod:`samm.runs` picks it: same sign, centroid nearest the candidate's; its
    final centroid identifies it exactly.
    """
    sign = row.get("final_sign", row["sign"])
    if not np.isfinite(sign):
        return None
    same = np.flatnonzero(ws.sign == int(sign))
    if len(same) == 0:
        return None
    cx = row.get("final_centroid_x", row["centroid_x"])
    cy = row.get("final_centroid_y", row["centroid_y"])
    dist = np.hypot(ws.centroid_x[same] - cx, ws.centroid_y[same] - cy)
    return int(same[int(np.argmin(dist))])


def shared_scale_of(tasks) -> tuple[float, float]:
    """The |det J| range over every task's workspace: one colour scale for all the maps."""
    lo, hi = math.inf, -math.inf
    for t in tasks:
        v = np.abs(t.ev.map.values[t.ev.labels == t.ev.workspaces.label[t.j]])
        lo, hi = min(lo, float(v.min())), max(hi, float(v.max()))
    return lo, hi


def _draw_figures(run: RunData, space, runner, shared_scale: bool = False):
    """Draw and save every figure; return ``{key: FigureFile}``, the fixed-phi angle and the
    datasheet section's HTML.

    The design figures go to ``runner`` (a started :class:`TaskRunner`), the others are drawn
    here meanwhile, and then the datasheet section (its statics, NumPy in this process) is
    made while the workers still draw. A figure whose files an earlier report of this run wrote
    from the same inputs with the same code (:class:`_Reuse`) is not drawn again.
    """
    from ..analysis.stored import final_evaluation
    from ..plotting.maps import fixed_phi_figure
    from ..study import actuator_bounds
    from . import figures as fg
    from ._data import STAGES, reference_of
    from ._render import DesignTask, save_figure_files
    from .datasheet import datasheet_section
    from .html import FigureFile

    folder = run.path / _FIGURES
    folder.mkdir(exist_ok=True)
    reuse = _Reuse(folder)
    written: dict[str, FigureFile] = {}
    unit, units = run.unit, run.units
    study = run.study
    objectives = run.objectives
    smart = run.smart
    usable = run.usable_smart()

    # The design figures (one per kept design) are the bulk: share them out first; a run
    # with the force layer gets a force figure per design beside them.
    force = "force" in run.layers
    limit = actuator_bounds(study) if force else None
    tasks: list[DesignTask] = []
    cache: dict[int, object] = {}
    certs = {} if run.summary.certify is None else run.summary.certify.by_rank()
    for i in usable:
        row = {k: smart[k][i] for k in smart}
        d = int(row["design_id"])
        if d not in cache:
            cache[d] = final_evaluation(run.path, d, space.mechanism(d), study.workspace)
        j = _matching_workspace(cache[d].workspaces, row)
        if j is None:
            continue
        rank = int(row["rank"])
        title = f"Rank {rank}: design {d}    {space.mechanism_class.describe_row(row, unit)}"
        tasks.append(DesignTask(f"design-{rank}", f"design-{rank:02d}-{d}", cache[d], j, units,
                                title, force_name=f"force-{rank:02d}-{d}" if force else "",
                                force_limit=limit,
                                counterexample=((certs.get(rank) or {}).get("counterexample")
                                                or {}).get("pose")))
    if shared_scale and tasks:
        scale = shared_scale_of(tasks)
        tasks = [dataclasses.replace(t, scale=scale) for t in tasks]
    task_keys = {t.name: reuse.key(t.name, t) for t in tasks}

    def save(key: str, name: str, alt: str, draw, *inputs, **kw) -> bool:
        """``draw(*inputs, **kw)``'s figure as ``name``, or the files already there; whether
        it was drawn."""
        stamp = reuse.key(name, (inputs, kw))
        drawn = not reuse.fresh(name, stamp)
        if drawn:
            reuse.move_edited(name)
            png = save_figure_files(draw(*inputs, **kw), folder, name)
        else:
            png = (folder / f"{name}.png").read_bytes()
        reuse.record(name, stamp)
        written[key] = FigureFile(png, f"{name}.png", f"{name}.svg", alt)
        return drawn

    phi_deg = None
    with fg.style():
        ref = reference_of(run)
        # first the cheapest figure: it loads the fonts, which a forked worker then inherits
        drawn = save("counts", "counts", "bar chart of the counts at each stage",
                     fg.counts_figure, STAGES, run.counts.to_json(),
                     ref and ref.counts.to_json(), ref and f"{ref.label}, as published")
        redraw = [t for t in tasks if not reuse.fresh(t.name, task_keys[t.name], t.force_name)]
        for t in redraw:
            reuse.move_edited(t.name, t.force_name)
        runner.submit(redraw, warm=not drawn)
        if run.summary.search is not None and run.summary.search.hypervolume:
            save("search", "search",
                 "line chart of the hypervolume of the search's front per generation",
                 fg.search_figure, run.summary.search)
        ranks = [f"#{int(r)}" for r in smart.get("rank", [])]
        x_name = "area" if any(n == "area" for n, _ in objectives) else objectives[0][0]
        threshold = run.selection.get("thresholds", {}).get(x_name)
        save("pareto", "pareto", "Pareto plots: each objective against area",
             fg.pareto_figure, run.candidates, run.pareto, smart, objectives, units=units,
             threshold=threshold, smart_labels=ranks)
        if len(usable):
            save("ranking", "ranking", "trade-off scores of the kept designs",
                 fg.ranking_figure, smart, usable, objectives, run.selection.get("weights"))
            top = int(usable[0])
            d = int(smart["design_id"][top])
            ws = study.workspace
            phi = 0.5 * (ws.phi_min + ws.phi_max)
            phi_deg = math.degrees(phi)
            row = {k: smart[k][top] for k in smart}
            j = _matching_workspace(cache[d].workspaces, row) if d in cache else None
            save("fixed-phi", f"fixed-phi-{d}", f"fixed-phi map of design {d}",
                 fixed_phi_figure, space.mechanism(d), phi, ws.final_h_step, unit=unit,
                 title=f"Design {d} (rank {int(smart['rank'][top])})",
                 workspace=None if j is None else (cache[d], j))
    datasheet = datasheet_section(run)  # while the workers draw the design figures
    runner.finish()
    for t in tasks:
        reuse.record(t.name, task_keys[t.name], t.force_name)
        written[t.key] = FigureFile((folder / f"{t.name}.png").read_bytes(), f"{t.name}.png",
                                    f"{t.name}.svg", f"{t.title}: workspace, manipulability,"
                                    " device")
        if t.force_name:
            written[f"force-{t.key[len('design-'):]}"] = FigureFile(
                (folder / f"{t.force_name}.png").read_bytes(), f"{t.force_name}.png",
                f"{t.force_name}.svg", f"{t.title}: isotropic force map, force polygon")
    names = {n for f in written.values() for n in (f.png_name, f.svg_name)}
    # Figures an earlier report of this run wrote (its manifest says which) and this one did
    # not: removed, unless the user edited them since (kept, no longer samm's). Any other file
    # in the folder is the user's and is left alone.
    for name in sorted(_figure_manifest(folder) - names):
        if reuse.is_ours(name):
            (folder / name).unlink(missing_ok=True)
        elif (folder / name).exists():
            reuse.warn(f"{folder / name}: edited since samm drew it, and no longer in the"
                       " report; kept")
    atomic_write_json(folder / FIGURE_MANIFEST,
                      {"figures": sorted(names), "drawn": reuse.drawn,
                       "sha256": reuse.hashes(names)}, durable=False)
    return written, phi_deg, datasheet


class _Reuse:
    """Which figures an earlier report of this run left that this one would draw the same.

    The manifest (:data:`FIGURE_MANIFEST`) records, for each figure, a key — the SHA-256 of
    the figure's name, of its inputs as pickled and of every source file of samm with the
    versions of matplotlib and NumPy (:func:`_code_stamp`) — and the SHA-256 of each of its
    files. A figure whose key matches and whose files are there with those contents is not
    drawn again: drawing it would give the same bytes. Anything else (other inputs, other
    code, a file damaged, replaced or gone, a manifest from an older samm) is drawn.
    """

    def __init__(self, folder: Path):
        self.folder = folder
        self.drawn: dict[str, dict] = {}
        try:
            manifest = loads((folder / FIGURE_MANIFEST).read_bytes())
        except (OSError, ValueError):
            manifest = {}
        manifest = manifest if isinstance(manifest, dict) else {}
        old = manifest.get("drawn", {})
        self._old = old if isinstance(old, dict) else {}
        # What samm wrote, file -> SHA-256: the manifest's own table, else (a manifest of an
        # older samm) the files of the figures it recorded.
        written = manifest.get("sha256")
        if not isinstance(written, dict):
            written = {f: d for e in self._old.values() if isinstance(e, dict)
                       and isinstance(e.get("files"), dict) for f, d in e["files"].items()}
        self._written = {f: d for f, d in written.items()
                         if isinstance(f, str) and isinstance(d, str)}

    def _digest(self, name: str) -> str | None:
        import hashlib

        try:
            return hashlib.sha256((self.folder / name).read_bytes()).hexdigest()
        except OSError:
            return None

    def is_ours(self, name: str) -> bool:
        """Whether figure file ``name`` is as samm wrote it (or gone): its SHA-256 is the one
        the manifest recorded. A file without a record is not known to be samm's."""
        digest = self._digest(name)
        return digest is None or digest == self._written.get(name)

    def warn(self, message: str) -> None:
        import warnings

        warnings.warn(FigureKeptWarning(message), stacklevel=4)

    def move_edited(self, *stems: str) -> None:
        """Before figures ``stems`` are drawn again: move each of their files that is not as
        samm wrote it aside, to ``NAME.edited.EXT`` (the first free of ``.edited-2``, ...)."""
        for f in self._files(*stems):
            if f not in self._written or self.is_ours(f):
                continue  # samm's own, gone, or never samm's: drawn over as before
            stem, ext = f.rsplit(".", 1)
            k = 1
            while (self.folder / (aside := f"{stem}.edited{'' if k == 1 else f'-{k}'}.{ext}")
                   ).exists():
                k += 1
            os.replace(self.folder / f, self.folder / aside)
            self.warn(f"{self.folder / f}: edited since samm drew it; moved to"
                      f" {self.folder / aside} before drawing it again")

    def hashes(self, names) -> dict[str, str]:
        """``{file: SHA-256}`` of the figure files ``names`` as now on disk."""
        return {n: d for n in sorted(names) if (d := self._digest(n)) is not None}

    def key(self, name: str, inputs) -> str:
        import hashlib
        import pickle

        h = hashlib.sha256(_code_stamp().encode())
        h.update(name.encode())
        try:
            h.update(pickle.dumps(inputs, protocol=5))
        except (pickle.PicklingError, TypeError, AttributeError):
            return ""  # no key: always drawn
        return h.hexdigest()

    def _files(self, *stems: str) -> list[str]:
        return [f"{s}.{ext}" for s in stems if s for ext in ("png", "svg")]

    def fresh(self, name: str, key: str, *also: str) -> bool:
        """Whether figure ``name`` (with the figures ``also`` drawn beside it) is on disk as
        drawn from ``key``."""
        import hashlib

        entry = self._old.get(name)
        if not key or not isinstance(entry, dict) or entry.get("key") != key:
            return False
        files = entry.get("files")
        if not isinstance(files, dict) or set(files) != set(self._files(name, *also)):
            return False
        for f, digest in files.items():
            try:
                data = (self.folder / f).read_bytes()
            except OSError:
                return False
            if hashlib.sha256(data).hexdigest() != digest:
                return False
        return True

    def record(self, name: str, key: str, *also: str) -> None:
        """Note figure ``name`` (and ``also``) as now on disk, drawn from ``key``."""
        import hashlib

        if not key:
            return
        try:
            files = {f: hashlib.sha256((self.folder / f).read_bytes()).hexdigest()
                     for f in self._files(name, *also)}
        except OSError:
            return
        self.drawn[name] = {"key": key, "files": files}


_STAMP: list[str] = []


def _code_stamp() -> str:
    """SHA-256 of every source file of samm, with matplotlib's and NumPy's versions: a figure
    drawn by other code (a figure function, a mechanism's drawing) is drawn again."""
    if not _STAMP:
        import hashlib

        import matplotlib

        package = Path(__file__).resolve().parent.parent
        h = hashlib.sha256(f"{matplotlib.__version__} {np.__version__}".encode())
        for path in sorted(package.rglob("*.py")):
            h.update(path.relative_to(package).as_posix().encode())
            h.update(path.read_bytes())
        _STAMP.append(h.hexdigest())
    return _STAMP[0]


_FIGURE_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]*\.(png|svg)$")


def _figure_manifest(folder: Path) -> set[str]:
    """The figure files the last report wrote into ``folder`` (empty if it left no manifest,
    or a damaged one): plain ``NAME.png``/``NAME.svg`` names only, never a path."""
    try:
        data = loads((folder / FIGURE_MANIFEST).read_bytes())
        names = data["figures"]
    except (OSError, ValueError, KeyError, TypeError):
        return set()
    if not isinstance(names, list):
        return set()
    return {n for n in names if isinstance(n, str) and _FIGURE_NAME.match(n)}


def _n_kept(run_dir: Path) -> int:
    """The size of the reduced set, from summary.json (0 if unreadable: load_run will say)."""
    from ..io.run import FinishedRun
    from ..io.store import RunDirectoryError

    try:
        return FinishedRun(run_dir).summary.counts.smart
    except RunDirectoryError:
        return 0


def _spatial(run_dir: Path) -> bool:
    """Whether ``run_dir`` holds a finished run of a spatial study (the Delta's)."""
    from ..io.run import FinishedRun
    from ..study import study_from_tables

    return bool(getattr(FinishedRun(run_dir).study(study_from_tables).mechanism, "spatial",
                        False))


def write_report(run_dir: str | os.PathLike, *, figures: bool = True,
                 workers: int | None = None, shared_scale: bool = False) -> Path:
    """Write ``run_dir/report.html`` and ``run_dir/figures/`` for a finished study.

    Every length is labelled in the study's unit, as the run stored it (its ``unit``; inches
    for a run of a study that states none).

    Parameters
    ----------
    run_dir : path-like
        A run directory written by :func:`samm.runs.run_study` (``samm optimize``).
    figures : bool
        Draw the figures (matplotlib needed); without them the page has its tables only.
    workers : int, optional
        Extra processes drawing the design figures beside this one (default: from the number
        of CPUs and of figures; 0: all in this process). The files are the same either way.
    shared_scale : bool
        Draw every kept design's |det J| map on one colour scale (the range over all their
        workspaces), so that the maps compare by colour; default each map its own range.

    Returns
    -------
    Path
        The page, ``run_dir/report.html``.

    Raises
    ------
    RunDirectoryError
        If ``run_dir`` holds no finished study.
    SammError
        If figures are asked for and matplotlib is not installed.
    """
    import importlib.util

    from ..errors import SammError
    from ..io.atomic import atomic_write_bytes
    from ..runs import run_design_space
    from ._render import TaskRunner, default_workers
    from .html import render

    if figures and importlib.util.find_spec("matplotlib") is None:
        raise SammError("the report's figures need matplotlib (pip install 'samm[plot]');"
                        " write it without them with figures=False (samm report --no-figures)")
    if _spatial(Path(run_dir)):  # issue 35: a spatial run's page (report/spatial.py)
        from .spatial import write_spatial_report

        return write_spatial_report(run_dir, figures=figures)
    for name, want_dir in ((_FIGURES, True), (REPORT, False)):
        target = Path(run_dir) / name
        if target.exists() and target.is_dir() != want_dir:
            what = "a directory" if want_dir else "a file"
            raise SammError(f"{target}: exists and is not {what}; move it away to write the"
                            " report")
    if figures:
        folder = Path(run_dir) / _FIGURES
        n = workers if workers is not None else default_workers(_n_kept(Path(run_dir)))
        # The caller's objects (a study's, Numba's: hundreds of thousands) frozen out of the
        # garbage collector's reach while the figures are drawn: its full collections would
        # walk them all, here and, copying every page, in a forked worker.
        import gc

        froze = not gc.get_freeze_count()
        if froze:
            gc.freeze()
        try:
            with TaskRunner(folder, n) as runner:  # spawned workers start while the run is read
                run = load_run(run_dir)
                space = run_design_space(run.study, run.smart)
                folder.mkdir(exist_ok=True)
                figs, phi_deg, datasheet = _draw_figures(run, space, runner, shared_scale)
        finally:
            if froze:
                gc.unfreeze()
    else:
        run = load_run(run_dir)
        space = run_design_space(run.study, run.smart)
        figs, phi_deg, datasheet = {}, None, None
    page = render(run, figs, space_names=space.names, phi_deg=phi_deg, version=_version(),
                  datasheet=datasheet)
    path = run.path / REPORT
    atomic_write_bytes(path, page.encode("utf-8"))
    return path


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m samm.report DIR [--no-figures]``: write the report, print its path."""
    import argparse

    from ..errors import SammError

    p = argparse.ArgumentParser(prog="samm report",
                                description="Write DIR/report.html for a finished study.")
    p.add_argument("run_dir", metavar="DIR", help="the run directory of 'samm optimize'")
    p.add_argument("--figures", action=argparse.BooleanOptionalAction, default=True,
                   help="draw the figures (default: yes)")
    args = p.parse_args(argv)
    try:
        path = write_report(args.run_dir, figures=args.figures)
    except SammError as exc:
        print(f"samm: error: {exc}", file=sys.stderr)
        return 1
    except OSError as exc:  # a full disk, a read-only run directory: one line
        where = f"{exc.filename}: " if exc.filename is not None else ""
        print(f"samm: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("samm: interrupted", file=sys.stderr)
        return 130
    print(path)
    return 0
