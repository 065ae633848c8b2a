"""The method interface: budget, seeds, resume, observers (issue 12)."""

from __future__ import annotations


import numpy as np
import pytest

from cga.methods.ga import CyclicGA, GAConfig, generation_rng, random_population
from cga.methods import (PAPER_BUDGET, CyclicGAMethod, OnePlusLambda, OnePlusLambdaConfig, RandomSearch,
                         RandomSearchConfig, run)
from cga.methods.map_elites import MapElites, MapElitesConfig
from cga.methods.novelty_search import NoveltySearch, NoveltySearchConfig
from cga.randomness import draw_keys
from tests.methods.helpers import SMALL, assert_same_state, fingerprint, through_npz, toy_evaluate


def _drive(method, evaluate) -> list[int]:
    sizes = []
    while not method.done:
        population, keys = method.ask()
        assert population.dtype == np.int16 and population.shape[1:] == (7, 7)
        assert keys.dtype == np.uint64 and keys.shape == (len(population),)
        sizes.append(len(population))
        method.tell(evaluate(population, keys))
    return sizes


@pytest.mark.parametrize("make", [
    lambda seed: CyclicGAMethod(GAConfig(), seed),
    lambda seed: RandomSearch(RandomSearchConfig(), seed),
    lambda seed: OnePlusLambda(OnePlusLambdaConfig(), seed),
    lambda seed: NoveltySearch(NoveltySearchConfig(), seed),
    lambda seed: MapElites(MapElitesConfig(), seed),
], ids=["cga", "random", "es", "novelty", "map-elites"])
def test_default_settings_spend_the_papers_budget_exactly(make) -> None:
    method = make(np.random.SeedSequence(0))
    sizes = _drive(method, toy_evaluate)
    assert PAPER_BUDGET == 64 * 351 == 22_464
    assert method.budget == PAPER_BUDGET
    assert sizes == [64] * 351                       # a step costs a generation: the logs line up
    assert method.evaluations == sum(sizes) == method.history[-1].evaluations == 22_464
    assert [r.generation for r in method.history] == list(range(351))
    with pytest.raises(RuntimeError, match="budget"):
        method.ask()


@pytest.mark.parametrize("method, sizes", [
    (RandomSearch(RandomSearchConfig(batch=64, budget=100), np.random.SeedSequence(0)), [64, 36]),
    (OnePlusLambda(OnePlusLambdaConfig(budget=100), np.random.SeedSequence(0)), [64, 36]),
    (OnePlusLambda(OnePlusLambdaConfig(budget=65), np.random.SeedSequence(0)), [64, 1]),
    (OnePlusLambda(OnePlusLambdaConfig(budget=200, reevaluate_parent=False), np.random.SeedSequence(0)),
     [64, 63, 63, 10]),
], ids=["random", "es", "es-parent-only", "es-no-reevaluation"])
def test_the_last_step_is_cut_to_what_the_budget_has_left(method, sizes) -> None:
    assert _drive(method, toy_evaluate) == sizes
    assert method.evaluations == method.budget


def test_same_seed_same_bytes_different_seed_different(make_method, evaluate) -> None:
    def bytes_of(seed: int) -> bytes:
        method = make_method(np.random.SeedSequence(seed))
        asked = []
        while not method.done:
            population, keys = method.ask()
            asked.append(population.tobytes() + keys.tobytes())
            method.tell(evaluate(population, keys))
        return b"".join(asked) + fingerprint(method.history)

    assert bytes_of(4) == bytes_of(4)
    assert bytes_of(4) != bytes_of(5)


def test_state_through_npz_then_resume_equals_the_uninterrupted_run(make_method, evaluate) -> None:
    whole = make_method(np.random.SeedSequence(9))
    run(whole, evaluate)
    first = make_method(np.random.SeedSequence(9))
    for _ in range(3):
        first.tell(evaluate(*first.ask()))
    resumed = make_method(np.random.SeedSequence(9))
    resumed.restore(through_npz(first.state()))
    assert resumed.generation == 2 and resumed.evaluations == first.evaluations
    run(resumed, evaluate)
    assert fingerprint(resumed.history) == fingerprint(whole.history)
    assert_same_state(resumed.state(), whole.state())


def test_a_state_exists_between_steps_only(make_method, evaluate) -> None:
    method = make_method(np.random.SeedSequence(1))
    with pytest.raises(RuntimeError):
        method.state()
    with pytest.raises(RuntimeError, match="tell"):
        method.tell(evaluate(*make_method(np.random.SeedSequence(1)).ask()))
    population, keys = method.ask()
    with pytest.raises(RuntimeError, match="ask"):
        method.ask()
    with pytest.raises(RuntimeError):
        method.state()
    with pytest.raises(ValueError, match="scores"):
        method.tell(evaluate(population[:-1], keys[:-1]))


def test_run_reports_each_step_to_observers_which_may_stop_it(make_method, evaluate) -> None:
    seen = []

    class StopAfter2:
        def on_generation(self, source, record) -> None:
            seen.append((source, record))
            if record.generation == 2:
                source.request_stop()

    method = make_method(np.random.SeedSequence(2))
    history = run(method, evaluate, [StopAfter2(), object()])
    assert [r.generation for _, r in seen] == [0, 1, 2]
    assert all(source is method for source, _ in seen)
    assert [r for _, r in seen] == history == method.history
    assert method.done and method.evaluations < method.budget


@pytest.mark.parametrize("name", ["random", "es"])
def test_step_0_draws_the_gas_generation_0(name, evaluate) -> None:
    """Common random numbers: with one run seed, every method starts from the same programs and keys."""
    seed = np.random.SeedSequence(11, spawn_key=(0, 3))
    ga = CyclicGA(GAConfig(population=16), evaluate, seed)
    ga_population, ga_keys = ga.ask()
    population, keys = SMALL[name](seed).ask()
    rng = generation_rng(seed, 0)
    assert population.tobytes() == ga_population.tobytes() == random_population(rng, 16).tobytes()
    assert keys.tobytes() == ga_keys.tobytes() == draw_keys(rng, 16).tobytes()
