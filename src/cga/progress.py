"""The progress bar on stderr for long work: tqdm, started at the first finished unit.

tqdm does the rates, smoothing and terminal redraws.  Two things are ours:

* The bar starts when the first unit of work is done, and counts that unit (and any
  restored from a checkpoint) as already there (tqdm's ``initial``).  Before it, a
  fresh process compiles the evaluator with numba (about 18 s cold); counted as
  work, that made the first estimate of a run read "~57434s left".
* On a stream that is not a terminal (CI, a log file), tqdm redraws with carriage
  returns; here each redraw is a line of its own, at most every ``interval``
  seconds, so logs stay short and readable.
"""

from __future__ import annotations

import sys
from typing import TextIO

from tqdm import tqdm

__all__ = ["Progress"]

_FORMAT = "{desc} {bar:30} {n_fmt}/{total_fmt} {postfix}  {elapsed} elapsed, ~{remaining} left"


class _Lines:
    """A stream that gets each redraw of the bar as a whole line."""

    def __init__(self, stream: TextIO) -> None:
        self.stream = stream

    def write(self, text: str) -> int:
        line = text.replace("\r", "").rstrip()
        if line:
            self.stream.write(line + "\n")
        return len(text)

    def flush(self) -> None:
        self.stream.flush()


class Progress:
    """Counts units of work toward a total and shows the bar.

    Args:
        total: units of work in all.
        label: words before the bar.
        stream: where to draw (stderr by default).
        interval: seconds between lines when the stream is not a terminal.
        enabled: False draws nothing.
    """

    def __init__(self, total: int, label: str, stream: TextIO | None = None,
                 interval: float = 10.0, enabled: bool = True) -> None:
        self.total = max(int(total), 1)
        self.label = label
        self.stream = stream or sys.stderr
        self.interval = interval
        self.enabled = enabled
        self.done = 0
        self._bar: tqdm | None = None  # type: ignore[type-arg]

    def advance(self, n: int = 1, note: str | None = None) -> None:
        """Count ``n`` more units; ``note`` replaces the words after the bar."""
        self.done = min(self.done + n, self.total)
        if not self.enabled:
            return
        if self._bar is None:
            self._bar = self._start(self.done)
        else:
            self._bar.update(self.done - self._bar.n)
        if note is not None:
            self._bar.set_postfix_str(note, refresh=False)
        if self.done == self.total:
            self._bar.close()

    def _start(self, initial: int) -> tqdm:  # type: ignore[type-arg]
        """The bar, with the ``initial`` units done so far counted as already there."""
        tty = bool(getattr(self.stream, "isatty", lambda: False)())
        return tqdm(total=self.total, initial=initial, desc=self.label, bar_format=_FORMAT,
                    file=self.stream if tty else _Lines(self.stream), ascii=None if tty else ".#", dynamic_ncols=tty,
                    mininterval=0.1 if tty else self.interval, leave=True)
