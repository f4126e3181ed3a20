"""The report's page laid out in a real browser (headless Chromium driven by Playwright): at
the widths a designer reads it, no table spills over its column into the next one and the page
does not scroll sideways. Skipped without Playwright or Chromium (CI installs both), as the
explorer's browser tests are; ``SAMM_REQUIRE_BROWSER=1`` turns the skip into a failure."""

from __future__ import annotations

import itertools

import pytest

from _tools import chromium, require_or_skip

try:
    from playwright import sync_api
except ImportError:  # skipped below, or a failure under SAMM_REQUIRE_BROWSER=1
    sync_api = None

pytestmark = pytest.mark.slow  # a run, its report and a browser
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"]
# a five-bar study whose settings table has long notes ("varied by the design space")
OVERRIDES = ["workspace.h_step=0.008", "workspace.final_h_step=0.006", "design.d_step=0.04",
             "design.l_step=0.02", "design.L_step=0.02"]

# Every grid of the page: each cell's box, and how far its content reaches past it.
_CELLS = """() => [...document.querySelectorAll('.grid2')].map(g => [...g.children].map(c => {
  const r = c.getBoundingClientRect();
  return {left: r.left, right: r.right, top: r.top, bottom: r.bottom,
          over: c.scrollWidth - c.clientWidth, text: c.textContent.slice(0, 40)};
}))"""


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    if sync_api is None:
        require_or_skip("Playwright is not installed (pip install playwright)")
    if chromium() is None:
        require_or_skip("no Chromium binary (apt-get install chromium, or set SAMM_CHROMIUM)")
    from samm.report import write_report
    from samm.runs import run_study
    from samm.study import load_study

    out = tmp_path_factory.mktemp("layout") / "run"
    run_study(load_study(preset="desktop-pantograph", overrides=OVERRIDES), out, progress=False)
    return write_report(out, workers=0)


@pytest.mark.parametrize("width", [1280, 1024, 800])
def test_no_table_spills_into_its_neighbour(report, width):
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=chromium(), args=ARGS)
        try:
            page = browser.new_page(viewport={"width": width, "height": 900})
            page.goto(report.as_uri())
            grids = page.evaluate(_CELLS)
            page_over = page.evaluate(
                "() => document.documentElement.scrollWidth - window.innerWidth")
        finally:
            browser.close()
    assert grids, "the page has no grid of tables"
    for cells in grids:
        for c in cells:
            assert c["over"] <= 1, (width, c)  # its content fits its own box
        for a, b in itertools.pairwise(cells):
            same_row = a["top"] < b["bottom"] and b["top"] < a["bottom"]
            assert not (same_row and a["right"] > b["left"] + 1), (width, a, b)
    assert page_over <= 1, f"the page scrolls sideways by {page_over} px at {width} px"
