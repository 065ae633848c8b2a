"""The method registry: names, settings read like any config, the study's budget spent exactly."""

from __future__ import annotations

import numpy as np
import pytest

from cga.errors import InputError
from cga.ga import GAConfig
from cga.methods import run
from cga.methods.registry import METHODS, PAPER_METHOD, method_entry, method_settings
from cga.trials import Trials
from cga.world.arena import load_layout
from cga.world.robot import RobotModel
from tests.methods.helpers import fingerprint, toy_evaluate

#: A short evaluation for the methods on other controller kinds.
SHORT_TRIALS = Trials((load_layout(2),), RobotModel(timer_ticks=1500.0))


def test_the_built_in_methods_are_registered_on_the_machine_code() -> None:
    assert {"cyclic-ga", "random-search", "one-plus-lambda"} <= set(METHODS)
    assert PAPER_METHOD in METHODS
    assert {METHODS[name].kind.name for name in ("cyclic-ga", "random-search", "one-plus-lambda")} == {"machine-code"}


@pytest.mark.parametrize("name", sorted(METHODS))
@pytest.mark.parametrize("budget", [128, 320])
def test_every_method_spends_exactly_the_study_budget(name: str, budget: int) -> None:
    entry = method_entry(name)
    method = entry.factory(method_settings(name, {}), np.random.SeedSequence(3), budget)
    evaluate = toy_evaluate if entry.kind.name == "machine-code" else entry.kind.evaluator(SHORT_TRIALS)
    history = run(method, evaluate)
    assert method.evaluations == budget and history[-1].evaluations == budget


def test_the_other_cgas_are_the_papers_ga_on_their_chromosomes() -> None:
    from cga.controllers.segments import SEGMENT_PER_STATE, SINGLE_LOOP
    from cga.ga import CyclicGA

    for name, chromosome in (("single-loop-cga", SINGLE_LOOP), ("segment-cga", SEGMENT_PER_STATE)):
        entry = method_entry(name)
        evaluate = entry.kind.evaluator(SHORT_TRIALS)
        made = entry.factory(GAConfig(population=16), np.random.SeedSequence(6), 16 * 4)
        direct = CyclicGA(GAConfig(population=16, generations=3), evaluate, np.random.SeedSequence(6),
                          chromosome=chromosome)
        assert fingerprint(run(made, evaluate)) == fingerprint(direct.run())
        assert made.history[0].best_program.shape == chromosome.shape


def test_the_ga_of_the_registry_is_the_paper_ga_with_its_generations_from_the_budget() -> None:
    from cga.methods import CyclicGAMethod

    seed = np.random.SeedSequence(5)
    made = method_entry("cyclic-ga").factory(GAConfig(population=16), seed, 16 * 5)
    direct = CyclicGAMethod(GAConfig(population=16, generations=4), np.random.SeedSequence(5))
    assert fingerprint(run(made, toy_evaluate)) == fingerprint(run(direct, toy_evaluate))


def test_a_ga_budget_that_is_not_whole_generations_is_refused() -> None:
    with pytest.raises(ValueError, match="multiple of the GA's population"):
        method_entry("cyclic-ga").factory(GAConfig(), np.random.SeedSequence(1), 100)


def test_settings_reject_unknown_keys_budget_keys_and_unknown_methods() -> None:
    assert method_settings("one-plus-lambda", {"children": 31}, "s.toml", "settings.one-plus-lambda.").children == 31
    with pytest.raises(InputError, match=r"s.toml.*settings.random-search.batchsize.*unknown key"):
        method_settings("random-search", {"batchsize": 3}, "s.toml", "settings.random-search.")
    with pytest.raises(InputError, match=r"settings.cyclic-ga.generations.*study's budget"):
        method_settings("cyclic-ga", {"generations": 3}, "s.toml", "settings.cyclic-ga.")
    with pytest.raises(InputError, match=r"settings.random-search.budget"):
        method_settings("random-search", {"budget": 3}, "s.toml", "settings.random-search.")
    with pytest.raises(ValueError, match="unknown method 'neet'"):
        method_entry("neet")
