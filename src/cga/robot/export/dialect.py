"""C-like robot languages with labels and ``goto`` (NQC, NXC): one writer, a dialect each.

The translation of a chromosome (§VI: "the best chromosome was translated into
NQC"): a label per gene, the gene's body written out as :mod:`cga.robot.export.blocks`
says, each instruction a statement with its machine code in a comment, and an
``end`` label where the program halts with both motors off.  What differs
between NQC and NXC (motor calls, sensor set-up, the unit of ``Wait``) is a
:class:`Dialect`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from cga.robot.export.blocks import blocks, code_comment, label, turn_ticks
from cga.machine.isa import Instruction, Motor, MotorMode, Op
from cga.machine.program import Program
from cga.machine.programfile import check_meta, stamp_words
from cga.world.robot import RobotModel

__all__ = ["Dialect", "write", "header_words"]

_COMMENT_COLUMN = 40


@dataclass(frozen=True, slots=True)
class Dialect:
    """How one language writes the few things a chromosome does.

    Attributes:
        title: the first header line, e.g. ``NQC for the LEGO RCX``.
        notes: more header lines (wiring, how to compile and download).
        setup: statements at the start of ``task main``.
        wait: a statement that waits ``n`` ticks (10 ms each).
        wait_random: a statement that waits 0..``n`` ticks, uniformly.
        motor: a statement setting a :class:`Motor` to a :class:`MotorMode`.
        both_forward: a statement driving both wheels forward.
        both_off: a statement stopping both wheels.
        spin_right, spin_left: the bodies of the ``SPIN_RIGHT`` / ``SPIN_LEFT``
            macros (the light instruction's turn, then both wheels forward), given
            the turn in ticks.
        bumped: the condition "the front bumper is pressed".
        max_wait: the longest wait ``wait`` can write, ticks (NQC: 32767).
        name: the language's name in refusals.
    """

    title: str
    notes: tuple[str, ...]
    setup: tuple[str, ...]
    wait: Callable[[int], str]
    wait_random: Callable[[int], str]
    motor: Callable[[Motor, MotorMode], str]
    both_forward: str
    both_off: str
    spin_right: Callable[[int], str]
    spin_left: Callable[[int], str]
    bumped: str
    max_wait: int
    name: str


def header_words(meta: dict[str, object] | None) -> str:
    """``seed 1, layout 2, generation 350, fitness 179999.7``: what is known of a program."""
    meta = check_meta(meta or {})
    return stamp_words({k: meta[k] for k in ("seed", "layout", "generation", "fitness") if k in meta})


def _line(statement: str, comment: str = "") -> str:
    text = "  " + statement
    if comment:
        text = f"{text.ljust(_COMMENT_COLUMN - 2)}  // {comment}" if statement else f"  // {comment}"
    return text


def _statements(ins: Instruction, d: Dialect, plain_light: bool = False) -> list[str]:
    """What one instruction becomes (no comment); empty for Null and unassigned codes.
    ``plain_light``: the light instruction is the plain comparison (``RobotModel.light_test``)."""
    t, f = label(ins.true_target), label(ins.false_target)
    if ins.op is Op.WAIT:
        return [d.wait(ins.arg)]
    if ins.op is Op.WAIT_RANDOM:
        return [d.wait_random(ins.arg)]
    if ins.op is Op.MOTOR:
        return [d.motor(Motor(ins.arg), MotorMode(ins.mode))]
    if ins.op is Op.JUMP:
        return [f"goto {t};"]
    if ins.op is Op.IF_BUMPED:
        return [f"if ({d.bumped}) goto {t};", f"goto {f};"]
    if ins.op is Op.IF_BUMPED_LIGHT_RIGHT:
        return [f"if ({d.bumped} && SENSOR_1 < SENSOR_3) goto {t};", f"goto {f};"]
    if ins.op is Op.IF_BUMPED_LIGHT_LEFT:
        return [f"if ({d.bumped} && SENSOR_1 > SENSOR_3) goto {t};", f"goto {f};"]
    if ins.op is Op.IF_LIGHT and plain_light:
        return [f"if (SENSOR_1 < SENSOR_3) goto {t};", f"goto {f};"]
    if ins.op is Op.IF_LIGHT:
        return [
            f"if (SENSOR_1 < SENSOR_3) {{SPIN_RIGHT; goto {t};}}",
            f"if (SENSOR_1 > SENSOR_3) {{SPIN_LEFT; goto {f};}}",
            d.both_forward,
            f"goto {f};",
        ]
    return []


def write(program: Program, d: Dialect, meta: dict[str, object] | None = None,
          robot: RobotModel | None = None, version: int = 1) -> str:
    """The program in dialect ``d``.

    Args:
        program: the chromosome.
        d: the language.
        meta: what is known of it (seed, layout, generation, fitness).
        robot: the robot model whose turn (``turn_ticks``) the light instruction uses,
            or whose ``light_test`` makes it the plain comparison.
        version: the export format version, named in the header.
    """
    robot = robot or RobotModel()
    genes = blocks(program)
    known = header_words(meta)
    out = [f"// cga export, format {version}: {d.title}"]
    if known:
        out.append(f"// {known}")
    out += [f"// {n}" if n else "//" for n in d.notes]
    if robot.plain_light:
        out += ["", "// The light instruction (S1<S3) is the plain comparison: no turn, no drive."]
    elif any(ins.op is Op.IF_LIGHT for g in genes for ins in g.body):
        turn = turn_ticks(robot, d.max_wait, d.name)
        out += [
            "",
            f"// The light instruction (S1<S3) turns {robot.beam_angle_deg} degrees toward the brighter",
            f"// beam ({turn} ticks of 10 ms at {robot.spin_deg_per_tick:g} deg per tick), then drives forward.",
            f"#define SPIN_RIGHT {d.spin_right(turn)}",
            f"#define SPIN_LEFT  {d.spin_left(turn)}",
        ]
    out += ["", "task main()", "{"]
    out += [_line(s) for s in d.setup]
    for g in genes:
        words = g.loop_words
        if g.leaves:
            words += ": the branch leaves the gene, so it runs once"
        elif g.passes_written > 1:
            words += f", written out {g.passes_written} times"
        out += ["", _line("", f"gene {g.index}: {words}"), f"{label(g.index)}:"]
        for p in range(g.passes_written):
            if g.passes_written > 1:
                out.append(_line("", f"pass {p + 1} of {g.passes_written}"))
            for ins in g.body:
                lines = _statements(ins, d, robot.plain_light) or [""]
                out.append(_line(lines[0], code_comment(ins)))
                out += [_line(s) for s in lines[1:]]
        if g.loops_back:
            out.append(_line(f"goto {label(g.index)};", "loop count 00: run the gene again"))
        for ins in g.dead:
            out.append(_line("", f"{code_comment(ins)} (never runs: after the branch)"))
    out += ["", "end:", _line(d.both_off, "the program halts: both motors off"), "}"]
    return "\n".join(out) + "\n"
