"""The docs' report and explorer screenshots (docs/gen_screenshots.py, issue 33): taken in
Chromium from a tiny run, valid PNGs of a reasonable size, shown on the tutorial; without
Chromium the script and the docs build skip them with one line saying why."""

from __future__ import annotations

import importlib.util
import os
import struct
import subprocess
import sys
from pathlib import Path

import pytest

from _tools import chromium, require_or_skip

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _load(name: str):
    spec = importlib.util.spec_from_file_location(f"samm_docs_{name}", DOCS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def _png_size(path: Path) -> tuple[int, int]:
    """(width, height) from the PNG's signature and IHDR chunk; AssertionError if not a PNG."""
    head = path.read_bytes()[:24]
    assert head[:8] == PNG_SIGNATURE, (path, head[:8])
    assert head[12:16] == b"IHDR", (path, head[12:16])
    return struct.unpack(">II", head[16:24])


def _script(env: dict[str, str], *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(DOCS / "gen_screenshots.py"), *args],
                          capture_output=True, text=True, cwd=ROOT, timeout=600,
                          env={**os.environ, **env}, check=False)


def test_without_chromium_the_screenshots_are_skipped_with_one_line():
    done = _script({"SAMM_NO_BROWSER": "1"})
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines == ["docs: report and explorer screenshots skipped: no Chromium binary"
                     " (apt-get install chromium, or set SAMM_CHROMIUM)"], done.stdout
    assert _script({}, "--bogus").returncode == 2


def test_a_page_says_so_where_a_screenshot_was_not_taken(tmp_path, monkeypatch):
    hooks = _load("hooks")
    monkeypatch.setattr(hooks, "HERE", tmp_path)
    page = "a\n![The explorer](figures/explorer.png)\n![A report](../figures/report.png)\n"
    out = hooks.on_page_markdown(page)
    assert "figures/" not in out
    assert 'screenshot "The explorer" was not taken' in out
    assert 'screenshot "A report" was not taken' in out
    (tmp_path / "figures").mkdir()
    (tmp_path / "figures" / "explorer.png").write_bytes(PNG_SIGNATURE)
    out = hooks.on_page_markdown(page)
    assert "![The explorer](figures/explorer.png)" in out  # taken: the image stays
    assert 'screenshot "A report" was not taken' in out
    shots = _load("gen_screenshots")
    assert shots.missing(tmp_path / "figures") == ["report"]


def test_the_tutorial_shows_both_screenshots():
    text = (DOCS / "tutorial.md").read_text(encoding="utf-8")
    assert "](figures/report.png)" in text
    assert "](figures/explorer.png)" in text


# both read or write docs/figures/: never at once (under xdist, one worker runs them)
@pytest.mark.xdist_group("docs-figures")
@pytest.mark.slow  # a tiny study, a server and a browser
def test_the_script_takes_both_screenshots():
    if importlib.util.find_spec("playwright") is None:
        require_or_skip("Playwright is not installed (pip install playwright)")
    if chromium() is None:
        require_or_skip("no Chromium binary (apt-get install chromium, or set SAMM_CHROMIUM)")
    figures = DOCS / "figures"
    for name in ("report", "explorer"):  # taken anew, not left from an earlier build
        (figures / f"{name}.png").unlink(missing_ok=True)
    done = _script({})
    assert done.returncode == 0, done.stderr
    assert "skipped" not in done.stdout, done.stdout
    assert _script({}, "--check").returncode == 0
    for name, min_height in (("report", 300), ("explorer", 700)):
        path = figures / f"{name}.png"
        assert f"wrote docs/figures/{name}.png" in done.stdout
        width, height = _png_size(path)
        assert width == 1280, (name, width)
        assert min_height <= height <= 860, (name, height)
        assert 20_000 < path.stat().st_size < 2_000_000, (name, path.stat().st_size)
    # not blank: many distinct colours
    import matplotlib.image as mpimg
    import numpy as np

    for name in ("report", "explorer"):
        rgb = np.round(mpimg.imread(figures / f"{name}.png")[..., :3] * 255).astype(np.uint32)
        assert len(np.unique((rgb[..., 0] << 16) | (rgb[..., 1] << 8) | rgb[..., 2])) > 50
