"""The sweep's progress line."""

from __future__ import annotations

import math
import os
import sys
import time

__all__ = ["Progress"]


class Progress:
    """A one-line progress report (designs/s, ETA) on a terminal; silent when piped or in CI.

    ``enabled`` may instead be a callable ``progress(stage, done, total)`` (the Python API's
    progress callback, :func:`samm.runs.run_study`): it is then called, in place of the line,
    each time ``done`` grows (so the counts it receives increase strictly, the last being
    ``total`` once the stage ends), with this stage's name (``stage``).
    """

    def __init__(self, total: int, enabled=None, stream=None, *, stage: str = "sweep"):
        self.stream = sys.stderr if stream is None else stream
        self.callback = enabled if callable(enabled) else None
        if self.callback is not None:
            enabled = False
        elif enabled is None:
            enabled = self.stream.isatty() and not os.environ.get("CI")
        self.enabled = enabled
        self.total = total
        self.stage = stage
        self.reported = -1
        self.t0 = time.perf_counter()
        self.last = 0.0

    def start(self, done: int = 0) -> None:
        """Tell the callback (not the line) where the stage starts: ``done`` of ``total``."""
        if self.callback is not None and done > self.reported:
            self.reported = done
            self.callback(self.stage, int(done), int(self.total))

    def update(self, done: int, force: bool = False) -> None:
        if self.callback is not None and done > self.reported:
            self.reported = done
            self.callback(self.stage, int(done), int(self.total))
        if not self.enabled:
            return
        now = time.perf_counter()
        if not force and now - self.last < 0.1:
            return
        self.last = now
        elapsed = max(now - self.t0, 1e-9)
        rate = done / elapsed
        eta = (self.total - done) / rate if rate > 0 else math.inf
        width = 30
        filled = int(width * done / max(self.total, 1))
        bar = "#" * filled + "-" * (width - filled)
        self.stream.write(f"\r  sweep [{bar}] {done:>{len(str(self.total))}}/{self.total} designs"
                          f"  {rate:,.0f} designs/s  ETA {eta:5.1f} s ")
        self.stream.flush()

    def close(self) -> None:
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()

