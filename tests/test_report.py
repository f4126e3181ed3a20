"""The study report: a self-contained HTML page with its figures, from a real (small) run."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pyarrow.parquet as pq
import pytest

from _tools import chromium, require_or_skip
from samm.io.store import RunDirectoryError
from samm.report import empty_reason, load_run, main, write_report
from samm.report.html import SECTIONS
from samm.runs import run_study
from samm.study import load_study

SMALL = ["workspace.h_step=0.8", "workspace.final_h_step=0.4", "design.q_step=2.2",
         "design.r_step=4.4", "selection.thresholds={area={min=4.0}}"]
SECTION_IDS = [sid for sid, _ in SECTIONS]
assert set(SECTION_IDS) >= {"settings", "counts", "pareto", "designs", "characteristics",
                            "fixed-phi-map"}


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("report") / "run"
    run_study(load_study(overrides=SMALL), out, progress=False)
    return out


@pytest.fixture(scope="module")
def report(run_dir):
    return write_report(run_dir)


@pytest.fixture(scope="module")
def page(report):
    return report.read_text("utf-8")


@pytest.fixture(scope="module")
def empty_run(tmp_path_factory):
    """A study whose thresholds nothing passes, with markup in its name and description."""
    out = tmp_path_factory.mktemp("report-empty") / "run"
    overrides = [*SMALL[:-1], "selection.thresholds={area={min=1e6}}",
                 'name="<script>alert(1)</script> & co"',
                 'description="a <b>bold</b> & \\"quoted\\" study"']
    run_study(load_study(overrides=overrides), out, progress=False)
    return out


def _smart(run_dir):
    t = pq.read_table(run_dir / "smart.parquet")
    return {n: t.column(n).to_numpy() for n in t.column_names}


def _assert_not_blank(image) -> None:
    """Many distinct colours, and more than a sliver of the image is not white."""
    rgb = np.asarray(image)[..., :3]
    if rgb.dtype != np.uint8:
        rgb = np.round(rgb * 255).astype(np.uint8)
    packed = (rgb[..., 0].astype(np.uint32) << 16) | (rgb[..., 1].astype(np.uint32) << 8) \
        | rgb[..., 2]
    assert len(np.unique(packed)) > 50
    assert np.any(rgb < 245, axis=-1).mean() > 0.01


def _chromium_screenshot(html_path, tmp_path):
    exe = chromium()
    if exe is None:
        require_or_skip("chromium is not installed (apt-get install chromium); CI installs it")
    shot = tmp_path / "shot.png"
    cmd = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
           "--disable-component-update", "--disable-sync", "--no-first-run",
           "--hide-scrollbars", f"--user-data-dir={tmp_path / 'profile'}",
           f"--screenshot={shot}", "--window-size=1280,4000", html_path.resolve().as_uri()]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert shot.exists(), f"no screenshot (exit {proc.returncode}): {proc.stderr[-2000:]}"
    import matplotlib.image as mpimg

    return mpimg.imread(shot)


# ----------------------------------------------------------------------------------------------
def test_page_has_every_section_and_a_table_of_contents(page):
    assert page.startswith("<!DOCTYPE html>")
    for sid in SECTION_IDS:
        assert f'<section id="{sid}">' in page
        assert f'href="#{sid}"' in page


def test_page_is_offline_and_scriptless(page):
    assert not re.search(r"https?://", page)
    assert "<script" not in page.lower()
    assert "<link" not in page.lower()
    assert "@import" not in page
    assert "url(" not in page
    for src in re.findall(r'src="([^"]*)"', page):
        assert src.startswith("data:image/png;base64,")
    for href in re.findall(r'href="([^"]*)"', page):
        assert href.startswith("#") or href.startswith("figures/"), href


def test_page_names_counts_timings_and_the_thesis(page, run_dir):
    summary = json.loads((run_dir / "summary.json").read_text())
    for key in ("designs", "workspaces", "post_threshold", "pareto", "smart"):
        assert f"{summary['counts'][key]:,}" in page
    for thesis in ("6,657", "21,520", "601", "72", "8 h"):
        assert thesis in page
    assert "thesis (Harris 2010)" in page
    for label in ("sweep", "selection", "final re-mapping", "total"):
        assert label in page


def test_every_kept_design_is_drawn_and_tabulated(page, run_dir):
    smart = _smart(run_dir)
    assert len(smart["design_id"]) > 0
    for rank, d in zip(smart["rank"], smart["design_id"], strict=True):
        assert f'id="design-{rank}"' in page
        assert f"design {d}" in page
        assert (run_dir / "figures" / f"design-{rank:02d}-{d}.png").exists()
    top = int(np.argmin(smart["rank"]))
    assert f"{smart['final_area'][top]:.4g}" in page
    assert (run_dir / "figures" / f"fixed-phi-{smart['design_id'][top]}.svg").exists()


def test_a_run_without_the_force_layer_has_no_force_figure(page, run_dir):
    """(tests/test_report_force.py: a run with it has one per kept design.)"""
    assert not list((run_dir / "figures").glob("force-*"))
    assert "force polygon" not in page
    assert "isotropic force" not in page


def test_every_figure_is_written_embedded_and_not_blank(page, run_dir):
    import matplotlib.image as mpimg

    folder = run_dir / "figures"
    pngs = sorted(folder.glob("*.png"))
    svgs = sorted(folder.glob("*.svg"))
    assert {p.stem for p in pngs} == {p.stem for p in svgs}
    assert {"counts", "pareto", "ranking"} <= {p.stem for p in pngs}
    assert len(re.findall(r'src="data:image/png;base64,', page)) == len(pngs)
    for p in pngs:
        assert p.stat().st_size > 1000
        _assert_not_blank(mpimg.imread(p))
        assert f'href="figures/{p.name}"' in page
    svg_ns = "{http://www.w3.org/2000/svg}"
    for p in svgs:
        root = ET.parse(p).getroot()
        assert root.tag == f"{svg_ns}svg"
        assert len(root.findall(f".//{svg_ns}path")) > 10, p.name


@pytest.mark.slow  # drives Chromium
def test_the_page_renders_in_headless_chromium(report, tmp_path):
    _assert_not_blank(_chromium_screenshot(report, tmp_path))


@pytest.mark.slow
def test_figures_are_the_same_drawn_in_one_process(run_dir, report, tmp_path):
    copy = tmp_path / "run"
    shutil.copytree(run_dir, copy)
    for p in (copy / "figures").iterdir():
        p.unlink()
    write_report(copy, workers=0)
    for p in sorted((run_dir / "figures").glob("design-*.png")):
        assert (copy / "figures" / p.name).read_bytes() == p.read_bytes(), p.name


@pytest.mark.slow
def test_a_process_pool_draws_the_same_figures(run_dir, report, tmp_path):
    """workers=2: the design figures drawn by a concurrent.futures pool are byte for byte
    those drawn in this process."""
    from samm.report._render import default_workers

    assert default_workers(3) == 0  # too few figures to pay for a worker's start
    copies = {}
    for w in (0, 2):
        copies[w] = tmp_path / f"run-{w}"
        shutil.copytree(run_dir, copies[w], ignore=shutil.ignore_patterns("figures"))
        write_report(copies[w], workers=w)
    names = sorted(p.name for p in (copies[0] / "figures").glob("design-*"))
    assert names
    assert names == sorted(p.name for p in (copies[2] / "figures").glob("design-*"))
    for name in names:
        assert (copies[2] / "figures" / name).read_bytes() == \
            (copies[0] / "figures" / name).read_bytes(), name


@pytest.mark.slow  # drives Chromium
def test_an_empty_reduced_set_still_renders_and_says_why(empty_run, tmp_path):
    path = write_report(empty_run)
    page = path.read_text("utf-8")
    for sid in SECTION_IDS:
        assert f'<section id="{sid}">' in page
    assert 'id="empty-reason"' in page
    assert "The thresholds emptied the set" in page
    assert "area ≥ 1,000,000 in²" in page
    assert not re.search(r"https?://", page)
    # study strings are escaped
    assert "<script>" not in page
    assert "<b>bold</b>" not in page
    assert "&lt;script&gt;alert(1)&lt;/script&gt; &amp; co" in page
    assert "a &lt;b&gt;bold&lt;/b&gt; &amp; &quot;quoted&quot; study" in page
    assert (empty_run / "figures" / "pareto.png").exists()
    assert not list((empty_run / "figures").glob("design-*"))
    _assert_not_blank(_chromium_screenshot(path, tmp_path))


def _set_unit(run_dir, unit: str) -> None:
    """Make a run's study state ``unit`` (the labels follow the run's unit, not a flag)."""
    from samm.io.store import study_hash

    manifest = json.loads((run_dir / "manifest.json").read_text())
    manifest["study"]["unit"] = unit
    manifest["study_hash"] = study_hash(manifest["study"])
    (run_dir / "manifest.json").write_text(json.dumps(manifest))
    summary = json.loads((run_dir / "summary.json").read_text())
    summary["unit"] = unit
    (run_dir / "summary.json").write_text(json.dumps(summary))


def test_without_figures(empty_run, tmp_path):
    copy = tmp_path / "run"
    shutil.copytree(empty_run, copy, ignore=shutil.ignore_patterns("figures", "report.html"))
    _set_unit(copy, "mm")
    path = write_report(copy, figures=False)
    page = path.read_text("utf-8")
    assert not (copy / "figures").exists()
    assert "data:image" not in page
    assert "mm²" in page


@pytest.mark.parametrize(
    ("counts", "final_area", "words"),
    [
        ({"designs": 0, "workspaces": 0, "post_threshold": 0, "pareto": 0, "smart": 0}, [],
         "design space is empty"),
        ({"designs": 9, "workspaces": 0, "post_threshold": 0, "pareto": 0, "smart": 0}, [],
         "The sweep emptied the set"),
        ({"designs": 9, "workspaces": 5, "post_threshold": 0, "pareto": 0, "smart": 0}, [],
         "The thresholds emptied the set"),
        ({"designs": 9, "workspaces": 5, "post_threshold": 3, "pareto": 2, "smart": 2},
         [np.nan, np.nan], "The final re-mapping emptied the set"),
        ({"designs": 9, "workspaces": 5, "post_threshold": 3, "pareto": 2, "smart": 2},
         [1.0, np.nan], None),
    ],
)
def test_empty_reason_names_the_stage(counts, final_area, words):
    from samm.io.summary import Counts, RunSummary, Timings
    from samm.report._data import RunData

    summary = RunSummary(study="t", unit=None, counts=Counts(**counts),
                         timings=Timings(0.0, 0.0, 0.0, 0.0, 0.0),
                         selection={"thresholds": {"area": {"min": 5.0}}},
                         sweep_step=0.5, final_step=0.3)
    smart = {"design_id": np.arange(len(final_area)), "final_area": np.array(final_area)}
    run = RunData(None, {}, summary, None, {"design_id": np.arange(0)}, {}, smart)
    reason = empty_reason(run)
    if words is None:
        assert reason is None
    else:
        assert words in reason


def test_a_directory_without_a_finished_study_is_an_error(tmp_path, capsys):
    with pytest.raises(RunDirectoryError, match="does not exist"):
        write_report(tmp_path / "missing")
    (tmp_path / "half").mkdir()
    with pytest.raises(RunDirectoryError, match=r"no manifest\.json"):
        load_run(tmp_path / "half")
    assert main([str(tmp_path / "half")]) == 1
    assert "no manifest.json" in capsys.readouterr().err


def test_main_prints_the_page(empty_run, capsys):
    assert main([str(empty_run), "--no-figures"]) == 0
    assert capsys.readouterr().out.strip() == str(empty_run / "report.html")


def test_importing_the_report_draws_nothing():
    code = ("import sys, samm, samm.report; "
            "assert 'matplotlib' not in sys.modules, 'matplotlib imported'")
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120)


@pytest.mark.slow
def test_cli_report_and_optimize_write_the_page(empty_run, tmp_path, capsys):
    from samm.cli import main as samm_main

    assert samm_main(["report", str(empty_run), "--no-figures"]) == 0
    assert capsys.readouterr().out.strip() == str(empty_run / "report.html")
    # a missing path is a usage error, exit 2 like argparse's (issue 17: consistent exit codes)
    assert samm_main(["report", str(tmp_path / "missing")]) == 2
    small = [a for o in SMALL for a in ("--set", o)]
    out = tmp_path / "run"
    assert samm_main(["optimize", *small, "--out", str(out), "--no-progress"]) == 0
    assert f"report: {out / 'report.html'}" in capsys.readouterr().out
    assert (out / "report.html").exists()
    out2 = tmp_path / "run2"
    assert samm_main(["optimize", *small, "--out", str(out2), "--no-progress",
                      "--no-report"]) == 0
    assert not (out2 / "report.html").exists()


@pytest.mark.slow
def test_the_report_reads_the_stored_final_maps_and_draws_the_same_without_them(
        run_dir, report, tmp_path, monkeypatch):
    """Issue 32: the kept designs' final maps come from RUN/final/ (what the run stored), no
    design mapped again; with those files gone the report maps them and writes the same
    page and figure files, byte for byte."""
    import samm.analysis.evaluation as evaluation

    stored = sorted(p.name for p in (run_dir / "final").glob("design-*.npz"))
    assert stored
    calls = []
    real = evaluation.evaluate
    monkeypatch.setattr(evaluation, "evaluate",
                        lambda *a, **k: calls.append(a) or real(*a, **k))
    copies = {}
    for kept in (True, False):
        copies[kept] = tmp_path / ("kept" if kept else "gone") / "run"  # one name on the page
        shutil.copytree(run_dir, copies[kept],
                        ignore=shutil.ignore_patterns("figures", "report.html",
                                                      *(() if kept else ("final",))))
        calls.clear()
        write_report(copies[kept], workers=0)
        assert bool(calls) is not kept, (kept, len(calls))
    # without final/: each kept design mapped once, and the top one again by the datasheet
    # (samm.exports.sheet.design_context, which reads final/ too)
    assert len(calls) == len(stored) + 1
    page = {k: re.sub(r"written \d{4}-\d\d-\d\d \d\d:\d\d", "written (when)",
                      (c / "report.html").read_text("utf-8")) for k, c in copies.items()}
    assert page[True] == page[False]
    names = sorted(p.name for p in (copies[True] / "figures").iterdir())
    assert names == sorted(p.name for p in (copies[False] / "figures").iterdir())
    for name in names:
        if name.startswith("."):
            continue  # the manifest: its keys pickle the evaluations, not the files
        assert (copies[True] / "figures" / name).read_bytes() == \
            (copies[False] / "figures" / name).read_bytes(), name
