"""Evaluators: score a whole population (the GA's only view of physics).

An evaluator is a callable ``(population (n, 7, 7) int16, keys (n,) uint64) ->
Scores``, made for one arena (the paper's evaluation) or for the trials of a task
(:class:`cga.scoring.trials.Trials`).  ``reference`` runs :func:`cga.scoring.trials.run_trials`
(:func:`cga.machine.executor.run_program` once per trial) on each program;
``fast`` runs the compiled kernel of :mod:`cga.scoring.fast`, which differential tests
hold equal to the reference.  Both are picklable, so they can be sent to worker
processes.
"""

from __future__ import annotations

import numpy as np

from collections.abc import Sequence
from concurrent.futures import Executor

from cga.controllers.reactive import ReactiveController, Sensing
from cga.world.evaluation import Evaluation
from cga.machine.program import Program
from cga.scoring.trials import Evaluate, Scores, Trials, as_trials, run_trials, trial_table
from cga.world.arena import Arena
from cga.world.robot import RobotModel

__all__ = ["EVALUATORS", "ReferenceEvaluator", "ReactiveReferenceEvaluator", "PooledEvaluator", "make_evaluator"]

#: Names accepted by ``--evaluator`` and the ``evaluator`` config key.
EVALUATORS = ("fast", "reference")


class ReferenceEvaluator:
    """Scores a population with the readable reference executor, trial by trial."""

    def __init__(self, trials: Trials | Arena, robot: RobotModel | None = None) -> None:
        self.trials = as_trials(trials, robot)

    def __call__(self, population: np.ndarray, keys: np.ndarray) -> Scores:
        return self.scores([Program.from_array(p) for p in population], keys)

    def scores(self, controllers: Sequence[Program | ReactiveController], keys: np.ndarray) -> Scores:
        """The scores of any controllers the reference runs (:func:`cga.scoring.trials.run_trials`)."""
        return self.score([run_trials(c, self.trials, int(k)) for c, k in zip(controllers, keys)])

    def score(self, runs: Sequence[Sequence[Evaluation]]) -> Scores:
        """The scores of runs already made: each controller's evaluations, one per trial,
        as :func:`cga.scoring.trials.run_trials` returns them."""
        t = trial_table(runs)
        return self.trials.scores(t["x"], t["y"], t["min_distance"], t["time_to_light"], t[self.trials.wall_field])


class ReactiveReferenceEvaluator(ReferenceEvaluator):
    """Scores batches of reactive controllers with the reference runner, as
    :class:`cga.scoring.fast.evaluator.ReactiveEvaluator` takes them: ``actions`` ``(n, states,
    longest, 3)``, ``lengths`` ``(n, states)``, keys ``(n,)``, and recurrent networks' packed
    vectors ``(n, NETWORK_SIZE)``."""

    def __init__(self, trials: Trials | Arena, sensing: Sensing, robot: RobotModel | None = None) -> None:
        super().__init__(trials, robot)
        self.sensing = Sensing(sensing)

    def __call__(self, actions: np.ndarray, lengths: np.ndarray, keys: np.ndarray,  # type: ignore[override]
                 networks: np.ndarray | None = None) -> Scores:
        nets = [None] * len(actions) if networks is None else list(networks)
        return self.scores([ReactiveController(self.sensing, a, n, net) for a, n, net in zip(actions, lengths, nets)],
                           keys)


def make_evaluator(name: str, trials: Trials | Arena, robot: RobotModel | None = None, memo: bool = True,
                   threads: int = 1) -> Evaluate:
    """The evaluator called ``name`` (one of :data:`EVALUATORS`) for ``trials``, or for
    the paper's evaluation in an arena with ``robot``.

    ``memo`` and ``threads`` are the fast evaluator's: look programs up in its exact
    memo (:mod:`cga.scoring.fast.memo`) first, and split each batch over that many threads.
    """
    trials = as_trials(trials, robot)
    if name == "reference":
        return ReferenceEvaluator(trials)
    if name == "fast":
        from cga.scoring.fast import FastEvaluator

        return FastEvaluator(trials, memo=memo, threads=threads)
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
