"""What a trial's world does beyond its walls: the goal, the light's corner, the light
going out, the hold and shadows (issue 19; ``docs/model.md`` items 82-84, 94).

The paper has one of each (§III.B, §IV.B): the goal is the light in the corner (0, 0),
the light shines for the whole run, and the robot moves from its first motor command.
A :class:`Scene` changes them for one trial, each off at its default, so a trial with
the default scene is the paper's, bit for bit:

=================  ===========================================================
goal               the point Equation (1) and success measure to (§IV.B), units
light              the light's corner: the paper's field mirrored (§III.B)
light_out_ticks    from this tick on the light is out: an even field
hold_ticks         until this tick the robot is held: the motors' commands take
                   effect only then; the program runs and reads meanwhile
shadows            boxes and walls hide the light: a robot from which the line to
                   the light crosses one reads the room's light (the paper's
                   model has no shadows)
=================  ===========================================================

:meth:`Scene.as_tuple` is what the compiled kernel takes (:mod:`cga.scoring.fast.kernel`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from cga.world.robot import QUANTA_PER_TICK

__all__ = ["Scene", "PAPER_SCENE"]


@dataclass(frozen=True, slots=True)
class Scene:
    """One trial's goal, light and hold.

    Attributes:
        goal: the point fitness (Equation (1), §IV.B) and success measure to, units.
        light: the light's position, a corner of the arena: ``(0, 0)`` (the paper's),
            or ``(w, 0)``, ``(0, h)``, ``(w, h)`` for an arena ``w`` x ``h``; any
            coordinate above 0 means the far side.
        light_out_ticks: the tick (10 ms) from which the light is out (both sensors
            read :data:`cga.world.light.LIGHT_OUT_READING`); None: never.
        hold_ticks: until this tick the robot does not move, whatever its motors are set to.
        shadows: whether boxes and walls hide the light (:func:`cga.world.light.in_shadow`).
    """

    goal: tuple[float, float] = (0.0, 0.0)
    light: tuple[float, float] = (0.0, 0.0)
    light_out_ticks: int | None = None
    hold_ticks: int = 0
    shadows: bool = False

    def __post_init__(self) -> None:
        if not all(math.isfinite(v) for v in self.goal):
            raise ValueError("goal must be finite")
        if any(v < 0.0 for v in self.light):
            raise ValueError("light must be a corner of the arena, (0, 0) or a far side")
        if self.light_out_ticks is not None and self.light_out_ticks < 0:
            raise ValueError("light_out_ticks must not be negative")
        if self.hold_ticks < 0:
            raise ValueError("hold_ticks must not be negative")

    @property
    def corner(self) -> int:
        """The light's corner as :func:`cga.world.light.scene_readings` takes it: 0 at
        (0, 0), 1 on the far x side, 2 on the far y side, 3 opposite."""
        return (1 if self.light[0] > 0.0 else 0) + (2 if self.light[1] > 0.0 else 0)

    @property
    def light_out_quanta(self) -> float:
        """The light-out time in quanta of 0.1 ms (``math.inf``: never)."""
        return math.inf if self.light_out_ticks is None else float(self.light_out_ticks * QUANTA_PER_TICK)

    @property
    def hold_quanta(self) -> int:
        """The hold in quanta of 0.1 ms."""
        return self.hold_ticks * QUANTA_PER_TICK

    @property
    def settle_quanta(self) -> int:
        """From this clock (quanta) on, nothing in the scene changes with time: the hold
        is over and the light is out (or never goes out)."""
        out = 0 if self.light_out_ticks is None else self.light_out_ticks * QUANTA_PER_TICK
        return max(self.hold_quanta, out)

    def as_tuple(self) -> tuple[float, float, float, float, float, float, float]:
        """``(goal x, goal y, corner, light-out quanta, hold quanta, settle quanta, shadows)``
        as floats (shadows 1.0 or 0.0)."""
        return (self.goal[0], self.goal[1], float(self.corner), self.light_out_quanta, float(self.hold_quanta),
                float(self.settle_quanta), float(self.shadows))


#: The paper's scene: the goal is the light at (0, 0), always on, no hold.
PAPER_SCENE = Scene()
