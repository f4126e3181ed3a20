"""MkDocs hooks of this site (mkdocs.yml ``hooks:``): the generated figures before a build.

``make docs`` draws the figures (docs/gen_figures.py) and takes the report and explorer
screenshots (docs/gen_screenshots.py) before MkDocs; a bare ``mkdocs build`` or ``mkdocs serve``
makes the ones that are missing here (only those: a figure written on every build would make
``mkdocs serve`` rebuild without end). Where the screenshots cannot be taken (no Chromium), one
line says so and the pages say in place of the image that it was not taken.
"""

from __future__ import annotations

import importlib.util
import re
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
# an image of a screenshot in a page's Markdown: ![alt](…figures/NAME.png)
SCREENSHOT = re.compile(r"!\[([^\]]*)\]\((?:\.\./)*figures/(report|explorer)\.png\)")


def _load(name: str):
    spec = importlib.util.spec_from_file_location(f"samm_docs_{name}", HERE / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclasses look their module up
    spec.loader.exec_module(module)
    return module


def on_pre_build(config, **kwargs) -> None:
    """Draw the mechanisms' figures and take the screenshots that docs/figures/ lacks."""
    gen = _load("gen_figures")
    if gen.main(["--check"]) != 0:
        gen.main([])
    shots = _load("gen_screenshots")
    if shots.missing():
        shots.main([])  # without Chromium: one line saying why, and nothing written


def on_page_markdown(markdown: str, **kwargs) -> str:
    """A screenshot that was not taken: a note in place of its image (no broken link)."""
    figures = HERE / "figures"

    def note(match: re.Match) -> str:
        if (figures / f"{match.group(2)}.png").is_file():
            return match.group(0)
        return (f"*(The screenshot \"{match.group(1)}\" was not taken when this site was"
                " built: it needs Chromium and Playwright, see docs/gen_screenshots.py.)*")

    return SCREENSHOT.sub(note, markdown)
