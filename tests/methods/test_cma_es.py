"""CMA-ES through the cma package: library defaults, fitness maximized, decode to the evaluator."""

from __future__ import annotations

import numpy as np
import pytest

from cga.config import build
from cga.controllers.network import tabulate
from cga.controllers.reactive import policy_arrays
from cga.errors import InputError
from cga.methods.ga import Scores
from cga.methods.cma_es import CMAESConfig, CMAESMethod, cma_es


def _toy(batch: np.ndarray, keys: np.ndarray) -> Scores:
    """Fitness -|w - 0.5|^2, best at every weight 0.5: a maximizer must approach it."""
    f = -((batch - 0.5) ** 2).sum(axis=1)
    z = np.zeros(len(batch))
    return Scores(f, z, np.full(len(batch), np.nan), z, z)


def test_the_librarys_default_popsize_x0_zero_and_the_factorys_budget() -> None:
    method = cma_es(CMAESConfig(), np.random.SeedSequence(0), 22_464)
    assert method.budget == 22_464 and method.config.budget == 22_464
    assert method._size() == 4 + int(3 * np.log(26)) == 13      # 22,464 = 13 x 1,728 whole steps
    assert np.array_equal(method.es.mean, np.zeros(26))
    batch, keys = method.ask()
    assert batch.shape == (13, 26) and batch.dtype == np.float64 and keys.shape == (13,)
    assert CMAESMethod(CMAESConfig(popsize=20, budget=100), np.random.SeedSequence(0))._size() == 20


def test_fitness_is_maximized() -> None:
    """cma minimizes; the method tells it -fitness, so the mean moves to the maximum."""
    method = CMAESMethod(CMAESConfig(budget=13 * 150), np.random.SeedSequence(1))
    while not method.done:
        method.tell(_toy(*method.ask()))
    assert np.abs(method.es.mean - 0.5).max() < 0.05
    assert method.history[-1].best > -0.01 > method.history[0].best


def test_decode_is_the_tabulated_policy_held_for_the_period() -> None:
    method = CMAESMethod(CMAESConfig(hidden=3, period=7, budget=20), np.random.SeedSequence(2))
    batch, _ = method.ask()
    actions, lengths = method.decode(batch)
    expected = policy_arrays(tabulate(batch, 3), 7)
    assert np.array_equal(actions, expected[0]) and np.array_equal(lengths, expected[1])
    assert set(np.unique(actions[..., 2]).tolist()) == {7}


@pytest.mark.parametrize("bad", [{"hidden": 0}, {"sigma0": 0.0}, {"popsize": 1}, {"period": 40000},
                                 {"restarts": "bipop"}, {"incpopsize": 0}])
def test_bad_settings_are_refused(bad: dict[str, object]) -> None:
    with pytest.raises(ValueError):
        CMAESConfig(**bad)  # type: ignore[arg-type]


def test_a_clipped_last_step_is_evaluated_but_not_told_to_cma() -> None:
    """100 = 7 x 13 + 9: seven whole steps are told; the 9 of the eighth count and may be the best."""
    method = CMAESMethod(CMAESConfig(budget=100), np.random.SeedSequence(4))
    sizes = []
    while not method.done:
        batch, keys = method.ask()
        sizes.append(len(batch))
        scores = _toy(batch, keys)
        if len(sizes) == 8:
            scores = scores._replace(fitness=np.full(len(batch), 1.0))   # the clipped step holds the best
        method.tell(scores)
    assert sizes == [13] * 7 + [9] and method.evaluations == 100
    assert method.es.countiter == 7 and method.es.countevals == 91
    assert method.history[-1].best == 1.0 and method.history[-1].best_index == 0


def test_settings_come_from_toml_with_unknown_keys_and_bad_values_named() -> None:
    assert build(CMAESConfig, {"hidden": 3, "sigma0": 0.5}) == CMAESConfig(hidden=3, sigma0=0.5)
    with pytest.raises(InputError, match="'cma-es.sigma'.*unknown key"):
        build(CMAESConfig, {"sigma": 0.5}, "study.toml", "cma-es.")
    with pytest.raises(InputError, match="'cma-es.period'"):
        build(CMAESConfig, {"period": 0}, "study.toml", "cma-es.")


def _flat(batch: np.ndarray, keys: np.ndarray) -> Scores:
    """Every network scores the same: the library's flat-fitness stop ends each descent at once."""
    z = np.zeros(len(batch))
    return Scores(z + 1.0, z, np.full(len(batch), np.nan), z, z)


def test_ipop_restarts_double_the_population_within_the_budget() -> None:
    """IPOP (the default): a descent the library stops is followed by one from x0 = 0 with
    twice the population; the budget is spent exactly, and replay gives the same run."""
    method = CMAESMethod(CMAESConfig(budget=13 * 3 + 26 * 2 + 10), np.random.SeedSequence(5))
    sizes = []
    while not method.done:
        batch, keys = method.ask()
        sizes.append(len(batch))
        method.tell(_flat(batch, keys))
    assert method.descents[:3] == [13, 26, 52] and method.evaluations == 101
    assert sum(sizes) == 101 and sizes[0] == 13 and 26 in sizes
    again = CMAESMethod(method.config, np.random.SeedSequence(5))
    again.restore(method.state())
    assert again.descents == method.descents and again.evaluations == method.evaluations


def test_without_restarts_one_descent_spends_the_budget() -> None:
    method = CMAESMethod(CMAESConfig(budget=13 * 20, restarts="none"), np.random.SeedSequence(5))
    while not method.done:
        method.tell(_flat(*method.ask()))
    assert method.descents == [13] and method.es.countiter == 20


def test_on_a_smooth_toy_ipop_does_not_restart_early() -> None:
    method = CMAESMethod(CMAESConfig(budget=13 * 100), np.random.SeedSequence(1))
    while not method.done:
        method.tell(_toy(*method.ask()))
    assert method.descents == [13] and np.abs(method.es.mean - 0.5).max() < 0.05
