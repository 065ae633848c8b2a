"""CMA-ES, NEAT and recurrent NEAT behind the method interface: seeds, budget, best so far, resume by replay."""

from __future__ import annotations

import random

import numpy as np
import pytest

from cga.controllers.reactive import STATES, Sensing
from cga.methods.checkpoint import load_checkpoint, save_checkpoint
from cga.methods.neat_method import NEATMethod
from cga.scoring.evaluator import ReactiveReferenceEvaluator
from cga.scoring.fast.evaluator import ReactiveEvaluator
from tests.methods.helpers import assert_same_state, fingerprint, through_npz
from tests.methods.neuro import NEURO, MakeNeuro, drive, evaluator_of, networks_of, reactive_evaluate, sensing_of


@pytest.fixture(scope="module")
def reactive() -> ReactiveEvaluator:
    return reactive_evaluate()


@pytest.fixture(params=sorted(NEURO))
def make(request: pytest.FixtureRequest) -> MakeNeuro:
    return NEURO[request.param]


def _run(make: MakeNeuro, seed: int, reactive: ReactiveEvaluator) -> bytes:
    method = make(np.random.SeedSequence(seed))
    return b"".join(drive(method, evaluator_of(method, reactive))) + fingerprint(method.history)


def test_same_seed_same_bytes_and_no_global_random_state(make: MakeNeuro, reactive: ReactiveEvaluator) -> None:
    np_state, py_state = np.random.get_state(), random.getstate()
    first = _run(make, 4, reactive)
    assert first == _run(make, 4, reactive)
    assert first != _run(make, 5, reactive)
    after = np.random.get_state()
    assert random.getstate() == py_state          # neat-python's draws went to private generators
    assert after[0] == np_state[0] and np.array_equal(after[1], np_state[1]) and after[2:] == np_state[2:]


def test_the_budget_is_spent_exactly_and_the_best_never_falls(make: MakeNeuro, reactive: ReactiveEvaluator) -> None:
    method = make(np.random.SeedSequence(2))
    drive(method, evaluator_of(method, reactive))
    sizes = np.diff([0] + [r.evaluations for r in method.history])
    assert method.evaluations == method.budget == 100 == sizes.sum()
    assert sizes[-1] < sizes[0]                   # the last step was clipped to what was left
    best = [r.best for r in method.history]
    assert best == sorted(best)
    assert best[-1] >= max(r.mean for r in method.history)
    with pytest.raises(RuntimeError, match="budget"):
        method.ask()


def test_the_record_of_a_step_is_the_best_so_far(make: MakeNeuro, reactive: ReactiveEvaluator) -> None:
    """Its program scores its fitness again with its key (the evaluation is deterministic given the key)."""
    method = make(np.random.SeedSequence(3))
    evaluate = evaluator_of(method, reactive)
    drive(method, evaluate)
    last = method.history[-1]
    again = evaluate(last.best_program[None], np.array([last.best_key], dtype=np.uint64))
    assert float(again.fitness[0]) == last.best
    # what the method keeps: a controller of its batches; feed-forward NEAT's best as its policy table
    shape, dtype = ((STATES[Sensing.READING],), np.int8) if type(method) is NEATMethod else (method.shape, method.dtype)
    assert last.best_program.shape == shape and last.best_program.dtype == dtype


def test_restore_through_npz_then_continue_equals_the_uninterrupted_run(make: MakeNeuro,
                                                                       reactive: ReactiveEvaluator) -> None:
    whole = make(np.random.SeedSequence(9))
    whole_asked = drive(whole, evaluator_of(whole, reactive))
    first = make(np.random.SeedSequence(9))
    drive(first, evaluator_of(first, reactive), steps=3)
    resumed = make(np.random.SeedSequence(9))
    resumed.restore(through_npz(first.state()))
    assert resumed.generation == 2 and resumed.evaluations == first.evaluations
    assert fingerprint(resumed.history) == fingerprint(first.history)
    rest = drive(resumed, evaluator_of(resumed, reactive))
    assert rest == whole_asked[3:]
    assert fingerprint(resumed.history) == fingerprint(whole.history)
    assert_same_state(resumed.state(), whole.state())


def test_a_state_replayed_with_another_seed_is_another_run(make: MakeNeuro,
                                                                  reactive: ReactiveEvaluator) -> None:
    first = make(np.random.SeedSequence(9))
    drive(first, evaluator_of(first, reactive), steps=2)
    other = make(np.random.SeedSequence(10))
    other.restore(first.state())
    assert fingerprint(other.history) != fingerprint(first.history)
    with pytest.raises(RuntimeError):
        make(np.random.SeedSequence(1)).state()


def test_a_short_run_improves_on_its_first_step(make: MakeNeuro) -> None:
    """With the paper's timer in configuration 2, 600 evaluations do better than the first batch."""
    reactive = reactive_evaluate(25000.0)
    method = make(np.random.SeedSequence(1))
    if hasattr(method.config, "pop_size"):
        method = type(method)(type(method.config)(pop_size=32, budget=600), method.seed)
    else:
        method = type(method)(type(method.config)(budget=600), method.seed)
    drive(method, evaluator_of(method, reactive))
    assert method.history[-1].best > method.history[0].best


def test_a_checkpoint_file_resumes_the_run_to_the_same_bytes(make: MakeNeuro, reactive: ReactiveEvaluator,
                                                             tmp_path) -> None:
    """Through cga.methods.checkpoint's files (the ``.npz`` and its manifest), as a run folder's checkpoint."""
    whole = make(np.random.SeedSequence(6))
    drive(whole, evaluator_of(whole, reactive))
    first = make(np.random.SeedSequence(6))
    drive(first, evaluator_of(first, reactive), steps=2)
    save_checkpoint(tmp_path, first, "settings")
    resumed = make(np.random.SeedSequence(6))
    assert load_checkpoint(tmp_path, resumed, "settings")
    drive(resumed, evaluator_of(resumed, reactive))
    assert fingerprint(resumed.history) == fingerprint(whole.history)
    assert_same_state(resumed.state(), whole.state())


def test_the_reference_runner_scores_a_decoded_best_as_the_compiled_evaluator(make: MakeNeuro,
                                                                             reactive: ReactiveEvaluator) -> None:
    """The final check a run folder makes: the log's best, decoded, scores the same in the reference."""
    method = make(np.random.SeedSequence(5))
    drive(method, evaluator_of(method, reactive), steps=2)
    batch = np.stack([method.history[-1].best_program, method.history[0].best_program])
    keys = np.array([method.history[-1].best_key, 7], dtype=np.uint64)
    actions, lengths = method.decode(batch)
    fast = evaluator_of(method, reactive)(batch, keys)
    reference = ReactiveReferenceEvaluator(reactive.trials, sensing_of(method))(actions, lengths, keys,
                                                                              networks_of(method, batch))
    for name in ("fitness", "min_distance", "x", "y"):
        assert np.array_equal(getattr(fast, name), getattr(reference, name)), name
    assert float(fast.fitness[0]) == method.history[-1].best
