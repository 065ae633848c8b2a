"""Random search as a method: batches drawn as generation 0, the best so far kept."""

from __future__ import annotations

import numpy as np
import pytest

from cga.config import build, parse_toml, to_toml
from cga.errors import InputError
from cga.methods.ga import generation_rng, random_population
from cga.methods import RandomSearch, RandomSearchConfig, run
from cga.randomness import draw_keys


def test_best_is_the_running_maximum_over_all_batches(evaluate) -> None:
    search = RandomSearch(RandomSearchConfig(batch=16, budget=160), np.random.SeedSequence(3))
    batches = []
    while not search.done:
        population, keys = search.ask()
        scores = evaluate(population, keys)
        batches.append((population, keys, scores))
        record = search.tell(scores)
        assert record.mean == scores.fitness.mean() and record.worst == scores.fitness.min()
    every = np.concatenate([s.fitness for _, _, s in batches])
    assert [r.best for r in search.history] == list(np.maximum.accumulate(every.reshape(10, 16).max(axis=1)))
    assert len(set(r.best for r in search.history)) > 1     # the best moved: the test saw a change
    # the record names the program and key that scored the best, wherever it was found
    last = search.history[-1]
    where = int(np.argmax(every))
    population, keys, scores = batches[where // 16]
    assert last.best_program.tobytes() == population[where % 16].tobytes()
    assert last.best_key == int(keys[where % 16])
    assert last.best_min_distance == scores.min_distance[where % 16]
    again = evaluate(last.best_program[None], np.array([last.best_key], dtype=np.uint64))
    assert again.fitness[0] == last.best
    assert [r.best_index for r in search.history].count(-1) == sum(
        1 for a, b in zip(search.history, search.history[1:]) if b.best == a.best)


def test_each_batch_is_drawn_as_generation_0_with_its_keys(evaluate) -> None:
    seed = np.random.SeedSequence(8, spawn_key=(1, 2))
    search = RandomSearch(RandomSearchConfig(batch=8, budget=24), seed)
    for g in range(3):
        population, keys = search.ask()
        rng = generation_rng(seed, g)
        assert population.tobytes() == random_population(rng, 8).tobytes()
        assert keys.tobytes() == draw_keys(rng, 8).tobytes()
        search.tell(evaluate(population, keys))


def test_ties_keep_the_earlier_program() -> None:
    from tests.methods.helpers import toy_evaluate

    flat = lambda population, keys: toy_evaluate(population, keys)._replace(fitness=np.ones(len(population)))
    search = RandomSearch(RandomSearchConfig(batch=4, budget=12), np.random.SeedSequence(0))
    run(search, flat)
    assert [r.best_index for r in search.history] == [0, -1, -1]
    assert search.history[-1].best_program.tobytes() == search.history[0].best_program.tobytes()


def test_settings_are_data_and_unknown_or_bad_keys_are_named() -> None:
    assert build(RandomSearchConfig, {}) == RandomSearchConfig(batch=64, budget=22_464)
    assert build(RandomSearchConfig, {"batch": 32, "budget": 640}) == RandomSearchConfig(32, 640)
    assert build(RandomSearchConfig, parse_toml(to_toml(RandomSearchConfig(32, 640)), "s.toml")) == \
        RandomSearchConfig(32, 640)
    with pytest.raises(InputError, match="'batchsize'.*unknown key"):
        build(RandomSearchConfig, {"batchsize": 32}, "study.toml")
    with pytest.raises(InputError, match="'batch'") as err:
        build(RandomSearchConfig, {"batch": 0}, "study.toml")
    assert "study.toml" in str(err.value)
    with pytest.raises(InputError, match="'budget'.*integer"):
        build(RandomSearchConfig, {"budget": 1.5})
