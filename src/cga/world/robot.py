"""The robot's physical constants, in one place (§III.A, §IV.A).

Units: positions in arena units (300 units = 8 ft, so 1 unit = 0.8128 cm), time in
ticks (1 tick = 10 ms, the unit of NQC's ``Wait``), angles in degrees at the
interface and radians inside the motion model.

The paper's calibration (§IV.A): ``OnRev(OUT_A), OnFwd(OUT_C), Wait(45)`` turns the
robot 45 degrees counter-clockwise in place, linearly in the wait.  So a spin
turns ``spin_deg_per_tick = 1`` degree per tick.  For a differential drive with
wheel track ``b`` the spin rate is ``2 v / b``, which gives the wheel speed
``v = spin * b / 2``; with the Roverbot's track of 15 units (12.2 cm) that is
0.1309 units per tick (10.6 cm/s), see ``docs/model.md``.

A robot model can be written as TOML (keys = the field names below) and passed
with ``--robot FILE``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

__all__ = ["RobotModel", "LightField", "QUANTA_PER_TICK", "LIGHT_TESTS"]

#: The simulation clock counts whole quanta of 0.1 ms, so that opcode times
#: (3.2 ms = 32 quanta) and waits (10 ms = 100 quanta) add up exactly.
QUANTA_PER_TICK = 100

#: What the machine code's light instruction ``S1<S3`` does (``docs/model.md`` item 76):
#: ``"paper"`` turns toward the brighter beam and drives on (§IV.A), ``"plain"`` only
#: compares, ``if (SENSOR_1 < SENSOR_3) goto t; else goto f;`` (issue 19).
LIGHT_TESTS = ("paper", "plain")


@dataclass(frozen=True, slots=True)
class LightField:
    """Luminosity of the walls and its fall-off into the arena (§III.B).

    The light stands in the corner (0, 0).  The corners have fixed values; along
    the two walls that meet at the light, luminosity falls linearly with the
    distance from the light, more slowly within ``knee`` units of it; along the
    two far walls it falls linearly from ``near_corner`` to ``far_corner``.  A
    sensor reads the wall value where its beam meets the wall, less
    ``attenuation`` per unit of beam length, clamped to 0..100 and rounded to a
    whole percent, as the RCX reports it.

    Attributes:
        light_corner: percent at (0, 0), the source itself.
        knee: units from the light over which the walls change slowly.
        knee_value: percent on the near walls at ``knee`` units from the light.
        near_corner: percent at (300, 0) and (0, 300).
        far_corner: percent at (300, 300).
        attenuation: percent lost per unit of distance from the wall.
    """

    light_corner: float = 100.0
    knee: float = 50.0
    knee_value: float = 95.0
    near_corner: float = 40.0
    far_corner: float = 10.0
    attenuation: float = 0.1

    def __post_init__(self) -> None:
        if not 0 < self.knee < 300:
            raise ValueError("knee must lie between 0 and 300 units")
        for name in ("light_corner", "knee_value", "near_corner", "far_corner"):
            if not 0 <= getattr(self, name) <= 100:
                raise ValueError(f"{name} must be a percentage 0..100")
        if self.attenuation < 0:
            raise ValueError("attenuation must not be negative")

    def as_tuple(self) -> tuple[float, float, float, float, float, float]:
        """The parameters in the order the pure functions of :mod:`cga.world.light` take
        (its positions :data:`~cga.world.light.LIGHT_CORNER` ...)."""
        return (
            self.light_corner,
            self.knee,
            self.knee_value,
            self.near_corner,
            self.far_corner,
            self.attenuation,
        )


@dataclass(frozen=True, slots=True)
class RobotModel:
    """Motion, sensing and timing constants of the simulated robot.

    Attributes:
        spin_deg_per_tick: in-place spin rate with one wheel forward and one in
            reverse, degrees per 10 ms tick (§IV.A: 45 ticks give 45 degrees).
        wheel_track: distance between the wheels, arena units.
        beam_angle_deg: angle between the robot's heading and each light sensor's
            beam, degrees (S1 to the left, S3 to the right).  Whole degrees, so
            that the light instruction's turn is a whole number of ticks.
        opcode_ticks: time the RCX spends on one bytecode, ticks (3.2 ms).
        bumper_reach: how far ahead of the point robot the front bumper feels,
            arena units.
        timer_ticks: the evaluation ends when the clock reaches this (§IV.C).
        success_radius: within this distance of the light the robot has
            reached it, arena units.
        light: the light field.
        light_test: what the light instruction ``S1<S3`` does, one of
            :data:`LIGHT_TESTS`: the paper's turn-and-drive (§IV.A) or a plain
            comparison.  The robot model fixes the instruction's translation (its
            turn time), so it carries which translation it is; a task sets it
            (``light_test``), and a program's stamp records it.
    """

    spin_deg_per_tick: float = 1.0
    wheel_track: float = 15.0
    beam_angle_deg: int = 30
    opcode_ticks: float = 0.32
    bumper_reach: float = 1e-6
    timer_ticks: float = 25000.0
    success_radius: float = 20.0
    light: LightField = LightField()
    # a key added later: left out of files at its default, so they keep their bytes
    light_test: str = field(default="paper", metadata={"omit_default": True})

    def __post_init__(self) -> None:
        if self.light_test not in LIGHT_TESTS:
            raise ValueError(f"light_test must be one of {', '.join(LIGHT_TESTS)}")
        if self.spin_deg_per_tick <= 0:
            raise ValueError("spin_deg_per_tick must be positive")
        if self.wheel_track <= 0:
            raise ValueError("wheel_track must be positive")
        if not 1 <= self.beam_angle_deg <= 89:
            raise ValueError("beam_angle_deg must be a whole number of degrees in 1..89")
        if self.opcode_ticks <= 0:
            raise ValueError("opcode_ticks must be positive: it bounds programs that never wait")
        if self.timer_ticks != int(self.timer_ticks):
            raise ValueError("timer_ticks must be a whole number of ticks")
        if not 0 < self.bumper_reach < 1:
            raise ValueError("bumper_reach must lie in (0, 1) units")
        if not 0 < self.timer_ticks <= 10**9:
            raise ValueError("timer_ticks must lie in (0, 10**9]")
        for name, most in (("wheel_track", 1e6), ("spin_deg_per_tick", 360.0), ("opcode_ticks", 1e6)):
            if not getattr(self, name) <= most:
                raise ValueError(f"{name} is absurdly large (at most {most:g})")
        # after the bound: a huge value has no whole number of quanta to round to
        if abs(self.opcode_ticks * QUANTA_PER_TICK - round(self.opcode_ticks * QUANTA_PER_TICK)) > 1e-9:
            raise ValueError("opcode_ticks must be a whole number of 0.01 ticks (0.1 ms)")
        if self.success_radius <= 0:
            raise ValueError("success_radius must be positive")

    @property
    def plain_light(self) -> bool:
        """Whether the light instruction is the plain comparison (``light_test = "plain"``)."""
        return self.light_test == "plain"

    @property
    def opcode_quanta(self) -> int:
        """One opcode's time in clock quanta."""
        return int(round(self.opcode_ticks * QUANTA_PER_TICK))

    @property
    def turn_ticks(self) -> int:
        """Ticks the light instruction's turn takes: the beam angle at the spin rate,
        rounded to whole ticks, as its NQC translation must ``Wait`` them."""
        return max(1, int(round(self.beam_angle_deg / self.spin_deg_per_tick)))

    @property
    def timer_quanta(self) -> int:
        """The timer in clock quanta."""
        return int(self.timer_ticks) * QUANTA_PER_TICK

    @property
    def wheel_speed(self) -> float:
        """Linear speed of a wheel driven forward, units per tick (``spin * b / 2``)."""
        return math.radians(self.spin_deg_per_tick) * self.wheel_track / 2.0

    @property
    def forward_speed_cm_s(self) -> float:
        """Straight-line speed in cm/s, for comparison with a real robot."""
        return self.wheel_speed * 100.0 * (8 * 30.48 / 300.0)

    def as_tuple(self) -> tuple[float, ...]:
        """Motion constants for the pure functions: (wheel speed, track, beam rad, reach)."""
        return (self.wheel_speed, self.wheel_track, math.radians(self.beam_angle_deg), self.bumper_reach)
