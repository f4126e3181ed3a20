"""Screenshots of a report and of the explorer for the docs: docs/figures/{report,explorer}.png.

A tiny study (the ``desktop-pantograph`` preset on a coarse grid, in a temporary directory) is
run, its report written (``samm.report.write_report``), and headless Chromium, driven by
Playwright, takes the first screen of the report's page and of the explorer's (served on a
free local port, as ``samm explore`` serves it). ``make docs`` runs it after ``gen_figures.py``;
the docs hook (docs/hooks.py) runs it when a screenshot is missing. The screenshots are
generated files (docs/figures/ is not committed).

Without Playwright, Chromium or the explorer extra nothing is run: one line says the screenshots
were skipped and why, and the exit status is 0, so that the site still builds (its pages then
say that the screenshot was not taken). Chromium is looked for as the browser tests look for it:
``SAMM_CHROMIUM``, ``/usr/bin/chromium``, then ``chromium`` and ``chromium-browser`` on the
PATH; ``SAMM_NO_BROWSER=1`` hides an installed one.

    python docs/gen_screenshots.py            # write docs/figures/report.png, explorer.png
    python docs/gen_screenshots.py --check    # exit 1 when a screenshot is missing or empty
"""

from __future__ import annotations

import importlib.util
import os
import shutil
import sys
import tempfile
from pathlib import Path

FIGURES = Path(__file__).resolve().parent / "figures"
SRC = FIGURES.parent.parent / "src"
if str(SRC) not in sys.path:  # the screenshots of the tree they document
    sys.path.insert(0, str(SRC))
SHOTS = ("report", "explorer")
PRESET = "desktop-pantograph"
RUN = Path("runs/pantograph")
# a coarse grid: a few dozen designs, each mapped in milliseconds
OVERRIDES = ["workspace.h_step=0.008", "workspace.final_h_step=0.006", "design.d_step=0.04",
             "design.l_step=0.02", "design.L_step=0.02"]
VIEWPORT = {"width": 1280, "height": 860}
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run", "--hide-scrollbars"]
TIMEOUT_MS = 30_000


def chromium() -> str | None:
    """The Chromium binary to drive, or None where there is none (see the module's text)."""
    if os.environ.get("SAMM_NO_BROWSER") == "1":
        return None
    for candidate in (os.environ.get("SAMM_CHROMIUM"), "/usr/bin/chromium",
                      shutil.which("chromium"), shutil.which("chromium-browser")):
        if candidate and Path(candidate).is_file() and os.access(candidate, os.X_OK):
            return candidate
    return None


def skip_reason() -> str | None:
    """Why the screenshots cannot be taken here (a missing tool), or None when they can."""
    if importlib.util.find_spec("playwright") is None:
        return "Playwright is not installed (pip install playwright)"
    if chromium() is None:
        return "no Chromium binary (apt-get install chromium, or set SAMM_CHROMIUM)"
    missing = [m for m in ("fastapi", "uvicorn", "matplotlib", "pyarrow")
               if importlib.util.find_spec(m) is None]
    if missing:
        return f"{', '.join(missing)} not installed (pip install 'samm[all]')"
    return None


def missing(figures: Path = FIGURES) -> list[str]:
    """The screenshots ``figures`` lacks (or holds empty)."""
    return [name for name in SHOTS
            if not (figures / f"{name}.png").is_file()
            or (figures / f"{name}.png").stat().st_size == 0]


def tiny_run(out: Path) -> Path:
    """Run the tiny study into ``out`` and write its report; the page's path."""
    from samm.report import write_report
    from samm.runs import run_study
    from samm.study import load_study

    run_study(load_study(preset=PRESET, overrides=OVERRIDES), out, progress=False)
    return write_report(out, workers=0)


def take(figures: Path = FIGURES) -> list[Path]:
    """Run the tiny study and write ``figures/report.png`` and ``figures/explorer.png``."""
    figures = Path(figures).resolve()
    figures.mkdir(parents=True, exist_ok=True)
    here = os.getcwd()
    with tempfile.TemporaryDirectory(prefix="samm-docs-shots-") as tmp:
        # the run is named as the tutorial names it, not by a temporary path (the explorer's
        # header shows it): relative to the temporary directory, the cwd meanwhile
        os.chdir(tmp)
        try:
            return _take_in(RUN, figures)
        finally:
            os.chdir(here)


def _take_in(run: Path, figures: Path) -> list[Path]:
    from playwright.sync_api import sync_playwright

    from samm.explorer.server import serve_background

    written = []
    page_path = tiny_run(run)
    with serve_background(run) as srv, sync_playwright() as p:
        browser = p.chromium.launch(executable_path=chromium(), args=ARGS)
        try:
            page = browser.new_context(viewport=VIEWPORT, device_scale_factor=1).new_page()
            page.set_default_timeout(TIMEOUT_MS)
            page.goto(page_path.resolve().as_uri(), wait_until="load")
            # the header, contents and top design: the report's first screen
            top = page.locator("section#settings").bounding_box()["y"]
            written.append(_shot(page, figures / "report.png", height=top))
            page.goto(srv.url, wait_until="load")
            page.locator("#ranking tbody tr[data-row]").first.wait_for()
            page.wait_for_load_state("networkidle")
            written.append(_shot(page, figures / "explorer.png"))
        finally:
            browser.close()
    return written


def _shot(page, path: Path, height: float | None = None) -> Path:
    """The page's first screen (its top ``height`` pixels) into ``path``, written atomically
    (a reader never sees half)."""
    tmp = path.with_suffix(".png.tmp")
    clip = None if height is None else {"x": 0, "y": 0, "width": VIEWPORT["width"],
                                        "height": min(height, VIEWPORT["height"])}
    page.screenshot(path=str(tmp), type="png", clip=clip)
    os.replace(tmp, path)
    return path


def main(argv: list[str] | None = None) -> int:
    """Take the screenshots (or, with --check, say which is missing)."""
    argv = sys.argv[1:] if argv is None else argv
    if argv == ["--check"]:
        for name in missing():
            print(f"docs/figures/{name}.png is missing: run 'python docs/gen_screenshots.py'")
        return 1 if missing() else 0
    if argv:
        print(f"usage: python docs/gen_screenshots.py [--check] (not {' '.join(argv)!r})",
              file=sys.stderr)
        return 2
    reason = skip_reason()
    if reason is not None:
        print(f"docs: report and explorer screenshots skipped: {reason}")
        return 0
    for path in take():
        print(f"wrote {path.relative_to(FIGURES.parent.parent)} ({path.stat().st_size} bytes)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
