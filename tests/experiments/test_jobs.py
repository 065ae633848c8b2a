"""Where jobs run (cga.experiments.jobs): dead workers retried, a hanging job cut off, the same bytes."""

from __future__ import annotations

import os
import time

import pytest

from cga.experiments.jobs import Job, WorkerFailure, gather
from cga.experiments.run import RunTask, evolve_run
from tests.helpers import small_experiment

SMALL = small_experiment()



def _dies_once(marker: str, value: int, tick=None) -> int:  # type: ignore[no-untyped-def]
    if not os.path.exists(marker):
        open(marker, "w").close()
        os._exit(3)
    return value * 2


def _always_dies(tick=None) -> None:  # type: ignore[no-untyped-def]
    os._exit(3)


def _hangs(tick=None) -> None:  # type: ignore[no-untyped-def]
    time.sleep(120)


def _flaky_evolve(task, marker: str, tick=None):  # type: ignore[no-untyped-def]
    """evolve_run, whose worker dies in the middle of its third evaluation, once."""
    import cga.experiments.run as ex

    real = ex.make_evaluator

    def make(*args, **options):  # type: ignore[no-untyped-def]
        inner = real(*args, **options)
        calls = [0]

        def evaluate(pop, keys):  # type: ignore[no-untyped-def]
            calls[0] += 1
            if calls[0] == 3 and not os.path.exists(marker):
                open(marker, "w").close()
                os._exit(9)
            return inner(pop, keys)

        return evaluate

    ex.make_evaluator = make
    return ex.evolve_run(task, tick=tick)


def _noop(*_):  # type: ignore[no-untyped-def]
    return None


def test_a_dead_worker_is_detected_and_its_job_retried(tmp_path) -> None:
    jobs = [Job(_dies_once, (str(tmp_path / "m"), 21), 1), Job(_dies_once, (str(tmp_path / "m"), 5), 1)]
    assert gather(jobs, None, _noop, _noop, workers=2, retries=2) == [42, 10]


def test_a_run_whose_worker_died_mid_evaluation_ends_byte_identical(tmp_path) -> None:
    task = RunTask("2", 1, 1, SMALL, str(tmp_path / "run"))
    clean = evolve_run(task)
    [flaky] = gather([Job(_flaky_evolve, (task, str(tmp_path / "marker")), 4)], None, _noop, _noop, workers=2)
    assert (tmp_path / "marker").exists()      # the worker really died once
    assert flaky.files == clean.files


def test_past_the_retry_bound_a_clear_error() -> None:
    with pytest.raises(WorkerFailure, match="died 3 times"):
        gather([Job(_always_dies, (), 1)], None, _noop, _noop, workers=2, retries=2)


def test_a_hanging_job_is_cut_off() -> None:
    t0 = time.monotonic()
    with pytest.raises(WorkerFailure, match="longer than 1 s"):
        gather([Job(_hangs, (), 1)], None, _noop, _noop, workers=2, timeout=1.0)
    assert time.monotonic() - t0 < 30

