"""A robot in an arena, driven by a controller (§III.B, §IV.A, §IV.C).

The controller (the chromosome executor, or any other) talks to the world through
a narrow interface:

* :meth:`Simulation.set_output` and :meth:`Simulation.set_direction` switch
  OUT_A or OUT_C on or off and set its direction, as the RCX's ``out`` and ``dir``
  opcodes do; a wheel turns when its output is on, in its direction, and the
  state persists until changed (:meth:`Simulation.set_motor` sets the wheel's
  sign directly);
* :meth:`Simulation.opcode` lets one opcode's time pass, :meth:`Simulation.spend`
  and :meth:`Simulation.spend_ticks` any time (a Wait);
* :meth:`Simulation.light` and :meth:`Simulation.bumped` read the sensors.

Motion is integrated lazily and exactly: time accumulates while the motors keep
their state, and the whole stretch is solved in closed form when a motor changes
or a sensor is read.  The clock stops at the timer (25000 ticks, §IV.C).

A noisy robot (:mod:`cga.world.noise`) draws its disturbances from the trial's
noise stream, in the order they happen: the start pose and the motor mismatch at
the start, then each opcode's time, each new motion's wheel speeds and each light
reading.  With :class:`~cga.world.noise.Noise` all zero nothing is drawn and the
robot is the model, bit for bit.  With ``walls``, the simulation also counts the
wall-following samples of :mod:`cga.world.walls`.

The arena's :class:`~cga.world.scene.Scene` (issue 19) sets the goal that the least
distance, the time to the goal and Equation (1) measure to (the light at (0, 0) by
default, §IV.B), the light's corner and when it goes out (:func:`cga.world.light.scene_readings`),
and the hold: until ``hold_ticks`` the robot does not move, whatever its motors are set
to (the stretch is integrated as a stand-still, with no event).
"""

from __future__ import annotations

import math

from cga.world.evaluation import Evaluation, Event, EventKind, fitness
from cga.world.arena import Arena
from cga.world.light import NO_READING, scene_readings
from cga.world.motion import (
    approach,
    bumper_pressed,
    candidate_capacity,
    first_contact,
    heading_trig,
    is_blocked,
    pose_at,
    wheel_motion,
)
from cga.randomness import RandomStream, noise_key
from cga.world.noise import Noise, jittered_quanta, noisy_reading, spread, wheel_gains
from cga.world.robot import QUANTA_PER_TICK, RobotModel
from cga.world.walls import BAND, SAMPLE_QUANTA, band_samples

__all__ = ["Simulation"]


