"""The method registry: names, settings read like any config, the study's budget spent exactly."""

from __future__ import annotations

import numpy as np
import pytest

from cga.errors import InputError
from cga.methods.ga import GAConfig
from cga.methods import run
from cga.methods.registry import METHODS, PAPER_METHOD, method_entry, method_settings
from cga.scoring.trials import Trials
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
    settings = method_settings(name, {})
    method = entry.factory(settings, np.random.SeedSequence(3), budget)
    kind = entry.controller_kind(settings)
    evaluate = toy_evaluate if kind.name == "machine-code" else kind.evaluator(SHORT_TRIALS)
    history = run(method, evaluate)
    assert method.evaluations == budget and history[-1].evaluations == budget


def test_the_other_cgas_are_the_papers_ga_on_their_chromosomes() -> None:
    from cga.controllers.segments import SEGMENT_PER_STATE, SINGLE_LOOP
    from cga.methods.ga import CyclicGA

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


def test_the_neuroevolution_kinds_decode_with_the_runs_own_settings() -> None:
    from cga.controllers.network import weight_count
    from cga.methods.cma_es import CMAESConfig

    entry = method_entry("cma-es")
    small, large = CMAESConfig(hidden=2, period=10), CMAESConfig(hidden=5, period=30)
    weights = np.random.default_rng(1).normal(size=(3, weight_count(5)))
    actions, lengths = entry.controller_kind(large).decode(weights)
    assert actions.shape == (3, 20402, 1, 3) and (actions[..., 2] == 30).all() and (lengths == 1).all()
    with pytest.raises(ValueError):
        entry.controller_kind(small).decode(weights)  # 5 hidden units' weights are not 2's
    assert method_entry("neat").controller_kind(method_entry("neat").settings()).name == "policy-table"


def test_a_method_whose_package_is_missing_is_named_in_the_study_file(tmp_path, monkeypatch) -> None:
    import importlib.util

    from cga.experiments.study import load_study

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "neat" else real(name, *a))
    path = tmp_path / "s.toml"
    path.write_text('methods = ["cyclic-ga", "neat"]\ntasks = ["paper-2"]\n')
    with pytest.raises(InputError, match=r"s.toml.*key 'methods'.*neat needs the package neat"):
        load_study(path)
