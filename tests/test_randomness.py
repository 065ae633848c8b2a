"""The evaluation stream (SplitMix64) and seeds."""

from __future__ import annotations

import numpy as np

from cga.randomness import RandomStream, splitmix64


def test_splitmix64_known_values() -> None:
    # reference outputs of SplitMix64 seeded with 0 (Vigna's splitmix64.c)
    state, a = splitmix64(0)
    _, b = splitmix64(state)
    assert (a, b) == (0xE220A8397B1DCDAF, 0x6E789E6AA1B965F4)


def test_random_n_covers_0_to_n_uniformly() -> None:
    s = RandomStream(99)
    draws = np.array([s.randint(50) for _ in range(51000)])
    assert draws.min() == 0 and draws.max() == 50
    counts = np.bincount(draws, minlength=51)
    assert ((counts - 1000) ** 2 / 1000).sum() < 110  # chi-square, 50 dof
    assert s.draws == 51000
