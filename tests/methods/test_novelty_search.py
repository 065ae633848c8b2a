"""Novelty search: the novelty measure, the archive and its threshold, selection on
novelty, and a deceptive toy that only a search for novelty solves (issue 24)."""

from __future__ import annotations

import numpy as np
import pytest

from cga.errors import InputError
from cga.methods.ga import GAConfig, Scores, generation_rng, random_population
from cga.machine.isa import CODE_BITS
from cga.methods import CyclicGAMethod, run
from cga.methods.novelty_search import NoveltySearch, NoveltySearchConfig, behaviour, novelty
from cga.methods.registry import method_settings
from cga.randomness import draw_keys


def test_novelty_is_the_mean_distance_to_the_k_nearest_others_and_archive() -> None:
    batch = np.array([[0.0, 0.0], [3.0, 0.0], [0.0, 10.0]])
    archive = np.array([[0.0, 4.0]])
    # program 0: others at 3, 10 and the archive's 4 -> nearest two 3, 4
    # program 1: 3, sqrt(109), 5 -> 3, 5; program 2: 10, sqrt(109), 6 -> 6, 10
    assert novelty(batch, archive, 2) == pytest.approx([3.5, 4.0, 8.0])
    assert novelty(batch, np.empty((0, 2)), 15) == pytest.approx([6.5, (3 + 109 ** 0.5) / 2, (10 + 109 ** 0.5) / 2])
    assert novelty(batch[:1], np.empty((0, 2)), 15) == pytest.approx([0.0])   # nobody to compare with


def _positions(where: dict[int, tuple[float, float]]):
    """An evaluator that puts program ``i`` of each batch at ``where[i]`` (else the origin)."""

    def evaluate(population: np.ndarray, keys: np.ndarray) -> Scores:
        xy = np.array([where.get(i, (0.0, 0.0)) for i in range(len(population))])
        n = len(population)
        return Scores(np.zeros(n), np.zeros(n), np.full(n, np.nan), xy[:, 0], xy[:, 1])

    return evaluate


def test_programs_more_novel_than_the_threshold_join_the_archive_and_the_threshold_adapts() -> None:
    cfg = NoveltySearchConfig(population=8, neighbours=3, threshold=10.0, window=2, crowded=1, budget=8 * 6)
    method = NoveltySearch(cfg, np.random.SeedSequence(0))
    spread = _positions({0: (100.0, 0.0), 1: (0.0, 100.0), 2: (200.0, 200.0)})
    method.tell(spread(*method.ask()))
    assert method.archive.tolist() == [[100.0, 0.0], [0.0, 100.0], [200.0, 200.0]]   # the five at the origin: 0
    assert method.threshold == 10.0                        # the window of 2 steps is not over
    method.tell(_positions({})(*method.ask()))             # all at the origin: 7 others at distance 0
    assert len(method.archive) == 3
    assert method.threshold == pytest.approx(12.0)          # 3 > crowded = 1 joined in the window: +20 %
    method.tell(_positions({})(*method.ask()))
    method.tell(_positions({})(*method.ask()))
    assert method.threshold == pytest.approx(12.0 * 0.95)   # a window without additions: -5 %
    assert len(method.archive) == 3


def test_the_next_generation_is_bred_on_novelty_not_on_fitness() -> None:
    """The elite of step 1 is the most novel program of step 0, though it is the least fit;
    generation 0 is the GA's (common random numbers)."""
    cfg = NoveltySearchConfig(population=16, budget=64)
    seed = np.random.SeedSequence(3)
    method = NoveltySearch(cfg, seed)
    population, keys = method.ask()
    rng = generation_rng(seed, 0)
    assert population.tobytes() == random_population(rng, 16).tobytes()
    assert keys.tobytes() == draw_keys(rng, 16).tobytes()
    lonely = 5
    xy = np.zeros((16, 2))
    xy[lonely] = (250.0, 250.0)
    fitness = np.arange(16.0, 0.0, -1.0)
    fitness[lonely] = 0.0
    method.tell(Scores(fitness, np.zeros(16), np.full(16, np.nan), xy[:, 0], xy[:, 1]))
    assert int(np.argmax(method.novelty)) == lonely
    assert method.history[-1].best_program.tobytes() == population[0].tobytes()   # the best fitness is kept
    children, _ = method.ask()
    assert children[0].tobytes() == population[lonely].tobytes()


