"""Does the compiled translation do what the simulator says?  (§VI, ``cga verify``)

A program is exported to NQC (:mod:`cga.robot.export.nqc`; a single-loop or segment
controller: :mod:`cga.robot.export.reactive`), compiled by the real
``nqc -TRCX``, and the bytecode runs in the virtual RCX (:mod:`cga.robot.rcx.vm`) in a
fresh simulation, with the same arena, robot model and random key as the
reference executor (:mod:`cga.machine.executor`, or
:mod:`cga.controllers.reactive_executor`).  The two trajectories are compared motion by motion: every
time the simulator integrates the robot's motion (a motor change, a sensor read,
the end) it records the pose, so equal programs give equal lists.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from cga.controllers.reactive import ReactiveController
from cga.controllers.reactive_executor import run_reactive
from cga.world.evaluation import Evaluation, EventKind
from cga.machine.executor import run_program
from cga.robot.export.nqc import NQC, to_nqc
from cga.robot.export.reactive import write_segments
from cga.machine.program import Program
from cga.randomness import RandomStream
from cga.robot.rcx.compiler import compile_nqc
from cga.robot.rcx.image import RcxImage, parse_rcx
from cga.robot.rcx.vm import VirtualRCX
from cga.world.arena import Arena
from cga.world.noise import Noise
from cga.world.robot import RobotModel
from cga.world.simulation import Simulation

__all__ = ["Verification", "run_image", "compare", "verify", "TOLERANCE"]

#: Largest deviation (arena units, degrees) that ``cga verify`` accepts.
TOLERANCE = 1e-6


@dataclass(frozen=True, slots=True)
class Verification:
    """The comparison of one program's two trajectories.

    Attributes:
        motions: motion records compared.
        max_position: largest distance between the two poses, arena units.
        max_heading_deg: largest heading difference, degrees.
        divergence: why the lists cannot be matched (different lengths, times or
            endings), or None.
        reference: the reference executor's evaluation.
        rcx: the virtual RCX's evaluation.
        opcodes: bytecodes the virtual RCX executed.
    """

    motions: int
    max_position: float
    max_heading_deg: float
    divergence: str | None
    reference: Evaluation
    rcx: Evaluation
    opcodes: int

    @property
    def ok(self) -> bool:
        """True if the trajectories agree within :data:`TOLERANCE`."""
        return (self.divergence is None and self.max_position <= TOLERANCE
                and self.max_heading_deg <= TOLERANCE)


def run_image(image: RcxImage, arena: Arena, robot: RobotModel, key: int,
              noise: Noise | None = None) -> tuple[Evaluation, int]:
    """Run a compiled program in the virtual RCX (on a noisy robot: ``noise``, drawn from
    ``key``'s noise stream as the simulator draws it); its evaluation (events recorded)
    and the number of opcodes it executed."""
    sim = Simulation(arena, robot, record=True, noise=noise, key=key)
    rnd = RandomStream(key)
    vm = VirtualRCX(image, sim, rnd)
    halted = vm.run()
    return sim.result(halted, vm.executed, rnd.draws), vm.executed


def _heading_gap(a_deg: float, b_deg: float) -> float:
    """The angle between two headings, degrees (0..180)."""
    d = (a_deg - b_deg) % 360.0
    return min(d, 360.0 - d)


def compare(reference: Evaluation, rcx: Evaluation) -> tuple[int, float, float, str | None]:
    """(motions compared, max position gap, max heading gap in degrees, divergence)."""
    ref = [e for e in reference.events or () if e.kind != EventKind.BRANCH]
    got = [e for e in rcx.events or () if e.kind != EventKind.BRANCH]
    n = min(len(ref), len(got))
    pos = head = 0.0
    divergence = None
    for i in range(n):
        a, b = ref[i], got[i]
        if divergence is None and (abs(a.t - b.t) > 1e-9 or a.kind != b.kind):
            divergence = f"motion {i}: reference at t={a.t} ticks, virtual RCX at t={b.t} ticks"
        pos = max(pos, math.hypot(a.x - b.x, a.y - b.y))
        head = max(head, _heading_gap(math.degrees(a.th), math.degrees(b.th)))
    if divergence is None and len(ref) != len(got):
        divergence = f"the reference has {len(ref)} motions, the virtual RCX {len(got)}"
    if divergence is None and (reference.halted, reference.time_ticks) != (rcx.halted, rcx.time_ticks):
        divergence = (f"the reference ends at {reference.time_ticks} ticks (halted: {reference.halted}), "
                      f"the virtual RCX at {rcx.time_ticks} ticks (halted: {rcx.halted})")
    pos = max(pos, math.hypot(reference.x - rcx.x, reference.y - rcx.y))
    head = max(head, _heading_gap(reference.heading_deg, rcx.heading_deg))
    return n, pos, head, divergence


def verify(program: Program | ReactiveController, arena: Arena, robot: RobotModel | None = None, key: int = 0,
           image: RcxImage | None = None, noise: Noise | None = None) -> Verification:
    """Export, compile (unless ``image`` is given), run in the virtual RCX, and compare
    (``noise``: both on the same noisy robot).  ``program`` is machine code or a
    single-loop or segment controller (a policy table has no NQC translation)."""
    robot = robot or RobotModel()
    if image is None:
        source = write_segments(program, NQC) if isinstance(program, ReactiveController) else to_nqc(program, robot=robot)
        image = parse_rcx(compile_nqc(source, "RCX"), "<nqc output>")
    rcx, opcodes = run_image(image, arena, robot, key, noise)
    reference = (run_reactive(program, arena, robot, key, record=True, noise=noise) if isinstance(program, ReactiveController)
                 else run_program(program, arena, robot, key, record=True, noise=noise))
    motions, pos, head, divergence = compare(reference, rcx)
    return Verification(motions, pos, head, divergence, reference, rcx, opcodes)
