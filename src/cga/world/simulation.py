"""A robot in an arena, driven by a controller (§III.B, §IV.A, §IV.C).

The controller (the chromosome executor, or any other) talks to the world through
a narrow interface:

* :meth:`Simulation.set_output` and :meth:`Simulation.set_direction` switch
  OUT_A or OUT_C on or off and set its direction, as the RCX's ``out`` and ``dir``
  opcodes do; a wheel turns when its output is on, in its direction, and the
  state persists until changed (:meth:`Simulation.set_motor` sets the wheel's
  sign directly);
* :meth:`Simulation.spend` lets time pass (an instruction's cost, a Wait);
* :meth:`Simulation.light` and :meth:`Simulation.bumped` read the sensors.

Motion is integrated lazily and exactly: time accumulates while the motors keep
their state, and the whole stretch is solved in closed form when a motor changes
or a sensor is read.  The clock stops at the timer (25000 ticks, §IV.C).
"""

from __future__ import annotations

import math

from cga.evaluation import Evaluation, Event, EventKind, fitness
from cga.world.arena import Arena
from cga.world.light import beam_directions, sensor_readings
from cga.world.motion import (
    approach,
    bumper_pressed,
    candidate_capacity,
    first_contact,
    heading_trig,
    pose_at,
    wheel_motion,
)
from cga.world.robot import QUANTA_PER_TICK, RobotModel

__all__ = ["Simulation"]


class Simulation:
    """The state of one robot in one arena.

    Args:
        arena: walls and obstacles.
        robot: physical constants.
        record: keep the trajectory as a list of :class:`cga.evaluation.Event`.
    """

    def __init__(self, arena: Arena, robot: RobotModel, record: bool = False) -> None:
        self.arena = arena
        self.robot = robot
        self._rects = arena.rects
        self._buf = [0.0] * candidate_capacity(len(arena.rects))
        self._speed, self._track, self._beam, self._reach = robot.as_tuple()
        self._field = robot.light.as_tuple()
        self.x, self.y = arena.start[0], arena.start[1]
        self.th = math.radians(arena.start[2])
        self._c, self._s = heading_trig(self.th)
        #: Motor signs (-1, 0, 1) of OUT_A (left) and OUT_C (right).
        self.motors = [0, 0]
        #: The RCX's view of each output: on (True) or off (brake), and forward or not.
        #: Outputs start off and forward (``dir ABC, Fwd`` begins every NQC program).
        self.power = [False, False]
        self.forward = [True, True]
        #: Simulated time in quanta of 0.1 ms, including time not yet integrated.
        self.clock = 0
        self._moved_to = 0
        self._timer = robot.timer_quanta
        self.min_distance = math.sqrt(self.x * self.x + self.y * self.y)
        self.time_to_light = 0.0 if self.min_distance <= robot.success_radius else -1.0
        self.contacts = 0
        self.branches = 0
        self.events: list[Event] | None = [] if record else None

    # ------------------------------------------------------------- controller API
    @property
    def expired(self) -> bool:
        """True once the clock has reached the timer."""
        return self.clock >= self._timer

    @property
    def ticks(self) -> float:
        """The clock in ticks (10 ms)."""
        return self.clock / QUANTA_PER_TICK

    def spend(self, quanta: int) -> None:
        """Let ``quanta`` (0.1 ms each) pass with the motors as they are, up to the timer."""
        self.clock = min(self.clock + quanta, self._timer)

    def spend_ticks(self, ticks: int) -> None:
        """Let whole ``ticks`` (10 ms each) pass: a ``Wait``."""
        self.spend(ticks * QUANTA_PER_TICK)

    def set_motor(self, motor: int, mode: int) -> None:
        """Set OUT_A (``motor`` 0) or OUT_C (1) to ``mode`` -1, 0 or 1."""
        if self.motors[motor] != mode:
            self.flush()
            self.motors[motor] = mode

    def set_output(self, motor: int, on: bool) -> None:
        """Switch output ``motor`` (0 = OUT_A, 1 = OUT_C) on or off (RCX ``out``)."""
        self.power[motor] = on
        self._drive(motor)

    def set_direction(self, motor: int, forward: bool) -> None:
        """Set output ``motor``'s direction (RCX ``dir``); it moves the wheel only if on."""
        self.forward[motor] = forward
        self._drive(motor)

    def _drive(self, motor: int) -> None:
        self.set_motor(motor, (1 if self.forward[motor] else -1) if self.power[motor] else 0)

    def light(self) -> tuple[int, int]:
        """Read ``(S1, S3)`` now, percent."""
        self.flush()
        c1, s1, c3, s3 = beam_directions(self.th, self._beam)
        return sensor_readings(self.x, self.y, c1, s1, c3, s3, self.arena.width,
                               self.arena.height, self._field)

    def bumped(self) -> bool:
        """Read the front bump sensor now."""
        self.flush()
        return bumper_pressed(self.x, self.y, self._c, self._s, self._reach, self.arena.width,
                              self.arena.height, self._rects)

    def branch(self, gene: int, target: int) -> None:
        """Note that control left ``gene`` for ``target``."""
        self.branches += 1
        if self.events is not None:
            self.events.append(Event(self.ticks, EventKind.BRANCH, self.x, self.y, self.th, gene, target))

    # ------------------------------------------------------------- world
    def flush(self) -> None:
        """Integrate the motion up to the clock."""
        if self.clock <= self._moved_to:
            return
        dt = (self.clock - self._moved_to) / QUANTA_PER_TICK
        left, right = self.motors
        v, w = wheel_motion(left, right, self._speed, self._track)
        tc = first_contact(self.x, self.y, self.th, self._c, self._s, v, w, dt, self.arena.width,
                           self.arena.height, self._rects, self._buf)
        dmin, t_in = approach(self.x, self.y, self.th, self._c, self._s, v, w, tc,
                              self.robot.success_radius, self.min_distance)
        if dmin < self.min_distance:
            self.min_distance = dmin
        if self.time_to_light < 0.0 and t_in >= 0.0:
            self.time_to_light = self._moved_to / QUANTA_PER_TICK + t_in
        self.x, self.y, self.th, self._c, self._s = pose_at(self.x, self.y, self.th, self._c, self._s,
                                                              v, w, tc)
        self._moved_to = self.clock
        kind = EventKind.CONTACT if tc < dt else EventKind.MOVE
        if kind == EventKind.CONTACT:
            self.contacts += 1
        if self.events is not None:
            self.events.append(Event(self.ticks, kind, self.x, self.y, self.th, left, right))

    def result(self, halted: bool, instructions: int, random_draws: int) -> Evaluation:
        """Finish: integrate what is left and make the record."""
        self.flush()
        return Evaluation(
            x=self.x,
            y=self.y,
            heading_deg=math.degrees(self.th) % 360.0,
            time_ticks=self.ticks,
            fitness=fitness(self.x, self.y),
            min_distance=self.min_distance,
            time_to_light=self.time_to_light if self.time_to_light >= 0.0 else None,
            reached=self.time_to_light >= 0.0,
            halted=halted,
            timed_out=not halted,
            contacts=self.contacts,
            branches=self.branches,
            instructions=instructions,
            random_draws=random_draws,
            events=tuple(self.events) if self.events is not None else None,
        )
