"""Reactive controllers as data, and their reference runner's time model."""

from __future__ import annotations

import numpy as np
import pytest

from cga.controllers.reactive import MOTOR_SIGNS, STATES, ReactiveController, Sensing, state_of
from cga.controllers.reactive_executor import ControlLoop, run_reactive
from cga.machine.executor import STARTUP_OPCODES
from cga.world.arena import load_layout
from cga.world.robot import QUANTA_PER_TICK, RobotModel


def test_states_are_numbered_as_documented() -> None:
    assert [STATES[s] for s in Sensing] == [1, 4, 20402, 9]
    assert state_of(Sensing.NONE, 40, 90, True) == 0
    assert [state_of(Sensing.BRIGHTER, a, b, p) for a, b, p in
            ((50, 50, False), (10, 50, False), (60, 50, True), (10, 50, True))] == [0, 1, 2, 3]
    assert state_of(Sensing.READING, 0, 0, False) == 0
    assert state_of(Sensing.READING, 100, 100, True) == 20401
    assert state_of(Sensing.READING, 3, 7, True) == (3 * 101 + 7) * 2 + 1
    assert len(set(MOTOR_SIGNS)) == 9 and MOTOR_SIGNS[4] == (0, 0)


@pytest.mark.parametrize(("actions", "lengths"), [
    (np.zeros((1, 2, 3)), [1]),  # ticks 0
    (np.array([[[2, 0, 5]]]), [1]),  # sign 2
    (np.array([[[1, 0, 5]]]), [2]),  # longer than the row
    (np.array([[1, 0, 5]]), [1]),  # not (states, n, 3)
    (np.ones((4, 1, 3)), [1]),  # 4 states for open loop
])
def test_bad_controllers_are_refused(actions: np.ndarray, lengths: list[int]) -> None:
    with pytest.raises(ValueError):
        ReactiveController(Sensing.NONE, actions, lengths)


def test_rows_past_a_segment_are_ignored_and_controllers_compare_by_value() -> None:
    a = ReactiveController(Sensing.NONE, np.array([[[1, 1, 5], [0, 0, 0]]]), [1])
    b = ReactiveController(Sensing.NONE, np.array([[[1, 1, 5], [0, 0, 0]]]), [1])
    assert a == b and hash(a) == hash(b)
    assert a != ReactiveController(Sensing.NONE, np.array([[[1, 1, 6], [0, 0, 0]]]), [1])


def test_a_policy_table_holds_the_signs_of_its_action_indices() -> None:
    table = np.arange(STATES[Sensing.READING]) % 9
    c = ReactiveController.policy(table, 20)
    assert c.action(10, 0) == (*MOTOR_SIGNS[1], 20)
    with pytest.raises(ValueError):
        ReactiveController.policy(table + 1, 20)


def test_each_step_costs_what_its_nqc_would() -> None:
    # open loop, one action: both motors forward (2 + 2 opcodes), Wait (1) and 7 ticks
    robot = RobotModel()
    step = 5 * robot.opcode_quanta + 7 * QUANTA_PER_TICK
    loop = ControlLoop(load_layout(2), robot)
    assert loop.sim.clock == STARTUP_OPCODES * robot.opcode_quanta
    loop.act(1, 1, 7)
    assert loop.sim.clock == (STARTUP_OPCODES * robot.opcode_quanta) + step
    loop.act(0, -1, 7)  # off (1), reverse (2), Wait (1)
    assert loop.sim.clock - STARTUP_OPCODES * robot.opcode_quanta == step + 4 * robot.opcode_quanta + 700
    assert not loop.result().halted  # a loop never halts, even in mid-run
    before = loop.sim.clock
    loop.sense(Sensing.BRIGHTER)  # a chk for the bumper, one for the light sensors, a jmp to the action
    assert loop.sim.clock - before == 3 * robot.opcode_quanta
    before = loop.sim.clock
    loop.sense(Sensing.READING)  # a policy: the two chks (it has no RCX translation)
    assert loop.sim.clock - before == 2 * robot.opcode_quanta
    forward = ReactiveController(Sensing.NONE, np.array([[[1, 1, 7]]]), [1])
    e = run_reactive(forward, load_layout(2), RobotModel(timer_ticks=1000.0))
    # each pass of the one-action cycle ends with the jmp back to its start (1 opcode)
    expected_steps = -(-(100_000 - STARTUP_OPCODES * robot.opcode_quanta) // (step + robot.opcode_quanta))
    assert e.instructions == expected_steps and not e.halted and e.time_ticks == 1000.0


def test_a_change_of_state_restarts_the_new_states_segment() -> None:
    # bumped: reverse; not bumped: a segment of forward then a spin; the robot starts
    # clear of everything, so it drives forward first and only bumps later
    actions = np.zeros((4, 2, 3), dtype=np.int16)
    actions[0] = actions[1] = [[1, 1, 50], [1, -1, 5]]
    actions[2] = actions[3] = [[-1, -1, 30], [-1, -1, 30]]
    c = ReactiveController(Sensing.BRIGHTER, actions, [2, 2, 1, 1])
    e = run_reactive(c, load_layout(1), record=True)
    assert e.events is not None
    moves = [ev for ev in e.events if ev.kind != 2]
    assert (moves[0].a, moves[0].b) == (0, 0)  # motors off until the first action's outputs are on
    assert any((ev.a, ev.b) == (1, 1) for ev in moves)
    assert e.contacts > 0 and e.branches > 0
    # the not-bumped segments never reverse both wheels: the first such motion comes
    # after the first branch into a bumped state
    events = list(e.events)
    first_bump = next(i for i, ev in enumerate(events) if ev.kind == 2 and ev.b >= 2)
    first_reverse = next(i for i, ev in enumerate(events) if ev.kind != 2 and (ev.a, ev.b) == (-1, -1))
    assert first_bump < first_reverse


def test_a_listing_names_each_state_and_action() -> None:
    from cga.controllers.reactive import listing

    actions = np.zeros((4, 2, 3), dtype=np.int16)
    actions[:, 0] = [1, -1, 30]
    actions[3, 1] = [0, 1, 5]
    text = listing(ReactiveController(Sensing.BRIGHTER, actions, [1, 1, 1, 2]))
    assert "bumped, S1 < S3 (right brighter):\n  A fwd  C rev    30 ticks\n  A off  C fwd     5 ticks\n" in text
    assert text.count("ticks") == 5 and "clear, S1 >= S3:" in text
    table = np.zeros(STATES[Sensing.READING], dtype=np.int8)
    table[1::2] = 8  # bumped: both forward
    text = listing(ReactiveController.policy(table, 20))
    assert "held 20 ticks" in text and "A rev C rev: 100.0% of readings" in text
    bumped = text.split("bumped:")[1].strip().split("\n")
    assert len(bumped) == 9 and bumped[-1].strip() == "A fwd C fwd: 100.0% of readings"
    assert all(line.endswith("  0.0% of readings") for line in bumped[:-1])
