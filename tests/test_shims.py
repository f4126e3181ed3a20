"""The deprecated module paths of samm 0.1.0 still import, as re-exports of the new modules.

``samm.config`` (now :mod:`samm.study`) and ``samm.pipeline`` (now :mod:`samm.runs`) are kept
for code written against 0.1.0; everything in samm itself, its tests, benchmarks, examples and
docs imports the new paths (checked here too; a benchmark that runs an older revision too may
fall back to the old path on a line that says "0.1.0's path").
"""

from __future__ import annotations

import importlib
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SHIMS = {"samm.config": ("samm.study",), "samm.pipeline": ("samm.runs", "samm.selection")}


@pytest.mark.parametrize(("old", "new"), SHIMS.items())
def test_a_shim_re_exports_the_same_objects(old, new):
    shim = importlib.import_module(old)
    modules = [importlib.import_module(n) for n in new]
    assert "deprecated" in shim.__doc__.lower()
    assert shim.__all__
    for name in shim.__all__:
        assert any(getattr(shim, name) is getattr(m, name, None) for m in modules), name


def test_nothing_of_samm_imports_a_deprecated_path():
    # an import, an API-page directive (::: samm.x) or an attribute of the old path
    pattern = re.compile(r"(?:from|import|:::)\s+samm\.(?:config|pipeline)\b"
                         r"|\bsamm\.(?:config|pipeline)\.[A-Za-z_]"
                         r"|from \.+(?:config|pipeline) import")
    shims = {ROOT / "src/samm/config.py", ROOT / "src/samm/pipeline.py"}
    offenders = []
    for folder in ("src", "tests", "benchmarks", "examples", "docs"):
        for path in (ROOT / folder).rglob("*"):
            if (path.suffix not in (".py", ".md") or path in shims or path == Path(__file__)
                    or "__pycache__" in path.parts):
                continue
            for i, line in enumerate(path.read_text("utf-8").splitlines(), 1):
                if pattern.search(line) and "0.1.0's path" not in line:
                    offenders.append(f"{path.relative_to(ROOT)}:{i}: {line.strip()}")
    assert offenders == []
