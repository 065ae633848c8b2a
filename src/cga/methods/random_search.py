"""Random search: the chance baseline of the comparison, as a method (issue 12, item 2).

Each step draws a batch of programs exactly as the GA's generation 0 is drawn
(§IV.B, :func:`cga.methods.ga.random_population`: loop counts of 2 random bits, each
instruction one of the 19 pool instructions with probability 1/19, a branch's
free target bits random) with their keys (:func:`cga.randomness.draw_keys`), and
keeps the best program so far.  A step's record reports that best so far, so its
``best`` never decreases (a convergence curve); ``mean`` and ``min`` are the
batch's.  Ties keep the earlier program.

With the default batch of 64 and the same run seed, step 0 is the GA's
generation 0, program for program and key for key.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cga.methods.ga import Scores, random_population
from cga.methods.method import PAPER_BUDGET, IncumbentSearch, best_so_far, check_budget

__all__ = ["RandomSearchConfig", "RandomSearch"]


@dataclass(frozen=True, slots=True)
class RandomSearchConfig:
    """Settings of random search.

    Attributes:
        batch: programs drawn per step (default 64, the GA's population, so that a
            step costs what a generation costs and the logs line up row for row).
        budget: evaluations of the run (default 22,464 = 64 x 351, the paper's).
    """

    batch: int = 64
    budget: int = PAPER_BUDGET

    def __post_init__(self) -> None:
        if not 1 <= self.batch <= 1_000_000:
            raise ValueError("batch must be between 1 and 1,000,000")
        check_budget(self.budget)


class RandomSearch(IncumbentSearch[RandomSearchConfig]):
    """Random programs, batch after batch; the best so far is the incumbent.

    Args:
        config: the settings.
        seed: the run's seed sequence.
    """

    def _size(self) -> int:
        return self.config.batch

    def _propose(self, rng: np.random.Generator, n: int) -> np.ndarray:
        return random_population(rng, n)

    def _choose(self, population: np.ndarray, scores: Scores) -> int | None:
        return best_so_far(self.incumbent, scores)
