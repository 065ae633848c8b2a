"""The cyclic GA's operators and loop (§IV.B), measured over many draws."""

from __future__ import annotations

import numpy as np
import pytest

from cga.methods.ga import (CyclicGA, GAConfig, Scores, crossover, mutate, random_instructions,
                    random_population, roulette)
from cga.machine.isa import POOL, decode
from cga.machine.program import CHROMOSOME_BITS


def _bits(pop: np.ndarray) -> np.ndarray:
    rep = (pop[..., 0:1] >> np.arange(2)) & 1
    codes = (pop[..., 1:, None] >> np.arange(9)) & 1
    return np.concatenate([rep.reshape(len(pop), -1), codes.reshape(len(pop), -1)], axis=1)


def test_chromosome_has_392_bits(rng) -> None:
    assert _bits(random_population(rng, 1)).shape[1] == CHROMOSOME_BITS == 392


def test_bit_flip_rate_is_one_in_300(rng) -> None:
    pop = random_population(rng, 4000)
    flipped = _bits(pop) != _bits(mutate(rng, pop, 1 / 300, 0.0))
    n = flipped.size
    expected = n / 300
    assert abs(flipped.sum() - expected) < 5 * np.sqrt(expected)
    # every bit position flips, not only some
    assert flipped.sum(axis=0).min() > 0


def test_replacement_rate_is_one_in_5000(rng) -> None:
    pop = np.full((20000, 7, 7), 511, dtype=np.int16)   # 511 is unassigned: any replacement shows
    out = mutate(rng, pop, 0.0, 1 / 5000)
    changed = (out[:, :, 1:] != 511).sum()
    expected = 20000 * 42 / 5000
    assert abs(changed - expected) < 5 * np.sqrt(expected)
    assert all(decode(int(c)).assigned for c in out[:, :, 1:][out[:, :, 1:] != 511])
    assert (out[:, :, 0] == 511).all()                    # loop counts are not replaced


def test_initial_instructions_are_drawn_one_in_19(rng) -> None:
    codes = random_instructions(rng, (190000,))
    specs = [next(i for i, s in enumerate(POOL) if s.matches(int(c))) for c in codes[:20000]]
    counts = np.bincount(specs, minlength=19)
    expected = 20000 / 19
    assert ((counts - expected) ** 2 / expected).sum() < 50   # chi-square, 18 dof (p ~ 1e-4)
    # the branch instructions' free target bits are uniform
    light = codes[(codes >> 6) == 0b001]
    assert set(np.unique(light & 0b111111)) == set(range(64))
    jumps = codes[(codes >> 3) == 0b000111]
    assert np.bincount(jumps & 7, minlength=8).min() > len(jumps) / 8 * 0.8


def test_initial_loop_counts_are_random_two_bits(rng) -> None:
    counts = np.bincount(random_population(rng, 4000)[:, :, 0].ravel(), minlength=4)
    assert counts.min() > 0.23 * counts.sum()


def test_roulette_is_proportional_to_fitness(rng) -> None:
    picks = roulette(rng, np.array([1.0, 2.0, 3.0, 4.0]), 100000)
    freq = np.bincount(picks, minlength=4) / 100000
    assert np.allclose(freq, [0.1, 0.2, 0.3, 0.4], atol=0.01)
    assert set(roulette(rng, np.zeros(5), 100)) <= set(range(5))


def test_crossover_cuts_at_gene_boundaries_uniformly(rng) -> None:
    a = np.zeros((70000, 7, 7), dtype=np.int16)
    b = np.ones((70000, 7, 7), dtype=np.int16)
    child = crossover(rng, a, b)
    genes_from_a = (child[:, :, 0] == 0).sum(axis=1)
    # [0, index] from the first parent: 1..7 genes, each with probability 1/7
    assert np.array_equal(np.unique(genes_from_a), np.arange(1, 8))
    assert np.allclose(np.bincount(genes_from_a, minlength=8)[1:] / 70000, 1 / 7, atol=0.01)
    # whole genes: no gene mixes parents
    assert ((child == 0).all(axis=2) | (child == 1).all(axis=2)).all()


def _toy_evaluator(pop: np.ndarray, keys: np.ndarray) -> Scores:
    f = (pop[:, :, 1:] == 0b000000101).sum(axis=(1, 2)).astype(float) + (keys % 7) / 10.0
    zeros = np.zeros(len(pop))
    return Scores(f, zeros, np.full(len(pop), np.nan), zeros, zeros)


def test_the_best_is_copied_and_evaluated_again() -> None:
    ga = CyclicGA(GAConfig(population=16, generations=5), _toy_evaluator, np.random.SeedSequence(3))
    ga.step()
    best = ga.population[ga.history[-1].best_index].copy()
    ga.step()
    assert np.array_equal(ga.population[0], best)
    assert ga.evaluations == 32


def test_same_seed_same_result_different_seed_different() -> None:
    def run(seed: int) -> bytes:
        ga = CyclicGA(GAConfig(population=20, generations=8), _toy_evaluator, np.random.SeedSequence(seed))
        ga.run()
        return ga.population.tobytes() + b"".join(r.best_program.tobytes() for r in ga.history)

    assert run(1) == run(1)
    assert run(1) != run(2)


def test_observers_see_every_generation_and_can_stop() -> None:
    seen = []

    class StopAt3:
        def on_generation(self, ga, record):
            seen.append(record.generation)
            if record.generation == 3:
                ga.request_stop()

    ga = CyclicGA(GAConfig(population=8, generations=50), _toy_evaluator, np.random.SeedSequence(0), [StopAt3()])
    ga.run()
    assert seen == [0, 1, 2, 3]


@pytest.mark.parametrize("bad", [{"population": 1}, {"bit_flip_rate": 1.5}, {"elites": 64}, {"generations": -1}])
def test_bad_ga_config_is_refused(bad) -> None:
    with pytest.raises(ValueError):
        GAConfig(**bad)


def test_a_run_has_the_bytes_it_had_before_step_was_split_into_ask_and_tell() -> None:
    """The hash was computed with commit 9b87bb3's ``step()`` (before ``ask``/``tell``):
    the GA's operators, their order of draws and its records are unchanged."""
    import hashlib

    from cga.methods.checkpoint import history_arrays

    ga = CyclicGA(GAConfig(population=32, generations=40), _toy_evaluator,
                  np.random.SeedSequence(2026, spawn_key=(0, 1)))
    ga.run()
    data = b"".join(name.encode() + a.tobytes() for name, a in history_arrays(ga.history).items())
    digest = hashlib.sha256(data + ga.population.tobytes()).hexdigest()
    assert digest == "af388886d2ea1f94d4fbf67c8bfef96bd5f0a13a6231eeed5934b2289f00dd5e"


def test_ask_then_tell_is_a_step() -> None:
    stepped = CyclicGA(GAConfig(population=12, generations=3), _toy_evaluator, np.random.SeedSequence(4))
    asked = CyclicGA(GAConfig(population=12, generations=3), _toy_evaluator, np.random.SeedSequence(4))
    for _ in range(4):
        record = stepped.step()
        population, keys = asked.ask()
        assert asked.generation == stepped.generation
        assert population.tobytes() == stepped.population.tobytes() and keys.tobytes() == stepped.keys.tobytes()
        told = asked.tell(_toy_evaluator(population, keys))
        assert told.row() == record.row() and told.best_program.tobytes() == record.best_program.tobytes()
    assert asked.done and asked.evaluations == 48
