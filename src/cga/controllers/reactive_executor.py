"""The reference runner of reactive controllers: the specification (issue 12, §IV.C).

A :class:`cga.controllers.reactive.ReactiveController`'s time is counted as
:mod:`cga.machine.executor` counts the machine code's: one opcode time
(``RobotModel.opcode_ticks``) per bytecode that its NQC translation
(:mod:`cga.robot.export.reactive`) executes, the effect at its end, plus each ``Wait``.
For the single-loop and the segment controllers these are the compiled program's
counts (``tests/robot/export/test_reactive.py`` checks them against ``nqc``'s listings,
``tests/robot/rcx/test_reactive_equivalence.py`` runs the bytecode in the virtual RCX);
a policy over the whole reading has no RCX translation (20,402 states), so its
sensing costs are the model's (``docs/model.md`` item 50).

* Start: the 8 opcodes every translation runs (:data:`cga.machine.executor.STARTUP_OPCODES`).
* Each step, until the timer (25000 ticks, §IV.C):

  1. **Sense**, as :class:`cga.controllers.reactive.Sensing` asks: nothing; or
     the bumper (one ``chk``) and then the light sensors (one ``chk`` that reads
     both): 1 opcode each; the segment controller's translation then jumps to
     the action it picked (one ``jmp``: 3 opcodes in all).
     A recurrent network (``Sensing.RECURRENT``, issue 24) reads as a policy does
     (2 opcodes), and its step (:func:`cga.controllers.recurrent.activate`) gives the
     state: the action it picks.
  2. If the state differs from the last step's, the segment of the new state
     starts at its first action (a branch, as a jump is in the machine code);
     otherwise the segment's next action, cyclically.
  3. **Act**: OUT_A, then OUT_C, as the machine code's motor instructions do:
     ``dir`` and ``out On`` (2 opcodes) for forward or reverse, ``out Off`` (1)
     for off; then ``Wait(ticks)`` (1 opcode and the ticks).
  4. The single-loop controller's translation jumps back to its first action
     after its last (one ``jmp``).

:class:`ControlLoop` is that loop taken apart: :meth:`ControlLoop.sense` and
:meth:`ControlLoop.act`, so that :mod:`cga.gym` steps the same robot one control
period at a time.  The compiled evaluator mirrors :func:`run_reactive` statement
for statement (``tests/scoring/fast/test_evaluator.py``).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from cga.controllers.network import motor_sign
from cga.controllers.reactive import ReactiveController, Sensing, action_index, state_of, trace_position
from cga.controllers.recurrent import activate
from cga.world.evaluation import Evaluation
from cga.machine.executor import STARTUP_OPCODES
from cga.machine.trace import Trace
from cga.world.arena import Arena
from cga.world.noise import Noise
from cga.world.robot import RobotModel
from cga.world.simulation import Simulation

__all__ = ["ControlLoop", "NetworkStep", "run_reactive"]


class NetworkStep:
    """A recurrent network's memory and step: called with a reading ``(S1, S3, bumped)``,
    it runs one step of the packed network (:func:`cga.controllers.recurrent.activate`)
    and gives the action index its outputs pick; the values start at 0.0."""

    def __init__(self, network: np.ndarray) -> None:
        self.network = network
        self.previous = np.zeros(int(network[0]))
        self.current = np.zeros(int(network[0]))

    def __call__(self, s1: int, s3: int, bumped: bool) -> int:
        left, right = activate(self.network, self.previous, self.current, s1, s3, bumped)
        return action_index(motor_sign(left), motor_sign(right))


class ControlLoop:
    """A robot run by a sense-act loop; the startup opcodes are spent on creation.

    Args:
        arena: where it runs.
        robot: physical constants (default: the paper's robot).
        key: the trial's 64-bit key (the noise stream of a noisy robot).
        record: keep the trajectory events.
        noise: the robot's departures from the model (None: none).
        walls: count the wall-following samples.
        trace: report each sensor reading to it (:mod:`cga.machine.trace`); the events are then kept too.
    """

    def __init__(self, arena: Arena, robot: RobotModel | None = None, key: int = 0, record: bool = False,
                 noise: Noise | None = None, walls: bool = False, trace: Trace | None = None) -> None:
        robot = robot or RobotModel()
        self.sim = (Simulation(arena, robot, record, noise, key, walls) if trace is None
                    else trace.simulation(arena, robot, noise, key, walls))
        #: Actions run so far.
        self.steps = 0
        #: The sensor state of the last :meth:`observe` (-1 before the first).
        self.state = -1
        #: The reading of the last :meth:`observe`: ``(S1, S3, bumped)``.
        self.reading = (0, 0, False)
        for _ in range(STARTUP_OPCODES):
            self.sim.opcode()

    def sense(self, sensing: Sensing) -> tuple[int, int, bool]:
        """Read what ``sensing`` reads (1 opcode per sensor, and for ``BRIGHTER`` the
        translation's jump to the picked action): ``(S1, S3, bumped)``; what it does
        not read is reported as 0, 0, False."""
        if sensing is Sensing.NONE:
            return 0, 0, False
        self.sim.opcode()  # chk SENSOR_2
        bumped = self.sim.bumped()
        self.sim.opcode()  # chk SENSOR_1, SENSOR_3
        s1, s3 = self.sim.light()
        if sensing is Sensing.BRIGHTER:
            self.sim.opcode()  # jmp to the action the two tests picked
        return s1, s3, bumped

    def observe(self, sensing: Sensing, decide: Callable[[int, int, bool], int] | None = None) -> bool:
        """:meth:`sense`, then the sensor state (:func:`cga.controllers.reactive.state_of`, or
        ``decide`` of the reading: a recurrent network's :class:`NetworkStep`):
        :attr:`reading` and :attr:`state`.  A change of state after the first is a
        branch (an event, counted in ``branches``).  True if the state changed."""
        self.reading = self.sense(sensing)
        now = state_of(sensing, *self.reading) if decide is None else decide(*self.reading)
        if now == self.state:
            return False
        if self.state >= 0:
            self.sim.branch(self.state, now)
        self.state = now
        return True

    def act(self, left: int, right: int, ticks: int) -> None:
        """Set OUT_A to ``left`` and OUT_C to ``right`` (-1, 0, 1), then wait ``ticks``."""
        for motor, sign in ((0, left), (1, right)):
            if sign:
                self.sim.opcode()  # dir X
                self.sim.set_direction(motor, sign > 0)
            self.sim.opcode()  # out X, On / Off
            self.sim.set_output(motor, sign != 0)
        self.sim.opcode()  # Wait
        self.sim.spend_ticks(ticks)
        self.steps += 1

    def result(self) -> Evaluation:
        """The record so far; the loop never halts, so ``halted`` is False (also in mid-run)."""
        return self.sim.result(False, self.steps, 0)


def run_reactive(controller: ReactiveController, arena: Arena, robot: RobotModel | None = None, key: int = 0,
                 record: bool = False, noise: Noise | None = None, walls: bool = False,
                 trace: Trace | None = None) -> Evaluation:
    """Run ``controller`` until the timer; its :class:`Evaluation` (``instructions`` counts
    the actions run, ``branches`` the changes of state).  ``trace``: report each
    reading, and each action as it starts (at
    :func:`cga.controllers.reactive.trace_position`), to it."""
    loop = ControlLoop(arena, robot, key, record, noise, walls, trace)
    sim = loop.sim
    decide = None if controller.network is None else NetworkStep(controller.network)
    index = 0
    while not sim.expired:
        if loop.observe(controller.sensing, decide):
            index = 0
        if sim.expired:
            break
        if trace is not None:
            trace.step(sim.clock, *trace_position(controller, loop.state, index))
        loop.act(*controller.action(loop.state, index))
        index = (index + 1) % int(controller.lengths[loop.state])
        if index == 0 and controller.sensing is Sensing.NONE:
            sim.opcode()  # jmp back to the cycle's first action
    return loop.result()
