"""Hardening of ``samm report`` (issue 13, items 7 and 8): the user's files in ``figures/`` are
kept, damaged run directories are one-line errors, and a killed report leaves no worker and no
temporary folder behind (real processes, really killed)."""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from samm.cli import main
from samm.report import FIGURE_MANIFEST, FigureKeptWarning, write_report
from samm.runs import run_study
from samm.study import load_study

SRC = str(Path(__file__).resolve().parents[1] / "src")
SMALL = ["workspace.h_step=0.8", "workspace.final_h_step=0.4", "design.q_step=2.2",
         "design.r_step=4.4"]


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("report-hardening") / "run"
    run_study(load_study(overrides=SMALL), out, progress=False)
    return out


@pytest.fixture
def copy(run_dir, tmp_path):
    out = tmp_path / "run"
    shutil.copytree(run_dir, out)
    return out


def test_the_report_removes_only_its_own_stale_figures(copy):
    figures = copy / "figures"
    figures.mkdir()
    mine = {"notes.png": b"my notes", "plot.svg": b"<svg/>", "readme.txt": b"keep"}
    for name, data in mine.items():
        (figures / name).write_bytes(data)
    write_report(copy, workers=0)
    manifest = json.loads((figures / FIGURE_MANIFEST).read_text("utf-8"))["figures"]
    assert "counts.png" in manifest
    assert not set(mine) & set(manifest)
    # a figure an earlier report wrote and this one does not (e.g. a design no longer kept),
    # as that report wrote it (the manifest holds its SHA-256)
    (figures / "design-99-12345.png").write_bytes(b"old")
    (figures / FIGURE_MANIFEST).write_text(json.dumps(
        {"figures": [*manifest, "design-99-12345.png", "../escape.png", "notes/../x.png"],
         "sha256": {"design-99-12345.png": hashlib.sha256(b"old").hexdigest()}}))
    (copy / "escape.png").write_bytes(b"outside")
    write_report(copy, workers=0)
    assert not (figures / "design-99-12345.png").exists()
    assert (copy / "escape.png").read_bytes() == b"outside"  # a path in the manifest: ignored
    for name, data in mine.items():
        assert (figures / name).read_bytes() == data
    assert all((figures / n).is_file() for n in manifest)


def _manifest(figures: Path) -> dict:
    return json.loads((figures / FIGURE_MANIFEST).read_text("utf-8"))


def test_an_edited_figure_that_is_no_longer_drawn_is_kept_and_named(copy):
    """Issue 30, item 1: a figure samm wrote and the user edited is not deleted when the
    report no longer draws it (a re-selection); it stays, no longer samm's, and a warning
    names it."""
    write_report(copy, workers=0)
    figures = copy / "figures"
    manifest = _manifest(figures)
    assert set(manifest["sha256"]) == set(manifest["figures"])
    design = sorted(n for n in manifest["figures"] if n.startswith("design-"))[0]
    edited = (figures / design).read_bytes() + b"<!-- my annotations -->"
    (figures / design).write_bytes(edited)
    # the next report does not draw it (as after a re-selection that drops the design)
    manifest["figures"].append("design-99-12345.svg")
    (figures / "design-99-12345.svg").write_bytes(b"<svg>edited, never recorded</svg>")
    os.replace(figures / design, figures / "design-99-12345.png")
    manifest["sha256"]["design-99-12345.png"] = manifest["sha256"].pop(design)
    manifest["figures"] = [n if n != design else "design-99-12345.png"
                           for n in manifest["figures"]]
    (figures / FIGURE_MANIFEST).write_text(json.dumps(manifest))
    with pytest.warns(FigureKeptWarning) as record:
        write_report(copy, workers=0)
    assert sorted(str(w.message) for w in record) == [
        f"{figures / n}: edited since samm drew it, and no longer in the report; kept"
        for n in ("design-99-12345.png", "design-99-12345.svg")]
    assert (figures / "design-99-12345.png").read_bytes() == edited
    assert (figures / "design-99-12345.svg").read_bytes() == b"<svg>edited, never recorded</svg>"
    after = _manifest(figures)
    assert "design-99-12345.png" not in after["figures"]  # no longer samm's: never removed
    assert "design-99-12345.png" not in after["sha256"]


def test_an_edited_figure_drawn_again_is_moved_aside_first(copy):
    write_report(copy, workers=0)
    figures = copy / "figures"
    svg = sorted(n for n in _manifest(figures)["figures"] if n.endswith(".svg")
                 and n.startswith("design-"))[0]
    drawn = (figures / svg).read_bytes()
    (figures / svg).write_bytes(b"<svg>my version</svg>")
    stem = svg[:-len(".svg")]
    (figures / f"{stem}.edited.svg").write_bytes(b"an older edit")  # taken: the next name
    with pytest.warns(FigureKeptWarning, match=f"moved to .*{stem}.edited-2.svg"):
        write_report(copy, workers=0)
    assert (figures / f"{stem}.edited-2.svg").read_bytes() == b"<svg>my version</svg>"
    assert (figures / f"{stem}.edited.svg").read_bytes() == b"an older edit"
    assert (figures / svg).read_bytes() == drawn  # drawn again, as samm draws it
    # samm's own unedited files are drawn over or kept as before: nothing else moved
    assert sorted(p.name for p in figures.glob("*.edited*")) == [f"{stem}.edited-2.svg",
                                                                  f"{stem}.edited.svg"]


