"""The sweep's progress line."""

from __future__ import annotations

import math
import os
import sys
import time

__all__ = ["Progress"]


class Progress:
    """A one-line progress report (designs/s, ETA) on a terminal; silent when piped or in CI."""

    def __init__(self, total: int, enabled: bool | None = None, stream=None):
        self.stream = sys.stderr if stream is None else stream
        if enabled is None:
            enabled = self.stream.isatty() and not os.environ.get("CI")
        self.enabled = enabled
        self.total = total
        self.t0 = time.perf_counter()
        self.last = 0.0

    def update(self, done: int, force: bool = False) -> None:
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

