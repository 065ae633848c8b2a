"""How well a program does when the robot is not the model, or the layout is new (issue 11, item 6).

:func:`assess` runs one program over ``N`` trials of a task that it was not scored
on: the task's hidden test layouts (a task with a generator, each layout once per
start pose) or ``N`` fresh draws of its noise in its layout (any other task).  It
reports the success rate with a 95 % Wilson score interval (:mod:`cga.stats`), the
times to the light and the final distances.

The trials are one evaluation of :class:`cga.scoring.trials.Trials` with the key drawn from
``SeedSequence(seed, spawn_key=(ASSESS_KEY,))``: the numbers are the same for the
same program, task and seed, on any machine, and no training evaluation of a run
(whose keys come from its generations' streams) shares them.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from cga.controllers.reactive import ReactiveController
from cga.machine.program import Program
from cga.randomness import draw_keys
from cga.stats import SuccessRate, median_iqr
from cga.tasks import Task
from cga.scoring.trials import Trials, run_trials, trial_table
from cga.world.arena import Arena
from cga.world.noise import Noise
from cga.world.robot import RobotModel

__all__ = ["Assessment", "assess", "assessment_key", "assessment_trials", "hidden_success", "on_robot",
           "ASSESS_KEY", "DEFAULT_TRIALS"]

#: Spawn key of the stream an assessment draws its evaluation key from.
ASSESS_KEY = 20_000
#: Trials of an assessment by default (the issue's 200 unseen layouts).
DEFAULT_TRIALS = 200


@dataclass(frozen=True, slots=True)
class Assessment:
    """A program over the trials of an assessment.

    Attributes:
        task: the task's name.
        success: successes of ``trials``, with the 95 % Wilson interval.
        time_to_light_s: per trial, simulated seconds to the light (None: never).
        final_distance: per trial, the final distance to the light, units.
        fitness: per trial, the task's fitness.
        key: the evaluation key the trials ran with.
        seed: the seed it came from.
    """

    task: str
    success: SuccessRate
    time_to_light_s: tuple[float | None, ...]
    final_distance: tuple[float, ...]
    fitness: tuple[float, ...]
    key: int
    seed: int

    def summary(self) -> dict[str, object]:
        """The JSON object of ``cga robustness --json``."""
        reached = [t for t in self.time_to_light_s if t is not None]
        med, q1, q3 = median_iqr(self.final_distance)
        times = dict(zip(("median", "q1", "q3"), median_iqr(reached))) if reached else None
        return {
            "task": self.task, "trials": self.success.trials, "successes": self.success.successes,
            "success_rate": self.success.rate, "wilson_95": [self.success.low, self.success.high],
            "time_to_light_s": times, "final_distance": {"median": med, "q1": q1, "q3": q3},
            "seed": self.seed, "key": self.key,
        }

    def text(self) -> str:
        """Lines for the console."""
        reached = [t for t in self.time_to_light_s if t is not None]
        med, q1, q3 = median_iqr(self.final_distance)
        times = "never reached" if not reached else \
            "time to the light: median {:.1f} s (IQR {:.1f}-{:.1f} s)".format(*median_iqr(reached))
        return (f"{self.task}: {self.success.text()} of trials succeeded\n{times}; "
                f"final distance to the light: median {med:.1f} (IQR {q1:.1f}-{q3:.1f}) units")


def assessment_trials(task: Task, robot: RobotModel | None = None, trials: int = DEFAULT_TRIALS,
                      layout: Arena | None = None) -> Trials:
    """The trials an assessment runs: the first ``trials`` hidden test arenas of a task
    with a generator, else ``trials`` repeats of its arenas (their noise drawn anew);
    ``layout``: run in this arena instead (a program's own layout), start pose kept."""
    if trials < 1:
        raise ValueError("an assessment needs at least one trial")
    base = task.trials(robot, test=task.generator is not None)
    arenas = base.arenas
    if layout is not None:
        arenas = tuple(dataclasses.replace(layout, start=a.start) for a in arenas)
    if task.generator is not None and trials > len(arenas):
        raise ValueError(f"task {task.name!r} has {len(arenas)} test arenas: ask for at most {len(arenas)} trials")
    picked = tuple(arenas[t % len(arenas)] for t in range(trials))
    return dataclasses.replace(base, arenas=picked, combine="mean", quantile=None)


def assessment_key(seed: int) -> int:
    """The evaluation key of an assessment with ``seed``: the first of
    ``SeedSequence(seed, spawn_key=(ASSESS_KEY,))``'s keys (:func:`cga.randomness.draw_keys`)."""
    return int(draw_keys(np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(ASSESS_KEY,))), 1)[0])


