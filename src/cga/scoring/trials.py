"""The trials of one evaluation, and how they make one score (issue 11).

The paper evaluates a program once, in one arena, with the model robot, by
Equation (1) at its final position (§IV.B).  A task (:mod:`cga.tasks`) may ask for
several trials per evaluation: several layouts, start poses, repeats, a noisy
robot; and for another fitness, wall following (§III.A).  :class:`Trials` is what
an evaluator needs of that, as plain data: one arena (with its start pose) per
trial, the robot, the noise, the fitness function and how the trials' fitnesses
combine.  :func:`run_trials` is the reference, the specification: it runs
:func:`cga.machine.executor.run_program` once per trial, trial ``t`` with the key
:func:`cga.randomness.trial_key` ``(key, t)``.  The compiled evaluator runs all
trials of a population in one call (:mod:`cga.scoring.fast.evaluator`) and is tested
against it.

One trial with the paper's robot and fitness is the paper's evaluation, bit for
bit: trial 0 keeps the evaluation's key, the noise draws nothing, and the mean of
one number is that number.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from cga.controllers.reactive import ReactiveController
from cga.controllers.reactive_executor import run_reactive
from cga.world.evaluation import MAX_FITNESS, Evaluation, fitness
from cga.machine.executor import run_program
from cga.machine.program import Program
from cga.randomness import trial_key
from cga.machine.trace import Trace
from cga.world.arena import Arena
from cga.world.noise import Noise
from cga.world.robot import QUANTA_PER_TICK, RobotModel
from cga.world.walls import N_STRETCHES, SAMPLE_QUANTA

__all__ = ["Trials", "Scores", "Evaluate", "as_trials", "run_trials", "trial_table", "FITNESS_FUNCTIONS", "COMBINE", "WALL_SUCCESS",
           "WALL_MEASURES", "WallMeasure"]

#: Ways to combine the trials of one evaluation into one fitness.
COMBINE = ("mean", "min", "quantile")
#: A wall-following trial succeeds when the robot follows a wall for this part of the timer.
WALL_SUCCESS = 0.5


class WallMeasure(NamedTuple):
    """How a wall fitness reads a trial: the evaluation's ``field`` (``band_samples`` or
    ``band_cover``), that field as a fitness, the best fitness there is and the fitness
    at which a trial succeeds (both from the timer, ticks), and what it counts in words."""

    field: str
    score: Callable[[np.ndarray], np.ndarray]
    best: Callable[[float], float]
    success: Callable[[float], float]
    words: str


#: The wall fitnesses (:mod:`cga.world.walls`): ``wall-following`` the ticks spent moving
#: in the band along the walls (``docs/model.md`` item 38), ``wall-coverage`` the band's
#: stretches moved in, 0 to :data:`cga.world.walls.N_STRETCHES` (item 89).
WALL_MEASURES = {
    "wall-following": WallMeasure(
        "band_samples", lambda band: band * (SAMPLE_QUANTA / QUANTA_PER_TICK),
        lambda timer: timer, lambda timer: WALL_SUCCESS * timer, "ticks along the walls"),
    "wall-coverage": WallMeasure(
        "band_cover", lambda band: np.bitwise_count(band.astype(np.int64)).astype(np.float64),
        lambda timer: float(N_STRETCHES), lambda timer: float(N_STRETCHES), "stretches of the band along the walls"),
}
#: Fitness functions: ``paper`` is Equation (1) at the final position (§IV.B), then
#: :data:`WALL_MEASURES`.
FITNESS_FUNCTIONS = ("paper", *WALL_MEASURES)


class Scores(NamedTuple):
    """What an evaluator returns for a population: arrays of shape ``(n,)``.

    ``time_to_light`` is in ticks, NaN where the robot never reached the light.
    """

    fitness: np.ndarray
    min_distance: np.ndarray
    time_to_light: np.ndarray
    x: np.ndarray
    y: np.ndarray


#: An evaluator: ``(population (n, *chromosome.shape) int16, keys (n,) uint64) -> Scores``
#: (``(n, 7, 7)`` for the machine code).
Evaluate = Callable[[np.ndarray, np.ndarray], Scores]


@dataclass(frozen=True, slots=True)
class Trials:
    """What one evaluation runs, trial by trial, and how the trials make a fitness.

    Attributes:
        arenas: one arena per trial, each with its start pose (repeats are listed again).
        robot: the physical constants, timer and success radius included.
        noise: the robot's departures from the model, drawn anew in each trial.
        fitness: one of :data:`FITNESS_FUNCTIONS`.
        combine: ``"mean"``, ``"min"`` or ``"quantile"`` of the trials' fitnesses.
        quantile: the quantile in [0, 1] with ``combine = "quantile"``.
    """

    arenas: tuple[Arena, ...]
    robot: RobotModel = field(default_factory=RobotModel)
    noise: Noise = Noise()
    fitness: str = "paper"
    combine: str = "mean"
    quantile: float | None = None

    def __post_init__(self) -> None:
        if not self.arenas:
            raise ValueError("trials need at least one arena")
        if len({(a.width, a.height) for a in self.arenas}) != 1:
            raise ValueError("the arenas of one evaluation must have the same size")
        if self.fitness not in FITNESS_FUNCTIONS:
            raise ValueError(f"fitness must be one of {', '.join(FITNESS_FUNCTIONS)}")
        if self.combine not in COMBINE:
            raise ValueError(f"combine must be one of {', '.join(COMBINE)}")
        if (self.combine == "quantile") != (self.quantile is not None):
            raise ValueError("a quantile goes with combine = 'quantile', and only with it")

    @property
    def count(self) -> int:
        """Trials per evaluation."""
        return len(self.arenas)

    @property
    def combined(self) -> str:
        """How the trials make one fitness, in words: ``"mean of 5 trials"``,
        ``"minimum of 5 trials"``, ``"0.1 quantile of 5 trials"``."""
        how = f"{self.quantile:g} quantile" if self.combine == "quantile" else \
            {"mean": "mean", "min": "minimum"}[self.combine]
        return f"{how} of {self.count} trial{'s' if self.count != 1 else ''}"

    @property
    def walls(self) -> bool:
        """Whether the trials count wall-following samples and stretches."""
        return self.fitness in WALL_MEASURES

    @property
    def wall_field(self) -> str:
        """The evaluation's field that the fitness takes as ``band``
        (:attr:`WallMeasure.field`; ``band_samples``, unused, for Equation (1))."""
        return WALL_MEASURES[self.fitness].field if self.walls else "band_samples"

    def trial_fitness(self, x: np.ndarray, y: np.ndarray, band: np.ndarray) -> np.ndarray:
        """Each trial's fitness from its final position (``(n, trials)``; Equation (1) to
        the trial's goal, :attr:`cga.world.scene.Scene.goal`) or its :attr:`wall_field`
        (:attr:`WallMeasure.score`)."""
        if self.walls:
            return WALL_MEASURES[self.fitness].score(np.asarray(band, dtype=np.float64))
        xs, ys = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
        goals = np.array([a.scene.goal for a in self.arenas], dtype=np.float64)  # (trials, 2), issue 19
        # Equation (1) to each trial's goal, elementwise (x - 0.0 is x, bit for bit)
        return np.asarray(fitness(xs - goals[:, 0], ys - goals[:, 1]))  # type: ignore[arg-type]

    @property
    def fitness_words(self) -> str:
        """What a trial's fitness counts, in words."""
        return WALL_MEASURES[self.fitness].words if self.walls else "Equation (1)"

    @property
    def best_fitness(self) -> float:
        """The highest trial fitness there is: :data:`cga.world.evaluation.MAX_FITNESS`,
        or :attr:`WallMeasure.best` of the timer."""
        return WALL_MEASURES[self.fitness].best(float(self.robot.timer_ticks)) if self.walls else MAX_FITNESS

    @property
    def wall_success(self) -> float:
        """The trial fitness at which a wall task's trial succeeds (:attr:`WallMeasure.success`):
        :data:`WALL_SUCCESS` of the timer (ticks) for ``wall-following``, every stretch
        (a lap) for ``wall-coverage``."""
        return WALL_MEASURES[self.fitness].success(float(self.robot.timer_ticks))

    def trial_words(self, evaluation: Evaluation) -> str:
        """A trial's outcome in words, for a figure's caption: on a wall task its fitness by
        :attr:`fitness_words` and whether it succeeded (``fitness 37 (stretches of the band
        along the walls), not a success``), else :meth:`cga.world.evaluation.Evaluation.outcome`."""
        if not self.walls:
            return evaluation.outcome()
        measure = WALL_MEASURES[self.fitness]
        value = float(measure.score(np.array([float(getattr(evaluation, measure.field))]))[0])
        return f"fitness {value:.0f} ({self.fitness_words}), {'a success' if value >= self.wall_success else 'not a success'}"

    def trial_success(self, time_to_light: np.ndarray, band: np.ndarray) -> np.ndarray:
        """Whether each trial succeeded: it reached the light (``time_to_light`` ticks,
        negative or NaN for never), or, on a wall task, its fitness reached
        :attr:`wall_success` (``band`` its :attr:`wall_field`)."""
        if self.walls:
            return self.trial_fitness(np.zeros_like(band), np.zeros_like(band), band) >= self.wall_success
        ttl = np.asarray(time_to_light, dtype=np.float64)
        return ttl >= 0.0

    def combine_fitness(self, values: np.ndarray) -> np.ndarray:
        """One fitness per program from ``(n, trials)`` fitnesses: their mean, minimum
        or quantile (numpy's linear interpolation between order statistics)."""
        values = np.asarray(values, dtype=np.float64)
        if values.ndim != 2 or values.shape[1] < 1:
            raise ValueError(f"expected an (n, trials) array, got shape {values.shape}")
        if self.combine == "mean":
            return values.mean(axis=1)
        if self.combine == "min":
            return values.min(axis=1)
        assert self.quantile is not None
        return np.quantile(values, self.quantile, axis=1)

    def scores(self, x: np.ndarray, y: np.ndarray, min_distance: np.ndarray, time_to_light: np.ndarray,
               band: np.ndarray) -> Scores:
        """The GA's scores from ``(n, trials)`` arrays (``time_to_light`` negative for never).

        Fitness is the trials' combined; the least distance to the light is the least
        of any trial; the time to the light is the trials' mean where every trial
        reached it (NaN otherwise); the position is trial 0's.
        """
        ttl = np.asarray(time_to_light, dtype=np.float64)
        fit = self.combine_fitness(self.trial_fitness(x, y, band))
        every = (ttl >= 0.0).all(axis=1)
        mean_ttl = np.where(every, ttl.mean(axis=1), np.nan)
        return Scores(fit, np.asarray(min_distance, dtype=np.float64).min(axis=1), mean_ttl,
                      np.asarray(x, dtype=np.float64)[:, 0].copy(), np.asarray(y, dtype=np.float64)[:, 0].copy())


