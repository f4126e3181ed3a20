"""MkDocs hooks of this site (mkdocs.yml ``hooks:``): the mechanisms' figures before a build.

``make docs`` draws the figures (docs/gen_figures.py) before MkDocs; a bare ``mkdocs build``
or ``mkdocs serve`` draws the ones that are missing here (only those: a figure written on
every build would make ``mkdocs serve`` rebuild without end).
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


def _gen_figures():
    spec = importlib.util.spec_from_file_location("samm_docs_gen_figures",
                                                  HERE / "gen_figures.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclasses look their module up
    spec.loader.exec_module(module)
    return module


def on_pre_build(config, **kwargs) -> None:
    """Draw the mechanisms' figures that docs/figures/ lacks."""
    gen = _gen_figures()
    if gen.main(["--check"]) != 0:
        gen.main([])
