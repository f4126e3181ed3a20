"""The certificates of a run's kept designs (``samm optimize --certify``; method.md §3.5): the
table columns and summary entry, what resume and the damage policy make of them, and what the
report and the explorer show.

Oracles: ``samm certify`` on each design (the same certificate), the mechanism's own point
evaluation (a counterexample's pose breaks a condition; random poses inside a certified region
never do), the run written without the option (byte for byte), and the report's HTML text,
the figures' legends and the explorer's JSON and page as a user reads them.
"""

from __future__ import annotations

import json
import shutil
import warnings

import numpy as np
import pytest

from samm.certify import certify_design, region_boxes
from samm.certify.run import CERTIFY_COLUMNS, certify_run
from samm.cli import main
from samm.errors import ConfigError
from samm.exports.sheet import design_context
from samm.io.run import FinishedRun
from samm.io.summary import CertifySummary, RunSummary, SummaryError
from samm.runs import run_study
from samm.study import load_study

pq = pytest.importorskip("pyarrow.parquet")

HARRIS = ["workspace.h_step=0.8", "workspace.final_h_step=0.4", "design.q_step=4.4",
          "design.r_step=4.4", "selection.thresholds={area={min=4.0}}"]
FLAGS = [a for o in HARRIS for a in ("--set", o)]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """The same study run three times over: as written (no option), certified over the inner
    region, and certified over the cells (where a limit usually breaks: counterexamples)."""
    root = tmp_path_factory.mktemp("certify-run")
    plain = root / "plain"
    run_study(load_study(overrides=HARRIS), plain, progress=False)
    inner, cells = root / "inner", root / "cells"
    shutil.copytree(plain, inner)
    shutil.copytree(plain, cells)
    certify_run(inner, region="inner")
    certify_run(cells, region="cells")
    return plain, inner, cells


def _table(path):
    return pq.read_table(path / "smart.parquet")


def test_columns_and_summary(runs):
    plain, inner, _ = runs
    run = FinishedRun(inner)  # the tables' checksums were written again: it reads
    smart = run.smart_table()
    cert = run.summary.certify
    assert isinstance(cert, CertifySummary)
    assert cert.region == "inner"
    assert len(cert.designs) == len(smart["rank"]) > 0
    for i, d in enumerate(cert.designs):
        assert (d["rank"], d["design_id"], d["workspace"]) == (
            int(smart["rank"][i]), int(smart["design_id"][i]), int(smart["workspace"][i]))
        assert smart["certified"][i] == d["status"]
        frac = smart["certify_undecided_fraction"][i]
        assert (np.isnan(frac) if d["undecided_fraction"] is None
                else frac == d["undecided_fraction"])
    assert "certified" in set(smart["certified"])
    # the other columns are the run's own, value for value and in order
    before, after = _table(plain), _table(inner)
    assert after.column_names == [*before.column_names, *CERTIFY_COLUMNS]
    assert after.select(before.column_names).equals(before)
    for name in ("candidates.parquet", "pareto.parquet", "manifest.json"):
        assert (inner / name).read_bytes() == (plain / name).read_bytes()
    a = json.loads((plain / "summary.json").read_text())
    b = json.loads((inner / "summary.json").read_text())
    assert list(b) == [*(k for k in a if k != "tables"), "certify", "tables"]
    assert {k: v for k, v in b.items() if k not in ("certify", "tables")} == \
        {k: v for k, v in a.items() if k != "tables"}
    assert b["tables"]["pareto"] == a["tables"]["pareto"]
    assert b["tables"]["smart"] != a["tables"]["smart"]
    assert RunSummary.from_json(b).to_json() == b  # round trip


def test_each_certificate_is_samm_certify_s(runs):
    """Each design's first (best-ranked) row has the certificate ``samm certify`` gives it."""
    _, inner, _ = runs
    cert = FinishedRun(inner).summary.certify
    seen = set()
    for d in cert.designs:
        if d["design_id"] in seen or d["status"] == "unavailable":
            continue
        seen.add(d["design_id"])
        again = certify_design(inner, d["design_id"], region="inner")
        assert {k: again[k] for k in ("status", "undecided_fraction", "boxes",
                                      "counterexample")} == \
            {k: d[k] for k in ("status", "undecided_fraction", "boxes", "counterexample")}