def test_a_re_selection_through_the_cli_keeps_an_edited_figure(run_dir, tmp_path, capsys):
    """The issue's own case: ``samm optimize --out RUN --resume`` with another selection,
    after the user edited a kept design's figure."""
    out = tmp_path / "run"
    shutil.copytree(run_dir, out)
    assert main(["report", str(out)]) == 0
    figures = out / "figures"
    names = sorted(n for n in _manifest(figures)["figures"] if n.startswith("design-")
                   and n.endswith(".svg"))
    assert len(names) >= 2
    last = names[-1]
    (figures / last).write_bytes(b"<svg>annotated</svg>")
    capsys.readouterr()
    args = ["optimize", "--out", str(out), "--resume", "--no-progress",
            *(a for o in SMALL for a in ("--set", o)),
            "--set", 'selection.method="farthest_point"', "--set", "selection.k=1"]
    assert main(args) == 0, capsys.readouterr().err
    err = capsys.readouterr().err
    kept = [p for p in figures.iterdir() if p.read_bytes() == b"<svg>annotated</svg>"]
    assert kept, "the edited figure was deleted"
    assert f"samm: warning: {figures / last}" in err
    assert ".py:" not in err  # samm's warning is one line, no source location


def test_a_damaged_manifest_removes_nothing(copy):
    figures = copy / "figures"
    figures.mkdir()
    (figures / "mine.png").write_bytes(b"mine")
    (figures / FIGURE_MANIFEST).write_bytes(b"\x00not json")
    write_report(copy, figures=True, workers=0)
    assert (figures / "mine.png").read_bytes() == b"mine"


def _truncate(name):
    def damage(d: Path):
        p = d / name
        p.write_bytes(p.read_bytes()[:100])
    return damage


def _as_an_older_samm(damage):
    """``damage`` in a run whose summary.json records no table checksums (an older samm's):
    its tables are checked by what they read and hold."""
    def older(d: Path):
        summary = json.loads((d / "summary.json").read_text())
        del summary["tables"]
        (d / "summary.json").write_text(json.dumps(summary))
        damage(d)
    return older


def _smart_without_scores(d: Path):
    shutil.copy(d / "pareto.parquet", d / "smart.parquet")


@pytest.mark.parametrize(("damage", "says"), [
    (_truncate("summary.json"), "summary.json is not valid JSON"),
    (_truncate("manifest.json"), "manifest.json is not valid JSON"),
    (_truncate("smart.parquet"), "smart.parquet does not match its checksum in summary.json"),
    (_truncate("candidates.parquet"), "candidates.parquet does not match its checksum"),
    (_as_an_older_samm(_truncate("smart.parquet")), "smart.parquet does not read"),
    (lambda d: (d / "summary.json").write_text("[]"), "not the summary of a finished study"),
    (lambda d: (d / "summary.json").write_bytes(b"\xff\xfe\x00"), "summary.json"),
    (_smart_without_scores, "smart.parquet does not match its checksum"),
    (_as_an_older_samm(_smart_without_scores),
     "smart.parquet is damaged: it lacks the column(s) rank, score"),
    (lambda d: (d / "report.html").mkdir(), "report.html: exists and is not a file"),
    (lambda d: (d / "figures").write_text("x"), "figures: exists and is not a directory"),
])
def test_damaged_run_directories_are_one_line_errors(damage, says, copy, capsys):
    damage(copy)
    code = main(["report", str(copy)])
    _, err = capsys.readouterr()
    assert code in (1, 2)
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert says in lines[0]
    assert str(copy) in lines[0]


def _children_of(pid: int) -> list[int]:
    """PIDs of the processes whose parent is ``pid`` (Linux /proc)."""
    pids = []
    for p in Path("/proc").iterdir():
        if not p.name.isdigit():
            continue
        try:
            stat = (p / "stat").read_text()
        except OSError:
            continue
        if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
            pids.append(int(p.name))
    return pids


