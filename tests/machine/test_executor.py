"""Execution semantics of the reference executor (§IV.C)."""

from __future__ import annotations

import math

import pytest

from cga.world.evaluation import EventKind
from cga.machine.executor import run_program
from cga.world.arena import Arena, load_layout
from cga.world.robot import RobotModel
from tests.helpers import asm

ROBOT = RobotModel()
OP = ROBOT.opcode_ticks  # 0.32 ticks per RCX opcode that the translation executes
START = 8 * OP  # pwr, dir and three SetSensor (2 opcodes each) before gene 0
END = OP  # Off(OUT_A+OUT_C) when the program halts


def test_loop_counts(empty_arena: Arena) -> None:
    for repeat, passes in (("repeat (1)", 1), ("repeat (2)", 2), ("repeat (3)", 3)):
        r = run_program(asm(f"gene 0: {repeat} {{\n Wait(10);\n}}"), empty_arena)
        assert r.halted and not r.timed_out
        # counted loops are written out: no loop bookkeeping; Null genes are empty
        assert r.time_ticks == pytest.approx(START + passes * (OP + 10) + END, abs=1e-9)
        assert r.instructions == passes


def test_forever_runs_until_the_timer(empty_arena: Arena) -> None:
    r = run_program(asm("gene 0: forever {\n Wait(10);\n}"), empty_arena)
    assert r.timed_out and not r.halted and r.time_ticks == 25000.0 and r.elapsed_s == 250.0


def test_jump_skips_genes_and_target_7_halts(empty_arena: Arena) -> None:
    prog = asm(
        "gene 0: repeat (1) {\n goto gene_3;\n Wait(500);\n}\n"
        "gene 1: repeat (1) {\n Wait(500);\n}\n"
        "gene 2: repeat (1) {\n Wait(500);\n}\n"
        "gene 3: repeat (3) {\n Wait(20);\n goto end;\n}\n"
        "gene 4: repeat (1) {\n Wait(500);\n}\n"
    )
    r = run_program(prog, empty_arena, record=True)
    assert r.halted
    # gene 0: goto; gene 3: Wait(20) + goto end (the repeat is cut short)
    assert r.time_ticks == pytest.approx(START + OP + (OP + 20) + OP + END, abs=1e-9)
    branches = [(e.a, e.b) for e in r.events if e.kind == EventKind.BRANCH]
    assert branches == [(0, 3), (3, 7)]


def test_a_jump_restarts_the_target_gene_with_a_fresh_loop_count(empty_arena: Arena) -> None:
    # gene 0 (3 passes) jumps to gene 1 on its first pass; gene 1 runs twice, then gene 2 ...
    prog = asm("gene 0: repeat (3) {\n Wait(10);\n goto gene_1;\n}\ngene 1: repeat (2) {\n Wait(10);\n}\n")
    r = run_program(prog, empty_arena)
    assert r.time_ticks == pytest.approx(START + (OP + 10 + OP) + 2 * (OP + 10) + END, abs=1e-9)


def test_consecutive_waits_add_up(empty_arena: Arena) -> None:
    two = run_program(asm("gene 0: repeat (1) {\n OnFwd(OUT_A);\n OnFwd(OUT_C);\n Wait(50);\n Wait(50);\n}"), empty_arena)
    one = run_program(asm("gene 0: repeat (1) {\n OnFwd(OUT_A);\n OnFwd(OUT_C);\n Wait(100);\n}"), empty_arena)
    d_two = math.dist((285.0, 285.0), (two.x, two.y))
    d_one = math.dist((285.0, 285.0), (one.x, one.y))
    # the same straight run of 100 ticks; the second Wait opcode adds 0.32 ticks
    assert d_two - d_one == pytest.approx(ROBOT.wheel_speed * OP, abs=1e-9)
    # both wheels forward from OnFwd(OUT_C)'s out opcode through Wait (1 opcode + 100
    # ticks) and the final Off (1 opcode); the pivot before adds under 0.05 units
    assert d_one == pytest.approx(ROBOT.wheel_speed * (100 + 2 * OP), abs=0.05)