def _violates(mech, sign, threshold, poses):
    ok, w = mech.reachable_manipulability(poses)
    return ~ok | ~(sign * w >= threshold)


def test_certified_regions_sampled_and_counterexamples_real(runs, rng):
    """Random poses inside a certified region never break a condition (20,000 a design);
    every counterexample's pose does, by the mechanism's own evaluation."""
    _, inner, cells = runs
    counters = 0
    for path, region in ((inner, "inner"), (cells, "cells")):
        for d in FinishedRun(path).summary.certify.designs:
            if d["status"] not in ("certified", "counterexample"):
                continue
            ctx = design_context(path, d["design_id"])
            smart_rows = FinishedRun(path).table("smart")
            r = int(np.flatnonzero(np.asarray(smart_rows["rank"]) == d["rank"])[0])
            ws = ctx.ev.workspaces
            same = np.flatnonzero(ws.sign == smart_rows["sign"][r])
            j = int(same[np.argmin(np.hypot(ws.centroid_x[same] - smart_rows["centroid_x"][r],
                                            ws.centroid_y[same] - smart_rows["centroid_y"][r]))])
            sign, t = float(ws.sign[j]), float(ctx.ev.settings.threshold)
            if d["status"] == "counterexample":
                counters += 1
                p = d["counterexample"]["pose"]
                pose = np.array([[p["x"], p["y"], np.radians(p["phi"])]])
                assert _violates(ctx.mech, sign, t, pose).all()
                continue
            if region != "inner":
                continue
            lo, hi = region_boxes(ctx.ev, int(ws.label[j]), "inner")
            k = rng.integers(0, len(lo), 20_000)
            pts = lo[k] + rng.random((len(k), lo.shape[1])) * (hi[k] - lo[k])
            assert not _violates(ctx.mech, sign, t, pts).any()
    assert counters >= 1  # the cells reach past the outermost points: a limit breaks there


