"""Novelty search on the machine-code chromosome (issue 24; Lehman and Stanley 2011).

The paper's GA (§IV.B), with one change: selection rewards a program for doing
something new, not for ending near the light.

* Operators and rates are the GA's, reused (:func:`cga.methods.ga.breed`): generation 0
  drawn as the GA's (with the same run seed, the very same programs and keys),
  roulette wheel, one-point crossover at gene boundaries, bit flips 1/300,
  instruction replacement 1/5000, one elite copied and evaluated again; but the
  roulette and the elite use *novelty* where the GA uses Equation (1).
* Behaviour: the final position of the evaluation, ``(x, y)`` in arena units
  (:func:`behaviour`).  The distance between two behaviours is Euclidean.
* Novelty of a program: the mean distance from its behaviour to its
  ``neighbours`` (15) nearest among the other programs of its generation and the
  archive (fewer when there are fewer).
* Archive (Lehman and Stanley's, with an adaptive threshold): after the novelties
  of a generation are computed, each program whose novelty exceeds the threshold
  joins the archive, in batch order.  Every ``window`` generations the threshold is
  multiplied by ``lower`` (0.95) if nothing joined in the window, by ``raise_by``
  (1.2) if more than ``crowded`` (4) joined.  The first threshold is 9 units:
  Lehman and Stanley's 6.0 in their 200-unit maze, scaled to the 300-unit arena.
* Final controller: the best-fitness program ever evaluated (ties keep the
  earlier), with the key of that evaluation: the step's record reports it, as
  random search's does, so ``best`` never decreases.  Novelty search never
  selects on fitness; the objective only picks which of its programs to hand over.

Budget: ``population`` programs a step, the last step cut to what is left.
A study records :meth:`NoveltySearch.summary` in ``run.json`` and draws the archive
over the arena (``novelty.png``).  State: plain arrays (the population, its novelty, the archive, the threshold and
its counters, the best so far and the log), so a checkpoint resumes it to the
same bytes.  Every draw comes from the step's generator
(:func:`cga.methods.ga.generation_rng`); nothing else is random.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cga.methods.checkpoint import State
from cga.methods.ga import GAConfig, GenerationRecord, Scores, breed, random_population
from cga.methods.method import PAPER_BUDGET, IncumbentSearch, best_so_far, check_budget
from cga.view.report import draw_arena, figure_bytes
from cga.scoring.trials import Trials

__all__ = ["NoveltySearchConfig", "NoveltySearch", "behaviour", "novelty"]

_PAPER = GAConfig()


@dataclass(frozen=True, slots=True)
class NoveltySearchConfig:
    """Settings of novelty search (defaults: the paper's GA, Lehman and Stanley's archive).

    Attributes:
        population: programs per generation (default 64, §IV.B).
        bit_flip_rate: probability that each of the 392 bits flips (default 1/300, §IV.B).
        replace_rate: probability that each instruction is replaced from the pool (default 1/5000, §IV.B).
        elites: most novel programs copied into the next generation (default 1, as the GA's elite).
        neighbours: k, the nearest behaviours whose mean distance is the novelty (default 15).
        threshold: the first archive threshold, arena units (cm; default 9.0, see the module docstring).
        window: generations over which archive additions are counted (default 10: Lehman and
            Stanley's 2,500 evaluations were 10 generations of their population of 250).
        crowded: more additions than this in a window raise the threshold (default 4).
        raise_by: the factor that raises it (default 1.2, +20 %).
        lower: the factor that lowers it after a window without additions (default 0.95, -5 %).
        budget: evaluations of the run (default 22,464 = 64 x 351, the paper's).
    """

    population: int = _PAPER.population
    bit_flip_rate: float = _PAPER.bit_flip_rate
    replace_rate: float = _PAPER.replace_rate
    elites: int = _PAPER.elites
    neighbours: int = 15
    threshold: float = 9.0
    window: int = 10
    crowded: int = 4
    raise_by: float = 1.2
    lower: float = 0.95
    budget: int = PAPER_BUDGET

    def __post_init__(self) -> None:
        GAConfig(population=self.population, bit_flip_rate=self.bit_flip_rate, replace_rate=self.replace_rate,
                 elites=self.elites)   # the GA's own checks of the shared settings
        for name in ("neighbours", "window"):
            if not 1 <= getattr(self, name) <= 1_000_000:
                raise ValueError(f"{name} must be between 1 and 1,000,000")
        if not 0 <= self.crowded <= 1_000_000:
            raise ValueError("crowded must be between 0 and 1,000,000")
        if not 0.0 < self.threshold < 1e9:
            raise ValueError("threshold must be a positive distance")
        if not 1.0 <= self.raise_by <= 100.0:
            raise ValueError("raise_by must be between 1 and 100")
        if not 0.0 < self.lower <= 1.0:
            raise ValueError("lower must be in (0, 1]")
        check_budget(self.budget)

    @property
    def ga(self) -> GAConfig:
        """The GA settings its generations are bred with."""
        return GAConfig(population=self.population, bit_flip_rate=self.bit_flip_rate,
                        replace_rate=self.replace_rate, elites=self.elites)


def behaviour(scores: Scores) -> np.ndarray:
    """The behaviour of each evaluation: its final position, ``(n, 2)`` float64 arena units
    (:class:`cga.methods.ga.Scores` carries trial 0's; one trial is the paper's evaluation)."""
    return np.column_stack([np.asarray(scores.x, dtype=np.float64), np.asarray(scores.y, dtype=np.float64)])


def novelty(batch: np.ndarray, archive: np.ndarray, k: int) -> np.ndarray:
    """The novelty of each behaviour of ``batch`` ``(n, d)``: the mean Euclidean distance
    to its ``k`` nearest among the other rows of ``batch`` and the rows of ``archive``
    ``(m, d)`` (all of them where there are fewer than ``k``; 0 where there are none)."""
    others = np.concatenate([batch, archive])
    d = np.sqrt(((batch[:, None, :] - others[None, :, :]) ** 2).sum(axis=-1))
    d[np.arange(len(batch)), np.arange(len(batch))] = np.inf    # not its own neighbour
    k = min(k, len(others) - 1)
    if k < 1:
        return np.zeros(len(batch))
    return np.sort(d, axis=1)[:, :k].mean(axis=1)


class NoveltySearch(IncumbentSearch[NoveltySearchConfig]):
    """The GA selecting on novelty, with an archive; the best fitness so far is the incumbent.

    Attributes:
        population: the last generation evaluated, ``(n, 7, 7)`` int16.
        novelty: its novelty, ``(n,)`` float64 (what the next generation is bred on).
        archive: the archived behaviours, ``(m, 2)`` float64.
        threshold: the present archive threshold, arena units.

    Args:
        config: the settings.
        seed: the run's seed sequence.
    """

    def __init__(self, config: NoveltySearchConfig, seed: np.random.SeedSequence) -> None:
        super().__init__(config, seed)
        self.population = np.empty((0, *self.shape), dtype=np.int16)
        self.novelty = np.empty(0)
        self.archive = np.empty((0, 2))
        self.threshold = config.threshold
        self._window_steps = 0
        self._window_added = 0

    def _size(self) -> int:
        return self.config.population

    def _propose(self, rng: np.random.Generator, n: int) -> np.ndarray:
        if self.generation == 0:
            return random_population(rng, n)
        return breed(rng, self.population, self.novelty, n, self.config.ga)

    def _choose(self, population: np.ndarray, scores: Scores) -> int | None:
        return best_so_far(self.incumbent, scores)

    def tell(self, scores: Scores) -> GenerationRecord:
        """Take the scores; keep the best fitness so far; score novelty; grow the archive."""
        population = None if self._pending is None else self._pending[0]
        record = super().tell(scores)
        assert population is not None
        seen = behaviour(scores)
        self.population = population
        self.novelty = novelty(seen, self.archive, self.config.neighbours)
        added = self.novelty > self.threshold
        self.archive = np.concatenate([self.archive, seen[added]])
        self._adapt(int(added.sum()))
        return record

    def _adapt(self, added: int) -> None:
        cfg = self.config
        self._window_steps += 1
        self._window_added += added
        if self._window_steps == cfg.window:
            if self._window_added == 0:
                self.threshold *= cfg.lower
            elif self._window_added > cfg.crowded:
                self.threshold *= cfg.raise_by
            self._window_steps = self._window_added = 0

    def summary(self) -> dict[str, float | int]:
        """``archive``: behaviours archived; ``threshold``: the last archive threshold, arena units."""
        return {"archive": len(self.archive), "threshold": float(self.threshold)}

    def files(self, trials: Trials, title: str = "") -> dict[str, bytes]:
        """``novelty.png``: the archived final positions over trial 0's arena, in the order they joined."""
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(5.5, 5.5))
        draw_arena(ax, trials.arenas[0], trials.robot)
        points = ax.scatter(self.archive[:, 0], self.archive[:, 1], c=np.arange(len(self.archive)), s=8,
                            cmap="viridis", zorder=5)
        fig.colorbar(points, ax=ax, shrink=0.8, label="order of joining the archive")
        ax.set_title((title + "\n" if title else "") + f"novelty archive: {len(self.archive)} final positions, "
                     f"threshold {self.threshold:.1f}", fontsize=9)
        return {"novelty.png": figure_bytes(fig)}

    def state(self) -> dict[str, np.ndarray | int]:
        """The incumbent search's state with the population, its novelty and the archive."""
        return {**super().state(), "population": self.population, "novelty": self.novelty,
                "archive": self.archive, "threshold": np.array([self.threshold]),
                "window": np.array([self._window_steps, self._window_added], dtype=np.int64)}

    def restore(self, state: State) -> None:
        """Resume from :meth:`state` (its values as given, or as loaded from an ``.npz``)."""
        super().restore(state)
        self.population = np.asarray(state["population"]).astype(np.int16)
        self.novelty = np.asarray(state["novelty"], dtype=np.float64)
        self.archive = np.asarray(state["archive"], dtype=np.float64).reshape(-1, 2)
        self.threshold = float(np.asarray(state["threshold"])[0])
        self._window_steps, self._window_added = (int(v) for v in np.asarray(state["window"]))
