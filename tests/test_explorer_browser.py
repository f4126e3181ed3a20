"""The design explorer end to end: a real uvicorn server, Chromium driven by Playwright.

Skipped when Playwright's Python package or a Chromium binary is missing (CI installs both:
``pip install playwright`` and Debian's ``chromium``; ``playwright install`` is never needed),
and then before the study is run or a browser launched. ``SAMM_REQUIRE_BROWSER=1`` (CI) turns the
skip into a failure; ``SAMM_NO_BROWSER=1`` hides an installed Chromium, to check the skip.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from _tools import chromium, require_or_skip

pytest.importorskip("fastapi", reason="the explorer needs fastapi (pip install samm[explore])")
pytest.importorskip("uvicorn", reason="the explorer needs uvicorn (pip install samm[explore])")
pytest.importorskip("pyarrow")
try:
    from playwright import sync_api
except ImportError:  # skipped below, or a failure under SAMM_REQUIRE_BROWSER=1
    sync_api = None

CHROMIUM = chromium()
pytestmark = pytest.mark.slow  # a server over a fresh run, and a browser


@pytest.fixture(scope="module", autouse=True)
def _needs_a_browser():
    """Skip (or, under SAMM_REQUIRE_BROWSER=1, fail) before any other fixture of this module.

    Module-scoped and autouse, so it runs before the module-scoped ``server`` and ``browser``
    fixtures: on a machine without Chromium nothing is launched or computed, the tests skip.
    """
    if sync_api is None:
        require_or_skip("Playwright is not installed (pip install playwright)")
    if CHROMIUM is None:
        require_or_skip("no Chromium binary (apt-get install chromium, or set SAMM_CHROMIUM)")


ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"]
# The objectives and normalization these tests check are pinned here, not taken from the preset.
SMALL = ["workspace.h_step=0.8", "design.q_step=2.2", "design.r_step=4.4",
         'selection.objectives=["area:max", "compactness:min", "mean:max", "std:min"]',
         "selection.normalize=true"]
TIMEOUT_MS = 20_000


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    from samm.explorer.server import serve_background
    from samm.runs import run_study
    from samm.study import load_study

    out = tmp_path_factory.mktemp("explorer-browser") / "run"
    run_study(load_study(overrides=SMALL), out, progress=False)
    with serve_background(out) as srv:
        yield srv


@pytest.fixture(scope="module")
def browser():
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        yield b
        b.close()


def _open(browser, server, *, width=1400, height=1000, fragment="", run_info=None):
    """A new browser context and its page on the explorer (``fragment``: the URL's ``#...``;
    ``run_info``: the answer to ``/api/run`` in place of the server's), once the ranking is
    shown; with the lists its JS errors and any requests that left the local server are
    appended to."""
    context = browser.new_context(viewport={"width": width, "height": height},
                                  accept_downloads=True)
    page = context.new_page()
    page.set_default_timeout(TIMEOUT_MS)
    errors: list[str] = []
    page.on("pageerror", lambda exc: errors.append(str(exc)))
    page.on("console", lambda msg: errors.append(msg.text) if msg.type == "error"
            and "status of 422" not in msg.text else None)  # 422: a bad value, on purpose
    outside: list[str] = []
    page.on("request", lambda req: outside.append(req.url)
            if not req.url.startswith((server.url, "data:")) else None)
    if run_info is not None:
        page.route("**/api/run", lambda route: route.fulfill(
            status=200, content_type="application/json", body=json.dumps(run_info)))
    page.goto(server.url + fragment)
    page.locator("#ranking tbody tr[data-row]").first.wait_for()
    return context, page, errors, outside


@pytest.fixture
def page(browser, server):
    context, page, errors, outside = _open(browser, server)
    yield page
    assert errors == [], errors
    assert outside == [], f"requests that left the local server: {outside}"
    context.close()


def _count(page, which: str) -> int:
    return int(page.locator(f"#count-{which}").inner_text().split()[0])


def test_a_threshold_changes_the_sets_and_the_table(page, server):
    import httpx

    before_post = _count(page, "post")
    before_table = page.locator("#ranking tbody").inner_text()
    area_min = page.locator("input.thr-min[data-name='area']")
    assert area_min.input_value() == "17.28"  # the run's threshold
    area_min.fill("30")
    area_min.press("Enter")
    sync_api.expect(page.locator("#count-post")).not_to_have_text(f"{before_post} after"
                                                                  " thresholds")
    expected = httpx.post(server.url + "api/select", timeout=10,
                          json={"thresholds": {"area": {"min": 30}}}).json()
    sync_api.expect(page.locator("#count-post")).to_have_text(
        f"{expected['counts']['post_threshold']} after thresholds")
    assert _count(page, "smart") == expected["counts"]["smart"]
    rows = page.locator("#ranking tbody tr[data-row]")
    sync_api.expect(rows).to_have_count(len(expected["ranking"]))
    assert page.locator("#ranking tbody").inner_text() != before_table
    shown = [int(rows.nth(i).get_attribute("data-row")) for i in range(rows.count())]
    assert shown == [r["row"] for r in expected["ranking"]]
    # a bad value: the server's message is shown, nothing breaks
    page.locator("input.thr-max[data-name='area']").fill("10")
    page.locator("input.thr-max[data-name='area']").press("Enter")
    sync_api.expect(page.locator("#error")).to_contain_text("min 30 > max 10")
    page.locator("#reset").click()
    sync_api.expect(page.locator("#error")).to_be_hidden()
    sync_api.expect(page.locator("#count-post")).to_have_text(f"{before_post} after thresholds")


def test_hover_and_click_a_point_shows_its_map(page, tmp_path):
    point = page.locator("svg.plot .smart path").first
    point.hover()
    tooltip = page.locator("#tooltip")
    sync_api.expect(tooltip).to_be_visible()
    sync_api.expect(tooltip).to_contain_text("design")
    sync_api.expect(tooltip).to_contain_text("in the reduced set")
    point.click()
    card = page.locator("#detail .card").first
    img = card.locator("img.figure.loaded")
    img.wait_for()
    assert img.evaluate("i => i.naturalWidth") > 100
    design = card.get_attribute("data-design")
    assert img.get_attribute("src") == f"/api/design/{design}/figure.png"
    sync_api.expect(card.locator("caption").first).to_have_text("[mechanism]")
    sync_api.expect(page.locator("#ranking tr.selected")).to_have_count(1)
    # a second design, shift-clicked: side by side, with the comparison table
    page.locator("svg.plot .smart path").nth(2).click(modifiers=["Shift"])
    sync_api.expect(page.locator("#detail .card")).to_have_count(2)
    page.locator("#detail .card").nth(1).locator("img.figure.loaded").wait_for()
    sync_api.expect(page.locator("#compare table")).to_contain_text("A: design")
    shot = os.environ.get("SAMM_EXPLORER_SCREENSHOT") or tmp_path / "explorer.png"
    page.screenshot(path=str(shot), full_page=True)  # to look at: SAMM_EXPLORER_SCREENSHOT=F


def test_export_the_design_and_evaluate_it(page, tmp_path):
    page.locator("#ranking tbody tr[data-row]").first.click()
    card = page.locator("#detail .card").first
    design = card.get_attribute("data-design")
    with page.expect_download() as info:
        card.locator("a.export").click()
    download = info.value
    assert download.suggested_filename == f"harris2010-design-{design}.toml"
    path = tmp_path / download.suggested_filename
    download.save_as(path)
    assert "[mechanism]" in path.read_text()
    done = subprocess.run([sys.executable, "-m", "samm", "evaluate", str(path), "--json",
                           "--step", "0.8"], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)
    assert len(result["workspaces"]) >= 1


def test_export_the_drawing_from_a_card(page, tmp_path):
    import xml.etree.ElementTree as ET
    import zipfile

    page.locator("#ranking tbody tr[data-row]").first.click()
    card = page.locator("#detail .card").first
    design = card.get_attribute("data-design")
    with page.expect_download() as info:
        card.locator("a.export-drawing").click()
    download = info.value
    assert download.suggested_filename == f"harris2010-design-{design}-export.zip"
    path = tmp_path / download.suggested_filename
    download.save_as(path)
    z = zipfile.ZipFile(path)
    assert f"design-{design}.svg" in z.namelist()
    root = ET.fromstring(z.read(f"design-{design}.svg"))
    assert root.get("data-unit") == "in"
    sheet = json.loads(z.read(f"design-{design}.json"))
    assert sheet["design_id"] == int(design)


def test_shift_click_selects_no_text(page):
    rows = page.locator("#ranking tbody tr[data-row]")
    rows.nth(0).click()
    rows.nth(2).click(modifiers=["Shift"])
    sync_api.expect(page.locator("#detail .card")).to_have_count(2)
    assert page.evaluate("window.getSelection().toString()") == ""
    page.locator("#run-result tbody tr").nth(1).click(modifiers=["Shift"])
    assert page.evaluate("window.getSelection().toString()") == ""


def test_the_reduced_set_downloads_as_csv(page, server, tmp_path):
    import csv

    import httpx

    with page.expect_download() as info:
        page.locator("#export-csv").click()
    download = info.value
    assert download.suggested_filename == "harris2010-reduced-set.csv"
    path = tmp_path / "set.csv"
    download.save_as(path)
    rows = list(csv.DictReader(path.read_text().splitlines()))
    expected = httpx.post(server.url + "api/select", timeout=10, json={}).json()
    assert [int(r["design_id"]) for r in rows] == [r["design_id"] for r in
                                                   expected["ranking"]]
    assert [int(r["rank"]) for r in rows] == [r["rank"] for r in expected["ranking"]]
    head = list(rows[0])
    assert "area (in²)" in head
    assert "mean (in)" in head
    assert "ratio_area" in head
    cand = httpx.get(server.url + "api/candidates", timeout=10).json()["columns"]
    for r, e in zip(rows, expected["ranking"], strict=True):
        assert float(r["area (in²)"]) == pytest.approx(cand["area"][e["row"]])
        assert float(r["ratio_area"]) == pytest.approx(e["ratios"]["area"])


def test_the_exported_study_carries_the_tuned_selection(page, tmp_path):
    import tomllib

    area_min = page.locator("input.thr-min[data-name='area']")
    area_min.fill("25")
    area_min.press("Enter")
    sync_api.expect(page.locator("#count-post")).not_to_have_text("")
    normalize = page.locator("#normalize")
    assert normalize.is_checked()  # the run's setting
    normalize.uncheck()
    page.wait_for_timeout(500)
    page.locator("#ranking tbody tr[data-row]").first.click()
    card = page.locator("#detail .card").first
    with page.expect_download() as info:
        card.locator("a.export").click()
    path = tmp_path / "tuned.toml"
    info.value.save_as(path)
    study = tomllib.loads(path.read_text())
    assert study["selection"]["thresholds"]["area"]["min"] == 25
    assert study["selection"]["normalize"] is False
    assert "the one set in the explorer" in path.read_text()


def test_every_label_on_the_page_is_the_servers(browser, server):
    """The page keeps no labels of its own: relabel every characteristic in /api/run's answer
    and the page shows the new labels, and none of the registry's."""
    import httpx

    from samm.workspaces.characteristics import CHARACTERISTICS

    info = httpx.get(server.url + "api/run", timeout=10).json()
    for name, c in info["characteristic_info"].items():
        c.update(label=f"L-{name}", unit="furlong", axis_label=f"L-{name} (furlong)",
                 header=f"H-{name}")
    context, page, _, _ = _open(browser, server, run_info=info)
    cells = page.locator("#thresholds tbody tr td:first-child")
    assert [cells.nth(i).inner_text() for i in range(cells.count())] == [
        f"L-{name} (furlong)" for name in info["characteristics"]]
    labels = [t.text_content() for t in page.locator("svg.plot text.label").all()]
    assert "L-area (furlong; larger is better) →" in labels
    assert "L-compactness (furlong; smaller is better)" in labels
    options = page.locator("select.obj-name").first.locator("option")
    first = info["characteristics"][0]
    assert options.first.inner_text() == f"H-{first}"
    assert options.first.get_attribute("title") == f"L-{first} (furlong)"
    page.locator("#ranking tbody tr[data-row]").first.click()
    card = page.locator("#detail .card").first
    card.locator("table.small th", has_text="H-area").first.wait_for()
    text = page.locator("body").inner_text()
    for c in CHARACTERISTICS:
        if c.symbol or "|ω|" in c.label:
            assert c.label not in text, c.label
    context.close()


# ----------------------------------------------------------------------------------------------
# Axes, zoom and pan, parallel coordinates, state in the URL, explanations, layout (issue 17)
# ----------------------------------------------------------------------------------------------
PLOT = {"w": 360, "h": 270, "l": 58, "r": 12, "t": 14, "b": 42}  # app.js's PLOT: the SVG frame


def _padded(values):
    """app.js's extent(): the finite values' range padded by 4 % on each side."""
    v = np.asarray([x for x in values if x is not None], dtype=float)
    v = v[np.isfinite(v)]
    lo, hi = float(v.min()), float(v.max())
    pad = 0.04 * (hi - lo)
    return lo - pad, hi + pad


def _fragment(page) -> dict:
    from urllib.parse import parse_qs, urlsplit

    return {k: v[0] for k, v in parse_qs(urlsplit(page.url).fragment).items()}


def _zoom(page, plot=0):
    """The view [x0, x1, y0, y1] of plot ``plot`` written to the URL (None: not zoomed)."""
    for part in _fragment(page).get("zoom", "").split(","):
        v = part.split(":")
        if v[0] == str(plot):
            return [float(x) for x in v[1:]]
    return None


def _diamond_centres(page, plot=0):
    """{row: (x, y)} of the reduced set's diamonds drawn in plot ``plot`` (SVG units)."""
    out = {}
    for row, d in page.locator(f"#plots figure[data-plot='{plot}'] .smart path").evaluate_all(
            "ps => ps.map(p => [p.dataset.row, p.getAttribute('d')])"):
        x, y = (float(t) for t in d[1:].split("L")[0].split())
        out[int(row)] = (x, y + 6)
    return out


def test_a_plots_axes_can_be_any_two_characteristics(page, server):
    import httpx

    info = httpx.get(server.url + "api/run", timeout=10).json()
    cand = httpx.get(server.url + "api/candidates", timeout=10).json()["columns"]
    plots = page.locator("#plots svg.plot")
    sync_api.expect(plots).to_have_count(3)  # compactness, mean, std against area
    first = page.locator("#plots figure[data-plot='0']")
    first.locator("select.axis-x").select_option("mean")
    first.locator("select.axis-y").select_option("inscribed_radius")
    svg = page.locator("#plots figure[data-plot='0'] svg.plot")
    sync_api.expect(svg).to_have_attribute("data-x", "mean")
    sync_api.expect(svg).to_have_attribute("data-y", "inscribed_radius")
    labels = svg.locator("text.label").all_text_contents()
    mean = info["characteristic_info"]["mean"]
    radius = info["characteristic_info"]["inscribed_radius"]
    assert labels == [f"{mean['label']} ({mean['unit']}; larger is better) →",
                      radius["axis_label"]]
    # every diamond sits where its values put it (an oracle of the scales, from the columns)
    x0, x1 = _padded(cand["mean"])
    y0, y1 = _padded(cand["inscribed_radius"])
    w, h, left, r, t, b = (PLOT[k] for k in "whlrtb")
    centres = _diamond_centres(page)
    assert len(centres) == _count(page, "smart")
    for row, (x, y) in centres.items():
        assert x == pytest.approx(left + (cand["mean"][row] - x0) / (x1 - x0) * (w - left - r),
                                  abs=1e-3)
        assert y == pytest.approx(h - b - (cand["inscribed_radius"][row] - y0) / (y1 - y0)
                                  * (h - t - b), abs=1e-3)
    # the other plots kept theirs; the choice is in the URL
    sync_api.expect(page.locator("#plots figure[data-plot='1'] svg")).to_have_attribute(
        "data-y", "mean")
    assert _fragment(page)["axes"] == "mean:inscribed_radius,area:mean,area:std"
    # a plot more, one less, then back to the objectives
    page.locator("#add-plot").click()
    sync_api.expect(plots).to_have_count(4)
    page.locator("#plots figure[data-plot='3'] .remove-plot").click()
    page.locator("#plots figure[data-plot='1'] svg").hover()  # zoom the plot of mean
    page.mouse.wheel(0, -200)
    page.wait_for_function("() => location.hash.includes('zoom=1')")
    zoomed = _zoom(page, 1)
    page.locator("#plots figure[data-plot='0'] .remove-plot").click()
    sync_api.expect(plots).to_have_count(2)
    assert [p.get_attribute("data-y") for p in plots.all()] == ["mean", "std"]
    assert _zoom(page, 0) == zoomed  # it moved to the first place with its view
    page.locator("#reset-axes").click()
    sync_api.expect(plots).to_have_count(3)
    assert [p.get_attribute("data-x") for p in plots.all()] == ["area"] * 3
    sync_api.expect(page.locator("#reset-axes")).to_be_hidden()
    assert "axes" not in _fragment(page)


def test_wheel_zooms_drag_pans_and_reset_restores(page, server):
    import httpx

    cand = httpx.get(server.url + "api/candidates", timeout=10).json()["columns"]
    svg = page.locator("#plots figure[data-plot='0'] svg.plot")
    box = svg.bounding_box()
    scale = box["width"] / PLOT["w"]  # screen pixels per SVG unit
    w, h, left, r, t, b = (PLOT[k] for k in "whlrtb")
    all_path = svg.locator("path.pts-all")
    before_d = all_path.get_attribute("d")
    before_ticks = svg.locator("g.axis > text").all_text_contents()
    x0, x1 = _padded(cand["area"])
    y0, y1 = _padded(cand["compactness"])
    reset = page.locator("#plots figure[data-plot='0'] .reset-zoom")
    sync_api.expect(reset).to_be_disabled()
    # zoom in around the frame's centre: the view shrinks by exp(-300 * 0.002) about it
    cx = box["x"] + (left + (w - left - r) / 2) * scale
    cy = box["y"] + (t + (h - t - b) / 2) * scale
    page.mouse.move(cx, cy)
    page.mouse.wheel(0, -300)
    sync_api.expect(reset).to_be_enabled()
    page.wait_for_function("() => location.hash.includes('zoom=0')")
    view = _zoom(page)
    f = np.exp(-0.6)
    assert view[1] - view[0] == pytest.approx(f * (x1 - x0), rel=1e-4)
    assert view[3] - view[2] == pytest.approx(f * (y1 - y0), rel=1e-4)
    assert (view[0] + view[1]) / 2 == pytest.approx((x0 + x1) / 2, abs=0.02 * (x1 - x0))
    assert svg.locator("g.axis > text").all_text_contents() != before_ticks
    inside = sum(1 for x, y in zip(cand["area"], cand["compactness"], strict=True)
                 if x is not None and y is not None and view[0] <= x <= view[1]
                 and view[2] <= y <= view[3])
    assert all_path.get_attribute("d").count("M") == pytest.approx(inside, abs=2)
    # drag 60 px right, 30 px down: the view moves left and up by as much, and nothing is
    # selected by the press
    page.mouse.move(cx, cy)
    page.mouse.down()
    page.mouse.move(cx + 30, cy + 15, steps=3)
    page.mouse.move(cx + 60, cy + 30, steps=3)
    page.mouse.up()
    page.wait_for_function(f"() => !location.hash.includes('zoom=0:{view[0]:.4}')")
    moved = _zoom(page)
    dx = 60 / scale / (w - left - r) * (view[1] - view[0])
    dy = 30 / scale / (h - t - b) * (view[3] - view[2])
    assert moved[0] == pytest.approx(view[0] - dx, abs=1e-3 * (x1 - x0))
    assert moved[2] == pytest.approx(view[2] + dy, abs=1e-3 * (y1 - y0))
    sync_api.expect(page.locator("#detail .card")).to_have_count(0)
    assert page.evaluate("window.getSelection().toString()") == ""
    # the other plots did not move; reset restores the first
    assert _zoom(page, 1) is None
    reset.click()
    assert all_path.get_attribute("d") == before_d
    sync_api.expect(reset).to_be_disabled()
    assert "zoom" not in _fragment(page)


def test_parallel_coordinates_and_brushing_an_axis(page, server):
    import httpx

    cand = httpx.get(server.url + "api/candidates", timeout=10).json()["columns"]
    info = httpx.get(server.url + "api/run", timeout=10).json()["characteristic_info"]
    expected = httpx.post(server.url + "api/select", timeout=10, json={}).json()
    par = page.locator("#parallel svg.parallel")
    axes = par.locator("g.par-axis")
    assert [a.get_attribute("data-name") for a in axes.all()] == [
        "area", "compactness", "mean", "std"]
    assert par.locator("g.par-axis text.label").all_text_contents() == [
        info[n]["header"] for n in ("area", "compactness", "mean", "std")]
    # one line per member of each set
    assert par.locator("path.par-smart").get_attribute("d").count("M") == len(expected["smart"])
    pareto_only = set(expected["pareto"]) - set(expected["smart"])
    assert par.locator("path.par-pareto").get_attribute("d").count("M") == len(pareto_only)
    # better on top: area's top tick is its largest value, compactness's its smallest
    area_ticks = axes.nth(0).locator("text.tick").all_text_contents()
    assert float(area_ticks[0]) == pytest.approx(max(cand["area"]), rel=1e-2)
    comp_ticks = axes.nth(1).locator("text.tick").all_text_contents()
    assert float(comp_ticks[0]) == pytest.approx(min(cand["compactness"]), rel=1e-2)
    # brush the upper half of the area axis
    axes.nth(0).locator("rect.brush-hit").scroll_into_view_if_needed()
    hit = axes.nth(0).locator("rect.brush-hit").bounding_box()
    x = hit["x"] + hit["width"] / 2
    page.mouse.move(x, hit["y"] + 2)
    page.mouse.down()
    page.mouse.move(x, hit["y"] + hit["height"] * 0.3, steps=3)
    page.mouse.move(x, hit["y"] + hit["height"] * 0.5, steps=3)
    page.mouse.up()
    page.wait_for_function("() => location.hash.includes('brush=area')")
    lo, hi = (float(v) for v in _fragment(page)["brush"].split(":")[1:])
    assert lo < hi
    within = [row for row in expected["smart"] if lo <= cand["area"][row] <= hi]
    assert 0 < len(within) < len(expected["smart"])
    note = page.locator("#parallel-note")
    sync_api.expect(note).to_have_attribute("data-within", str(len(within)))
    sync_api.expect(note).to_contain_text(f"{len(within)} of the {len(expected['smart'])}")
    assert par.locator("path.par-smart").get_attribute("d").count("M") == len(within)
    dimmed = page.locator("#plots figure[data-plot='0'] .smart path.dim")
    assert sorted(int(r) for r in dimmed.evaluate_all("ps => ps.map(p => p.dataset.row)")) == \
        sorted(set(expected["smart"]) - set(within))
    assert page.evaluate("window.getSelection().toString()") == ""
    # a click on the axis clears its brush
    axes.nth(0).locator("rect.brush-hit").click()
    sync_api.expect(note).to_have_attribute("data-within", str(len(expected["smart"])))
    sync_api.expect(dimmed).to_have_count(0)
    assert "brush" not in _fragment(page)


def test_the_url_keeps_the_state_and_a_reload_restores_it(browser, server, page):
    area_min = page.locator("input.thr-min[data-name='area']")
    area_min.fill("25")
    area_min.press("Enter")
    page.wait_for_function("() => location.hash.includes('sel=')")
    page.locator("#method").select_option("farthest_point")
    page.locator("#k").fill("5")
    page.locator("#k").press("Enter")
    sync_api.expect(page.locator("#count-smart")).to_have_text("5 kept (farthest point)")
    page.locator("#plots figure[data-plot='1'] select.axis-x").select_option("inscribed_radius")
    svg = page.locator("#plots figure[data-plot='0'] svg.plot")
    svg.hover()
    page.mouse.wheel(0, -200)
    page.wait_for_function("() => location.hash.includes('zoom=0')")
    rows = page.locator("#ranking tbody tr[data-row]")
    rows.nth(1).click()
    rows.nth(2).click(modifiers=["Shift"])
    sync_api.expect(page.locator("#detail .card")).to_have_count(2)
    page.wait_for_function("() => location.hash.includes('design=')")
    cards = [c.get_attribute("data-design") for c in page.locator("#detail .card").all()]
    url = page.url
    state = _fragment(page)
    ranking = page.locator("#ranking tbody").inner_text()

    context, again, errors, outside = _open(browser, server, fragment="#" + url.split("#", 1)[1])
    try:
        sync_api.expect(again.locator("#detail .card")).to_have_count(2)
        assert [c.get_attribute("data-design") for c in again.locator("#detail .card").all()] \
            == cards
        assert again.locator("input.thr-min[data-name='area']").input_value() == "25"
        assert again.locator("#method").input_value() == "farthest_point"
        assert again.locator("#k").input_value() == "5"
        sync_api.expect(again.locator("#count-smart")).to_have_text("5 kept (farthest point)")
        assert again.locator("#ranking tbody").inner_text() == ranking
        assert again.locator("#plots figure[data-plot='1'] svg").get_attribute("data-x") == \
            "inscribed_radius"
        sync_api.expect(again.locator("#plots figure[data-plot='0'] .reset-zoom")) \
            .to_be_enabled()
        assert _fragment(again) == state  # written back as it was read
        sync_api.expect(again.locator("#url-note")).to_be_hidden()
        # an address edited by hand is shown as it says
        again.evaluate("location.hash = 'axes=mean:std'")
        sync_api.expect(again.locator("#plots svg.plot")).to_have_count(1)
        again.locator("#ranking tbody tr[data-row]").first.wait_for()
        assert again.locator("#plots svg.plot").get_attribute("data-x") == "mean"
        assert again.locator("input.thr-min[data-name='area']").input_value() == "17.28"
        assert errors == []
        assert outside == []
    finally:
        context.close()


@pytest.mark.parametrize(("fragment", "words"), [
    ("#sel=%7Bnot-json&axes=area:nope&zoom=0:1:0:1:1&design=99999.0&brush=mean:2:1&x=1",
     ["selection settings (not JSON)", "axes", "zoom", "design", "brush", 'unknown part "x"']),
    ('#sel={"thresholds":{"area":{"min":30,"max":10}}}&design=abc',
     ["min 30 > max 10", "design"]),
    ('#sel={"method":"best"}&zoom=7:0:1:0:1', ["method", "zoom of a plot that is not there"]),
])
def test_bad_state_in_the_url_is_ignored_with_a_note(browser, server, fragment, words):
    import httpx

    expected = httpx.post(server.url + "api/select", timeout=10, json={}).json()
    context, page, errors, outside = _open(browser, server, fragment=fragment)
    try:
        note = page.locator("#url-note")
        sync_api.expect(note).to_be_visible()
        for word in words:
            sync_api.expect(note).to_contain_text(word)
        # the rest works, from the run's settings
        assert page.locator("input.thr-min[data-name='area']").input_value() == "17.28"
        sync_api.expect(page.locator("#ranking tbody tr[data-row]")).to_have_count(
            len(expected["ranking"]))
        sync_api.expect(page.locator("#plots svg.plot")).to_have_count(3)
        sync_api.expect(page.locator("#error")).to_be_hidden()
        assert errors == []
        assert outside == []
    finally:
        context.close()


def _plain(doc: str) -> str:
    """A registry doc as app.js's explain() shows it: roles and ``literals`` as plain text."""
    import re

    doc = re.sub(r":[a-z]+(?::[a-z]+)?:`~?([^`<]*?)(?:\s*<[^>]*>)?`", r"\1", doc)
    return re.sub(r"``([^`]+)``", r"\1", doc)


def test_every_characteristic_is_explained_on_hover(page, server):
    import httpx

    from samm.workspaces.characteristics import by_name

    info = httpx.get(server.url + "api/run", timeout=10).json()["characteristic_info"]
    explain = {name: f"{c['axis_label']}: {_plain(by_name(name).doc)}"
               for name, c in info.items()}
    assert "``" not in explain["inscribed_radius"]
    assert "(d - 0.5)·step" in explain["inscribed_radius"]
    assert _plain(":func:`samm.workspaces.label` (1 to k)") == "samm.workspaces.label (1 to k)"
    cells = page.locator("#thresholds tbody tr")
    for row in cells.all():
        name = row.get_attribute("data-name")
        assert row.locator("td").first.get_attribute("title") == explain[name]
    for select in page.locator("select.obj-name").all():
        assert select.get_attribute("title") == explain[select.input_value()]
    first = page.locator("#plots figure[data-plot='0']")
    assert first.locator("select.axis-y").get_attribute("title") == explain["compactness"]
    titles = first.locator("svg g.label-g > title").all_text_contents()
    assert titles == [explain["area"], explain["compactness"]]
    par = page.locator("#parallel g.par-axis g.label-g > title").all_text_contents()
    assert par == [explain[n] for n in ("area", "compactness", "mean", "std")]
    heads = page.locator("#ranking thead th").evaluate_all("hs => hs.map(h => h.title)")
    assert any(h.startswith(explain["compactness"]) for h in heads)
    page.locator("#ranking tbody tr[data-row]").first.click()
    card_heads = page.locator("#detail .card table.small:not(.mech)").first.locator("th")
    card_heads.nth(1).wait_for()
    assert explain["sign"] in card_heads.evaluate_all("hs => hs.map(h => h.title)")


# What app.js must not clip: every element of the header, the controls, the status line, the
# plots' heads and the legends lies inside its section; a select shows its whole option; no
# SVG text leaves its SVG; the page never scrolls sideways. Tables in a .scroll box scroll.
_CLIPPED = """() => {
  const out = [];
  const doc = document.documentElement;
  if (doc.scrollWidth > window.innerWidth) out.push(`page ${doc.scrollWidth} > ${innerWidth}`);
  const within = (inner, outer, what) => {
    const a = inner.getBoundingClientRect();
    const b = outer.getBoundingClientRect();
    if (a.width === 0 && a.height === 0) return;
    if (a.left < b.left - 1 || a.right > b.right + 1 || a.top < b.top - 1
        || a.bottom > b.bottom + 1) {
      out.push(`${what} ${(inner.textContent || inner.outerHTML).trim().slice(0, 60)}:`
        + ` [${a.left.toFixed(0)}, ${a.right.toFixed(0)}] outside`
        + ` [${b.left.toFixed(0)}, ${b.right.toFixed(0)}]`);
    }
  };
  const boxes = "#top, #controls section, #status, #plots-section, #parallel-section,"
    + " #ranking-section > button, .card > header";
  for (const box of document.querySelectorAll(boxes)) {
    for (const node of box.querySelectorAll("*")) {
      if (node.closest(".scroll") || node.closest("svg") || node.closest("option")) continue;
      within(node, box, node.tagName.toLowerCase());
    }
  }
  const canvas = document.createElement("canvas").getContext("2d");
  for (const select of document.querySelectorAll("select")) {
    const style = getComputedStyle(select);
    canvas.font = `${style.fontSize} ${style.fontFamily}`;
    const text = select.selectedOptions[0] ? select.selectedOptions[0].text : "";
    const room = select.clientWidth - parseFloat(style.paddingLeft) - 16; // the arrow
    if (canvas.measureText(text).width > room) out.push(`select shows part of ${text}`);
  }
  for (const node of document.querySelectorAll("button, label, th, h1, h2, h3")) {
    if (node.scrollWidth > node.clientWidth + 1 && getComputedStyle(node).overflow !== "visible")
      out.push(`${node.tagName} ${node.textContent.trim().slice(0, 40)} overflows`);
  }
  for (const svg of document.querySelectorAll("svg")) {
    for (const text of svg.querySelectorAll("text")) within(text, svg, "svg text");
  }
  return out;
}"""


@pytest.mark.parametrize("width", [1024, 1280, 1440])
def test_no_label_is_clipped(browser, server, width):
    context, page, errors, outside = _open(browser, server, width=width, height=900)
    try:
        page.locator("#ranking tbody tr[data-row]").first.click()
        page.locator("#ranking tbody tr[data-row]").nth(1).click(modifiers=["Shift"])
        page.locator("#detail .card").nth(1).locator("table.small").first.wait_for()
        page.locator("#add-objective").click()  # a fifth objective: five parallel axes
        sync_api.expect(page.locator("#parallel g.par-axis")).to_have_count(5)
        page.wait_for_timeout(300)
        assert page.evaluate(_CLIPPED) == []
        assert errors == []
        assert outside == []
    finally:
        context.close()


def test_shift_click_on_a_plot_selects_no_text(page):
    assert page.locator("svg.plot").first.evaluate("s => getComputedStyle(s).userSelect") \
        == "none"
    points = page.locator("svg.plot .smart path")
    points.nth(0).click()
    points.nth(1).click(modifiers=["Shift"])
    sync_api.expect(page.locator("#detail .card")).to_have_count(2)
    assert page.evaluate("window.getSelection().toString()") == ""
    # a shift-drag from a plot across the page's text selects none either
    box = page.locator("svg.plot").first.bounding_box()
    page.keyboard.down("Shift")
    page.mouse.move(box["x"] + 5, box["y"] + 5)
    page.mouse.down()
    page.mouse.move(box["x"] + box["width"] + 300, box["y"] + box["height"] + 200, steps=4)
    page.mouse.up()
    page.keyboard.up("Shift")
    assert page.evaluate("window.getSelection().toString()") == ""


def test_a_searchs_convergence_is_plotted(browser, server, page):
    import httpx

    sync_api.expect(page.locator("#convergence-section")).to_be_hidden()  # a grid run: none
    info = httpx.get(server.url + "api/run", timeout=10).json()
    hv = [0.12, 0.31, 0.44, 0.47, 0.5]
    info["summary"]["search"] = {"strategy": "nsga2", "population": 20, "hypervolume": hv,
                                 "baseline": {"hypervolume": 0.55}}
    context, other, errors, _ = _open(browser, server, run_info=info)
    try:
        section = other.locator("#convergence-section")
        sync_api.expect(section).to_be_visible()
        points = [tuple(map(float, p.split(","))) for p in section.locator(
            "polyline.hv-line").get_attribute("points").split()]
        assert len(points) == len(hv)
        xs, ys = zip(*points, strict=True)
        assert list(xs) == sorted(xs)
        assert list(ys) == sorted(ys, reverse=True)
        # y is linear in the hypervolume: equal steps of it are equal steps of y
        slope = (ys[-1] - ys[0]) / (hv[-1] - hv[0])
        for y, v in zip(ys, hv, strict=True):
            assert y == pytest.approx(ys[0] + slope * (v - hv[0]), abs=0.15)  # 0.1 digits
        base = float(section.locator("line.hv-baseline").get_attribute("y1"))
        assert base == pytest.approx(ys[0] + slope * (0.55 - hv[0]), abs=0.15)
        sync_api.expect(section.locator("text.label").first).to_have_text("evaluations")
        assert section.locator("svg text").all_text_contents().count("100") == 1  # 5 × 20
        sync_api.expect(other.locator("#convergence-note")).to_contain_text(
            "0.12 after generation 1, 0.5 after generation 5")
        assert errors == []
    finally:
        context.close()


def test_a_real_search_run_shows_its_hypervolume(browser, tmp_path):
    from samm.explorer.server import serve_background
    from samm.runs import run_study
    from samm.study import load_study

    out = tmp_path / "search"
    run_study(load_study(overrides=['design.strategy="nsga2"', "design.population=20",
                                    "design.evaluations=60", "workspace.h_step=0.8"]),
              out, progress=False)
    hv = json.loads((out / "summary.json").read_text())["search"]["hypervolume"]
    assert len(hv) == 3
    with serve_background(out) as srv:
        context, page, errors, outside = _open(browser, srv)
        try:
            section = page.locator("#convergence-section")
            sync_api.expect(section).to_be_visible()
            points = section.locator("polyline.hv-line").get_attribute("points").split()
            assert len(points) == len(hv)
            assert section.locator("svg text").all_text_contents().count("60") == 1  # 3 × 20
            sync_api.expect(page.locator("#convergence-note")).to_contain_text(
                f"after generation {len(hv)}")
            assert errors == []
            assert outside == []
        finally:
            context.close()
