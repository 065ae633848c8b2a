"""One seed at the top, split into child streams (project rule; §IV.B noise).

* The GA and the experiment use :class:`numpy.random.Generator` objects made from
  :class:`numpy.random.SeedSequence` children: one per run, and inside a run one
  for the initial population and one per generation.
* Each *evaluation* gets a 64-bit key drawn by its generation's generator.  The
  ``Wait(Random(50))`` draws of that evaluation come from SplitMix64 seeded with
  the key: a tiny generator that the reference executor, the compiled evaluator
  and any other controller reproduce number for number, in execution order.
"""

from __future__ import annotations

import numpy as np

__all__ = ["MASK64", "splitmix64", "RandomStream", "draw_keys", "child_generators"]

MASK64 = (1 << 64) - 1
_GOLDEN = 0x9E3779B97F4A7C15


def splitmix64(state: int) -> tuple[int, int]:
    """One SplitMix64 step: ``(new_state, output)``, both 64-bit unsigned."""
    state = (state + _GOLDEN) & MASK64
    z = state
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK64
    return state, z ^ (z >> 31)


class RandomStream:
    """The random numbers of one evaluation.

    Args:
        key: the evaluation's 64-bit key.
    """

    def __init__(self, key: int) -> None:
        self.state = int(key) & MASK64
        self.draws = 0

    def randint(self, n: int) -> int:
        """A whole number 0..n inclusive, as NQC's ``Random(n)``."""
        self.state, z = splitmix64(self.state)
        self.draws += 1
        return int(((z >> 11) * (1.0 / 9007199254740992.0)) * (n + 1))


def draw_keys(rng: np.random.Generator, n: int) -> np.ndarray:
    """``n`` evaluation keys, uint64."""
    return rng.integers(0, np.iinfo(np.uint64).max, size=n, dtype=np.uint64, endpoint=True)


def child_generators(seed: np.random.SeedSequence, n: int) -> list[np.random.Generator]:
    """``n`` independent generators spawned from ``seed``."""
    return [np.random.default_rng(s) for s in seed.spawn(n)]
