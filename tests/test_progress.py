"""The progress bar (tqdm): its estimate counts only the work, not the compile before it;
a plan of jobs of several kinds gets the time left from each kind's finished jobs."""

from __future__ import annotations

import io
import re

import pytest

from cga.progress import Forecast, Progress


class _Clock:
    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def _seconds_left(text: str) -> int:
    m = re.findall(r"~(\d+):(\d+) left", text)
    assert m, text
    minutes, seconds = m[-1]
    return int(minutes) * 60 + int(seconds)


def test_the_first_estimate_does_not_count_the_compile(monkeypatch: pytest.MonkeyPatch) -> None:
    import tqdm.std

    clock = _Clock()
    monkeypatch.setattr(tqdm.std, "time", clock)
    stream = io.StringIO()
    bar = Progress(101, "evolve", stream=stream, interval=0.0)
    clock.now = 600.0   # numba compiles, generation 0 is evaluated
    bar.advance()
    clock.now = 601.0   # then one generation takes one second
    bar.advance()
    assert _seconds_left(stream.getvalue()) == 99


def test_resumed_work_is_not_counted_either(monkeypatch: pytest.MonkeyPatch) -> None:
    import tqdm.std

    clock = _Clock()
    monkeypatch.setattr(tqdm.std, "time", clock)
    stream = io.StringIO()
    bar = Progress(351, "evolve", stream=stream, interval=0.0)
    clock.now = 5.0
    bar.advance(301)  # the checkpoint's generations, restored at once
    for _ in range(10):
        clock.now += 2.0
        bar.advance()
    assert _seconds_left(stream.getvalue()) == 2 * 40


def test_a_log_gets_whole_lines_and_the_note(monkeypatch: pytest.MonkeyPatch) -> None:
    stream = io.StringIO()
    bar = Progress(3, "reproduce (2 runs)", stream=stream, interval=0.0)
    for i in range(3):
        bar.advance(note=f"run {i}")
    text = stream.getvalue()
    assert "\r" not in text and text.endswith("\n")
    assert "reproduce (2 runs)" in text and "3/3" in text and "run 2" in text


def test_disabled_writes_nothing() -> None:
    stream = io.StringIO()
    bar = Progress(3, "x", stream=stream, enabled=False)
    bar.advance(3)
    assert stream.getvalue() == ""


def test_a_forecast_costs_each_kind_by_its_own_finished_jobs() -> None:
    # two kinds, 100 units a job: "slow" takes 90 s a job, "fast" 10 s
    forecast = Forecast(["slow", "slow", "slow", "fast", "fast", "fast"], [100] * 6, workers=2)
    assert forecast.seconds_left(0) is None and forecast.words(0) is None  # nothing timed yet
    forecast.finished(0, 90.0)
    # one kind timed: the other costs the mean (0.9 s a unit), and the forecast says so
    assert forecast.seconds_left(100) == pytest.approx((5 * 90.0 / 2, 1))
    assert forecast.words(100) == "~03:45 left (rough: 1 of 2 kinds not timed yet)"
    forecast.finished(3, 10.0)
    # jobs 1, 2 (slow) and 4, 5 (fast) left: 200 s of work on 2 workers
    assert forecast.seconds_left(200) == pytest.approx((100.0, 0))
    assert forecast.words(200) == "~01:40 left"
    # half the units left are done (the running jobs): half the work is left
    assert forecast.seconds_left(400) == pytest.approx((50.0, 0))
    forecast.finished(3, 999.0)  # a job is timed once
    assert forecast.seconds_left(200) == pytest.approx((100.0, 0))
    for job in (1, 2, 4):
        forecast.finished(job, 50.0)
    # job 5 (fast) left: fast now costs (10 + 50) / 200 s a unit, and one job runs on one worker
    assert forecast.seconds_left(500) == pytest.approx((30.0, 0))
    assert forecast.seconds_left(600) == pytest.approx((0.0, 0))  # (its units all counted, not yet finished)
    forecast.finished(5, 31.0)
    assert forecast.seconds_left(600) == (0.0, 0)


def test_a_kind_timed_before_a_resume_counts_and_a_plan_must_match() -> None:
    forecast = Forecast(["neat", "ga"], [10, 10], workers=4)
    forecast.timed("neat", 10, 40.0)  # a cell of an earlier invocation
    assert forecast.seconds_left(0) == pytest.approx((40.0, 1))
    with pytest.raises(ValueError):
        Forecast(["neat"], [10, 10], workers=1)


def test_the_bar_shows_the_forecast_once_a_job_has_finished(monkeypatch: pytest.MonkeyPatch) -> None:
    import tqdm.std

    clock = _Clock()
    monkeypatch.setattr(tqdm.std, "time", clock)
    stream = io.StringIO()
    forecast = Forecast(["slow", "fast", "fast"], [100, 100, 100], workers=1)
    bar = Progress(300, "compare", stream=stream, interval=0.0, forecast=forecast)
    clock.now = 10.0
    bar.advance(50)
    clock.now = 100.0
    bar.advance(50)
    # by the rate of units alone: 200 units at 50 units in 90 s
    assert _seconds_left(stream.getvalue()) == 360
    bar.finished(0, 100.0)
    clock.now = 101.0
    bar.advance(60)
    # job 0 took 1 s a unit, the other kind costs the same until timed; 60 of the 200 units left are done
    last = stream.getvalue().splitlines()[-1]
    assert last.endswith(" 160/300   01:31 elapsed, ~02:20 left (rough: 1 of 2 kinds not timed yet)"), last
    bar.finished(1, 20.0)
    clock.now = 102.0
    bar.advance(100)
    # job 2 left, 60 of its 100 units done, at 0.2 s a unit
    assert stream.getvalue().splitlines()[-1].endswith(" 260/300   01:32 elapsed, ~00:08 left"), stream.getvalue()
