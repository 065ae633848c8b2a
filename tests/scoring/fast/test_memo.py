"""The memo of evaluations is exact: with it on or off, every score is the same."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from cga.experiments.experiment import run_seed
from cga.scoring.fast import FastEvaluator
from cga.scoring.fast.evaluator import OUT_FIELDS
from cga.scoring.fast.memo import EvaluationMemo
from cga.methods.ga import CyclicGA, GAConfig, random_population
from cga.randomness import draw_keys
from cga.world.arena import load_layout
from cga.world.motion import heading_trig, pose_at
from tests.helpers import asm

READS = OUT_FIELDS.index("slots_read")


@pytest.mark.parametrize("layout", ["1", "2", "3"])
def test_a_ga_run_is_the_same_with_and_without_the_memo(layout: str) -> None:
    runs = {}
    for memo in (True, False):
        evaluator = FastEvaluator(load_layout(layout), memo=memo)
        ga = CyclicGA(GAConfig(generations=80), evaluator, run_seed(1, int(layout) - 1, 1))
        runs[memo] = (ga.run(), ga.scores, evaluator.memo)
    (with_memo, scores_on, memo), (without, scores_off, _) = runs[True], runs[False]
    assert memo is not None and memo.hits > 0.1 * memo.lookups  # the memo was really used
    for a, b in zip(with_memo, without, strict=True):
        assert (a.best, a.mean, a.worst, a.best_key) == (b.best, b.mean, b.worst, b.best_key)
        assert np.array_equal(a.best_program, b.best_program)
    for field_on, field_off in zip(scores_on, scores_off):
        assert np.array_equal(field_on, field_off, equal_nan=True)


def test_found_results_equal_simulated_ones_for_programs_that_differ_in_unread_slots() -> None:
    arena = load_layout(2)
    rng = np.random.default_rng(7)
    evaluator = FastEvaluator(arena)
    pop = random_population(rng, 300)
    keys = draw_keys(rng, len(pop))
    first = evaluator.evaluate(pop, keys)
    # change every slot that the first evaluation did not read
    changed = pop.copy().reshape(len(pop), 49)
    fresh = random_population(rng, len(pop)).reshape(len(pop), 49)
    raw = evaluator.raw(pop, keys)[:, 0]
    kernel_reads = evaluator._simulate(pop, keys)[1]
    for i in range(len(pop)):
        read = set(kernel_reads[i, : int(raw[i, READS])].tolist())
        unread = [s for s in range(49) if s not in read]
        changed[i, unread] = fresh[i, unread]
    changed = changed.reshape(pop.shape)
    hits_before = evaluator.memo.hits
    found = evaluator.evaluate(changed, draw_keys(rng, len(pop)))
    simulated = FastEvaluator(arena, memo=False).raw(changed, keys)
    random_free = raw[:, OUT_FIELDS.index("random_draws")] == 0
    assert evaluator.memo.hits - hits_before == int(random_free.sum()) > 50
    assert np.array_equal(found[random_free], simulated[random_free])
    assert np.array_equal(first[:, 0], raw)


def test_evaluations_that_drew_random_numbers_are_not_kept() -> None:
    evaluator = FastEvaluator(load_layout(1))
    program = asm("gene 0: forever {\n OnFwd(OUT_A);\n Wait(Random(50));\n}").to_array()
    a = evaluator.evaluate(program[None], np.array([1], dtype=np.uint64))
    b = evaluator.evaluate(program[None], np.array([2], dtype=np.uint64))
    assert evaluator.memo.size == 0 and evaluator.memo.hits == 0
    assert not np.array_equal(a, b)  # the key matters for this program


def test_a_full_memo_starts_again_and_stays_exact() -> None:
    arena = load_layout(3)
    rng = np.random.default_rng(11)
    evaluator = FastEvaluator(arena)
    evaluator.memo = EvaluationMemo(capacity=20)
    pop = random_population(rng, 200)
    keys = draw_keys(rng, len(pop))
    for _ in range(2):
        assert np.array_equal(evaluator.evaluate(pop, keys), evaluator.raw(pop, keys))
    assert 0 < evaluator.memo.size <= 20


def test_threads_give_the_same_results() -> None:
    arena = load_layout(2)
    rng = np.random.default_rng(5)
    pop = random_population(rng, 50)
    keys = draw_keys(rng, len(pop))
    threaded = FastEvaluator(arena, threads=3)
    assert np.array_equal(threaded.raw(pop, keys), FastEvaluator(arena).raw(pop, keys))
    assert threaded._pool is not None  # the batch really was split over threads


@given(th=st.floats(-1e4, 1e4), v=st.floats(-1, 1), w=st.sampled_from([0.0, 0.01, -0.0174]),
       t=st.floats(0, 1e4))
@settings(max_examples=300, deadline=None)
def test_pose_at_hands_on_the_new_headings_trigonometry(th: float, v: float, w: float, t: float) -> None:
    c, s = heading_trig(th)
    _, _, th1, c1, s1 = pose_at(1.0, 2.0, th, c, s, v, w, t)
    assert (c1, s1) == heading_trig(th1)