class Simulation:
    """The state of one robot in one arena.

    Args:
        arena: walls and obstacles.
        robot: physical constants.
        record: keep the trajectory as a list of :class:`cga.world.evaluation.Event`.
        noise: the robot's departures from the model (None: none).
        key: the trial's 64-bit key; its noise stream is :func:`cga.randomness.noise_key` of it.
        walls: count the wall-following samples (:attr:`band_samples`).
    """

    def __init__(self, arena: Arena, robot: RobotModel, record: bool = False, noise: Noise | None = None,
                 key: int = 0, walls: bool = False) -> None:
        self.arena = arena
        self.robot = robot
        self._rects = arena.rects
        self._slabs = arena.slabs
        self._buf = [0.0] * candidate_capacity(len(arena.rects) + len(self._slabs))
        self._speed, self._track, self._beam, self._reach = robot.as_tuple()
        self._field = robot.light.as_tuple()
        self._last_reading = NO_READING
        scene = arena.scene
        self._goal = scene.goal
        self._corner = scene.corner
        self._light_out = scene.light_out_quanta
        self._hold = scene.hold_quanta
        self._shadows = scene.shadows
        self.x, self.y = arena.start[0], arena.start[1]
        self.th = math.radians(arena.start[2])
        self.noise = noise if noise is not None and not noise.silent else None
        #: The noise stream (it draws only for a noisy robot).
        self.noise_stream = RandomStream(noise_key(key))
        #: Each wheel's speed as a fraction of the model's, in this motion.
        self.gains = (1.0, 1.0)
        self._mismatch = 0.0
        if self.noise is not None:
            self._start_noise(self.noise)
        self._c, self._s = heading_trig(self.th)
        self._walls = walls
        #: Wall-following samples so far (:func:`cga.world.walls.band_samples`).
        self.band_samples = 0
        #: The band's stretches moved in so far, a bit set (:func:`cga.world.walls.band_stretch`).
        self.band_cover = 0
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
        self._opcode_quanta = robot.opcode_quanta
        gx, gy = self.x - self._goal[0], self.y - self._goal[1]
        self.min_distance = math.sqrt(gx * gx + gy * gy)
        self.time_to_light = 0.0 if self.min_distance <= robot.success_radius else -1.0
        self.contacts = 0
        self.branches = 0
        self.events: list[Event] | None = [] if record else None

    def _start_noise(self, noise: Noise) -> None:
        """Jitter the start pose and draw the trial's motor mismatch."""
        draw = self.noise_stream.uniform
        if noise.start_position:
            x = self.x + spread(draw(), noise.start_position)
            y = self.y + spread(draw(), noise.start_position)
            if not is_blocked(x, y, self.arena.width, self.arena.height, self._rects, self._slabs):
                self.x, self.y = x, y
        if noise.start_heading_deg:
            self.th += spread(draw(), math.radians(noise.start_heading_deg))
        if noise.motor_mismatch:
            self._mismatch = spread(draw(), noise.motor_mismatch)
            self.gains = wheel_gains(self._mismatch, 0.0, 0.0, 0.0)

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

    def opcode(self) -> None:
        """Let one opcode's time pass (``RobotModel.opcode_ticks``, jittered on a noisy robot)."""
        quanta = self._opcode_quanta
        if self.noise is not None and self.noise.opcode_jitter:
            quanta = jittered_quanta(quanta, self.noise_stream.uniform(), self.noise.opcode_jitter)
        self.spend(quanta)

    def spend_ticks(self, ticks: int) -> None:
        """Let whole ``ticks`` (10 ms each) pass: a ``Wait``."""
        self.spend(ticks * QUANTA_PER_TICK)

    def set_motor(self, motor: int, mode: int) -> None:
        """Set OUT_A (``motor`` 0) or OUT_C (1) to ``mode`` -1, 0 or 1."""
        if self.motors[motor] != mode:
            self.flush()
            self.motors[motor] = mode
            if self.noise is not None and self.noise.speed_noise:
                draw = self.noise_stream.uniform
                self.gains = wheel_gains(self._mismatch, draw(), draw(), self.noise.speed_noise)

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
        r1, r3, self._last_reading = scene_readings(self.x, self.y, self.th, self._last_reading, self._beam,
                                                    self.arena.width, self.arena.height, self._field, self._corner,
                                                    self.clock >= self._light_out, self._shadows, self._rects,
                                                    self._slabs)
        if self.noise is not None and self.noise.light_noise:
            draw, sigma = self.noise_stream.uniform, self.noise.light_noise
            r1 = noisy_reading(r1, draw(), sigma)
            r3 = noisy_reading(r3, draw(), sigma)
        return r1, r3

    def bumped(self) -> bool:
        """Read the front bump sensor now."""
        self.flush()
        return bumper_pressed(self.x, self.y, self._c, self._s, self._reach, self.arena.width,
                              self.arena.height, self._rects, self._slabs)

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
        if self._moved_to < self._hold:  # held: the time passes, the robot stays where it is
            self._moved_to = min(self.clock, self._hold)
            if self.clock <= self._moved_to:
                return
        dt = (self.clock - self._moved_to) / QUANTA_PER_TICK
        left, right = self.motors
        v, w = wheel_motion(left * self.gains[0], right * self.gains[1], self._speed, self._track)
        tc = first_contact(self.x, self.y, self.th, self._c, self._s, v, w, dt, self.arena.width,
                           self.arena.height, self._rects, self._slabs, self._buf)
        if self._walls:
            samples, stretches = band_samples(self.x, self.y, self.th, self._c, self._s, v, w, tc,
                                              self._moved_to, self.clock, SAMPLE_QUANTA, BAND[0], BAND[1],
                                              self.arena.width, self.arena.height)
            self.band_samples += samples
            self.band_cover |= stretches
        dmin, t_in = approach(self.x - self._goal[0], self.y - self._goal[1], self.th, self._c, self._s, v, w, tc,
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
            fitness=fitness(self.x - self._goal[0], self.y - self._goal[1]),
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
            band_samples=self.band_samples,
            band_cover=self.band_cover,
        )
