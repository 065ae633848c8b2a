"""The reference chromosome executor: the specification (§IV.C, §IV.A).

Written to be read; the compiled evaluator in :mod:`cga.fast` is tested against
it.  What it does, in the paper's words and ours:

* Execution starts at gene 0.  A gene is a ``for`` loop run 1, 2 or 3 times, or
  forever for loop count ``00`` (§IV.B).
* Its instructions run in order.  The paper splits the queue at the first "main
  instruction" (a Wait, a sensor instruction or a jump) and runs the "partial
  queue" and then the main instruction, and continues with the rest (Figure 2).
  That is sequential execution, which is what we do; motor states persist
  between instructions and genes, as on the robot.
* Consecutive Waits add up: ``OnFwd(OUT_A), Wait(50), Wait(50)`` runs the motor
  for 100 ticks (plus the instructions' own time, below).
* A jump or a taken branch leaves the gene at once and starts the target gene
  from its first instruction with a fresh loop count; the rest of the current gene
  is skipped.  When a gene finishes its loops, execution goes on with the next
  gene.  Past the last gene (or at target 7) the program halts.
* The light instruction ``S1<S3`` (§IV.A): the robot turns in place toward the
  brighter sensor's beam (by the beam angle, taking ``beam / spin rate`` ticks),
  then drives forward on that line (both motors forward), and control goes to
  the true target if ``S1 < S3``, else to the false target.  With equal readings
  it does not turn.
* Time: every executed instruction costs one RCX opcode time (3.2 ms) and every
  pass through a loop costs one more, so even a program that never waits ends at
  the timer; Waits add their duration.  The clock stops at 25000 ticks (§IV.C).
  It counts whole 0.1 ms quanta, so that times add up exactly.
"""

from __future__ import annotations

from cga.evaluation import Evaluation
from cga.isa import MotorMode, Op, decode
from cga.program import N_GENES, Program
from cga.randomness import RandomStream
from cga.world.arena import Arena
from cga.world.robot import RobotModel
from cga.world.simulation import Simulation

__all__ = ["run_program", "light_turn"]


def light_turn(sim: Simulation, s1: int, s3: int) -> None:
    """The light instruction's movement: turn toward the brighter beam, then go forward."""
    if s1 != s3:
        # S1 (left) brighter: spin counter-clockwise (left wheel back, right forward).
        left = MotorMode.REV if s1 > s3 else MotorMode.FWD
        sim.set_motor(0, left)
        sim.set_motor(1, -left)
        sim.spend_ticks(sim.robot.turn_ticks)
    sim.set_motor(0, MotorMode.FWD)
    sim.set_motor(1, MotorMode.FWD)


def _condition(sim: Simulation, op: Op) -> bool:
    """Evaluate a branch instruction's condition, moving the robot for ``S1<S3``."""
    if op is Op.IF_LIGHT:
        s1, s3 = sim.light()
        light_turn(sim, s1, s3)
        return s1 < s3
    if op is Op.IF_BUMPED:
        return sim.bumped()
    if not sim.bumped():
        return False
    s1, s3 = sim.light()
    return s1 < s3 if op is Op.IF_BUMPED_LIGHT_RIGHT else s1 > s3


def run_program(program: Program, arena: Arena, robot: RobotModel | None = None,
                key: int = 0, record: bool = False) -> Evaluation:
    """Run ``program`` once and return its :class:`Evaluation`.

    Args:
        program: the chromosome.
        arena: where it runs.
        robot: physical constants (default: the paper's robot).
        key: the evaluation's 64-bit random key (``Wait(Random(50))``).
        record: keep the trajectory events.
    """
    robot = robot or RobotModel()
    sim = Simulation(arena, robot, record)
    rnd = RandomStream(key)
    cost = robot.opcode_quanta
    executed = 0
    gene = 0
    while gene < N_GENES and not sim.expired:
        current = program.genes[gene]
        next_gene = gene + 1
        passes = 0
        while (current.forever or passes < current.repeat) and not sim.expired:
            sim.spend(cost)  # the loop's own bookkeeping
            jumped = False
            for code in current.codes:
                ins = decode(code)
                if ins.op is Op.NULL or sim.expired:
                    continue
                sim.spend(cost)
                executed += 1
                if ins.op is Op.WAIT:
                    sim.spend_ticks(ins.arg)
                elif ins.op is Op.WAIT_RANDOM:
                    sim.spend_ticks(rnd.randint(ins.arg))
                elif ins.op is Op.MOTOR:
                    sim.set_motor(ins.arg, ins.mode)
                elif ins.op is Op.JUMP:
                    next_gene, jumped = ins.true_target, True
                else:
                    taken = _condition(sim, ins.op)
                    next_gene = ins.true_target if taken else ins.false_target
                    jumped = True
                if jumped:
                    sim.branch(gene, next_gene)
                    break
            if jumped:
                break
            passes += 1
        gene = next_gene
    halted = not sim.expired
    return sim.result(halted, executed, rnd.draws)
