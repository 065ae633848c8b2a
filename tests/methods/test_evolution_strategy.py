"""The (1+lambda) ES: mutation of one parent, the parent re-evaluated, ties to the child."""

from __future__ import annotations

import numpy as np
import pytest

from cga.config import build, parse_toml, to_toml
from cga.errors import InputError
from cga.methods.ga import generation_rng, mutate
from cga.methods import OnePlusLambda, OnePlusLambdaConfig, run
from cga.randomness import draw_keys
from tests.methods.helpers import toy_evaluate


def _es(seed: int = 6, **settings) -> OnePlusLambda:
    settings = {"children": 15, "initial": 16, "budget": 16 * 12, **settings}
    return OnePlusLambda(OnePlusLambdaConfig(**settings), np.random.SeedSequence(seed))


def test_the_parent_after_a_step_is_the_best_of_parent_and_children(evaluate) -> None:
    es = _es(seed=1, children=7, budget=16 + 8 * 11)   # a seed whose parent both stays and goes
    es.tell(evaluate(*es.ask()))
    replaced = kept = 0
    while not es.done:
        parent = es.parent.copy()
        population, keys = es.ask()
        assert population[0].tobytes() == parent.tobytes()        # the parent is evaluated again
        scores = evaluate(population, keys)
        record = es.tell(scores)
        f = scores.fitness
        best_child = 1 + int(np.argmax(f[1:]))
        chosen = best_child if f[best_child] >= f[0] else 0
        replaced += chosen != 0
        kept += chosen == 0
        assert es.parent.tobytes() == population[chosen].tobytes()
        assert record.best == f[chosen] == f.max() and record.best_index == chosen
        assert record.best_key == int(keys[chosen]) and record.best_program.tobytes() == es.parent.tobytes()
        assert record.mean == f.mean() and record.worst == f.min()
    assert replaced and kept                                       # both branches were taken


def test_ties_go_to_the_first_best_child() -> None:
    flat = lambda population, keys: toy_evaluate(population, keys)._replace(fitness=np.ones(len(population)))
    es = _es(bit_flip_rate=0.05)
    run(es, flat)
    assert [r.best_index for r in es.history] == [0] + [1] * 11
    assert len({r.best_program.tobytes() for r in es.history}) > 2     # drifting on the plateau


def test_never_worse_when_the_fitness_does_not_depend_on_the_key(noise_free) -> None:
    es = _es(budget=16 * 25)
    run(es, noise_free)
    best = [r.best for r in es.history]
    assert all(b >= a for a, b in zip(best, best[1:]))
    assert best[-1] > best[0]                                      # a curve that moved


def test_children_are_the_parent_mutated_at_the_given_rates_and_nothing_else(evaluate) -> None:
    seed = np.random.SeedSequence(6)
    es = _es()
    es.tell(evaluate(*es.ask()))
    parent = es.parent.copy()
    population, keys = es.ask()
    rng = generation_rng(seed, 1)
    expected = mutate(rng, np.repeat(parent[None], 15, axis=0), 1 / 300, 1 / 5000)
    assert population[1:].tobytes() == expected.tobytes()
    assert keys.tobytes() == draw_keys(rng, 16).tobytes()
    assert keys[0] != es.incumbent.key                            # the parent's fresh key

    clones = _es(bit_flip_rate=0.0, replace_rate=0.0)
    clones.tell(evaluate(*clones.ask()))
    population, _ = clones.ask()
    assert (population == clones.parent).all()
    flipped = _es(bit_flip_rate=1.0, replace_rate=0.0)
    flipped.tell(evaluate(*flipped.ask()))
    population, _ = flipped.ask()
    inverse = flipped.parent ^ np.array([3] + [511] * 6, dtype=np.int16)
    assert (population[1:] == inverse).all()


def test_without_reevaluation_the_parent_keeps_its_score_until_a_child_matches_it(evaluate) -> None:
    es = _es(children=16, reevaluate_parent=False)
    first = es.tell(evaluate(*es.ask()))
    score = first.best
    while not es.done:
        parent = es.parent.copy()
        population, keys = es.ask()
        assert len(population) == 16
        scores = evaluate(population, keys)
        record = es.tell(scores)
        best = int(np.argmax(scores.fitness))
        if scores.fitness[best] >= score:
            score = scores.fitness[best]
            assert es.parent.tobytes() == population[best].tobytes() and record.best_index == best
        else:
            assert es.parent.tobytes() == parent.tobytes() and record.best_index == -1
        assert record.best == score


def test_settings_are_data_with_the_papers_rates() -> None:
    cfg = build(OnePlusLambdaConfig, {})
    assert (cfg.children, cfg.initial, cfg.reevaluate_parent, cfg.budget) == (63, 64, True, 22_464)
    assert (cfg.bit_flip_rate, cfg.replace_rate) == (1 / 300, 1 / 5000)
    changed = build(OnePlusLambdaConfig, {"children": 7, "reevaluate_parent": False, "bit_flip_rate": 0.01})
    assert (changed.children, changed.reevaluate_parent, changed.bit_flip_rate) == (7, False, 0.01)
    for settings in (cfg, changed):                       # written as a run's settings and read back
        assert build(OnePlusLambdaConfig, parse_toml(to_toml(settings), "s.toml")) == settings
    with pytest.raises(InputError, match="'lambda'.*unknown key"):
        build(OnePlusLambdaConfig, {"lambda": 7}, "study.toml")
    with pytest.raises(InputError, match="'bit_flip_rate'.*probability"):
        build(OnePlusLambdaConfig, {"bit_flip_rate": 2.0}, "study.toml")
    with pytest.raises(InputError, match="'children'"):
        build(OnePlusLambdaConfig, {"children": 0}, "study.toml")
    with pytest.raises(InputError, match="'reevaluate_parent'.*bool"):
        build(OnePlusLambdaConfig, {"reevaluate_parent": 1}, "study.toml")
