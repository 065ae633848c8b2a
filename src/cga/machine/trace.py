"""The trace of one evaluation: what ran when, and what the sensors read (issue 13).

The reference executor (:func:`cga.machine.executor.run_program`) reports to a
:class:`Trace` when one is given, and costs nothing more than a ``None`` test per
instruction when not.  Together with the evaluation's events (motions, contacts,
branches), the trace gives everything a replay shows:

* ``steps``: each instruction the executor started, as ``(clock, gene, index)``,
  with the clock in quanta of 0.1 ms (``QUANTA_PER_TICK`` a tick) at its start.
  ``index`` 0 to 5 is the instruction's place in its gene (Null and unassigned
  codes are skipped, as the executor skips them); :data:`LOOP_BACK` is the
  ``goto`` that closes a pass of a forever loop; gene :data:`HALT` is the final
  ``Off(OUT_A+OUT_C)`` of a program that ran past its last gene (§IV.C).
* ``reads``: each sensor reading, as ``(clock, kind, a, b)``: kind
  :data:`LIGHT_READ` with ``S1``, ``S3`` in percent, or :data:`BUMP_READ` with
  ``a`` 1 if the bumper was pressed (§IV.A).

Motion between events is exact (the closed-form segments, arcs and spins of
:mod:`cga.world.motion`), so a replay interpolates rather than samples.
"""

from __future__ import annotations

from cga.machine.program import GENE_LENGTH, N_GENES
from cga.world.arena import Arena
from cga.world.noise import Noise
from cga.world.robot import RobotModel
from cga.world.simulation import Simulation

__all__ = ["Trace", "LOOP_BACK", "HALT", "LIGHT_READ", "BUMP_READ"]

#: ``index`` of the ``goto`` back to the start of a forever loop.
LOOP_BACK = GENE_LENGTH
#: ``gene`` of the program's end (the motors switched off).
HALT = N_GENES
LIGHT_READ = 0
BUMP_READ = 1


class _TracedSimulation(Simulation):
    """A simulation that tells its trace each sensor reading."""

    def __init__(self, arena: Arena, robot: RobotModel, trace: Trace, noise: Noise | None, key: int,
                 walls: bool) -> None:
        super().__init__(arena, robot, record=True, noise=noise, key=key, walls=walls)
        self._trace = trace

    def light(self) -> tuple[int, int]:
        s1, s3 = super().light()
        self._trace.reads.append((self.clock, LIGHT_READ, s1, s3))
        return s1, s3

    def bumped(self) -> bool:
        pressed = super().bumped()
        self._trace.reads.append((self.clock, BUMP_READ, int(pressed), 0))
        return pressed


class Trace:
    """Collects what the executor reports during one evaluation."""

    def __init__(self) -> None:
        self.steps: list[tuple[int, int, int]] = []
        self.reads: list[tuple[int, int, int, int]] = []

    def simulation(self, arena: Arena, robot: RobotModel, noise: Noise | None = None, key: int = 0,
                   walls: bool = False) -> Simulation:
        """The world to run in (arguments as :class:`Simulation`'s): it records events and
        reports its sensor readings here."""
        return _TracedSimulation(arena, robot, self, noise, key, walls)

    def step(self, clock: int, gene: int, index: int) -> None:
        """Instruction ``index`` of ``gene`` starts at ``clock`` (quanta)."""
        self.steps.append((clock, gene, index))
