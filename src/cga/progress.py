"""The progress bar on stderr for long work: tqdm, started at the first finished unit.

tqdm does the rates, smoothing and terminal redraws.  Two things are ours:

* The bar starts when the first unit of work is done, and counts that unit (and any
  restored from a checkpoint) as already there (tqdm's ``initial``).  Before it, a
  fresh process compiles the evaluator with numba (about 18 s cold); counted as
  work, that made the first estimate of a run read "~57434s left".
* On a stream that is not a terminal (CI, a log file), tqdm redraws with carriage
  returns; here each redraw is a line of its own, at most every ``interval``
  seconds, so logs stay short and readable.
* A plan of jobs of several kinds (a study's methods) gets a :class:`Forecast`: the
  time left from the jobs of each kind finished so far.  Counting evaluations alone,
  a study's bar read "~4:07:47 left" five minutes into a study that took 74 minutes:
  its methods differ several times over in the cost of an evaluation, and a run's
  evaluations get cheaper as it goes (the memo finds more of them).
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from typing import Any, Protocol, TextIO

from tqdm import tqdm

__all__ = ["Progress", "Forecast", "MakeProgress"]

_FORMAT = "{desc} {bar:30} {n_fmt}/{total_fmt} {postfix}  {elapsed} elapsed, ~{remaining} left"
#: The format once a :class:`Forecast` can tell: ``{left}`` is its words.
_FORECAST_FORMAT = "{desc} {bar:30} {n_fmt}/{total_fmt} {postfix}  {elapsed} elapsed, {left}"


class Forecast:
    """The wall seconds left of a plan of jobs, each of a kind, from the jobs finished so far.

    A kind's cost is the wall seconds of its finished jobs over their units (a study's
    cell: seconds per evaluation of its method); a job of a kind with none finished yet
    costs the mean over every finished job, and the forecast says it is rough.  The units
    done in unfinished jobs (the running ones) count against their cost pro rata, and
    the work left is shared by ``workers`` at once (at most one a job).

    Args:
        kinds: each job's kind, in the plan's order (a study's cell: its method).
        units: each job's units of work (the counter's units: a cell's evaluations).
        workers: jobs run at once (local worker processes).
        noun: what a kind is, in the words (``"method"``).
    """

    def __init__(self, kinds: Sequence[str], units: Sequence[int], workers: int, noun: str = "kind") -> None:
        if len(kinds) != len(units):
            raise ValueError("a forecast needs one kind per job")
        self.noun = noun
        self.kinds = tuple(kinds)
        self.units = tuple(int(u) for u in units)
        self.workers = max(1, int(workers))
        self.wall: dict[int, float] = {}
        self._timed: dict[str, list[float]] = {}  # kind -> [seconds, units] of its finished jobs

    def finished(self, job: int, wall_s: float) -> None:
        """Job ``job`` (its index in the plan) took ``wall_s`` seconds."""
        if job not in self.wall:
            self.wall[job] = float(wall_s)
            self.timed(self.kinds[job], self.units[job], wall_s)

    def timed(self, kind: str, units: int, wall_s: float) -> None:
        """A job of ``kind`` outside the plan (one finished before a resume) took ``wall_s`` seconds for ``units``."""
        seconds_units = self._timed.setdefault(kind, [0.0, 0.0])
        seconds_units[0] += float(wall_s)
        seconds_units[1] += float(units)

    def seconds_left(self, done: int) -> tuple[float, int] | None:
        """``(seconds, untimed)`` with ``done`` units of the plan counted so far: the
        wall seconds left, and how many kinds with jobs left have no finished job yet
        (their jobs cost the mean); None before any job is timed."""
        if not self._timed:
            return None
        total_s = sum(s for s, _ in self._timed.values())
        total_u = sum(u for _, u in self._timed.values())
        mean = total_s / total_u if total_u > 0 else 0.0
        left = [j for j in range(len(self.units)) if j not in self.wall]
        if not left:
            return 0.0, 0
        units_left = sum(self.units[j] for j in left)
        partial = min(max(done - sum(self.units[j] for j in self.wall), 0), units_left)
        share = 1.0 - partial / units_left if units_left > 0 else 0.0
        work = 0.0
        untimed: set[str] = set()
        for j in left:
            timed = self._timed.get(self.kinds[j])
            if timed is None or timed[1] <= 0:
                untimed.add(self.kinds[j])
            cost = timed[0] / timed[1] if timed is not None and timed[1] > 0 else mean
            work += self.units[j] * cost
        return work * share / min(self.workers, len(left)), len(untimed)

    def words(self, done: int) -> str | None:
        """``"~1:10:00 left"``, with how rough it is; None before any job is timed."""
        told = self.seconds_left(done)
        if told is None:
            return None
        seconds, untimed = told
        text = f"~{tqdm.format_interval(seconds)} left"
        if untimed:
            kinds = len(set(self.kinds))
            text += f" (rough: {untimed} of {kinds} {self.noun}{'' if kinds == 1 else 's'} not timed yet)"
        return text


class _Bar(tqdm):  # type: ignore[type-arg]
    """tqdm, with the words of a :class:`Forecast` as the field ``{left}``."""

    def __init__(self, *args: Any, forecast: Forecast | None = None, **kwargs: Any) -> None:
        self.forecast = forecast  # before tqdm's first draw, which may show it
        super().__init__(*args, **kwargs)

    @property
    def format_dict(self) -> dict[str, Any]:
        values = dict(super().format_dict)
        if self.forecast is not None:
            values["left"] = self.forecast.words(int(values["n"])) or ""
        return values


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
        forecast: the time left from the jobs finished (:meth:`finished`), once one is;
            before, tqdm's rate of units.
    """

    def __init__(self, total: int, label: str, stream: TextIO | None = None,
                 interval: float = 10.0, enabled: bool = True, forecast: Forecast | None = None) -> None:
        self.total = max(int(total), 1)
        self.label = label
        self.stream = stream or sys.stderr
        self.interval = interval
        self.enabled = enabled
        self.done = 0
        self.forecast = forecast
        self._bar: _Bar | None = None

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

    def finished(self, job: int, wall_s: float) -> None:
        """Job ``job`` of the forecast's plan took ``wall_s`` seconds (nothing without a forecast)."""
        if self.forecast is None:
            return
        self.forecast.finished(job, wall_s)
        if self._bar is not None and self._bar.forecast is None:
            self._bar.forecast = self.forecast
            self._bar.bar_format = _FORECAST_FORMAT

    def _start(self, initial: int) -> _Bar:
        """The bar, with the ``initial`` units done so far counted as already there."""
        tty = bool(getattr(self.stream, "isatty", lambda: False)())
        timed = self.forecast is not None and self.forecast.seconds_left(initial) is not None
        return _Bar(total=self.total, initial=initial, desc=self.label, bar_format=_FORECAST_FORMAT if timed else _FORMAT,
                    file=self.stream if tty else _Lines(self.stream), ascii=None if tty else ".#", dynamic_ncols=tty,
                    mininterval=0.1 if tty else self.interval, leave=True, forecast=self.forecast if timed else None)


class MakeProgress(Protocol):
    """What a long command takes to show its progress: ``make(total_units, runs)``, and
    ``forecast`` for a plan of jobs of several kinds."""

    def __call__(self, total: int, runs: int, forecast: Forecast | None = None) -> Progress: ...