def _outcomes(program: Program | ReactiveController, spec: Trials, keys: Sequence[int],
              evaluator: str = "fast") -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``x``, ``y``, ``time_to_light`` and the wall field (:attr:`~cga.scoring.trials.Trials.wall_field`) of every trial of ``spec``, one
    row per key: ``(len(keys), trials)`` (the fast evaluator runs them in one call)."""
    batch = np.array(keys, dtype=np.uint64)
    if evaluator == "fast":
        from cga.scoring.fast.evaluator import OUT_FIELDS, FastEvaluator, ReactiveEvaluator  # numba: loaded when used

        if isinstance(program, ReactiveController):
            n = len(batch)
            networks = None if program.network is None else np.repeat(program.network[None], n, axis=0)
            out = ReactiveEvaluator(spec, program.sensing).raw(np.repeat(program.actions[None], n, axis=0),
                                                                np.repeat(program.lengths[None], n, axis=0), batch,
                                                                networks)
        else:
            out = FastEvaluator(spec, memo=False).raw(np.repeat(program.to_array()[None], len(batch), axis=0), batch)
        x, y, ttl, band = (out[:, :, OUT_FIELDS.index(f)] for f in ("x", "y", "time_to_light", spec.wall_field))
        return x, y, ttl, band
    table = trial_table([run_trials(program, spec, int(k)) for k in batch])
    return table["x"], table["y"], table["time_to_light"], table[spec.wall_field]


def assess(program: Program | ReactiveController, task: Task, robot: RobotModel | None = None,
           trials: int = DEFAULT_TRIALS, seed: int = 0, layout: Arena | None = None, evaluator: str = "fast",
           record: bool = False) -> tuple[Assessment, list | None]:  # type: ignore[type-arg]
    """Assess ``program`` (machine code, or a reactive controller) on ``trials`` trials
    of ``task`` (see :func:`assessment_trials`).

    Returns the assessment and, with ``record``, each trial's recorded evaluation
    (the reference's, for plotting the tracks).
    """
    spec = assessment_trials(task, robot, trials, layout)
    result = _judged(program, spec, task.name, seed, evaluator)
    recorded = run_trials(program, spec, result.key, record=True) if record else None
    return result, recorded


def _judged(program: Program | ReactiveController, spec: Trials, name: str, seed: int,
            evaluator: str = "fast") -> Assessment:
    """The :class:`Assessment` of ``program`` in the trials ``spec``, with :func:`assessment_key` ``(seed)``."""
    key = assessment_key(seed)
    x, y, ttl, band = (v[0] for v in _outcomes(program, spec, [key], evaluator))
    ok = spec.trial_success(ttl, band)
    fit = spec.trial_fitness(x, y, band)
    goals = [a.scene.goal for a in spec.arenas]  # the light at (0, 0) unless a task names a goal (issue 19)
    return Assessment(
        task=name, success=SuccessRate.of(int(ok.sum()), len(ok)),
        time_to_light_s=tuple(None if t < 0 else float(t) / 100.0 for t in ttl),
        final_distance=tuple(float(math.hypot(a - gx, b - gy)) for a, b, (gx, gy) in zip(x, y, goals)),
        fitness=tuple(float(f) for f in fit), key=key, seed=seed)


def on_robot(program: Program | ReactiveController, trials: Trials, noise: Noise, count: int = DEFAULT_TRIALS,
             seed: int = 0, name: str = "the robot model") -> Assessment:
    """The check before download (issue 23): ``program`` in its own ``trials`` (their
    arenas in turn, ``count`` trials in all), each with fresh draws of ``noise``, the
    success judged as the trials judge it (the light reached within the radius; wall
    following for half the timer; wall coverage: all 40 stretches), with the key of :func:`assessment_key` ``(seed)``."""
    if count < 1:
        raise ValueError("a check needs at least one trial")
    arenas = tuple(trials.arenas[t % trials.count] for t in range(count))
    spec = dataclasses.replace(trials, arenas=arenas, noise=noise, combine="mean", quantile=None)
    return _judged(program, spec, name, seed)


def hidden_success(controller: Program | ReactiveController, task: Task, robot: RobotModel | None,
                   seeds: Sequence[int]) -> list[float] | None:
    """Per seed, the share of ``task``'s first 200 hidden test trials (fewer if it has fewer)
    in which ``controller`` succeeds, assessed with that seed (:func:`assess`'s rate, for
    all seeds at once: the test layouts are made once); None for a task without a generator."""
    if task.generator is None:
        return None
    trials = min(DEFAULT_TRIALS, task.generator.test_count * len(task.starts))
    spec = assessment_trials(task, robot, trials)
    _, _, ttl, band = _outcomes(controller, spec, [assessment_key(s) for s in seeds])
    return [float(row.mean()) for row in spec.trial_success(ttl, band)]