def test_calibration_sequence_through_the_executor_is_linear_in_the_wait(empty_arena: Arena) -> None:
    turn = {}
    for wait in (50, 100):
        r = run_program(asm(f"gene 0: repeat (1) {{\n OnRev(OUT_A);\n OnFwd(OUT_C);\n Wait({wait});\n Off(OUT_A);\n Off(OUT_C);\n}}"), empty_arena)
        turn[wait] = (r.heading_deg - 225.0) % 360.0
        # "0 cm in x and y", up to the pivots of 3 opcodes at half rate (7.5 units x 0.48 deg)
        assert math.dist((285.0, 285.0), (r.x, r.y)) < 0.07
    assert turn[100] - turn[50] == pytest.approx(50.0, abs=1e-9)
    # Wait(50) spins 50 deg, plus its own opcode and Off(OUT_A)'s at the full spin rate
    # (0.32 deg each), plus the half-rate pivots: OnFwd(OUT_C)'s two opcodes (dir, out)
    # before and Off(OUT_C)'s one after (0.16 deg each)
    assert turn[50] == pytest.approx(50.0 + 2 * OP + 3 * OP / 2, abs=1e-9)


def test_a_loop_with_no_wait_ends_at_the_timer(empty_arena: Arena) -> None:
    r = run_program(asm("gene 0: forever {\n OnFwd(OUT_A);\n OnRev(OUT_A);\n}"), empty_arena)
    assert r.timed_out and r.time_ticks == 25000.0
    # a pass costs 5 opcodes (dir+out twice, the goto back: 160 quanta); after the 8
    # start opcodes, 15623 whole passes, then OnFwd's 2 opcodes exactly reach the timer
    assert (2_500_000 - 8 * 32) - 15623 * 160 == 2 * 32
    assert r.instructions == 15623 * 2 + 1


def test_a_jump_to_itself_ends_at_the_timer(empty_arena: Arena) -> None:
    r = run_program(asm("gene 0: repeat (1) {\n goto gene_0;\n}"), empty_arena)
    assert r.timed_out and r.branches == (2_500_000 - 8 * 32) // 32  # one goto opcode each


def test_a_program_without_motion_does_not_move(empty_arena: Arena) -> None:
    # §IV.C: ("01" OnFwd OnFwd OnRev null Off null): the robot would not move (up to opcode times)
    r = run_program(asm("gene 0: repeat (1) {\n OnFwd(OUT_A);\n OnFwd(OUT_C);\n OnRev(OUT_C);\n Null;\n Off(OUT_A);\n Null;\n}"), empty_arena)
    assert r.halted and math.dist((285.0, 285.0), (r.x, r.y)) < 0.1


def test_light_instruction_with_equal_readings_drives_straight_to_the_light(empty_arena: Arena) -> None:
    r = run_program(asm("gene 0: repeat (1) {\n if (S1 < S3) goto gene_1; else goto gene_1;\n}\ngene 1: forever {\n Wait(500);\n}"), empty_arena)
    assert abs(r.x) < 1e-9 and abs(r.y) < 1e-9 and r.reached and r.fitness == pytest.approx(180000.0)
    # both motors start at the end of chk, chk, dir AC, out AC
    assert r.time_to_light_s == pytest.approx((math.hypot(285, 285) - 20.0) / ROBOT.wheel_speed / 100
                                              + (START + 4 * OP) / 100, abs=1e-6)


def test_light_instruction_turns_toward_the_brighter_beam() -> None:
    arena = Arena("empty", (), start=(285.0, 285.0, 235.0))
    r = run_program(asm("gene 0: repeat (1) {\n if (S1 < S3) goto gene_1; else goto end;\n}\ngene 1: repeat (1) {\n Null;\n}"), arena, record=True)
    # facing 235 deg, S1 (265 deg) reads 20 and S3 (205 deg) reads 41: turn right, take gene 1.
    # The spin runs from On(OUT_A+OUT_C) to Fwd(OUT_C): Wait(30) and two opcodes.
    branch = [e for e in r.events if e.kind == EventKind.BRANCH]
    assert [(e.a, e.b) for e in branch] == [(0, 1)]
    assert r.heading_deg == pytest.approx(235.0 - (30 + 2 * OP), abs=1e-9)