def test_resume_with_and_without_certify(runs, tmp_path, capsys):
    """A certified run resumes: without --certify, its smart table and summary are the plain
    run's again (byte for byte, timings aside); with it, the certificates come back."""
    plain, inner, _ = runs
    again = tmp_path / "again"
    shutil.copytree(inner, again)
    assert main(["optimize", *FLAGS, "--out", str(again), "--resume", "--no-report",
                 "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert "certify" not in doc
    assert (again / "smart.parquet").read_bytes() == (plain / "smart.parquet").read_bytes()
    assert main(["optimize", *FLAGS, "--out", str(again), "--resume", "--no-report",
                 "--certify"]) == 0
    text = capsys.readouterr().out
    assert "certified (inner region, " in text
    statuses = [d["status"] for d in FinishedRun(again).summary.certify.designs]
    assert statuses == [d["status"] for d in FinishedRun(inner).summary.certify.designs]
    assert main(["optimize", *FLAGS, "--out", str(again), "--resume", "--certify", "disc"]) == 2
    assert "argument --certify: invalid choice: 'disc'" in capsys.readouterr().err


def test_a_damaged_certified_table_is_refused(runs, tmp_path):
    from samm.io.store import RunDirectoryError

    _, inner, _ = runs
    bad = tmp_path / "bad"
    shutil.copytree(inner, bad)
    data = bytearray((bad / "smart.parquet").read_bytes())
    data[len(data) // 2] ^= 0xFF
    (bad / "smart.parquet").write_bytes(bytes(data))
    with pytest.raises(RunDirectoryError, match="smart"):
        FinishedRun(bad).table("smart")


def test_unknown_region_and_bad_summary(runs):
    with pytest.raises(ConfigError, match="region = 'disc'"):
        certify_run(runs[1], region="disc")
    doc = json.loads((runs[1] / "summary.json").read_text())
    doc["certify"]["designs"][0]["status"] = "proved"
    with pytest.raises(SummaryError, match=r"certify\.designs\[0\]\.status = 'proved'"):
        RunSummary.from_json(doc)


# ----------------------------------------------------------------------------- the report
@pytest.fixture(scope="module")
def reports(runs):
    from samm.report import write_report

    plain, _, cells = runs
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return write_report(plain).read_text(), write_report(cells).read_text()


def test_report_badges(runs, reports):
    plain_html, html = reports
    assert "certified-badge" not in plain_html
    assert "--certify" not in plain_html
    cert = FinishedRun(runs[2]).summary.certify
    text = {"certified": "certified", "counterexample": "counterexample",
            "undecided": "undecided", "unavailable": "not certified"}
    for d in cert.designs:
        card = html.split(f'<div class="card" id="design-{d["rank"]}">', 1)[1].split("</h3>")[0]
        assert f">{text[d['status']]}" in card, (d["rank"], card)
    ranked = html.split("Ratio to the best, trade-off score and rank", 1)[1]
    assert "<th>certified</th>" in ranked
    assert ranked.count('class="certified-badge"') == len(cert.designs)


def test_figures_mark_the_counterexample(runs):
    from samm.plotting import plot_evaluation
    from samm.plotting.design import design_figure

    _, _, cells = runs
    d = next(d for d in FinishedRun(cells).summary.certify.designs
             if d["status"] == "counterexample")
    ctx = design_context(cells, d["design_id"])
    pose = d["counterexample"]["pose"]
    want = (f"counterexample: x = {pose['x']:.4g}, y = {pose['y']:.4g},"
            f" φ = {pose['phi']:.4g}°")
    fig = design_figure(ctx.ev, ctx.j, counterexample=pose)
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert labels == [want]
    (x, y), = fig.axes[0].lines[-1].get_xydata()
    assert (x, y) == (pose["x"], pose["y"])
    labels = [t.get_text() for t in plot_evaluation(ctx.ev, counterexample=pose)
              .axes[0].get_legend().get_texts()]
    assert want in labels
    assert fig.axes[0].get_legend() is not None
    assert design_figure(ctx.ev, ctx.j).axes[0].get_legend() is None  # none without


# --------------------------------------------------------------------------- the explorer
def test_explorer_api(runs):
    pytest.importorskip("fastapi")
    pytest.importorskip("httpx")
    with warnings.catch_warnings():  # starlette 1.x asks for httpx2 over httpx; either works
        warnings.filterwarnings("ignore", message=".*httpx")
        from fastapi.testclient import TestClient

    from samm.explorer import create_app

    plain, _, cells = runs
    cert = FinishedRun(cells).summary.certify
    with TestClient(create_app(cells)) as client:
        assert client.get("/api/run").json()["summary"]["certify"]["region"] == "cells"
        d = cert.designs[0]
        doc = client.get(f"/api/design/{d['design_id']}").json()
        assert doc["certificates"] == [json.loads(json.dumps(e)) for e in cert.designs
                                       if e["design_id"] == d["design_id"]]
    with TestClient(create_app(plain)) as client:
        assert "certify" not in client.get("/api/run").json()["summary"]
        assert "certificates" not in client.get(f"/api/design/{d['design_id']}").json()


@pytest.mark.slow
def test_explorer_page_shows_the_badge(runs):
    """Chromium: the design panel of the top-ranked row shows its certificate's badge."""
    from _tools import chromium

    sync_api = pytest.importorskip("playwright.sync_api")
    pytest.importorskip("uvicorn")
    exe = chromium()
    if exe is None:
        pytest.skip("no Chromium binary (apt-get install chromium, or set SAMM_CHROMIUM)")
    from samm.explorer.server import serve_background

    _, _, cells = runs
    first = FinishedRun(cells).summary.certify.designs[0]
    want = {"certified": "certified", "counterexample": "counterexample",
            "unavailable": "not certified"}.get(first["status"], "undecided")
    with serve_background(cells) as srv, sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=exe, args=["--no-sandbox", "--disable-gpu"])
        page = browser.new_page()
        page.set_default_timeout(20_000)
        page.goto(srv.url)
        page.locator("#ranking tbody tr[data-row]").first.click()
        badge = page.locator("#detail .card .certified-badge").first
        sync_api.expect(badge).to_contain_text(want)
        assert first["status"] in badge.get_attribute("class")
        browser.close()
