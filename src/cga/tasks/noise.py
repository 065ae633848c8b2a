"""The noise model of a task: how far the robot may be from the model (issue 11, item 3).

The paper's robot "wandered" (§V) while its model did not; a task can ask that a
program still work when the motors, the sensors and the clock are not the model's.
This module holds only the magnitudes, as data, **all zero by default** so that the
paper's tasks are the paper's model exactly; the simulation that draws the noise
(from the evaluation key, as ``Wait(Random)`` does) comes with issue 11's item 3.

Each magnitude is a standard deviation of a zero-mean draw:

=====================  ========  =================================================
field                  per       meaning (unit)
=====================  ========  =================================================
``motor_mismatch``     trial     one motor's speed relative to the other's, a
                                 fraction (0.05: the left wheel 5 % faster)
``speed_noise``        motion    each wheel's speed in one motion, a fraction
``light_noise``        reading   each light reading, percentage points; the reading
                                 stays a whole percent, clamped to 0..100
``opcode_jitter``      opcode    each opcode's 3.2 ms, a fraction
``start_position``     trial     the start's x and y, units
``start_heading_deg``  trial     the start's heading, degrees
=====================  ========  =================================================
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

__all__ = ["Noise"]

#: The largest magnitude each field accepts (a fraction of the speed or the opcode
#: time must leave the motion and the clock running forward).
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