def _gone(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    # a zombie is gone for our purpose: it draws nothing
    try:
        return Path(f"/proc/{pid}/stat").read_text().split(") ", 1)[1].startswith("Z")
    except OSError:
        return True


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/cmdline").exists(), reason="needs Linux /proc")
def test_a_killed_report_leaves_no_worker_and_no_temporary_folder(run_dir, tmp_path):
    """The design figures drawn by a concurrent.futures process pool: killing the report
    (SIGKILL, nothing runs in it) ends its workers, and nothing is left in the temporary
    folder."""
    run = tmp_path / "run"
    shutil.copytree(run_dir, run)
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    env = {**os.environ, "PYTHONPATH": SRC, "TMPDIR": str(tmp)}
    code = ("import sys; from samm.report import write_report;"
            " write_report(sys.argv[1], workers=2)")
    parent = subprocess.Popen([sys.executable, "-c", code, str(run)], env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 120
        workers: list[int] = []
        while len(workers) < 2:
            assert parent.poll() is None, "the report ended before its workers were seen"
            assert time.monotonic() < deadline, "no workers started"
            time.sleep(0.02)
            workers = _children_of(parent.pid)
        parent.send_signal(signal.SIGKILL)
        parent.wait()
        deadline = time.monotonic() + 30
        while not all(_gone(pid) for pid in workers):
            assert time.monotonic() < deadline, f"orphan workers still running: {workers}"
            time.sleep(0.05)
        deadline = time.monotonic() + 10
        while list(tmp.iterdir()):
            assert time.monotonic() < deadline, f"left behind: {list(tmp.iterdir())}"
            time.sleep(0.05)
    finally:
        if parent.poll() is None:
            parent.kill()
            parent.wait()
        for pid in workers:
            if not _gone(pid):
                os.kill(pid, signal.SIGKILL)


def test_a_report_into_a_read_only_run_is_one_line(run_dir, tmp_path, capsys):
    from samm.report import main as report_main

    if sys.platform != "linux" or os.geteuid() != 0:
        pytest.skip("mounting a tmpfs needs root on Linux")
    mnt = tmp_path / "mnt"
    mnt.mkdir()
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=16m", "tmpfs", str(mnt)],
                       capture_output=True, text=True)
    if r.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {r.stderr.strip()}")
    try:
        shutil.copytree(run_dir, mnt / "run")
        subprocess.run(["mount", "-o", "remount,ro", str(mnt)], check=True)
        for argv in (["report", str(mnt / "run"), "--no-figures"],
                     ["report", str(mnt / "run")]):
            assert main(argv) == 1
            err = capsys.readouterr().err
            assert "Traceback" not in err
            lines = err.strip().splitlines()
            assert len(lines) == 1, err
            assert "Read-only file system" in lines[0]
            assert str(mnt / "run") in lines[0]
        assert report_main([str(mnt / "run"), "--no-figures"]) == 1
        assert "Read-only file system" in capsys.readouterr().err
    finally:
        subprocess.run(["umount", "-l", str(mnt)], capture_output=True)


@pytest.mark.slow
def test_a_second_report_reuses_the_figures_it_would_draw_the_same(copy, monkeypatch):
    from samm.plotting import design as plot_design
    from samm.plotting import maps as plot_maps
    from samm.report import figures as fg

    write_report(copy, workers=0)
    figures = copy / "figures"
    first = {p.name: (p.read_bytes(), p.stat().st_mtime_ns) for p in figures.glob("*.*g")}
    design = sorted(n for n in first if n.startswith("design-") and n.endswith(".png"))
    assert design
    assert "counts.png" in first

    def boom(*args, **kwargs):
        raise AssertionError("drawn again")

    with monkeypatch.context() as m:  # the same run, the same code: nothing is drawn
        for module, name in ((fg, "counts_figure"), (fg, "pareto_figure"),
                             (fg, "ranking_figure"), (plot_maps, "fixed_phi_figure"),
                             (plot_design, "design_figure")):
            m.setattr(module, name, boom)
        page = write_report(copy, workers=0).read_text("utf-8")
    assert {p.name: (p.read_bytes(), p.stat().st_mtime_ns)
            for p in figures.glob("*.*g")} == first
    assert page.count("data:image/png;base64,") >= len(design)

    # a damaged (or edited) file, or a figure with other inputs, is drawn again (the same bytes
    # as before for the damaged one: reusing changes nothing); the damaged file is not samm's
    # as written, so it is moved aside first, never lost (issue 30, item 1)
    (figures / design[0]).write_bytes(b"damaged")
    (figures / "counts.svg").unlink()
    with pytest.warns(FigureKeptWarning, match="edited since samm drew it; moved to"):
        write_report(copy, workers=0, shared_scale=True)
    assert (figures / design[0]).read_bytes() != b"damaged"
    aside = figures / design[0].replace(".png", ".edited.png")
    assert aside.read_bytes() == b"damaged"
    assert (figures / "counts.svg").read_bytes() == first["counts.svg"][0]
    assert (figures / "pareto.png").stat().st_mtime_ns == first["pareto.png"][1]  # reused
    if len(design) > 1:  # one colour scale for several designs: their figures change
        assert any((figures / n).read_bytes() != first[n][0] for n in design)
    write_report(copy, workers=0)  # back to each map's own scale: the first figures again
    for n in design:
        assert (figures / n).read_bytes() == first[n][0], n