def trial_table(runs: Sequence[Sequence[Evaluation]]) -> dict[str, np.ndarray]:
    """``(n, trials)`` arrays of ``x``, ``y``, ``min_distance``, ``time_to_light``
    (ticks, -1 for never, as the kernel's), ``band_samples`` and ``band_cover`` from each program's
    evaluations, trial by trial: what :meth:`Trials.scores` and the trial functions take."""
    def column(get: Callable[[Evaluation], float]) -> np.ndarray:
        return np.array([[get(r) for r in trials] for trials in runs], dtype=np.float64).reshape(
            len(runs), len(runs[0]) if runs else 0)

    return {"x": column(lambda r: r.x), "y": column(lambda r: r.y), "min_distance": column(lambda r: r.min_distance),
            "time_to_light": column(lambda r: -1.0 if r.time_to_light is None else r.time_to_light),
            "band_samples": column(lambda r: r.band_samples), "band_cover": column(lambda r: r.band_cover)}


def as_trials(trials: Trials | Arena, robot: RobotModel | None = None) -> Trials:
    """``trials`` itself, or the one trial of the paper's evaluation in an arena."""
    if isinstance(trials, Arena):
        return Trials((trials,), robot or RobotModel())
    if robot is not None:
        raise ValueError("trials carry their robot; give a robot only with an arena")
    return trials


def run_trials(controller: Program | ReactiveController, trials: Trials, key: int = 0, record: bool = False,
               trace: Trace | None = None, only: int | None = None) -> list[Evaluation]:
    """Run ``controller`` in every trial (the reference: :func:`cga.machine.executor.run_program`
    for machine code, :func:`cga.controllers.reactive_executor.run_reactive` for a
    reactive controller); trial ``t`` with :func:`cga.randomness.trial_key` ``(key, t)``.
    ``only``: just that trial (a list of one), with ``trace`` if given."""
    picked = range(trials.count) if only is None else (only,)
    if isinstance(controller, ReactiveController):
        return [run_reactive(controller, trials.arenas[t], trials.robot, trial_key(key, t), record, trials.noise,
                             trials.walls, trace if only is not None else None) for t in picked]
    return [run_program(controller, trials.arenas[t], trials.robot, trial_key(key, t), record,
                        trace if only is not None else None, trials.noise, trials.walls) for t in picked]
