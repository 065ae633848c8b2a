"""The progress bar (tqdm): its estimate counts only the work, not the compile before it."""

from __future__ import annotations

import io
import re

import pytest

from cga.progress import Progress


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
