"""The reference chromosome executor: the specification (§IV.C, §IV.A).

Written to be read; the compiled evaluator in :mod:`cga.scoring.fast` is tested against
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
* Time is the RCX's.  The program runs as its NQC translation
  (:mod:`cga.robot.export.nqc`) runs on the brick: every bytecode that the translation
  executes costs one opcode time (``RobotModel.opcode_ticks``, 3.2 ms), and a
  ``Wait`` adds its duration.  An opcode's effect (a motor change, a sensor
  read) lands at the end of its time.  The clock stops at 25000 ticks (§IV.C);
  it counts whole 0.1 ms quanta, so that times add up exactly.  What each
  instruction executes (``nqc -TRCX``; ``tests/robot/export/test_nqc.py`` checks the
  straight-line counts against the compiler's listings, and
  ``tests/robot/rcx/test_equivalence.py`` runs the bytecode of every path):

  ==================  ==========================================  =======
  instruction         NQC                                         opcodes
  ==================  ==========================================  =======
  (program start)     ``pwr``, ``dir ABC``, 3 x ``SetSensor``     8
  Null, unassigned    nothing                                     0
  Wait(n)             ``Wait(n);``                                1
  Wait(Random(n))     ``Wait(Random(n));``                        1
  OnFwd / OnRev(X)    ``dir X``, then ``out X, On``               2
  Off(X)              ``out X, Off``                              1
  goto gene t         ``goto gene_t;``                            1
  BUMPED              ``if (SENSOR_2 == 1) goto t; goto f;``      2
  BUMPED && S1<S3     the bumper's ``chk``, then if pressed the    2 or 3
                      light ``chk``; then a ``goto``
  S1<S3               below                                        5 to 8
  S1<S3, plain        ``if (SENSOR_1 < SENSOR_3) goto t;``, goto  2
  end of a forever    ``goto gene_g;`` back to the gene's start   1
  pass
  counted pass        the body is written out 1, 2 or 3 times     0
  (program end)       ``Off(OUT_A+OUT_C);``                       1
  ==================  ==========================================  =======

* The light instruction ``S1<S3`` (§IV.A): the robot turns in place toward the
  brighter sensor's beam, then drives forward on that line, and control goes to
  the true target if ``S1 < S3``, else to the false target.  As NQC::

      if (SENSOR_1 < SENSOR_3) {Fwd(OUT_A); Rev(OUT_C); On(OUT_A+OUT_C);
                                Wait(turn); Fwd(OUT_C); goto gene_t;}
      if (SENSOR_1 > SENSOR_3) {Rev(OUT_A); Fwd(OUT_C); On(OUT_A+OUT_C);
                                Wait(turn); Fwd(OUT_A); goto gene_f;}
      OnFwd(OUT_A+OUT_C); goto gene_f;

  Each ``if`` is one ``chk`` that reads both sensors at once; the second reads
  them again, one opcode later.  ``turn`` is the beam angle at the spin rate in
  whole ticks (``RobotModel.turn_ticks``).
* The plain light test (``RobotModel.light_test = "plain"``, a task's
  ``light_test``; issue 19, ``docs/model.md`` item 76): ``S1<S3`` only compares,
  ``if (SENSOR_1 < SENSOR_3) goto gene_t; goto gene_f;``, 2 opcodes (one ``chk``
  that reads both sensors, one ``jmp``), as the bumper's test; the motors keep
  their state.
* A program halts when control passes the last gene or reaches target 7; its
  translation then switches both motors off.  ``halted`` means that happened
  before the timer.
"""

from __future__ import annotations

from cga.world.evaluation import Evaluation
from cga.machine.isa import MotorMode, Op, decode
from cga.machine.program import N_GENES, Program
from cga.randomness import RandomStream
from cga.machine.trace import Trace
from cga.world.arena import Arena
from cga.world.noise import Noise
from cga.world.robot import RobotModel
from cga.world.simulation import Simulation

__all__ = ["run_program", "STARTUP_OPCODES"]

#: ``pwr ABC, 7``, ``dir ABC, Fwd`` and ``sent``/``senm`` for each of the three
#: sensors: what every translation runs before gene 0.
STARTUP_OPCODES = 8
_A, _C = 0, 1

#: The instruction kinds and motor modes as names of this module.  A member looked up on
#: its enum class (``Op.WAIT``) costs about 60 ns on Python 3.11, several times an
#: instruction here; named once, this executor runs about a fifth faster (1.21x), with the same
#: results (``benchmarks/reference.py``).
NULL, WAIT, WAIT_RANDOM, MOTOR, JUMP = Op.NULL, Op.WAIT, Op.WAIT_RANDOM, Op.MOTOR, Op.JUMP
IF_LIGHT, IF_BUMPED, IF_BUMPED_LIGHT_RIGHT = Op.IF_LIGHT, Op.IF_BUMPED, Op.IF_BUMPED_LIGHT_RIGHT
OFF, FWD = MotorMode.OFF, MotorMode.FWD


