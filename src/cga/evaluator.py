"""Evaluators: score a whole population in one arena (the GA's only view of physics).

An evaluator is a callable ``(population (n, 7, 7) int16, keys (n,) uint64) ->
Scores``.  ``reference`` runs :func:`cga.executor.run_program` on each program;
``fast`` runs the compiled kernel of :mod:`cga.fast`, which differential tests
hold equal to the reference.  Both are picklable, so they can be sent to worker
processes.
"""

from __future__ import annotations

import numpy as np

from concurrent.futures import Executor

from cga.executor import run_program
from cga.ga import Evaluate, Scores
from cga.program import Program
from cga.world.arena import Arena
from cga.world.robot import RobotModel

__all__ = ["EVALUATORS", "ReferenceEvaluator", "PooledEvaluator", "make_evaluator"]

#: Names accepted by ``--evaluator`` and the ``evaluator`` config key.
EVALUATORS = ("fast", "reference")


class ReferenceEvaluator:
    """Scores a population with the readable reference executor."""

    def __init__(self, arena: Arena, robot: RobotModel | None = None) -> None:
        self.arena = arena
        self.robot = robot or RobotModel()

    def __call__(self, population: np.ndarray, keys: np.ndarray) -> Scores:
        results = [
            run_program(Program.from_array(p), self.arena, self.robot, int(k))
            for p, k in zip(population, keys)
        ]
        ttl = [np.nan if r.time_to_light is None else r.time_to_light for r in results]
        return Scores(
            np.array([r.fitness for r in results]),
            np.array([r.min_distance for r in results]),
            np.array(ttl, dtype=np.float64),
            np.array([r.x for r in results]),
            np.array([r.y for r in results]),
        )


def make_evaluator(name: str, arena: Arena, robot: RobotModel | None = None, memo: bool = True,
                   threads: int = 1) -> Evaluate:
    """The evaluator called ``name`` (one of :data:`EVALUATORS`).

    ``memo`` and ``threads`` are the fast evaluator's: look programs up in its exact
    memo (:mod:`cga.fast.memo`) first, and split each batch over that many threads.
    """
    if name == "reference":
        return ReferenceEvaluator(arena, robot)
    if name == "fast":
        from cga.fast import FastEvaluator

        return FastEvaluator(arena, robot, memo=memo, threads=threads)
    raise ValueError(f"unknown evaluator {name!r} (choose from {', '.join(EVALUATORS)})")


class PooledEvaluator:
    """Spreads the individuals of one population over an executor.

    The population is cut into ``parts`` contiguous chunks (more chunks than
    workers balance the programs that run to the timer against those that halt
    early); the scores are joined in order, so the result is the same as the
    inner evaluator's on the whole population.

    Args:
        inner: a picklable evaluator (``fast`` or ``reference``).
        executor: where the chunks go.
        parts: number of chunks.
    """

    def __init__(self, inner: Evaluate, executor: Executor, parts: int) -> None:
        self.inner = inner
        self.executor = executor
        self.parts = max(1, parts)

    def __call__(self, population: np.ndarray, keys: np.ndarray) -> Scores:
        chunks = [c for c in np.array_split(np.arange(len(population)), self.parts) if len(c)]
        futures = [self.executor.submit(self.inner, population[c], keys[c]) for c in chunks]
        parts = [f.result() for f in futures]
        return Scores(*(np.concatenate(field) for field in zip(*parts)))
