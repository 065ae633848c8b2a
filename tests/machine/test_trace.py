"""The executor's trace: each instruction started and each sensor reading (issue 13)."""

from __future__ import annotations

import numpy as np
import pytest

from cga.machine.executor import run_program
from cga.methods.ga import random_population
from cga.machine.program import Program
from cga.machine.trace import BUMP_READ, HALT, LIGHT_READ, LOOP_BACK, Trace
from cga.world.arena import load_layout
from tests.helpers import asm


def _programs() -> list[Program]:
    pop = random_population(np.random.default_rng(np.random.SeedSequence(13)), 12)
    return [Program.from_array(p) for p in pop]


@pytest.mark.parametrize("layout", ["1", "2"])
def test_tracing_changes_nothing_of_the_evaluation(layout, figure1) -> None:
    arena = load_layout(layout)
    for i, program in enumerate([figure1, *_programs()]):
        plain = run_program(program, arena, key=i, record=True)
        traced = run_program(program, arena, key=i, trace=Trace())
        assert traced == plain


def test_the_steps_are_the_instructions_run_in_time_order(figure1) -> None:
    arena = load_layout("2")
    for i, program in enumerate([figure1, *_programs()]):
        trace = Trace()
        ev = run_program(program, arena, key=i, trace=trace)
        times = [s[0] for s in trace.steps]
        assert times == sorted(times) and len(set(times)) == len(times)
        ran = [s for s in trace.steps if s[1] != HALT and s[2] != LOOP_BACK]
        assert len(ran) == ev.instructions
        assert all(program.genes[g].codes[k] != 0 for g, k, in ((s[1], s[2]) for s in ran))
        assert (trace.steps[-1][1] == HALT) == ev.halted
        assert all(t < ev.time_ticks * 100 for t in times)


def test_a_traced_program_reports_what_its_sensors_read() -> None:
    arena = load_layout("1")
    program = asm("gene 0: forever {\n OnFwd(OUT_A);\n OnFwd(OUT_C);\n if (BUMPED) goto gene_1; else goto gene_0;\n}\n"
                  "gene 1: repeat (1) {\n if (S1 < S3) goto gene_0; else goto gene_0;\n}")
    trace = Trace()
    ev = run_program(program, arena, trace=trace)
    kinds = [(r[1], r[2]) for r in trace.reads]
    assert (BUMP_READ, 1) in kinds and (BUMP_READ, 0) in kinds and any(k == LIGHT_READ for k, _ in kinds)
    # It reads the light right after the bumper says pressed, and only then (the light
    # instruction reads both sensors once or twice).
    for before, now in zip(kinds, kinds[1:]):
        if before == (BUMP_READ, 1):
            assert now[0] == LIGHT_READ
        if now[0] == LIGHT_READ:
            assert before == (BUMP_READ, 1) or before[0] == LIGHT_READ
    assert all(0 <= r[2] <= 100 and 0 <= r[3] <= 100 for r in trace.reads if r[1] == LIGHT_READ)
    # A pass of gene 0 that is not bumped runs instructions 0, 1, 2 and starts it again.
    assert [s[1:] for s in trace.steps[:4]] == [(0, 0), (0, 1), (0, 2), (0, 0)]
    assert ev.contacts >= 1 and ev.timed_out


def test_the_end_of_a_forever_pass_and_the_end_of_the_program_are_steps() -> None:
    trace = Trace()
    run_program(asm("gene 0: forever {\n Wait(10);\n}"), load_layout("1"), trace=trace)
    assert [s[1:] for s in trace.steps[:4]] == [(0, 0), (0, LOOP_BACK), (0, 0), (0, LOOP_BACK)]
    trace = Trace()
    run_program(asm("gene 0: repeat (2) {\n Wait(10);\n}"), load_layout("1"), trace=trace)
    assert [s[1:] for s in trace.steps] == [(0, 0), (0, 0), (HALT, 0)]
