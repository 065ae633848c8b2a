"""Jobs and where they run: in this process, local worker processes (dead workers
retried, a time limit per job, progress through a queue) or any
``concurrent.futures.Executor`` (a Dask cluster's, :mod:`cga.experiments.pools`).
"""

from __future__ import annotations

import queue as queue_module
from collections.abc import Callable, Sequence
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from typing import Any, NamedTuple

from cga.experiments.pools import die_with_parent, local_pool

__all__ = ["Job", "WorkerFailure", "gather"]


class Job(NamedTuple):
    """A unit of work for an executor: ``fn(*args, tick=...)``, worth ``units`` of progress;
    ``label`` names it in messages (``"run 2 of layout 1 (OUT/config1/run-2)"``)."""

    fn: Callable[..., Any]
    args: tuple[Any, ...]
    units: int
    label: str = ""


def _call_with_queue(fn: Callable[..., Any], args: tuple[Any, ...], q: Any) -> Any:
    """Worker-side wrapper: progress ticks go to a queue shared with the parent."""
    return fn(*args, tick=(lambda n: q.put(n)) if q is not None else None)


class WorkerFailure(RuntimeError):
    """A job's worker process kept dying, or a job ran past its time limit."""


def _describe(job: Job) -> str:
    return job.label or f"{getattr(job.fn, '__name__', 'job')}{job.args[:2]!r}"


def _gather_local(jobs: Sequence[Job], make_pool: Callable[[], ProcessPoolExecutor],
                  tick: Callable[[int], None], on_done: Callable[[int, Any], None],
                  retries: int, timeout: float | None) -> list[Any]:
    """Local processes, with progress per generation through a queue.

    A worker that dies (``BrokenProcessPool``) is detected: the pool is rebuilt and
    the unfinished jobs are submitted again, at most ``retries`` times each (jobs
    are deterministic, so a retried run gives the same bytes).  A job still running
    after ``timeout`` seconds stops the pool's processes and raises.
    """
    import time
    from concurrent.futures.process import BrokenProcessPool
    from multiprocessing.managers import SyncManager

    results: list[Any] = [None] * len(jobs)
    left = set(range(len(jobs)))
    tries = [0] * len(jobs)
    # The queue's server process dies with us too (a plain Manager() would outlive kill -9).
    manager = SyncManager()
    manager.start(initializer=die_with_parent)
    try:
        q = manager.Queue()
        while left:
            pool = make_pool()
            started: dict[int, float] = {}
            index = {pool.submit(_call_with_queue, jobs[i].fn, jobs[i].args, q): i for i in sorted(left)}
            broken = False
            try:
                pending = set(index)
                while pending and not broken:
                    try:
                        tick(q.get(timeout=0.2))
                    except queue_module.Empty:
                        pass
                    now = time.monotonic()
                    for f in pending:
                        if f.running():
                            started.setdefault(index[f], now)
                    for f in [f for f in pending if f.done()]:
                        pending.discard(f)
                        i = index[f]
                        try:
                            results[i] = f.result()
                        except BrokenProcessPool:
                            broken = True
                            continue
                        left.discard(i)
                        on_done(i, results[i])
                    if timeout is not None:
                        late = [i for i, t0 in started.items() if i in left and now - t0 > timeout]
                        if late:
                            for proc in list(getattr(pool, "_processes", {}).values()):
                                proc.kill()
                            raise WorkerFailure(f"{_describe(jobs[late[0]])} ran longer than {timeout:g} s; stopped")
            finally:
                pool.shutdown(wait=not broken, cancel_futures=True)
            if broken:
                for i in left:
                    tries[i] += 1
                    if tries[i] > retries:
                        raise WorkerFailure(f"a worker process died {tries[i]} times while {_describe(jobs[i])} "
                                            f"was running or waiting; giving up (limit {retries} retries)")
        while True:
            try:
                tick(q.get_nowait())
            except queue_module.Empty:
                break
    finally:
        manager.shutdown()
    return results


def gather(jobs: Sequence[Job], executor: Executor | None, tick: Callable[[int], None],
           on_done: Callable[[int, Any], None], workers: int = 1, retries: int = 3,
           timeout: float | None = None) -> list[Any]:
    """Run ``jobs``; ``on_done(i, result)`` as each finishes; results in job order.

    * ``executor`` given (a Dask cluster's, say): jobs go there, progress per
      finished job; the executor handles its own failures.
    * else ``workers > 1``: local processes (:func:`_gather_local`: dead workers
      retried up to ``retries`` times, ``timeout`` seconds per job).
    * else in this process.
    """
    results: list[Any] = [None] * len(jobs)
    if executor is not None:
        index = {executor.submit(j.fn, *j.args): i for i, j in enumerate(jobs)}
        for f in as_completed(index):
            i = index[f]
            results[i] = f.result()
            tick(jobs[i].units)
            on_done(i, results[i])
        return results
    if workers > 1:
        return _gather_local(jobs, lambda: local_pool(workers), tick, on_done, retries, timeout)
    for i, job in enumerate(jobs):
        results[i] = job.fn(*job.args, tick=tick)
        on_done(i, results[i])
    return results


