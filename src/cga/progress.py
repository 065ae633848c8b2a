"""A progress bar on stderr for long work (no dependency).

On a terminal it redraws one line; otherwise (CI, a log file) it prints a line
at most every ``interval`` seconds, so logs stay short.
"""

from __future__ import annotations

import sys
import time
from typing import TextIO

__all__ = ["Progress"]


class Progress:
    """Counts units of work toward a total and shows the bar.

    Args:
        total: units of work in all.
        label: words before the bar.
        stream: where to draw (stderr by default).
        interval: seconds between lines when the stream is not a terminal.
    """

    def __init__(self, total: int, label: str, stream: TextIO | None = None,
                 interval: float = 10.0, enabled: bool = True) -> None:
        self.total = max(int(total), 1)
        self.label = label
        self.stream = stream or sys.stderr
        self.interval = interval
        self.enabled = enabled
        self.done = 0
        self.note = ""
        self._t0 = time.monotonic()
        self._last = 0.0
        self._tty = bool(getattr(self.stream, "isatty", lambda: False)())

    def advance(self, n: int = 1, note: str | None = None) -> None:
        """Count ``n`` more units; ``note`` replaces the words after the bar."""
        self.done = min(self.done + n, self.total)
        if note is not None:
            self.note = note
        now = time.monotonic()
        if self._tty or now - self._last >= self.interval or self.done == self.total:
            self._last = now
            self._draw(now)

    def _draw(self, now: float) -> None:
        if not self.enabled:
            return
        width = 30
        filled = int(width * self.done / self.total)
        elapsed = now - self._t0
        eta = elapsed / self.done * (self.total - self.done) if self.done else 0.0
        line = (f"{self.label} [{'#' * filled}{'.' * (width - filled)}] "
                f"{self.done}/{self.total} {self.note}  {elapsed:5.0f}s elapsed, ~{eta:.0f}s left")
        if self._tty:
            self.stream.write("\r" + line[:160].ljust(100))
            if self.done == self.total:
                self.stream.write("\n")
        else:
            self.stream.write(line + "\n")
        self.stream.flush()