def _spin(sim: Simulation, clockwise: bool) -> None:
    """Turn by the beam angle, then both motors forward (5 opcodes).

    Clockwise: ``Fwd(OUT_A); Rev(OUT_C); On(OUT_A+OUT_C); Wait(turn); Fwd(OUT_C);``,
    counter-clockwise the mirror image.
    """
    sim.opcode()
    sim.set_direction(_A, clockwise)
    sim.opcode()
    sim.set_direction(_C, not clockwise)
    sim.opcode()
    sim.set_output(_A, True)
    sim.set_output(_C, True)
    sim.opcode()
    sim.spend_ticks(sim.robot.turn_ticks)
    sim.opcode()
    sim.set_direction(_C if clockwise else _A, True)


def _light(sim: Simulation) -> bool:
    """The light instruction (5 to 8 opcodes, the ``goto`` included): ``S1 < S3``;
    with ``light_test = "plain"`` only the comparison and the ``goto`` (2 opcodes)."""
    sim.opcode()  # chk: if (SENSOR_1 < SENSOR_3)
    s1, s3 = sim.light()
    if sim.robot.plain_light:
        sim.opcode()  # goto gene_t or gene_f
        return s1 < s3
    if s1 < s3:
        _spin(sim, clockwise=True)
        sim.opcode()  # goto gene_t
        return True
    sim.opcode()  # chk: if (SENSOR_1 > SENSOR_3)
    s1, s3 = sim.light()
    if s1 > s3:
        _spin(sim, clockwise=False)
    else:
        sim.opcode()  # OnFwd(OUT_A+OUT_C): dir AC, Fwd
        sim.set_direction(_A, True)
        sim.set_direction(_C, True)
        sim.opcode()  # out AC, On
        sim.set_output(_A, True)
        sim.set_output(_C, True)
    sim.opcode()  # goto gene_f
    return False


def _condition(sim: Simulation, op: Op) -> bool:
    """Run a branch instruction's test and its ``goto``; True for the true target."""
    if op is IF_LIGHT:
        return _light(sim)
    sim.opcode()  # chk: SENSOR_2 == 1
    pressed = sim.bumped()
    if op is IF_BUMPED or not pressed:
        sim.opcode()  # goto
        return pressed
    sim.opcode()  # chk: SENSOR_1 < SENSOR_3 (or >)
    s1, s3 = sim.light()
    sim.opcode()  # goto
    return s1 < s3 if op is IF_BUMPED_LIGHT_RIGHT else s1 > s3


def run_program(program: Program, arena: Arena, robot: RobotModel | None = None,
                key: int = 0, record: bool = False, trace: Trace | None = None,
                noise: Noise | None = None, walls: bool = False) -> Evaluation:
    """Run ``program`` once and return its :class:`Evaluation`.

    Args:
        program: the chromosome.
        arena: where it runs.
        robot: physical constants (default: the paper's robot).
        key: the evaluation's 64-bit random key (``Wait(Random(50))``).
        record: keep the trajectory events.
        trace: report each instruction and sensor reading to it (:mod:`cga.machine.trace`);
            the events are then kept too.
        noise: the robot's departures from the model (:mod:`cga.world.noise`), drawn
            from the noise stream of ``key``; None: the model.
        walls: count the wall-following samples (:mod:`cga.world.walls`).
    """
    robot = robot or RobotModel()
    sim = (Simulation(arena, robot, record, noise, key, walls) if trace is None
           else trace.simulation(arena, robot, noise, key, walls))
    rnd = RandomStream(key)
    for _ in range(STARTUP_OPCODES):
        sim.opcode()
    executed = 0
    gene = 0
    while gene < N_GENES and not sim.expired:
        current = program.genes[gene]
        next_gene = gene + 1
        passes = 0
        while (current.forever or passes < current.repeat) and not sim.expired:
            jumped = False
            for index, code in enumerate(current.codes):
                ins = decode(code)
                if ins.op is NULL or sim.expired:
                    continue
                if trace is not None:
                    trace.step(sim.clock, gene, index)
                executed += 1
                if ins.op is WAIT:
                    sim.opcode()
                    sim.spend_ticks(ins.arg)
                elif ins.op is WAIT_RANDOM:
                    sim.opcode()
                    sim.spend_ticks(rnd.randint(ins.arg))
                elif ins.op is MOTOR:
                    if ins.mode != OFF:
                        sim.opcode()  # dir X
                        sim.set_direction(ins.arg, ins.mode == FWD)
                    sim.opcode()  # out X
                    sim.set_output(ins.arg, ins.mode != OFF)
                elif ins.op is JUMP:
                    sim.opcode()  # goto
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
            if current.forever and not sim.expired:
                if trace is not None:
                    trace.step(sim.clock, gene, len(current.codes))
                sim.opcode()  # goto gene_g: back to the start of the loop
        gene = next_gene
    if not sim.expired:
        if trace is not None:
            trace.step(sim.clock, N_GENES, 0)
        sim.opcode()  # end: Off(OUT_A+OUT_C)
        sim.set_output(_A, False)
        sim.set_output(_C, False)
    halted = not sim.expired
    return sim.result(halted, executed, rnd.draws)
