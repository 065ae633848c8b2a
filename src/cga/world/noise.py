"""The noise model: how far the robot may be from the model (issue 11, item 3).

The paper's robot "wandered" (§V) while its model did not; a task can ask that a
program still work when the motors, the sensors and the clock are not the model's.
:class:`Noise` holds the magnitudes, as data, **all zero by default**, so that the
paper's tasks are the paper's model exactly.  The functions below turn one
uniform draw into a disturbance; they are pure functions of floats that the
reference simulation calls as Python and the compiled evaluator compiles from
this source (:mod:`cga.scoring.fast.world`).

Each magnitude is the standard deviation of a zero-mean draw.  The draws are
**uniform** on ``[-sqrt(3) sigma, sqrt(3) sigma)`` (standard deviation ``sigma``):
bounded, so that a wheel never turns backwards and an opcode never takes no time
at the largest magnitudes accepted, and made of one SplitMix64 number each, which
the reference and the kernel reproduce bit for bit (``docs/model.md`` item 37).

=====================  ========  =================================================
field                  drawn     meaning (unit)
=====================  ========  =================================================
``motor_mismatch``     trial     the left wheel's speed relative to the right's, a
                                 fraction: the left wheel runs at ``1 + m/2``, the
                                 right at ``1 - m/2`` times the model's speed
``speed_noise``        motion    each wheel's speed in one motion (the stretch
                                 between two changes of the motor signs), a
                                 fraction of its speed
``light_noise``        reading   each light reading, percentage points; the reading
                                 stays a whole percent, clamped to 0..100
``opcode_jitter``      opcode    each opcode's time (3.2 ms, §IV.C), a fraction;
                                 whole 0.1 ms quanta, at least one
``start_position``     trial     the start's x and y, units (a start that lands in
                                 an obstacle or outside the arena keeps the task's)
``start_heading_deg``  trial     the start's heading, degrees
=====================  ========  =================================================

The draws of one trial come from their own stream (:func:`cga.randomness.noise_key`
of the trial's key), in the order the robot meets them: the start pose, the
mismatch, then each opcode, each new motion and each light reading as they happen.
A magnitude of zero draws nothing.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

__all__ = ["Noise", "SQRT3", "spread", "jittered_quanta", "noisy_reading", "wheel_gains"]

#: A uniform draw on [-1, 1) times sqrt(3) has standard deviation 1.
SQRT3 = math.sqrt(3.0)

#: The largest magnitude each field accepts: a speed or opcode fraction of at most
#: 0.5 spreads to at most 0.87, so wheels keep their direction and time runs forward.
_LIMITS = {
    "motor_mismatch": 0.5,
    "speed_noise": 0.5,
    "light_noise": 100.0,
    "opcode_jitter": 0.5,
    "start_position": 300.0,
    "start_heading_deg": 180.0,
}


@dataclass(frozen=True, slots=True)
class Noise:
    """Magnitudes (standard deviations) of the robot's departures from its model.

    Attributes:
        motor_mismatch: per trial, the left motor's speed relative to the right's (fraction).
        speed_noise: per motion, each wheel's speed (fraction).
        light_noise: per reading, each light sensor (percentage points).
        opcode_jitter: per opcode, its time (fraction of ``opcode_ticks``).
        start_position: per trial, the start's x and y (units).
        start_heading_deg: per trial, the start's heading (degrees).
    """

    motor_mismatch: float = 0.0
    speed_noise: float = 0.0
    light_noise: float = 0.0
    opcode_jitter: float = 0.0
    start_position: float = 0.0
    start_heading_deg: float = 0.0

    def __post_init__(self) -> None:
        for name, most in _LIMITS.items():
            if not 0.0 <= getattr(self, name) <= most:
                raise ValueError(f"{name} must lie between 0 and {most:g}")

    @property
    def silent(self) -> bool:
        """True when every magnitude is zero: the robot is exactly the model."""
        return all(getattr(self, f.name) == 0.0 for f in dataclasses.fields(self))

    def as_tuple(self) -> tuple[float, float, float, float, float, float]:
        """The magnitudes in field order, the heading in radians (what the kernel takes)."""
        return (self.motor_mismatch, self.speed_noise, self.light_noise, self.opcode_jitter,
                self.start_position, math.radians(self.start_heading_deg))


def spread(u: float, sigma: float) -> float:
    """A zero-mean disturbance of standard deviation ``sigma`` from a uniform ``u`` in [-1, 1)."""
    return SQRT3 * sigma * u


def jittered_quanta(quanta: int, u: float, jitter: float) -> int:
    """One opcode's time, whole quanta (at least 1): ``quanta`` off by the fraction ``jitter``."""
    q = int(math.floor(quanta * (1.0 + spread(u, jitter)) + 0.5))
    return q if q > 1 else 1


def noisy_reading(reading: int, u: float, sigma: float) -> int:
    """A light reading off by ``sigma`` percentage points, still a whole percent in 0..100."""
    r = int(math.floor(reading + spread(u, sigma) + 0.5))
    if r < 0:
        return 0
    if r > 100:
        return 100
    return r


def wheel_gains(mismatch: float, u_left: float, u_right: float, speed_noise: float) -> tuple[float, float]:
    """Each wheel's speed as a fraction of the model's for one motion: the trial's
    ``mismatch`` (left ``1 + m/2``, right ``1 - m/2``) times the motion's own noise."""
    return ((1.0 + 0.5 * mismatch) * (1.0 + spread(u_left, speed_noise)),
            (1.0 - 0.5 * mismatch) * (1.0 + spread(u_right, speed_noise)))
