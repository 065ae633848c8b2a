"""What one evaluation of a program gives: a record (§IV.B Equation 1, §V).

Fitness is Equation (1) at the final position, with the light at (0, 0):
``fitness = (300^2 + 300^2) - (x^2 + y^2)``, at most 180000 (the paper's
179776 = 424^2 is discussed in ``docs/model.md``).

The three ways an evaluation ends are kept apart: the program ``halted`` (ran
past its last gene), the ``timed_out`` (the 25000-tick timer, §IV.C); and,
independently, whether the robot ``reached`` the light (came within the success
radius at some moment).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

__all__ = ["MAX_FITNESS", "fitness", "Event", "EventKind", "Evaluation"]

#: Equation (1)'s constant: the squared distance from (300, 300) to the light.
MAX_FITNESS = 300.0**2 + 300.0**2


def fitness(x: float, y: float) -> float:
    """Equation (1): larger is closer to the light at (0, 0)."""
    return MAX_FITNESS - (x * x + y * y)


class EventKind:
    """Codes of :class:`Event` kinds (ints, shared with the compiled evaluator)."""

    MOVE = 0
    CONTACT = 1
    BRANCH = 2


class Event(NamedTuple):
    """One entry of a trajectory.

    ``MOVE`` and ``CONTACT``: the motion that ended at time ``t`` (ticks) at
    ``(x, y, th)``; ``a``, ``b`` are the left and right motor signs it ran with.
    ``CONTACT`` means the motion was stopped by a wall or an obstacle.
    ``BRANCH``: a jump or a taken conditional at time ``t``; ``a`` is the gene
    it left and ``b`` the gene it went to (7 = halt).
    """

    t: float
    kind: int
    x: float
    y: float
    th: float
    a: int
    b: int


@dataclass(frozen=True, slots=True)
class Evaluation:
    """The outcome of running one program once.

    Attributes:
        x, y: final position, units.
        heading_deg: final heading, degrees in [0, 360).
        time_ticks: simulated time when the evaluation ended, ticks (10 ms).
        fitness: Equation (1).
        min_distance: least distance to the light at any moment, units.
        time_to_light: first time within the success radius, ticks; None if never.
        reached: whether the robot came within the success radius.
        halted: the program ran past its last gene.
        timed_out: the timer expired first.
        contacts: motions stopped by contact.
        branches: jumps taken (conditional or not).
        instructions: instructions executed (Null and unassigned codes excluded).
        random_draws: numbers drawn by ``Wait(Random(50))``.
        events: the trajectory, when it was recorded.
        band_samples: wall-following samples (:mod:`cga.world.walls`), when counted.
        band_cover: the band's stretches those samples lie in, a bit set
            (:func:`cga.world.walls.band_stretch`), when counted.
    """

    x: float
    y: float
    heading_deg: float
    time_ticks: float
    fitness: float
    min_distance: float
    time_to_light: float | None
    reached: bool
    halted: bool
    timed_out: bool
    contacts: int
    branches: int
    instructions: int
    random_draws: int
    events: tuple[Event, ...] | None = None
    band_samples: int = 0
    band_cover: int = 0

    @property
    def elapsed_s(self) -> float:
        """Simulated seconds until the evaluation ended."""
        return self.time_ticks / 100.0

    @property
    def time_to_light_s(self) -> float | None:
        """Simulated seconds until the robot first reached the light, or None."""
        return None if self.time_to_light is None else self.time_to_light / 100.0

    def outcome(self) -> str:
        """The outcome in words on a light task, for a figure's caption: ``fitness 179990,
        reached the light at 41.2 s`` (Equation (1), §IV.B; seconds of simulated time)."""
        ttl = self.time_to_light_s
        reached = f"reached the light at {ttl:.1f} s" if ttl is not None else "did not reach the light"
        return f"fitness {self.fitness:.0f}, {reached}"

    def summary(self) -> dict[str, object]:
        """The JSON object of ``cga simulate --json``."""
        return {
            "x": self.x,
            "y": self.y,
            "heading_deg": self.heading_deg,
            "fitness": self.fitness,
            "min_distance": self.min_distance,
            "reached": self.reached,
            "time_to_light": self.time_to_light_s,
            "elapsed_s": self.elapsed_s,
            "halted": self.halted,
            "timed_out": self.timed_out,
            "contacts": self.contacts,
            "branches": self.branches,
            "instructions": self.instructions,
        }
