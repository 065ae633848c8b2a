"""A (1+lambda) evolution strategy on the machine-code chromosome (issue 12, item 3).

What it asks: do the GA's population and crossover matter?  So it is the GA
(§IV.B) with both taken away, and nothing else changed:

* Step 0 draws ``initial`` (64) random programs exactly as the GA's generation 0
  (with the same run seed, the very same programs and keys); the best is the
  first parent.
* Each later step makes ``children`` (lambda, 63) children, each a copy of the
  parent mutated by :func:`cga.methods.ga.mutate` with the paper's rates (each of the 392
  bits flips with probability 1/300, then each of the 42 instructions is
  replaced from the pool with probability 1/5000), or the rates given.  No
  crossover, no population.
* The parent is evaluated again in each step with a fresh key, as the GA's elite
  is (``Wait(Random(50))`` makes fitness noisy): batch = parent + 63 children =
  64 evaluations, what a GA generation costs, so the logs line up row for row
  and the budget is 64 x 351 = 22,464.  Without the re-evaluation a parent that
  one lucky key scored high would hold its place against every child that is
  really better ("survival of the luckiest"); with it, the parent's fitness is its
  latest evaluation, as the GA's elite's is.  ``reevaluate_parent = false`` keeps
  the first score instead (each step then costs ``children`` evaluations).
* The best child (the first of equals) replaces the parent when it is at least
  as good as the parent's score of this step: ties go to the child, so the search
  drifts over plateaus of equal fitness (neutral drift) instead of stopping there.

The step's record reports the parent after the step: its fitness, program and key
(``best``); ``mean`` and ``min`` are the batch's.  With a fitness that does not
depend on the key, ``best`` never decreases.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cga.methods.ga import GAConfig, Scores, mutate, random_population
from cga.methods.method import PAPER_BUDGET, IncumbentSearch, check_budget

__all__ = ["OnePlusLambdaConfig", "OnePlusLambda"]

_PAPER = GAConfig()


@dataclass(frozen=True, slots=True)
class OnePlusLambdaConfig:
    """Settings of the (1+lambda) evolution strategy.

    Attributes:
        children: lambda, the children per step (default 63: with the parent's
            re-evaluation a step costs 64 evaluations, one GA generation).
        initial: random programs of step 0, whose best is the first parent (default
            64, the GA's generation 0).
        reevaluate_parent: evaluate the parent again each step with a fresh key
            (default true, as the GA's elite; see the module docstring).
        bit_flip_rate: probability that each of the 392 bits flips (default 1/300, §IV.B).
        replace_rate: probability that each instruction is replaced from the pool
            (default 1/5000, §IV.B).
        budget: evaluations of the run (default 22,464 = 64 x 351, the paper's).
    """

    children: int = 63
    initial: int = 64
    reevaluate_parent: bool = True
    bit_flip_rate: float = _PAPER.bit_flip_rate
    replace_rate: float = _PAPER.replace_rate
    budget: int = PAPER_BUDGET

    def __post_init__(self) -> None:
        for name in ("children", "initial"):
            if not 1 <= getattr(self, name) <= 1_000_000:
                raise ValueError(f"{name} must be between 1 and 1,000,000")
        for name in ("bit_flip_rate", "replace_rate"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"{name} must be a probability in [0, 1]")
        check_budget(self.budget)


class OnePlusLambda(IncumbentSearch[OnePlusLambdaConfig]):
    """The (1+lambda) ES: one parent (the incumbent), lambda mutated copies a step.

    A step's batch is ``[parent, child 1, ..., child lambda]`` with the parent's
    re-evaluation, ``[child 1, ..., child lambda]`` without; the last step of a
    budget may have fewer children.

    Args:
        config: the settings.
        seed: the run's seed sequence.
    """

    @property
    def parent(self) -> np.ndarray | None:
        """The parent, ``(7, 7)`` int16 (None before step 0)."""
        return None if self.incumbent is None else self.incumbent.program

    def _size(self) -> int:
        cfg = self.config
        if self.incumbent is None:
            return cfg.initial
        return cfg.children + int(cfg.reevaluate_parent)

    def _propose(self, rng: np.random.Generator, n: int) -> np.ndarray:
        cfg = self.config
        if self.incumbent is None:
            return random_population(rng, n)
        parent = self.incumbent.program[None]
        n_children = n - int(cfg.reevaluate_parent)
        children = mutate(rng, np.repeat(parent, n_children, axis=0), cfg.bit_flip_rate, cfg.replace_rate)
        if cfg.reevaluate_parent:
            return np.concatenate([parent, children]).astype(np.int16)
        return children

    def _choose(self, population: np.ndarray, scores: Scores) -> int | None:
        f = np.asarray(scores.fitness, dtype=np.float64)
        if self.incumbent is None:
            return int(np.argmax(f))
        first = int(self.config.reevaluate_parent)   # where the children start in the batch
        parent_fitness = float(f[0]) if first else self.incumbent.fitness
        if len(f) == first:                          # the budget left room for the parent only
            return 0
        best = first + int(np.argmax(f[first:]))
        if float(f[best]) >= parent_fitness:
            return best
        return 0 if first else None
