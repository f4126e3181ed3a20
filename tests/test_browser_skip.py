"""A machine without a browser: the browser tests skip cleanly, unless CI requires them.

The explorer's browser tests hold module-scoped fixtures (a server over a fresh run, a launched
Chromium); the check for a browser must come before them, or ``make test`` errors at fixture setup
on a fresh machine. ``SAMM_NO_BROWSER=1`` hides the installed Chromium for these runs.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("fastapi")
pytest.importorskip("uvicorn")
pytest.importorskip("pyarrow")

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.slow


def _pytest(**env: str) -> tuple[int, str]:
    environ = {k: v for k, v in os.environ.items()
               if k not in {"SAMM_REQUIRE_BROWSER", "SAMM_NO_BROWSER", "PYTEST_ADDOPTS"}}
    environ.update(env)
    done = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
         "tests/test_explorer_browser.py"],
        cwd=ROOT, env=environ, capture_output=True, text=True, timeout=300)
    return done.returncode, done.stdout + done.stderr


def _summary(output: str) -> dict[str, int]:
    """Pytest's closing line as counts: ``{"skipped": 3}``, ``{"error": 3}``, ..."""
    last = [line for line in output.splitlines() if re.search(r" in [\d.]+s\b", line)][-1]
    return {word.rstrip("s"): int(n) for n, word in re.findall(r"(\d+) (\w+)", last)}


def test_without_a_browser_the_explorer_tests_skip():
    code, output = _pytest(SAMM_NO_BROWSER="1")
    assert code == 0, output
    counts = _summary(output)
    assert counts.get("skipped", 0) >= 3, output
    assert set(counts) == {"skipped"}, output  # no error, no failure, nothing run


def test_without_a_browser_ci_fails_loudly():
    code, output = _pytest(SAMM_NO_BROWSER="1", SAMM_REQUIRE_BROWSER="1")
    assert code == 1, output
    counts = _summary(output)
    assert counts.get("error", 0) >= 3, output
    assert set(counts) == {"error"}, output  # nothing skipped, nothing run
    assert "SAMM_REQUIRE_BROWSER=1: CI must install it" in output
