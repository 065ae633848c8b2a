"""The single-loop and segment-per-sensor-state chromosomes, and the GA on them."""

from __future__ import annotations

import numpy as np

from cga.controllers.reactive import Sensing
from cga.controllers.segments import REPETITION_TICKS, SEGMENT_PER_STATE, SINGLE_LOOP, decode_gene
from cga.scoring.evaluator import ReactiveReferenceEvaluator
from cga.scoring.fast.evaluator import ReactiveEvaluator
from cga.methods.ga import CyclicGA, GAConfig
from cga.world.arena import load_layout
from cga.world.robot import RobotModel


def test_a_gene_decodes_as_documented() -> None:
    assert decode_gene(0b00000_01_01) == (1, 1, REPETITION_TICKS)
    assert decode_gene(0b11111_10_00) == (0, -1, 32 * REPETITION_TICKS)
    assert decode_gene(0b00010_11_10) == (-1, 0, 3 * REPETITION_TICKS)
    codes = np.arange(512, dtype=np.int16).reshape(32, 16, 1)
    actions, lengths = SINGLE_LOOP.decode(codes)
    assert actions.shape == (32, 1, 16, 3) and (lengths == 16).all()
    assert [tuple(a) for a in actions.reshape(-1, 3)] == [decode_gene(c) for c in range(512)]
    signs = actions.reshape(-1, 3)[:, 0]
    assert (signs == 1).sum() == (signs == -1).sum() == 128  # forward and reverse equally likely


def test_a_segment_chromosome_has_a_segment_per_state_in_order() -> None:
    genome = np.arange(16, dtype=np.int16).reshape(16, 1) * 16 + 5
    c = SEGMENT_PER_STATE.controller(genome)
    assert c.sensing is Sensing.BRIGHTER and c.actions.shape == (4, 4, 3)
    assert c.action(2, 1) == decode_gene(int(genome[9, 0]))
    assert SEGMENT_PER_STATE.shape == SINGLE_LOOP.shape == (16, 1)


def test_mutation_flips_bits_at_the_papers_rate_and_keeps_genes_9_bit() -> None:
    rng = np.random.default_rng(0)
    pop = SINGLE_LOOP.random(rng, 2000)
    assert pop.min() >= 0 and pop.max() == 511
    out = SINGLE_LOOP.mutate(rng, pop, 1 / 300, 0.0)
    flipped = np.unpackbits((pop ^ out).view(np.uint8)).sum()
    bits = pop.size * 9
    assert abs(flipped / bits - 1 / 300) < 0.0006 and out.max() <= 511
    assert (SINGLE_LOOP.mutate(rng, pop, 0.0, 1.0) != pop).mean() > 0.99


def test_a_short_ga_on_the_segment_chromosome_is_the_same_with_either_evaluator() -> None:
    arena, robot = load_layout(2), RobotModel(timer_ticks=2000.0)
    config = GAConfig(population=12, generations=3)
    runs = []
    for evaluate in (ReactiveEvaluator(arena, Sensing.BRIGHTER, robot), ReactiveReferenceEvaluator(arena, Sensing.BRIGHTER, robot)):
        ga = CyclicGA(config, lambda pop, keys, e=evaluate: e(*SEGMENT_PER_STATE.decode(pop), keys),
                      np.random.SeedSequence(9), chromosome=SEGMENT_PER_STATE)
        runs.append(ga.run())
    assert [r.best for r in runs[0]] == [r.best for r in runs[1]]
    assert all(np.array_equal(a.best_program, b.best_program) for a, b in zip(*runs))
    assert runs[0][0].best_program.shape == (16, 1)
