"""Helpers shared by the tests."""

from __future__ import annotations

import os
import re
import shutil
from pathlib import Path

import pytest


def require_or_skip(reason: str) -> None:
    """Skip a test whose tool is missing, unless SAMM_REQUIRE_BROWSER=1 (CI), where it fails."""
    if os.environ.get("SAMM_REQUIRE_BROWSER") == "1":
        pytest.fail(f"{reason} (SAMM_REQUIRE_BROWSER=1: CI must install it)")
    pytest.skip(reason)


def chromium() -> str | None:
    """The Chromium binary the browser tests drive, or None where there is none.

    Looked for in ``SAMM_CHROMIUM``, ``/usr/bin/chromium``, then ``chromium`` and
    ``chromium-browser`` on the PATH. ``SAMM_NO_BROWSER=1`` answers None whatever is installed:
    it shows what a machine without a browser does (the browser tests skip, or fail under
    ``SAMM_REQUIRE_BROWSER=1``).
    """
    if os.environ.get("SAMM_NO_BROWSER") == "1":
        return None
    for candidate in (os.environ.get("SAMM_CHROMIUM"), "/usr/bin/chromium",
                      shutil.which("chromium"), shutil.which("chromium-browser")):
        if candidate and Path(candidate).is_file() and os.access(candidate, os.X_OK):
            return candidate
    return None


# The line `samm optimize`, `evaluate` and `map` print on stderr, first, before a cold compile
# (samm.cli._common.first_run_notice; tests/test_first_run.py checks when it shows). A command
# started while the on-disk kernel cache is cold (a fresh clone, an edited kernel, another process
# still compiling) prints it ahead of what a test reads.
FIRST_RUN_NOTICE = re.compile(r"samm: compiling kernels, first run only — about \d+ s \(later"
                              r" runs load them from the on-disk cache\)")


def without_first_run_notice(stderr: str) -> str:
    """``stderr`` less its first line where that line is exactly the first-run notice.

    Only that line, in that place, is dropped: a notice anywhere else, or a second one, stays
    in the text for the test's own checks to see.
    """
    first, sep, rest = stderr.partition("\n")
    return rest if sep and FIRST_RUN_NOTICE.fullmatch(first) else stderr


def singular_pose(mech):
    """A pose of a 3-RPR on its singular curve, det J = 0 to the last bisection step: the
    first sign change of det J along y = 1, phi = 0.3, from x = -2 to 5, bisected 60 times
    (the side of ``lo``)."""
    import numpy as np

    xs = np.linspace(-2, 5, 4001)
    poses = np.column_stack([xs, np.full_like(xs, 1.0), np.full_like(xs, 0.3)])
    det = np.array([mech.det_j_at(p) for p in poses])
    k = int(np.flatnonzero(np.sign(det[:-1]) != np.sign(det[1:]))[0])
    lo, hi = poses[k], poses[k + 1]
    for _ in range(60):
        mid = (lo + hi) / 2
        if np.sign(mech.det_j_at(mid)) == np.sign(mech.det_j_at(lo)):
            lo = mid
        else:
            hi = mid
    return lo