def _popcount(population: np.ndarray) -> np.ndarray:
    """The share of the 378 instruction bits that are set."""
    p = population[:, :, 1:].astype(np.int64)
    return sum(((p >> b) & 1).sum(axis=(1, 2)) for b in range(CODE_BITS)) / p[0].size / CODE_BITS


#: The deceptive toy's goal: programs with at least this share of instruction bits set.
GOAL = 0.45


def _deceptive(population: np.ndarray, keys: np.ndarray) -> Scores:
    """A deceptive landscape over the chromosome: the behaviour is ``(300 s, 300 t)``
    with ``s`` the share of instruction bits set and ``t`` of loop-count bits; the
    fitness is ``1 - s`` (the gradient leads to fewer bits) except in the goal,
    ``s >= GOAL``, where it is 2, the global optimum.  Random programs have s of
    about 0.32 (at most about 0.43 in 20,000)."""
    s = _popcount(population)
    t = ((population[:, :, 0] & 1) + (population[:, :, 0] >> 1 & 1)).sum(axis=1) / 14.0
    n = len(population)
    return Scores(np.where(s >= GOAL, 2.0, 1.0 - s), np.zeros(n), np.full(n, np.nan), 300.0 * s, 300.0 * t)


@pytest.mark.parametrize("seed", [0, 2, 4])
def test_novelty_search_finds_the_goal_the_objective_leads_away_from(seed: int) -> None:
    """Same budget, same seed: the GA climbs the fitness to fewer bits and never sees the
    goal; novelty search spreads out, reaches it, and hands over a program in it."""
    budget = 64 * 50
    ga = CyclicGAMethod(GAConfig(generations=budget // 64 - 1), np.random.SeedSequence(seed))
    run(ga, _deceptive)
    assert ga.evaluations == budget
    assert max(r.best for r in ga.history) < 2.0                     # never reached the goal...
    assert ga.history[-1].best > ga.history[0].best                  # ...though it climbed the objective
    assert _popcount(ga.history[-1].best_program[None])[0] < _popcount(ga.history[0].best_program[None])[0]
    ns = NoveltySearch(NoveltySearchConfig(budget=budget), np.random.SeedSequence(seed))
    run(ns, _deceptive)
    assert ns.evaluations == budget
    final = ns.history[-1]
    assert final.best == 2.0 and _popcount(final.best_program[None])[0] >= GOAL
    assert behaviour(_deceptive(final.best_program[None], np.zeros(1, np.uint64)))[0, 0] >= 300.0 * GOAL


def test_settings_are_the_papers_and_unknown_or_bad_keys_are_named() -> None:
    cfg = NoveltySearchConfig()
    ga = GAConfig()
    assert (cfg.population, cfg.bit_flip_rate, cfg.replace_rate, cfg.elites) == (
        ga.population, ga.bit_flip_rate, ga.replace_rate, ga.elites)
    assert (cfg.neighbours, cfg.budget) == (15, 22_464)
    assert method_settings("novelty-search", {"neighbours": 5}).neighbours == 5
    with pytest.raises(InputError, match=r"key 'settings.novelty-search.neigbours'"):
        method_settings("novelty-search", {"neigbours": 5}, prefix="settings.novelty-search.")
    with pytest.raises(InputError, match="budget"):
        method_settings("novelty-search", {"budget": 640})
    for bad in ({"neighbours": 0}, {"threshold": 0.0}, {"lower": 1.5}, {"raise_by": 0.5}, {"population": 1},
                {"bit_flip_rate": 2.0}):
        with pytest.raises(ValueError):
            NoveltySearchConfig(**bad)  # type: ignore[arg-type]