def test_bumped_branch(paper_arena: Arena) -> None:
    prog = asm(
        "gene 0: repeat (1) {\n OnFwd(OUT_A);\n OnFwd(OUT_C);\n}\n"
        "gene 1: forever {\n Wait(100);\n if (BUMPED) goto gene_2; else goto gene_1;\n}\n"
        "gene 2: repeat (1) {\n Off(OUT_A);\n Off(OUT_C);\n goto end;\n}\n"
    )
    r = run_program(prog, paper_arena, record=True)
    assert r.halted and r.contacts >= 1
    first_contact = next(e for e in r.events if e.kind == EventKind.CONTACT)
    # Near the diagonal (the pivot between the two OnFwd tilts it by 0.32 deg), the robot
    # meets the central obstacle's top edge just beside its corner, in every configuration,
    # and stops there: the BUMPED branch then halts the program.
    assert first_contact.y == pytest.approx(168.75, abs=1e-9)
    assert 160.0 < first_contact.x < 168.75
    assert (r.x, r.y) == (first_contact.x, first_contact.y)


def test_random_wait_uses_the_key(empty_arena: Arena) -> None:
    prog = asm("gene 0: repeat (3) {\n OnFwd(OUT_A);\n Wait(Random(50));\n OnRev(OUT_A);\n Wait(Random(50));\n}")
    a, b, c = (run_program(prog, empty_arena, key=k) for k in (1, 1, 2))
    assert a == b and a.random_draws == 6
    assert (a.x, a.y, a.time_ticks) != (c.x, c.y, c.time_ticks)


def test_figure1_runs_in_every_configuration(figure1, paper_arena: Arena) -> None:
    r = run_program(figure1, paper_arena, key=7, record=True)
    assert 0 <= r.x <= 300 and 0 <= r.y <= 300
    assert r.fitness == pytest.approx(180000.0 - (r.x ** 2 + r.y ** 2))
    times = [e.t for e in r.events]
    assert times == sorted(times)


# ---------------------------------------------------------------- invariants, for every program
from hypothesis import given, settings, strategies as st  # noqa: E402

from cga.machine.program import Gene, Program  # noqa: E402
from cga.world.motion import is_blocked  # noqa: E402

_BRANCHY = st.sampled_from([0b000111000 | t for t in range(8)] + [0b001000000 | c for c in range(64)]
                           + [0b010000000 | c for c in range(64)] + [0b000000101, 0b000011001, 0b000000110,
                                                                     0b000011010, 0b000000100, 0])
_codes = st.integers(0, 511) | _BRANCHY
programs = st.builds(lambda genes: Program(tuple(genes)),
                     st.lists(st.builds(Gene, st.integers(0, 3), st.tuples(*[_codes] * 6)), min_size=7, max_size=7))
SHORT = RobotModel(timer_ticks=3000.0)


@given(program=programs, layout=st.sampled_from(["1", "2", "3"]), key=st.integers(0, 2**64 - 1))
@settings(max_examples=250, deadline=None)
def test_every_program_ends_in_bounds_without_nan_or_time_running_backwards(program, layout, key) -> None:
    arena = load_layout(layout)
    r = run_program(program, arena, SHORT, key, record=True)
    assert r.halted != r.timed_out
    assert 0.0 <= r.time_ticks <= SHORT.timer_ticks
    assert r.instructions <= SHORT.timer_ticks / SHORT.opcode_ticks
    last = 0.0
    for e in r.events:
        assert e.t >= last
        last = e.t
        assert all(math.isfinite(v) for v in (e.t, e.x, e.y, e.th))
        assert -1e-9 <= e.x <= 300 + 1e-9 and -1e-9 <= e.y <= 300 + 1e-9
        assert not is_blocked(e.x, e.y, 300.0, 300.0, arena.rects, ())
    assert math.isfinite(r.fitness) and 0.0 <= r.min_distance <= math.hypot(300, 300)
